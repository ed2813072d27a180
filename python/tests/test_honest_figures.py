"""Figures and package that speak plainly: a crashed flight shows its crash; a flight that never
flew draws "no data" (without numpy warnings); titles come from the resolved scenario (not its
description), with units as m/s²; the package namespace is its documented API."""

import json
import subprocess
from pathlib import Path

import pytest

import supertwist
import supertwist.plot as sp
from supertwist.results import load_results

from conftest import PYTHON, run_cli

HALF = """\
name: half_effectiveness
description: "This free text must not be the title"
duration: 20
fault: {type: effectiveness, magnitude: 0.5, start: 5, end: 15}
compensation: {on: 0, off: 20}
phases: [[0, 5], [5, 10], [10, 15], [15, 20]]
"""


def _texts(fig) -> str:
    parts = [fig._suptitle.get_text() if fig._suptitle else ""]
    for ax in fig.axes:
        parts += [ax.get_title(), ax.get_ylabel(), ax.get_xlabel()]
        parts += [t.get_text() for t in ax.texts]
        leg = ax.get_legend()
        if leg:
            parts += [t.get_text() for t in leg.get_texts()]
    return "\n".join(parts)


@pytest.fixture(scope="module")
def crashed_dir(cli, tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("crash")
    (d / "half.yaml").write_text(HALF)
    r = run_cli(cli, "run", str(d / "half.yaml"), "--out", str(d / "out"), "--no-timing", "-q")
    assert r.returncode == 3, (r.returncode, r.stderr)  # a crash: results written, exit 3
    return d / "out"


def test_crashed_flight_is_marked_in_red_with_its_time_and_reason(crashed_dir):
    r = load_results(crashed_dir)
    assert r.crashed and r.crash["reason"] == "hit the ground"
    t_crash = r.crash["time"]
    assert sp.crash(r) == (t_crash, "hit the ground")
    fig = sp.figure_fig2(r)
    title = fig._suptitle.get_text()
    assert f"CRASHED at {t_crash:.2f} s: hit the ground" in title, title
    assert "This free text" not in title
    red = [ln for ln in fig.axes[0].lines if ln.get_color() == "red" and list(ln.get_xdata()) == [t_crash, t_crash]]
    assert len(red) == 1, "no red line at the crash time"
    path = sp.figure_path(r)
    assert "CRASHED at" in path._suptitle.get_text()
    assert any(ln.get_color() == "red" and ln.get_marker() == "X" for ln in path.axes[0].lines)


def test_a_flight_that_never_flew_draws_no_data_without_warnings(tmp_path):
    d = tmp_path / "never"
    d.mkdir()
    (d / "log.csv").write_text(",".join(supertwist.LOG_COLUMNS) + "\n")
    summary = {"scenario": "never", "status": "not_flown", "complete": False,
               "failure": "no vehicle answered within 15 s", "duration": 20, "rows": 0, "crashed": False,
               "crash": None, "phases": [{"t0": 0, "t1": 20, "rms_ez": None, "rms_e": None, "max_abs_ez": None,
                                          "samples": 0}], "observer": {"faults": []}}
    (d / "summary.json").write_text(json.dumps(summary))
    fig = sp.figure_fig2(d)
    assert "no data: the flight did not fly (no vehicle answered within 15 s)" in _texts(fig)
    out = tmp_path / "figs"
    p = subprocess.run([PYTHON, "-W", "error::RuntimeWarning", "-W", "error::UserWarning", "-m", "supertwist.plot",
                        str(d), "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "Warning" not in p.stderr, p.stderr
    assert sorted(f.name for f in out.glob("*.png")) == ["never_fig2.png", "never_path.png"]


def test_titles_come_from_the_resolved_scenario_with_readable_units(short_additive, tmp_path):
    # An override the free-text description knows nothing about: a shorter flight and fault.
    r = supertwist.run(short_additive, duration=14, fault__end=13, phases=[[0, 5], [5, 10], [10, 14]])
    fig = sp.figure_fig2(r)
    title = fig._suptitle.get_text()
    assert title.startswith("short_additive: abrupt additive loss 1 m/s², 5-13 s; compensation on 0-10 s"), title
    assert "20 s test flight" not in title
    assert "starts without fault, compensation on from 0 s" in title
    for f in (fig, sp.figure_path(r), sp.figure_overview([r])):
        assert "m/s^2" not in _texts(f)
        assert "at 0 s:" not in _texts(f)


def test_overview_of_a_crashed_flight_says_not_flown(crashed_dir):
    fig = sp.figure_overview([crashed_dir])
    t = fig.axes[0].get_title()
    assert "not flown" in t and "CRASHED at" in t, t


def test_package_namespace_is_the_documented_api():
    public = {n for n in dir(supertwist) if not n.startswith("_")}
    for leaked in ("os", "json", "Any", "Union", "Mapping", "annotations"):
        assert leaked not in public, leaked
    assert public <= set(supertwist.__all__) | {"plot", "results", "campaign_plot", "observer_figure",
                                                  "replay_plot"}, public - set(supertwist.__all__)
    for name in supertwist.__all__:
        assert hasattr(supertwist, name), name


def test_unknown_paper_scenario_lists_the_valid_names():
    with pytest.raises(ValueError) as e:
        supertwist.paper_scenario("nosuch")
    msg = str(e.value)
    assert "'nosuch'" in msg
    for name in supertwist.paper_scenario_names():
        assert name in msg, msg

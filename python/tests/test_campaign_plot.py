"""Campaign figures (supertwist.campaign_plot): written for a sweep directory by `supertwist plot`,
the same bytes for the same runs.csv, and crashed, diverged and invalid runs counted and drawn
apart from the distributions, never dropped. On a small synthetic runs.csv and a real sweep."""

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

import supertwist.campaign_plot as cp
import supertwist.plot as sp

from conftest import png_size, run_cli

HEADER = ("run,seed,vehicle.mass,fault.type,valid,crashed,diverged,landed,max_abs_e,"
          "rms_ez_0_5,rms_e_0_5,max_abs_ez_0_5,rms_ez_5_10,rms_e_5_10,max_abs_ez_5_10,"
          "convergence_time,observer_rms_error_ratio,error")


def _row(i, mass, kind, valid=1, crashed=0, diverged=0, max_e=None, conv="1.5", err=""):
    if not valid:
        return f"{i},{100 + i},{mass},{kind},0,0,0,0,,,,,,,,,,{err}"
    max_e = 0.2 + 0.01 * i if max_e is None else max_e
    late = "" if crashed else f"{0.05 + 0.001 * i},{0.1},{0.12}"
    late = late or ",,"
    return (f"{i},{100 + i},{mass},{kind},1,{crashed},{diverged},0,{max_e},"
            f"{0.01 + 0.001 * i},0.1,0.03,{late},{conv},{'' if not conv else 0.1 + 0.01 * i},")


@pytest.fixture()
def synthetic(tmp_path) -> Path:
    """12 runs: run 3 crashed, run 7 diverged (max |e| 3.5 m), run 9 an invalid sample, run 5
    without observer convergence; vehicle.mass uniform, fault.type a choice."""
    d = tmp_path / "camp"
    d.mkdir()
    rows = []
    for i in range(12):
        mass = f"{0.72 + 0.013 * i:.4f}"
        kind = "additive" if i % 2 == 0 else "effectiveness"
        if i == 3:
            rows.append(_row(i, mass, kind, crashed=1, diverged=1, max_e=1.9, conv=""))
        elif i == 7:
            rows.append(_row(i, mass, kind, diverged=1, max_e=3.5))
        elif i == 9:
            rows.append(_row(i, mass, kind, valid=0, err='"c.yaml run 9:3:9: vehicle.mass: -0.1 out of range, (0, 100]"'))
        elif i == 5:
            rows.append(_row(i, mass, kind, conv=""))
        else:
            rows.append(_row(i, mass, kind))
    (d / "runs.csv").write_text(HEADER + "\n" + "\n".join(rows) + "\n")
    (d / "campaign.txt").write_text(textwrap.dedent("""\
        name: synth
        seed: 1
        parameters:
          vehicle.mass: uniform [0.72, 0.88]
          fault.type: choice [additive, effectiveness]
        base: |
          duration: 10
        """))
    return d


def _lines(fig):
    return [l for ax in fig.axes for l in ax.get_lines()]


def _legend_texts(fig):
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]


def test_reads_runs_csv_with_flags_and_missing_values(synthetic):
    runs = cp.load_campaign_runs(synthetic)
    assert runs.n == 12 and runs.name == "synth"
    assert list(runs.parameters) == ["vehicle.mass", "fault.type"]
    assert runs.kinds == {"vehicle.mass": "uniform", "fault.type": "choice"}
    assert runs.phases == [("0", "5"), ("5", "10")]
    assert runs.failure_counts() == {"crashed": 1, "diverged": 1, "invalid": 1}
    assert list(np.nonzero(runs.failed)[0]) == [3, 7, 9]
    assert math.isnan(runs.metrics["rms_ez_5_10"][3])  # the crashed run flew no second phase
    assert math.isnan(runs.metrics["convergence_time"][5]) and runs.ok[5]
    assert cp.scatter_parameters(runs) == ["vehicle.mass"]


def test_metrics_figure_counts_and_marks_the_failures(synthetic):
    runs = cp.load_campaign_runs(synthetic)
    fig = cp.figure_metrics(runs)
    assert "12 runs; 1 crashed, 1 diverged (max |e| > 2 m), 1 invalid" in fig._suptitle.get_text()
    legends = _legend_texts(fig)
    assert "3 runs failed, not in the curve (1 crashed, 1 diverged, 1 invalid)" in legends
    assert "1 n/a (not converged, or no fault)" in legends       # run 5, valid but not converged
    assert "9 runs with a value" in legends                      # max |e|: 12 - 3 failed
    ax_maxe = fig.axes[1]
    curve = [l for l in ax_maxe.get_lines() if l.get_label() == "9 runs with a value"][0]
    assert max(curve.get_ydata()) == pytest.approx(9 / 12)        # the curve stops below 1 by the failures
    marks = [l for l in ax_maxe.get_lines() if l.get_marker() == "x"][0]
    assert sorted(marks.get_xdata()) == [1.9, 3.5]               # the crashed and the diverged run's values
    # Convergence: 8 of 12 runs have a time (failed ones and run 5 do not).
    conv = [l for l in fig.axes[2].get_lines() if l.get_label().endswith("with a value")][0]
    assert max(conv.get_ydata()) == pytest.approx(8 / 12)


def test_parameters_figure_marks_failures_at_their_values(synthetic):
    runs = cp.load_campaign_runs(synthetic)
    fig = cp.figure_parameters(runs)
    assert fig is not None
    top = fig.axes[0]
    assert top.get_title() == "vehicle.mass"
    crashes = [l for l in top.get_lines() if l.get_marker() == "x"][0]
    assert sorted(crashes.get_xdata()) == pytest.approx([0.72 + 0.013 * 3, 0.72 + 0.013 * 7], abs=1e-4)
    invalid = [l for l in top.get_lines() if l.get_marker() == "^"][0]
    assert list(invalid.get_xdata()) == pytest.approx([0.72 + 0.013 * 9], abs=1e-4)
    legends = _legend_texts(fig)
    assert "1 crashed, 1 diverged (top edge)" in legends and "1 invalid sample (top edge)" in legends
    assert "fault.type = additive" in legends and "fault.type = effectiveness" in legends
    points = sum(len(l.get_xdata()) for l in top.get_lines() if l.get_marker() == "o")
    assert points == 9                                           # only the runs that did not fail


def test_files_are_written_and_reproducible(synthetic, tmp_path):
    a = cp.plot_campaign(synthetic)
    assert [Path(p).name for p in a] == ["campaign_metrics.png", "campaign_parameters.png"]
    assert all(Path(p).parent == synthetic / "figures" for p in a)
    assert png_size(a[0]) == (1800, 1200)
    b = sp.plot_directory(synthetic, tmp_path / "again")  # plot.py hands a sweep folder over
    for p, q in zip(a, b):
        assert Path(p).read_bytes() == Path(q).read_bytes(), Path(p).name


def test_without_campaign_txt_many_values_mean_sampled(synthetic):
    (synthetic / "campaign.txt").unlink()
    runs = cp.load_campaign_runs(synthetic)
    assert runs.kinds == {"vehicle.mass": "", "fault.type": ""}
    assert cp.scatter_parameters(runs) == ["vehicle.mass"]     # 12 distinct values > 8


def test_no_numeric_parameter_no_scatter(synthetic):
    text = (synthetic / "runs.csv").read_text().replace("vehicle.mass", "vehicle.name")
    lines = text.splitlines()
    lines = [lines[0]] + [",".join(r.split(",")[:2] + ["x"] + r.split(",")[3:]) for r in lines[1:]]
    (synthetic / "runs.csv").write_text("\n".join(lines) + "\n")
    (synthetic / "campaign.txt").unlink()
    assert cp.figure_parameters(synthetic) is None
    assert [Path(p).name for p in cp.plot_campaign(synthetic)] == ["campaign_metrics.png"]


def test_bad_runs_csv_names_the_file(tmp_path):
    d = tmp_path / "bad"
    d.mkdir()
    (d / "runs.csv").write_text("a,b,c\n1,2,3\n")
    with pytest.raises(ValueError, match="not a campaign's runs.csv"):
        cp.load_campaign_runs(d)


CAMPAIGN = """\
name: tiny
scenario: {duration: 8, fault: {type: additive, magnitude: 0.8, start: 2, end: 6},
           compensation: {off: 4}, phases: [[0, 2], [2, 4], [4, 6], [6, 8]]}
runs: 4
seed: 2
parameters:
  vehicle.mass: {uniform: [0.76, 0.84]}
  model.c_lift: {normal: [1.2, 0.1]}
"""


def test_cli_plot_of_a_real_sweep(cli, tmp_path):
    (tmp_path / "tiny.yaml").write_text(CAMPAIGN)
    out = tmp_path / "sweep"
    r = run_cli(cli, "sweep", str(tmp_path / "tiny.yaml"), "--out", str(out), "-q")
    assert r.returncode == 0, r.stderr
    r = run_cli(cli, "plot", str(out))
    assert r.returncode == 0, r.stderr
    pngs = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert pngs == ["campaign_metrics.png", "campaign_parameters.png"]
    assert png_size(out / "figures" / "campaign_parameters.png") == (1725, 1200)  # two parameter columns
    r = run_cli(cli, "plot", str(out), "--out", str(tmp_path / "figs2"))
    assert r.returncode == 0, r.stderr
    for name in pngs:
        assert (out / "figures" / name).read_bytes() == (tmp_path / "figs2" / name).read_bytes(), name
    runs = cp.load_campaign_runs(out)
    assert runs.n == 4 and runs.name == "tiny" and not runs.failed.any()
    assert cp.scatter_parameters(runs) == ["vehicle.mass", "model.c_lift"]


def test_cli_plot_of_an_unfinished_sweep_says_what_to_do(cli, tmp_path):
    (tmp_path / "tiny.yaml").write_text(CAMPAIGN)
    out = tmp_path / "half"
    r = run_cli(cli, "sweep", str(tmp_path / "tiny.yaml"), "--out", str(out), "-q", "--shard", "0/2")
    assert r.returncode == 0, r.stderr
    r = run_cli(cli, "plot", str(out))
    assert r.returncode == 2
    assert "a campaign not finished yet (2 runs in runs/, no runs.csv)" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not (out / "figures").exists()

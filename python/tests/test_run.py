"""supertwist.run() flies exactly what `supertwist run` flies: same summary to the last digit,
same log columns bit for bit, same resolved scenario."""

import json

import numpy as np
import pytest

import supertwist
from supertwist.results import LOG_COLUMNS, load_results, read_log_csv

from conftest import SHORT_EFFECTIVENESS, run_cli


def _without_timing(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "timing"}


@pytest.mark.parametrize("name", ["short_effectiveness", "short_additive"])
def test_python_run_equals_cli_summary_and_log(name, scenario_dir, cli_run_dirs):
    d = cli_run_dirs[name]
    r = supertwist.run(scenario_dir / f"{name}.yaml")
    cli_text = (d / "summary.json").read_text()
    assert _without_timing(r.summary) == json.loads(cli_text)
    assert "timing" in r.summary  # as the CLI writes by default
    assert r.summary_json(with_timing=False) == cli_text  # byte for byte
    log = read_log_csv(d / "log.csv")
    assert log.columns == LOG_COLUMNS == r.log.columns
    for col in LOG_COLUMNS:
        assert r.log[col].tobytes() == log[col].tobytes(), f"column {col} differs"
    assert r.log_csv() == (d / "log.csv").read_text()
    assert r.scenario_yaml == (d / "scenario.yaml").read_text()


def test_results_give_columns_as_numpy_arrays(short_effectiveness):
    r = supertwist.run(short_effectiveness)
    assert isinstance(r.t, np.ndarray) and r.t.dtype == np.float64
    assert len(r.t) == r.summary["rows"] == 4000  # 20 s at 200 Hz
    assert r.t[1] - r.t[0] == pytest.approx(0.005)
    np.testing.assert_array_equal(r.ez, r.log["ez"])
    np.testing.assert_allclose(r.log["ez"], r.log["z"] - r.log["zd"], atol=1e-12)
    assert set(r.log) == set(LOG_COLUMNS) and len(r.log) == 34
    assert r.scenario["fault"]["type"] == "effectiveness"
    assert r.scenario["compensation"] == {"on": 0, "off": 10}


def test_dict_scenario_equals_the_same_file(short_effectiveness):
    as_dict = {
        "name": "short_effectiveness",
        "description": "Abrupt effectiveness loss 10 %, 5-15 s; compensation on until 10 s (20 s test flight)",
        "duration": 20,
        "fault": {"type": "effectiveness", "shape": "abrupt", "magnitude": 0.10, "start": 5, "end": 15},
        "compensation": {"on": 0, "off": 10},
        "phases": np.array([[0, 5], [5, 10], [10, 15], [15, 20]]),
    }
    a = supertwist.run(as_dict)
    b = supertwist.run(short_effectiveness)
    assert _without_timing(a.summary) == _without_timing(b.summary)
    assert a.scenario_yaml == b.scenario_yaml


def test_overrides_equal_editing_the_file(cli, tmp_path, short_effectiveness):
    edited = tmp_path / "edited.yaml"
    edited.write_text(SHORT_EFFECTIVENESS.replace("magnitude: 0.10", "magnitude: 0.05").replace("seed", "seed"))
    out = tmp_path / "out"
    r = run_cli(cli, "run", str(edited), "--out", str(out), "--no-timing", "-q")
    assert r.returncode == 0, r.stderr
    via_keyword = supertwist.run(short_effectiveness, fault__magnitude=0.05)
    via_mapping = supertwist.run(short_effectiveness, fault={"magnitude": 0.05})
    expected = json.loads((out / "summary.json").read_text())
    assert _without_timing(via_keyword.summary) == expected
    assert _without_timing(via_mapping.summary) == expected
    assert via_keyword.scenario["fault"]["type"] == "effectiveness"  # the other fault keys are kept
    assert via_keyword.scenario["fault"]["magnitude"] == 0.05


def test_save_writes_the_cli_files(tmp_path, short_additive, cli_run_dirs):
    r = supertwist.run(short_additive)
    d = r.save(tmp_path / "saved", with_timing=False)
    for f in ("log.csv", "summary.json", "scenario.yaml"):
        assert (tmp_path / "saved" / f).read_bytes() == (cli_run_dirs["short_additive"] / f).read_bytes(), f
    back = load_results(d)
    assert back.summary == _without_timing(r.summary)
    np.testing.assert_array_equal(back.log.array, r.log.array)


def test_paper_scenarios_are_embedded():
    names = supertwist.paper_scenario_names()
    assert names[:4] == ["abrupt_additive", "gradual_additive", "abrupt_effectiveness", "gradual_effectiveness"]
    s = supertwist.paper_scenario("gradual_additive")
    assert s.duration == 60.0 and s.as_dict()["fault"]["shape"] == "gradual"


def test_scenario_to_yaml_keeps_types():
    text = supertwist.scenario_to_yaml({"name": "123", "compensation": {"off": "never"}, "phases": [[0, 1.5]]})
    assert text == 'name: "123"\ncompensation:\n  off: "never"\nphases:\n  - [0, 1.5]\n'
    s = supertwist.parse_scenario(text.replace("[0, 1.5]", "[0, 60]"), "<t>")
    assert s.name == "123"


def test_observer_design_is_a_scenario_override(short_additive):
    # The adaptive observer through the scenario, as `observer: {design: adaptive}` in a file:
    # over the fault with compensation on (5-10 s) it holds the altitude better than the paper's.
    paper = supertwist.run(short_additive)
    adaptive = supertwist.run(short_additive, observer={"design": "adaptive", "gain_max": 60})
    assert adaptive.scenario["observer"]["design"] == "adaptive"
    assert adaptive.scenario["observer"]["gain_max"] == 60
    assert "design" not in paper.scenario["observer"]
    assert adaptive.summary["phases"][1]["rms_ez"] < 0.5 * paper.summary["phases"][1]["rms_ez"]

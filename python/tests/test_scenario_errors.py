"""Bad scenarios raise supertwist.ScenarioError (a ValueError) with exactly the message the CLI
prints after 'supertwist: error: '."""

import pytest

import supertwist

from conftest import SHORT_ADDITIVE, run_cli

BAD = {
    "unknown_key": SHORT_ADDITIVE + "flux_capacitor: 1\n",
    "wrong_type": SHORT_ADDITIVE.replace("magnitude: 1.0", "magnitude: lots"),
    "out_of_range": SHORT_ADDITIVE.replace("duration: 20", "duration: -3"),
    "inconsistent_window": SHORT_ADDITIVE.replace("end: 15", "end: 25"),
    "not_yaml": "name: [unclosed\n",
    "bad_choice": SHORT_ADDITIVE.replace("type: additive", "type: gremlins"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scenario_raises_the_cli_message(case, cli, tmp_path):
    path = tmp_path / f"{case}.yaml"
    path.write_text(BAD[case])
    r = run_cli(cli, "run", str(path), "--out", str(tmp_path / "out"))
    assert r.returncode == 2
    with pytest.raises(supertwist.ScenarioError) as e:
        supertwist.load_scenario(path)
    assert isinstance(e.value, ValueError)
    assert r.stderr == f"supertwist: error: {e.value}\n"
    assert str(e.value).startswith(str(path) + ":")
    with pytest.raises(supertwist.ScenarioError) as e2:
        supertwist.run(path)
    assert str(e2.value) == str(e.value)
    assert not (tmp_path / "out" / "summary.json").exists()


def test_missing_file_message(cli, tmp_path):
    path = tmp_path / "nope.yaml"
    r = run_cli(cli, "run", str(path), "--out", str(tmp_path / "out"))
    with pytest.raises(supertwist.ScenarioError) as e:
        supertwist.load_scenario(path)
    assert r.returncode == 2 and r.stderr == f"supertwist: error: {e.value}\n"
    assert "cannot open" in str(e.value)


def test_bad_dict_and_bad_override_name_where():
    with pytest.raises(supertwist.ScenarioError, match=r"^<dict>:\d+:\d+: fault\.magnitude: "):
        supertwist.run({"fault": {"type": "additive", "magnitude": "abc"}})
    with pytest.raises(supertwist.ScenarioError, match=r"\(with overrides\):\d+:\d+: fault\.end: "):
        supertwist.run(supertwist.paper_scenario("abrupt_additive"), duration=20)
    with pytest.raises(TypeError):
        supertwist.run(supertwist.paper_scenario("abrupt_additive"), fault____magnitude=1)

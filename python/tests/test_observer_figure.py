"""supertwist.observer_figure: its settling-time and drop measures on signals with known answers,
and the shipped comparison flight end to end (the adaptive design measured against the paper's)."""

import os

import numpy as np
import pytest

import supertwist
import supertwist.observer_figure as of
from conftest import SOURCE_DIR

SCENARIO = str(SOURCE_DIR / "examples" / "adaptive_observer.yaml")


def test_settling_time_is_the_last_exit_from_the_band():
    t = np.round(np.arange(0.0, 10.0, 0.01), 10)
    err = np.where(t < 3.0, 1.0, 0.05)
    err[(t >= 4.0) & (t < 4.5)] = -0.2  # leaves the band again: settled only from 4.5 s
    assert of._settling_time(t, err, 0.1, 2.0, 2.0, 10.0) == pytest.approx(2.5)
    assert of._settling_time(t, err, 0.1, 2.0, 5.0, 10.0) == pytest.approx(3.0)  # in from the start
    err[-1] = 1.0
    assert of._settling_time(t, err, 0.1, 2.0, 2.0, 10.0) is None  # outside at the end: not settled


def test_trailing_mean_averages_the_window_behind_each_sample():
    t = np.round(np.arange(0.0, 1.0, 0.1), 10)
    x = np.arange(10.0)
    m = of._trailing_mean(t, x, 0.25)  # (t - 0.25, t]: the sample and the two before it
    assert m[0] == 0.0 and m[1] == 0.5
    np.testing.assert_allclose(m[2:], x[1:-1])


def test_the_shipped_flight_adaptive_against_paper(tmp_path):
    out = tmp_path / "cmp"
    assert of.main(["--scenario", SCENARIO, "--out", str(out)]) == 0
    for label, *_ in of.FLIGHTS:
        assert (out / label / "log.csv").is_file()
    assert os.path.getsize(out / "adaptive_observer.png") < 150_000
    runs = {label: supertwist.load_results(out / label) for label, *_ in of.FLIGHTS}
    m = {k: of.metrics(r) for k, r in runs.items()}
    paper, adaptive, pid = m["stc-sto_paper"], m["stc-sto_adaptive"], m["cascaded-pid"]
    assert paper["drop_onset"] == pytest.approx(0.537, abs=5e-4)
    assert adaptive["drop_onset"] == pytest.approx(0.035, abs=5e-4)
    assert adaptive["rms_ez"] < paper["rms_ez"] / 10
    assert adaptive["settle_onset"] < 1.0 < paper["settle_onset"] < 5.0
    assert adaptive["settle_removal"] < 1.0 < paper["settle_removal"] < 5.0
    assert pid["settle_onset"] is None and pid["settle_removal"] is None  # no observer
    assert (out / "metrics.md").read_text(encoding="utf-8") == of.metrics_table(runs)


def test_a_flight_without_a_fault_is_refused_and_nothing_written(tmp_path, capsys):
    out = tmp_path / "none"
    nominal = str(SOURCE_DIR / "scenarios" / "paper" / "nominal.yaml")
    assert of.main(["--scenario", nominal, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "has no fault" in err
    assert not out.exists()

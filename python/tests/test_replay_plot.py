"""supertwist.replay_plot: a `supertwist replay` directory of the shipped PX4 flight read back and
drawn (empty cells are NaN), told apart from a `run` directory, and a cut log.csv refused."""

import math

import pytest

import supertwist.plot as plot
import supertwist.replay_plot as rp
from conftest import SOURCE_DIR, run_cli

FLIGHT = str(SOURCE_DIR / "examples" / "logs" / "px4_sitl_hover.ulg")


@pytest.fixture(scope="module")
def replay_dir(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("replay") / "px4"
    r = run_cli(cli, "replay", FLIGHT, "--out", str(out), "--no-figures", "-q")
    assert r.returncode == 0, r.stderr
    return out


def test_reads_back_what_replay_wrote(replay_dir):
    summary, c = rp.load_replay(replay_dir)
    assert summary["kind"] == "replay"
    assert abs(summary["hover_thrust"]["estimate"] - summary["hover_thrust"]["px4"]) <= 0.01
    n = len(c["t"])
    assert n == summary["steps"]
    # PX4's estimate is valid only from about 22.5 s: before that the column is empty (NaN).
    before = c["t"] < 22.0
    assert before.any() and all(math.isnan(x) for x in c["hover_thrust_px4"][before])
    assert not math.isnan(c["hover_thrust_px4"][-1])
    # The near-hover steps are the window's.
    assert c["near_hover"].sum() * 0.005 == pytest.approx(summary["window"]["seconds"], abs=1e-9)


def test_draws_the_figure_and_plot_dispatches_to_it(replay_dir, tmp_path):
    written = plot.plot_directory(replay_dir, tmp_path)
    assert [p.endswith("replay.png") for p in written] == [True]
    with open(written[0], "rb") as f:
        head = f.read(24)
    assert (int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")) == (1500, 1200)


def test_is_not_a_run_directory(cli_run_dirs, replay_dir):
    assert rp.is_replay_directory(replay_dir)
    assert not any(rp.is_replay_directory(d) for d in cli_run_dirs.values())


def test_a_cut_log_is_refused(replay_dir, tmp_path):
    (tmp_path / "summary.json").write_text((replay_dir / "summary.json").read_text())
    lines = (replay_dir / "log.csv").read_text().splitlines()
    (tmp_path / "log.csv").write_text("\n".join(lines[:10] + [lines[10][:20]]) + "\n")
    with pytest.raises(ValueError, match=r"log.csv:11: 4 values"):
        rp.load_replay(tmp_path)

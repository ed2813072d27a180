"""Figures: produced with the expected pixel size, reproducible to the byte, drawn without the
compiled extension, and the CLI's `plot` / `paper` behaviour with and without matplotlib."""

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

import supertwist.plot as sp
from supertwist.results import _parse_resolved_yaml, load_results

from conftest import PYTHON, SOURCE_DIR, png_size, run_cli


@pytest.fixture(scope="module")
def figures(cli_run_dirs, tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("figures")
    written = {}
    for name, d in cli_run_dirs.items():
        for p in sp.plot_run(d, out):
            written[Path(p).name] = Path(p)
    return written


def test_figures_have_the_expected_pixel_size(figures):
    assert png_size(figures["short_additive_fig2.png"]) == (1500, 975)        # 2 panels, 150 dpi
    assert png_size(figures["short_effectiveness_fig2.png"]) == (1500, 1350)  # + the Δk panel
    assert png_size(figures["short_additive_path.png"]) == (1800, 750)
    assert png_size(figures["short_effectiveness_path.png"]) == (1800, 750)


def test_same_run_gives_the_same_png_bytes(figures, cli_run_dirs, tmp_path):
    again = [Path(p) for p in sp.plot_run(cli_run_dirs["short_effectiveness"], tmp_path)]
    for p in again:
        assert p.read_bytes() == figures[p.name].read_bytes(), p.name
    assert b"Software" not in again[0].read_bytes()[:4096]


def test_events_come_from_the_scenario(cli_run_dirs):
    r = load_results(cli_run_dirs["short_effectiveness"])
    assert sp.events(r) == [(5.0, "fault on"), (10.0, "comp. off"), (15.0, "fault off")]
    r.scenario = None  # without scenario.yaml: the log's flags give the same events
    assert [lab for _, lab in sp.events(r)] == ["fault on", "comp. off", "fault off"]


def test_fallback_yaml_reader_matches_yaml_cpp(cli_run_dirs):
    from supertwist import _supertwist
    text = (cli_run_dirs["short_effectiveness"] / "scenario.yaml").read_text()
    assert _parse_resolved_yaml(text) == _supertwist._yaml_to_py(text)


def test_plotting_works_without_the_compiled_extension(cli_run_dirs, tmp_path):
    pure = tmp_path / "pure"
    shutil.copytree(SOURCE_DIR / "python" / "supertwist", pure / "supertwist",
                    ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    env = dict(os.environ, PYTHONPATH=str(pure))
    probe = subprocess.run([PYTHON, "-c", "import supertwist; print(supertwist.HAVE_EXTENSION)"],
                           capture_output=True, text=True, env=env, cwd=tmp_path)
    assert probe.stdout.strip() == "False", probe.stderr
    out = tmp_path / "figs"
    r = subprocess.run([PYTHON, "-m", "supertwist.plot", str(cli_run_dirs["short_additive"]), "--out", str(out)],
                       capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert png_size(out / "short_additive_fig2.png") == (1500, 975)


def test_cli_plot_writes_into_dir_figures(cli, cli_run_dirs, figures, tmp_path):
    d = tmp_path / "run"
    shutil.copytree(cli_run_dirs["short_additive"], d)
    r = run_cli(cli, "plot", str(d))
    assert r.returncode == 0, r.stderr
    for name in ("short_additive_fig2.png", "short_additive_path.png"):
        assert (d / "figures" / name).read_bytes() == figures[name].read_bytes()


@pytest.fixture()
def no_matplotlib(tmp_path) -> dict:
    """An environment in which `import matplotlib` fails (a shadowing package on PYTHONPATH)."""
    fake = tmp_path / "fake" / "matplotlib"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("raise ImportError('matplotlib hidden by the test')\n")
    return {"PYTHONPATH": str(tmp_path / "fake")}


def test_cli_plot_without_matplotlib_exits_2(cli, cli_run_dirs, no_matplotlib):
    r = run_cli(cli, "plot", str(cli_run_dirs["short_additive"]), env=no_matplotlib)
    assert r.returncode == 2
    assert "matplotlib is not available" in r.stderr


def test_cli_plot_without_python_exits_2(cli, cli_run_dirs):
    r = run_cli(cli, "plot", str(cli_run_dirs["short_additive"]), env={"SUPERTWIST_PYTHON": "/nonexistent/python3"})
    assert r.returncode == 2
    assert "Python 3 was not found at /nonexistent/python3" in r.stderr


def test_cli_paper_without_matplotlib_still_writes_tables(cli, tmp_path, no_matplotlib):
    out = tmp_path / "paper"
    r = run_cli(cli, "paper", "--out", str(out), "--no-timing", "-q", env=no_matplotlib)
    assert r.returncode == 0, r.stderr
    assert "figures skipped: matplotlib is not available" in r.stderr
    assert (out / "table1.md").exists() and (out / "table1.csv").exists()
    report = (out / "report.md").read_text()
    assert "Figures were skipped" in report and "![" not in report


def test_cli_paper_writes_figures_and_report(cli, tmp_path):
    out = tmp_path / "paper"
    r = run_cli(cli, "paper", "--out", str(out), "--no-timing", "-q")
    assert r.returncode == 0, r.stderr
    pngs = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert len(pngs) == 9 and "paper_ez.png" in pngs
    assert png_size(out / "figures" / "paper_ez.png") == (1800, 1125)
    report = (out / "report.md").read_text()
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)
    assert sorted(Path(l).name for l in links) == pngs
    for link in links:
        assert (out / link).exists(), link
    for needle in ("Table I", "| Abrupt additive |", "Reproduction checks", "## Parameters", "0.825"):
        assert needle in report, needle


def test_cli_paper_no_figures(cli, tmp_path):
    out = tmp_path / "paper"
    r = run_cli(cli, "paper", "--out", str(out), "--no-timing", "-q", "--no-figures")
    assert r.returncode == 0, r.stderr
    assert not (out / "figures").exists()
    assert "--no-figures" in (out / "report.md").read_text()

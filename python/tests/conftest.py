"""Shared fixtures: the CLI binary, the source tree and short scenarios (20 s flights keep the
suite fast). Run by ctest (python.pytest) with PYTHONPATH=<build>/python and SUPERTWIST_CLI set;
by hand: PYTHONPATH=build/python SUPERTWIST_CLI=build/apps/supertwist /usr/bin/python3 -m pytest python/tests
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("SUPERTWIST_SOURCE_DIR", Path(__file__).resolve().parents[2]))

# The paper's abrupt effectiveness flight compressed to 20 s: fault 5-15 s, compensation off at 10 s.
SHORT_EFFECTIVENESS = """\
name: short_effectiveness
description: "Abrupt effectiveness loss 10 %, 5-15 s; compensation on until 10 s (20 s test flight)"
duration: 20
fault:
  type: effectiveness
  shape: abrupt
  magnitude: 0.10
  start: 5
  end: 15
compensation: {on: 0, off: 10}
phases: [[0, 5], [5, 10], [10, 15], [15, 20]]
"""

SHORT_ADDITIVE = """\
name: short_additive
description: "Abrupt additive loss 1.0 m/s^2, 5-15 s; compensation on until 10 s (20 s test flight)"
duration: 20
fault:
  type: additive
  shape: abrupt
  magnitude: 1.0
  start: 5
  end: 15
compensation: {on: 0, off: 10}
phases: [[0, 5], [5, 10], [10, 15], [15, 20]]
"""


@pytest.fixture(scope="session")
def cli() -> str:
    """Path of the `supertwist` executable (SUPERTWIST_CLI); tests that need it skip without."""
    path = os.environ.get("SUPERTWIST_CLI")
    if not path or not os.access(path, os.X_OK):
        pytest.skip("SUPERTWIST_CLI is not set to the supertwist executable")
    return path


def run_cli(cli: str, *args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    """Runs the CLI, capturing text output."""
    full_env = dict(os.environ)
    if env:
        full_env.update(env)
    return subprocess.run([cli, *args], capture_output=True, text=True, env=full_env, timeout=120)


@pytest.fixture(scope="session")
def scenario_dir(tmp_path_factory) -> Path:
    """A folder with the short scenario files."""
    d = tmp_path_factory.mktemp("scenarios")
    (d / "short_effectiveness.yaml").write_text(SHORT_EFFECTIVENESS)
    (d / "short_additive.yaml").write_text(SHORT_ADDITIVE)
    return d


@pytest.fixture(scope="session")
def short_effectiveness(scenario_dir) -> Path:
    return scenario_dir / "short_effectiveness.yaml"


@pytest.fixture(scope="session")
def short_additive(scenario_dir) -> Path:
    return scenario_dir / "short_additive.yaml"


@pytest.fixture(scope="session")
def cli_run_dirs(cli, short_effectiveness, short_additive, tmp_path_factory) -> dict:
    """`supertwist run --no-timing` of each short scenario: {name: results dir}."""
    out = {}
    for path in (short_effectiveness, short_additive):
        d = tmp_path_factory.mktemp("cli_" + path.stem)
        r = run_cli(cli, "run", str(path), "--out", str(d), "--no-timing", "--quiet")
        assert r.returncode == 0, r.stderr
        out[path.stem] = d
    return out


def png_size(path) -> tuple[int, int]:
    """(width, height) [px] from a PNG's IHDR chunk."""
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


PYTHON = sys.executable

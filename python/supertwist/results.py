"""Results of one simulated flight, in memory or read back from a results directory.

Pure Python (numpy only): this module, like :mod:`supertwist.plot`, works without the compiled
extension, on any directory written by ``supertwist run`` or ``supertwist paper``:

    DIR/log.csv        one row per controller step, SI units, paper frame (z up)
    DIR/summary.json   per-phase RMS errors, observer convergence, status, timing
    DIR/scenario.yaml  the fully resolved scenario
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping
from typing import Any, Iterator, Optional

import numpy as np

#: The log.csv columns, in order (docs/design.md contract). Units: t [s]; x, y, z, xd, yd, zd, ex, ey,
#: ez [m]; vx, vy, vz [m/s]; phi, theta, psi, phi_d, theta_d, psi_d [rad]; p, q, r, p_d, q_d, r_d
#: [rad/s]; f_th, f_loss, f_loss_hat [N]; throttle [0..1]; dk_hat [-]; e_v [N s];
#: fault_active, comp_active, alarm 0/1.
LOG_COLUMNS = (
    "t", "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "p", "q", "r", "xd", "yd", "zd",
    "ex", "ey", "ez", "f_th", "throttle", "f_loss", "f_loss_hat", "dk_hat", "e_v", "phi_d",
    "theta_d", "psi_d", "p_d", "q_d", "r_d", "fault_active", "comp_active", "alarm",
)


class Log(Mapping):
    """A flight log: one float64 numpy array per column, by name or attribute.

    ``log["ez"]`` and ``log.ez`` are the same array (length = number of rows); ``log.array`` is the
    whole (rows, columns) matrix; ``log.columns`` the names in file order.
    """

    def __init__(self, array: np.ndarray, columns: tuple[str, ...] | list[str]):
        """Wraps an (N, len(columns)) float64 array [units per column, see LOG_COLUMNS]."""
        array = np.asarray(array, dtype=np.float64)
        if array.ndim != 2 or array.shape[1] != len(columns):
            raise ValueError(f"log array of shape {array.shape} does not match {len(columns)} columns")
        self._array = array
        self._columns = tuple(columns)
        self._data = {c: np.ascontiguousarray(array[:, i]) for i, c in enumerate(self._columns)}

    @property
    def array(self) -> np.ndarray:
        """The whole log, shape (rows, columns), float64."""
        return self._array

    @property
    def columns(self) -> tuple[str, ...]:
        """Column names, in log.csv order."""
        return self._columns

    @property
    def rows(self) -> int:
        """Number of rows (logged controller steps)."""
        return self._array.shape[0]

    def __getitem__(self, name: str) -> np.ndarray:
        return self._data[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.__dict__["_data"][name]
        except KeyError:
            raise AttributeError(f"log has no column {name!r}") from None

    def __dir__(self):
        return list(super().__dir__()) + list(self._columns)

    def __repr__(self) -> str:
        return f"<supertwist.Log {self.rows} rows x {len(self._columns)} columns>"


class Results:
    """One flight: its log (numpy arrays), its summary (dict) and its resolved scenario.

    Attributes:
        log: :class:`Log`; every log.csv column as a numpy array (``r.log["ez"]``). Columns are also
            attributes of the results themselves: ``r.t`` [s], ``r.ez`` [m], ...
        summary: dict, equal to ``json.load(open("summary.json"))`` of the CLI for the same scenario
            (including the "timing" block, which is the only part that varies between runs).
        scenario_yaml: the fully resolved scenario as YAML text (scenario.yaml).
        scenario: the same as nested dicts (None when no YAML reader is available).
        name: the scenario's name.
        directory: the results directory it was read from (None for an in-memory run).
    """

    def __init__(self, log: Log, summary: dict, scenario_yaml: str, scenario: Optional[dict] = None,
                 directory: Optional[str] = None, run: Any = None, summary_text: Optional[str] = None):
        """Use :func:`supertwist.run` or :func:`load_results` rather than this constructor."""
        self.log = log
        self.summary = summary
        self.scenario_yaml = scenario_yaml
        self.scenario = scenario
        self.directory = directory
        self._run = run
        self._summary_text = summary_text

    @property
    def name(self) -> str:
        """The scenario's name."""
        return str(self.summary.get("scenario", ""))

    @property
    def crashed(self) -> bool:
        """Whether the vehicle crashed (summary.json status "crashed")."""
        return self.summary.get("status") == "crashed" or bool(self.summary.get("crashed", False))

    @property
    def crash(self) -> Optional[dict]:
        """summary.json's crash object, {"time" [s], "reason", "z" [m], "vz" [m/s]}, or None."""
        c = self.summary.get("crash")
        return c if isinstance(c, dict) else None

    def summary_json(self, with_timing: bool = True) -> str:
        """summary.json text, byte for byte as the CLI writes it (with_timing=False: as
        ``--no-timing``). For results read from a directory, the file's text (when with_timing
        matches what is in it)."""
        if self._run is not None:
            return self._run.summary_json(with_timing)
        has_timing = "timing" in self.summary
        if self._summary_text is not None and has_timing == with_timing:
            return self._summary_text
        raise ValueError("this summary.json was written %s timing" % ("with" if has_timing else "without"))

    def log_csv(self) -> str:
        """log.csv text, byte for byte as the CLI writes it (in-memory runs only)."""
        if self._run is None:
            raise ValueError("log_csv() needs an in-memory run; read DIR/log.csv instead")
        return self._run.log_csv()

    def save(self, directory: str | os.PathLike, with_timing: bool = True) -> str:
        """Writes DIR/log.csv, DIR/scenario.yaml and DIR/summary.json exactly as ``supertwist run``
        does (atomically; summary.json last). Returns the directory, for supertwist.plot."""
        if self._run is None:
            raise ValueError("save() needs an in-memory run (these results are already on disk)")
        directory = os.fspath(directory)
        self._run.write(directory, with_timing)
        return directory

    def __getattr__(self, name: str) -> np.ndarray:
        log = self.__dict__.get("log")
        if log is not None and name in log:
            return log[name]
        raise AttributeError(f"{type(self).__name__!s} has no attribute or log column {name!r}")

    def __repr__(self) -> str:
        where = f" in {self.directory}" if self.directory else ""
        return f"<supertwist.Results '{self.name}'{where}: {self.log.rows} rows>"


# ---- reading results directories --------------------------------------------------------------

def read_log_csv(path: str | os.PathLike) -> Log:
    """Reads a log.csv (header line + numbers) into a :class:`Log`, keeping every column."""
    with open(path, "r", encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        body = f.read()
    if not body.strip():  # a header alone (a flight that never flew): no rows, and no numpy warning
        return Log(np.zeros((0, len(header))), header)
    data = np.loadtxt(body.splitlines(), delimiter=",", dtype=np.float64, ndmin=2)
    return Log(data, header)


def parse_yaml(text: str) -> Optional[dict]:
    """Parses scenario YAML (YAML 1.2, as the C++ reads it) into dicts: with the compiled
    extension's yaml-cpp reader when available, else with a small reader for the resolved format
    that scenario.yaml always has. (Not PyYAML: YAML 1.1 reads the keys `on`/`off` of
    `compensation` as booleans.)"""
    try:
        from . import _supertwist  # type: ignore
        return _supertwist._yaml_to_py(text)
    except ImportError:
        return _parse_resolved_yaml(text)


_NUM = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _scalar(v: str) -> Any:
    v = v.strip()
    if v.startswith('"') and v.endswith('"'):
        return json.loads(v)
    if v in ("null", "~", ""):
        return None
    if v in ("true", "false"):
        return v == "true"
    if _NUM.match(v):
        return int(v) if re.match(r"^[-+]?\d+$", v) else float(v)
    if v.startswith("[") and v.endswith("]"):
        inner = v[1:-1].strip()
        return [_scalar(x) for x in inner.split(",")] if inner else []
    return v


def _parse_resolved_yaml(text: str) -> dict:
    """Reader for the resolved scenario format only: top-level keys, one level of 2-space nested
    'key: value' lines, flow lists of scalars, and block lists ('  - [t0, t1]')."""
    root: dict = {}
    section: Optional[str] = None
    for raw in text.splitlines():
        line = raw.split(" #", 1)[0].rstrip() if not raw.lstrip().startswith("#") else ""
        if not line.strip():
            continue
        indented = line.startswith(" ")
        body = line.strip()
        if indented and body.startswith("- ") and section is not None:
            if not isinstance(root.get(section), list):
                root[section] = []
            root[section].append(_scalar(body[2:]))
            continue
        key, _, value = body.partition(":")
        if indented and section is not None:
            if not isinstance(root.get(section), dict):
                root[section] = {}
            root[section][key.strip()] = _scalar(value)
        else:
            section = key.strip()
            root[section] = _scalar(value) if value.strip() else None
    return root


def load_results(directory: str | os.PathLike) -> Results:
    """Reads a results directory (from ``supertwist run``, ``Results.save`` or one scenario folder
    of ``supertwist paper``) into :class:`Results`. Needs log.csv and summary.json; scenario.yaml is
    optional."""
    directory = os.fspath(directory)
    log = read_log_csv(os.path.join(directory, "log.csv"))
    with open(os.path.join(directory, "summary.json"), "r", encoding="utf-8") as f:
        summary_text = f.read()
    summary = json.loads(summary_text)
    yaml_path = os.path.join(directory, "scenario.yaml")
    scenario_yaml = ""
    scenario = None
    if os.path.exists(yaml_path):
        with open(yaml_path, "r", encoding="utf-8") as f:
            scenario_yaml = f.read()
        scenario = parse_yaml(scenario_yaml)
    return Results(log, summary, scenario_yaml, scenario, directory=directory, summary_text=summary_text)

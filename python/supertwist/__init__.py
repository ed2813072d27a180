"""supertwist: thrust-loss fault-tolerant flight control for quadrotors, from Python.

The super-twisting observer (STO, eq. (7)-(8)) and position controller (STC, eq. (10)-(14)) of
"A Super-Twisting Observer Design for Thrust-Loss Fault Tolerant Control of Quadrotor Vehicles",
and the simulator/experiment runner of the ``supertwist`` command-line tool, through a pybind11
extension. Units are SI, frames the paper's (inertial z up).

Running flights::

    import supertwist, supertwist.plot
    r = supertwist.run("scenarios/paper/abrupt_additive.yaml", duration=30, fault__magnitude=0.5)
    r.log["ez"], r.t                 # numpy arrays, one per log.csv column
    r.summary["phases"][1]["rms_ez"] # the dict the CLI writes to summary.json
    supertwist.plot.plot_run(r.save("out/aa"))

Stepping the algorithms yourself: :class:`ThrustLossObserver`, :class:`PositionController`,
:class:`FaultTolerantController` (construct with keyword parameters, call ``update(...)``, read the
outputs as properties). :mod:`supertwist.plot` and :mod:`supertwist.results` are pure Python and
work on any results directory even where the compiled extension is not available.

Overrides (``run(scenario, **overrides)``, ``resolve_scenario``): each keyword is a top-level
scenario key; a double underscore descends one level (``fault__magnitude=0.5`` means
``fault: {magnitude: 0.5}``); a mapping value is merged key by key (``fault={"magnitude": 0.5}``
keeps the fault's other keys); any other value replaces the key. Overrides are merged into the
scenario's YAML before it is validated, so a bad override raises :class:`ScenarioError` too.
"""

from __future__ import annotations

# Standard-library names are imported privately: the package's namespace is its documented API
# (__all__ below, plus the submodules plot, results, campaign_plot and observer_figure).
import json as _json
import os as _os
from collections.abc import Mapping as _Mapping
from typing import Any as _Any, Union as _Union

from .results import LOG_COLUMNS, Log, Results, load_results, read_log_csv

del annotations  # the __future__ import's name; the future behaviour stays (it is a compile-time flag)

__all__ = [
    "run", "load_scenario", "parse_scenario", "resolve_scenario", "paper_scenario",
    "paper_scenario_names", "scenario_to_yaml", "Scenario", "ScenarioError", "OutputError",
    "ThrustLossObserver", "PositionController", "FaultTolerantController", "controller_for",
    "Results", "Log", "LOG_COLUMNS", "load_results", "read_log_csv", "HAVE_EXTENSION", "__version__",
]

try:
    from ._supertwist import (  # noqa: F401
        FaultTolerantController, OutputError, PositionController, Scenario, ScenarioError,
        ThrustLossObserver, __version__, paper_scenario, paper_scenario_names, parse_scenario,
    )
    from . import _supertwist as _ext
    #: Whether the compiled extension is importable (plotting and reading results work without).
    HAVE_EXTENSION = True
except ImportError as _error:  # plotting and results reading still work
    HAVE_EXTENSION = False
    _ext = None
    _EXTENSION_ERROR = _error
    __version__ = "unknown"

    class ScenarioError(ValueError):  # type: ignore[no-redef]
        """A bad scenario (the compiled extension is not available in this interpreter)."""

    class OutputError(OSError):  # type: ignore[no-redef]
        """Results could not be written (the compiled extension is not available)."""

    def _missing(*_args: _Any, **_kwargs: _Any) -> _Any:
        raise ImportError("supertwist: the compiled extension _supertwist is not available "
                          f"({_EXTENSION_ERROR}); build it (SUPERTWIST_BUILD_PYTHON=ON) for "
                          "/usr/bin/python3") from _EXTENSION_ERROR

    paper_scenario = paper_scenario_names = parse_scenario = _missing  # type: ignore
    Scenario = ThrustLossObserver = PositionController = FaultTolerantController = None  # type: ignore


_ScenarioLike = _Union[str, "_os.PathLike[str]", _Mapping, "Scenario"]


def _require_extension() -> None:
    if not HAVE_EXTENSION:
        _missing()


def load_scenario(path: _Union[str, "_os.PathLike[str]"]) -> "Scenario":
    """Reads and validates a scenario file exactly as ``supertwist run`` does.

    Args:
        path: YAML scenario file (see README "Writing a scenario").
    Returns:
        :class:`Scenario`, fully resolved: ``.yaml`` (the text the CLI writes to scenario.yaml),
        ``.as_dict()``, ``.name``, ``.duration`` [s], ``.source``.
    Raises:
        ScenarioError: (a ValueError) whose message is exactly the CLI's, e.g.
            ``"bad.yaml:7:14: fault.magnitude: must be in [0, 1] (got 2)"``.
    """
    _require_extension()
    return _ext.load_scenario(_os.fspath(path))


# ---- dicts -> YAML -------------------------------------------------------------------------------

def _yaml_key(k: _Any) -> str:
    k = str(k)
    return k if k.replace("_", "a").isalnum() and not k[0].isdigit() else _json.dumps(k)


def _is_scalar(v: _Any) -> bool:
    return not isinstance(v, (_Mapping, list, tuple)) and not hasattr(v, "tolist") or \
        (hasattr(v, "ndim") and getattr(v, "ndim") == 0)


def _yaml_scalar(v: _Any) -> str:
    if hasattr(v, "item") and getattr(v, "ndim", 1) == 0:
        v = v.item()  # numpy scalar
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if v != v:
            return ".nan"
        if v in (float("inf"), float("-inf")):
            return ".inf" if v > 0 else "-.inf"
        return repr(v)
    if isinstance(v, _os.PathLike):
        v = _os.fspath(v)
    return _json.dumps(str(v))  # a JSON string is a valid YAML double-quoted scalar


def _yaml_lines(obj: _Any, indent: int) -> list[str]:
    pad = " " * indent
    out: list[str] = []
    if isinstance(obj, _Mapping):
        for k, v in obj.items():
            if hasattr(v, "tolist") and getattr(v, "ndim", 0) > 0:
                v = v.tolist()
            if isinstance(v, _Mapping) and v:
                out.append(f"{pad}{_yaml_key(k)}:")
                out += _yaml_lines(v, indent + 2)
            elif isinstance(v, _Mapping):
                out.append(f"{pad}{_yaml_key(k)}: {{}}")
            elif isinstance(v, (list, tuple)):
                if all(_is_scalar(x) for x in v):
                    out.append(f"{pad}{_yaml_key(k)}: [" + ", ".join(_yaml_scalar(x) for x in v) + "]")
                else:
                    out.append(f"{pad}{_yaml_key(k)}:")
                    out += _yaml_list(v, indent + 2)
            else:
                out.append(f"{pad}{_yaml_key(k)}: {_yaml_scalar(v)}")
    return out


def _yaml_list(items: _Any, indent: int) -> list[str]:
    pad = " " * indent
    out: list[str] = []
    for x in items:
        if hasattr(x, "tolist") and getattr(x, "ndim", 0) > 0:
            x = x.tolist()
        if isinstance(x, _Mapping):
            sub = _yaml_lines(x, indent + 2)
            out.append(pad + "- " + sub[0].lstrip() if sub else pad + "- {}")
            out += sub[1:]
        elif isinstance(x, (list, tuple)):
            out.append(pad + "- [" + ", ".join(_yaml_scalar(y) for y in x) + "]")
        else:
            out.append(pad + "- " + _yaml_scalar(x))
    return out


def scenario_to_yaml(scenario: _Mapping) -> str:
    """A scenario given as nested dicts/lists/numbers (numpy arrays allowed) as block YAML text.

    Strings are written double-quoted, so they never change type; numbers in round-trip form.
    """
    if not isinstance(scenario, _Mapping):
        raise TypeError(f"a scenario must be a mapping, not {type(scenario).__name__}")
    return "\n".join(_yaml_lines(scenario, 0)) + "\n"


def _overrides_tree(overrides: _Mapping) -> dict:
    """``{"fault__magnitude": 0.5}`` -> ``{"fault": {"magnitude": 0.5}}`` (deep, merged)."""
    tree: dict = {}
    for key, value in overrides.items():
        path = key.split("__")
        if any(not p for p in path):
            raise TypeError(f"bad override keyword {key!r}: use KEY or KEY__SUBKEY")
        node = tree
        for p in path[:-1]:
            nxt = node.get(p)
            if not isinstance(nxt, dict):
                nxt = node[p] = {}
            node = nxt
        _merge_dict(node, {path[-1]: value})
    return tree


def _merge_dict(base: dict, over: _Mapping) -> dict:
    for k, v in over.items():
        if isinstance(v, _Mapping) and isinstance(base.get(k), _Mapping):
            base[k] = _merge_dict(dict(base[k]), v)
        else:
            base[k] = dict(v) if isinstance(v, _Mapping) else v
    return base


def resolve_scenario(scenario: _ScenarioLike, **overrides: _Any) -> "Scenario":
    """Turns a path, a dict or a :class:`Scenario`, plus overrides, into a validated Scenario.

    Args:
        scenario: a YAML file path (read exactly as the CLI reads it), a mapping (converted with
            :func:`scenario_to_yaml` and parsed with source name ``"<dict>"``), or a Scenario.
        **overrides: see the module docstring (``duration=20``, ``fault__magnitude=0.5``,
            ``sensors={"velocity_noise": 0}``).
    Raises:
        ScenarioError: with the C++ message. With overrides on a file the message's source is
            ``"PATH (with overrides)"`` and lines/columns refer to the merged YAML.
    """
    _require_extension()
    tree = _overrides_tree(overrides)
    if isinstance(scenario, Scenario):
        if not tree:
            return scenario
        return _ext.parse_scenario(_ext._merge_yaml(scenario.yaml, scenario_to_yaml(tree)),
                                   f"{scenario.source} (with overrides)")
    if isinstance(scenario, _Mapping):
        merged = _merge_dict(_json.loads(_json.dumps(scenario, default=_json_default)), tree)
        return _ext.parse_scenario(scenario_to_yaml(merged), "<dict>")
    if isinstance(scenario, (str, _os.PathLike)):
        path = _os.fspath(scenario)
        base = _ext.load_scenario(path)  # the CLI's checks and messages for the file itself
        if not tree:
            return base
        with open(path, "r", encoding="utf-8") as f:
            text = f.read()
        return _ext.parse_scenario(_ext._merge_yaml(text, scenario_to_yaml(tree)), f"{path} (with overrides)")
    raise TypeError(f"scenario must be a path, a mapping or a Scenario, not {type(scenario).__name__}")


def _json_default(v: _Any) -> _Any:
    if hasattr(v, "tolist"):
        return v.tolist()
    if isinstance(v, _os.PathLike):
        return _os.fspath(v)
    raise TypeError(f"cannot put {type(v).__name__} into a scenario")


def run(scenario: _ScenarioLike, **overrides: _Any) -> Results:
    """Flies one scenario in the simulator, as ``supertwist run`` does, and returns its results.

    Args:
        scenario: a YAML path, a dict, or a :class:`Scenario` (see :func:`resolve_scenario`).
        **overrides: scenario keys to change, ``duration=20``, ``fault__magnitude=0.5`` (module
            docstring).
    Returns:
        :class:`Results`: ``r.log[col]`` / ``r.<col>`` numpy arrays for every log.csv column (SI
        units), ``r.summary`` the dict of summary.json (equal to the CLI's for the same scenario;
        only its "timing" block differs between runs), ``r.scenario_yaml`` the resolved scenario,
        ``r.save(dir)`` to write the CLI's three files.
    Raises:
        ScenarioError: for a bad scenario or override, with the C++ message.
    """
    s = resolve_scenario(scenario, **overrides)
    r = _ext._run(s)
    log = Log(r.log, LOG_COLUMNS)
    summary_text = r.summary_json(True)
    return Results(log, _json.loads(summary_text), s.yaml, s.as_dict(), run=r)


def controller_for(scenario: _ScenarioLike, **overrides: _Any) -> "FaultTolerantController":
    """The :class:`FaultTolerantController` a scenario flies with (its model, observer,
    controller and thrust parameters), for driving your own simulator or logs with them."""
    s = resolve_scenario(scenario, **overrides)
    return FaultTolerantController._from_scenario_text(s.yaml, s.source)

"""Figures like the paper's, from any results directory (pure Python: numpy + matplotlib).

Works without the compiled extension and without a display (figures are drawn on
matplotlib's Agg canvas, never through pyplot, so importing this module changes no global
backend and it is safe in a notebook). Per scenario:

* ``NAME_fig2.png`` -- the layout of the paper's Fig. 2: tracking errors e_x, e_y, e_z [m];
  the estimated thrust loss f̂_loss over the true f_loss [N]; for effectiveness faults the
  estimated Δk̂ = f̂_loss / f_th over the true Δk = f_loss / f_th [%]. The fault window is shaded,
  every event (fault on/off, compensation on/off, from the scenario) is a dashed line labelled
  above the plots;
* ``NAME_path.png`` -- the flown path over the desired one: top view (x, y) coloured by phase, and
  altitude z over z_d against time;

and for a ``supertwist paper`` directory ``paper_ez.png``: the four flights' e_z side by side, like
Fig. 2 (a)-(d), with each phase's RMS e_z (Table I) in the panel title.

The same results always give the same PNG bytes (no dates, no software tag, fixed hash salt).

From a notebook::

    import supertwist.plot as sp
    fig = sp.figure_fig2("out/paper/abrupt_additive")   # a matplotlib Figure
    sp.plot_directory("out/paper")                       # writes out/paper/figures/*.png

From a shell: ``/usr/bin/python3 -m supertwist.plot DIR [--out FIGDIR] [--dpi N]`` (what
``supertwist plot DIR`` runs).
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import sys
from typing import Any, Iterable, Optional, Sequence, Union

import numpy as np

from .results import Results, load_results

__all__ = [
    "figure_fig2", "figure_path", "figure_overview", "save_figure", "plot_run", "plot_paper",
    "plot_directory", "events", "crash", "main", "DPI",
]

#: Default resolution of the PNG files [dots per inch].
DPI = 150
#: Figure sizes [in]: Fig. 2 layout width, height per panel and fixed extra height.
FIG2_WIDTH_IN, FIG2_PANEL_IN, FIG2_EXTRA_IN = 10.0, 2.5, 1.5
PATH_SIZE_IN = (12.0, 5.0)
OVERVIEW_SIZE_IN = (12.0, 7.5)

#: Exit status of ``main`` when matplotlib cannot be imported (``supertwist`` tells it apart).
EXIT_NO_MATPLOTLIB = 3

_STYLE = {
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.0,
    "svg.hashsalt": "supertwist",  # fixed ids in SVG output: the same figure gives the same file
    "path.simplify": True,
    "agg.path.chunksize": 20000,
}

_PAPER_LABELS = {
    "abrupt_additive": "(a) Abrupt additive",
    "gradual_additive": "(b) Gradual additive",
    "abrupt_effectiveness": "(c) Abrupt effectiveness",
    "gradual_effectiveness": "(d) Gradual effectiveness",
}

ResultsLike = Union[str, "os.PathLike[str]", Results]


def _mpl():
    """Imports matplotlib's object-oriented API (raises ImportError with a clear message)."""
    try:
        import matplotlib
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as e:  # pragma: no cover - exercised through main() on machines without it
        raise ImportError(f"matplotlib is not available for {sys.executable} ({e}); on Debian: "
                          "apt-get install python3-matplotlib") from e
    return matplotlib, Figure, FigureCanvasAgg


def _results(source: ResultsLike) -> Results:
    return source if isinstance(source, Results) else load_results(source)


def _new_figure(size_in: tuple[float, float]):
    matplotlib, Figure, FigureCanvasAgg = _mpl()
    with matplotlib.rc_context(_STYLE):
        fig = Figure(figsize=size_in, layout="constrained")
        FigureCanvasAgg(fig)
    return fig


# ---- events and phases ---------------------------------------------------------------------------

def _fault_section(r: Results) -> dict:
    sc = r.scenario or {}
    f = sc.get("fault") or {}
    return f if isinstance(f, dict) else {}


def fault_type(r: ResultsLike) -> str:
    """'additive', 'effectiveness' or 'none' (from the scenario; from the log if it is missing)."""
    r = _results(r)
    t = _fault_section(r).get("type")
    if t:
        return str(t)
    if r.scenario is None and np.any(r.log["f_loss"] != 0):
        return "additive"
    return "none"


def events(r: ResultsLike) -> list[tuple[float, str]]:
    """The flight's events as (time [s], label), sorted: the fault window and per-motor faults
    (``fault on`` / ``fault off``) and the compensation switches (``comp. on`` / ``comp. off``),
    read from the scenario; where scenario.yaml is missing, from the log's fault_active and
    comp_active columns. Events at or before the first sample are the initial state, not listed."""
    r = _results(r)
    t = r.log["t"]
    t0, t1 = (float(t[0]), float(t[-1])) if len(t) else (0.0, 0.0)
    out: list[tuple[float, str]] = []
    sc = r.scenario
    if sc:
        f = _fault_section(r)
        if f.get("type", "none") != "none" and f.get("magnitude", 0) not in (0, 0.0):
            out += [(float(f["start"]), "fault on"), (float(f["end"]), "fault off")]
        for mf in sc.get("motor_faults") or []:
            m = mf.get("motor", "?")
            out += [(float(mf["start"]), f"motor {m} fault on"), (float(mf["end"]), f"motor {m} fault off")]
        c = sc.get("compensation") or {}
        if isinstance(c.get("on"), (int, float)):
            out.append((float(c["on"]), "comp. on"))
        if isinstance(c.get("off"), (int, float)):
            out.append((float(c["off"]), "comp. off"))
    else:
        for col, on, off in (("fault_active", "fault on", "fault off"), ("comp_active", "comp. on", "comp. off")):
            v = r.log[col]
            for i in np.nonzero(np.diff(v) != 0)[0]:
                out.append((float(t[i + 1]), on if v[i + 1] > 0.5 else off))
    keep = [(te, lab) for te, lab in out if t0 < te <= t1 + 1e-9]
    return sorted(keep, key=lambda e: (e[0], e[1]))


def _grouped_events(evs: Sequence[tuple[float, str]]) -> list[tuple[float, str]]:
    groups: list[tuple[float, list[str]]] = []
    for te, lab in evs:
        if groups and abs(groups[-1][0] - te) < 1e-9:
            groups[-1][1].append(lab)
        else:
            groups.append((te, [lab]))
    return [(te, ", ".join(labs)) for te, labs in groups]


def _initial_state(r: Results) -> str:
    """How the flight starts, e.g. "starts without fault, compensation on from 0 s"."""
    v = r.log
    if not v.rows:
        return ""
    fault = "with the fault on" if v["fault_active"][0] > 0.5 else "without fault"
    comp = "on" if v["comp_active"][0] > 0.5 else "off"
    return f"starts {fault}, compensation {comp} from {v['t'][0]:g} s"


def crash(r: ResultsLike) -> Optional[tuple[float, str]]:
    """(time [s], reason) of a crashed flight, from summary.json's ``crash`` object; None if the
    flight did not crash."""
    r = _results(r)
    c = r.summary.get("crash")
    if isinstance(c, dict) and isinstance(c.get("time"), (int, float)):
        return float(c["time"]), str(c.get("reason") or "crashed")
    return None


def _crash_text(r: Results) -> str:
    c = crash(r)
    if c is None:
        return ""
    info = r.summary.get("crash") or {}
    where = ""
    if isinstance(info.get("z"), (int, float)) and isinstance(info.get("vz"), (int, float)):
        where = f" (z = {info['z']:.3f} m, $v_z$ = {info['vz']:.2f} m/s)"
    return f"CRASHED at {c[0]:.2f} s: {c[1]}{where}"


def _mark_crash(axes: Sequence[Any], r: Results, label: bool = True) -> None:
    """A red line at the crash time on every axis, labelled on the first."""
    c = crash(r)
    if c is None:
        return
    for k, ax in enumerate(axes):
        ax.axvline(c[0], color="red", lw=1.6, zorder=4, label=f"crash ({c[0]:.2f} s)" if (label and k == 0) else None)


def _number(v: Any, unit: str = "") -> str:
    return f"{v:g}{unit}" if isinstance(v, (int, float)) else "?"


def _fault_text(r: Results) -> str:
    """The fault as flown, from the resolved scenario (not its free-text description): e.g.
    "abrupt additive loss 1 m/s², 15-45 s" or "gradual effectiveness loss 10 %, 15-45 s"."""
    sc = r.scenario or {}
    parts: list[str] = []
    f = _fault_section(r)
    kind = f.get("type", "none")
    mag = f.get("magnitude", 0)
    if kind not in (None, "none") and mag not in (0, 0.0):
        shape = f.get("shape", "")
        size = (f"{100.0 * mag:g} %" if kind == "effectiveness" and isinstance(mag, (int, float))
                else _number(mag, " m/s²"))
        ramp = f" (ramps over {f['ramp']:g} s)" if shape == "gradual" and isinstance(f.get("ramp"), (int, float)) else ""
        parts.append(f"{shape + ' ' if shape else ''}{kind} loss {size}{ramp}, "
                     f"{_number(f.get('start'))}-{_number(f.get('end'))} s")
    for mf in sc.get("motor_faults") or []:
        if not isinstance(mf, dict):
            continue
        dk = mf.get("dk")
        size = f"{100.0 * dk:g} %" if isinstance(dk, (int, float)) else "?"
        parts.append(f"motor {mf.get('motor', '?')} loses {size}, {_number(mf.get('start'))}-{_number(mf.get('end'))} s")
    if not parts:
        return "no fault"
    text = "; ".join(parts)
    c = sc.get("compensation") or {}
    on, off = c.get("on"), c.get("off")
    if isinstance(on, (int, float)):
        text += (f"; compensation on {on:g}-{off:g} s" if isinstance(off, (int, float))
                 else f"; compensation on from {on:g} s")
    return text


def _no_data_reason(r: Results) -> str:
    """Why a results directory has no log rows: summary.json's failure, else the last failsafe
    of a `fly` flight, else its final phase."""
    s = r.summary
    if s.get("failure"):
        return str(s["failure"])
    fly = s.get("fly") or {}
    for fs in reversed(fly.get("failsafes") or []):
        if isinstance(fs, dict) and fs.get("text"):
            return str(fs["text"])
    if fly.get("final_phase"):
        return f"it ended in phase {fly['final_phase']}"
    return "log.csv has no rows"


def _no_data_figure(r: Results, size_in: tuple[float, float], what: str):
    """A figure saying that there is nothing to draw, and why."""
    matplotlib, _, _ = _mpl()
    with matplotlib.rc_context(_STYLE):
        fig = _new_figure(size_in)
        ax = fig.add_subplot(1, 1, 1)
        ax.set_axis_off()
        ax.text(0.5, 0.5, f"no data: the flight did not fly ({_no_data_reason(r)})", ha="center", va="center",
                fontsize=12, wrap=True, transform=ax.transAxes)
        fig.suptitle(f"{r.name or 'flight'}: {what}", fontsize=11)
    return fig


def _fault_windows(r: Results) -> list[tuple[float, float]]:
    """Spans where the log's fault_active is 1 [s]."""
    t, a = r.log["t"], r.log["fault_active"] > 0.5
    spans: list[tuple[float, float]] = []
    i, n = 0, len(t)
    while i < n:
        if a[i]:
            j = i
            while j + 1 < n and a[j + 1]:
                j += 1
            spans.append((float(t[i]), float(t[j])))
            i = j + 1
        else:
            i += 1
    return spans


def _mark_events(axes: Sequence[Any], r: Results, label_axis: Any, shade_label: bool = True) -> None:
    """Dashed lines at every event on all axes, the fault window shaded, event labels above
    `label_axis` (staggered on two rows where they would collide)."""
    evs = _grouped_events(events(r))
    for ax in axes:
        for k, (a, b) in enumerate(_fault_windows(r)):
            ax.axvspan(a, b, color="tab:red", alpha=0.07, lw=0,
                       label="fault active" if (shade_label and k == 0 and ax is axes[0]) else None)
        for te, _ in evs:
            ax.axvline(te, color="0.35", ls="--", lw=0.8, zorder=1)
    t = r.log["t"]
    span = float(t[-1] - t[0]) if len(t) > 1 else 1.0
    last_x, row = -np.inf, 0
    for te, lab in evs:
        row = (1 - row) if (te - last_x) < 0.12 * span else 0
        last_x = te
        label_axis.annotate(f"{lab} ({te:g} s)", xy=(te, 1.0), xycoords=("data", "axes fraction"),
                            xytext=(0, 3 + 12 * row), textcoords="offset points", ha="center", va="bottom",
                            fontsize=9, color="0.15")


def _phase_colors(n: int) -> list:
    matplotlib, _, _ = _mpl()
    cmap = matplotlib.colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.0, 0.85, max(n, 1))]


def _t_range(r: Results) -> tuple[float, float]:
    """Time axis limits [s]: the first sample to the flight's duration (so the last tick shows)."""
    t = r.log["t"]
    if not len(t):
        return 0.0, 1.0
    end = r.summary.get("duration")
    return float(t[0]), float(end) if isinstance(end, (int, float)) and end >= t[-1] else float(t[-1])


def _landing_text(r: Results) -> str:
    """"LANDED at t s, touching down at v m/s" for a flight that came down gently before its end."""
    info = r.summary.get("landing")
    if not isinstance(info, dict) or not isinstance(info.get("time"), (int, float)):
        return ""
    return f"LANDED at {info['time']:.2f} s, touching down at {info.get('speed', float('nan')):.2f} m/s"


def _title(r: Results) -> str:
    """"NAME: <the fault as flown>" with "CRASHED at t s: reason" when it crashed (or "LANDED at t
    s" when it landed before its end), built from the resolved scenario and the summary, so that
    overrides (a shorter flight, another magnitude) show."""
    title = f"{r.name}: {_fault_text(r)}" if r.scenario else r.name
    c = _crash_text(r) or _landing_text(r)
    return f"{title}\n{c}" if c else title


# ---- figures --------------------------------------------------------------------------------------

def figure_fig2(source: ResultsLike):
    """The paper's Fig. 2 layout for one flight (a matplotlib Figure).

    Panels, sharing the time axis t [s]: tracking errors e_x, e_y, e_z [m]; f̂_loss over the true
    f_loss [N]; for effectiveness faults Δk̂ = f̂_loss / f_th over the true Δk = f_loss / f_th [%].
    Events (fault on/off, compensation on/off) are dashed lines labelled above the first panel;
    the fault window is shaded.
    """
    matplotlib, _, _ = _mpl()
    r = _results(source)
    eff = fault_type(r) == "effectiveness"
    n = 3 if eff else 2
    if not r.log.rows:
        return _no_data_figure(r, (FIG2_WIDTH_IN, FIG2_EXTRA_IN + FIG2_PANEL_IN * n), "tracking errors and thrust loss")
    with matplotlib.rc_context(_STYLE):
        fig = _new_figure((FIG2_WIDTH_IN, FIG2_EXTRA_IN + FIG2_PANEL_IN * n))
        axes = fig.subplots(n, 1, sharex=True)
        L, t = r.log, r.log["t"]
        ax = axes[0]
        for col, lab, c in (("ex", "$e_x$", "tab:blue"), ("ey", "$e_y$", "tab:orange"), ("ez", "$e_z$", "tab:green")):
            ax.plot(t, L[col], color=c, lw=0.9, label=lab)
        ax.set_ylabel("tracking error [m]")
        ax = axes[1]
        ax.plot(t, L["f_loss_hat"], color="tab:purple", lw=0.7, label=r"$\hat f_{loss}$ (STO)")
        ax.plot(t, L["f_loss"], color="black", lw=1.4, ls="-", label=r"$f_{loss}$ (true)")
        ax.set_ylabel("thrust loss [N]")
        if eff:
            ax = axes[2]
            f_th = L["f_th"]
            ok = np.abs(f_th) > 1e-6
            dk_true = np.where(ok, L["f_loss"] / np.where(ok, f_th, 1.0), 0.0)
            ax.plot(t, 100.0 * L["dk_hat"], color="tab:purple", lw=0.7, label=r"$\hat{\Delta k}$ (STO)")
            ax.plot(t, 100.0 * dk_true, color="black", lw=1.4, label=r"$\Delta k$ (true)")
            ax.set_ylabel("effectiveness loss [%]")
            # Δk̂ of a noisy estimate over a small f_th can spike; keep the axis on the signal.
            lo, hi = np.percentile(100.0 * L["dk_hat"], [0.2, 99.8]) if len(t) else (0.0, 1.0)
            lo, hi = min(lo, 100.0 * dk_true.min(initial=0.0)), max(hi, 100.0 * dk_true.max(initial=0.0))
            pad = 0.1 * max(hi - lo, 1.0)
            ax.set_ylim(lo - pad, hi + pad)
        _mark_events(list(axes), r, axes[0])
        _mark_crash(list(axes), r)
        for ax in axes:
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False)
        axes[-1].set_xlabel("time t [s]")
        axes[-1].set_xlim(*_t_range(r))
        fig.suptitle(f"{_title(r)}\n{_initial_state(r)}", fontsize=11, color="red" if crash(r) else "black")
    return fig


def figure_path(source: ResultsLike):
    """The flown path over the desired one: top view x-y [m] (flown path coloured by reporting
    phase, desired dashed) and altitude z, z_d [m] against time [s] with the events marked."""
    matplotlib, _, _ = _mpl()
    r = _results(source)
    if not r.log.rows:
        return _no_data_figure(r, PATH_SIZE_IN, "flown path")
    L, t = r.log, r.log["t"]
    phases = r.summary.get("phases") or [{"t0": float(t[0]) if len(t) else 0.0, "t1": np.inf}]
    with matplotlib.rc_context(_STYLE):
        fig = _new_figure(PATH_SIZE_IN)
        gs = fig.add_gridspec(1, 2, width_ratios=[1.0, 1.6])
        ax = fig.add_subplot(gs[0, 0])
        ax.plot(L["xd"], L["yd"], color="black", ls="--", lw=1.2, label="desired", zorder=3)
        for k, (ph, c) in enumerate(zip(phases, _phase_colors(len(phases)))):
            m = (t >= ph["t0"]) & (t < ph["t1"]) if k < len(phases) - 1 else (t >= ph["t0"]) & (t <= ph["t1"])
            if np.any(m):
                ax.plot(L["x"][m], L["y"][m], color=c, lw=0.9, label=f"flown {ph['t0']:g}-{ph['t1']:g} s")
        c = crash(r)
        if c is not None:  # where it came down
            ax.plot([L["x"][-1]], [L["y"][-1]], marker="X", color="red", ms=10, ls="none", zorder=5,
                    label=f"crash ({c[0]:.2f} s)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title("top view")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, frameon=False)
        az = fig.add_subplot(gs[0, 1])
        az.plot(t, L["zd"], color="black", ls="--", lw=1.2, label="$z_d$ (desired)", zorder=3)
        az.plot(t, L["z"], color="tab:green", lw=1.0, label="$z$ (flown)")
        _mark_events([az], r, az)
        _mark_crash([az], r)
        az.axhline(0.0, color="0.3", lw=1.0, zorder=1)  # the ground, z = 0
        az.set_xlabel("time t [s]")
        az.set_ylabel("altitude [m]")
        az.set_xlim(*_t_range(r))
        az.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=4, frameon=False)
        fig.suptitle(f"{_title(r)}\nflown path (ground: z = 0)", fontsize=11, color="red" if crash(r) else "black")
    return fig


def figure_overview(sources: Iterable[ResultsLike], labels: Optional[Sequence[str]] = None):
    """e_z [m] of several flights (the paper's four) on a 2-column grid with a shared e_z axis,
    like Fig. 2 (a)-(d); each panel's title gives the RMS e_z per phase (Table I's figures)."""
    matplotlib, _, _ = _mpl()
    rs = [_results(s) for s in sources]
    if not rs:
        raise ValueError("figure_overview needs at least one flight")
    cols = 2 if len(rs) > 1 else 1
    rows = (len(rs) + cols - 1) // cols
    with matplotlib.rc_context(_STYLE):
        fig = _new_figure(OVERVIEW_SIZE_IN)
        axes = np.atleast_1d(fig.subplots(rows, cols, sharex=True, sharey=True, squeeze=False)).ravel()
        for k, r in enumerate(rs):
            ax = axes[k]
            ax.plot(r.log["t"], r.log["ez"], color="tab:green", lw=0.9)
            ax.set_xlim(*_t_range(r))
            for te, _ in _grouped_events(events(r)):
                ax.axvline(te, color="0.35", ls="--", lw=0.8)
            for a, b in _fault_windows(r):
                ax.axvspan(a, b, color="tab:red", alpha=0.07, lw=0)
            _mark_crash([ax], r, label=False)
            label = labels[k] if labels else _PAPER_LABELS.get(r.name, r.name)
            rms = " / ".join(f"{p['rms_ez']:.3f}" if isinstance(p.get("rms_ez"), (int, float)) else "not flown"
                             for p in r.summary.get("phases", []))
            c = crash(r)
            crashed = f"\nCRASHED at {c[0]:.2f} s: {c[1]}" if c else ""
            ax.set_title(f"{label}\nRMS $e_z$ per phase: {rms} m{crashed}", fontsize=10,
                         color="red" if c else "black")
            if k % cols == 0:
                ax.set_ylabel("$e_z$ [m]")
            if k >= len(rs) - cols:
                ax.set_xlabel("time t [s]")
                ax.tick_params(labelbottom=True)
        for ax in axes[len(rs):]:
            ax.set_visible(False)
        evs = _grouped_events(events(rs[0]))
        where = ", ".join(f"{lab} at {te:g} s" for te, lab in evs)
        fig.suptitle("Altitude tracking error $e_z$ (shaded: fault active; dashed: " + (where or "events") + ")",
                     fontsize=11)
    return fig


_CONTROLLER_STYLE = {
    "stc-sto": ("tab:green", "-", "stc-sto (paper: STO + STC)"),
    "stc-only": ("tab:red", "--", "stc-only (no compensation)"),
    "cascaded-pid": ("tab:blue", "-.", "cascaded-pid (PX4)"),
    "inertial-sto": ("tab:purple", ":", "inertial-sto (Remark 2)"),
}


def figure_compare(scenario_dir: Union[str, "os.PathLike[str]"]):
    """One scenario of a ``supertwist compare`` directory (DIR/<scenario>/<controller>/): the
    altitude error e_z [m] and the 3-D error |e| [m] of every controller over time, with the fault
    and compensation events marked, so the comparison table can be seen."""
    matplotlib, _, _ = _mpl()
    scenario_dir = os.fspath(scenario_dir)
    kinds = [k for k in _CONTROLLER_STYLE if os.path.exists(os.path.join(scenario_dir, k, "summary.json"))]
    if not kinds:
        raise FileNotFoundError(f"{scenario_dir}: no controller results (expected <controller>/summary.json)")
    no_log = [k for k in kinds if not os.path.exists(os.path.join(scenario_dir, k, "log.csv"))]
    if no_log:
        raise FileNotFoundError(f"{scenario_dir}: no log.csv for {', '.join(no_log)} (written with `compare --no-logs`?); "
                                "the figures are drawn from the logs")
    rs = {k: load_results(os.path.join(scenario_dir, k)) for k in kinds}
    first = rs[kinds[0]]
    with matplotlib.rc_context(_STYLE):
        fig = _new_figure(OVERVIEW_SIZE_IN)
        az, ae = fig.subplots(2, 1, sharex=True)
        for k in kinds:
            color, ls, label = _CONTROLLER_STYLE[k]
            L = rs[k].log
            az.plot(L["t"], L["ez"], color=color, ls=ls, lw=1.0, label=label)
            ae.plot(L["t"], np.sqrt(L["ex"] ** 2 + L["ey"] ** 2 + L["ez"] ** 2), color=color, ls=ls, lw=1.0, label=label)
            c = crash(rs[k])
            if c is not None and L.rows:  # a red cross where this controller's flight ended
                az.plot([c[0]], [L["ez"][-1]], marker="X", color="red", ms=9, ls="none", zorder=5)
                ae.plot([c[0]], [float(np.sqrt(L["ex"][-1] ** 2 + L["ey"][-1] ** 2 + L["ez"][-1] ** 2))],
                        marker="X", color="red", ms=9, ls="none", zorder=5)
        _mark_events([az, ae], first, az)
        az.set_ylabel("$e_z$ [m]")
        ae.set_ylabel("$|e|$ [m]")
        ae.set_xlabel("time t [s]")
        ae.set_xlim(*_t_range(first))
        az.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        crashed = [k for k in kinds if crash(rs[k])]
        note = ("\nCRASHED (red cross): " + ", ".join(f"{k} at {crash(rs[k])[0]:.2f} s" for k in crashed)) if crashed else ""
        fig.suptitle(f"{first.name}: {_fault_text(first)}\n" + ", ".join(kinds) + " on the same flight" + note,
                     fontsize=11, color="red" if crashed else "black")
    return fig


def plot_compare(directory: Union[str, "os.PathLike[str]"], out_dir: Optional[Union[str, "os.PathLike[str]"]] = None,
                 dpi: int = DPI) -> list[str]:
    """Figures for a ``supertwist compare`` directory: compare_<scenario>.png per scenario."""
    directory = os.fspath(directory)
    out_dir = os.fspath(out_dir) if out_dir is not None else os.path.join(directory, "figures")
    names: list[str] = []
    with open(os.path.join(directory, "comparison.csv"), newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            if row["scenario"] not in names:
                names.append(row["scenario"])
    return [save_figure(figure_compare(os.path.join(directory, n)),
                        os.path.join(out_dir, f"compare_{_safe_name(n)}.png"), dpi) for n in names]


# ---- writing ------------------------------------------------------------------------------------

def save_figure(fig, path: Union[str, "os.PathLike[str]"], dpi: int = DPI) -> str:
    """Saves a figure as PNG (or any format matplotlib knows, by extension), reproducibly: no
    software tag, no dates, a fixed SVG hash salt. Returns the path."""
    matplotlib, _, _ = _mpl()
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    meta: dict = {}
    if ext == ".png":
        meta = {"Software": None}
    elif ext == ".svg":
        meta = {"Date": None, "Creator": None}
    elif ext == ".pdf":
        meta = {"CreationDate": None, "ModDate": None, "Producer": None, "Creator": None}
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = os.path.join(os.path.dirname(os.path.abspath(path)), f".{os.path.basename(path)}.tmp.{os.getpid()}{ext}")
    with matplotlib.rc_context(_STYLE):
        fig.savefig(tmp, dpi=dpi, metadata=meta)
    os.replace(tmp, path)  # never a half-written figure under the final name
    return path


def _safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) or "scenario"


def plot_run(source: ResultsLike, out_dir: Optional[Union[str, "os.PathLike[str]"]] = None,
             dpi: int = DPI) -> list[str]:
    """Writes NAME_fig2.png and NAME_path.png for one flight (a results directory or Results).

    out_dir defaults to DIR/figures for a directory (required for an in-memory Results).
    Returns the paths written.
    """
    r = _results(source)
    if out_dir is None:
        if not r.directory:
            raise ValueError("plot_run: give out_dir for in-memory results (or save() them first)")
        out_dir = os.path.join(r.directory, "figures")
    out_dir = os.fspath(out_dir)
    name = _safe_name(r.name)
    written = []
    for suffix, make in (("fig2", figure_fig2), ("path", figure_path)):
        written.append(save_figure(make(r), os.path.join(out_dir, f"{name}_{suffix}.png"), dpi))
    return written


def _paper_names(directory: str) -> list[str]:
    names: list[str] = []
    with open(os.path.join(directory, "table1.csv"), newline="", encoding="utf-8") as f:
        for row in csv.DictReader(f):
            n = row.get("scenario")
            if n and n not in names:
                names.append(n)
    return names


def plot_paper(directory: Union[str, "os.PathLike[str]"], out_dir: Optional[Union[str, "os.PathLike[str]"]] = None,
               dpi: int = DPI, include_noiseless: bool = False) -> list[str]:
    """Figures for a ``supertwist paper`` directory: NAME_fig2.png and NAME_path.png for each
    Table I flight (and its _noiseless variant if asked), then paper_ez.png. Returns the paths."""
    directory = os.fspath(directory)
    out_dir = os.fspath(out_dir) if out_dir is not None else os.path.join(directory, "figures")
    names = _paper_names(directory)
    written: list[str] = []
    flights = []
    for n in names:
        r = load_results(os.path.join(directory, n))
        flights.append(r)
        written += plot_run(r, out_dir, dpi)
        noiseless = os.path.join(directory, n + "_noiseless")
        if include_noiseless and os.path.exists(os.path.join(noiseless, "summary.json")):
            written += plot_run(noiseless, out_dir, dpi)
    if flights:
        written.append(save_figure(figure_overview(flights), os.path.join(out_dir, "paper_ez.png"), dpi))
    return written


def plot_directory(directory: Union[str, "os.PathLike[str]"], out_dir: Optional[Union[str, "os.PathLike[str]"]] = None,
                   dpi: int = DPI, include_noiseless: bool = False) -> list[str]:
    """Draws everything for DIR: a ``paper`` directory (has table1.csv), a ``run`` directory (has
    summary.json), or a folder of run directories. Figures go to DIR/figures unless out_dir is
    given. Returns the paths written; raises FileNotFoundError when DIR holds no results."""
    directory = os.fspath(directory)
    if os.path.exists(os.path.join(directory, "runs.csv")) or os.path.exists(os.path.join(directory, "campaign.txt")):
        from .campaign_plot import plot_campaign  # a `supertwist sweep` directory
        return plot_campaign(directory, out_dir, dpi)
    if os.path.exists(os.path.join(directory, "table1.csv")):
        return plot_paper(directory, out_dir, dpi, include_noiseless)
    from .replay_plot import is_replay_directory, plot_replay
    if is_replay_directory(directory):  # a `supertwist replay` directory
        return plot_replay(directory, out_dir, dpi)
    if os.path.exists(os.path.join(directory, "comparison.csv")):
        return plot_compare(directory, out_dir, dpi)
    if os.path.exists(os.path.join(directory, "summary.json")):
        return plot_run(directory, out_dir, dpi)
    subdirs = sorted(d for d in os.listdir(directory) if os.path.exists(os.path.join(directory, d, "summary.json"))) \
        if os.path.isdir(directory) else []
    if not subdirs:
        raise FileNotFoundError(f"{directory}: no results here (expected summary.json and log.csv from "
                                "`supertwist run`, or table1.csv from `supertwist paper`)")
    out_dir = os.fspath(out_dir) if out_dir is not None else os.path.join(directory, "figures")
    written: list[str] = []
    for d in subdirs:
        written += plot_run(os.path.join(directory, d), out_dir, dpi)
    return written


def _png_size(path: str) -> tuple[int, int]:
    with open(path, "rb") as f:
        head = f.read(24)
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python3 -m supertwist.plot DIR``: exit 0 when drawn, 2 for a bad directory,
    3 when matplotlib is missing."""
    p = argparse.ArgumentParser(prog="python3 -m supertwist.plot",
                                description="Draw supertwist's figures (PNG) for a results directory.")
    p.add_argument("directory", help="a directory from `supertwist run` or `supertwist paper`")
    p.add_argument("--out", "-o", default=None, help="where to write the PNGs (default: DIR/figures)")
    p.add_argument("--dpi", type=int, default=DPI, help=f"resolution (default {DPI})")
    p.add_argument("--all", action="store_true", help="paper: also plot the *_noiseless flights")
    p.add_argument("--quiet", "-q", action="store_true", help="print nothing but errors")
    p.add_argument("--header", default=None, help="a line printed above the list of figures, when some were drawn")
    a = p.parse_args(argv)
    try:
        _mpl()
    except ImportError as e:
        print(f"supertwist.plot: {e}", file=sys.stderr)
        return EXIT_NO_MATPLOTLIB
    out_dir = a.out if a.out is not None else os.path.join(a.directory, "figures")
    before = set(os.listdir(out_dir)) if os.path.isdir(out_dir) else None
    try:
        written = plot_directory(a.directory, a.out, a.dpi, a.all)
    except Exception as e:  # any bad input: one line naming the directory, no traceback
        # No partial output: take away the figures this call had drawn before it failed.
        if os.path.isdir(out_dir):
            for f in set(os.listdir(out_dir)) - (before or set()):
                try:
                    os.remove(os.path.join(out_dir, f))
                except OSError:
                    pass
            if before is None:
                try:
                    os.rmdir(out_dir)
                except OSError:
                    pass
        what = str(e).replace("\n", " ") or type(e).__name__
        if a.directory not in what:
            what = f"{a.directory}: {what}"
        print(f"supertwist.plot: {what}", file=sys.stderr)
        return 2
    if not a.quiet:
        if a.header and written:
            print(a.header)
        for w in written:
            wpx, hpx = _png_size(w) if w.endswith(".png") else (0, 0)
            print(f"  {w} ({wpx}x{hpx} px)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

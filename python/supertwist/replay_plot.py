"""The figure of a ``supertwist replay`` directory: the observer on a recorded flight.

Three panels against time (seconds from the start of the log), the near-hover window shaded:

1. the hover thrust -- the observer's estimate ĥ = h f_th / (f_th - f̂), PX4's hover thrust
   estimator where the log has it, the configured value the normaliser started from, and the
   normalised thrust commanded;
2. the estimated thrust loss as a fraction of the weight, f̂ / (M g) [%];
3. the vertical velocity and the height above the takeoff point.

``supertwist plot DIR`` (or ``replay`` itself) draws it into DIR/figures/replay.png; from Python::

    import supertwist.replay_plot as rp
    rp.plot_replay("out/replay")
"""

from __future__ import annotations

import json
import os
from typing import Optional, Union

import numpy as np

from . import plot as _plot

__all__ = ["load_replay", "figure", "plot_replay", "is_replay_directory"]

PathLike = Union[str, "os.PathLike[str]"]


def is_replay_directory(directory: PathLike) -> bool:
    """Whether DIR holds a ``supertwist replay`` result (summary.json of kind "replay")."""
    path = os.path.join(os.fspath(directory), "summary.json")
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f).get("kind") == "replay"
    except (OSError, ValueError, AttributeError):
        return False


def load_replay(directory: PathLike) -> tuple[dict, dict]:
    """(summary, columns): summary.json as a dict and log.csv as {column: numpy array}; empty
    cells (a value not known at that step) are NaN."""
    directory = os.fspath(directory)
    with open(os.path.join(directory, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    path = os.path.join(directory, "log.csv")
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    if not rows:
        raise ValueError(f"{path}: no rows")
    for i, r in enumerate(rows):
        if len(r) != len(header):
            raise ValueError(f"{path}:{i + 2}: {len(r)} values, the header has {len(header)}")
    data = np.array([[float(x) if x else np.nan for x in r] for r in rows])
    return summary, {name: data[:, i] for i, name in enumerate(header)}


def figure(summary: dict, c: dict):
    """The three-panel figure (a matplotlib Figure)."""
    fig = _plot._new_figure((10.0, 8.0))
    axes = fig.subplots(3, 1, sharex=True)
    t = c["t"]
    hover = summary["hover_thrust"]
    model = summary.get("model", {})
    weight = float(model.get("mass", 1.0)) * float(model.get("gravity", 9.81))

    def shade(ax):
        for a, b in summary["window"]["intervals"]:
            ax.axvspan(a, b, color="0.88", lw=0, zorder=0)

    # One line per airborne interval (NaN between them).
    def cut(x):
        x = np.array(x, dtype=float)
        gap = np.flatnonzero(np.diff(c["flight"]) != 0)
        x[gap] = np.nan
        return x

    ax = axes[0]
    shade(ax)
    ax.plot(t, cut(c["thrust"]), color="0.6", lw=0.8, label="thrust commanded")
    ax.plot(t, cut(c["hover_thrust"]), color="C0", lw=1.2, label="hover thrust, observer")
    if hover.get("px4") is not None:
        ax.plot(t, cut(c["hover_thrust_px4"]), color="C3", lw=1.2, ls="--", label="hover thrust, PX4")
    ax.axhline(hover["configured"], color="k", lw=0.8, ls=":",
               label=f"configured ({hover.get('configured_from', '')})")
    est = hover["estimate"]
    px4 = hover.get("px4")
    title = f"hover thrust {est:.4f}" + (f", PX4 {px4:.4f}" if px4 is not None else "")
    ax.set_title(f"{os.path.basename(summary['source'])} ({summary['observer']} observer): {title} "
                 f"over {summary['window']['seconds']:.1f} s near hover (shaded)")
    ax.set_ylabel("normalised thrust")
    finite = np.concatenate([x[np.isfinite(x)] for x in (c["hover_thrust"], c["thrust"])] + [[hover["configured"]]])
    lo, hi = np.percentile(finite, [1, 99])
    pad = 0.1 * max(hi - lo, 0.02)
    ax.set_ylim(lo - pad, hi + pad)
    ax.legend(loc="lower right", ncol=2)

    ax = axes[1]
    shade(ax)
    ax.plot(t, cut(100.0 * c["compensated"] / weight), color="C1", lw=1.0)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_ylabel("estimated loss\n[% of weight]")

    ax = axes[2]
    shade(ax)
    ax.plot(t, cut(c["vz"]), color="C2", lw=1.0, label="v_z [m/s]")
    if np.isfinite(c["height"]).any():
        ax.plot(t, cut(c["height"]), color="C4", lw=1.0, label="height above takeoff [m]")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("time from the start of the log [s]")
    ax.legend(loc="upper right")
    return fig


def plot_replay(directory: PathLike, out_dir: Optional[PathLike] = None, dpi: int = _plot.DPI) -> list[str]:
    """Draws DIR/figures/replay.png (or into out_dir). Returns the paths written."""
    directory = os.fspath(directory)
    summary, columns = load_replay(directory)
    out_dir = os.fspath(out_dir) if out_dir is not None else os.path.join(directory, "figures")
    os.makedirs(out_dir, exist_ok=True)
    return [_plot.save_figure(figure(summary, columns), os.path.join(out_dir, "replay.png"), dpi)]

"""The observer's two designs on one flight, beside PX4's controller: flights, numbers, figure.

Flies one scenario (by default ``examples/adaptive_observer.yaml``: a lemniscate with an abrupt
effectiveness loss that is later removed) three times --

* ``stc-sto_paper``: the paper's STO + STC (``observer: {design: paper}``),
* ``stc-sto_adaptive``: the same with ``observer: {design: adaptive}``,
* ``cascaded-pid``: PX4's position controller (no observer),

-- and writes each flight's results directory, ``metrics.md`` (one table, see :func:`metrics`) and
one figure with two panels against time: the estimate f̂_loss of both designs over the true
f_loss [N], and the altitude error e_z of all three flights [m].

From a shell::

    /usr/bin/python3 -m supertwist.observer_figure --out out/adaptive_observer

From Python::

    import supertwist.observer_figure as of
    runs = of.fly("examples/adaptive_observer.yaml")   # {label: Results}
    print(of.metrics_table(runs))
    of.save_figure(of.figure(runs), "fig.png")
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Optional, Sequence

import numpy as np

from . import plot as _plot
from .results import Results

__all__ = ["FLIGHTS", "fly", "metrics", "metrics_table", "figure", "save_figure", "main", "DPI"]

#: The three flights: (label, scenario overrides, colour, line style, legend text).
FLIGHTS = (
    ("stc-sto_paper", {"controller": "stc-sto", "observer": {"design": "paper"}},
     "tab:purple", "-", "stc-sto, observer design paper"),
    ("stc-sto_adaptive", {"controller": "stc-sto", "observer": {"design": "adaptive"}},
     "tab:orange", "-", "stc-sto, observer design adaptive"),
    ("cascaded-pid", {"controller": "cascaded-pid"}, "tab:blue", "-.", "cascaded-pid (PX4)"),
)
#: Resolution of the figure [dots per inch] and its size [in].
DPI = 110
SIZE_IN = (10.0, 6.0)
#: Band of the estimate's settling time: this fraction of the fault's size.
BAND = 0.10
#: The estimate is judged by its trailing mean over this time [s], as summary.json's convergence.
MEAN_S = 0.25
#: Window after each event in which the largest |e_z| is taken [s].
DROP_WINDOW_S = 5.0

DEFAULT_SCENARIO = os.path.join("examples", "adaptive_observer.yaml")


def fly(scenario: str = DEFAULT_SCENARIO) -> dict[str, Results]:
    """Flies the scenario once per entry of :data:`FLIGHTS`; returns {label: Results}."""
    import supertwist  # the compiled extension (the figure itself needs only numpy + matplotlib)
    runs = {}
    for label, overrides, *_ in FLIGHTS:
        r = supertwist.run(scenario, **overrides)
        if r.crash is not None:
            raise RuntimeError(f"{scenario}: the {label} flight crashed ({r.crash})")
        runs[label] = r
    return runs


def _fault(r: Results) -> dict:
    f = (r.scenario or {}).get("fault") or {}
    if f.get("type", "none") == "none":
        raise ValueError(f"{r.name}: the scenario has no fault")
    return f


def _trailing_mean(t, x, span):
    """Mean of x over the samples in (t_i - span, t_i] at every i."""
    c = np.concatenate(([0.0], np.cumsum(x)))
    lo = np.searchsorted(t, t - span + 1e-9, side="left")
    i = np.arange(1, len(t) + 1)
    return (c[i] - c[lo]) / (i - lo)


def _settling_time(t, err, band, t_event, t_from, t_to) -> Optional[float]:
    """Time from t_event until |err| <= band holds at every sample of [t_from, t_to); None when
    the last sample is outside the band."""
    w = (t >= t_from - 1e-9) & (t < t_to - 1e-9)
    tw, outside = t[w], np.abs(err[w]) > band
    if not len(tw) or outside[-1]:
        return None
    bad = np.nonzero(outside)[0]
    return float(tw[bad[-1] + 1] - t_event) if len(bad) else float(tw[0] - t_event)


def metrics(r: Results) -> dict:
    """One flight's numbers, for a fault from `start` to `end` (abrupt, ramp `ramp`):

    * ``drop_onset``, ``drop_removal``: max |e_z| [m] in the :data:`DROP_WINDOW_S` after start and
      after end;
    * ``rms_ez``: RMS e_z [m] over [start, start + 10 s) (every logged step);
    * ``settle_onset``: the time from start [s] after which the :data:`MEAN_S` trailing mean of
      f̂_loss - f_loss stays within :data:`BAND` x the fault's size (summary.json's fault_size)
      until the removal begins (end - ramp), looked for from the full loss (start + ramp);
      ``settle_removal`` the same from end to the end of the flight (f_loss = 0 there). None: not
      settled (or no observer: f̂_loss is 0 throughout).
    """
    f = _fault(r)
    start, end, ramp = float(f["start"]), float(f["end"]), float(f.get("ramp", 0.1))
    L = r.log
    t, ez, fh, fl = L["t"], L["ez"], L["f_loss_hat"], L["f_loss"]
    faults = (r.summary.get("observer") or {}).get("faults") or []
    size = float(faults[0]["fault_size"]) if faults else float(np.median(np.abs(fl[(t >= start + ramp) & (t < end - ramp)])))
    band = BAND * size

    def drop(t0):
        w = (t >= t0 - 1e-9) & (t < t0 + DROP_WINDOW_S - 1e-9)
        return float(np.max(np.abs(ez[w]))) if np.any(w) else None

    w = (t >= start - 1e-9) & (t < start + 10.0 - 1e-9)
    has_observer = bool(np.any(fh != 0.0))
    out = {
        "drop_onset": drop(start),
        "rms_ez": float(np.sqrt(np.mean(ez[w] ** 2))) if np.any(w) else None,
        "drop_removal": drop(end),
        "settle_onset": None,
        "settle_removal": None,
        "band": band,
    }
    if has_observer:
        err = _trailing_mean(t, fh - fl, MEAN_S)
        out["settle_onset"] = _settling_time(t, err, band, start, start + ramp, end - ramp)
        out["settle_removal"] = _settling_time(t, err, band, end, end, float(t[-1]) + 1.0)
    return out


def _cell(v: Optional[float], fmt: str, none: str) -> str:
    return none if v is None else format(v, fmt)


def metrics_table(runs: dict[str, Results]) -> str:
    """The Markdown table of :func:`metrics` for every flight (a heading line, then the table)."""
    first = next(iter(runs.values()))
    f = _fault(first)
    start, end = float(f["start"]), float(f["end"])
    ms = {k: metrics(r) for k, r in runs.items()}
    band = next((m["band"] for m in ms.values()), 0.0)
    d = DROP_WINDOW_S
    lines = [
        f"### {first.name}: fault {start:g}-{end:g} s; f̂ settled: its {MEAN_S:g} s mean within "
        f"±{100 * BAND:g} % of the loss (±{band:.3f} N) from then on",
        "",
        f"| flight | max \\|e_z\\| {start:g}-{start + d:g} s [m] | RMS e_z {start:g}-{start + 10:g} s [m] "
        f"| f̂ within ±{100 * BAND:g} % after onset [s] | max \\|e_z\\| {end:g}-{end + d:g} s [m] "
        f"| f̂ within ±{100 * BAND:g} % after removal [s] |",
        "|---|---|---|---|---|---|",
    ]
    for k, m in ms.items():
        none = "no observer" if k == "cascaded-pid" else "not settled"
        lines.append(f"| {k} | {_cell(m['drop_onset'], '.3f', 'n/a')} | {_cell(m['rms_ez'], '.4f', 'n/a')} "
                     f"| {_cell(m['settle_onset'], '.2f', none)} | {_cell(m['drop_removal'], '.3f', 'n/a')} "
                     f"| {_cell(m['settle_removal'], '.2f', none)} |")
    return "\n".join(lines) + "\n"


def figure(runs: dict[str, Results]):
    """Two panels against time t [s]: f̂_loss of the flights that have an observer over the true
    f_loss [N]; e_z of every flight [m]. Events dashed, the fault window shaded (house style)."""
    matplotlib, _, _ = _plot._mpl()
    style = {label: (c, ls, text) for label, _, c, ls, text in FLIGHTS}
    first = next(iter(runs.values()))
    with matplotlib.rc_context(_plot._STYLE):
        fig = _plot._new_figure(SIZE_IN)
        af, az = fig.subplots(2, 1, sharex=True)
        af.plot(first.log["t"], first.log["f_loss"], color="black", lw=1.6, label=r"$f_{loss}$ (true)", zorder=3)
        for k, r in runs.items():
            c, ls, text = style.get(k, ("0.4", "-", k))
            L = r.log
            if np.any(L["f_loss_hat"] != 0.0):
                af.plot(L["t"], L["f_loss_hat"], color=c, ls=ls, lw=0.7, label=r"$\hat f_{loss}$, " + text)
            az.plot(L["t"], L["ez"], color=c, ls=ls, lw=0.9, label=text)
        _plot._mark_events([af, az], first, af)
        af.set_ylabel("thrust loss [N]")
        az.set_ylabel("$e_z$ [m]")
        az.set_xlabel("time t [s]")
        az.set_xlim(*_plot._t_range(first))
        for ax in (af, az):
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False)
        fig.suptitle(f"{first.name}: {_plot._fault_text(first)}\nthe observer's two designs and PX4's controller",
                     fontsize=11)
    return fig


def save_figure(fig, path: str, dpi: int = DPI) -> str:
    """Writes the figure reproducibly (:func:`supertwist.plot.save_figure`); returns the path."""
    return _plot.save_figure(fig, path, dpi)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python3 -m supertwist.observer_figure --out DIR``: flies the three flights into DIR/<label>/,
    writes DIR/metrics.md and the figure, prints the table. Exit 0, 2 on bad input."""
    p = argparse.ArgumentParser(prog="python3 -m supertwist.observer_figure",
                                description="Fly a scenario with both observer designs and PX4's controller; "
                                            "write the results, a table of their numbers and one figure.")
    p.add_argument("--scenario", default=DEFAULT_SCENARIO, help=f"the scenario (default {DEFAULT_SCENARIO})")
    p.add_argument("--out", "-o", required=True, help="results directory")
    p.add_argument("--figure", default=None, help="the PNG (default DIR/adaptive_observer.png)")
    p.add_argument("--dpi", type=int, default=DPI, help=f"resolution (default {DPI})")
    a = p.parse_args(argv)
    try:
        runs = fly(a.scenario)
        table = metrics_table(runs)
        os.makedirs(a.out, exist_ok=True)
        for k, r in runs.items():
            r.save(os.path.join(a.out, k), with_timing=False)
        tmp = os.path.join(a.out, f".metrics.md.tmp.{os.getpid()}")
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(table)
        os.replace(tmp, os.path.join(a.out, "metrics.md"))  # never a half-written table
        fig_path = a.figure or os.path.join(a.out, "adaptive_observer.png")
        save_figure(figure(runs), fig_path, a.dpi)
    except (ValueError, OSError, RuntimeError) as e:
        print(f"supertwist.observer_figure: {str(e).splitlines()[0] if str(e) else type(e).__name__}",
              file=sys.stderr)
        return 2
    print(table, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Figures of a Monte Carlo campaign (a ``supertwist sweep`` directory), from its runs.csv.

Pure Python (numpy + matplotlib), like :mod:`supertwist.plot`, whose style and reproducible PNG
writer it uses. Two figures, into DIR/figures/:

* ``campaign_metrics.png`` -- the distribution over the runs of the main metrics, as empirical
  cumulative distributions (ECDF: the fraction of *all* runs with a value at most x): RMS e_z
  per reporting phase [m], max |e| over the flight [m] (with the 2 m divergence threshold), the
  observer's convergence time [s] and its RMS error / fault size [-]. Runs that crashed, diverged
  (max |e| > 2 m) or whose sample made an invalid scenario are left out of the curves, which
  therefore stop below 1 by their share; they are counted in the title and each panel's legend,
  and a failed run's value, where it has one, is drawn as a red x on the x axis. A valid run
  without a value (an observer that never met the +-5 % criterion, a flight without a fault) is
  counted as "n/a".
* ``campaign_parameters.png`` -- when the campaign samples 1 to 4 numeric parameters (uniform or
  normal; else its numeric grid or choice parameters): max |e| [m] and the RMS e_z of every phase
  [m] against each parameter, one column per parameter. A single grid/choice parameter of a few
  values colours the max |e| points. Failed runs are red x (crashed, diverged) or grey triangles
  (invalid sample) along the top edge of every panel, at their parameter value, and counted in
  the legend.

The parameters' kinds come from DIR/campaign.txt (written by ``sweep``); without it a numeric
column of more than 8 distinct values counts as sampled.

From a notebook::

    import supertwist.campaign_plot as cp
    runs = cp.load_campaign_runs("out/quick")   # the runs.csv columns as numpy arrays
    fig = cp.figure_metrics(runs)                # a matplotlib Figure
    cp.plot_campaign("out/quick")                # writes out/quick/figures/campaign_*.png
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, field
from typing import Optional, Union

import numpy as np

from .plot import _STYLE, DPI, _mpl, _new_figure, save_figure

__all__ = ["CampaignRuns", "load_campaign_runs", "figure_metrics", "figure_parameters", "plot_campaign",
           "DIVERGENCE_M"]

#: max |e| above which a run counts as diverged [m] (as ``sweep`` decides it).
DIVERGENCE_M = 2.0
#: Figure sizes [in].
METRICS_SIZE_IN = (12.0, 8.0)
PARAMETER_COLUMN_IN, PARAMETER_HEIGHT_IN = 4.5, 8.0
#: At most this many parameters get a column in campaign_parameters.png.
MAX_SCATTER_PARAMETERS = 4
#: At most this many distinct values for a grid/choice parameter to colour the points.
MAX_COLOUR_VALUES = 8

_FAIL_COLOR = "tab:red"
_INVALID_COLOR = "0.45"
_FIXED = ("run", "seed")
_FLAGS = ("valid", "crashed", "diverged", "landed")

PathLike = Union[str, "os.PathLike[str]"]


@dataclass
class CampaignRuns:
    """runs.csv of a campaign directory, by column.

    ``metrics[name]`` are float arrays with NaN where the file has no value; ``parameters[path]``
    the sampled values as text (``numeric(path)`` as floats, NaN where not a number); ``valid``,
    ``crashed``, ``diverged``, ``landed`` boolean arrays (landed: the flight ended on a landing,
    e.g. after the thrust-margin failsafe; it is not a failure); ``kinds[path]`` the distribution ("uniform",
    "normal", "grid", "choice") or "" when unknown; ``phases`` the (t0, t1) tags of the per-phase
    columns, as written in their names (e.g. "15", "30").
    """

    directory: str
    name: str
    run: np.ndarray
    parameters: dict[str, list[str]]
    kinds: dict[str, str]
    valid: np.ndarray
    crashed: np.ndarray
    diverged: np.ndarray
    landed: np.ndarray
    metrics: dict[str, np.ndarray]
    phases: list[tuple[str, str]] = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.run)

    @property
    def failed(self) -> np.ndarray:
        """Runs left out of every distribution: invalid samples, crashes, divergences."""
        return ~self.valid | self.crashed | self.diverged

    @property
    def ok(self) -> np.ndarray:
        return ~self.failed

    def numeric(self, path: str) -> np.ndarray:
        out = np.full(self.n, np.nan)
        for i, v in enumerate(self.parameters[path]):
            try:
                out[i] = float(v)
            except ValueError:
                pass
        return out

    def failure_counts(self) -> dict[str, int]:
        """{'crashed': n, 'diverged': n (not crashed), 'invalid': n}: each failed run once."""
        invalid = ~self.valid
        crashed = self.valid & self.crashed
        diverged = self.valid & ~self.crashed & self.diverged
        return {"crashed": int(crashed.sum()), "diverged": int(diverged.sum()), "invalid": int(invalid.sum())}

    def failure_text(self) -> str:
        c = self.failure_counts()
        return f"{c['crashed']} crashed, {c['diverged']} diverged (max |e| > {DIVERGENCE_M:g} m), {c['invalid']} invalid"


def _read_kinds(directory: str) -> tuple[str, dict[str, str]]:
    """(name, {parameter path: kind}) from DIR/campaign.txt; ("", {}) without it."""
    path = os.path.join(directory, "campaign.txt")
    if not os.path.exists(path):
        return "", {}
    name, kinds, in_params = "", {}, False
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.rstrip("\n")
            if not line.startswith(" "):
                in_params = line.startswith("parameters:")
                if line.startswith("name: "):
                    name = line[len("name: "):]
                continue
            if in_params and ": " in line:
                p, rest = line.strip().split(": ", 1)
                kinds[p] = rest.split(" ", 1)[0]
    return name, kinds


def _number(text: str) -> float:
    return float(text) if text.strip() else np.nan


def load_campaign_runs(directory: PathLike) -> CampaignRuns:
    """Reads DIR/runs.csv (and the parameters' kinds from DIR/campaign.txt). Raises
    FileNotFoundError without runs.csv and ValueError for a file that is not a campaign's."""
    directory = os.fspath(directory)
    path = os.path.join(directory, "runs.csv")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{directory}: no runs.csv (a `supertwist sweep` directory writes it when "
                                "every run is finished)")
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: empty")
    head = rows[0]
    if head[:2] != list(_FIXED) or "valid" not in head or head[-1] != "error":
        raise ValueError(f"{path}: not a campaign's runs.csv (expected run,seed,<parameters>,valid,crashed,"
                         f"diverged,landed,<metrics>,error; got {','.join(head[:4])},...)")
    k = head.index("valid")
    if head[k:k + len(_FLAGS)] != list(_FLAGS):
        raise ValueError(f"{path}: expected valid,crashed,diverged,landed after the parameters")
    params = head[2:k]
    metric_names = head[k + len(_FLAGS):-1]
    body = rows[1:]
    for i, r in enumerate(body):
        if len(r) != len(head):
            raise ValueError(f"{path}:{i + 2}: {len(r)} fields, the header has {len(head)}")
    try:
        run = np.array([int(r[0]) for r in body], dtype=np.int64)
        flags = {n: np.array([r[k + j] == "1" for r in body], dtype=bool) for j, n in enumerate(_FLAGS)}
        metrics = {m: np.array([_number(r[k + len(_FLAGS) + j]) for r in body], dtype=float) for j, m in enumerate(metric_names)}
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from e
    phases = []
    for m in metric_names:
        if m.startswith("rms_ez_"):
            t0, _, t1 = m[len("rms_ez_"):].partition("_")
            phases.append((t0, t1))
    name, kinds = _read_kinds(directory)
    return CampaignRuns(directory=directory, name=name or os.path.basename(os.path.normpath(directory)), run=run,
                        parameters={p: [r[2 + j] for r in body] for j, p in enumerate(params)},
                        kinds={p: kinds.get(p, "") for p in params}, valid=flags["valid"], crashed=flags["crashed"],
                        diverged=flags["diverged"], landed=flags["landed"], metrics=metrics, phases=phases)


def _runs(source: Union[PathLike, CampaignRuns]) -> CampaignRuns:
    return source if isinstance(source, CampaignRuns) else load_campaign_runs(source)


def _phase_colors(n: int) -> list:
    matplotlib, _, _ = _mpl()
    cmap = matplotlib.colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.0, 0.85, max(n, 1))]


def _ecdf(ax, values: np.ndarray, n_total: int, **kw) -> None:
    """A step ECDF of `values` scaled by n_total (so it tops out at len(values) / n_total)."""
    v = np.sort(values)
    if not len(v):
        return
    y = np.arange(1, len(v) + 1) / float(n_total)
    ax.step(np.concatenate([[v[0]], v]), np.concatenate([[0.0], y]), where="post", **kw)


def _runs_word(n: int) -> str:
    return f"{n} run" if n == 1 else f"{n} runs"


def _failure_rug(ax, runs: CampaignRuns, values: np.ndarray, label: bool = True) -> int:
    """Failed runs' finite values as red x on the x axis; returns how many were drawn."""
    m = runs.failed & np.isfinite(values)
    if np.any(m):
        ax.plot(values[m], np.zeros(int(m.sum())), ls="none", marker="x", color=_FAIL_COLOR, ms=7, mew=1.5,
                clip_on=False, zorder=5, label="failed runs' values (x)" if label else None)
    return int(m.sum())


def _failed_label(runs: CampaignRuns) -> str:
    c = runs.failure_counts()
    return (f"{_runs_word(int(runs.failed.sum()))} failed, not in the curve ({c['crashed']} crashed, "
            f"{c['diverged']} diverged, {c['invalid']} invalid)")


def _no_value(ax, what: str) -> None:
    ax.text(0.5, 0.55, what, transform=ax.transAxes, ha="center", va="center", color="0.3")
    ax.set_xticks([])


def _maybe_log(ax, values: np.ndarray) -> None:
    v = values[np.isfinite(values) & (values > 0)]
    if len(v) > 1 and v.max() / v.min() > 30:
        ax.set_xscale("log")


def _metric_panel(ax, runs: CampaignRuns, column: str, label: str, colour: str) -> None:
    values = runs.metrics[column]
    good = runs.ok & np.isfinite(values)
    na = int((runs.ok & ~np.isfinite(values)).sum())
    failed = int(runs.failed.sum())
    _ecdf(ax, values[good], runs.n, color=colour, lw=1.4, label=f"{_runs_word(int(good.sum()))} with a value")
    if na:
        ax.plot([], [], ls="none", label=f"{na} n/a (not converged, or no fault)")
    if failed:
        ax.plot([], [], ls="none", label=_failed_label(runs))
    _failure_rug(ax, runs, values)
    if not np.any(good):
        _no_value(ax, "no run without failure has a value")
    _maybe_log(ax, values[good] if np.any(good) else values)
    ax.set_xlabel(label)


def figure_metrics(source: Union[PathLike, CampaignRuns]):
    """The distributions of the main metrics over the runs (a matplotlib Figure); see the module
    documentation."""
    matplotlib, _, _ = _mpl()
    runs = _runs(source)
    with matplotlib.rc_context(_STYLE):
        fig = _new_figure(METRICS_SIZE_IN)
        axes = fig.subplots(2, 2)
        ax = axes[0, 0]
        failed = int(runs.failed.sum())
        for (t0, t1), c in zip(runs.phases, _phase_colors(len(runs.phases))):
            v = runs.metrics[f"rms_ez_{t0}_{t1}"]
            good = runs.ok & np.isfinite(v)
            _ecdf(ax, v[good], runs.n, color=c, lw=1.4, label=f"{t0}-{t1} s ({_runs_word(int(good.sum()))})")
        if failed:
            ax.plot([], [], ls="none", label=_failed_label(runs).replace("the curve", "the curves"))
        all_rms = np.concatenate([runs.metrics[f"rms_ez_{a}_{b}"] for a, b in runs.phases]) if runs.phases else np.array([])
        ok_rms = np.concatenate([runs.metrics[f"rms_ez_{a}_{b}"][runs.ok] for a, b in runs.phases]) \
            if runs.phases else np.array([])
        for k, (a, b) in enumerate(runs.phases):
            _failure_rug(ax, runs, runs.metrics[f"rms_ez_{a}_{b}"], label=k == 0)
        _maybe_log(ax, ok_rms if np.any(np.isfinite(ok_rms)) else all_rms)
        ax.set_xlabel("RMS $e_z$ per phase [m]")
        ax.set_title("altitude error per reporting phase")
        _metric_panel(axes[0, 1], runs, "max_abs_e", "max $|e|$ over the flight [m]", "tab:blue")
        axes[0, 1].axvline(DIVERGENCE_M, color=_FAIL_COLOR, ls="--", lw=1.0, label=f"divergence: {DIVERGENCE_M:g} m")
        axes[0, 1].set_title("largest 3-D tracking error")
        _metric_panel(axes[1, 0], runs, "convergence_time", "observer convergence time after onset [s]", "tab:purple")
        axes[1, 0].set_title("observer convergence (mean error within $\\pm$5 % of the fault)")
        _metric_panel(axes[1, 1], runs, "observer_rms_error_ratio", "observer RMS error / fault size [-]", "tab:green")
        axes[1, 1].set_title("observer accuracy after convergence")
        for ax in axes.ravel():
            ax.set_ylim(-0.02, 1.02)
            ax.set_ylabel(f"fraction of all {runs.n} runs")
            ax.legend(loc="upper left", fontsize=8)
        fig.suptitle(f"Campaign {runs.name}: {runs.n} runs; {runs.failure_text()}", fontsize=11)
    return fig


def scatter_parameters(runs: CampaignRuns) -> list[str]:
    """The parameters campaign_parameters.png plots against: the numeric sampled ones (uniform,
    normal), else the numeric grid/choice ones; [] when there are none or more than 4."""
    def numeric(p: str) -> bool:
        v = runs.numeric(p)
        return bool(np.all(np.isfinite(v[runs.valid])) and len(np.unique(v[np.isfinite(v)])) > 1)

    def sampled(p: str) -> bool:
        k = runs.kinds.get(p, "")
        if k:
            return k in ("uniform", "normal")
        return len(set(runs.parameters[p])) > MAX_COLOUR_VALUES

    candidates = [p for p in runs.parameters if p != "seed" and numeric(p)]
    chosen = [p for p in candidates if sampled(p)] or candidates
    return chosen if 1 <= len(chosen) <= MAX_SCATTER_PARAMETERS else []


def _colour_parameter(runs: CampaignRuns, xs: list[str]) -> Optional[str]:
    others = [p for p in runs.parameters
              if p not in xs and p != "seed" and 1 < len(set(runs.parameters[p])) <= MAX_COLOUR_VALUES]
    return others[0] if len(others) == 1 else None


def _sorted_values(values: list[str]) -> list[str]:
    uniq = sorted(set(values))
    try:
        return sorted(uniq, key=float)
    except ValueError:
        return uniq


def _mark_failures(ax, runs: CampaignRuns, x: np.ndarray, legend: bool) -> None:
    """Failed runs along the top edge at their parameter value: red x (crashed, diverged), grey
    triangles (invalid samples)."""
    matplotlib, _, _ = _mpl()
    top = matplotlib.transforms.blended_transform_factory(ax.transData, ax.transAxes)
    crash = runs.valid & (runs.crashed | runs.diverged) & np.isfinite(x)
    invalid = ~runs.valid & np.isfinite(x)
    c = runs.failure_counts()
    if np.any(crash) or np.any(invalid):  # room above the data for the band of failures
        lo, hi = ax.get_ylim()
        if ax.get_yscale() == "log":
            ax.set_ylim(lo, hi * (hi / lo) ** 0.15)
        else:
            ax.set_ylim(lo, hi + 0.15 * (hi - lo))
        ax.plot([0, 1], [0.93, 0.93], transform=ax.transAxes, color="0.6", lw=0.6, ls=":")
    if np.any(crash):
        ax.plot(x[crash], np.full(int(crash.sum()), 0.97), transform=top, ls="none", marker="x", color=_FAIL_COLOR,
                ms=7, mew=1.5, zorder=5,
                label=f"{c['crashed']} crashed, {c['diverged']} diverged (top edge)" if legend else None)
    if np.any(invalid):
        ax.plot(x[invalid], np.full(int(invalid.sum()), 0.97), transform=top, ls="none", marker="^",
                color=_INVALID_COLOR, ms=6, zorder=5, label=f"{c['invalid']} invalid sample{'' if c['invalid'] == 1 else 's'} (top edge)" if legend else None)


def figure_parameters(source: Union[PathLike, CampaignRuns]):
    """max |e| and per-phase RMS e_z against each sampled numeric parameter (a matplotlib Figure),
    or None when the campaign has no such parameter or more than 4; see the module documentation."""
    matplotlib, _, _ = _mpl()
    runs = _runs(source)
    xs = scatter_parameters(runs)
    if not xs:
        return None
    colour_by = _colour_parameter(runs, xs)
    ok = runs.ok
    with matplotlib.rc_context(_STYLE):
        fig = _new_figure((max(7.0, PARAMETER_COLUMN_IN * len(xs) + 2.5), PARAMETER_HEIGHT_IN))
        axes = np.atleast_2d(fig.subplots(2, len(xs), squeeze=False, sharex="col"))
        maxe = runs.metrics["max_abs_e"]
        for j, p in enumerate(xs):
            x = runs.numeric(p)
            ax = axes[0, j]
            if colour_by:
                values = np.array(runs.parameters[colour_by])
                cmap = matplotlib.colormaps["plasma"]
                levels = _sorted_values(list(values))
                for k, lev in enumerate(levels):
                    m = ok & (values == lev) & np.isfinite(maxe)
                    none = "" if np.any(m) else " (every run failed)"
                    ax.plot(x[m], maxe[m], ls="none", marker="o", ms=4, alpha=0.8,
                            color=cmap(0.85 * k / max(1, len(levels) - 1)),
                            label=f"{colour_by} = {lev}{none}" if j == 0 else None)
            else:
                m = ok & np.isfinite(maxe)
                ax.plot(x[m], maxe[m], ls="none", marker="o", ms=4, alpha=0.8, color="tab:blue",
                        label=f"{int(m.sum())} runs" if j == 0 else None)
            _mark_failures(ax, runs, x, legend=j == 0)
            ax.set_ylabel("max $|e|$ [m]" if j == 0 else "")
            ax.set_title(p)
            az = axes[1, j]
            for (t0, t1), c in zip(runs.phases, _phase_colors(len(runs.phases))):
                v = runs.metrics[f"rms_ez_{t0}_{t1}"]
                m = ok & np.isfinite(v) & (v > 0)
                az.plot(x[m], v[m], ls="none", marker="o", ms=3.5, alpha=0.8, color=c,
                        label=f"{t0}-{t1} s" if j == 0 else None)
            all_rms = np.concatenate([runs.metrics[f"rms_ez_{a}_{b}"][ok] for a, b in runs.phases]) \
                if runs.phases else np.array([])
            pos = all_rms[np.isfinite(all_rms) & (all_rms > 0)]
            if len(pos) > 1 and pos.max() / pos.min() > 30:
                az.set_yscale("log")
            _mark_failures(az, runs, x, legend=False)
            az.set_ylabel("RMS $e_z$ per phase [m]" if j == 0 else "")
            az.set_xlabel(p + (f" ({runs.kinds[p]})" if runs.kinds.get(p) else ""))
        for ax in axes[:, 0]:
            if ax.get_legend_handles_labels()[0]:
                ax.legend(loc="upper left", bbox_to_anchor=(0.0, 0.93), fontsize=8)
        fig.suptitle(f"Campaign {runs.name}: errors against the sampled parameters\n{runs.n} runs; "
                     f"{runs.failure_text()}", fontsize=11)
    return fig


def plot_campaign(directory: PathLike, out_dir: Optional[PathLike] = None, dpi: int = DPI) -> list[str]:
    """Writes campaign_metrics.png (and campaign_parameters.png when the campaign has 1 to 4
    sampled numeric parameters) for a ``supertwist sweep`` directory into DIR/figures (or
    out_dir). Returns the paths written."""
    directory = os.fspath(directory)
    out_dir = os.fspath(out_dir) if out_dir is not None else os.path.join(directory, "figures")
    unfinished = unfinished_campaign_message(directory)
    if unfinished:
        raise FileNotFoundError(unfinished)
    runs = load_campaign_runs(directory)
    if runs.n == 0:
        raise ValueError(f"{directory}/runs.csv: no runs")
    written = [save_figure(figure_metrics(runs), os.path.join(out_dir, "campaign_metrics.png"), dpi)]
    fig = figure_parameters(runs)
    if fig is not None:
        written.append(save_figure(fig, os.path.join(out_dir, "campaign_parameters.png"), dpi))
    return written


def unfinished_campaign_message(directory: PathLike) -> Optional[str]:
    """For a sweep directory without runs.csv (runs still missing): what to do; else None."""
    directory = os.fspath(directory)
    if not os.path.exists(os.path.join(directory, "campaign.txt")) or os.path.exists(os.path.join(directory, "runs.csv")):
        return None
    done = 0
    if os.path.isdir(os.path.join(directory, "runs")):
        done = sum(1 for f in os.listdir(os.path.join(directory, "runs")) if f.endswith(".csv") and not f.startswith("."))
    return (f"{directory}: a campaign not finished yet ({done} runs in runs/, no runs.csv): run the same "
            "`supertwist sweep` again (without --shard) to fly or gather the missing runs, then plot")

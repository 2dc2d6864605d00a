"""Figures and tables of a finished sweep, drawn from ``DIR/results.parquet`` (seaborn).

* ``fig4.png``: the paper's Fig. 4. Top: MAE on the last 10% of the stream against the
  number of features (log x), one line per representation x dims: at each feature count the
  configuration with the lowest mean MAE (for tile coding, the best tiles x tilings for that
  memory size, selected on these same runs; SKC has one configuration per size), its mean
  and standard error over prototype seeds and streams, each tile-coding point labelled with
  its winning tiles x tilings; the error in the return's units (rad for an angle) or, with
  ``metric="mae_normalised"``, divided by the return's range. Bottom: median time per online
  step of every run against features (log-log, in microseconds, cropped to the data), with
  the 100 ms budget drawn where it is on the scale and stated as text where it is not. One
  legend for the figure; ``by="dims"`` draws one pair of panels per dimension. The footer
  names the commit and CPU of the runs (their provenance columns).
* ``prediction_trace.png``: predicted and realised return of the cumulant over the end of a
  stream, for the best configuration of each representation at the highest dimension.
* ``table1.md`` / ``table1.csv``: Table I, the largest number of features whose step fits in
  100 ms, *extrapolated*: for each representation x dims and each (seed, stream), a straight
  line is fitted to median step time against features over the sweep and solved for 100 ms;
  mean and std over the fits. Where the time does not grow with features, or the solution
  would not fit in this machine's memory, the bound is memory (``bound = "memory"``, the
  number is the memory cap). ``bento-gym bench`` measures it directly, by search. Both tables'
  Markdown files open with a caption explaining their columns.
* ``best.md`` / ``best.csv``: the best configuration (lowest mean MAE) per representation x
  dims. Diverged runs are left out of every figure and table (and counted in ``best``).
* ``verdicts.md`` / ``verdicts.csv``: the paper's claims as paired differences over streams
  with 95% t intervals and leave-one-stream-out selection (:mod:`.verdicts`).
* ``predictions.png``, when the results are a Horde's (one row per run and GVF): several time
  scales of one signal overlaid (:mod:`.figures_horde`); the figures and tables above then
  show the Horde's first GVF.

Error bars are over streams, the unit of replication: a configuration's prototype seeds are
averaged within each stream first, and the band is the 95% t interval of the stream means.
Baselines (``baseline`` rows) are drawn as horizontal lines with the same interval. Where the
results hold several preprocessing conditions (a robustness study), the figures show the
first (the config's first bounds, temperatures, construction and step size); the verdicts
cover them all.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter

from agents import plot_predictions
from bento_gym.experiment.baselines import BASELINES
from bento_gym.experiment.coders import REPRESENTATIONS, param_columns
from bento_gym.experiment.figures_horde import draw_predictions, is_horde, one_question
from bento_gym.experiment.stats import t_interval
from bento_gym.experiment.verdicts import (
    CONDITION_COLUMNS,
    robustness_table,
    verdicts,
    verdicts_markdown,
)
from bento_gym.paper import STEP_BUDGET_MS, TABLE1
from bento_gym.signals import SIGNAL_UNITS

__all__ = ["BY", "METRICS", "best_table", "draw_all", "markdown_table", "table1"]

_STEP_BUDGET_US = STEP_BUDGET_MS * 1e3

# Bytes per feature of the learner (weights, trace and bookkeeping, float64); the coder's own
# come from its registry entry: a cap on what can be held in RAM.
_LEARNER_BYTES_PER_FEATURE = 32


def _coder_columns(results: pd.DataFrame) -> tuple[str, ...]:
    """Parameter columns of the coders that ``results`` has (older results lack newer ones)."""
    return tuple(c for c in param_columns() if c != "seed" and c in results.columns)


def _config_columns(results: pd.DataFrame) -> tuple[str, ...]:
    return ("representation", "dims", *_coder_columns(results))


def _best_per_size(ok: pd.DataFrame) -> pd.DataFrame:
    """The runs of the lowest-mean-MAE configuration at each representation x dims x size."""
    rows = ok[list(_config_columns(ok))].itertuples(index=False, name=None)
    key = pd.Series([str(row) for row in rows], index=ok.index)
    mean = key.map(ok.groupby(key)["mae"].mean())
    best = mean.groupby([ok["representation"], ok["dims"], ok["n_features"]]).idxmin()
    return ok[key.isin(set(key[best]))]


def _coder_runs(results: pd.DataFrame) -> pd.DataFrame:
    """The coders' runs (no baselines) of the first preprocessing condition."""
    if "baseline" in results.columns:
        results = results[~results["baseline"].fillna(False).astype(bool)]
    for column in CONDITION_COLUMNS:
        if column in results.columns and results[column].nunique(dropna=False) > 1:
            results = results[results[column] == results[column].iloc[0]]
    return results


def _ok(results: pd.DataFrame) -> pd.DataFrame:
    results = _coder_runs(results)
    ok = results[~results["diverged"]].copy()
    ok["coder"] = ok["representation"].map(lambda name: REPRESENTATIONS[name].label)
    ok["step_ms"] = ok["step_median_us"] / 1e3
    return ok


def _memory_cap(representation: str, dims: int) -> int:
    ram = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    per_feature = _LEARNER_BYTES_PER_FEATURE + REPRESENTATIONS[representation].bytes_per_feature(
        dims
    )
    return int(ram // per_feature)


def table1(results: pd.DataFrame) -> pd.DataFrame:
    """Table I extrapolated from a sweep's measured step times (see the module docstring).

    Args:
        results: A results table.

    Returns:
        One row per representation x dims: ``max_features`` mean and std, ``bound``, the
        number of fits, the largest size run, and the paper's numbers where it has them.
    """
    rows = []
    ok = _ok(results)
    for (rep, dims), group in ok.groupby(["representation", "dims"], sort=True):
        cap = _memory_cap(rep, int(dims))
        estimates = []
        for _, fit in group.groupby(["seed", "stream"]):
            x = fit["n_features"].to_numpy(np.float64)
            y = fit["step_median_us"].to_numpy(np.float64)
            if np.unique(x).size < 2:
                continue
            slope, intercept = np.polyfit(x, y, 1)
            at_budget = (_STEP_BUDGET_US - intercept) / slope if slope > 0 else np.inf
            estimates.append(min(at_budget, cap))
        est = np.asarray(estimates, np.float64)
        paper = TABLE1.get((rep, int(dims)), (np.nan, np.nan))
        mean = float(est.mean()) if est.size else np.nan
        rows.append(
            {
                "representation": rep,
                "dims": int(dims),
                "max_features_mean": mean,
                "max_features_std": float(est.std(ddof=1)) if est.size > 1 else np.nan,
                "bound": "memory" if est.size and np.all(est >= cap) else "time",
                "fits": int(est.size),
                "largest_run": int(group["n_features"].max()),
                "paper_mean": paper[0],
                "paper_std": paper[1],
                "ratio_to_paper": mean / paper[0],
            }
        )
    return pd.DataFrame(rows)


def best_table(results: pd.DataFrame) -> pd.DataFrame:
    """The configuration with the lowest mean MAE for each representation x dims.

    Args:
        results: A results table.

    Returns:
        One row per representation x dims with the configuration, its feature count, MAE
        mean and standard error over seeds and streams, step time, and diverged-run count.
    """
    config_cols = list(_config_columns(results))
    ok = _ok(results)
    stats = (
        ok.groupby(config_cols, dropna=False)
        .agg(
            n_features=("n_features", "first"),
            mae=("mae", "mean"),
            mae_se=("mae", "sem"),
            mae_normalised=("mae_normalised", "mean"),
            step_median_us=("step_median_us", "median"),
            runs=("mae", "size"),
        )
        .reset_index()
    )
    best = stats.loc[stats.groupby(["representation", "dims"])["mae"].idxmin()]
    diverged = results.groupby(["representation", "dims"])["diverged"].sum().rename("diverged")
    best = best.merge(diverged.reset_index(), on=["representation", "dims"], how="left")
    return best.drop(columns=[c for c in config_cols[2:] if best[c].isna().all()])


def _stream_interval(values: pd.Series) -> tuple[float, float]:
    _, low, high = t_interval(values)
    return (low, high) if np.isfinite(low) else (float(values.mean()), float(values.mean()))


def _per_stream(runs: pd.DataFrame, keys: list[str], values: list[str]) -> pd.DataFrame:
    """``values`` averaged over prototype seeds within each stream (the unit of replication)."""
    columns = list(dict.fromkeys(values))
    return runs.groupby([*keys, "stream"], as_index=False, dropna=False)[columns].mean()


def _baseline_lines(results: pd.DataFrame, ax: object) -> None:
    if "baseline" not in results.columns:
        return
    runs = results[results["baseline"].fillna(False).astype(bool)]
    runs = runs[~runs["diverged"].fillna(False).astype(bool)]
    coders = _coder_runs(results)
    if "construction" in runs.columns and len(coders):
        runs = runs[runs["construction"] == coders["construction"].iloc[0]]
    shades = ("0.25", "0.45", "0.65", "0.8")
    for shade, (name, group) in zip(
        shades, runs.groupby("representation", sort=True), strict=False
    ):
        means = group.groupby("stream")["mae"].mean()
        mean, low, high = t_interval(means)
        ax.axhline(mean, color=shade, linestyle=":", label=BASELINES[name].label)
        if np.isfinite(low):
            ax.axhspan(low, high, color=shade, alpha=0.08, linewidth=0)


_X_LABELS = {
    "n_features": "number of features",
    "features_touched": "features touched (distinct features ever active in the stream)",
}
"""Fig. 4's x axes: ``bento-gym plot --x features|touched``."""

METRICS: tuple[str, ...] = ("mae", "mae_normalised")
"""Fig. 4's error axis: ``bento-gym plot --mae raw|normalised``."""

BY: tuple[str, ...] = ("coder", "dims")
"""Fig. 4's layout: one panel pair (``"coder"``) or one per dimension (``"dims"``)."""


def _mae_label(ok: pd.DataFrame, metric: str) -> str:
    """The error axis' label with its unit: the return of a signal in rad is in rad."""
    if metric == "mae_normalised":
        return "MAE, last 10% / range of the realised return"
    cumulant = ok["cumulant"].iloc[0]
    unit = SIGNAL_UNITS.get(cumulant, "units of the return")
    return f"MAE, last 10% ({unit}; return of {cumulant})"


_LABEL_POINTS = 6
"""Font size of the configuration labels beside Fig. 4's points; they stack this far apart
(plus a point) where several points of one feature count lie close together."""


def _annotate_tc(ax: object, best: pd.DataFrame, metric: str) -> None:
    """Write each winning configuration's label (e.g. tiles x tilings) beside its point.

    Call it once the figure's layout is final (its positions are worked out on screen): the
    labels of one feature count are stacked upwards from their points, never closer than a
    line apart, and those of the rightmost feature count sit left of their points.
    """
    labelled = [name for name, entry in REPRESENTATIONS.items() if entry.annotate is not None]
    chosen = best[best["representation"].isin(labelled)]
    if chosen.empty:
        return
    points_per_pixel = 72.0 / ax.figure.dpi
    # the labels of the rightmost feature count (where there are several) go left of their points
    rightmost = chosen["n_features"].max() if chosen["n_features"].nunique() > 1 else None
    for n_features, column in chosen.groupby("n_features", sort=True):
        left = n_features == rightmost
        labels = []
        for (name, _), group in column.groupby(["representation", "dims"], sort=True):
            entry = REPRESENTATIONS[name]
            anchor = (n_features, group[metric].mean())
            y = ax.transData.transform(anchor)[1] * points_per_pixel
            labels.append((y, anchor, entry.annotate({c: group[c].iloc[0] for c in entry.params})))
        above = -np.inf  # the last label's height on screen, in points
        for y, anchor, text in sorted(labels):
            above = max(y + 4, above + _LABEL_POINTS + 1)
            label = ax.annotate(
                text,
                anchor,
                xytext=(-3 if left else 3, above - y),
                textcoords="offset points",
                ha="right" if left else "left",
                fontsize=_LABEL_POINTS,
                color="0.3",
            )
            label.set_in_layout(False)  # placed for the final layout; must not change it


def _leading_digit(value: float) -> int:
    """The first significant digit of a positive number (2 for 0.02, 200 and 250)."""
    return int(f"{value:e}"[0])


def _time_axis(ax: object, steps: pd.Series) -> None:
    """Crop the log time axis to the data; mark the budget as a line, or as text off-scale."""
    low, high = float(steps.min()), float(steps.max())
    ax.set_ylim(low / 1.6, high * 1.6)
    plain = FuncFormatter(lambda value, _: f"{value:g}")
    ax.yaxis.set_major_formatter(plain)
    # Every minor tick labelled on a short axis; on a longer one only 2x and 5x a power of ten
    # (an axis spanning barely more than a decade would otherwise show one number).
    some = FuncFormatter(lambda value, _: f"{value:g}" if _leading_digit(value) in (2, 5) else "")
    ax.yaxis.set_minor_formatter(plain if high / low < 20 else some)
    if _STEP_BUDGET_US <= high * 1.6:
        ax.axhline(_STEP_BUDGET_US, color="tab:blue", linestyle="--")
        return
    ax.text(
        0.98,
        0.03,
        f"{STEP_BUDGET_MS:g} ms budget = {_STEP_BUDGET_US:.0e} us: off the scale, "
        f"{_STEP_BUDGET_US / high:,.0f}x the slowest step",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize="small",
        color="tab:blue",
    )


def _panel(
    results: pd.DataFrame, ok: pd.DataFrame, top: object, bottom: object, x: str, metric: str
) -> pd.DataFrame:
    """One Fig. 4 panel pair: best error per size above, step time in us below.

    Returns:
        The configurations drawn above (the best per size), for :func:`_annotate_tc`.
    """
    several = ok["dims"].nunique() > 1
    style = {"hue": "coder", "style": "dims" if several else "coder", "markers": True}
    style["dashes"] = False
    chosen = _best_per_size(ok)
    best = _per_stream(chosen, ["coder", "dims", "n_features"], [metric, x])
    sns.lineplot(data=best, x=x, y=metric, errorbar=_stream_interval, ax=top, **style)
    configs = ["coder", "dims", "n_features", *_coder_columns(ok)]
    steps = _per_stream(ok, configs, ["step_median_us", x])
    sns.lineplot(data=steps, x=x, y="step_median_us", errorbar=_stream_interval, ax=bottom, **style)
    if metric == "mae":
        _baseline_lines(results, top)  # baselines use no sensors: the same in every panel
    top.set_xscale("log")
    bottom.set_yscale("log")
    _time_axis(bottom, ok["step_median_us"])
    bottom.set_xlabel(_X_LABELS[x])
    return chosen


def _shared_legend(fig: Figure, axes: list) -> None:
    """One legend for the figure: every distinct entry of its axes, then the axes' removed."""
    entries: dict[str, object] = {}
    for ax in axes:
        handles, labels = ax.get_legend_handles_labels()
        for handle, label in zip(handles, labels, strict=True):
            entries.setdefault(label, handle)
        if ax.get_legend() is not None:
            ax.get_legend().remove()
    # Centred on the right: the title, centred above the figure, can run into a legend at the top.
    fig.legend(entries.values(), entries.keys(), loc="outside right center", fontsize="small")


def _fig4(
    results: pd.DataFrame,
    table: pd.DataFrame,
    path: Path,
    title: str,
    x: str = "n_features",
    metric: str = "mae",
    by: str = "coder",
) -> None:
    ok = _ok(results)
    dims = sorted(ok["dims"].unique()) if by == "dims" else [None]
    fig = Figure(figsize=(4.2 * len(dims) + 2.5, 8.5), layout="constrained")
    axes = fig.subplots(2, len(dims), sharex=True, sharey="row", squeeze=False)
    drawn = []
    for column, d in enumerate(dims):
        top, bottom = axes[0, column], axes[1, column]
        part = ok if d is None else ok[ok["dims"] == d]
        drawn.append((top, _panel(results, part, top, bottom, x, metric)))
        if d is not None:
            top.set_title(f"{d}-D")
        rows = table if d is None else table[table["dims"] == d]
        bottom.text(
            0.02,
            0.97,
            _table1_note(rows),
            transform=bottom.transAxes,
            va="top",
            fontsize="x-small",
            bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.8"},
        )
    axes[0, 0].set_ylabel(_mae_label(ok, metric))
    axes[1, 0].set_ylabel("median time per online step (us)")
    for ax in axes[:, 1:].ravel():
        ax.set_ylabel("")
    _shared_legend(fig, list(axes.ravel()))
    fig.suptitle(f"{title}: prediction error and time per step")
    footer = _footer(results)
    if footer:
        fig.supxlabel(footer, fontsize="x-small", color="0.4")
    if x == "n_features":
        fig.draw_without_rendering()  # the final layout, which the labels are placed for
        for top, chosen in drawn:
            _annotate_tc(top, chosen, metric)
    fig.savefig(path, dpi=110)


def _footer(results: pd.DataFrame) -> str | None:
    """Which commit and CPU produced the results (from their provenance columns), if known."""
    parts = []
    for column, name in (("git_commit", "commit"), ("cpu", "CPU")):
        if column in results.columns:
            values = sorted({str(v) for v in results[column].dropna()})
            if values:
                short = [v[:12] if column == "git_commit" else v for v in values]
                parts.append(f"{name} {', '.join(short)}")
    return "; ".join(parts) or None


def _table1_note(table: pd.DataFrame) -> str:
    """Where each line would cross 100 ms (the paper's points I-IV), as a text box."""
    lines = ["features within 100 ms (Table I, extrapolated):"]
    for row in table.itertuples(index=False):
        if row.bound == "memory":
            where = "time does not grow: memory-bound"
        elif np.isfinite(row.max_features_mean):
            where = f"{row.max_features_mean:.2g}"
        else:
            where = "too few sizes to fit"
        lines.append(f"{REPRESENTATIONS[row.representation].label} {row.dims}D: {where}")
    return "\n".join(lines)


def _trace_figure(results: pd.DataFrame, out: Path, path: Path) -> None:
    ok = _ok(results)
    dims = int(ok["dims"].max())
    chosen = []
    for rep, group in ok[ok["dims"] == dims].groupby("representation", sort=True):
        config = best_table(group).iloc[0]
        match = group
        for col in _coder_columns(group):
            if col in config.index and pd.notna(config[col]):
                match = match[match[col] == config[col]]
        run = match.sort_values(["stream", "seed"]).iloc[0]
        chosen.append((rep, run))
    fig = Figure(figsize=(10, 3.2 * len(chosen)), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(chosen), 1, squeeze=False)[:, 0])
    for ax, (rep, run) in zip(axes, chosen, strict=True):
        trace = pd.read_parquet(out / "traces" / f"{run['run_id']}.parquet")
        if "gvf" in trace.columns:  # a Horde's: every GVF's trace
            trace = trace[trace["gvf"] == run["gvf"]].drop(columns=["gvf", "gamma"])
        plot_predictions(trace, ax=ax, seconds=None)
        ax.set_title(
            f"{REPRESENTATIONS[rep].label} {dims}D, {int(run['n_features'])} features "
            f"(stream {int(run['stream'])}): MAE {run['mae']:.4f}"
        )
    footer = _footer(results)
    if footer:
        fig.supxlabel(footer, fontsize="x-small", color="0.4")
    fig.savefig(path, dpi=110)


def _cell(value: object) -> str:
    if isinstance(value, float | np.floating):
        return "" if np.isnan(value) else f"{value:.4g}"
    return "" if value is pd.NA else str(value)


def markdown_table(df: pd.DataFrame) -> str:
    """A DataFrame as a GitHub Markdown table (floats to 4 significant digits)."""
    lines = ["| " + " | ".join(map(str, df.columns)) + " |", "|" + "---|" * len(df.columns)]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(_cell(v) for v in row) + " |")
    return "\n".join(lines) + "\n"


TABLE1_CAPTION = (
    "Table I, extrapolated from this sweep: per representation and dimension, the largest "
    "number of features whose median online step (encode + learn) would fit in 100 ms. "
    "`max_features_mean` / `_std`: mean and std over the fits; `fits`: how many straight "
    "lines (step time against features, one per prototype seed and stream) were fitted; "
    "`largest_run`: the most features actually run (beyond it the number is extrapolated); "
    "`bound`: `time` where the fitted line reaches 100 ms, `memory` where the step time does "
    "not grow with features or the solution exceeds this machine's RAM (the number is then "
    "the memory cap); `paper_mean` / `paper_std`: the paper's Table I; `ratio_to_paper`: ours "
    "/ the paper's. `bento-gym bench` measures Table I directly, by search."
)
"""The caption written above ``table1.md``."""

BEST_CAPTION = (
    "The configuration with the lowest mean MAE per representation and dimension: `mae` (in "
    "the units of the return) and `mae_se`, mean and standard error over prototype seeds and "
    "streams; `mae_normalised`: MAE / range of the realised return; `step_median_us`: median "
    "online step time; `runs`: runs averaged; `diverged`: diverged runs of that "
    "representation and dimension (left out of the means)."
)
"""The caption written above ``best.md``."""

ROBUSTNESS_CAPTION = (
    "Which verdicts survive which choices: for each claim of `verdicts.md` and each value of "
    "each choice swept (input bounds, temperatures, stream construction, step size), `k/n` "
    "says the claim holds in k of the n conditions with that value; the last columns count "
    "each verdict over all conditions."
)
"""The caption written above ``robustness.md`` (results with several conditions)."""


def _write_table(df: pd.DataFrame, stem: Path, caption: str) -> None:
    df.to_csv(stem.with_suffix(".csv"), index=False)
    stem.with_suffix(".md").write_text(caption + "\n\n" + markdown_table(df))


def draw_all(
    out: str | Path,
    title: str | None = None,
    x: str = "n_features",
    metric: str = "mae",
    by: str = "coder",
) -> list[Path]:
    """Draw every figure and table of a results directory from its ``results.parquet``.

    Args:
        out: The results directory.
        title: Figure title (default: the directory's name).
        x: Fig. 4's x axis: ``"n_features"`` or ``"features_touched"``.
        metric: Fig. 4's error: ``"mae"`` (in the return's units) or ``"mae_normalised"``.
        by: ``"coder"``: one pair of panels, every dimension in it; ``"dims"``: one pair of
            panels per dimension.

    Returns:
        The files written.

    Raises:
        FileNotFoundError: ``out/results.parquet`` does not exist.
        ValueError: No run in the results converged.
    """
    out = Path(out)
    if not (out / "results.parquet").is_file():
        raise FileNotFoundError(f"{out / 'results.parquet'} does not exist (run `bento-gym run`)")
    horde = pd.read_parquet(out / "results.parquet")
    if "failed" in horde:  # failed runs have no numbers to plot
        horde = horde[~horde["failed"].astype(bool)].reset_index(drop=True)
    results = one_question(horde)
    if not (~results["diverged"]).any():
        raise ValueError(f"{out}/results.parquet: every run diverged; nothing to plot")
    title = (title or out.name).replace("$", r"\$")  # plain text, never mathtext
    if x not in _X_LABELS:
        raise ValueError(f"x: expected one of {', '.join(_X_LABELS)}, got {x!r}")
    if metric not in METRICS:
        raise ValueError(f"metric: expected one of {', '.join(METRICS)}, got {metric!r}")
    if by not in BY:
        raise ValueError(f"by: expected one of {', '.join(BY)}, got {by!r}")
    if x not in results.columns:
        raise ValueError(f"{out}/results.parquet has no {x!r} column (written by older versions)")
    written = [out / "fig4.png", out / "prediction_trace.png", out / "table1", out / "best"]
    table = table1(results)
    _fig4(results, table, written[0], title, x, metric, by)
    _trace_figure(results, out, written[1])
    _write_table(table, written[2], TABLE1_CAPTION)
    _write_table(best_table(results), written[3], BEST_CAPTION)
    written.append(out / "verdicts")
    claims = verdicts(results)
    claims.to_csv(written[4].with_suffix(".csv"), index=False)
    written[4].with_suffix(".md").write_text(verdicts_markdown(claims))
    conditions = [c for c in CONDITION_COLUMNS if c in claims and claims[c].nunique() > 1]
    if conditions:  # a robustness study: which verdicts hold under which choices
        written.append(out / "robustness")
        _write_table(robustness_table(claims), written[5], ROBUSTNESS_CAPTION)
    files = [written[0], written[1]] + [
        p.with_suffix(s) for p in written[2:] for s in (".md", ".csv")
    ]
    return files + ([draw_predictions(horde, out, title)] if is_horde(horde) else [])

"""Figures and tables of a finished sweep, drawn from ``DIR/results.parquet`` (seaborn).

* ``fig4.png``: the paper's Fig. 4. Top: MAE on the last 10% of the stream against the
  number of features (log x), one line per representation x dims: at each feature count the
  configuration with the lowest mean MAE (for tile coding, the best tiles x tilings for that
  memory size, selected on these same runs; SKC has one configuration per size), its mean
  and standard error over prototype seeds and streams. Bottom: median time per online step
  of every run against features (log-log), mean and standard error, with the 100 ms line.
* ``prediction_trace.png``: predicted and realised return of the cumulant over the end of a
  stream, for the best configuration of each representation at the highest dimension.
* ``table1.md`` / ``table1.csv``: Table I, the largest number of features whose step fits in
  100 ms, *extrapolated*: for each representation x dims and each (seed, stream), a straight
  line is fitted to median step time against features over the sweep and solved for 100 ms;
  mean and std over the fits. Where the time does not grow with features, or the solution
  would not fit in this machine's memory, the bound is memory (``bound = "memory"``, the
  number is the memory cap). ``bento-gym bench`` measures it directly, by search.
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

from agents import plot_predictions
from bento_gym.experiment.baselines import BASELINES
from bento_gym.experiment.coders import REPRESENTATIONS, param_columns
from bento_gym.experiment.figures_horde import draw_predictions, is_horde, one_question
from bento_gym.experiment.stats import t_interval
from bento_gym.experiment.verdicts import CONDITION_COLUMNS, verdicts, verdicts_markdown
from bento_gym.paper import STEP_BUDGET_MS, TABLE1

__all__ = ["best_table", "draw_all", "markdown_table", "table1"]

_STEP_BUDGET_US = STEP_BUDGET_MS * 1e3

# Bytes per feature of the learner (weights, trace and bookkeeping, float64); the coder's own
# come from its registry entry: a cap on what can be held in RAM.
_LEARNER_BYTES_PER_FEATURE = 32


def _coder_columns() -> tuple[str, ...]:
    return tuple(name for name in param_columns() if name != "seed")


def _config_columns() -> tuple[str, ...]:
    return ("representation", "dims", *_coder_columns())


def _best_per_size(ok: pd.DataFrame) -> pd.DataFrame:
    """The runs of the lowest-mean-MAE configuration at each representation x dims x size."""
    rows = ok[list(_config_columns())].itertuples(index=False, name=None)
    key = pd.Series([str(row) for row in rows], index=ok.index)
    mean = key.map(ok.groupby(key)["mae"].mean())
    best = mean.groupby([ok["representation"], ok["dims"], ok["n_features"]]).idxmin()
    return ok[key.isin(set(key[best]))]


def _coder_runs(results: pd.DataFrame) -> pd.DataFrame:
    """The coders' runs (no baselines) of the first preprocessing condition."""
    if "baseline" in results.columns:
        results = results[~results["baseline"].astype(bool)]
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
    config_cols = list(_config_columns())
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
    runs = results[results["baseline"].astype(bool) & ~results["diverged"].astype(bool)]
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


def _fig4(
    results: pd.DataFrame, table: pd.DataFrame, path: Path, title: str, x: str = "n_features"
) -> None:
    ok = _ok(results)
    fig = Figure(figsize=(8, 9), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    style = {"hue": "coder", "style": "dims", "markers": True, "dashes": False}
    best = _per_stream(_best_per_size(ok), ["coder", "dims", "n_features"], ["mae", x])
    sns.lineplot(data=best, x=x, y="mae", errorbar=_stream_interval, ax=top, **style)
    configs = ["coder", "dims", "n_features", *_coder_columns()]
    steps = _per_stream(ok, configs, ["step_ms", x])
    sns.lineplot(data=steps, x=x, y="step_ms", errorbar=_stream_interval, ax=bottom, **style)
    _baseline_lines(results, top)
    top.set_xscale("log")
    top.set_ylabel(f"MAE, last 10% (return of {ok['cumulant'].iloc[0]})")
    top.set_title(f"{title}: prediction error and time per step")
    bottom.set_yscale("log")
    bottom.axhline(STEP_BUDGET_MS, color="tab:blue", linestyle="--", label=f"{STEP_BUDGET_MS:g} ms")
    bottom.set_ylabel("median time per step (ms)")
    bottom.set_xlabel(_X_LABELS[x])
    bottom.text(
        0.02,
        0.97,
        _table1_note(table),
        transform=bottom.transAxes,
        va="top",
        fontsize="small",
        bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.8"},
    )
    bottom.legend(fontsize="small", loc="center right")
    top.legend(fontsize="small")
    fig.savefig(path, dpi=110)


_X_LABELS = {
    "n_features": "number of features",
    "features_touched": "features touched (distinct features ever active in the stream)",
}
"""Fig. 4's x axes: ``bento-gym plot --x features|touched``."""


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
        for col in _coder_columns():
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


def _write_table(df: pd.DataFrame, stem: Path) -> None:
    df.to_csv(stem.with_suffix(".csv"), index=False)
    stem.with_suffix(".md").write_text(markdown_table(df))


def draw_all(out: str | Path, title: str | None = None, x: str = "n_features") -> list[Path]:
    """Draw every figure and table of a results directory from its ``results.parquet``.

    Args:
        out: The results directory.
        title: Figure title (default: the directory's name).
        x: Fig. 4's x axis: ``"n_features"`` or ``"features_touched"``.

    Returns:
        The files written.

    Raises:
        FileNotFoundError: ``out/results.parquet`` does not exist.
        ValueError: No run in the results converged.
    """
    out = Path(out)
    horde = pd.read_parquet(out / "results.parquet")
    results = one_question(horde)
    if not (~results["diverged"]).any():
        raise ValueError(f"{out}/results.parquet: every run diverged; nothing to plot")
    title = title or out.name
    if x not in _X_LABELS:
        raise ValueError(f"x: expected one of {', '.join(_X_LABELS)}, got {x!r}")
    if x not in results.columns:
        raise ValueError(f"{out}/results.parquet has no {x!r} column (written by older versions)")
    written = [out / "fig4.png", out / "prediction_trace.png", out / "table1", out / "best"]
    table = table1(results)
    _fig4(results, table, written[0], title, x)
    _trace_figure(results, out, written[1])
    _write_table(table, written[2])
    _write_table(best_table(results), written[3])
    written.append(out / "verdicts")
    claims = verdicts(results)
    claims.to_csv(written[4].with_suffix(".csv"), index=False)
    written[4].with_suffix(".md").write_text(verdicts_markdown(claims))
    files = [written[0], written[1]] + [
        p.with_suffix(s) for p in written[2:] for s in (".md", ".csv")
    ]
    return files + ([draw_predictions(horde, out, title)] if is_horde(horde) else [])

"""The ``predictions`` figure of a Horde: several time scales of one signal, as in nexting.

Results of a Horde (:mod:`bento_gym.experiment.horde`) hold one row per (run, GVF), with a
``gvf`` column. :func:`draw_predictions` picks the signal asked at the most time scales and,
per representation, the configuration with the lowest mean ``mae_normalised`` over that
signal's GVFs and the streams (at the highest dimension), and draws its first stream: over the
run's trace window, each time scale's prediction (solid) and realised return (dashed, same
colour), both times ``1 - gamma`` so that they share the signal's own axis (as in nexting,
Modayil, White & Sutton 2014).
:func:`one_question` gives the classic figures one GVF's rows of a Horde's results.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

from bento_gym.arm import CONTROL_HZ
from bento_gym.experiment.coders import REPRESENTATIONS

__all__ = ["draw_predictions", "is_horde", "one_question"]


def is_horde(results: pd.DataFrame) -> bool:
    """Whether the results are a Horde's: one row per (run, GVF)."""
    return "gvf" in results.columns


def one_question(results: pd.DataFrame) -> pd.DataFrame:
    """The rows of the results' first GVF if they are a Horde's (else the results)."""
    if not is_horde(results):
        return results
    return results[results["gvf"] == results["gvf"].iloc[0]].reset_index(drop=True)


def _signal(rows: pd.DataFrame) -> str:
    """The cumulant asked at the most time scales (the first such, in results order)."""
    scales = rows.groupby("cumulant", sort=False)["gamma"].nunique()
    return str(scales.idxmax())


def _best_run(rows: pd.DataFrame) -> pd.Series:
    """The first run (by stream, seed) of the best configuration at the highest dims.

    The best configuration has the lowest mean ``mae_normalised`` over ``rows`` and streams; a
    configuration is a run id without its stream.
    """
    rows = rows[rows["dims"] == rows["dims"].max()]
    config = rows["run_id"].str.replace(r"__stream\d+$", "", regex=True)
    best = rows.groupby(config, sort=False)["mae_normalised"].mean().idxmin()
    return rows[config == best].sort_values(["stream", "seed"]).iloc[0]


def draw_predictions(results: pd.DataFrame, out: str | Path, title: str) -> Path:
    """Write ``out/predictions.png`` from a Horde's results and their traces.

    Args:
        results: A Horde's results table (``gvf`` column).
        out: The results directory (its ``traces/`` are read).
        title: Figure title.

    Returns:
        The file written.

    Raises:
        ValueError: The results are not a Horde's, or none of its runs converged.
    """
    if not is_horde(results):
        raise ValueError("results: no 'gvf' column; the predictions figure needs a Horde")
    out = Path(out)
    ok = results[~results["diverged"].astype(bool) & ~results["baseline"].astype(bool)]
    if ok.empty:
        raise ValueError(f"{out}: every GVF of every run diverged; nothing to plot")
    signal = _signal(ok)
    ok = ok[ok["cumulant"] == signal]
    reps = sorted(ok["representation"].unique())
    fig = Figure(figsize=(12, 3.4 * len(reps)), layout="constrained")
    axes = fig.subplots(len(reps), 1, squeeze=False)[:, 0]
    for ax, rep in zip(axes, reps, strict=True):
        rows = ok[ok["representation"] == rep]
        run = _best_run(rows)
        gvfs = rows[rows["run_id"] == run["run_id"]].sort_values("gamma")
        trace = pd.read_parquet(out / "traces" / f"{run['run_id']}.parquet")
        colours = iter(f"C{i % 10}" for i in range(len(gvfs)))
        for gvf in gvfs.itertuples(index=False):
            shown = trace[trace["gvf"] == gvf.gvf]
            scale = 1.0 - gvf.gamma
            seconds = 1.0 / (CONTROL_HZ * scale)
            colour = next(colours)
            label = f"{seconds:.2g} s (gamma {gvf.gamma:.4g}): MAE/range {gvf.mae_normalised:.3f}"
            ax.plot(shown["time"], shown["prediction"] * scale, color=colour, lw=1.4, label=label)
            ax.plot(shown["time"], shown["realised_return"] * scale, color=colour, lw=1.0, ls="--")
        ax.set_title(
            f"{REPRESENTATIONS[rep].label} {int(run['dims'])}D, {int(run['n_features'])} features"
            f" (stream {int(run['stream'])}, {int(run['n_gvfs'])} GVFs in the Horde)"
        )
        ax.set_ylabel(f"{signal}\n(return x (1 - gamma))")
        ax.set_xlabel("time (s); solid: prediction, dashed: realised return")
        ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(f"{title}: predictions of {signal} at {len(gvfs)} time scales")
    path = out / "predictions.png"
    fig.savefig(path, dpi=110)
    return path

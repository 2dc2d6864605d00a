"""The paper's claims, tested on a results table: paired differences over streams, with CIs.

Each :class:`Claim` compares two sets of runs on the same streams. A set is reduced to one
number per stream: its best configuration chosen leave-one-stream-out
(:func:`bento_gym.experiment.stats.loso`; the in-sample choice is reported beside it), or the
mean over its configurations (``aggregate="mean"``, for claims about a coder as a whole). The
per-stream difference ``left - right`` gets a 95% t interval over streams, and the claim a
verdict (:func:`bento_gym.experiment.stats.verdict`).

Claims are evaluated separately under every preprocessing condition of the results (input
bounds, temperatures, stream construction, step size), so a robustness study shows which
verdicts survive which choices. :func:`verdicts` returns the table that ``verdicts.md`` and
``verdicts.csv`` hold.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
import pandas as pd

from bento_gym.experiment.coders import param_columns
from bento_gym.experiment.stats import VERDICTS, loso, select, stream_table, t_interval, verdict

__all__ = [
    "CONDITION_COLUMNS",
    "Claim",
    "claims",
    "robustness_table",
    "verdicts",
    "verdicts_markdown",
]

CONDITION_COLUMNS: tuple[str, ...] = (
    "bounds",
    "temperatures",
    "construction",
    "alpha",
    "alpha_per_active",
)
"""Preprocessing and learner choices under which claims are tested separately."""

Subset = Callable[[pd.DataFrame], pd.DataFrame]


@dataclass(frozen=True)
class Claim:
    """A claim: ``left`` has a lower ``metric`` than ``right`` (or higher)."""

    id: str
    """Short name."""
    paper: str
    """What the paper found (or, for baselines, what a learner should do)."""
    left: Subset
    """Runs of the left side (from the condition's coder runs and the baselines)."""
    right: Subset
    """Runs of the right side."""
    metric: str = "mae"
    """Results column compared."""
    aggregate: str = "best"
    """``"best"`` (leave-one-stream-out best configuration) or ``"mean"`` over configurations."""
    expect_negative: bool = True
    """The claim is ``left < right``."""


def _coders(df: pd.DataFrame, rep: str, sensors: str | None = None, **params) -> pd.DataFrame:
    out = df[~df["baseline"] & (df["representation"] == rep)]
    if sensors is not None:
        out = out[out["sensors"] == sensors]
    for name, value in params.items():
        out = out[out[name] == value]
    return out


def _all_coders(df: pd.DataFrame) -> pd.DataFrame:
    return df[~df["baseline"]]


def claims(dims: tuple[str, ...] = ("2d", "8d", "12d"), baselines: tuple[str, ...] = ()) -> list:
    """The paper's claims (section V) on the subsets ``dims``, and learners vs baselines."""
    out = []
    for d in dims:
        out.append(
            Claim(
                f"skc_min_at_8000_{d}",
                f"SKC's error is lowest at 8000 prototypes ({d})",
                lambda df, d=d: _coders(df, "skc", d, prototypes=8000),
                lambda df, d=d: _coders(df, "skc", d)[_coders(df, "skc", d)["prototypes"] != 8000],
            )
        )
    out.append(
        Claim(
            "skc_12d_8000_best",
            "12-D SKC with 8000 prototypes is the best setting of the experiment",
            lambda df: _coders(df, "skc", "12d", prototypes=8000),
            lambda df: _all_coders(df).drop(_coders(df, "skc", "12d", prototypes=8000).index),
        )
    )
    for d in dims:
        out.append(
            Claim(
                f"skc_beats_tc_{d}",
                f"SKC is more accurate than tile coding ({d})",
                lambda df, d=d: _coders(df, "skc", d),
                lambda df, d=d: _coders(df, "tc", d),
            )
        )
    for d in dims[1:]:
        out.append(
            Claim(
                f"skc_gains_{dims[0]}_to_{d}",
                f"SKC puts extra dimensions to use: {d} beats {dims[0]}",
                lambda df, d=d: _coders(df, "skc", d),
                lambda df: _coders(df, "skc", dims[0]),
            )
        )
        out.append(
            Claim(
                f"tc_no_gain_{dims[0]}_to_{d}",
                f"tile coding at {d} does not improve on {dims[0]} ({dims[0]} is better)",
                lambda df: _coders(df, "tc", dims[0]),
                lambda df, d=d: _coders(df, "tc", d),
            )
        )
    for d in dims:
        out.append(
            Claim(
                f"tc_faster_{d}",
                f"tile coding is faster per step than SKC ({d}, mean over configurations)",
                lambda df, d=d: _coders(df, "tc", d),
                lambda df, d=d: _coders(df, "skc", d),
                metric="step_median_us",
                aggregate="mean",
            )
        )
    for name in baselines:
        out.append(
            Claim(
                f"learner_beats_{name}",
                f"the best learner beats the {name} baseline",
                _all_coders,
                lambda df, name=name: df[df["baseline"] & (df["representation"] == name)],
            )
        )
    return out


def _config_columns(df: pd.DataFrame) -> list[str]:
    params = [c for c in param_columns() if c != "seed" and c in df.columns]
    return ["representation", "sensors", *params]


def _side(runs: pd.DataFrame, metric: str, aggregate: str) -> dict:
    table = stream_table(runs, _config_columns(runs), metric)
    if aggregate == "mean":
        return {"scores": table.mean(axis=0), "chosen": "mean of all", "in_sample": "mean of all"}
    scores, chosen = loso(table)
    best = select(table)
    return {
        "scores": scores,
        "in_sample_scores": table.loc[best],
        "chosen": "; ".join(dict.fromkeys(chosen)),
        "in_sample": best,
    }


def _conditions(results: pd.DataFrame) -> Iterator[tuple[dict, pd.DataFrame]]:
    coders = results[~results["baseline"]]
    columns = [c for c in CONDITION_COLUMNS if c in results.columns]
    if not columns:
        yield {}, results
        return
    for key, group in coders.groupby(columns, dropna=False, sort=True):
        condition = dict(zip(columns, key if isinstance(key, tuple) else (key,), strict=True))
        baselines = results[results["baseline"]]
        if "construction" in condition:
            baselines = baselines[baselines["construction"] == condition["construction"]]
        # bias learns with the run's step size; the fixed baselines have any.
        bias = baselines["representation"] == "bias"
        for column in ("alpha", "alpha_per_active"):
            if column in condition:
                bias &= baselines[column] == condition[column]
        baselines = baselines[~(baselines["representation"] == "bias") | bias]
        yield condition, pd.concat([group, baselines])


def verdicts(results: pd.DataFrame) -> pd.DataFrame:
    """Every claim under every condition of ``results``: paired differences and verdicts.

    Args:
        results: A results table (``results.parquet``).

    Returns:
        One row per (condition, claim) whose two sides both have runs: the condition's
        columns, ``claim``, ``paper``, ``metric``, ``streams``, the leave-one-stream-out
        difference ``diff`` with its 95% interval ``ci_low``/``ci_high`` and ``verdict``, the
        in-sample ``diff_in_sample`` with its interval and verdict, and the configurations
        chosen on each side.
    """
    results = results.copy()
    for flag in ("baseline", "diverged", "failed"):
        column = results[flag] if flag in results.columns else pd.Series(False, results.index)
        results[flag] = column.fillna(False).astype(bool)
    ok = results[~results["diverged"] & ~results["failed"]]
    dims = tuple(d for d in ("2d", "8d", "12d") if (ok["sensors"] == d).any())
    baseline_names = tuple(dict.fromkeys(ok.loc[ok["baseline"], "representation"]))
    rows = []
    for condition, df in _conditions(ok):
        for claim in claims(dims, baseline_names):
            left, right = claim.left(df), claim.right(df)
            if left.empty or right.empty:
                continue
            a = _side(left, claim.metric, claim.aggregate)
            b = _side(right, claim.metric, claim.aggregate)
            streams = a["scores"].index.intersection(b["scores"].index)
            diff = (a["scores"][streams] - b["scores"][streams]).to_numpy(np.float64)
            mean, low, high = t_interval(diff)
            row = {
                **condition,
                "claim": claim.id,
                "paper": claim.paper,
                "metric": claim.metric,
                "streams": len(streams),
                "diff": mean,
                "ci_low": low,
                "ci_high": high,
                "verdict": verdict(low, high, claim.expect_negative),
                "left": a["chosen"],
                "right": b["chosen"],
            }
            if claim.aggregate == "best":
                inside = a["in_sample_scores"][streams] - b["in_sample_scores"][streams]
                in_mean, in_low, in_high = t_interval(inside.to_numpy(np.float64))
                row |= {
                    "diff_in_sample": in_mean,
                    "ci_low_in_sample": in_low,
                    "ci_high_in_sample": in_high,
                    "verdict_in_sample": verdict(in_low, in_high, claim.expect_negative),
                    "left_in_sample": a["in_sample"],
                    "right_in_sample": b["in_sample"],
                }
            rows.append(row)
    return pd.DataFrame(rows)


def _interval(mean: float, low: float, high: float) -> str:
    if np.isnan(low):
        return f"{mean:+.3g} (no CI: one stream)"
    return f"{mean:+.3g} [{low:+.3g}, {high:+.3g}]"


def verdicts_markdown(table: pd.DataFrame) -> str:
    """A compact Markdown view of :func:`verdicts`, with a caption (configurations: the CSV)."""
    caption = (
        "Each row: the paired difference left - right over streams (mean and 95% t interval; "
        "prototype seeds averaged within a stream first), with the best configuration of each "
        "side chosen leave-one-stream-out (in-sample choice beside it). A claim holds when the "
        "interval lies on its side of zero, does not hold when it lies on the other side, and "
        "is inconclusive when it spans zero. Units: MAE in units of the return; step time in "
        "microseconds.\n\n"
    )
    if table.empty:
        return caption + "(no claim could be tested on these results)\n"
    conditions = [c for c in CONDITION_COLUMNS if c in table.columns and table[c].nunique() > 1]
    header = [*conditions, "claim", "streams", "left - right", "verdict", "in-sample", "verdict"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in table.itertuples(index=False):
        r = row._asdict()
        in_sample = (
            (
                _interval(r["diff_in_sample"], r["ci_low_in_sample"], r["ci_high_in_sample"]),
                r["verdict_in_sample"],
            )
            if pd.notna(r.get("diff_in_sample"))
            else ("", "")
        )
        cells = [
            *(str(r[c]) for c in conditions),
            r["paper"],
            str(r["streams"]),
            _interval(r["diff"], r["ci_low"], r["ci_high"]),
            r["verdict"],
            *in_sample,
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return caption + "\n".join(lines) + "\n"


def robustness_table(table: pd.DataFrame) -> pd.DataFrame:
    """Per claim, in how many conditions it holds, for each value of each choice.

    Args:
        table: :func:`verdicts` over results with several conditions.

    Returns:
        One row per claim: ``claim``, then one ``holds`` count column per (choice, value), each
        as ``"k/n"`` (the claim holds in ``k`` of the ``n`` conditions with that value), then
        the totals of each verdict over all conditions.
    """
    table = table.copy()
    if {"alpha", "alpha_per_active"} <= set(table.columns):  # one step-size choice, not two
        per_active = table["alpha_per_active"].astype(bool)
        table["step_size"] = table["alpha"].map(repr) + np.where(per_active, " / active", "")
        table = table.drop(columns=["alpha", "alpha_per_active"])
    columns = [c for c in (*CONDITION_COLUMNS, "step_size") if c in table.columns]
    choices = [c for c in columns if table[c].nunique() > 1]
    rows = []
    for claim, group in table.groupby("paper", sort=False):
        row: dict[str, object] = {"claim": claim}
        for choice in choices:
            for value, sub in group.groupby(choice, sort=True):
                row[f"{choice}={value}"] = f"{int((sub['verdict'] == 'holds').sum())}/{len(sub)}"
        for name in VERDICTS:
            row[name] = int((group["verdict"] == name).sum())
        rows.append(row)
    return pd.DataFrame(rows)

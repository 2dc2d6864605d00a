"""Table I of the paper, by search: the most features whose full online step fits in 100 ms.

The search runs at the paper's 100 ms and again at 33 ms, the control step of a 30 Hz
prosthesis controller (quick runs scale both budgets alike).

For each representation (TC, SKC) and each of the paper's dimensions (2, 8, 12), the number of
features grows geometrically from a small size while the median full-step time (encode one
observation + one true online TD(lambda) step, see :mod:`.workloads`) stays within the budget,
then is bisected between the last size that fitted and the first that did not. Memory is
capped: the growth stops where the arrays the coder and learner hold, extrapolated linearly in
the number of features, would pass the cap, and a build that does pass it is not timed and
counts as a miss. Where the cap rather than the time budget ends the search, the row says
``bound: "memory"`` and gives the largest size tried (TC's step cost does not grow with its
memory size, so TC ends up memory-bound).
"""

from __future__ import annotations

import gc
from dataclasses import asdict, dataclass, replace

from bento_gym.paper import STEP_BUDGET_MS, TABLE1

from .workloads import Setting, build, footprint_bytes, measure_step

__all__ = ["QUICK", "SearchLimits", "measure", "report", "run", "search"]

DIMS = (2, 8, 12)
CONTROL_MS = 1000.0 / 30.0
"""The step of a 30 Hz controller, the second budget beside the paper's."""


@dataclass(frozen=True)
class SearchLimits:
    """How the search runs.

    Attributes:
        budget_ms: time budget of one full online step (the paper: 100 ms).
        memory_bytes: cap on the arrays the coder and learner hold.
        start: first number of features tried.
        growth: factor between sizes while growing.
        rel_tol: the bisection stops when the bracket is narrower than this fraction.
        measure_s: wall-clock time spent timing each size (sets the number of steps).
        min_steps: fewest timed steps per size.
        max_steps: most timed steps per size.
    """

    budget_ms: float = STEP_BUDGET_MS
    memory_bytes: int = 4 * 2**30
    start: int = 1000
    growth: float = 2.0
    rel_tol: float = 0.01
    measure_s: float = 1.0
    min_steps: int = 21
    max_steps: int = 2001


# --quick: a 1 ms budget and a 32 MiB cap exercise both bounds in a few seconds.
QUICK = SearchLimits(
    budget_ms=1.0,
    memory_bytes=32 * 2**20,
    rel_tol=0.1,
    measure_s=0.02,
    min_steps=5,
    max_steps=201,
)


def measure(setting: Setting, limits: SearchLimits, seed: int = 0) -> dict:
    """Build ``setting`` and time its full online step (see :func:`.workloads.measure_step`).

    A build whose arrays exceed ``limits.memory_bytes`` is not timed: its trial has
    ``over_memory`` set and no times. A timed trial whose arrays grew past the cap while it
    ran has ``over_memory`` set too.
    """
    gc.collect()
    coder, learner = build(setting, seed)
    held = footprint_bytes(coder, learner)
    if held > limits.memory_bytes:
        return {"n_features": setting.n_features, "bytes": held, "over_memory": True}
    measured = measure_step(
        coder, learner, setting.dims, limits.measure_s, limits.min_steps, limits.max_steps, seed
    )
    # a learner may grow its buffers while it runs, so check the cap again afterwards
    return {**measured, "over_memory": measured["bytes"] > limits.memory_bytes}


def _largest_within(trials: list[dict], cap: int) -> int:
    """Largest feature count whose bytes, extrapolated linearly from the trials, fit ``cap``."""
    by_size = sorted(trials, key=lambda t: t["n_features"])
    last = by_size[-1]
    if len(by_size) >= 2 and by_size[-2]["n_features"] < last["n_features"]:
        prev = by_size[-2]
        slope = (last["bytes"] - prev["bytes"]) / (last["n_features"] - prev["n_features"])
    else:
        slope = last["bytes"] / last["n_features"]
    slope = max(slope, 1.0)
    return int((cap - last["bytes"]) / slope + last["n_features"])


def search(representation: str, dims: int, limits: SearchLimits, seed: int = 0) -> dict:
    """Largest number of features of ``representation`` at ``dims`` whose step fits the budget.

    Returns:
        One Table I row: ``representation``, ``dims``, ``max_features``, ``bound``
        (``"time"`` or ``"memory"``), the step's ``median_us``/``p99_us`` and ``bytes`` at
        ``max_features``, the paper's figure, the ratio, and every ``trials`` entry.
    """
    budget_us = limits.budget_ms * 1e3
    trials: list[dict] = []
    fit: dict | None = None  # the largest size that fits in time and memory
    miss: dict | None = None  # the smallest size that does not
    bound = "time"
    n = limits.start
    while True:
        trial = measure(Setting(representation, dims, n), limits, seed)
        trials.append(trial)
        if not trial["over_memory"] and trial["median_us"] <= budget_us:
            fit = trial if fit is None or n > fit["n_features"] else fit
        elif miss is None or n < miss["n_features"]:
            miss = trial
        if fit is None:
            break  # even the smallest size misses
        if miss is None:
            n = min(int(n * limits.growth), _largest_within(trials, limits.memory_bytes))
            if n <= fit["n_features"] * (1 + limits.rel_tol):
                bound = "memory"  # the next size would not fit the cap
                break
            continue
        if miss["n_features"] <= fit["n_features"] * (1 + limits.rel_tol):
            bound = "memory" if miss["over_memory"] else "time"
            break
        n = (fit["n_features"] + miss["n_features"]) // 2
    nothing = {"median_us": None, "p99_us": None, "encode_median_us": None, "learn_median_us": None}
    best = fit or {"n_features": 0, "bytes": 0, **nothing}
    paper, paper_std = TABLE1[(representation, dims)]
    return {
        "representation": representation,
        "dims": dims,
        "max_features": best["n_features"],
        "bound": bound,
        "paper": paper,
        "paper_std": paper_std,
        "ratio": best["n_features"] / paper,
        "median_step_us": best["median_us"],
        "p99_step_us": best["p99_us"],
        "median_encode_us": best["encode_median_us"],
        "median_learn_us": best["learn_median_us"],
        "bytes": best["bytes"],
        "limits": asdict(limits),
        "trials": trials,
    }


def run(quick: bool = False, memory_bytes: int | None = None, seed: int = 0) -> list[dict]:
    """Table I rows for TC and SKC at 2, 8 and 12 dimensions, at the budget and at 33 ms.

    Args:
        quick: use :data:`QUICK` limits (a 1 ms budget, a 32 MiB cap) instead of the paper's.
        memory_bytes: override the memory cap.
        seed: prototype and observation seed.
    """
    limits = QUICK if quick else SearchLimits()
    if memory_bytes is not None:
        if memory_bytes < 1:
            raise ValueError(f"memory_bytes must be >= 1, got {memory_bytes}")
        limits = SearchLimits(**{**asdict(limits), "memory_bytes": int(memory_bytes)})
    control = replace(limits, budget_ms=limits.budget_ms * CONTROL_MS / STEP_BUDGET_MS)
    return [
        search(rep, dims, budget, seed)
        for budget in (limits, control)
        for rep in ("tc", "skc")
        for dims in DIMS
    ]


def report(rows: list[dict]) -> str:
    """Table I side by side with the paper's, as text."""
    if not rows:
        return "Table I: no rows"
    budgets = sorted({r["limits"]["budget_ms"] for r in rows}, reverse=True)
    return "\n\n".join(
        _report_budget([r for r in rows if r["limits"]["budget_ms"] == b]) for b in budgets
    )


def _report_budget(rows: list[dict]) -> str:
    budget_ms, cap_gib = rows[0]["limits"]["budget_ms"], rows[0]["limits"]["memory_bytes"] / 2**30
    lines = [
        f"Table I: max features whose full step (encode + TD update) fits in {budget_ms:.4g} ms,"
        f" one core, memory cap {cap_gib:.2f} GiB",
        f"{'repr':<5}{'dims':>5}{'ours':>14}{'bound':>8}{'paper':>10}{'ratio':>10}"
        f"{'median us':>12}{'p99 us':>10}{'encode':>10}{'learn':>10}{'MiB':>7}",
    ]
    for r in rows:
        if r["max_features"] == 0:
            smallest = r["trials"][0]["n_features"]
            lines.append(f"{r['representation']:<5}{r['dims']:>5}  {smallest} misses the budget")
            continue
        lines.append(
            f"{r['representation']:<5}{r['dims']:>5}{r['max_features']:>14,}{r['bound']:>8}"
            f"{r['paper']:>10,}{r['ratio']:>9.0f}x{r['median_step_us']:>12.1f}"
            f"{r['p99_step_us']:>10.1f}{r['median_encode_us']:>10.1f}{r['median_learn_us']:>10.1f}"
            f"{r['bytes'] / 2**20:>7.0f}"
        )
    if any(r["bound"] == "memory" for r in rows):
        lines.append(
            "bound memory: the cap, not the time budget, stopped the search; ours is the largest"
            " size tried"
        )
    return "\n".join(lines)

"""Numbers reported by Travnik & Pilarski (ICORR 2017), for side-by-side comparison."""

from __future__ import annotations

__all__ = ["STEP_BUDGET_MS", "TABLE1"]

STEP_BUDGET_MS = 100.0
"""The paper's real-time budget for one step (its section V, after Farrell & Weir)."""

TABLE1: dict[tuple[str, int], tuple[int, int]] = {
    ("tc", 2): (247439, 302),
    ("tc", 8): (244496, 534),
    ("tc", 12): (245724, 620),
    ("skc", 2): (19333, 236),
    ("skc", 8): (12960, 198),
    ("skc", 12): (10883, 165),
}
"""Table I: (mean, std) over runs of the most features computable within 100 ms, one core,
keyed by (representation, dims)."""

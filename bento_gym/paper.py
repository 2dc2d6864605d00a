"""Numbers reported by Travnik & Pilarski (ICORR 2017), for side-by-side comparison."""

from __future__ import annotations

__all__ = ["STEP_BUDGET_MS", "TABLE1", "TABLE1_MIN_RATIO", "TABLE1_TARGETS"]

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

TABLE1_TARGETS: dict[str, str] = {"skc": "x paper", "tc": "memory-bound"}
"""What Table I should show for each coder here: SKC at least :data:`TABLE1_MIN_RATIO` times the
paper's feature count; tile coding bounded by memory, not time (its step does not grow)."""

TABLE1_MIN_RATIO = 1000.0
"""The least ratio of our SKC's Table I to the paper's."""

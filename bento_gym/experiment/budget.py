"""Memory a run needs, estimated from its spec alone, so impossible runs are refused up front.

A run holds its stream, the coder (its registry entry's ``bytes_per_feature``), two learners
(the learning one and the timed online one, ``LEARNER_BYTES_PER_FEATURE`` each) and the batch
of active features of every step. The stream's length is bounded by every trial running to
its timeout (:data:`STEPS_PER_TRIAL`), so the estimate is an upper bound for all but Kanerva,
whose active count is estimated (see
:attr:`~bento_gym.experiment.coders.Representation.active`). Estimates are integer
arithmetic per distinct coder configuration: a grid of a million runs is checked in seconds.
"""

from __future__ import annotations

import os
from collections.abc import Iterable

from bento_gym.experiment.grid import RunSpec, Spec

__all__ = [
    "LEARNER_BYTES_PER_FEATURE",
    "STEPS_PER_TRIAL",
    "check_memory",
    "default_limit",
    "run_bytes",
]

LEARNER_BYTES_PER_FEATURE = 32
"""The learner's records per feature (weights, trace and bookkeeping: four float64)."""

STEPS_PER_TRIAL = 30 * 40
"""Most control steps of a trial: 30 Hz times the Sorting env's default 40 s trial timeout."""

_BYTES_PER_STEP = 8 * 64
"""Per step, beyond the active features: the stream's columns, observations, cumulants,
returns, predictions and the prediction log (float64)."""

_GIB = 2**30


def run_bytes(spec: RunSpec) -> int:
    """Estimated peak memory (bytes) of one run.

    Args:
        spec: The run.

    Returns:
        The estimate (an int; can exceed any real memory, which is the point).
    """
    entry, params, dims = spec.entry, spec.coder_params, spec.dims
    n_features = entry.features(params, dims)
    per_feature = 2 * LEARNER_BYTES_PER_FEATURE + entry.bytes_per_feature(dims)
    per_active = 16 if entry.output == "indices+values" else 8
    steps = spec.trials * STEPS_PER_TRIAL
    active = entry.active(params, dims)
    return n_features * per_feature + steps * (_BYTES_PER_STEP + int(active * per_active))


def default_limit() -> float:
    """Half the machine's physical memory, in GiB."""
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2 / _GIB


def check_memory(specs: Iterable[Spec], memory_gib: float | None = None) -> int:
    """Refuse a grid with a run estimated to need more than ``memory_gib``.

    Args:
        specs: The grid's runs.
        memory_gib: The most one run may need (default :func:`default_limit`).

    Returns:
        The largest estimate (bytes).

    Raises:
        TypeError: ``memory_gib`` is not a number.
        ValueError: ``memory_gib`` is not > 0, or a run's estimate exceeds it (naming the
            table entry and the estimate).
    """
    if memory_gib is None:
        memory_gib = default_limit()
    if isinstance(memory_gib, bool) or not isinstance(memory_gib, int | float):
        raise TypeError(f"--memory-gib: expected a number, got {type(memory_gib).__name__}")
    if not memory_gib > 0:
        raise ValueError(f"--memory-gib: expected a number > 0, got {memory_gib!r}")
    largest = 0
    seen: set[tuple[object, ...]] = set()
    for spec in specs:
        if not isinstance(spec, RunSpec):  # a baseline holds at most one weight
            continue
        key = (spec.representation, spec.params, spec.sensors, spec.trials)
        if key in seen:
            continue
        seen.add(key)
        need = run_bytes(spec)
        largest = max(largest, need)
        if need > memory_gib * _GIB:
            params = ", ".join(f"{k}={v!r}" for k, v in spec.params)
            raise ValueError(
                f"[{spec.entry.table}] {params} at {spec.sensors}: a run needs about "
                f"{need / _GIB:.3g} GiB, above --memory-gib {memory_gib:g}; "
                "make it smaller or raise --memory-gib"
            )
    return largest

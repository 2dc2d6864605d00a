"""First-run compilation: is the kernel cache warm, which runs compile what, and warming it up.

numba compiles a kernel the first time a process calls it and caches the machine code on disk
(``cache=True``; ``NUMBA_CACHE_DIR`` moves the cache). On a cold cache the first run of each
kind (tile coding, SKC, real-valued SKC, Kanerva; the learner with each) compiles for seconds;
every later run, in any process, loads the code in milliseconds. So a local sweep on a cold
cache (:func:`kernels_cached` false, which it announces) starts :func:`compile_kind` on the
first run of each kind (:func:`first_of_each_kind`), each in a process of its own, on a
:func:`synthetic_stream`, while it builds the real streams; then its runs fill the workers,
except runs of a kind still compiling (:func:`kind_of`), and its progress bar starts once
nothing compiles any more (the bar's rate and ETA then measure runs, not compilation).
``bento-gym warmup`` compiles every kernel that some configs use, ahead of time.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from bento_gym.arm import CONTROL_HZ
from bento_gym.experiment.config import ExperimentConfig
from bento_gym.experiment.grid import RunSpec, expand
from bento_gym.signals import SIGNALS, signal_bounds

__all__ = [
    "COMPILING_MESSAGE",
    "KERNEL_MODULES",
    "compile_kind",
    "first_of_each_kind",
    "kernels_cached",
    "kind_of",
    "synthetic_stream",
    "warmup",
]

KERNEL_MODULES: tuple[str, ...] = (
    "representations._tile_kernels",
    "representations._kanerva_kernels",
    "agents._kernels",
)
"""The modules whose cached kernels a run compiles."""

COMPILING_MESSAGE = "compiling kernels, first run only (about a minute; then cached on disk)"
"""The line a sweep prints before it compiles on a cold cache."""


def _cached_dispatchers() -> list[Any]:
    from numba.core.registry import CPUDispatcher

    found = []
    for name in KERNEL_MODULES:
        module = importlib.import_module(name)
        for value in vars(module).values():
            if isinstance(value, CPUDispatcher) and getattr(value, "_cache", None) is not None:
                found.append(value)
    return found


def kernels_cached() -> bool:
    """Whether every on-disk-cached kernel already has a cache index (False on a cold cache).

    An index can exist without the exact signature a run needs, so this is a fast heuristic
    for "will the first run compile", not a guarantee.
    """
    for dispatcher in _cached_dispatchers():
        cache_file = getattr(dispatcher._cache, "_cache_file", None)
        index = getattr(cache_file, "_index_path", None)
        if index is not None and not Path(index).exists():
            return False
    return True


def kind_of(spec: Any) -> tuple[Any, ...] | None:
    """What a run compiles: runs of one kind compile the same kernels; baselines (None) none."""
    if not isinstance(spec, RunSpec):
        return None
    return (spec.representation, dict(spec.params).get("real_valued"), spec.gvf.alpha_per_active)


def first_of_each_kind(specs: Iterable[Any]) -> tuple[list[Any], list[Any]]:
    """Split ``specs`` into the cheapest run of each kind (which compile) and the rest.

    Returns:
        ``(first, rest)``, each in the given order.
    """
    specs = list(specs)
    chosen: dict[tuple[Any, ...], Any] = {}
    for spec in specs:
        kind = kind_of(spec)
        if kind is not None and (kind not in chosen or spec.cost < chosen[kind].cost):
            chosen[kind] = spec
    first = set(map(id, chosen.values()))
    return [s for s in specs if id(s) in first], [s for s in specs if id(s) not in first]


def synthetic_stream(spec: RunSpec, seed: int = 0) -> pd.DataFrame:
    """A stand-in stream to compile ``spec``'s kernels on, without simulating one.

    Every signal uniform in its physical range, at the control rate, long enough for the
    calibration window: a run on it calls the kernels a run on a real stream calls, with the
    same argument types.
    """
    n = int(CONTROL_HZ * (spec.calibration_seconds + 10.0))
    rng = np.random.default_rng(seed)
    low, high = signal_bounds(SIGNALS)
    readings = {
        name: rng.uniform(lo, hi, n) for name, lo, hi in zip(SIGNALS, low, high, strict=True)
    }
    return pd.DataFrame({"time": np.arange(n) / CONTROL_HZ} | readings)


def compile_kind(spec: RunSpec) -> bool:
    """Run ``spec`` once on :func:`synthetic_stream`, discarding the result: its kernels compile.

    Returns:
        Whether it ran. A run that needs what the stand-in lacks (a column no simulated
        stream has, say) returns False: it compiles later, on its real stream, and reports
        its own errors there.
    """
    from bento_gym.experiment.tasks import run_task

    try:
        run_task(spec, synthetic_stream(spec))
    except Exception:  # only a warm-up: the real run reports what is wrong
        return False
    return True


def warmup(configs: Sequence[ExperimentConfig]) -> int:
    """Compile every kernel the runs of ``configs`` use, in this process (cached on disk).

    Simulates a one-trial stream (the simulator's kernels), then runs one run of each kind on
    a :func:`synthetic_stream` (as a cold sweep does) and discards the results; a run's error
    propagates.

    Args:
        configs: Validated configs.

    Returns:
        The number of runs it took.
    """
    from bento_gym.experiment.tasks import run_task
    from bento_gym.recording import record_stream

    first, _ = first_of_each_kind(s for config in configs for s in expand(config))
    record_stream(0, 1)
    for spec in first:
        run_task(spec, synthetic_stream(spec))
    return len(first)

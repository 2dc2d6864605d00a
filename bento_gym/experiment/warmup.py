"""First-run compilation: is the kernel cache warm, which runs compile what, and warming it up.

numba compiles a kernel the first time a process calls it and caches the machine code on disk
(``cache=True``; ``NUMBA_CACHE_DIR`` moves the cache). On a cold cache the first run of each
kind (tile coding, SKC, real-valued SKC, Kanerva; the learner with each) compiles for tens of
seconds; every later run, in any process, loads the code in milliseconds. So a sweep starts
:func:`first_of_each_kind` first, spread over its workers so the kinds compile in parallel;
other runs fill the free workers meanwhile, but none of a kind still compiling (see
:func:`kind_of`), and the progress bar starts when nothing compiles any more (its rate and ETA
then measure runs, not compilation). It says so when :func:`kernels_cached` is false. ``bento-gym warmup`` compiles every kernel
that some configs use, ahead of time.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from bento_gym.experiment.config import ExperimentConfig
from bento_gym.experiment.grid import RunSpec, expand

__all__ = [
    "COMPILING_MESSAGE",
    "KERNEL_MODULES",
    "first_of_each_kind",
    "kernels_cached",
    "kind_of",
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


def warmup(configs: Sequence[ExperimentConfig], trials: int = 7) -> int:
    """Compile every kernel the runs of ``configs`` use, in this process (cached on disk).

    Runs one run of each kind on a short simulated stream and discards its result.

    Args:
        configs: Validated configs.
        trials: Trials of the stream warmed up on (long enough for calibration bounds).

    Returns:
        The number of runs it took.
    """
    from bento_gym.experiment.tasks import run_task
    from bento_gym.recording import record_stream

    first, _ = first_of_each_kind(s for config in configs for s in expand(config))
    stream = record_stream(0, trials)
    for spec in first:
        run_task(spec, stream)
    return len(first)

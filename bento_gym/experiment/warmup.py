"""First-run compilation: which kernels the runs compile, whether they are cached, warming up.

numba compiles a kernel the first time a process calls it and caches the machine code on disk
(``cache=True``; ``NUMBA_CACHE_DIR`` moves the cache). On a cold cache a run compiles for
seconds; every later run, in any process, loads the code in milliseconds. What runs compile
comes in *units* that compile apart (:func:`units_of`): the learner's kernels, which every
single-GVF run shares, and each coder's kernels (representations with the same kernels share
them; a Horde run is one unit of its own). A local sweep starts :func:`compile_unit` on every
unit the cache lacks (:func:`cold_units`, which it announces), each in a process of its own,
while it builds the streams; then its runs fill the workers, except runs with a unit still
compiling, and its progress bar starts once nothing compiles any more (the bar's rate and ETA
then measure runs, not compilation). ``bento-gym warmup`` compiles every unit that some
configs use, ahead of time.
"""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterable, Iterator, Sequence
from typing import Any

import numpy as np
import pandas as pd

from agents import Horde, TrueOnlineTD
from bento_gym.arm import CONTROL_HZ
from bento_gym.experiment.config import ExperimentConfig
from bento_gym.experiment.grid import RunSpec, expand
from bento_gym.signals import SIGNALS, signal_bounds

__all__ = [
    "COMPILING_MESSAGE",
    "Unit",
    "cold_units",
    "collector_paused",
    "compile_unit",
    "is_cached",
    "needed_units",
    "synthetic_stream",
    "units_of",
    "warmup",
]

COMPILING_MESSAGE = "compiling kernels, first run only (a minute at most; then cached on disk)"
"""The line a sweep prints before it compiles on a cold cache."""

Unit = tuple[str, tuple[Any, ...]]
"""What compiles apart: ``(part, kernels)``, ``part`` one of ``"learner"``, ``"coder"`` and
``"run"`` (a Horde run, learner and coder together), ``kernels`` the roots of its call trees."""


def units_of(spec: Any) -> tuple[Unit, ...]:
    """The units a run compiles (none for a baseline)."""
    if not isinstance(spec, RunSpec):
        return ()
    coder = spec.entry.kernels
    if spec.gvfs:
        return (("run", Horde.kernels + coder),)
    return (("learner", TrueOnlineTD.kernels), ("coder", coder))


def needed_units(specs: Iterable[Any]) -> dict[Unit, RunSpec]:
    """Every unit some of ``specs`` compile, with the cheapest run that compiles it."""
    chosen: dict[Unit, RunSpec] = {}
    for spec in specs:
        for unit in units_of(spec):
            if unit not in chosen or spec.cost < chosen[unit].cost:
                chosen[unit] = spec
    return chosen


def _cached(kernel: Any) -> bool:
    """Whether numba's on-disk cache holds ``kernel`` for its current source and this machine.

    numba's own index check (a changed source file or another CPU makes it stale); False for
    a dispatcher without a cache.
    """
    try:
        index = kernel._cache._cache_file._load_index()
        magic = kernel.targetctx.codegen().magic_tuple()
    except AttributeError:
        return False
    return any(key[1] == magic for key in index)


def is_cached(unit: Unit) -> bool:
    """Whether every kernel of ``unit`` is in the on-disk cache (a run then compiles nothing)."""
    return all(_cached(kernel) for kernel in unit[1])


def cold_units(specs: Iterable[Any]) -> dict[Unit, RunSpec]:
    """:func:`needed_units` that the cache lacks: what a sweep of ``specs`` would compile."""
    return {unit: spec for unit, spec in needed_units(specs).items() if not is_cached(unit)}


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


@contextlib.contextmanager
def collector_paused() -> Iterator[None]:
    """Pause the garbage collector while numba compiles; collections resume afterwards.

    Compiling a unit makes a few hundred collections' worth of short-lived objects; paused,
    a unit compiles about 5% faster (0.2 s of the learner's 3.4 s) for some 20 MB more at
    its peak. A sweep on a cold cache also builds its streams so (the first simulated step
    compiles the simulator's kernels).
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _compile(unit: Unit, spec: RunSpec) -> None:
    """Compile ``unit`` as ``spec`` uses it, by the calls a run of ``spec`` makes."""
    from bento_gym.experiment.tasks import make_learner, run_task

    part = unit[0]
    with collector_paused():
        if part == "learner":
            learner = make_learner(spec, 2)
            learner.run(np.zeros((2, 1), np.int64), np.zeros(2), spec.gvf.gamma)
            learner.step(0.0, spec.gvf.gamma, np.zeros(1, np.int64))
        elif part == "coder":
            low, high = signal_bounds(spec.signals)
            x = np.ascontiguousarray(np.linspace(low, high, 4))
            coder = spec.entry.build(low, high, spec.coder_params)
            coder.features_batch(x)
            coder.features(x[0], coder.out_buffer())
        else:
            run_task(spec, synthetic_stream(spec))


def compile_unit(unit: Unit, spec: RunSpec) -> bool:
    """Compile ``unit`` (see :func:`units_of`) as ``spec`` uses it; the results are discarded.

    Returns:
        Whether it compiled. One that fails (a Horde run needing a column no simulated stream
        has, say) returns False: it compiles later, in a real run, which reports its own errors.
    """
    try:
        _compile(unit, spec)
    except Exception:  # only a warm-up: the real run reports what is wrong
        return False
    return True


def warmup(configs: Sequence[ExperimentConfig]) -> int:
    """Compile every kernel the runs of ``configs`` use, in this process (cached on disk).

    Simulates a one-trial stream (the simulator's kernels), then compiles every unit the runs
    need (see :func:`units_of`); an error propagates.

    Args:
        configs: Validated configs.

    Returns:
        The number of units.
    """
    from bento_gym.recording import record_stream

    units = needed_units(s for config in configs for s in expand(config))
    record_stream(0, 1)
    for unit, spec in units.items():
        _compile(unit, spec)
    return len(units)

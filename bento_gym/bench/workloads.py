"""The online step every benchmark times: encode one observation, then one learner update.

A :class:`Setting` names a coder configuration (our TC or SKC on the unit cube);
:func:`build` makes the coder and a true online TD(lambda) learner for it; :func:`time_steps`
runs the full online step many times and records encode, learn and whole-step durations.
Observations are uniform in the unit cube from a seeded generator, a pessimistic stream: unlike
a real arm's, it rarely revisits the features of earlier steps, so caches help little.
"""

from __future__ import annotations

import gc
import time
from dataclasses import dataclass

import numpy as np

from agents import TrueOnlineTD
from bento_gym.experiment.coders import REPRESENTATIONS
from bento_gym.timing import summarize_ns
from representations import Coder

__all__ = [
    "GAMMA",
    "LAMBDA",
    "Setting",
    "build",
    "footprint_bytes",
    "learner_for",
    "measure_step",
    "observations",
    "time_steps",
]

# The paper's GVF (section IV): predict 10 steps ahead with gamma = 0.9, lambda = 0.99.
GAMMA = 0.9
LAMBDA = 0.99


@dataclass(frozen=True)
class Setting:
    """One coder configuration on the unit cube ``[0, 1]**dims``, sized by its feature count.

    Attributes:
        representation: A representation of :data:`bento_gym.experiment.coders.REPRESENTATIONS`
            that takes part in feature-count sweeps (``"tc"``, ``"skc"``, ...).
        dims: number of input dimensions.
        n_features: TC memory size (features after hashing) or the number of SKC prototypes.
        tilings: TC tilings (the active features per step); unused by SKC.
        eta: SKC activation ratio, ``floor(n_features * eta)`` active; unused by TC.
    """

    representation: str
    dims: int
    n_features: int
    tilings: int = 16
    eta: float = 0.025

    def __post_init__(self) -> None:
        sized = [name for name, e in REPRESENTATIONS.items() if e.for_size is not None]
        if self.representation not in sized:
            raise ValueError(
                f"representation must be one of {', '.join(sized)}, got {self.representation!r}"
            )
        for name in ("dims", "n_features", "tilings"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if not 0.0 < self.eta < 1.0:
            raise ValueError(f"eta must be in (0, 1), got {self.eta}")

    def params(self, seed: int = 0) -> dict:
        """The coder's parameters, from its registry entry's ``for_size``."""
        entry = REPRESENTATIONS[self.representation]
        options = {"tilings": self.tilings, "eta": self.eta}
        return entry.for_size(self.dims, self.n_features, seed, options)

    def label(self) -> str:
        """Short human-readable name, e.g. ``skc 12-D K8000__eta0.025__seed0``."""
        entry = REPRESENTATIONS[self.representation]
        return f"{self.representation} {self.dims}-D {entry.run_id(self.params())}"


def build(setting: Setting, seed: int = 0) -> tuple[Coder, object]:
    """The registry's coder for ``setting`` on the unit cube and a learner for it."""
    entry = REPRESENTATIONS[setting.representation]
    low, high = np.zeros(setting.dims), np.ones(setting.dims)
    coder = entry.build(low, high, setting.params(seed))
    return coder, learner_for(coder)


def learner_for(coder: Coder) -> object:
    """A true online TD(lambda) learner sized for ``coder`` (step size 0.1 / active features)."""
    return TrueOnlineTD(coder.n_features, alpha=0.1 / coder.n_active, lam=LAMBDA)


def observations(dims: int, n: int, seed: int = 0) -> np.ndarray:
    """``n`` observations uniform in ``[0, 1]**dims`` (float64, C order)."""
    return np.random.default_rng(seed).random((n, dims))


def footprint_bytes(*objects: object) -> int:
    """Bytes held in numpy arrays by ``objects``: their array attributes, one level deep.

    Benchmarks use it to bound memory; it counts what the objects keep, not transient buffers.
    """
    return sum(array.nbytes for array in _arrays(objects))


def _arrays(objects: tuple[object, ...]) -> list[np.ndarray]:
    """Distinct numpy arrays among the attributes of ``objects`` and of their attributes."""
    found: dict[int, np.ndarray] = {}
    for obj in objects:
        for value in _attributes(obj):
            inner = [] if isinstance(value, np.ndarray) else _attributes(value)
            for candidate in (value, *inner):
                if isinstance(candidate, np.ndarray):
                    found.setdefault(id(candidate), candidate)
    return list(found.values())


def _attributes(obj: object) -> list[object]:
    return list(getattr(obj, "__dict__", {}).values())


def time_steps(
    coder: object, learner: object, xs: np.ndarray, n: int, warmup: int = 10
) -> dict[str, np.ndarray]:
    """Run ``warmup`` untimed then ``n`` timed full online steps; durations in ns.

    Step ``t`` encodes ``xs[t % len(xs)]`` and updates ``learner`` with the cumulant ``x[0]``.
    The warm-up compiles every kernel, so no JIT compilation happens inside the timed loop.

    Returns:
        ``{"encode": ..., "learn": ..., "step": ...}``, each an int64 array of length ``n``.
    """
    if n < 1 or warmup < 1:
        raise ValueError(f"n and warmup must be >= 1, got n={n}, warmup={warmup}")
    m = len(xs)
    learner.start(coder.encode(xs[0]))
    for t in range(warmup):
        x = xs[t % m]
        learner.step(x[0], GAMMA, coder.encode(x))
    encode = np.empty(n, dtype=np.int64)
    learn = np.empty(n, dtype=np.int64)
    clock = time.perf_counter_ns
    gc.collect()
    for t in range(n):
        x = xs[t % m]
        t0 = clock()
        indices = coder.encode(x)
        t1 = clock()
        learner.step(x[0], GAMMA, indices)
        t2 = clock()
        encode[t] = t1 - t0
        learn[t] = t2 - t1
    return {"encode": encode, "learn": learn, "step": encode + learn}


def measure_step(
    coder: object,
    learner: object,
    dims: int,
    measure_s: float,
    min_steps: int,
    max_steps: int,
    seed: int = 0,
) -> dict:
    """Median, p99 and max of the full step of ``coder`` + ``learner``, in microseconds.

    Compiles and probes with a few steps, then times as many steps as fit in ``measure_s``
    seconds, clipped to ``[min_steps, max_steps]``. Memory is not prefaulted: a large,
    lazily mapped weight vector pays its first-touch page faults in the tail of the timings,
    as a controller would (prefaulting zeros does not help on kernels that reclaim
    zero-filled huge pages).

    Returns:
        ``n_features``, ``n_active``, ``bytes`` held, ``steps`` timed, the step's
        ``median_us``, ``p99_us`` and ``max_us``, and the medians of its two parts,
        ``encode_median_us`` and ``learn_median_us``.
    """
    xs = observations(dims, 256, seed)
    probe = time_steps(coder, learner, xs, n=1, warmup=2)
    estimate_s = max(float(probe["step"][0]) / 1e9, 1e-7)
    n = int(np.clip(measure_s / estimate_s, min_steps, max_steps))
    samples = time_steps(coder, learner, xs, n=n, warmup=2)
    summary = summarize_ns(samples["step"])
    return {
        "n_features": int(coder.n_features),
        "n_active": int(coder.n_active),
        "bytes": footprint_bytes(coder, learner),
        "steps": summary["n"],
        "median_us": summary["median_us"],
        "p99_us": summary["p99_us"],
        "max_us": summary["max_us"],
        "encode_median_us": summarize_ns(samples["encode"])["median_us"],
        "learn_median_us": summarize_ns(samples["learn"])["median_us"],
    }

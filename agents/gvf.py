"""General value functions (a question plus its learner) and a Horde of them.

A :class:`GVF` asks: "what is the discounted sum of the signal ``cumulant`` from here on?",
with a continuation ``gamma`` (a constant, or a function of the current signals, e.g. 0 on
a termination signal) and a trace decay ``lam``; it learns the answer by true online
TD(lambda) (:class:`agents.td.TrueOnlineTD`). It knows nothing of where the signals come
from: the caller passes them as a mapping ``name -> value`` per step, or as a DataFrame or
mapping of arrays for a whole stream. ``gamma`` as a function is a Python callable given by
the library user; it is never built from a configuration file.

The signals of step ``t`` are those observed on entering state ``t``: they give the
cumulant ``C_t`` and the continuation ``gamma_t`` of that state.

A :class:`Horde` learns many GVFs over one shared feature vector. The dutch trace depends
only on the features, alpha, gamma and lambda, so GVFs that agree on those (and on
``alpha_per_active``) share one trace and one kernel call, each keeping a column of a weight
matrix: all 25 signals at several time scales cost a few traces, not 75 learners.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from agents._kernels import _run_all, _step_all
from agents._state import Group, TraceGroups
from agents._validation import (
    check_alpha,
    check_count,
    check_flag,
    check_gamma_like,
    check_name,
    check_unit,
)
from agents.td import IndicesLike, SharedTraceTD

__all__ = ["GVF", "GammaLike", "Horde"]

GammaLike = float | Callable[[Mapping[str, float]], float]


class GVF:
    """A general value function: a question about a signal and its true online TD learner.

    Args:
        cumulant: Name of the signal to predict.
        gamma: Continuation in [0, 1], or a callable ``signals -> gamma``.
        lam: Trace decay lambda in [0, 1].
        alpha: Step size (> 0).
        n_features: Length of the feature vector (>= 1).
        alpha_per_active: Divide ``alpha`` by each state's number of active indices.
        name: Label of the question (default ``"{cumulant}@{gamma}"``).
    """

    def __init__(
        self,
        cumulant: str,
        *,
        gamma: GammaLike,
        lam: float,
        alpha: float,
        n_features: int,
        alpha_per_active: bool = False,
        name: str | None = None,
    ) -> None:
        self.cumulant = check_name("cumulant", cumulant)
        self.gamma: GammaLike = check_gamma_like(gamma)  # type: ignore[assignment]
        self.lam = check_unit("lam", lam)
        self.alpha = check_alpha(alpha)
        self.n_features = check_count("n_features", n_features)
        self.alpha_per_active = check_flag("alpha_per_active", alpha_per_active)
        gname = getattr(gamma, "__name__", "fn") if callable(gamma) else f"{gamma:g}"
        self.name = check_name("name", name) if name is not None else f"{cumulant}@{gname}"
        self._learner: SharedTraceTD | None = None

    def __repr__(self) -> str:
        return (
            f"GVF({self.cumulant!r}, gamma={self.gamma!r}, lam={self.lam}, "
            f"alpha={self.alpha}, n_features={self.n_features})"
        )

    @property
    def learner(self) -> SharedTraceTD:
        """This GVF's own learner (made on first use, so a Horde's GVFs hold no weights)."""
        if self._learner is None:
            self._learner = SharedTraceTD(
                self.n_features,
                alpha=self.alpha,
                lam=self.lam,
                alpha_per_active=self.alpha_per_active,
            )
        return self._learner

    def trace_key(self) -> tuple[Any, ...]:
        """What GVFs must agree on to share one dutch trace."""
        return (self.alpha, self.lam, self.alpha_per_active, self.gamma)

    def gamma_of(self, signals: Mapping[str, float]) -> float:
        """The continuation for a state whose signals are ``signals``."""
        if not callable(self.gamma):
            return self.gamma
        g = float(self.gamma(signals))
        if not 0.0 <= g <= 1.0:
            raise ValueError(f"gamma of GVF {self.name!r} returned {g}; must lie in [0, 1]")
        return g

    def cumulant_of(self, signals: Mapping[str, float]) -> float:
        """The cumulant in ``signals`` (ValueError naming it if absent)."""
        try:
            return float(signals[self.cumulant])
        except KeyError:
            raise ValueError(
                f"signals has no {self.cumulant!r} (the cumulant of GVF {self.name!r})"
            ) from None

    def gamma_series(self, signals: object, n_steps: int) -> float | np.ndarray:
        """Gamma for a whole stream: the constant, or the callable applied to every row."""
        if not callable(self.gamma):
            return self.gamma
        return np.array([self.gamma_of(row) for row in _rows(signals, n_steps)])

    @property
    def diverged(self) -> bool:
        """Whether this GVF's own learner diverged."""
        return self._learner is not None and bool(self._learner.diverged[0])

    @property
    def weights(self) -> np.ndarray:
        """Dense copy of this GVF's own learner's weights, shape (n_features,)."""
        return self.learner.weights[:, 0]

    def start(self, indices: IndicesLike, values: object = None) -> float:
        """Enter a first state; returns its prediction."""
        return float(self.learner.start(indices, values)[0])

    def predict(self, indices: IndicesLike, values: object = None) -> float:
        """The prediction for a state, learning nothing (see :meth:`SharedTraceTD.predict`)."""
        return float(self.learner.predict(indices, values)[0])

    def step(
        self, signals: Mapping[str, float], indices: IndicesLike, values: object = None
    ) -> float:
        """Learn from the transition into the state with these features and signals.

        Returns:
            The prediction for that state (NaN once diverged, see :attr:`diverged`).
        """
        c = self.cumulant_of(signals)
        return float(self.learner.step(c, self.gamma_of(signals), indices, values)[0])

    def run(self, indices: IndicesLike, signals: object, values: object = None) -> np.ndarray:
        """A whole stream in one compiled call (see :meth:`agents.SharedTraceTD.run`).

        Args:
            indices: ``(T, m)`` active indices or the ragged ``(indices_flat, offsets)``.
            signals: A DataFrame, or a mapping of signal name to a ``(T,)`` array.
            values: Feature values shaped like ``indices``, or None (binary).

        Returns:
            ``(T,)`` predictions.
        """
        n_steps = _n_rows(signals)
        cumulants = _column(signals, self.cumulant, self.name)
        gamma = self.gamma_series(signals, n_steps)
        return self.learner.run(indices, cumulants, gamma, values)[:, 0]


def _n_rows(signals: object) -> int:
    if hasattr(signals, "shape") and hasattr(signals, "columns"):
        return int(signals.shape[0])
    if not isinstance(signals, Mapping):
        raise TypeError(f"signals must be a DataFrame or a mapping, got {type(signals).__name__}")
    lengths = {len(np.atleast_1d(v)) for v in signals.values()}
    if len(lengths) != 1:
        raise ValueError(f"signals: every array must have one length, got {sorted(lengths)}")
    return lengths.pop()


def _column(signals: Any, name: str, gvf: str) -> np.ndarray:
    if name not in signals:
        raise ValueError(f"signals has no {name!r} (the cumulant of GVF {gvf!r})")
    return np.asarray(signals[name], dtype=np.float64)


def _rows(signals: Any, n_steps: int) -> Sequence[Mapping[str, float]]:
    """Per-step ``name -> value`` mappings, for a callable gamma."""
    names = list(signals.keys())
    cols = [np.asarray(signals[k]) for k in names]
    return [{k: c[t] for k, c in zip(names, cols, strict=True)} for t in range(n_steps)]


class Horde:
    """Many GVFs over one feature vector, stepped together by one compiled call.

    GVFs with equal alpha, lambda, ``alpha_per_active`` and gamma form a trace group: one
    dutch trace, and one weight column per GVF, laid out so that an active feature's weights
    over a group's GVFs are contiguous. A step is atomic: every cumulant, gamma and index is
    validated before any group learns. The GVFs here are the questions; their own learners
    are not used.

    Args:
        gvfs: The questions, all with the same ``n_features``.
    """

    kernels: ClassVar[tuple[Any, ...]] = (_step_all, _run_all)
    """The numba kernels it calls, roots of their call trees (compiled on first use, cached)."""

    def __init__(self, gvfs: Sequence[GVF]) -> None:
        gvfs = list(gvfs)
        if not gvfs:
            raise ValueError("gvfs must hold at least one GVF")
        for g in gvfs:
            if not isinstance(g, GVF):
                raise TypeError(f"gvfs must hold GVF objects, got {type(g).__name__}")
        sizes = {g.n_features for g in gvfs}
        if len(sizes) != 1:
            raise ValueError(f"gvfs must share one n_features, got {sorted(sizes)}")
        self.gvfs: list[GVF] = gvfs
        self.n_features = sizes.pop()
        groups: dict[tuple[Any, ...], list[int]] = {}
        for i, g in enumerate(gvfs):
            groups.setdefault(g.trace_key(), []).append(i)
        members = list(groups.values())
        self._leaders = [gvfs[m[0]] for m in members]
        specs = [Group(g.alpha, g.lam, g.alpha_per_active, len(m))
                 for g, m in zip(self._leaders, members, strict=True)]  # fmt: skip
        self._state = TraceGroups(self.n_features, specs, np.concatenate(members))
        self._signal_names = sorted({g.cumulant for g in gvfs})
        where = {name: k for k, name in enumerate(self._signal_names)}
        self._signal_of = np.array([where[g.cumulant] for g in gvfs], dtype=np.int64)
        self._gammas = np.zeros(len(members))

    @classmethod
    def for_signals(
        cls,
        signals: Sequence[str],
        *,
        gammas: Sequence[GammaLike],
        lam: float,
        alpha: float,
        n_features: int,
        alpha_per_active: bool = False,
    ) -> Horde:
        """One GVF per (signal, gamma): e.g. every signal at several time scales."""
        return cls(
            [
                GVF(s, gamma=g, lam=lam, alpha=alpha, n_features=n_features,
                    alpha_per_active=alpha_per_active)
                for g in gammas
                for s in signals
            ]
        )  # fmt: skip

    @property
    def n_traces(self) -> int:
        """Number of dutch traces (groups of GVFs with equal alpha, gamma and lambda)."""
        return len(self._leaders)

    @property
    def names(self) -> list[str]:
        """The GVFs' names, in order."""
        return [g.name for g in self.gvfs]

    @property
    def time(self) -> int:
        """Index of the current state (0 after the first start)."""
        return self._state.time

    @property
    def diverged(self) -> np.ndarray:
        """Per GVF: whether it diverged (stopped learning, predictions NaN)."""
        return self._state.diverged_at() >= 0

    @property
    def diverged_at(self) -> np.ndarray:
        """Per GVF: the state index at which it diverged, -1 if it has not."""
        return self._state.diverged_at()

    @property
    def weights(self) -> np.ndarray:
        """Dense copy of every GVF's weights, shape (n_features, n_gvfs)."""
        return self._state.weights()

    def start(self, indices: IndicesLike, values: object = None) -> np.ndarray:
        """Enter a first state; returns every GVF's prediction, shape (n_gvfs,)."""
        return self._state.start(*self._state.features(indices, values)).copy()

    def predict(self, indices: IndicesLike, values: object = None) -> np.ndarray:
        """Every GVF's prediction for a state, learning nothing; shape (n_gvfs,)."""
        return self._state.predict(*self._state.features(indices, values))

    def cumulants_of(self, signals: Mapping[str, float]) -> np.ndarray:
        """Every GVF's cumulant in ``signals``, shape (n_gvfs,) (ValueError naming one absent)."""
        try:
            values = np.array([signals[name] for name in self._signal_names], dtype=np.float64)
        except KeyError:
            missing = next(g for g in self.gvfs if g.cumulant not in signals)
            missing.cumulant_of(signals)
            raise
        except (TypeError, ValueError):
            raise TypeError("signals: every cumulant must be a real number") from None
        return values[self._signal_of]

    def step(
        self, signals: Mapping[str, float], indices: IndicesLike, values: object = None
    ) -> np.ndarray:
        """Learn from one transition; returns every GVF's prediction, shape (n_gvfs,).

        Atomic: a missing or non-finite cumulant, a bad gamma or a bad index raises before any
        GVF learns.
        """
        cums = self.cumulants_of(signals)
        for k, leader in enumerate(self._leaders):
            self._gammas[k] = leader.gamma_of(signals)
        idx, val = self._state.features(indices, values)
        return self._state.step(idx, val, cums, self._gammas).copy()

    def run(self, indices: IndicesLike, signals: object, values: object = None) -> np.ndarray:
        """A whole stream in one compiled call; returns (T, n_gvfs)."""
        n_steps = _n_rows(signals)
        columns = [_column(signals, g.cumulant, g.name) for g in self.gvfs]
        cs = np.column_stack(columns) if columns else np.empty((n_steps, 0))

        def gammas_of(n: int) -> np.ndarray:
            return np.column_stack(
                [np.broadcast_to(g.gamma_series(signals, n), (n,)) for g in self._leaders]
            )

        return self._state.run(indices, cs, gammas_of, values)

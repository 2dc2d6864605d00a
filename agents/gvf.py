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
from typing import Any

import numpy as np

from agents.td import IndicesLike, SharedTraceTD, check_params

__all__ = ["GVF", "GammaLike", "Horde"]

GammaLike = float | Callable[[Mapping[str, float]], float]


def _check_cumulant(cumulant: object) -> str:
    if not isinstance(cumulant, str) or not cumulant:
        raise TypeError(f"cumulant must be a signal name (str), got {cumulant!r}")
    return cumulant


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
        gamma: GammaLike,
        lam: float,
        alpha: float,
        n_features: int,
        alpha_per_active: bool = False,
        name: str | None = None,
    ) -> None:
        self.cumulant = _check_cumulant(cumulant)
        if not callable(gamma):
            if isinstance(gamma, bool) or not isinstance(gamma, int | float | np.floating):
                raise TypeError(f"gamma must be a number or a callable, got {gamma!r}")
            if not 0.0 <= gamma <= 1.0:
                raise ValueError(f"gamma must lie in [0, 1], got {gamma}")
            gamma = float(gamma)
        self.gamma: GammaLike = gamma
        check_params(n_features, alpha, lam)
        self.lam = float(lam)
        self.alpha = float(alpha)
        self.n_features = int(n_features)
        self.alpha_per_active = bool(alpha_per_active)
        gname = getattr(gamma, "__name__", "fn") if callable(gamma) else f"{gamma:g}"
        self.name = name if name is not None else f"{cumulant}@{gname}"
        self._learner: SharedTraceTD | None = None

    def __repr__(self) -> str:
        return (
            f"GVF(cumulant={self.cumulant!r}, gamma={self.gamma!r}, lam={self.lam}, "
            f"alpha={self.alpha}, n_features={self.n_features})"
        )

    @property
    def learner(self) -> SharedTraceTD:
        """This GVF's own learner (made on first use, so a Horde's GVFs hold no weights)."""
        if self._learner is None:
            self._learner = SharedTraceTD(
                self.n_features, self.alpha, self.lam, 1, alpha_per_active=self.alpha_per_active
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
    """Many GVFs over one feature vector, updated together; equal questions share a trace.

    The Horde learns with its own shared learners (the GVFs here are the questions; their
    own learners are not used).

    Args:
        gvfs: The questions, all with the same ``n_features``.
    """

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
        self._members = [np.array(m, dtype=np.int64) for m in groups.values()]
        self._learners = [
            SharedTraceTD(
                self.n_features,
                gvfs[m[0]].alpha,
                gvfs[m[0]].lam,
                len(m),
                alpha_per_active=gvfs[m[0]].alpha_per_active,
            )
            for m in self._members
        ]

    @classmethod
    def for_signals(
        cls,
        signals: Sequence[str],
        gammas: Sequence[GammaLike],
        lam: float,
        alpha: float,
        n_features: int,
        alpha_per_active: bool = False,
    ) -> Horde:
        """One GVF per (signal, gamma): e.g. every signal at several time scales."""
        return cls(
            [
                GVF(s, g, lam, alpha, n_features, alpha_per_active=alpha_per_active)
                for g in gammas
                for s in signals
            ]
        )

    @property
    def n_traces(self) -> int:
        """Number of dutch traces (groups of GVFs with equal alpha, gamma and lambda)."""
        return len(self._learners)

    @property
    def names(self) -> list[str]:
        """The GVFs' names, in order."""
        return [g.name for g in self.gvfs]

    @property
    def diverged(self) -> np.ndarray:
        """Per GVF: whether it diverged (stopped learning, predictions NaN)."""
        out = np.zeros(len(self.gvfs), dtype=bool)
        for m, learner in zip(self._members, self._learners, strict=True):
            out[m] = learner.diverged
        return out

    @property
    def diverged_at(self) -> np.ndarray:
        """Per GVF: the state index at which it diverged, -1 if it has not."""
        out = np.full(len(self.gvfs), -1, dtype=np.int64)
        for m, learner in zip(self._members, self._learners, strict=True):
            out[m] = learner.diverged_at
        return out

    @property
    def weights(self) -> np.ndarray:
        """Dense copy of every GVF's weights, shape (n_features, n_gvfs)."""
        out = np.empty((self.n_features, len(self.gvfs)))
        for m, learner in zip(self._members, self._learners, strict=True):
            out[:, m] = learner.weights
        return out

    def start(self, indices: IndicesLike, values: object = None) -> np.ndarray:
        """Enter a first state; returns every GVF's prediction, shape (n_gvfs,)."""
        out = np.empty(len(self.gvfs))
        for m, learner in zip(self._members, self._learners, strict=True):
            out[m] = learner.start(indices, values)
        return out

    def step(
        self, signals: Mapping[str, float], indices: IndicesLike, values: object = None
    ) -> np.ndarray:
        """Learn from one transition; returns every GVF's prediction, shape (n_gvfs,)."""
        out = np.empty(len(self.gvfs))
        for m, learner in zip(self._members, self._learners, strict=True):
            first = self.gvfs[m[0]]
            cs = [self.gvfs[i].cumulant_of(signals) for i in m]
            out[m] = learner.step(cs, first.gamma_of(signals), indices, values)
        return out

    def run(self, indices: IndicesLike, signals: object, values: object = None) -> np.ndarray:
        """A whole stream, one compiled call per shared trace; returns (T, n_gvfs)."""
        n_steps = _n_rows(signals)
        out = np.empty((n_steps, len(self.gvfs)))
        for m, learner in zip(self._members, self._learners, strict=True):
            first = self.gvfs[m[0]]
            cs = np.column_stack(
                [_column(signals, self.gvfs[i].cumulant, self.gvfs[i].name) for i in m]
            )
            out[:, m] = learner.run(indices, cs, first.gamma_series(signals, n_steps), values)
        return out

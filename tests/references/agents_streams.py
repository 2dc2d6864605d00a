"""Helpers for the agents tests: random sparse streams, their dense form, stepping a learner."""

import numpy as np

from agents import _kernels as kn
from references.td import dense_features


def make_stream(rng, n, n_steps, m, real=False, gamma_kind="const", gamma=0.9):
    """Random (T, m) indices (repeats allowed), values, cumulants and per-step gammas."""
    idx = rng.integers(0, n, size=(n_steps, m))
    vals = rng.uniform(0.1, 1.0, size=(n_steps, m)) if real else None
    cum = rng.normal(size=n_steps)
    if gamma_kind == "const":
        gam = np.full(n_steps, gamma)
    else:
        gam = rng.choice([0.0, 0.5, 0.9, 1.0], size=n_steps)
    return idx, vals, cum, gam


def dense_stream(n, idx, vals):
    return np.array(
        [dense_features(n, idx[t], None if vals is None else vals[t]) for t in range(len(idx))]
    )


def set_renorm(learner, threshold):
    """Make a learner start trace epochs more often (to exercise the epoch bookkeeping)."""
    state = getattr(learner, "_core", learner)._state
    state.st[:, kn.SCALARS, kn.RENORM] = threshold


def step_through(learner, idx, vals, cum, gam):
    """Predictions and weights after every state, from start/step."""
    row = (lambda t: None) if vals is None else (lambda t: vals[t])
    preds = [learner.start(idx[0], row(0))]
    weights = [learner.weights]
    for t in range(1, len(idx)):
        preds.append(learner.step(cum[t], gam[t], idx[t], row(t)))
        weights.append(learner.weights)
    return np.array(preds), np.array(weights)

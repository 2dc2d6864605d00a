"""Slow, obviously-correct references for true online TD(lambda) on dense feature vectors.

- ``dense_features``: a sparse state as a dense vector (repeated indices add up).
- ``true_online_td``: the plain dense true online TD(lambda) (van Seijen et al., JMLR 2016),
  state-dependent gamma, per-step alpha.
- ``online_lambda_return``: the online lambda-return algorithm (the forward view): for every
  horizon h, rerun all updates 0..h-1 towards the truncated lambda-returns G^{lambda|h}_k,
  bootstrapping each state j from the final weights of horizon j - 1. O(T^2) updates.
- ``realised_return``: G_t = C_{t+1} + gamma_{t+1} C_{t+2} + ... summed forwards, O(T^2).
"""

from __future__ import annotations

import numpy as np

__all__ = ["dense_features", "online_lambda_return", "realised_return", "true_online_td"]


def dense_features(n, indices, values=None):
    phi = np.zeros(n)
    vals = np.ones(len(indices)) if values is None else np.asarray(values, dtype=float)
    np.add.at(phi, np.asarray(indices, dtype=np.int64), vals)
    return phi


def true_online_td(phis, cumulants, gammas, alphas, lam, theta0=None, keep_weights=True):
    """Dense true online TD(lambda) over one episode, states phis[0..T-1].

    cumulants[t] / gammas[t] belong to entering state t; alphas[t] is the step size used for
    the update of state t; theta0 the initial weights (zeros). ``phis`` needs only ``shape``
    and ``phis[t]``. Returns (predictions (T,), weights after each state (T, n)), or the final
    weights (n,) alone if not ``keep_weights``.
    """
    n_steps, n = phis.shape
    theta = np.zeros(n) if theta0 is None else np.array(theta0, dtype=float)
    e = np.zeros(n)
    preds = np.empty(n_steps)
    thetas = np.empty((n_steps, n)) if keep_weights else None
    preds[0] = theta @ phis[0]
    if keep_weights:
        thetas[0] = theta
    v_old = preds[0]
    for t in range(n_steps - 1):
        x, x_next = phis[t], phis[t + 1]
        v = theta @ x
        v_next = theta @ x_next
        delta = cumulants[t + 1] + gammas[t + 1] * v_next - v
        gl = gammas[t] * lam
        e = gl * e + alphas[t] * (1.0 - gl * (e @ x)) * x
        theta = theta + (delta + v - v_old) * e - alphas[t] * (v - v_old) * x
        v_old = v_next
        preds[t + 1] = theta @ x_next
        if keep_weights:
            thetas[t + 1] = theta
    return preds, (thetas if keep_weights else theta)


def online_lambda_return(phis, cumulants, gammas, alphas, lam):
    """Forward view: the weights theta_h = theta^h_h for every horizon h = 0..T-1."""
    n_steps, n = phis.shape
    finals = [np.zeros(n)]
    for h in range(1, n_steps):
        # V_j = theta_{j-1} . phi_j, from the final weights of earlier horizons
        boot = [None] + [finals[j - 1] @ phis[j] for j in range(1, h + 1)]
        returns = np.empty(h)
        returns[h - 1] = cumulants[h] + gammas[h] * boot[h]
        for k in range(h - 2, -1, -1):
            returns[k] = cumulants[k + 1] + gammas[k + 1] * (
                (1.0 - lam) * boot[k + 1] + lam * returns[k + 1]
            )
        theta = np.zeros(n)
        for k in range(h):
            theta = theta + alphas[k] * (returns[k] - theta @ phis[k]) * phis[k]
        finals.append(theta)
    return np.array(finals)


def realised_return(cumulants, gammas):
    """G_t = sum_k (prod_{j=t+1}^{t+k} gamma_j) C_{t+k+1}, over the available stream."""
    n_steps = len(cumulants)
    out = np.zeros(n_steps)
    for t in range(n_steps):
        weight = 1.0
        for k in range(t + 1, n_steps):
            out[t] += weight * cumulants[k]
            weight *= gammas[k]
    return out

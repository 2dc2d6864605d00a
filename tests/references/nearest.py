"""Brute-force nearest prototypes for Kanerva and selective Kanerva coding, for the tests."""

from __future__ import annotations

import numpy as np


def unit_scale(x, low, high):
    """The documented scaling into the unit cube: clip((x - low) * (1 / (high - low)), 0, 1)."""
    inv = 1.0 / (np.asarray(high, dtype=np.float64) - np.asarray(low, dtype=np.float64))
    return np.clip((np.asarray(x, dtype=np.float64) - low) * inv, 0.0, 1.0)


def squared_distances(prototypes, u, dtype=np.float64):
    """Squared distances, summing dimension 0 first, in ``dtype`` (prototypes (K, d))."""
    p = np.asarray(prototypes).astype(dtype)
    u = np.asarray(u, dtype=np.float64).astype(dtype)
    acc = np.zeros(p.shape[0], dtype=dtype)
    for j in range(p.shape[1]):
        diff = p[:, j] - u[j]
        acc += diff * diff
    return acc


def nearest(prototypes, u, c, dtype=np.float64):
    """Indices of the c nearest prototypes sorted by (distance, index): a full sort."""
    dist = squared_distances(prototypes, u, dtype)
    order = sorted(range(len(dist)), key=lambda i: (dist[i], i))
    return np.array(order[:c], dtype=np.int64)


def within_radius(prototypes, u, radius):
    """Ascending indices of the prototypes with squared distance < radius ** 2."""
    dist = squared_distances(prototypes, u, np.float64)
    return np.array([i for i in range(len(dist)) if dist[i] < radius * radius], dtype=np.int64)

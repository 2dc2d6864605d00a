"""The learner benchmark's dense baseline is the dense algorithm; its report renders."""

import numpy as np
from references.td import dense_features, true_online_td

from bento_gym.bench import learner as bench


def test_dense_baseline_equals_the_reference(rng):
    n, n_steps, m = 60, 300, 4
    idx = rng.integers(0, n, size=(n_steps, m))
    vals = rng.uniform(0.1, 1.0, size=(n_steps, m))
    cum = rng.normal(size=n_steps)
    dense = bench._Dense(n, 0.02)
    preds = [dense.step(0.0, idx[0], vals[0])]
    preds += [dense.step(cum[t], idx[t], vals[t]) for t in range(1, n_steps)]
    phis = np.array([dense_features(n, idx[t], vals[t]) for t in range(n_steps)])
    gam = np.full(n_steps, bench.GAMMA)
    ref, thetas = true_online_td(phis, cum, gam, np.full(n_steps, 0.02), bench.LAMBDA)
    np.testing.assert_allclose(preds, ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(dense.theta, thetas[-1], rtol=1e-9, atol=1e-12)


def test_report_lists_every_row_and_the_target():
    cell = {"median_us": 1.0, "p99_us": 2.0, "max_us": 3.0, "n": 10}
    rows = [
        {"n_features": n, "active": 32, "sparse step": cell, "sparse run": cell, "dense step": cell}
        for n in (10**3, 10**6)
    ]
    result = {
        "gamma": 0.9,
        "lambda": 0.99,
        "rows": rows,
        "target": {
            "n_features": 10**6,
            "active": 32,
            "limit_us": 3.0,
            "median_us": 1.0,
            "meets": True,
            "run_us": 0.5,
            "over_run": 2.0,
            "over_run_limit": 1.5,
        },
        "sparse_run_ratio_largest_to_smallest": {"32": 1.0},
        "max_abs_diff_sparse_vs_dense": 1e-12,
    }
    text = bench.report(result)
    assert "1,000,000" in text and "(meets)" in text and len(text.splitlines()) == 2 + 2 + 3
    assert "2.00x the compiled run per step (0.50 us, goal <= 1.5x)" in text

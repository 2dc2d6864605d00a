"""The Horde benchmark's numpy peer computes what the Horde does; its report renders."""

import numpy as np

from bento_gym.bench import horde as bench


def test_numpy_horde_predicts_what_the_horde_predicts():
    rng = np.random.default_rng(5)
    n, n_steps, m = 40, 300, 5
    idx = np.stack([rng.choice(n, m, replace=False) for _ in range(n_steps)]).astype(np.int64)
    horde = bench.make_horde(12, n, 0.1 / m)
    assert horde.n_traces == 5 and len(horde.gvfs) == 12
    peer = bench.NumpyHorde(horde.gvfs)
    signals = [{f"s{i}": float(rng.normal()) for i in range(3)} for _ in range(n_steps)]
    np.testing.assert_allclose(peer.start(idx[0]), horde.start(idx[0]), atol=1e-12)
    for t in range(1, n_steps):
        cums = np.array([signals[t][g.cumulant] for g in horde.gvfs])
        ours = horde.step(signals[t], idx[t])
        np.testing.assert_allclose(peer.step(cums, idx[t]), ours, rtol=1e-9, atol=1e-10)
    assert np.abs(ours).max() > 0.1  # the GVFs learned something


def test_report_renders_every_row_and_the_goal():
    row = {
        "gvfs": 10_000,
        "groups": 5,
        "median_ms": 4.0,
        "p99_ms": 6.0,
        "updates_per_s": 5e8,
        "numpy_median_ms": 200.0,
        "ours_vs_numpy": 50.0,
        "bound_ms": 2.0,
        "ours_vs_bound": 2.0,
    }
    rows = [dict(row, gvfs=1000), row]
    stream = {"label": "skc", "n_features": 8000, "active": 200, "rows": rows}
    result = {
        "gammas": list(bench.GAMMAS),
        "lambda": bench.LAMBDA,
        "copy_bandwidth_gb_s": 10.0,
        "streams": {"skc": stream | {"fits_ms": bench._fits(rows)}},
    }
    result["goal"] = bench._goal(result)
    assert result["goal"]["met"]
    text = bench.report(result)
    assert "10,000" in text and "(meets)" in text and "50.0x" in text
    assert result["streams"]["skc"]["fits_ms"]["33"]["linear_estimate"] == 82_500

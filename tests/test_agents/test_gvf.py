"""GVF and Horde: questions over signals, shared traces, batch against online."""

import numpy as np
import pandas as pd
import pytest
from references.agents_streams import dense_stream, make_stream
from references.td import dense_features, online_lambda_return, true_online_td

from agents import GVF, Horde, TrueOnlineTD


def _signals(rng, n_steps):
    return pd.DataFrame(
        {
            "shoulder_position": np.sin(np.arange(n_steps) / 9.0),
            "elbow_load": rng.normal(size=n_steps),
            "done": (rng.random(n_steps) < 0.05).astype(float),
        }
    )


def _until_done(signals):
    return 0.0 if signals["done"] else 0.9


def test_gvf_run_equals_its_online_steps_and_the_plain_learner(rng):
    idx, _, _, _ = make_stream(rng, 50, 300, 4)
    sig = _signals(rng, 300)
    batch = GVF("shoulder_position", gamma=0.9, lam=0.99, alpha=0.01, n_features=50).run(idx, sig)
    online = GVF("shoulder_position", gamma=0.9, lam=0.99, alpha=0.01, n_features=50)
    rows = sig.to_dict("records")
    stepped = [online.start(idx[0])] + [online.step(rows[t], idx[t]) for t in range(1, 300)]
    np.testing.assert_array_equal(batch, stepped)
    plain = TrueOnlineTD(50, alpha=0.01, lam=0.99).run(
        idx, sig["shoulder_position"].to_numpy(), 0.9
    )
    np.testing.assert_array_equal(batch, plain)


def test_gamma_as_a_function_of_the_signals(rng):
    idx, _, _, _ = make_stream(rng, 20, 200, 3)
    sig = _signals(rng, 200)
    mapping = {k: sig[k].to_numpy() for k in sig.columns}
    preds = GVF("elbow_load", gamma=_until_done, lam=0.9, alpha=0.05, n_features=20).run(
        idx, mapping
    )
    gam = np.where(sig["done"].to_numpy() > 0, 0.0, 0.9)
    phis = np.array([dense_features(20, r) for r in idx])
    ref, _ = true_online_td(phis, sig["elbow_load"].to_numpy(), gam, np.full(200, 0.05), 0.9)
    np.testing.assert_allclose(preds, ref, rtol=1e-9, atol=1e-9)


def test_horde_shares_traces_and_equals_separate_gvfs(rng):
    idx, vals, _, _ = make_stream(rng, 40, 250, 5, real=True)
    sig = _signals(rng, 250)
    names = ["shoulder_position", "elbow_load"]
    horde = Horde.for_signals(
        names, gammas=[0.9, 0.5, _until_done], lam=0.95, alpha=0.02, n_features=40
    )
    assert horde.n_traces == 3 and len(horde.gvfs) == 6
    out = horde.run(idx, sig, vals)
    assert out.shape == (250, 6)
    for j, gvf in enumerate(horde.gvfs):
        alone = GVF(gvf.cumulant, gamma=gvf.gamma, lam=gvf.lam, alpha=gvf.alpha, n_features=40).run(
            idx, sig, vals
        )
        np.testing.assert_array_equal(out[:, j], alone)
        np.testing.assert_array_equal(horde.weights[:, j], _weights_of(gvf, idx, sig, vals))
    online = Horde.for_signals(
        names, gammas=[0.9, 0.5, _until_done], lam=0.95, alpha=0.02, n_features=40
    )
    rows = sig.to_dict("records")
    stepped = [online.start(idx[0], vals[0])]
    stepped += [online.step(rows[t], idx[t], vals[t]) for t in range(1, 250)]
    np.testing.assert_array_equal(np.array(stepped), out)
    assert not horde.diverged.any() and (horde.diverged_at == -1).all()


def _weights_of(gvf, idx, sig, vals):
    alone = GVF(
        gvf.cumulant, gamma=gvf.gamma, lam=gvf.lam, alpha=gvf.alpha, n_features=gvf.n_features
    )
    alone.run(idx, sig, vals)
    return alone.weights


def test_horde_over_all_signals_at_several_time_scales(rng):
    signals = [f"s{i}" for i in range(25)]
    sig = pd.DataFrame(rng.normal(size=(120, 25)), columns=signals)
    idx, _, _, _ = make_stream(rng, 300, 120, 8)
    horde = Horde.for_signals(
        signals, gammas=[0.0, 0.5, 0.9], lam=0.9, alpha=0.1 / 8, n_features=300
    )
    assert horde.n_traces == 3
    out = horde.run(idx, sig)
    j = horde.names.index("s7@0.9")
    alone = TrueOnlineTD(300, alpha=0.1 / 8, lam=0.9).run(idx, sig["s7"].to_numpy(), 0.9)
    np.testing.assert_array_equal(out[:, j], alone)


def test_bad_questions_and_signals_fail_with_their_names(rng):
    with pytest.raises(TypeError, match="cumulant"):
        GVF(3, gamma=0.9, lam=0.9, alpha=0.1, n_features=10)
    with pytest.raises(ValueError, match="gamma"):
        GVF("a", gamma=1.5, lam=0.9, alpha=0.1, n_features=10)
    with pytest.raises(ValueError, match="alpha"):
        GVF("a", gamma=0.9, lam=0.9, alpha=0.0, n_features=10)
    with pytest.raises(ValueError, match="n_features"):
        GVF("a", gamma=0.9, lam=0.9, alpha=0.1, n_features=0)
    gvf = GVF("a", gamma=0.9, lam=0.9, alpha=0.1, n_features=10)
    with pytest.raises(ValueError, match="'a'"):
        gvf.run(np.zeros((3, 1), np.int64), {"b": np.zeros(3)})
    gvf.start([1])
    with pytest.raises(ValueError, match="'a'"):
        gvf.step({"b": 1.0}, [2])
    bad_gamma = GVF("a", gamma=lambda s: 2.0, lam=0.9, alpha=0.1, n_features=10)
    with pytest.raises(ValueError, match="gamma"):
        bad_gamma.run(np.zeros((3, 1), np.int64), {"a": np.zeros(3)})
    with pytest.raises(ValueError, match="n_features"):
        Horde(
            [
                GVF("a", gamma=0.9, lam=0.9, alpha=0.1, n_features=10),
                GVF("a", gamma=0.9, lam=0.9, alpha=0.1, n_features=11),
            ]
        )
    with pytest.raises(ValueError, match="gvfs"):
        Horde([])


def test_horde_gvfs_hold_no_weights_of_their_own(rng):
    horde = Horde.for_signals(["a", "b"], gammas=[0.9], lam=0.9, alpha=0.1, n_features=1000)
    assert all(g._learner is None for g in horde.gvfs)


def _two_group_horde(n):
    """GVFs on "a" at gamma 0.9 (one trace group), then "b" at 0.5 (a later group)."""
    return Horde(
        [
            GVF("a", gamma=0.9, lam=0.9, alpha=0.1, n_features=n),
            GVF("b", gamma=0.5, lam=0.9, alpha=0.1, n_features=n),
        ]
    )


def test_horde_step_is_atomic_a_later_group_rejecting_changes_no_group(rng):
    idx, _, _, _ = make_stream(rng, 10, 40, 3)
    horde, clean = _two_group_horde(10), _two_group_horde(10)
    assert horde.n_traces == 2
    horde.start(idx[0])
    clean.start(idx[0])
    for t in range(1, 20):
        signals = {"a": float(t % 3), "b": 1.0}
        horde.step(signals, idx[t])
        clean.step(signals, idx[t])
    before = horde.weights
    with pytest.raises(ValueError, match="cumulant"):
        horde.step({"a": 1.0, "b": float("nan")}, idx[20])
    with pytest.raises(ValueError, match="'b'"):
        horde.step({"a": 1.0}, idx[20])
    with pytest.raises(ValueError, match="indices"):
        horde.step({"a": 1.0, "b": 1.0}, [0, 10])
    np.testing.assert_array_equal(horde.weights, before)
    for t in range(20, 40):
        signals = {"a": 0.5, "b": float(t % 2)}
        np.testing.assert_array_equal(horde.step(signals, idx[t]), clean.step(signals, idx[t]))
    np.testing.assert_array_equal(horde.weights, clean.weights)


def _nexting_horde(n, per_active, signals):
    gammas = [0.0, 0.5, 0.9, 0.97]
    gvfs = [
        GVF(s, gamma=g, lam=0.9, alpha=0.2, n_features=n, alpha_per_active=per_active)
        for g in gammas
        for s in signals
    ]
    # a fifth group differing only in alpha
    gvfs += [GVF(s, gamma=0.9, lam=0.9, alpha=0.05, n_features=n) for s in signals[:2]]
    return Horde(gvfs[::-1])  # groups interleaved with the caller's order reversed


@pytest.mark.parametrize("real", [False, True])
@pytest.mark.parametrize("per_active", [False, True])
def test_every_horde_gvf_equals_an_independent_learner(rng, real, per_active):
    n, n_steps, m = 60, 400, 6
    signals = ["s0", "s1", "s2"]
    idx, vals, _, _ = make_stream(rng, n, n_steps, m, real)
    sig = pd.DataFrame(rng.normal(size=(n_steps, 3)), columns=signals)
    horde = _nexting_horde(n, per_active, signals)
    assert horde.n_traces == 5
    rows = sig.to_dict("records")
    row = (lambda t: None) if vals is None else (lambda t: vals[t])
    stepped = [horde.start(idx[0], row(0))]
    for t in range(1, n_steps):
        pred = horde.step(rows[t], idx[t], row(t))
        np.testing.assert_array_equal(horde.predict(idx[t], row(t)), pred)
        stepped.append(pred)
    stepped = np.array(stepped)
    whole = _nexting_horde(n, per_active, signals)
    np.testing.assert_array_equal(whole.run(idx, sig, vals), stepped)
    weights = horde.weights
    np.testing.assert_array_equal(whole.weights, weights)
    for j, gvf in enumerate(horde.gvfs):
        alone = TrueOnlineTD(n, alpha=gvf.alpha, lam=gvf.lam, alpha_per_active=per_active)
        if gvf.alpha != 0.2:
            alone = TrueOnlineTD(n, alpha=gvf.alpha, lam=gvf.lam)
        preds = alone.run(idx, sig[gvf.cumulant].to_numpy(), gvf.gamma, vals)
        np.testing.assert_allclose(stepped[:, j], preds, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(weights[:, j], alone.weights, rtol=1e-12, atol=1e-12)


def test_horde_equals_the_forward_view(rng):
    n, n_steps, m = 7, 18, 3
    idx, vals, _, _ = make_stream(rng, n, n_steps, m, real=True)
    sig = pd.DataFrame(rng.normal(size=(n_steps, 2)), columns=["a", "b"])
    horde = Horde.for_signals(["a", "b"], gammas=[0.6, 0.9], lam=0.8, alpha=0.1, n_features=n)
    row = sig.to_dict("records")
    horde.start(idx[0], vals[0])
    thetas = [horde.weights]
    for t in range(1, n_steps):
        horde.step(row[t], idx[t], vals[t])
        thetas.append(horde.weights)
    thetas = np.array(thetas)
    phis = dense_stream(n, idx, vals)
    for j, gvf in enumerate(horde.gvfs):
        gam = np.full(n_steps, gvf.gamma)
        forward = online_lambda_return(phis, sig[gvf.cumulant].to_numpy(), gam,
                                       np.full(n_steps, 0.1), 0.8)  # fmt: skip
        np.testing.assert_allclose(thetas[:, :, j], forward, rtol=1e-9, atol=1e-9)

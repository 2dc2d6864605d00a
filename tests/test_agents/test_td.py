"""TrueOnlineTD / SharedTraceTD against the forward view and the dense algorithm."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from references.agents_streams import dense_stream, make_stream, set_renorm, step_through
from references.td import dense_features, online_lambda_return, true_online_td

from agents import SharedTraceTD, TrueOnlineTD
from agents.config import RENORM_BELOW

TOL = {"rtol": 1e-9, "atol": 1e-9}


def _alphas(alpha, idx, per_active):
    m = idx.shape[1]
    return np.full(len(idx), alpha / m if per_active else alpha)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 9),
    n_steps=st.integers(2, 24),
    m=st.integers(1, 4),
    lam=st.sampled_from([0.0, 0.3, 0.9, 0.99, 1.0]),
    gamma=st.sampled_from([0.0, 0.5, 0.9, 1.0, "per-step"]),
    alpha=st.sampled_from([0.01, 0.1, 0.5]),
    real=st.booleans(),
    per_active=st.booleans(),
    renorm=st.sampled_from([RENORM_BELOW, 0.3, 0.7]),
)
def test_weights_equal_the_online_lambda_return_forward_view(
    seed, n, n_steps, m, lam, gamma, alpha, real, per_active, renorm
):
    rng = np.random.default_rng(seed)
    kind = "per-step" if gamma == "per-step" else "const"
    idx, vals, cum, gam = make_stream(
        rng, n, n_steps, m, real, kind, 0.0 if kind != "const" else gamma
    )
    # keep alpha * |x|^2 <= alpha (repeats can make |x|^2 = m^2): a stable, comparable run
    alpha = alpha / m
    learner = TrueOnlineTD(
        n, alpha=alpha * (m if per_active else 1), lam=lam, alpha_per_active=per_active
    )
    set_renorm(learner, renorm)
    preds, weights = step_through(learner, idx, vals, cum, gam)
    phis = dense_stream(n, idx, vals)
    forward = online_lambda_return(phis, cum, gam, np.full(n_steps, alpha), lam)
    np.testing.assert_allclose(weights, forward, **TOL)
    np.testing.assert_allclose(preds, np.einsum("ti,ti->t", forward, phis), **TOL)


@pytest.mark.parametrize("lam", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("real", [False, True])
def test_dense_reference_is_the_forward_view(rng, lam, real):
    idx, vals, cum, gam = make_stream(rng, 6, 20, 3, real, "per-step")
    phis = dense_stream(6, idx, vals)
    alphas = np.full(20, 0.05)
    _, thetas = true_online_td(phis, cum, gam, alphas, lam)
    np.testing.assert_allclose(thetas, online_lambda_return(phis, cum, gam, alphas, lam), **TOL)


@pytest.mark.parametrize("renorm", [RENORM_BELOW, 0.5])
@pytest.mark.parametrize("real", [False, True])
def test_sparse_learner_matches_dense_on_a_wide_feature_vector(rng, renorm, real):
    n = 50_000
    hot = rng.choice(n, size=300, replace=False)  # revisited features, the rest rarely
    n_steps, m = 1500, 8
    idx = np.where(rng.random((n_steps, m)) < 0.7, rng.choice(hot, (n_steps, m)),
                   rng.integers(0, n, (n_steps, m)))  # fmt: skip
    vals = rng.uniform(0.1, 1, (n_steps, m)) if real else None
    cum = np.sin(np.arange(n_steps) / 17.0) + 0.1 * rng.normal(size=n_steps)
    gam = np.where(rng.random(n_steps) < 0.02, 0.0, 0.9)
    learner = TrueOnlineTD(n, alpha=0.05 / m, lam=0.99)
    set_renorm(learner, renorm)
    preds = learner.run(idx, cum, gam, vals)
    used, compact = np.unique(idx, return_inverse=True)
    compact = compact.reshape(idx.shape)
    phis = dense_stream(used.size, compact, vals)
    ref_preds, ref_thetas = true_online_td(phis, cum, gam, np.full(n_steps, 0.05 / m), 0.99)
    np.testing.assert_allclose(preds, ref_preds, **TOL)
    weights = learner.weights
    np.testing.assert_allclose(weights[used], ref_thetas[-1], **TOL)
    untouched = np.ones(n, bool)
    untouched[used] = False
    assert not weights[untouched].any()


def test_repeated_index_is_a_feature_value_of_two(rng):
    idx, _, cum, gam = make_stream(rng, 5, 30, 3)
    idx[:, 1] = idx[:, 0]
    vals = np.ones(idx.shape)
    vals[:, 0] = 2.0
    vals = vals[:, [0, 2]]
    binary = TrueOnlineTD(5, alpha=0.05, lam=0.9).run(idx, cum, gam)
    real = TrueOnlineTD(5, alpha=0.05, lam=0.9).run(idx[:, [0, 2]], cum, gam, vals)
    np.testing.assert_allclose(binary, real, rtol=1e-12, atol=1e-12)
    assert dense_features(3, [1, 1])[1] == 2.0


@pytest.mark.parametrize("real", [False, True])
def test_run_equals_step_by_step_and_chunks(rng, real):
    idx, vals, cum, gam = make_stream(rng, 40, 400, 5, real, "per-step")
    stepped, weights = step_through(TrueOnlineTD(40, alpha=0.02, lam=0.95), idx, vals, cum, gam)
    whole = TrueOnlineTD(40, alpha=0.02, lam=0.95)
    np.testing.assert_array_equal(whole.run(idx, cum, gam, vals), stepped)
    np.testing.assert_array_equal(whole.weights, weights[-1])
    chunked = TrueOnlineTD(40, alpha=0.02, lam=0.95)
    parts = [
        chunked.run(idx[a:b], cum[a:b], gam[a:b], None if vals is None else vals[a:b])
        for a, b in ((0, 1), (1, 150), (150, 400))
    ]
    np.testing.assert_array_equal(np.concatenate(parts), stepped)
    np.testing.assert_array_equal(chunked.weights, weights[-1])


def test_ragged_indices_equal_step_by_step_with_per_active_alpha(rng):
    n, n_steps = 30, 200
    lengths = rng.integers(0, 7, size=n_steps)
    lengths[0] = 3
    offsets = np.concatenate([[0], np.cumsum(lengths)])
    flat = rng.integers(0, n, size=offsets[-1])
    cum = rng.normal(size=n_steps)
    learner = TrueOnlineTD(n, alpha=0.1, lam=0.9, alpha_per_active=True)
    preds = learner.run((flat, offsets), cum, 0.8)
    ref = TrueOnlineTD(n, alpha=0.1, lam=0.9, alpha_per_active=True)
    rows = [flat[offsets[t] : offsets[t + 1]] for t in range(n_steps)]
    stepped = [ref.start(rows[0])] + [ref.step(cum[t], 0.8, rows[t]) for t in range(1, n_steps)]
    np.testing.assert_array_equal(preds, stepped)
    phis = np.array([dense_features(n, r) for r in rows])
    alphas = 0.1 / np.maximum(lengths, 1)
    ref_preds, _ = true_online_td(phis, cum, np.full(n_steps, 0.8), alphas, 0.9)
    np.testing.assert_allclose(preds, ref_preds, **TOL)
    # a per-state step size keeps the equivalence with the forward view
    forward = online_lambda_return(phis[:40], cum[:40], np.full(40, 0.8), alphas[:40], 0.9)
    np.testing.assert_allclose(preds[:40], np.einsum("ti,ti->t", forward, phis[:40]), **TOL)


def test_start_again_begins_a_new_episode(rng):
    idx, _, cum, gam = make_stream(rng, 8, 40, 2, gamma_kind="per-step")
    learner = TrueOnlineTD(8, alpha=0.1, lam=0.9)
    first = learner.run(idx[:20], cum[:20], gam[:20])
    second = [learner.start(idx[20])]
    second += [learner.step(cum[t], gam[t], idx[t]) for t in range(21, 40)]
    phis = dense_stream(8, idx, None)
    alphas = np.full(20, 0.1)
    ref1, thetas1 = true_online_td(phis[:20], cum[:20], gam[:20], alphas, 0.9)
    ref2, thetas2 = true_online_td(phis[20:], cum[20:], gam[20:], alphas, 0.9, thetas1[-1])
    np.testing.assert_allclose(np.concatenate([first, second]), np.concatenate([ref1, ref2]), **TOL)
    np.testing.assert_allclose(learner.weights, thetas2[-1], **TOL)
    assert learner.time == 39


def test_shared_trace_columns_equal_separate_learners(rng):
    idx, vals, _, gam = make_stream(rng, 25, 300, 4, True, "per-step")
    cums = rng.normal(size=(300, 3))
    shared = SharedTraceTD(25, alpha=0.03, lam=0.9, n_outputs=3)
    out = shared.run(idx, cums, gam, vals)
    for g in range(3):
        single = TrueOnlineTD(25, alpha=0.03, lam=0.9)
        np.testing.assert_array_equal(single.run(idx, cums[:, g], gam, vals), out[:, g])
        np.testing.assert_array_equal(single.weights, shared.weights[:, g])


def test_weights_is_a_copy_and_reading_it_changes_nothing(rng):
    idx, _, cum, gam = make_stream(rng, 10, 300, 3)
    a, b = TrueOnlineTD(10, alpha=0.05, lam=0.99), TrueOnlineTD(10, alpha=0.05, lam=0.99)
    set_renorm(a, 0.5)
    set_renorm(b, 0.5)
    a.run(idx[:150], cum[:150], gam[:150])
    b.run(idx[:150], cum[:150], gam[:150])
    w = a.weights
    w[:] = 99.0
    np.testing.assert_array_equal(a.run(idx[150:], cum[150:], gam[150:]),
                                  b.run(idx[150:], cum[150:], gam[150:]))  # fmt: skip


def test_divergence_is_flagged_not_raised():
    learner = TrueOnlineTD(4, alpha=50.0, lam=0.9)
    idx = np.tile(np.array([[0, 1, 2, 3]]), (200, 1))
    preds = learner.run(idx, np.ones(200), 0.9)
    assert learner.diverged
    at = learner.diverged_at
    assert at is not None and 0 < at < 200
    assert np.isfinite(preds[:at]).all() and np.isnan(preds[at:]).all()
    frozen = learner.weights
    assert np.isnan(learner.step(1.0, 0.9, [0, 1]))
    np.testing.assert_array_equal(learner.weights, frozen)


def test_divergence_of_one_column_leaves_the_others_learning(rng):
    idx, _, _, _ = make_stream(rng, 6, 100, 3)
    # alpha = 20 is unstable: only a column whose cumulant is exactly 0 stays finite (at 0)
    cums = np.column_stack([np.zeros(100), np.ones(100), np.zeros(100)])
    shared = SharedTraceTD(6, alpha=20.0, lam=0.9, n_outputs=3)
    out = shared.run(idx, cums, 0.9)
    assert shared.diverged.tolist() == [False, True, False]
    assert shared.diverged_at[1] > 0
    np.testing.assert_array_equal(out[:, [0, 2]], 0.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_features": 0}, "n_features"),
        ({"alpha": 0.0}, "alpha"),
        ({"alpha": -1.0}, "alpha"),
        ({"alpha": float("nan")}, "alpha"),
        ({"lam": 1.5}, "lam"),
        ({"lam": -0.1}, "lam"),
    ],
)
def test_bad_parameters_name_the_argument(kwargs, match):
    args = {"n_features": 10, "alpha": 0.1, "lam": 0.9} | kwargs
    with pytest.raises(ValueError, match=match):
        TrueOnlineTD(**args)


def test_bad_inputs_raise_value_errors_naming_them():
    learner = TrueOnlineTD(10, alpha=0.1, lam=0.9)
    with pytest.raises(ValueError, match="indices"):
        learner.start([3, 10])
    with pytest.raises(ValueError, match="step"):
        learner.step(0.0, 0.9, [1])
    learner.start([1, 2])
    with pytest.raises(ValueError, match="indices"):
        learner.step(0.0, 0.9, [-1])
    with pytest.raises(ValueError, match="gamma"):
        learner.step(0.0, 1.5, [1])
    with pytest.raises(ValueError, match="cumulant"):
        learner.step(float("nan"), 0.9, [1])
    with pytest.raises(TypeError, match="cumulant"):
        learner.step("high", 0.9, [1])
    with pytest.raises(ValueError, match="cumulants"):
        SharedTraceTD(10, alpha=0.1, lam=0.9, n_outputs=2).step([1.0, 2.0, 3.0], 0.9, [1])
    with pytest.raises(TypeError, match="indices"):
        learner.step(0.0, 0.9, [1.5])
    with pytest.raises(ValueError, match="values"):
        learner.step(0.0, 0.9, [1], [0.5])
    fresh = TrueOnlineTD(10, alpha=0.1, lam=0.9)
    with pytest.raises(ValueError, match="indices"):
        fresh.run(np.array([[0, 11]]), [0.0], 0.9)
    with pytest.raises(ValueError, match="gamma"):
        fresh.run(np.array([[0, 1]]), [0.0], [2.0])
    with pytest.raises(ValueError, match="cumulants"):
        fresh.run(np.array([[0, 1]]), [0.0, 1.0], 0.9)
    with pytest.raises(ValueError, match="offsets"):
        fresh.run((np.array([0, 1]), np.array([0, 3])), [0.0], 0.9)
    with pytest.raises(ValueError, match="values"):
        fresh.run(np.array([[0, 1]]), [0.0], 0.9, values=np.array([[1.0, np.inf]]))
    assert not fresh.started


def test_many_active_features_grow_the_buffers(rng):
    idx, vals, cum, gam = make_stream(rng, 9000, 60, 200, True)
    stepped, _ = step_through(TrueOnlineTD(9000, alpha=0.001, lam=0.99), idx, vals, cum, gam)
    np.testing.assert_array_equal(
        TrueOnlineTD(9000, alpha=0.001, lam=0.99).run(idx, cum, gam, vals), stepped
    )


def test_an_epoch_every_step_grows_the_history_in_run_and_step(rng):
    idx, _, cum, _ = make_stream(rng, 20, 3000, 2)
    stepped, weights = step_through(
        TrueOnlineTD(20, alpha=0.1, lam=0.0), idx, None, cum, np.full(3000, 0.9)
    )
    learner = TrueOnlineTD(20, alpha=0.1, lam=0.0)
    np.testing.assert_array_equal(learner.run(idx, cum, 0.9), stepped)
    np.testing.assert_array_equal(learner.weights, weights[-1])
    assert learner._core._state.hist.shape[0] >= 3000


def test_divergence_is_flagged_at_the_documented_bound(rng):
    from agents.config import DIVERGENCE_FACTOR

    n_steps = 120
    idx, _, cum, gam = make_stream(rng, 5, n_steps, 3)
    cum = 3.0 * cum
    learner = TrueOnlineTD(5, alpha=1.5, lam=0.9)  # unstable: alpha |x|^2 >= 1.5
    preds = learner.run(idx, cum, gam)
    with np.errstate(all="ignore"):
        ref, _ = true_online_td(dense_stream(5, idx, None), cum, gam, np.full(n_steps, 1.5), 0.9)
    seen = np.concatenate([[0.0], np.maximum.accumulate(np.abs(cum[1:]))])
    bad = ~np.isfinite(ref) | (np.abs(ref) > DIVERGENCE_FACTOR * (1.0 + seen))
    first = int(np.argmax(bad))
    assert bad.any() and first > 5 and learner.diverged_at == first
    np.testing.assert_allclose(preds[:first], ref[:first], rtol=1e-9)
    assert np.isnan(preds[first:]).all()


def test_parameters_after_the_first_are_keyword_only():
    from agents import GVF, Horde

    with pytest.raises(TypeError):
        TrueOnlineTD(10, 0.99, 0.001)  # lam and alpha swapped: refused, not learned
    with pytest.raises(TypeError):
        SharedTraceTD(10, 0.1, 0.9)
    with pytest.raises(TypeError):
        GVF("a", 0.9, 0.99, 0.01, 10)
    with pytest.raises(TypeError):
        Horde.for_signals(["a"], [0.9], 0.9, 0.1, 10)
    assert TrueOnlineTD(10, lam=0.99, alpha=0.001).alpha == 0.001


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"n_features": 2.0}, TypeError, "n_features"),
        ({"alpha": "0.1"}, TypeError, "alpha"),
        ({"lam": None}, TypeError, "lam"),
        ({"alpha_per_active": 1}, TypeError, "alpha_per_active"),
        ({"n_outputs": 0}, ValueError, "n_outputs"),
    ],
)
def test_wrong_types_raise_type_errors_bad_values_value_errors(kwargs, error, match):
    args = {"alpha": 0.1, "lam": 0.9} | kwargs
    n = args.pop("n_features", 10)
    with pytest.raises(error, match=match):
        SharedTraceTD(n, **args)


def test_no_cache_variable_turns_the_kernel_cache_off():
    import os
    import subprocess
    import sys

    code = "from agents.config import CACHE; print(CACHE)"
    env = dict(os.environ, BENTO_GYM_NO_CACHE="1")
    env.pop("NUMBA_BOUNDSCHECK", None)
    off = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    env["BENTO_GYM_NO_CACHE"] = "0"
    on = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert off.stdout.strip() == "False" and on.stdout.strip() == "True"


@pytest.mark.parametrize("real", [False, True])
def test_predict_is_the_next_steps_old_prediction_and_changes_nothing(rng, real):
    idx, vals, cum, gam = make_stream(rng, 12, 300, 3, real, "per-step")
    row = (lambda t: None) if vals is None else (lambda t: vals[t])
    probe = TrueOnlineTD(12, alpha=0.05, lam=0.95)
    plain = TrueOnlineTD(12, alpha=0.05, lam=0.95)
    set_renorm(probe, 0.5)  # frequent epochs: predict must catch rows up without writing
    set_renorm(plain, 0.5)
    assert probe.start(idx[0], row(0)) == plain.start(idx[0], row(0))
    for t in range(1, 300):
        got = probe.step(cum[t], gam[t], idx[t], row(t))
        assert got == plain.step(cum[t], gam[t], idx[t], row(t))
        # the current state's prediction is the old prediction the next step uses
        assert probe.predict(idx[t], row(t)) == got
        other = idx[(7 * t) % 300]
        other_val = row((7 * t) % 300)
        phi = dense_features(12, other, other_val)
        np.testing.assert_allclose(probe.predict(other, other_val), probe.weights @ phi,
                                   rtol=1e-12, atol=1e-12)  # fmt: skip
    np.testing.assert_array_equal(probe.weights, plain.weights)
    assert probe.time == plain.time


def test_predict_checks_its_input_and_is_nan_once_diverged():
    learner = TrueOnlineTD(4, alpha=50.0, lam=0.9)
    with pytest.raises(ValueError, match="indices"):
        learner.predict([4])
    learner.run(np.tile(np.array([[0, 1, 2, 3]]), (200, 1)), np.ones(200), 0.9)
    assert learner.diverged and np.isnan(learner.predict([0]))

"""RLS (Algorithm 1) against closed-form oracles."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ideomotor_ctrl import rls


def ridge_oracle(X, Y, lam, eta, W0):
    """Exponentially weighted ridge with prior P0 = eta I around W0, after len(X) samples."""
    t = len(X)
    w = lam ** np.arange(t - 1, -1, -1)
    A = (Y * w[:, None]).T @ Y + lam**t / eta * np.eye(Y.shape[1])
    B = (X * w[:, None]).T @ Y + lam**t / eta * W0
    return np.linalg.solve(A.T, B.T).T


@pytest.mark.parametrize("lam,eta,m", [(1.0, 1.0, 1), (0.95, 0.5, 2), (0.9, 10.0, 3)])
def test_rls_equals_weighted_ridge_at_every_step(lam, eta, m):
    rng = np.random.default_rng(1)
    n, T = 6, 120
    Y = rng.normal(size=(T, n))
    X = Y @ rng.normal(size=(n, m)) + 0.1 * rng.normal(size=(T, m))
    W0 = rng.normal(size=(m, n))
    P, W = eta * np.eye(n), W0.copy()
    ws = rls.RLSWorkspace(n)
    for t in range(T):
        rls.rls_step(P, W, X[t], Y[t], mu=0.0, lam=lam, work=ws)
        ref = ridge_oracle(X[: t + 1], Y[: t + 1], lam, eta, W0)
        assert np.abs(W - ref).max() <= 1e-9 * max(1.0, np.abs(ref).max())


def test_single_output_vector_weights():
    rng = np.random.default_rng(2)
    P1, P2 = np.eye(4), np.eye(4)
    w, W = np.zeros(4), np.zeros((1, 4))
    for _ in range(50):
        y, x = rng.normal(size=4), rng.normal()
        rls.rls_step(P1, w, x, y, mu=1e-3, lam=0.99)
        rls.rls_step(P2, W, np.array([x]), y, mu=1e-3, lam=0.99)
    np.testing.assert_allclose(w, W[0], rtol=1e-12)


@pytest.mark.parametrize("regularizer", rls.REGULARIZERS)
def test_P_stays_symmetric_positive_definite_over_long_runs(regularizer):
    rng = np.random.default_rng(3)
    n = 20
    P, W = np.eye(n), np.zeros((1, n))
    basis = rng.normal(size=(n, 3))  # poorly exciting data: 3 directions of 20
    for _ in range(5000):
        y = basis @ rng.normal(size=3)
        rls.rls_step(P, W, np.array([y.sum()]), y, mu=1e-6, lam=0.9, regularizer=regularizer)
    assert np.array_equal(P, P.T)
    assert np.linalg.eigvalsh(P).min() > 0
    assert np.isfinite(W).all()


def test_first_order_form_loses_definiteness_where_safe_form_does_not():
    """The paper's reading 6 (docs/readings.rst): mu eta > 1 makes P - mu P^2 negative definite
    at once."""
    y = np.ones(3) / np.sqrt(3)
    P, W = 1e4 * np.eye(3), np.zeros((1, 3))
    with pytest.raises(rls.NumericalFault):
        rls.rls_step(P, W, np.array([1.0]), y, mu=1e-3, lam=0.99, regularizer="first-order")
    assert np.array_equal(P, 1e4 * np.eye(3)) and not W.any()  # nothing written
    rls.rls_step(P, W, np.array([1.0]), y, mu=1e-3, lam=0.99, regularizer="safe")
    assert np.linalg.eigvalsh(P).min() > 0


def test_exact_regularizer_is_the_inverse_form():
    rng = np.random.default_rng(4)
    A = rng.normal(size=(5, 5))
    P0 = A @ A.T + np.eye(5)
    y = rng.normal(size=5)
    mu, lam = 0.05, 0.97
    P, W = P0.copy(), np.zeros((1, 5))
    rls.rls_step(P, W, np.array([1.0]), y, mu=mu, lam=lam, regularizer="exact")
    P1 = np.linalg.inv(np.linalg.inv(P0) + mu * np.eye(5))
    expect = np.linalg.inv(lam * np.linalg.inv(P1) + np.outer(y, y))
    np.testing.assert_allclose(P, expect, rtol=1e-10)


def test_gain_is_pure_and_matches_the_step():
    rng = np.random.default_rng(5)
    A = rng.normal(size=(8, 8))
    P = A @ A.T / 8 + np.eye(8)
    W = rng.normal(size=(2, 8))
    y, x = rng.normal(size=8), rng.normal(size=2)
    P_before = P.copy()
    g, denom, *_ = rls.gain(P, y, 1e-3, 0.9)
    assert np.array_equal(P, P_before)
    expect = W + np.outer(x - W @ y, g / denom)
    rls.rls_step(P, W, x, y, mu=1e-3, lam=0.9)
    np.testing.assert_allclose(W, expect, rtol=1e-12)


def test_gain_of_a_workspace_is_its_own_object_with_the_pure_gain_s_values():
    """With a workspace, gain() fills the workspace's Gain (no object a tick), whose values are
    those of the pure gain() bit for bit, for each form of line 1; it unpacks like a tuple."""
    rng = np.random.default_rng(6)
    A = rng.normal(size=(8, 8))
    P = A @ A.T / 8 + np.eye(8)
    y = rng.normal(size=8)
    work = rls.RLSWorkspace(8)
    for mu, regularizer in [(0.0, "safe"), (1e-3, "first-order"), (0.5, "exact")]:
        pure = rls.gain(P, y, mu, 0.9, regularizer)
        k = rls.gain(P, y, mu, 0.9, regularizer, work)
        assert k is work.gain and k.g is work.g and k.form == pure.form
        assert k.denom == pure.denom and np.array_equal(k.g, pure.g)
        g, denom, form, factor = k
        assert (g, denom, form, factor) == (k.g, k.denom, k.form, k.factor)


def test_non_finite_target_writes_nothing():
    P, W = np.eye(3), np.ones((1, 3))
    with pytest.raises(rls.NumericalFault):
        rls.rls_step(P, W, np.array([np.nan]), np.ones(3), mu=0.0, lam=1.0)
    assert np.array_equal(P, np.eye(3)) and np.array_equal(W, np.ones((1, 3)))


def test_overflowing_P_is_a_numerical_fault_that_writes_nothing():
    # P near overflow: line 1's first-order form P y - mu P (P y) overflows.  The step ends
    # in the fault and warns nothing (pytest turns the package's RuntimeWarnings into errors).
    P, W = 1e200 * np.eye(3), np.ones((1, 3))
    with pytest.raises(rls.NumericalFault, match="denominator"):
        rls.rls_step(P, W, np.ones(1), np.ones(3), mu=1e-6, lam=1.0, regularizer="first-order")
    assert np.array_equal(P, 1e200 * np.eye(3)) and np.array_equal(W, np.ones((1, 3)))


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 1.0), st.floats(1e-3, 1e3), st.integers(0, 10_000),
       st.sampled_from([0.0, 1e-4]))
def test_symmetrized_P_is_exactly_symmetric(lam, eta, seed, mu):
    rng = np.random.default_rng(seed)
    P, W = eta * np.eye(5), np.zeros((1, 5))
    for k in range(20):
        rls.rls_step(P, W, rng.normal(size=1), rng.normal(size=5), mu=mu * (k % 3 == 0),
                     lam=lam, regularizer="safe")
        assert np.array_equal(P, P.T)


def test_lms_converges_to_least_squares():
    rng = np.random.default_rng(6)
    w_true = np.array([[1.0, -2.0, 0.5]])
    W = np.zeros((1, 3))
    for _ in range(3000):
        y = rng.normal(size=3)
        rls.lms_step(W, w_true @ y, y, rate=0.05)
    np.testing.assert_allclose(W, w_true, atol=1e-6)


def test_covariance_reset_replaces_an_indefinite_P():
    P = np.diag([1.0, -1.0, 1.0])  # indefinite along e_1: y'Py = -1
    W = np.zeros((1, 3))
    y = np.array([0.0, 1.0, 0.0])
    with pytest.raises(rls.NumericalFault):
        rls.rls_step(P.copy(), W.copy(), np.array([1.0]), y * 2, mu=0.0, lam=0.9)
    assert rls.rls_step(P, W, np.array([1.0]), y, mu=0.0, lam=0.9, reset_to=2.0)
    expect_P, expect_W = 2.0 * np.eye(3), np.zeros((1, 3))
    assert not rls.rls_step(expect_P, expect_W, np.array([1.0]), y, mu=0.0, lam=0.9)
    np.testing.assert_array_equal(P, expect_P)
    np.testing.assert_array_equal(W, expect_W)


def test_update_weights_is_the_step_s_line_3_bit_for_bit():
    """The IDRNN's output() forms motor learning's W on a copy with update_weights: it must
    be exactly what rls_step writes."""
    rng = np.random.default_rng(7)
    n = 6
    A = rng.normal(size=(n, n))
    for m in (1, 2):
        P, W = A @ A.T + np.eye(n), rng.normal(size=(m, n))
        y, x = rng.normal(size=n), rng.normal(size=m)
        k = rls.gain(P, y, 1e-3, 0.9, "safe")
        copy = W.copy()
        rls.update_weights(copy, x - W @ y, k.g.copy(), k.denom)
        rls.rls_step(P, W, x, y, mu=1e-3, lam=0.9, regularizer="safe", precomputed=k)
        assert np.array_equal(copy, W)
        assert not np.array_equal(copy, W + 1e-12)


def test_forgetting_is_exponential_only():
    with pytest.raises(TypeError, match="forgetting"):
        rls.rls_step(np.eye(2), np.zeros((1, 2)), np.array([1.0]), np.ones(2), mu=0.0, lam=0.9,
                     forgetting="directional")


def test_trace_max_scales_a_wound_up_P_down_and_leaves_the_step_s_weights():
    rng = np.random.default_rng(9)
    n = 10
    basis = rng.normal(size=(n, 2))  # data in 2 directions of 10: exponential forgetting winds up
    P_b, P_e = np.eye(n), np.eye(n)
    W_b, W_e = np.zeros((1, n)), np.zeros((1, n))
    for t in range(200):
        y = basis @ rng.normal(size=2)
        x = np.array([y.sum()])
        mu = 1e-6 if t % 10 == 0 else 0.0  # both forms of line 1's branch
        P_before = P_b.copy()
        rls.rls_step(P_e, W_e, x, y, mu=mu, lam=0.9, regularizer="safe")
        W_step = W_b.copy()
        rls.rls_step(P_before, W_step, x, y, mu=mu, lam=0.9, regularizer="safe")  # unbounded
        rls.rls_step(P_b, W_b, x, y, mu=mu, lam=0.9, regularizer="safe", trace_max=1e3)
        np.testing.assert_array_equal(W_b, W_step)  # this step's weights: the unbounded step's
        t_free = P_before.trace()
        if t_free > 1e3:
            np.testing.assert_allclose(P_b, P_before * (1e3 / t_free), rtol=1e-12)
        else:
            np.testing.assert_array_equal(P_b, P_before)
        assert P_b.trace() <= 1e3 * (1 + 1e-12)
        assert np.linalg.eigvalsh(P_b).min() > 0
    assert P_e.trace() > 1e5  # unbounded, it wound up toward 8 (1 - lambda) / mu
    np.testing.assert_allclose(W_b @ basis, np.ones((1, n)) @ basis, rtol=1e-4)  # still learns


def test_the_batched_floor_benchmark_does_algorithm_1s_lines_2_and_3_for_each_seed():
    """benchmarks/bench_batched_floor.py times a stacked form of the RLS step: for every seed
    of the batch it is rls_step without line 1 (mu = 0), to round-off."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_batched_floor.py"
    spec = importlib.util.spec_from_file_location("bench_batched_floor", path)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    state = bench.make_state(3, 6)
    for _ in range(5):
        bench.stacked_tick(state)  # P away from the identity
    before = {k: v.copy() for k, v in state.items()}
    bench.stacked_tick(state, lam=0.99)
    for b in range(3):
        v = state["v"][b]  # the reservoir stepped first, then the RLS steps on it
        for P_name, W_name in (("P_p", "W_p"), ("P_a", "W_a")):
            P, W = before[P_name][b].copy(), before[W_name][b].copy()
            rls.rls_step(P, W, np.array([0.01]), v, mu=0.0, lam=0.99, symmetrize=False)
            np.testing.assert_allclose(state[P_name][b], P, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(state[W_name][b], W, rtol=1e-12, atol=1e-12)

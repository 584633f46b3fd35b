"""The IDRNN's LMS read-outs and its fully connected variant (issue 33): each step against the
rule it implements on the same vectors, the default unchanged, learning on the paper's plants,
the parameters checked."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import rls
from ideomotor_ctrl.controllers.idrnn import IDRNN
from ideomotor_ctrl.controllers.idrnn.steps import NLMS_EPS, MotorStatus
from ideomotor_ctrl.controllers.idrnn.tick import plan

SINE = ic.targets.sine(period=100)


def _drive(ctrl, ticks: int, seed: int = 3):
    """Open-loop measurements and a sine reference: the actions ``ctrl`` returns."""
    ys = np.random.default_rng(seed).normal(0.0, 0.3, (ticks, ctrl.n_y))
    rs = ic.targets.as_array(SINE, ticks + ctrl.preview)
    return np.array([ctrl.step(ys[k], rs[k + ctrl.preview]) for k in range(ticks)])


@pytest.mark.parametrize("learning", ["lms", "nlms"])
@pytest.mark.parametrize("delay", [0, 4])
def test_an_lms_tick_is_lms_step_on_the_same_vectors(learning, delay):
    """Line 9 is rls.lms_step of W_ar towards the plan's motor target on v_r; line 13 [14, 15]
    is rls.lms_step of W_pr (W_fr) towards y on the new reservoir (the one delay ticks ago);
    the normalised form divides the rate by eps + |v|^2.  And lms_step itself is the closed
    form W + rate (x - W v) v'."""
    ctrl = IDRNN(seed=0, n_r=12, warmup=0, delay=delay, learning=learning, lms_rate_p=0.3,
                 lms_rate_a=0.2, motor_from_perception=False)
    _drive(ctrl, 10)
    s = ctrl.state
    y, r = np.array([0.2]), np.array([0.4])
    planned = plan(ctrl, y, r)
    assert planned.motor.status is MotorStatus.LEARN
    target, v_old = planned.motor.target.copy(), s.v_r.copy()
    W_ar, W_pr = s.W_ar.copy(), s.W_pr.copy()
    W_fr = s.W_fr.copy() if delay else None
    past = s.history[(ctrl.tick + 1) % (delay + 1)].copy() if delay else None
    ctrl.step(y, r)

    def rate(base, v):
        return base / (NLMS_EPS + v @ v) if learning == "nlms" else base

    expected = W_ar.copy()
    rls.lms_step(expected, target, v_old, rate(0.2, v_old))
    np.testing.assert_array_equal(s.W_ar, expected)
    np.testing.assert_allclose(expected, W_ar + rate(0.2, v_old) * np.outer(
        target - W_ar @ v_old, v_old), rtol=1e-12, atol=1e-14)
    expected = W_pr.copy()
    rls.lms_step(expected, y, s.v_r, rate(0.3, s.v_r))
    np.testing.assert_array_equal(s.W_pr, expected)
    if delay:  # the past reservoir was stored delay ticks ago
        if ctrl.tick - 1 >= delay:
            expected = W_fr.copy()
            rls.lms_step(expected, y, past, rate(0.3, past))
            np.testing.assert_array_equal(s.W_fr, expected)


def test_lms_keeps_no_p_matrix_and_resumes_from_a_checkpoint_bit_for_bit():
    ctrl = IDRNN(seed=0, n_r=20, warmup=5, delay=3, learning="nlms", motor_from_perception=False)
    assert not any(name.startswith("P_") for name in ctrl.state.layout)
    assert ctrl.state.flat.size == IDRNN(seed=0, n_r=20, delay=3, motor_from_perception=False,
                                         future_from_perception=False, integral_gain=0.0
                                         ).state.flat.size - 3 * 400
    full = _drive(ctrl, 40)
    first = IDRNN(seed=0, n_r=20, warmup=5, delay=3, learning="nlms", motor_from_perception=False)
    _drive(first, 20)
    twin = IDRNN(seed=0, n_r=20, warmup=5, delay=3, learning="nlms", motor_from_perception=False)
    twin.set_state(first.get_state())
    ys = np.random.default_rng(3).normal(0.0, 0.3, (40, 1))
    rs = ic.targets.as_array(SINE, 43)
    resumed = [twin.step(ys[k], rs[k + 3]) for k in range(20, 40)]
    np.testing.assert_array_equal(np.array(resumed), full[20:])
    with pytest.raises(ValueError, match=r"state has shape \(167,\)"):  # not an RLS state
        IDRNN(seed=0, n_r=20, warmup=5, delay=3, motor_from_perception=False).set_state(
            first.get_state())


@pytest.mark.parametrize("params", [{"learning": "nlms"}, {"learning": "lms"},
                                    {"motor_from_perception": True},
                                    {"motor_from_perception": True, "learning": "nlms"},
                                    {"motor_from_perception": True, "delay": 4}])
def test_output_is_the_action_step_returns_bit_for_bit(params):
    ctrl = IDRNN(seed=1, n_r=15, warmup=5, **params)
    ys = np.random.default_rng(0).normal(0.0, 0.3, (30, 1))
    rs = ic.targets.as_array(SINE, 30 + ctrl.preview)
    for k in range(30):
        before = ctrl.state.flat.copy()
        u = ctrl.output(ys[k], rs[k + ctrl.preview])
        np.testing.assert_array_equal(ctrl.state.flat, before)
        np.testing.assert_array_equal(ctrl.step(ys[k], rs[k + ctrl.preview]), u)


def test_lms_learns_a_random_network():
    """With the default NLMS steps (chosen in studies/extensions/lms_rates.md) the IDRNN learns
    to track the sine on the oscillating random network of draw 0: its mean error over the last
    100 of 3000 ticks is below 0.15 and below a fifth of its error over ticks 500-1000, just
    after the warm-up (RLS reaches about 1e-5 there; LMS learns more slowly, as the paper
    says)."""
    plant = ic.plants.make("rnn-oscillatory", seed=0)
    ctrl = IDRNN.for_plant(plant, seed=1, learning="nlms", motor_from_perception=False)
    run = ic.simulate(plant, ctrl, SINE, steps=3000)
    assert run.status == "finished"
    error = np.abs(run.y[:, 0] - run.r[:, 0])
    assert error[-100:].mean() < 0.15
    assert error[-100:].mean() < error[500:1000].mean() / 5


@pytest.mark.parametrize(("params", "match"), [
    ({"lms_rate_p": 0.0}, r"lms_rate_p=0.0 is out of range: allowed \(0.0, inf"),
    ({"lms_rate_a": -0.1}, r"lms_rate_a=-0.1 is out of range"),
    ({"lms_rate_a": math.nan}, r"lms_rate_a=nan is not a finite real"),
    ({"lms_rate_p": math.inf}, r"lms_rate_p=inf is not a finite real"),
    ({"learning": "nlms", "lms_rate_a": 2.0}, r"lms_rate_a=2.0 is out of range: allowed "
                                              r"\(0.0, 2.0\)"),
    ({"learning": "gradient"}, r"learning='gradient'"),
    ({"motor_from_perception": True, "dead_time": 5}, r"motor_from_perception=True needs "
                                                      r"dead_time=0, got dead_time=5"),
])
def test_invalid_parameters_are_refused_with_a_clear_error(params, match):
    with pytest.raises(ValueError, match=match):
        IDRNN(seed=0, **params)


@pytest.mark.parametrize(("params", "error"), [({"lms_rate_p": "0.1"}, TypeError),
                                               ({"motor_from_perception": 1}, TypeError),
                                               ({"learning": 1}, TypeError)])
def test_parameters_of_the_wrong_type_are_refused(params, error):
    with pytest.raises(error):
        IDRNN(seed=0, **params)


def test_the_new_parameters_leave_the_reservoir_only_run_keys_alone():
    keys = IDRNN.resolve({"motor_from_perception": False})  # the network before the variants
    assert not {"learning", "lms_rate_p", "lms_rate_a", "motor_from_perception"} & set(keys)
    assert IDRNN.resolve({"learning": "rls", "motor_from_perception": False}) == keys
    assert IDRNN.resolve({"learning": "nlms"})["lms_rate_a"] == 0.01  # used: in the key
    assert IDRNN.resolve({"lms_rate_a": 0.2, "motor_from_perception": False}) == keys
    assert IDRNN.resolve({})["motor_from_perception"] is True  # the default: fully connected
    assert "motor_from_perception" not in IDRNN.resolve({"dead_time": 5})  # False: not keyed


# --- the fully connected variant ------------------------------------------------------------
def test_fully_connected_with_w_ap_zero_frozen_is_the_default_bit_for_bit():
    """The same network frozen after 300 ticks of learning: the reservoir-only one, and the fully
    connected variant with its W_ar, W_pr and activity and W_ap = 0, give the same actions
    on the same plant and reference, to the bit."""
    plant = ic.plants.make("rnn-converging", seed=2)
    base = IDRNN.for_plant(plant, seed=4, n_r=30, motor_from_perception=False)
    ic.simulate(plant, base, SINE, steps=300)
    frozen = base.frozen()
    twin = IDRNN.from_config(frozen.config.replace(motor_from_perception=True), seed=4)
    twin._weights = type(frozen._weights)(
        frozen._weights.layout | {"W_ap": (1, 1)})
    for name in ("W_pr", "W_ar"):
        getattr(twin._weights, name)[...] = getattr(frozen._weights, name)
    twin.state.flat[...] = frozen.state.flat
    runs = [ic.simulate(ic.plants.make("rnn-converging", seed=2), c, SINE, steps=200)
            for c in (frozen, twin)]
    np.testing.assert_array_equal(runs[0].u, runs[1].u)
    twin._weights.W_ap[...] = 0.5  # and W_ap does act
    assert not np.array_equal(ic.simulate(ic.plants.make("rnn-converging", seed=2), twin,
                                          SINE, steps=200).u, runs[0].u)


def _line1_mu_a(ctrl) -> float:
    """Line 1's mu_a at the controller's tick: mu_a K every K = regularize_every ticks."""
    K = ctrl.regularize_every
    return ctrl.mu_a * K if ctrl.tick % K == 0 else 0.0


def test_fully_connected_motor_step_is_rls_on_the_stacked_observation():
    """Line 9 of the variant: Algorithm 1 on x = [v_r; v_p] towards line 8's target (the
    default's: the motor gain M = W_pr| W_ra is unchanged), [W_ar W_ap] its weights; line 16
    reads line 15's perception of the tick."""
    ctrl = IDRNN(seed=0, n_r=10, warmup=0, motor_from_perception=True, motor_from_goal=False,
                 integral_gain=0.0)  # plan() below is shown r itself
    _drive(ctrl, 15)
    s = ctrl.state
    assert s.P_a.shape == (11, 11) and s.W_ap.shape == (1, 1)
    np.testing.assert_array_equal(ctrl.motor_gain(), s.W_pr @ ctrl.W_ra)
    y, r = np.array([0.1]), np.array([0.3])
    planned = plan(ctrl, y, r)
    target = planned.motor.target.copy()
    x = np.concatenate([s.v_r, s.v_p])
    P, W = s.P_a.copy(), np.hstack([s.W_ar, s.W_ap])
    rls.rls_step(P, W, target, x, mu=_line1_mu_a(ctrl), lam=ctrl.lambda_a,
                 regularizer=ctrl.regularizer, symmetrize=ctrl.symmetrize,
                 trace_max=ctrl.p_a_trace_max)
    u = ctrl.step(y, r)
    np.testing.assert_allclose(np.hstack([s.W_ar, s.W_ap]), W, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(s.P_a, P, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(u, s.W_ar @ s.v_r + s.W_ap @ s.v_p, rtol=1e-12)


def test_goal_read_out_is_rls_on_the_observation_with_the_goal():
    """``motor_from_goal``: line 9 is Algorithm 1 on x = [v_r; v_p; g], g the goal the
    previous action was read with, [W_ar W_ap W_ag] its weights; line 16 adds W_ag r for the
    goal r shown this tick, which the state keeps for the next line 9."""
    ctrl = IDRNN(seed=0, n_r=10, warmup=0, integral_gain=0.0)  # plan() below is shown r itself
    assert ctrl.motor_from_goal and ctrl.motor_from_perception  # Algorithm 2's default
    _drive(ctrl, 15)
    s = ctrl.state
    assert s.P_a.shape == (12, 12) and s.W_ag.shape == (1, 1)
    assert np.any(s.W_ag != 0.0) and s.v_g[0] != 0.0
    y, r = np.array([0.1]), np.array([0.3])
    planned = plan(ctrl, y, r)
    target = planned.motor.target.copy()
    x = np.concatenate([s.v_r, s.v_p, s.v_g])
    P, W = s.P_a.copy(), np.hstack([s.W_ar, s.W_ap, s.W_ag])
    rls.rls_step(P, W, target, x, mu=_line1_mu_a(ctrl), lam=ctrl.lambda_a,
                 regularizer=ctrl.regularizer, symmetrize=ctrl.symmetrize,
                 trace_max=ctrl.p_a_trace_max)
    u = ctrl.step(y, r)
    np.testing.assert_allclose(np.hstack([s.W_ar, s.W_ap, s.W_ag]), W, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(s.P_a, P, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(u, s.W_ar @ s.v_r + s.W_ap @ s.v_p + s.W_ag @ r, rtol=1e-12)
    np.testing.assert_array_equal(s.v_g, r)


def test_goal_read_out_needs_the_fully_connected_network():
    """Where the action does not read the perception, the goal is not read either, and asking
    for it names both parameters."""
    assert not IDRNN(seed=0, delay=3).motor_from_goal  # Algorithm 3's default
    assert not IDRNN(seed=0, dead_time=3).motor_from_goal
    assert not IDRNN(seed=0, preset="paper-literal").motor_from_goal
    assert "W_ag" not in IDRNN(seed=0, motor_from_perception=False).state.layout
    with pytest.raises(ValueError, match="motor_from_goal=True needs motor_from_perception"):
        IDRNN(seed=0, motor_from_goal=True, motor_from_perception=False)


def test_goal_read_out_follows_a_reference_model_on_the_lag():
    """The control task the goal read-out was built for: the first-order lag following a
    first-order reference model driven by a square wave (tuning seed 1000, as
    ``studies/control_tasks/goal_read_out.py``): below 0.02 over the last 200 s with it,
    above without (about 0.004 and 0.03)."""
    from ideomotor_ctrl.seeding import seed_streams

    ss = seed_streams(1000)
    ref = ic.targets.reference_model(period=400, amplitude=1.0, time_constant=10.0)
    errors = {}
    for goal in (True, False):
        plant = ic.plants.make("first-order-lag", seed=ss[0])
        ctrl = IDRNN.for_plant(plant, seed=ss[1], motor_from_goal=goal)
        run = ic.simulate(plant, ctrl, ref, steps=4000)
        assert run.status == "finished"
        errors[goal] = run.mae(last=2000)
    assert errors[True] < 0.02 < errors[False]


def test_fully_connected_learns_a_random_network():
    """On the converging random network of draw 1 the variant (RLS) tracks the sine to a mean
    error below 1e-3 over the last 100 of 3000 ticks (the default: about 3e-6; draw 0 defeats
    both, at about 0.4)."""
    plant = ic.plants.make("rnn-converging", seed=1)
    ctrl = IDRNN.for_plant(plant, seed=1, motor_from_perception=True)
    run = ic.simulate(plant, ctrl, SINE, steps=3000)
    assert run.status == "finished"
    assert run.mae(last=100) < 1e-3
    assert np.any(ctrl.state.W_ap != 0.0)

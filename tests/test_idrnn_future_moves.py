"""Algorithm 3's future read-out learned as an open-loop predictor (``future_moves``): [15]'s
observation holds the changes of the actions after the activity, line 8's prediction leaves
their weights out; one RLS step on the stacked observation, the actions' ring read right, the
state resumed from a checkpoint, off it leaves no trace, bad combinations refused by name."""

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import rls
from ideomotor_ctrl.controllers.idrnn import IDRNN, steps
from ideomotor_ctrl.controllers.idrnn.config import IDRNNConfig
from ideomotor_ctrl.controllers.idrnn.identity import identifying_params

KW = {"n_r": 20, "warmup": 30, "delay": 12, "future_moves": True}


def test_the_actions_changes_are_read_from_the_ring_of_the_last_delay_plus_one_actions():
    delay, u = 3, np.arange(20.0).reshape(-1, 1) ** 2  # u[s] = s^2
    ring, out = np.zeros((delay + 1, 1)), np.empty((delay, 1))
    for tick in range(delay + 1, 20):
        for s in range(tick - delay - 1, tick):
            ring[s % (delay + 1)] = u[s]
        t = tick - delay
        expected = u[t:t + delay] - u[t - 1]
        np.testing.assert_array_equal(steps.action_changes(ring, tick, out), expected)


def test_a_tick_learns_the_future_on_the_stacked_observation_by_one_rls_step():
    ctrl = IDRNN(seed=0, **KW)
    plant = ic.plants.make("fopdt", seed=1)
    ic.simulate(plant, ctrl, 0.3, steps=80)  # into motor learning, W_fu learned from babbling
    s, d = ctrl.state, ctrl.delay
    assert s.P_f.shape == (20 + d, 20 + d) and np.abs(s.W_fu).sum() > 0
    tick, y = ctrl.tick, np.array([0.1])
    P, W = s.P_f.copy(), np.hstack([s.W_fr, s.W_fu])
    past = steps.oldest_slot(tick, d)
    ring = s.history_u.copy()
    history = s.history.copy()
    mu = ctrl._line1_mus[2] if tick % ctrl.regularize_every == 0 else 0.0
    ctrl.step(y, np.array([0.3]))
    # the activity of delay ticks ago and the actions' changes after it, as the tick saw them
    x = np.concatenate([history[past], steps.action_changes(ring, tick, np.empty((d, 1)))[:, 0]])
    rls.rls_step(P, W, y, x, mu=mu, lam=ctrl.lambda_f, regularizer=ctrl.regularizer,
                 symmetrize=ctrl.symmetrize)
    np.testing.assert_allclose(np.hstack([s.W_fr, s.W_fu]), W, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(s.P_f, P, rtol=1e-12, atol=1e-15)
    # line 8 predicts with the action held: the future read-out is W_fr's alone
    assert np.array_equal(ctrl.signals()["future"], s.W_fr.dot(s.v_r))


def test_its_state_resumes_from_a_checkpoint_and_off_it_leaves_no_trace():
    ref = ic.targets.square_wave(period=200, amplitude=0.5)(np.arange(300)).reshape(-1, 1)
    on = IDRNN(seed=2, **KW)
    for k in range(150):
        on.step(np.array([0.01 * k % 0.3]), ref[k])
    twin = IDRNN(seed=2, **KW)
    twin.set_state(on.get_state())
    for k in range(150, 300):
        y = np.array([0.2 * np.sin(k / 9.0)])
        assert np.array_equal(on.step(y, ref[k]), twin.step(y, ref[k]))
    off = IDRNN(seed=2, delay=12, n_r=20)
    assert not {"W_fu", "history_u"} & set(off.state.layout)
    assert "future_moves" not in identifying_params(IDRNNConfig(delay=12).resolved())
    assert identifying_params(IDRNNConfig(delay=12, future_moves=True).resolved())[
        "future_moves"] is True


@pytest.mark.parametrize("kw, match", [
    ({"future_moves": True}, "future_moves=True is Algorithm 3's future read-out"),
    ({"future_moves": True, "delay": 20, "learning": "lms"}, "learning='lms'"),
    ({"future_moves": True, "delay": 5}, "future_moves=True needs future_innovation=0, got 0.5"),
    ({"future_moves": True, "delay": 20, "future_innovation": 0.2}, "got 0.2"),
    ({"future_moves": 1, "delay": 20}, "future_moves=1 must be True or False")])
def test_bad_combinations_are_refused_by_name(kw, match):
    with pytest.raises((TypeError, ValueError), match=match):
        IDRNN(**kw)


def test_at_a_short_horizon_it_runs_beside_the_perception_once_the_innovation_is_off():
    ctrl = IDRNN(seed=0, n_r=20, warmup=30, delay=5, future_moves=True, future_innovation=0.0)
    assert ctrl.future_from_perception and ctrl.state.P_f.shape == (26, 26)
    run = ic.simulate(ic.plants.make("second-order", seed=1), ctrl, 0.3, steps=200)
    assert run.status == "finished" and np.abs(ctrl.state.W_fp).sum() > 0

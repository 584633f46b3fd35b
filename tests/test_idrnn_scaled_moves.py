"""[15] reading the moves scaled by where the action stood (``scaled_weight``, by default
``defaults.SCALED_WEIGHT`` with ``future_moves``: studies/control_tasks/scaled_weight_seeds.md):
the widths it adds, the scaled moves in the observation of one RLS step, the running mean of the
actions, the plan of the reference's moves scaled alike, ``output`` equal to ``step``, a
checkpoint resumed, off it leaves no trace, and a weight without ``future_moves`` refused."""

import copy

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import rls
from ideomotor_ctrl.controllers.idrnn import IDRNN, defaults, move_plan, steps
from ideomotor_ctrl.controllers.idrnn.config import IDRNNConfig
from ideomotor_ctrl.controllers.idrnn.identity import identifying_params

KW = {"n_r": 20, "warmup": 30, "delay": 12, "future_moves": True}


def _on_a_sine(ticks: int) -> IDRNN:
    ctrl = IDRNN(seed=0, **KW)
    ic.simulate(ic.plants.make("fopdt", seed=1), ctrl,
                ic.targets.sine(period=50, amplitude=0.4), steps=ticks)
    return ctrl


def test_it_doubles_the_moves_and_keeps_the_actions_mean():
    ctrl = IDRNN(seed=0, **KW)
    s, d = ctrl.state, ctrl.delay
    assert s.W_fu.shape == (1, 2 * d) and s.P_f.shape == (21 + 2 * d, 21 + 2 * d)
    assert s.action_mean.shape == (1,)
    plant, us = ic.plants.make("fopdt", seed=1), []
    y = plant.output(plant.x0)
    for _ in range(40):  # the exact mean while 1 - 1/(k + 1) is below the pole
        us.append(ctrl.step(y, np.array([0.3])))
    np.testing.assert_allclose(s.action_mean, np.mean(us, axis=0), rtol=1e-12)


def test_one_tick_learns_on_the_moves_and_the_moves_scaled():
    ctrl = _on_a_sine(120)
    s, d, tick = ctrl.state, ctrl.delay, ctrl.tick
    P, W = s.P_f.copy(), np.hstack([s.W_fr, s.W_fu, s.offset[:, None]])
    ring, history, mean = s.history_u.copy(), s.history.copy(), s.action_mean.copy()
    mu = ctrl._line1_mus[2] if tick % ctrl.regularize_every == 0 else 0.0
    y = np.array([0.1])
    ctrl.step(y, np.array([0.2]))
    du = steps.action_changes(ring, tick, np.empty((d, 1)))[:, 0]
    c = move_plan.action_scale(ring[tick % (d + 1)], mean, ctrl.action_range,
                                ctrl.scaled_weight)
    x = np.concatenate([history[steps.oldest_slot(tick, d)], du, c * du, [1.0]])
    rls.rls_step(P, W, y, x, mu=mu, lam=move_plan.forgetting(ctrl, tick),
                 regularizer=ctrl.regularizer, symmetrize=ctrl.symmetrize)
    np.testing.assert_allclose(np.hstack([s.W_fr, s.W_fu, s.offset[:, None]]), W, rtol=1e-12,
                               atol=1e-15)


def test_line_8_plans_the_references_moves_scaled_at_the_last_action():
    ctrl = _on_a_sine(120)
    s, d, tick = ctrl.state, ctrl.delay, ctrl.tick
    mean = s.action_mean.copy()  # the mean of the actions up to u[tick - 1]
    ctrl.step(np.array([0.1]), np.array([0.25]))
    g = move_plan.goal_changes(s.history_g, tick - 1, np.empty(move_plan.CHANGES))
    moves = s.W_ug.dot(g)
    c = move_plan.action_scale(s.history_u[(tick - 1) % (d + 1)], mean, ctrl.action_range,
                                ctrl.scaled_weight)
    planned = s.W_fu.dot(np.concatenate([moves, c * moves]))
    np.testing.assert_allclose(ctrl.signals()["future"], s.W_fr.dot(s.v_r) + s.offset + planned,
                               rtol=1e-12, atol=1e-15)


def test_output_is_step_and_a_checkpoint_or_a_copy_resumes():
    ref = ic.targets.sine(period=60, amplitude=0.5)(np.arange(300)).reshape(-1, 1)
    on = IDRNN(seed=2, **KW)
    for k in range(150):
        y = np.array([0.01 * k % 0.3])
        assert np.array_equal(on.output(y, ref[k]), on.step(y, ref[k]))
    twin, clone = IDRNN(seed=2, **KW), copy.deepcopy(on)  # python-control's systems copy it
    twin.set_state(on.get_state())
    for k in range(150, 300):
        y = np.array([0.2 * np.sin(k / 9.0)])
        u = on.step(y, ref[k])
        assert np.array_equal(u, twin.step(y, ref[k])) and np.array_equal(u, clone.step(y, ref[k]))


def test_on_it_changes_the_identity_and_off_it_leaves_no_trace():
    on = IDRNNConfig(delay=12).resolved()
    off = IDRNNConfig(delay=12, scaled_weight=0.0).resolved()
    assert on.scaled_weight == defaults.SCALED_WEIGHT
    assert "scaled_weight" not in identifying_params(on)  # in move_plan
    assert identifying_params(on)["move_plan"]["action_mean_pole"] == move_plan.ACTION_MEAN_POLE
    assert identifying_params(on)["move_plan"]["scaled_weight"] == defaults.SCALED_WEIGHT
    assert identifying_params(IDRNNConfig(delay=12, scaled_weight=0.3).resolved())[
        "move_plan"]["scaled_weight"] == 0.3
    assert not {"action_mean_pole", "scaled_weight"} & set(identifying_params(off)["move_plan"])
    assert "scaled_weight" not in identifying_params(off)
    assert "action_mean" not in IDRNN(seed=0, **KW, scaled_weight=0.0).state.layout
    assert IDRNN(seed=0, **KW, scaled_weight=0.0).state.W_fu.shape == (1, 12)
    assert IDRNNConfig(delay=5).resolved().scaled_weight == 0.0  # no future_moves: off


@pytest.mark.parametrize("kw, match", [
    ({"delay": 5, "scaled_weight": 0.2}, "scaled_weight=0.2 is read by future_moves' future "
                                         "read-out, which is off here"),
    ({"delay": 5, "offset_walk": 1.0}, "offset_walk=1.0 is read by future_moves'"),
    ({"delay": 20, "future_moves": False, "scaled_weight": 1.0}, "give future_moves=True"),
    ({"delay": 20, "scaled_weight": -0.1}, r"scaled_weight=-0.1 is out of range"),
    ({"delay": 20, "scaled_weight": "0.1"}, "scaled_weight='0.1' must be a real number")])
def test_a_bad_weight_is_refused_by_name(kw, match):
    with pytest.raises((TypeError, ValueError), match=match):
        IDRNN(seed=0, **kw)

"""Algorithm 3's future read-out learned as an open-loop predictor (``future_moves``): [15]'s
observation holds the changes of the actions after the activity and a constant, whose weight is
the output's offset; line 8's prediction reads the moves the reference drives (module
``move_plan``) and leaves the others out; one RLS step on the stacked observation and one on
the plan's, the rings read right, a held reference planning the action held, a sine followed,
the output disturbance fed back in holds, the offset opening where a disturbance stands out in
a hold and a load rejected without unlearning the moves, the state resumed from a checkpoint,
off it leaves no trace, bad combinations refused by name.  The formulas of [15]'s observation are
those of the plain moves here (``scaled_weight`` 0); the moves also scaled, the default:
test_idrnn_scaled_moves.py."""

import copy

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import rls
from ideomotor_ctrl.controllers.idrnn import IDRNN, defaults, move_plan, steps
from ideomotor_ctrl.controllers.idrnn.config import IDRNNConfig
from ideomotor_ctrl.controllers.idrnn.identity import identifying_params

#: [15] on the plain moves alone (the scaled moves off).
KW = {"n_r": 20, "warmup": 30, "delay": 12, "future_moves": True, "scaled_weight": 0.0}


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
    assert s.P_f.shape == (21 + d, 21 + d) and np.abs(s.W_fu).sum() > 0
    assert s.offset == 0 and s.P_f[-1, -1] == 0 and not s.P_f[-1].any()  # no load yet
    tick, y = ctrl.tick, np.array([0.1])
    assert not move_plan.fed_back(ctrl)  # no walk of the offset: the reference held 79 ticks
    P, W = s.P_f.copy(), np.hstack([s.W_fr, s.W_fu, s.offset[:, None]])
    past = steps.oldest_slot(tick, d)
    ring = s.history_u.copy()
    history = s.history.copy()
    mu = ctrl._line1_mus[2] if tick % ctrl.regularize_every == 0 else 0.0
    ctrl.step(y, np.array([0.3]))
    # the activity of delay ticks ago and the actions' changes after it, as the tick saw them
    x = np.concatenate([history[past], steps.action_changes(ring, tick, np.empty((d, 1)))[:, 0],
                        [1.0]])
    assert move_plan.forgetting(ctrl, tick) == ctrl.lambda_p  # the short memory, early on
    rls.rls_step(P, W, y, x, mu=mu, lam=ctrl.lambda_p, regularizer=ctrl.regularizer,
                 symmetrize=ctrl.symmetrize)
    np.testing.assert_allclose(np.hstack([s.W_fr, s.W_fu, s.offset[:, None]]), W, rtol=1e-12,
                               atol=1e-15)
    np.testing.assert_allclose(s.P_f, P, rtol=1e-12, atol=1e-15)
    # a reference held: the plan is the action held, the future read-out W_fr's and the offset
    assert np.array_equal(ctrl.signals()["future"], s.W_fr.dot(s.v_r) + s.offset)


def test_the_future_read_out_forgets_at_lambda_p_then_at_its_longer_lambda_f():
    assert IDRNN.resolve({"delay": 20, "future_moves": True})["lambda_f"] == 0.997
    assert IDRNN.resolve({"delay": 20, "future_moves": False})["lambda_f"] == 0.99  # lambda_p's
    ctrl = IDRNN(seed=0, delay=20, future_moves=True, warmup=30, lambda_p=0.98, lambda_f=0.999)
    switch = 30 + move_plan.SHORT_MEMORY_TICKS
    assert [move_plan.forgetting(ctrl, t) for t in (0, switch - 1, switch)] == [0.98, 0.98, 0.999]
    # a tick past the switch learns [15] at lambda_f: the same step with lambda_p differs
    plant = ic.plants.make("fopdt", seed=1)
    ic.simulate(plant, ctrl, 0.3, steps=switch + 5)
    twin = copy.deepcopy(ctrl)
    P = ctrl.state.P_f.copy()
    ctrl.step([0.3], [0.3])
    twin.lambda_f = twin.lambda_p
    twin.step([0.3], [0.3])
    assert not np.allclose(ctrl.state.P_f, twin.state.P_f) and not np.array_equal(P, ctrl.state.P_f)


def _on_a_sine(ticks: int) -> IDRNN:
    ctrl = IDRNN(seed=0, **KW)
    ref = ic.targets.sine(period=50, amplitude=0.4)
    ic.simulate(ic.plants.make("fopdt", seed=1), ctrl, ref, steps=ticks)
    return ctrl


def test_the_plan_learns_the_moves_from_the_references_changes_by_one_rls_step():
    ctrl = _on_a_sine(120)
    s, d, tick = ctrl.state, ctrl.delay, ctrl.tick
    P, W, goals = s.P_g.copy(), s.W_ug.copy(), s.history_g.copy()
    du = steps.action_changes(s.history_u, tick, np.empty((d, 1)))
    ctrl.step(np.array([0.1]), np.array([0.25]))
    g = move_plan.goal_changes(goals, tick - d - 1, np.empty(move_plan.CHANGES))
    assert np.all(g != 0.0)  # the sine's changes, r[s] at row s % rows
    rls.rls_step(P, W, du.ravel(), g, mu=0.0, lam=move_plan.FORGETTING)
    np.testing.assert_allclose(s.W_ug, W, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(s.P_g, P, rtol=1e-12, atol=1e-15)
    assert s.history_g[tick % move_plan.rows(d)] == 0.25  # the reference as given


def test_line_8_predicts_with_the_moves_the_reference_drives():
    ctrl = _on_a_sine(120)
    s, tick = ctrl.state, ctrl.tick
    ctrl.step(np.array([0.1]), np.array([0.25]))
    g = move_plan.goal_changes(s.history_g, tick - 1, np.empty(move_plan.CHANGES))
    planned = s.W_fu.dot(s.W_ug.dot(g))
    assert np.abs(planned).max() > 1e-6
    np.testing.assert_allclose(ctrl.signals()["future"], s.W_fr.dot(s.v_r) + s.offset + planned,
                               rtol=1e-12, atol=1e-15)


def test_with_the_plan_it_follows_a_sine_the_action_held_lagged():
    # the studies' long-horizon check, one tuning draw: holding the action over the horizon
    # lagged the sine by 6 ticks (error 0.22, studies/control_tasks/future_moves.md)
    plant = ic.plants.make("linear-oscillator", seed=ic.seeding.seed_streams(1000)[0])
    ctrl = ic.IDRNN.for_plant(plant, seed=ic.seeding.seed_streams(1000)[1], delay=20,
                              lambda_f=0.995, future_moves=True)
    run = ic.simulate(plant, ctrl, ic.targets.sine(period=100), 3000)
    assert run.finished and run.mae(last=100) < 0.01


def test_its_state_resumes_from_a_checkpoint_and_off_it_leaves_no_trace():
    ref = ic.targets.sine(period=60, amplitude=0.5)(np.arange(300)).reshape(-1, 1)
    on = IDRNN(seed=2, **KW)
    for k in range(150):
        on.step(np.array([0.01 * k % 0.3]), ref[k])
    twin = IDRNN(seed=2, **KW)
    twin.set_state(on.get_state())
    for k in range(150, 300):
        y = np.array([0.2 * np.sin(k / 9.0)])
        assert np.array_equal(on.step(y, ref[k]), twin.step(y, ref[k]))
    off = IDRNN(seed=2, delay=12, n_r=20, future_moves=False)
    assert not {"W_fu", "history_u", "W_ug", "P_g", "history_g"} & set(off.state.layout)
    assert "future_moves" not in identifying_params(IDRNNConfig(delay=10).resolved())
    assert identifying_params(IDRNNConfig(delay=12).resolved())["future_moves"] is True
    frozen = on.frozen()  # learning off: no ring, no plan, and a tick runs
    assert not {"history_u", "W_ug"} & set(frozen.state.layout)
    assert np.isfinite(frozen.step(np.array([0.1]), ref[0])).all()


@pytest.mark.parametrize("kw, match", [
    ({"future_moves": True}, "future_moves=True is Algorithm 3's future read-out"),
    ({"future_moves": True, "delay": 20, "learning": "lms"}, "learning='lms'"),
    ({"future_moves": 1, "delay": 20}, "future_moves=1 must be True or False")])
def test_bad_combinations_are_refused_by_name(kw, match):
    with pytest.raises((TypeError, ValueError), match=match):
        IDRNN(**kw)


def test_the_output_disturbance_is_the_horizons_error_low_passed_and_fed_back_in_holds():
    ctrl = IDRNN(seed=0, **KW)
    assert ctrl.future_innovation == 1.0  # resolved with future_moves
    plant = ic.plants.make("fopdt", seed=1)
    ic.simulate(plant, ctrl, 0.3, steps=100)
    s, d, tick = ctrl.state, ctrl.delay, ctrl.tick
    assert s.innovation_held == tick - 1  # the reference has held since tick 0
    assert move_plan.fed_back(ctrl) == (tick - 1 >= move_plan.INNOVATION_HOLD * d)
    past = steps.oldest_slot(tick, d)
    du = steps.action_changes(s.history_u, tick, np.empty((d, 1))).ravel()
    y = np.array([0.1])
    error = y - (s.W_fr.dot(s.history[past]) + s.W_fu.dot(du) + s.offset)
    expected = move_plan.INNOVATION_FILTER * s.innovation + (
        1.0 - move_plan.INNOVATION_FILTER) * error
    ctrl.step(y, np.array([0.3]))
    np.testing.assert_allclose(s.innovation, expected, rtol=1e-12, atol=1e-15)
    ctrl.step(y, np.array([0.4]))  # the reference moved: held 0 ticks, not fed back
    assert s.innovation_held == 0 and not move_plan.fed_back(ctrl)
    off = IDRNN(seed=0, **KW, future_innovation=0.0)
    assert not {"innovation", "innovation_held"} & set(off.state.layout)


def test_at_a_short_horizon_it_runs_beside_the_perception():
    ctrl = IDRNN(seed=0, n_r=20, warmup=30, delay=5, future_moves=True, scaled_weight=0.0)
    assert ctrl.future_from_perception and ctrl.state.P_f.shape == (27, 27)
    run = ic.simulate(ic.plants.make("second-order", seed=1), ctrl, 0.3, steps=200)
    assert run.status == "finished" and np.abs(ctrl.state.W_fp).sum() > 0


@pytest.mark.parametrize("n_y, n_u, controlled", [(2, 2, None), (2, 1, (1,))])
def test_it_runs_with_several_channels_and_a_controlled_subset(n_y, n_u, controlled):
    ctrl = IDRNN(seed=0, n_y=n_y, n_u=n_u, controlled=controlled, delay=6, future_moves=True,
                 n_r=20, warmup=30)
    q = n_y if controlled is None else len(controlled)
    s = ctrl.state
    assert s.W_ug.shape == (6 * n_u, move_plan.CHANGES * q) and s.innovation.shape == (q,)
    for k in range(150):
        y = 0.2 * np.sin(k / np.arange(5.0, 5.0 + n_y))
        u = ctrl.step(y, 0.3 * np.sin(k / np.arange(9.0, 9.0 + q)))
        assert u.shape == (n_u,) and np.isfinite(u).all()
    assert np.abs(s.W_ug).sum() > 0


def test_the_offset_walks_where_the_disturbance_stands_out_in_a_hold():
    ctrl = IDRNN(seed=0, **KW)
    ic.simulate(ic.plants.make("fopdt", seed=1), ctrl, 0.3, steps=130)  # fed back from 120 on
    assert move_plan.fed_back(ctrl) and ctrl.state.disturbance_power > 0
    usual, quiet, moved = (copy.deepcopy(ctrl) for _ in range(3))
    ctrl.state.disturbance_power[()] = 1e-30  # any disturbance now stands out
    usual.state.disturbance_power[()] = 1e30  # none does
    y = np.array([0.1])
    for c in (ctrl, usual):
        c.step(y, np.array([0.3]))
    np.testing.assert_allclose(ctrl.state.P_f[-1, -1] - usual.state.P_f[-1, -1],
                               ctrl.offset_walk, rtol=1e-9)
    np.testing.assert_array_equal(ctrl.state.P_f[:-1, :-1], usual.state.P_f[:-1, :-1])
    assert ctrl.state.disturbance_power == 1e-30  # its mean leaves out what stood out
    quiet.state.disturbance_power[()] = 1e30
    quiet.step(y, np.array([0.3]))
    assert quiet.state.disturbance_power < 1e30  # the mean moved
    moved.state.disturbance_power[()] = 1e-30
    moved.step(y, np.array([0.4]))  # the reference moved: not a hold, no walk
    np.testing.assert_allclose(moved.state.P_f[-1, -1], usual.state.P_f[-1, -1], rtol=1e-12)


def test_a_reset_of_p_f_closes_the_offset_again_as_at_the_start():
    ctrl = IDRNN(seed=0, **KW)
    ic.simulate(ic.plants.make("fopdt", seed=1), ctrl, 0.3, steps=80)
    s, resets = ctrl.state, ctrl.p_resets
    s.P_f[...] = -np.eye(s.P_f.shape[0])  # no longer definite: [15]'s step resets it
    s.offset[...] = 0.25
    ctrl.step(np.array([0.1]), np.array([0.3]))
    assert ctrl.p_resets == resets + 1
    expected = np.eye(s.P_f.shape[0]) * ctrl.eta
    expected[-1, -1] = move_plan.OFFSET_PRIOR
    np.testing.assert_array_equal(s.P_f, expected)  # eta I, the offset's variance at its prior
    assert s.offset == 0.25  # the weights kept


def _load_run(seed: int, **params) -> tuple[float, list[float]]:
    """The recovery time (s) after the non-minimum-phase load task's 1 V load at tick 2500, and
    the step response of the learned moves over the horizon (the sum of ``W_fu``) each tick, of
    the registry's IDRNN given ``params``."""
    ss = ic.seeding.seed_streams(seed)
    plant = ic.plants.make("non-minimum-phase", seed=ss[0], load=1.0, load_time=250.0)
    ctrl = ic.controllers.make("idrnn", seed=ss[1], plant=plant, **params)
    gains, step = [], ctrl.step

    def recording(y, r):
        u = step(y, r)
        gains.append(float(ctrl.state.W_fu.sum()))
        return u

    ctrl.step = recording
    run = ic.simulate(plant, ctrl, ic.targets.square_wave(period=2000, amplitude=0.5), 3000)
    assert run.finished
    return ic.metrics.recovery_time(run.y, run.r, at=2500, threshold=0.05, dt=plant.dt,
                                    lookahead=ctrl.preview), gains


def test_the_walk_is_a_parameter_kept_in_the_identity_as_the_constant_was():
    cfg = IDRNNConfig(delay=12).resolved()
    assert cfg.offset_walk == defaults.OFFSET_WALK and "offset_walk" not in identifying_params(cfg)
    assert identifying_params(cfg)["move_plan"]["offset_walk"] == defaults.OFFSET_WALK
    still = IDRNNConfig(delay=12, offset_walk=0.0).resolved()
    assert identifying_params(still)["move_plan"]["offset_walk"] == 0.0
    assert IDRNNConfig(delay=5).resolved().offset_walk == 0.0  # no future_moves: unused


def test_a_load_is_rejected_without_unlearning_the_moves():
    # tuning seed 1007 of the non-minimum-phase load task (studies/control_tasks/output_offset.py)
    recovery, gains = _load_run(1007)
    assert recovery < 20.0  # seconds; the relay-tuned PID's time on the test seeds, twice: 15.8
    assert min(gains[2500:]) > 0.4 * gains[2499] > 0  # the moves still move the output
    recovery, gains = _load_run(1007, offset_walk=0.0)  # the offset never opens: the fit of
    # the default before it
    assert recovery == np.inf and min(gains[2500:]) < 0.1 * gains[2499]  # the moves unlearnt

"""The IDRNN (Algorithms 2 and 3): one tick by hand, presets, purity, checkpoints, bad input."""

import copy
import pickle

import numpy as np
import pytest
from contract_helpers import assert_output_is_the_pure_action_of_step

import ideomotor_ctrl as ic
from ideomotor_ctrl import rls
from ideomotor_ctrl.controllers.idrnn import IDRNN, dead_time
from ideomotor_ctrl.reservoir import Reservoir


def manual_tick(c, y, r):
    """Algorithm 2 written out with plain numpy, from the controller's current state."""
    s = c.state
    v_r, v_p, v_a = s.v_r.copy(), s.v_p.copy(), s.v_a.copy()
    P_a, W_ar, P_p, W_pr = s.P_a.copy(), s.W_ar.copy(), s.P_p.copy(), s.W_pr.copy()
    lo, hi = c.action_range  # the range in use on this tick
    l_tau, tau = c.reservoir.leak * c.reservoir.tau, c.reservoir.tau
    sv = np.tanh(v_r + c.reservoir.bias)
    W = W_pr[c.controlled]
    M = W @ c.W_ra
    base = (1 - l_tau) * W @ v_r + tau * W @ c.W_rr @ sv + tau * W @ c.W_rp @ v_p
    yhat = base + tau * M @ v_a  # the prediction of y with the action applied
    ym = np.linalg.pinv(M) @ (r - base - c.innovation * (y[c.controlled] - yhat)) / tau
    ym = np.clip(ym, lo, hi)  # the motor target: the range only
    rls.rls_step(P_a, W_ar, ym, v_r, mu=c.mu_a, lam=c.lambda_a, regularizer=c.regularizer)
    v_r = (1 - l_tau) * v_r + tau * (c.W_rp @ v_p + c.W_rr @ sv + c.W_ra @ v_a)
    rls.rls_step(P_p, W_pr, y, v_r, mu=c.mu_p, lam=c.lambda_p, regularizer=c.regularizer)
    v_p = (1 - c.alpha) * W_pr @ v_r + c.alpha * y
    u = np.clip(np.clip(W_ar @ v_r, v_a - c.du_max, v_a + c.du_max), lo, hi)
    return u, v_r, W_ar, W_pr


@pytest.mark.parametrize("du_max", [np.inf, 0.05])
def test_one_tick_matches_algorithm_2_by_hand(du_max):
    # line 1 on every tick, as printed; with a rate limit small enough to act on this tick
    c = IDRNN(seed=1, warmup=0, regularize_every=1, du_max=du_max,
              motor_from_perception=False)  # the paper's network, as printed
    rng = np.random.default_rng(0)
    for _ in range(30):  # leave the trivial initial state
        c.step(rng.normal(size=1), rng.normal(size=1))
    y, r = np.array([0.3]), np.array([-0.2])
    u_hand, v_r, W_ar, W_pr = manual_tick(c, y, r)
    u = c.step(y, r)
    np.testing.assert_allclose(u, u_hand, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(c.state.v_r, v_r, rtol=1e-12)
    np.testing.assert_allclose(c.state.W_ar, W_ar, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(c.state.W_pr, W_pr, rtol=1e-10, atol=1e-12)


def test_full_innovation_target_is_the_applied_action_corrected_by_the_observed_error():
    # innovation = 1: line 8 needs the read-out only for the gain M (IDRNN docstring)
    plant = ic.plants.make("rnn-converging", seed=1)
    c = IDRNN(seed=1, warmup=20, innovation=1.0, u_start=np.inf)  # no clipping
    x, r = plant.x0, np.array([0.2])
    for _ in range(40):
        x = plant.update(x, c.step(plant.output(x), r))
    y = plant.output(x)
    expected = c.state.v_a + np.linalg.pinv(c.motor_gain()) @ (r - y) / c.reservoir.tau
    c.step(y, r)
    np.testing.assert_allclose(c.signals()["motor_target"], expected, rtol=1e-9)


def test_default_input_std_follows_the_algorithm():
    assert IDRNN(seed=0).kappa == 0.3
    assert IDRNN(seed=0, delay=3).kappa == 0.1 and IDRNN(seed=0, dead_time=4).gamma == 3.0
    assert IDRNN(seed=0, kappa=0.2).kappa == 0.2
    assert IDRNN(seed=0).sigma == 1.0 and IDRNN(seed=0, delay=3).sigma == 0.8
    with pytest.raises(ValueError, match="innovation"):
        IDRNN(innovation=1.5)


@pytest.mark.parametrize(("delay", "du_max"), [(0, np.inf), (7, np.inf), (0, 0.05), (7, 0.05)])
def test_output_predicts_step_without_changing_state(delay, du_max):
    c = IDRNN(seed=2, delay=delay, warmup=20, du_max=du_max)
    assert_output_is_the_pure_action_of_step(c, ticks=60)


@pytest.mark.parametrize("du_max", [np.inf, 0.05])
def test_dead_time_form_output_predicts_step_without_changing_state(du_max):
    c = IDRNN(seed=2, dead_time=6, warmup=20, du_max=du_max)
    assert_output_is_the_pure_action_of_step(c, ticks=60)


def test_dead_time_form_reservoir_sees_the_action_the_plant_acts_on():
    D = 4
    c = IDRNN(seed=1, dead_time=D, warmup=10)
    assert c.preview == D and c.state.pipeline.shape == (D, 1) and c.kappa == 0.3
    rng, actions = np.random.default_rng(0), []
    for k in range(40):  # line 11 on the state's reservoir takes u[k-1-D]: zero before tick D+1
        v_r, v_p = c.state.v_r.copy(), c.state.v_p.copy()
        applied = actions[k - 1 - D] if k > D else np.zeros(1)
        expected = c.reservoir.step(v_r, np.concatenate([v_p, applied]))
        actions.append(c.step(rng.normal(size=1), np.zeros(1)))
        np.testing.assert_array_equal(c.state.v_r, expected)
        np.testing.assert_array_equal(c.state.pipeline[:, 0], [
            actions[j][0] if j >= 0 else 0.0 for j in range(k - D, k)])


def test_the_fused_roll_is_a_loop_of_reservoir_steps_bit_for_bit():
    """roll_through_dead_time (Reservoir.roll) against the roll written out tick by tick:
    Reservoir.step (itself checked against equation (1) written out), then W_pr v."""
    n_y, n_u, D, n_r, alpha = 2, 1, 7, 40, 0.3
    res = Reservoir.random(n_r, [n_y, n_u], input_std=[0.3, 3.0], seed=5, leak=0.8, tau=0.15)
    rng = np.random.default_rng(3)
    v_r, v_p, y = rng.normal(size=n_r), rng.normal(size=n_y), rng.normal(size=n_y)
    pipeline, W_pr = rng.normal(size=(D, n_u)), 0.3 * rng.normal(size=(n_y, n_r))
    given = [a.copy() for a in (v_r, v_p, pipeline, W_pr, y)]

    def step(v, stimuli, u):  # Reservoir.step, checked against equation (1) written out
        x = np.concatenate([stimuli, u])
        drive = np.dot(res.W_rr, np.tanh(v + res.bias)) + np.dot(res.W_in, x)
        v_new = res.step(v, x)
        assert np.array_equal(v_new, (1.0 - res.leak * res.tau) * v + res.tau * drive)
        return v_new

    v_now = step(v_r, v_p, pipeline[0])
    prediction = np.dot(W_pr, v_now)
    v, stimuli = v_now, (1.0 - alpha) * prediction + alpha * y  # line 15
    for u in pipeline[1:]:
        v = step(v, stimuli, u)
        stimuli = np.dot(W_pr, v)
    work = dead_time.RollWorkspace(n_r, n_y, n_u, D)
    # the second call on the same workspace too, and copies (their buffers their own)
    for r in (res, res, copy.deepcopy(res), pickle.loads(pickle.dumps(res))):
        got = dead_time.roll_through_dead_time(r, v_r, v_p, pipeline, W_pr, y, alpha=alpha,
                                           work=work)
        for a, b in zip(got, (v, stimuli, v_now, prediction), strict=True):
            assert np.array_equal(a, b)
    assert all(np.array_equal(a, b) for a, b in zip((v_r, v_p, pipeline, W_pr, y), given,
                                                    strict=True))  # pure


def test_dead_time_form_tracks_a_delayed_draw_and_predicts_through_the_dead_time():
    plant = ic.plants.make("rnn-delayed", seed=1)  # u[k-50]
    c = IDRNN(seed=0, dead_time=50, alpha=0.0, lambda_p=0.999)
    run = ic.simulate(plant, c, ic.targets.sine(period=100), steps=3000, record=["future"])
    assert run.status == "finished" and run.mae(last=100) < 0.01
    future, y = run.signals["future"][:, 0], run.tracked[:, 0]  # at k: y[k + 50]
    err = {lag: np.abs(future[2000:-60] - y[2000 + lag:len(y) - 60 + lag]).mean()
           for lag in (45, 50, 55)}
    assert err[50] < 0.02 and err[50] < min(err[45], err[55]) / 3, err


def test_dead_time_form_frozen_copy_keeps_the_actions_on_their_way():
    c = IDRNN(seed=0, dead_time=5, warmup=5)
    for k in range(12):
        c.step(np.array([0.1 * k]), np.array([0.0]))
    f = c.frozen()
    assert f.dead_time == 5
    np.testing.assert_array_equal(f.state.pipeline, c.state.pipeline)
    np.testing.assert_array_equal(f.output(np.array([1.0]), np.array([0.0])),
                                  f.step(np.array([1.0]), np.array([0.0])))


@pytest.mark.parametrize("delay", [0, 20])
def test_rate_limit_holds_for_actions_not_motor_targets(delay):
    plant = ic.plants.make("rnn-oscillatory", seed=3)
    c = IDRNN(seed=3, delay=delay, warmup=50, du_max=0.02)
    run = ic.simulate(plant, c, ic.targets.sine(period=100), steps=400,
                      record=["motor_target"])
    u, target = run.u[:, 0], run.signals["motor_target"][:, 0]
    steps = np.abs(np.diff(u[49:]))  # from the last babbling action on
    assert steps.max() <= 0.02 + 1e-12 and np.isclose(steps.max(), 0.02)  # it binds
    assert np.abs(target[50:] - u[49:-1]).max() > 0.02  # the inverse model's aim is not
    assert np.isnan(target[:50]).all()


def test_checkpoint_resume_is_bit_for_bit():
    plant = ic.plants.make("rnn-oscillatory", seed=4)
    ref = ic.targets.sine(period=100)
    a = IDRNN(seed=3, delay=5)
    full = ic.simulate(plant, a, ref, steps=400)
    b = IDRNN(seed=3, delay=5)
    first = ic.simulate(plant, b, ref, steps=200, record_states=True)
    saved = b.get_state()
    c = IDRNN(seed=3, delay=5)
    c.set_state(saved)
    x200 = plant.update(first.x[-1], first.u[-1])
    ref_tail = ic.targets.as_array(ref, 400 + 5)[200:]
    second = ic.simulate(plant, c, ref_tail, steps=200, x0=x200)
    assert np.array_equal(np.vstack([first.y, second.y]), full.y)
    assert np.array_equal(np.vstack([first.u, second.u]), full.u)


def test_reset_repeats_the_run():
    plant = ic.plants.make("rnn-converging", seed=1)
    c = IDRNN(seed=0)
    r1 = ic.simulate(plant, c, ic.targets.sine(), steps=700)
    c.reset()
    r2 = ic.simulate(plant, c, ic.targets.sine(), steps=700)
    assert np.array_equal(r1.u, r2.u)


def test_default_preset_tracks_a_typical_draw():
    run = ic.simulate(ic.plants.make("rnn-converging", seed=1), IDRNN(seed=0),
                      ic.targets.sine(period=100), steps=3000)
    assert run.status == "finished"
    assert run.mae(last=100) < 0.01


def test_paper_literal_fails_as_documented():
    run = ic.simulate(ic.plants.make("rnn-converging", seed=1), IDRNN(seed=0,
                      preset="paper-literal"), ic.targets.sine(period=100), steps=3000)
    assert run.status != "finished" or run.mae(last=100) > 0.05


def test_delayed_form_learns_the_future_readout():
    c = IDRNN(seed=0, delay=20)
    assert c.preview == 20 and c.state.W_fr.shape == (1, 100)
    run = ic.simulate(ic.plants.make("linear-oscillator"), c, ic.targets.sine(period=100),
                      steps=200, record=["future", "perception"])
    assert run.signals["future"].shape == (200, 1)


def test_multi_output_and_action_sizes():
    c = IDRNN(seed=0, n_y=3, n_u=2, controlled=[0, 2], warmup=0)
    u = c.step(np.ones(3), np.zeros(2))
    assert u.shape == (2,) and c.motor_gain().shape == (2, 2)


def test_frozen_form_is_small_and_learns_nothing():
    c = IDRNN(seed=0)
    ic.simulate(ic.plants.make("rnn-converging", seed=1), c, ic.targets.sine(), steps=600)
    f = c.frozen()
    assert f.state.flat.size == 100 + 1 + 1
    w = f._weights.W_ar.copy()
    for _ in range(5):
        f.step(np.array([0.1]), np.array([0.0]))
    assert np.array_equal(w, f._weights.W_ar)
    np.testing.assert_array_equal(f._weights.W_ar, c.state.W_ar)


@pytest.mark.parametrize("y,r", [(np.nan, 0.0), (0.1, np.inf)])
def test_non_finite_measurement_writes_nothing(y, r):
    c = IDRNN(seed=0)
    c.step(np.array([0.1]), np.array([0.0]))
    before = c.get_state()
    with pytest.raises(ic.ControllerFault, match="non-finite"):
        c.step(np.array([y]), np.array([r]))
    assert np.array_equal(before, c.get_state())


@pytest.mark.parametrize("kw,match", [
    ({"lambda_p": 0.0}, "lambda_p=0.0"), ({"lambda_a": 1.5}, "lambda_a=1.5"),
    ({"mu_p": -1.0}, "mu_p=-1.0"), ({"alpha": 2.0}, "alpha=2.0"), ({"n_r": 0}, "n_r=0"),
    ({"delay": -1}, "delay=-1"), ({"eta": 0.0}, "eta=0.0"), ({"sigma": float("nan")}, "sigma"),
    ({"regularizer": "magic"}, "regularizer='magic'"), ({"preset": "best"}, "preset='best'"),
    ({"regularize_every": 0}, "regularize_every=0"), ({"diagnostics": -1}, "diagnostics=-1"),
    ({"u_min": 1.0, "u_max": 0.0}, "u_min"), ({"controlled": [3]}, "controlled"),
    ({"du_max": 0.0}, "du_max"), ({"du_max": -1.0}, "du_max"), ({"du_max": float("nan")}, "du_max"),
    ({"u_start": 0.0}, "u_start"), ({"u_start": float("nan")}, "u_start"),
    ({"widen_after": -1}, "widen_after=-1"), ({"dead_time": -1}, "dead_time=-1"),
    ({"dead_time": 5, "delay": 3}, "dead_time=5 runs Algorithm 2 .* needs delay=0, got delay=3"),
    ({"p_a_trace_max": 0.0}, "p_a_trace_max=0.0 is out of range"),
    ({"p_a_trace_max": float("nan")}, "p_a_trace_max=nan is not a real number"),
])
def test_bad_parameters_name_the_parameter(kw, match):
    with pytest.raises(ValueError, match=match):
        IDRNN(**kw)


def widen(c, u):
    """One tick's widening of ``c``'s range in use by the action ``u``."""
    s = c.state
    c.actuation.widen(u, s.u_low, s.u_high, s.u_held)


def test_a_limit_held_widen_after_ticks_doubles_its_distance_from_the_centre():
    # hard limits [-3, 5]: centre 1, start range 1 +- 1
    c = IDRNN(seed=0, u_min=-3.0, u_max=5.0, u_start=1.0, widen_after=3)
    assert [a.tolist() for a in c.action_range] == [[0.0], [2.0]]
    at_high, at_low = np.array([2.0]), np.array([0.0])
    for u in (at_high, at_high, at_low, at_high, at_high):  # the other limit held in between
        widen(c, u)
    assert c.action_range[1].tolist() == [2.0]
    widen(c, at_high)  # the third tick at the high limit since the low one was held
    assert [a.tolist() for a in c.action_range] == [[0.0], [3.0]]
    for _ in range(3):
        widen(c, np.array([3.0]))
    assert c.action_range[1].tolist() == [5.0]  # 1 + 2 (3 - 1) = 5: the actuator's limit
    for _ in range(9):
        widen(c, np.array([5.0]))
    assert [a.tolist() for a in c.action_range] == [[0.0], [5.0]]  # never beyond it
    c.reset()
    assert [a.tolist() for a in c.action_range] == [[0.0], [2.0]]


def test_widening_range_tracks_a_tiny_gain_draw_the_fixed_range_cannot():
    # tuning draw 1463 of rnn-diverging, |c'b| < 0.03 (diagnosis.md): the exact one-step
    # inverse needs |u| far above 10; the range widens where the action holds its limit
    from ideomotor_ctrl.metrics import running_away
    from ideomotor_ctrl.seeding import seed_streams

    plant_seed, ctrl_seed = seed_streams(1463)
    plant = ic.plants.make("rnn-diverging", seed=plant_seed)
    fixed, widening = (IDRNN(seed=ctrl_seed, widen_after=n) for n in (0, 50))
    run_fixed, run_widening = (ic.simulate(plant, c, ic.targets.sine(period=100), 3000)
                               for c in (fixed, widening))
    assert fixed.action_range[1][0] == 10.0 and running_away(run_fixed.y, run_fixed.r)
    assert widening.action_range[1][0] > 10.0 and run_widening.status == "finished"
    assert run_widening.mae(last=100) < 0.01


def test_range_in_use_is_state_checkpointed_and_kept_by_the_frozen_form():
    c = IDRNN(seed=0, u_start=1.0, widen_after=2, warmup=0)
    for _ in range(4):  # at the low limit: -1 widens to -2 after 2 ticks, then to -4
        widen(c, c.action_range[0])
    assert c.action_range[0].tolist() == [-4.0]
    twin = IDRNN(seed=0, u_start=1.0, widen_after=2, warmup=0)
    twin.set_state(c.get_state())
    assert twin.action_range[0].tolist() == [-4.0]
    assert [a.tolist() for a in c.frozen().action_range] == [[-4.0], [1.0]]


def test_for_plant_keeps_the_plant_limits_in_its_normalised_units():
    tank = ic.plants.make("heating-tank")
    c = ic.controllers.make("idrnn", seed=0, plant=tank, delay=20)
    assert [a.tolist() for a in c.action_range] == [[-1.0], [1.0]]
    assert not c.actuation.widening  # the plant's range is narrower than u_start: nothing to widen
    assert ic.controllers.make("idrnn", seed=0).action_range[1].tolist() == [10.0]


def test_unknown_parameter_is_named_and_the_config_lists_the_allowed_ones():
    with pytest.raises(TypeError, match="lamda_p"):
        IDRNN(lamda_p=0.9)
    with pytest.raises(TypeError, match=r"\['lamda_p'\]: allowed .*'lambda_p'"):
        IDRNN(seed=0).config.replace(lamda_p=0.9)


def test_p_a_trace_max_bounds_motor_learning_s_P_a():
    plant = ic.plants.make("rnn-oscillatory", seed=3)
    # mu_a = 1e-10: no line 1 to bound P_a (the default's 1e-4 keeps it near 2e5 here)
    c = IDRNN(seed=0, warmup=50, p_a_trace_max=1e4, diagnostics=1, mu_a=1e-10)
    run = ic.simulate(plant, c, ic.targets.sine(period=100), 400, record=("p_a_trace",))
    trace = run.signals["p_a_trace"].ravel()
    assert trace.max() <= 1e4 * (1 + 1e-12) and trace.max() > 0.99e4  # it winds up to the cap
    free = IDRNN(seed=0, warmup=50, p_a_trace_max=float("inf"), diagnostics=1, mu_a=1e-10)
    run = ic.simulate(plant, free, ic.targets.sine(period=100), 400, record=("p_a_trace",))
    assert run.signals["p_a_trace"].max() > 1e6  # unbounded it winds up beyond
    assert IDRNN(seed=0).p_a_trace_max == 1e10
    assert IDRNN(seed=0, preset="paper-literal").p_a_trace_max == float("inf")


def test_for_plant_warns_where_the_horizon_stops_short_of_an_input_delay():
    import warnings

    plant = ic.plants.make("rnn-delayed", seed=0)  # the input delayed 50 ticks
    for kw in ({"delay": 49}, {"delay": 20}, {"preset": "paper-literal"}):
        with pytest.warns(UserWarning, match=r"IDRNN.for_plant: .*50 ticks.*delay >= 50"):
            IDRNN.for_plant(plant, seed=0, **kw)
    for wrong in (49, 51):  # the dead-time form needs the plant's to the tick
        with pytest.warns(UserWarning, match=rf"dead_time={wrong} .*pass dead_time=50$"):
            IDRNN.for_plant(plant, seed=0, dead_time=wrong)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert IDRNN.for_plant(plant, seed=0, delay=55).dead_time == 0
        through = IDRNN.for_plant(plant, seed=0)  # the default runs through the dead time
        assert (through.dead_time, through.lookahead, through.preview) == (50, 0, 50)
        IDRNN.for_plant(ic.plants.make("rnn-converging", seed=0), seed=0)


def _peak_allocations(plant_name: str, params: dict, n_r: int, ticks: int = 35) -> list[int]:
    """Peak bytes traced during each tick of a closed loop of an IDRNN of ``n_r`` neurons."""
    import tracemalloc

    plant = ic.plants.make(plant_name, seed=1)
    ctrl = IDRNN.for_plant(plant, seed=0, warmup=5, n_r=n_r, **params)
    x = plant.x0.copy()
    peaks = []
    for _ in range(ticks):
        y = plant.output(x)
        tracemalloc.start()
        u = ctrl.step(y, np.array([0.2]))
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
        x = plant.update(x, u)
    return peaks


@pytest.mark.parametrize(("plant_name", "params"), [
    ("rnn-converging", {}), ("rnn-converging", {"regularizer": "exact", "regularize_every": 1}),
    ("linear-oscillator", {"delay": 5}), ("rnn-delayed", {}),
])
def test_a_tick_allocates_nothing_that_grows_with_the_reservoir(plant_name, params):
    """The hot loop runs in preallocated buffers: after the first ticks (which make the lazy
    buffers), what a tick allocates (small Python objects, numpy's fixed iterator buffer) is
    the same for 100 and for 300 neurons, on learning and regularising ticks alike."""
    small, large = (_peak_allocations(plant_name, params, n) for n in (100, 300))
    assert max(large[12:]) < 8 * 300 * 300  # not one matrix of the larger size
    assert abs(max(large[12:]) - max(small[12:])) < 8 * 100, (small, large)

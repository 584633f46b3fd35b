"""The DRA: one tick by hand, the applied action learned, preview, purity, checkpoints."""

import numpy as np
import pytest
from contract_helpers import assert_output_is_the_pure_action_of_step
from threadpoolctl import threadpool_limits

import ideomotor_ctrl as ic
from ideomotor_ctrl import rls
from ideomotor_ctrl.controllers.dra import DRA


@pytest.fixture(autouse=True)
def one_blas_thread():
    """100 x 100 products: OpenBLAS's threads only slow them down on a loaded machine."""
    with threadpool_limits(limits=1):
        yield


def manual_tick(c, y, r):
    """The DRA's tick written out with plain numpy, from the controller's current state."""
    s, res, d = c.state, c.reservoir, c.delay
    tick = c.tick
    y_old = s.y_past[(tick + 1) % (d + 1)]

    def advance(v, inputs):
        return res.decay * v + res.tau * (res.W_rr @ np.tanh(v + res.bias) + res.W_in @ inputs)

    v_t = advance(s.v_t, np.concatenate([y_old, y]))
    P, W = s.P.copy(), s.W.copy()
    rls.rls_step(P, W, s.u_past[tick % d], v_t, mu=c.mu, lam=c.lam, regularizer=c.regularizer)
    v_c = advance(s.v_c, np.concatenate([y, r]))
    return np.clip(W @ v_c, c.u_min, c.u_max), v_t, v_c, W


def test_one_tick_matches_the_architecture_by_hand():
    c = DRA(seed=1, delay=4, u_min=-2.0, u_max=2.0)
    rng = np.random.default_rng(0)
    for _ in range(30):
        c.step(rng.normal(size=1), rng.normal(size=1))
    y, r = np.array([0.3]), np.array([-0.2])
    u_hand, v_t, v_c, W = manual_tick(c, y, r)
    u = c.step(y, r)
    np.testing.assert_allclose(u, u_hand, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(c.state.v_t, v_t, rtol=1e-12)
    np.testing.assert_allclose(c.state.v_c, v_c, rtol=1e-12)
    np.testing.assert_allclose(c.state.W, W, rtol=1e-10, atol=1e-12)


def test_learns_the_applied_clipped_action_delta_ticks_late():
    c = DRA(seed=0, delay=3, u_min=-0.1, u_max=0.1, readout_init_std=5.0)
    rng = np.random.default_rng(2)
    us, learned = [], []
    for _ in range(40):
        us.append(c.step(rng.normal(size=1), rng.normal(size=1)))
        learned.append(c.signals()["learned_action"].copy())
    us, learned = np.array(us), np.array(learned)
    assert np.all(np.abs(us) <= 0.1) and np.any(np.abs(us) == 0.1)  # the limits bite
    assert np.all(np.isnan(learned[:3]))
    np.testing.assert_array_equal(learned[3:], us[:-3])


def test_preview_gives_the_reference_delta_ticks_ahead():
    plant = ic.plants.make("heating-tank")
    ref = ic.targets.heating_tank_profile()
    a = DRA.for_plant(plant, seed=3, delay=7)
    run = ic.simulate(plant, a, ref, steps=60)
    b = DRA.for_plant(plant, seed=3, delay=7)
    R = plant.scaling.normalise_y(ref(np.arange(67)))
    Y = plant.scaling.normalise_y(run.y)
    u = [b.step(Y[k], R[k + 7]) for k in range(60)]
    np.testing.assert_array_equal(plant.scaling.physical_u(np.array(u)), run.u)


def test_for_plant_uses_the_plants_normalised_limits():
    c = DRA.for_plant(ic.plants.make("heating-tank"), seed=0)
    np.testing.assert_array_equal([c.u_min[0], c.u_max[0]], [-1.0, 1.0])
    assert ic.controllers.make("dra", seed=0, plant=ic.plants.make("heating-tank")).u_max[0] == 1


@pytest.mark.parametrize("kw", [{}, {"readout_inputs": True, "readout_bias": True},
                                {"noise_std": 0.3, "noise_ticks": 20}])
def test_output_predicts_step_without_changing_state(kw):
    c = DRA(seed=2, delay=5, **kw)
    assert_output_is_the_pure_action_of_step(c, ticks=40)


def test_checkpoint_resume_and_reset_are_bit_for_bit():
    plant = ic.plants.make("heating-tank")
    ref = ic.targets.heating_tank_profile()
    full = ic.simulate(plant, DRA.for_plant(plant, seed=4), ref, steps=300)
    b = DRA.for_plant(plant, seed=4)
    first = ic.simulate(plant, b, ref, steps=150, record_states=True)
    c = DRA.for_plant(plant, seed=4)
    c.set_state(b.get_state())
    x150 = plant.update(first.x[-1], first.u[-1])
    second = ic.simulate(plant, c, ic.targets.as_array(ref, 320)[150:], steps=150, x0=x150)
    assert np.array_equal(np.vstack([first.u, second.u]), full.u)
    b.reset()
    assert np.array_equal(ic.simulate(plant, b, ref, steps=300).u, full.u)


def test_zero_readout_without_noise_never_explores():
    # the exploration comes from the random initial read-out alone
    plant = ic.plants.make("heating-tank")
    c = DRA.for_plant(plant, seed=0, readout_init_std=0.0)
    run = ic.simulate(plant, c, ic.targets.heating_tank_profile(), steps=200)
    assert np.all(run.u == 6.0) and np.all(c.state.W == 0.0)


def test_controls_the_heating_tank():
    plant = ic.plants.make("heating-tank")
    c = DRA.for_plant(plant, seed=0)
    z = ic.targets.heating_tank_profile()
    # The target z[k] is seen at tick k as the goal for y[k + delta] (the paper's index).
    run = ic.simulate(plant, c, z(np.arange(3020) - 20), steps=3000)
    index = ic.metrics.sliding_l1(run.y, z(np.arange(3000)), window=900, delay=20)[-1]
    assert run.finished and index < 1.0  # best constant flow: 3.24 degC


def test_frozen_form_is_small_and_learns_nothing():
    plant = ic.plants.make("heating-tank")
    c = DRA.for_plant(plant, seed=0)
    ic.simulate(plant, c, ic.targets.heating_tank_profile(), steps=100)
    f = c.frozen()
    assert f.state.flat.size == c.n_r and f.preview == c.preview
    for _ in range(5):
        f.step(np.array([0.1]), np.array([0.0]))
    np.testing.assert_array_equal(f.W, c.state.W)
    assert DRA(seed=0, learn=False).W.shape == (1, 100)


def test_non_finite_measurement_writes_nothing():
    c = DRA(seed=0, delay=2)
    for _ in range(4):
        c.step(np.array([0.1]), np.array([0.0]))
    before = c.get_state()
    with pytest.raises(ic.ControllerFault, match="non-finite"):
        c.step(np.array([np.nan]), np.array([0.0]))
    assert np.array_equal(before, c.get_state())


@pytest.mark.parametrize("kw,match", [
    ({"delay": 0}, "delay=0"), ({"lam": 0.0}, "lam=0.0"), ({"lam": 1.5}, "lam=1.5"),
    ({"mu": -1.0}, "mu=-1.0"), ({"eta": 0.0}, "eta=0.0"), ({"n_r": 0}, "n_r=0"),
    ({"u_min": 1.0, "u_max": 0.0}, "u_min"), ({"regularizer": "magic"}, "regularizer='magic'"),
    ({"input_std": -0.1}, "input_std=-0.1"), ({"noise_ticks": -1}, "noise_ticks=-1"),
])
def test_bad_parameters_name_the_parameter(kw, match):
    with pytest.raises(ValueError, match=match):
        DRA(**kw)


def test_unknown_parameter_lists_the_allowed_ones():
    with pytest.raises(TypeError, match="lam"):
        DRA(lamda=0.9)


def test_for_plant_warns_where_the_window_stops_short_of_an_input_delay():
    import warnings

    plant = ic.plants.make("rnn-delayed", seed=0)  # the input delayed 50 ticks
    for delay in (20, 50):  # u[k - delay] reaches y[k] from delay 51 on
        with pytest.warns(UserWarning, match=r"DRA.for_plant: .*pass delay >= 51"):
            DRA.for_plant(plant, seed=0, delay=delay)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        DRA.for_plant(plant, seed=0, delay=51)

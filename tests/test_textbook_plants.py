"""The textbook plants against their analytic step responses and steady states, and the
disturbances against what they add."""

import math

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.plants.textbook import zoh

TEXTBOOK = ("first-order-lag", "second-order", "integrator-lag", "fopdt", "non-minimum-phase",
            "tank")


def step_response(plant, u: float, steps: int) -> np.ndarray:
    return plant.free_response(steps, u=u)[1][:, 0]


def test_first_order_lag_is_its_exponential():
    p = ic.plants.make("first-order-lag", gain=2.0, time_constant=5.0)
    t = np.arange(200) * 0.1
    np.testing.assert_allclose(step_response(p, 3.0, 200), 6.0 * (1 - np.exp(-t / 5.0)),
                               atol=1e-12)


def test_second_order_is_its_underdamped_response():
    w, z = 1.0, 0.2
    p = ic.plants.make("second-order", omega=w, zeta=z, gain=1.5)
    t = np.arange(400) * 0.1
    wd = w * math.sqrt(1 - z * z)
    phase = math.acos(z)
    exact = 1.5 * (1 - np.exp(-z * w * t) * np.sin(wd * t + phase) / math.sqrt(1 - z * z))
    np.testing.assert_allclose(step_response(p, 1.0, 400), exact, atol=1e-10)
    peak = step_response(p, 1.0, 400).max() / 1.5 - 1
    assert peak == pytest.approx(math.exp(-math.pi * z / math.sqrt(1 - z * z)), abs=1e-3)


def test_integrator_with_lag_ramps_at_its_gain():
    p = ic.plants.make("integrator-lag", gain=0.5, time_constant=2.0)
    t = np.arange(300) * 0.1
    exact = 0.5 * 2.0 * (t - 2.0 * (1 - np.exp(-t / 2.0)))
    np.testing.assert_allclose(step_response(p, 2.0, 300), exact, atol=1e-10)


def test_fopdt_is_the_lag_delayed_by_its_dead_time():
    p = ic.plants.make("fopdt", dead_time=1.0)
    lag = ic.plants.make("first-order-lag")
    y, y_lag = step_response(p, 1.0, 100), step_response(lag, 1.0, 100)
    assert p.delay == 10 and ic.protocols.declared_dead_time(p) == 10
    np.testing.assert_array_equal(y[:11], 0.0)
    np.testing.assert_allclose(y[10:], y_lag[:90], atol=1e-12)


def test_non_minimum_phase_first_moves_the_wrong_way():
    p = ic.plants.make("non-minimum-phase", gain=1.0, zero_time=1.0, t1=2.0, t2=0.5)
    y = step_response(p, 1.0, 600)
    t = np.arange(600) * 0.1
    # Partial fractions of (1 - s) / (s (2 s + 1)(0.5 s + 1)).
    exact = 1 - 2.0 * np.exp(-t / 2.0) + 1.0 * np.exp(-t / 0.5)
    np.testing.assert_allclose(y, exact, atol=1e-10)
    assert y[1:5].max() < 0 < y[-1]


@pytest.mark.parametrize("u", [2.0, 5.0, 10.0])
def test_tank_settles_at_its_square_law_level(u):
    p = ic.plants.make("tank", h0=0.0)
    y = step_response(p, u, 5000)
    assert y[-1] == pytest.approx(p.steady_state(u), rel=1e-6)
    assert p.steady_state(u) == pytest.approx(math.tanh(u / 5.0) ** 2)


def test_actions_are_clipped_to_the_limits():
    p = ic.plants.make("first-order-lag")
    np.testing.assert_array_equal(p.update(p.x0, [50.0]), p.update(p.x0, [10.0]))
    tank = ic.plants.make("tank")
    np.testing.assert_array_equal(tank.update(tank.x0, [-3.0]), tank.update(tank.x0, [0.0]))


@pytest.mark.parametrize("name", TEXTBOOK)
def test_every_textbook_plant_is_normalised_to_unit_limits(name):
    p = ic.plants.make(name)
    lo, hi = ic.protocols.normalised_limits(p)
    np.testing.assert_allclose([lo[0], hi[0]], [-1.0, 1.0])
    assert p.dt == pytest.approx(0.1)


@pytest.mark.parametrize(("name", "params", "word"), [
    ("first-order-lag", {"time_constant": 0.0}, "time_constant"),
    ("first-order-lag", {"gain": 0.0}, "gain"),
    ("second-order", {"zeta": -1.0}, "zeta"),
    ("first-order-lag", {"u_min": 1.0, "u_max": 0.0}, "u_min"),
    ("tank", {"area": -1.0}, "area"),
    ("fopdt", {"dead_time": -1.0}, "dead_time"),
    ("first-order-lag", {"signal_rms": 0.0, "snr_db": 10.0}, "signal_rms"),
])
def test_bad_parameters_are_named(name, params, word):
    with pytest.raises(ValueError, match=word):
        ic.plants.make(name, **params)


def test_zoh_of_an_integrator_is_exact():
    Ad, Bd = zoh([[0.0]], [[2.0]], 0.5)
    assert Ad[0, 0] == 1.0 and Bd[0, 0] == pytest.approx(1.0)


def test_input_load_and_output_step_add_at_their_times():
    base = ic.plants.make("first-order-lag")
    p = ic.plants.make("first-order-lag", load=1.0, load_time=0.5, output_step=-0.3,
                       output_time=1.0)
    assert p.time_varying
    run = ic.simulate(p, ic.PID(kp=0.0), 0.0, steps=40)
    t = np.arange(40) * 0.1
    lag = 2.0 * (1 - np.exp(-np.maximum(t - 0.5, 0) / 5.0))  # the load enters from tick 5 on
    np.testing.assert_allclose(run.y[:, 0], lag - 0.3 * (t >= 1.0 - 1e-9), atol=1e-12)
    assert base.output(base.x0)[0] == 0.0


def test_load_is_added_after_the_action_limits():
    p = ic.plants.make("first-order-lag", load=5.0)
    x1 = p.update(p.x0, [10.0], t=0.0)
    free = ic.plants.make("first-order-lag", u_max=15.0)
    np.testing.assert_allclose(x1, free.update(free.x0, [15.0]))


def test_noise_has_the_stated_snr_and_follows_the_seed():
    def noisy(seed):
        p = ic.plants.make("first-order-lag", snr_db=20.0, signal_rms=0.5, seed=seed)
        return ic.simulate(p, ic.PID(kp=0.0), 0.0, steps=6000).y[:, 0]

    a, b, c = noisy(np.random.SeedSequence(1)), noisy(np.random.SeedSequence(1)), noisy(2)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert np.std(a) == pytest.approx(0.05, rel=0.05)


def test_gain_drift_scales_the_action_with_time():
    p = ic.plants.make("first-order-lag", gain_drift=0.1)
    x_late = p.update(p.x0, [1.0], t=10.0)  # gain doubled at t = 10 s
    ref = ic.plants.make("first-order-lag")
    np.testing.assert_allclose(x_late, ref.update(ref.x0, [2.0]))

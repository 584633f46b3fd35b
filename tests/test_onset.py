"""How a plant's step response starts: how much of it shows one tick after an action
(``protocols.onset_ratio``), whether it first goes the wrong way
(``protocols.inverse_response``), how long it lags behind a dead time
(``protocols.apparent_lag``) and whether it shows a zero outside the unit circle
(``protocols.unstable_zero``), from which ``IDRNN.for_plant`` runs Algorithm 3 on a plant of
relative degree two, with a non-minimum-phase zero, or whose lag dominates its dead time."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn.sizing import (
    DEAD_TIME_MARGIN,
    SLOW_ONSET,
    plant_params,
    zero_horizon,
)
from ideomotor_ctrl.plants import InputDelay
from ideomotor_ctrl.protocols import (
    LAG_POINT,
    UNDERSHOOT,
    apparent_lag,
    inverse_response,
    onset_ratio,
    unstable_zero,
)


def test_a_sampled_first_order_lag_shows_its_closed_form():
    # y[k] = K (1 - a^k) u from rest with a = exp(-dt / T): the ratio is (1 - a) / (1 - a^10)
    plant = ic.plants.make("first-order-lag")
    a = math.exp(-plant.dt_s / plant.time_constant)
    assert onset_ratio(plant) == pytest.approx((1 - a) / (1 - a**10), rel=1e-9)


@pytest.mark.parametrize("den, slow", [([1, 0.5, 1], True), ([1, 1, 0], True),
                                       ([1, 3, 2], False), ([1, 30, 200], False)])
def test_a_sampled_second_order_system_matches_python_controls_step_response(den, slow):
    sys = control.sample_system(control.tf([1], den), 0.1)
    plant = ic.plants.from_iosystem(control.ss(sys), u_min=-1, u_max=1)
    y = control.step_response(sys, T=np.arange(11) * 0.1).outputs.ravel()
    assert onset_ratio(plant) == pytest.approx(abs(y[1]) / np.abs(y[1:]).max(), rel=1e-9)
    # relative degree two shows about 1 / 10^2 while its poles are slow against ten ticks
    assert (onset_ratio(plant) < SLOW_ONSET) == slow


def test_a_dead_time_shows_nothing_in_the_first_tick_and_no_move_gives_nan():
    lag = ic.plants.make("first-order-lag")
    assert onset_ratio(InputDelay(lag, 3)) == 0.0
    assert math.isnan(onset_ratio(InputDelay(lag, 12)))  # no move within the 10 ticks


def test_random_networks_answer_at_once_but_for_a_tiny_one_step_gain():
    # y = c'x, x[k+1] = (1 - l tau) x[k] + tau W tanh(x[k]) + b u[k] moves in the next tick by
    # c'b du; a draw whose c'b is tiny moves (a few in a thousand:
    # studies/control_tasks/slow_onset.md)
    for name in ("rnn-converging", "rnn-oscillatory", "rnn-diverging"):
        for seed in range(1, 6):
            assert onset_ratio(ic.plants.make(name, seed=seed)) > SLOW_ONSET, (name, seed)
    tiny = ic.plants.make("rnn-converging", seed=329)
    cb = abs(float((tiny.C @ tiny.B)[0, 0]))
    assert cb < 1e-4 * np.linalg.norm(tiny.C) * np.linalg.norm(tiny.B)
    assert onset_ratio(tiny) < 1e-3


def test_for_plant_runs_algorithm_3_where_the_onset_is_slow():
    for name in ("second-order", "integrator-lag", "aircraft-pitch"):
        assert plant_params(ic.plants.make(name), {})["delay"] == DEAD_TIME_MARGIN, name
    second = ic.plants.make("second-order")
    assert plant_params(second, {"delay": 0})["delay"] == 0  # told: kept
    assert "delay" not in plant_params(second, {}, "paper-literal")
    for name in ("first-order-lag", "tank", "rnn-oscillatory"):
        assert "delay" not in plant_params(ic.plants.make(name, seed=1), {}), name
    assert ic.IDRNN.for_plant(second, seed=0).delay == DEAD_TIME_MARGIN


@pytest.mark.parametrize("a", [1.0, 2.0])
def test_an_inverse_response_turns_when_python_controls_step_response_does(a):
    # G(s) = (1 - a s) / ((2 s + 1)(0.5 s + 1)) sampled at 0.1 s: the step response dips below
    # 0 and takes the settled sign at the tick python-control's step_response first does
    sys = control.sample_system(control.tf([-a, 1], [1, 2.5, 1]), 0.1)
    plant = ic.plants.from_iosystem(control.ss(sys), u_min=-1, u_max=1)
    y = control.step_response(sys, T=np.arange(201) * 0.1).outputs.ravel()
    assert y[1] < 0 and y[-1] > 0
    assert inverse_response(plant) == int(np.argmax(y > 0))


def test_no_inverse_response_where_the_plant_starts_the_settled_way_or_barely_dips():
    for name in ("first-order-lag", "second-order", "tank", "linear-oscillator"):
        assert inverse_response(ic.plants.make(name)) == 0, name
    # a dip of 7 % of the settled change is below UNDERSHOOT: the one-step inverse copes
    sys = control.sample_system(control.tf([-0.5, 1], [1, 2.5, 1]), 0.1)
    shallow = ic.plants.from_iosystem(control.ss(sys), u_min=-1, u_max=1)
    y = control.step_response(sys, T=np.arange(201) * 0.1).outputs.ravel()
    assert y[1] < 0 and -y.min() < UNDERSHOOT * y[-1]
    assert inverse_response(shallow) == 0


def test_for_plant_runs_algorithm_3_beyond_an_inverse_response():
    nmp = ic.plants.make("non-minimum-phase")
    assert plant_params(nmp, {})["delay"] == inverse_response(nmp) + DEAD_TIME_MARGIN
    assert "delay" not in plant_params(nmp, {}, "paper-literal")


@pytest.mark.parametrize("time_constant, dead_time", [(5.0, 1.0), (2.0, 3.0), (0.5, 8.0)])
def test_the_lag_behind_a_dead_time_is_the_63_percent_point_of_the_sampled_step(time_constant,
                                                                                 dead_time):
    # python-control's step response of K / (T s + 1) sampled at 0.1 s, delayed L ticks: the
    # first tick at 1 - 1/e of its value at the window's end, less L
    plant = ic.plants.make("fopdt", time_constant=time_constant, dead_time=dead_time)
    L, window = plant.delay, 200
    sys = control.sample_system(control.tf([2.0], [time_constant, 1.0]), 0.1)
    y = control.step_response(sys, T=np.arange(window + 1) * 0.1).outputs.ravel()
    delayed = np.concatenate([np.zeros(L), y[:window + 1 - L]])
    expected = int(np.argmax(delayed >= LAG_POINT * delayed[-1])) - L
    assert apparent_lag(plant, dead_time=L) == expected
    assert abs(expected - time_constant / 0.1) <= 2  # about T in ticks


def test_behind_a_declared_dead_time_the_lag_chooses_the_algorithm():
    # lag-dominated (T > L): Algorithm 3 beyond the dead time; else Algorithm 2 through it
    lagging = ic.plants.make("fopdt", time_constant=5.0, dead_time=1.0)   # L 10, T 49
    delayed = ic.plants.make("fopdt", time_constant=0.5, dead_time=8.0)   # L 80, T 5
    assert plant_params(lagging, {})["delay"] == 10 + DEAD_TIME_MARGIN
    assert "delay" not in plant_params(delayed, {})
    assert plant_params(delayed, {})["dead_time"] == 80
    # a choice given by the caller, or the paper's preset, is left alone
    assert plant_params(lagging, {"dead_time": 10})["dead_time"] == 10
    assert "dead_time" not in plant_params(lagging, {}, preset="paper-literal")


@pytest.mark.parametrize("num, den, expected", [
    ([1.0, -1.2], [1.0, -1.5, 0.7], 1.2),             # a zero outside
    ([1.0, 0.5, -0.5], [1.0, -1.8, 1.05, -0.2], 0.0),  # zeros at 0.5 and -1: none outside
    ([0.3, 0.1], [1.0, -1.3, 0.4], 0.0),              # a zero inside
    ([1.0, -3.0, 2.24], [1.0, -1.2, 0.5, -0.1], 1.6),  # a pair 1.4, 1.6: the larger
])
def test_the_zero_outside_is_python_controls_zero_of_the_same_system(num, den, expected):
    sys = control.tf(num, den, 1.0)
    plant = ic.plants.from_iosystem(control.ss(sys), u_min=-1, u_max=1)
    outside = [abs(z) for z in control.zeros(sys) if abs(z) > 1.0]
    assert max(outside, default=0.0) == pytest.approx(expected, rel=1e-9)
    assert unstable_zero(plant) == pytest.approx(expected, rel=1e-6)


def test_the_linear_oscillator_shows_its_zero_and_for_plant_runs_algorithm_3():
    # [y; x][k+1] = A [y; x][k] + 0.1 [1; 0.5] u[k]: y's zero at 1.045, whose one-step inverse
    # (Algorithm 2) grows 1.045 times a tick; for_plant runs Algorithm 3 over its e-fold ticks
    plant = ic.plants.make("linear-oscillator")
    zero = control.ss(plant.A, plant.B, plant.C, 0, 1.0).zeros()
    assert unstable_zero(plant) == pytest.approx(float(np.abs(zero).max()), rel=1e-9)
    assert zero_horizon(unstable_zero(plant)) == 23
    ctrl = ic.IDRNN.for_plant(plant, seed=1000)
    assert ctrl.delay == 23
    run = ic.simulate(plant, ctrl, ic.targets.sine(period=100), steps=3000)
    assert run.mae(last=100) < 0.01  # Algorithm 2 here ends near 1e5


def test_a_zero_far_outside_with_too_shallow_a_dip_for_a_turn_gets_a_short_horizon():
    # (0.1 z - 0.3) / (z^2 - 1.2 z + 0.35): the step response dips 0.1 against a settled -1.33,
    # below UNDERSHOOT, so no turn shows; the zero at 3 gives delay ceil(1 / ln 3) = 1
    sys = control.tf([0.1, -0.3], [1.0, -1.2, 0.35], 1.0)
    plant = ic.plants.from_iosystem(control.ss(sys), u_min=-10, u_max=10)
    assert inverse_response(plant) == 0 and unstable_zero(plant) == pytest.approx(3.0)
    reference = ic.targets.sine(period=100)
    ctrl = ic.IDRNN.for_plant(plant, seed=1000)
    assert ctrl.delay == 1
    chosen, algorithm_2 = (ic.simulate(plant, c, reference, steps=3000).mae(last=100) for c in
                           (ctrl, ic.IDRNN.for_plant(plant, seed=1000, delay=0)))
    assert chosen < 0.01 and algorithm_2 > 1.0


def test_no_zero_is_read_off_a_nonlinear_or_multivariable_response():
    for name in ("rnn-converging", "rnn-oscillatory", "rnn-diverging"):
        for seed in range(1, 6):
            assert unstable_zero(ic.plants.make(name, seed=seed)) == 0.0, (name, seed)
    for name in ("tank", "quadruple-tank-nonmin-phase", "first-order-lag", "fopdt"):
        assert unstable_zero(ic.plants.make(name)) == 0.0, name
    # a zero barely outside, whose mode grows e-fold only after the 200-tick window: none
    slow = control.tf([1.0, -1.001], [1.0, -1.2, 0.35], 1.0)
    assert unstable_zero(ic.plants.from_iosystem(control.ss(slow), u_min=-1, u_max=1)) == 0.0

"""Integral action (``integral_gain``, ``integral_zone``): the tick runs on ``r + z``, so an
IDRNN with it acts as its twin without it shown ``r + z``, bit for bit; ``z`` sums
``gain (r - y)`` over the ticks after warm-up whose error lies within the zone; off it is the
IDRNN without the option and keeps run keys; it resumes from a checkpoint; bad values are
refused by name; on the drifting lag it removes the offset the default leaves."""

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn import IDRNN
from ideomotor_ctrl.seeding import seed_streams

KW = {"n_r": 20, "warmup": 10}


def stimuli(ticks: int = 60, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    y = rng.normal(0.0, 0.01, (ticks, 1))
    return y, y + rng.normal(0.0, 0.004, (ticks, 1))  # errors about the zone


@pytest.mark.parametrize("extra", [{}, {"delay": 4}])
def test_the_tick_is_the_twin_shown_r_plus_the_sum_of_small_errors(extra):
    gain, zone = 0.3, 0.005
    ctrl = IDRNN(seed=2, integral_gain=gain, integral_zone=zone, **KW, **extra)
    twin = IDRNN(seed=2, **KW, **extra)
    ys, rs = stimuli()
    z, inside = np.zeros(1), 0
    for k, (y, r) in enumerate(zip(ys, rs, strict=True)):
        np.testing.assert_array_equal(ctrl.state.integral, z)
        assert np.array_equal(ctrl.output(y, r), twin.output(y, r + z))
        assert np.array_equal(ctrl.step(y, r), twin.step(y, r + z))
        if k >= KW["warmup"] and abs(r[0] - y[0]) < zone:  # conditional integration
            z = z + gain * (r - y)
            inside += 1
    assert 10 < inside < len(ys) - KW["warmup"]  # the zone both held and refused ticks


def test_off_it_is_the_idrnn_without_it_and_keeps_run_keys():
    a, b = IDRNN(seed=1, integral_gain=0.0, **KW), IDRNN(seed=1, **KW)
    assert "integral" not in a.state.layout and a.params == b.params
    assert not {"integral_gain", "integral_zone"} & set(ic.controllers.resolve("idrnn", {}))
    for y, r in zip(*stimuli(), strict=True):
        assert np.array_equal(a.step(y, r), b.step(y, r))
    on = ic.controllers.resolve("idrnn", {"integral_gain": 0.1})
    assert on["integral_gain"] == 0.1 and on["integral_zone"] == 0.01


def test_it_resumes_from_a_checkpoint_bit_for_bit():
    ys, rs = stimuli()
    ctrl = IDRNN(seed=3, integral_gain=0.3, integral_zone=0.005, **KW)
    for y, r in zip(ys[:40], rs[:40], strict=True):
        ctrl.step(y, r)
    assert np.any(ctrl.state.integral != 0.0)
    twin = IDRNN(seed=3, integral_gain=0.3, integral_zone=0.005, **KW)
    twin.set_state(ctrl.get_state())
    for y, r in zip(ys[40:], rs[40:], strict=True):
        assert np.array_equal(ctrl.step(y, r), twin.step(y, r))


@pytest.mark.parametrize("kw, match", [({"integral_gain": -0.1}, "integral_gain=-0.1"),
                                       ({"integral_zone": 0.0}, "integral_zone=0.0"),
                                       ({"integral_gain": "x"}, "integral_gain='x'")])
def test_bad_values_are_refused_by_name(kw, match):
    with pytest.raises((TypeError, ValueError), match=match):
        IDRNN(**kw)


def test_it_removes_the_offset_the_default_leaves_on_the_drifting_lag():
    ss = seed_streams(1000)  # a tuning seed
    errors = []
    for kw in ({}, {"integral_gain": 0.1, "integral_zone": 0.005}):
        plant = ic.plants.make("first-order-lag", seed=ss[0], gain_drift=0.002)
        ctrl = ic.controllers.make("idrnn", seed=ss[1], plant=plant, **kw)
        run = ic.simulate(plant, ctrl, ic.targets.square_wave(period=2000, amplitude=0.5), 3000)
        errors.append(run.mae(last=500))
    assert errors[1] < errors[0] / 3

"""Integral action (``integral_gain``, ``integral_zone``): the tick runs on ``r + z``, so an
IDRNN with it acts as its twin without it shown ``r + z``, bit for bit; ``z`` sums
``gain (r[k] - y[k])`` over the ticks after warm-up whose error lies within the zone, ``r[k]``
the reference shown ``preview`` ticks before; it is on where
RLS tracks by Algorithm 2 or 3 and leaves no trace off; it resumes from a checkpoint; bad values
are refused by name; on the drifting lag it lowers the offset the IDRNN without it leaves."""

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


@pytest.mark.parametrize("extra, preview", [({}, 0), ({"delay": 4}, 4),
                                            ({"delay": 4, "preview": 7}, 7)])
def test_the_tick_is_the_twin_shown_r_plus_the_sum_of_small_errors(extra, preview):
    """``z`` sums the tracking error ``r[k] - y[k]``: a controller shown ``rs[k] =
    r[k + preview]`` compares ``y[k]`` with ``rs[k - preview]``."""
    gain, zone = 0.3, 0.005
    ctrl = IDRNN(seed=2, integral_gain=gain, integral_zone=zone, **KW, **extra)
    twin = IDRNN(seed=2, integral_gain=0.0, **KW, **extra)
    assert ctrl.preview == preview
    ys, rs = stimuli(90)
    rs[preview:] = ys[:len(ys) - preview] + (rs - ys)[preview:]  # r[k] - y[k] about the zone
    z, inside = np.zeros(1), 0
    for k, (y, r) in enumerate(zip(ys, rs, strict=True)):
        np.testing.assert_array_equal(ctrl.state.integral, z)
        assert np.array_equal(ctrl.output(y, r), twin.output(y, r + z))
        assert np.array_equal(ctrl.step(y, r), twin.step(y, r + z))
        due = rs[k - preview]
        if k >= max(KW["warmup"], preview) and abs(due[0] - y[0]) < zone:  # conditional
            z = z + gain * (due - y)
            inside += 1
    assert 10 < inside < len(ys) - KW["warmup"]  # the zone both held and refused ticks


def test_with_a_preview_it_sums_the_tracking_error_on_a_sine():
    """Algorithm 3 tracking a sine (tuning seed), replayed: shown ``r[k + delay]``, the
    integral compares ``y[k]`` with ``r[k]``, within the zone on most ticks of good tracking
    (``r[k + delay] - y[k]`` lies outside on all but a few)."""
    ss = seed_streams(1000)
    plant = ic.plants.make("second-order", seed=ss[0])
    ctrl = ic.controllers.make("idrnn", seed=ss[1], plant=plant)
    d = ctrl.preview
    assert ctrl.delay == d == 5 and ctrl.integral_gain == 0.03
    run = ic.simulate(plant, ctrl, ic.targets.sine(period=300), 2000)
    yn, rn = plant.scaling.normalise_y(run.y), plant.scaling.normalise_y(run.r)
    replay = ic.controllers.make("idrnn", seed=ss[1], plant=plant)
    summed = 0
    for k in range(len(yn) - d):
        before = replay.state.integral.copy()
        replay.step(yn[k], rn[k + d])
        summed += k >= 1500 and bool(np.any(replay.state.integral != before))
    inside = np.abs(rn - yn)[1500:-d, 0] < ctrl.integral_zone
    ahead = np.abs(rn[d:] - yn[:-d])[1500:, 0] < ctrl.integral_zone
    assert summed == inside.sum() > 0.5 * inside.size > 0.2 * inside.size > ahead.sum()


def test_on_where_rls_tracks_by_algorithm_2_or_3_and_off_it_leaves_no_trace():
    names = {"integral_gain", "integral_zone"}
    for kw in ({}, {"delay": 5}, {"delay": 20}):  # studies/control_tasks/integral_action.md
        p = ic.controllers.resolve("idrnn", kw)
        assert (p["integral_gain"], p["integral_zone"]) == (0.03, 0.005)
    for kw in ({"dead_time": 5}, {"learning": "lms"}, {"learn": False}):  # not measured there
        assert not names & set(ic.controllers.resolve("idrnn", kw))
    assert not names & set(ic.controllers.resolve("idrnn-paper-literal", {}))
    a, b = IDRNN(seed=1, integral_gain=0.0, **KW), IDRNN(seed=1, dead_time=0, **KW)
    assert "integral" not in a.state.layout and "integral" in b.state.layout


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


def test_it_lowers_the_offset_on_the_drifting_lag():
    ss = seed_streams(1000)  # a tuning seed
    errors = []
    for kw in ({"integral_gain": 0.0}, {}):
        plant = ic.plants.make("first-order-lag", seed=ss[0], gain_drift=0.002)
        ctrl = ic.controllers.make("idrnn", seed=ss[1], plant=plant, **kw)
        run = ic.simulate(plant, ctrl, ic.targets.square_wave(period=2000, amplitude=0.5), 3000)
        errors.append(run.mae(last=500))
    assert errors[1] < errors[0] / 1.5

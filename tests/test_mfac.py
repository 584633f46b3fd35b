"""MFAC (Hou's compact-form dynamic linearisation) against its textbook behaviour: it tracks a
set-point step on a first-order lag and on a nonlinear plant, and its pseudo-partial derivative
estimate approaches the plant's one-step gain."""

import numpy as np
import pytest
from contract_helpers import assert_output_is_the_pure_action_of_step

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.mfac import MFAC


@pytest.mark.parametrize(("name", "level"), [("first-order-lag", 0.5), ("tank", 0.7)])
def test_tracks_a_set_point_step(name, level):
    plant = ic.plants.make(name)
    ctrl = ic.controllers.make("mfac", plant=plant)
    run = ic.simulate(plant, ctrl, level, steps=3000)
    assert run.status == "finished"
    assert abs(run.y[-1, 0] - level) < 1e-3
    assert np.abs(run.y[-500:, 0] - level).max() < 5e-3


def test_ppd_estimate_approaches_the_one_step_gain():
    plant = ic.plants.make("first-order-lag")
    ctrl = MFAC.for_plant(plant, lam=1.0)
    run = ic.simulate(plant, ctrl, ic.targets.square_wave(period=100, amplitude=0.3),
                      steps=3000, record=["phi"])
    gain = float(plant.Bd[0, 0] * plant.scaling.u_scale[0] / plant.scaling.y_scale[0])
    assert run.signals["phi"][-1, 0] == pytest.approx(gain, rel=0.3)


def test_reset_when_the_estimate_changes_sign():
    ctrl = MFAC(phi0=0.5, eta=1.9, mu=1e-6, lam=1.0)
    ctrl.step(np.array([0.0]), np.array([1.0]))  # du = +0.6 * 0.5 / 1.25 = 0.24
    ctrl.step(np.array([-5.0]), np.array([1.0]))  # dy = -5: the estimate turns negative
    assert ctrl.state.get("phi") == 0.5


def test_contract_output_is_pure_frozen_and_checkpoints():
    ctrl = MFAC(u_min=-1.0, u_max=1.0)
    assert_output_is_the_pure_action_of_step(ctrl, 50)
    twin = ctrl.frozen()
    phi = twin.state.get("phi")
    for k in range(10):
        twin.step(np.array([0.1 * k]), np.array([0.5]))
    assert twin.state.get("phi") == phi
    saved = ctrl.get_state()
    a = ctrl.step(np.array([0.3]), np.array([0.0]))
    ctrl.set_state(saved)
    np.testing.assert_array_equal(a, ctrl.step(np.array([0.3]), np.array([0.0])))
    assert ctrl.to_iosystem().nstates == ctrl.state.flat.size


def test_limits_and_bad_parameters():
    ctrl = MFAC(lam=1e-3, u_min=-1.0, u_max=1.0)
    assert ctrl.step(np.array([0.0]), np.array([100.0]))[0] == 1.0
    for kwargs, word in [({"eta": 2.0}, "eta"), ({"mu": 0.0}, "mu"), ({"rho": 1.5}, "rho"),
                         ({"lam": 0.0}, "lam"), ({"phi0": 0.0}, "phi0"),
                         ({"u_min": 2.0, "u_max": 1.0}, "u_min")]:
        with pytest.raises(ValueError, match=word):
            MFAC(**kwargs)

"""MRAC against its textbook behaviour (Astrom and Wittenmark ch. 5): on a first-order plant
under a square-wave command the parameters converge to the matching values."""

import numpy as np
import pytest
from contract_helpers import assert_output_is_the_pure_action_of_step

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.mrac import MRAC, matching_parameters


def lag_and_matching():
    plant = ic.plants.make("first-order-lag")
    u_scale = float(plant.scaling.u_scale[0])
    theta = matching_parameters(float(plant.Ad[0, 0]), float(plant.Bd[0, 0]) * u_scale,
                                model_time_constant=1.0, dt=0.1)
    return plant, theta


@pytest.mark.parametrize("rule", ["mit", "lyapunov"])
@pytest.mark.parametrize("reference", ["command", "model-output"])
def test_parameters_converge_to_the_matching_values(rule, reference):
    plant, theta = lag_and_matching()
    ctrl = ic.controllers.make("mrac" if rule == "mit" else "mrac-lyapunov", plant=plant,
                               reference=reference)
    ref = (ic.targets.square_wave(period=400) if reference == "command"
           else ic.targets.reference_model(period=400, time_constant=10.0))
    run = ic.simulate(plant, ctrl, ref, steps=4000, record=["y_m"])
    np.testing.assert_allclose(ctrl.theta, theta, rtol=1e-3)
    tail = np.abs(run.y[-400:, 0] - run.signals["y_m"][-400:, 0]).mean()
    assert tail < 1e-4
    if reference == "model-output":  # the model's output is the reference itself
        assert run.mae(last=400) < 1e-4


def test_mit_rule_with_a_large_gain_does_not_converge():
    """The MIT rule's known instability for a large gain times the command's amplitude."""
    plant, theta = lag_and_matching()
    ctrl = ic.controllers.make("mrac", plant=plant, gamma=5.0)
    ic.simulate(plant, ctrl, ic.targets.square_wave(period=400), steps=4000)
    assert abs(ctrl.theta[0] - theta[0]) > 0.1


def test_no_adaptation_keeps_theta0_and_frozen_stops_learning():
    plant, _ = lag_and_matching()
    ctrl = MRAC.for_plant(plant, gamma=0.0, theta0=(0.3, 0.1))
    ic.simulate(plant, ctrl, ic.targets.square_wave(period=40), steps=100)
    assert ctrl.theta == (0.3, 0.1)
    learner = MRAC.for_plant(plant)
    ic.simulate(plant, learner, ic.targets.square_wave(period=40), steps=100)
    twin = learner.frozen()
    before = twin.theta
    for k in range(20):
        twin.step(np.array([0.1 * k]), np.array([1.0]))
    assert twin.theta == before and twin.gamma == 0.0


def test_contract_output_is_pure_and_checkpoints_resume():
    ctrl = MRAC(u_min=-1.0, u_max=1.0, dt=0.1)
    assert_output_is_the_pure_action_of_step(ctrl, 50)
    saved = ctrl.get_state()
    a = [ctrl.step(np.array([0.2]), np.array([1.0])) for _ in range(5)]
    ctrl.set_state(saved)
    b = [ctrl.step(np.array([0.2]), np.array([1.0])) for _ in range(5)]
    np.testing.assert_array_equal(a, b)
    ctrl.reset()
    assert ctrl.theta == (0.0, 0.0)


def test_to_iosystem_has_the_state():
    ctrl = MRAC(dt=0.1)
    sys = ctrl.to_iosystem()
    assert sys.nstates == ctrl.state.flat.size


def test_limits_and_bad_parameters():
    ctrl = MRAC(theta0=(10.0, 0.0), u_min=-1.0, u_max=1.0)
    assert ctrl.step(np.array([0.0]), np.array([1.0]))[0] == 1.0
    for kwargs, word in [({"rule": "gradient"}, "rule"), ({"gamma": -1.0}, "gamma"),
                         ({"model_time_constant": 0.0}, "model_time_constant"),
                         ({"u_min": 1.0, "u_max": 0.0}, "u_min"), ({"direction": 0}, "direction"),
                         ({"theta0": (1.0,)}, "theta0"), ({"reference": "x"}, "reference")]:
        with pytest.raises(ValueError, match=word):
            MRAC(**kwargs)
    with pytest.raises(ic.controllers.ControllerFault):
        MRAC().step(np.array([np.nan]), np.array([0.0]))

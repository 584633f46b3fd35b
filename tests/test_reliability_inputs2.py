"""Bad input refused by name (probe42): each test gives the probe's input and checks the
message names the parameter and what is allowed, and that a good input still works."""

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import iosys

control = pytest.importorskip("control")


# --- discretize -------------------------------------------------------------------------------

def _pendulum():
    def rate(t, x, u, params):
        return [x[1], -params["g"] * np.sin(x[0]) + u[0]]

    return control.nlsys(rate, lambda t, x, u, params: x[:1], inputs=1, outputs=1, states=2,
                         params={"g": 9.81}, name="pendulum")


def test_discretize_keeps_the_params_and_passes_a_runs_params_on():
    d = ic.plants.discretize(_pendulum(), 0.05)
    assert d.params == {"g": 9.81}
    T, U = np.arange(20) * 0.05, np.zeros(20)
    # g = 0 and no input: the state is an equilibrium wherever it starts
    still = control.input_output_response(d, T, U, X0=[1.0, 0.0], params={"g": 0.0})
    assert np.array_equal(still.states[:, -1], [1.0, 0.0])
    moving = control.input_output_response(d, T, U, X0=[1.0, 0.0])
    assert moving.states[0, -1] < 0.9  # g = 9.81 pulls it down


def test_discretize_refuses_a_non_system_and_converts_a_transfer_function():
    with pytest.raises(TypeError, match=r"sys=.* \(function\) is not a python-control system: "
                                        r"give a continuous-time"):
        ic.plants.discretize(lambda x: x, 0.1)
    d = ic.plants.discretize(control.tf([1.0], [1.0, 1.0]), 0.1)
    exact = control.sample_system(control.ss(control.tf([1.0], [1.0, 1.0])), 0.1)
    x1 = d.dynamics(0, [1.0], [0.5])
    assert abs(x1[0] - (exact.A @ [1.0] + exact.B @ [0.5])[0]) < 1e-6
    with pytest.raises(TypeError, match=r"name=3 must be a string"):
        ic.plants.discretize(_pendulum(), 0.1, name=3)


# --- from_iosystem ----------------------------------------------------------------------------

def _three_inputs():
    return control.ss(np.eye(2) * 0.5, np.ones((2, 3)), np.ones((1, 2)), 0, dt=True)


def test_from_iosystem_limits_of_the_wrong_length_name_the_limit_and_the_inputs():
    with pytest.raises(ValueError, match=r"u_min has shape \(2,\): the plant has 3 inputs"):
        ic.plants.from_iosystem(_three_inputs(), u_min=[-1, -1], u_max=[1, 1])
    with pytest.raises(ValueError, match=r"u_max has shape \(4,\): the plant has 3 inputs"):
        ic.plants.from_iosystem(_three_inputs(), u_max=[1, 1, 1, 1])
    plant = ic.plants.from_iosystem(_three_inputs(), u_min=-1, u_max=[1, 2, 3])
    assert plant.u_min.tolist() == [-1.0] * 3 and plant.u_max.tolist() == [1.0, 2.0, 3.0]


def test_from_iosystem_refuses_a_name_that_is_not_a_string():
    with pytest.raises(TypeError, match=r"name=5 must be a string \(the plant's name\), not int"):
        ic.plants.from_iosystem(_three_inputs(), name=5)
    assert ic.plants.from_iosystem(_three_inputs(), name="three").name == "three"

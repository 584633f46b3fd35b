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


# --- controller_iosystem / closed_loop / blocks -----------------------------------------------

@pytest.fixture(scope="module")
def small():
    return ic.IDRNN(seed=0, n_r=5)


@pytest.mark.parametrize("dt", [0, None, float("nan"), -1.0, float("inf"), "a", False])
def test_to_iosystem_takes_a_discrete_timebase_only(small, dt):
    with pytest.raises(ValueError, match=rf"dt={dt!r} is not a discrete timebase: allowed True "
                                         r"\(unspecified sampling time\) or a finite"):
        small.to_iosystem(dt=dt)


def test_to_iosystem_keeps_a_valid_timebase(small):
    assert small.to_iosystem(dt=0.5).dt == 0.5 and small.to_iosystem().dt is True


@pytest.mark.parametrize("kwargs, error, message", [
    ({"inputs": ["a", "a"]}, ValueError, r"inputs=\['a', 'a'\] of system 'idrnn' repeats a name"),
    ({"outputs": 5}, TypeError, r"outputs=5 of system 'idrnn' must be a list of signal names"),
    ({"inputs": [1, 2]}, TypeError, r"inputs=\[1, 2\] .* must be a list of signal names"),
    ({"params": 5}, TypeError, r"params=5 must be a dict .*, not int"),
    ({"params": [1, 2]}, TypeError, r"params=\[1, 2\] must be a dict .*, not list"),
    ({"scaling": 5}, TypeError, r"scaling=5 \(int\) is not a scaling: allowed None or an "
                                r"ideomotor_ctrl.plants.Scaling"),
    ({"exact": "no"}, TypeError, r"exact='no' is not a boolean"),
])
def test_to_iosystem_keywords_are_checked(small, kwargs, error, message):
    with pytest.raises(error, match=message):
        small.to_iosystem(**kwargs)


def test_to_iosystem_scaling_of_the_wrong_size_is_refused(small):
    scaling = ic.plants.Scaling(y_offset=[0.0, 0.0], y_scale=[1.0, 2.0], u_offset=[0.0],
                                u_scale=[1.0])
    with pytest.raises(ValueError, match=r"scaling.y_offset has 2 entries: the controller has "
                                         r"1 measurements"):
        small.to_iosystem(scaling=scaling)
    sys = small.to_iosystem(inputs=["m", "ref"], params={"a": 1.0}, exact=False,
                            scaling=ic.plants.make("heating-tank").scaling)
    assert sys.input_labels == ["m", "ref"] and sys.params == {"a": 1.0}


def _lag(dt):
    return ic.plants.from_iosystem(control.ss([[0.5]], [[1.0]], [[1.0]], 0, dt=dt))


def test_closed_loop_checks_a_controller_systems_timebase(small):
    with pytest.raises(ValueError, match=r"controller 'idrnn' has sampling time dt=0.2: the "
                                         r"plant's is dt=0.1"):
        ic.closed_loop(_lag(0.1), small.to_iosystem(dt=0.2))
    assert ic.closed_loop(_lag(0.1), small.to_iosystem(dt=0.1)).dt == 0.1


def test_closed_loop_refuses_a_non_finite_state_and_a_non_string_name():
    plant = ic.plants.make("first-order-lag")
    with pytest.raises(ValueError, match=r"x0 has non-finite entries"):
        ic.closed_loop(plant, ic.PID(kp=0.5), x0=[np.nan] * plant.n_x)
    with pytest.raises(TypeError, match=r"name=3 must be a string"):
        ic.closed_loop(plant, ic.PID(kp=0.5), name=3)


def test_closed_loop_accepts_a_feedthrough_sensor_as_its_docstring_says():
    # an identity static sensor (D = 1) is the loop without a sensor, bit for bit
    plant = ic.plants.make("first-order-lag")
    sensor = control.ss([[0.0]], [[0.0]], [[0.0]], [[1.0]], dt=True)
    with_sensor = ic.closed_loop(plant, ic.PID(kp=0.5), sensor=sensor)
    without = ic.closed_loop(plant, ic.PID(kp=0.5))
    T, R = iosys.reference_input(without, 0.5, 30)
    a = control.input_output_response(with_sensor, T, R, X0=with_sensor.x0)
    b = control.input_output_response(without, T, R, X0=without.x0)
    assert np.array_equal(a.outputs, b.outputs)
    assert "Blocks (sensor, actuator, disturbance) may have feedthrough" in ic.closed_loop.__doc__


@pytest.mark.parametrize("dt", [-1, 0, float("nan"), "a"])
def test_reference_input_takes_a_discrete_timebase_only(dt):
    loop = ic.closed_loop(ic.plants.make("first-order-lag"), ic.PID(kp=0.5))
    with pytest.raises(ValueError, match=r"dt=.* is not a discrete timebase"):
        iosys.reference_input(loop, 0.3, 3, dt=dt)
    assert iosys.reference_input(loop, 0.3, 3, dt=0.5)[0].tolist() == [0.0, 0.5, 1.0]


def test_saturation_and_step_signal_refuse_bad_values():
    with pytest.raises(ValueError, match=r"u_min has non-finite entries"):
        iosys.saturation([np.nan], [1.0])
    with pytest.raises(ValueError, match=r"dt=0 is not a discrete timebase"):
        iosys.saturation([0.0], [1.0], dt=0)
    with pytest.raises(ValueError, match=r"dt=0 is not a discrete timebase"):
        iosys.step_signal([1.0], 3, dt=0)
    with pytest.raises(ValueError, match=r"amplitude has non-finite entries"):
        iosys.step_signal([np.inf], 3)
    assert iosys.saturation([-np.inf], [1.0]).output(0, [], [5.0]).tolist() == [1.0]

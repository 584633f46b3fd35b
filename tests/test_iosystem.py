"""The python-control adapter: controllers and plants as systems, closed_loop, from_iosystem.

Oracles: ``simulate`` (the lean loop) for ``input_output_response`` of ``closed_loop``, the
reservoir's analytic Jacobian for ``control.linearize`` of the frozen IDRNN, python-control's
own responses of the wrapped systems, ``control.sample_system`` for ``discretize``.
"""

import inspect

import control
import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.iosys import controller_iosystem, reference_input, saturation, step_signal
from ideomotor_ctrl.protocols import state_floats

PLANT_NAMES = ["rnn-oscillatory", "linear-oscillator", "rnn-delayed"]
REF = ic.targets.sine(period=100)
# motor learning starts at tick 100 (default warm-up 500 would leave 500 ticks of babbling)
OVERRIDES = {"idrnn": {"warmup": 100},
             "idrnn-delayed": {"warmup": 100, "delay": 20, "future_moves": False},  # the paper's
             "idrnn-dead-time": {"warmup": 100, "dead_time": 4},
             "idrnn-surprise": {"warmup": 100, "surprise_ratio": 1.5},  # it acts at 4 ticks
             "idrnn-future-moves": {"warmup": 100, "delay": 20},  # the default at delay 20
             "nepsac-look-ahead": {"look_ahead": True, "Nu": 31}}
REGISTERED = {"idrnn-delayed": "idrnn", "idrnn-dead-time": "idrnn",  # cases of one entry
              "idrnn-surprise": "idrnn", "idrnn-future-moves": "idrnn",
              "nepsac-look-ahead": "nepsac"}
FAST = {"idrnn", "idrnn-delayed", "idrnn-dead-time", "idrnn-surprise", "idrnn-future-moves",
        "pid"}


def _make(case, plant):
    name = REGISTERED.get(case, case)
    params = dict(OVERRIDES.get(case, {}))
    if "plant" in inspect.signature(ic.controllers.factory(name)).parameters:
        params["plant"] = plant
    try:
        return ic.controllers.make(name, seed=0, **params)
    except (ValueError, RuntimeError) as exc:
        pytest.skip(f"{case} cannot be made for {plant.name}: {exc}")


def _cases():
    cases = list(ic.controllers.names()) + list(REGISTERED)
    return [c if c in FAST else pytest.param(c, marks=pytest.mark.slow) for c in cases]


@pytest.mark.parametrize("case", _cases())
@pytest.mark.parametrize("plant_name", PLANT_NAMES)
@pytest.mark.filterwarnings("ignore:(IDRNN|DRA).for_plant")  # the contract, not control
def test_input_output_response_equals_simulate(case, plant_name):
    plant = ic.plants.make(plant_name, seed=3)
    ctrl = _make(case, plant)
    if getattr(getattr(ctrl, "state", None), "flat", None) is None:
        pytest.skip(f"{case} has no explicit state: not an iosystem-compatible contract")
    if ctrl.n_y != plant.n_y or ctrl.n_u != plant.n_u:
        pytest.skip(f"{case} signal counts differ from {plant_name}'s")
    loop = ic.closed_loop(plant, ctrl)  # takes the controller's current (initial) state
    run = ic.simulate(plant, ctrl, REF, steps=500)
    n = run.end_tick
    assert n > 0
    T, R = reference_input(loop, REF, n)
    resp = control.input_output_response(loop, T, R, X0=loop.x0)
    np.testing.assert_allclose(resp.outputs[0], run.y[:, 0], rtol=0, atol=1e-10)
    np.testing.assert_allclose(resp.outputs[1], run.u[:, 0], rtol=0, atol=1e-10)
    if run.finished and hasattr(ctrl, "get_state"):
        # the loop's final controller state is the controller's after simulate
        xf = control.input_output_response(loop, np.arange(n + 1), np.hstack(
            [R, R[:, -1:]]), X0=loop.x0).states[loop.state_slices["controller"], -1]
        np.testing.assert_allclose(xf, ctrl.get_state(), rtol=0, atol=1e-10)


def test_pure_output_agrees_to_roundoff_only():
    """exact=False uses IDRNN.output: equal to step's action up to round-off, amplified."""
    plant = ic.plants.make("rnn-oscillatory", seed=3)
    ctrl = ic.IDRNN(seed=0, warmup=100, motor_from_perception=False)
    loop = ic.closed_loop(plant, ctrl, exact=False)
    run = ic.simulate(plant, ctrl, REF, steps=300)
    T, R = reference_input(loop, REF, 300)
    resp = control.input_output_response(loop, T, R, X0=loop.x0)
    gap = np.abs(resp.outputs[1] - run.u[:, 0]).max()
    print(f"exact=False: max |u_pure - u_step| over 300 ticks = {gap:.3g}")
    assert gap < 1e-6
    np.testing.assert_array_equal(resp.outputs[1][:100], run.u[:100, 0])  # babbling: exact


def test_controller_system_signals_state_and_purity():
    ctrl = ic.IDRNN(seed=0, n_y=2, n_u=2, controlled=[0], warmup=0)
    sys = ctrl.to_iosystem(name="ctl", dt=0.5)
    assert sys.input_labels == ["y[0]", "y[1]", "r[0]"]
    assert sys.output_labels == ["u[0]", "u[1]"]
    assert sys.nstates == ctrl.state.flat.size and sys.state_labels[0] == "v_r[0]"
    assert sys.dt == 0.5
    x0 = sys.x0.copy()
    inp = np.array([0.3, -0.2, 0.5])
    u1 = sys.output(0, x0, inp)
    np.testing.assert_array_equal(sys.output(0, x0, inp), u1)  # pure
    np.testing.assert_array_equal(sys.x0, x0)
    x1 = sys.dynamics(0, x0, inp)
    twin = ic.IDRNN(seed=0, n_y=2, n_u=2, controlled=[0], warmup=0)
    np.testing.assert_array_equal(twin.step(inp[:2], inp[2:]), u1)  # step's own action
    np.testing.assert_array_equal(x1, twin.get_state())
    assert ctrl.tick == 0  # the original is never changed
    with pytest.raises(ValueError, match="inputs of system 'ctl'.*2 names given"):
        ctrl.to_iosystem(name="ctl", inputs=["a", "b"])
    with pytest.raises(ValueError, match="form='bad'"):
        ctrl.to_iosystem(form="bad")


def test_memory_per_tick_is_the_state_size():
    ctrl = ic.IDRNN(seed=0, delay=20, motor_from_perception=False, future_from_perception=True,
                    future_moves=False)
    n, d = ctrl.n_r, ctrl.delay
    # v_r, W_pr, W_ar, W_fr, history; v_p, v_a, tick; the action range and its hold counts
    expected = 3 * n * n + (d + 5) * n + 3 + 4
    # the future read-out of the perception: W_fp, P_f on [v_r; v_p], the history of v_p
    expected += 1 + (2 * n + 1) + (d + 1)
    expected += 1 + d  # the integral action's sum of small errors, the references on their way
    assert state_floats(ctrl) == expected == ctrl.to_iosystem().nstates
    assert state_floats(ctrl, "frozen") == n + 2


def test_frozen_form_linearize_matches_analytic_jacobian():
    plant = ic.plants.make("rnn-oscillatory", seed=3)
    ctrl = ic.IDRNN(seed=0, warmup=100, motor_from_perception=False)
    ic.simulate(plant, ctrl, REF, steps=400)
    frozen = ctrl.frozen()
    sys = controller_iosystem(ctrl, form="frozen")
    assert sys.nstates == frozen.state.flat.size == 102
    x = sys.x0
    lin = control.linearize(sys, x, [0.1, 0.2])
    # analytic: v_r' = d v_r + tau (W_rr s(v_r) + W_rp v_p + W_ra v_a)
    # v_p' = (1 - alpha) W_pr v_r' + alpha y, v_a' = clip(W_ar v_r')
    res, n = ctrl.reservoir, ctrl.n_r
    v_r, v_p, v_a = x[:n], x[n:n + 1], x[n + 1:]
    ds = 1.0 - np.tanh(v_r + res.bias) ** 2
    J = np.zeros((102, 102))
    Jr = np.hstack([res.decay * np.eye(n) + res.tau * ctrl.W_rr * ds, res.tau * ctrl.W_rp,
                    res.tau * ctrl.W_ra])
    W_pr, W_ar = frozen._weights.W_pr, frozen._weights.W_ar
    J[:n] = Jr
    J[n:n + 1] = (1 - ctrl.alpha) * W_pr @ Jr
    v_new = res.step(v_r, np.concatenate([v_p, v_a]))
    assert np.all(np.abs(W_ar @ v_new) < 10)  # not clipped here
    J[n + 1:] = W_ar @ Jr
    np.testing.assert_allclose(lin.A, J, atol=1e-6)
    np.testing.assert_allclose(lin.B[n:n + 1, 0], [ctrl.alpha], atol=1e-8)
    np.testing.assert_allclose(lin.D, 0.0, atol=1e-8)  # frozen: no feedthrough of y or r
    # a step response of the frozen form equals stepping the frozen controller
    resp = control.input_output_response(sys, np.arange(30), np.tile([[0.5], [0.0]], 30),
                                         X0=sys.x0)
    twin = ctrl.frozen()
    expected = [float(twin.step([0.5], [0.0])[0]) for _ in range(30)]
    np.testing.assert_allclose(np.ravel(resp.outputs), expected, rtol=0, atol=1e-12)


def test_frozen_closed_loop_operating_point():
    plant = ic.plants.make("linear-oscillator")
    ctrl = ic.PID(kp=0.5, ki=0.05)
    loop = ic.closed_loop(plant, ctrl, form="frozen")
    op = control.find_operating_point(loop, loop.x0, [1.0])
    x_next = loop.dynamics(0, op.states, op.inputs)
    np.testing.assert_allclose(x_next, op.states, atol=1e-8)
    np.testing.assert_allclose(loop.output(0, op.states, op.inputs)[0], 1.0, atol=1e-8)


def test_closed_loop_blocks_sensor_disturbance_limits():
    plant = ic.plants.from_iosystem(
        control.ss([[0.9]], [[0.5]], [[1.0]], 0, dt=True, name="lag"), u_min=-1, u_max=1)

    class Prop:  # a user's controller with feedthrough of y: u = 2 (r - y)
        n_y = n_u = 1

        def __init__(self):
            self.state = ic.state.StateVector({"last": ()})

        def reset(self):
            self.state.flat[...] = 0

        def step(self, y, r):
            self.state.set("last", float(y[0]))
            return 2.0 * (np.asarray(r) - np.asarray(y))

    sensor = control.ss(control.sample_system(control.tf([1], [3, 1]), 1.0))
    dist = step_signal([0.3], at=10)
    loop = ic.closed_loop(plant, Prop(), sensor=sensor, disturbance=dist)
    assert sorted(loop.state_slices) == ["controller", "disturbance", "limits", "plant",
                                         "sensor"]
    resp = control.input_output_response(loop, np.arange(40), np.ones(40), X0=loop.x0)
    # oracle: the same loop written out by hand
    x, xs = 0.0, 0.0
    a, b, c = (float(np.asarray(m).item()) for m in (sensor.A, sensor.B, sensor.C))
    for k in range(40):
        y, ym = x, c * xs
        u = min(1.0, max(-1.0, 2.0 * (1.0 - ym)))
        assert resp.outputs[0][k] == pytest.approx(y, abs=1e-12)
        assert resp.outputs[1][k] == pytest.approx(u, abs=1e-12)
        x = 0.9 * x + 0.5 * max(-1.0, min(1.0, u + (0.3 if k >= 10 else 0.0)))
        xs = a * xs + b * y
    loop2 = ic.closed_loop(plant, Prop(), disturbance="input", actuator=saturation([-0.5],
                                                                                    [0.5]))
    assert loop2.input_labels == ["r[0]", "d[0]"]


def test_closed_loop_scaling_matches_simulate():
    sc = ic.plants.Scaling(y_offset=[1.0], y_scale=[2.0], u_offset=[0.5], u_scale=[3.0])
    plant = ic.plants.from_iosystem(control.ss([[0.95]], [[0.2]], [[1.0]], 0, dt=True),
                                    scaling=sc, x0=[1.0])
    ctrl = ic.IDRNN(seed=1, warmup=50)
    loop = ic.closed_loop(plant, ctrl)
    run = ic.simulate(plant, ctrl, 2.0, steps=200)
    T, R = reference_input(loop, 2.0, 200)
    resp = control.input_output_response(loop, T, R, X0=loop.x0)
    np.testing.assert_array_equal(resp.outputs[0], run.y[:, 0])
    np.testing.assert_array_equal(resp.outputs[1], run.u[:, 0])


def test_bad_input_names_system_and_signal():
    plant = ic.plants.make("linear-oscillator")
    with pytest.raises(ValueError, match=r"controller IDRNN reads n_y=2.*'linear-oscillator'"):
        ic.closed_loop(plant, ic.IDRNN(seed=0, n_y=2))
    with pytest.raises(ValueError, match=r"controller IDRNN gives 2 actions"):
        ic.closed_loop(plant, ic.IDRNN(seed=0, n_u=2))
    with pytest.raises(ValueError, match=r"sensor 'f' has 2 inputs"):
        ic.closed_loop(plant, ic.IDRNN(seed=0), sensor=control.ss(
            [[0.5]], [[1.0, 1.0]], [[1.0]], 0, dt=True, name="f"))
    with pytest.raises(ValueError, match=r"sensor 'f' is continuous-time"):
        ic.closed_loop(plant, ic.IDRNN(seed=0), sensor=control.ss(
            [[-1.0]], [[1.0]], [[1.0]], 0, name="f"))
    timed = ic.plants.from_iosystem(control.ss([[0.5]], [[1.0]], [[1.0]], 0, dt=0.1))
    with pytest.raises(ValueError, match=r"sensor 'f' has sampling time dt=0.2.*dt=0.1"):
        ic.closed_loop(timed, ic.IDRNN(seed=0), sensor=control.ss(
            [[0.5]], [[1.0]], [[1.0]], 0, dt=0.2, name="f"))
    with pytest.raises(ValueError, match=r"system 'ct' is continuous-time.*sample_system"):
        ic.closed_loop(control.ss([[-1.0]], [[1.0]], [[1.0]], 0, name="ct"), ic.IDRNN(seed=0))
    with pytest.raises(ValueError, match=r"system 'ft' has direct feedthrough.*u\[0\]"):
        ic.plants.from_iosystem(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.1]], dt=True,
                                           name="ft"))
    nl = control.nlsys(lambda t, x, u, p: 0.5 * x, lambda t, x, u, p: x + u ** 3, states=1,
                       inputs=1, outputs=1, dt=True, name="nlft")
    with pytest.raises(ValueError, match=r"system 'nlft' has direct feedthrough"):
        ic.plants.from_iosystem(nl)
    with pytest.raises(ValueError, match=r"x0 has shape \(2,\).*'nl' has 1 states"):
        ic.plants.from_iosystem(nl.copy(name="nl", use_prefix_suffix=False), x0=[0.0, 1.0])
    with pytest.raises(ValueError, match="explicit `state`"):
        class NoState:
            n_y = n_u = 1

            def step(self, y, r):
                return y
        controller_iosystem(NoState())


def test_from_iosystem_plant_matches_python_control():
    rng = np.random.default_rng(0)
    sys = control.drss(3, 1, 2)
    sys = control.ss(sys.A, sys.B, sys.C, 0 * sys.D, dt=True)
    plant = ic.plants.from_iosystem(sys, x0=[1.0, 0.0, -1.0])
    U = rng.normal(size=(2, 60))
    ref = control.input_output_response(sys, np.arange(60), U, X0=plant.x0)
    x = plant.x0
    for k in range(60):
        np.testing.assert_allclose(plant.output(x), np.atleast_2d(ref.outputs)[:, k], atol=1e-12)
        x = plant.update(x, U[:, k])
    from ideomotor_ctrl.plants.casadi_form import casadi_functions

    F, _ = casadi_functions(plant)  # linear systems keep a CasADi form
    np.testing.assert_allclose(F(plant.x0, U[:, 0]).full().ravel(),
                               plant.update(plant.x0, U[:, 0]))


def test_discretize_rk4_against_exact_sampling():
    ct = control.ss([[0.0, 1.0], [-4.0, -0.4]], [[0.0], [1.0]], [[1.0, 0.0]], 0)
    d = ic.plants.discretize(ct, 0.1, substeps=4)
    exact = control.sample_system(ct, 0.1)
    x, u = np.array([1.0, -0.5]), np.array([0.7])
    np.testing.assert_allclose(d.dynamics(0, x, u), exact.A @ x + exact.B @ u, atol=1e-9)
    with pytest.raises(ValueError, match="takes a continuous-time system"):
        ic.plants.discretize(exact, 0.1)
    with pytest.raises(ValueError, match="method='rk5'"):
        ic.plants.discretize(ct, 0.1, method="rk5")


def pendulum_plant():
    """A damped pendulum written by a user as a continuous-time control.nlsys, sampled."""
    def f(t, x, u, params):
        return [x[1], -9.81 * np.sin(x[0]) - 0.5 * x[1] + u[0]]

    ct = control.nlsys(f, lambda t, x, u, params: x[:1], states=["theta", "omega"],
                       inputs=["torque"], outputs=["theta"], name="pendulum")
    return ic.plants.from_iosystem(ic.plants.discretize(ct, 0.05, substeps=2),
                                   u_min=-20, u_max=20, x0=[0.3, 0.0])


def test_idrnn_controls_a_user_pendulum():
    """Second order: the action shows in theta a few ticks later, so the delayed form."""
    plant = pendulum_plant()
    assert plant.dt == 0.05 and plant.input_names == ["torque"]
    ref = ic.targets.sine(period=200, amplitude=0.5)
    run = ic.simulate(plant, ic.IDRNN(seed=0, delay=10), ref, steps=3000)
    free = ic.simulate(plant, ic.IDRNN(seed=0, warmup=3000, babble_amplitude=0.0), ref,
                       steps=3000)
    assert run.finished
    print(f"pendulum MAE last 500: controlled {run.mae(last=500):.4f}, "
          f"uncontrolled {free.mae(last=500):.4f}")
    assert run.mae(last=500) < 0.05 * free.mae(last=500)
    # the same run through python-control, first 600 ticks
    loop = ic.closed_loop(plant, ic.IDRNN(seed=0, delay=10))
    T, R = reference_input(loop, ref, 600)
    np.testing.assert_allclose(T, 0.05 * np.arange(600))
    resp = control.input_output_response(loop, T, R, X0=loop.x0)
    np.testing.assert_allclose(resp.outputs[0], run.y[:600, 0], rtol=0, atol=1e-10)


def test_time_response_conversion_and_plot(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    run = ic.simulate(ic.plants.make("linear-oscillator"), ic.PID(kp=0.5, ki=0.05), 1.0,
                      steps=50, record_states=True)
    resp = run.to_time_response()
    np.testing.assert_array_equal(resp.outputs[0], run.y[:, 0])
    np.testing.assert_array_equal(resp.outputs[1], run.u[:, 0])
    np.testing.assert_array_equal(np.ravel(resp.inputs), run.r[:, 0])
    np.testing.assert_array_equal(resp.states, run.x.T)
    df = resp.to_pandas()
    assert list(df.columns) == ["time", "r[0]", "y[0]", "u[0]", "x[0]", "x[1]"]
    assert len(df) == 50
    cplt = resp.plot()
    cplt.figure.savefig(tmp_path / "resp.png", dpi=50)
    assert (tmp_path / "resp.png").stat().st_size > 0


def _drifting_system(dt):
    """A time-varying nlsys: its update and output read t."""
    def update(t, x, u, params):
        return 0.8 * x + u + 0.1 * np.sin(0.3 * t)

    def output(t, x, u, params):
        return x + 0.01 * t

    return control.nlsys(update, output, inputs=1, outputs=1, states=1, dt=dt, name="drift")


@pytest.mark.parametrize("dt", [True, 0.5])
def test_a_time_varying_user_system_gets_the_time_of_each_tick(dt):
    """Issue 30 item 10: from_iosystem plants are called with t = k dt, as
    input_output_response calls the system (they were called with t = 0)."""
    sys = _drifting_system(dt)
    plant = ic.plants.from_iosystem(sys)
    assert plant.time_varying and ic.plants.InputDelay(plant, 2).time_varying
    h = 1.0 if dt is True else dt
    run = ic.simulate(plant, ic.PID(kp=0.3, ki=0.1, dt=h), 1.0, steps=60)
    T = np.arange(60) * h
    replay = control.input_output_response(sys, T, run.u[:, 0], X0=[0.0])
    np.testing.assert_allclose(replay.outputs, run.y[:, 0], rtol=0, atol=1e-12)
    loop = ic.closed_loop(plant, ic.PID(kp=0.3, ki=0.1, dt=h))
    T, R = reference_input(loop, 1.0, 60)
    resp = control.input_output_response(loop, T, R, X0=loop.x0)
    np.testing.assert_allclose(resp.outputs[0], run.y[:, 0], rtol=0, atol=1e-12)


def test_closed_loop_steps_the_controller_once_a_tick():
    """The plant hands its measurement to the adapter: interconnect's provisional y = 0 costs
    no step, and the response is still simulate's, bit for bit; with a sensor (the
    controller's y is not the plant's) the adapter steps on what it is given."""
    plant = ic.plants.make("rnn-oscillatory", seed=3)
    loop = ic.closed_loop(plant, ic.IDRNN(seed=0, warmup=20))
    scratch = next(s for s in loop.syslist if s.name == "controller").controller
    calls, step = [], scratch.step
    scratch.step = lambda y, r: calls.append(float(y[0])) or step(y, r)
    T, R = reference_input(loop, REF, 60)
    resp = control.input_output_response(loop, T, R, X0=loop.x0)
    run = ic.simulate(plant, ic.IDRNN(seed=0, warmup=20), REF, steps=60)
    assert len(calls) == 60 and calls == list(run.y[:, 0])
    np.testing.assert_array_equal(resp.outputs[0], run.y[:, 0])
    np.testing.assert_array_equal(resp.outputs[1], run.u[:, 0])
    identity = control.ss([], [], [], np.eye(1), dt=True)  # a sensor passing y unchanged
    loop = ic.closed_loop(plant, ic.IDRNN(seed=0, warmup=20), sensor=identity)
    scratch = next(s for s in loop.syslist if s.name == "controller").controller
    calls, step = [], scratch.step
    scratch.step = lambda y, r: calls.append(float(y[0])) or step(y, r)
    resp = control.input_output_response(loop, T, R, X0=loop.x0)
    assert len(calls) == 120 and 0.0 in calls  # the provisional y = 0 of every tick
    np.testing.assert_array_equal(resp.outputs[1], run.u[:, 0])


def test_the_adapter_never_takes_a_measurement_of_another_time():
    """The plant's measurement reaches the adapter tagged with its time: an output evaluated
    at another time uses the input it is given, whatever order interconnect evaluates in."""
    plant = ic.plants.make("rnn-oscillatory", seed=3)
    loop = ic.closed_loop(plant, ic.IDRNN(seed=0, warmup=0))
    csys = next(s for s in loop.syslist if s.name == "controller")
    x = csys.x0 if hasattr(csys, "x0") else np.zeros(csys.nstates)
    given = np.array([0.3, 0.1])  # y, r
    fresh = csys.output(5.0, x, given)
    csys._expect_measurement(4.0, np.array([-2.0]))  # a measurement of an earlier tick
    np.testing.assert_array_equal(csys.output(5.0, x, given), fresh)
    csys._expect_measurement(5.0, np.array([0.3]))  # this tick's: the same y, the same action
    np.testing.assert_array_equal(csys.output(5.0, x, np.array([0.0, 0.1])), fresh)

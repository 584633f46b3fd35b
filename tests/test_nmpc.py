"""NEPSAC and the Ipopt NMPC: closed-form and QP oracles, offset-free tracking under model
mismatch, bad input, the once-per-tick solve, failure fallback, every registered plant."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.nmpc import NEPSAC, dead_time
from ideomotor_ctrl.controllers.nmpc_ipopt import IpoptNMPC
from ideomotor_ctrl.plants.oscillator import LinearOscillator


def _prime(ctrl, x, u_prev, U_warm):
    """Put the controller mid-run: model state x, previous input, an arbitrary warm start."""
    s = ctrl.state
    s.x_model[...] = x
    s.u_prev[...] = u_prev
    s.U[...] = np.reshape(U_warm, s.U.shape)
    s.set("started", 1.0)


def _linear_problem(plant, x, N1, N2, Nu):
    """Free response and G of a linear plant by numpy simulation (no CasADi)."""
    def outputs(U):
        xs, ys = np.array(x, float), []
        for j in range(N2):
            xs = plant.update(xs, [U[min(j, Nu - 1)]])
            if j + 1 >= N1:
                ys.append(plant.output(xs)[0])
        return np.array(ys)

    free = outputs(np.zeros(Nu))
    G = np.column_stack([outputs(np.eye(Nu)[i]) - free for i in range(Nu)])
    return free, G


def _quadratic(plant, x, y, r, u_prev, N1, N2, Nu, lam):
    """The criterion of the direct formulation in U: 0.5 U'HU + f'U (``r``: one reference, or
    one per predicted output ``N1 .. N2``)."""
    free, G = _linear_problem(plant, x, N1, N2, Nu)
    n = y - plant.output(x)[0]
    e = r - n - free
    D = np.eye(Nu) - np.eye(Nu, k=-1)
    d0 = np.zeros(Nu)
    d0[0] = u_prev
    H = 2 * (G.T @ G + lam * D.T @ D)
    f = -2 * (G.T @ e + lam * D.T @ d0)
    return H, f


CASE = dict(x=np.array([0.7, -0.4]), y=0.9, r=0.3, u_prev=0.2, N1=2, N2=25, Nu=3, lam=0.05)


def test_dead_time_from_the_casadi_form():
    assert dead_time(ic.plants.make("linear-oscillator")) == 1
    assert dead_time(ic.plants.make("rnn-delayed", seed=0)) == 51


def test_linear_unconstrained_is_closed_form_in_one_iteration():
    plant = LinearOscillator()
    c = CASE
    ctrl = NEPSAC(model=plant, N1=c["N1"], N2=c["N2"], Nu=c["Nu"], lam=c["lam"])
    _prime(ctrl, c["x"], c["u_prev"], [5.0, -3.0, 1.0])
    u = ctrl.step([c["y"]], [c["r"]])[0]
    H, f = _quadratic(plant, c["x"], c["y"], c["r"], c["u_prev"], c["N1"], c["N2"], c["Nu"],
                      c["lam"])
    U_star = np.linalg.solve(H, -f)
    assert u == pytest.approx(U_star[0], rel=1e-7, abs=1e-9)
    np.testing.assert_allclose(ctrl.state.U.ravel(), U_star, rtol=1e-7, atol=1e-9)
    sig = ctrl.signals()
    assert sig["iterations"][0] == 1 and sig["converged"][0] == 1 and sig["solver_ok"][0] == 1


@pytest.mark.parametrize("preview", [None, 10])  # the whole horizon (N2 = 25), or 10 ticks
def test_look_ahead_aims_each_output_at_its_own_reference(preview):
    plant = LinearOscillator()
    c = CASE
    ctrl = NEPSAC(model=plant, N1=c["N1"], N2=c["N2"], Nu=c["Nu"], lam=c["lam"],
                  look_ahead=True, preview=preview)
    p = ctrl.preview
    assert p == (preview or c["N2"]) and ctrl.params["look_ahead"]
    _prime(ctrl, c["x"], c["u_prev"], [5.0, -3.0, 1.0])
    given = np.sin(0.3 * np.arange(p + 1))  # r[k .. k + p]: all but the last given before
    ctrl.state.r_ahead[...] = given[:-1, None]
    u = ctrl.step([c["y"]], [given[-1]])[0]
    aims = given[np.minimum(np.arange(c["N1"], c["N2"] + 1), p)]  # r[k + j], held beyond p
    H, f = _quadratic(plant, c["x"], c["y"], aims, c["u_prev"], c["N1"], c["N2"], c["Nu"],
                      c["lam"])
    assert u == pytest.approx(np.linalg.solve(H, -f)[0], rel=1e-7, abs=1e-9)
    np.testing.assert_array_equal(ctrl.state.r_ahead[:, 0], given[1:])


def test_a_moving_reference_needs_the_look_ahead_and_every_move_free():
    plant = ic.plants.make("rnn-converging", seed=1)  # dead time 1: N2 = 31 outputs
    forms = {"both": NEPSAC.for_tracking(plant, horizon=30),
             "look-ahead, 3 moves": NEPSAC(model=plant, N2=31, Nu=3, look_ahead=True),
             "held, every move": NEPSAC(model=plant, N2=31, Nu=31)}
    errors = {name: ic.simulate(plant, ctrl, ic.targets.sine(), steps=300).mae(last=100)
              for name, ctrl in forms.items()}
    assert errors["both"] < 1e-5
    assert min(errors["look-ahead, 3 moves"], errors["held, every move"]) > 0.01, errors


def test_the_oscillators_unstable_zero_needs_the_long_criterion():
    plant = LinearOscillator()  # y's zero at z = 1.045: a short criterion inverts it
    short = ic.simulate(plant, NEPSAC.for_tracking(plant, horizon=30), ic.targets.sine(), 600)
    assert not short.finished
    long = NEPSAC.for_tracking(plant, horizon=149, lam=1.0)  # as random-networks.toml
    run = ic.simulate(plant, long, ic.targets.sine(), 600)
    assert run.finished and run.mae(last=100) < 0.05


def _box_qp(H, f, lo, hi):
    """Exact minimiser of a strictly convex QP with box bounds by active-set enumeration."""
    n = len(f)
    best, best_val = None, np.inf
    for pattern in itertools.product((0, 1, 2), repeat=n):  # free, at lo, at hi
        U = np.zeros(n)
        fixed = [i for i in range(n) if pattern[i]]
        free = [i for i in range(n) if not pattern[i]]
        for i in fixed:
            U[i] = lo[i] if pattern[i] == 1 else hi[i]
        if free:
            Hf = H[np.ix_(free, free)]
            U[free] = np.linalg.solve(Hf, -(f[free] + H[np.ix_(free, fixed)] @ U[fixed]))
        if np.all(U >= lo - 1e-12) and np.all(U <= hi + 1e-12):
            val = 0.5 * U @ H @ U + f @ U
            if val < best_val:
                best, best_val = U, val
    return best


@pytest.mark.parametrize("qp_solver", ["daqp", "qrqp"])
def test_active_limits_equal_direct_qp(qp_solver):
    plant = LinearOscillator()
    c = CASE
    lo, hi = -0.5, 0.6
    ctrl = NEPSAC(model=plant, N1=c["N1"], N2=c["N2"], Nu=c["Nu"], lam=c["lam"], u_min=lo,
                  u_max=hi, qp_solver=qp_solver)
    _prime(ctrl, c["x"], c["u_prev"], [0.0, 0.0, 0.0])
    H, f = _quadratic(plant, c["x"], c["y"], c["r"], c["u_prev"], c["N1"], c["N2"], c["Nu"],
                      c["lam"])
    unconstrained = np.linalg.solve(H, -f)
    assert np.any(unconstrained < lo) or np.any(unconstrained > hi)  # the limits do bind
    oracle = _box_qp(H, f, np.full(3, lo), np.full(3, hi))
    ctrl.step([c["y"]], [c["r"]])
    np.testing.assert_allclose(ctrl.state.U.ravel(), oracle, atol=1e-7)


def test_rate_limits_equal_direct_qp():
    from scipy.optimize import minimize

    plant = LinearOscillator()
    c = CASE
    du = 0.15
    ctrl = NEPSAC(model=plant, N1=c["N1"], N2=c["N2"], Nu=c["Nu"], lam=c["lam"], u_min=-1.0,
                  u_max=1.0, du_max=du)
    _prime(ctrl, c["x"], c["u_prev"], [0.2, 0.2, 0.2])
    ctrl.step([c["y"]], [c["r"]])
    H, f = _quadratic(plant, c["x"], c["y"], c["r"], c["u_prev"], c["N1"], c["N2"], c["Nu"],
                      c["lam"])
    D = np.eye(3) - np.eye(3, k=-1)
    d0 = np.array([c["u_prev"], 0, 0])
    cons = [{"type": "ineq", "fun": lambda U: du - (D @ U - d0), "jac": lambda U: -D},
            {"type": "ineq", "fun": lambda U: du + (D @ U - d0), "jac": lambda U: D}]
    res = minimize(lambda U: 0.5 * U @ H @ U + f @ U, np.full(3, c["u_prev"]),
                   jac=lambda U: H @ U + f, bounds=[(-1, 1)] * 3, constraints=cons,
                   method="SLSQP", options={"ftol": 1e-14, "maxiter": 500})
    assert np.max(np.abs(D @ res.x - d0)) == pytest.approx(du, abs=1e-8)  # rate limit binds
    np.testing.assert_allclose(ctrl.state.U.ravel(), res.x, atol=1e-6)


def test_offset_free_with_gain_mismatch():
    plant = ic.plants.make("rnn-converging", seed=1)
    model = ic.plants.make("rnn-converging", seed=1)
    model.B = 1.1 * model.B  # the model's input gain 10 % off
    ctrl = NEPSAC(model=model, N2=30, Nu=3, lam=0.05)
    run = ic.simulate(plant, ctrl, 0.5, steps=400)
    assert run.finished
    assert np.max(np.abs(run.y[-50:, 0] - 0.5)) < 1e-6
    assert np.max(np.abs(ctrl.signals()["disturbance"])) > 1e-3  # the model is really off


def test_offset_free_heating_tank_with_power_mismatch():
    if "heating-tank" not in ic.plants.names():
        pytest.skip("heating tank not registered")
    plant = ic.plants.make("heating-tank")
    model = ic.plants.make("heating-tank", power=5.5)  # heater power 10 % off
    ctrl = NEPSAC(model=model, N2=60, Nu=3)
    run = ic.simulate(plant, ctrl, 35.0, steps=400)
    assert run.finished
    assert np.max(np.abs(run.y[-50:, 0] - 35.0)) < 1e-4
    assert ctrl.report()["failures"] == 0


@pytest.mark.parametrize("kwargs, word", [
    ({"u_min": 1.0, "u_max": 0.0}, "u_min"), ({"Nu": 0}, "Nu"), ({"N2": 5, "Nu": 6}, "Nu"),
    ({"lam": -1.0}, "lam"), ({"tol": 0.0}, "tol"), ({"qp_solver": "magic"}, "qp_solver"),
    ({"du_max": 0.0}, "du_max"), ({"N1": 10, "N2": 5}, "N1"), ({"preview": -1}, "preview"),
    ({"preview": 0, "look_ahead": True}, "preview"),
])
def test_bad_parameters_are_named(kwargs, word):
    with pytest.raises(ValueError, match=word):
        NEPSAC(model=LinearOscillator(), **kwargs)


def test_horizon_shorter_than_dead_time_is_an_error():
    with pytest.raises(ValueError, match="dead time d=51"):
        NEPSAC(model=ic.plants.make("rnn-delayed", seed=0), N2=40)


class _NumpyOnly(ic.plants.Plant):
    def __init__(self):
        self._setup(name="numpy-only", x0=[0.0], n_u=1, n_y=1)

    def _dynamics(self, x, u, ops):
        return np.array([math.tanh(float(x[0])) + float(u[0])])  # floats only: no CasADi form

    def _measure(self, x, ops):
        return x


def test_plant_without_casadi_form_is_predicted_by_simulation():
    with pytest.raises(TypeError, match="CasADi form"):
        NEPSAC(model=_NumpyOnly(), prediction="casadi")
    with pytest.raises(TypeError, match="not a plant"):
        NEPSAC(model=object())
    with pytest.raises(ValueError, match="prediction"):
        NEPSAC(model=_NumpyOnly(), prediction="finite")
    ctrl = NEPSAC(model=_NumpyOnly(), N2=10)
    assert ctrl.simulated and ctrl.params["prediction"] == "simulation"


def test_simulation_path_solves_the_casadi_paths_qp_on_the_heating_tank():
    """At states along a run and random (interior) base moves, one linearisation and QP by
    simulation equals the CasADi one, and the converged NEPSAC iterations agree to 1e-8."""
    plant = ic.plants.make("heating-tank")
    kw = {"N2": 60, "Nu": 3}
    exact, simulated = NEPSAC(model=plant, **kw), NEPSAC(model=plant, prediction="simulation",
                                                         **kw)
    assert simulated.simulated and not exact.simulated and simulated.N1 == exact.N1
    run = ic.simulate(plant, NEPSAC(model=plant, **kw), ic.targets.heating_tank_profile(),
                      steps=80, record_states=True)
    rng = np.random.default_rng(0)
    converged = 0
    for k in range(20, 80, 10):
        x, U = run.x[k], rng.uniform(2.5, 9.5, 3)
        target = np.full(exact.N2 - exact.N1 + 1, rng.uniform(30.0, 60.0))
        u_prev = rng.uniform(2.5, 9.5, 1)
        (Ya, Ga, dUa, oka), (Yb, Gb, dUb, okb) = (c._call(x, U, target, u_prev)
                                                  for c in (exact, simulated))
        assert oka and okb
        np.testing.assert_allclose(Yb, Ya, rtol=1e-12)
        np.testing.assert_allclose(Gb, Ga, atol=1e-8 * np.max(np.abs(Ga)))
        np.testing.assert_allclose(dUb, dUa, atol=1e-8 * 4.0)  # u_scale of the flow: 4 L/min
        a, b = exact._optimise(x, U, target, u_prev), simulated._optimise(x, U, target, u_prev)
        if a[3] and b[3]:
            converged += 1
            np.testing.assert_allclose(b[0], a[0], atol=1e-8)
    assert converged >= 4


def test_a_users_nonlinear_iosystem_plant_tracks_a_set_point_step():
    control = pytest.importorskip("control")
    nl = control.nlsys(lambda t, x, u, params: 0.9 * x + 0.5 * np.tanh(u),
                       lambda t, x, u, params: x, inputs=1, outputs=1, states=1, dt=True,
                       name="tanh-lag")
    plant = ic.plants.from_iosystem(nl, u_min=-3, u_max=3)
    ctrl = NEPSAC(model=plant, N2=20)
    run = ic.simulate(plant, ctrl, ic.targets.steps([0.5, 2.0], 50), steps=100)
    assert ctrl.simulated and ctrl.delay == 1 and run.finished
    np.testing.assert_allclose(run.y[[45, 99], 0], [0.5, 2.0], atol=1e-6)
    assert ctrl.report()["failures"] == 0


def test_consecutive_solver_failures_raise_a_solver_failed_fault():
    from ideomotor_ctrl.controllers.nmpc import SolverFailure

    ctrl = NEPSAC(model=LinearOscillator(), N2=20, max_failures=3)
    ctrl.step([0.0], [0.5])
    ctrl._call = lambda *a: (None, None, None, False)
    ctrl.step([0.1], [0.5])
    ctrl.step([0.1], [0.5])
    with pytest.raises(SolverFailure, match="3 ticks in a row") as caught:
        ctrl.step([0.1], [0.5])
    assert isinstance(caught.value, ic.ControllerFault)
    assert caught.value.status == "solver-failed" and ctrl.report()["failures"] == 3


@pytest.mark.parametrize("look_ahead", [False, True])
def test_output_solves_once_per_tick_and_is_pure(look_ahead):
    plant = ic.plants.make("rnn-oscillatory", seed=1)
    ctrl = NEPSAC(model=plant, N2=20, look_ahead=look_ahead)
    calls = []
    inner = ctrl._optimise
    ctrl._optimise = lambda *a: calls.append(1) or inner(*a)
    y, r = np.array([0.3]), np.array([0.1])
    before = ctrl.get_state()
    outs = [ctrl.output(y, r) for _ in range(4)]  # what python-control's interconnect does
    np.testing.assert_array_equal(ctrl.get_state(), before)
    u = ctrl.step(y, r)
    assert len(calls) == 1
    np.testing.assert_array_equal(u, outs[0])
    ctrl.step(np.array([0.2]), r)
    assert len(calls) == 2


def test_solver_failure_falls_back_to_previous_input():
    plant = LinearOscillator()
    ctrl = NEPSAC(model=plant, N2=20)
    u1 = ctrl.step([0.0], [0.5])
    ctrl._call = lambda *a: (None, None, None, False)
    u2 = ctrl.step([0.1], [0.5])
    np.testing.assert_array_equal(u2, u1)
    sig = ctrl.signals()
    assert sig["solver_ok"][0] == 0 and sig["failures"][0] == 1
    assert ctrl.report()["failures"] == 1 and np.isfinite(u2).all()


@pytest.mark.parametrize("look_ahead", [False, True])
def test_checkpoint_resumes_bit_for_bit(look_ahead):
    plant = ic.plants.make("rnn-converging", seed=3)
    ref = ic.targets.sine(period=50)
    ctrl = NEPSAC(model=plant, N2=20, look_ahead=look_ahead)
    full = ic.simulate(plant, ctrl, ref, steps=60, record_states=True)
    ctrl.reset()
    ys, rs = full.y, ic.targets.as_array(ref, 60 + ctrl.preview)[ctrl.preview:]  # r given
    for k in range(30):
        ctrl.step(ys[k], rs[k])
    twin = NEPSAC(model=plant, N2=20, look_ahead=look_ahead)
    twin.set_state(ctrl.get_state())
    us = [twin.step(ys[k], rs[k])[0] for k in range(30, 60)]
    np.testing.assert_array_equal(us, full.u[30:, 0])


@pytest.mark.parametrize("look_ahead", [False, True])
def test_ipopt_form_solves_the_same_problem(look_ahead):
    plant = ic.plants.make("rnn-converging", seed=1)
    ref = ic.targets.steps([0.5, -0.5], 30)
    a = ic.simulate(plant, NEPSAC(model=plant, N2=25, tol=1e-9, look_ahead=look_ahead), ref,
                    steps=60)
    ipopt = IpoptNMPC(model=plant, N2=25, look_ahead=look_ahead)
    b = ic.simulate(plant, ipopt, ref, steps=60)
    assert a.finished and b.finished and ipopt.report()["failures"] == 0
    np.testing.assert_allclose(a.u, b.u, atol=1e-4)


@pytest.mark.parametrize("name", ic.plants.names())
def test_runs_on_every_registered_plant(name):
    if name == "double-pendulum-cart":
        pytest.skip("open-loop unstable and only the cart measured: a criterion on the cart "
                    "alone lets the links fall (tests/test_dra_benchmark_plants.py)")
    plant = ic.plants.make(name, seed=1)
    if plant.n_y != 1:
        pytest.skip(f"{name} has {plant.n_y} outputs: this controller is single-loop")
    ref = ic.targets.heating_tank_profile() if name == "heating-tank" else ic.targets.sine()
    if plant.n_y > 1:  # a set point for each output, off its resting value
        ref = ic.targets.constant(plant.output(plant.x0) + 0.1)
    ctrl = NEPSAC(model=plant, N2=dead_time(plant) + 25)
    run = ic.simulate(plant, ctrl, ref, steps=120, record=["solver_ok", "iterations"])
    assert run.finished
    assert ctrl.report()["failures"] == 0
    assert np.all(run.signals["iterations"] >= 1)


def test_a_time_varying_model_is_predicted_by_simulation_with_its_time():
    """A load step at 50 s is in the plant's equations: the CasADi form would freeze them at
    t = 0 (the oracle then settled 0.044 off the set point after the load), so NEPSAC predicts
    by simulation, with the time of each tick, and is back on the set point."""
    from ideomotor_ctrl.plants.casadi_form import casadi_functions

    plant = ic.plants.make("first-order-lag", load=1.0, load_time=50.0)
    with pytest.raises(TypeError, match="time-varying"):
        casadi_functions(plant)
    ctrl = NEPSAC(model=plant, N2=31, Nu=3)
    run = ic.simulate(plant, ctrl, 0.5, steps=1200)
    assert ctrl.simulated and run.finished
    assert np.max(np.abs(run.y[900:, 0] - 0.5)) < 1e-3


def _one_function_iteration(ctrl):
    """The iteration as one CasADi Function (prediction, Jacobian, criterion and QP with every
    move row): the formulation the buffered, split step must reproduce bit for bit."""
    import casadi as ca

    nu, nv, n_out = ctrl.n_u, ctrl.n_v, (ctrl.N2 - ctrl.N1 + 1) * ctrl.n_y
    x, U = ca.SX.sym("x", ctrl.n_x), ca.SX.sym("U", nv)
    Y = ctrl._rollout(x, U)
    pred = ca.Function("p", [x, U], [Y, ca.jacobian(Y, U)], {"cse": True})
    D = np.eye(nv) - np.eye(nv, k=-nu)
    Dm = ca.DM(D)
    qp = ca.conic("q", "daqp", {"h": ca.Sparsity.dense(nv, nv), "a": Dm.sparsity()},
                  {"error_on_fail": False})
    xm, Um = ca.MX.sym("x", ctrl.n_x), ca.MX.sym("U", nv)
    target, u_prev = ca.MX.sym("t", n_out), ca.MX.sym("u", nu)
    Ym, Gm = pred(xm, Um)
    first = np.zeros((nv, nu))
    first[:nu] = np.eye(nu)
    mv = ca.mtimes(Dm, Um) - ca.mtimes(ca.DM(first), u_prev)
    Gw = ca.mtimes(Gm.T, ca.diag(ca.DM(np.tile(1.0 / ctrl._ys**2, ctrl.N2 - ctrl.N1 + 1))))
    DtWu = ca.DM(D.T * (ctrl.lam * np.tile(1.0 / ctrl._us**2, ctrl.Nu)))
    Hm = 2.0 * (ca.mtimes(Gw, Gm) + ca.DM(DtWu @ D))
    Hm = Hm + 1e-10 * ca.fmax(ca.mmax(ca.diag(Hm)), 1e-300) * ca.DM.eye(nv)
    g = 2.0 * (-ca.mtimes(Gw, target - Ym) + ca.mtimes(DtWu, mv))
    lo, hi = np.tile(ctrl._lo, ctrl.Nu), np.tile(ctrl._hi, ctrl.Nu)
    dmax = np.tile(ctrl.du_max, ctrl.Nu)
    sol = qp(h=Hm, g=g, a=Dm, lbx=ca.DM(lo) - Um, ubx=ca.DM(hi) - Um,
             lba=ca.DM(-dmax) - mv, uba=ca.DM(dmax) - mv)
    return ca.Function("it", [xm, Um, target, u_prev], [Ym, Gm, sol["x"]])


@pytest.mark.parametrize(("name", "kw"), [
    ("rnn-oscillatory", {"N2": 12, "Nu": 4, "u_min": -0.4, "u_max": 0.4}),  # G moves
    ("linear-oscillator", {"N2": 40, "Nu": 40, "lam": 1.0}),  # G fixed: the Hessian reused
])
def test_the_split_buffered_step_is_the_one_function_iteration_bit_for_bit(name, kw):
    plant = ic.plants.make(name, seed=2)
    ctrl = NEPSAC(model=plant, **kw)
    ref = _one_function_iteration(ctrl)
    rng = np.random.default_rng(0)
    n_out = ctrl.N2 - ctrl.N1 + 1
    cases = [(rng.normal(size=ctrl.n_x), rng.uniform(-0.5, 0.5, ctrl.n_v),
              rng.normal(size=n_out), rng.normal(size=1)) for _ in range(4)]
    for x, U, target, u_prev in cases + cases[:2]:  # a repeated G after another one
        Y, G, dU, ok = ctrl._step(x, U, target, u_prev)
        Y0, G0, dU0 = (np.asarray(v) for v in ref(x, U, target, u_prev))
        assert ok
        np.testing.assert_array_equal(Y, Y0.ravel())
        np.testing.assert_array_equal(G, G0)
        np.testing.assert_array_equal(dU, dU0.ravel())


def test_daqp_reads_no_move_row_whose_bounds_are_infinite():
    """The ground for rated_moves: daqp's solution is the same bit for bit with the rows of
    infinite bounds left out, limits active or not."""
    import casadi as ca

    from ideomotor_ctrl.controllers.epsac import move_qp, rated_moves

    nv = 8
    D = np.eye(nv) - np.eye(nv, k=-1)
    every, none = move_qp("daqp", nv, D), move_qp("daqp", nv, D[[]])
    rng = np.random.default_rng(1)
    for _ in range(20):
        M = rng.normal(size=(nv, nv))
        H, g, bound = M.T @ M + 0.1 * np.eye(nv), 5 * rng.normal(size=nv), rng.uniform(0.05, 1)
        a = every(h=H, g=g, a=D, lbx=-bound, ubx=bound, lba=-np.inf, uba=np.inf)["x"]
        b = none(h=H, g=g, lbx=-bound, ubx=bound)["x"]
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))
    assert rated_moves(np.array([np.inf]), nv, "daqp").size == 0
    assert isinstance(none, ca.Function)


def test_a_copy_steps_as_the_original_on_buffers_of_its_own():
    import copy

    ctrl = NEPSAC(model=ic.plants.make("rnn-converging", seed=1), N2=15)
    ctrl.step([0.2], [0.5])
    twin = copy.deepcopy(ctrl)
    assert twin._step.pred.args[0] is not ctrl._step.pred.args[0]
    for y in (0.3, 0.1, -0.2):
        np.testing.assert_array_equal(twin.step([y], [0.5]), ctrl.step([y], [0.5]))

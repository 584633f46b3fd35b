"""The heating tank against its analytic facts and an independent fine-grained simulation."""

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.plants import HeatingTank
from ideomotor_ctrl.plants.casadi_form import casadi_functions


def fine_outlet(plant, flows, x_T0, sub=400):
    """Oracle: tank integrated on a fine grid, outlet = tank temperature one pipe volume back.

    Independent of the plant's delay bookkeeping: it tracks the pumped volume Q(t) and reads
    y(t_k) = T(t*) with Q(t_k) - Q(t*) = V_pipe by interpolation (flows before t = 0 held at
    the initial flow, which is how the plant's x0 is built).
    """
    dt, V = plant.dt_s, plant.volume
    h = dt / sub
    q0 = plant.q0
    pre = int(np.ceil(plant.v_pipe / (q0 * dt / 60.0))) + 2
    qs = np.concatenate([np.full(pre, q0), flows])
    T, Q = [x_T0], [0.0]
    for q in qs:
        for _ in range(sub):
            T_ss = plant.steady_state(q)
            T.append(T_ss + (T[-1] - T_ss) * np.exp(-q * h / (60.0 * V)))
            Q.append(Q[-1] + q * h / 60.0)
    T, Q = np.array(T), np.array(Q)
    ticks = (pre + np.arange(len(flows))) * sub
    return np.interp(Q[ticks] - plant.v_pipe, Q, T)


def test_registry_and_defaults():
    p = ic.plants.make("heating-tank")
    assert isinstance(p, HeatingTank) and p.dt == 2.0
    np.testing.assert_array_equal([p.u_min[0], p.u_max[0]], [2.0, 10.0])
    assert p.output(p.x0)[0] == pytest.approx(p.steady_state(6.0))


@pytest.mark.parametrize("q,expected", [(2.0, 50.8), (10.0, 22.2), (6.0, 26.94)])
def test_steady_states_quoted_in_plants_md(q, expected):
    p = HeatingTank()
    assert p.steady_state(q) == pytest.approx(expected, abs=0.05)
    _, ys = p.free_response(3000, u=[q])
    assert ys[-1, 0] == pytest.approx(15.0 + 5.0 / (4.186 * q / 60.0), abs=1e-6)


@pytest.mark.parametrize("q,ticks,tau_ticks", [(2.0, 15, 150), (10.0, 3, 30)])
def test_transport_delay_and_time_constant(q, ticks, tau_ticks):
    p = HeatingTank()
    assert p.delay_ticks(q) == ticks
    assert p.time_constant(q) / p.dt_s == pytest.approx(tau_ticks)
    _, ys = p.free_response(ticks + 3, u=[q])
    assert np.all(ys[: ticks + 1, 0] == ys[0, 0])  # water that left before the step
    assert ys[ticks + 1, 0] != ys[0, 0]  # the first water heated at the new flow arrives


@pytest.mark.parametrize("q1", [2.0, 3.7, 7.0, 10.0])
def test_step_response_is_a_delay_then_a_first_order_approach(q1):
    p = HeatingTank()
    T0, T1 = p.steady_state(6.0), p.steady_state(q1)
    d = 60.0 * p.v_pipe / q1  # seconds, fractional in ticks for 3.7 and 7
    t = np.arange(400) * p.dt_s
    expected = np.where(t <= d, T0, T1 + (T0 - T1) * np.exp(-(t - d) * q1 / (60 * p.volume)))
    _, ys = p.free_response(400, u=[q1])
    np.testing.assert_allclose(ys[:, 0], expected, rtol=0, atol=1e-10)


def test_varying_flow_matches_a_fine_plug_flow_simulation():
    p = HeatingTank()
    rng = np.random.default_rng(3)
    flows = np.repeat(rng.uniform(2.0, 10.0, 40), rng.integers(1, 8, 40))[:150]
    x, ys = p.x0, []
    for q in flows:
        ys.append(p.output(x)[0])
        x = p.update(x, [q])
    np.testing.assert_allclose(ys, fine_outlet(p, flows, p.x0[0]), atol=2e-4)


@pytest.mark.parametrize("extra", np.linspace(0.0, 0.05, 11))
def test_pipe_volume_ending_on_a_tick_boundary_counts_one_tick(extra):
    # At q_min the pipe holds exactly 15 ticks of water: rounding decides in which tick the exit
    # instant falls, and exactly one tick may be chosen (a double count once gave 80 degC).
    p = HeatingTank()
    n = p.history
    x = p.x0.copy()
    x[1 : n + 1] = 40.0
    x[n + 1 :] = 2.0
    x[-1] = 2.0 + extra
    assert p.output(x)[0] == pytest.approx(40.0, abs=1e-6)


def test_limits_are_enforced():
    p = HeatingTank()
    np.testing.assert_array_equal(p.update(p.x0, [0.5]), p.update(p.x0, [2.0]))
    np.testing.assert_array_equal(p.update(p.x0, [25.0]), p.update(p.x0, [10.0]))
    run = ic.simulate(p, lambda_controller(5.0), ic.targets.constant(30.0), steps=5)
    assert np.all(run.u == 10.0)  # normalised 5 -> 26 L/min, clipped to 10


def lambda_controller(u):
    class Const:
        def reset(self):
            pass

        def step(self, y, r):
            return np.array([u])

    return Const()


def test_scaling_is_the_papers_for_y_and_ours_for_the_flow():
    s = HeatingTank().scaling
    np.testing.assert_allclose(s.normalise_y([35.0, 30.0]), [1.0, 0.0])
    np.testing.assert_allclose(s.physical_u([-1.0, 0.0, 1.0]), [2.0, 6.0, 10.0])


def test_casadi_form_equals_the_numpy_form():
    p = HeatingTank()
    F, H = casadi_functions(p)
    rng = np.random.default_rng(0)
    x = p.x0
    for _ in range(80):
        u = rng.uniform(0.0, 12.0, 1)  # limits included
        x_next = p.update(x, u)
        np.testing.assert_allclose(np.array(F(x, u)).ravel(), x_next, rtol=1e-13, atol=1e-12)
        assert float(H(x)) == pytest.approx(p.output(x)[0], abs=1e-12)
        x = x_next


def test_other_parameters_change_the_facts():
    p = HeatingTank(power=10.0, v_pipe=2.0)
    assert p.steady_state(2.0) == pytest.approx(15.0 + 2 * 35.83, abs=0.02)
    assert p.delay_ticks(2.0) == 30 and p.history == 31


@pytest.mark.parametrize("kw,match", [
    ({"volume": 0.0}, "volume=0.0"), ({"q_min": 0.0}, "q_min=0.0"),
    ({"q_max": 1.0}, "q_max=1.0"), ({"q0": 11.0}, "q0=11.0"), ({"history": 10}, "history=10"),
    ({"dt": -2.0}, "dt=-2.0"),
])
def test_bad_parameters_name_themselves(kw, match):
    with pytest.raises(ValueError, match=match):
        HeatingTank(**kw)


# --- the paper's comparison: comparisons/heating-tank.toml, idrnn-from-dra -------------------
PAPER = {"delay": 20, "u_min": -1.0, "u_max": 1.0, "lambda_p": 0.9999, "lambda_a": 0.9999,
         "lambda_f": 0.9999, "mu_p": 1e-6, "mu_a": 1e-6, "mu_f": 1e-6}
ANNOUNCED = {"kind": "heating-tank", "timing": "announced"}


def test_idrnn_from_dra_takes_over_where_the_recording_ended_acting_as_the_dra():
    """Initialised from 1500 recorded ticks, the IDRNN's first actions are close to those the
    DRA would have taken from the same state; the same reservoir at random is far off."""
    from ideomotor_ctrl.compare.builders import idrnn_from_dra, shown_reference
    from ideomotor_ctrl.seeding import seed_streams

    plant, ss, ticks = ic.plants.make("heating-tank"), seed_streams(0, 3), 1500
    ctrl = idrnn_from_dra(seed=ss[2], plant=plant, reference=ic.targets.heating_tank_profile(),
                          teacher_seed=ss[1], ticks=ticks, warmup=0, **PAPER)
    assert ctrl.start_tick == ticks and set(ctrl.details["fit_error"]) >= {"W_pr", "W_ar"}
    idrnn = ctrl.controller
    after = ic.simulate(plant, idrnn, shown_reference(ANNOUNCED, 5, ticks, idrnn.preview), 5,
                        x0=ctrl.x0)
    teacher = ic.DRA.for_plant(plant, seed=ss[1], delay=20)
    recorded = ic.simulate(plant, teacher, shown_reference(ANNOUNCED, ticks + 5, 0,
                                                           teacher.preview), ticks + 5)
    np.testing.assert_array_equal(recorded.y[ticks], after.y[0])  # the same plant state
    gap = np.abs(after.u[:, 0] - recorded.u[ticks:, 0])
    assert gap[0] < 0.1 and gap.max() < 0.25  # L/min, of a 2-10 L/min range
    rnd = ic.IDRNN(seed=ss[2], **PAPER)
    at_random = ic.simulate(plant, rnd, shown_reference(ANNOUNCED, 5, ticks, rnd.preview), 5,
                            x0=ctrl.x0)
    assert abs(at_random.u[0, 0] - recorded.u[ticks, 0]) > 10 * gap[0]


def test_idrnn_from_dra_needs_the_plant_and_the_reference():
    from ideomotor_ctrl.compare.builders import idrnn_from_dra

    with pytest.raises(ValueError, match="needs plant"):
        idrnn_from_dra(seed=0, reference=ic.targets.heating_tank_profile())


def test_the_heating_tank_scenario_reads_the_index_where_the_paper_does():
    """The committed scenario: announced timing, delay 20, the index at 5000, 20000, 50000;
    the DRA and the teacher share stream 1, both IDRNN rows stream 2, baselines one seed."""
    from pathlib import Path

    from ideomotor_ctrl.compare import load

    sc = load(Path(__file__).parents[1] / "comparisons" / "heating-tank.toml", check=False)
    (p,) = sc.plants
    assert p.reference["timing"] == "announced" and p.metrics["delay"] == 20
    assert p.metrics["index_at"] == [5000, 20000, 50000]
    by = {c.label: c for c in sc.controllers}
    assert by["dra"].seed_stream == 1 and by["idrnn-from-dra"].streams == {"teacher_seed": 1}
    assert by["idrnn-from-dra"].seed_stream == by["idrnn-random"].seed_stream == 2
    assert by["pid-relay"].seeds_of(sc.seeds) == by["nepsac"].seeds_of(sc.seeds) == (0,)
    assert len(sc.seeds) == 12

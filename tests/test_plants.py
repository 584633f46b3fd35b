"""The paper's plants: equations, registry, delay and state wrappers, limits, bad input."""

import math

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.plants import InputDelay, LinearOscillator, RandomRNN, StateOutput


def test_registry_lists_the_paper_plants():
    assert {"rnn-converging", "rnn-oscillatory", "rnn-diverging", "rnn-delayed",
            "linear-oscillator"} <= set(ic.plants.names())
    with pytest.raises(ValueError, match="unknown.*rnn-converging"):
        ic.plants.make("no-such-plant")


def test_random_rnn_equation_and_seed():
    p = RandomRNN(leak=1.0, tau=0.15, seed=7)
    x, u = p.x0, np.array([0.3])
    expect = (1 - 0.15) * x + 0.15 * p.W @ np.tanh(x) + p.B @ u
    np.testing.assert_allclose(p.update(x, u), expect, rtol=1e-15)
    np.testing.assert_allclose(p.output(x), p.C @ x)
    q = RandomRNN(leak=1.0, tau=0.15, seed=7)
    assert np.array_equal(p.W, q.W) and np.array_equal(p.x0, q.x0)
    assert not np.array_equal(p.W, RandomRNN(seed=8).W)


def test_regimes_of_the_parameters():
    kinds = [ic.plants.regime(ic.plants.make("rnn-diverging", seed=s)) for s in range(10)]
    assert kinds.count("diverging") >= 7  # the paper's reading 10 (docs/readings.rst): 18 of 20
    kinds = [ic.plants.regime(ic.plants.make("rnn-converging", seed=s)) for s in range(10)]
    assert "converging" in kinds


def test_linear_oscillator_matrices():
    p = LinearOscillator()
    np.testing.assert_allclose(p.A, [[0.995, -0.1], [0.1, 0.995]])
    np.testing.assert_allclose(p.update(np.array([1.0, 0.0]), [2.0]), [0.995 + 0.2, 0.1 + 0.1])


@pytest.mark.parametrize("delay", [0, 1, 5])
def test_input_delay_shifts_the_input(delay):
    base = LinearOscillator()
    p = InputDelay(base, delay)
    u = np.random.default_rng(0).normal(size=30)
    x, xb = p.x0, base.x0
    ys, ybs = [], []
    for k in range(30):
        ys.append(p.output(x)[0])
        ybs.append(base.output(xb)[0])
        x = p.update(x, [u[k]])
        xb = base.update(xb, [u[k - delay] if k >= delay else 0.0])
    np.testing.assert_allclose(ys, ybs, rtol=1e-14)


def test_state_output_measures_the_state_beside_the_output():
    from ideomotor_ctrl.plants.casadi_form import casadi_functions

    base = ic.plants.make("heating-tank")  # scaled, limited
    p = StateOutput(base)
    x, u = base.x0 + 0.1, base.u_min + 0.3
    np.testing.assert_array_equal(p.update(x, u), base.update(x, u))
    np.testing.assert_array_equal(p.output(x), np.concatenate([base.output(x), x]))
    assert p.n_y == base.n_y + base.n_x and p.output_names[base.n_y:] == base.state_names
    np.testing.assert_array_equal(p.scaling.y_scale[: base.n_y], base.scaling.y_scale)
    np.testing.assert_array_equal(p.u_max, base.u_max)
    _, H = casadi_functions(p)
    np.testing.assert_allclose(np.array(H(x)).ravel(), p.output(x), rtol=1e-12)
    assert p.to_iosystem().noutputs == p.n_y  # python-control's form too
    p.x0[0] += 1.0
    assert base.x0[0] != p.x0[0]  # its own initial state


def test_rnn_delayed_is_delayed_by_50():
    p = ic.plants.make("rnn-delayed", seed=1)
    assert p.delay == 50 and p.inner.tau == 0.1
    x1 = p.update(p.x0, [5.0])
    x0 = p.update(p.x0, [0.0])
    np.testing.assert_array_equal(x1[:5], x0[:5])  # the action has not arrived


def test_limits_are_enforced_in_update():
    p = LinearOscillator()
    p._setup(name="lim", x0=[0.0, 0.0], n_u=1, n_y=1, u_min=-1.0, u_max=1.0)
    np.testing.assert_allclose(p.update(p.x0, [5.0]), p.update(p.x0, [1.0]))


def test_bad_parameters_name_themselves():
    with pytest.raises(ValueError, match="tau=-1"):
        RandomRNN(tau=-1)
    with pytest.raises(ValueError, match="n=0"):
        RandomRNN(n=0)
    with pytest.raises(ValueError, match="delay=-2"):
        InputDelay(LinearOscillator(), -2)
    with pytest.raises(ValueError, match="x0 has shape"):
        LinearOscillator(x0=[1.0])
    p = LinearOscillator()
    with pytest.raises(ValueError, match="u_min"):
        p._setup(name="bad", x0=[0.0, 0.0], n_u=1, n_y=1, u_min=2.0, u_max=1.0)


def test_scaling_round_trip():
    s = ic.plants.Scaling([30.0], [5.0], [6.0], [4.0])
    np.testing.assert_allclose(s.physical_y(s.normalise_y([41.0])), [41.0])
    np.testing.assert_allclose(s.normalise_u(s.physical_u([0.3])), [0.3])
    with pytest.raises(ValueError, match="y_scale"):
        ic.plants.Scaling([0.0], [0.0], [0.0], [1.0])


def test_casadi_form_equals_numpy_or_refuses():
    from ideomotor_ctrl.plants.casadi_form import casadi_functions

    for name in ic.plants.names():
        p = ic.plants.make(name, seed=2)
        F, H = casadi_functions(p)
        x, u = p.x0 + 0.1, np.clip(p.scaling.u_offset + 0.3, p.u_min, p.u_max)
        np.testing.assert_allclose(np.array(F(x, u)).ravel(), p.update(x, u), rtol=1e-12,
                                   atol=1e-12)

    class FloatsOnly(LinearOscillator):
        def _dynamics(self, x, u, ops):
            return np.array([math.tanh(float(x[0])), float(x[1])]) + 0 * u

    with pytest.raises(TypeError, match="no CasADi form"):
        casadi_functions(FloatsOnly())

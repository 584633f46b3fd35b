"""Identification for the NMPC: the experiment's signals, ARX recovery, the heating tank's fit,
the model's CasADi form, and NEPSAC on an identified model."""

from __future__ import annotations

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.nmpc_identified import IdentifiedNEPSAC
from ideomotor_ctrl.identification import NARXModel, excitation, identify


def _run_arx(u, a, b, nk):
    """Outputs of ``y[k + 1] = a . (y[k], y[k-1], ..) + b . (u[k + 1 - nk], ..)`` from zeros."""
    y = np.zeros(len(u) + 1)
    for k in range(len(u)):
        past_y = [y[k - i] if k - i >= 0 else 0.0 for i in range(len(a))]
        past_u = [u[k + 1 - nk - j] if k + 1 - nk - j >= 0 else 0.0 for j in range(len(b))]
        y[k + 1] = np.dot(a, past_y) + np.dot(b, past_u)
    return y


def test_excitation_signals_have_their_amplitude_and_levels():
    rng = np.random.default_rng(0)
    babble = excitation("babble", 20000, rng, amplitude=2.0, coefficient=0.9)
    assert abs(np.std(babble) - 2.0) < 0.2
    assert abs(np.corrcoef(babble[1:], babble[:-1])[0, 1] - 0.9) < 0.02
    prbs = excitation("prbs", 100, rng, amplitude=0.5, hold=4)
    assert set(np.unique(prbs)) == {-0.5, 0.5}
    assert np.all(prbs[0::4] == prbs[3::4])
    with pytest.raises(ValueError, match="kind"):
        excitation("chirp", 10, rng)
    with pytest.raises(ValueError, match="amplitude"):
        excitation("prbs", 10, rng, amplitude=0.0)


def test_arx_by_least_squares_recovers_a_known_arx_and_its_orders():
    a, b, nk = [1.5, -0.7], [0.5, 0.3], 2
    u = excitation("prbs", 500, np.random.default_rng(1), hold=3)
    fit = identify(u, _run_arx(u, a, b, nk))
    assert fit.model.orders == (2, 2, 2, 1)
    coef = fit.model.coefficients()
    np.testing.assert_allclose(coef["a"], a, atol=1e-8)
    np.testing.assert_allclose(coef["b"], b, atol=1e-8)
    assert abs(coef["c"]) < 1e-8 and fit.fit_error < 1e-8


def test_heating_tank_narx_fit_error_is_below_0_3():
    """500 ticks of the IDRNN's babbling on the heating tank (flow 2..10 L/min): the chosen
    model's held-out 30-tick simulation error is below 0.3 of the output's std."""
    plant = ic.plants.make("heating-tank")
    a = excitation("babble", 500, np.random.default_rng(3))
    u = np.clip(plant.scaling.physical_u(a[:, None])[:, 0], plant.u_min[0], plant.u_max[0])
    x, y = plant.x0.copy(), [float(plant.output(plant.x0)[0])]
    for k in range(500):
        x = plant.update(x, [u[k]])
        y.append(float(plant.output(x)[0]))
    fit = identify(u, np.array(y), u_min=2.0, u_max=10.0)
    assert fit.fit_error < 0.3
    assert fit.model.orders[2] >= 2  # the pipe's transport delay shows as a dead time


def test_the_model_has_a_casadi_form_equal_to_its_numpy_form():
    from ideomotor_ctrl.plants.casadi_form import casadi_functions

    rng = np.random.default_rng(2)
    model = NARXModel((2, 2, 2, 3), rng.normal(size=19) * 0.1, np.array([1.0, 0.5]),
                      np.array([2.0, 1.5]), u_min=-1.0, u_max=1.0)
    F, H = casadi_functions(model)
    x = rng.normal(size=model.n_x)
    for u in (0.3, 2.0):  # inside and beyond the limit
        np.testing.assert_allclose(np.array(F(x, [u])).ravel(), model.update(x, [u]),
                                   rtol=1e-12)
    np.testing.assert_allclose(np.array(H(x)).ravel(), model.output(x))


def test_bad_experiments_are_refused():
    with pytest.raises(ValueError, match="len"):
        identify(np.zeros(100), np.zeros(100))
    with pytest.raises(ValueError, match="too short"):
        identify(np.zeros(40), np.zeros(41))
    with pytest.raises(ValueError, match="orders"):
        NARXModel((1, 1, 1, 1), np.zeros(5), np.zeros(2), np.ones(2))


def test_nepsac_on_an_identified_model_tracks_steps_after_its_experiment():
    control = pytest.importorskip("control")
    lag = control.ss([[0.9]], [[0.2]], [[1.0]], 0, dt=True, name="lag")
    plant = ic.plants.from_iosystem(lag, u_min=-5, u_max=5)
    ctrl = IdentifiedNEPSAC(plant, seed=0, ticks=100, max_delay=5, N2=20)
    run = ic.simulate(plant, ctrl, ic.targets.steps([1.0, -1.0], 50), steps=300)
    assert run.finished
    np.testing.assert_allclose(run.y[[190, 240, 299], 0], [-1.0, 1.0, -1.0], atol=1e-6)
    settings = ctrl.settings()
    assert settings["orders"] == [1, 1, 1, 1] and settings["fit_error"] < 1e-8
    np.testing.assert_allclose(settings["arx"]["a"], [0.9], atol=1e-8)


def test_a_narx_model_extrapolates_linearly_outside_its_experiment():
    """The factors of the quadratic and cubic terms are clipped to the range the experiment
    visited: inside it the fit is the polynomial's, outside it the prediction grows linearly
    (an unclipped square drove NEPSAC's QP to failure on the heating tank)."""
    rng = np.random.default_rng(2)
    u = excitation("babble", 600, rng, amplitude=0.5, coefficient=0.5)
    y = np.zeros(601)
    for k in range(600):
        y[k + 1] = 0.5 * y[k] + u[k] + 0.8 * u[k] ** 2
    fit = identify(u, y, na=(1,), nb=(1,), degrees=(2,), max_delay=2)
    model = fit.model
    assert model.orders == (1, 1, 1, 2) and fit.fit_error < 1e-6
    inside = model.predict_next(np.array([0.2]), np.array([0.4]))
    assert inside == pytest.approx(0.5 * 0.2 + 0.4 + 0.8 * 0.16, abs=1e-6)
    far = [model.predict_next(np.array([0.0]), np.array([v])) for v in (10.0, 20.0, 40.0)]
    steps = np.diff(far)  # linear beyond the range: twice the step, twice the change
    assert steps[1] == pytest.approx(2 * steps[0], rel=1e-9) and 5 < steps[0] < 15

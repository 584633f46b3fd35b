"""Initialising the IDRNN from a recorded controller: the fit, the hand-over, any teacher."""

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

import ideomotor_ctrl as ic
from ideomotor_ctrl import rls
from ideomotor_ctrl.controllers.dra import DRA
from ideomotor_ctrl.controllers.idrnn.presets import PAPER_NETWORK
from ideomotor_ctrl.procedures.initialise import initialise_from, ridge_fit, teacher_forced_states


@pytest.fixture(autouse=True)
def one_blas_thread():
    with threadpool_limits(limits=1):
        yield


def paper_idrnn(**kw):
    """The network the fit initialises: the paper's (the action read from the reservoir)."""
    return ic.IDRNN(**PAPER_NETWORK, **kw)


@pytest.mark.parametrize("lam", [1.0, 0.99])
def test_ridge_fit_is_the_rls_solution(lam):
    rng = np.random.default_rng(0)
    N, n, ridge = 300, 8, 0.5
    V, T = rng.normal(size=(N, n)), rng.normal(size=(N, 2))
    W, R = ridge_fit(V, T, ridge, lam)
    P, W_rls = np.eye(n) * lam**N / ridge, np.zeros((2, n))
    for k in range(N):
        rls.rls_step(P, W_rls, T[k], V[k], mu=0.0, lam=lam)
    np.testing.assert_allclose(W, W_rls, atol=1e-12)
    np.testing.assert_allclose(np.linalg.inv(R), P, atol=1e-12)


def test_an_idrnn_initialised_from_a_copy_of_itself_reproduces_it():
    # A frozen IDRNN with alpha = 1 perceives exactly the measurement, so teacher forcing drives
    # a same-seed reservoir through the teacher's very states: the fit must recover the teacher.
    plant = ic.plants.make("rnn-converging", seed=1)
    ref = ic.targets.sine(period=100)
    kw = {"alpha": 1.0, "warmup": 100, "motor_from_perception": False}
    trained = ic.IDRNN(seed=3, **kw)
    ic.simulate(plant, trained, ref, steps=1500)
    teacher = trained.frozen()
    teacher.state.flat[...] = 0.0  # start at rest, as a new IDRNN does
    student = ic.IDRNN(seed=3, **kw)
    init = initialise_from(teacher, plant, ref, student, ticks=600, ridge=1e-12, washout=50)
    assert init.fit_error["W_ar"] < 1e-6
    tail = ic.targets.as_array(ref, 900)[600:]
    a = ic.simulate(plant, teacher, tail, steps=300, x0=init.x_end)
    b = ic.simulate(plant, student.frozen(), tail, steps=300, x0=init.x_end)
    assert np.abs(a.u - b.u).max() < 1e-2 * np.abs(a.u).max()


def test_hand_over_state():
    plant = ic.plants.make("heating-tank")
    idrnn = paper_idrnn(seed=1, delay=20, warmup=0, u_min=-1, u_max=1)
    init = initialise_from(DRA.for_plant(plant, seed=0), plant, ic.targets.heating_tank_profile(),
                           idrnn, ticks=500, ridge=1e-3)
    s = idrnn.state
    assert idrnn.tick == 500 and init.controller is idrnn
    np.testing.assert_array_equal(s.P_a, 0.002 * np.eye(idrnn.n_r))  # the paper's reset
    rec = init.recording
    V = teacher_forced_states(idrnn, plant.scaling.normalise_y(rec.y),
                              plant.scaling.normalise_u(rec.u))[100:]
    np.testing.assert_allclose(s.P_p, np.linalg.inv(V.T @ V + 1e-3 * np.eye(100)), rtol=1e-6,
                               atol=1e-9)  # RLS continues from the fit
    assert np.all(np.linalg.eigvalsh(s.P_f) > 0) and np.array_equal(s.P_f, s.P_f.T)
    np.testing.assert_allclose(plant.scaling.physical_u(s.v_a), init.recording.u[-1])
    np.testing.assert_allclose(init.x_end, plant.update(init.recording.x[-1],
                                                        init.recording.u[-1]))
    assert all(np.isfinite(e) for e in init.fit_error.values())
    tail = ic.targets.heating_tank_profile()(np.arange(500, 800) - 20)
    run = ic.simulate(plant, idrnn, tail, steps=280, x0=init.x_end)  # online learning continues
    assert run.finished and idrnn.tick == 780


def test_any_controller_can_teach():
    plant = ic.plants.make("heating-tank")
    pid = ic.PID(kp=0.2, ki=0.01, u_min=-1.0, u_max=1.0, direction=-1)
    init = initialise_from(pid, plant, ic.targets.constant(35.0), paper_idrnn(seed=0, warmup=0),
                           ticks=400, p_data=False)
    assert init.controller.tick == 400 and np.all(np.diag(init.controller.state.P_p) == 1.0)


def test_bad_use_is_explained():
    plant = ic.plants.make("heating-tank")
    teacher = DRA.for_plant(plant, seed=0)
    ref = ic.targets.heating_tank_profile()
    with pytest.raises(ValueError, match="warmup=500"):
        initialise_from(teacher, plant, ref, paper_idrnn(seed=0), ticks=300)
    with pytest.raises(ValueError, match="frozen"):
        initialise_from(teacher, plant, ref, paper_idrnn(seed=0, warmup=0).frozen(), ticks=300)
    with pytest.raises(ValueError, match="n_y=2"):
        initialise_from(teacher, plant, ref, paper_idrnn(seed=0, warmup=0, n_y=2), ticks=300)
    with pytest.raises(ValueError, match="leaves nothing"):
        initialise_from(teacher, plant, ref, paper_idrnn(seed=0, warmup=0, delay=20), ticks=110)
    with pytest.raises(ValueError, match="motor_from_perception=True"):
        initialise_from(teacher, plant, ref, ic.IDRNN(seed=0, warmup=0), ticks=300)
    with pytest.raises(ValueError, match="ridge=0"):
        initialise_from(teacher, plant, ref, paper_idrnn(seed=0, warmup=0), ridge=0)


def test_forcing_noise_is_seeded_and_zero_noise_is_exact_forcing():
    idrnn = paper_idrnn(seed=0, warmup=0)
    rng = np.random.default_rng(1)
    y, u = rng.normal(size=(50, 1)), rng.normal(size=(50, 1))
    exact = teacher_forced_states(idrnn, y, u)
    v = np.zeros(idrnn.n_r)
    for k in range(3):  # equation (1) with the previous tick's recorded signals
        v = idrnn.reservoir.step(v, np.r_[y[k - 1], u[k - 1]] if k else np.zeros(2))
    np.testing.assert_allclose(exact[2], v, rtol=1e-14)
    a = teacher_forced_states(idrnn, y, u, noise=0.1, seed=5)
    assert np.array_equal(a, teacher_forced_states(idrnn, y, u, noise=0.1, seed=5))
    assert not np.allclose(a, exact)

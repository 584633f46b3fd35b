"""Long runs with forgetting 0.9 on a calm loop, the known wind-up case (issue 30, Build).

With little excitation, ``P`` grows by ``1 / lambda`` a tick along the directions the data no
longer visits; the non-fading regularisation bounds it.  Over 10^6 RLS ticks and 10^6
IDRNN ticks, ``P`` must stay symmetric and positive definite and the weights finite, or the
run must end with a clear status.  Both tests are slow (minutes).
"""

from __future__ import annotations

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import rls
from ideomotor_ctrl.simulate import STATUSES

RLS_TICKS = 10**6
IDRNN_TICKS = 10**6
CHECK_EVERY = 10**4


def assert_spd(P: np.ndarray, what: str) -> None:
    """``P`` finite, exactly symmetric and positive definite (a Cholesky factor exists)."""
    assert np.isfinite(P).all(), f"{what}: non-finite entries"
    np.testing.assert_array_equal(P, P.T, err_msg=f"{what}: not symmetric")
    try:
        np.linalg.cholesky(P)
    except np.linalg.LinAlgError:
        pytest.fail(f"{what}: not positive definite (eigenvalues "
                    f"{np.linalg.eigvalsh(P)[:3]} ...)")


def calm_rls(ticks: int, n: int = 6, seed: int = 0) -> int:
    """``ticks`` RLS steps with lambda 0.9 on nearly constant data; returns the resets."""
    rng = np.random.default_rng(seed)
    w_true = rng.normal(size=n)
    P, W = np.eye(n), np.zeros(n)
    work = rls.RLSWorkspace(n)
    base = rng.normal(size=n)
    resets = 0
    for k in range(ticks):
        y = base + 1e-3 * np.sin(0.001 * k) * np.eye(n)[k % 2]  # two directions barely move
        x = float(w_true @ y)
        resets += rls.rls_step(P, W, x, y, mu=1e-6, lam=0.9, regularizer="safe",
                               symmetrize=True, work=work, reset_to=1.0)
        if (k + 1) % CHECK_EVERY == 0:
            assert_spd(P, f"P at tick {k}")
            assert np.isfinite(W).all(), f"W at tick {k}"
    return resets


def calm_idrnn(ticks: int, chunk: int = CHECK_EVERY) -> ic.SimulationResult | None:
    """The default IDRNN with forgetting 0.9 on a converging plant held at a constant
    reference, checked every ``chunk`` ticks; returns a run that ended early, else None."""
    plant = ic.plants.make("rnn-converging", seed=1)
    ctrl = ic.IDRNN(seed=0, lambda_p=0.9, lambda_a=0.9)
    x = plant.x0
    for done in range(0, ticks, chunk):
        run = ic.simulate(plant, ctrl, 0.3, min(chunk, ticks - done), x0=x, record_states=True)
        state = ctrl.state
        assert np.isfinite(state.flat).all(), f"state after tick {done + run.end_tick}"
        for name in ("P_p", "P_a", "P_f"):
            if name in state.layout:
                assert_spd(getattr(state, name), f"{name} after tick {done + run.end_tick}")
        if not run.finished:
            assert run.status in STATUSES and run.message
            return run
        x = plant.update(run.x[-1], run.u[-1])
    return None


@pytest.mark.slow
def test_a_million_rls_ticks_with_forgetting_0_9_keep_p_positive_definite():
    """P symmetric positive definite and W finite at every check of 10^6 calm ticks."""
    calm_rls(RLS_TICKS)


@pytest.mark.slow
@pytest.mark.timeout(3600)
def test_a_million_idrnn_ticks_with_forgetting_0_9_stay_finite_or_end_clearly():
    """The IDRNN's P matrices stay symmetric positive definite and its state finite over
    10^6 calm ticks with lambda_p = lambda_a = 0.9, or the run ends with a clear status
    and a finite state."""
    calm_idrnn(IDRNN_TICKS)

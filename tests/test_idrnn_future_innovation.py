"""Algorithm 3's innovation (``future_innovation``): line 8 aims at ``r - beta e`` with ``e``
the error of the future read-out's prediction of ``y[k]`` from ``delay`` ticks before, so an
IDRNN with it plans the action of its twin without it shown ``r - beta e``; 0 is the IDRNN
without the option and keeps run keys; bad values are refused by name."""

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.idrnn import IDRNN
from ideomotor_ctrl.controllers.idrnn.steps import horizon_error, oldest_slot

D = 4


def stimuli(ticks: int = 40, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.normal(0.0, 0.5, (ticks, 1)), rng.normal(0.0, 0.5, (ticks, 1))


@pytest.mark.parametrize("extra", [{}, {"future_from_perception": True}])
def test_the_innovation_is_the_twin_shown_r_less_beta_times_the_horizon_error(extra):
    beta, kw = 0.5, {"delay": D, "n_r": 20, "warmup": 10, **extra}
    ctrl = IDRNN(seed=2, future_innovation=beta, **kw)
    twin = IDRNN(seed=2, future_innovation=0.0, **kw)
    ys, rs = stimuli()
    for k, (y, r) in enumerate(zip(ys, rs, strict=True)):
        shown = r
        if k >= 10:
            s, past = twin.state, oldest_slot(k, D)
            W_fp = s.W_fp if "W_fp" in s.layout else None
            e = horizon_error(y, s.W_fr, s.history[past], W_fp,
                              s.history_p[past] if W_fp is not None else None)
            shown = r - beta * e
        # the same target up to rounding ((r - free) - b e against (r - b e) - free)
        np.testing.assert_allclose(ctrl.output(y, r), twin.output(y, shown), rtol=1e-9,
                                   atol=1e-12)
        ctrl.step(y, r)
        twin.state.flat[...] = ctrl.state.flat  # both go on from the same state


def test_oldest_slot_holds_the_activity_of_delay_ticks_before():
    ctrl = IDRNN(seed=1, delay=D, n_r=10, warmup=0)
    seen = {}
    for k, (y, r) in enumerate(zip(*stimuli(12), strict=True)):
        ctrl.step(y, r)
        seen[k] = ctrl.state.v_r.copy()
        if k >= D:  # before tick k + 1's step, the slot of k + 1 holds tick k + 1 - D's
            assert np.array_equal(ctrl.state.history[oldest_slot(k + 1, D)], seen[k + 1 - D])


def test_zero_is_the_idrnn_without_it_and_keeps_run_keys():
    fopdt, off = ic.plants.make("fopdt"), {"future_moves": False}
    assert "future_innovation" not in ic.controllers.resolve("idrnn", off, plant=fopdt)
    assert "future_innovation" not in ic.controllers.resolve("idrnn", {})
    long = 12  # beyond SHORT_HORIZON, without future_moves (there 1): the default is 0
    a = IDRNN(seed=1, delay=long, n_r=20, warmup=5, future_innovation=0.0, **off)
    b = IDRNN(seed=1, delay=long, n_r=20, warmup=5, **off)
    assert b.future_innovation == 0.0
    for y, r in zip(*stimuli(), strict=True):
        assert np.array_equal(a.step(y, r), b.step(y, r))


@pytest.mark.parametrize("value", [1.5, -0.1, float("nan")])
def test_a_value_outside_zero_to_one_is_refused_by_name(value):
    with pytest.raises(ValueError, match="future_innovation="):
        IDRNN(delay=D, future_innovation=value)

"""Checks of the controller contract shared by the tests of every learning controller."""

import numpy as np


def assert_output_is_the_pure_action_of_step(ctrl, ticks: int, seed: int = 1) -> None:
    """On random inputs, ``output(y, r)`` changes no state and equals what ``step`` returns."""
    rng = np.random.default_rng(seed)
    for _ in range(ticks):
        y, r = rng.normal(size=1), rng.normal(size=1)
        before = ctrl.get_state()
        u_pred = ctrl.output(y, r)
        assert np.array_equal(before, ctrl.get_state())
        np.testing.assert_allclose(ctrl.step(y, r), u_pred, rtol=1e-9, atol=1e-12)

"""Baselines of reward-driven control: a controller of the registry made for a rewarded plant's
own plant (:class:`~ideomotor_ctrl.plants.Rewarded`), blind to the reward.

A single-loop controller (the relay-tuned PID) cannot take the rewarded plant's extra output;
:class:`WithoutReward` hands it the wrapped plant's outputs only, so it runs in the same
scenario, on the same plant and metrics, as the reward-driven IDRNN.  The registry's
``without-reward`` makes one (a relay experiment, where the controller needs one, runs on the
wrapped plant).

Examples
--------
>>> import ideomotor_ctrl as ic
>>> plant = ic.plants.make("heating-tank-band")
>>> ctrl = ic.controllers.make("without-reward", plant=plant)
>>> run = ic.simulate(plant, ctrl, 35.0, steps=50)
>>> ctrl.n_y, type(ctrl.controller).__name__, run.status
(2, 'PID', 'finished')
"""

from __future__ import annotations

import inspect

import numpy as np

from .. import controllers
from ..protocols import signal_counts


class WithoutReward:
    """``controller`` shown the first ``n_own`` outputs of a plant of ``n_own + 1``: the
    rewarded plant's own outputs, not its reward.

    Parameters
    ----------
    controller : Controller
        Anything with ``reset()`` and ``step(y, r) -> u`` for the plant without its reward.
    n_own : int
        The wrapped plant's outputs (``>= 1``).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> w = WithoutReward(ic.PID(kp=2.0), n_own=1)
    >>> w.step([0.25, 1.0], [0.5]).tolist()
    [0.5]
    """

    def __init__(self, controller, n_own: int):
        self.controller = controller
        self.n_own = int(n_own)
        self.n_y = self.n_own + 1
        self.n_u = getattr(controller, "n_u", 1)
        # the references it tracks: the wrapped controller's (one per own output by default)
        counts = all(isinstance(getattr(controller, a, None), int) for a in ("n_y", "n_u"))
        self.n_ref = signal_counts(controller)[1] if counts else self.n_own
        self.preview = getattr(controller, "preview", 0)

    @property
    def params(self) -> dict:
        """The wrapped controller's parameters (where it has them)."""
        return dict(getattr(self.controller, "params", {}) or {})

    def reset(self) -> None:
        """The wrapped controller's reset."""
        self.controller.reset()

    def step(self, y, r) -> np.ndarray:
        """The wrapped controller's step on the plant's own outputs ``y[:n_own]``."""
        return self.controller.step(np.asarray(y, dtype=float)[: self.n_own], r)

    def signals(self) -> dict:
        """The wrapped controller's signals."""
        signals = getattr(self.controller, "signals", None)
        return signals() if callable(signals) else {}


def without_reward(seed=None, plant=None, controller: str = "pid-relay",
                   params: dict | None = None) -> WithoutReward:
    """The registry's ``without-reward``: the registry's ``controller`` (with ``params``, and
    the wrapped plant where its factory takes one) for the rewarded ``plant``, blind to the
    reward (:class:`WithoutReward`).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> c = without_reward(plant=ic.plants.make("heating-tank-band"), controller="idrnn",
    ...                    params={"n_r": 20})
    >>> c.controller.n_y, c.n_y
    (1, 2)
    """
    inner = getattr(plant, "inner", None)
    if inner is None or plant.n_y != inner.n_y + 1:
        raise ValueError(f"without-reward needs a rewarded plant (plants.Rewarded): got "
                         f"{getattr(plant, 'name', plant)!r}")
    kwargs = dict(params or {})
    if "plant" in inspect.signature(controllers.factory(controller)).parameters:
        kwargs["plant"] = inner
    return WithoutReward(controllers.make(controller, seed=seed, **kwargs), inner.n_y)


controllers.register("without-reward", without_reward,
                     "a registered controller (controller, params; default the relay-tuned PID) "
                     "on a rewarded plant's own outputs, blind to the reward")

__all__ = ["WithoutReward", "without_reward"]

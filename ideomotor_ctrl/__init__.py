"""ideomotor-ctrl: model-free adaptive control with reservoir networks.

The ideomotor recurrent neural network (IDRNN, Galtier) as python-control discrete-time systems,
with the plants of the paper and the baselines needed to judge it.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> plant = ic.plants.make("rnn-oscillatory", seed=3)
>>> run = ic.simulate(plant, ic.IDRNN(seed=0), ic.targets.sine(period=100), steps=100)
>>> run.y.shape
(100, 1)
"""

from . import metrics, plants, procedures, rls, targets
from ._version import __version__ as __version__
from .controllers import DRA, IDRNN, PID
from .controllers.base import Controller, ControllerFault
from .iosys import closed_loop
from .simulate import SimulationResult, simulate, single_blas_thread


def __getattr__(name: str):
    """``NEPSAC`` imports CasADi: loaded on first use, so ``import ideomotor_ctrl`` stays lean."""
    if name == "NEPSAC":
        from .controllers.nmpc import NEPSAC

        return NEPSAC
    raise AttributeError(f"module 'ideomotor_ctrl' has no attribute {name!r}")

__all__ = [
    "DRA",
    "IDRNN",
    "NEPSAC",
    "PID",
    "Controller",
    "ControllerFault",
    "SimulationResult",
    "closed_loop",
    "metrics",
    "plants",
    "procedures",
    "rls",
    "simulate",
    "single_blas_thread",
    "targets",
]

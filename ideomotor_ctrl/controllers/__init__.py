"""Controllers: the IDRNN and the baselines, made by name from a registry.

Each entry is a factory ``factory(seed=..., **params) -> controller``; comparisons make
controllers by these names, so a new controller joins by registering here.  Controllers made by
a closed-loop procedure (``pid-relay``) register from :mod:`ideomotor_ctrl.procedures`, the
floor above ``simulate``, which ``import ideomotor_ctrl`` loads.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> {"idrnn", "dra", "pid", "pid-relay", "nepsac"} <= set(ic.controllers.names())
True
"""

from __future__ import annotations

from ..registry import Registry
from .base import Controller, ControllerFault
from .dra import DRA
from .idrnn import IDRNN
from .mfac import MFAC
from .mrac import MRAC
from .pid import PID
from .pid_pair import PIDPair

_CONTROLLERS = Registry("controller")
register = _CONTROLLERS.register
names = _CONTROLLERS.names
describe = _CONTROLLERS.describe
factory = _CONTROLLERS.factory
make = _CONTROLLERS.make
resolve = _CONTROLLERS.resolve


def _resolve_idrnn(**fixed):
    """The resolver of an IDRNN registration: every parameter it runs with, no weights drawn."""
    def resolver(params: dict, plant=None) -> dict:
        return IDRNN.resolve(fixed | params, plant=plant)

    return resolver


def _for_plant(cls, **fixed):
    """A factory of ``cls``; given a plant, sized for it and with its action limits
    (``cls.for_plant``)."""
    def factory(seed=None, plant=None, **params):
        if plant is None:
            return cls(seed=seed, **fixed, **params)
        return cls.for_plant(plant, seed=seed, **fixed, **params)

    factory.__doc__ = f"{cls.__name__}; given a plant, with the plant's action limits."
    return factory


register("idrnn", _for_plant(IDRNN),
         "ideomotor RNN, Algorithm 2 (Algorithm 3 with delay > 0), default preset",
         resolve=_resolve_idrnn())
register("idrnn-paper-literal", _for_plant(IDRNN, preset="paper-literal"),
         "ideomotor RNN exactly as printed (fails on the paper's plants)",
         resolve=_resolve_idrnn(preset="paper-literal"))
register("dra", _for_plant(DRA),
         "double reservoir architecture (Waegeman et al. 2012), delay=20 (the paper's delta), "
         "lam=0.9999, mu=1e-6")
register("pid", lambda seed=None, **p: PID(**p),
         "discrete PID, parallel form, derivative on the measurement, anti-windup")
register("mrac", _for_plant(MRAC),
         "model-reference adaptive control of a first-order plant, MIT rule, gamma=0.5, "
         "T_m=1 s (Astrom-Wittenmark ch. 5)")
register("mrac-lyapunov", _for_plant(MRAC, rule="lyapunov"),
         "model-reference adaptive control of a first-order plant, Lyapunov rule, gamma=0.5")
register("mfac", _for_plant(MFAC),
         "model-free adaptive control, compact-form dynamic linearisation (Hou), "
         "lam=200 (its lambda)")


def _nmpc(cls_name):
    def factory(seed=None, plant=None, model=None, **params):
        """NEPSAC-like NMPC; its model is ``model`` or, by default, the plant itself."""
        from . import nmpc, nmpc_ipopt

        cls = nmpc.NEPSAC if cls_name == "NEPSAC" else nmpc_ipopt.IpoptNMPC
        model = plant if model is None else model
        if model is None:
            raise ValueError(f"{cls_name} needs model=... (or plant=...): its prediction model")
        return cls(model=model, seed=seed, **params)

    return factory


register("nepsac", _nmpc("NEPSAC"),
         "NEPSAC-like NMPC on the plant's CasADi equations (bounded QP, iterated), Nu=3")
register("nmpc-ipopt", _nmpc("IpoptNMPC"),
         "the NEPSAC problem solved by Ipopt (multiple shooting, warm-started): slow reference")

__all__ = ["DRA", "IDRNN", "MFAC", "MRAC", "PID", "PIDPair", "Controller", "ControllerFault",
           "describe",
           "factory", "make", "names", "register", "resolve"]

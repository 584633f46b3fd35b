"""Plants: the paper's environments and more, made by name from a registry.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> {"rnn-converging", "linear-oscillator", "heating-tank"} <= set(ic.plants.names())
True
>>> ic.plants.make("rnn-oscillatory", seed=3).tau
0.15
"""

from __future__ import annotations

from collections.abc import Callable

from .base import InputDelay, Plant, Scaling
from .from_iosystem import IOSystemPlant, discretize, from_iosystem
from .heating_tank import HeatingTank
from .oscillator import LinearOscillator
from .random_rnn import RandomRNN, delayed_rnn, regime

_REGISTRY: dict[str, tuple[Callable[..., Plant], str]] = {}


def register(name: str, factory: Callable[..., Plant], description: str = "") -> None:
    """Add a plant factory ``factory(seed=..., **params)`` under ``name``."""
    _REGISTRY[name] = (factory, description)


def names() -> list[str]:
    """Names of the registered plants."""
    return list(_REGISTRY)


def describe(name: str) -> str:
    """One-line description of a registered plant."""
    return _REGISTRY[_known(name)][1]


def _known(name: str) -> str:
    if name not in _REGISTRY:
        raise ValueError(f"plant {name!r} is unknown: choose one of {sorted(_REGISTRY)}")
    return name


def make(name: str, seed=None, **params) -> Plant:
    """Make the registered plant ``name`` with the given seed and parameters."""
    factory = _REGISTRY[_known(name)][0]
    return factory(seed=seed, **params)


def _rnn(leak: float, tau: float, name: str):
    def factory(seed=None, **params):
        params.setdefault("leak", leak)
        params.setdefault("tau", tau)
        return RandomRNN(seed=seed, name=name, **params)

    return factory


register("rnn-converging", _rnn(1.0, 0.1, "rnn-converging"),
         "random 5-neuron network, lbar=1, taubar=0.1 (paper Fig. 2)")
register("rnn-oscillatory", _rnn(1.0, 0.15, "rnn-oscillatory"),
         "random 5-neuron network, lbar=1, taubar=0.15 (paper Fig. 3)")
register("rnn-diverging", _rnn(0.0, 0.1, "rnn-diverging"),
         "random 5-neuron network, lbar=0, taubar=0.1 (paper Fig. 4)")
register("rnn-delayed", delayed_rnn,
         "random 5-neuron network, action delayed 50 ticks (paper Fig. 6)")
register("linear-oscillator", lambda seed=None, **p: LinearOscillator(**p),
         "linear oscillator with one positive control direction (paper Fig. 5)")
register("heating-tank", lambda seed=None, **p: HeatingTank(**p),
         "heated tank with a plug-flow pipe, flow 2-10 L/min, dt 2 s (paper Fig. 7, PLANTS.md 3)")

__all__ = [
    "IOSystemPlant",
    "discretize",
    "from_iosystem",
    "HeatingTank",
    "InputDelay",
    "LinearOscillator",
    "Plant",
    "RandomRNN",
    "Scaling",
    "delayed_rnn",
    "describe",
    "make",
    "names",
    "regime",
    "register",
]

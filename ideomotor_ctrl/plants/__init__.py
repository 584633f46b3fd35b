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

from ..registry import Registry
from .base import InputDelay, Plant, Scaling, StateOutput
from .from_iosystem import IOSystemPlant, discretize, from_iosystem
from .heating_tank import HeatingTank
from .oscillator import LinearOscillator
from .random_rnn import RandomRNN, delayed_rnn, regime

_PLANTS = Registry("plant")
register = _PLANTS.register
names = _PLANTS.names
describe = _PLANTS.describe
factory = _PLANTS.factory
make = _PLANTS.make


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
         "heated tank with a plug-flow pipe, flow 2-10 L/min, dt 2 s (paper Fig. 7)")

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
    "StateOutput",
    "delayed_rnn",
    "describe",
    "make",
    "names",
    "regime",
    "register",
]

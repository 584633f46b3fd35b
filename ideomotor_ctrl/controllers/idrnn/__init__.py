"""The ideomotor recurrent neural network (IDRNN): the paper's Algorithm 2, Algorithm 3
(``delay > 0``) and Algorithm 2 through a plant's dead time (``dead_time > 0``).

Outside, the package speaks python-control; inside, the paper's names: stimuli ``u_t`` are
``y`` (measured), the action ``v^a_t`` is ``u`` (``v_a``), the target ``z_t`` is ``r``;
``v_r``, ``v_p``, ``v_f`` the reservoir, perception and future; ``W_pr``, ``W_ar``, ``W_fr``
the learned read-outs, ``W_rr``, ``W_rp``, ``W_ra`` the fixed weights, ``P_p``, ``P_a``,
``P_f`` the RLS matrices.

- :mod:`.config`: the parameters (:class:`IDRNNConfig`) and the presets (:data:`PRESETS`);
- :mod:`.defaults`: the values their ``None`` take, by algorithm and horizon;
- :mod:`.steps`: one function per step of the algorithms (lines 8, 9, 11, 13, 15, 16);
- :mod:`.dead_time`: the dead-time form's roll through the plant's dead time;
- :mod:`.actuation`: action range, widening, rate limit and babbling;
- :mod:`.controller`: :class:`IDRNN`, which runs them.

Examples
--------
>>> ctrl = IDRNN(seed=0, delay=20)
>>> ctrl.config.algorithm, ctrl.preview
('delayed', 20)
"""

from .config import IDRNNConfig, field_names
from .controller import IDRNN
from .defaults import BY_ALGORITHM
from .presets import PRESETS, through_dead_time
from .steps import MotorStatus, MotorStep

__all__ = ["BY_ALGORITHM", "IDRNN", "PRESETS", "IDRNNConfig", "MotorStatus", "MotorStep",
           "field_names", "through_dead_time"]

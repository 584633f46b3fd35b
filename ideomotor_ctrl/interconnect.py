"""Compatibility name of :mod:`ideomotor_ctrl.iosys.loop`: the closed loop and its blocks.

``from ideomotor_ctrl.interconnect import reference_input, step_signal`` keeps working; new code
imports them from :mod:`ideomotor_ctrl.iosys`.

Examples
--------
>>> from ideomotor_ctrl.interconnect import closed_loop
>>> from ideomotor_ctrl import iosys
>>> closed_loop is iosys.closed_loop
True
"""

from .iosys.loop import closed_loop, reference_input, saturation, step_signal

__all__ = ["closed_loop", "reference_input", "saturation", "step_signal"]

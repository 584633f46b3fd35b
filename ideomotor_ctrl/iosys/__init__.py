"""The one place that imports python-control: adapters of controllers and plants, the closed
loop, and the checks of a user's system.

- :mod:`~ideomotor_ctrl.iosys.adapters`: :func:`controller_iosystem` (``ctrl.to_iosystem()``),
  :func:`plant_iosystem` (``plant.to_iosystem()``), :func:`time_response`
  (``run.to_time_response()``);
- :mod:`~ideomotor_ctrl.iosys.loop`: :func:`closed_loop` (``ic.closed_loop``),
  :func:`reference_input`, :func:`saturation`, :func:`step_signal`;
- :mod:`~ideomotor_ctrl.iosys.systems`: :func:`plant_system` (what
  :func:`ideomotor_ctrl.plants.from_iosystem` asks of a user's system), :func:`discretize`,
  :func:`pid_transfer_function`.

The adapters read the protocols (:mod:`ideomotor_ctrl.protocols`) and know no concrete
controller or plant, so this package sits in the numerical core: controllers and plants import
it, never the other way round.  ``control`` itself is imported inside the functions, on first
use.  Long runs are faster in :func:`~ideomotor_ctrl.simulate.simulate`; a
``control.input_output_response`` of a learning controller is best run inside
:func:`ideomotor_ctrl.single_blas_thread` (its products are small).

Examples
--------
>>> import ideomotor_ctrl as ic
>>> from ideomotor_ctrl import iosys
>>> iosys.closed_loop(ic.plants.make("linear-oscillator"), ic.PID(kp=0.5)).input_labels
['r[0]']
"""

from .adapters import controller_iosystem, plant_iosystem, time_response
from .loop import closed_loop, reference_input, saturation, step_signal
from .systems import (
    METHODS,
    PlantSystem,
    discretize,
    has_feedthrough,
    is_iosystem,
    pid_transfer_function,
    plant_system,
)

__all__ = [
    "METHODS",
    "PlantSystem",
    "closed_loop",
    "controller_iosystem",
    "discretize",
    "has_feedthrough",
    "is_iosystem",
    "pid_transfer_function",
    "plant_iosystem",
    "plant_system",
    "reference_input",
    "saturation",
    "step_signal",
    "time_response",
]

"""The closed loop as a python-control interconnection, and small blocks to put in it.

:func:`closed_loop` is ``control.interconnect`` of a plant (``plant.to_iosystem()``) and a
controller (:func:`~ideomotor_ctrl.iosys.controller_iosystem`), reference in, ``y`` and ``u``
out, with optional blocks on the way::

    r --> [controller] --u--> [limits] --+--> [actuator] --(+ d)--> [plant] --y--+--> y
              ^                          +--> u                                  |
              +----------------------------------- [sensor] <-------------------+

``d`` is the output of a ``disturbance`` block (a signal generator such as
:func:`step_signal`, or a system whose inputs become loop inputs) or, with
``disturbance="input"``, loop inputs ``d[i]``.  ``limits`` is present when the plant has
finite input limits, so the ``u`` output is the action :func:`~ideomotor_ctrl.simulate.simulate`
records.  Units: the loop speaks physical units; the controller sees the normalised signals
(the plant's scaling), exactly as in ``simulate`` (``scaled=False``: the physical ones).

One tick: the plant shows ``y[k]`` (no feedthrough), the controller answers
``u[k]`` from ``y[k]`` and ``r[k]``; ``interconnect`` resolves the loop by evaluating the
output functions again until the signals settle, which terminates because the plant has no
feedthrough.

Preview.  A controller with ``preview = p > 0`` (the delayed IDRNN, the DRA) wants
``r[k + p]`` at tick ``k``, as ``simulate`` gives it.  The loop cannot look ahead: feed the
shifted reference, which :func:`reference_input` builds (``loop.preview`` holds ``p``).

Examples
--------
>>> import numpy as np, control
>>> import ideomotor_ctrl as ic
>>> plant, ctrl = ic.plants.make("rnn-oscillatory", seed=3), ic.IDRNN(seed=0, warmup=50)
>>> loop = ic.closed_loop(plant, ctrl)
>>> loop.input_labels, loop.output_labels
(['r[0]'], ['y[0]', 'u[0]'])
>>> T, R = reference_input(loop, ic.targets.sine(period=100), 100)
>>> resp = control.input_output_response(loop, T, R, X0=loop.x0)
>>> run = ic.simulate(plant, ic.IDRNN(seed=0, warmup=50), ic.targets.sine(period=100), 100)
>>> bool(np.array_equal(resp.outputs[0], run.y[:, 0]))
True
"""

from __future__ import annotations

import numpy as np

from ..protocols import signal_counts
from ..targets import as_array
from ..validation import check_array, check_int
from .adapters import controller_iosystem
from .systems import _check_name, check_timebase, is_iosystem, plant_system

PLANT_MEMBERS = ("name", "dt", "n_y", "n_u", "x0", "u_min", "u_max", "scaling", "to_iosystem")
"""What :func:`closed_loop` reads of a plant that is not a python-control system."""


class _SystemPlant:
    """A user's checked python-control system in the plant's shape (no limits, no scaling)."""

    def __init__(self, sys, x0):
        checked = plant_system(sys, x0)
        self.sys, self.name, self.dt = checked.sys, checked.sys.name, checked.dt
        self.n_y, self.n_u = self.sys.noutputs, self.sys.ninputs
        self.x0 = np.zeros(self.sys.nstates) if x0 is None else np.asarray(x0, float)
        self.u_min, self.u_max = np.full(self.n_u, -np.inf), np.full(self.n_u, np.inf)
        self.scaling = None
        self.input_names, self.output_names = self.sys.input_labels, self.sys.output_labels

    def to_iosystem(self, name: str):
        sys = self.sys.copy(name=name, use_prefix_suffix=False)
        sys.x0 = self.x0.copy()
        return sys


def _as_plant(plant):
    if is_iosystem(plant):
        return _SystemPlant(plant, getattr(plant, "x0", None))
    missing = [m for m in PLANT_MEMBERS if not hasattr(plant, m)]
    if missing:
        raise ValueError(f"plant={plant!r} is neither a Plant nor a python-control system "
                         f"(it has no {', '.join(missing)})")
    return plant


def _check_block_timebase(sys, label: str, dt) -> None:
    """A block's timebase must be discrete and, where both are given, the plant's."""
    if sys.dt is None or (sys.dt is not True and sys.dt == 0):
        raise ValueError(f"{label} is continuous-time (dt={sys.dt}): discretise it with "
                         "control.sample_system(sys, Ts) (linear) or "
                         "ideomotor_ctrl.plants.discretize(sys, Ts) (nonlinear)")
    if dt is not True and sys.dt is not True and not np.isclose(sys.dt, dt):
        raise ValueError(f"{label} has sampling time dt={sys.dt}: the plant's is dt={dt}")


def _as_block(sys, role: str, n_in: int | None, n_out: int, dt):
    """Check a block's signal counts and timebase against the loop; a renamed copy."""
    import control

    if not is_iosystem(sys):
        raise ValueError(f"{role}={sys!r} is not a python-control system")
    if isinstance(sys, control.TransferFunction):
        sys = control.ss(sys)
    label = f"{role} {sys.name!r}"
    if n_in is not None and sys.ninputs != n_in:
        raise ValueError(f"{label} has {sys.ninputs} inputs {sys.input_labels}: "
                         f"the loop feeds it {n_in}")
    if sys.noutputs != n_out:
        raise ValueError(f"{label} has {sys.noutputs} outputs {sys.output_labels}: "
                         f"the loop needs {n_out}")
    _check_block_timebase(sys, label, dt)
    block = sys.copy(name=role, use_prefix_suffix=False)
    block.x0 = np.array(getattr(sys, "x0", np.zeros(sys.nstates)), dtype=float)
    return block


def _measure_into(psys, csys) -> None:
    """Let the plant's output function hand its measurement to the controller's adapter.

    In the loop the controller's ``y`` is the plant's output by construction (no sensor, no
    further connections or loop inputs that could reach it).  ``interconnect`` settles a tick
    by evaluating the blocks' outputs again until the signals stop changing, the plant first
    and the controller first on a provisional ``y = 0``.  Told the measurement, the adapter
    runs ``step`` once a tick, on the ``y`` the settled loop gives it, instead of once more on
    the provisional one; the settled signals, and so the response, are the same.
    """
    expect, shown = getattr(csys, "_expect_measurement", None), getattr(psys, "outfcn", None)
    if expect is None or shown is None:
        return

    def outfcn(t, x, u, params):
        y = shown(t, x, u, params)
        expect(t, y)
        return y

    psys.outfcn = outfcn


def _spec_name(spec) -> str:
    """Loop signal name for an extra ``inplist``/``outlist`` entry (``"sys.sig"`` -> ``sig``)."""
    if isinstance(spec, str):
        return spec.split(".", 1)[-1]
    raise ValueError(f"inplist/outlist entry {spec!r}: give 'system.signal' strings, or name "
                     "the loop's signals with inputs=/outputs=")


def saturation(u_min, u_max, *, name: str = "limits", dt=True):
    """A static block ``u -> clip(u, u_min, u_max)`` (python-control ``NonlinearIOSystem``).

    Examples
    --------
    >>> sat = saturation([-1.0], [1.0])
    >>> sat.output(0, [], [3.0])
    array([1.])
    """
    import control

    _check_name(name)
    dt = check_timebase("dt", dt)
    lo = np.atleast_1d(check_array("u_min", u_min, allow_inf=True))
    hi = np.atleast_1d(check_array("u_max", u_max, allow_inf=True))
    if lo.ndim != 1 or lo.shape != hi.shape or np.any(lo > hi):
        raise ValueError(f"u_min={lo} and u_max={hi} must have the same size, u_min <= u_max")
    n = lo.size
    sys = control.nlsys(None, lambda t, x, u, params: np.minimum(np.maximum(u, lo), hi),
                        inputs=[f"u[{i}]" for i in range(n)],
                        outputs=[f"u[{i}]" for i in range(n)], name=name, dt=dt)
    sys.x0 = np.zeros(0)
    return sys


def step_signal(amplitude, at: int, *, name: str = "step", dt=True):
    """A signal generator: ``0`` before tick ``at``, ``amplitude`` from then on.

    A discrete-time system without inputs whose state counts the ticks (so it belongs in an
    interconnection like any block: an input disturbance, a set-point change).

    Examples
    --------
    >>> import numpy as np, control
    >>> d = step_signal([0.5], at=3)
    >>> resp = control.input_output_response(d, np.arange(6), X0=d.x0)
    >>> np.asarray(resp.outputs)
    array([[0. , 0. , 0. , 0.5, 0.5, 0.5]])
    """
    import control

    _check_name(name)
    dt = check_timebase("dt", dt)
    amp = np.atleast_1d(check_array("amplitude", amplitude))
    if amp.ndim != 1:
        raise ValueError(f"amplitude has shape {amp.shape}: give a number or a vector")
    at = check_int("at", at, low=0)
    sys = control.nlsys(lambda t, x, u, params: x + 1.0,
                        lambda t, x, u, params: amp * float(x[0] >= at),
                        inputs=0, outputs=[f"d[{i}]" for i in range(amp.size)],
                        states=["tick"], name=name, dt=dt)
    sys.x0 = np.zeros(1)
    return sys


def closed_loop(plant, controller, *, sensor=None, actuator=None, disturbance=None,
                form: str = "learning", scaled: bool = True, exact: bool = True, x0=None,
                blocks=(), connections=(), inplist=(), outlist=(), name: str = "closed_loop",
                **kwargs):
    """``control.interconnect`` of a plant and a controller: reference in, ``y`` and ``u`` out.

    Parameters
    ----------
    plant : Plant or control.InputOutputSystem
        A plant of the package (or any object of its shape: :data:`PLANT_MEMBERS`), or any
        discrete-time python-control system without feedthrough (used as it is, with no
        limits and no scaling; :func:`ideomotor_ctrl.plants.from_iosystem` adds them).
    controller : controller or control.NonlinearIOSystem
        A controller (made a system by ``controller_iosystem(form=form, exact=exact)``, with
        the plant's scaling when ``scaled``), or a system made by
        :func:`~ideomotor_ctrl.iosys.controller_iosystem` (used as it is).
    sensor : control system, optional
        ``n_y`` inputs and outputs between the plant's ``y`` and the controller's (a
        measurement filter); physical units.
    actuator : control system, optional
        ``n_u`` inputs and outputs between the (limited) action and the plant's input.
    disturbance : control system or "input", optional
        A block whose ``n_u`` outputs add to the plant's input (its inputs, if any, become
        loop inputs after ``r``), or ``"input"`` for loop inputs ``d[i]`` added there.
    form : {"learning", "frozen"}
        The controller's form (:func:`~ideomotor_ctrl.iosys.controller_iosystem`).
    scaled : bool
        Give the controller normalised signals (the plant's scaling), as ``simulate`` does.
    exact : bool
        Controller output from its memoised ``step`` (bit for bit ``simulate``'s) or from its
        cheaper pure ``output``.
    x0 : array_like, optional
        Initial plant state (default ``plant.x0``).
    blocks, connections, inplist, outlist : optional
        More systems and ``interconnect`` specifications, appended to the loop's.  Blocks are
        named ``plant``, ``controller``, ``limits``, ``sensor``, ``actuator``, ``disturbance``.
    name : str
        Name of the interconnection.
    **kwargs
        Passed to ``control.interconnect`` (``inputs``, ``outputs``, ``params``, ...).

    Returns
    -------
    control.InterconnectedSystem
        With attributes ``x0`` (initial state: each block's, the controller's current one),
        ``preview`` (ticks of reference preview the controller wants) and ``state_slices``
        (the part of the loop's state that belongs to each block).

    Raises
    ------
    ValueError
        Signal counts that do not match (naming the system and signal), a continuous-time
        plant or block, a plant with feedthrough, sampling times that differ, a non-finite
        ``x0``.  Blocks (sensor, actuator, disturbance) may have feedthrough: a static
        identity sensor gives the loop of no sensor.
    TypeError
        A ``name`` that is not a string.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> loop = closed_loop(ic.plants.make("heating-tank"), ic.PID(kp=0.5), disturbance="input")
    >>> loop.input_labels, loop.output_labels, sorted(loop.state_slices)
    (['r[0]', 'd[0]'], ['y[0]', 'u[0]'], ['controller', 'disturbance', 'limits', 'plant'])
    """
    import control

    _check_name(name)
    given, plant = plant, _as_plant(plant)
    dt, n_y, n_u = plant.dt, plant.n_y, plant.n_u
    psys = plant.to_iosystem(name="plant")
    if x0 is not None:
        psys.x0 = check_array("x0", x0)
        if psys.x0.shape != np.shape(plant.x0):
            raise ValueError(f"x0 has shape {psys.x0.shape}: plant {plant.name!r} has "
                             f"{np.shape(plant.x0)}")
    if is_iosystem(controller):
        _check_block_timebase(controller, f"controller {controller.name!r}", dt)
        csys = controller.copy(name="controller", use_prefix_suffix=False)
        csys.x0 = np.array(getattr(controller, "x0", np.zeros(controller.nstates)), float)
        csys.preview = int(getattr(controller, "preview", 0))
        n_ref = controller.ninputs - n_y
        c_in, c_out, cname = controller.ninputs, controller.noutputs, controller.name
    else:
        c_y, n_ref, c_u = signal_counts(controller)
        c_in, c_out, cname = c_y + n_ref, c_u, type(controller).__name__
        if c_y != n_y:
            raise ValueError(f"controller {cname} reads n_y={c_y} measurements (y[0..{c_y - 1}])"
                             f": plant {plant.name!r} has {n_y} outputs {plant.output_names}")
    if c_out != n_u:
        raise ValueError(f"controller {cname} gives {c_out} actions (u): plant {plant.name!r} "
                         f"has {n_u} inputs {plant.input_names}")
    if n_ref < 1 or n_ref > n_y:
        raise ValueError(f"controller {cname} has {c_in} inputs: expected the plant's {n_y} "
                         f"measurements y then 1 to {n_y} references r")
    if not is_iosystem(controller):
        scaling = getattr(plant, "scaling", None)
        scaling = scaling if scaled and scaling is not None and not scaling.is_identity else None
        csys = controller_iosystem(controller, name="controller", dt=dt, form=form,
                                   scaling=scaling, exact=exact)
        if sensor is None and not connections and not inplist:
            _measure_into(psys, csys)

    syslist = [psys, csys]
    conn, inp, out = [], [], []
    ci = csys.input_labels
    # measurement path: plant -> (sensor) -> controller
    if sensor is not None:
        sensor = _as_block(sensor, "sensor", n_y, n_y, dt)
        syslist.append(sensor)
        conn += [[f"sensor.{sensor.input_labels[i]}", f"plant.{psys.output_labels[i]}"]
                 for i in range(n_y)]
        meas = [f"sensor.{lab}" for lab in sensor.output_labels]
    else:
        meas = [f"plant.{lab}" for lab in psys.output_labels]
    conn += [[f"controller.{ci[i]}", meas[i]] for i in range(n_y)]
    # action path: controller -> (limits) -> (actuator) -> (+ disturbance) -> plant
    act = [f"controller.{lab}" for lab in csys.output_labels]
    if np.isfinite(plant.u_min).any() or np.isfinite(plant.u_max).any():
        lim = saturation(plant.u_min, plant.u_max, dt=dt)
        syslist.append(lim)
        conn += [[f"limits.{lim.input_labels[i]}", act[i]] for i in range(n_u)]
        act = [f"limits.{lab}" for lab in lim.output_labels]
    out += act
    if actuator is not None:
        actuator = _as_block(actuator, "actuator", n_u, n_u, dt)
        syslist.append(actuator)
        conn += [[f"actuator.{actuator.input_labels[i]}", act[i]] for i in range(n_u)]
        act = [f"actuator.{lab}" for lab in actuator.output_labels]
    extra_inputs = []
    if disturbance is not None:
        if isinstance(disturbance, str):
            if disturbance != "input":
                raise ValueError(f"disturbance={disturbance!r}: give a python-control system "
                                 "or 'input'")
            labels = [f"d[{i}]" for i in range(n_u)]
            disturbance = control.nlsys(None, lambda t, x, u, params: u, inputs=labels,
                                        outputs=labels, dt=dt, name="disturbance")
        disturbance = _as_block(disturbance, "disturbance", None, n_u, dt)
        syslist.append(disturbance)
        act = [[a, f"disturbance.{d}"] for a, d in zip(act, disturbance.output_labels,
                                                        strict=True)]
        inp += [f"disturbance.{lab}" for lab in disturbance.input_labels]
        extra_inputs = list(disturbance.input_labels)
    for i in range(n_u):
        src = act[i] if isinstance(act[i], list) else [act[i]]
        conn.append([f"plant.{psys.input_labels[i]}", *src])
    inp = [f"controller.{ci[n_y + j]}" for j in range(n_ref)] + inp
    out = [f"plant.{lab}" for lab in psys.output_labels] + out
    syslist += list(blocks)
    if "inputs" not in kwargs:
        kwargs["inputs"] = ([f"r[{j}]" for j in range(n_ref)] + extra_inputs +
                            [_spec_name(spec) for spec in inplist])
    if "outputs" not in kwargs:
        kwargs["outputs"] = ([f"y[{i}]" for i in range(n_y)] + [f"u[{i}]" for i in range(n_u)]
                             + [_spec_name(spec) for spec in outlist])
    loop = control.interconnect(syslist, connections=conn + list(connections),
                                inplist=inp + list(inplist), outlist=out + list(outlist),
                                name=name, **kwargs)
    slices, start, parts = {}, 0, []
    for sys in syslist:
        slices[sys.name] = slice(start, start + sys.nstates)
        start += sys.nstates
        parts.append(np.array(getattr(sys, "x0", np.zeros(sys.nstates)), float).reshape(-1))
    loop.x0 = np.concatenate(parts) if parts else np.zeros(0)
    loop.state_slices = slices
    loop.preview = int(getattr(csys, "preview", 0))
    loop.plant = given
    return loop


def reference_input(loop_or_controller, reference, steps: int, *, dt=None):
    """Times and reference rows to feed a closed loop: ``r[k + preview]`` at tick ``k``.

    Parameters
    ----------
    loop_or_controller : closed loop, controller system or controller
        Anything with a ``preview`` attribute (0 when absent).
    reference : Target, callable, scalar or array
        As for :func:`~ideomotor_ctrl.simulate.simulate` (physical units).
    steps : int
        Ticks.
    dt : True or float, optional
        Sampling time for the time vector, finite and above 0 (default the loop's; ``True``
        counts ticks, 1 apart).

    Returns
    -------
    T : ndarray, shape (steps,)
    R : ndarray, shape (n_ref, steps)
        Stack more rows under ``R`` for further loop inputs (``d[i]``).

    Examples
    --------
    >>> T, R = reference_input(None, np.arange(10.0), 5)
    >>> T, R
    (array([0., 1., 2., 3., 4.]), array([[0., 1., 2., 3., 4.]]))
    """
    steps = check_int("steps", steps, low=1)
    preview = int(getattr(loop_or_controller, "preview", 0) or 0)
    R = as_array(reference, steps + preview)[preview:preview + steps]
    wanted = [name for name in getattr(loop_or_controller, "input_labels", ())
              if name.startswith("r[")]
    if wanted and R.shape[1] != len(wanted):
        raise ValueError(f"reference has {R.shape[1]} channels: the system's reference inputs "
                         f"are {wanted}, one channel each")
    if dt is None:
        dt = getattr(loop_or_controller, "dt", True)
        dt = True if dt is None else dt
    dt = check_timebase("dt", dt)
    step = 1.0 if dt is True else float(dt)
    return np.arange(steps) * step, R.T.copy()

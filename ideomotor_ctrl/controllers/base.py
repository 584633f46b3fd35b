"""The controller contract, and the one python-control adapter.

A controller is anything with ``reset()`` and ``step(y, r) -> u``; :func:`simulate` accepts a
user's own class of that shape.  Optional members that the package's controllers provide:

``n_y``, ``n_u``
    Signal counts (measured outputs, actions).
``n_ref`` or ``controlled``
    Reference channels: ``n_ref``, else ``len(controlled)`` (the IDRNN follows the reference on
    its ``controlled`` outputs; its ``n_r`` is the reservoir size), else ``n_y``.
``preview``
    How many ticks ahead the reference must be given (the DRA needs ``r[k + delta]``); ``simulate``
    then passes ``r[k + preview]`` as ``r`` at tick ``k``.  0 when absent.
``signals()``
    Internal signals of the last tick (the IDRNN's prediction, perception, future prediction),
    recorded by ``simulate`` on request.
``state`` (a :class:`~ideomotor_ctrl.state.StateVector`), ``output(y, r)``, ``frozen()``
    Explicit state, the pure action of the coming tick, and a learning-off copy, for the
    python-control adapter and for checkpoints.

The python-control adapter (this module is the only one of ``controllers`` importing
``control``, and only inside functions):

- :func:`controller_iosystem` (``ctrl.to_iosystem()`` through :class:`IOSystemMixin`): a
  controller as a discrete-time ``control.NonlinearIOSystem`` with inputs ``y[i]``, ``r[j]``
  and outputs ``u[i]``, whose state is the controller's flat state vector;
- :func:`plant_iosystem` (``plant.to_iosystem()``): a plant, limits included;
- :func:`time_response`: a :class:`~ideomotor_ctrl.simulate.SimulationResult` as
  ``control.TimeResponseData``.

The closed loop of the two is :func:`ideomotor_ctrl.interconnect.closed_loop`.
"""

from __future__ import annotations

import copy
import warnings
from typing import Protocol, runtime_checkable

import numpy as np

FORMS = ("learning", "frozen")


@runtime_checkable
class Controller(Protocol):
    """What ``simulate`` needs of a controller."""

    def reset(self) -> None:
        """Return to the initial state (same seed, same run)."""

    def step(self, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Read ``y[k]`` and ``r[k]`` (or ``r[k + preview]``), learn, and return ``u[k]``."""


class ControllerFault(RuntimeError):
    """A controller could not produce a finite action; its learned state was left finite."""


def normalised_limits(plant) -> tuple[np.ndarray, np.ndarray]:
    """The plant's input limits in its normalised units, ``(low, high)`` (infinite where the
    plant has none): the limits a controller that sees normalised signals must keep to.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> [a.tolist() for a in normalised_limits(ic.plants.make("heating-tank"))]
    [[-1.0], [1.0]]
    """
    lo = plant.scaling.normalise_u(plant.u_min)
    hi = plant.scaling.normalise_u(plant.u_max)
    return np.minimum(lo, hi), np.maximum(lo, hi)


def declared_dead_time(plant) -> int:
    """The dead time ``plant`` declares: ``plant.delay`` ticks
    (:class:`~ideomotor_ctrl.plants.InputDelay`), 0 where it declares none.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> [declared_dead_time(ic.plants.make(name)) for name in ("rnn-delayed", "heating-tank")]
    [50, 0]
    """
    return getattr(plant, "delay", 0)


def warn_if_short_of_dead_time(who: str, plant, delay: int, reach: int) -> None:
    """Warn where ``plant`` delays its input (``plant.delay`` ticks,
    :class:`~ideomotor_ctrl.plants.InputDelay`) past the output a controller relates its
    action ``u[k]`` to, ``y[k + delay + reach]`` (the IDRNN: its future read-out's output,
    ``reach = 1``; the DRA: its inverse model's, ``reach = 0``): no action it learns shows there.
    The dead time is the one the plant declares; :func:`~ideomotor_ctrl.controllers.nmpc.dead_time`
    finds any plant's, but in CasADi, which the model-free controllers do not import.

    Examples
    --------
    >>> import warnings, ideomotor_ctrl as ic
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warn_if_short_of_dead_time("IDRNN", ic.plants.make("rnn-delayed"), 20, 1)
    >>> print(caught[0].message)  # doctest: +NORMALIZE_WHITESPACE
    IDRNN: delay=20 on rnn-delayed, whose input is delayed 50 ticks: u[k] first shows in
    y[k + 51], past y[k + 21], the output IDRNN relates it to; pass delay >= 50 (the paper:
    the dead time + 5)
    """
    dead = declared_dead_time(plant)
    if delay + reach <= dead:
        warnings.warn(f"{who}: delay={delay} on {plant.name}, whose input is delayed {dead} "
                      f"ticks: u[k] first shows in y[k + {dead + 1}], past y[k + "
                      f"{delay + reach}], the output {who} relates it to; pass delay >= "
                      f"{dead + 1 - reach} (the paper: the dead time + 5)", UserWarning,
                      stacklevel=3)


def signal_counts(ctrl) -> tuple[int, int, int]:
    """``(n_y, n_ref, n_u)`` of a controller: measured outputs, reference channels, actions.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> signal_counts(ic.IDRNN(seed=0, n_y=2, controlled=[1]))
    (2, 1, 1)
    """
    name = type(ctrl).__name__
    missing = [a for a in ("n_y", "n_u") if not hasattr(ctrl, a)]
    if missing:
        raise ValueError(f"controller {name} has no {' or '.join(missing)}: the python-control "
                         "adapter needs the signal counts n_y and n_u as attributes")
    n_y, n_u = int(ctrl.n_y), int(ctrl.n_u)
    if hasattr(ctrl, "n_ref"):
        n_ref = int(ctrl.n_ref)
    elif hasattr(ctrl, "controlled"):
        n_ref = len(np.atleast_1d(ctrl.controlled))
    else:
        n_ref = n_y
    return n_y, n_ref, n_u


def state_floats(ctrl, form: str = "learning") -> int:
    """Floats stored per tick by ``input_output_response`` for the controller's state.

    The learning form's state holds every learned weight and RLS matrix: for the IDRNN
    ``2 n_r^2 + (n_y + n_u + 1) n_r + n_y + n_u + 1`` floats (Algorithm 2), plus
    ``n_r^2 + (q + delay + 1) n_r`` for Algorithm 3 (``P_f``, ``W_fr`` and the ``delay + 1``
    reservoir states it learns from), and ``4 n_u`` for a widening action range (``u_start``,
    ``widen_after``).  The frozen form stores the activity only.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> ctrl = ic.IDRNN(seed=0)          # n_r = 100: about 160 kB a tick in python-control
    >>> state_floats(ctrl), state_floats(ctrl) * 8 / 1e3, state_floats(ctrl, "frozen")
    (20307, 162.456, 102)
    >>> state_floats(ic.IDRNN(seed=0, delay=20)) * 8 / 1e3
    260.056
    """
    _check_form(form)
    target = ctrl.frozen() if form == "frozen" else ctrl
    return int(_state_of(target).flat.size)


class IOSystemMixin:
    """Gives a controller :meth:`to_iosystem`; needs ``n_y``, ``n_u``, ``state``, ``step``."""

    def to_iosystem(self, **kwargs):
        """This controller as a python-control system: :func:`controller_iosystem`."""
        return controller_iosystem(self, **kwargs)


class StatefulController(IOSystemMixin):
    """Base of the package's controllers: checkpoints of the explicit ``state``
    (a :class:`~ideomotor_ctrl.state.StateVector`) and :meth:`to_iosystem`.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> ctrl = ic.PID(kp=1.0)
    >>> saved = ctrl.get_state()
    >>> ctrl.set_state(saved)
    """

    def get_state(self) -> np.ndarray:
        """A copy of the whole state (a checkpoint)."""
        return self.state.flat.copy()

    def set_state(self, flat) -> None:
        """Resume from :meth:`get_state`'s vector, bit for bit."""
        self.state.copy_from(flat)


def _check_form(form: str) -> None:
    if form not in FORMS:
        raise ValueError(f"form={form!r} is not allowed: choose one of {list(FORMS)}")


def _state_of(ctrl):
    state = getattr(ctrl, "state", None)
    if state is None or not hasattr(state, "flat"):
        raise ValueError(f"controller {type(ctrl).__name__} has no explicit `state` (a "
                         "StateVector): the python-control adapter keeps the controller's "
                         "whole state in the system's state vector and needs it")
    return state


def _labels(given, default: list[str], what: str, sysname: str) -> list[str]:
    if given is None:
        return default
    if isinstance(given, str):
        given = [given]
    given = list(given)
    if len(given) != len(default):
        raise ValueError(f"{what} of system {sysname!r}: {len(given)} names given "
                         f"({given}), the controller has {len(default)} ({default})")
    return given


def controller_iosystem(ctrl, name: str | None = None, dt=True, inputs=None, outputs=None,
                        params=None, form: str = "learning", scaling=None,
                        exact: bool = True):
    """A controller as a discrete-time ``control.NonlinearIOSystem``.

    Inputs ``y[0..n_y-1]`` then ``r[0..n_ref-1]``, outputs ``u[0..n_u-1]``; the state is the
    controller's flat state vector (``ctrl.state.flat``, names ``ctrl.state.names()``), its
    current value in the returned system's ``x0`` attribute.  The update function loads the
    state into a private copy of the controller and runs the controller's own ``step`` (one
    implementation: DESIGN.md, "One tick").  ``ctrl`` itself is never changed: after a
    response, ``ctrl.state.copy_from(x)`` loads a reached state into it.

    The output function is pure (a function of ``x``, ``y``, ``r`` alone), as ``interconnect``
    needs: it calls it about four times a tick, twice with a provisional ``y = 0`` while it
    resolves the loop.  With ``exact=True`` (default) it returns the action ``step`` returns
    for that ``(x, y, r)``: ``step`` runs on the private copy, reloaded at every call, and its
    result is memoised so that the update of the same tick reuses it (two ``step`` runs a tick
    in a closed loop).  This makes ``input_output_response`` and
    :func:`~ideomotor_ctrl.simulate.simulate` agree bit for bit.  With ``exact=False`` it calls
    the controller's cheaper ``output(y, r)`` (the IDRNN's forms the motor-learning change of
    ``W_ar`` through the RLS gain alone, O(n_r^2)); this equals ``step``'s action only to
    round-off, and a learning loop amplifies round-off over the ticks (well above 1e-10
    within 500 ticks on some plants: ``tests/test_iosystem.py`` prints the gap).

    Parameters
    ----------
    ctrl : controller
        Needs ``n_y``, ``n_u``, ``state`` and ``step`` (see :func:`signal_counts` for the number
        of reference channels).
    name : str, optional
        System name (default: the class name, lower case).
    dt : True or float
        Sampling time (``True``: unspecified, python-control's discrete default); in
        :func:`~ideomotor_ctrl.interconnect.closed_loop` the plant's.
    inputs, outputs : list of str, optional
        Signal names replacing ``y[i]``, ``r[j]`` and ``u[i]`` (same counts).
    params : dict, optional
        Passed to python-control; the adapter's functions do not read them (a controller's
        parameters are fixed at construction: make a new controller to change one).
    form : {"learning", "frozen"}
        ``"learning"``: the learned weights and RLS matrices are part of the state, so
        python-control's semantics hold exactly.  ``"frozen"``: ``ctrl.frozen()``, weights
        fixed at their current values, state = network activity only (the IDRNN's ``v_r``,
        ``v_p``, ``v_a``): small enough for ``control.linearize``,
        ``control.find_operating_point`` and step responses.
    exact : bool
        Output from the memoised ``step`` (``True``) or from the controller's ``output(y, r)``.
    scaling : Scaling, optional
        Units.  ``None`` (default): the system speaks the controller's own units, normalised
        ones for the paper's plants.  A plant's :class:`~ideomotor_ctrl.plants.Scaling`: inputs
        ``y``, ``r`` in physical units are normalised (``r`` like the first ``n_ref`` outputs)
        and ``u`` is returned in physical units, exactly as
        :func:`~ideomotor_ctrl.simulate.simulate` does (``closed_loop`` passes the plant's).

    Returns
    -------
    control.NonlinearIOSystem

    Notes
    -----
    Memory.  ``input_output_response`` stores the whole state at every tick, and the learning
    form's state holds every RLS matrix: ``2 n_r^2`` floats for the IDRNN, ``3 n_r^2`` for the
    delayed one, about 160 kB and 260 kB a tick with ``n_r = 100`` (:func:`state_floats`;
    python-control copies the stored list once more into an array at the end).  A few thousand
    ticks are fine; long runs belong to :func:`~ideomotor_ctrl.simulate.simulate`, which stores
    no controller state (``benchmarks/bench_memory.py`` measures a 50 000-tick run), or to
    chained responses (``docs/examples/idrnn_interconnection.py``).

    Examples
    --------
    >>> import numpy as np, control
    >>> import ideomotor_ctrl as ic
    >>> ctrl = ic.IDRNN(seed=0, warmup=10)
    >>> sys = ctrl.to_iosystem(name="idrnn")
    >>> sys.input_labels, sys.output_labels, sys.nstates
    (['y[0]', 'r[0]'], ['u[0]'], 20307)
    >>> x1 = sys.dynamics(0, sys.x0, [0.1, 0.5])     # runs ctrl's own step on a copy
    >>> bool(np.array_equal(x1, sys.x0)), ctrl.tick  # ctrl itself is unchanged
    (False, 0)
    """
    import control

    _check_form(form)
    if form == "frozen":
        if not hasattr(ctrl, "frozen"):
            raise ValueError(f"controller {type(ctrl).__name__} has no frozen() form: use "
                             "form='learning'")
        scratch = ctrl.frozen()
    else:
        scratch = copy.deepcopy(ctrl)
    state = _state_of(scratch)
    n_y, n_ref, n_u = signal_counts(ctrl)
    sysname = name or type(ctrl).__name__.lower()
    in_labels = _labels(inputs, [f"y[{i}]" for i in range(n_y)] +
                        [f"r[{j}]" for j in range(n_ref)], "inputs", sysname)
    out_labels = _labels(outputs, [f"u[{i}]" for i in range(n_u)], "outputs", sysname)
    names = state.names() if hasattr(state, "names") else state.flat.size
    pure = getattr(scratch, "output", None)
    if not exact and pure is None:
        raise ValueError(f"controller {type(ctrl).__name__} has no output(y, r): use exact=True")
    if scaling is not None:
        y_off, y_sc = np.asarray(scaling.y_offset, float), np.asarray(scaling.y_scale, float)
        u_off, u_sc = np.asarray(scaling.u_offset, float), np.asarray(scaling.u_scale, float)
        r_off, r_sc = y_off[:n_ref], y_sc[:n_ref]

    def split(inp):
        y, r = inp[:n_y], inp[n_y:]
        if scaling is not None:
            y, r = (y - y_off) / y_sc, (r - r_off) / r_sc
        return y, r

    memo = _StepMemo(scratch, state)

    def update(t, x, inp, params):
        return memo(x, *split(inp))[1]

    def output(t, x, inp, params):
        if exact:
            u = memo(x, *split(inp))[0]
        else:
            state.copy_from(x)
            u = np.asarray(pure(*split(inp)), dtype=float)
        return u_off + u_sc * u if scaling is not None else u

    sys = control.nlsys(update, output, inputs=in_labels, outputs=out_labels, states=names,
                        dt=dt, name=sysname, params=params or {})
    sys.x0 = state.flat.copy()
    sys.controller = scratch
    sys.preview = int(getattr(ctrl, "preview", 0) or 0)
    return sys


class _StepMemo:
    """``step`` of a private controller copy as a pure function ``(x, y, r) -> (u, x_next)``,
    remembering the last few evaluations (one tick calls it with the same arguments up to four
    times)."""

    def __init__(self, scratch, state, size: int = 4):
        self.scratch, self.state, self.size = scratch, state, size
        self.entries: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []

    def __call__(self, x, y, r) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float)
        inp = np.concatenate([np.ravel(y), np.ravel(r)]).astype(float)
        for kx, kin, u, x_next in self.entries:
            if np.array_equal(kin, inp) and np.array_equal(kx, x):
                return u, x_next
        self.state.copy_from(x)
        u = np.array(self.scratch.step(np.asarray(y, float), np.asarray(r, float)), dtype=float)
        u = u.reshape(-1)
        x_next = self.state.flat.copy()
        self.entries.insert(0, (x.copy(), inp, u, x_next))
        del self.entries[self.size:]
        return u, x_next


def plant_iosystem(plant, name: str | None = None, dt=None, **kwargs):
    """A plant as a discrete-time ``control.NonlinearIOSystem`` without feedthrough.

    Inputs ``u[i]`` (clipped to the plant's limits by :meth:`Plant.update`), outputs ``y[i]``,
    states the plant's, ``dt`` the plant's; the default initial state in the ``x0`` attribute.
    Physical units: a controller meets the plant's scaling in
    :func:`~ideomotor_ctrl.interconnect.closed_loop`.

    Examples
    --------
    >>> import numpy as np
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("linear-oscillator")
    >>> sys = plant.to_iosystem()
    >>> sys.name, sys.input_labels, sys.output_labels, sys.x0
    ('linear-oscillator', ['u[0]'], ['y[0]'], array([0., 0.]))
    >>> np.allclose(sys.dynamics(0, [1.0, 0.0], [2.0]), plant.update(np.array([1.0, 0.0]), [2.0]))
    True
    """
    import control

    sys = control.nlsys(
        lambda t, x, u, params: plant.update(x, u),
        lambda t, x, u, params: plant.output(x),
        inputs=plant.input_names,
        outputs=plant.output_names,
        states=plant.state_names,
        dt=plant.dt if dt is None else dt,
        name=name or plant.name,
        **kwargs,
    )
    sys.x0 = np.array(plant.x0, dtype=float)
    return sys


def time_response(result):
    """A :class:`~ideomotor_ctrl.simulate.SimulationResult` as ``control.TimeResponseData``.

    Inputs ``r[j]``, outputs ``y[i]`` then ``u[i]`` (physical units), plant states when they
    were recorded; time ``k * dt`` (``dt = True`` counts ticks).  ``.plot()`` and
    ``.to_pandas()`` then work as for any python-control response.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> run = ic.simulate(ic.plants.make("linear-oscillator"), ic.IDRNN(seed=0), 0.5, steps=20)
    >>> resp = run.to_time_response()
    >>> resp.output_labels, resp.input_labels, resp.y.shape
    (['y[0]', 'u[0]'], ['r[0]'], (2, 20))
    >>> list(resp.to_pandas().columns)
    ['time', 'r[0]', 'y[0]', 'u[0]']
    """
    import control

    y, u, r = (np.asarray(a, dtype=float).reshape(len(result.y), -1)
               for a in (result.y, result.u, result.r))
    dt = 1.0 if result.dt is True else float(result.dt)
    time = np.arange(len(y)) * dt
    states, state_labels = None, None
    if result.x is not None:
        states = np.asarray(result.x, dtype=float).reshape(len(y), -1).T
        state_labels = [f"x[{i}]" for i in range(states.shape[0])]
    title = f"Simulation of {result.controller or 'controller'} on {result.plant or 'plant'}"
    return control.TimeResponseData(
        time, np.vstack([y.T, u.T]), states=states, inputs=r.T,
        output_labels=[f"y[{i}]" for i in range(y.shape[1])] +
        [f"u[{i}]" for i in range(u.shape[1])],
        input_labels=[f"r[{j}]" for j in range(r.shape[1])], state_labels=state_labels,
        title=title, sysname=result.plant or None, success=result.finished,
        message=result.message or None, return_x=states is not None)

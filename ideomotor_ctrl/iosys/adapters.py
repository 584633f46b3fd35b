"""Controllers and plants as python-control systems, and a run as ``TimeResponseData``.

- :func:`controller_iosystem` (``ctrl.to_iosystem()``): a controller as a discrete-time
  ``control.NonlinearIOSystem`` with inputs ``y[i]``, ``r[j]`` and outputs ``u[i]``, whose state
  is the controller's flat state vector;
- :func:`plant_iosystem` (``plant.to_iosystem()``): a plant, limits included;
- :func:`time_response`: a :class:`~ideomotor_ctrl.simulate.SimulationResult` as
  ``control.TimeResponseData``.

The adapters read the protocols only (:mod:`ideomotor_ctrl.protocols`): any object of a
controller's or a plant's shape works, the package's own classes included.  ``control`` is
imported on first use, so that ``import ideomotor_ctrl`` stays lean.
"""

from __future__ import annotations

import copy
from typing import TYPE_CHECKING

import numpy as np

from ..protocols import check_form, explicit_state, signal_counts
from ..validation import check_bool
from .systems import _check_name, check_timebase

if TYPE_CHECKING:
    import control


def _labels(given, default: list[str], what: str, sysname: str) -> list[str]:
    if given is None:
        return default
    if isinstance(given, str):
        given = [given]
    if not hasattr(given, "__iter__") or any(not isinstance(g, str) for g in given):
        raise TypeError(f"{what}={given!r} of system {sysname!r} must be a list of signal "
                        "names (strings)")
    given = list(given)
    if len(set(given)) != len(given):
        raise ValueError(f"{what}={given} of system {sysname!r} repeats a name: each signal "
                         "needs a name of its own")
    if len(given) != len(default):
        raise ValueError(f"{what} of system {sysname!r}: {len(given)} names given "
                         f"({given}), the controller has {len(default)} ({default})")
    return given


def controller_iosystem(ctrl, name: str | None = None, dt=True, inputs=None, outputs=None,
                        params=None, form: str = "learning", scaling=None,
                        exact: bool = True) -> control.NonlinearIOSystem:
    """A controller as a discrete-time ``control.NonlinearIOSystem``.

    Inputs ``y[0..n_y-1]`` then ``r[0..n_ref-1]``, outputs ``u[0..n_u-1]``; the state is the
    controller's flat state vector (``ctrl.state.flat``, names ``ctrl.state.names()``), its
    current value in the returned system's ``x0`` attribute.  The update function loads the
    state into a private copy of the controller and runs the controller's own ``step`` (one
    implementation of the tick).  ``ctrl`` itself is never changed: after a
    response, ``ctrl.state.copy_from(x)`` loads a reached state into it.

    The output function is pure (a function of ``x``, ``y``, ``r`` alone), as ``interconnect``
    needs: it calls it about four times a tick, first with a provisional ``y = 0`` while it
    resolves the loop.  With ``exact=True`` (default) it returns the action ``step`` returns
    for that ``(x, y, r)``: ``step`` runs on the private copy, reloaded at every call, and its
    result is memoised so that the update of the same tick reuses it.  In
    :func:`~ideomotor_ctrl.iosys.closed_loop` the plant tells the adapter its measurement, so
    that ``step`` runs once a tick, on the settled ``y``, and not on the provisional one.
    This makes ``input_output_response`` and :func:`~ideomotor_ctrl.simulate.simulate` agree
    bit for bit.  With ``exact=False`` it calls the controller's cheaper ``output(y, r)``,
    which equals ``step``'s action to round-off only; a learning loop amplifies round-off over
    the ticks.

    Parameters
    ----------
    ctrl : controller
        Needs ``n_y``, ``n_u``, ``state`` and ``step``
        (:func:`~ideomotor_ctrl.protocols.signal_counts` gives the reference channels).
    name : str, optional
        System name (default: the class name, lower case).
    dt : True or float
        Sampling time, finite and above 0 (``True``: unspecified, python-control's discrete
        default; ``0``, continuous time, is refused: the update is a tick, never a rate); in
        :func:`~ideomotor_ctrl.iosys.closed_loop` the plant's.
    inputs, outputs : list of str, optional
        Signal names replacing ``y[i]``, ``r[j]`` and ``u[i]`` (same counts).
    params : dict, optional
        Passed to python-control; the adapter's functions do not read them (a controller's
        parameters are fixed at construction: make a new controller to change one).
    form : {"learning", "frozen"}
        ``"learning"``: the learned weights and RLS matrices are part of the state, so
        python-control's semantics hold exactly.  ``"frozen"``: ``ctrl.frozen()``, weights
        fixed at their current values, state = network activity only: small enough for
        ``control.linearize``, ``control.find_operating_point`` and step responses.
    scaling : Scaling, optional
        Units.  ``None`` (default): the system speaks the controller's own units.  A plant's
        :class:`~ideomotor_ctrl.plants.Scaling`: inputs ``y``, ``r`` in physical units are
        normalised (``r`` like the first ``n_ref`` outputs) and ``u`` is returned in physical
        units, exactly as :func:`~ideomotor_ctrl.simulate.simulate` does.
    exact : bool
        Output from the memoised ``step`` (``True``) or from the controller's ``output(y, r)``.

    Returns
    -------
    control.NonlinearIOSystem
        With attributes ``x0`` (the controller's current state), ``controller`` (the private
        copy) and ``preview`` (ticks of reference preview it wants).

    Notes
    -----
    Memory.  ``input_output_response`` stores the whole state at every tick
    (:func:`~ideomotor_ctrl.protocols.state_floats` floats); long runs belong to
    :func:`~ideomotor_ctrl.simulate.simulate`, which stores no controller state.

    Threads.  The update function runs the controller's small products; BLAS threads only
    slow them down: run ``input_output_response`` inside
    :func:`ideomotor_ctrl.single_blas_thread` (``simulate`` pins one thread by itself).

    Examples
    --------
    >>> import numpy as np
    >>> import ideomotor_ctrl as ic
    >>> ctrl = ic.IDRNN(seed=0, warmup=10)
    >>> sys = ctrl.to_iosystem(name="idrnn")
    >>> sys.input_labels, sys.output_labels, sys.nstates
    (['y[0]', 'r[0]'], ['u[0]'], 20719)
    >>> x1 = sys.dynamics(0, sys.x0, [0.1, 0.5])     # runs ctrl's own step on a copy
    >>> bool(np.array_equal(x1, sys.x0)), ctrl.tick  # ctrl itself is unchanged
    (False, 0)
    """
    import control

    check_form(form)
    _check_name(name)
    dt = check_timebase("dt", dt)
    exact = check_bool("exact", exact)
    if params is not None and not isinstance(params, dict):
        raise TypeError(f"params={params!r} must be a dict of parameter values or None, not "
                        f"{type(params).__name__}")
    n_y, n_ref, n_u = signal_counts(ctrl)
    if scaling is not None:
        _check_scaling(scaling, n_y, n_u)
    if form == "frozen":
        if not hasattr(ctrl, "frozen"):
            raise ValueError(f"controller {type(ctrl).__name__} has no frozen() form: use "
                             "form='learning'")
        scratch = ctrl.frozen()
    else:
        scratch = copy.deepcopy(ctrl)
    state = explicit_state(scratch)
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

    def expect(t, y_shown) -> None:
        # The measurement interconnect will deliver at time ``t``, ``y + 0`` (its connection
        # sum turns a -0.0 into 0.0), in the units split gives.
        memo.measured = t, split(np.concatenate([np.asarray(y_shown, float).reshape(-1) + 0.0,
                                                 np.zeros(n_ref)]))[0]

    def update(t, x, inp, params):
        return memo(x, *split(inp))[1]

    def output(t, x, inp, params):
        if exact:
            y, r = split(inp)
            measured, memo.measured = memo.measured, None
            # only the plant's measurement of this very time (never one of an earlier tick,
            # whatever order python-control evaluates the blocks in)
            u = memo(x, measured[1] if measured is not None and measured[0] == t else y, r)[0]
        else:
            state.copy_from(x)
            u = np.asarray(pure(*split(inp)), dtype=float)
        return u_off + u_sc * u if scaling is not None else u

    sys = control.nlsys(update, output, inputs=in_labels, outputs=out_labels, states=names,
                        dt=dt, name=sysname, params=params or {})
    sys.x0 = state.flat.copy()
    sys.controller = scratch
    sys.preview = int(getattr(ctrl, "preview", 0) or 0)
    sys._expect_measurement = expect if exact else None  # closed_loop's measurement path
    return sys


def _check_scaling(scaling, n_y: int, n_u: int) -> None:
    """A scaling is ``None`` or a :class:`~ideomotor_ctrl.plants.Scaling` (any object with its
    four arrays) whose entries are one per signal, or one for all."""
    sizes = {"y_offset": n_y, "y_scale": n_y, "u_offset": n_u, "u_scale": n_u}
    missing = [a for a in sizes if not hasattr(scaling, a)]
    if missing:
        raise TypeError(f"scaling={scaling!r} ({type(scaling).__name__}) is not a scaling: "
                        "allowed None or an ideomotor_ctrl.plants.Scaling (a plant's "
                        f"plant.scaling; it has no {missing[0]!r})")
    for attr, n in sizes.items():
        size = np.asarray(getattr(scaling, attr)).size
        if size not in (1, n):
            raise ValueError(f"scaling.{attr} has {size} entries: the controller has {n} "
                             f"{'measurements' if attr[0] == 'y' else 'actions'}")


class _StepMemo:
    """``step`` of a private controller copy as a pure function ``(x, y, r) -> (u, x_next)``,
    remembering the last few evaluations (one tick calls it with the same arguments up to four
    times)."""

    def __init__(self, scratch, state, size: int = 4):
        self.scratch, self.state, self.size = scratch, state, size
        self.entries: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
        # the plant's measurement and its time, for the next output
        self.measured: tuple[float, np.ndarray] | None = None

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


def plant_iosystem(plant, name: str | None = None, dt=None,
                   **kwargs) -> control.NonlinearIOSystem:
    """A plant as a discrete-time ``control.NonlinearIOSystem`` without feedthrough.

    Inputs ``u[i]`` (clipped to the plant's limits by its ``update``), outputs ``y[i]``,
    states the plant's, ``dt`` the plant's; the default initial state in the ``x0`` attribute.
    A time-varying plant (``plant.time_varying``) is given python-control's time ``t``.
    Physical units: a controller meets the plant's scaling in
    :func:`~ideomotor_ctrl.iosys.closed_loop`.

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
    _check_name(name)
    if dt is not None:
        dt = check_timebase("dt", dt)
    import control

    if getattr(plant, "time_varying", False):
        def update(t, x, u, params):
            return plant.update(x, u, t=t)

        def output(t, x, u, params):
            return plant.output(x, t=t)
    else:
        def update(t, x, u, params):
            return plant.update(x, u)

        def output(t, x, u, params):
            return plant.output(x)

    sys = control.nlsys(update, output, inputs=plant.input_names, outputs=plant.output_names,
                        states=plant.state_names, dt=plant.dt if dt is None else dt,
                        name=name or plant.name, **kwargs)
    sys.x0 = np.array(plant.x0, dtype=float)
    return sys


def time_response(result) -> control.TimeResponseData:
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

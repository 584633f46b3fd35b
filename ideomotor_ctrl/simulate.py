"""The lean closed loop: plant and controller, tick by tick, without storing controller states.

``simulate`` knows the two protocols (:mod:`~ideomotor_ctrl.plants.base`,
:mod:`~ideomotor_ctrl.controllers.base`), never a concrete class.  At tick ``k``: the plant
shows ``y[k]``; a non-finite or too large measurement ends the run with that status; the
controller reads the normalised ``y[k]`` and ``r[k + preview]`` and answers ``u[k]``
(normalised), which is scaled to physical units, clipped to the plant's limits, recorded and
applied.  Results are in physical units.  A time-varying plant (``plant.time_varying``) is given
the time ``t = k dt`` of each tick, as ``control.input_output_response`` gives it.

Faults end the run and keep the data of the ticks before: a non-finite action, or a non-finite
controller state (its ``state.flat``, checked every ``state_check_every`` ticks and at the end),
is ``"controller-fault"`` with the tick and the first non-finite quantity; a plant that raises
is ``"plant-error"``, a controller that raises ``"controller-error"``, both with the tick and
the message; a :class:`~ideomotor_ctrl.controllers.base.ControllerFault` carrying a ``status``
(such as ``"solver-failed"``) ends the run with that status.  Before anything is allocated the
controller's declared signal counts (``n_y``, ``n_u``) are checked against the plant's, and a run
whose arrays could not fit in memory is refused.

BLAS threads.  The products of a tick are small (100 x 100 for the default IDRNN), and BLAS
threads only contend on them: ``simulate`` runs with one BLAS thread (``threadpoolctl``) unless
told otherwise (``blas_threads``), and :func:`single_blas_thread` does the same for any block of
code, such as a ``control.input_output_response`` of a learning controller.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> run = ic.simulate(ic.plants.make("rnn-converging", seed=1), ic.IDRNN(seed=0),
...                   ic.targets.sine(period=100), steps=200)
>>> run.y.shape, run.status
((200, 1), 'finished')
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from . import metrics
from .controllers.base import ControllerFault
from .protocols import check_recorded, check_reference_channels
from .targets import as_array
from .validation import all_finite, check_fits_in_memory, check_int, check_plant, check_real

STATUSES = ("finished", "diverged", "invalid-measurement", "controller-fault", "plant-error",
            "controller-error", "solver-failed")
STATE_CHECK_EVERY = 100
"""Ticks between two checks of the controller's whole state for non-finite values."""


@dataclass
class SimulationResult:
    """What a run recorded and how it ended.

    Attributes
    ----------
    y, u, r : ndarray, shape (ticks, n)
        Measurements, applied actions and the reference at each tick run, physical units; a
        reference may cover only the first outputs (the metrics compare those).
    x : ndarray or None
        Plant states (``record_states=True``).
    signals : dict of str to ndarray
        Recorded internal signals of the controller.
    status : str
        One of :data:`STATUSES` (``"finished"``, ``"diverged"``, ``"invalid-measurement"``,
        ``"controller-fault"``, ``"plant-error"``, ``"controller-error"``, or a status of the
        controller's own fault such as ``"solver-failed"``).
    end_tick : int
        Ticks run; for a run that did not finish, the tick at which it ended.
    message : str
        What ended the run.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("rnn-converging", seed=0)
    >>> run = ic.simulate(plant, ic.IDRNN.for_plant(plant, seed=0), ic.targets.sine(), 300)
    >>> run.status, run.end_tick, run.y.shape, run.finished
    ('finished', 300, (300, 1), True)
    """

    y: np.ndarray
    u: np.ndarray
    r: np.ndarray
    x: np.ndarray | None = None
    signals: dict[str, np.ndarray] = field(default_factory=dict)
    status: str = "finished"
    end_tick: int = 0
    message: str = ""
    steps: int = 0
    dt: float | bool = True
    plant: str = ""
    controller: str = ""

    @property
    def finished(self) -> bool:
        """True when the run completed every requested tick."""
        return self.status == "finished"

    # --- metrics ----------------------------------------------------------------------------
    @property
    def tracked(self) -> np.ndarray:
        """The measurements the reference is for: the first ``r.shape[1]`` outputs."""
        return self.y[:, : self.r.shape[1]]

    def mae(self, *, last: int | None = None, start: int = 0, delay: int = 0) -> float:
        """Mean absolute error ``|r[k] - y[k + delay]|`` (``inf`` if the run did not finish)."""
        if not self.finished:
            return float("inf")
        return metrics.mae(self.tracked, self.r, last=last, start=start, delay=delay)

    def sliding_l1(self, *, window: int = 900, delay: int = 0) -> np.ndarray:
        """The paper's sliding index over the ticks run (:func:`metrics.sliding_l1`)."""
        return metrics.sliding_l1(self.tracked, self.r, window=window, delay=delay)

    def worst_window(self, *, window: int = 100, start: int = 0, delay: int = 0) -> float:
        """The largest ``window``-tick mean error from ``start`` on (:func:`metrics.worst_window`;
        ``inf`` if the run did not finish)."""
        if not self.finished:
            return float("inf")
        return metrics.worst_window(self.tracked, self.r, window=window, start=start,
                                    delay=delay)

    def metrics(self, *, last: int = 100) -> dict[str, float]:
        """The standard metrics: MAE over the last ``last`` ticks (the whole of a shorter run),
        IAE, ISE, control effort."""
        ok = self.finished
        inf = float("inf")
        out = {
            "mae_last": self.mae(last=min(last, len(self.r))) if len(self.r) else inf,
            "iae": metrics.iae(self.tracked, self.r) if ok else inf,
            "ise": metrics.ise(self.tracked, self.r) if ok else inf,
        }
        effort = metrics.control_effort(self.u) if len(self.u) else {}
        out |= {f"u_{k}": v for k, v in effort.items()}
        return out

    # --- conversions ------------------------------------------------------------------------
    def to_pandas(self):
        """A ``pandas.DataFrame`` indexed by tick, one column per signal."""
        import pandas as pd

        cols = {}
        for name, arr in [("y", self.y), ("u", self.u), ("r", self.r)] + list(
                self.signals.items()):
            arr = np.asarray(arr).reshape(len(arr), -1)
            for j in range(arr.shape[1]):
                cols[f"{name}[{j}]"] = arr[:, j]
        return pd.DataFrame(cols, index=pd.RangeIndex(len(self.y), name="tick"))

    def to_time_response(self):
        """The run as python-control's ``TimeResponseData`` (inputs ``r``, outputs ``y``, ``u``)."""
        from .iosys import time_response

        return time_response(self)

    def plot(self, ax=None, **kwargs):
        """Plot y, r and u (see :func:`ideomotor_ctrl.plotting.plot_run`)."""
        from .plotting import plot_run

        return plot_run(self, ax=ax, **kwargs)


_POOLS: list = [None, -1]  # threadpoolctl's controller and the module count it was made at


def _threadpools():
    """threadpoolctl's view of the loaded BLAS libraries, made again when modules were loaded."""
    from threadpoolctl import ThreadpoolController

    if _POOLS[0] is None or _POOLS[1] != len(sys.modules):
        _POOLS[:] = [ThreadpoolController(), len(sys.modules)]
    return _POOLS[0]


@contextmanager
def blas_threads(threads: int | None = 1) -> Iterator[None]:
    """Limit BLAS to ``threads`` threads inside the ``with`` block (``None``: leave as is).

    Examples
    --------
    >>> from threadpoolctl import threadpool_info
    >>> with blas_threads(1):
    ...     {pool["num_threads"] for pool in threadpool_info() if pool["user_api"] == "blas"}
    {1}
    """
    if threads is None:
        yield
        return
    threads = check_int("blas_threads", threads, low=1)
    with _threadpools().limit(limits=threads, user_api="blas"):
        yield


_blas = blas_threads  # simulate's keyword of that name hides the context manager


def single_blas_thread():
    """One BLAS thread inside the ``with`` block: what :func:`simulate` does for its run.

    For ``control.input_output_response`` of a closed loop with a learning controller, whose
    small products BLAS threads only slow down.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> with ic.single_blas_thread():
    ...     run = ic.simulate(ic.plants.make("linear-oscillator"), ic.PID(), 0.5, 10)
    """
    return blas_threads(1)


def simulate(plant, controller, reference, steps: int, *, x0=None, record: Iterable[str] = (),
             record_states: bool = False, scaled: bool = True, divergence: float = 1e6,
             blas_threads: int | None = 1,
             state_check_every: int = STATE_CHECK_EVERY) -> SimulationResult:
    """Run ``controller`` on ``plant`` for ``steps`` ticks following ``reference``.

    Parameters
    ----------
    plant : Plant
        Discrete-time plant without feedthrough (:mod:`ideomotor_ctrl.plants`).
    controller : Controller
        Anything with ``step(y, r) -> u``; its ``preview`` attribute (ticks) is honoured.
    reference : Target, callable, scalar or array
        The reference in physical units (:func:`ideomotor_ctrl.targets.as_array`); an array
        needs ``steps + preview`` rows.
    steps : int
        Ticks to run.
    x0 : array_like, optional
        Initial plant state (default ``plant.x0``).
    record : iterable of str
        Names of controller signals to record (``controller.signals()``), or ``("all",)``.
    record_states : bool
        Also record the plant's state.
    scaled : bool
        Give the controller normalised signals (the plant's scaling); else physical ones.
    divergence : float
        A measurement larger than this in magnitude ends the run as ``"diverged"``.
    blas_threads : int or None
        BLAS threads during the run (default 1, ``>= 1``); ``None`` leaves them as they are.
    state_check_every : int
        Ticks between checks of the controller's ``state.flat`` for non-finite values (default
        100, ``>= 1``; also checked after the last tick).

    Returns
    -------
    SimulationResult

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("first-order-lag")  # sample time 0.1 s
    >>> pid = ic.PID(kp=1.0, ki=0.5, dt=plant.dt, u_min=-10.0, u_max=10.0)
    >>> run = ic.simulate(plant, pid, ic.targets.constant(1.0), 600)
    >>> run.status, round(float(run.y[-1, 0]), 3)
    ('finished', 1.0)
    """
    check_plant("plant", plant)
    steps = _check_steps(steps)
    divergence = check_real("divergence", divergence, low=0.0, low_open=True)
    if blas_threads is not None:
        blas_threads = check_int("blas_threads", blas_threads, low=1)
    every = check_int("state_check_every", state_check_every, low=1)
    if isinstance(record, str):
        raise TypeError(f"record={record!r} must be an iterable of signal names, not a string "
                        f"(write record=[{record!r}])")
    wanted = tuple(record)
    bad = [w for w in wanted if not isinstance(w, str)]
    if bad:
        raise TypeError(f"record={list(wanted)!r} must hold signal names (str): got {bad!r}")
    if "all" in wanted and len(wanted) > 1:
        raise ValueError(f"record={list(wanted)!r}: give ('all',) alone or signal names")
    if not callable(getattr(controller, "step", None)):
        raise TypeError(f"controller={controller!r} has no step(y, r): give a controller of "
                        "the package (ideomotor_ctrl.IDRNN(...), "
                        "ideomotor_ctrl.controllers.make(name, plant=plant)) or any object with "
                        "step(y, r) -> u")
    if wanted and not callable(getattr(controller, "signals", None)):
        raise ValueError(f"record={list(wanted)!r}: {type(controller).__name__} records no "
                         "signals (it has no signals())")
    preview = _check_preview(getattr(controller, "preview", 0))
    _check_signal_counts(plant, controller)
    _check_memory(plant, steps, preview, record_states, len(wanted))
    with _blas(blas_threads):
        return _run(plant, controller, reference, steps, x0, wanted, record_states,
                    scaled, divergence, every, preview)


def _check_steps(steps) -> int:
    if isinstance(steps, bool) or not isinstance(steps, int | np.integer | float | np.floating):
        raise TypeError(f"steps={steps!r} must be a non-negative integer, not "
                        f"{type(steps).__name__}")
    if not np.isfinite(steps) or steps < 0 or int(steps) != steps:
        raise ValueError(f"steps={steps!r} must be a non-negative integer")
    return int(steps)


def _check_preview(preview) -> int:
    preview = preview or 0
    if isinstance(preview, bool) or int(preview) != preview or preview < 0:
        raise ValueError(f"the controller's preview={preview!r} must be a non-negative integer")
    return int(preview)


def _check_signal_counts(plant, controller) -> None:
    """The controller's declared ``n_y`` and ``n_u`` (where it declares them) must be the
    plant's."""
    for attr, what in (("n_y", "outputs"), ("n_u", "inputs")):
        declared = getattr(controller, attr, None)
        if declared is None or isinstance(declared, property):
            continue
        have = int(getattr(plant, attr))
        if int(declared) != have:
            raise ValueError(f"{type(controller).__name__} has {attr}={int(declared)} but plant "
                             f"{plant.name!r} has {have} {what}: make the controller with "
                             f"{attr}={have} (or for_plant(plant) where it has one)")


def _check_memory(plant, steps, preview, record_states, n_signals) -> None:
    """Refuse a run whose recorded arrays (y, u, r, states, one float per recorded signal at
    the least) exceed the memory available, before anything is allocated."""
    per_tick = 2 * plant.n_y + plant.n_u + (plant.n_x if record_states else 0) + n_signals
    check_fits_in_memory("steps", steps, 8 * (steps + preview) * per_tick,
                         advice="run fewer steps")


def _state_fault(controller) -> str | None:
    """The first non-finite part of the controller's state, or None (all finite or no state)."""
    state = getattr(controller, "state", None)
    flat = getattr(state, "flat", None)
    if not isinstance(flat, np.ndarray) or np.isfinite(flat).all():
        return None
    for name, part in getattr(state, "slices", {}).items():
        values = flat[part]
        if not np.isfinite(values).all():
            return f"{name} = {values[~np.isfinite(values)][0]}"
    return "state"


def _run(plant, controller, reference, steps, x0, wanted, record_states, scaled, divergence,
         every, preview):
    R = as_array(reference, steps + preview)
    n_r = R.shape[1]
    check_reference_channels(plant, controller, n_r)
    scaling = plant.scaling
    if scaled:
        Rn = (R - scaling.y_offset[:n_r]) / scaling.y_scale[:n_r]
    else:
        Rn = R
    x = np.array(plant.x0 if x0 is None else x0, dtype=float)
    if x.shape != plant.x0.shape:
        raise ValueError(f"x0 has shape {x.shape}: plant {plant.name!r} has {plant.x0.shape}")
    n_u = plant.n_u
    Y = np.empty((steps, plant.n_y))
    U = np.empty((steps, n_u))
    X = np.empty((steps, plant.n_x)) if record_states else None
    sig: dict[str, list] = {}
    clock = getattr(plant, "time_varying", False)
    tick = 1.0 if plant.dt is True else float(plant.dt)
    # Bound once: the loop's own work per tick is a few small-array operations.
    output, update, saturate, step = plant.output, plant.update, plant.saturate, controller.step
    y_off, y_sc, u_off, u_sc = (scaling.y_offset, scaling.y_scale, scaling.u_offset,
                                scaling.u_scale)
    # With the identity scaling ``(y - 0) / 1`` and ``0 + 1 * u`` drop their exact factor.
    unit = scaled and scaling.is_identity
    bound = float(divergence)
    status, message, k = "finished", "", steps
    for k in range(steps):  # noqa: B007 (k is the end tick)
        try:
            y = output(x, t=k * tick) if clock else output(x)
        except Exception as exc:  # noqa: BLE001 - any plant failure ends the run, data kept
            status, message = "plant-error", f"plant output raised {_describe(exc)} at tick {k}"
            break
        if not (_within(y, bound) and all_finite(x)):  # fast tests; the exact ones decide
            fault = _measurement_fault(y, x, k, divergence)
            if fault is not None:
                status, message = fault
                break
        if scaled:
            yn = y - y_off if unit else (y - y_off) / y_sc
        else:
            yn = y
        try:
            un = np.asarray(step(yn, Rn[k + preview]), dtype=float)
        except ControllerFault as exc:  # its own status ("controller-fault" by default)
            status, message = exc.status, str(exc)
            break
        except Exception as exc:  # noqa: BLE001 - any controller failure ends the run, data kept
            status = "controller-error"
            message = f"controller step raised {_describe(exc)} at tick {k}"
            break
        if un.size != n_u or not all_finite(un):
            status, message = "controller-fault", f"controller returned u={un} at tick {k}"
            break
        if (k + 1) % every == 0 or k + 1 == steps:
            fault = _state_fault(controller)
            if fault is not None:
                status = "controller-fault"
                message = f"non-finite controller state {fault} at tick {k}"
                break
        if scaled:
            u = saturate(u_off + un if unit else u_off + u_sc * un)
        else:
            u = saturate(un.ravel())
        Y[k], U[k] = y, u
        if X is not None:
            X[k] = x
        if wanted:
            current = controller.signals()
            if k == 0:
                check_recorded(controller, wanted, current)
            names = current if wanted == ("all",) else wanted
            for name in names:
                sig.setdefault(name, []).append(np.array(current.get(name, np.nan), float))
        try:
            x = update(x, u, t=k * tick) if clock else update(x, u)
        except Exception as exc:  # noqa: BLE001 - any plant failure ends the run, data kept
            status, message = "plant-error", f"plant update raised {_describe(exc)} at tick {k}"
            k += 1  # tick k was recorded
            break
    else:
        k = steps
    n = k
    signals = {name: _to_physical(controller, name, np.array(v), scaling, scaled)
               for name, v in sig.items()}
    return SimulationResult(
        y=Y[:n], u=U[:n], r=R[:n], x=None if X is None else X[:n], signals=signals,
        status=status, end_tick=n, message=message, steps=steps, dt=plant.dt,
        plant=plant.name, controller=type(controller).__name__)


_F64 = np.dtype(float)


def _within(y, bound: float) -> bool:
    """True when ``y`` is a 1-D float array whose entries are all finite and at most
    ``bound`` in magnitude (one Python comparison an entry: NaN fails it); False asks for
    the exact tests of :func:`_measurement_fault`."""
    if type(y) is not np.ndarray or y.dtype is not _F64 or y.ndim != 1:
        return False
    for v in y.tolist():
        if not -bound <= v <= bound:
            return False
    return True


def _measurement_fault(y, x, k: int, divergence: float) -> tuple[str, str] | None:
    """The status and message of measurement ``y`` of state ``x`` at tick ``k``: a
    non-finite one, then one beyond ``divergence``; None when it is neither."""
    if not np.isfinite(y).all() or not np.isfinite(x).all():
        return "invalid-measurement", f"non-finite measurement {y} at tick {k}"
    if np.abs(y).max() > divergence:
        return "diverged", f"|y| = {np.abs(y).max():.3g} > {divergence:g} at tick {k}"
    return None


def _describe(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def _to_physical(controller, name, values, scaling, scaled):
    """Scale a recorded signal back to physical units when the controller says what it is."""
    unit = getattr(controller, "signal_units", {}).get(name)
    if not scaled or unit is None:
        return values
    values = values.reshape(len(values), -1)
    if unit == "y":
        m = values.shape[1]
        return scaling.y_offset[:m] + scaling.y_scale[:m] * values
    if unit == "u":
        return scaling.u_offset + scaling.u_scale * values
    return values

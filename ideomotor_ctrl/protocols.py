"""What the controller and plant protocols let any module read, numpy only.

A controller is anything with ``reset()`` and ``step(y, r) -> u``; a plant is a
:class:`~ideomotor_ctrl.plants.base.Plant` or anything of its shape.  The readers here work on
either by duck typing, so every layer can use them: the python-control adapters
(:mod:`ideomotor_ctrl.iosys`), the controllers and the plants, ``simulate`` and the procedures.

Optional members of a controller that the readers honour:

``n_y``, ``n_u``
    Signal counts (measured outputs, actions).
``n_ref`` or ``controlled``
    Reference channels: ``n_ref``, else ``len(controlled)`` (the IDRNN follows the reference on
    its ``controlled`` outputs; its ``n_r`` is the reservoir size), else ``n_y``.
``state`` (a :class:`~ideomotor_ctrl.state.StateVector`), ``frozen()``
    Explicit state and a learning-off copy.

Examples
--------
>>> import ideomotor_ctrl as ic
>>> signal_counts(ic.PID()), declared_dead_time(ic.plants.make("rnn-delayed"))
((1, 1, 1), 50)
"""

from __future__ import annotations

import math
from typing import Protocol, runtime_checkable

import numpy as np

FORMS = ("learning", "frozen")
"""The two forms of a controller as a python-control system: learning on, or weights frozen."""


@runtime_checkable
class Controller(Protocol):
    """What ``simulate`` needs of a controller.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> isinstance(ic.PID(), Controller)
    True
    """

    def reset(self) -> None:
        """Return to the initial state (same seed, same run)."""

    def step(self, y: np.ndarray, r: np.ndarray) -> np.ndarray:
        """Read ``y[k]`` and ``r[k]`` (or ``r[k + preview]``), learn, and return ``u[k]``."""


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


#: :func:`measured_dead_time`: an output has moved once its change exceeds this share of its
#: largest change over the window.
MOVED = 1e-6


def step_differences(plant, *, window: int, step: float = 0.1):
    """The open-loop experiment behind :func:`measured_dead_time`, :func:`onset_ratio` and
    :func:`inverse_response`: from the plant's ``x0`` (its default initial state, a steady
    state for the package's plants), with the normalised action held at the low end, the
    middle and the high end of its range, ``y(u + step e_j) - y(u)`` over ``window + 1`` ticks
    for each action ``j``.

    Yields, per level whose open-loop runs succeed (a level where the plant raises is
    skipped), a list of ``n_u`` arrays of shape ``(window + 1, n_y)``; row 0 is ``x0``'s
    output, so an action first shows in row 1.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> levels = list(step_differences(ic.plants.make("first-order-lag"), window=2))
    >>> len(levels), levels[0][0].shape, float(levels[0][0][0, 0])
    (3, (3, 1), 0.0)
    """
    lo, hi = normalised_limits(plant)
    lo, hi = np.where(np.isfinite(lo), lo, -1.0), np.where(np.isfinite(hi), hi, 1.0)
    sc = plant.scaling
    for level in (0.0, 0.5, 1.0):
        base_u = lo + level * (hi - lo - step)
        try:
            with np.errstate(all="ignore"):
                base = plant.free_response(window + 1, u=sc.physical_u(base_u))[1]
                moves = []
                for j in range(plant.n_u):
                    u = base_u.copy()
                    u[j] += step
                    moves.append(plant.free_response(window + 1, u=sc.physical_u(u))[1]
                                 - base)
        except Exception:  # noqa: BLE001 - a plant that fails open loop shows nothing here
            continue
        yield moves


def measured_dead_time(plant, *, window: int = 200, step: float = 0.1,
                       differences: list | None = None) -> int:
    """The longest dead time ``plant`` shows open loop over its action range
    (:func:`step_differences`): the ticks before an output first moves when an action is
    ``step`` higher.  An output has moved once its change exceeds :data:`MOVED` of its largest
    change over ``window`` ticks (round-off is no movement); the quickest action and output
    count (a plant with one output that moves at once shows none), and a response that never
    shows gives 0.  ``differences``: :func:`step_differences` of this ``window`` and ``step``,
    when the caller has them.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> [measured_dead_time(ic.plants.make(name)) for name in ("first-order-lag", "heating-tank")]
    [0, 12]
    """
    longest = 0
    if differences is None:
        differences = list(step_differences(plant, window=window, step=step))
    for moves in differences:
        first = np.full((plant.n_y, plant.n_u), window + 1)  # ticks to the first move
        for j, d in enumerate(np.abs(m) for m in moves):
            for i in range(plant.n_y):
                size = np.nanmax(d[:, i], initial=0.0)
                moved = d[:, i] > MOVED * size  # round-off is no movement
                if size > 0 and moved.any():
                    first[i, j] = int(np.argmax(moved))
        quickest = int(first.min())
        if quickest <= window:
            longest = max(longest, quickest - 1)
    return longest


def onset_ratio(plant, *, horizon: int = 10, step: float = 0.1,
                differences: list | None = None) -> float:
    """How much of its early response ``plant`` shows in the first tick: the change of the
    output one tick after an action is ``step`` higher, over its largest change in the first
    ``horizon`` ticks (:func:`step_differences`).

    The quickest action, output and level of the action range count (a network whose neurons
    saturate at one end of the range still answers at once elsewhere).  For a continuous plant
    sampled finely the step response's samples grow as ``k^r``, ``r`` the relative degree, so
    the ratio is near ``1 / horizon`` or above for ``r = 1`` and near ``1 / horizon^2`` for
    ``r = 2``; a dead time gives 0 and a plant that never moves in ``horizon`` ticks ``nan``.
    ``differences``: :func:`step_differences` of this ``step`` over ``horizon`` ticks or more,
    when the caller has them (a longer run skips a level where the plant raises after
    ``horizon`` ticks).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> [round(onset_ratio(ic.plants.make(name)), 3) for name in ("first-order-lag",
    ...                                                            "second-order")]
    [0.109, 0.012]
    """
    quickest = []
    if differences is None:
        differences = list(step_differences(plant, window=horizon, step=step))
    for moves in differences:
        with np.errstate(all="ignore"):
            ratios = np.concatenate([np.abs(d[1]) / np.max(np.abs(d[1:horizon + 1]), axis=0)
                                     for d in moves])
        ratios = ratios[np.isfinite(ratios)]
        if ratios.size:
            quickest.append(float(ratios.max()))
    return max(quickest, default=math.nan)


#: :func:`inverse_response`: the least wrong-way excursion, as a share of the settled change,
#: that counts (a non-minimum-phase zero's undershoot; round-off and the brief wrong-way
#: wiggles of the paper's random networks stay below).
UNDERSHOOT = 0.1


def inverse_response(plant, *, window: int = 200, step: float = 0.1,
                     differences: list | None = None) -> int:
    """The ticks before ``plant``'s step response (:func:`step_differences`) takes the sign it
    settles at, where it first goes the wrong way by more than :data:`UNDERSHOOT` of its
    settled change (the undershoot of a non-minimum-phase zero), else 0.

    Settled: the mean of the last 20 ticks, varying by at most 1 % of itself over them and at
    least 0.9 of the largest change.  The least over the levels of the action range and the
    action-output pairs counts (a plant that answers the right way somewhere shows none).
    ``differences``: :func:`step_differences` of this ``window`` and ``step``, when the caller
    has them.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> [inverse_response(ic.plants.make(name)) for name in ("non-minimum-phase",
    ...                                                      "first-order-lag")]
    [13, 0]
    """
    least = None
    if differences is None:
        differences = list(step_differences(plant, window=window, step=step))
    for moves in differences:
        for d in moves:
            for y in d.T:
                turn = _turning_tick(y)
                least = turn if least is None else min(least, turn)
    return least or 0


#: :func:`apparent_lag`: the share of the change at the window's end that the response has
#: reached at the end of the lag (the 63 % point of a first-order lag, ``1 - 1/e``).
LAG_POINT = 1.0 - math.exp(-1.0)


def apparent_lag(plant, *, dead_time: int, window: int = 200, step: float = 0.1,
                 differences: list | None = None) -> int:
    """The lag ``T`` of ``plant``'s step response beyond its ``dead_time`` (ticks): the first
    tick at which the response reaches :data:`LAG_POINT` of its change at the end of
    ``window``, less ``dead_time`` (the apparent time constant of a first-order-plus-dead-time
    fit by the 63 % point, Astrom and Hagglund 2006, section 2.7).

    The quickest level of the action range and action-output pair counts, as in
    :func:`onset_ratio`; a response that does not change gives ``window``.  With ``T >
    dead_time`` the plant's normalised dead time ``dead_time / (dead_time + T)`` is below 0.5:
    lag-dominated.  ``differences``: :func:`step_differences` of this ``window`` and ``step``,
    when the caller has them.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> apparent_lag(ic.plants.make("fopdt"), dead_time=10)  # 5 s behind 1 s, ticks of 0.1 s
    49
    """
    quickest = window
    if differences is None:
        differences = list(step_differences(plant, window=window, step=step))
    for moves in differences:
        for d in moves:
            for y in np.abs(d).T:
                final = y[-1]
                if not (np.isfinite(y).all() and final > 0.0):
                    continue
                reached = int(np.argmax(y >= LAG_POINT * final))
                quickest = min(quickest, max(reached - dead_time, 0))
    return quickest


#: :func:`unstable_zero`: a step response is a linear system's where a recursion of order at
#: most :data:`ZERO_ORDER` reproduces its differences to this share of their size (round-off;
#: the small-step responses of the nonlinear plants, the random networks and the tank, stay
#: above 1e-9).
EXACT_FIT = 1e-9
#: :func:`unstable_zero`: the highest order of the recursion tried.
ZERO_ORDER = 6


def unstable_zero(plant, *, window: int = 200, step: float = 0.1,
                  differences: list | None = None) -> float:
    """The largest zero outside the unit circle of a single-input single-output ``plant``'s
    step response (:func:`step_differences`) where that response is a linear system's, else 0.

    At each level the impulse response ``g`` (the step response's differences) is fitted by
    the lowest order ``n`` whose recursion ``g[k] = a_1 g[k-1] + ... + a_n g[k-n]`` holds past
    ``k = n`` to :data:`EXACT_FIT`; the numerator ``b_1 z^(n-1) + ... + b_n`` follows from the
    first ``n`` terms, and its roots are the zeros.  Outside the unit circle, a one-step inverse
    grows ``|z|`` times a tick.  A zero counts when its mode grows e-fold within ``window``
    ticks (``|z| > exp(1 / window)``); the least over the levels counts, and a level with no
    exact fit, or a plant of more inputs or outputs, gives 0.  ``differences``:
    :func:`step_differences` of this ``window`` and ``step``, when the caller has them.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> [round(unstable_zero(ic.plants.make(name)), 3) for name in ("linear-oscillator",
    ...                                                             "first-order-lag")]
    [1.045, 0.0]
    """
    if plant.n_u != 1 or plant.n_y != 1:
        return 0.0
    if differences is None:
        differences = list(step_differences(plant, window=window, step=step))
    least = min((_largest_zero(np.diff(moves[0][:, 0])) for moves in differences), default=0.0)
    return least if least > math.exp(1.0 / window) else 0.0


def _largest_zero(g: np.ndarray) -> float:
    """:func:`unstable_zero` of one impulse response ``g`` (``g[0]``: the first tick's)."""
    size = np.abs(g).max(initial=0.0)
    if not (np.isfinite(g).all() and size > 0.0):
        return 0.0
    g = g / size
    for n in range(1, ZERO_ORDER + 1):
        past = np.lib.stride_tricks.sliding_window_view(g[:-1], n)[:, ::-1]  # g[k-1] .. g[k-n]
        a = np.linalg.lstsq(past, g[n:], rcond=None)[0]
        if np.linalg.norm(past @ a - g[n:]) <= EXACT_FIT * np.linalg.norm(g[n:]):
            b = g[:n] - np.convolve(np.r_[0.0, a], g[:n])[:n]  # b_k = g_k - sum_i a_i g_(k-i)
            return float(np.abs(np.roots(b)).max(initial=0.0)) if np.any(b) else 0.0
    return 0.0


def _turning_tick(d: np.ndarray) -> int:
    """:func:`inverse_response` of one signed response ``d`` (0 where it does not count)."""
    if not np.isfinite(d).all():
        return 0
    final = d[-20:].mean()
    if not (abs(final) >= 0.9 * np.abs(d).max() and np.ptp(d[-20:]) <= 0.01 * abs(final)):
        return 0
    signed = d * np.sign(final)  # > 0: the settled way
    moved = np.flatnonzero(signed)
    if not moved.size or signed[moved[0]] > 0:  # it starts the settled way
        return 0
    turn = int(np.argmax(signed > 0))
    return turn if -signed[:turn].min() > UNDERSHOOT * abs(final) else 0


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


def check_recorded(controller, wanted: tuple[str, ...], current: dict) -> None:
    """Raise a ``ValueError`` when a name of ``wanted`` (a run's ``record``, ``"all"`` apart)
    is not a signal of ``current``, the controller's ``signals()`` of its first tick.

    Examples
    --------
    >>> check_recorded(object(), ("u",), {"u": 0.0, "v": 1.0})
    >>> check_recorded(object(), ("w",), {"u": 0.0})
    Traceback (most recent call last):
    ...
    ValueError: record=['w']: ['w'] is not a signal of object: choose from ['u'] or ('all',)
    """
    unknown = [name for name in wanted if name != "all" and name not in current]
    if unknown:
        raise ValueError(f"record={list(wanted)!r}: {unknown!r} "
                         f"{'is not a signal' if len(unknown) == 1 else 'are not signals'} of "
                         f"{type(controller).__name__}: choose from {sorted(current)} or "
                         "('all',)")


def check_reference_channels(plant, controller, n_r: int) -> None:
    """Raise a ``ValueError`` unless a reference of ``n_r`` channels has one per output the
    controller tracks (where it declares its signal counts, :func:`signal_counts`), and at
    least one, at most one per output of ``plant``.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> tanks = ic.plants.make("quadruple-tank-min-phase")
    >>> check_reference_channels(tanks, ic.IDRNN(n_y=2, n_u=2, n_r=5), 2)
    >>> check_reference_channels(tanks, ic.IDRNN(n_y=2, n_u=2, n_r=5), 1)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: reference has 1 channel(s) but IDRNN tracks 2 output(s) of plant ...
    """
    if 1 <= n_r <= plant.n_y:
        if not all(isinstance(getattr(controller, a, None), int | np.integer)
                   for a in ("n_y", "n_u")):
            return
        wanted = signal_counts(controller)[1]
        if n_r == wanted:
            return
        raise ValueError(f"reference has {n_r} channel(s) but {type(controller).__name__} "
                         f"tracks {wanted} output(s) of plant {plant.name!r}: give {wanted} "
                         "channels (one per tracked output), or a controller that tracks "
                         f"{n_r} (the IDRNN: controlled=[...])")
    raise ValueError(f"reference has {n_r} channel(s) but plant {plant.name!r} has "
                     f"{plant.n_y} output(s): give 1 to {plant.n_y}, one per output tracked")


def check_form(form: str) -> str:
    """``form`` if it is one of :data:`FORMS`, else a ``ValueError`` naming it.

    Examples
    --------
    >>> check_form("frozen")
    'frozen'
    """
    if form not in FORMS:
        raise ValueError(f"form={form!r} is not allowed: choose one of {list(FORMS)}")
    return form


def explicit_state(ctrl):
    """The controller's explicit ``state`` (a :class:`~ideomotor_ctrl.state.StateVector`), or a
    ``ValueError`` saying that the python-control adapter needs one.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> explicit_state(ic.PID()).flat.size
    5
    """
    state = getattr(ctrl, "state", None)
    if state is None or not hasattr(state, "flat"):
        raise ValueError(f"controller {type(ctrl).__name__} has no explicit `state` (a "
                         "StateVector): the python-control adapter keeps the controller's "
                         "whole state in the system's state vector and needs it")
    return state


def state_floats(ctrl, form: str = "learning") -> int:
    """Floats stored per tick by ``input_output_response`` for the controller's state.

    The learning form's state holds every learned weight and RLS matrix: for the IDRNN
    ``2 n_r^2 + (n_y + n_u + 1) n_r + n_y + n_u + 1`` floats (Algorithm 2), plus
    ``n_r^2 + (q + delay + 1) n_r`` for Algorithm 3 (``P_f``, ``W_fr`` and the ``delay + 1``
    reservoir states it learns from) and ``(2 n_r + n_y + q + delay + 1) n_y`` more for its
    future read-out of the perception (the default at short horizons: ``P_f`` on ``[v_r;
    v_p]``, ``W_fp`` and the ``delay + 1`` perceptions), ``4 n_u`` for a widening action range
    (``u_start``, ``widen_after``), ``(2 n_r + n_y + n_u) n_y`` for the fully connected network (the
    default: ``P_a`` on ``[v_r; v_p]`` and ``W_ap``) and ``(2 n_r + 2 n_y + q + n_u + 1) q``
    more for its goal read-out (Algorithm 2's default: ``P_a`` on ``[v_r; v_p; r]``, ``W_ag``
    and the goal kept); beyond a horizon of 10 the default's ``future_moves`` adds the actions'
    changes over the horizon and a constant to ``P_f``'s observation, with ``W_fu``, the
    output's offset, the plan's ``W_ug`` and ``P_g`` and the rings of actions and references.
    The frozen form stores the activity only.

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> ctrl = ic.IDRNN(seed=0)          # n_r = 100: about 160 kB a tick in python-control
    >>> state_floats(ctrl), state_floats(ctrl) * 8 / 1e3, state_floats(ctrl, "frozen")
    (20719, 165.752, 102)
    >>> state_floats(ic.IDRNN(seed=0, delay=20)) * 8 / 1e3  # future_moves: P_f is 141-square
    342.16
    >>> state_floats(ic.IDRNN(seed=0, delay=5)) * 8 / 1e3  # reading the perception too
    251.384
    """
    check_form(form)
    target = ctrl.frozen() if form == "frozen" else ctrl
    return int(explicit_state(target).flat.size)

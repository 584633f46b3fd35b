"""Tuning the PID: a relay-feedback experiment on the plant (model-free), or an optimisation on a
simulated copy of it (model-based).  Both return the gains with a record of how they were found,
and both run with one BLAS thread (:func:`~ideomotor_ctrl.simulate.single_blas_thread`).

Relay autotuning (Astrom and Hagglund, Automatica 20(5), 1984; *Advanced PID Control*, 2006,
section 6.3): the loop is closed with a relay ``u = u0 + s d sign(r0 - y)`` (hysteresis ``eps``);
most plants then settle into a limit cycle at the frequency where the loop's phase is -180 deg.
From the oscillation's period ``Tu`` and output amplitude ``a`` (half the peak-to-peak), the
describing function gives the ultimate gain ``Ku = 4 d / (pi sqrt(a^2 - eps^2))``.  The relay's
bias ``u0`` is re-centred after every period to the mean action of that period, so the cycle
becomes symmetric around ``r0`` (the bias adjustment Astrom-Hagglund describe for plants whose
operating point is not known); while the relay has not switched for ``patience`` ticks (the
output cannot reach ``r0`` with the current bias), the bias moves by ``d`` toward the side that
brings it there.  The loop's sign ``s`` (``direction``) is found first by a
two-sided step test on the plant (the sign of ``y(u0 + d) - y(u0 - d)`` summed over the test);
if the relay gives no cycle with it, the opposite sign is tried, and the record says so.

Rules from ``(Ku, Tu)`` (parallel gains ``ki = kp / Ti``, ``kd = kp Td``):

========================  ============  ============  ============
rule                      kp            Ti            Td
========================  ============  ============  ============
``"ziegler-nichols"``     0.6 Ku        Tu / 2        Tu / 8
``"tyreus-luyben"``       Ku / 2.2      2.2 Tu        Tu / 6.3
========================  ============  ============  ============

Tyreus-Luyben (1992) is the conservative one (less overshoot, slower).  When the relay gives no
cycle (a plant whose phase never reaches -180 deg, or one that runs away), no rule applies; the
fallback is a pure integral controller with a gain from the step test
(``ki = 0.1 / |gain| / settle``, documented in the record as ``"fallback"``) so that every plant
of the registry gets a PID, and the record's ``"cycle"`` is False.

Operating point.  The relay starts at the action ``u0 = 0`` and the set point ``r0 = 0``, the
centre of the normalised range, when 0 lies within the plant's normalised input limits (the
paper's plants, and any plant whose :class:`~ideomotor_ctrl.plants.Scaling` centres its input
range).  A plant whose input range excludes 0 speaks physical units: the relay then starts at
the centre of the input range, and ``r0`` defaults to the output the plant settles to there
(the mean of the last quarter of an open-loop run of ``min(ticks // 4, 200)`` ticks).  Where
the output never crosses ``r0`` (a set point out of the plant's reach) the fallback is taken
with a ``UserWarning`` that says so.
The gains are in seconds (``plant.dt``; 1 for a plant in ticks), and :meth:`TuningResult.pid`
builds the PID with that sample time.

Model-based tuning minimises ``mean |r - y| + effort * mean (du)^2`` (normalised units; IAE per
tick plus a control-effort term) over ``log kp, log ki, log kd`` with Nelder-Mead
(``scipy.optimize.minimize``), on a deep copy of the plant, starting from the relay tuning.
"""

from __future__ import annotations

import copy
import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..controllers.pid import PID
from ..simulate import simulate, single_blas_thread
from ..validation import check_choice, check_int, check_real

RULES = {
    "ziegler-nichols": (0.6, 0.5, 0.125),
    "tyreus-luyben": (1 / 2.2, 2.2, 1 / 6.3),
}


@dataclass
class TuningResult:
    """Gains found by a tuning procedure, and how.

    Attributes
    ----------
    kp, ki, kd : float
        Parallel gains (``>= 0``).
    direction : int
        Loop sign for :class:`PID`.
    u0 : float
        Operating-point action (normalised) used as the PID's bias.
    u_min, u_max : float
        Normalised output limits of the plant.
    method : str
        ``"relay:<rule>"``, ``"relay:fallback"`` or ``"optimized"``.
    record : dict
        Everything measured on the way (ultimate gain and period, amplitudes, costs ...).
    dt : float
        Sample time the gains are computed for (the plant's, 1 for a plant in ticks), ``> 0``.

    Examples
    --------
    >>> TuningResult(kp=1.0, ki=0.1, kd=0.0, direction=1, u0=0.0, u_min=-1.0, u_max=1.0,
    ...              method="manual", dt=2.0).pid().dt
    2.0
    """

    kp: float
    ki: float
    kd: float
    direction: int
    u0: float
    u_min: float
    u_max: float
    method: str
    record: dict = field(default_factory=dict)
    dt: float = 1.0

    def pid(self, **overrides) -> PID:
        """The tuned :class:`PID`, with the sample time of the tuning (keyword arguments
        override its parameters)."""
        params = dict(kp=self.kp, ki=self.ki, kd=self.kd, direction=self.direction,
                      u0=self.u0, u_min=self.u_min, u_max=self.u_max, dt=self.dt)
        params.update(overrides)
        return PID(**params)

    def summary(self) -> str:
        """One line to print beside results."""
        return (f"{self.method}: kp={self.kp:.4g} ki={self.ki:.4g} kd={self.kd:.4g} "
                f"dir={self.direction:+d}")


def scalar_limits(plant) -> tuple[float, float]:
    """A single-input plant's input limits in the normalised units a controller sees, as floats
    (:func:`~ideomotor_ctrl.protocols.normalised_limits` gives them as arrays).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> scalar_limits(ic.plants.make("linear-oscillator"))
    (-inf, inf)
    """
    s = plant.scaling
    lo = float((plant.u_min[0] - s.u_offset[0]) / s.u_scale[0])
    hi = float((plant.u_max[0] - s.u_offset[0]) / s.u_scale[0])
    return (lo, hi) if lo <= hi else (hi, lo)


def _clock(plant):
    """``(output, update)`` of the plant at tick ``k``: with its time for a time-varying plant."""
    if not getattr(plant, "time_varying", False):
        return (lambda x, k: plant.output(x)), (lambda x, u, k: plant.update(x, u))
    tick = 1.0 if plant.dt is True else float(plant.dt)
    return ((lambda x, k: plant.output(x, t=k * tick)),
            (lambda x, u, k: plant.update(x, u, t=k * tick)))


def _simulate_open(plant, u_seq, x0):
    """Output (normalised) of the plant under a normalised input sequence."""
    s = plant.scaling
    output, update = _clock(plant)
    x = np.array(x0, dtype=float)
    ys = np.empty(len(u_seq))
    for k, un in enumerate(u_seq):
        ys[k] = (output(x, k)[0] - s.y_offset[0]) / s.y_scale[0]
        x = update(x, s.u_offset + s.u_scale * np.array([un]), k)
        if not np.all(np.isfinite(x)) or abs(ys[k]) > 1e6:
            ys[k:] = np.nan
            break
    return ys


def _relay(plant, r0, u0, d, eps, sign, ticks, x0, bias_adjust, patience=200):
    """Run the relay loop; return the normalised y and u sequences, the upward switch ticks and
    the number of switches."""
    s = plant.scaling
    output, update = _clock(plant)
    lo, hi = scalar_limits(plant)
    x = np.array(x0, dtype=float)
    ys, us = np.full(ticks, np.nan), np.full(ticks, np.nan)
    relay, ups, last, switches = 1.0, [], 0, 0
    for k in range(ticks):
        y = (output(x, k)[0] - s.y_offset[0]) / s.y_scale[0]
        if not math.isfinite(y) or abs(y) > 1e6:
            break
        e = r0 - y
        if relay > 0 and e < -eps:
            relay, last, switches = -1.0, k, switches + 1
        elif relay < 0 and e > eps:
            relay, last, switches = 1.0, k, switches + 1
            ups.append(k)  # an upward switch starts a period
            if bias_adjust and len(ups) >= 2:
                u0 = float(np.mean(us[ups[-2]:k]))
        elif bias_adjust and k - last > patience:  # stuck on one side: move the bias that way
            u0, last = min(max(u0 + sign * relay * d, lo), hi), k
        u = min(max(u0 + sign * d * relay, lo), hi)
        ys[k], us[k] = y, u
        x = update(x, s.u_offset + s.u_scale * np.array([u]), k)
    return ys, us, ups, switches


def relay_autotune(plant, *, r0: float | None = None, amplitude: float = 0.2,
                   hysteresis: float = 0.0, ticks: int = 3000, rule: str = "ziegler-nichols",
                   periods: int = 4, patience: int = 200, x0=None) -> TuningResult:
    """Tune a PID by a relay-feedback experiment on ``plant`` (Astrom-Hagglund).

    Parameters
    ----------
    plant : Plant
        Single-input single-output plant; the experiment runs it from ``x0``.
    r0 : float, optional
        Set point of the experiment, normalised.  Default: 0, the centre of the normalised
        range where the paper's references live, for a plant whose normalised input range
        holds 0; else the plant's operating point (see the module).
    amplitude : float
        Relay amplitude ``d`` (normalised action), ``> 0``.
    hysteresis : float
        Relay hysteresis ``eps`` (normalised output), ``>= 0``.
    ticks : int
        Length of the experiment, ``>= 100``.
    rule : {"ziegler-nichols", "tyreus-luyben"}
        Tuning rule.
    periods : int
        Number of final periods averaged for ``Tu`` and ``a``, ``>= 1``.
    patience : int
        Ticks without a switch after which the relay's bias moves, ``>= 1``.
    x0 : array_like, optional
        Initial plant state (default ``plant.x0``).

    Returns
    -------
    TuningResult
        Gains for the plant's sample time (``dt``).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> t = relay_autotune(ic.plants.make("rnn-converging", seed=1))
    >>> t.method, t.record["cycle"]
    ('relay:ziegler-nichols', True)
    """
    if plant.n_u != 1 or plant.n_y != 1:
        raise ValueError(f"relay_autotune needs a single-input single-output plant: "
                         f"{plant.name!r} has n_u={plant.n_u}, n_y={plant.n_y}")
    d = check_real("amplitude", amplitude, low=0.0, low_open=True)
    eps = check_real("hysteresis", hysteresis, low=0.0)
    ticks = check_int("ticks", ticks, low=100)
    check_choice("rule", rule, list(RULES))
    periods = check_int("periods", periods, low=1)
    patience = check_int("patience", patience, low=1)
    x0 = plant.x0 if x0 is None else np.asarray(x0, dtype=float)
    with single_blas_thread():
        return _relay_autotune(plant, r0, d, eps, ticks, rule, periods, patience, x0)


def _operating_point(plant, lo: float, hi: float, settle: int, x0) -> tuple[float, float | None]:
    """The relay's starting action, and the output reached there where 0 is out of range."""
    if lo <= 0.0 <= hi:
        return 0.0, None
    u0 = 0.5 * (lo + hi) if math.isfinite(lo) and math.isfinite(hi) else min(max(0.0, lo), hi)
    ys = _simulate_open(plant, np.full(settle, u0), x0)
    return u0, float(np.mean(ys[-max(settle // 4, 1):]))


def _relay_autotune(plant, r0, d, eps, ticks, rule, periods, patience, x0) -> TuningResult:
    dt = float(plant.dt) if plant.dt is not True else 1.0
    lo, hi = scalar_limits(plant)
    settle = min(ticks // 4, 200)
    u0, y_op = _operating_point(plant, lo, hi, settle, x0)
    source = "given" if r0 is not None else ("centre" if y_op is None else "operating point")
    if r0 is None:
        r0 = 0.0 if y_op is None else y_op
    r0 = check_real("r0", r0)
    # the loop's sign from a two-sided step test
    y_up = _simulate_open(plant, np.full(settle, min(u0 + d, hi)), x0)
    y_dn = _simulate_open(plant, np.full(settle, max(u0 - d, lo)), x0)
    diff = np.nan_to_num(y_up - y_dn, nan=0.0, posinf=0.0, neginf=0.0)
    step_gain = float(diff.sum() / settle / (2 * d))
    first = 1 if step_gain >= 0 else -1
    record = {"experiment": "relay", "r0": r0, "r0_source": source, "amplitude": d,
              "hysteresis": eps, "ticks": ticks, "patience": patience, "step_gain": step_gain,
              "rule": rule}
    crossed, seen = False, []
    for sign in (first, -first):
        ys, us, ups, switches = _relay(plant, r0, u0, d, eps, sign, ticks, x0, True, patience)
        crossed = crossed or switches > 1
        seen.append(ys[np.isfinite(ys)])
        if len(ups) < periods + 3 or not np.all(np.isfinite(ys)):
            continue
        start = ups[-periods - 1]
        tu = (ups[-1] - start) / periods * dt
        seg = ys[start:ups[-1]]
        a = 0.5 * float(seg.max() - seg.min())
        if a <= eps or not math.isfinite(a):
            continue
        ku = 4 * d / (math.pi * math.sqrt(a * a - eps * eps))
        ckp, cti, ctd = RULES[rule]
        kp, ti, td = ckp * ku, cti * tu, ctd * tu
        record.update(cycle=True, direction_tried_first=first, ku=ku, tu=tu, a=a,
                      switches=len(ups), u_bias=float(np.mean(us[start:ups[-1]])))
        return TuningResult(kp=kp, ki=kp / ti, kd=kp * td, direction=sign,
                            u0=record["u_bias"], u_min=lo, u_max=hi, method=f"relay:{rule}",
                            record=record, dt=dt)
    gain = abs(step_gain) if step_gain != 0 and math.isfinite(step_gain) else 1.0
    ki = 0.1 / gain / (settle * dt)
    record.update(cycle=False, direction_tried_first=first, crossed_r0=crossed)
    if not crossed:
        y = np.concatenate(seen)
        band = f"[{y.min():.4g}, {y.max():.4g}]" if y.size else "(no finite output)"
        warnings.warn(f"relay_autotune on {plant.name!r}: the normalised output never crossed "
                      f"the set point r0={r0:.4g} (it stayed in {band}), so no relay cycle and "
                      "the PID is the integral fallback (kp = 0): pass an r0 the plant reaches, "
                      "or give the plant a Scaling", UserWarning, stacklevel=3)
    return TuningResult(kp=0.0, ki=ki, kd=0.0, direction=first, u0=u0, u_min=lo, u_max=hi,
                        method="relay:fallback", record=record, dt=dt)


def closed_loop_cost(plant, pid: PID, reference, steps: int, effort: float) -> float:
    """``mean |r - y| + effort * mean (du)^2`` in normalised units (``inf`` if the run failed).

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> closed_loop_cost(ic.plants.make("linear-oscillator"), ic.PID(kp=0.5), 0.0, 10, 0.0)
    0.0
    """
    run = simulate(plant, pid, reference, steps)
    if not run.finished:
        return math.inf
    s = plant.scaling
    e = (run.r - run.y) / s.y_scale
    du = np.diff(run.u[:, 0] / s.u_scale[0])
    return float(np.abs(e).mean() + effort * (np.mean(du * du) if du.size else 0.0))


def optimize_tuning(plant, reference, *, steps: int = 1000, effort: float = 0.01,
                    start: TuningResult | None = None, maxfev: int = 200,
                    anti_windup: str = "back-calculation") -> TuningResult:
    """Tune a PID by minimising IAE plus a control-effort term on a simulated copy of ``plant``.

    Parameters
    ----------
    plant : Plant
        Single-input single-output plant (deep-copied: the original is not touched).
    reference : Target, callable, scalar or array
        Reference of the tuning runs (physical units, as for :func:`simulate`).
    steps : int
        Ticks per tuning run, ``>= 10``.
    effort : float
        Weight of the mean squared action change, ``>= 0``.
    start : TuningResult, optional
        Starting point and loop sign (default: :func:`relay_autotune`).
    maxfev : int
        Maximal number of closed-loop runs, ``>= 1``.
    anti_windup : str
        The PID's anti-windup scheme during tuning.

    Returns
    -------
    TuningResult

    Examples
    --------
    >>> import ideomotor_ctrl as ic
    >>> plant = ic.plants.make("rnn-converging", seed=1)
    >>> t = optimize_tuning(plant, ic.targets.sine(period=100), steps=300, maxfev=30)
    >>> t.record["cost"] <= t.record["start_cost"]
    True
    """
    from scipy.optimize import minimize

    steps = check_int("steps", steps, low=10)
    effort = check_real("effort", effort, low=0.0)
    maxfev = check_int("maxfev", maxfev, low=1)
    model = copy.deepcopy(plant)
    if start is None:
        start = relay_autotune(model)
    floor = 1e-6

    def make(theta):
        kp, ki, kd = (math.exp(t) if t > math.log(floor) else 0.0 for t in theta)
        return PID(kp=kp, ki=ki, kd=kd, direction=start.direction, u0=start.u0,
                   u_min=start.u_min, u_max=start.u_max, anti_windup=anti_windup,
                   dt=float(plant.dt) if plant.dt is not True else 1.0)

    def cost(theta):
        return closed_loop_cost(model, make(theta), reference, steps, effort)

    theta0 = np.log(np.maximum([start.kp, start.ki, start.kd], 1e-3 * max(start.kp, start.ki)
                               + floor))
    with single_blas_thread():
        c0 = cost(theta0)
        res = minimize(lambda t: min(cost(t), 1e12), theta0, method="Nelder-Mead",
                       options={"maxfev": maxfev, "xatol": 1e-3, "fatol": 1e-6})
    best, c_best = (res.x, float(res.fun)) if res.fun <= c0 else (theta0, c0)
    pid = make(best)
    record = {"experiment": "optimized", "objective": "mean|e| + effort*mean(du^2)",
              "effort": effort, "steps": steps, "start": start.method,
              "start_cost": c0, "cost": c_best, "evaluations": int(res.nfev),
              "optimizer": "Nelder-Mead on log gains"}
    return TuningResult(kp=pid.kp, ki=pid.ki, kd=pid.kd, direction=start.direction,
                        u0=start.u0, u_min=start.u_min, u_max=start.u_max, method="optimized",
                        record=record, dt=pid.dt)

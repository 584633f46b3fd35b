"""Where the heating tank's index comes from, on TUNING seeds only: a diagnosis, which chooses
nothing.

The heating-tank comparison (``comparisons/heating-tank.toml``) reads the paper's index, the
mean ``|z[k] - y[k + 20]|`` over the last 900 reference ticks, one period of the benchmark
profile.  A period holds ramps, holds and two steps: a rise of about 9 degC and a fall of
about 11 degC.  This study splits the index at 50 000 ticks into three parts:

- the **rise**: from 25 ticks before the up step is due to 100 ticks after it;
- the **fall**: the same window around the down step;
- the **rest**: the ramps and holds, also read apart: the **holds** (the ticks of the rest
  whose goal holds still) and the **ramps** (those whose goal moves).

Each part is its sum of ``|z[k] - y[k + 20]|`` over the window, divided by 900, so the rise,
the fall and the rest add up to the index, and the holds and the ramps to the rest.  The
study also reads how each controller drives the fall, on the last down step that ends inside
the run:

- the ticks the flow spends at its upper limit in the fall's window;
- how far the output still had to fall (degC, to the new level) when the flow left that limit
  for the last time.

For the IDRNN it also reads its future read-out's error at its horizon, ``yhat[k + delay] -
y[k + delay]`` (the signal ``future`` made at tick ``k``), from tick :data:`LEARNED` on, by the
flow ``u[k]`` of the tick it was made at (:data:`FLOW_BINS`, L/min).  That signal is line 8's
plan: the prediction with the moves the errors drive held at zero, the reference's planned
moves added.  Its miss of the output that came is therefore the model's error plus the effect
of the moves the loop made after tick ``k``.  The table tells the two apart with ``y_held[k]``
(:func:`held_outputs`): the plant's own output at ``k + delay`` from its state at ``k`` with
the action the plan holds, ``u[k - 1]`` (the activity of tick ``k`` came with it,
:func:`~ideomotor_ctrl.controllers.idrnn.steps.action_changes`), the states replayed through
the plant's equations with the run's actions; ``yhat - y_held`` is the model's error alone.
In its last fall, it also reads whether the full flow is let go by line 8 or by the action
read out of the reservoir: the ticks its motor target sits at the upper limit, and those of
them in which the action stays more than :data:`LET_GO` below it.

Last, it sets the gain line 8 inverts beside the plant's.  Line 8 of Algorithm 3 aims the
action at ``(r - free) / (tau M)``, ``M = W_fr W_ra`` (the ``motor_gain`` signal): ``tau M``
is the network's gain from the action it holds to its prediction at the horizon, linear in
the action, so one number whatever the flow.  The plant's own gain at the horizon,
:func:`horizon_gain`, is the change of ``y[k + delay]`` from its state at ``k`` when ``u[k -
1] + nudge`` is held in place of ``u[k - 1]`` (:data:`NUDGE` L/min toward the middle of the
flow's range), divided by the nudge; both in degC per L/min, by the held flow ``u[k - 1]``,
every :data:`GAIN_EVERY` ticks from :data:`LEARNED` on.

A prototype in scratch after the gain table was first read (not kept): [15] also read a term
quadratic in the held action, ``h c^2 / 2`` with ``c`` of ``move_plan.action_scale``, and
line 8 inverted ``tau M + w c`` at the last action.  Its learned gain rose with the flow, as
the plant's does, but on tuning seeds 1000 and 1001 the index went from 0.538 and 0.488 to
0.698 and 0.767: near the lowest flows line 8 inverted the tiny gain there.  Two more probes
in scratch: a longer horizon (``delay`` 20 and 23 in place of 17; the index reads the output
20 ticks after the goal) read 0.522 and 0.536 against 0.516 (tuning seeds 1000-1009); and the
move model's own gain for a held move, the sum of ``W_fu``, is no better a guide than ``tau
M`` (seed 1000: -0.65 degC per L/min at 2-2.5 L/min, -0.92 at 3.5-5).  Nor does detuning line
8 in the holds: its target moved only half way from the last action once the reference had
held 2 or 4 horizons read 0.526 and 0.523 (seeds 1000-1009); why was not looked into (line 9
then fits the action read-out to the halved moves).  Nor a second point of the plan in the
holds: line 8 also aimed the output ``delay`` ticks beyond the horizon, predicted by rolling
the reservoir forward with the action held and its perception's own predictions, and took
the least-squares action of the two points (the second weighted 0.05 or 0.1; at 1 it ruled
alone, its gain four times the first's): 0.517 and 0.522 (seeds 1000-1009).

It runs three rows of that comparison: the registry's IDRNN given no parameter
(``idrnn-default``) on tuning seeds 1000-1004, and, once each (both are deterministic), NEPSAC
with the plant's own equations as its model (``nepsac``) and the relay-tuned PID
(``pid-relay``).  Run from the repository's root::

    python -m studies.control_tasks.heating_tank_error \\
        --out studies/control_tasks/heating_tank_error.md --jobs 2

Examples
--------
>>> import numpy as np
>>> goal = np.r_[np.zeros(1000), np.full(1000, 5.0)]  # one up step, due at tick 1000 + 20
>>> y = np.r_[np.zeros(1030), np.full(970, 5.0)]      # arrives 10 ticks late
>>> p = index_parts(goal, y, delay=20, window=900)
>>> round(p["rise"] * 900), p["fall"], round(p["rest"] * 900)
(0, 0.0, 0)
>>> p = index_parts(goal, y, delay=20, window=1500)
>>> round(p["rise"] * 1500), p["fall"], p["rest"]
(50, 0.0, 0.0)
"""

from __future__ import annotations

import copy
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from ideomotor_ctrl.compare import load
from ideomotor_ctrl.compare.builders import build_plant
from ideomotor_ctrl.compare.runner import run_task
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study
from studies.control_tasks.mu_perception import arguments

ROOT = Path(__file__).resolve().parents[2]
#: Tuning seeds of the IDRNN (the comparison's test seeds are 0-11).
SEEDS = (1000, 1001, 1002, 1003, 1004)
#: The comparison's rows read, each with its seeds (the deterministic ones once).
ROWS = {"idrnn-default": SEEDS, "nepsac": SEEDS[:1], "pid-relay": SEEDS[:1]}
TICKS = 50_000
#: The window around a step that counts as the step's (ticks before, ticks after it is due).
BEFORE, AFTER = 25, 100
#: A change of the goal in one tick larger than this is a step (the profile's ramps move
#: about 0.04 degC a tick, its steps 9 and 11 degC).
STEP = 1.0
#: How close to its upper limit the action counts as at it (L/min).
AT_LIMIT = 0.01
#: How far below line 8's target at the upper limit the action counts as let go (L/min).
LET_GO = 0.5
#: The first tick of the future read-out's error by flow (after the first 20 periods).
LEARNED = 20_000
#: The edges of the flow's bins (L/min), the plant's limits at the ends.
FLOW_BINS = (2.0, 2.5, 3.5, 5.0, 7.0, 9.5, 10.0)
#: The change of the held flow that measures the plant's gain at the horizon (L/min).
NUDGE = 0.1
#: The plant's gain is measured every this many ticks.
GAIN_EVERY = 10


def steps_due(goal: np.ndarray, delay: int) -> np.ndarray:
    """The ticks ``j`` at which a step of the goal of ``y[j]`` (``goal[j - delay]``) is due, and
    its sign: an array of rows ``(j, +1 or -1)``.

    Examples
    --------
    >>> steps_due(np.r_[np.zeros(5), np.full(5, 9.0), np.zeros(5)], 2).tolist()
    [[7, 1], [12, -1]]
    """
    jumps = np.flatnonzero(np.abs(np.diff(goal)) > STEP) + 1
    return np.column_stack([jumps + delay, np.sign(goal[jumps] - goal[jumps - 1])]).astype(int)


def index_parts(goal: np.ndarray, y: np.ndarray, *, delay: int, window: int) -> dict:
    """The index over the last ``window`` ticks of ``y`` (mean ``|goal[j - delay] - y[j]|``)
    split into the rise, the fall and the rest, and the rest into its holds and ramps (module
    docstring): a dict of the five parts."""
    n = len(y)
    j = np.arange(n - window, n)
    error = np.abs(goal[j - delay] - y[j])
    label = np.zeros(window, int)  # 0 rest, 1 rise, -1 fall
    for due, sign in steps_due(goal, delay):
        label[(j >= due - BEFORE) & (j < due + AFTER)] = sign
    still = goal[j - delay] == goal[j - delay - 1]
    rest = label == 0
    return {"rise": float(error[label == 1].sum() / window),
            "fall": float(error[label == -1].sum() / window),
            "rest": float(error[rest].sum() / window),
            "hold": float(error[rest & still].sum() / window),
            "ramp": float(error[rest & ~still].sum() / window)}


def fall_drive(goal: np.ndarray, y: np.ndarray, u: np.ndarray, *, delay: int,
               u_max: float) -> dict:
    """On the last down step whose window ends inside the run: the ticks the action spends at
    ``u_max`` (within :data:`AT_LIMIT`) in the window, and the output's remaining fall to the
    new level on the tick after the last of them (NaN if it never reaches it).

    Examples
    --------
    >>> goal = np.r_[np.full(50, 5.0), np.zeros(150)]
    >>> y = np.r_[np.full(60, 5.0), np.linspace(5, 0, 20), np.zeros(120)]
    >>> u = np.r_[np.zeros(60), np.ones(10), np.zeros(130)]
    >>> d = fall_drive(goal, y, u, delay=10, u_max=1.0)
    >>> d["ticks_at_limit"], round(d["left_to_fall"], 2)
    (10, 2.37)
    """
    falls = [due for due, sign in steps_due(goal, delay) if sign < 0 and due + AFTER <= len(y)]
    due = falls[-1]
    lo, hi = due - BEFORE, due + AFTER
    at_limit = np.flatnonzero(u[lo:hi] >= u_max - AT_LIMIT)
    left = (float(y[lo + at_limit[-1] + 1] - goal[due - delay]) if at_limit.size
            else float("nan"))
    return {"ticks_at_limit": int(at_limit.size), "left_to_fall": left}


def fall_target(goal: np.ndarray, u: np.ndarray, target: np.ndarray, *, delay: int,
                u_max: float) -> dict:
    """On the last down step whose window ends inside the run: the ticks line 8's motor target
    is at ``u_max`` (within :data:`AT_LIMIT`), and of them those whose action is more than
    :data:`LET_GO` below it.

    Examples
    --------
    >>> goal = np.r_[np.full(50, 5.0), np.zeros(150)]
    >>> target = np.r_[np.zeros(60), np.ones(10), np.zeros(130)]
    >>> u = np.r_[np.zeros(60), np.ones(5), np.full(5, 0.2), np.zeros(130)]
    >>> d = fall_target(goal, u, target, delay=10, u_max=1.0)
    >>> d["target_at_limit"], d["let_go"]
    (10, 5)
    """
    falls = [due for due, sign in steps_due(goal, delay) if sign < 0 and due + AFTER <= len(u)]
    k = np.arange(falls[-1] - BEFORE, falls[-1] + AFTER)
    k = k[target[k] >= u_max - AT_LIMIT]
    return {"target_at_limit": int(k.size), "let_go": int(np.sum(u[k] < target[k] - LET_GO))}


def held_outputs(plant, u: np.ndarray, y: np.ndarray, *, horizon: int, start: int,
                 shift: np.ndarray | None = None, every: int = 1) -> np.ndarray:
    """``held[k]``, for ``max(start, 1) <= k < len(u) - horizon`` (and ``k`` a multiple of
    ``every``): the output ``plant`` gives at ``k + horizon`` from its state at ``k`` with the
    action ``u[k - 1]`` (plus ``shift[k]`` where given) held over ticks ``k .. k + horizon - 1``
    (NaN elsewhere), the states replayed from ``plant.x0`` with the run's actions ``u`` (``(n,
    n_u)``), which must give back its outputs ``y`` (``(n, n_y)``; a ``RuntimeError`` if not).

    Examples
    --------
    >>> from ideomotor_ctrl.plants.textbook import FirstOrderLag
    >>> plant = FirstOrderLag()
    >>> u = np.ones((30, 1))
    >>> x, ys = plant.x0, []
    >>> for k in range(30):
    ...     ys.append(plant.output(x)); x = plant.update(x, u[k])
    >>> held = held_outputs(plant, u, np.array(ys), horizon=5, start=10)
    >>> bool(np.isnan(held[9])), bool(np.isclose(held[10], ys[15][0]))  # u held anyway
    (True, True)
    """
    n = len(u)
    held = np.full(n, np.nan)
    x = plant.x0
    for k in range(n):
        if not np.allclose(plant.output(x, t=k * plant.dt), y[k], rtol=0.0, atol=1e-9):
            raise RuntimeError(f"held_outputs: the replay leaves the run's output at tick {k}")
        if max(start, 1) <= k < n - horizon and k % every == 0:
            z, hold = x, (u[k - 1] if shift is None else u[k - 1] + shift[k])
            for j in range(horizon):
                z = plant.update(z, hold, t=(k + j) * plant.dt)
            held[k] = plant.output(z, t=(k + horizon) * plant.dt)[0]
        x = plant.update(x, u[k], t=k * plant.dt)
    return held


def horizon_gain(plant, u: np.ndarray, y: np.ndarray, *, horizon: int, start: int,
                 every: int = GAIN_EVERY, nudge: float = NUDGE) -> np.ndarray:
    """The plant's gain at the horizon, per tick ``k`` of :func:`held_outputs` (NaN elsewhere):
    the change of its output at ``k + horizon`` when ``u[k - 1] + d`` is held in place of ``u[k
    - 1]``, divided by ``d``, ``d = nudge`` toward the middle of the plant's action range
    (down where the range is unbounded).

    Examples
    --------
    >>> from ideomotor_ctrl.plants.textbook import FirstOrderLag
    >>> plant = FirstOrderLag()
    >>> u = np.ones((40, 1))
    >>> x, ys = plant.x0, []
    >>> for k in range(40):
    ...     ys.append(plant.output(x)); x = plant.update(x, u[k])
    >>> gain = horizon_gain(plant, u, np.array(ys), horizon=5, start=10, every=10)
    >>> bool(np.isnan(gain[15])), bool(0.0 < gain[10] < 1.0)  # a part of the static gain 1
    (True, True)
    """
    middle = 0.5 * (np.asarray(plant.u_min, float) + np.asarray(plant.u_max, float))
    previous = np.vstack([u[:1], u[:-1]])
    shift = np.where(previous < middle, nudge, -nudge)
    base = held_outputs(plant, u, y, horizon=horizon, start=start, every=every)
    moved = held_outputs(plant, u, y, horizon=horizon, start=start, every=every, shift=shift)
    return (moved - base) / shift[:, 0]


def in_bins(flow: np.ndarray) -> list[np.ndarray]:
    """Per bin of :data:`FLOW_BINS`, which entries of ``flow`` lie in it (the last bin closed).

    Examples
    --------
    >>> [m.tolist() for m in in_bins(np.array([2.0, 9.6, 10.0]))][::5]
    [[True, False, False], [False, True, True]]
    """
    edges = list(zip(FLOW_BINS[:-1], FLOW_BINS[1:], strict=True))
    return [(flow >= lo) & ((flow <= hi) if i == len(edges) - 1 else (flow < hi))
            for i, (lo, hi) in enumerate(edges)]


def gain_by_flow(plant_gain: np.ndarray, model_gain: np.ndarray, u: np.ndarray) -> list[dict]:
    """Per bin of :data:`FLOW_BINS` of the held flow ``u[k - 1]``, over the ticks where
    ``plant_gain`` is measured: the medians of the plant's and of the model's gain (NaN for an
    empty bin).

    Examples
    --------
    >>> u = np.r_[np.full(5, 2.0), np.full(5, 8.0)]
    >>> plant_gain = np.r_[np.nan, np.ones(4), np.full(5, 3.0)]
    >>> bins = gain_by_flow(plant_gain, np.zeros(10), u)  # flow 2-2.5 and 7-9.5 L/min
    >>> bins[0]["plant"], bins[4]["plant"]
    (1.0, 3.0)
    """
    k = np.flatnonzero(np.isfinite(plant_gain))
    flow = u[k - 1]
    out = []
    for mask in in_bins(flow):
        inside = k[mask]
        out.append({"plant": float(np.median(plant_gain[inside])) if inside.size else np.nan,
                    "model": float(np.median(model_gain[inside])) if inside.size else np.nan})
    return out


def error_by_flow(future: np.ndarray, y: np.ndarray, u: np.ndarray, *, horizon: int,
                  start: int, held: np.ndarray | None = None) -> list[dict]:
    """Per bin of :data:`FLOW_BINS` (the last one closed), over the ticks ``k >= start``: the
    share of the ticks, and the mean and mean absolute ``future[k] - y[k + horizon]`` of those
    whose flow ``u[k]`` lies in it (NaN for an empty bin); with ``held``
    (:func:`held_outputs`), also those of ``future[k] - held[k]``.

    Examples
    --------
    >>> u = np.r_[np.full(10, 2.0), np.full(10, 10.0)]
    >>> y = np.zeros(20)
    >>> bins = error_by_flow(np.r_[np.zeros(10), np.ones(10)], y, u, horizon=2, start=0)
    >>> [(round(b["share"], 2), b["mean"]) for b in bins if b["share"]]  # 18 ticks counted
    [(0.56, 0.0), (0.44, 1.0)]
    """
    k = np.arange(start, len(y) - horizon)
    error, flow = future[k] - y[k + horizon], u[k]
    out = []
    for inside in in_bins(flow):
        e = error[inside]
        out.append({"share": float(inside.sum() / k.size),
                    "mean": float(e.mean()) if e.size else float("nan"),
                    "abs": float(np.abs(e).mean()) if e.size else float("nan")})
        if held is not None:
            m = future[k][inside] - held[k][inside]
            out[-1] |= {"held_mean": float(m.mean()) if m.size else float("nan"),
                        "held_abs": float(np.abs(m).mean()) if m.size else float("nan")}
    return out


def comparison_task(label: str, seed: int) -> dict:
    """The heating-tank comparison's task of row ``label`` on ``seed`` for :data:`TICKS`."""
    scenario = load(ROOT / "comparisons" / "heating-tank.toml")
    task = next(t for t in scenario.tasks() if t["key"].split("--")[1] == label)
    return copy.deepcopy(task) | {"seed": seed, "steps": TICKS,
                                  "key": f"heating-tank-error-{label}-{seed}"}


def measure(job: tuple[str, int]) -> dict:
    """One row and seed: its status, and where it finished its index at :data:`TICKS`, the
    index's parts and the fall's drive."""
    label, seed = job
    task = comparison_task(label, seed)
    learns = task["controller"]["name"] == "idrnn"
    if learns:  # line 8's signals, and the motor gain it inverts (diagnostics)
        task |= {"record": ["future", "motor_target", "motor_gain"],
                 "controller": task["controller"] | {"params": task["controller"]["params"]
                                                     | {"diagnostics": TICKS}}}
    out = run_task(task)
    row = {"label": label, "seed": seed, "status": out["meta"]["status"]}
    if row["status"] != "finished":
        return row
    a, delay = out["arrays"], int(task["metrics"]["delay"])
    goal, y, u = a["r"][:, 0], a["y"][:, 0], a["u"][:, 0]
    u_max = float(build_plant(task["plant"], None).u_max[0])
    if learns:
        horizon = int(task["controller"]["resolved"]["delay"])
        plant = build_plant(task["plant"], seed_streams(seed)[0])
        held = held_outputs(plant, a["u"], a["y"], horizon=horizon, start=LEARNED)
        row["by_flow"] = error_by_flow(a["signal.future"][:, 0], y, u, start=LEARNED,
                                       horizon=horizon, held=held)
        scale = plant.scaling.y_scale[0] / plant.scaling.u_scale[0]  # to degC per L/min
        tau = float(task["controller"]["resolved"]["tau"])
        row["gain"] = gain_by_flow(
            horizon_gain(plant, a["u"], a["y"], horizon=horizon, start=LEARNED),
            tau * scale * a["signal.motor_gain"][:, 0], u)
        row["fall_target"] = fall_target(goal, u, a["signal.motor_target"][:, 0], delay=delay,
                                         u_max=u_max)
    return (row | {"index": out["meta"]["metrics"]["index_final"]}
            | index_parts(goal, y, delay=delay, window=int(task["metrics"]["window"]))
            | fall_drive(goal, y, u, delay=delay, u_max=u_max))


COLUMNS = ("index", "rise", "fall", "rest", "hold", "ramp", "ticks_at_limit", "left_to_fall")


def table(rows: list[dict]) -> str:
    """The Markdown table: per row, the medians over its seeds that finished."""
    lines = ["| row | runs finished | index | rise | fall | rest | rest: holds | rest: ramps "
             "| fall: ticks at the upper flow limit | fall: still to fall when the flow last "
             "leaves it (degC) |", "|---|---|" + "---|" * len(COLUMNS)]
    for label in ROWS:
        group = [row for row in rows if row["label"] == label]
        done = [row for row in group if row["status"] == "finished"]
        med = [f"{np.median([row[c] for row in done]):.3g}" if done else "-" for c in COLUMNS]
        lines.append(f"| {label} | {len(done)} of {len(group)} | " + " | ".join(med) + " |")
    return "\n".join(lines) + "\n"


def flow_table(rows: list[dict]) -> str:
    """The Markdown table of the IDRNN's future read-out's error by flow: medians over its
    seeds that finished."""
    done = [row for row in rows if row["status"] == "finished" and "by_flow" in row]
    lines = ["| flow u[k] (L/min) | share of the ticks | mean yhat - y (degC) "
             "| mean \\|yhat - y\\| (degC) | mean yhat - y_held (degC) "
             "| mean \\|yhat - y_held\\| (degC) |", "|---|---|---|---|---|---|"]
    for i, (lo, hi) in enumerate(zip(FLOW_BINS[:-1], FLOW_BINS[1:], strict=True)):
        med = {c: float(np.nanmedian([row["by_flow"][i][c] for row in done]))
               for c in ("share", "mean", "abs", "held_mean", "held_abs")}
        lines.append(f"| {lo:g}-{hi:g} | {med['share']:.3f} | {med['mean']:+.3g} | "
                     f"{med['abs']:.3g} | {med['held_mean']:+.3g} | {med['held_abs']:.3g} |")
    return "\n".join(lines) + "\n"


def gain_table(rows: list[dict]) -> str:
    """The Markdown table of the gains at the horizon by held flow: medians over the IDRNN's
    seeds that finished."""
    done = [row for row in rows if row["status"] == "finished" and "gain" in row]
    lines = ["| held flow u[k - 1] (L/min) | the plant's gain at the horizon (degC per L/min) "
             "| line 8's gain tau M (degC per L/min) | the plant's over line 8's |",
             "|---|---|---|---|"]
    for i, (lo, hi) in enumerate(zip(FLOW_BINS[:-1], FLOW_BINS[1:], strict=True)):
        plant, model = (float(np.nanmedian([row["gain"][i][c] for row in done]))
                        for c in ("plant", "model"))
        lines.append(f"| {lo:g}-{hi:g} | {plant:+.3g} | {model:+.3g} | {plant / model:.2g} |")
    return "\n".join(lines) + "\n"


def target_table(rows: list[dict]) -> str:
    """The Markdown table of line 8's target in the IDRNN's last fall: per seed that finished
    and their median."""
    done = [row for row in rows if row["status"] == "finished" and "fall_target" in row]
    lines = ["| seed | ticks line 8's target is at the upper limit | of them, ticks the action "
             f"is more than {LET_GO:g} L/min below it |", "|---|---|---|"]
    cells = [(str(row["seed"]), row["fall_target"]) for row in done]
    if done:
        cells.append(("median", {c: float(np.median([row["fall_target"][c] for row in done]))
                                 for c in ("target_at_limit", "let_go")}))
    for label, f in cells:
        lines.append(f"| {label} | {f['target_at_limit']:g} | {f['let_go']:g} |")
    return "\n".join(lines) + "\n"


def make_text(args) -> str:
    """The study's page."""
    jobs = [(label, seed) for label, seeds in ROWS.items() for seed in seeds]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(measure, jobs))
    return ("# Where the heating tank's index comes from\n\n"
            "Made by `python -m studies.control_tasks.heating_tank_error --out "
            "studies/control_tasks/heating_tank_error.md --jobs 2`: the index at 50 000 "
            "ticks (degC) and its parts (the module docstring), medians over tuning seeds "
            f"{SEEDS[0]}-{SEEDS[-1]} for the IDRNN, one run each for the deterministic rows. "
            "It chooses nothing.\n\n" + table(rows)
            + "\nThe IDRNN's future read-out: its prediction of `y[k + delay]` made at tick "
            f"`k` against what came, from tick {LEARNED} on, by the flow at tick `k` "
            "(medians over its seeds).  It is the prediction with the action held (and the "
            "reference's planned moves): its miss of the output `y` that came holds the moves "
            "made after tick `k` too; `y_held` is the plant's own output at the horizon with "
            "`u[k - 1]` held from its state at `k` (the action the plan holds), so `yhat - y_held` "
            "is the model's error alone.\n\n" + flow_table(rows)
            + "\nThe IDRNN's last fall: the ticks of its window in which line 8's motor target "
            "is at the upper flow limit, those in which the action, read out of the reservoir "
            "by line 16, stays more than "
            f"{LET_GO:g} L/min below that target.\n\n" + target_table(rows)
            + "\nThe gain line 8 inverts, `tau M`, against the plant's own gain at the "
            "IDRNN's horizon (the module docstring), by the flow held, from tick "
            f"{LEARNED} on, every {GAIN_EVERY} ticks (medians over its seeds).\n\n"
            + gain_table(rows))


def main(argv=None) -> str:
    """The command line (module docstring)."""
    return run_study(__doc__, make_text, argv, add_arguments=arguments)


if __name__ == "__main__":
    main()

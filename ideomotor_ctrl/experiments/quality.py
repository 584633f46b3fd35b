"""Controller quality (issue 3): the default IDRNN against the bars, and an ablation table.

``ideomotor-ctrl reproduce quality`` writes under ``out / "quality"``:

- ``bars.md``: the default preset on the test seeds of every plant of the paper's experiments
  (:data:`~ideomotor_ctrl.experiments.paper_random.CASES`), each bar of issue 3 and where it
  stands, plus the same on the tuning seeds (tuned-vs-test: how much of the tuning result
  carries over to draws tuning never saw), and the same test runs again under another BLAS
  kernel (round-off: :mod:`.roundoff`);
- ``ablation.md``: each remedy of the default switched off (or a candidate switched on), one
  at a time, on the first ``ABLATION_SEEDS`` test seeds;
- ``diagnosis.md``: why runs fail, on tuning seeds of the random regimes: each draw's one-step
  gain ``|c'b|``, free-run regime, error, largest action, ticks at the action limit, sign
  changes of the motor gain ``M`` after the warm-up (:meth:`IDRNN.signals` diagnostics), and
  two facts of the draw that no controller setting changes: the error of the exact one-step
  inverse with the plant's full state and the same action limit (:func:`oracle_inverse`: can
  a one-step inverse track this draw at all?) and how predictable the draw's output is from
  its own input-output history (:func:`predictability`); for the delayed IDRNN on
  ``rnn-delayed`` also how well the best linear read-out could have predicted its own run in
  hindsight (:func:`~.oracles.hindsight_error`), and, on the test draws, how much a state
  error grows over the dead time on the path that tracks the target
  (:func:`~.oracles.dead_time_growth`) beside the default's error, and how well a reservoir
  driven by the actions alone could model its output, by the std of the action weights
  (:func:`action_model_fit`); for the random regimes,
  on the test draws, how much of the exact inverse's action is not a sine at the target's
  period (:func:`~.oracles.off_target_share`) beside the default's error;
- ``selection.md``: how the default was chosen, on tuning seeds only: the previous default
  and each remedy added to it in turn (:data:`SELECTION`), for the delayed form the values
  it did not take, and the delayed rows of this table and of attempts.md that came closest to
  the default again on 200 more tuning seeds (:data:`MORE_SEEDS`);
- ``attempts.md``: what else was tried on the bars the default once missed (:data:`ATTEMPTS`),
  one change at a time on the same tuning seeds, none adopted;
- ``runs.csv``: every run (variant, plant, seed, status, error, ``settings``, a fingerprint
  of every parameter it ran with, and ``blas``, the BLAS kernel it ran with).  How much the
  kernel changes: ``bars.md``'s round-off section (:mod:`.roundoff`).  A run already in it
  with the same parameters, plant and seed is not run again under any label
  (:func:`collect`), so the experiment can be grown in pieces and a change to the default
  reruns only what it changes.

Test seeds are ``0 .. seeds - 1`` (default 100); the tuning seeds
(:data:`~ideomotor_ctrl.tuning.TUNING_SEEDS`, 1000 onward) are disjoint, which is checked.
"""

from __future__ import annotations

import csv
import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..controllers.presets import BY_ALGORITHM, DEFAULT
from ..metrics import count_bursts
from ..tuning import TUNING_SEEDS, check_disjoint, evaluate, run_job, spec_for
from . import provenance
from .oracles import (
    dead_time_growth,
    hindsight_error,
    nepsac_error,
    off_target_share,
    oracle_inverse,
    predictability,
)
from .paper_random import BURST_WINDOW, CASES, burst_window, summarise
from .provenance import fingerprint
from .roundoff import blas_kernel, other_kernel, run_with_kernel

ABLATION_SEEDS = 30
TUNING_REPORT_SEEDS = 12
DIAGNOSIS_SEEDS = 40

UNBOUNDED = {"p_a_trace_max": math.inf}  # motor learning's P_a winds up freely
PAPER_TAU = {"tau": 0.1}  # the paper's reservoir time step, a slower reservoir
FAST_TAU = {"tau": 0.15}  # Algorithm 2's
#: The paper's delayed IDRNN on a plant with a dead time (rnn-delayed: Algorithm 3 with delta
#: 55), in place of the default's Algorithm 2 through the dead time: every row of the selection
#: and attempts made for it before the dead-time form keeps it.
ALGORITHM_3 = {"dead_time": 0}
#: Algorithm 2's action std, the dead-time form's before ``gamma = 3``: the rows of the dead-time
#: form made before it keep it.
ALGORITHM_2_GAMMA = {"gamma": 0.3}
#: Its row of ablation.md, reported on rnn-delayed's test seeds too (bars.md).
ALGORITHM_3_ROW = "Algorithm 3"

#: The scheduled forgetting measured (``forgetting_schedule``: final factor, ticks).
SCHEDULE = (0.999, 2000)

#: (label, overrides of the default preset, what it tests).
VARIANTS = [
    ("default", {}, "the default preset"),
    ("regularize_every=1", {"regularize_every": 1}, "line 1 of Algorithm 1 every tick"),
    ("+ horizon 2", {"horizon": 2}, "Algorithm 3 with delta = 2 for the undelayed plants"),
    ("no warm-up", {"warmup": 0}, "motor learning from tick 0, no babbling"),
    ("no innovation", {"innovation": 0.0}, "line 8 aims at r itself (Algorithm 2)"),
    ("kappa=0.1", {"kappa": 0.1}, "the paper's input std for Algorithm 2 too"),
    ("gamma=0.1", {"gamma": 0.1}, "the paper's action std for Algorithm 2 too"),
    ("no widening", {"widen_after": 0}, "the action range stays at abs(u) <= 10"),
    ("limits 100", {"u_min": -100.0, "u_max": 100.0, "u_start": math.inf},
     "abs(u) <= 100 from the start, no widening"),
    ("no action limits", {"u_start": math.inf}, "actions and motor target unclipped"),
    ("paper mu", {"mu_a": 1e-3, "mu_p": 1e-6}, "the paper's non-fading regularisation"),
    ("sigma=1.5", {"sigma": 1.5}, "the paper's reservoir std (with 1/sqrt(n_r))"),
    ("sigma=1", {"sigma": 1.0}, "Algorithm 2's reservoir std for Algorithm 3 too"),
    ("no P reset", {"p_reset": False}, "a step that would make P indefinite ends the run"),
    ("mu_f=mu_p", {"mu_f": None}, "future read-out regularised as the perception"),
    ("+ explore", {"explore_amplitude": 0.2, "explore_ticks": 1500},
     "decaying exploration noise after the warm-up"),
    ("+ motor gate", {"motor_gate": 0.05}, "motor learning skipped where abs(M) < 0.05"),
    ("tau=0.1", PAPER_TAU, "the paper's reservoir time step (a slower reservoir) for "
     "Algorithm 2 too"),
    ("tau=0.15", FAST_TAU, "Algorithm 2's faster reservoir for Algorithm 3 too"),
    ("no P_a trace cap", UNBOUNDED, "motor learning's P_a unbounded (it winds up to a trace "
     "near 1e11)"),
    ("+ directional forgetting", {"forgetting": "directional"},
     "RLS forgets only along the observation (no estimator wind-up)"),
    (ALGORITHM_3_ROW, ALGORITHM_3, "rnn-delayed: the paper's delayed IDRNN (delta 55) in place of "
     "Algorithm 2 through the dead time"),
    ("+ forgetting schedule", {"forgetting_schedule": SCHEDULE},
     "lambda_p and lambda_f rise to 0.999 over the 2000 ticks after the warm-up (scheduled "
     "forgetting)"),
    ("+ delayed candidate", ALGORITHM_3 | {"mu_f": 1e-2, "lambda_f": 0.995, "lambda_a": 0.95},
     "best of `ideomotor-ctrl tune rnn-delayed` on tuning seeds 1000-1008 (one set for all; "
     "Algorithm 3 on rnn-delayed)"),
]

#: A candidate reported on every test seed of the plants it is meant for (not the default:
#: it was found late, on 9 tuning seeds of rnn-delayed only).
CANDIDATE = "+ delayed candidate"
CANDIDATE_PLANTS = ("linear-oscillator", "rnn-delayed")
#: The delayed row best on both sets of tuning seeds (selection.md, the last section), a
#: setting of the plant's dead time, reported on rnn-delayed's test seeds too.
DEAD_TIME_ROW = "tried: delay 51"

#: The off-target share (:func:`~.oracles.off_target_share`) above which more than a tenth of
#: the variance of a draw's exact tracking action is not the target's sine; chosen on tuning seeds
#: 1000-1099 of rnn-oscillatory, where every draw at or under it was below 0.01.
OFF_TARGET = 0.1

#: Issue 3's bars: plant -> (median at most, fraction < 0.01 at least, fraction < 0.05 at
#: least); none diverged for every plant.
BARS = {
    "rnn-converging": (0.0006, 0.9, None),
    "rnn-oscillatory": (0.0046, 0.9, None),
    "rnn-diverging": (0.0017, 0.9, None),
    "linear-oscillator": (None, None, 0.9),
    "rnn-delayed": (None, None, 0.7),
}


#: A run that ends below its bar's threshold (0.01, or 0.05 where the bar has no 0.01) burst
#: when its ``worst_window`` (the largest mean error over ``BURST_WINDOW`` ticks from the case's
#: ``burst_from`` on: :func:`~.paper_random.run_one`) was above ``BURST_FACTOR`` times that
#: threshold.
BURST_FACTOR = 10.0


def bar_threshold(plant: str) -> float:
    """The error below which ``plant``'s bar counts a run as tracked."""
    return 0.01 if BARS[plant][1] is not None else 0.05


#: The selection of the default on tuning seeds (``SELECTION_SEEDS``): (label, overrides of the
#: default, what, plants).  Each row adds one remedy to the row above (the ``delayed:`` rows to
#: Algorithm 3 as in "+ kappa 0.3"); "+ tau by algorithm" and "delayed: sigma 0.8" are the
#: default (the rows above "+ widening range" keep the range at 10, the rows above the trace
#: cap leave ``P_a`` unbounded and the rows above "+ tau 0.15" keep the paper's tau, as the
#: defaults of their time did).
FIXED_10 = {"widen_after": 0}  # the action range stays at abs(u) <= 10
BEFORE_CAP = UNBOUNDED | PAPER_TAU  # the defaults of the rows above the trace cap
PREVIOUS = {"innovation": 0.0, "kappa": 0.1, "gamma": 0.1} | FIXED_10 | BEFORE_CAP
LIMIT_100 = {"u_min": -100.0, "u_max": 100.0, "u_start": math.inf}
RANDOM = ("rnn-converging", "rnn-oscillatory", "rnn-diverging")
DELAYED = ("linear-oscillator", "rnn-delayed")
SELECTION = [(label, ALGORITHM_3 | over, what, plants) for label, over, what, plants in [
    ("previous default", PREVIOUS, "innovation 0, kappa 0.1", RANDOM),
    ("+ innovation 0.5", PREVIOUS | {"innovation": 0.5}, "line 8 aims at r - 0.5 (y - yhat)",
     RANDOM),
    ("+ kappa 0.3", {"sigma": 1.0, "gamma": 0.1} | FIXED_10 | BEFORE_CAP,
     "Algorithm 2's input std 0.3", RANDOM + DELAYED),
    ("+ gamma 0.3", {"sigma": 1.0} | FIXED_10 | BEFORE_CAP, "Algorithm 2's action std 0.3 (W_ra)",
     RANDOM),
    ("+ widening range", {"sigma": 1.0} | BEFORE_CAP, "abs(u) <= 10 to start, a limit held 50 "
     "ticks doubles (widen_after)", RANDOM),
    ("+ abs(u) <= 100", LIMIT_100 | BEFORE_CAP, "the range fixed at 100 from the start, in "
     "place of the widening one (both algorithms); not adopted: see the robustness table",
     RANDOM + DELAYED),
    ("+ abs(u) <= 100, du_max 5", LIMIT_100 | BEFORE_CAP | {"du_max": 5.0},
     "the wide range rate-limited (robust behind the lag, below); Algorithm 2", RANDOM),
    ("+ P_a trace cap", PAPER_TAU, "added to '+ widening range': motor learning's P_a scaled "
     "down to trace 1e10 where it winds up beyond (p_a_trace_max), against bursts",
     RANDOM + DELAYED),
    ("+ tau 0.15", FAST_TAU, "a faster reservoir (the paper's tau is 0.1), both algorithms",
     RANDOM + DELAYED),
    ("+ tau by algorithm", {}, "Algorithm 3 back on the paper's tau 0.1, Algorithm 2 on 0.15: "
     "the default", RANDOM + DELAYED),
    ("delayed: kappa 0.3", {"kappa": 0.3, "sigma": 1.0}, "Algorithm 3 with Algorithm 2's kappa",
     DELAYED),
    ("delayed: gamma 0.3", {"gamma": 0.3, "sigma": 1.0}, "Algorithm 3 with Algorithm 2's gamma",
     DELAYED),
    ("delayed: sigma 0.8 (default)", {}, "Algorithm 3's reservoir std 0.8: the default",
     DELAYED),
    ("delayed: no trace cap", UNBOUNDED, "Algorithm 3 with P_a unbounded", DELAYED),
    ("delayed: sigma 0.7", {"sigma": 0.7}, "a calmer reservoir still", DELAYED),
    ("delayed: sigma 0.9", {"sigma": 0.9}, "between 0.8 and 1", DELAYED),
    ("delayed: du_max 1", {"du_max": 1.0},
     "Algorithm 3's actions rate-limited, abs(u[k] - u[k-1]) <= 1", DELAYED),
    ("delayed: du_max 0.5", {"du_max": 0.5}, "the same, half the rate", DELAYED),
]] + [(f"dead time: {label}", over, what, ("rnn-delayed",)) for label, over, what in [
    ("Algorithm 2 through it", ALGORITHM_2_GAMMA | {"alpha": 0.5, "lambda_p": 0.99},
     "Algorithm 2 with dead_time 50 in place of Algorithm 3: its reservoir takes the action the "
     "plant acts on, and a copy rolled on through the dead time with the actions on their way "
     "gives the action (Algorithm 2's alpha 0.5, lambda_p 0.99 and gamma 0.3)"),
    ("+ alpha 0", ALGORITHM_2_GAMMA | {"lambda_p": 0.99}, "the perception learns from its own "
     "predictions, as it is rolled"),
    ("+ lambda_p 0.999", ALGORITHM_2_GAMMA, "the perception forgets 10x slower"),
    ("alpha 0.5", ALGORITHM_2_GAMMA | {"alpha": 0.5}, "lambda_p 0.999 alone"),
    ("no innovation", ALGORITHM_2_GAMMA | {"innovation": 0.0}, "line 8 aims at r itself"),
    ("dead_time 49", ALGORITHM_2_GAMMA | {"dead_time": 49},
     "one tick short of the plant's dead time"),
    ("dead_time 51", ALGORITHM_2_GAMMA | {"dead_time": 51}, "one tick past it"),
    ("gamma 1", {"gamma": 1.0}, "+ lambda_p 0.999 with the actions 3x stronger in the "
     "reservoir (W_ra std)"),
    ("gamma 3 (default)", {}, "10x: the reservoir, driven by the actions alone, works in its "
     "nonlinear range and models the plant's output from them better: the default"),
    ("gamma 5", {"gamma": 5.0}, "stronger still"),
]]

#: What else was tried on the two bars the default once missed (attempts.md; rnn-oscillatory's
#: until tau 0.15, rnn-delayed's until the dead-time form), on the tuning seeds of the
#: selection: (label, overrides of the default, what, plant).  None was adopted.
ATTEMPTS = [(f"tried: {label}", ALGORITHM_3 | over, what, "rnn-delayed")
            for label, over, what in [
    ("lambda_f 0.995", {"lambda_f": 0.995}, "the future read-out forgets 2x slower"),
    ("lambda_f 0.999", {"lambda_f": 0.999}, "10x slower"),
    ("lambda_f 0.999, mu_f 1e-4", {"lambda_f": 0.999, "mu_f": 1e-4}, "and less regularised"),
    ("forgetting schedule", {"forgetting_schedule": SCHEDULE}, "lambda_f (and lambda_p) from "
     "0.99 at the end of the warm-up to 0.999 2000 ticks later: fast while the loop is found, "
     "10x the memory once it has settled"),
    ("mu_f 1e-2", {"mu_f": 1e-2}, "the future read-out regularised 10x more"),
    ("mu_f 3e-4", {"mu_f": 3e-4}, "about 3x less"),
    ("lambda_a 0.97", {"lambda_a": 0.97}, "motor learning forgets slower"),
    ("lambda_a 0.995", {"lambda_a": 0.995}, "slower than the future read-out (0.99): the "
     "action adapts no faster than that read-out checks it, 55 ticks on"),
    ("gamma 0.2", {"gamma": 0.2}, "the actions weigh more in the reservoir"),
    ("eta 1e4", {"eta": 1e4}, "the paper's initial P for rnn-delayed"),
    ("eta 10", {"eta": 10.0}, "between"),
    ("initial W_fr std 0.3", {"pr_init_std": 0.3}, "a smaller initial future read-out"),
    ("warm-up 1500", {"warmup": 1500}, "3x longer babbling"),
    ("babbling 0.3", {"babble_amplitude": 0.3}, "babbling within the plant's tracking range"),
    ("exploration 0.1", {"explore_amplitude": 0.1, "explore_ticks": 5500},
     "decaying exploration noise over the run (persistent excitation)"),
    ("n_r 200", {"n_r": 200}, "a reservoir twice the size (more memory)"),
    ("leak 0.85", {"leak": 0.85}, "a longer reservoir memory"),
    ("tau 0.05", {"tau": 0.05}, "a slower reservoir"),
    ("tau 0.2", {"tau": 0.2}, "a faster one"),
    ("damped inverse 10", {"inverse_damping": 10.0}, "M' / (M'^2 + 10) for M^+"),
    ("u_start 3", {"u_start": 3.0}, "a smaller starting range (widening as the default)"),
    ("kappa 0", {"kappa": 0.0}, "no stimuli in the reservoir: y reaches the loop through "
     "learning alone"),
    ("gamma 0.2, mu_f 3e-4", {"gamma": 0.2, "mu_f": 3e-4}, "the two best rows above together"),
    ("delay 51", {"delay": 51}, "the delay at the dead time + 1, the shortest horizon an action "
     "reaches, in place of the paper's 55: a setting of the plant, not of the default"),
    ("delay 50", {"delay": 50}, "the first horizon at which the action motor learning trains "
     "shows: line 8 fits u[k-1], the action of the previous tick, which reaches y[k + 50]"),
    ("delay 49", {"delay": 49}, "one tick short of it: the future read-out's y[k + 49] does not "
     "depend on the action line 8 fits, so M = W_fr W_ra is a correlation, not its effect"),
]] + [(f"tried: {label}", over, what, "rnn-oscillatory") for label, over, what in [
    ("kappa 0.5", {"kappa": 0.5}, "the stimuli weigh more still"),
    ("gamma 0.5", {"gamma": 0.5}, "the actions weigh more still"),
    ("innovation 0.3", {"innovation": 0.3}, "less of the model error fed back"),
    ("innovation 1", {"innovation": 1.0}, "all of it"),
    ("alpha 0.3", {"alpha": 0.3}, "the perception leans on the prediction"),
    ("alpha 0.8", {"alpha": 0.8}, "on the measurement"),
    ("tau 0.05", {"tau": 0.05}, "a slower reservoir"),
    ("tau 0.2", {"tau": 0.2}, "a faster one"),
    ("lambda_p 0.995", {"lambda_p": 0.995}, "the perception forgets slower"),
    ("lambda_p 0.98", {"lambda_p": 0.98}, "faster"),
    ("lambda_a 0.95", {"lambda_a": 0.95}, "motor learning forgets slower"),
    ("n_r 150", {"n_r": 150}, "a larger reservoir"),
    ("bias 0.1", {"bias": 0.1}, "a larger reservoir bias"),
    ("sigma 1.2", {"sigma": 1.2}, "a more chaotic reservoir"),
    ("leak 0.85", {"leak": 0.85}, "a longer reservoir memory"),
    ("eta 10", {"eta": 10.0}, "a larger initial P"),
    ("eta 0.1", {"eta": 0.1}, "a smaller one"),
    ("babbling 0.3", {"babble_amplitude": 0.3}, "smaller babbling in the warm-up"),
    ("babbling 3", {"babble_amplitude": 3.0}, "larger babbling"),
    ("initial W_pr std 3", {"pr_init_std": 3.0}, "a larger initial perception read-out"),
]]

#: Robustness of the candidates (selection.md): a lagging sensor and a step disturbance on
#: the first ``ROBUSTNESS_SEEDS`` tuning seeds of rnn-oscillatory.
ROBUSTNESS = [("default", {}), ("no widening", FIXED_10), ("+ abs(u) <= 100", LIMIT_100),
              ("no innovation", {"innovation": 0.0}), ("gamma 0.1", {"gamma": 0.1}),
              ("delayed IDRNN, delay 2", {"delay": 2}),
              ("delayed IDRNN, delay 2, abs(u) <= 100", {"delay": 2} | LIMIT_100),
              ("+ abs(u) <= 100, du_max 5", LIMIT_100 | {"du_max": 5.0})]
ROBUSTNESS_SEEDS, SENSOR_POLE, DISTURBANCE, DISTURBANCE_AT = 20, math.exp(-1.0), 0.2, 2000
SELECTION_SEEDS = {"random": 100, "delayed": 70}  # first tuning seeds, per plant group
#: The delayed rows of selection.md and attempts.md that came within a few draws of the default
#: or beat it on the 70 delayed tuning seeds, where a few draws are noise, again on more tuning
#: seeds (all >= 1000, never test seeds), each paired with the default (:data:`DEFAULT_ROW`):
#: selection.md's last section.
MORE_SEEDS_ROWS = ("+ tau 0.15", "delayed: sigma 0.7", "tried: lambda_f 0.995",
                   "tried: mu_f 3e-4", "tried: gamma 0.2", "tried: gamma 0.2, mu_f 3e-4",
                   "tried: delay 51", "tried: delay 50", "dead time: + lambda_p 0.999",
                   "dead time: gamma 3 (default)")
DEFAULT_ROW, MORE_SEEDS = "+ tau by algorithm", range(1070, 1270)
#: Where the pairs of that section are counted: below 0.01 on linear-oscillator, whose draws
#: nearly all end below its bar's 0.05 (the selection chose its tau on 0.01), else the bar's.
PAIRED_AT = {"linear-oscillator": 0.01}

#: Draws with a tiny one-step gain: the seeds in this range (all >= 1000, so never test seeds)
#: whose ``rnn-diverging`` draw has ``|c'b| <`` :data:`SMALL_GAIN`.
SMALL_GAIN, SMALL_GAIN_SEEDS = 0.03, range(1000, 3000)
#: The IDRNN rows of the tiny-gain table: label (of VARIANTS) -> what.
SMALL_GAIN_ROWS = {"default": "default (widening)", "no widening": "range fixed at 10",
                   "limits 100": "range fixed at 100"}


def draw(plant: str, seed: int):
    """The plant ``plant`` as seed ``seed`` draws it in every experiment (its plant stream)."""
    from .. import plants as plant_registry
    from ..seeding import seed_streams

    return plant_registry.make(plant, seed=seed_streams(seed)[0])


def _more_seeds_plants(label: str) -> list[str]:
    """The plants a row of selection.md's more-seeds section runs on: both delayed plants, but
    a row written for one plant's dead time (an attempt that sets the delay, a selection row
    of one plant, as the dead-time form's) only on that plant."""
    selected = {row[0]: list(row[3]) for row in SELECTION}
    if len(selected.get(label, DELAYED)) == 1:
        return selected[label]
    if "delay" not in _overrides(label):
        return list(DELAYED)
    return [a[3] for a in ATTEMPTS if a[0] == label]


def small_gain_seeds(plant: str = "rnn-diverging", seeds=SMALL_GAIN_SEEDS) -> list[int]:
    """The seeds of ``seeds`` whose draw of ``plant`` has ``|c'b| < SMALL_GAIN``."""
    return [s for s in seeds if _one_step_gain(draw(plant, s)) < SMALL_GAIN]


#: Every labelled row's overrides of the default (a label written for two plants, the same).
_OVERRIDES: dict[str, dict] = {}
for _v in VARIANTS + SELECTION + ATTEMPTS:
    _OVERRIDES.setdefault(_v[0], _v[1])


def _overrides(label: str) -> dict:
    return dict(_OVERRIDES.get(label, {"unknown variant": label}))


def _key(row: dict) -> tuple:
    return (row["controller"], row["plant"], int(row["seed"]))


def _load(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["seed"], r["end_tick"] = int(r["seed"]), int(r["end_tick"])
        r["mae_last100"] = float(r["mae_last100"])
        r["ran_away"] = r.get("ran_away") == "True"
        # nan: a row written before runs stored worst_window; collect runs it again
        r["worst_window"] = float(r.get("worst_window") or "nan")
        r["blas"] = r.get("blas") or ""  # the BLAS kernel it ran with; "" before it was kept
    return rows


def _run_key(spec, case) -> str:
    """What a run of ``spec`` on ``case`` depends on besides its seed, as a short fingerprint:
    every parameter its IDRNN runs with (the variant over the default, the case's own, the
    values of its algorithm) and the case's length and burst window."""
    params = provenance.without_neutral(spec.factory.resolved(case))
    return fingerprint(f"{case.plant} {case.steps} ", sorted(params.items()), burst_window(case))


def stale(rows: list[dict]) -> list[tuple[str, str]]:
    """The (variant, plant) groups of stored ``runs.csv`` rows whose ``settings`` is not the
    run key the code makes now (:func:`_run_key`): runs made with other parameters."""
    cases = {c.plant: c for c in CASES}

    def made_with(r):
        label, case = r["controller"], cases.get(r["plant"])
        known = case is not None and label in _OVERRIDES
        return _run_key(spec_for(_overrides(label), label), case) if known else None

    return provenance.stale(rows, lambda r: (r["controller"], r["plant"]), made_with,
                            column="settings")


def collect(out: Path, plan: list[tuple[str, list[int]]], cases, jobs: int) -> list[dict]:
    """Run what ``plan`` (variant label, seeds, optionally the plants) needs and is not yet in
    ``runs.csv``; its rows, one per label, plant and seed.

    A stored run is reused wherever a label runs with the same parameters on the same case and
    seed (:func:`_run_key`), whatever label it was stored under: a change to the default
    reruns only the rows of the algorithm it changes, and a variant that leaves a plant's
    parameters as they are (``kappa=0.1`` on Algorithm 3, whose value it is) runs nothing.
    A run made with another BLAS kernel (another CPU) is reused too; each row keeps its kernel
    (``blas``), and bars.md's round-off section measures what a kernel changes."""
    path = out / "runs.csv"
    loaded = [r for r in _load(path) if not math.isnan(r["worst_window"])]
    stored = {(r["settings"], r["plant"], r["seed"]): r for r in loaded}
    labelled = {_key(r): r for r in loaded}  # written back until the plan relabels them
    kernel = blas_kernel() or "not OpenBLAS"
    planned: list[tuple] = []
    for label, seeds, *only in plan:
        spec = spec_for(_overrides(label), label)
        for case in cases:
            if only and case.plant not in only[0]:
                continue
            key = _run_key(spec, case)
            todo = [s for s in seeds if (key, case.plant, s) not in stored]
            for r in evaluate([case], [spec], todo, jobs) if todo else []:
                stored[(key, case.plant, r["seed"])] = r | {"settings": key, "blas": kernel}
            for s in seeds:
                labelled[(label, case.plant, s)] = (stored[(key, case.plant, s)]
                                                    | {"controller": label})
                planned.append((label, case.plant, s))
            if todo:
                _write_rows(path, list(labelled.values()))
    rows = [labelled[k] for k in dict.fromkeys(planned)]
    _write_rows(path, rows)
    return rows


def _write_rows(path: Path, rows: list[dict]) -> None:
    fields = ["controller", "plant", "seed", "status", "end_tick", "mae_last100", "ran_away",
              "worst_window", "settings", "blas"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        w.writerows(sorted(rows, key=lambda r: (r["controller"], r["plant"], r["seed"])))


def _cell(s: dict) -> str:
    med = "-" if not math.isfinite(s["median"]) else f"{s['median']:.2g}"
    return (f"{med} / {s['below_0.01']:.2f} / {s['below_0.05']:.2f} / {s['diverged']:.2f} / "
            f"{s['burst']:.2f}")


#: What a burst is, and what a cell of :func:`_cell` shows, for the tables' headers.
BURST_TEXT = (f"a mean error above {BURST_FACTOR:g} times it over some {BURST_WINDOW} ticks "
              f"from tick {CASES[0].burst_from} on (`metrics.worst_window`; "
              + ", ".join(f"from {c.burst_from} for `{c.plant}`" for c in CASES
                          if c.burst_from != CASES[0].burst_from)
              + ", where the paper's run converges after about 4000 ticks)")
CELL_TEXT = ("Cells: median error / fraction < 0.01 / < 0.05 / diverged / burst (the fraction of "
             "seeds that end below the bar's threshold, 0.01 or 0.05, and had " + BURST_TEXT
             + ").")


def _summary(group: list[dict], plant: str) -> dict:
    """:func:`~.paper_random.summarise` of a row group of ``plant`` with ``burst``: the
    fraction of its runs that end below the bar's threshold after a burst."""
    burst, _ = _burst_count(group, plant)
    return summarise(group) | {"burst": burst / len(group)}


def _burst_count(group: list[dict], plant: str) -> tuple[int, int]:
    """Of a row group's runs that end below ``plant``'s bar threshold, how many burst, and how
    many there are (:func:`~ideomotor_ctrl.metrics.count_bursts`)."""
    return count_bursts([r["mae_last100"] for r in group], [r["worst_window"] for r in group],
                        threshold=bar_threshold(plant), factor=BURST_FACTOR)


def _group(rows, label, plant, seeds):
    """The rows of ``label`` on ``plant`` for ``seeds``, in seed order."""
    seeds = set(seeds)
    return sorted((r for r in rows if r["controller"] == label and r["plant"] == plant
                   and r["seed"] in seeds), key=lambda r: r["seed"])


def _only_below(first, second, threshold: float) -> tuple[int, int]:
    """Of two row groups of the same seeds in the same order, how many draws end below
    ``threshold`` in ``first`` only, and how many in ``second`` only."""
    a, b = ([r["mae_last100"] < threshold for r in g] for g in (first, second))
    return (sum(x and not y for x, y in zip(a, b, strict=True)),
            sum(y and not x for x, y in zip(a, b, strict=True)))


def bar_status(plant: str, s: dict) -> tuple[str, bool]:
    """The bar of ``plant`` and whether summary ``s`` meets it."""
    med, f01, f05 = BARS[plant]
    parts, ok = [], s["diverged"] == 0.0
    if med is not None:
        parts.append(f"median <= {med:g}")
        ok &= s["median"] <= med
    if f01 is not None:
        parts.append(f"< 0.01 on >= {f01:.0%}")
        ok &= s["below_0.01"] >= f01
    if f05 is not None:
        parts.append(f"< 0.05 on >= {f05:.0%}")
        ok &= s["below_0.05"] >= f05
    return ", ".join(parts + ["none diverged"]), bool(ok)


def run(out: Path, seeds: int | None = None, jobs: int = 2, quick: bool = False) -> list[Path]:
    """Run (what is missing of) the experiment and write its tables; returns the paths."""
    seeds = (2 if quick else 100) if seeds is None else seeds
    if seeds < 1:
        raise ValueError(f"seeds={seeds} must be >= 1")
    test = list(range(seeds))
    tuning = list(TUNING_SEEDS[: 1 if quick else TUNING_REPORT_SEEDS])
    check_disjoint(tuning, test)
    ablation = test[: min(seeds, 1 if quick else ABLATION_SEEDS)]
    cases = [replace(c, steps=600) for c in CASES] if quick else CASES  # past the warm-up
    out = Path(out) / ("quality-quick" if quick else "quality")
    out.mkdir(parents=True, exist_ok=True)
    picked = {group: list(TUNING_SEEDS[: 1 if quick else n])
              for group, n in SELECTION_SEEDS.items()}
    check_disjoint(picked["random"] + picked["delayed"], test)
    plan = [("default", test)] + [(v[0], ablation) for v in VARIANTS[1:]] + [
        ("default", tuning), (CANDIDATE, test, CANDIDATE_PLANTS),
        (DEAD_TIME_ROW, test, ["rnn-delayed"]), (ALGORITHM_3_ROW, test, ["rnn-delayed"])] + [
        (label, picked[group], [p for p in plants if p in members])
        for label, _, _, plants in SELECTION
        for group, members in (("random", RANDOM), ("delayed", DELAYED))
        if set(plants) & set(members)]
    plan += [(label, picked[_group_of(plant)], [plant]) for label, plant
             in [("default", p) for p in _ATTEMPTED] + [(a[0], a[3]) for a in ATTEMPTS]]
    small = small_gain_seeds(seeds=SMALL_GAIN_SEEDS[:60] if quick else SMALL_GAIN_SEEDS)
    plan += [(label, small, ["rnn-diverging"]) for label in SMALL_GAIN_ROWS]
    more = list(MORE_SEEDS[: 1 if quick else None])
    check_disjoint(more, test)
    plan += [(label, more, _more_seeds_plants(label)) for label in (DEFAULT_ROW,) + MORE_SEEDS_ROWS]
    rows = collect(out, plan, cases, jobs)
    cmd = "ideomotor-ctrl reproduce quality" + (" --quick" if quick else f" --seeds {seeds}")
    robust_seeds = list(TUNING_SEEDS[: 1 if quick else ROBUSTNESS_SEEDS])
    robust = _map(lagged_disturbance, [(label, over, s, quick) for label, over in ROBUSTNESS
                                       for s in robust_seeds], jobs)
    delayed_case = next(c for c in cases if c.plant == "rnn-delayed")
    growth = _map(delayed_growth, [(delayed_case, s) for s in test], jobs)
    growth_split = _split(_errors(rows, delayed_case, test), growth, 1.0, 0.05)
    oscillatory = next(c for c in cases if c.plant == "rnn-oscillatory")
    drawn = [(c, test) for c in cases[:3]] + [(oscillatory, picked["random"])]
    flat = iter(_map(draw_share, [(c, s) for c, seeds in drawn for s in seeds], jobs))
    share_entries = [(c, seeds, [next(flat) for _ in seeds]) for c, seeds in drawn]
    share = next(_split(_errors(rows, c, seeds), v, OFF_TARGET, 0.01)  # the bar it misses
                 for c, seeds, v in share_entries if c is oscillatory and seeds is test)
    tuned = share_entries[-1]  # rnn-oscillatory's tuning draws, where OFF_TARGET was chosen
    above = [s for s, v in zip(tuned[1], tuned[2], strict=True) if not v <= OFF_TARGET]
    full_state = _map(full_state_error, [(oscillatory, s) for s in above], jobs)
    other = other_kernel()
    again = other and run_with_kernel(run_job, [(c, spec_for({}, "default"), s) for c in cases
                                                for s in test], other, jobs)
    written = [out / "runs.csv",
               _write_bars(out / "bars.md", rows, cases, test, tuning, cmd, growth_split, share,
                           (other, again)),
               _write_ablation(out / "ablation.md", rows, cases, ablation, cmd),
               _write_selection(out / "selection.md", rows, cases, picked, cmd, robust, more),
               _write_attempts(out / "attempts.md", rows, picked, cmd)]
    diag_seeds = TUNING_SEEDS[: 1 if quick else DIAGNOSIS_SEEDS]
    diag = [(c, s) for c in cases[:3] for s in diag_seeds]
    diagnosis = _write_diagnosis(out / "diagnosis.md", _map(diagnose, diag, jobs), cmd)
    small_case = next(c for c in cases if c.plant == "rnn-diverging")
    oracles = _map(small_gain_oracle, [(small_case, s) for s in small], jobs)
    small_test = small_gain_seeds(seeds=test)
    nepsac = _map(small_gain_nepsac, [(small_case, s) for s in small_test], jobs)
    delayed = _map(diagnose_delayed, [(delayed_case, s) for s in diag_seeds], jobs)
    action_fits = _map(action_model_fit, [(delayed_case, s) for s in diag_seeds], jobs)
    failing = [(replace(c, steps=2 * c.steps), s) for c in cases[:3] for s in test
               if not _row(rows, "default", c.plant, s)["mae_last100"] < 0.05]
    longer = _map(run_job, [(c, spec_for({}, "default"), s) for c, s in failing], jobs)
    with open(diagnosis, "a") as f:
        f.write(_longer_section(rows, failing, longer))
        f.write(_small_gain_section(rows, small, oracles))
        f.write(_small_gain_test_section(rows, small_test, nepsac))
        f.write(_share_section(rows, share_entries, oscillatory, above, full_state))
        f.write(_delayed_section(delayed))
        f.write(_growth_section(rows, delayed_case, test, growth, growth_split))
        f.write(_action_fit_section(delayed_case, action_fits))
    written.append(diagnosis)
    return written


def small_gain_oracle(args) -> tuple[float, float]:
    """The exact one-step inverse's error on a draw with ``|u| <= 10`` and ``<= 100``."""
    case, seed = args
    return tuple(oracle_inverse(draw(case.plant, seed), case.steps, limit)[2]
                 for limit in (10.0, 100.0))


def _row(rows, label, plant, seed) -> dict:
    return next(r for r in rows if (r["controller"], r["plant"], r["seed"]) == (label, plant, seed))


def _outcome(r: dict) -> str:
    """A run's error, and how it ended when that is not a plain finish."""
    how = "ran away" if r["ran_away"] else r["status"]
    return f"{r['mae_last100']:.2g}" + ("" if how == "finished" else f" ({how})")


def _longer_section(rows, failing, longer) -> str:
    """The failing test draws of the random regimes, run on to twice the length."""
    lines = ["", "## Failing test draws of the random regimes, run on", "",
             "Every test seed of the three random regimes whose default run ends at or above "
             "0.05, run again to twice its length: a burst (the output leaves the target and "
             "comes back) looks like a failure at the end of a short run.", "",
             "| plant | seed | error | error, twice as long |", "|---|---|---|---|"]
    for (case, seed), r in zip(failing, longer, strict=True):
        first = _row(rows, "default", case.plant, seed)
        lines.append(f"| {case.plant} | {seed} | {_outcome(first)} | {_outcome(r)} |")
    return "\n".join(lines) + "\n"


def small_gain_nepsac(args) -> tuple:
    """NEPSAC with the true model on a draw: ``(error, max |u|)`` within ``|u| <= 10`` and
    unconstrained (:func:`~ideomotor_ctrl.experiments.oracles.nepsac_error`)."""
    case, seed = args
    return tuple(nepsac_error(draw(case.plant, seed), case.steps, limit)
                 for limit in (10.0, None))


def _small_gain_test_section(rows, seeds, nepsac) -> str:
    """The test draws with a tiny one-step gain: the IDRNN and NEPSAC knowing the plant."""
    lines = ["", "Test seeds with a tiny one-step gain, the draws that decide "
             "'none diverged' for rnn-diverging: the default IDRNN against NEPSAC with the true "
             "model following the sine known ahead (`oracles.nepsac_error`: N2 = dead time "
             "+ 30, Nu = 31, look-ahead), within abs(u) <= 10 and unconstrained (error, "
             "largest abs(u)).", "",
             "| seed | abs(c'b) | IDRNN default | NEPSAC, abs(u) <= 10 | NEPSAC, unconstrained |",
             "|---|---|---|---|---|"]
    for s, ((e10, u10), (e_free, u_free)) in zip(seeds, nepsac, strict=True):
        r = _row(rows, "default", "rnn-diverging", s)
        lines.append(f"| {s} | {_one_step_gain(draw('rnn-diverging', s)):.4f} | "
                     f"{_outcome(r)} | {e10:.2g} ({u10:.3g}) | "
                     f"{e_free:.2g} ({u_free:.3g}) |")
    if not seeds:
        lines.append("| none | | | | |")
    return "\n".join(lines) + "\n"


def _delayed_section(diags) -> str:
    """Why the delayed IDRNN fails on rnn-delayed (:func:`diagnose_delayed`)."""
    lines = ["", "## The delayed IDRNN on rnn-delayed", "",
             f"Tuning seeds {diags[0]['seed']}-{diags[-1]['seed']} (6000 ticks, delay 55, "
             f"dead time 50). Future error: mean abs(W_fr v_r[k] - y[k + 55]) over the last "
             f"{DELAYED_TAIL} ticks. M spread: std(M) / abs(mean M) of M = W_fr W_ra over "
             "them. Oracle: the exact inverse through the dead time with the full state "
             "(`oracle_inverse`, ahead = 51). Predictability: held-out error of predicting "
             "y 55 ticks ahead from 55 lags of y and u and 300 random tanh features, on that "
             "oracle's trajectory with noise 0.1 on u. Hindsight: the in-sample error of the "
             "best linear read-out of y[k + 55] over the same last ticks of the run itself, "
             "fitted knowing them (`hindsight_error`), from v_r[k] alone and with the last 55 "
             f"actions and {HINDSIGHT_Y_LAGS} outputs up to k as well (the dead-time pipeline "
             "the reservoir must otherwise remember). " + _OTHERS_TEXT + " " + _GROWTH_TEXT,
             "",
             "| seed | error | other reservoirs | status | future error | M spread | hindsight "
             "| hindsight + lags | regime | abs(c'b) | oracle (max abs(u)) | predictability "
             "| dead-time growth |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for d in sorted(diags, key=lambda d: -d["error"]):
        lines.append(f"| {d['seed']} | {d['error']:.2g} | {_others(d)} | {d['status']} | "
                     f"{d['future_error']:.2g} | {d['m_spread']:.2g} | {d['hindsight']:.2g} | "
                     f"{d['hindsight_lags']:.2g} | {d['regime']} | "
                     f"{d['cb']:.2f} | {d['oracle']:.2g} ({d['oracle_u']:.2g}) | "
                     f"{d['predictability']:.2g} | {d['growth']:.2g} |")
    for name, group in (("below 0.05", [d for d in diags if d["error"] < 0.05]),
                        ("at or above 0.05", [d for d in diags if not d["error"] < 0.05])):
        if group:
            lines += ["", f"Runs {name}: {len(group)}; median error {_median(group, 'error'):.2g}"
                      f", median future error {_median(group, 'future_error'):.2g}; median M "
                      f"spread {_median(group, 'm_spread'):.2g}; median hindsight "
                      f"{_median(group, 'hindsight'):.2g}, with the lags "
                      f"{_median(group, 'hindsight_lags'):.2g}; oracle above 0.01: "
                      f"{sum(not d['oracle'] < 0.01 for d in group)}; median predictability "
                      f"{_median(group, 'predictability'):.2g}; median dead-time growth "
                      f"{_median(group, 'growth'):.2g}, above 1: "
                      f"{sum(not d['growth'] <= 1 for d in group)}; oscillating free run: "
                      f"{sum(d['regime'] != 'converging' for d in group)}; "
                      + _agreeing(group, 0.05) + "."]
    return "\n".join(lines) + "\n"


_GROWTH_TEXT = ("Dead-time growth: the 2-norm of the product of the plant's state Jacobians "
                "over the 51 ticks an action takes to reach the output, along the exact "
                "inverse's tracking run within abs(u) <= 10, the median over its last 500 of "
                "2000 ticks (`dead_time_growth`): above 1, an error in the predicted state "
                "grows before the action that corrects it arrives.")


def _errors(rows, case, seeds) -> list[float]:
    """The default's errors on ``case``'s draws ``seeds``, as ``bars.md`` counts them."""
    return [_row(rows, "default", case.plant, s)["mae_last100"] for s in seeds]


def _split(errors, values, threshold: float, below: float) -> dict:
    """Runs split by a fact of each draw (``values``, one an error; ``inf`` counts as above)
    at ``threshold``: the draws and those below ``below`` on each side, and the fraction
    below it were every draw at or under the threshold tracked and no more of the others."""
    tracked = [e < below for e in errors]
    over = [not v <= threshold for v in values]
    up = sum(t for t, o in zip(tracked, over, strict=True) if o)
    n_up = sum(over)
    return {"under": len(errors) - n_up, "under_tracked": sum(tracked) - up,
            "over": n_up, "over_tracked": up, "bound": (len(errors) - n_up + up) / len(errors)}


def _fifths(errors, values) -> list[tuple[float, float, list[float]]]:
    """Errors in fifths by ``values`` (one an error; ties keep the errors' order): (lowest
    value, highest value, the errors) for each fifth."""
    order = sorted(zip(values, errors, strict=True), key=lambda pair: pair[0])
    return [(order[idx[0]][0], order[idx[-1]][0], [order[i][1] for i in idx])
            for idx in np.array_split(np.arange(len(order)), 5) if len(idx)]


def _growth_section(rows, case, seeds, growth, split) -> str:
    """The default's error on the test draws of rnn-delayed, by their dead-time growth."""
    lines = ["", f"### The test draws of {case.plant} by dead-time growth", "",
             f"The default's runs on test seeds {seeds[0]}-{seeds[-1]} (`bars.md`), in fifths by "
             "the draw's dead-time growth. " + _GROWTH_TEXT, "",
             "| dead-time growth | draws | below 0.05 | median error |", "|---|---|---|---|"]
    for lo, hi, e in _fifths(_errors(rows, case, seeds), growth):
        lines.append(f"| {lo:.2g} - {hi:.2g} | {len(e)} | {np.mean(np.array(e) < 0.05):.2f} | "
                     f"{np.median(e):.2g} |")
    b = split
    lines += ["", f"Growth at most 1: {b['under']} draws, {b['under_tracked']} below "
              f"0.05; above 1: {b['over']} draws, {b['over_tracked']} below 0.05. Were "
              f"every draw with growth at most 1 tracked, and no more of the others, "
              f"{b['bound']:.2f} of the draws would be below 0.05 (the bar: "
              f"{BARS[case.plant][2]:.2f})."]
    return "\n".join(lines) + "\n"


_SHARE_TEXT = ("Off-target share: the share of the exact one-step inverse's action (with the "
               "full state, within abs(u) <= 10, `oracle_inverse`) over its last 1000 of 3000 "
               "ticks that is not a sine at the target's period, the variance left after a "
               "least-squares fit of a constant and that sine (`off_target_share`; inf where "
               "the exact inverse itself misses by 0.01 or more). The exact inverse holds the "
               "output on the target, so what the plant does beyond it shows in the action "
               "alone: above the threshold, tracking needs an action that cancels a motion of "
               "the plant's own, which the output does not show when tracking is exact.")


def _share_section(rows, entries, case, above, full_state) -> str:
    """The default's error on draws of the random regimes by their off-target share
    (:func:`~.oracles.off_target_share`) against :data:`OFF_TARGET`: ``entries`` are
    ``(case, seeds, shares)``, the test draws of each regime and the tuning draws the
    threshold was chosen on; and on those tuning draws above it (``above``), the default
    given the plant's full state (``full_state``, :func:`full_state_error`)."""
    th = f"{OFF_TARGET:g}"
    lines = ["", "## The draws of the random regimes by off-target share", "",
             f"The default's runs by the draw's off-target share, split at {th} (chosen on "
             "tuning seeds of rnn-oscillatory, the last row) and in fifths. " + _SHARE_TEXT, "",
             f"| plant | seeds | share at most {th}: draws, below 0.01 | above {th}: draws, "
             "below 0.01 | below 0.01 by fifths of the share (their ranges) | were all at "
             f"most {th} tracked, below 0.01 | bar |", "|---|---|---|---|---|---|---|"]
    for c, seeds, shares in entries:
        errors = _errors(rows, c, seeds)
        b = _split(errors, shares, OFF_TARGET, 0.01)
        fifths = ", ".join(f"{np.mean(np.array(e) < 0.01):.2f} ({lo:.2g} - {hi:.2g})"
                           for lo, hi, e in _fifths(errors, shares))
        lines.append(f"| {c.plant} | {seeds[0]}-{seeds[-1]} | {b['under']}, "
                     f"{b['under_tracked']} | {b['over']}, {b['over_tracked']} | {fifths} | "
                     f"{b['bound']:.2f} | {BARS[c.plant][1]:.2f} |")
    if above:
        alone = sum(e < 0.01 for e in _errors(rows, case, above))
        seen = sum(e < 0.01 for e in full_state)
        lines += ["", f"Whether seeing the motion would do: on the {len(above)} tuning "
                  f"draws of {case.plant} above {th}, the default given the plant's full state "
                  "besides its output (`plants.StateOutput`, the output alone controlled) is "
                  f"below 0.01 on {seen}, against {alone} with the output alone."]
    return "\n".join(lines) + "\n"


def _small_gain_section(rows, seeds, oracles) -> str:
    def err(label, s):
        return _outcome(_row(rows, label, "rnn-diverging", s))

    lines = ["", f"## Draws with a tiny one-step gain (rnn-diverging, abs(c'b) < {SMALL_GAIN})",
             "", f"Every seed {SMALL_GAIN_SEEDS.start}-{SMALL_GAIN_SEEDS.stop - 1} whose "
             "rnn-diverging draw has a one-step gain this small (about 1 % of draws): the exact "
             "one-step inverse with the full state (`oracle_inverse`) with actions limited to "
             "10 and to 100, and the IDRNN: the default (abs(u) <= 10 to start, widening "
             "where the action holds a limit), its range fixed at 10 (`widen_after=0`) and "
             "fixed at 100 from the start.", "",
             "| seed | oracle, abs(u) <= 10 | oracle, abs(u) <= 100 | "
             + " | ".join(f"IDRNN, {what}" for what in SMALL_GAIN_ROWS.values()) + " |",
             "|---|---|---|" + "---|" * len(SMALL_GAIN_ROWS)]
    for s, (o10, o100) in zip(seeds, oracles, strict=True):
        lines.append(f"| {s} | {o10:.2g} | {o100:.2g} | "
                     + " | ".join(err(label, s) for label in SMALL_GAIN_ROWS) + " |")
    if seeds:
        summary = {what: _summary([_row(rows, label, "rnn-diverging", s) for s in seeds],
                                  "rnn-diverging")
                   for label, what in SMALL_GAIN_ROWS.items()}
        lines += ["", "Over these draws (median / < 0.01 / < 0.05 / diverged / burst): "
                  + "; ".join(
            f"{what}: {_cell(s)}" for what, s in summary.items()) + "."]
    return "\n".join(lines) + "\n"


def _map(fn, args, jobs):
    if jobs > 1 and len(args) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(jobs) as pool:
            return list(pool.map(fn, args))
    return [fn(a) for a in args]


def _diagnosed_run(case, seed, record, reservoir_seed: int | None = None, *,
                   full_state: bool = False):
    """The default IDRNN's run of ``case`` on ``seed`` with diagnostics and ``record``ed
    signals; returns the controller, the run and the draw (plants keep no state of a run).
    ``reservoir_seed``: the controller's stream of that seed instead (another draw of the
    IDRNN's fixed weights on the same plant draw).  ``full_state``: the draw's state measured
    beside its output (:class:`~ideomotor_ctrl.plants.StateOutput`), the output alone
    controlled."""
    from threadpoolctl import threadpool_limits

    from ..plants import StateOutput
    from ..seeding import seed_streams
    from ..simulate import simulate
    from ..targets import sine
    from .paper_random import IDRNNFactory

    plant = draw(case.plant, seed)
    params = (("diagnostics", 10**9),)
    if full_state:
        plant = StateOutput(plant)
        params += (("n_y", plant.n_y), ("controlled", (0,)))
    stream = seed_streams(seed if reservoir_seed is None else reservoir_seed)[1]
    ctrl = IDRNNFactory(params)(case, plant, stream)
    with threadpool_limits(limits=1):
        run = simulate(plant, ctrl, sine(period=100), case.steps, record=record)
    return ctrl, run, plant


#: Other reservoirs on the same draw: the IDRNN's weights drawn from the controller stream of
#: ``seed + offset`` (tuning side: the diagnosis seeds are >= 1000).
OTHER_RESERVOIRS = (500, 1000)


def _other_reservoirs(case, seed) -> list[float]:
    """The default's errors on the draw of ``seed`` with the other reservoirs
    (:data:`OTHER_RESERVOIRS`): does a failure follow the plant or the network?"""
    return [_diagnosed_run(case, seed, (), seed + off)[1].mae(last=100)
            for off in OTHER_RESERVOIRS]


def _one_step_gain(plant) -> float:
    return float(abs((plant.C @ plant.B)[0, 0]))


def diagnose(args) -> dict:
    """One run of the default with diagnostics; the facts of its draw and of its failure."""
    from ..plants.random_rnn import regime

    case, seed = args
    ctrl, run, plant = _diagnosed_run(case, seed, ("motor_gain", "action_range"))
    w = ctrl.warmup
    M = run.signals["motor_gain"][w:, 0]
    u, (low, high) = run.u[w:, 0], run.signals["action_range"][w:].T
    limit = float(ctrl.u_start[0])  # the range the IDRNN starts with
    _, _, oracle = oracle_inverse(plant, case.steps, limit)
    y_id, u_id, _ = oracle_inverse(plant, 4000, limit, noise=0.1)
    return {"oracle": oracle, "predictability": predictability(y_id, u_id),
            "plant": case.plant, "seed": seed, "cb": _one_step_gain(plant),
            "regime": regime(plant),
            "error": run.mae(last=100), "status": run.status, "u_max": float(np.abs(u).max()),
            "at_limit": float(np.mean((u >= high - 1e-3 * np.abs(high))
                                      | (u <= low + 1e-3 * np.abs(low)))),
            "widened": bool(high[-1] > high[0] or low[-1] < low[0]),
            "others": _other_reservoirs(case, seed),
            "m_sign_changes": int(np.sum(np.diff(np.sign(M)) != 0)),
            "m_min": float(np.abs(M).min())}


#: The ticks at the end of a delayed run that :func:`diagnose_delayed` looks at.
DELAYED_TAIL = 1000


def diagnose_delayed(args) -> dict:
    """One run of the default delayed IDRNN (Algorithm 3, with the paper's delta, not the
    default's Algorithm 2 through the dead time) with diagnostics, and the facts of its draw.

    Over the last :data:`DELAYED_TAIL` ticks: the future read-out's error (``W_fr v_r[k]``
    against the ``y[k + delay]`` it predicts) and the spread of the motor gain
    ``M = W_fr W_ra`` (its std over its mean's magnitude: near 0 when the loop has settled).
    Of the draw: the exact inverse through the input delay (:func:`oracle_inverse` with
    ``ahead`` = dead time + 1) and how predictable ``y`` is ``delay`` ticks ahead
    (:func:`predictability` on that oracle's trajectory with noise 0.1 on ``u``).  Also the
    hindsight fit of the run's own future (:func:`_hindsight`), the errors with other
    reservoirs (:func:`_other_reservoirs`) and the draw's error growth over the dead time
    (:func:`~.oracles.dead_time_growth`); the tail's facts are ``inf`` for a run that ended
    early.
    """
    from ..plants.random_rnn import regime

    case, seed = args
    case = replace(case, dead_time=0)  # Algorithm 3, the paper's delayed IDRNN
    ctrl, run, plant = _diagnosed_run(case, seed, ("motor_gain", "future", "reservoir"))
    d = ctrl.delay
    tail = min(DELAYED_TAIL, case.steps - d - d)  # room for d lags of u before the tail
    finished = run.end_tick == case.steps
    y, u, future = run.y[:, 0], run.u[:, 0], run.signals["future"][:, 0]
    tail_facts = dict.fromkeys(("future_error", "m_spread", "hindsight", "hindsight_lags"),
                               math.inf)
    if finished:
        M = run.signals["motor_gain"][-tail:, 0]
        tail_facts = {"future_error": float(np.mean(np.abs(future[-tail - d : -d] - y[-tail:]))),
                      "m_spread": float(M.std() / abs(M.mean())),
                      **_hindsight(run.signals["reservoir"], u, y, d, tail)}
    limit, ahead = float(ctrl.u_start[0]), plant.delay + 1
    _, u_oracle, oracle = oracle_inverse(plant, case.steps, limit, ahead=ahead)
    y_id, u_id, _ = oracle_inverse(plant, min(4000, case.steps), limit, noise=0.1, ahead=ahead)
    return {"plant": case.plant, "seed": seed, "error": run.mae(last=100),
            "status": run.status, "cb": _one_step_gain(plant.inner),
            "regime": regime(plant.inner), **tail_facts,
            "others": _other_reservoirs(case, seed),
            "oracle": oracle, "oracle_u": float(np.abs(u_oracle).max()),
            "predictability": predictability(y_id, u_id, ahead=d, u_lags=d),
            "growth": dead_time_growth(plant, u_limit=limit)}


def draw_share(args) -> float:
    """:func:`~.oracles.off_target_share` of a draw, within the default's starting range."""
    case, seed = args
    return off_target_share(draw(case.plant, seed), u_limit=DEFAULT["u_start"])


def full_state_error(args) -> float:
    """The default IDRNN on a draw given the plant's full state besides its output
    (:class:`~ideomotor_ctrl.plants.StateOutput`, the output alone controlled): the error as
    in ``bars.md``, ``inf`` for a run that did not finish or runs away."""
    case, seed = args
    return _bars_error(_diagnosed_run(case, seed, (), full_state=True)[1])


def _bars_error(run) -> float:
    """A run's error as ``bars.md`` counts it: ``inf`` where it did not finish or runs away."""
    from ..metrics import running_away

    if not run.finished or running_away(run.tracked, run.r):
        return math.inf
    return run.mae(last=100)


def delayed_growth(args) -> float:
    """:func:`~.oracles.dead_time_growth` of a draw, within the default's starting range."""
    case, seed = args
    return dead_time_growth(draw(case.plant, seed), u_limit=DEFAULT["u_start"])


#: The stds of the action weights ``W_ra`` :func:`action_model_fit` tries: Algorithm 2's 0.3
#: to past the dead-time form's 3.
ACTION_STDS = (0.3, 1.0, 3.0, 10.0)
#: The first tick of its fit: past the warm-up and the first convergence (half the run, in a
#: shorter one).
FIT_FROM = 1000


def _fit_from(steps: int) -> int:
    return min(FIT_FROM, steps // 2)


def action_model_fit(args) -> dict:
    """How well a reservoir driven by the actions alone could model the output of a draw with
    a dead time, by the std of its action weights: the default's run of ``case`` on ``seed``
    (through the dead time, where the perception is rolled on its own predictions), then the
    run's own reservoir with its stimuli input cut and ``W_ra`` rescaled to each std of
    :data:`ACTION_STDS`, driven by the action the plant acts on, ``u[k - 1 - dead_time]``;
    for each, the in-sample error of the best linear read-out of ``y[k]`` from ``FIT_FROM``
    on (half the run in a shorter one; :func:`~.oracles.hindsight_error`).  Large where
    ``y`` is not a function of the actions' history that this reservoir can form, whatever
    the perception learns."""
    from ..reservoir import Reservoir

    case, seed = args
    ctrl, run, _ = _diagnosed_run(case, seed, ())
    res, n_y, lag = ctrl.reservoir, ctrl.n_y, 1 + case.dead_time
    u, y = run.u, run.tracked[:, 0]
    fits = []
    for std in ACTION_STDS:
        W_in = res.W_in.copy()
        W_in[:, :n_y] = 0.0
        W_in[:, n_y:] *= std / ctrl.gamma
        model = Reservoir(res.W_rr, W_in, leak=res.leak, tau=res.tau, bias=res.bias)
        v, states = np.zeros(res.n_r), np.empty((len(y), res.n_r))
        inputs = np.zeros(W_in.shape[1])
        for k in range(len(y)):
            inputs[n_y:] = u[k - lag] if k >= lag else 0.0
            states[k] = v = model.step(v, inputs)
        start = _fit_from(len(y))
        fits.append(hindsight_error(states[start:], y[start:]))
    return {"seed": seed, "error": _bars_error(run), "fits": fits}


def _action_fit_section(case, fits) -> str:
    """The fits of :func:`action_model_fit` on ``case``'s diagnosis draws, by the std."""
    seeds = [f["seed"] for f in fits]
    lines = ["", f"### {case.plant}: how well its actions alone model the output", "",
             f"The default's runs on tuning seeds {seeds[0]}-{seeds[-1]}, each with its "
             "reservoir's stimuli input cut and the action weights W_ra rescaled to a std, "
             f"driven by the action the plant acts on, u[k - {1 + case.dead_time}]; cells: "
             f"the median over the draws of the in-sample error of the best linear read-out "
             f"of y[k] over ticks {_fit_from(case.steps)}-{case.steps} (`action_model_fit`). The "
             "dead-time form's reservoir takes the actions and its own predictions, never y "
             "(alpha 0), as it is rolled on them: with the predictions cut too, this is what "
             "a read-out of it could do at best on the run's own ticks.", "",
             "| W_ra std | draws the default tracks (< 0.05) | the others | all |",
             "|---|---|---|---|"]
    tracked = [f["error"] < 0.05 for f in fits]
    for i, std in enumerate(ACTION_STDS):
        cells = []
        for group in ([f for f, t in zip(fits, tracked, strict=True) if t],
                      [f for f, t in zip(fits, tracked, strict=True) if not t], fits):
            cells.append(f"{np.median([f['fits'][i] for f in group]):.2g} ({len(group)})"
                         if group else "-")
        lines.append(f"| {std:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


#: The output lags the hindsight fit of :func:`diagnose_delayed` adds (and ``delay`` of ``u``).
HINDSIGHT_Y_LAGS = 20


def _hindsight(reservoir, u, y, d: int, tail: int) -> dict:
    """How well ``y[k + d]`` over the last ``tail`` ticks could have been predicted, knowing
    it (:func:`~.oracles.hindsight_error`): from the reservoir state ``v_r[k]`` (what
    ``W_fr`` reads), and from it with the last ``d`` actions and ``HINDSIGHT_Y_LAGS``
    outputs up to ``k`` (the dead-time pipeline the reservoir must otherwise remember)."""
    from numpy.lib.stride_tricks import sliding_window_view as windows

    ks = np.arange(len(y) - d - tail, len(y) - d)
    X, target = reservoir[ks], y[ks + d]
    lags = np.hstack([windows(u, d)[ks - d + 1], windows(y, HINDSIGHT_Y_LAGS)
                      [ks - HINDSIGHT_Y_LAGS + 1]])
    return {"hindsight": hindsight_error(X, target),
            "hindsight_lags": hindsight_error(np.hstack([X, lags]), target)}


def _header(title: str, cmd: str, text: str) -> list[str]:
    """The first lines of every table this experiment writes."""
    return [f"# {title}", "", f"Generated by `{cmd}`; do not edit by hand. {text}", ""]


def _write_diagnosis(path, diags, cmd) -> Path:
    lines = _header(
        "Why runs fail: the default IDRNN's runs on tuning seeds, with diagnostics", cmd,
        "|c'b|: the draw's one-step gain (the "
        "instantaneous IDRNN inverts the plant one tick ahead). Regime: the draw's free run "
        "(`plants.random_rnn.regime`). After the warm-up: the largest |u|, the fraction of "
        "ticks at a limit of the action range in use (abs(u) <= 10 to start, widened where "
        "the action held a limit), sign changes of M = W_pr W_ra and its smallest |M|. "
        "Oracle: the error of the exact one-step inverse with the full state and the "
        "starting action limit, 10 (`oracle_inverse`). Predictability: held-out error of "
        "predicting y[k] from 6 lags of y and u and 300 random tanh features of them, on "
        "the oracle's trajectory with noise 0.1 on u (`predictability`). " + _OTHERS_TEXT) + [
        "| plant | seed | error | other reservoirs | status | abs(c'b) | regime | max abs(u) "
        "| at limit | M sign changes | min abs(M) | oracle | predictability |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for d in sorted(diags, key=lambda d: (d["plant"], -d["error"])):
        lines.append(f"| {d['plant']} | {d['seed']} | {d['error']:.2g} | {_others(d)} | "
                     f"{d['status']} | {d['cb']:.2f} | {d['regime']} | {d['u_max']:.2g} | "
                     f"{d['at_limit']:.2f} | {d['m_sign_changes']} | {d['m_min']:.2g} | "
                     f"{d['oracle']:.2g} | {d['predictability']:.2g} |")
    ok = [d for d in diags if d["error"] < 0.01]
    bad = [d for d in diags if not d["error"] < 0.01]
    for name, group in (("below 0.01", ok), ("at or above 0.01", bad)):
        if group:
            lines.append("")
            lines.append(f"Runs {name}: {len(group)}; median abs(c'b) "
                         f"{_median(group, 'cb'):.2f}; oscillating or "
                         f"diverging free run: {sum(d['regime'] != 'converging' for d in group)}"
                         f"; at the action limit on > 1 % of ticks: "
                         f"{sum(d['at_limit'] > 0.01 for d in group)}; range widened: "
                         f"{sum(d['widened'] for d in group)}; M changed sign: "
                         f"{sum(d['m_sign_changes'] > 0 for d in group)}; oracle above 0.01: "
                         f"{sum(not d['oracle'] < 0.01 for d in group)}; median "
                         f"predictability {_median(group, 'predictability'):.2g}; "
                         + _agreeing(group, 0.01) + ".")
    lines += ["", "Failures by predictability of the draw (quartiles over all runs above, from the "
              "most to the least predictable): "
              + ", ".join(f"{q}: {f}/{n} failed" for q, f, n in _by_quartile(diags)) + "."]
    path.write_text("\n".join(lines) + "\n")
    return path


_OTHERS_TEXT = ("Other reservoirs: the error with the IDRNN's fixed weights drawn from the "
                "controller streams of seed + " + " and seed + ".join(map(str, OTHER_RESERVOIRS))
                + ", on the same plant draw (`_other_reservoirs`).")


def _others(d) -> str:
    return ", ".join(f"{e:.2g}" for e in d["others"])


def _agreeing(group, bar: float) -> str:
    """How many runs of ``group`` the other reservoirs put on the same side of ``bar``."""
    same = sum(all((e < bar) == (d["error"] < bar) for e in d["others"]) for d in group)
    return (f"the {len(OTHER_RESERVOIRS)} other reservoirs on the same side of {bar:g}: "
            f"{same}")


def _median(group, key) -> float:
    return float(np.median([d[key] for d in group]))


def _by_quartile(diags) -> list[tuple[str, int, int]]:
    """(quartile label, failures at or above 0.01, runs) by the draws' predictability."""
    order = sorted(diags, key=lambda d: d["predictability"])
    parts = np.array_split(np.arange(len(order)), 4)
    return [(f"Q{i + 1}", sum(not order[j]["error"] < 0.01 for j in idx), len(idx))
            for i, idx in enumerate(parts) if len(idx)]


def _bound_text(split: dict, bar: float) -> str:
    """What tracking every draw on the easy side of a :func:`_split` would give, against the
    fraction ``bar`` the bar asks for."""
    if split["under_tracked"] == split["under"]:
        lacks = ", so what the bar lacks must come from the draws above it"
        return (f"every one of the others is tracked ({split['bound']:.2f} of the test draws "
                f"in all){lacks if split['bound'] < bar else ''}")
    return f"were all the others tracked, {split['bound']:.2f} of the test draws would be"


def _write_bars(path, rows, cases, test, tuning, cmd, growth, share, roundoff) -> Path:
    lines = _header(
        "The default IDRNN against the bars of issue 3", cmd,
        f"Test seeds 0-{test[-1]} (never used for "
        f"tuning), tuning seeds {tuning[0]}-{tuning[-1]}. Cells: median error / fraction of "
        "seeds < 0.01 / < 0.05 / diverged / burst (the burst column's count as a fraction of "
        "the seeds); error = mean |y - r| over the last 100 ticks "
        "(3000-tick runs, 6000 for `rnn-delayed`); diverged = ended early or running away at "
        "the end (`metrics.running_away`), as `reproduce random-networks`. Burst: of the "
        "test runs that end below the bar's threshold (0.01, or 0.05 where the bar has no "
        "0.01), how many had " + BURST_TEXT + ": the error at the end does not show it.") + [
        f"Default preset: {spec_for(DEFAULT).settings} (None: the value of its algorithm, "
        f"presets.BY_ALGORITHM = {BY_ALGORITHM}). On "
        + ", ".join(f"{c.plant}, Algorithm 2 through its dead time of {c.dead_time} ticks "
                    f"(dead_time={c.dead_time}) in place of the paper's Algorithm 3 with "
                    f"delta {c.delay} (ablation.md's row 'Algorithm 3')"
                    for c in cases if c.dead_time) + ".",
        "",
        "| plant | test seeds | test | bar | bar met | burst | tuning seeds | tuning |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for c in cases:
        g = _group(rows, "default", c.plant, test)
        gt = _group(rows, "default", c.plant, tuning)
        s = _summary(g, c.plant)
        bar, ok = bar_status(c.plant, s)
        burst = "{} of {}".format(*_burst_count(g, c.plant))
        lines.append(f"| {c.plant} | {len(g)} | {_cell(s)} | {bar} | {'yes' if ok else 'NO'} "
                     f"| {burst} | {len(gt)} | {_cell(_summary(gt, c.plant)) if gt else '-'} |")
    lines += ["", "What else was tried on the bars the default once missed, one change at a time, "
              "is in attempts.md, and why runs fail in diagnosis.md. On rnn-oscillatory, "
              f"{share['over']} of the {len(test)} test draws are tracked exactly only by an "
              f"action of which more than {OFF_TARGET:.0%} (of its variance) is not a sine at "
              "the target's period "
              f"(`oracles.off_target_share` above {OFF_TARGET:g}) and {share['over_tracked']} of "
              f"them are below 0.01, against {share['under_tracked']} of the other "
              f"{share['under']}; " + _bound_text(share, BARS["rnn-oscillatory"][1])
              + " (diagnosis.md, the draws of the "
              "random regimes by off-target share). On rnn-delayed, "
              f"{growth['over']} of the {len(test)} test draws grow a state error over the "
              f"dead time (`oracles.dead_time_growth` above 1) and {growth['over_tracked']} of "
              f"them are below 0.05; " + _bound_text(growth, BARS["rnn-delayed"][2])
              + " (diagnosis.md, the test draws by dead-time growth)."]
    over = _overrides(CANDIDATE)
    cand = [(c, _group(rows, CANDIDATE, c.plant, test)) for c in cases
            if c.plant in CANDIDATE_PLANTS]
    if any(g for _, g in cand):
        lines += ["", f"Candidate not adopted ({CANDIDATE}: "
                  + ", ".join(f"{k}={v:g}" for k, v in over.items() if k not in ALGORITHM_3)
                  + ", with Algorithm 3 on rnn-delayed"
                  + "; chosen on tuning seeds 1000-1008 of rnn-delayed, see ablation.md for the "
                  "other plants), on the same test seeds:", "",
                  "| plant | test seeds | test | bar met |", "|---|---|---|---|"]
        for c, g in cand:
            if g:
                s = _summary(g, c.plant)
                lines.append(f"| {c.plant} | {len(g)} | {_cell(s)} | "
                             f"{'yes' if bar_status(c.plant, s)[1] else 'NO'} |")
    lines += _delayed_sections(rows, cases, test)
    path.write_text("\n".join(lines + _roundoff_section(rows, cases, test, *roundoff)) + "\n")
    return path


def _paired_section(rows, test, label: str, intro: str) -> list[str]:
    """``label`` on rnn-delayed's test seeds, paired with the default, after ``intro``."""
    g = _group(rows, label, "rnn-delayed", test)
    if not g:
        return []
    base = _group(rows, "default", "rnn-delayed", test)
    threshold = bar_threshold("rnn-delayed")
    gained, lost = _only_below(g, base, threshold)
    s = _summary(g, "rnn-delayed")
    return ["", f"{intro}, on the same test seeds; pairs: the draws below {threshold:g} with it "
            "only / with the default only:", "",
            "| plant | test seeds | test | pairs | bar met |", "|---|---|---|---|---|",
            f"| rnn-delayed | {len(g)} | {_cell(s)} | {gained} / {lost} | "
            f"{'yes' if bar_status('rnn-delayed', s)[1] else 'NO'} |"]


def _delayed_sections(rows, cases, test) -> list[str]:
    """The paper's Algorithm 3 (:data:`ALGORITHM_3`) and :data:`DEAD_TIME_ROW` on rnn-delayed's
    test seeds, each paired with the default."""
    case = next((c for c in cases if c.plant == "rnn-delayed"), None)
    if case is None:
        return []
    setting = ", ".join(f"{k}={v}" for k, v in _overrides(DEAD_TIME_ROW).items()
                        if k not in ALGORITHM_3)
    return _paired_section(
        rows, test, ALGORITHM_3_ROW, f"The paper's delayed IDRNN, Algorithm 3 with delta "
        f"{case.delay}, in place of the default's Algorithm 2 through the dead time (ablation.md's "
        f"row '{ALGORITHM_3_ROW}'; the default on rnn-delayed until the dead-time form)"
    ) + _paired_section(
        rows, test, DEAD_TIME_ROW, f"A setting of the plant, not adopted ({DEAD_TIME_ROW}: "
        f"{setting} with Algorithm 3, the dead time + 1 in place of the paper's {case.delay}: "
        "the delayed row best on both sets of tuning seeds, selection.md's last section)")


def _roundoff_section(rows, cases, test, other: str | None, again: list | None) -> list[str]:
    """bars.md's round-off section: the default's stored test runs against ``again``, the same
    runs (cases by test seeds) with the BLAS kernel ``other`` (:mod:`.roundoff`)."""
    from collections import Counter

    stored = {c.plant: _group(rows, "default", c.plant, test) for c in cases}
    kernels = Counter(r["blas"] or "unrecorded" for g in stored.values() for r in g)
    used = ", ".join(f"{k} {n}" for k, n in sorted(kernels.items()))
    if not again:
        return ["", "Round-off: not measured, numpy's BLAS takes no other kernel here "
                f"(`experiments.roundoff`). The runs above by BLAS kernel: {used}."]
    lines = ["", "## Round-off", "",
             f"The default's test runs again with OpenBLAS's {other} kernel in place of the "
             f"one each run above used (by kernel: {used}; `experiments.roundoff`): the last "
             "bits of every product differ, as on another CPU. On the other side: the draws "
             "that end below the bar's threshold with one kernel and not with the other; "
             "relative difference: of the error, the median over the draws.", "",
             f"| plant | below the threshold | with {other} | on the other side | "
             f"relative difference | bar met with {other} |", "|---|---|---|---|---|---|"]
    flat = iter(again)
    for c in cases:
        mine, th = [next(flat) for _ in test], bar_threshold(c.plant)
        a = np.array([r["mae_last100"] for r in stored[c.plant]], dtype=float)
        b = np.array([r["mae_last100"] for r in mine], dtype=float)
        both = np.isfinite(a) & np.isfinite(b) & (a > 0)
        rel = np.median(np.abs(a - b)[both] / a[both]) if both.any() else math.nan
        lines.append(f"| {c.plant} | {int(np.sum(a < th))} of {len(a)} | {int(np.sum(b < th))} "
                     f"| {sum(_only_below(stored[c.plant], mine, th))} | {rel:.1g} | "
                     f"{'yes' if bar_status(c.plant, _summary(mine, c.plant))[1] else 'NO'} |")
    return lines


def lagged_disturbance(args) -> dict:
    """One rnn-oscillatory run behind a lagging sensor with a step input disturbance.

    The IDRNN sees ``y_m[k+1] = p y_m[k] + (1 - p) y[k+1]`` (``p = SENSOR_POLE``: the sensor
    ``1 / (s + 1)`` sampled at the tick) and tracks the paper's sine with it (fed ``preview``
    ticks ahead, as ``simulate`` does: the delayed form's ``delay``); from tick
    ``DISTURBANCE_AT`` on, ``DISTURBANCE`` is added to the action at the plant's input (the
    loop of the teaching example ``docs/examples/idrnn_interconnection.py`` in plain numpy, but
    its sampled sensor answers a tick later still, ``y_m[k+1]`` from ``y[k]``).  Returns the
    mean ``|y_m - r|`` over the 500 ticks before the disturbance and the last 500.
    """
    from threadpoolctl import threadpool_limits

    from ..controllers.base import ControllerFault
    from ..seeding import seed_streams
    from .paper_random import IDRNNFactory

    label, over, seed, quick = args
    steps, at = (1200, 700) if quick else (3000, DISTURBANCE_AT)
    plant = draw("rnn-oscillatory", seed)
    ctrl = IDRNNFactory(tuple(over.items()))(CASES[1], plant, seed_streams(seed)[1])
    x = plant.x0.copy()
    y_m, errors = plant.output(x)[0], np.full(steps, math.inf)
    with threadpool_limits(limits=1):
        for k in range(steps):
            errors[k] = abs(y_m - math.sin(2 * math.pi * k / 100))
            try:
                u = ctrl.step([y_m], [math.sin(2 * math.pi * (k + ctrl.preview) / 100)])
            except ControllerFault:
                break
            x = plant.update(x, u + (DISTURBANCE if k >= at else 0.0))
            y_m = SENSOR_POLE * y_m + (1.0 - SENSOR_POLE) * plant.output(x)[0]
            if not abs(y_m) < 1e6:
                break
    return {"label": label, "seed": seed, "before": float(errors[at - 500 : at].mean()),
            "after": float(errors[-500:].mean())}


def _write_selection(path, rows, cases, picked, cmd, robust, more) -> Path:
    lines = _header(
        "How the default was chosen: one remedy at a time, on tuning seeds only", cmd,
        "Tuning seeds "
        f"{picked['random'][0]}-{picked['random'][-1]} for the three random regimes, "
        f"{picked['delayed'][0]}-{picked['delayed'][-1]} for the delayed plants (disjoint from "
        "the test seeds of bars.md and ablation.md). Each row adds one change to the row "
        "above, but the abs(u) <= 100 rows change the default's limits (the first for both "
        "algorithms; the rows above '+ widening range' keep the range at 10, the rows above "
        "'+ P_a trace cap' leave P_a unbounded and the rows above '+ tau 0.15' keep the "
        "paper's tau 0.1, as the defaults of their time did) and the "
        "delayed rows change the default of Algorithm 3, which rnn-delayed ran until the "
        "'dead time' rows: Algorithm 2 through the plant's dead time, rnn-delayed's default. "
        + CELL_TEXT) + [
        "| step | what | " + " | ".join(c.plant for c in cases) + " |",
        "|---|---|" + "---|" * len(cases),
    ]
    for label, _, what, _ in SELECTION:
        cells = []
        for c in cases:
            seeds = picked[_group_of(c.plant)]
            g = _group(rows, label, c.plant, seeds)
            cells.append(_cell(_summary(g, c.plant)) if g else "-")
        lines.append(f"| {label} | {what} | " + " | ".join(cells) + " |")
    seeds = sorted({d["seed"] for d in robust})
    lines += ["", "## Robustness: a lagging sensor and a step disturbance", "",
              f"rnn-oscillatory, tuning seeds {seeds[0]}-{seeds[-1]}, the IDRNN fed the output "
              f"through the sensor 1/(s + 1) sampled at the tick (pole {SENSOR_POLE:.3f}), a "
              f"step {DISTURBANCE:g} added to the action from tick {DISTURBANCE_AT} "
              "(`lagged_disturbance`). The sensor delays the action's effect by a tick, which "
              "Algorithm 2's one-step inverse does not model (its tiny apparent one-step gain "
              "asks for large actions, which the limit cuts); the delayed rows are Algorithm 3 "
              "with delay 2, the form meant for such loops; the last row keeps the wide range "
              "but limits the action's change per tick (du_max). "
              "Cells: fraction of seeds with mean |y_m - r| < 0.05 "
              "over the 500 ticks before the disturbance / over the last 500 (median of the "
              "latter).", "", "| candidate | before | after (median) |", "|---|---|---|"]
    for label, _ in ROBUSTNESS:
        g = [d for d in robust if d["label"] == label]
        before = np.mean([d["before"] < 0.05 for d in g])
        after = np.mean([d["after"] < 0.05 for d in g])
        lines.append(f"| {label} | {before:.2f} | {after:.2f} "
                     f"({float(np.median([d['after'] for d in g])):.2g}) |")
    delayed = [c for c in cases if c.plant in DELAYED]
    lines += ["", "## The delayed rows closest to the default, on more tuning seeds", "",
              "The rows above and of attempts.md that came within a few draws of the default "
              f"(or beat it) on the {len(picked['delayed'])} delayed tuning seeds, again on "
              f"tuning seeds {more[0]}-{more[-1]} (past the selection's); paired: the draws "
              "below a threshold with the row and not the default, and with the default and "
              "not the row; the threshold is "
              + ", ".join(f"{v:g} on {p}" for p, v in PAIRED_AT.items())
              + " and the bar's elsewhere.", "",
              "| row | " + " | ".join(f"{c.plant} | paired" for c in delayed) + " |",
              "|---|" + "---|---|" * len(delayed)]
    for label in (DEFAULT_ROW,) + MORE_SEEDS_ROWS:
        cells = []
        for c in delayed:
            g, default = (_group(rows, name, c.plant, more) for name in (label, DEFAULT_ROW))
            if not g:  # a row written for the other plant
                cells += ["-", "-"]
                continue
            cells += [_cell(_summary(g, c.plant)), "-" if label == DEFAULT_ROW else
                      "{} / {}".format(*_only_below(g, default, PAIRED_AT.get(
                          c.plant, bar_threshold(c.plant))))]
        name = label.removeprefix("tried: ") + (" (Algorithm 3's default)"
                                                if label == DEFAULT_ROW else "")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    path.write_text("\n".join(lines) + "\n")
    return path


_ATTEMPTED = list(dict.fromkeys(a[3] for a in ATTEMPTS))  # the plants, in order


def _group_of(plant: str) -> str:
    """The selection's seed group of ``plant`` (:data:`SELECTION_SEEDS`)."""
    return "random" if plant in RANDOM else "delayed"


def _write_attempts(path, rows, picked, cmd) -> Path:
    lines = _header(
        "What else was tried on the bars the default once missed: tuning seeds, none adopted",
        cmd,
        "Each row changes one thing of the default (all else as the default) on the tuning "
        "seeds of selection.md; on rnn-delayed it changes Algorithm 3, the delayed IDRNN "
        "with delta 55 (the default there until Algorithm 2 through the dead time, "
        "selection.md's 'dead time' rows). The failures follow the plant draw, not one "
        "setting, and a "
        "failing delayed run is unpredictable 55 ticks ahead even in hindsight; the delayed "
        "draws that grow a state error over the dead time are rarely tracked: diagnosis.md. "
        + CELL_TEXT)
    for plant in _ATTEMPTED:
        seeds = picked[_group_of(plant)]
        lines += [f"## {plant}, tuning seeds {seeds[0]}-{seeds[-1]}", "",
                  "| change | what | result |", "|---|---|---|"]
        for label, what in [("default", "the default preset")] + [
                (a[0], a[2]) for a in ATTEMPTS if a[3] == plant]:
            g = _group(rows, label, plant, seeds)
            lines.append(f"| {label.removeprefix('tried: ')} | {what} | "
                         f"{_cell(_summary(g, plant)) if g else '-'} |")
        lines.append("")
    path.write_text("\n".join(lines))
    return path


def _write_ablation(path, rows, cases, seeds, cmd) -> Path:
    lines = _header(
        "Ablation: each remedy of the default IDRNN off (or a candidate on), one at a time", cmd,
        f"Test seeds 0-{seeds[-1]}. " + CELL_TEXT) + [
        "| variant | what | " + " | ".join(c.plant for c in cases) + " |",
        "|---|---|" + "---|" * len(cases),
    ]
    for label, _, what in VARIANTS:
        cells = [_cell(_summary(g, c.plant)) if (g := _group(rows, label, c.plant, seeds))
                 else "-"
                 for c in cases]
        lines.append(f"| {label} | {what} | " + " | ".join(cells) + " |")
    path.write_text("\n".join(lines) + "\n")
    return path

"""Would a delay read off the plant's open-loop step response make one default for the ordinary
control tasks and the paper's random networks?  Measured on TUNING seeds and tasks only.

The rule tried: :func:`response_lag` ticks (the first tick at which the step response's
increment reaches half its largest value, minus one) and, where that lag is at least 2,
Algorithm 3 with ``delay`` = the lag; Algorithm 2 otherwise.  On the textbook plants the lag
lands near the best ``delay`` of ``scan.md``; the question is what it does to the random
networks, where Algorithm 2 is the default that works.  Run from the repository's root::

    python -m studies.control_tasks.response_lag --seeds 30 \
        --out studies/control_tasks/response_lag.md

Examples
--------
>>> [response_lag(ic.plants.make(name)) for name in ("first-order-lag", "second-order")]
[0, 4]
"""

from __future__ import annotations

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.seeding import seed_streams
from studies.command import run_study
from studies.control_tasks.scan import SEEDS, TASKS, error

REGIMES = ("rnn-converging", "rnn-oscillatory", "rnn-diverging")
TUNING_DRAWS = tuple(range(1000, 1100))
SINE = ic.targets.sine(period=100)


def response_lag(plant, *, window: int = 200, step: float = 0.1) -> int:
    """Ticks before ``plant``'s step response gets going: the first tick ``k >= 1`` at which
    ``d[k] - d[k-1]`` reaches half its largest value over ``window`` ticks, minus one, ``d``
    the output with the normalised action held at ``step`` minus that with it held at 0 (from
    ``x0``, signed by the response's last direction; a run leaving the finite numbers is cut
    there; no response at all gives ``window``).  One action and one output."""
    sc = plant.scaling
    base = plant.free_response(window + 1, u=sc.physical_u(np.zeros(1)))[1][:, 0]
    with np.errstate(all="ignore"):
        d = plant.free_response(window + 1, u=sc.physical_u(np.array([step])))[1][:, 0] - base
    finite = np.isfinite(d)
    d = d if finite.all() else d[: int(np.argmin(finite))]
    moved = np.flatnonzero(np.abs(d) > 0.0)
    if moved.size == 0:
        return window
    inc = np.diff(d) * np.sign(d[moved[-1]])
    return int(np.argmax(inc >= 0.5 * inc.max()))


def rule_delay(plant) -> int:
    """The rule's ``delay``: the lag where it is at least 2, else 0 (Algorithm 2)."""
    lag = response_lag(plant)
    return lag if lag >= 2 else 0


def random_networks(draws: int) -> list[str]:
    """Rows: per regime, the draws the rule moves to Algorithm 3 and how they fare, against
    Algorithm 2 (the default), mean absolute error over the last 100 of 3000 ticks."""
    rows = ["| regime | draws | moved to Algorithm 3 | of those, better | below 0.01, rule "
            "| below 0.01, Algorithm 2 |", "|---|---|---|---|---|---|"]
    for regime in REGIMES:
        moved = better = ok_rule = ok_two = 0
        for s in TUNING_DRAWS[:draws]:
            ss = seed_streams(s)
            plant = ic.plants.make(regime, seed=ss[0])
            delay = rule_delay(plant)
            two = _sine_error(regime, s, 0)
            rule = two if delay == 0 else _sine_error(regime, s, delay)
            moved += delay > 0
            better += rule < two
            ok_rule += rule < 0.01
            ok_two += two < 0.01
        rows.append(f"| {regime} | {draws} | {moved} | {better} | {ok_rule / draws:.2f} "
                    f"| {ok_two / draws:.2f} |")
    return rows


def _sine_error(regime: str, seed: int, delay: int) -> float:
    ss = seed_streams(seed)
    plant = ic.plants.make(regime, seed=ss[0])
    run = ic.simulate(plant, ic.IDRNN(seed=ss[1], delay=delay), SINE, 3000)
    return run.mae(last=100) if run.finished else float("inf")


def control_tasks(seeds: int) -> list[str]:
    """Rows: per tuning task of ``scan.py``, the lag, and the median error of the registry's
    IDRNN told ``delay = 0`` and told the rule's delay, beside the relay-tuned PID."""
    rows = ["| task | lag | delay | Algorithm 2 | rule | pid-relay |", "|---|---|---|---|---|---|"]
    for task, (plant_name, ref, steps) in TASKS.items():
        plant = ic.plants.make(plant_name)
        if getattr(plant, "delay", 0):  # a declared dead time: the dead-time form, not this rule
            continue
        delay = rule_delay(plant)
        cells = [np.median([error(plant_name, ref, steps, "idrnn", s, params={"delay": d})
                            for s in SEEDS[:seeds]]) for d in (0, delay)]
        pid = error(plant_name, ref, steps, "pid-relay", SEEDS[0])
        rows.append(f"| {task} | {response_lag(plant)} | {delay} | {cells[0]:.3g} "
                    f"| {cells[1]:.3g} | {pid:.3g} |")
    return rows


def report(args) -> str:
    """The study's Markdown for the command line's ``args``."""
    return "\n".join([
        "The measured-lag rule (Algorithm 3 with delay = the step response's lag where it is "
        "at least 2) against Algorithm 2, TUNING seeds and tasks only.",
        f"Made by `python -m studies.control_tasks.response_lag --seeds {args.seeds}`.", "",
        f"Random networks, draws {TUNING_DRAWS[0]}-{TUNING_DRAWS[args.seeds - 1]}, sine of "
        "period 100, mean absolute error over the last 100 of 3000 ticks:", "",
        *random_networks(args.seeds), "",
        f"Control tasks of `scan.py` (median over seeds {SEEDS[0]}-"
        f"{SEEDS[min(args.seeds, 3) - 1]}, mean absolute error over the last half):", "",
        *control_tasks(min(args.seeds, 3)), ""])


def main(argv=None) -> None:
    """Command line: ``--seeds N`` (random-network draws; the tasks take at most 3 of
    ``scan.SEEDS``), ``--out FILE``."""
    run_study(__doc__, report, argv, lambda ap: ap.add_argument("--seeds", type=int, default=30))


if __name__ == "__main__":
    main()

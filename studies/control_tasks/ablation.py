"""The default IDRNN's mechanisms one at a time: each task of the suite run by the registry's
``idrnn`` with one mechanism of its default turned off, beside the default itself.

This study chooses nothing: every mechanism was chosen by its own study on tuning seeds and
tasks (``docs/idrnn-defaults.md``), and this one judges them afterwards on the test part, the
very tasks and seeds of ``comparisons/tasks-*.toml`` (their plants, references, metrics and
seeds are read from those files, their controllers replaced by :data:`VARIANTS`).  A variant
runs only on the tasks where it changes the resolved parameters (the open-loop future read-out,
say, is on only beyond the short horizon).  Each family runs through the
package's one runner into ``results/studies/ablation-FAMILY/`` (git-ignored).  Run from the
repository's root::

    python -m studies.control_tasks.ablation --out studies/control_tasks/ablation.md --jobs 2

Examples
--------
>>> VARIANTS["no-integral-action"]
{'integral_gain': 0.0}
>>> toml_value({"a": 1.0, "b": False})
'{ a = 1.0, b = false }'
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.compare import load, loads, run_scenario
from studies.command import run_study
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.summarise import FAMILIES, number, read_summary

#: Each mechanism of the default turned off (the default itself: no parameter given).
VARIANTS: dict[str, dict] = {
    "no-horizon": {"delay": 0},
    "no-warm-up": {"warmup": 0},
    "not-fully-connected": {"motor_from_perception": False},
    "no-goal-read-out": {"motor_from_goal": False},
    "no-innovation": {"innovation": 0.0},
    "no-future-innovation": {"future_innovation": 0.0},
    "no-future-moves": {"future_moves": False},
    "no-scaled-moves": {"scaled_weight": 0.0},
    "no-offset-walk": {"offset_walk": 0.0},
    "no-integral-action": {"integral_gain": 0.0},
    "no-surprise-action": {"surprise_ratio": 0.0},
}
#: What each variant turns off.
MEANING = {
    "no-horizon": "Algorithm 2 everywhere: no horizon measured from the plant's response "
                  "(`delay` 0)",
    "no-warm-up": "no babbling warm-up: motor learning from the first tick (`warmup` 0)",
    "not-fully-connected": "the action read from the reservoir alone, not also from the "
                           "perception (`motor_from_perception` false)",
    "no-goal-read-out": "motor learning without the goal the action was read with "
                        "(`motor_from_goal` false)",
    "no-innovation": "Algorithm 2's line 8 aims at r, not at r minus the model's error "
                     "(`innovation` 0)",
    "no-future-innovation": "Algorithm 3's line 8 without the error of the future read-out "
                            "(`future_innovation` 0)",
    "no-future-moves": "Algorithm 3's future read-out fit in closed loop, the paper's [15], "
                       "not open loop with the actions' changes (`future_moves` false)",
    "no-scaled-moves": "the open-loop future read-out without the moves scaled by where the "
                       "action stood (`scaled_weight` 0)",
    "no-offset-walk": "the open-loop future read-out's output offset kept closed, so a load is "
                      "fit into the moves' weights (`offset_walk` 0)",
    "no-integral-action": "no integral action (`integral_gain` 0)",
    "no-surprise-action": "the action after a surprise left to the read-out "
                          "(`surprise_ratio` 0)",
}
DEFAULT = "default"


def toml_value(value) -> str:
    """``value`` (a bool, a number, a string, a list or a dict of those) as TOML."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, str):
        return '"' + value.replace('"', '\\"') + '"'
    return repr(value)


def applies(plant_spec, params: dict, default: dict | None = None) -> bool:
    """Whether ``params`` change the registry IDRNN's resolved parameters on the plant
    (``default``: its resolved parameters with none given, when the caller has them)."""
    plant = ic.plants.make(plant_spec.name, **plant_spec.params)
    if default is None:
        default = ic.IDRNN.resolve({}, plant=plant)
    return ic.IDRNN.resolve(params, plant=plant) != default


def ablation_scenario(family: str, root: Path = Path("comparisons")):
    """The family's scenario with the default IDRNN and each of :data:`VARIANTS` as its
    controllers (on the plants where the variant applies)."""
    path = root / f"{family}.toml"
    base = load(path)
    text = path.read_text(encoding="utf-8")
    head = text[:text.index("[[controllers]]")].replace(
        f'name = "{base.name}"', f'name = "ablation-{base.name}"', 1)
    blocks = [f'[[controllers]]\nname = "idrnn"\nlabel = "{DEFAULT}"\n']
    defaults = [ic.IDRNN.resolve({}, plant=ic.plants.make(p.name, **p.params))
                for p in base.plants]
    for label, params in VARIANTS.items():
        plants = [p.label for p, d in zip(base.plants, defaults, strict=True)
                  if applies(p, params, d)]
        if plants:
            blocks.append(f'[[controllers]]\nname = "idrnn"\nlabel = "{label}"\n'
                          f"params = {toml_value(params)}\nplants = {toml_value(plants)}\n")
    return loads(head + "\n".join(blocks), source=f"studies/control_tasks/ablation.py ({path})")


def tables(results: dict[str, dict[str, dict[str, dict]]]) -> list[str]:
    """The Markdown tables of ``{family: {task: {variant: summary row}}}``: each variant's
    median error over the default's, the recovery times, and per variant the tasks it makes
    worse or better by more than 10 % and the geometric mean."""
    labels = list(VARIANTS)
    err = ["| family | task | default | " + " | ".join(labels) + " |",
           "|---|---|---|" + "---|" * len(labels)]
    rec = ["| task | default | " + " | ".join(labels) + " |", "|---|---|" + "---|" * len(labels)]
    ratios: dict[str, list[float]] = {v: [] for v in labels}
    for family, tasks in results.items():
        for task, rows in tasks.items():
            base = number(rows[DEFAULT]["median"])
            cells = []
            for v in labels:
                if v not in rows:
                    cells.append("-")
                    continue
                ratio = number(rows[v]["median"]) / base if base > 0 else math.inf
                ratios[v].append(ratio)
                cells.append(f"{ratio:.3g}")
            err.append(f"| {family} | {task} | {base:.3g} | " + " | ".join(cells) + " |")
            base_rec = number(rows[DEFAULT].get("median:recovery_time"))
            if not math.isnan(base_rec):
                rec.append(f"| {task} | {base_rec:.3g} | " + " | ".join(
                    f"{number(rows[v].get('median:recovery_time')):.3g}" if v in rows else "-"
                    for v in labels) + " |")
    worse = [sum(r > 1.1 for r in ratios[v]) for v in labels]
    better = [sum(r < 1 / 1.1 for r in ratios[v]) for v in labels]
    geo = [float(np.exp(np.mean(np.log(ratios[v])))) if ratios[v] else math.nan
           for v in labels]
    err += ["| all | tasks it runs on | | " + " | ".join(str(len(ratios[v])) for v in labels)
            + " |",
            "| all | worse by more than 10 % without it | | " + " | ".join(map(str, worse))
            + " |",
            "| all | better by more than 10 % without it | | " + " | ".join(map(str, better))
            + " |",
            "| all | geometric mean of the ratios | | " + " | ".join(f"{g:.3g}" for g in geo)
            + " |"]
    return err + ["", "Recovery after each step disturbance (s, median over the seeds):", ""] + rec


def report(args) -> str:
    """Run each family's ablation and return the study's Markdown."""
    results = {}
    for family in FAMILIES:
        sc = ablation_scenario(family)
        out = Path("results/studies") / sc.name
        run_scenario(sc, out, executor="process" if args.jobs > 1 else "serial",
                     jobs=args.jobs, command="python -m studies.control_tasks.ablation")
        results[family] = read_summary(out / "summary.csv")
    return ("The default IDRNN's mechanisms one at a time, on the TEST part of the task suite "
            "(the tasks and seeds of `comparisons/tasks-*.toml`); a judgement, not a choice "
            "(each was chosen on tuning seeds by its own study, `docs/idrnn-defaults.md`).\n"
            "Made by `python -m studies.control_tasks.ablation`.  Each cell: the median error "
            "with the mechanism off over the default's (above 1: the mechanism helps there); "
            "-: the variant changes nothing on that task and is not run.\n\n"
            + "\n".join(f"- `{v}`: {MEANING[v]}." for v in VARIANTS) + "\n\n"
            + "\n".join(tables(results)) + "\n")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()

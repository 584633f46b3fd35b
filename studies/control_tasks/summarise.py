"""A one-page summary of the task suite's committed reports: on each test task, the default
IDRNN's median error against the best of the relay-tuned PID and the adaptive peers (MRAC,
MFAC), where it wins, where it loses and by how much; its recovery from each step disturbance,
on its slowest seed, against twice the relay-tuned PID's; and the suite's goals for the
reference-model task, the heating tank and the paper's random networks, each read from its
report and marked met or not; and whether every report runs the default IDRNN with no
parameter on every plant (one default).
Reads ``comparisons/*/summary.csv`` and ``settings.csv`` (written by ``ideomotor-ctrl
compare``); run from the repository's root::

    python -m studies.control_tasks.summarise --out studies/control_tasks/summary.md

Examples
--------
>>> ratio_word(0.5), ratio_word(1.5), ratio_word(3.0)
('wins', 'within 2x', 'loses')
>>> GOALS[0].text
'first-order-lag reference model, median error at most 0.02'

"""

from __future__ import annotations

import argparse
import csv
import math
from dataclasses import dataclass
from pathlib import Path

from scipy.stats import binomtest

FAMILIES = ("tasks-setpoint", "tasks-tracking", "tasks-disturbance", "tasks-reference-model")
PEERS = ("pid-relay", "mrac", "mfac")
#: The least share of the test tasks on which the IDRNN's error is within twice the best peer's.
SHARE_GOAL = 0.8
#: The peer whose recovery time, doubled, a disturbance's recovery is judged against.
RECOVERY_PEER = "pid-relay"
#: The labels the reports give the default IDRNN (the registry's ``idrnn``).
DEFAULT_LABELS = ("idrnn", "idrnn-default")


@dataclass(frozen=True)
class Goal:
    """A goal read off one cell of a report's ``summary.csv``: ``column`` of the row
    (``plant``, ``controller``) of ``family`` at most (``"max"``) or at least (``"min"``)
    ``bound``."""

    family: str
    plant: str
    controller: str
    column: str
    kind: str
    bound: float
    what: str

    @property
    def text(self) -> str:
        """The goal in words."""
        word = "at most" if self.kind == "max" else "at least"
        return f"{self.what} {word} {self.bound:g}"

    def met(self, value: float) -> bool:
        """Whether ``value`` meets the goal (a missing or NaN value does not)."""
        if math.isnan(value):
            return False
        return value <= self.bound if self.kind == "max" else value >= self.bound


#: The suite's goals outside the error table (the test parts of their scenarios).
GOALS = (
    Goal("tasks-reference-model", "first-order-lag", "idrnn", "median", "max", 0.02,
         "first-order-lag reference model, median error"),
    Goal("tasks-reference-model", "first-order-lag", "idrnn", "diverged", "max", 0.0,
         "first-order-lag reference model, share of runs diverged"),
    Goal("tasks-reference-model", "first-order-lag", "idrnn", "max:learn_time", "max", 200.0,
         "first-order-lag reference model, slowest time to learn (s)"),
    Goal("heating-tank", "heating-tank", "idrnn-default", "median:index_at_50000", "max", 0.5,
         "heating tank, median index at 50 000 ticks (degC), no parameter given"),
    Goal("quality", "rnn-converging", "idrnn-default", "frac<0.01", "min", 0.90,
         "rnn-converging, share of the test draws below 0.01"),
    Goal("quality", "rnn-oscillatory", "idrnn-default", "frac<0.01", "min", 0.90,
         "rnn-oscillatory, share of the test draws below 0.01"),
    Goal("quality", "rnn-diverging", "idrnn-default", "frac<0.01", "min", 0.90,
         "rnn-diverging, share of the test draws below 0.01"),
    Goal("quality", "rnn-delayed", "idrnn-default", "frac<0.05", "min", 0.73,
         "rnn-delayed, share of the test draws below 0.05"),
)


def ratio_word(ratio: float) -> str:
    """``wins`` below 1, ``within 2x`` up to 2, ``loses`` above."""
    return "wins" if ratio < 1 else "within 2x" if ratio <= 2 else "loses"


def read_summary(path: Path) -> dict[str, dict[str, dict]]:
    """A report's ``summary.csv`` as ``{plant: {controller: row}}`` (empty if it is absent)."""
    out: dict[str, dict[str, dict]] = {}
    if not path.exists():
        return out
    with path.open(encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            out.setdefault(row["plant"], {})[row["controller"]] = row
    return out


def _rows(root: Path, family: str) -> dict[str, dict[str, dict]]:
    return read_summary(root / family / "summary.csv")


def summary(root: Path) -> str:
    """The summary page (Markdown) of the reports under ``root``."""
    lines = ["| family | task | idrnn | best peer | ratio | verdict | idrnn failed (median) |",
             "|---|---|---|---|---|---|---|"]
    counts = {"wins": 0, "within 2x": 0, "loses": 0}
    for family in FAMILIES:
        for plant, ctrls in _rows(root, family).items():
            if "idrnn" not in ctrls:
                continue
            ours = float(ctrls["idrnn"]["median"])
            peers = {p: float(ctrls[p]["median"]) for p in PEERS if p in ctrls}
            best = min(peers, key=peers.get)
            ratio = ours / peers[best] if peers[best] > 0 else math.inf
            word = ratio_word(ratio)
            counts[word] += 1
            lines.append(f"| {family} | {plant} | {ours:.3g} | {best} {peers[best]:.3g} | "
                         f"{ratio:.3g} | {word} | {ctrls['idrnn'].get('median:failed', '-')} |")
    total = sum(counts.values())
    within = counts["wins"] + counts["within 2x"]
    head = [f"Test tasks: {total}. The default IDRNN's median error (over the last part of each "
            f"run, see each report) against the best of {', '.join(PEERS)}: wins on "
            f"{counts['wins']}, within twice on {counts['within 2x']}, loses by more on "
            f"{counts['loses']} (within twice or better: "
            f"{within} of {total}; the goal, at least {SHARE_GOAL:.0%} of the tasks: "
            f"{'met' if within >= SHARE_GOAL * total else 'not met'}).",
            "Made by `python -m studies.control_tasks.summarise` from "
            "`comparisons/*/summary.csv`.", ""]
    return "\n".join(head + lines + [""] + recovery_section(root) + [""]
                     + goal_section(root) + [""] + default_section(root)) + "\n"


def number(text: str | None) -> float:
    """A cell of a summary as a float (NaN where it holds none).

    Examples
    --------
    >>> number("0.5"), number("-"), number(None)
    (0.5, nan, nan)
    """
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def recovery_section(root: Path) -> list[str]:
    """The recovery of each step disturbance: the IDRNN's median and slowest time over the
    seeds back under the threshold, the slowest judged against twice :data:`RECOVERY_PEER`'s
    (the tasks whose reports measure it)."""
    lines = [f"Recovery after each step disturbance (s, over the seeds): the IDRNN's slowest "
             f"seed against twice {RECOVERY_PEER}'s time.", "",
             f"| family | task | idrnn (median) | idrnn (slowest) | {RECOVERY_PEER} | "
             "goal (twice) | verdict |", "|---|---|---|---|---|---|---|"]
    met = total = 0
    for family in FAMILIES:
        for plant, ctrls in _rows(root, family).items():
            if "idrnn" not in ctrls or RECOVERY_PEER not in ctrls:
                continue
            ours = number(ctrls["idrnn"].get("median:recovery_time"))
            slowest = number(ctrls["idrnn"].get("max:recovery_time"))
            peer = number(ctrls[RECOVERY_PEER].get("median:recovery_time"))
            if math.isnan(ours) or math.isnan(peer):
                continue
            ok = slowest <= 2 * peer
            met, total = met + ok, total + 1
            lines.append(f"| {family} | {plant} | {ours:.3g} | {slowest:.3g} | {peer:.3g} | "
                         f"{2 * peer:.3g} | {'met' if ok else 'not met'} |")
    lines[0] += f" Met on {met} of {total}."
    return lines


def share_interval(share: float, runs: float) -> str:
    """The Wilson 95 % interval of a share of ``runs`` draws (``-`` where either is missing):
    the shares over all draws with which the one measured is consistent.

    Examples
    --------
    >>> share_interval(0.72, 100), share_interval(math.nan, 100)
    ('0.63-0.80 of 100', '-')
    """
    if math.isnan(share) or math.isnan(runs) or runs < 1:
        return "-"
    ci = binomtest(round(share * runs), round(runs)).proportion_ci(0.95, method="wilson")
    return f"{ci.low:.2f}-{ci.high:.2f} of {runs:.0f}"


def goal_section(root: Path) -> list[str]:
    """Each of :data:`GOALS` with the value its report holds, for a share of draws its 95 %
    interval (:func:`share_interval`), and whether it is met (by the value)."""
    lines = ["The suite's other goals, each read from its report (a share's 95 % interval: "
             "the Wilson interval over its draws; the verdict reads the share itself):", "",
             "| goal | controller | report | value | 95 % interval | verdict |",
             "|---|---|---|---|---|---|"]
    for goal in GOALS:
        row = _rows(root, goal.family).get(goal.plant, {}).get(goal.controller, {})
        value = number(row.get(goal.column))
        interval = (share_interval(value, number(row.get("runs")))
                    if goal.column.startswith("frac<") else "-")
        lines.append(f"| {goal.text} | {goal.controller} | `comparisons/{goal.family}` | "
                     f"{value:.3g} | {interval} | "
                     f"{'met' if goal.met(value) else 'not met'} |")
    return lines


def default_section(root: Path) -> list[str]:
    """Per report, the plants on which it gives the default IDRNN (a row of
    :data:`DEFAULT_LABELS` of the registry's ``idrnn``) a parameter, read from its
    ``settings.csv``; the goal is none anywhere."""
    lines = ["One default: the plants on which each report gives the default IDRNN "
             f"({' or '.join(DEFAULT_LABELS)}, the registry's idrnn) a parameter.", "",
             "| report | plants | given a parameter | verdict |", "|---|---|---|---|"]
    for path in sorted(root.glob("*/settings.csv")):
        with path.open(encoding="utf-8") as fh:
            rows = [r for r in csv.DictReader(fh)
                    if r["controller"] in DEFAULT_LABELS and r["name"] == "idrnn"]
        if not rows:
            continue
        given = sorted({f"{r['plant']} `{r['params']}`" for r in rows if r["params"] != "{}"})
        lines.append(f"| `comparisons/{path.parent.name}` | {len({r['plant'] for r in rows})} "
                     f"| {'; '.join(given) or 'none'} | {'not met' if given else 'met'} |")
    return lines


def main(argv=None) -> None:
    """Command line: ``--root`` (default ``comparisons``), ``--out FILE``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default="comparisons")
    ap.add_argument("--out", default="")
    args = ap.parse_args(argv)
    text = summary(Path(args.root))
    if args.out:
        Path(args.out).write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()

"""A one-page summary of the task suite's committed reports: on each test task, the default
IDRNN's median error against the best of the relay-tuned PID and the adaptive peers (MRAC,
MFAC), where it wins, where it loses and by how much.  Reads ``comparisons/tasks-*/summary.csv``
(written by ``ideomotor-ctrl compare``); run from the repository's root::

    python -m studies.control_tasks.summarise --out studies/control_tasks/summary.md

Examples
--------
>>> ratio_word(0.5), ratio_word(1.5), ratio_word(3.0)
('wins', 'within 2x', 'loses')
"""

from __future__ import annotations

import argparse
import csv
import math
from pathlib import Path

FAMILIES = ("tasks-setpoint", "tasks-tracking", "tasks-disturbance", "tasks-reference-model")
PEERS = ("pid-relay", "mrac", "mfac")


def ratio_word(ratio: float) -> str:
    """``wins`` below 1, ``within 2x`` up to 2, ``loses`` above."""
    return "wins" if ratio < 1 else "within 2x" if ratio <= 2 else "loses"


def _rows(root: Path, family: str) -> dict[str, dict[str, dict]]:
    out: dict[str, dict[str, dict]] = {}
    path = root / family / "summary.csv"
    if not path.exists():
        return out
    with path.open(encoding="utf-8") as fh:
        for row in csv.DictReader(fh):
            out.setdefault(row["plant"], {})[row["controller"]] = row
    return out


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
    head = [f"Test tasks: {total}. The default IDRNN's median error (over the last part of each "
            f"run, see each report) against the best of {', '.join(PEERS)}: wins on "
            f"{counts['wins']}, within twice on {counts['within 2x']}, loses by more on "
            f"{counts['loses']} (within twice or better: "
            f"{counts['wins'] + counts['within 2x']} of {total}).",
            "Made by `python -m studies.control_tasks.summarise` from "
            "`comparisons/tasks-*/summary.csv`.", ""]
    return "\n".join(head + lines) + "\n"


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

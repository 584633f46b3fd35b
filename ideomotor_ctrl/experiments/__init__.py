"""The paper's experiments, reproduced over many random draws: ``ideomotor-ctrl reproduce``.

Each experiment is a module with ``run(out, seeds, jobs, quick) -> list[Path]`` (the files it
wrote), registered in :data:`EXPERIMENTS` by name.
"""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

EXPERIMENTS = {
    "random-networks": "ideomotor_ctrl.experiments.paper_random",
    "heating-tank": "ideomotor_ctrl.experiments.heating_tank",
    "quality": "ideomotor_ctrl.experiments.quality",
}


def add_command(subparsers) -> None:
    """Register ``reproduce``."""
    p = subparsers.add_parser(
        "reproduce", help="reproduce the paper's experiments over many seeds",
        description="Run one of the paper's experiments over many seeds and write its tables "
                    "and figures (generated, never typed) under --out.")
    p.add_argument("experiment", nargs="?", default="random-networks",
                   choices=sorted(EXPERIMENTS) + ["all"])
    p.add_argument("--seeds", type=int, default=None, help="number of seeds (experiment default)")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--out", type=Path, default=Path("comparisons"),
                   help="output folder (default comparisons/)")
    p.add_argument("--quick", action="store_true", help="few seeds and short runs (smoke test)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    names = sorted(EXPERIMENTS) if args.experiment == "all" else [args.experiment]
    if args.jobs < 1:
        raise ValueError(f"--jobs={args.jobs} must be >= 1")
    for name in names:
        module = importlib.import_module(EXPERIMENTS[name])
        for path in module.run(out=args.out, seeds=args.seeds, jobs=args.jobs, quick=args.quick):
            print(path)
    return 0

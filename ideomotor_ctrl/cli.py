"""The ``ideomotor-ctrl`` command.

Each subcommand lives in its own module, which defines ``add_command(subparsers)``; a new
subcommand joins by adding its module to :data:`COMMAND_MODULES`.

Examples
--------
>>> parser = build_parser()
>>> parser.parse_args(["reproduce", "--quick"]).experiment
'random-networks'
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMAND_MODULES = [
    "ideomotor_ctrl.experiments",  # reproduce: the paper's experiments
    "ideomotor_ctrl.compare.commands",  # compare, list, run: comparisons (the main job)
    "ideomotor_ctrl.tuning",  # tune: the IDRNN on tuning seeds
]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="ideomotor-ctrl",
        description="Model-free adaptive control with reservoir networks (IDRNN, DRA, baselines).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).add_command(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError) as exc:
        print(f"ideomotor-ctrl: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

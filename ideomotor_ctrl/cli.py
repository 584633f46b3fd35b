"""The ``ideomotor-ctrl`` command.

Each subcommand lives in its own module, which defines ``add_command(subparsers)``; a new
subcommand joins by adding its module to :data:`COMMAND_MODULES`.  ``compare`` (with its alias
``reproduce``), ``list`` and ``run`` are :mod:`ideomotor_ctrl.compare.commands`; ``tune`` is
:mod:`ideomotor_ctrl.tuning`.

Examples
--------
>>> parser = build_parser()
>>> parser.parse_args(["reproduce", "heating-tank"]).scenario
['heating-tank']
"""

from __future__ import annotations

import argparse
import sys

from . import tuning
from .compare import commands

COMMAND_MODULES = [commands, tuning]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="ideomotor-ctrl",
        description="Model-free adaptive control with reservoir networks (IDRNN, DRA, baselines).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMAND_MODULES:
        module.add_command(sub)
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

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
import warnings

from . import tuning
from .compare import commands

COMMAND_MODULES = [commands, tuning]


FORESEEABLE = (ValueError, TypeError, OSError, MemoryError)
"""Errors the command line reports as one ``ideomotor-ctrl: error: ...`` line (bad input, a
file that cannot be read or written, a run too large); ``--traceback`` shows them whole."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="ideomotor-ctrl",
        description="Model-free adaptive control with reservoir networks (IDRNN, DRA, baselines).")
    parser.add_argument("--traceback", action="store_true",
                        help="show the whole traceback of an error instead of one line")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMAND_MODULES:
        module.add_command(sub)
    return parser


def error_line(exc: BaseException) -> str:
    """The one line the command prints for ``exc``.

    Examples
    --------
    >>> error_line(PermissionError(13, "Permission denied", "/ro/out"))
    "ideomotor-ctrl: error: Permission denied: '/ro/out'"
    """
    if isinstance(exc, OSError) and exc.strerror:
        text = exc.strerror + (f": {str(exc.filename)!r}" if exc.filename else "")
    elif isinstance(exc, MemoryError):
        text = f"out of memory{': ' + str(exc) if str(exc) else ''} (run fewer steps or seeds)"
    else:
        text = str(exc) or type(exc).__name__
    return "ideomotor-ctrl: error: " + " ".join(text.split())


def warning_line(message: Warning | str, category: type[Warning] = UserWarning) -> str:
    """The one line the command prints for a warning (its category where it is not a
    :class:`UserWarning`; no source line: a user of the command did not write it).

    Examples
    --------
    >>> warning_line(UserWarning("dead_time=49 on rnn-delayed"))
    'ideomotor-ctrl: warning: dead_time=49 on rnn-delayed'
    >>> warning_line("overflow", RuntimeWarning)
    'ideomotor-ctrl: warning (RuntimeWarning): overflow'
    """
    kind = "" if category is UserWarning else f" ({category.__name__})"
    return f"ideomotor-ctrl: warning{kind}: " + " ".join(str(message).split())


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(warning_line(message, category), file=sys.stderr if file is None else file)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status (2 for an error, 130 when interrupted).
    Warnings print as one ``ideomotor-ctrl: warning: ...`` line (whole with ``--traceback``)."""
    args = build_parser().parse_args(sys.argv[1:] if argv is None else argv)
    with warnings.catch_warnings():
        if not args.traceback:
            warnings.showwarning = _show_warning
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    try:
        return int(args.func(args) or 0)
    except FORESEEABLE as exc:
        if args.traceback:
            raise
        print(error_line(exc), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ideomotor-ctrl: interrupted (finished runs are stored; run again to resume)",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())

"""The command line every study shares: ``--out FILE`` (and options of its own), the study run
with one BLAS thread and numpy's warnings off, its Markdown printed and written to ``FILE``.

Examples
--------
>>> text = run_study("A study.", lambda args: "| a |\\n", argv=[])
| a |
<BLANKLINE>
"""

from __future__ import annotations

import argparse
import warnings
from collections.abc import Callable

import ideomotor_ctrl as ic


def run_study(doc: str, make_text: Callable[[argparse.Namespace], str], argv=None,
              add_arguments: Callable[[argparse.ArgumentParser], None] | None = None) -> str:
    """Parse ``argv`` (``--out`` and what ``add_arguments`` adds), then ``make_text(args)``;
    print the text, write it to ``--out`` if given, and return it.  ``doc``: the study's
    module docstring, whose first paragraph is the command's description."""
    parser = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    parser.add_argument("--out", help="write the tables here (Markdown)")
    if add_arguments is not None:
        add_arguments(parser)
    args = parser.parse_args(argv)
    with ic.single_blas_thread(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        text = make_text(args)
    print(text)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(text)
    return text


def library_help(doc: str, module: str, argv=None) -> None:
    """The command line of a library module of the studies (``python -m studies.roundoff``):
    it runs nothing, so ``--help``, or no argument, prints the module's docstring and says so.

    Examples
    --------
    >>> library_help("A library.", "studies.x", argv=[])  # doctest: +NORMALIZE_WHITESPACE
    usage: python -m studies.x [-h]
    <BLANKLINE>
    A library.
    <BLANKLINE>
    options:
      -h, --help  show this help message and exit
    <BLANKLINE>
    A library module of the studies: import its functions (above); it runs nothing by itself.
    """
    parser = argparse.ArgumentParser(
        prog=f"python -m {module}", description=doc,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="A library module of the studies: import its functions (above); it runs "
               "nothing by itself.")
    parser.parse_args(argv)
    parser.print_help()

"""Run a study's scenario file (TUNING seeds only, by the studies' rule) through the package's
one runner into ``results/studies/NAME/`` (git-ignored) and copy its Markdown report beside the
file, as ``FILE.md`` (without its figures, which stay in the results).

Run from the repository's root: ``python -m studies.run_toml studies/PATH.toml [--jobs 2]``.
A scenario with a seed below the tuning seeds (1000 and above,
``ideomotor_ctrl.tuning.TUNING_SEEDS``) is refused: test seeds are for the comparisons'
reports (``ideomotor-ctrl compare``), never for a study that chooses.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ideomotor_ctrl.compare import load, run_scenario
from ideomotor_ctrl.tuning import TUNING_SEEDS


def check_tuning_seeds(name: str, seeds) -> None:
    """Raise ``ValueError`` when a seed of the scenario ``name`` is not a tuning seed.

    Examples
    --------
    >>> check_tuning_seeds("tiny", [0, 1])
    Traceback (most recent call last):
    ...
    ValueError: scenario 'tiny' runs seeds [0, 1] below 1000: a study runs TUNING seeds only \
(1000 and above); test seeds belong to the comparisons (ideomotor-ctrl compare)
    """
    low = sorted(s for s in seeds if s < TUNING_SEEDS.start)
    if low:
        raise ValueError(f"scenario {name!r} runs seeds {low[:10]} below {TUNING_SEEDS.start}: "
                         f"a study runs TUNING seeds only ({TUNING_SEEDS.start} and above); "
                         "test seeds belong to the comparisons (ideomotor-ctrl compare)")


def main(argv=None) -> None:
    """Run the scenario of ``path`` and write ``path`` with the suffix ``.md``; bad input
    (no such file, a scenario error, test seeds, ``--jobs`` below 1) is one line and exit
    status 2."""
    ap = argparse.ArgumentParser(prog="python -m studies.run_toml",
                                 description=__doc__.split("\n\n")[0],
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("path", type=Path, help="the study's scenario file (TOML)")
    ap.add_argument("--jobs", type=int, default=1,
                    help="worker processes (default 1: serial)")
    args = ap.parse_args(argv)
    try:
        if args.jobs < 1:
            raise ValueError(f"--jobs={args.jobs} must be >= 1")
        sc = load(args.path)
        check_tuning_seeds(sc.name, sc.seeds)
    except (ValueError, OSError) as exc:
        print(f"{ap.prog}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        raise SystemExit(2) from None
    out = Path("results/studies") / sc.name
    run_scenario(sc, out, executor="process" if args.jobs > 1 else "serial", jobs=args.jobs,
                 command=f"python -m studies.run_toml {args.path.as_posix()}")
    lines = (out / "report.md").read_text(encoding="utf-8").splitlines(keepends=True)
    args.path.with_suffix(".md").write_text("".join(k for k in lines if not k.startswith("![")),
                                            encoding="utf-8")


if __name__ == "__main__":
    main()

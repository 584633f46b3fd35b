"""The weight of the scaled moves in [15] on twenty tuning seeds of the textbook tasks, TUNING
seeds, tasks and draws only.

:mod:`studies.control_tasks.scaled_weight` (seeds 1000-1009) found every weight from 0.1 to 0.5
admissible but for one task: each kept ``rnn-delayed``'s 11 draws of 20 below 0.05 at ``delta``
55 and the linear oscillator's 60 of 60, took the heating tank from 0.516 to 0.49-0.50, and
raised the fopdt sine's median from 0.00558 to 0.00586-0.00593, beyond the rule's 1.05 (limit
0.00586).  The median of ten seeds of that task sits between two close seeds: in scratch at
weight 0.01 the seeds moved by -0.00017 to +0.00058 (all but one by at most 0.0002) and
the median from 0.00558 to 0.00587 (at 0.001 it is 0.00558, the scaled moves all but gone).
This study asks the same question of twenty seeds, the ten of that study and ten new
(1010-1019), under the same rule, the checks and the heating tank's seeds unchanged.

The variable and the rule, written before this study's run, are those of
:mod:`studies.control_tasks.scaled_weight` (its ``WEIGHTS`` and ``choose``), with the tasks'
medians over seeds 1000-1019.  Run from the repository's root::

    python -m studies.control_tasks.scaled_weight_seeds \\
        --out studies/control_tasks/scaled_weight_seeds.md --jobs 2

Examples
--------
>>> SEEDS[0], SEEDS[-1], len(SEEDS)
(1000, 1019, 20)
"""

from __future__ import annotations

from studies.command import run_study
from studies.control_tasks.mu_perception import arguments
from studies.control_tasks.scaled_weight import page

#: The tasks' seeds: scaled_weight's ten and ten new.
SEEDS = tuple(range(1000, 1020))


def report(args) -> str:
    """The study's Markdown: the medians, the checks, the verdict."""
    return page(args, SEEDS, "The weight of the scaled moves in [15], twenty seeds of the tasks",
                "scaled_weight_seeds")


def main(argv=None) -> None:
    run_study(__doc__, report, argv, arguments)


if __name__ == "__main__":
    main()

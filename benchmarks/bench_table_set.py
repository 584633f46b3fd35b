"""The paper's whole table set regenerated from empty stores, against the 15-minute budget of
the speed issue.

Runs ``ideomotor-ctrl compare NAME --jobs 2`` for ``random-networks`` (50 seeds of the five
random regimes, rnn-delayed included), ``quality`` (the quality bars' 100 test seeds) and
``heating-tank`` (12 seeds at 50 000 ticks), each into a new temporary folder, as a user
regenerating the tables would, and prints per scenario the wall time, the CPU time of its
processes and the load average before and after; then the total against 900 s (below 1:
within budget).  On a shared machine the wall time is the CPU time stretched by the other
processes: read the load averages beside it.  Not part of ``run_all.py``: it takes about a
quarter of an hour.

Run: ``python benchmarks/bench_table_set.py [--jobs 2] [--scenarios random-networks ...]``
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BUDGET_S = 900.0
SCENARIOS = ("random-networks", "quality", "heating-tank")


def children_cpu_s() -> float:
    """User and system CPU seconds of the finished child processes so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def regenerate(name: str, out: Path, jobs: int) -> tuple[float, float]:
    """Wall and CPU seconds of ``compare name --out out --jobs jobs`` in a new process."""
    cpu0, t0 = children_cpu_s(), time.perf_counter()
    subprocess.run([sys.executable, "-m", "ideomotor_ctrl.cli", "compare", name, "--out",
                    str(out), "--jobs", str(jobs)], check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0, children_cpu_s() - cpu0


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    args = parser.parse_args(argv)
    print(f"{'scenario':16s} {'wall [s]':>9s} {'cpu [s]':>8s} {'load before':>12s} "
          f"{'load after':>11s}")
    total = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.scenarios:
            before = os.getloadavg()[0]
            wall, cpu = regenerate(name, Path(tmp) / name, args.jobs)
            total += wall
            print(f"{name:16s} {wall:9.0f} {cpu:8.0f} {before:12.2f} {os.getloadavg()[0]:11.2f}",
                  flush=True)
    print(f"total {total:.0f} s: {total / BUDGET_S:.2f} of the {BUDGET_S:.0f} s budget")


if __name__ == "__main__":
    main()

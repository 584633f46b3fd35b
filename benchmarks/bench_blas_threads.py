"""``simulate`` with the environment's default BLAS threads against one thread, in fresh
processes.

``simulate`` pins BLAS to one thread for its run (``blas_threads=1``, its default); this
benchmark shows what that is worth on the default IDRNN, whose products (100 x 100) BLAS threads
only slow down.  Each measurement is a fresh process (BLAS reads ``OPENBLAS_NUM_THREADS`` once,
at load), the three kinds alternated so that a change of the machine's load hits them alike:

- ``pinned``: the environment's default threads, ``simulate`` as it is (one thread inside);
- ``env-1``: ``OPENBLAS_NUM_THREADS=1`` and ``OMP_NUM_THREADS=1`` set before the start;
- ``free``: the environment's default threads and ``simulate(..., blas_threads=None)``, which
  leaves them as they are (what ``simulate`` did before it pinned them).

Printed: the ratios of the median times, ``pinned / env-1`` (about 1 when the
pinning works) and ``free / env-1`` (what a user's plain script lost).  Nothing is asserted.

Run: ``python benchmarks/bench_blas_threads.py [--ticks 3000] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys

CHILD = """
import time, ideomotor_ctrl as ic
plant = ic.plants.make("rnn-oscillatory", seed=3)
ctrl = ic.IDRNN(seed=0)
t0 = time.perf_counter()
ic.simulate(plant, ctrl, ic.targets.sine(period=100), {ticks}, blas_threads={threads})
print(time.perf_counter() - t0)
"""

THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _environment(one_thread: bool) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARIABLES}
    if one_thread:
        env.update({k: "1" for k in THREAD_VARIABLES})
    return env


def run_once(kind: str, ticks: int) -> float:
    """Seconds of one ``simulate`` run of ``kind`` in a fresh process."""
    threads = "None" if kind == "free" else "1"
    code = CHILD.format(ticks=ticks, threads=threads)
    out = subprocess.run([sys.executable, "-c", code], env=_environment(kind == "env-1"),
                         capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def measure(ticks: int = 3000, repeats: int = 3) -> dict[str, float]:
    """Median seconds of each kind over ``repeats`` alternated fresh processes."""
    kinds = ("pinned", "env-1", "free")
    times: dict[str, list[float]] = {kind: [] for kind in kinds}
    for _ in range(repeats):
        for kind in kinds:
            times[kind].append(run_once(kind, ticks))
    return {kind: statistics.median(v) for kind, v in times.items()}


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print the ratios."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=3000)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    median = measure(args.ticks, args.repeats)
    print(f"simulate, default IDRNN on rnn-oscillatory, {args.ticks} ticks, "
          f"{args.repeats} fresh processes each, {os.cpu_count()} cores")
    print(f"ratio pinned / env-1: {median['pinned'] / median['env-1']:.2f}")
    print(f"ratio free / env-1:   {median['free'] / median['env-1']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""A 1000-run sweep through the one runner: serial, on local processes, on a Dask LocalCluster.

A small inline scenario (the default IDRNN with ``n_r = 50`` on ``rnn-converging``, 60 ticks,
1000 seeds) is run by :func:`ideomotor_ctrl.compare.run_scenario` into a fresh store for each
executor, without a report; the stores must hold the same numbers (the recorded
trajectories of every run, checked).  Printed: the speed-up of each executor over the serial
run and that speed-up per worker (1: perfect scaling on ``jobs`` workers), in wall time (the
workers are other processes).

Run: ``python benchmarks/bench_sweep.py [--seeds 1000] [--jobs 2]``
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from ideomotor_ctrl.compare import loads, run_scenario

SCENARIO = """
[scenario]
name = "bench-sweep"
steps = {steps}
seeds = {seeds}
[[plants]]
name = "rnn-converging"
[[controllers]]
name = "idrnn"
params = {{ n_r = 50, warmup = 20 }}
"""


def _numbers(store: Path) -> dict[str, bytes]:
    """Every run's recorded trajectories (``y``, ``u``, ``r``), by file name."""
    out = {}
    for path in sorted(store.rglob("*.npz")):
        with np.load(path, allow_pickle=False) as data:
            out[path.name] = b"".join(data[k].tobytes() for k in ("y", "u", "r"))
    return out


def run(seeds: int = 1000, jobs: int = 2, steps: int = 60) -> dict:
    """Wall times' ratios of the three executors on the same scenario."""
    sc = loads(SCENARIO.format(steps=steps, seeds=seeds))
    times, numbers = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for executor in ("serial", "process", "dask"):
            out = Path(tmp) / executor
            t0 = time.perf_counter()
            result = run_scenario(sc, out, executor=executor,
                                  jobs=1 if executor == "serial" else jobs, report=False)
            times[executor] = time.perf_counter() - t0
            assert result.ran == seeds, (executor, result.ran)
            numbers[executor] = _numbers(out)
    same = (len(numbers["serial"]) == seeds
            and numbers["serial"] == numbers["process"] == numbers["dask"])
    rows = [{"executor": ex, "jobs": 1 if ex == "serial" else jobs,
             "speedup": times["serial"] / times[ex],
             "per_worker": times["serial"] / times[ex] / (1 if ex == "serial" else jobs)}
            for ex in times]
    return {"runs": seeds, "steps": steps, "rows": rows, "same_numbers": same,
            "cores": os.cpu_count()}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=1000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--steps", type=int, default=60)
    args = parser.parse_args(argv)
    out = run(args.seeds, args.jobs, args.steps)
    print(f"{out['runs']} runs of {out['steps']} ticks on {out['cores']} cores; "
          f"same numbers on every executor: {out['same_numbers']}")
    for row in out["rows"]:
        print(f"  {row['executor']:8s} jobs {row['jobs']}  speed-up {row['speedup']:5.2f}  "
              f"per worker {row['per_worker']:5.2f}")


if __name__ == "__main__":
    main()

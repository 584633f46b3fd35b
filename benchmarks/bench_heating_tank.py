"""A 50 000-tick run of one controller on the heating tank, against the 60 s budget of issue 5.

Runs ``simulate`` exactly as the paper's comparison does (``comparisons/heating-tank.toml``: the
profile announced ``delta`` ticks ahead, one BLAS thread), for the DRA and the delayed IDRNN with
the paper's settings, and prints the wall and CPU times and their ratios to 60 s (below 1:
within budget), the per-tick cost of the plant alone, and the load average: on a shared machine
the wall time is the CPU time stretched by the other processes.

Run: ``python benchmarks/bench_heating_tank.py [--ticks 50000] [--controllers dra idrnn]``
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from threadpoolctl import threadpool_limits

import ideomotor_ctrl as ic
from ideomotor_ctrl.compare.builders import shown_reference

BUDGET_S = 60.0
STEPS = 50_000
DELTA = 20  # the paper's delta on the heating tank
PAPER = {"lambda_p": 0.9999, "lambda_a": 0.9999, "lambda_f": 0.9999, "mu_p": 1e-6,
         "mu_a": 1e-6, "mu_f": 1e-6, "future_moves": False}  # the paper's heating-tank settings


def make(name: str, plant):
    if name == "dra":
        return ic.DRA.for_plant(plant, seed=0, delay=DELTA)
    if name == "idrnn":
        return ic.IDRNN(seed=0, delay=DELTA, u_min=-1.0, u_max=1.0, **PAPER)
    raise ValueError(f"controller {name!r}: choose dra or idrnn")


def plant_tick_us(plant, ticks: int = 5000) -> float:
    x, u = plant.x0.copy(), np.array([5.0])
    t0 = time.perf_counter()
    for _ in range(ticks):
        plant.output(x)
        x = plant.update(x, u)
    return (time.perf_counter() - t0) / ticks * 1e6


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=STEPS)
    parser.add_argument("--controllers", nargs="+", default=["dra", "idrnn"])
    args = parser.parse_args(argv)
    plant = ic.plants.make("heating-tank")
    print(f"{'controller':12s} {'ticks':>7s} {'wall [s]':>9s} {'cpu [s]':>8s} "
          f"{'us/tick':>8s} {'wall/60s':>9s} {'cpu/60s':>8s}")
    with threadpool_limits(limits=1):
        for name in args.controllers:
            ctrl = make(name, plant)
            ref = shown_reference({"kind": "heating-tank", "timing": "announced"}, args.ticks,
                                  0, ctrl.preview)
            w0, c0 = time.perf_counter(), time.process_time()
            run = ic.simulate(plant, ctrl, ref, args.ticks)
            wall, cpu = time.perf_counter() - w0, time.process_time() - c0
            assert run.finished, run.message
            print(f"{name:12s} {args.ticks:7d} {wall:9.1f} {cpu:8.1f} "
                  f"{wall / args.ticks * 1e6:8.0f} {wall / BUDGET_S:9.2f} {cpu / BUDGET_S:8.2f}")
        print(f"plant alone: {plant_tick_us(plant):.0f} us/tick; load average "
              f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    print("wall/60s, cpu/60s = time of the run / the 60 s budget (issue 5); below 1 is within")


if __name__ == "__main__":
    main()

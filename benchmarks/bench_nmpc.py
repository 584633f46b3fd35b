"""Time per tick of NEPSAC and of the Ipopt NMPC on the heating tank (a benchmark, not a test).

Set-point steps between 28 and 42 degC (docs/plants.rst section 5), horizon ``N2`` covering the
longest transport delay (at the minimum flow) plus the tank's time constant at the initial
flow, ``Nu = 3``.  Prints the median and 95th percentile of the controller's time per tick,
the mean iterations per tick, the failures and the tracking error, as ratios to the time of a
reference operation (a 100 x 100 matrix product) measured in the same run, so that numbers
from a loaded machine can be compared.

Usage::

    .venv/bin/python benchmarks/bench_nmpc.py [--ticks 2000] [--ipopt-ticks 300] [--N2 N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.nmpc import NEPSAC
from ideomotor_ctrl.controllers.nmpc_ipopt import IpoptNMPC


def reference_op_us(repeat: int = 2000) -> float:
    """Median time of a 100 x 100 float64 matrix product, in microseconds."""
    a = np.random.default_rng(0).normal(size=(100, 100))
    out = np.empty_like(a)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        np.dot(a, a, out=out)
        times.append(time.perf_counter() - t)
    return 1e6 * float(np.median(times))


def run(ctrl, plant, ref, ticks):
    """Closed loop by hand, timing only the controller's step."""
    s = plant.scaling
    x = plant.x0.copy()
    R = ic.targets.as_array(ref, ticks)
    times, ys = np.empty(ticks), np.empty(ticks)
    for k in range(ticks):
        y = plant.output(x)
        ys[k] = y[0]
        t = time.perf_counter()
        un = ctrl.step(s.normalise_y(y), s.normalise_y(R[k]))
        times[k] = time.perf_counter() - t
        x = plant.update(x, plant.saturate(s.physical_u(un)))
    return times, float(np.mean(np.abs(ys - R[:, 0])))


def measure(ticks: int = 2000, ipopt_ticks: int = 300, N2: int | None = None) -> dict:
    """Per-tick medians of NEPSAC and the Ipopt NMPC as ratios to a 100 x 100 product."""
    plant = ic.plants.make("heating-tank")
    delay = plant.delay_ticks(float(plant.q_min))
    tau = plant.time_constant(float(plant.q0)) / float(plant.dt)
    n2 = N2 or int(np.ceil(delay + tau))
    ref = ic.targets.steps([28.0, 42.0, 33.0, 38.0], 150)
    op_before = reference_op_us()
    rows = []
    for cls, n in ((NEPSAC, ticks), (IpoptNMPC, ipopt_ticks)):
        if n <= 0:
            continue
        ctrl = cls(model=plant, N2=n2, Nu=3)
        times, mae = run(ctrl, plant, ref, n)
        rows.append({"controller": cls.__name__, "ticks": n, "median_us": 1e6 * np.median(times),
                     "p95_us": 1e6 * np.percentile(times, 95),
                     "iterations": ctrl.report()["mean_iterations"],
                     "failures": ctrl.report()["failures"], "mae": mae})
    op = 0.5 * (op_before + reference_op_us())
    for row in rows:
        row["median_ratio"], row["p95_ratio"] = row["median_us"] / op, row["p95_us"] / op
    return {"N2": n2, "delay": delay, "rows": rows}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ticks", type=int, default=2000)
    p.add_argument("--ipopt-ticks", type=int, default=300)
    p.add_argument("--N2", type=int, default=None)
    args = p.parse_args()
    out = measure(args.ticks, args.ipopt_ticks, args.N2)
    print(f"heating tank: longest delay {out['delay']} ticks -> N2 = {out['N2']}, Nu = 3")
    for row in out["rows"]:
        print(f"{row['controller']:10s} ticks {row['ticks']:5d}  median tick / 100x100 product "
              f"{row['median_ratio']:7.1f}  p95 {row['p95_ratio']:7.1f}  iterations/tick "
              f"{row['iterations']:.2f}  failures {row['failures']:.0f}  mean |r - y| "
              f"{row['mae']:.3f} degC")


if __name__ == "__main__":
    main()

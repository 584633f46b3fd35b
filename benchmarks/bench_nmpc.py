"""Time per tick of NEPSAC and of the Ipopt NMPC on the heating tank (a benchmark, not a test).

Set-point steps between 28 and 42 degC (docs/plants.rst section 5), horizon ``N2`` covering the
longest transport delay (at the minimum flow) plus the tank's time constant at the initial
flow, ``Nu = 3``.  Prints the median and 95th percentile of the controller's time per tick,
the mean iterations per tick, the failures, the tracking error, and the time of a reference
operation (a 100 x 100 matrix product) measured in the same run, so that numbers from a loaded
machine can be compared.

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


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ticks", type=int, default=2000)
    p.add_argument("--ipopt-ticks", type=int, default=300)
    p.add_argument("--N2", type=int, default=None)
    args = p.parse_args()
    plant = ic.plants.make("heating-tank")
    delay = plant.delay_ticks(float(plant.q_min))
    tau = plant.time_constant(float(plant.q0)) / float(plant.dt)
    n2 = args.N2 or int(np.ceil(delay + tau))
    ref = ic.targets.steps([28.0, 42.0, 33.0, 38.0], 150)
    print(f"heating tank: longest delay {delay} ticks, time constant at q0 {tau:.0f} ticks "
          f"-> N2 = {n2}, Nu = 3")
    print(f"reference operation (100x100 matmul): {reference_op_us():.1f} us")
    for cls, ticks in ((NEPSAC, args.ticks), (IpoptNMPC, args.ipopt_ticks)):
        t0 = time.perf_counter()
        ctrl = cls(model=plant, N2=n2, Nu=3)
        build = time.perf_counter() - t0
        times, mae = run(ctrl, plant, ref, ticks)
        rep = ctrl.report()
        print(f"{cls.__name__:10s} ticks {ticks:5d}  build {build:5.2f} s  "
              f"median {1e3 * np.median(times):6.3f} ms  p95 {1e3 * np.percentile(times, 95):6.3f}"
              f" ms  iterations/tick {rep['mean_iterations']:.2f}  failures {rep['failures']:.0f}"
              f"  unconverged {rep['unconverged']:.0f}  mean |r - y| {mae:.3f} degC")
    print(f"reference operation again: {reference_op_us():.1f} us")


if __name__ == "__main__":
    main()

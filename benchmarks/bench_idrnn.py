"""Per-tick time of the IDRNN and the delayed IDRNN against the floor of the exact algorithm.

The floor is the time of the same number of ``n_r x n_r`` BLAS products as one tick performs
(``P^2`` of line 1 of Algorithm 1 for each RLS matrix: two for Algorithm 2, three for
Algorithm 3), measured in the same process, interleaved with the controller's ticks so that a
noisy shared machine affects both alike.  The printed ratio is what counts, not the seconds.

Through a dead time of ``D`` ticks (``dead_time``) a tick also rolls a copy of the reservoir
on ``D - 1`` ticks; that floor adds, per rolled tick, the least a reservoir step costs: one
``tanh`` of ``n_r`` values and one ``n_r x n_r`` matrix-vector product.

Both sides run with one BLAS thread (``threadpoolctl``): at 100 x 100 OpenBLAS's threads only
contend for a shared 2-core machine.  The default preset applies line 1 every
``regularize_every`` ticks; the floor counts the products of the exact algorithm (one ``P^2`` per
RLS matrix every tick), so a ratio below 1 is possible and means the default does less work.

Run: ``python benchmarks/bench_idrnn.py [--ticks 3000] [--repeats 5]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import ideomotor_ctrl as ic


def time_controller(ctrl, plant, ticks: int) -> float:
    """Median over blocks of the per-tick time of a closed loop, ``ctrl.step`` and the plant's
    ``output`` and ``update`` (seconds; the plant's share is 6 to 9 us of it)."""
    ref = ic.targets.sine(period=100)(np.arange(ticks + ctrl.preview))
    x = plant.x0.copy()
    per_block, block = [], 100
    for start in range(0, ticks, block):
        t0 = time.perf_counter()
        for k in range(start, min(start + block, ticks)):
            y = plant.output(x)
            u = ctrl.step(y, ref[k + ctrl.preview])
            x = plant.update(x, u)
        per_block.append((time.perf_counter() - t0) / block)
    return float(np.median(per_block))


def time_floor(n: int, products: int, repeats: int = 2000) -> float:
    """Median time of ``products`` ``n x n`` matrix products (seconds)."""
    rng = np.random.default_rng(0)
    a = rng.normal(size=(n, n))
    P = a @ a.T / n
    out = np.empty((n, n))
    samples = []
    for _ in range(repeats // 20):
        t0 = time.perf_counter()
        for _ in range(20):
            for _ in range(products):
                np.dot(P, P, out=out)
        samples.append((time.perf_counter() - t0) / 20)
    return float(np.median(samples))


def time_roll(n: int, steps: int, repeats: int = 200) -> float:
    """Median time of ``steps`` rolled reservoir ticks at their least: ``tanh`` of ``n`` values
    and one ``n x n`` matrix-vector product each (seconds)."""
    rng = np.random.default_rng(0)
    W, v, out = rng.normal(size=(n, n)) / n, rng.normal(size=n), np.empty(n)
    samples = []
    for _ in range(repeats // 10):
        t0 = time.perf_counter()
        for _ in range(10):
            for _ in range(steps):
                np.dot(W, np.tanh(v), out=out)
        samples.append((time.perf_counter() - t0) / 10)
    return float(np.median(samples))


def time_tick_floor(ctrl, products: int) -> float:
    """The floor of one tick of ``ctrl``: ``products`` BLAS products and, through a dead time,
    its rolled reservoir ticks (seconds)."""
    rolled = max(ctrl.dead_time - 1, 0)
    return time_floor(ctrl.n_r, products) + (time_roll(ctrl.n_r, rolled) if rolled else 0.0)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    cases = [
        ("IDRNN (Algorithm 2), default", lambda: ic.IDRNN(seed=0, warmup=0), "rnn-converging", 2),
        ("IDRNN (Algorithm 2), line 1 every tick",
         lambda: ic.IDRNN(seed=0, warmup=0, regularize_every=1), "rnn-converging", 2),
        ("delayed IDRNN (Algorithm 3, delay 20)", lambda: ic.IDRNN(seed=0, delay=20, warmup=0),
         "linear-oscillator", 3),
        ("delayed IDRNN, line 1 every tick",
         lambda: ic.IDRNN(seed=0, delay=20, warmup=0, regularize_every=1), "linear-oscillator", 3),
        ("IDRNN through a dead time of 50", lambda: ic.IDRNN(seed=0, dead_time=50, warmup=0),
         "rnn-delayed", 2),
    ]
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1)
    print(f"{'controller':40s} {'tick [us]':>10s} {'floor [us]':>11s} {'ratio':>6s}")
    for label, make, plant_name, products in cases:
        ratios, ticks_us, floors_us = [], [], []
        for _ in range(args.repeats):
            ctrl = make()
            floor = time_tick_floor(ctrl, products)
            tick = time_controller(ctrl, ic.plants.make(plant_name, seed=1), args.ticks)
            floor = 0.5 * (floor + time_tick_floor(ctrl, products))
            ratios.append(tick / floor)
            ticks_us.append(tick * 1e6)
            floors_us.append(floor * 1e6)
        print(f"{label:40s} {np.median(ticks_us):10.1f} {np.median(floors_us):11.1f} "
              f"{np.median(ratios):6.2f}")
    print("ratio = controller tick / floor of the same number of 100x100 BLAS products "
          "(and rolled reservoir ticks; aim: <= 2)")


if __name__ == "__main__":
    main()

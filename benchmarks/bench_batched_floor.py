"""What batching seeds could buy: the bare linear algebra of B Algorithm-2 ticks stacked along a
leading batch dimension, per seed-tick, against the same work for one seed and against the
IDRNN's own tick, in one process.

The speed issue asks for batched seeds at B = 32 with at least 5 times the throughput per
seed-tick of B = 1, at ``n_r = 100``.  Before building a batched IDRNN this measures the best a
numpy batch could do: per tick and per seed, the work Algorithm 2 cannot avoid (the paper's
network, ``P_p`` and ``P_a`` both ``n_r`` square), written as stacked numpy operations with no
Python per seed:

- the reservoir step, ``W_rr tanh(v)`` for all seeds as one matrix product (``W_rr`` shared:
  each seed runs the same draw here; distinct draws would make it a stacked product too);
- for each of the two RLS matrices, the gain ``g = P v`` (a stacked matrix-vector product),
  the denominator ``lambda + v'g``, the rank-one downdate ``P <- (P - g g' / d) / lambda`` and
  the weight update ``W <- W + e g' / d``;
- the read-outs ``W v``.

Line 1 and the bookkeeping of a real tick are left out, so a batched IDRNN would be slower
than this.  The stacks of ``P`` are ``2 B n_r^2`` floats (5 MB at B = 32): past the caches
the downdates are bound by memory, not by arithmetic.  Printed: per seed-tick, B = 1 over B
(the speed-up of batching) and the IDRNN's tick (``IDRNN.step`` of the paper's network on
``rnn-converging``) over B.

Run: ``python benchmarks/bench_batched_floor.py [--n-r 100] [--batches 1 8 32 128]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

import ideomotor_ctrl as ic


def stacked_tick(state: dict, lam: float = 0.99) -> None:
    """One tick of the bare work for every seed of ``state`` (arrays with a leading batch
    dimension), in place."""
    v, W_rr = state["v"], state["W_rr"]
    v[...] = 0.9 * v + 0.1 * np.tanh(v) @ W_rr.T  # the reservoir step, all seeds at once
    for P, W in ((state["P_p"], state["W_p"]), (state["P_a"], state["W_a"])):
        g = np.einsum("bij,bj->bi", P, v)  # P v
        d = lam + np.einsum("bi,bi->b", v, g)  # lambda + v' P v
        k = g / d[:, None]
        P -= g[:, :, None] * k[:, None, :]  # the rank-one downdate, line 2
        P /= lam
        e = 0.01 - np.einsum("bij,bj->bi", W, v)  # the read-out and its error
        W += e[:, :, None] * k[:, None, :]  # line 3


def make_state(batch: int, n_r: int, seed: int = 0) -> dict:
    """Random activity, a shared ``W_rr`` of spectral radius about 0.9 and ``P = I``."""
    rng = np.random.default_rng(seed)
    eye = np.broadcast_to(np.eye(n_r), (batch, n_r, n_r))
    return {"v": rng.normal(0.0, 0.5, (batch, n_r)),
            "W_rr": rng.normal(0.0, 0.9 / np.sqrt(n_r), (n_r, n_r)),
            "P_p": eye.copy(), "P_a": eye.copy(),
            "W_p": np.zeros((batch, 1, n_r)), "W_a": np.zeros((batch, 1, n_r))}


def per_seed_tick_us(batch: int, n_r: int, ticks: int, repeats: int) -> float:
    """Best over ``repeats`` of the mean time per seed-tick of :func:`stacked_tick`."""
    state = make_state(batch, n_r)
    stacked_tick(state)
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(ticks):
            stacked_tick(state)
        best = min(best, (time.perf_counter() - t0) / ticks / batch)
    return best * 1e6


def idrnn_tick_us(n_r: int, ticks: int, repeats: int) -> float:
    """Best over ``repeats`` of the mean time of ``IDRNN.step`` (the paper's network) on its
    closed loop with ``rnn-converging``, after warm-up."""
    plant = ic.plants.make("rnn-converging", seed=0)
    ctrl = ic.IDRNN(seed=0, n_r=n_r, motor_from_perception=False)
    run = ic.simulate(plant, ctrl, ic.targets.sine(period=100), 1000)
    y, r = run.y[-1], run.r[-1]
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(ticks):
            ctrl.step(y, r)
        best = min(best, (time.perf_counter() - t0) / ticks)
    return best * 1e6


def measure(n_r: int = 100, batches=(1, 8, 32, 128), seed_ticks: int = 4096,
            repeats: int = 5) -> list[dict]:
    """Per batch size: the speed-up per seed-tick over B = 1 and the IDRNN's tick over the
    batch's time per seed-tick, with one BLAS thread."""
    with threadpool_limits(limits=1):
        tick = idrnn_tick_us(n_r, 500, repeats)
        times = {b: per_seed_tick_us(b, n_r, max(seed_ticks // b, 10), repeats)
                 for b in (1, *batches)}
    return [{"batch": b, "over_b1": times[1] / times[b], "tick_over": tick / times[b]}
            for b in batches]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-r", type=int, default=100)
    parser.add_argument("--batches", type=int, nargs="+", default=[1, 8, 32, 128])
    parser.add_argument("--seed-ticks", type=int, default=4096,
                        help="seed-ticks per timed block (default 4096)")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    rows = measure(args.n_r, args.batches, args.seed_ticks, args.repeats)
    print(f"n_r = {args.n_r}, one BLAS thread; per seed-tick, as ratios")
    print(f"{'B':>5s} {'B=1 / B':>9s} {'IDRNN tick / B':>15s}")
    for r in rows:
        print(f"{r['batch']:5d} {r['over_b1']:9.2f} {r['tick_over']:15.2f}")


if __name__ == "__main__":
    main()

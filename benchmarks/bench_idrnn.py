"""Per-tick time of the IDRNN against the floor of the work its configuration does.

The floor of a configuration is the BLAS work one of its ticks needs, run bare in the same
process: the matrix-vector products (``W_rr s(v_r)``, ``P v`` of each RLS matrix stepped, the
read-outs), the rank-one updates (``P``'s downdate, line 2 of Algorithm 1, and line 3's weight
update), one ``tanh`` of ``n_r`` values per reservoir step, the rolled reservoir steps of the
dead-time form, and line 1's share: every ``K = regularize_every`` ticks, for each RLS matrix,
the form of line 1 the run took there (one ``n_r x n_r`` product for the first-order form, the
Cholesky factor, its inverse and two products for the exact one), counted on the run itself.
Controller blocks and floor blocks alternate, so that a noisy shared machine affects both alike;
the printed ratios are medians over blocks of the mean per tick.

Beside it, the old floor: one ``n_r x n_r`` product per RLS matrix every tick (the exact
algorithm's ``P^2``), and a rolled reservoir step at its least.

Both sides run with one BLAS thread.  Printed: ratios only (tick / floor, tick / old floor).

Run: ``python benchmarks/bench_idrnn.py [--sizes 50 100 200 400] [--ticks 600]``
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.linalg import blas, lapack
from threadpoolctl import threadpool_limits

import ideomotor_ctrl as ic
from ideomotor_ctrl import rls
from ideomotor_ctrl.controllers.idrnn.presets import PAPER_NETWORK

#: (label, plant, IDRNN parameters) of each configuration measured: the default (the fully
#: connected network with its goal read-out, whose ``P_a`` is ``n_r + n_y + q`` square) and the
#: paper's network (``PAPER_NETWORK``: the action read from the reservoir alone, Algorithm 3's
#: future read-out fit in closed loop as printed).
CASES: list[tuple[str, str, dict]] = [
    ("default (fully connected, line 1 every 10 ticks)", "rnn-converging", {}),
    ("Algorithm 2 (line 1 every 10 ticks)", "rnn-converging", PAPER_NETWORK),
    ("Algorithm 2, line 1 every tick", "rnn-converging", PAPER_NETWORK | {"regularize_every": 1}),
    ("Algorithm 3 (delay 20)", "linear-oscillator", PAPER_NETWORK | {"delay": 20}),
    ("dead-time form (dead time 50)", "rnn-delayed", {}),
]
BLOCK = 100  # ticks per timed block (a multiple of regularize_every)


@dataclass
class Work:
    """The BLAS work of one tick, by kind: counts per tick (``line1`` forms per K ticks)."""

    sizes: tuple[int, ...]  # the side of each RLS matrix: one P v product and downdate each
    small: int  # 1 x n products and rank-one updates of the read-outs
    reservoir_steps: int  # tanh + W_rr gemv + input gemv (the rolled ones included)
    line1: Counter  # (side, form) -> count over the run
    ticks: int


def count_work(make: Callable, plant_name: str, ticks: int) -> Work:
    """Run the configuration once and count what its ticks do (the forms of line 1 taken)."""
    forms: Counter = Counter()
    original = rls.line1_form

    def counting(P, mu, regularizer, work=None):
        form = original(P, mu, regularizer, work)
        forms[P.shape[0], form] += 1
        return form

    rls.line1_form = counting
    try:
        ctrl = make()
        ic.simulate(ic.plants.make(plant_name, seed=1), ctrl, ic.targets.sine(period=100),
                    ticks)
    finally:
        rls.line1_form = original
    # line1_form runs once per RLS step with mu > 0 (rls.gain).  Small products: M, the free
    # prediction, the motor error, line 3 of W_ar, the action, W_ra v_a, the prediction, the
    # perception, line 3 of W_pr and y'g of both RLS steps; Algorithm 3 adds the future, the
    # error, line 3 and y'g of W_fr; the dead-time form, W_pr v of each rolled reservoir step;
    # the fully connected network, W_ap v_p; its goal read-out, W_ag r; the future read-out
    # of the perception, W_fp v_p in [18] and in line 8's free prediction.
    n, n_a = ctrl.n_r, ctrl.state.P_a.shape[0]
    sizes = (n_a, n) + ((ctrl.state.P_f.shape[0],) if ctrl.delay else ())
    rolled = max(ctrl.dead_time - 1, 0)
    small = (11 + 4 * bool(ctrl.delay) + (rolled + 1 if ctrl.dead_time else 0)
             + bool(ctrl.motor_from_perception) + bool(ctrl.motor_from_goal)
             + 2 * bool(ctrl.delay and ctrl.future_from_perception))
    return Work(sizes=sizes, small=small,
                reservoir_steps=1 + rolled + bool(ctrl.dead_time), line1=forms, ticks=ticks)


class Floor:
    """The bare BLAS calls of :class:`Work` at ``n``, run as blocks of ticks."""

    def __init__(self, n: int, work: Work, regularize_every: int):
        rng = np.random.default_rng(0)
        self.W = rng.normal(size=(n, n)) / n
        self.W_in, self.inputs = rng.normal(size=(n, 2)), rng.normal(size=2)
        self.w, self.v = rng.normal(size=(1, n)), rng.normal(size=n)
        self.out, self.one = np.empty(n), np.empty(1)
        self.s, self.part = np.empty(n), np.empty(n)
        self.work, self.K = work, regularize_every
        # per side of an RLS matrix: P, a vector, an output, a square scratch and a downdate
        self.matrices = {}
        for m in sorted(set(work.sizes)):
            a = rng.normal(size=(m, m))
            self.matrices[m] = (a @ a.T / m + np.eye(m), rng.normal(size=m), np.empty(m),
                                np.empty((m, m)), 1e-3 * rng.normal(size=m))
        # RLS steps of each (side, form) of line 1 per regularising tick, as a running sum
        regularising_ticks = max(work.ticks // regularize_every, 1)
        self.line1_per_tick = {key: c / regularising_ticks for key, c in work.line1.items()
                               if key[1] != "none"}
        self.carried = dict.fromkeys(self.line1_per_tick, 0.0)

    def tick(self, regularising: bool) -> None:
        w, v, out = self.work, self.v, self.out
        for _ in range(w.reservoir_steps):
            np.tanh(v, out=self.s)
            np.dot(self.W, self.s, out=out)
            np.dot(self.W_in, self.inputs, out=self.part)
        for m in w.sizes:
            P, x, y, sq, h = self.matrices[m]
            np.dot(P, x, out=y)
            # the downdate as the RLS step does it (into the scratch: P kept)
            blas.dgemm(-1.0, h[:, None], h[None, :], beta=1.0, c=sq.T, overwrite_c=True)
        for _ in range(w.small):
            np.dot(self.w, v, out=self.one)
        if regularising:
            for (m, form), per_tick in self.line1_per_tick.items():
                P, sq = self.matrices[m][0], self.matrices[m][3]
                self.carried[m, form] += per_tick
                steps = int(self.carried[m, form])
                self.carried[m, form] -= steps
                for _ in range(steps):
                    if form == "first-order":
                        np.dot(P, P, out=sq)
                    else:  # exact: Cholesky, inverse of the factor, two products
                        c, _ = lapack.dpotrf(P.T, lower=False, clean=True)
                        inv, _ = lapack.dtrtri(c, lower=False)
                        np.dot(inv, np.dot(inv.T, P), out=sq)

    def block(self, ticks: int) -> float:
        t0 = time.perf_counter()
        for k in range(ticks):
            self.tick(k % self.K == 0)
        return (time.perf_counter() - t0) / ticks


def old_floor_block(n: int, matrices: int, rolled: int, ticks: int) -> float:
    """The old floor: ``matrices`` ``n x n`` products and ``rolled`` least reservoir steps a
    tick."""
    rng = np.random.default_rng(0)
    P, W, v, out, sq = (rng.normal(size=(n, n)), rng.normal(size=(n, n)) / n,
                        rng.normal(size=n), np.empty(n), np.empty((n, n)))
    t0 = time.perf_counter()
    for _ in range(ticks):
        for _ in range(matrices):
            np.dot(P, P, out=sq)
        for _ in range(rolled):
            np.dot(W, np.tanh(v), out=out)
    return (time.perf_counter() - t0) / ticks


def controller_blocks(ctrl, plant, ticks: int, counter: CallCounter | None = None):
    """Generator of the mean time of ``ctrl.step`` per tick over each block of the closed loop
    (the plant's output and update outside the timing; with ``counter``, the calls of
    ``ctrl.step`` alone are counted)."""
    ref = ic.targets.sine(period=100)(np.arange(ticks + ctrl.preview + BLOCK))
    x = plant.x0.copy()
    k = 0
    while True:
        spent = 0.0
        for _ in range(BLOCK):
            y = plant.output(x)
            r = ref[(k + ctrl.preview) % len(ref)]
            if counter is not None:
                sys.setprofile(counter)
            t0 = time.perf_counter()
            u = ctrl.step(y, r)
            spent += time.perf_counter() - t0
            if counter is not None:
                sys.setprofile(None)
            x = plant.update(x, u)
            k += 1
        yield spent / BLOCK


class CallCounter:
    """A ``sys.setprofile`` hook counting Python and C function calls (each costs about a
    microsecond, whatever ``n_r``: what a tick spends beyond its BLAS work)."""

    def __init__(self):
        self.count = 0

    def __call__(self, frame, event, arg) -> None:
        if event in ("call", "c_call"):
            self.count += 1

    def per_tick(self, run: Callable[[], None], ticks: int) -> float:
        """Calls per tick of ``run`` (``ticks`` ticks), profiled as a whole."""
        self.count = 0
        sys.setprofile(self)
        try:
            run()
        finally:
            sys.setprofile(None)
        return self.count / ticks


def measure(label: str, plant_name: str, params: dict, n: int, ticks: int) -> dict:
    """Ratios tick / floor and tick / old floor of one configuration at ``n_r = n``."""
    plant = ic.plants.make(plant_name, seed=1)

    def make():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return ic.IDRNN.for_plant(plant, seed=0, warmup=0, n_r=n, **params)

    work = count_work(make, plant_name, ticks)
    ctrl = make()
    floor = Floor(n, work, ctrl.regularize_every)
    matrices = len(work.sizes)
    rolled = max(ctrl.dead_time - 1, 0)
    blocks = controller_blocks(ctrl, ic.plants.make(plant_name, seed=1), ticks)
    ratios, old_ratios = [], []
    for _ in range(max(ticks // BLOCK, 3)):
        tick = next(blocks)
        f = floor.block(BLOCK)
        old = old_floor_block(n, matrices, rolled, BLOCK // 10)
        ratios.append(tick / f)
        old_ratios.append(tick / old)
    counter = CallCounter()
    next(controller_blocks(make(), ic.plants.make(plant_name, seed=1), ticks, counter))
    tick_calls = counter.count / BLOCK
    floor_calls = counter.per_tick(lambda: floor.block(BLOCK), BLOCK)
    return {"configuration": label, "n_r": n, "ratio": float(np.median(ratios)),
            "old_ratio": float(np.median(old_ratios)),
            "calls": (tick_calls, floor_calls),
            "line1": {f"{m}:{f}": c for (m, f), c in work.line1.items()}}


def run(sizes=(50, 100, 200, 400), ticks: int = 600) -> list[dict]:
    """Every configuration of :data:`CASES` at every size; a list of rows."""
    rows = []
    with threadpool_limits(limits=1):
        for label, plant_name, params in CASES:
            for n in sizes:
                rows.append(measure(label, plant_name, params, n, ticks))
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[50, 100, 200, 400])
    parser.add_argument("--ticks", type=int, default=600)
    args = parser.parse_args(argv)
    print(f"{'configuration':48s} {'n_r':>4s} {'tick/floor':>10s} {'tick/old floor':>14s} "
          f"{'calls a tick (tick, floor)':>27s}")
    for row in run(args.sizes, args.ticks):
        tick_calls, floor_calls = row["calls"]
        print(f"{row['configuration']:48s} {row['n_r']:4d} {row['ratio']:10.2f} "
              f"{row['old_ratio']:14.2f} {tick_calls:19.0f}, {floor_calls:.0f}")
    print("floor: the bare BLAS calls of the configuration's ticks (module docstring); "
          "goal: tick/floor <= 1.5 at n_r = 100 and 400")


if __name__ == "__main__":
    main()

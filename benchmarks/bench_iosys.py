"""``simulate`` against ``control.input_output_response`` on the same IDRNN closed loop.

The same plant and default IDRNN (``rnn-oscillatory``, seed 3; the IDRNN seed 0) run for the
same ticks by ``simulate`` and by ``input_output_response`` of ``closed_loop(plant, ctrl)``
(python-control's interconnection of the plant and the controller's system), in the same
process with one BLAS thread, alternated.  The trajectories are checked equal (to 1e-10, as
``tests/test_iosystem.py`` does), and the profile of one python-control run is split into
python-control's own code, the adapters (``ideomotor_ctrl/iosys``) and the controller's
``step``, to say where the time goes, with the number of ``step`` runs a tick (1: the adapter
plans each tick once).  simulate's own share: the same loop with a constant action in place of
the IDRNN, against the IDRNN's loop (the part of simulate's tick spent outside the controller).
Each timed call runs with the garbage collector paused (:func:`timed`) and the ratio is of the
best of the repeats: python-control's run allocates its state trajectory anew (83 MB at 500
ticks), and whether the allocator hands back memory already touched depends on what the
process ran before, so a median read 6 to 18 on one machine.  The 500 ticks are the
issue's own measure and the IDRNN's warm-up (motor learning starts at tick 500); longer runs
are dominated by python-control storing the state trajectory (20 715 floats a tick, about
250 MB at 1500 ticks).

Printed: ratios only (python-control / simulate; shares of the python-control run; steps a
tick; constant-action loop / IDRNN loop).

Run: ``python benchmarks/bench_iosys.py [--ticks 500] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import pstats
import time

import control
import numpy as np
from threadpoolctl import threadpool_limits

import ideomotor_ctrl as ic
from ideomotor_ctrl.iosys.loop import reference_input

REF = ic.targets.sine(period=100)


def _pair(ticks: int):
    plant = ic.plants.make("rnn-oscillatory", seed=3)
    ctrl = ic.IDRNN(seed=0)
    loop = ic.closed_loop(plant, ctrl)
    T, R = reference_input(loop, REF, ticks)
    return plant, ctrl, loop, T, R


def timed(fn) -> tuple[float, object]:
    """Process time of ``fn()`` and its result, the garbage collector collected before and
    paused during the call (as ``timeit`` does), so the objects earlier work left in the
    process do not slow one side's collections more than the other's."""
    gc.collect()
    gc.disable()
    try:
        t0 = time.process_time()
        out = fn()
        return time.process_time() - t0, out
    finally:
        gc.enable()


def time_simulate(ticks: int) -> tuple[float, object]:
    plant, ctrl, *_ = _pair(ticks)
    return timed(lambda: ic.simulate(plant, ctrl, REF, steps=ticks))


def time_iosys(ticks: int) -> tuple[float, object]:
    _, _, loop, T, R = _pair(ticks)
    return timed(lambda: control.input_output_response(loop, T, R, X0=loop.x0))


class Constant:
    """A controller that always answers the same action: simulate's loop alone."""

    n_y = n_u = 1
    preview = 0

    def __init__(self):
        self.u = np.zeros(1)

    def step(self, y, r):
        return self.u


def loop_share(ticks: int, repeats: int = 3) -> float:
    """simulate with a constant action / simulate with the IDRNN, same plant and reference
    (best of ``repeats`` each, process time)."""
    best = {"constant": np.inf, "idrnn": np.inf}
    for _ in range(repeats):
        for name in best:
            plant = ic.plants.make("rnn-oscillatory", seed=3)
            ctrl = Constant() if name == "constant" else ic.IDRNN(seed=0)
            t0 = time.process_time()
            ic.simulate(plant, ctrl, REF, steps=ticks)
            best[name] = min(best[name], time.process_time() - t0)
    return best["constant"] / best["idrnn"]


def shares(ticks: int) -> tuple[dict[str, float], float]:
    """Shares of one ``input_output_response`` run's time (cumulative, by where it runs), and
    the IDRNN's ``step`` runs a tick in it."""
    _, _, loop, T, R = _pair(ticks)
    prof = cProfile.Profile()
    prof.enable()
    control.input_output_response(loop, T, R, X0=loop.x0)
    prof.disable()
    stats = pstats.Stats(prof).stats
    total = sum(v[2] for v in stats.values())  # tottime over every function

    def own(pred) -> float:
        return sum(v[2] for k, v in stats.items() if pred(k[0], k[2])) / total

    step = max((v for k, v in stats.items() if k[2] == "step" and "idrnn" in k[0]),
               key=lambda v: v[3])
    return {
        "IDRNN step (cumulative)": step[3] / total,
        "adapters, own code (ideomotor_ctrl/iosys)": own(lambda f, n: "ideomotor_ctrl/iosys" in f),
        "python-control, own code": own(lambda f, n: "/control/" in f),
        "state vector copies (state.py)": own(lambda f, n: f.endswith("ideomotor_ctrl/state.py")),
    }, step[1] / ticks


def run(ticks: int = 500, repeats: int = 3) -> dict:
    """The ratio of the best of ``repeats`` times, python-control's over simulate's, the
    equality check and the shares."""
    best = {"sim": np.inf, "ios": np.inf}
    with threadpool_limits(limits=1):
        for _ in range(repeats):
            t_sim, sim = time_simulate(ticks)
            t_ios, resp = time_iosys(ticks)
            best = {"sim": min(best["sim"], t_sim), "ios": min(best["ios"], t_ios)}
        equal = bool(np.allclose(resp.outputs[1], sim.u[:, 0], rtol=0, atol=1e-10)
                     and np.allclose(resp.outputs[0], sim.y[:, 0], rtol=0, atol=1e-10))
        parts, steps = shares(ticks)
        return {"ticks": ticks, "ratio": best["ios"] / best["sim"], "equal": equal,
                "shares": parts, "steps_per_tick": steps,
                "loop_share": loop_share(ticks, repeats)}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=500)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    out = run(args.ticks, args.repeats)
    print(f"{args.ticks} ticks, default IDRNN on rnn-oscillatory: input_output_response / "
          f"simulate = {out['ratio']:.1f} (goal >= 20); trajectories equal: {out['equal']}")
    for name, share in out["shares"].items():
        print(f"  {name:45s} {share:6.1%} of the python-control run")
    print(f"  IDRNN step runs a tick in the python-control run: {out['steps_per_tick']:.2f}")
    print(f"  simulate with a constant action / with the IDRNN: {out['loop_share']:.3f} "
          "(simulate's own share of its tick)")


if __name__ == "__main__":
    main()

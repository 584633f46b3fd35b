"""Peak memory of a long ``simulate`` run, against the 300 MB limit, and what python-control
would store for the same run.

``simulate`` stores ``y``, ``u``, ``r`` (and chosen signals) per tick, never the controller's
state, so a 50 000-tick delayed-IDRNN run (the paper's ``rnn-delayed``, ``delay=50``, the
paper's Algorithm 3: ``future_moves=False``) needs
little beyond the controller itself.  ``input_output_response`` of the learning form stores the
whole state at every tick (every RLS matrix), which the second line prints for comparison:
that is why long runs belong to ``simulate``.

Measured: the peak of Python and numpy allocations during the run (``tracemalloc``), and the
process's peak resident memory (``resource``, which includes the interpreter and the imported
libraries).  Printed as ratios to the limit: below 1 passes.

Run: ``python benchmarks/bench_memory.py [--ticks 50000] [--delay 50]``
"""

from __future__ import annotations

import argparse
import resource
import sys
import tracemalloc

import ideomotor_ctrl as ic
from ideomotor_ctrl.protocols import state_floats

LIMIT_MB = 300.0


def measure(ticks: int = 50_000, delay: int = 50) -> dict:
    """Peak allocations and resident memory of one long run, and what python-control would
    store for it, in MB and as ratios to :data:`LIMIT_MB`."""
    plant = ic.plants.make("rnn-delayed", seed=1)
    ctrl = ic.IDRNN(seed=0, delay=delay, future_moves=False)
    tracemalloc.start()
    run = ic.simulate(plant, ctrl, ic.targets.sine(period=100), steps=ticks,
                      record=("prediction",))
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    rss_mb = rss / (1e6 if sys.platform == "darwin" else 1e3)  # bytes on macOS, kB on Linux
    iosys_mb = state_floats(ctrl) * 8 * ticks / 1e6
    return {"ticks": ticks, "delay": delay, "status": run.status, "peak_mb": peak / 1e6,
            "rss_mb": rss_mb, "iosys_mb": iosys_mb, "limit_mb": LIMIT_MB,
            "state_floats": state_floats(ctrl)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=50_000)
    ap.add_argument("--delay", type=int, default=50)
    args = ap.parse_args(argv)
    m = measure(args.ticks, args.delay)
    print(f"simulate: {m['ticks']} ticks of IDRNN(delay={m['delay']}, future_moves=False) on "
          f"rnn-delayed, status {m['status']}")
    print(f"  peak allocations during the run (tracemalloc): {m['peak_mb']:.1f} MB, "
          f"ratio to {LIMIT_MB:.0f} MB: {m['peak_mb'] / LIMIT_MB:.3f}")
    print(f"  peak resident memory of the process (resource): {m['rss_mb']:.1f} MB, "
          f"ratio to {LIMIT_MB:.0f} MB: {m['rss_mb'] / LIMIT_MB:.3f}")
    print(f"input_output_response of the learning form would store {m['state_floats']} floats "
          f"a tick: {m['iosys_mb'] / 1e3:.1f} GB for this run (ratio to {LIMIT_MB:.0f} MB: "
          f"{m['iosys_mb'] / LIMIT_MB:.0f})")
    return 0 if max(m["peak_mb"], m["rss_mb"]) < LIMIT_MB else 1


if __name__ == "__main__":
    raise SystemExit(main())

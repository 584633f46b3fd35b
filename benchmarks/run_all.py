"""Run every benchmark and write the documentation page ``docs/benchmarks.rst`` from them.

One command: ``python benchmarks/run_all.py`` (writes the committed page).  The page holds
ratios only (a time against a floor or a reference measured in the same run), memory in MB, the
machine's cores and BLAS kernel, and this command; never wall times.  ``--quick`` runs each
benchmark smaller (a smoke test of the page, not for committing) and ``--only`` some sections:
both need ``--out PATH`` elsewhere than the committed page, which they would overwrite.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import platform
import sys
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_info

HERE = Path(__file__).resolve().parent
PAGE = HERE.parent / "docs" / "benchmarks.rst"
sys.path.insert(0, str(HERE))

import bench_batched_floor  # noqa: E402
import bench_blas_threads  # noqa: E402
import bench_idrnn  # noqa: E402
import bench_iosys  # noqa: E402
import bench_memory  # noqa: E402
import bench_nmpc  # noqa: E402
import bench_sweep  # noqa: E402

COMMAND = "python benchmarks/run_all.py"


def _table(header: list[str], rows: list[list[str]]) -> str:
    """An RST simple table."""
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    rule = "  ".join("=" * w for w in widths)
    line = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True))  # noqa: E731
    return "\n".join([rule, line(header), rule, *(line(r) for r in rows), rule])


def machine() -> str:
    """Cores, CPU and BLAS of this machine, one line."""
    blas = [f"{p['internal_api']} {p['version']} ({p['architecture']} kernel)"
            for p in threadpool_info() if p["user_api"] == "blas"]
    return (f"{os.cpu_count()} cores, {platform.machine()} {platform.processor() or ''}, "
            f"Python {platform.python_version()}, numpy {np.__version__}, BLAS: "
            f"{'; '.join(sorted(set(blas))) or 'unknown'}; load average at the start "
            f"{os.getloadavg()[0]:.1f}").replace("  ", " ")


def section(title: str, text: str) -> str:
    return f"{title}\n{'-' * len(title)}\n\n{text}\n"


def idrnn_section(quick: bool) -> str:
    sizes = (50, 100) if quick else (50, 100, 200, 400)
    rows = []
    for label, plant, params in bench_idrnn.CASES:
        for n in sizes:
            ticks = 200 if quick else (600 if n <= 100 else 300)
            with bench_idrnn.threadpool_limits(limits=1):
                r = bench_idrnn.measure(label, plant, params, n, ticks)
            calls = "{:.0f} / {:.0f}".format(*r["calls"])
            rows.append([label, str(n), f"{r['ratio']:.2f}", f"{r['old_ratio']:.2f}", calls])
    return section("IDRNN per tick against its floor", (
        "``benchmarks/bench_idrnn.py``: the mean time of ``IDRNN.step`` per tick over blocks "
        "of 100 ticks of the closed loop, against the floor of the same configuration (the "
        "bare BLAS calls its ticks need: matrix-vector products, rank-one updates, "
        "``tanh``, the rolled reservoir steps of the dead-time form and line 1's share, in "
        "the forms of line 1 the run took; the default's ``P_a`` is ``n_r + n_y + q`` square, "
        "the fully connected network with its goal read-out), and against the old floor "
        "(one ``n_r x n_r`` product per RLS matrix every tick).  Medians over blocks; goal: "
        "at most 1.5 at ``n_r`` = 100 and 400.  "
        "The last column counts the Python and C function calls of a tick and of its floor "
        "(``sys.setprofile``): each costs about a microsecond whatever ``n_r``, which is what "
        "keeps the small networks above their floor.\n\n" + _table(
            ["configuration", "n_r", "tick / floor", "tick / old floor",
             "calls a tick (tick / floor)"], rows)))


def iosys_section(quick: bool) -> str:
    repeats = 1 if quick else 3
    out = bench_iosys.run(ticks=200 if quick else 500, repeats=repeats)
    rows = [[name, f"{share:.0%}"] for name, share in out["shares"].items()]
    return section("simulate against input_output_response", (
        f"``benchmarks/bench_iosys.py``: {out['ticks']} ticks of the default IDRNN on "
        f"``rnn-oscillatory``, its warm-up (CPU time, the best of {repeats} each, same "
        f"process, the garbage collector paused).  ``input_output_response`` of "
        f"``closed_loop(plant, ctrl)`` takes **{out['ratio']:.1f}** times as long as "
        f"``simulate`` (goal: at least 20); trajectories equal to 1e-10: {out['equal']}.  "
        f"Where python-control's run spends its time:\n\n"
        + _table(["part", "share of the run"], rows)))


def memory_section(quick: bool) -> str:
    m = bench_memory.measure(ticks=5000 if quick else 50_000)
    rows = [["peak allocations during the run (tracemalloc)", f"{m['peak_mb']:.1f}",
             f"{m['peak_mb'] / m['limit_mb']:.3f}"],
            ["peak resident memory of the process", f"{m['rss_mb']:.0f}",
             f"{m['rss_mb'] / m['limit_mb']:.3f}"],
            ["what input_output_response would store (states)", f"{m['iosys_mb']:.0f}",
             f"{m['iosys_mb'] / m['limit_mb']:.0f}"]]
    return section("Memory of a long run", (
        f"``benchmarks/bench_memory.py``: ``simulate`` of {m['ticks']} ticks of "
        f"``IDRNN(delay={m['delay']}, future_moves=False)`` on ``rnn-delayed`` (status "
        f"{m['status']}), against "
        f"a limit of {m['limit_mb']:.0f} MB.\n\n"
        + _table(["measure", "MB", f"ratio to {m['limit_mb']:.0f} MB"], rows)))


def nmpc_section(quick: bool) -> str:
    out = bench_nmpc.measure(ticks=100 if quick else 600, ipopt_ticks=20 if quick else 100)
    rows = [[r["controller"], str(r["ticks"]), f"{r['median_ratio']:.0f}",
             f"{r['p95_ratio']:.0f}", f"{r['iterations']:.2f}", f"{r['failures']:.0f}"]
            for r in out["rows"]]
    return section("NMPC per tick", (
        f"``benchmarks/bench_nmpc.py``: set-point steps on the heating tank, ``N2 = "
        f"{out['N2']}``, ``Nu = 3``; the controller's time per tick against one 100 x 100 "
        f"matrix product measured in the same run.\n\n"
        + _table(["controller", "ticks", "median / product", "p95 / product",
                  "iterations per tick", "failures"], rows)))


def sweep_section(quick: bool) -> str:
    out = bench_sweep.run(seeds=40 if quick else 1000, jobs=2)
    rows = [[r["executor"], str(r["jobs"]), f"{r['speedup']:.2f}", f"{r['per_worker']:.2f}"]
            for r in out["rows"]]
    return section("A sweep on the executors", (
        f"``benchmarks/bench_sweep.py``: {out['runs']} runs of {out['steps']} ticks (an "
        f"inline scenario, ``ideomotor_ctrl.compare.run_scenario``, no report) serially, on "
        f"local processes and on a Dask LocalCluster, wall time.  Same trajectories on every "
        f"executor: {out['same_numbers']}.\n\n"
        + _table(["executor", "workers", "speed-up over serial", "speed-up per worker"],
                 rows)))


def threads_section(quick: bool) -> str:
    med = bench_blas_threads.measure(ticks=500 if quick else 1500, repeats=1 if quick else 3)
    rows = [["pinned (simulate's default) / one thread from the start",
             f"{med['pinned'] / med['env-1']:.2f}"],
            ["environment's threads left as they are / one thread from the start",
             f"{med['free'] / med['env-1']:.2f}"]]
    return section("BLAS threads", (
        "``benchmarks/bench_blas_threads.py``: ``simulate`` of the default IDRNN in fresh "
        "processes, alternated.  Goal: pinned at most 1.25.\n\n"
        + _table(["ratio of median times", "ratio"], rows)))


def batched_section(quick: bool) -> str:
    rows = [[str(r["batch"]), f"{r['over_b1']:.2f}", f"{r['tick_over']:.2f}"]
            for r in bench_batched_floor.measure(seed_ticks=512 if quick else 4096,
                                                 repeats=1 if quick else 5)]
    return section("What batching seeds could buy", (
        "``benchmarks/bench_batched_floor.py``: the bare linear algebra of Algorithm 2's tick "
        "(the reservoir step, the gains, rank-one downdates and weight updates of ``P_p`` and "
        "``P_a``, the read-outs) stacked over B seeds in numpy, ``n_r = 100``, per seed-tick; "
        "a batched IDRNN would add its bookkeeping to it.  Goal of a batched IDRNN: B = 32 at "
        "least 5 times B = 1 (not built: the bare work reaches the speed-up in the second "
        "column at best).\n\n"
        + _table(["B", "speed-up over B = 1", "IDRNN tick / batched per seed-tick"], rows)))


SECTIONS = (idrnn_section, iosys_section, memory_section, nmpc_section, sweep_section,
            threads_section, batched_section)


def main(argv=None) -> int:
    names = [fn.__name__ for fn in SECTIONS]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=PAGE,
                        help=f"where to write the page (default the committed {PAGE.name}; "
                             "--quick and --only need another path)")
    parser.add_argument("--quick", action="store_true",
                        help="smaller runs: a smoke test of the page, not for committing")
    parser.add_argument("--only", nargs="+", default=None, choices=names, metavar="SECTION",
                        help=f"sections to run (default all): {', '.join(names)}")
    args = parser.parse_args(argv)
    if (args.quick or args.only) and args.out.resolve() == PAGE.resolve():
        parser.error(f"--quick and --only write a partial or smaller page: give --out PATH "
                     f"other than the committed {PAGE} (it holds the full run's numbers)")
    head = machine()
    parts = []
    for fn in SECTIONS:
        if args.only and fn.__name__ not in args.only:
            continue
        print(f"running {fn.__name__} ...", flush=True)
        parts.append(fn(args.quick))
        print(parts[-1], flush=True)
    title = "Benchmarks"
    page = (f".. Generated by ``{COMMAND}``: do not edit.\n\n{title}\n{'=' * len(title)}\n\n"
            f"Ratios only, each against a floor or a reference measured in the same run (wall "
            f"times depend on the machine and its load, and are not kept).  Regenerate with "
            f"``{COMMAND}{' --quick' if args.quick else ''}``.\n\n"
            f"Machine: {head}.  Generated {_dt.date.today().isoformat()}.\n\n"
            + "\n".join(parts))
    Path(args.out).write_text(page)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

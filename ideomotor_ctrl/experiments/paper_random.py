"""The paper's first experiments over many draws: random networks, the oscillator, the delayed
network (paper Figs. 2 to 6; PLANTS.md sections 1 and 2).

For each plant and each controller specification, ``seeds`` runs; seed ``s`` draws the plant
and the controller from separate streams (:func:`ideomotor_ctrl.seeding.seed_streams`).  The
error of a run is the mean ``|y - r|`` over its last 100 ticks (the paper's "L1 error over the
last 100 time steps", sum or mean unsaid: PAPER-NOTES item 9).  A run that did not finish
(diverged, invalid measurement, controller fault) counts as diverged and its error as
infinite; so does a finished run whose output is running away at its end
(:func:`ideomotor_ctrl.metrics.running_away`: growing over each of the last four 250-tick
windows beyond ten times the target's amplitude), as on an integrating plant the actions cannot
hold, which grows about linearly and so never reaches the simulation's ``|y| > 1e6`` in 3000
ticks.  The delayed IDRNN is given the reference ``delay`` ticks ahead (its
``preview``), so its error is the plain ``|y[k] - r[k]|``: the "delay alignment" the table names.
Each run also records its ``worst_window`` (:func:`burst_window`), the largest 100-tick mean
error after the first convergence, which shows a burst that the error at the end does not.

Other controllers join the table by appending a :class:`ControllerSpec` to
:data:`CONTROLLER_SPECS` (a factory of the case, the plant and the seed).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .. import plants as plant_registry
from ..controllers.idrnn import IDRNN
from ..controllers.presets import resolve, through_dead_time
from ..metrics import running_away
from ..seeding import seed_streams
from ..simulate import simulate
from ..targets import sine
from . import provenance
from .provenance import fingerprint, settings


@dataclass(frozen=True)
class PlantCase:
    """One plant of the experiment with the paper's plant-specific settings."""

    plant: str
    steps: int
    delay: int = 0
    lambda_f: float | None = None
    paper_eta: float = 1.0
    paper_figure: float | None = None
    paper_note: str = ""
    burst_from: int = 1000  # the first tick of the burst windows (:func:`burst_window`)
    dead_time: int = 0  # the plant's input delay, which the default runs Algorithm 2 through


CASES = [
    PlantCase("rnn-converging", 3000, paper_figure=0.0006, paper_note="Fig. 2"),
    PlantCase("rnn-oscillatory", 3000, paper_figure=0.0046, paper_note="Fig. 3"),
    PlantCase("rnn-diverging", 3000, paper_figure=0.0017, paper_note="Fig. 4"),
    PlantCase("linear-oscillator", 3000, delay=20, lambda_f=0.995, paper_eta=1e-4,
              paper_note="Fig. 5 (no figure given)"),
    PlantCase("rnn-delayed", 6000, delay=55, paper_eta=1e4,
              paper_note="Fig. 6: converges after about 4000 ticks", burst_from=4000,
              dead_time=50),
]

#: A run's ``worst_window``: its largest mean error over ``BURST_WINDOW`` ticks from the case's
#: ``burst_from`` on, past the warm-up (500 ticks) and the first convergence (for
#: ``rnn-delayed`` past the paper's, about 4000 ticks), so a burst that recovers shows.
BURST_WINDOW = 100


def burst_window(case: PlantCase) -> tuple[int, int]:
    """``(start, window)`` of the ``worst_window`` of ``case``'s runs: :data:`BURST_WINDOW`
    ticks from ``case.burst_from`` on; a run too short for it takes its last two thirds (the
    quick run's 600 ticks: from tick 200), in windows no longer than those.

    Examples
    --------
    >>> burst_window(CASES[-1]), burst_window(replace(CASES[0], steps=600))
    ((4000, 100), (200, 100))
    """
    start = case.burst_from
    if start > case.steps - BURST_WINDOW:
        start = case.steps // 3
    return start, min(BURST_WINDOW, case.steps - start)


@dataclass(frozen=True)
class ControllerSpec:
    """A row group of the table: a label, a factory and the settings to print beside it."""

    label: str
    factory: Callable  # (case, plant, seed) -> controller
    settings: str = ""
    plants: tuple[str, ...] | None = None  # None: every case
    max_seeds: int | None = None  # a costly controller runs on the first seeds only
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class IDRNNFactory:
    """A picklable IDRNN factory for :func:`run_one`: the preset, ``params`` and the case's
    plant-specific settings (``delay``, ``lambda_f``; the paper's ``eta`` for paper-literal).

    The default preset runs a case with a dead time through it (Algorithm 2 with the case's
    ``dead_time``, in place of the paper's Algorithm 3 with ``delay``) unless ``params`` choose
    the algorithm themselves: a ``delay`` or ``horizon``, or a ``dead_time`` (0: the case's
    Algorithm 3).
    """

    params: tuple = ()
    preset: str = "default"

    def __call__(self, case: PlantCase, plant, seed) -> IDRNN:
        return IDRNN(preset=self.preset, seed=seed, **self._params(case))

    def _params(self, case: PlantCase) -> dict:
        kw, given = {"delay": case.delay}, dict(self.params)
        if through_dead_time(given, case.dead_time, self.preset):
            kw = {"delay": 0, "dead_time": case.dead_time}
        elif given.get("dead_time") and "delay" not in given:
            kw["delay"] = 0  # a dead time given runs Algorithm 2 through it
        if case.lambda_f is not None:
            kw["lambda_f"] = case.lambda_f
        if self.preset == "paper-literal":
            kw["eta"] = case.paper_eta
        return kw | dict(self.params)

    def resolved(self, case: PlantCase) -> dict:
        """Every parameter the IDRNN of ``case`` runs with (:func:`~.presets.resolve`)."""
        kw = self._params(case)
        delay = kw.pop("delay")
        return {"preset": self.preset, "delay": delay} | resolve(kw, delay=delay,
                                                                  preset=self.preset)


def _pid_relay(case: PlantCase, plant, seed):
    """PID tuned on each plant draw by a relay experiment (Ziegler-Nichols rule)."""
    from ..controllers.pid_tuning import relay_autotune

    return relay_autotune(plant, rule="ziegler-nichols").pid()


#: NEPSAC's criterion per plant (:meth:`~ideomotor_ctrl.controllers.nmpc.NEPSAC.for_tracking`):
#: 31 outputs after the dead time and a light move weight, except on the linear oscillator,
#: whose output has an unstable zero (``z = 1.045``: ``C (zI - A)^-1 B = 0.1 (z - 1.045) /
#: det``): a criterion that short inverts it and the input runs away
#: (``test_the_oscillators_unstable_zero_needs_the_long_criterion``); 150 outputs and weight 1
#: look far enough past it.
NEPSAC_CRITERION = {"linear-oscillator": {"horizon": 149, "lam": 1.0}}


def _nepsac(case: PlantCase, plant, seed):
    """NEPSAC with the plant as model, following the sine known ahead (the look-ahead)."""
    from ..controllers.nmpc import NEPSAC

    return NEPSAC.for_tracking(plant, **NEPSAC_CRITERION.get(case.plant, {}))


def _dra(case: PlantCase, plant, seed):
    """The DRA with settings screened on 10 seeds of the three instantaneous networks (delta 2,
    lambda 0.99, read-out on [v, inputs, 1]); delta = the IDRNN's delay on the delayed plants."""
    from ..controllers.dra import DRA

    return DRA.for_plant(plant, seed=seed, delay=max(2, case.delay), lam=0.99,
                         readout_inputs=True, readout_bias=True)


CONTROLLER_SPECS: list[ControllerSpec] = [
    ControllerSpec("IDRNN default", IDRNNFactory(),
                   "preset default; delay and lambda_f per plant (paper)"),
    ControllerSpec("IDRNN paper-literal", IDRNNFactory(preset="paper-literal"),
                   "Algorithms 2/3 as printed; paper's eta per plant"),
    ControllerSpec("PID relay", _pid_relay,
                   "relay experiment on each draw (d=0.2, r0=0), Ziegler-Nichols gains"),
    ControllerSpec("NEPSAC", _nepsac,
                   "model = the plant; the sine known ahead (look-ahead); N1 = dead time, "
                   "N2 = dead time + 30, every move that reaches the criterion free (Nu = 31), "
                   "lam = 0.01; on the linear oscillator (an unstable zero) N2 = 150, Nu = 150, "
                   "lam = 1; first 10 seeds", max_seeds=10),
    ControllerSpec("DRA", _dra,
                   "delta = 2, or the IDRNN's delay (20, 55) on the delayed plants; lambda = "
                   "0.99, mu = 1e-6, read-out on [v, inputs, 1]; reservoir the IDRNN's"),
]


def setup(case: PlantCase, spec: ControllerSpec, seed: int) -> tuple:
    """The plant draw and the controller of one run, and the fingerprint of what the run is
    made with (:mod:`.provenance`: the case and the controller's ``params``)."""
    plant_seed, ctrl_seed = seed_streams(seed)
    plant = plant_registry.make(case.plant, seed=plant_seed)
    ctrl = spec.factory(case, plant, ctrl_seed)
    return plant, ctrl, fingerprint(f"{case.plant} {case.steps} ", settings(ctrl.params))


def stale(rows: list[dict]) -> list[tuple[str, str]]:
    """The (plant, controller) groups of stored ``rows`` whose first seed's fingerprint is not
    the one the code makes now: a table made with other parameters."""
    cases, specs = {c.plant: c for c in CASES}, {s.label: s for s in CONTROLLER_SPECS}

    def made_with(r):
        if r["plant"] in cases and r["controller"] in specs:
            return setup(cases[r["plant"]], specs[r["controller"]], int(r["seed"]))[2]
        return None

    return provenance.stale(rows, lambda r: (r["plant"], r["controller"]), made_with)


def run_one(case: PlantCase, spec: ControllerSpec, seed: int, *, record: bool = False):
    """One run of the experiment; returns its summary (and the run when ``record``)."""
    plant, ctrl, made_with = setup(case, spec, seed)
    run = simulate(plant, ctrl, sine(period=100), case.steps, record_states=record,
                   record=("perception", "future") if record else ())
    start, window = burst_window(case)
    summary = {"plant": case.plant, "controller": spec.label, "seed": seed,
               "status": run.status, "end_tick": run.end_tick, "mae_last100": run.mae(last=100),
               "ran_away": run.finished and running_away(run.tracked, run.r),
               "worst_window": run.worst_window(window=window, start=start),
               "fingerprint": made_with}
    return (summary, run) if record else summary


def _job(args):
    """One run with one BLAS thread: the products are small and the workers run in parallel
    (OpenBLAS's threads are many times slower on a loaded 2-core machine)."""
    from threadpoolctl import threadpool_limits

    case, spec_idx, seed = args  # specs by index: their factories need not pickle
    with threadpool_limits(limits=1):
        return run_one(case, CONTROLLER_SPECS[spec_idx], seed)


def summarise(rows: list[dict]) -> dict:
    """Median, 90th percentile, success fractions and divergence fraction of a row group
    (diverged: not finished, or running away at the end)."""
    err = np.array([r["mae_last100"] for r in rows], dtype=float)
    finished = np.array([r["status"] == "finished" and not r["ran_away"] for r in rows])
    return {
        "seeds": len(rows),
        "median": float(np.median(err)),
        "p90": float(np.percentile(err, 90, method="higher")),  # defined with inf errors too
        "below_0.01": float(np.mean(err < 0.01)),
        "below_0.05": float(np.mean(err < 0.05)),
        "diverged": float(np.mean(~finished)),
    }


def _fmt(v: float) -> str:
    return "-" if not math.isfinite(v) else f"{v:.2g}"


def run(out: Path, seeds: int | None = None, jobs: int = 2, quick: bool = False) -> list[Path]:
    """Run the experiment and write the table (Markdown, CSV) and the figures under
    ``out / "paper"``.  Returns the paths written."""
    seeds = (3 if quick else 50) if seeds is None else seeds
    if seeds < 1:
        raise ValueError(f"seeds={seeds} must be >= 1")
    cases = [replace(c, steps=600) for c in CASES] if quick else CASES
    out = Path(out) / "paper"
    out.mkdir(parents=True, exist_ok=True)
    jobs_list = [(c, j, s) for c in cases for j, spec in
                 enumerate(CONTROLLER_SPECS) if spec.plants is None or c.plant in spec.plants
                 for s in range(min(seeds, spec.max_seeds or seeds))]
    from tqdm import tqdm

    progress = dict(total=len(jobs_list), desc="random-networks", unit="run", mininterval=5)
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            rows = list(tqdm(pool.map(_job, jobs_list, chunksize=2), **progress))
    else:
        rows = [_job(a) for a in tqdm(jobs_list, **progress)]
    written = [_write_csv(out / "random-networks-runs.csv", rows)]
    table = []
    for case in cases:
        for spec in CONTROLLER_SPECS:
            group = [r for r in rows if r["plant"] == case.plant and r["controller"] == spec.label]
            if group:
                table.append({"plant": case.plant, "controller": spec.label} | summarise(group)
                             | {"paper": case.paper_figure, "paper_note": case.paper_note,
                                "settings": spec.settings})
    written.append(_write_csv(out / "random-networks.csv", table))
    written.append(_write_markdown(out / "random-networks.md", table, seeds, quick))
    written += _figures(out, rows, cases)
    return written


def _write_csv(path: Path, rows: list[dict]) -> Path:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return path


def _write_markdown(path: Path, table: list[dict], seeds: int, quick: bool) -> Path:
    lines = [
        "# The paper's first experiments over many draws",
        "",
        "Generated by `ideomotor-ctrl reproduce random-networks"
        + (" --quick" if quick else "") + f" --seeds {seeds}`; do not edit by hand.",
        "",
        "Error: mean |y[k] - r[k]| over the last 100 ticks (3000-tick runs, 6000 for "
        "`rnn-delayed`), target sin(2 pi k / 100). A seed draws both the plant and the network "
        "(separate streams). Diverged: the run ended early (|y| > 1e6, non-finite measurement "
        "or controller fault; its error counts as infinite) or its output was running away at "
        "the end (over each of the last four 250-tick windows, max |y| above 10 and growing; "
        "a burst that recovers does not count). The delayed "
        "IDRNN is fed r[k + delay] (its preview), so y[k] is compared with r[k] without lag. "
        "Paper: its single hand-picked draw per plant (mean assumed, PAPER-NOTES item 9).",
        "",
        "| plant | controller | seeds | median | p90 | < 0.01 | < 0.05 | diverged | paper |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for t in table:
        paper = t["paper_note"] if t["paper"] is None else f"{t['paper']:g} ({t['paper_note']})"
        lines.append(
            f"| {t['plant']} | {t['controller']} | {t['seeds']} | {_fmt(t['median'])} | "
            f"{_fmt(t['p90'])} | {t['below_0.01']:.2f} | {t['below_0.05']:.2f} | "
            f"{t['diverged']:.2f} | {paper} |")
    lines += ["", "Settings:", ""]
    for label in dict.fromkeys(t["controller"] for t in table):
        settings = next(t["settings"] for t in table if t["controller"] == label)
        lines.append(f"- {label}: {settings}")
    lines += ["", "Figures: `random-networks-<plant>.png`, the run of the default IDRNN whose "
              "error is the median of its seeds (states grey, y blue, u red, r green)."]
    path.write_text("\n".join(lines) + "\n")
    return path


def _figures(out: Path, rows: list[dict], cases: list[PlantCase]) -> list[Path]:
    from ..plotting import plot_run, pyplot

    plt = pyplot()
    written = []
    spec = CONTROLLER_SPECS[0]
    for case in cases:
        group = [r for r in rows if r["plant"] == case.plant and r["controller"] == spec.label]
        if not group:
            continue
        errs = np.array([r["mae_last100"] for r in group])
        order = np.argsort(errs, kind="stable")
        typical = group[order[len(order) // 2]]
        _, res = run_one(case, spec, typical["seed"], record=True)
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5.2), sharex=False)
        plot_run(res, ax1, title=f"{case.plant}, {spec.label}, seed {typical['seed']} "
                 f"(median error {typical['mae_last100']:.2g}; {case.paper_note})")
        plot_run(res, ax2, start=max(0, len(res.y) - 300), states=False,
                 signals=("perception", "future"), title="last 300 ticks")
        ax1.set_ylim(-4, 4)
        fig.tight_layout()
        path = out / f"random-networks-{case.plant}.png"
        fig.savefig(path, dpi=80)
        plt.close(fig)
        written.append(path)
    return written

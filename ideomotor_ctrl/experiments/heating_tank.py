"""The paper's heating-tank comparison (section "Short comparison with the double reservoir
architecture"; PLANTS.md sections 3 and 4): ``ideomotor-ctrl reproduce heating-tank``.

50 000 ticks of the heating tank following the benchmark profile ``z`` (900-tick period), for:

- the DRA with the paper's parameters (``delta = 20``, ``lambda = 0.9999``, ``mu = 1e-6``);
- the delayed IDRNN initialised from 3000 ticks of that very DRA run
  (:func:`~ideomotor_ctrl.controllers.initialise.initialise_from`, ``P_a`` reset to 0.002 I),
  then learning online with the paper's parameters (``delta = 20``, ``lambda_p = lambda_a =
  lambda_f = 0.9999``, ``mu_p = mu_f = mu_a = 1e-6``; the rest the IDRNN's default preset, and
  no warm-up: it continues from the initialisation);
- the same IDRNN (same reservoir draw) randomly initialised, which the paper says fails;
- whatever baselines are registered when the experiment runs (``pid-relay``: a PID tuned by a
  relay experiment on the plant; ``nepsac``: the NMPC with the plant as its model).  The plant
  has no randomness and these are deterministic, so they run once.

Index (the paper's): the L1 distance between ``z[k]`` and ``y[k + delta]`` over a sliding
window of 900 ticks, reported as a mean in degC (:func:`~ideomotor_ctrl.metrics.sliding_l1`,
``delay = delta``).  The paper's convention is that the target ``z[k]`` known at tick ``k`` is
the goal for ``y[k + delta]``: every controller is shown ``z[k]`` at tick ``k`` as its ``r``
(``simulate`` passes ``r[k + preview]``, so the reference handed to it is ``z`` shifted by the
controller's preview).  The DRA and the IDRNN use the ``delta``-tick announcement by
construction, and so does NEPSAC (its ``look_ahead`` with ``preview = delta``: ``y[k + j]``
aims at ``z[k + j - delta]`` for ``j <= delta`` and at ``z[k]`` beyond); the PID takes
``z[k]`` as its current set point (its own lag then counts in the index, for better or
worse).  "The index at tick ``t``" is the last window known
at ``t``: reference ticks ``t - delta - 900 .. t - delta - 1``.  The initialised IDRNN's ticks
are its own, counted after the 3000 initialisation ticks (the paper "simulated the IDRNN and
the DRA control for 50000 time steps"); the period of ``z`` equals the window, so the index
does not depend on the phase at which a run starts.

Seed ``s``: ``seed_streams(s, 3)``; stream 1 draws the DRA (the teacher), stream 2 the IDRNN
(both IDRNN rows get the same reservoir).  Runs go to at most two worker processes, one BLAS
thread each.
"""

from __future__ import annotations

import inspect
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import controllers as controller_registry
from .. import plants as plant_registry
from ..controllers.dra import DRA
from ..controllers.idrnn import IDRNN
from ..controllers.initialise import initialise_from
from ..metrics import sliding_l1
from ..seeding import seed_streams
from ..simulate import simulate
from ..targets import heating_tank_profile
from . import provenance
from .paper_random import _write_csv
from .provenance import fingerprint, settings

DELTA = 20
STEPS = 50_000
INIT_TICKS = 3000
WINDOW = 900
READ_AT = (5000, 20_000, 50_000)
SEEDS = 5
CURVE_EVERY = 100
PAPER = {"lambda_p": 0.9999, "lambda_a": 0.9999, "lambda_f": 0.9999,
         "mu_p": 1e-6, "mu_a": 1e-6, "mu_f": 1e-6}
P_A_RESET = 0.002
RIDGE, WASHOUT = 1e-4, 100  # the initialisation's fits (ours: the paper gives none)
BASELINES = {  # registry name -> (label, parameters, colour); included when registered
    "pid-relay": ("PID (relay-tuned)", {}, "tab:gray"),
    "nepsac": ("NEPSAC", {"N2": 80, "Nu": 3, "look_ahead": True, "preview": DELTA},
               "tab:purple"),
}


@dataclass(frozen=True)
class Spec:
    """A row of the comparison."""

    label: str
    kind: str  # "dra", "idrnn-from-dra", "idrnn-random" or "registry"
    settings: str
    colour: str
    params: dict = field(default_factory=dict)
    name: str = ""  # registry name, for kind "registry"
    seeded: bool = True  # False: deterministic, run once


def specs() -> list[Spec]:
    """The rows: the paper's three, then the registered baselines."""
    paper = ", ".join(f"{k}={v:g}" for k, v in PAPER.items())
    rows = [
        Spec("DRA", "dra", f"delta={DELTA}, lambda=0.9999, mu=1e-6 (the paper's); reservoir "
             "and eta the IDRNN's default preset; limits the plant's", "tab:blue"),
        Spec("IDRNN from DRA", "idrnn-from-dra",
             f"initialised from the first {INIT_TICKS} ticks of the DRA row's run (ridge "
             f"{RIDGE:g}, washout {WASHOUT}), P_a reset to {P_A_RESET} I; then Algorithm 3, "
             f"delay={DELTA}, {paper}, warm-up 0; default preset otherwise", "tab:red"),
        Spec("IDRNN random", "idrnn-random",
             f"the same IDRNN draw without initialisation: delay={DELTA}, {paper}; default "
             "preset otherwise (warm-up 500 ticks of babbling)", "tab:orange"),
    ]
    for name, (label, params, colour) in BASELINES.items():
        if name in controller_registry.names():
            settings = controller_registry.describe(name)
            if params:
                settings += "; " + ", ".join(f"{k}={v}" for k, v in params.items())
            rows.append(Spec(label, "registry", settings, colour, params, name, seeded=False))
    return rows


def read_ticks(steps: int) -> tuple[int, ...]:
    """Where the index is read: ``READ_AT`` for full runs, thirds of shorter ones."""
    if steps >= READ_AT[-1]:
        return READ_AT
    return tuple(max(DELTA + WINDOW, t) for t in (steps // 3, 2 * steps // 3, steps))


def _reference_for(preview: int, start: int, steps: int) -> np.ndarray:
    """What ``simulate`` needs so that a controller with ``preview`` sees ``z[start + k]`` at
    its tick ``k``."""
    return heating_tank_profile()(np.arange(start - preview, start + steps))


def _dra(plant, seed: int) -> DRA:
    """The DRA row's controller of ``seed``, also the teacher of the initialised IDRNN."""
    return DRA.for_plant(plant, seed=seed_streams(seed, 3)[1], delay=DELTA)


def _idrnn(seed, **extra) -> IDRNN:
    return IDRNN(seed=seed, delay=DELTA, u_min=-1.0, u_max=1.0, **(PAPER | extra))


def setup(spec: Spec, seed: int, steps: int = STEPS, init_ticks: int = INIT_TICKS) -> tuple:
    """The plant, the controller of a run of ``spec`` (before any initialisation) and the
    fingerprint of what the run is made with (:mod:`.provenance`: the row, the run's length
    and the controller's ``params``)."""
    plant = plant_registry.make("heating-tank")
    streams = seed_streams(seed, 3)
    if spec.kind == "dra":
        ctrl = _dra(plant, seed)
    elif spec.kind in ("idrnn-random", "idrnn-from-dra"):
        ctrl = _idrnn(streams[2], **({"warmup": 0} if spec.kind == "idrnn-from-dra" else {}))
    else:
        factory = controller_registry.factory(spec.name)
        kw = dict(spec.params)
        if "plant" in inspect.signature(factory).parameters:
            kw["plant"] = plant
        ctrl = factory(seed=streams[1], **kw)
    context = f"{spec.label} {steps} {init_ticks if spec.kind == 'idrnn-from-dra' else 0} "
    return plant, ctrl, fingerprint(context, settings(ctrl.params))


def stale(runs: list[dict], steps: int = STEPS) -> list[str]:
    """The rows of stored ``runs`` (``paper-experiment-runs.csv``) whose first seed's
    fingerprint is not the one the code makes now: a table made with other parameters."""
    by_label = {s.label: s for s in specs()}

    def made_with(r):
        spec = by_label.get(r["controller"])
        return None if spec is None else setup(spec, int(r["seed"]), steps)[2]

    return provenance.stale(runs, lambda r: r["controller"], made_with)


def run_one(spec: Spec, seed: int, steps: int = STEPS, init_ticks: int = INIT_TICKS) -> dict:
    """One run: its summary, its index curve and trajectory excerpts (physical units)."""
    t0 = time.process_time()
    plant, ctrl, made_with = setup(spec, seed, steps, init_ticks)
    start, x0, extra = 0, None, {}
    if spec.kind == "idrnn-from-dra":
        init = initialise_from(_dra(plant, seed), plant, _reference_for(DELTA, 0, init_ticks), ctrl,
                               ticks=init_ticks, p_a=P_A_RESET, ridge=RIDGE, washout=WASHOUT)
        start, x0 = init_ticks, init.x_end
        extra = {"fit_error": init.fit_error, "teacher_y": init.recording.y[-500:, 0],
                 "teacher_u": init.recording.u[-500:, 0]}
    preview = int(getattr(ctrl, "preview", 0) or 0)
    run = simulate(plant, ctrl, _reference_for(preview, start, steps), steps, x0=x0)
    z = heating_tank_profile()(np.arange(start, start + steps))
    index = np.full(steps - DELTA - WINDOW + 1, math.inf)
    n = run.end_tick
    if n > DELTA + WINDOW:
        index[: n - DELTA - WINDOW + 1] = sliding_l1(run.y, z[:n], window=WINDOW, delay=DELTA)
    ticks = np.arange(DELTA + WINDOW, steps + 1, CURVE_EVERY)
    result = {
        "label": spec.label, "seed": seed, "status": run.status, "end_tick": n,
        "message": run.message, "cpu_s": time.process_time() - t0, "start": start,
        "index": {t: float(index[t - DELTA - WINDOW]) for t in read_ticks(steps)},
        "curve_ticks": ticks, "curve": index[ticks - DELTA - WINDOW],
        "excerpts": {t: _excerpt(run, z, t) for t in read_ticks(steps) if t <= n},
        "head_y": run.y[:1000, 0], "head_u": run.u[:1000, 0], "head_z": z[:1000, 0],
        "settings": _settings(ctrl), "fingerprint": made_with,
    }
    result["index_final"] = float(index[-1])
    return result | extra


def _excerpt(run, z, t: int) -> dict:
    """The 900-tick window behind the index at tick ``t``: ``z[k]`` with ``y[k + delta]``."""
    k = np.arange(t - DELTA - WINDOW, t - DELTA)
    return {"k": k, "z": z[k, 0], "y": run.y[k + DELTA, 0], "u": run.u[k, 0]}


def _settings(ctrl) -> str:
    keep = ("kp", "ki", "kd", "tf", "N1", "N2", "Nu", "lam", "mu", "delay", "preview")
    found = {k: getattr(ctrl, k) for k in keep if isinstance(getattr(ctrl, k, None),
                                                               (int, float))}
    return json.dumps({k: round(v, 6) if isinstance(v, float) else v for k, v in found.items()})


def _job(args):
    from threadpoolctl import threadpool_limits

    spec, seed, steps, init_ticks = args
    with threadpool_limits(limits=1):
        return run_one(spec, seed, steps, init_ticks)


def run(out: Path, seeds: int | None = None, jobs: int = 2, quick: bool = False) -> list[Path]:
    """Run the comparison and write the table, curves and figures under ``out/heating-tank``
    (file names ``paper-*``).  Returns the paths written."""
    seeds = (2 if quick else SEEDS) if seeds is None else seeds
    if seeds < 1:
        raise ValueError(f"seeds={seeds} must be >= 1")
    steps, init_ticks = (6000 if quick else STEPS), INIT_TICKS
    out = Path(out) / "heating-tank"
    out.mkdir(parents=True, exist_ok=True)
    rows = specs()
    todo = [(s, seed, steps, init_ticks) for s in rows
            for seed in (range(seeds) if s.seeded else [0])]
    todo.sort(key=lambda a: a[0].kind != "registry")  # the slow deterministic runs first
    from tqdm import tqdm

    progress = {"total": len(todo), "desc": "heating-tank", "unit": "run", "mininterval": 10}
    jobs = max(1, min(jobs, 2))
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            results = list(tqdm(pool.map(_job, todo), **progress))
    else:
        results = [_job(a) for a in tqdm(todo, **progress)]
    command = "ideomotor-ctrl reproduce heating-tank" + (" --quick" if quick else "") + (
        f" --seeds {seeds}" if seeds != SEEDS else "")
    return write_report(out, rows, results, command=command, steps=steps)


# --- the report -----------------------------------------------------------------------------
def best_constant_flow_index() -> float:
    """The index of the best constant flow (a constant outlet temperature at the median of the
    profile, which every flow in 2..10 L/min can hold): the level of no control at all."""
    z = heating_tank_profile()(np.arange(WINDOW))[:, 0]
    return float(np.mean(np.abs(z - np.median(z))))


def _median(results: list[dict], label: str, t: int) -> float:
    vals = [r["index"][t] for r in results if r["label"] == label and t in r["index"]]
    return float(np.median(vals)) if vals else math.nan


def finding(results: list[dict], steps: int = STEPS) -> str:
    """Whether the paper's finding holds, claim by claim, stated from the medians.

    The paper's claims and how they are read here (the thresholds of 4 and 5 are ours):

    1. "the DRA converges faster": DRA below the initialised IDRNN at the first reading;
    2. "its performance slowly deteriorates": DRA higher at the last reading than at the second;
    3. "the IDRNN converged more slowly but its performance improves with time": initialised
       IDRNN lower at each reading than at the one before;
    4. "eventually [...] similar to the best case for the DRA, although a bit worse": the
       initialised IDRNN's last reading within 1.5 times the DRA's best reading;
    5. "the IDRNN failed to control the system when it is randomly initialized": the random
       IDRNN's last reading above twice the DRA's best reading.
    """
    t1, t2, t3 = read_ticks(steps)
    dra = [_median(results, "DRA", t) for t in (t1, t2, t3)]
    idr = [_median(results, "IDRNN from DRA", t) for t in (t1, t2, t3)]
    rnd = _median(results, "IDRNN random", t3)
    best = min(dra)

    def f(v):
        return f"{v:.2f}"

    claims = [
        ("DRA faster", dra[0] < idr[0],
         f"at tick {t1} the DRA's index is {f(dra[0])} against {f(idr[0])} for the IDRNN "
         "initialised from it"),
        ("DRA slowly deteriorates", dra[2] > dra[1],
         f"{f(dra[1])} at tick {t2}, {f(dra[2])} at tick {t3}"),
        ("IDRNN slower but keeps improving", idr[2] < idr[1] < idr[0],
         f"{f(idr[0])}, {f(idr[1])}, {f(idr[2])} at ticks {t1}, {t2}, {t3}"),
        ("IDRNN eventually close to the DRA's best, a bit worse", idr[2] <= 1.5 * best,
         f"{f(idr[2])} at tick {t3} against the DRA's best reading {f(best)} (read: within "
         "1.5 times)"),
        ("randomly initialised IDRNN fails", rnd > 2 * best,
         f"{f(rnd)} at tick {t3} (read: above twice the DRA's best reading, {f(2 * best)}; "
         f"no control: {f(best_constant_flow_index())})"),
    ]
    held = [name for name, ok, _ in claims if ok]
    if len(held) == len(claims):
        head = "The paper's finding holds here"
    elif held:
        head = f"The paper's finding holds only in part here, {len(held)} of {len(claims)} claims"
    else:
        head = "The paper's finding does not hold here"
    body = " ".join(f"\"{name}\" {'holds' if ok else 'does not hold'}: {why}."
                    for name, ok, why in claims)
    return f"{head} (medians over the seeds, degC). {body}"


def write_report(out: Path, rows: list[Spec], results: list[dict], *, command: str,
                 steps: int) -> list[Path]:
    """The Markdown and CSV table, the per-run and curve CSVs and the three figures."""
    read = read_ticks(steps)
    runs = [{"controller": r["label"], "seed": r["seed"], "status": r["status"],
             "end_tick": r["end_tick"]} | {f"index_{t}": r["index"].get(t) for t in read}
            | {"cpu_s": round(r["cpu_s"], 1), "settings": r["settings"],
               "fingerprint": r["fingerprint"],
               "fit_error": json.dumps(r.get("fit_error", {})), "message": r["message"]}
            for r in results]
    table = []
    for spec in rows:
        group = [r for r in results if r["label"] == spec.label]
        table.append({"controller": spec.label, "runs": len(group),
                      "failed": sum(r["status"] != "finished" for r in group)}
                     | {f"median_{t}": _median(results, spec.label, t) for t in read}
                     | {f"range_{t}": _range(group, t) for t in read}
                     | {"cpu_s_per_run": round(float(np.mean([r["cpu_s"] for r in group])), 1),
                        "settings": spec.settings})
    curves = [{"controller": r["label"], "seed": r["seed"], "tick": int(t),
               "index": round(float(v), 5)}
              for r in results for t, v in zip(r["curve_ticks"], r["curve"], strict=True)]
    written = [_write_csv(out / "paper-experiment.csv", table),
               _write_csv(out / "paper-experiment-runs.csv", runs),
               _write_csv(out / "paper-experiment-index.csv", curves)]
    written += _figures(out, rows, results, steps)
    written.append(_markdown(out / "paper-experiment.md", table, results, command, steps))
    return written


def _range(group: list[dict], t: int) -> str:
    vals = [r["index"][t] for r in group if t in r["index"]]
    return f"{min(vals):.3g}-{max(vals):.3g}" if vals else ""


def _fmt(v) -> str:
    return "fail" if not math.isfinite(v) else f"{v:.3g}"


def _markdown(path: Path, table: list[dict], results: list[dict], command: str,
              steps: int) -> Path:
    read = read_ticks(steps)
    head = " | ".join(f"index at {t}" for t in read)
    lines = [
        "# Heating tank: DRA, IDRNN initialised from the DRA, IDRNN at random (the paper's "
        "comparison)", "",
        f"Generated by `{command}`; do not edit by hand. The module docstring of "
        "`ideomotor_ctrl/experiments/heating_tank.py` defines every convention.", "",
        f"{steps} ticks (2 s each) of the benchmark profile (PLANTS.md section 3). Index: mean "
        f"|z[k] - y[k + {DELTA}]| over the {WINDOW} reference ticks behind tick t, degC, the "
        "target z[k] being shown to every controller at tick k. Median over the seeds, "
        "[min-max] beside it; a run that ended early counts as fail. The initialised IDRNN's "
        f"ticks are its own, after {INIT_TICKS} ticks of DRA control recorded for its "
        "initialisation. Best constant flow (no control): "
        f"{best_constant_flow_index():.2f} degC.", "",
        "**" + finding(results, steps) + "**", "",
        f"| controller | runs | {head} | failed | CPU s / run |",
        "|---|---|" + "---|" * len(read) + "---|---|",
    ]
    for t in table:
        cells = " | ".join(f"{_fmt(t[f'median_{k}'])} [{t[f'range_{k}']}]" for k in read)
        lines.append(f"| {t['controller']} | {t['runs']} | {cells} | {t['failed']} | "
                     f"{t['cpu_s_per_run']} |")
    lines += ["", "Settings (per-run details, tuned gains included, in "
              "`paper-experiment-runs.csv`):", ""]
    lines += [f"- {t['controller']}: {t['settings']}" for t in table]
    fits = [r["fit_error"] for r in results if "fit_error" in r]
    if fits:
        lines += ["", "Initialisation fits (RMS residual on the recording, normalised units, "
                  "median over seeds): " + ", ".join(
                      f"{k} {np.median([f[k] for f in fits]):.3g}" for k in fits[0]) + "."]
    lines += ["", "Figures:", "",
              "- `paper-index.png`: the index over time, every seed (thin) and the median "
              "(thick), one colour per controller (paper Fig. 7);",
              "- `paper-trajectories.png`: the window behind the index at each reading tick "
              "for the seed whose final index is the median of its controller (paper Fig. 8); "
              "target z[k] green, y[k + delta] blue, flow grey;",
              "- `paper-initialisation.png`: the end of the recorded DRA control and the "
              "first ticks of the IDRNN initialised from it (paper Fig. 6, right).", "",
              "Curves: `paper-experiment-index.csv` (every 100 ticks).", "",
              "![index](paper-index.png)", "", "![trajectories](paper-trajectories.png)", "",
              "![initialisation](paper-initialisation.png)"]
    path.write_text("\n".join(lines) + "\n")
    return path


def _typical(results: list[dict], label: str) -> dict | None:
    group = sorted((r for r in results if r["label"] == label),
                   key=lambda r: (r["index_final"], r["seed"]))
    return group[(len(group) - 1) // 2] if group else None


def _figures(out: Path, rows: list[Spec], results: list[dict], steps: int) -> list[Path]:
    from ..plotting import COLOURS, pyplot

    plt = pyplot()
    written = []
    fig, ax = plt.subplots(figsize=(9, 4.5))
    top = 0.0
    for spec in rows:
        group = [r for r in results if r["label"] == spec.label]
        if not group:
            continue
        curves = np.array([r["curve"] for r in group])
        ticks = group[0]["curve_ticks"]
        for c in curves:
            ax.plot(ticks, c, color=spec.colour, lw=0.5, alpha=0.4)
        med = np.median(curves, axis=0)
        ax.plot(ticks, med, color=spec.colour, lw=2, label=f"{spec.label} ({len(group)})")
        top = max(top, float(np.nanmax(np.where(np.isfinite(med), med, np.nan))))
    ax.axhline(best_constant_flow_index(), color="k", ls=":", lw=1, label="best constant flow")
    for t in read_ticks(steps):
        ax.axvline(t, color="0.8", lw=0.8)
    ax.set_ylim(0, min(6.0, 1.1 * top) if top > 0 else 6.0)
    ax.set_xlabel("tick (2 s)")
    ax.set_ylabel(f"mean |z[k] - y[k+{DELTA}]| over {WINDOW} ticks (degC)")
    ax.set_title("Heating tank: the paper's index over time (median thick, seeds thin)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    written.append(_save(fig, out / "paper-index.png", plt))

    read = read_ticks(steps)
    shown = [s for s in rows if _typical(results, s.label)]
    fig, axes = plt.subplots(len(read), len(shown), figsize=(3.3 * len(shown), 2.4 * len(read)),
                             squeeze=False, sharey=True)
    for j, spec in enumerate(shown):
        r = _typical(results, spec.label)
        for i, t in enumerate(read):
            ax = axes[i, j]
            e = r["excerpts"].get(t)
            if e is None:
                ax.text(0.5, 0.5, "run ended", ha="center", transform=ax.transAxes)
                continue
            ax.plot(e["k"], e["z"], color=COLOURS["r"], lw=1)
            ax.plot(e["k"], e["y"], color=COLOURS["y"], lw=1)
            ax2 = ax.twinx()
            ax2.plot(e["k"], e["u"], color="0.6", lw=0.6)
            ax2.set_ylim(0, 12)
            ax2.set_yticks([2, 10] if j == len(shown) - 1 else [])
            ax.set_title(f"{spec.label}, seed {r['seed']}: {r['index'][t]:.2f} at {t}",
                         fontsize=8)
            ax.tick_params(labelsize=7)
    fig.tight_layout()
    written.append(_save(fig, out / "paper-trajectories.png", plt))

    r = _typical(results, "IDRNN from DRA")
    if r is not None and "teacher_y" in r:
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 4.5), sharex=True)
        n0, n1 = len(r["teacher_y"]), len(r["head_y"])
        k0, k1 = np.arange(-n0, 0), np.arange(n1)
        z0 = heating_tank_profile()(np.arange(r["start"] - n0, r["start"]))[:, 0]
        k, y = np.r_[k0, k1], np.r_[r["teacher_y"], r["head_y"]]
        a1.plot(k, np.r_[z0, r["head_z"]], color=COLOURS["r"], lw=1, label="z[k]")
        a1.plot(k[:-DELTA], y[DELTA:], color=COLOURS["y"], lw=1, label=f"y[k + {DELTA}]")
        a2.plot(np.r_[k0, k1], np.r_[r["teacher_u"], r["head_u"]], color="0.5", lw=1)
        for a in (a1, a2):
            a.axvline(0, color="k", lw=0.8)
        a1.set_title(f"Seed {r['seed']}: DRA control recorded (k < 0), then the IDRNN "
                     "initialised from it", fontsize=9)
        a1.set_ylabel("degC")
        a2.set_ylabel("flow (L/min)")
        a2.set_xlabel("tick after the initialisation")
        a1.legend(fontsize=8)
        fig.tight_layout()
        written.append(_save(fig, out / "paper-initialisation.png", plt))
    return written


def _save(fig, path: Path, plt) -> Path:
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path

"""Honest tuning of the IDRNN: choose on tuning seeds, report on test seeds it never saw.

The paper's conclusion names the lack of tuning procedures as a weakness of ESN control; this
module is the package's procedure, and ``ideomotor-ctrl tune PLANT`` its command.  A *trial* is
one set of IDRNN parameters (the default preset, overridden by values drawn from a search
space); it is scored on runs of the plants over a set of *tuning seeds* (seed ``s`` draws the
plant and the network from separate streams, :func:`ideomotor_ctrl.seeding.seed_streams`, the
same rule as the paper's experiments, so a seed set means the same draws everywhere).

Search: plain random search with successive halving (Jamieson and Talwalkar 2016): every trial
is run on the first few seeds, the best third goes on to three times as many seeds, and so on
until the survivors have seen every tuning seed.  No optional dependency is needed.

Score (lower is better): the mean over runs of ``log10(clip(error, 1e-6, 10))``, the error being
the mean ``|y - r|`` over the last 100 ticks (``+1`` for a diverged run).  It rewards a low
median and few failures together, and one bad draw cannot dominate it.

The test seeds must be disjoint from the tuning seeds; :func:`check_disjoint` is what the
quality experiment (:mod:`ideomotor_ctrl.experiments.quality`) calls before it reports.

Examples
--------
>>> space = {"sigma": Choice([0.8, 1.0]), "mu_a": LogUniform(1e-12, 1e-8)}
>>> params = sample(space, np.random.default_rng(0))
>>> sorted(params)
['mu_a', 'sigma']
>>> check_disjoint(range(1000, 1010), range(0, 100))
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from .controllers.base import declared_dead_time
from .controllers.presets import PRESETS
from .experiments.paper_random import (
    CASES,
    ControllerSpec,
    IDRNNFactory,
    PlantCase,
    run_one,
    summarise,
)

TUNING_SEEDS = range(1000, 1100)
TEST_SEEDS = range(0, 100)


# --- search spaces --------------------------------------------------------------------------
@dataclass(frozen=True)
class Choice:
    """One of ``values``, uniformly."""

    values: Sequence

    def draw(self, rng: np.random.Generator):
        return self.values[int(rng.integers(len(self.values)))]


@dataclass(frozen=True)
class LogUniform:
    """``exp(U(log low, log high))``, ``0 < low < high``."""

    low: float
    high: float

    def __post_init__(self):
        if not 0 < self.low < self.high:
            raise ValueError(f"LogUniform({self.low}, {self.high}): need 0 < low < high")

    def draw(self, rng: np.random.Generator) -> float:
        return float(math.exp(rng.uniform(math.log(self.low), math.log(self.high))))


@dataclass(frozen=True)
class Uniform:
    """``U(low, high)``, ``low < high``."""

    low: float
    high: float

    def __post_init__(self):
        if not self.low < self.high:
            raise ValueError(f"Uniform({self.low}, {self.high}): need low < high")

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))


#: The default search space: the mechanisms and hyper-parameters of the quality study.
DEFAULT_SPACE = {
    "sigma": Choice([0.8, 0.9, 1.0, 1.2]),
    "mu_a": LogUniform(1e-12, 1e-8),
    "mu_p": LogUniform(1e-12, 1e-8),
    "lambda_a": Choice([0.8, 0.9, 0.95]),
    "lambda_p": Choice([0.98, 0.99, 0.995]),
    "warmup": Choice([250, 500, 1000]),
    "pr_init_std": Choice([0.3, 1.0, 3.0]),
}


def sample(space: dict, rng: np.random.Generator) -> dict:
    """One draw of every parameter of ``space`` (a dict of :class:`Choice`, ...)."""
    return {name: dist.draw(rng) for name, dist in space.items()}


def check_disjoint(tuning: Iterable[int], test: Iterable[int]) -> None:
    """Raise ``ValueError`` when a test seed is also a tuning seed."""
    common = sorted(set(tuning) & set(test))
    if common:
        raise ValueError(f"tuning and test seeds overlap on {common[:10]} ({len(common)} "
                         "seeds): report on seeds that tuning never saw")


# --- evaluation -----------------------------------------------------------------------------
def spec_for(params: dict, label: str = "trial", preset: str = "default") -> ControllerSpec:
    """A :class:`ControllerSpec` of the IDRNN with ``params`` over ``preset``; ``delay`` among
    them replaces the case's (Algorithm 3's horizon, a setting of the plant's dead time)."""
    allowed = sorted(set(PRESETS[preset]) | {"delay"})
    unknown = set(params) - set(allowed)
    if unknown:
        raise ValueError(f"unknown IDRNN parameters {sorted(unknown)}: allowed {allowed}")
    return ControllerSpec(label, IDRNNFactory(tuple(sorted(params.items())), preset),
                          settings=", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                                             for k, v in sorted(params.items())) or preset)


def run_job(args) -> dict:
    """:func:`~ideomotor_ctrl.experiments.paper_random.run_one` of ``(case, spec, seed)`` with
    one BLAS thread (worker processes run in parallel), for a process pool's ``map``."""
    from threadpoolctl import threadpool_limits

    case, spec, seed = args
    with threadpool_limits(limits=1):  # small products, parallel workers: one BLAS thread
        return run_one(case, spec, seed)


def evaluate(cases: Sequence[PlantCase], specs: Sequence[ControllerSpec], seeds: Iterable[int],
             jobs: int = 2) -> list[dict]:
    """Run every spec on every case and seed (``jobs`` worker processes); the rows of
    :func:`~ideomotor_ctrl.experiments.paper_random.run_one`."""
    work = [(c, s, seed) for s in specs for c in cases for seed in seeds]
    if jobs > 1 and len(work) > 1:
        with ProcessPoolExecutor(jobs) as pool:
            return list(pool.map(run_job, work, chunksize=1))
    return [run_job(a) for a in work]


def score(rows: Sequence[dict]) -> float:
    """Mean of ``log10(clip(error, 1e-6, 10))`` over runs (diverged: ``+1``); lower is better."""
    err = np.array([r["mae_last100"] for r in rows], dtype=float)
    err = np.where(np.isfinite(err), err, 10.0)
    return float(np.mean(np.log10(np.clip(err, 1e-6, 10.0))))


# --- search ---------------------------------------------------------------------------------
@dataclass
class Trial:
    """One parameter set, its rows so far and its score on them."""

    params: dict
    rows: list = field(default_factory=list)

    @property
    def score(self) -> float:
        return score(self.rows)

    @property
    def seeds(self) -> int:
        return len({r["seed"] for r in self.rows})


def tune(cases: Sequence[PlantCase], *, space: dict | None = None, trials: int = 9,
         seeds: Sequence[int] = TUNING_SEEDS[:18], base: dict | None = None,
         include_base: bool = True, reduction: int = 3, jobs: int = 2, rng=None,
         progress: Callable[[str], None] | None = None) -> list[Trial]:
    """Random search with successive halving over ``space`` on ``cases`` and tuning ``seeds``.

    Parameters
    ----------
    cases : sequence of PlantCase
        Plants with their run length and plant-specific settings.
    space : dict, optional
        Parameter name -> :class:`Choice` / :class:`LogUniform` / :class:`Uniform`
        (default :data:`DEFAULT_SPACE`).
    trials : int
        Number of random parameter sets (plus the base set when ``include_base``).
    seeds : sequence of int
        Tuning seeds; rung ``i`` uses the first ``len(seeds) / reduction^(rungs - 1 - i)``.
    base : dict, optional
        Fixed overrides of the default preset, under every trial.
    reduction : int
        Keep the best ``1 / reduction`` of the trials at every rung (``>= 2``).
    jobs : int
        Worker processes.
    rng : int or Generator, optional
        Seed of the search.
    progress : callable, optional
        Called with a line of text after every rung.

    Returns
    -------
    list of Trial
        Every trial, best first (the ones that reached the last rung lead, by score).

    Examples
    --------
    >>> from dataclasses import replace
    >>> case = replace(CASES[0], steps=200)
    >>> res = tune([case], space={"sigma": Choice([0.9, 1.0])}, trials=1, seeds=[1000],
    ...            base={"warmup": 50}, jobs=1, rng=0)
    >>> len(res), res[0].seeds
    (2, 1)
    """
    space = DEFAULT_SPACE if space is None else space
    base = {} if base is None else dict(base)
    if trials < 0 or reduction < 2:
        raise ValueError(f"trials={trials} must be >= 0 and reduction={reduction} >= 2")
    seeds = list(seeds)
    if not seeds:
        raise ValueError("tune needs at least one tuning seed")
    rng = np.random.default_rng(rng)
    pool = ([Trial(dict(base))] if include_base else []) + [
        Trial(base | sample(space, rng)) for _ in range(trials)]
    if not pool:
        raise ValueError("nothing to tune: trials=0 and include_base=False")
    # Enough rungs to cut the pool down to one, but no rung without new seeds.
    rungs = 1 + min(math.ceil(math.log(len(pool), reduction) - 1e-9),
                    int(math.log(len(seeds), reduction) + 1e-9))
    alive = pool
    for i in range(rungs):
        n_seeds = len(seeds) if i == rungs - 1 else max(
            1, len(seeds) // reduction ** (rungs - 1 - i))
        for t in alive:
            have = {r["seed"] for r in t.rows}
            todo = [s for s in seeds[:n_seeds] if s not in have]
            if todo:
                t.rows += evaluate(cases, [spec_for(t.params)], todo, jobs)
        alive.sort(key=lambda t: t.score)
        if progress:
            progress(f"rung {i}: {len(alive)} trials on {n_seeds} seeds, best score "
                     f"{alive[0].score:.3f}: {alive[0].params}")
        if n_seeds == len(seeds):
            break
        alive = alive[: max(1, math.ceil(len(alive) / reduction))]
    return sorted(pool, key=lambda t: (-t.seeds, t.score))


# --- command line ---------------------------------------------------------------------------
def parse_seeds(text: str) -> list[int]:
    """``"1000-1049"`` or ``"1,2,5"`` -> seeds."""
    out: list[int] = []
    try:
        for part in text.split(","):
            lo, _, hi = part.partition("-")
            out += list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]
    except ValueError:
        out = []
    if not out or min(out) < 0:
        raise ValueError(f"--seeds={text!r}: give non-negative seeds like 1000-1049 or 1,2,5")
    return out


def case_for(plant: str, steps: int | None = None, delay: int | None = None) -> PlantCase:
    """The paper's case of ``plant`` (its run length, delay and dead time), else a plain case
    for a registered plant, with the dead time the plant declares (``plant.delay``, as
    :meth:`~ideomotor_ctrl.controllers.idrnn.IDRNN.for_plant` reads it), so that the default
    runs Algorithm 2 through it there too; ``steps`` overrides, and a ``delay`` given runs
    Algorithm 3 with it in place of the dead-time form.

    Examples
    --------
    >>> c = case_for("rnn-delayed")
    >>> c.delay, c.dead_time, case_for("rnn-delayed", delay=55).dead_time
    (55, 50, 0)
    """
    from dataclasses import replace

    from . import plants as plant_registry

    known = {c.plant: c for c in CASES}
    if plant in known:
        case = known[plant]
    elif plant in plant_registry.names():
        case = PlantCase(plant, 3000, dead_time=declared_dead_time(plant_registry.make(plant)))
    else:
        raise ValueError(f"plant={plant!r} is not registered: choose from "
                         f"{sorted(plant_registry.names())}")
    if steps is not None:
        case = replace(case, steps=steps)
    if delay is not None:
        case = replace(case, delay=delay, dead_time=0)
    return case


def add_command(subparsers) -> None:
    """Register ``tune``."""
    p = subparsers.add_parser(
        "tune", help="tune the IDRNN on tuning seeds (random search, successive halving)",
        description="Choose IDRNN parameters on tuning seeds of one or more plants; report "
                    "them on disjoint test seeds afterwards (ideomotor-ctrl reproduce quality).")
    p.add_argument("plants", nargs="+", metavar="PLANT", help="registered plant names")
    p.add_argument("--trials", type=int, default=9, help="random parameter sets (default 9)")
    p.add_argument("--seeds", default="1000-1017", help="tuning seeds (default 1000-1017)")
    p.add_argument("--steps", type=int, default=None, help="ticks per run (plant default)")
    p.add_argument("--delay", type=int, default=None,
                   help="IDRNN delay: Algorithm 3 with it, also on a plant with a dead time "
                        "(plant default)")
    p.add_argument("--base", default="{}", help="JSON of fixed IDRNN overrides")
    p.add_argument("--space", default=None,
                   help="JSON {name: [values...]} (choices) replacing the default space")
    p.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    p.add_argument("--rng", type=int, default=0, help="seed of the search (default 0)")
    p.add_argument("--out", default=None, help="write every trial as JSON here")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    if args.jobs < 1:
        raise ValueError(f"--jobs={args.jobs} must be >= 1")
    seeds = parse_seeds(args.seeds)
    cases = [case_for(p, args.steps, args.delay) for p in args.plants]
    space = None if args.space is None else {
        k: Choice(list(v)) for k, v in json.loads(args.space).items()}
    res = tune(cases, space=space, trials=args.trials, seeds=seeds, base=json.loads(args.base),
               jobs=args.jobs, rng=args.rng, progress=print)
    print("\n| score | seeds | " + " | ".join(f"{c.plant} median / <0.01" for c in cases)
          + " | parameters |")
    print("|---" * (3 + len(cases)) + "|")
    for t in res:
        cells = []
        for c in cases:
            s = summarise([r for r in t.rows if r["plant"] == c.plant])
            cells.append(f"{s['median']:.2g} / {s['below_0.01']:.2f}")
        print(f"| {t.score:.3f} | {t.seeds} | " + " | ".join(cells) + f" | {t.params} |")
    if args.out:
        with open(args.out, "w") as f:
            json.dump([{"params": t.params, "score": t.score, "rows": t.rows} for t in res], f,
                      indent=1, default=str)
        print(args.out)
    return 0

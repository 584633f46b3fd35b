"""Honest tuning of the IDRNN: choose on tuning seeds, report on test seeds it never saw.

The paper's conclusion names the lack of tuning procedures as a weakness of ESN control; this
module is the package's procedure, and ``ideomotor-ctrl tune PLANT`` its command.  A *trial* is
one set of IDRNN parameters (the default preset, overridden by values drawn from a search
space); it is scored on runs of the plants over a set of *tuning seeds*.  Every run is a task
of a scenario (:class:`~ideomotor_ctrl.compare.scenario.Scenario`, the seed rule of every
comparison) run by the one runner through :func:`~ideomotor_ctrl.compare.executors.execute`,
and, given a result store, stored there: a trial's run already stored with the same
configuration is not run again.

Search: plain random search with successive halving (Jamieson and Talwalkar 2016): every trial
is run on the first few seeds, the best third goes on to three times as many seeds, and so on
until the survivors have seen every tuning seed.

Score (lower is better): the mean over runs of ``log10(clip(error, 1e-6, 10))``, the error being
the mean ``|y - r|`` over the last 100 ticks (``+1`` for a run that did not finish).  It rewards
a low median and few failures together, and one bad draw cannot dominate it.

Report on test seeds disjoint from the tuning seeds (:func:`check_disjoint`), with a scenario
(``comparisons/quality.toml``).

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
import hashlib
import json
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import controllers
from . import plants as plant_registry
from .compare.executors import EXECUTORS, execute
from .compare.scenario import METRICS_DEFAULT, ControllerSpec, PlantSpec, Scenario
from .compare.store import ResultStore
from .controllers.base import declared_dead_time
from .validation import check_int, check_real

TUNING_SEEDS = range(1000, 1100)
TEST_SEEDS = range(0, 100)
#: The paper's plant-specific settings (steps, IDRNN parameters) of the plants it names; the
#: same as ``comparisons/random-networks.toml``'s default IDRNN.
PAPER_SETTINGS = {
    "rnn-converging": (3000, {}),
    "rnn-oscillatory": (3000, {}),
    "rnn-diverging": (3000, {}),
    "linear-oscillator": (3000, {"delay": 20, "lambda_f": 0.995}),
    "rnn-delayed": (6000, {"dead_time": 50}),
}
REFERENCE = {"kind": "sine", "period": 100}


# --- search spaces --------------------------------------------------------------------------
def _check_bounds(kind: str, low, high) -> None:
    for name, v in (("low", low), ("high", high)):
        try:
            check_real(name, v)
        except ValueError as exc:
            raise ValueError(f"{kind}({low!r}, {high!r}): {exc}") from None


@dataclass(frozen=True)
class Choice:
    """One of ``values`` (a non-empty list or tuple), uniformly."""

    values: Sequence

    def __post_init__(self):
        if isinstance(self.values, str | bytes) or not isinstance(self.values, list | tuple):
            raise TypeError(f"Choice({self.values!r}): give the values as a list or tuple, "
                            f"not {type(self.values).__name__}")
        if not self.values:
            raise ValueError("Choice([]): give at least one value")

    def draw(self, rng: np.random.Generator):
        return self.values[int(rng.integers(len(self.values)))]


@dataclass(frozen=True)
class LogUniform:
    """``exp(U(log low, log high))``, ``0 < low < high``."""

    low: float
    high: float

    def __post_init__(self):
        _check_bounds("LogUniform", self.low, self.high)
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
        _check_bounds("Uniform", self.low, self.high)
        if not self.low < self.high:
            raise ValueError(f"Uniform({self.low}, {self.high}): need low < high")
        if not math.isfinite(self.high - self.low):
            raise ValueError(f"Uniform({self.low}, {self.high}): high - low overflows")

    def draw(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))


#: The default search space: hyper-parameters of the IDRNN's default preset, each range
#: centred (in log) on the default (``mu_a`` 1e-4, ``mu_p`` 1e-7).
DEFAULT_SPACE = {
    "sigma": Choice([0.8, 0.9, 1.0, 1.2]),
    "mu_a": LogUniform(1e-6, 1e-2),
    "mu_p": LogUniform(1e-10, 1e-4),
    "lambda_a": Choice([0.8, 0.9, 0.95]),
    "lambda_p": Choice([0.98, 0.99, 0.995]),
    "warmup": Choice([250, 500, 1000]),
    "pr_init_std": Choice([0.3, 1.0, 3.0]),
}


def check_space(space) -> dict:
    """Return ``space`` if it is a dict of parameter names to :class:`Choice`,
    :class:`LogUniform` or :class:`Uniform` (anything with ``draw(rng)``); a ``TypeError``
    naming the entry otherwise.

    Examples
    --------
    >>> check_space({"sigma": [0.9, 1.0]})
    Traceback (most recent call last):
    ...
    TypeError: space['sigma']=[0.9, 1.0] is not a search space: give Choice([...]), \
LogUniform(low, high) or Uniform(low, high)
    """
    if not isinstance(space, dict):
        raise TypeError(f"space={space!r} must be a dict of parameter name -> Choice, "
                        f"LogUniform or Uniform, not {type(space).__name__}")
    for name, dist in space.items():
        if not isinstance(name, str):
            raise TypeError(f"space key {name!r} must be a parameter name (a string)")
        if not callable(getattr(dist, "draw", None)):
            raise TypeError(f"space[{name!r}]={dist!r} is not a search space: give "
                            "Choice([...]), LogUniform(low, high) or Uniform(low, high)")
    return space


def sample(space: dict, rng: np.random.Generator) -> dict:
    """One draw of every parameter of ``space`` (a dict of :class:`Choice`, ...)."""
    return {name: dist.draw(rng) for name, dist in space.items()}


def check_disjoint(tuning: Iterable[int], test: Iterable[int]) -> None:
    """Raise ``ValueError`` when a test seed is also a tuning seed."""
    common = sorted(set(tuning) & set(test))
    if common:
        raise ValueError(f"tuning and test seeds overlap on {common[:10]} ({len(common)} "
                         "seeds): report on seeds that tuning never saw")


# --- the runs -------------------------------------------------------------------------------
@dataclass(frozen=True)
class TuningPlant:
    """A plant of the tuning: its registry name, run length and the IDRNN parameters it
    needs there (a delay, a dead time), under every trial's."""

    name: str
    steps: int = 3000
    params: dict = field(default_factory=dict)


def plant_for(plant: str, steps: int | None = None, delay: int | None = None) -> TuningPlant:
    """The paper's settings of ``plant`` (:data:`PAPER_SETTINGS`), else those of a registered
    plant: the dead time it declares, which the default runs Algorithm 2 through (as
    ``IDRNN.for_plant``); ``steps`` overrides, and a ``delay`` runs Algorithm 3 with it.

    Examples
    --------
    >>> plant_for("rnn-delayed").params, plant_for("rnn-delayed", delay=55).params
    ({'dead_time': 50}, {'delay': 55})
    """
    if steps is not None:
        steps = check_int("steps", steps, low=1)
    if delay is not None:
        delay = check_int("delay", delay, low=0)
    if plant in PAPER_SETTINGS:
        n, params = PAPER_SETTINGS[plant]
    elif plant in plant_registry.names():
        dead = declared_dead_time(plant_registry.make(plant))
        n, params = 3000, ({"dead_time": dead} if dead else {})
    else:
        raise ValueError(f"plant={plant!r} is not registered: choose from "
                         f"{sorted(plant_registry.names())}")
    if delay is not None:
        params = {k: v for k, v in params.items() if k != "dead_time"} | {"delay": delay}
    return TuningPlant(plant, n if steps is None else steps, dict(params))


def label_of(params: dict) -> str:
    """The controller label of a trial's runs: a hash of its parameters, so the same trial
    finds its stored runs again."""
    text = json.dumps(params, sort_keys=True, default=repr)
    return "trial-" + hashlib.sha256(text.encode()).hexdigest()[:10]


def check_params(params: dict) -> None:
    """Raise ``ValueError`` naming the parameter the IDRNN does not accept (an unknown name or
    a value of the wrong kind), from the IDRNN's own checks."""
    try:
        controllers.make("idrnn", seed=0, **params)
    except TypeError as exc:
        raise ValueError(f"IDRNN parameters {params} refused: {exc}") from None


def trial_scenario(plants: Sequence[TuningPlant], params: dict, seeds: Sequence[int]) -> Scenario:
    """The scenario of one trial: the IDRNN with ``params`` (over each plant's) on ``plants``
    and ``seeds``, error over the last 100 ticks."""
    metrics = dict(METRICS_DEFAULT)
    ps = tuple(PlantSpec(name=p.name, label=p.name, params={}, steps=p.steps,
                         reference=dict(REFERENCE), metrics=metrics) for p in plants)
    ctrl = ControllerSpec(name="idrnn", label=label_of(params), params=dict(params),
                          per_plant={p.name: p.params | params for p in plants}, plants=None,
                          plant_arg="", record=())
    return Scenario(name="tune", description="", source="ideomotor_ctrl.tuning", text="",
                    seeds=tuple(seeds), plants=ps, controllers=(ctrl,))


def evaluate(plants: Sequence[TuningPlant], params: dict, seeds: Iterable[int], *,
             executor: str = "serial", jobs: int = 1, store: ResultStore | None = None,
             ) -> list[dict]:
    """The rows (plant, seed, status, ``mae_last``) of the IDRNN with ``params`` on ``plants``
    and ``seeds``, run by :func:`~ideomotor_ctrl.compare.executors.execute` (runs stored in
    ``store`` are read back, not run again)."""
    tasks = trial_scenario(plants, params, list(seeds)).tasks()
    metas = {}
    if store is not None:
        metas = {t["key"]: store.read_meta(t["key"]) for t in tasks if store.is_done(t)}
    pending = [t for t in tasks if t["key"] not in metas]
    for result in execute(pending, executor, jobs=jobs,
                          on_result=None if store is None else store.write):
        metas[result["key"]] = result["meta"]
    return [{"plant": t["plant"]["name"], "seed": t["seed"], "status": metas[t["key"]]["status"],
             "mae_last": metas[t["key"]]["metrics"]["mae_last"]} for t in tasks]


def score(rows: Sequence[dict]) -> float:
    """Mean of ``log10(clip(error, 1e-6, 10))`` over runs (diverged: ``+1``); lower is better."""
    err = np.array([r["mae_last"] for r in rows], dtype=float)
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
        """:func:`score` of its rows."""
        return score(self.rows)

    @property
    def seeds(self) -> int:
        """The number of seeds it has been run on."""
        return len({r["seed"] for r in self.rows})


def tune(plants: Sequence[TuningPlant], *, space: dict | None = None, trials: int = 9,
         seeds: Sequence[int] = TUNING_SEEDS[:18], base: dict | None = None,
         include_base: bool = True, reduction: int = 3, executor: str = "serial",
         jobs: int = 1, store: ResultStore | None = None, rng=None,
         progress: Callable[[str], None] | None = None) -> list[Trial]:
    """Random search with successive halving over ``space`` on ``plants`` and tuning ``seeds``.

    Parameters
    ----------
    plants : sequence of TuningPlant
        Plants with their run length and plant-specific settings (:func:`plant_for`).
    space : dict, optional
        Parameter name -> :class:`Choice` / :class:`LogUniform` / :class:`Uniform`
        (default :data:`DEFAULT_SPACE`).
    trials : int
        Number of random parameter sets (plus the base set when ``include_base``).
    seeds : sequence of int
        Tuning seeds; rung ``i`` uses the first ``len(seeds) / reduction^(rungs - 1 - i)``.
    base : dict, optional
        Fixed overrides of the default preset, under every trial.
    include_base : bool
        Also score ``base`` alone.
    reduction : int
        Keep the best ``1 / reduction`` of the trials at every rung (``>= 2``).
    executor : {"serial", "process", "dask"}
        Where the runs go (:func:`~ideomotor_ctrl.compare.executors.execute`).
    jobs : int
        Workers of the executor.
    store : ResultStore, optional
        Where every run is stored and found again.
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
    >>> res = tune([plant_for("rnn-converging", steps=200)], space={"sigma": Choice([0.9])},
    ...            trials=1, seeds=[1000], base={"warmup": 50}, rng=0)
    >>> len(res), res[0].seeds
    (2, 1)
    """
    space = check_space(DEFAULT_SPACE if space is None else space)
    if base is not None and not isinstance(base, dict):
        raise TypeError(f"base={base!r} must be a dict of IDRNN parameters or None, not "
                        f"{type(base).__name__}")
    base = {} if base is None else dict(base)
    if isinstance(plants, str | TuningPlant) or not plants or any(
            not isinstance(p, TuningPlant) for p in plants):
        raise TypeError(f"plants={plants!r} must be a non-empty list of TuningPlant "
                        "(plant_for(name) makes one of a registered plant name)")
    trials = check_int("trials", trials, low=0)
    reduction = check_int("reduction", reduction, low=2)
    seeds = [check_int("seed", s, low=0) for s in seeds]
    if not seeds:
        raise ValueError("tune needs at least one tuning seed")
    rng = np.random.default_rng(rng)
    pool = ([Trial(dict(base))] if include_base else []) + [
        Trial(base | sample(space, rng)) for _ in range(trials)]
    if not pool:
        raise ValueError("nothing to tune: trials=0 and include_base=False")
    for t in pool:
        check_params(t.params)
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
                t.rows += evaluate(plants, t.params, todo, executor=executor, jobs=jobs,
                                   store=store)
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
            if hi and int(hi) < int(lo):
                raise ValueError(f"--seeds={text!r}: the range {part!r} is empty (give "
                                 "low-high, low <= high)")
            out += list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]
    except ValueError as exc:
        if "is empty" in str(exc):
            raise
        out = []
    if not out or min(out) < 0:
        raise ValueError(f"--seeds={text!r}: give non-negative seeds like 1000-1049 or 1,2,5")
    return out


def add_command(subparsers) -> None:
    """Register ``tune``."""
    p = subparsers.add_parser(
        "tune", help="tune the IDRNN on tuning seeds (random search, successive halving)",
        description="Choose IDRNN parameters on tuning seeds of one or more plants, through "
                    "the comparisons' runner, executors and result store; report them on "
                    "disjoint test seeds afterwards (ideomotor-ctrl compare quality).")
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
    p.add_argument("--jobs", type=int, default=1, help="parallel workers (default 1)")
    p.add_argument("--executor", choices=EXECUTORS, default=None,
                   help="serial, process or dask (default: serial for --jobs 1, else process)")
    p.add_argument("--store", type=Path, default=Path("runs") / "tune",
                   help="result store of the runs (default runs/tune/)")
    p.add_argument("--rng", type=int, default=0, help="seed of the search (default 0)")
    p.add_argument("--out", default=None, help="write every trial as JSON here")
    p.set_defaults(func=_run)


def _json_object(option: str, text: str, example: str) -> dict:
    """The JSON object given to ``option``, or a ``ValueError`` naming it and the form."""
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{option}={text!r} is not JSON ({exc}): give an object like "
                         f"{example}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{option}={text!r} is not a JSON object: give one like {example}")
    return value


def _run(args: argparse.Namespace) -> int:
    if args.jobs < 1:
        raise ValueError(f"--jobs={args.jobs} must be >= 1")
    for option, low in (("trials", 0), ("rng", 0), ("steps", 1), ("delay", 0)):
        if getattr(args, option) is not None:
            check_int(f"--{option}", getattr(args, option), low=low)
    seeds = parse_seeds(args.seeds)
    plants = [plant_for(p, args.steps, args.delay) for p in args.plants]
    space = None
    if args.space is not None:
        space = _json_object("--space", args.space, '{"sigma": [0.9, 1.0]}')
        for k, v in space.items():
            if not isinstance(v, list) or not v:
                raise ValueError(f"--space: {k}={json.dumps(v)} must be a non-empty list of "
                                 f"values (the choices), like {{\"{k}\": [0.9, 1.0]}}")
        space = {k: Choice(v) for k, v in space.items()}
    base = _json_object("--base", args.base, '{"warmup": 500}')
    executor = args.executor or ("serial" if args.jobs == 1 else "process")
    res = tune(plants, space=space, trials=args.trials, seeds=seeds, base=base,
               executor=executor, jobs=args.jobs, store=ResultStore(args.store), rng=args.rng,
               progress=print)
    print("\n| score | seeds | " + " | ".join(f"{p.name} median / <0.01" for p in plants)
          + " | parameters |")
    print("|---" * (3 + len(plants)) + "|")
    for t in res:
        cells = []
        for p in plants:
            err = np.array([r["mae_last"] for r in t.rows if r["plant"] == p.name], dtype=float)
            cells.append(f"{np.median(err):.2g} / {np.mean(err < 0.01):.2f}")
        print(f"| {t.score:.3f} | {t.seeds} | " + " | ".join(cells) + f" | {t.params} |")
    if args.out:
        with open(args.out, "w") as f:
            json.dump([{"params": t.params, "score": t.score, "rows": t.rows} for t in res], f,
                      indent=1, default=str)
        print(args.out)
    return 0

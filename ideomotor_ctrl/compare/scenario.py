"""Scenarios as data: a TOML file names plants, controllers, the reference, ticks, seeds and
metrics; :func:`load` validates it and :meth:`Scenario.tasks` expands the cross product into
self-contained run descriptions (plain JSON-able dicts, so any process or Dask worker can run
them).

File layout (every key but the names optional; see ``comparisons/*.toml``)::

    [scenario]
    name = "random-networks"          # letters, digits, '.', '_', '-'
    description = "..."
    steps = 3000                      # ticks per run
    seeds = 20                        # an int n (seeds first_seed .. first_seed + n - 1) or a list
    first_seed = 0
    reference = { kind = "sine", period = 100 }   # timing = "announced": see below
    imports = ["mypackage.controllers"]   # modules to import first (your own registrations)
    typical_seed = 3                  # seed shown in the trajectory figures (default: median)

    [metrics]
    last = 100        # mae_last: mean |r[k] - y[k + delay]| over the last `last` ticks
    delay = 0
    window = 0        # > 0: the paper's sliding index over `window` ticks (index_final, index_min)
    tolerance = 0.05  # > 0: converge_tick, first tick from which the window error stays below
    settle = 1000     # > 0: worst_window, the worst `last`-tick mean error from this tick on; the
    burst_factor = 10 # report counts the runs ending below success[0] whose worst_window was
                      # above burst_factor times it (a burst the error at the end hides)
    burst_threshold = 0.05    # > 0: that threshold in place of success[0]
    primary = "mae_last"
    success = [0.01, 0.05]
    index_at = [5000, 20000]  # window > 0: index_at_<t>, the sliding index of the last window
                              # known at tick t (the window ending at t - delay)

    [report]                  # how the summary tables read (every key optional)
    columns = ["runs", "median", "quartiles", "success", "failed", "burst"]   # the default;
                              # also "p90", "diverged", "paper", "median:<metric>" and
                              # "setting:<name>" (a number the controller reports)
    diverged = "ended-early"  # or "running-away": a finished run whose output runs away at
                              # the end (metrics.running_away) counts as diverged too (its
                              # error stays the one measured; a run that ended early: inf)
    subject = "idrnn"         # whom the standings sentences are about (default: the first
                              # controller)
    against = ["nepsac"]      # labels those sentences also compare it with

    [[plants]]
    name = "rnn-delayed"              # a name of ideomotor_ctrl.plants
    label = "rnn-delayed"             # unique; default the name
    params = {}                       # keywords of the plant factory
    steps = 6000                      # overrides [scenario].steps; so do reference and metrics
    paper = { figure = "Fig. 6", value = 0.0046, note = "..." }   # the paper's result, if any

    [[controllers]]
    name = "idrnn"                    # a name of ideomotor_ctrl.controllers
    label = "idrnn"
    params = {}
    plants = ["rnn-converging"]       # run only on these plant labels (default: every plant)
    plant_arg = "auto"                # factory keyword that receives the plant ("auto": `plant`
                                      # if the factory declares it; "" never)
    record = ["prediction"]           # controller signals to store
    seeds = 10                        # run on the first 10 of the scenario's seeds only (or a
                                      # list of them); 1 for a deterministic controller
    one_seed_on = ["linear-oscillator"]  # plant labels where it runs the first seed only (a
                                      # deterministic controller on a plant without a random
                                      # draw: every seed would repeat the same run)
    seed_stream = 1                   # which stream of the run's seed draws the controller
    streams = { teacher_seed = 1 }    # factory keywords given further streams of the seed
    [controllers.per_plant.rnn-delayed]   # parameters for one plant label, over `params`
    delay = 55

Seeds: run seed ``s`` gives the plant and the controller separate streams of
:func:`ideomotor_ctrl.seeding.seed_streams` (stream 0 the plant, stream ``seed_stream`` the
controller), so every controller meets the same plant draws.

Reference timing: by default (``timing = "ahead"``) a controller with a preview ``p`` is shown
``r[k + p]`` at tick ``k`` and the goal of ``y[k]`` is ``r[k]``.  With ``timing = "announced"``
every controller is shown ``r[k]`` at tick ``k`` and, with ``metrics.delay = d``, the metrics
compare ``y[k + d]`` with ``r[k]`` (the paper's heating-tank convention).  A controller made
as a continuation (``idrnn-from-dra``, :mod:`.builders`) starts at the plant state and the
reference tick where its recording ended.

Keys: a run is stored under ``<plant>--<controller>--seed<NNNN>`` and is fresh while its
configuration hash (:mod:`.keys`: the resolved parameters, the package version and the
numerics version, never the source) is unchanged.

Changes of the format: ``[report]``, ``metrics.index_at``, the reference's ``timing`` and the
controllers' ``seeds``, ``seed_stream`` and ``streams`` are new; the source fingerprint
(``code_hash``) is gone from the runs' keys.

Examples
--------
>>> sc = loads('''
... [scenario]
... name = "tiny"
... steps = 50
... seeds = 2
... [[plants]]
... name = "rnn-converging"
... [[controllers]]
... name = "idrnn"
... ''')
>>> [t["key"] for t in sc.tasks()]
['rnn-converging--idrnn--seed0000', 'rnn-converging--idrnn--seed0001']
>>> loads('[scenario]\\nname = "x"\\nsteps = -1\\n', source="b")
Traceback (most recent call last):
...
ideomotor_ctrl.compare.validate.ScenarioError: b: [scenario].steps: -1 must be an integer >= 1
"""

from __future__ import annotations

import copy
import hashlib
import importlib
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import tomllib

from .. import controllers, plants
from ..protocols import signal_counts
from ..seeding import seed_streams
from .builders import REFERENCES, build_controller, build_plant, resolved_params, streams_of
from .files import available, description_of, find, shown
from .keys import config_hash
from .validate import (
    BASE_METRICS,
    METRICS_DEFAULT,
    REPORT_DEFAULT,
    ScenarioError,
    Validator,
    metric_names,
)

_SCENARIO_KEYS = {"name", "description", "steps", "seeds", "first_seed", "reference", "imports",
                  "typical_seed"}
_PLANT_KEYS = {"name", "label", "params", "steps", "reference", "metrics", "paper"}
_CONTROLLER_KEYS = {"name", "label", "params", "per_plant", "plants", "plant_arg", "record",
                    "description", "seeds", "one_seed_on", "seed_stream", "streams"}
SEED_RULE = ("numpy.random.SeedSequence(seed).spawn(n): stream 0 the plant, stream "
             "seed_stream (default 1) the controller, the streams table's for its keywords")

@dataclass(frozen=True)
class PlantSpec:
    """One ``[[plants]]`` entry."""

    name: str
    label: str
    params: dict
    steps: int
    reference: dict
    metrics: dict
    paper: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ControllerSpec:
    """One ``[[controllers]]`` entry."""

    name: str
    label: str
    params: dict
    per_plant: dict
    plants: tuple[str, ...] | None
    plant_arg: str
    record: tuple[str, ...]
    description: str = ""
    seeds: tuple[int, ...] | None = None
    one_seed_on: tuple[str, ...] = ()
    seed_stream: int = 1
    streams: dict = field(default_factory=dict)

    def params_for(self, plant_label: str) -> dict:
        """Parameters on the plant ``plant_label``: ``params`` updated by its ``per_plant``."""
        return self.params | self.per_plant.get(plant_label, {})

    def runs_on(self, plant_label: str) -> bool:
        """True when the controller runs on the plant ``plant_label``."""
        return self.plants is None or plant_label in self.plants

    def seeds_of(self, seeds: tuple[int, ...], plant_label: str = "") -> tuple[int, ...]:
        """The scenario's ``seeds`` this controller runs on (its own ``seeds`` key; the first
        of them on the plants of ``one_seed_on``)."""
        own = seeds if self.seeds is None else tuple(s for s in seeds if s in self.seeds)
        return own[:1] if plant_label in self.one_seed_on else own


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (see the module docstring for the file layout)."""

    name: str
    description: str
    source: str
    text: str
    seeds: tuple[int, ...]
    plants: tuple[PlantSpec, ...]
    controllers: tuple[ControllerSpec, ...]
    imports: tuple[str, ...] = ()
    typical_seed: int | None = None
    report: dict = field(default_factory=lambda: dict(REPORT_DEFAULT))

    def tasks(self) -> list[dict]:
        """Every run of the cross product plants x controllers x seeds, as plain dicts."""
        out = []
        for p in self.plants:
            plant = None
            for c in self.controllers:
                if not c.runs_on(p.label):
                    continue
                if plant is None:  # resolution sees seed 0's draw (never the draw's numbers)
                    plant = build_plant({"name": p.name, "params": p.params}, seed_streams(0)[0])
                params = c.params_for(p.label)
                resolved = resolved_params({"name": c.name, "params": params,
                                            "plant_arg": c.plant_arg, "streams": c.streams},
                                           plant)
                for s in c.seeds_of(self.seeds, p.label):
                    task = {
                        "scenario": self.name,
                        "key": f"{p.label}--{c.label}--seed{s:04d}",
                        "plant": {"name": p.name, "label": p.label, "params": p.params},
                        "controller": {"name": c.name, "label": c.label, "params": params,
                                       "resolved": resolved, "plant_arg": c.plant_arg,
                                       "seed_stream": c.seed_stream,
                                       "streams": dict(c.streams)},
                        "seed": s,
                        "seed_rule": SEED_RULE,
                        "steps": p.steps,
                        "reference": p.reference,
                        "metrics": p.metrics,
                        "record": list(c.record),
                        "imports": list(self.imports),
                    }
                    task["config_hash"] = config_hash(task)
                    out.append(task)
        return out

    @property
    def shown_source(self) -> str:
        """The scenario file as a reader can find it (:func:`shown`)."""
        return shown(self.source)

    @property
    def fingerprint(self) -> str:
        """Hash of every run's configuration (changes when any run would change)."""
        return hashlib.sha256("".join(t["config_hash"] for t in self.tasks()).encode()).hexdigest()


# --- loading ---------------------------------------------------------------------------------
def loads(text: str, *, source: str = "<string>", check: bool = True) -> Scenario:
    """Parse and validate a scenario from TOML text.

    Parameters
    ----------
    text : str
        The TOML document.
    source : str
        File name used in error messages.
    check : bool
        Also check the registry names and build every plant and controller pair once (seed 0),
        so that wrong parameters fail here rather than in the middle of a sweep.

    Raises
    ------
    ScenarioError
        Naming ``source``, the key and the reason.
    """
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{source}: not valid TOML: {exc}") from None
    v = Validator(source)
    v.keys(doc, {"scenario", "metrics", "plants", "controllers", "report"}, "top level")
    head = v.table(doc, "scenario", "top level", required=True)
    v.keys(head, _SCENARIO_KEYS, "[scenario]")
    name = v.label(head, "name", "[scenario]", required=True)
    description = v.typed(head, "description", str, "[scenario]", "")
    steps = v.integer(head, "steps", "[scenario]", 1000, low=1)
    imports = tuple(v.str_list(head, "imports", "[scenario]", []))
    for i, mod in enumerate(imports):
        try:
            importlib.import_module(mod)
        except ImportError as exc:
            raise ScenarioError(f"{source}: [scenario].imports[{i}]: cannot import {mod!r}: "
                                f"{exc}") from None
    seeds = _seeds(v, head)
    reference = v.reference(head.get("reference", {"kind": "sine", "period": 100}),
                            "[scenario].reference")
    metrics = v.metrics(v.table(doc, "metrics", "top level"), "[metrics]", METRICS_DEFAULT)
    typical = head.get("typical_seed")
    if typical is not None and typical not in seeds:
        raise ScenarioError(f"{source}: [scenario].typical_seed: {typical!r} is not one of the "
                            f"seeds {list(seeds)}")

    plant_specs = []
    for i, entry in enumerate(v.array_of_tables(doc, "plants")):
        where = f"[[plants]][{i}]"
        v.keys(entry, _PLANT_KEYS, where)
        pname = v.registry_name(entry, "name", where, plants.names(), "plant", check)
        plant_specs.append(PlantSpec(
            name=pname, label=v.label(entry, "label", where, default=pname),
            params=v.table(entry, "params", where),
            steps=v.integer(entry, "steps", where, steps, low=1),
            reference=v.reference(entry["reference"], f"{where}.reference")
            if "reference" in entry else reference,
            metrics=v.metrics(v.table(entry, "metrics", where), f"{where}.metrics", metrics),
            paper=v.table(entry, "paper", where)))
        p = plant_specs[-1]
        given_last = "last" in doc.get("metrics", {}) or "last" in entry.get("metrics", {})
        _check_windows(v, p, where, given_last)
        room = p.steps - p.metrics["last"] - p.metrics["delay"]  # the last window's start
        if p.metrics["settle"] and p.metrics["settle"] > room:
            v.fail(f"{where}.metrics.settle", f"{p.metrics['settle']} leaves no window of "
                   f"last={p.metrics['last']} ticks (delay {p.metrics['delay']}) in a "
                   f"{p.steps}-tick run: allowed 0 (off) to {max(room, 0)}")
        for t in p.metrics["index_at"]:
            if not p.metrics["window"] + p.metrics["delay"] <= t <= p.steps:
                v.fail(f"{where}.metrics.index_at", f"tick {t} is outside the run's sliding "
                       f"index: allowed {p.metrics['window'] + p.metrics['delay']} to {p.steps}")
    v.unique([p.label for p in plant_specs], "[[plants]]")
    plant_labels = [p.label for p in plant_specs]

    ctrl_specs = []
    for i, entry in enumerate(v.array_of_tables(doc, "controllers")):
        where = f"[[controllers]][{i}]"
        v.keys(entry, _CONTROLLER_KEYS, where)
        cname = v.registry_name(entry, "name", where, controllers.names(), "controller", check)
        per_plant = v.table(entry, "per_plant", where)
        for lab, params in per_plant.items():
            if lab not in plant_labels:
                raise ScenarioError(f"{source}: {where}.per_plant.{lab}: no plant has this "
                                    f"label: choose one of {plant_labels}")
            if not isinstance(params, dict):
                raise ScenarioError(f"{source}: {where}.per_plant.{lab}: must be a table of "
                                    f"parameters, got {params!r}")
        only = entry.get("plants")
        if only is not None:
            only = tuple(v.str_list(entry, "plants", where, []))
            for lab in only:
                if lab not in plant_labels:
                    raise ScenarioError(f"{source}: {where}.plants: {lab!r} is no plant label: "
                                        f"choose from {plant_labels}")
        own = entry.get("seeds")
        if own is not None:
            own = _seeds(v, {"seeds": own}, f"{where}.seeds")
            own = own if isinstance(entry["seeds"], list) else seeds[: entry["seeds"]]
            if not set(own) <= set(seeds):
                v.fail(f"{where}.seeds", f"{sorted(set(own) - set(seeds))} are not seeds of "
                       f"the scenario: choose from {list(seeds)}")
        one_seed_on = tuple(v.str_list(entry, "one_seed_on", where, []))
        for lab in one_seed_on:
            if lab not in plant_labels:
                raise ScenarioError(f"{source}: {where}.one_seed_on: {lab!r} is no plant "
                                    f"label: choose from {plant_labels}")
        streams = v.table(entry, "streams", where)
        for kw in streams:
            v.integer(streams, kw, f"{where}.streams", 1, low=1)
        ctrl_specs.append(ControllerSpec(
            name=cname, label=v.label(entry, "label", where, default=cname),
            params=v.table(entry, "params", where), per_plant=per_plant, plants=only,
            plant_arg=v.typed(entry, "plant_arg", str, where, "auto"),
            record=tuple(v.str_list(entry, "record", where, [])),
            description=v.typed(entry, "description", str, where, ""), seeds=own,
            one_seed_on=one_seed_on,
            seed_stream=v.integer(entry, "seed_stream", where, 1, low=1), streams=streams))
    v.unique([c.label for c in ctrl_specs], "[[controllers]]")
    report = v.report(v.table(doc, "report", "top level"))
    labels = [c.label for c in ctrl_specs]
    for key, named in (("subject", [report["subject"]] if report["subject"] else []),
                       ("against", report["against"])):
        for lab in named:
            if lab not in labels:
                raise ScenarioError(f"{source}: [report].{key}: {lab!r} is no controller "
                                    f"label: choose from {labels}")
    computed = sorted({n for p in plant_specs for n in metric_names(p.metrics)})
    for col in report["columns"]:
        if col.startswith("median:") and col[7:] not in computed:
            raise ScenarioError(f"{source}: [report].columns: {col!r}: {col[7:]!r} is a metric "
                                f"no plant computes: choose from {computed}")

    sc = Scenario(name=name, description=description, source=source, text=text, seeds=seeds,
                  plants=tuple(plant_specs), controllers=tuple(ctrl_specs), imports=imports,
                  typical_seed=typical, report=report)
    if check:
        _build_each_pair(sc)
    return sc


def load(path: str | Path, *, check: bool = True) -> Scenario:
    """Load and validate the scenario file ``path`` (see :func:`loads`)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read the scenario: {exc.strerror}") from None
    return loads(text, source=str(path), check=check)


# --- helpers ---------------------------------------------------------------------------------
def _seeds(v: Validator, head: dict, where: str = "[scenario].seeds") -> tuple[int, ...]:
    seeds = head.get("seeds", 5)
    first = v.integer(head, "first_seed", "[scenario]", 0, low=0)
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        if seeds < 1:
            raise ScenarioError(f"{v.source}: {where}: {seeds} must be >= 1 (a count) "
                                "or a list of seeds")
        return tuple(range(first, first + seeds))
    if (isinstance(seeds, list) and seeds and all(isinstance(s, int) and not isinstance(s, bool)
                                                  and s >= 0 for s in seeds)):
        if len(set(seeds)) != len(seeds):
            raise ScenarioError(f"{v.source}: {where}: {seeds} has repeated seeds")
        return tuple(seeds)
    raise ScenarioError(f"{v.source}: {where}: {seeds!r} must be a count >= 1 or a "
                        "non-empty list of integers >= 0")


def _check_windows(v: Validator, p: PlantSpec, where: str, given_last: bool) -> None:
    """The metrics' windows and ticks of plant ``p`` lie inside its run (``last`` when the
    scenario gives it: the default window is the whole of a shorter run)."""
    m, steps = p.metrics, p.steps
    if given_last and m["last"] + m["delay"] > steps:
        v.fail(f"{where}.metrics.last", f"last={m['last']} (delay {m['delay']}) is longer "
               f"than the {steps}-tick run: allowed 1 to {max(steps - m['delay'], 1)}")
    if m.get("learn_window", 0) > steps:
        v.fail(f"{where}.metrics.learn_window", f"{m['learn_window']} ticks is longer than "
               f"the {steps}-tick run: allowed 0 (the error window last) to {steps}")
    if m.get("learn_after", 0) >= steps:
        v.fail(f"{where}.metrics.learn_after", f"{m['learn_after']} is not a tick of the "
               f"{steps}-tick run: allowed 0 to {steps - 1}")
    for t in m.get("recovery_at", []):
        if t >= steps:
            v.fail(f"{where}.metrics.recovery_at", f"tick {t} is not a tick of the "
                   f"{steps}-tick run: allowed 0 to {steps - 1}")


def _check_record(sc: Scenario, j: int, c: ControllerSpec, ctrl, label: str) -> None:
    """Each name of ``c.record`` is a signal ``ctrl`` gives (a copy of it stepped once)."""
    wanted = [name for name in c.record if name != "all"]
    if not wanted:
        return
    where = f"{sc.source}: [[controllers]][{j}].record"
    if not callable(getattr(ctrl, "signals", None)):
        raise ScenarioError(f"{where}: {wanted!r}: {c.label} records no signals")
    twin = copy.deepcopy(ctrl)
    n_y, n_ref, _ = signal_counts(twin)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        twin.step(np.zeros(n_y), np.zeros(n_ref))
    known = sorted(twin.signals())
    bad = [name for name in wanted if name not in known]
    if bad:
        what = "is not a signal" if len(bad) == 1 else "are not signals"
        raise ScenarioError(f"{where}: {bad!r} {what} of {c.label} (on {label}): choose from "
                            f"{known} or ['all']")


def _build_each_pair(sc: Scenario) -> None:
    """Build every plant, and every controller on each plant it runs on, with seed 0."""
    plant_ss = seed_streams(0)[0]
    for i, p in enumerate(sc.plants):
        try:
            plant = build_plant({"name": p.name, "params": p.params}, plant_ss)
        except (TypeError, ValueError) as exc:
            raise ScenarioError(f"{sc.source}: [[plants]][{i}].params ({p.label}): {exc}") from None
        for j, c in enumerate(sc.controllers):
            if not c.runs_on(p.label):
                continue
            spec = {"name": c.name, "params": c.params_for(p.label), "plant_arg": c.plant_arg,
                    "seed_stream": c.seed_stream, "streams": c.streams}
            ctrl_ss, extra = streams_of(0, spec)
            try:
                ctrl = build_controller(spec, plant, ctrl_ss, reference=p.reference,
                                        extra_seeds=extra)
            except (TypeError, ValueError) as exc:
                raise ScenarioError(f"{sc.source}: [[controllers]][{j}].params ({c.label} on "
                                    f"{p.label}): {exc}") from None
            _check_record(sc, j, c, ctrl, p.label)




__all__ = ["BASE_METRICS", "METRICS_DEFAULT", "REFERENCES", "ControllerSpec", "PlantSpec",
           "Scenario", "ScenarioError", "Validator", "available", "config_hash", "description_of",
           "find", "load", "loads", "metric_names", "shown"]

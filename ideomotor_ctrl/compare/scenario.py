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
    reference = { kind = "sine", period = 100 }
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
    primary = "mae_last"
    success = [0.01, 0.05]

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
    [controllers.per_plant.rnn-delayed]   # parameters for one plant label, over `params`
    delay = 55

Seeds: run seed ``s`` gives the plant and the controller the separate streams of
:func:`ideomotor_ctrl.seeding.seed_streams`, so every controller meets the same plant draws.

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
ideomotor_ctrl.compare.scenario.ScenarioError: b: [scenario].steps: -1 must be an integer >= 1
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import inspect
import json
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import tomllib

from .. import controllers, plants, targets
from ..seeding import seed_streams

REFERENCES = {
    "sine": targets.sine,
    "constant": targets.constant,
    "steps": targets.steps,
    "ramp": targets.ramp,
    "piecewise": targets.piecewise_linear,
    "heating-tank": targets.heating_tank_profile,
}
METRICS_DEFAULT = {"last": 100, "delay": 0, "window": 0, "tolerance": 0.0, "settle": 0,
                   "burst_factor": 10.0, "primary": "mae_last", "success": [0.01, 0.05]}
BASE_METRICS = ("mae_last", "iae", "ise", "u_mean_square", "u_mean_abs_change")
_LABEL = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
_SCENARIO_KEYS = {"name", "description", "steps", "seeds", "first_seed", "reference", "imports",
                  "typical_seed"}
_PLANT_KEYS = {"name", "label", "params", "steps", "reference", "metrics", "paper"}
_CONTROLLER_KEYS = {"name", "label", "params", "per_plant", "plants", "plant_arg", "record",
                    "description"}


class ScenarioError(ValueError):
    """A scenario that cannot be run: the message names the file, the key and the reason."""


def metric_names(metrics: dict) -> list[str]:
    """Names of the metrics a run computes under the metrics settings ``metrics``."""
    names = list(BASE_METRICS)
    if metrics.get("window", 0) > 0:
        names += ["index_final", "index_min"]
        if metrics.get("tolerance", 0) > 0:
            names.append("converge_tick")
    if metrics.get("settle", 0) > 0:
        names.append("worst_window")
    return names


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

    def params_for(self, plant_label: str) -> dict:
        """Parameters on the plant ``plant_label``: ``params`` updated by its ``per_plant``."""
        return self.params | self.per_plant.get(plant_label, {})

    def runs_on(self, plant_label: str) -> bool:
        """True when the controller runs on the plant ``plant_label``."""
        return self.plants is None or plant_label in self.plants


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

    def tasks(self) -> list[dict]:
        """Every run of the cross product plants x controllers x seeds, as plain dicts."""
        out = []
        for p in self.plants:
            for c in self.controllers:
                if not c.runs_on(p.label):
                    continue
                for s in self.seeds:
                    task = {
                        "scenario": self.name,
                        "key": f"{p.label}--{c.label}--seed{s:04d}",
                        "plant": {"name": p.name, "label": p.label, "params": p.params},
                        "controller": {"name": c.name, "label": c.label,
                                       "params": c.params_for(p.label),
                                       "plant_arg": c.plant_arg},
                        "seed": s,
                        "seed_rule": "numpy.random.SeedSequence(seed).spawn(2): plant, controller",
                        "steps": p.steps,
                        "reference": p.reference,
                        "metrics": p.metrics,
                        "record": list(c.record),
                        "imports": list(self.imports),
                        "code": code_hash(),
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


def shown(source: str) -> str:
    """A scenario file as a reader can find it: inside the package or relative to the working
    directory (a committed report or ``scenario.json`` must not carry this machine's absolute
    paths); any other source as it is.

    Examples
    --------
    >>> shown(str(find(None)))
    'embedded ideomotor_ctrl/scenarios/default.toml'
    >>> shown("command line")
    'command line'
    """
    path = Path(source).resolve()
    package = Path(__file__).resolve().parents[1]
    if path.is_relative_to(package):
        return "embedded " + path.relative_to(package.parent).as_posix()
    if path.is_relative_to(Path.cwd().resolve()):
        return path.relative_to(Path.cwd().resolve()).as_posix()
    return source


@functools.lru_cache(maxsize=1)
def code_hash() -> str:
    """Hash of the package's Python sources: a stored run is reused only if the same code made
    it (a changed preset default, say, changes the numbers without changing the scenario)."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(f.relative_to(root).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def config_hash(task: dict) -> str:
    """Hash of what fixes a run's numbers (its description without key or hash)."""
    body = {k: v for k, v in task.items() if k not in ("key", "config_hash", "scenario")}
    return hashlib.sha256(json.dumps(body, sort_keys=True).encode()).hexdigest()[:20]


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
    v = _Validator(source)
    v.keys(doc, {"scenario", "metrics", "plants", "controllers"}, "top level")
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
        room = p.steps - p.metrics["last"] - p.metrics["delay"]  # the last window's start
        if p.metrics["settle"] and p.metrics["settle"] > room:
            v.fail(f"{where}.metrics.settle", f"{p.metrics['settle']} leaves no window of "
                   f"last={p.metrics['last']} ticks (delay {p.metrics['delay']}) in a "
                   f"{p.steps}-tick run: allowed 0 (off) to {max(room, 0)}")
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
        ctrl_specs.append(ControllerSpec(
            name=cname, label=v.label(entry, "label", where, default=cname),
            params=v.table(entry, "params", where), per_plant=per_plant, plants=only,
            plant_arg=v.typed(entry, "plant_arg", str, where, "auto"),
            record=tuple(v.str_list(entry, "record", where, [])),
            description=v.typed(entry, "description", str, where, "")))
    v.unique([c.label for c in ctrl_specs], "[[controllers]]")

    sc = Scenario(name=name, description=description, source=source, text=text, seeds=seeds,
                  plants=tuple(plant_specs), controllers=tuple(ctrl_specs), imports=imports,
                  typical_seed=typical)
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


def available(folder: str | Path = "comparisons") -> dict[str, Path]:
    """Scenario files by name: ``folder/*.toml`` (usually ``comparisons/``) over embedded ones."""
    found: dict[str, Path] = {}
    embedded = resources.files("ideomotor_ctrl") / "scenarios"
    if embedded.is_dir():
        for f in sorted(embedded.iterdir(), key=lambda f: f.name):
            if f.name.endswith(".toml"):
                found[f.name[:-5]] = Path(str(f))
    folder = Path(folder)
    if folder.is_dir():
        for f in sorted(folder.glob("*.toml")):
            found[f.stem] = f
    return found


def find(name_or_path: str | None, folder: str | Path = "comparisons") -> Path:
    """The scenario file for a path, a name in ``folder`` or an embedded name (``None``:
    the embedded ``default``)."""
    if name_or_path is None:
        return Path(str(resources.files("ideomotor_ctrl") / "scenarios" / "default.toml"))
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.exists():
            raise ScenarioError(f"{p}: no such scenario file")
        return p
    known = available(folder)
    if name_or_path not in known:
        raise ScenarioError(f"scenario {name_or_path!r} is unknown: choose one of "
                            f"{sorted(known)} or give a path to a .toml file")
    return known[name_or_path]


def description_of(path: Path) -> str:
    """The ``[scenario].description`` of a file, without validating it."""
    try:
        return str(tomllib.loads(path.read_text("utf-8")).get("scenario", {})
                   .get("description", ""))
    except (OSError, tomllib.TOMLDecodeError):
        return "(unreadable)"


# --- helpers ---------------------------------------------------------------------------------
def _seeds(v: _Validator, head: dict) -> tuple[int, ...]:
    seeds = head.get("seeds", 5)
    first = v.integer(head, "first_seed", "[scenario]", 0, low=0)
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        if seeds < 1:
            raise ScenarioError(f"{v.source}: [scenario].seeds: {seeds} must be >= 1 (a count) "
                                "or a list of seeds")
        return tuple(range(first, first + seeds))
    if (isinstance(seeds, list) and seeds and all(isinstance(s, int) and not isinstance(s, bool)
                                                  and s >= 0 for s in seeds)):
        if len(set(seeds)) != len(seeds):
            raise ScenarioError(f"{v.source}: [scenario].seeds: {seeds} has repeated seeds")
        return tuple(seeds)
    raise ScenarioError(f"{v.source}: [scenario].seeds: {seeds!r} must be a count >= 1 or a "
                        "non-empty list of integers >= 0")


def _build_each_pair(sc: Scenario) -> None:
    """Build every plant, and every controller on each plant it runs on, with seed 0."""
    from .runner import build_controller, build_plant

    plant_ss, ctrl_ss = seed_streams(0)
    for i, p in enumerate(sc.plants):
        try:
            plant = build_plant({"name": p.name, "params": p.params}, plant_ss)
        except (TypeError, ValueError) as exc:
            raise ScenarioError(f"{sc.source}: [[plants]][{i}].params ({p.label}): {exc}") from None
        for j, c in enumerate(sc.controllers):
            if not c.runs_on(p.label):
                continue
            spec = {"name": c.name, "params": c.params_for(p.label), "plant_arg": c.plant_arg}
            try:
                build_controller(spec, plant, ctrl_ss)
            except (TypeError, ValueError) as exc:
                raise ScenarioError(f"{sc.source}: [[controllers]][{j}].params ({c.label} on "
                                    f"{p.label}): {exc}") from None


class _Validator:
    """Typed look-ups that raise :class:`ScenarioError` naming the file and the key."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, key: str, reason: str):
        raise ScenarioError(f"{self.source}: {key}: {reason}")

    def keys(self, table: dict, allowed: set[str], where: str) -> None:
        unknown = sorted(set(table) - allowed)
        if unknown:
            self.fail(f"{where}.{unknown[0]}" if where != "top level" else unknown[0],
                      f"unknown key: allowed {sorted(allowed)}")

    def table(self, table: dict, key: str, where: str, required: bool = False) -> dict:
        if key not in table:
            if required:
                self.fail(f"[{key}]", "missing table")
            return {}
        value = table[key]
        if not isinstance(value, dict):
            self.fail(f"{where}.{key}", f"must be a table, got {type(value).__name__}")
        return dict(value)

    def array_of_tables(self, doc: dict, key: str) -> list[dict]:
        value = doc.get(key)
        if not value:
            self.fail(f"[[{key}]]", "at least one entry is needed")
        if not isinstance(value, list) or not all(isinstance(e, dict) for e in value):
            self.fail(f"[[{key}]]", "must be an array of tables ([[...]] entries)")
        return value

    def typed(self, table: dict, key: str, types, where: str, default):
        if key not in table:
            return default
        value = table[key]
        if not isinstance(value, types) or isinstance(value, bool) and types is not bool:
            name = getattr(types, "__name__", str(types))
            self.fail(f"{where}.{key}", f"{value!r} must be of type {name}")
        return value

    def integer(self, table: dict, key: str, where: str, default: int, low: int) -> int:
        value = table.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            self.fail(f"{where}.{key}", f"{value!r} must be an integer >= {low}")
        return value

    def label(self, table: dict, key: str, where: str, default=None, required=False) -> str:
        if key not in table and required:
            self.fail(f"{where}.{key}", "missing")
        value = table.get(key, default)
        if not isinstance(value, str) or not _LABEL.match(value):
            self.fail(f"{where}.{key}", f"{value!r} must be a string of letters, digits, "
                                        "'.', '_' and '-' (used in file names)")
        return value

    def str_list(self, table: dict, key: str, where: str, default: list) -> list[str]:
        value = table.get(key, default)
        if not isinstance(value, list) or not all(isinstance(s, str) for s in value):
            self.fail(f"{where}.{key}", f"{value!r} must be a list of strings")
        return value

    def unique(self, labels: list[str], where: str) -> None:
        seen = set()
        for lab in labels:
            if lab in seen:
                self.fail(where, f"label {lab!r} is used twice: give each entry its own `label`")
            seen.add(lab)

    def registry_name(self, table, key, where, known, kind, check) -> str:
        if key not in table:
            self.fail(f"{where}.{key}", f"missing: name a {kind} of the registry")
        value = table[key]
        if not isinstance(value, str):
            self.fail(f"{where}.{key}", f"{value!r} must be a string")
        if check and value not in known:
            self.fail(f"{where}.{key}", f"unknown {kind} {value!r}: choose one of {sorted(known)}")
        return value

    def reference(self, value, where: str) -> dict:
        if not isinstance(value, dict) or "kind" not in value:
            self.fail(where, f"{value!r} must be a table with a `kind`: one of "
                             f"{sorted(REFERENCES)}")
        kind = value["kind"]
        if kind not in REFERENCES:
            self.fail(f"{where}.kind", f"{kind!r} is unknown: choose one of {sorted(REFERENCES)}")
        params = {k: v for k, v in value.items() if k != "kind"}
        fn = REFERENCES[kind]
        allowed = list(inspect.signature(fn).parameters)
        bad = sorted(set(params) - set(allowed))
        if bad:
            self.fail(f"{where}.{bad[0]}", f"unknown for kind {kind!r}: allowed {allowed}")
        try:
            fn(**params)
        except (TypeError, ValueError) as exc:
            self.fail(where, str(exc))
        return dict(value)

    def metrics(self, table: dict, where: str, base: dict) -> dict:
        self.keys(table, set(METRICS_DEFAULT), where)
        m = dict(base) | table
        for key in ("last", "delay", "window", "settle"):
            self.integer(m, key, where, 0, low=1 if key == "last" else 0)
        for key, low in (("tolerance", 0.0), ("burst_factor", 1.0)):
            x = m[key]
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not x >= low:
                self.fail(f"{where}.{key}", f"{x!r} must be a number >= {low:g}")
            m[key] = float(x)
        if m["primary"] not in metric_names(m):
            self.fail(f"{where}.primary", f"{m['primary']!r} is not computed: choose one of "
                                          f"{metric_names(m)}")
        succ = m["success"]
        if (not isinstance(succ, list) or not all(isinstance(s, (int, float))
                                                   and not isinstance(s, bool) and s > 0
                                                   for s in succ)):
            self.fail(f"{where}.success", f"{succ!r} must be a list of positive thresholds")
        m["success"] = [float(s) for s in succ]
        return m

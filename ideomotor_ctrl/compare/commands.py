"""The subcommands ``compare``, ``list`` and ``run`` of ``ideomotor-ctrl``.

``ideomotor-ctrl compare [SCENARIO]``
    Run a scenario (a path, a name under ``comparisons/``, or an embedded name; none: the
    embedded ``default``) into ``--out`` (default ``results/<name>/``, a folder of the user's;
    the committed reports are regenerated on purpose with ``--out comparisons/<name>``),
    skipping runs already stored, and write its report there.
``ideomotor-ctrl compare --check [NAMES ...]``
    Which committed reports are stale or missing (:mod:`.check`); exit status 1 if any is.
``ideomotor-ctrl reproduce [SCENARIO]``
    The same as ``compare`` (the paper's experiments are scenarios like any other).
``ideomotor-ctrl list``
    The registered plants and controllers and the scenarios found, with descriptions.
``ideomotor-ctrl run PLANT CONTROLLER``
    One run through the same code as a comparison; prints the metrics and saves the run and a
    plot under ``--out`` (default ``runs/``).

Examples
--------
>>> from ideomotor_ctrl.cli import main
>>> main(["list"])  # doctest: +ELLIPSIS
plants:
...
"""

from __future__ import annotations

import argparse
import json
import shlex
from pathlib import Path

import tomllib

from .. import controllers, plants
from ..validation import parse_bool_text


def add_command(subparsers) -> None:
    """Register ``compare`` (and its alias ``reproduce``), ``list`` and ``run``."""
    for name in ("compare", "reproduce"):
        _add_compare(subparsers, name)
    _add_list_and_run(subparsers)


def _add_compare(subparsers, name: str) -> None:
    from .executors import EXECUTORS

    p = subparsers.add_parser(
        name, help="run a comparison scenario and write its report (the main job)"
        if name == "compare" else "the same as compare",
        description="Run every plant x controller x seed of a scenario (TOML), store each run "
                    "as it finishes (a re-run skips what is done), and write an HTML, Markdown "
                    "and CSV report into the output folder.  With --check, run nothing and "
                    "list the committed reports that are stale.")
    p.add_argument("scenario", nargs="*", default=[],
                   help="scenario file or name (default: the embedded 'default', about a "
                        "minute); with --check, any number of names (default: every report)")
    p.add_argument("--check", action="store_true",
                   help="report which committed reports are stale or missing; exit status 1 "
                        "if any (with --out, the report in that folder, of one scenario)")
    p.add_argument("--jobs", type=int, default=1, help="parallel workers (default 1)")
    p.add_argument("--executor", choices=EXECUTORS, default=None,
                   help="serial, process or dask (default: serial for --jobs 1, else process; "
                        "dask with --scheduler)")
    p.add_argument("--scheduler", default=None,
                   help="address of a running Dask scheduler, such as tcp://127.0.0.1:8786 "
                        "(implies --executor dask; an empty address is an error; default: "
                        "no scheduler, a local Dask cluster for --executor dask)")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default results/<scenario name>/; the committed "
                        "reports: --out comparisons/<scenario name>)")
    p.add_argument("--seeds", type=int, default=None,
                   help="use only the first N seeds of the scenario")
    p.add_argument("--overwrite", action="store_true",
                   help="replace results of another scenario found in --out")
    p.add_argument("--no-report", action="store_true", help="run only, write no report")
    p.set_defaults(func=_compare)


def _add_list_and_run(subparsers) -> None:
    p = subparsers.add_parser("list", help="list plants, controllers and scenarios",
                              description="The registered plants and controllers, and the "
                                          "scenarios under comparisons/ and embedded ones.")
    p.add_argument("--folder", type=Path, default=None,
                   help="where to look for scenario files (default comparisons/, where it is)")
    p.set_defaults(func=_list)

    p = subparsers.add_parser(
        "run", help="one plant, one controller: metrics and a plot",
        description="Run one controller on one plant with the comparisons' code; prints the "
                    "metrics and writes the run (.npz) and a plot (.png) under --out.")
    p.add_argument("plant", help="registered plant name (see `ideomotor-ctrl list`)")
    p.add_argument("controller", help="registered controller name")
    p.add_argument("--steps", type=int, default=3000, help="ticks (default 3000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the plant and controller draws")
    p.add_argument("--out", type=Path, default=Path("runs"), help="output folder (default runs/)")
    p.add_argument("--reference", default=None,
                   help="reference kind: sine (period 100), heating-tank, ... (default: "
                        "heating-tank for the heating-tank plant, else sine)")
    p.add_argument("-p", "--param", action="append", default=[], metavar="KEY=VALUE",
                   help="controller parameter (TOML value), repeatable, e.g. -p delay=20")
    p.add_argument("--plant-param", action="append", default=[], metavar="KEY=VALUE",
                   help="plant parameter (TOML value), repeatable")
    p.add_argument("-r", "--reference-param", action="append", default=[], metavar="KEY=VALUE",
                   help="reference parameter (TOML value), repeatable, e.g. --reference "
                        "constant -r value=0.5 (a scenario's reference keys)")
    p.set_defaults(func=_run)


def _check(args: argparse.Namespace) -> int:
    from .check import check

    idle = [flag for flag, given in [("--jobs", args.jobs != 1), ("--executor", args.executor),
                                     ("--scheduler", args.scheduler is not None),
                                     ("--seeds", args.seeds is not None),
                                     ("--overwrite", args.overwrite),
                                     ("--no-report", args.no_report)] if given]
    if idle:
        raise ValueError(f"--check runs nothing, so {', '.join(idle)} would do nothing: "
                         "leave it out (--check takes scenario names and --out)")
    results = check(args.scenario, report=args.out)
    for r in results:
        if not r.reported:
            where = "has no keys.csv" if r.folder.is_dir() else "does not exist"
            make = shlex.join(["ideomotor-ctrl", "compare", r.name, "--out", str(r.folder)])
            print(f"{r.name}: no committed report: {r.folder} {where} (make it with {make})")
            continue
        state = "fresh" if r.fresh else f"stale: {len(r.stale)} of {r.runs} runs changed"
        print(f"{r.name}: {state} ({r.folder})")
        for key in r.stale[:5]:
            print(f"  {key}")
    if not results:
        print("no committed reports found")
    return 1 if any(not r.fresh for r in results) else 0


def _compare(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from . import find, load, run_scenario

    if args.check:
        return _check(args)
    if len(args.scenario) > 1:
        raise ValueError(f"give one scenario to run, not {args.scenario} (several only with "
                         "--check)")
    args.scenario = args.scenario[0] if args.scenario else None
    path = find(args.scenario)
    scenario = load(path)
    if args.seeds is not None:
        if not 1 <= args.seeds <= len(scenario.seeds):
            raise ValueError(f"--seeds={args.seeds} must be in [1, {len(scenario.seeds)}] "
                             f"(the scenario's seeds)")
        seeds = scenario.seeds[: args.seeds]
        typical = scenario.typical_seed if scenario.typical_seed in seeds else None
        scenario = replace(scenario, seeds=seeds, typical_seed=typical)
    executor = args.executor or ("dask" if args.scheduler else
                                 "serial" if args.jobs == 1 else "process")
    out = args.out or Path("results") / scenario.name
    parts = ["ideomotor-ctrl", "compare"] + ([args.scenario] if args.scenario else [])
    for flag, value in [("--seeds", args.seeds), ("--jobs", args.jobs if args.jobs != 1 else None),
                        ("--executor", args.executor), ("--scheduler", args.scheduler),
                        ("--out", args.out)]:
        if value is not None:
            parts += [flag, str(value)]
    command = " ".join(shlex.quote(a) for a in parts)
    res = run_scenario(scenario, out, executor=executor, jobs=args.jobs,
                       scheduler=args.scheduler, overwrite=args.overwrite, progress=None,
                       report=not args.no_report, command=command.strip())
    print(f"{scenario.name}: {res.ran} runs done, {res.skipped} already stored, in {out}")
    for f in res.files:
        if f.name.startswith("report"):
            print(f)
    return 0


def _list(args: argparse.Namespace) -> int:
    from .scenario import available, description_of

    print("plants:")
    for name in sorted(plants.names()):
        print(f"  {name:22s} {plants.describe(name)}")
    print("controllers:")
    for name in sorted(controllers.names()):
        print(f"  {name:22s} {controllers.describe(name)}")
    if args.folder is not None and not args.folder.is_dir():
        raise ValueError(f"--folder={str(args.folder)!r} is not a folder: give one that holds "
                         "scenario files (.toml)")
    print("scenarios:")
    for name, path in sorted(available(args.folder or Path("comparisons")).items()):
        print(f"  {name:22s} {description_of(path)}  [{path}]")
    return 0


def _parse_params(items: list[str], what: str) -> dict:
    """``KEY=VALUE`` items as a dict: each value a TOML value where it reads as one, ``True`` and
    ``False`` in any case the booleans, else the text.

    Examples
    --------
    >>> _parse_params(["symmetrize=False", "delay=20", "kind=sine"], "-p")
    {'symmetrize': False, 'delay': 20, 'kind': 'sine'}
    """
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"{what} {item!r} must look like KEY=VALUE")
        value = parse_bool_text(value)
        if isinstance(value, str):
            try:
                value = tomllib.loads(f"v = {value}")["v"]
            except tomllib.TOMLDecodeError:
                pass
        out[key.strip()] = value
    return out


def _run(args: argparse.Namespace) -> int:
    from ..seeding import seed_streams
    from .builders import build_plant
    from .figures import colours, trajectory_figure
    from .runner import run_task
    from .scenario import METRICS_DEFAULT, ControllerSpec, PlantSpec, Scenario, Validator
    from .store import save_run

    if args.plant not in plants.names():
        raise ValueError(f"plant {args.plant!r} is unknown: choose one of "
                         f"{sorted(plants.names())}")
    if args.controller not in controllers.names():
        raise ValueError(f"controller {args.controller!r} is unknown: choose one of "
                         f"{sorted(controllers.names())}")
    if args.steps < 1:
        raise ValueError(f"--steps={args.steps} is out of range: allowed integers >= 1")
    if args.seed < 0:
        raise ValueError(f"--seed={args.seed} is out of range: allowed integers >= 0")
    kind = args.reference or ("heating-tank" if args.plant == "heating-tank" else "sine")
    given = _parse_params(args.reference_param, "--reference-param")
    ref = {"kind": kind} | ({"period": 100} if kind == "sine" else {}) | given
    v = Validator("command line")
    ref = v.reference(ref, "--reference")
    metrics = v.metrics({}, "metrics", METRICS_DEFAULT)
    plant = PlantSpec(name=args.plant, label=args.plant,
                      params=_parse_params(args.plant_param, "--plant-param"), steps=args.steps,
                      reference=ref, metrics=metrics)
    ctrl = ControllerSpec(name=args.controller, label=args.controller,
                          params=_parse_params(args.param, "--param"), per_plant={}, plants=None,
                          plant_arg="auto", record=())
    sc = Scenario(name="run", description="", source="command line", text="",
                  seeds=(args.seed,), plants=(plant,), controllers=(ctrl,))
    task = sc.tasks()[0]
    result = run_task(task)
    # the configuration's hash in the name: runs of other parameters or references stay apart
    stem = f"{task['key']}--{task['config_hash'][:8]}"
    path = save_run(args.out / f"{stem}.npz", result)
    meta = result["meta"]
    png = args.out / f"{stem}.png"
    drawn = build_plant({"name": plant.name, "params": plant.params},
                        seed_streams(args.seed)[0])
    signals = (drawn.output_labels[0], drawn.input_labels[0], drawn.dt)
    png.write_bytes(trajectory_figure(plant, {ctrl.label: (result["arrays"], meta, args.seed)},
                                      colours([ctrl.label]), signals))
    print(f"{task['key']}: {meta['status']} after {meta['end_tick']} ticks "
          f"({meta['seconds_run']:.2f} s) {meta['message']}".rstrip())
    print(json.dumps(meta["metrics"], indent=1))
    print(path)
    print(png)
    return 0

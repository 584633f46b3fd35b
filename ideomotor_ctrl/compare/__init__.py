"""Controller comparisons: scenarios as data, a kill-safe result store, executors, reports.

``compare`` uses ``simulate`` and the plant and controller registries, nothing concrete:

- :mod:`.scenario`: TOML scenarios, validated on load (:func:`load_scenario`; the checks of
  the values in :mod:`.validate`);
- :mod:`.files`: where scenario files are (embedded, ``comparisons/``);
- :mod:`.keys`: what identifies a run (resolved parameters, versions; :data:`NUMERICS_VERSION`);
- :mod:`.builders`: plant, controller and reference from a task, and the registered
  controllers that need a closed loop (``idrnn-from-dra``, ``nepsac-tracking``);
- :mod:`.runner`: one run from its plain description (:func:`~.runner.run_task`);
- :mod:`.store`: one atomic file per run (:class:`ResultStore`);
- :mod:`.executors`: serial, local processes, Dask (:func:`~.executors.execute`);
- :mod:`.summary` and :mod:`.report`: the numbers and the HTML, Markdown and CSV
  (:func:`~.report.write_report`);
- :mod:`.check`: which committed reports are stale;
- :mod:`.commands`: ``ideomotor-ctrl compare`` (alias ``reproduce``), ``list`` and ``run``.

Examples
--------
>>> import tempfile
>>> from ideomotor_ctrl.compare import loads, run_scenario
>>> sc = loads('[scenario]\\nname="t"\\nsteps=40\\nseeds=2\\n[[plants]]\\nname="rnn-converging"'
...            '\\n[[controllers]]\\nname="idrnn"\\n')
>>> out = run_scenario(sc, tempfile.mkdtemp(), report=False)
>>> out.ran, out.skipped
(2, 0)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .check import check
from .executors import EXECUTORS, execute
from .keys import NUMERICS_VERSION, config_hash
from .report import write_report
from .scenario import Scenario, ScenarioError, available, find, load, loads
from .store import ResultStore, StoreError

load_scenario = load


@dataclass
class CompareResult:
    """What :func:`run_scenario` did."""

    store: ResultStore
    ran: int
    skipped: int
    files: list[Path] = field(default_factory=list)


def run_scenario(scenario: Scenario, out: str | Path, *, executor: str = "serial", jobs: int = 1,
                 scheduler: str | None = None, overwrite: bool = False,
                 dask_processes: bool = True, progress: bool | None = False,
                 report: bool = True, command: str = "") -> CompareResult:
    """Run the pending runs of ``scenario`` into the store at ``out``, then write the report.

    Runs already stored with the same configuration are skipped; each finished run is written
    at once, so an interrupted call resumes where it stopped.  See :mod:`.executors` for
    ``executor``, ``jobs``, ``scheduler`` and ``dask_processes``.
    """
    store = ResultStore(out)
    store.open(scenario, overwrite=overwrite)
    tasks = scenario.tasks()
    pending = [t for t in tasks if not store.is_done(t)]
    for _ in execute(pending, executor, jobs=jobs, scheduler=scheduler,
                     dask_processes=dask_processes, on_result=store.write, progress=progress):
        pass
    files = write_report(scenario, store, command=command) if report else []
    return CompareResult(store=store, ran=len(pending), skipped=len(tasks) - len(pending),
                         files=files)


__all__ = ["EXECUTORS", "NUMERICS_VERSION", "CompareResult", "ResultStore", "Scenario",
           "ScenarioError", "StoreError", "available", "check", "config_hash", "execute", "find",
           "load", "load_scenario", "loads", "run_scenario", "write_report"]

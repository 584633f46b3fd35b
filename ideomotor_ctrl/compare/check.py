"""Which committed reports are stale: ``ideomotor-ctrl compare --check [NAMES]``.

A report folder (``comparisons/<name>/``) holds ``keys.csv``, the key and configuration hash
of every run the report was made from (:mod:`.report`).  A report is fresh when the scenario,
loaded now, gives exactly those keys and hashes (:mod:`.keys`: the resolved parameters, the
package version and the numerics version); else it is stale, with the runs that changed,
appeared or went.  The check runs nothing: it only builds each plant once to resolve the
controllers' parameters.

Examples
--------
>>> import tempfile
>>> from ideomotor_ctrl.compare.scenario import loads
>>> sc = loads('[scenario]\\nname="t"\\nsteps=40\\nseeds=1\\n[[plants]]\\nname="rnn-converging"'
...            '\\n[[controllers]]\\nname="idrnn"\\n')
>>> stale_runs(sc, tempfile.mkdtemp())
['rnn-converging--idrnn--seed0000']
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

from .scenario import Scenario, available, load


@dataclass(frozen=True)
class Staleness:
    """The check of one scenario's committed report."""

    name: str
    folder: Path
    runs: int
    stale: tuple[str, ...]
    reported: bool = True
    """Whether ``folder`` holds a report (its ``keys.csv``); without one every run is stale."""

    @property
    def fresh(self) -> bool:
        """True when every run of the report has the scenario's key and hash."""
        return not self.stale


def stored_keys(folder: str | Path) -> dict[str, str]:
    """``key -> config_hash`` of ``folder/keys.csv`` (empty when there is none)."""
    path = Path(folder) / "keys.csv"
    if not path.exists():
        return {}
    with open(path, newline="", encoding="utf-8") as fh:
        return {row["key"]: row["config_hash"] for row in csv.DictReader(fh)}


def stale_runs(scenario: Scenario, folder: str | Path) -> list[str]:
    """Keys of the runs whose stored hash differs from the scenario's, or that are missing
    from ``folder/keys.csv``, or that the report holds but the scenario no longer has."""
    stored = stored_keys(folder)
    tasks = {t["key"]: t["config_hash"] for t in scenario.tasks()}
    changed = [k for k, h in tasks.items() if stored.get(k) != h]
    gone = sorted(set(stored) - set(tasks))
    return changed + gone


def check(names: list[str] | None = None, folder: str | Path = "comparisons",
          report: str | Path | None = None) -> list[Staleness]:
    """The staleness of the reports of ``names`` (default: every scenario in ``folder`` that
    has a report folder ``folder/<name>/``); a name may also be the path of a scenario file,
    whose report is the folder of its name beside it.  ``report``: the folder of the one
    scenario's report, in place of that default (``compare --check NAME --out FOLDER``)."""
    found = available(folder)
    if report is not None and len(names or ()) != 1:
        raise ValueError(f"a report folder ({report}) is checked against one scenario, not "
                         f"{len(names or ())}: give its name (compare --check NAME --out "
                         "FOLDER)")
    if names:
        unknown = [n for n in names if n not in found and not _is_file(n)]
        if unknown:
            raise ValueError(f"scenario {unknown[0]!r} is unknown: choose from {sorted(found)} "
                             f"(the scenarios of {Path(folder).resolve()}) or give the path of "
                             "a .toml file")
    else:
        names = [n for n in found if (Path(folder) / n).is_dir()]
    out = []
    for name in names:
        path = Path(name) if name not in found else found[name]
        sc = load(path, check=False)
        where = (Path(report) if report is not None else
                 (Path(folder) if name in found else path.parent) / sc.name)
        out.append(Staleness(name=name, folder=where, runs=len(sc.tasks()),
                             stale=tuple(stale_runs(sc, where)),
                             reported=(where / "keys.csv").is_file()))
    return out


def _is_file(name: str) -> bool:
    return name.endswith(".toml") and Path(name).is_file()


__all__ = ["Staleness", "check", "stale_runs", "stored_keys"]

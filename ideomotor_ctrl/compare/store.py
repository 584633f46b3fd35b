"""The result store: a directory with one atomic file per run, so a killed sweep resumes.

Layout of an output directory::

    scenario.json        which scenario the directory holds (name, fingerprint, source text)
    runs/<key>.npz       one per finished run: arrays y, u, r (and recorded signals) plus a
                         JSON member ``__meta__`` (configuration, seed, controller settings,
                         status, metrics, timings, package and dependency versions)

A run file is written under a temporary name in ``runs/``, flushed to disk and renamed with
:func:`os.replace`, which is atomic on POSIX and Windows: a reader (or a restarted sweep) sees
either the whole file or none, so a process killed at any instant leaves only finished runs and,
at worst, a temporary file that :meth:`ResultStore.open` deletes.  A run counts as done when its
file exists and records the same configuration hash as the task (an edited scenario re-runs
exactly the runs whose configuration changed).  One file per run also means no run can be
stored twice.  The configuration hash is made of the run's resolved parameters, the package
version and the numerics version (:mod:`.keys`), never of the source: an edit that changes no
number leaves every stored run fresh.  ``runs/timings.csv`` holds the wall times of the last
report (they differ between two identical sweeps, so they stay out of the report's folder).

Examples
--------
>>> import tempfile, numpy as np
>>> store = ResultStore(tempfile.mkdtemp())
>>> path = store.write({"key": "a--b--seed0000", "arrays": {"y": np.zeros((3, 1))},
...                     "meta": {"task": {"config_hash": "h"}, "metrics": {"mae_last": 0.5}}})
>>> store.is_done({"key": "a--b--seed0000", "config_hash": "h"})
True
>>> store.read_meta("a--b--seed0000")["metrics"]
{'mae_last': 0.5}
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

import numpy as np

META = "__meta__"
REPORT_FILES = ("report.html", "report.md", "runs.csv", "summary.csv", "settings.csv",
                "keys.csv")


class StoreError(ValueError):
    """An output directory that may not be used for this scenario."""


class ResultStore:
    """One output directory of a scenario (see the module docstring).

    Parameters
    ----------
    directory : str or Path
        Created when missing.
    """

    def __init__(self, directory: str | Path):
        self.directory = Path(directory)
        self.runs = self.directory / "runs"

    # --- the directory and its scenario -----------------------------------------------------
    def open(self, scenario, *, overwrite: bool = False) -> None:
        """Claim the directory for ``scenario``; refuse one that holds another scenario.

        A directory holding results of a scenario with another name, or a non-empty directory
        that is no result store, is refused unless ``overwrite`` (which deletes the stored runs
        and the report files, nothing else).  Leftover temporary files are deleted.
        """
        d = self.directory
        marker = d / "scenario.json"
        if marker.exists():
            held = json.loads(marker.read_text("utf-8")).get("name")
            if held != scenario.name:
                if not overwrite:
                    raise StoreError(f"{d} holds results of scenario {held!r}, not "
                                     f"{scenario.name!r}: choose another --out or pass "
                                     "--overwrite to replace them")
                self.clear()
        elif d.exists() and any(d.iterdir()) and not self.runs.exists():
            if not overwrite:
                raise StoreError(f"{d} is not empty and holds no result store: choose another "
                                 "--out or pass --overwrite to use it anyway")
        self.runs.mkdir(parents=True, exist_ok=True)
        for tmp in self.runs.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)
        _atomic_write_text(marker, json.dumps({
            "name": scenario.name, "fingerprint": scenario.fingerprint,
            "source": scenario.shown_source, "text": scenario.text}, indent=1))

    def clear(self) -> None:
        """Delete the stored runs and report files (never other files)."""
        if self.runs.exists():
            shutil.rmtree(self.runs)
        for name in REPORT_FILES:
            (self.directory / name).unlink(missing_ok=True)
        figs = self.directory / "figures"
        if figs.exists():
            for f in figs.glob("*.png"):
                f.unlink()

    # --- runs -------------------------------------------------------------------------------
    def path(self, key: str) -> Path:
        """The file of run ``key``."""
        return self.runs / f"{key}.npz"

    def keys(self) -> list[str]:
        """Keys of the stored runs, sorted."""
        if not self.runs.exists():
            return []
        return sorted(p.name[:-4] for p in self.runs.glob("*.npz") if not p.name.startswith("."))

    def is_done(self, task: dict) -> bool:
        """True when the run of ``task`` is stored with the same configuration hash."""
        if not self.path(task["key"]).exists():
            return False
        try:
            meta = self.read_meta(task["key"])
        except (OSError, ValueError, KeyError):
            return False
        return meta.get("task", {}).get("config_hash") == task["config_hash"]

    def write(self, result: dict) -> Path:
        """Store a finished run atomically (temporary file, fsync, :func:`os.replace`)."""
        return save_run(self.path(result["key"]), result)

    def read_meta(self, key: str) -> dict:
        """The JSON metadata of run ``key``."""
        with np.load(self.path(key), allow_pickle=False) as z:
            return json.loads(str(z[META]))

    def read(self, key: str) -> tuple[dict[str, np.ndarray], dict]:
        """Arrays and metadata of run ``key``."""
        with np.load(self.path(key), allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files if k != META}
            return arrays, json.loads(str(z[META]))


def save_run(final: Path, result: dict) -> Path:
    """Write ``result`` (``arrays`` and ``meta``) to ``final`` atomically."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(f".{final.stem}.{os.getpid()}.tmp")
    members = {k: np.asarray(v) for k, v in result["arrays"].items()}
    members[META] = np.array(json.dumps(result["meta"], sort_keys=True))
    with open(tmp, "wb") as fh:
        np.savez_compressed(fh, **members)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, final)
    _fsync_dir(final.parent)
    return final


def _atomic_write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory handles
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)

"""The result store: a directory with one atomic file per run, so a killed sweep resumes.

Layout of an output directory::

    scenario.json        which scenario the directory holds (name, fingerprint, source text)
    runs/<key>.npz       one per finished run: arrays y, u, r (and recorded signals) plus a
                         JSON member ``__meta__`` (configuration, seed, controller settings,
                         status, metrics, timings, package and dependency versions)

Every run file carries a SHA-256 checksum of its arrays (names, dtypes, shapes, bytes) and of
its metadata (the member ``__checksum__``), verified whenever the file is read.  A damaged or
partial file (truncated, flipped bytes, not a zip archive, a checksum that does not match) is
reported with a warning, moved aside into ``runs/damaged/`` and counted as not done, so the
sweep computes the run again; it is never fatal and never used.  A file of an older version
without the member is accepted when every member decodes (the zip format's CRC-32 checks it).

A run file is written under a temporary name unique to its writer (``.<key>.<pid>.<random>.tmp``
in ``runs/``), flushed to disk and renamed with :func:`os.replace`, which is atomic on POSIX and
Windows: a reader (or a restarted sweep) sees either the whole file or none.  Only its writer
removes a temporary file (after a failed write); :meth:`ResultStore.open` deletes only the
temporary files of writers that are no longer alive, never those of a live concurrent sweep.
:meth:`ResultStore.open` also checks that the directory is writable before any run is computed
(a read-only ``--out`` is a one-line :class:`StoreError`).  A run counts as done when its
file is intact and records the same configuration hash as the task (an edited scenario re-runs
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

import hashlib
import json
import os
import re
import shutil
import time
import uuid
import warnings
import zipfile
import zlib
from pathlib import Path

import numpy as np

META = "__meta__"
CHECKSUM = "__checksum__"
DAMAGED = "damaged"
REPORT_FILES = ("report.html", "report.md", "runs.csv", "summary.csv", "settings.csv",
                "keys.csv")
_TMP = re.compile(r"^\..*\.(\d+)(?:\.[0-9a-f]{12})?\.tmp$")


class StoreError(ValueError):
    """An output directory that may not be used for this scenario."""


class DamagedRunError(StoreError):
    """A run file that is truncated, corrupted or fails its checksum."""


class DamagedRunWarning(UserWarning):
    """A damaged run file was found and moved aside (it will be computed again)."""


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
        self._verified: dict[str, tuple[tuple, dict]] = {}

    # --- the directory and its scenario -----------------------------------------------------
    def open(self, scenario, *, overwrite: bool = False) -> None:
        """Claim the directory for ``scenario``; refuse one that holds another scenario.

        A directory holding results of a scenario with another name, or a non-empty directory
        that is no result store, is refused unless ``overwrite`` (which deletes the stored runs
        and the report files, nothing else).  A directory that cannot be written is refused
        before any run is computed.  Temporary files of writers no longer alive are deleted.
        """
        d = self.directory
        marker = d / "scenario.json"
        try:
            held = json.loads(marker.read_text("utf-8")).get("name") if marker.exists() else None
        except (OSError, ValueError, AttributeError) as exc:
            raise StoreError(f"{marker} is unreadable ({exc}): choose another --out or delete "
                             "it") from None
        if marker.exists():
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
        ensure_writable(self.runs)
        remove_stale_temporaries(self.runs)
        _atomic_write_text(marker, json.dumps({
            "name": scenario.name, "fingerprint": scenario.fingerprint,
            "source": scenario.shown_source, "text": scenario.text}, indent=1))

    def clear(self) -> None:
        """Delete the stored runs and report files (never other files)."""
        if self.runs.exists():
            shutil.rmtree(self.runs)
        self._verified.clear()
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
        """True when the run of ``task`` is stored intact with the same configuration hash.

        A damaged file is moved aside (:meth:`quarantine`) and the run counts as not done.
        """
        if not self.path(task["key"]).exists():
            return False
        try:
            meta = self.read_meta(task["key"])
        except FileNotFoundError:
            return False
        except DamagedRunError as exc:
            self.quarantine(task["key"], exc)
            return False
        return meta.get("task", {}).get("config_hash") == task["config_hash"]

    def write(self, result: dict) -> Path:
        """Store a finished run atomically (temporary file, fsync, :func:`os.replace`)."""
        self._verified.pop(result["key"], None)
        return save_run(self.path(result["key"]), result)

    def read_meta(self, key: str) -> dict:
        """The JSON metadata of run ``key`` (the whole file verified; :class:`DamagedRunError`
        when it is damaged)."""
        path = self.path(key)
        sig = _signature(path)
        cached = self._verified.get(key)
        if cached is not None and cached[0] == sig:
            return json.loads(json.dumps(cached[1]))
        _, meta = load_run(path)
        self._verified[key] = (sig, meta)
        return json.loads(json.dumps(meta))

    def read(self, key: str) -> tuple[dict[str, np.ndarray], dict]:
        """Arrays and metadata of run ``key``, verified (:class:`DamagedRunError` if damaged)."""
        return load_run(self.path(key))

    def quarantine(self, key: str, reason: object = "") -> Path | None:
        """Move the file of run ``key`` into ``runs/damaged/`` (with a warning); returns its
        new path, or None when it was gone or replaced meanwhile by an intact file."""
        path = self.path(key)
        self._verified.pop(key, None)
        try:
            load_run(path)
            return None  # a writer replaced it with an intact file meanwhile
        except FileNotFoundError:
            return None
        except DamagedRunError:
            pass
        aside = self.runs / DAMAGED
        aside.mkdir(exist_ok=True)
        target = aside / f"{key}.{time.strftime('%Y%m%dT%H%M%S')}.{uuid.uuid4().hex[:6]}.npz"
        try:
            os.replace(path, target)
        except FileNotFoundError:
            return None
        warnings.warn(f"run file {path.name} is damaged ({reason}): moved to {target}; the run "
                      "will be computed again", DamagedRunWarning, stacklevel=2)
        return target


def ensure_writable(directory: str | Path) -> Path:
    """Create ``directory`` if needed and check that a file can be written in it (a
    :class:`StoreError` naming it otherwise), before any run is computed.

    Examples
    --------
    >>> import tempfile
    >>> ensure_writable(Path(tempfile.mkdtemp()) / "runs").name
    'runs'
    """
    directory = Path(directory)
    try:
        directory.mkdir(parents=True, exist_ok=True)
        probe = _temporary(directory / ".probe")
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise StoreError(f"cannot write results into {directory}: {exc.strerror or exc} "
                         "(choose another --out)") from None
    return directory


def checksum(members: dict[str, np.ndarray]) -> str:
    """SHA-256 (hex) of the named arrays: names, dtypes, shapes and bytes, in name order.

    Examples
    --------
    >>> a = checksum({"y": np.zeros(3)})
    >>> a == checksum({"y": np.zeros(3)}), a == checksum({"y": np.ones(3)})
    (True, False)
    """
    h = hashlib.sha256()
    for name in sorted(members):
        arr = np.ascontiguousarray(members[name])
        h.update(f"{name}|{arr.dtype.str}|{arr.shape}|".encode())
        h.update(arr.tobytes())
    return h.hexdigest()


def load_run(path: str | Path) -> tuple[dict[str, np.ndarray], dict]:
    """Arrays and metadata of the run file ``path``, every member read and the checksum checked.

    Raises
    ------
    FileNotFoundError
        No such file.
    DamagedRunError
        A truncated, corrupted or tampered file.
    """
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            members = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
        raise DamagedRunError(f"{path} is damaged: {type(exc).__name__}: {exc}") from None
    if META not in members:
        raise DamagedRunError(f"{path} is damaged: no {META} member")
    stored = members.pop(CHECKSUM, None)
    if stored is not None and str(stored) != checksum(members):
        raise DamagedRunError(f"{path} is damaged: checksum mismatch")
    try:
        meta = json.loads(str(members.pop(META)))
    except ValueError as exc:
        raise DamagedRunError(f"{path} is damaged: metadata is not JSON ({exc})") from None
    if not isinstance(meta, dict):
        raise DamagedRunError(f"{path} is damaged: metadata is not a JSON object")
    return members, meta


def save_run(final: Path, result: dict) -> Path:
    """Write ``result`` (``arrays`` and ``meta``) to ``final`` atomically, with its checksum."""
    final = Path(final)
    final.parent.mkdir(parents=True, exist_ok=True)
    members = {k: np.asarray(v) for k, v in result["arrays"].items()}
    members[META] = np.array(json.dumps(result["meta"], sort_keys=True))
    members[CHECKSUM] = np.array(checksum(members))
    _atomic_write(final, lambda fh: np.savez_compressed(fh, **members))
    _fsync_dir(final.parent)
    return final


def remove_stale_temporaries(folder: Path) -> list[Path]:
    """Delete the temporary files in ``folder`` whose writer process is gone; returns them."""
    removed = []
    for tmp in Path(folder).glob(".*.tmp"):
        m = _TMP.match(tmp.name)
        if m is None or _alive(int(m.group(1))):
            continue
        tmp.unlink(missing_ok=True)
        removed.append(tmp)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True
    return True


def _temporary(final: Path) -> Path:
    return final.with_name(f".{final.name}.{os.getpid()}.{uuid.uuid4().hex[:12]}.tmp")


def _signature(path: Path) -> tuple:
    st = os.stat(path)
    return (st.st_ino, st.st_size, st.st_mtime_ns)


def _atomic_write(path: Path, write) -> None:
    """``write(fh)`` into a temporary file of this writer, flushed to disk, then renamed to
    ``path``: a reader sees the whole file or none."""
    tmp = _temporary(path)
    try:
        with open(tmp, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _atomic_write_text(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    _atomic_write(path, lambda fh: fh.write(text.encode("utf-8")))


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

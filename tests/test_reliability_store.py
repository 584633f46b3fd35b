"""The result store under damage and concurrency (issue 30, items 1, 2 and 8 of its "Why")."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from compare_helpers import tiny

from ideomotor_ctrl.compare import ResultStore, StoreError, load, run_scenario


def _cli(*args):
    return [sys.executable, "-m", "ideomotor_ctrl.cli", *map(str, args)]


def tamper_array(path: Path, name: str = "y") -> None:
    """Rewrite a run file as a valid zip whose array ``name`` has one value changed and whose
    other members (the metadata, a checksum) are the original ones: what a flipped bit on
    disk looks like once the zip's own CRC is passed."""
    with np.load(path, allow_pickle=False) as z:
        members = {k: z[k] for k in z.files}
    members[name] = members[name].copy()
    members[name].flat[-1] += 1.0
    with open(path, "wb") as fh:
        np.savez_compressed(fh, **members)


def truncate(path: Path) -> None:
    """Keep the first half of a run file (a partial write)."""
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def flip_byte(path: Path, where: float = 0.5) -> None:
    """Flip the bits of one byte of the file."""
    data = bytearray(path.read_bytes())
    data[int(len(data) * where)] ^= 0xFF
    path.write_bytes(bytes(data))


@pytest.fixture
def stored(tmp_path):
    """A scenario with every run stored, and its reference tables."""
    path = tiny(tmp_path, steps=60, seeds=2, n_r=10)
    out = tmp_path / "out"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        run_scenario(load(path), out)
    tables = {t: (out / t).read_text() for t in ("runs.csv", "summary.csv")}
    return path, out, tables


@pytest.mark.parametrize("damage", [truncate, flip_byte, tamper_array])
def test_a_damaged_run_file_is_moved_aside_and_recomputed(stored, damage):
    """Item 1: a truncated file, flipped bytes, or an array changed under an intact zip are
    each reported, moved to runs/damaged/ and recomputed; the tables are the undisturbed
    ones.  On main a truncated file raised BadZipFile at every rerun and a changed array went
    unnoticed."""
    path, out, tables = stored
    store = ResultStore(out)
    key = store.keys()[1]
    damage(store.path(key))
    with pytest.warns(UserWarning, match="damaged"):
        again = run_scenario(load(path), out)
    assert (again.ran, again.skipped) == (1, len(store.keys()) - 1)
    assert [p.name.split(".")[0] for p in (out / "runs" / "damaged").iterdir()] == [key]
    arrays, meta = store.read(key)
    assert meta["key"] == key and np.isfinite(arrays["y"]).all()
    for name, text in tables.items():
        assert (out / name).read_text() == text


def test_reading_a_damaged_file_is_a_store_error_never_a_zip_traceback(stored):
    """Item 1: read and read_meta of a damaged file raise the store's own error."""
    from ideomotor_ctrl.compare.store import DamagedRunError

    _, out, _ = stored
    store = ResultStore(out)
    key = store.keys()[0]
    tamper_array(store.path(key), "u")
    with pytest.raises(DamagedRunError, match="checksum"):
        store.read(key)
    truncate(store.path(key))
    with pytest.raises(StoreError, match="damaged"):
        store.read_meta(key)


def test_a_live_writers_temporary_file_survives_another_process_opening_the_store(stored):
    """Item 2: opening the store (a second compare, a reader) leaves the temporary file of a
    live writer alone, and removes one of a writer that is gone.  On main every `.*.tmp` was
    deleted, which aborted the live compare."""
    path, out, _ = stored
    runs = out / "runs"
    live = runs / f".x--y--seed0000.npz.{os.getpid()}.0123456789ab.tmp"
    live.write_bytes(b"being written")
    dead_pid = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                              capture_output=True, text=True, check=True).stdout.strip()
    dead = runs / f".x--y--seed0001.npz.{dead_pid}.0123456789ab.tmp"
    dead.write_bytes(b"left behind")
    ResultStore(out).open(load(path))
    assert live.exists() and not dead.exists()


def test_two_writers_of_one_run_never_share_a_temporary_file(tmp_path):
    """Item 2: temporary names are unique per write, so two writers cannot clobber each
    other's half-written file; a failed write removes only its own temporary file."""
    from ideomotor_ctrl.compare import store as store_mod

    final = tmp_path / "runs" / "a--b--seed0000.npz"
    names = {store_mod._temporary(final).name for _ in range(50)}
    assert len(names) == 50
    other = final.with_name(f".{final.name}.{os.getpid()}.aaaaaaaaaaaa.tmp")
    final.parent.mkdir()
    other.write_bytes(b"another writer")
    with pytest.raises(TypeError):
        store_mod.save_run(final, {"arrays": {"y": np.zeros(2)}, "meta": {"bad": object()}})
    assert other.exists() and not final.exists()
    assert [p.name for p in final.parent.iterdir()] == [other.name]


def test_an_unwritable_out_is_one_line_before_any_run(tmp_path):
    """Item 8: an --out that cannot be written is one `ideomotor-ctrl: error:` line, exit
    status 2, before any run is computed (on main: a PermissionError traceback after the
    first run was computed and lost)."""
    path = tiny(tmp_path, steps=60, seeds=1, n_r=10)
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    done = subprocess.run(_cli("compare", path, "--out", blocker / "out"), capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ideomotor-ctrl: error: cannot write")
    assert "runs done" not in done.stdout


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_a_read_only_out_is_refused_before_any_run(tmp_path):
    """Item 8, with a read-only directory."""
    path = tiny(tmp_path, steps=60, seeds=1, n_r=10)
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        with pytest.raises(StoreError, match="cannot write"):
            run_scenario(load(path), out / "sub")
    finally:
        out.chmod(0o755)


def test_the_scenario_marker_of_a_store_unreadable_is_a_store_error(stored):
    """A damaged scenario.json is a StoreError naming the file, not a JSON traceback."""
    path, out, _ = stored
    (out / "scenario.json").write_text("{half")
    with pytest.raises(StoreError, match="scenario.json"):
        ResultStore(out).open(load(path))

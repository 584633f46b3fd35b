"""Kill and damage a two-worker compare (issue 30, "Must show", and item 3 of its "Why").

SIGKILL the parent of a ``--jobs 2`` compare part-way, check that its workers end with it,
truncate one stored run and flip another, then rerun while a second process keeps opening and
reading the store: the tables are those of an undisturbed run and no process is left behind.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from compare_helpers import tiny
from test_reliability_store import tamper_array, truncate

from ideomotor_ctrl.compare import load, run_scenario

READER = """
import sys, time, warnings
from pathlib import Path
from ideomotor_ctrl.compare import ResultStore, load
from ideomotor_ctrl.compare.store import DamagedRunError
warnings.simplefilter("ignore")
scenario, out, stop = load(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
reads = 0
while not stop.exists():
    store = ResultStore(out)
    store.open(scenario)
    for task in scenario.tasks():
        try:
            if store.is_done(task):
                store.read(task["key"])
                reads += 1
        except (FileNotFoundError, DamagedRunError):
            pass
    time.sleep(0.05)
print(reads)
"""


def _cli(*args):
    return [sys.executable, "-m", "ideomotor_ctrl.cli", *map(str, args)]


def _children() -> dict[int, list[int]]:
    """Parent PID to child PIDs, from /proc (live processes only, zombies left out)."""
    out: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if fields[0] != "Z":
            out.setdefault(int(fields[1]), []).append(int(entry.name))
    return out


def descendants(pid: int) -> set[int]:
    """Live descendants of ``pid``."""
    tree, seen, todo = _children(), set(), [pid]
    while todo:
        for child in tree.get(todo.pop(), []):
            if child not in seen:
                seen.add(child)
                todo.append(child)
    return seen


def alive(pids: set[int]) -> set[int]:
    """Those of ``pids`` that still run (not zombies)."""
    left = set()
    for pid in pids:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            left.add(pid)
    return left


def wait_gone(pids: set[int], seconds: float) -> set[int]:
    deadline = time.monotonic() + seconds
    while alive(pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    return alive(pids)


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_sigkill_of_a_two_worker_compare_then_damage_and_a_concurrent_reader(tmp_path):
    """Must show, and item 3: the workers of a SIGKILLed `compare --jobs 2` exit with it (on
    main they stayed over a minute); a truncated and a flipped run file are recomputed while
    a second process opens and reads the store; the tables equal an undisturbed run's."""
    path = tiny(tmp_path, name="killdamage", steps=300, seeds=4, n_r=30)
    sc = load(path)
    n_tasks = len(sc.tasks())
    ref = run_scenario(sc, tmp_path / "ref")
    assert ref.ran == n_tasks

    out = tmp_path / "killed"
    runs = out / "runs"
    proc = subprocess.Popen(_cli("compare", path, "--out", out, "--jobs", 2, "--no-report"),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers: set[int] = set()
    deadline = time.monotonic() + 180
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            workers |= descendants(proc.pid)
            if runs.exists() and len(list(runs.glob("*.npz"))) >= 4:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        workers |= descendants(proc.pid)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert len(workers) >= 2, f"expected two workers, saw {workers}"
    assert not wait_gone(workers, 10), "workers outlived their SIGKILLed parent"

    stored = sorted(runs.glob("*.npz"))
    assert 4 <= len(stored) < n_tasks
    truncate(stored[0])
    tamper_array(stored[1])

    stop = tmp_path / "stop-reader"
    reader = subprocess.Popen([sys.executable, "-c", READER, path, out, stop],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        rerun = subprocess.Popen(_cli("compare", path, "--out", out, "--jobs", 2),
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        helpers: set[int] = set()
        while rerun.poll() is None:
            helpers |= descendants(rerun.pid)
            time.sleep(0.05)
        stdout, stderr = rerun.communicate(timeout=30)
    finally:
        stop.write_text("")
        reads, reader_err = reader.communicate(timeout=60)
    assert rerun.returncode == 0, stderr
    assert reader.returncode == 0, reader_err
    assert int(reads) > 0
    assert len(list((runs / "damaged").iterdir())) == 2
    for table in ("runs.csv", "summary.csv"):
        assert (out / table).read_text() == (tmp_path / "ref" / table).read_text()
    assert not wait_gone(helpers, 10), "processes left after the rerun"
    assert not [p for p in runs.iterdir() if p.name.endswith(".tmp")]

"""The result store: atomic run files, resume after SIGKILL, skip what is done, refuse others."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from compare_helpers import tiny

from ideomotor_ctrl.compare import ResultStore, StoreError, load, run_scenario


def _cli(*args):
    return [sys.executable, "-m", "ideomotor_ctrl.cli", *map(str, args)]


def test_kill_and_restart_gives_the_uninterrupted_table(tmp_path):
    """SIGKILL a sweep part-way, restart it: same runs.csv and summary.csv as an uninterrupted
    sweep, no run missing or duplicated, and the runs stored before the kill are not redone."""
    path = tiny(tmp_path, name="killme", steps=400, seeds=4, n_r=40)
    sc = load(path)
    n_tasks = len(sc.tasks())
    ref = run_scenario(sc, tmp_path / "ref")
    assert ref.ran == n_tasks

    out = tmp_path / "killed"
    env = os.environ | {"PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(_cli("compare", path, "--out", out, "--no-report"), env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    runs = out / "runs"
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if runs.exists() and len(list(runs.glob("*.npz"))) >= 3:
                break
            time.sleep(0.005)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    before = {p.name: p.read_bytes() for p in runs.glob("*.npz")}
    assert 3 <= len(before) < n_tasks, f"killed after {len(before)} of {n_tasks} runs"

    done = subprocess.run(_cli("compare", path, "--out", out), env=env, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"{n_tasks - len(before)} runs done, {len(before)} already stored" in done.stdout
    store = ResultStore(out)
    assert store.keys() == sorted(t["key"] for t in sc.tasks())   # none missing, none twice
    assert not [p for p in runs.iterdir()  # no temp files left
                if not p.name.endswith(".npz") and p.name != "timings.csv"]
    for name, data in before.items():   # stored runs were skipped, not redone
        assert (runs / name).read_bytes() == data
    for table in ("runs.csv", "summary.csv"):
        assert (out / table).read_text() == (tmp_path / "ref" / table).read_text()


def test_rerun_skips_and_changed_config_reruns(tmp_path):
    path = tiny(tmp_path, steps=60, seeds=2, n_r=10)
    out = tmp_path / "out"
    first = run_scenario(load(path), out, report=False)
    assert (first.ran, first.skipped) == (8, 0)
    again = run_scenario(load(path), out, report=False)
    assert (again.ran, again.skipped) == (0, 8)
    # more ticks on one plant: exactly that plant's runs are redone
    text = path.read_text().replace('name = "linear-oscillator"\nsteps = 60',
                                    'name = "linear-oscillator"\nsteps = 70')
    path.write_text(text)
    edited = run_scenario(load(path), out, report=False)
    assert (edited.ran, edited.skipped) == (4, 4)
    arrays, meta = ResultStore(out).read("linear-oscillator--idrnn-small--seed0001")
    assert arrays["y"].shape == (70, 1) and meta["task"]["steps"] == 70
    assert meta["versions"]["numpy"] == np.__version__
    assert meta["task"]["controller"]["params"]["delay"] == 5
    assert meta["settings"]["params"]["n_r"] == 10   # what the controller reported


def test_other_scenario_refused_unless_overwrite(tmp_path):
    out = tmp_path / "out"
    run_scenario(load(tiny(tmp_path, name="one", steps=50, seeds=1, n_r=10)), out, report=False)
    other = load(tiny(tmp_path, name="two", steps=50, seeds=1, n_r=10))
    with pytest.raises(StoreError, match="holds results of scenario 'one'.*--overwrite"):
        run_scenario(other, out, report=False)
    res = run_scenario(other, out, overwrite=True, report=False)
    assert res.ran == 4 and len(ResultStore(out).keys()) == 4
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(StoreError, match="not empty"):
        run_scenario(other, foreign, report=False)
    run_scenario(other, foreign, overwrite=True, report=False)
    assert (foreign / "notes.txt").read_text() == "mine"


def test_cli_refuses_other_scenario(tmp_path):
    out = tmp_path / "out"
    run_scenario(load(tiny(tmp_path, name="one", steps=50, seeds=1, n_r=10)), out, report=False)
    from ideomotor_ctrl.cli import main

    assert main(["compare", str(tiny(tmp_path, name="two", steps=50, seeds=1)), "--out",
                 str(out), "--no-report"]) == 2


def test_temporary_files_are_ignored_and_cleaned(tmp_path):
    out = tmp_path / "out"
    sc = load(tiny(tmp_path, steps=50, seeds=1, n_r=10))
    (out / "runs").mkdir(parents=True)
    (out / "runs" / ".rnn-converging--idrnn-small--seed0000.123.tmp").write_bytes(b"half")
    store = ResultStore(out)
    assert store.keys() == []
    run_scenario(sc, out, report=False)
    assert not list((out / "runs").glob(".*"))
    assert len(store.keys()) == 4


def test_cli_seeds_runs_the_first_seeds_only(tmp_path, capsys):
    from ideomotor_ctrl.cli import main

    path = tiny(tmp_path, steps=50, seeds=3, n_r=10)
    out = tmp_path / "out"
    assert main(["compare", str(path), "--out", str(out), "--seeds", "1", "--no-report"]) == 0
    assert "4 runs done, 0 already stored" in capsys.readouterr().out
    assert all(k.endswith("seed0000") for k in ResultStore(out).keys())
    assert main(["compare", str(path), "--out", str(out), "--seeds", "9"]) == 2
    assert "--seeds=9 must be in [1, 3]" in capsys.readouterr().err

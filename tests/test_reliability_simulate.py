"""simulate's faults keep their data and name their tick (issue 30, items 4, 6, 8 and 9)."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.controllers.base import ControllerFault
from ideomotor_ctrl.state import StateVector

quiet = pytest.mark.filterwarnings("ignore::RuntimeWarning")


class RaisingPlant:
    """A plant that raises in ``update`` (``where="update"``) or ``output`` at tick ``at``."""

    def __init__(self, at: int, where: str = "update"):
        self.inner = ic.plants.make("linear-oscillator")
        self.at, self.where, self.k = at, where, 0

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def output(self, x, t=0.0):
        if self.where == "output" and self.k == self.at:
            raise RuntimeError("sensor unplugged")
        return self.inner.output(x)

    def update(self, x, u, t=0.0):
        if self.where == "update" and self.k == self.at:
            raise FloatingPointError("model blew up")
        self.k += 1
        return self.inner.update(x, u)


class Scripted:
    """A user's controller: u = 0.1, raising ``exc`` or spoiling its state at tick ``at``."""

    n_y = n_u = 1

    def __init__(self, at: int, exc: BaseException | None = None, spoil: bool = False):
        self.at, self.exc, self.spoil, self.k = at, exc, spoil, 0
        self.state = StateVector({"gain": (), "memory": (3,)})

    def reset(self):
        self.k = 0

    def step(self, y, r):
        if self.k == self.at:
            if self.exc is not None:
                raise self.exc
            if self.spoil:
                self.state.memory[1] = np.nan
        self.k += 1
        return np.array([0.1])


@pytest.mark.parametrize("where, status", [("update", "plant-error"), ("output", "plant-error")])
def test_a_plant_that_raises_ends_the_run_with_its_tick_and_the_data_before(where, status):
    """Item 6: the exception ends the run with plant-error, the tick and the message, and the
    data up to that tick is kept (on main the traceback left simulate)."""
    run = ic.simulate(RaisingPlant(at=7, where=where), ic.PID(kp=0.5), 0.5, steps=20)
    assert run.status == status and "tick 7" in run.message
    assert ("model blew up" if where == "update" else "sensor unplugged") in run.message
    assert run.end_tick == (8 if where == "update" else 7) == len(run.y) == len(run.u)
    full = ic.simulate(ic.plants.make("linear-oscillator"), ic.PID(kp=0.5), 0.5, steps=20)
    np.testing.assert_array_equal(run.y, full.y[: run.end_tick])


def test_a_controller_that_raises_ends_the_run_as_controller_error():
    """Item 6: any exception of the controller's step is controller-error with the tick."""
    run = ic.simulate(ic.plants.make("linear-oscillator"), Scripted(5, KeyError("w")), 0.0, 30)
    assert (run.status, run.end_tick, len(run.y)) == ("controller-error", 5, 5)
    assert "KeyError" in run.message and "tick 5" in run.message


def test_a_fault_with_its_own_status_ends_the_run_with_that_status():
    """The NMPC's solver-failed: a ControllerFault carrying a status gives that status."""
    fault = ControllerFault("5 QP solves failed in a row", status="solver-failed")
    run = ic.simulate(ic.plants.make("linear-oscillator"), Scripted(3, fault), 0.0, 30)
    assert (run.status, run.end_tick) == ("solver-failed", 3)
    assert "QP" in run.message


@pytest.mark.parametrize("steps", [150, 30])
def test_a_non_finite_controller_state_behind_a_finite_action_is_a_controller_fault(steps):
    """Item 4: a state that turns NaN while the action stays finite is caught at the next
    check (every 100 ticks) or at the end, naming the quantity (main: "finished")."""
    run = ic.simulate(ic.plants.make("linear-oscillator"), Scripted(20, spoil=True), 0.0, steps,
                      divergence=1e308)
    assert run.status == "controller-fault"
    assert "memory" in run.message and f"tick {min(steps, 100) - 1}" in run.message


@quiet
def test_a_reservoir_driven_to_nan_ends_the_run_at_the_next_check():
    """Item 4: IDRNN(tau=50) reaches NaN at tick 183; the run ends as a controller fault at
    the check of tick 199, not "finished" after 400 ticks as on main."""
    run = ic.simulate(ic.plants.make("rnn-converging", seed=1), ic.IDRNN(seed=0, tau=50),
                      ic.targets.sine(period=100), steps=400)
    assert run.status == "controller-fault" and run.end_tick < 400
    assert "non-finite controller state" in run.message
    assert np.isfinite(run.y).all() and np.isfinite(run.u).all()


def test_signal_counts_of_the_controller_must_be_the_plants():
    """Item 8: IDRNN(n_y=2) on a one-output plant is a clear error before the run (main: a
    reshape error)."""
    with pytest.raises(ValueError, match=r"n_y=2 but plant 'rnn-converging' has 1 outputs"):
        ic.simulate(ic.plants.make("rnn-converging", seed=1), ic.IDRNN(seed=0, n_y=2), 0.5, 10)


def test_a_run_too_large_for_memory_is_refused_before_allocating():
    """Item 8: steps = 10**12 is a ValueError naming steps, at once (main: a 7 TiB
    allocation)."""
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="steps=1000000000000 needs at least"):
        ic.simulate(ic.plants.make("linear-oscillator"), ic.PID(), 0.5, steps=10**12)
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize("bad, error", [
    ({"steps": "10"}, TypeError), ({"steps": 2.5}, ValueError), ({"steps": True}, TypeError),
    ({"divergence": float("inf")}, ValueError), ({"divergence": -1.0}, ValueError),
    ({"record": "y_hat"}, TypeError), ({"state_check_every": 0}, ValueError)])
def test_bad_arguments_of_simulate_are_clear_errors(bad, error):
    """Item 8: bad arguments name themselves."""
    args = {"steps": 10} | bad
    steps = args.pop("steps")
    with pytest.raises(error, match=next(iter(bad))):
        ic.simulate(ic.plants.make("linear-oscillator"), ic.PID(), 0.5, steps, **args)


RUN = """
import sys, numpy as np, ideomotor_ctrl as ic
run = ic.simulate(ic.plants.make("rnn-oscillatory", seed=2), ic.IDRNN(seed=1, n_r=60),
                  ic.targets.sine(period=100), steps=700)
np.save(sys.argv[1], np.concatenate([run.y.ravel(), run.u.ravel()]))
"""


@pytest.mark.slow
def test_the_same_run_is_bit_identical_across_processes_executors_and_thread_settings(
        tmp_path):
    """Item 9: simulate pins one BLAS thread, so a run is the same bit for bit with
    OPENBLAS_NUM_THREADS=1 or 2, in this process or another, and in a compare run through
    the serial or the process executor."""
    import os

    from ideomotor_ctrl.compare import execute, loads

    outs = []
    for threads in ("1", "2"):
        path = tmp_path / f"run{threads}.npy"
        env = os.environ | {"OPENBLAS_NUM_THREADS": threads, "OMP_NUM_THREADS": threads}
        subprocess.run([sys.executable, "-c", RUN, path], env=env, check=True, timeout=300)
        outs.append(np.load(path))
    here = ic.simulate(ic.plants.make("rnn-oscillatory", seed=2), ic.IDRNN(seed=1, n_r=60),
                       ic.targets.sine(period=100), steps=700)
    outs.append(np.concatenate([here.y.ravel(), here.u.ravel()]))
    assert all(np.array_equal(outs[0], o) for o in outs[1:])

    tasks = loads('[scenario]\nname="t"\nsteps=300\nseeds=2\n[[plants]]\nname="rnn-oscillatory"'
                  '\n[[controllers]]\nname="idrnn"\nparams={n_r=60}\n').tasks()
    by = {ex: {r["key"]: r["arrays"] for r in execute(tasks, ex, jobs=2)}
          for ex in ("serial", "process")}
    for key, arrays in by["serial"].items():
        for name, values in arrays.items():
            assert np.array_equal(values, by["process"][key][name], equal_nan=True), name


def test_nepsac_refuses_a_non_finite_model_state_and_ends_a_run_of_failed_solves():
    """Item 4: NEPSAC(x0=[nan] * 5) ran 'finished' with every QP failed (main); now the state
    is refused, and a run whose solves keep failing ends as solver-failed with its count."""
    from ideomotor_ctrl.controllers.nmpc import NEPSAC

    plant = ic.plants.make("rnn-converging", seed=0)
    with pytest.raises(ValueError, match="x0=.*non-finite"):
        NEPSAC(model=plant, N2=10, x0=[np.nan] * plant.n_x)
    ctrl = NEPSAC(model=plant, N2=10, max_failures=5)
    ctrl._call = lambda *a: (None, None, None, False)  # every QP solve fails
    run = ic.simulate(plant, ctrl, ic.targets.sine(), steps=50)
    assert run.status == "solver-failed" and run.end_tick == 4
    assert ctrl.report()["failures"] == 5


def test_a_run_of_the_runner_that_overflows_ends_with_its_status_and_no_numpy_warning(tmp_path):
    # the paper's Algorithm 2 as printed loses P's definiteness on this draw (a NaN
    # denominator): the status says so, numpy's warnings are not printed beside it
    import csv
    import warnings

    from ideomotor_ctrl.compare import loads, run_scenario

    text = """
[scenario]
name = "overflow"
steps = 3000
seeds = [36]
reference = { kind = "sine", period = 100 }
[metrics]
last = 100
[[plants]]
name = "rnn-diverging"
[[controllers]]
name = "idrnn-paper-literal"
plant_arg = ""
params = { eta = 1.0 }
"""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run_scenario(loads(text), tmp_path / "out", executor="serial", jobs=1)
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)]
    with open(tmp_path / "out" / "runs.csv", encoding="utf-8") as f:
        (row,) = list(csv.DictReader(f))
    assert row["status"] == "controller-fault"

"""Objects of the wrong kind refused by name (probe42, entries 14 and 17): each test gives the
probe's input and checks that the message names the parameter, the value and what is allowed
(they were AttributeErrors or messages of numpy), and that a good input still works."""

import numpy as np
import pytest
from compare_helpers import tiny

import ideomotor_ctrl as ic
from ideomotor_ctrl.cli import main
from ideomotor_ctrl.controllers import MFAC, MRAC, PIDPair
from ideomotor_ctrl.registry import Registry
from ideomotor_ctrl.validation import check_vector

NOT_A_PLANT = r"plant='x' is not a plant of the package"


# --- plant wrappers and the regime of a draw ---------------------------------------------------

@pytest.mark.parametrize("make", [lambda p: ic.plants.InputDelay(p, 3),
                                  lambda p: ic.plants.StateOutput(p),
                                  lambda p: ic.plants.regime(p)],
                         ids=["InputDelay", "StateOutput", "regime"])
def test_plant_wrappers_and_regime_refuse_what_is_not_a_plant(make):
    with pytest.raises(TypeError, match=NOT_A_PLANT):
        make("x")


def test_regime_refuses_a_tail_its_run_cannot_hold():
    plant = ic.plants.make("rnn-converging", seed=2)
    with pytest.raises(ValueError, match=r"tail=500 is out of range: allowed integers in "
                                         r"\[1, 50\]"):
        ic.plants.regime(plant, steps=100)
    # a tail that fits: this draw's free run settles within 400 ticks, as within 3000
    assert ic.plants.regime(plant, steps=400, tail=100) == ic.plants.regime(plant)
    assert ic.plants.regime(plant) == "converging"


# --- initialise_from ---------------------------------------------------------------------------

def test_initialise_from_refuses_a_missing_plant_a_teacher_and_a_student_of_the_wrong_kind():
    idrnn = ic.IDRNN(seed=0, preset="paper-literal")
    with pytest.raises(TypeError, match=r"plant=None is not a plant of the package"):
        ic.procedures.initialise_from(ic.PID(kp=0.5), None, 0.5, idrnn, ticks=300)
    plant = ic.plants.make("rnn-converging", seed=0)
    with pytest.raises(TypeError, match=r"idrnn=PID\(.*\) is a PID, not an IDRNN"):
        ic.procedures.initialise_from(ic.PID(kp=0.5), plant, 0.5, ic.PID(kp=0.5), ticks=300)
    with pytest.raises(TypeError, match=r"teacher='pid-relay' has no step\(y, r\): the teacher"):
        ic.procedures.initialise_from("pid-relay", plant, 0.5, idrnn, ticks=300)


# --- registry ----------------------------------------------------------------------------------

def test_register_refuses_a_factory_that_cannot_be_called():
    with pytest.raises(TypeError, match=r"factory=5 must be a callable factory\(seed=\.\.\., "
                                        r"\*\*params\) that makes the plant"):
        ic.plants.register("mine", 5, "d")
    assert "mine" not in ic.plants.names()
    reg = Registry("widget")
    with pytest.raises(TypeError, match=r"name=5 must be a non-empty string"):
        reg.register(5, lambda seed=None: 1)
    with pytest.raises(TypeError, match=r"description=7 must be a string"):
        reg.register("w", lambda seed=None: 1, 7)
    reg.register("w", lambda seed=None, size=1: size, "a widget")
    assert reg.make("w", size=3) == 3


# --- targets -----------------------------------------------------------------------------------

def test_target_refuses_what_is_not_callable_and_constant_an_empty_value():
    with pytest.raises(TypeError, match=r"fn=5 is not callable: give a function of the ticks"):
        ic.targets.Target(5)
    with pytest.raises(TypeError, match=r"name=3 must be a string"):
        ic.targets.Target(np.sin, 3)
    with pytest.raises(ValueError, match=r"value=\[\] is empty: give one value per reference "
                                         "channel"):
        ic.targets.constant([])
    assert ic.targets.Target(lambda k: 2.0 * k)(np.arange(3))[:, 0].tolist() == [0.0, 2.0, 4.0]
    assert ic.targets.constant([0.5, 1.0])(np.arange(2)).tolist() == [[0.5, 1.0], [0.5, 1.0]]


# --- a controller's step given y or r of the wrong size ---------------------------------------

CONTROLLERS = {
    "IDRNN": (lambda: ic.IDRNN(seed=0, n_r=10), "n_y, one per plant output"),
    "DRA": (lambda: ic.DRA(seed=0, n_r=10, delay=2), "n_y, one per plant output"),
    "PID": (lambda: ic.PID(kp=0.5), "single-loop"),
    "MFAC": (lambda: MFAC(), "single-loop"),
    "MRAC": (lambda: MRAC(), "single-loop"),
}


@pytest.mark.parametrize("who", list(CONTROLLERS))
def test_step_names_y_or_r_of_the_wrong_size(who):
    make, meaning = CONTROLLERS[who]
    ctrl = make()
    with pytest.raises(ValueError, match=rf"{who} got y=array\(\[1\., 2\.\]\) of 2 entries: "
                                         rf"expected 1 \({meaning}\)"):
        ctrl.step(np.array([1.0, 2.0]), np.array([0.5]))
    with pytest.raises(ValueError, match=rf"{who} got r=\[0\.5, 1\.0\] of 2 entries: "
                                         r"expected 1"):
        ctrl.step(np.array([1.0]), [0.5, 1.0])
    with pytest.raises(ValueError, match=rf"{who} got y='a', which is not numbers: expected 1 "
                                         "real numbers"):
        ctrl.step("a", [0.5])
    # the good path: a scalar, a list and a float vector are the same measurement
    inputs = [(0.1, 0.5), ([0.1], [0.5]), (np.array([0.1]), np.array([0.5]))]
    steps = [make().step(y, r) for y, r in inputs]
    assert all(np.array_equal(steps[0], s) for s in steps[1:])


def test_two_loop_pid_pair_names_y_of_the_wrong_size():
    pair = PIDPair([ic.PID(kp=1.0), ic.PID(kp=2.0)], (0, 1))
    with pytest.raises(ValueError, match=r"PIDPair got y=\[1\.0\] of 1 entries: expected 2 "
                                         r"\(PIDPair is two-loop\)"):
        pair.step([1.0], [1.0, 2.0])
    # each loop is a P controller: u[i] = kp_i (r[i] - y[i])
    assert pair.step([0.0, 0.0], [1.0, 2.0]).tolist() == [1.0, 4.0]


def test_check_vector_returns_a_float_vector_of_the_size_itself():
    a = np.array([0.5, 1.5])
    assert check_vector(a, 2, "y") is a  # the per-tick path: no copy
    assert check_vector([[0.5, 1.5]], 2, "y").tolist() == [0.5, 1.5]
    with pytest.raises(ValueError, match=r"^y=\[0\.5\] of 1 entries: expected 2$"):
        check_vector([0.5], 2, "y")


# --- compare: an empty scheduler address, --check without a committed report ------------------

def test_compare_says_an_empty_scheduler_address_is_empty(tmp_path, capsys):
    path = tiny(tmp_path, steps=50, seeds=1, n_r=10)
    assert main(["compare", str(path), "--scheduler", "", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "scheduler='' is an empty address: give the address of a running Dask scheduler" in err
    assert "leave out --scheduler" in err and "serial" not in err
    assert not list(tmp_path.rglob("*.npz"))  # refused before any run
    with pytest.raises(ValueError, match=r"scheduler=5 is not an address \(a string\)"):
        list(ic.compare.execute([], "dask", scheduler=5))


def test_check_without_a_committed_report_names_the_folder(tmp_path, capsys):
    path = tiny(tmp_path, steps=50, seeds=1, n_r=10)
    folder = tmp_path / "tiny"
    assert main(["compare", str(path), "--check"]) == 1
    out = capsys.readouterr().out
    assert f"no committed report: {folder} does not exist" in out
    assert f"--out {folder}" in out and "stale" not in out
    folder.mkdir()
    assert main(["compare", str(path), "--check"]) == 1
    assert f"no committed report: {folder} has no keys.csv" in capsys.readouterr().out

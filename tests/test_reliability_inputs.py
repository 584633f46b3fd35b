"""Strict inputs and one-line errors (issue 30, items 5 and 8 of its "Why")."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.cli import main
from ideomotor_ctrl.compare import ScenarioError, loads

SCENARIO = """
[scenario]
name = "t"
steps = {steps}
seeds = 1
[metrics]
last = {last}
[[plants]]
name = "linear-oscillator"
[[controllers]]
name = "idrnn"
params = {{ n_r = 10 }}
record = {record}
"""


@pytest.mark.parametrize("make, match", [
    (lambda: ic.IDRNN(p_reset="False"), "p_reset"),
    (lambda: ic.IDRNN(symmetrize="False"), "symmetrize"),
    (lambda: ic.DRA(symmetrize="False"), "symmetrize"),
    (lambda: ic.DRA(readout_bias="yes"), "readout_bias"),
    (lambda: ic.DRA(learn=0), "learn"),
    (lambda: ic.PID(kp="1"), "kp"),
    (lambda: ic.PID(u_max="inf"), "u_max"),
    (lambda: ic.PID(direction=True), "direction"),
    (lambda: ic.IDRNN(controlled=[0.7]), "controlled"),
])
def test_strings_and_numbers_are_not_taken_as_booleans_or_indices(make, match):
    """Item 5: a string is no boolean, a float no index, a string no number: each is an
    error naming the parameter.  The DRA and PID cases fail on main (DRA(symmetrize='False')
    ran symmetrised, PID(kp='1') took the string); the IDRNN's config already checked them."""
    with pytest.raises((TypeError, ValueError), match=match):
        make()


def _error_line(capsys, argv) -> str:
    status = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1, err
    assert err[0].startswith("ideomotor-ctrl: error: ")
    return err[0]


def test_a_boolean_given_on_the_command_line_as_false_is_false(tmp_path, capsys):
    """Item 5: `-p symmetrize=False` runs with symmetrize False (main: the string 'False',
    run with symmetrize True)."""
    assert main(["run", "linear-oscillator", "idrnn", "--steps", "30", "-p", "n_r=10",
                 "-p", "symmetrize=False", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    from ideomotor_ctrl.compare.store import load_run

    (path,) = tmp_path.glob("*.npz")
    _, meta = load_run(path)
    assert meta["settings"]["params"]["symmetrize"] is False


@pytest.mark.parametrize("argv, match", [
    (["-p", "delya=20"], "'delay'"),
    (["-p", "controlled=[0.7]"], "controlled"),
    (["-p", "symmetrize='no'"], "symmetrize"),
    (["--steps", "1000000000000"], "steps=1000000000000"),
    (["--steps", "0"], "--steps=0 is out of range: allowed integers >= 1"),
    (["--seed", "-1"], "--seed=-1 is out of range: allowed integers >= 0"),
])
def test_foreseeable_errors_of_run_are_one_line(tmp_path, capsys, argv, match):
    """Item 8: each is one `ideomotor-ctrl: error:` line naming the culprit (main: tracebacks
    of 31 lines, or a 7 TiB allocation)."""
    line = _error_line(capsys, ["run", "linear-oscillator", "idrnn", "--steps", "30", *argv,
                                "--out", str(tmp_path)])
    assert match in line


def test_an_unknown_pid_parameter_lists_the_allowed_ones(tmp_path, capsys):
    """Item 8: `-p kpp=1` on the PID names kpp, suggests kp and lists the PID's parameters."""
    line = _error_line(capsys, ["run", "linear-oscillator", "pid", "--steps", "30", "-p",
                                "kpp=1", "--out", str(tmp_path)])
    assert "'kpp'" in line and "did you mean 'kp'" in line and "'anti_windup'" in line


def test_the_registry_lists_the_classes_parameters_for_a_factory_with_params():
    """Item 8: the registry's unknown-parameter error lists the IDRNN's parameters although
    its factory takes **params."""
    with pytest.raises(ValueError, match=r"did you mean 'delay'.*'delay'.*'warmup'"):
        ic.controllers.make("idrnn", delya=20)


@pytest.mark.parametrize("fields, match", [
    ({"last": 300}, r"metrics.last: last=300 .* longer than the 200-tick run"),
    ({"record": '["bogus"]'},
     r"record: \['bogus'\] is not a signal of idrnn \(on .*\): choose from"),
])
def test_scenario_keys_once_silently_accepted_are_errors(fields, match):
    """Item 8: metrics.last above steps and record = ["bogus"] (an all-NaN signal stored on
    main) are scenario errors naming the key."""
    text = SCENARIO.format(**({"steps": 200, "last": 50, "record": "[]"} | fields))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        with pytest.raises(ScenarioError, match=match):
            loads(text)


def test_known_signals_are_still_recorded():
    """The record check lets a real signal through, and it is stored."""
    text = SCENARIO.format(steps=60, last=20, record='["prediction"]')
    task = loads(text).tasks()[0]
    from ideomotor_ctrl.compare.runner import run_task

    arrays = run_task(task)["arrays"]
    assert arrays["signal.prediction"].shape[0] == 60
    assert np.isfinite(arrays["signal.prediction"]).all()


@pytest.mark.parametrize("make", [
    lambda: ic.simulate("first-order-lag", ic.IDRNN(seed=0), 0.0, 10),
    lambda: ic.IDRNN.for_plant("first-order-lag"),
    *[(lambda name=name: ic.controllers.make(name, plant="first-order-lag"))
      for name in ("dra", "mfac", "mrac", "pid-relay", "pid-optimised", "nepsac")],
])
def test_a_plant_name_where_a_plant_is_wanted_is_refused_by_name(make):
    with pytest.raises(TypeError, match=r"(plant|model)='first-order-lag' is not a plant of the "
                                        r"package .*plants\.make\(name\)"):
        make()


def test_a_run_of_no_tick_is_an_empty_finished_run():
    plant = ic.plants.make("first-order-lag")
    for reference in (ic.targets.sine(period=100), lambda k: 0.5, 0.5):
        run = ic.simulate(plant, ic.PID(kp=1.0), reference, 0)
        assert run.status == "finished"
        assert run.y.shape == (0, 1) and run.u.shape == (0, 1) and run.r.shape == (0, 1)


def test_a_reference_of_the_wrong_width_is_refused_before_the_run():
    plant = ic.plants.make("first-order-lag")
    with pytest.raises(ValueError, match=r"reference has 3 channel\(s\) but plant "
                                         r"'first-order-lag' has 1 output\(s\): give 1 to 1"):
        ic.simulate(plant, ic.IDRNN(seed=0), np.zeros((100, 3)), 100)
    with pytest.raises(ValueError, match=r"reference has 0 channel\(s\)"):
        ic.simulate(plant, ic.IDRNN(seed=0), lambda k: np.array([]), 100)
    tanks = ic.plants.make("quadruple-tank-min-phase")  # the IDRNN tracks both levels
    with pytest.raises(ValueError, match=r"reference has 1 channel\(s\) but IDRNN tracks 2 "
                                         r"output\(s\) of plant 'quadruple-tank-min-phase'"):
        ic.simulate(tanks, ic.IDRNN.for_plant(tanks, seed=0), ic.targets.sine(period=100), 10)


def test_recording_an_unknown_signal_or_running_no_controller_is_refused():
    plant = ic.plants.make("first-order-lag")
    with pytest.raises(ValueError, match=r"\['nonexistent'\] is not a signal of IDRNN: "
                                         r"choose from \['motor_target', 'perception', "
                                         r"'prediction'\]"):
        ic.simulate(plant, ic.IDRNN(seed=0, n_r=5), 0.5, 10, record=["nonexistent"])
    with pytest.raises(ValueError, match=r"give \('all',\) alone"):
        ic.simulate(plant, ic.IDRNN(seed=0, n_r=5), 0.5, 10, record=("all", "bogus"))
    with pytest.raises(TypeError, match=r"controller=None has no step\(y, r\)"):
        ic.simulate(plant, None, 0.5, 10)


def test_an_error_window_outside_the_run_is_refused_not_shrunk():
    run = ic.simulate(ic.plants.make("first-order-lag"), ic.PID(kp=1.0), 0.5, 200)
    for last in (5000, 0, -5):
        with pytest.raises(ValueError, match=f"last={last}"):
            run.mae(last=last)
    assert run.mae(last=200) == run.mae()
    assert run.metrics(last=5000)["mae_last"] == run.mae()  # the whole of a shorter run


def test_future_innovation_without_delay_is_refused_not_ignored():
    with pytest.raises(ValueError, match=r"future_innovation=0\.5 is read by Algorithm 3 only"):
        ic.IDRNN(future_innovation=0.5)
    assert ic.IDRNN(future_innovation=0.0, n_r=5).future_innovation == 0.0


def test_a_reference_of_the_wrong_width_for_a_loop_is_refused():
    from ideomotor_ctrl.iosys import reference_input
    loop = ic.closed_loop(ic.plants.make("first-order-lag"), ic.IDRNN(seed=0, n_r=5))
    with pytest.raises(ValueError, match=r"reference has 2 channels: the system's reference "
                                         r"inputs are \['r\[0\]'\]"):
        reference_input(loop, np.zeros((10, 2)), 10)
    assert reference_input(loop, np.zeros((10, 1)), 10)[1].shape == (1, 10)


def test_a_system_name_that_is_not_a_string_is_refused_by_name():
    with pytest.raises(TypeError, match=r"name=3 must be a string"):
        ic.IDRNN(seed=0, n_r=5).to_iosystem(name=3)
    with pytest.raises(TypeError, match=r"name=3 must be a string"):
        ic.plants.make("first-order-lag").to_iosystem(name=3)


@pytest.mark.parametrize("seed, error", [(-1, ValueError), (1.5, TypeError), ("x", TypeError),
                                          (True, TypeError)])
def test_a_bad_seed_is_refused_by_name(seed, error):
    for make in (lambda: ic.plants.make("rnn-oscillatory", seed=seed),
                 lambda: ic.IDRNN(seed=seed, n_r=5),
                 lambda: ic.controllers.make("dra", plant=ic.plants.make("first-order-lag"),
                                             seed=seed)):
        with pytest.raises(error, match=f"seed={seed!r}"):
            make()


def test_a_plant_parameter_called_name_reaches_the_plant():
    assert ic.plants.make("first-order-lag", name="my-lag").name == "my-lag"


@pytest.mark.parametrize("change, match", [
    ("learn_threshold = 0.05\nlearn_window = 5000",
     r"metrics.learn_window: 5000 ticks is longer than the 300-tick run"),
    ('[report]\ncolumns = ["runs", "median", "median:overshot"]',
     r"'median:overshot': 'overshot' is a metric no plant computes"),
])
def test_scenario_windows_and_columns_that_cannot_be_computed_are_refused(change, match):
    text = SCENARIO.format(steps=300, last=100, record="[]")
    if change.startswith("[report]"):
        text = text.replace("[[plants]]", change + "\n[[plants]]", 1)
    else:
        text = text.replace("[metrics]", "[metrics]\n" + change, 1)
    with pytest.raises(ScenarioError, match=match):
        loads(text)


def test_check_takes_the_path_of_a_scenario_file(capsys):
    assert main(["compare", "comparisons/tasks-setpoint.toml", "--check"]) == 0
    assert "tasks-setpoint.toml: fresh" in capsys.readouterr().out

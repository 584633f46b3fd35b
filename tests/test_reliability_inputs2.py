"""Bad input refused by name (probe42): each test gives the probe's input and checks the
message names the parameter and what is allowed, and that a good input still works."""

import re

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import iosys, metrics, rls, tuning
from ideomotor_ctrl.cli import main as cli_main

control = pytest.importorskip("control")


# --- discretize -------------------------------------------------------------------------------

def _pendulum():
    def rate(t, x, u, params):
        return [x[1], -params["g"] * np.sin(x[0]) + u[0]]

    return control.nlsys(rate, lambda t, x, u, params: x[:1], inputs=1, outputs=1, states=2,
                         params={"g": 9.81}, name="pendulum")


def test_discretize_keeps_the_params_and_passes_a_runs_params_on():
    d = ic.plants.discretize(_pendulum(), 0.05)
    assert d.params == {"g": 9.81}
    T, U = np.arange(20) * 0.05, np.zeros(20)
    # g = 0 and no input: the state is an equilibrium wherever it starts
    still = control.input_output_response(d, T, U, X0=[1.0, 0.0], params={"g": 0.0})
    assert np.array_equal(still.states[:, -1], [1.0, 0.0])
    moving = control.input_output_response(d, T, U, X0=[1.0, 0.0])
    assert moving.states[0, -1] < 0.9  # g = 9.81 pulls it down


def test_discretize_refuses_a_non_system_and_converts_a_transfer_function():
    with pytest.raises(TypeError, match=r"sys=.* \(function\) is not a python-control system: "
                                        r"give a continuous-time"):
        ic.plants.discretize(lambda x: x, 0.1)
    d = ic.plants.discretize(control.tf([1.0], [1.0, 1.0]), 0.1)
    exact = control.sample_system(control.ss(control.tf([1.0], [1.0, 1.0])), 0.1)
    x1 = d.dynamics(0, [1.0], [0.5])
    assert abs(x1[0] - (exact.A @ [1.0] + exact.B @ [0.5])[0]) < 1e-6
    with pytest.raises(TypeError, match=r"name=3 must be a string"):
        ic.plants.discretize(_pendulum(), 0.1, name=3)


# --- from_iosystem ----------------------------------------------------------------------------

def _three_inputs():
    return control.ss(np.eye(2) * 0.5, np.ones((2, 3)), np.ones((1, 2)), 0, dt=True)


def test_from_iosystem_limits_of_the_wrong_length_name_the_limit_and_the_inputs():
    with pytest.raises(ValueError, match=r"u_min has shape \(2,\): the plant has 3 inputs"):
        ic.plants.from_iosystem(_three_inputs(), u_min=[-1, -1], u_max=[1, 1])
    with pytest.raises(ValueError, match=r"u_max has shape \(4,\): the plant has 3 inputs"):
        ic.plants.from_iosystem(_three_inputs(), u_max=[1, 1, 1, 1])
    plant = ic.plants.from_iosystem(_three_inputs(), u_min=-1, u_max=[1, 2, 3])
    assert plant.u_min.tolist() == [-1.0] * 3 and plant.u_max.tolist() == [1.0, 2.0, 3.0]


def test_from_iosystem_refuses_a_name_that_is_not_a_string():
    with pytest.raises(TypeError, match=r"name=5 must be a string \(the plant's name\), not int"):
        ic.plants.from_iosystem(_three_inputs(), name=5)
    assert ic.plants.from_iosystem(_three_inputs(), name="three").name == "three"


# --- controller_iosystem / closed_loop / blocks -----------------------------------------------

@pytest.fixture(scope="module")
def small():
    return ic.IDRNN(seed=0, n_r=5)


@pytest.mark.parametrize("dt", [0, None, float("nan"), -1.0, float("inf"), "a", False])
def test_to_iosystem_takes_a_discrete_timebase_only(small, dt):
    with pytest.raises(ValueError, match=rf"dt={dt!r} is not a discrete timebase: allowed True "
                                         r"\(unspecified sampling time\) or a finite"):
        small.to_iosystem(dt=dt)


def test_to_iosystem_keeps_a_valid_timebase(small):
    assert small.to_iosystem(dt=0.5).dt == 0.5 and small.to_iosystem().dt is True


@pytest.mark.parametrize("kwargs, error, message", [
    ({"inputs": ["a", "a"]}, ValueError, r"inputs=\['a', 'a'\] of system 'idrnn' repeats a name"),
    ({"outputs": 5}, TypeError, r"outputs=5 of system 'idrnn' must be a list of signal names"),
    ({"inputs": [1, 2]}, TypeError, r"inputs=\[1, 2\] .* must be a list of signal names"),
    ({"params": 5}, TypeError, r"params=5 must be a dict .*, not int"),
    ({"params": [1, 2]}, TypeError, r"params=\[1, 2\] must be a dict .*, not list"),
    ({"scaling": 5}, TypeError, r"scaling=5 \(int\) is not a scaling: allowed None or an "
                                r"ideomotor_ctrl.plants.Scaling"),
    ({"exact": "no"}, TypeError, r"exact='no' is not a boolean"),
])
def test_to_iosystem_keywords_are_checked(small, kwargs, error, message):
    with pytest.raises(error, match=message):
        small.to_iosystem(**kwargs)


def test_to_iosystem_scaling_of_the_wrong_size_is_refused(small):
    scaling = ic.plants.Scaling(y_offset=[0.0, 0.0], y_scale=[1.0, 2.0], u_offset=[0.0],
                                u_scale=[1.0])
    with pytest.raises(ValueError, match=r"scaling.y_offset has 2 entries: the controller has "
                                         r"1 measurements"):
        small.to_iosystem(scaling=scaling)
    sys = small.to_iosystem(inputs=["m", "ref"], params={"a": 1.0}, exact=False,
                            scaling=ic.plants.make("heating-tank").scaling)
    assert sys.input_labels == ["m", "ref"] and sys.params == {"a": 1.0}


def _lag(dt):
    return ic.plants.from_iosystem(control.ss([[0.5]], [[1.0]], [[1.0]], 0, dt=dt))


def test_closed_loop_checks_a_controller_systems_timebase(small):
    with pytest.raises(ValueError, match=r"controller 'idrnn' has sampling time dt=0.2: the "
                                         r"plant's is dt=0.1"):
        ic.closed_loop(_lag(0.1), small.to_iosystem(dt=0.2))
    assert ic.closed_loop(_lag(0.1), small.to_iosystem(dt=0.1)).dt == 0.1


def test_closed_loop_refuses_a_non_finite_state_and_a_non_string_name():
    plant = ic.plants.make("first-order-lag")
    with pytest.raises(ValueError, match=r"x0 has non-finite entries"):
        ic.closed_loop(plant, ic.PID(kp=0.5), x0=[np.nan] * plant.n_x)
    with pytest.raises(TypeError, match=r"name=3 must be a string"):
        ic.closed_loop(plant, ic.PID(kp=0.5), name=3)


def test_closed_loop_accepts_a_feedthrough_sensor_as_its_docstring_says():
    # an identity static sensor (D = 1) is the loop without a sensor, bit for bit
    plant = ic.plants.make("first-order-lag")
    sensor = control.ss([[0.0]], [[0.0]], [[0.0]], [[1.0]], dt=True)
    with_sensor = ic.closed_loop(plant, ic.PID(kp=0.5), sensor=sensor)
    without = ic.closed_loop(plant, ic.PID(kp=0.5))
    T, R = iosys.reference_input(without, 0.5, 30)
    a = control.input_output_response(with_sensor, T, R, X0=with_sensor.x0)
    b = control.input_output_response(without, T, R, X0=without.x0)
    assert np.array_equal(a.outputs, b.outputs)
    assert "Blocks (sensor, actuator, disturbance) may have feedthrough" in ic.closed_loop.__doc__


@pytest.mark.parametrize("dt", [-1, 0, float("nan"), "a"])
def test_reference_input_takes_a_discrete_timebase_only(dt):
    loop = ic.closed_loop(ic.plants.make("first-order-lag"), ic.PID(kp=0.5))
    with pytest.raises(ValueError, match=r"dt=.* is not a discrete timebase"):
        iosys.reference_input(loop, 0.3, 3, dt=dt)
    assert iosys.reference_input(loop, 0.3, 3, dt=0.5)[0].tolist() == [0.0, 0.5, 1.0]


def test_saturation_and_step_signal_refuse_bad_values():
    with pytest.raises(ValueError, match=r"u_min has non-finite entries"):
        iosys.saturation([np.nan], [1.0])
    with pytest.raises(ValueError, match=r"dt=0 is not a discrete timebase"):
        iosys.saturation([0.0], [1.0], dt=0)
    with pytest.raises(ValueError, match=r"dt=0 is not a discrete timebase"):
        iosys.step_signal([1.0], 3, dt=0)
    with pytest.raises(ValueError, match=r"amplitude has non-finite entries"):
        iosys.step_signal([np.inf], 3)
    assert iosys.saturation([-np.inf], [1.0]).output(0, [], [5.0]).tolist() == [1.0]


# --- tuning -----------------------------------------------------------------------------------

@pytest.mark.parametrize("make, error, message", [
    (lambda: tuning.Uniform("a", "b"), ValueError, r"Uniform\('a', 'b'\): low='a' is not a real"),
    (lambda: tuning.Uniform(0, np.inf), ValueError, r"Uniform\(0, inf\): high=inf is not a "
                                                     r"finite real"),
    (lambda: tuning.Uniform(-1e308, 1e308), ValueError, r"high - low overflows"),
    (lambda: tuning.LogUniform(1e-3, np.inf), ValueError, r"LogUniform\(0.001, inf\)"),
    (lambda: tuning.Choice([]), ValueError, r"Choice\(\[\]\): give at least one value"),
    (lambda: tuning.Choice(5), TypeError, r"Choice\(5\): give the values as a list or tuple"),
    (lambda: tuning.Choice("abc"), TypeError, r"Choice\('abc'\): give the values as a list"),
])
def test_search_spaces_are_checked_at_construction(make, error, message):
    with pytest.raises(error, match=message):
        make()


def test_search_spaces_draw_inside_their_bounds():
    rng = np.random.default_rng(0)
    assert 1e-3 <= tuning.LogUniform(1e-3, 1e-1).draw(rng) <= 1e-1
    assert tuning.Choice(("x",)).draw(rng) == "x"


@pytest.mark.parametrize("kwargs, error, message", [
    ({"space": {"sigma": [0.9, 1.0]}}, TypeError, r"space\['sigma'\]=\[0.9, 1.0\] is not a "
                                                  r"search space: give Choice"),
    ({"space": {"sigma": 0.9}}, TypeError, r"space\['sigma'\]=0.9 is not a search space"),
    ({"space": [1, 2]}, TypeError, r"space=\[1, 2\] must be a dict"),
    ({"base": [1]}, TypeError, r"base=\[1\] must be a dict"),
    ({"seeds": [1.5]}, ValueError, r"seed=1.5 is not an integer"),
    ({"trials": -1}, ValueError, r"trials=-1 is out of range"),
    ({"reduction": 1}, ValueError, r"reduction=1 is out of range"),
])
def test_tune_arguments_are_checked_before_any_run(kwargs, error, message):
    with pytest.raises(error, match=message):
        tuning.tune([tuning.plant_for("rnn-converging", steps=10)], **kwargs)


@pytest.mark.parametrize("plants", [["rnn-converging"], [], "rnn-converging"])
def test_tune_wants_tuning_plants(plants):
    with pytest.raises(TypeError, match=r"plants=.* must be a non-empty list of TuningPlant"):
        tuning.tune(plants)


def test_plant_for_and_parse_seeds_refuse_nonsense():
    with pytest.raises(ValueError, match=r"steps=-1 is out of range"):
        tuning.plant_for("rnn-converging", steps=-1)
    with pytest.raises(ValueError, match=r"delay=nan is not an integer"):
        tuning.plant_for("rnn-converging", delay=float("nan"))
    with pytest.raises(ValueError, match=r"the range '3-1' is empty"):
        tuning.parse_seeds("3-1,5")
    assert tuning.parse_seeds("1-3,5") == [1, 2, 3, 5]


def test_check_params_names_a_bad_value_as_such():
    with pytest.raises(ValueError, match=r"refused: sigma='abc' must be a real number"):
        tuning.check_params({"sigma": "abc"})
    with pytest.raises(ValueError, match=r"unexpected keyword argument 'sigmaa'"):
        tuning.check_params({"sigmaa": 1.0})


@pytest.mark.parametrize("extra, message", [
    (["--space", "[1,2]"], r"--space='\[1,2\]' is not a JSON object"),
    (["--space", '{"sigma": []}'], r"--space: sigma=\[\] must be a non-empty list of values"),
    (["--space", '{"sigma": 5}'], r"--space: sigma=5 must be a non-empty list"),
    (["--space", '{"sigma": "abc"}'], r"--space: sigma=\"abc\" must be a non-empty list"),
    (["--space", "notjson"], r"--space='notjson' is not JSON \(Expecting value"),
    (["--base", "[1]"], r"--base='\[1\]' is not a JSON object"),
    (["--base", "null"], r"--base='null' is not a JSON object"),
    (["--rng", "-1"], r"--rng=-1 is out of range"),
    (["--steps", "0"], r"--steps=0 is out of range"),
    (["--trials", "-1"], r"--trials=-1 is out of range"),
])
def test_the_tune_command_names_the_option(tmp_path, capsys, extra, message):
    argv = ["tune", "rnn-converging", "--store", str(tmp_path), "--seeds", "1000", *extra]
    assert cli_main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert re.search(message, err), err


# --- metrics ----------------------------------------------------------------------------------

_Y, _R = np.linspace(0.0, 1.0, 201), np.ones(201)


@pytest.mark.parametrize("call, message", [
    (lambda: metrics.sliding_l1(_Y, _R, window=-3), r"window=-3 is out of range"),
    (lambda: metrics.sliding_l1(_Y, _R, window=0), r"window=0 is out of range"),
    (lambda: metrics.worst_window(_Y, _R, window=-1), r"window=-1 is out of range"),
    (lambda: metrics.worst_window(_Y, _R, start=-5), r"start=-5 is out of range"),
    (lambda: metrics.time_to_converge(_Y, _R, tol=0.1, window=0), r"window=0 is out of range"),
    (lambda: metrics.time_to_converge(_Y, _R, tol=np.nan), r"tol=nan is not a finite real"),
    (lambda: metrics.iae(_Y, _R, dt=-1), r"dt=-1 is out of range"),
    (lambda: metrics.ise(_Y, _R, dt=np.nan), r"dt=nan is not a finite real"),
    (lambda: metrics.iae_after(_Y, _R, start=-1), r"start=-1 is out of range"),
    (lambda: metrics.time_to_learn(_Y, _R, threshold=np.nan), r"threshold=nan is not"),
    (lambda: metrics.settling_time(_Y, _R, band=-1), r"band=-1 is out of range"),
    (lambda: metrics.overshoot(_Y, _R, start=-1), r"start=-1 is out of range"),
    (lambda: metrics.band_share(_Y, 1, -1), r"low=1 and high=-1: need low <= high"),
    (lambda: metrics.band_distance(_Y, 1, -1), r"low=1 and high=-1: need low <= high"),
    (lambda: metrics.band_share(_Y, np.nan, 1), r"low=nan is not a real"),
    (lambda: metrics.time_to_band(_Y, 0, 1, dt=0), r"dt=0 is out of range"),
    (lambda: metrics.running_away(_Y, _R, windows=0), r"windows=0 is out of range"),
    (lambda: metrics.running_away(_Y, _R, window=0), r"window=0 is out of range"),
    (lambda: metrics.count_bursts([0.1], [0.2], threshold=np.nan), r"threshold=nan is not"),
    (lambda: metrics.control_effort([]), r"u has no ticks"),
    (lambda: metrics.reference_amplitude([]), r"r has no ticks"),
    (lambda: metrics.recovery_time(_Y, _R, at=3, threshold=-1.0), r"threshold=-1.0 is out"),
    (lambda: metrics.limit_share(_Y, np.nan, 1.0), r"u_min=nan is not a finite real"),
])
def test_metrics_refuse_bad_windows_and_bounds(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_metrics_still_give_their_closed_forms():
    # the error falls linearly from 1 to 0: its mean over the first 2 ticks is (1 + 0.995) / 2
    assert metrics.sliding_l1(_Y, _R, window=2)[0] == pytest.approx(0.9975)
    assert metrics.iae(_Y, _R, dt=0.5) == pytest.approx(0.5 * 100.5)
    assert metrics.band_share([0.0, 1.0, 1.5, 3.0], 1.0, np.inf) == 0.75
    with pytest.raises(TypeError, match=r"status=1 must be a run's status"):
        metrics.failed(_Y, _R, status=1)


def test_a_runs_worst_window_names_the_window_and_start():
    run = ic.simulate(ic.plants.make("linear-oscillator"), ic.PID(kp=0.5), 0.5, 50)
    with pytest.raises(ValueError, match=r"window=0 is out of range"):
        run.worst_window(window=0)
    with pytest.raises(ValueError, match=r"start=-5 is out of range"):
        run.worst_window(window=10, start=-5)


# --- rls --------------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, message", [
    ({"mu": 1e-6, "lam": 2.0}, r"lam=2.0 is out of range: allowed \(0.0, 1.0\]"),
    ({"mu": 1e-6, "lam": 0.0}, r"lam=0.0 is out of range"),
    ({"mu": -1.0, "lam": 0.9}, r"mu=-1.0 is out of range"),
    ({"mu": np.nan, "lam": 0.9}, r"mu=nan is not a finite real"),
    ({"mu": 0.0, "lam": 0.9, "regularizer": "zzz"}, r"regularizer='zzz' is not allowed"),
])
def test_rls_step_and_gain_refuse_parameters_outside_their_ranges(kwargs, message):
    P, W = np.eye(3), np.zeros((1, 3))
    with pytest.raises(ValueError, match=message):
        rls.rls_step(P, W, np.ones(1), np.ones(3), **kwargs)
    assert np.array_equal(P, np.eye(3)) and not W.any()  # nothing written
    with pytest.raises(ValueError, match=message):
        rls.gain(P, np.ones(3), kwargs["mu"], kwargs["lam"], kwargs.get("regularizer", "safe"))


def test_lms_step_refuses_a_nan_rate_and_infinity_norm_a_vector():
    W = np.zeros((1, 2))
    with pytest.raises(ValueError, match=r"rate=nan is not a finite real"):
        rls.lms_step(W, np.array([1.0]), np.array([1.0, 0.0]), float("nan"))
    assert not W.any()
    with pytest.raises(ValueError, match=r"P has shape \(3,\): infinity_norm takes a matrix"):
        rls.infinity_norm(np.ones(3))
    assert rls.infinity_norm(np.array([[1.0, -2.0], [0.5, 0.5]])) == 3.0


# --- benchmarks/run_all.py --------------------------------------------------------------------

def _run_all():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "benchmarks" / "run_all.py"
    spec = importlib.util.spec_from_file_location("run_all_probe", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_run_all_quick_does_not_overwrite_the_committed_page(capsys):
    run_all = _run_all()
    before = run_all.PAGE.read_text()
    for argv in (["--quick"], ["--only", "iosys_section"],
                 ["--quick", "--out", str(run_all.PAGE)]):
        with pytest.raises(SystemExit) as exc:
            run_all.main(argv)
        assert exc.value.code == 2
        assert "give --out PATH other than the committed" in capsys.readouterr().err
    assert run_all.PAGE.read_text() == before


def test_run_all_refuses_an_unknown_section_listing_the_valid_ones(capsys):
    with pytest.raises(SystemExit):
        _run_all().main(["--quick", "--only", "nosuch", "--out", "unused.rst"])
    err = capsys.readouterr().err
    assert "invalid choice: 'nosuch'" in err and "'iosys_section'" in err


def test_run_all_quick_page_says_its_command_in_one_literal(tmp_path):
    out = tmp_path / "b.rst"
    assert _run_all().main(["--quick", "--only", "iosys_section", "--out", str(out)]) == 0
    assert "Regenerate with ``python benchmarks/run_all.py --quick``." in out.read_text()


# --- studies' command lines -------------------------------------------------------------------

def test_run_toml_reports_bad_input_in_one_line(tmp_path, capsys):
    from studies import run_toml

    toml = tmp_path / "tiny.toml"
    toml.write_text('[scenario]\nname = "tiny"\nsteps = 20\nseeds = 2\n'
                    'reference = { kind = "constant", value = 0.5 }\n'
                    '[[plants]]\nname = "first-order-lag"\n'
                    '[[controllers]]\nname = "pid-relay"\n')
    for argv, message in (([str(tmp_path / "none.toml")], "No such file"),
                          ([str(toml), "--jobs", "0"], "--jobs=0 must be >= 1"),
                          ([str(toml)], "runs seeds [0, 1] below 1000: a study runs TUNING")):
        with pytest.raises(SystemExit) as exc:
            run_toml.main(argv)
        err = capsys.readouterr().err
        assert exc.value.code == 2 and err.count("\n") == 1 and message in err, err
    assert not toml.with_suffix(".md").exists()


def test_run_toml_help_is_whole(capsys):
    from studies import run_toml

    with pytest.raises(SystemExit):
        run_toml.main(["--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "through the package's one runner" in out and "TUNING_SEEDS" in out


@pytest.mark.parametrize("module", ["studies.roundoff", "studies.oracles"])
def test_library_modules_of_the_studies_print_help(module):
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    done = subprocess.run([sys.executable, "-m", module, "--help"], cwd=root, text=True,
                          capture_output=True, env={"PYTHONPATH": str(root), "PATH": ""},
                          timeout=60)
    assert done.returncode == 0 and f"usage: python -m {module}" in done.stdout
    assert "it runs nothing by itself" in done.stdout


def test_a_plants_system_takes_a_discrete_timebase_only():
    plant = ic.plants.make("first-order-lag")
    with pytest.raises(ValueError, match=r"dt=0 is not a discrete timebase"):
        plant.to_iosystem(dt=0)
    assert plant.to_iosystem(dt=0.5).dt == 0.5 and plant.to_iosystem().dt == plant.dt

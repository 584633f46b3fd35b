"""Issue 3: the IDRNN's diagnostics and remedies, and the quality experiment's bookkeeping."""

import math
import re
from dataclasses import replace

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import metrics
from ideomotor_ctrl.controllers.idrnn import IDRNN
from ideomotor_ctrl.experiments import oracles, quality
from ideomotor_ctrl.experiments.paper_random import CASES, burst_window, summarise


def drive(c, ticks, seed=0):
    rng = np.random.default_rng(seed)
    return [c.step(rng.normal(size=c.n_y), rng.normal(size=c.controlled.size))
            for _ in range(ticks)]


def test_diagnostics_record_motor_gain_and_conditioning():
    plant = ic.plants.make("rnn-converging", seed=1)
    c = IDRNN(seed=0, warmup=20, diagnostics=7)
    run = ic.simulate(plant, c, 0.5, steps=50, record=("motor_gain", "p_a_cond", "p_a_trace",
                                                       "p_a_diag_ratio", "action_raw",
                                                       "action_range", "reservoir"))
    np.testing.assert_allclose(run.signals["motor_gain"][-1], c.motor_gain().ravel())
    # the exact condition number is refreshed at ticks 0, 7, ..., 49 and held in between
    assert run.signals["p_a_cond"][-1, 0] == pytest.approx(np.linalg.cond(c.state.P_a))
    assert run.signals["p_a_cond"][47, 0] == run.signals["p_a_cond"][43, 0]
    assert run.signals["p_a_trace"][-1, 0] == pytest.approx(np.trace(c.state.P_a))
    assert run.signals["p_a_diag_ratio"][-1, 0] >= 1.0
    np.testing.assert_array_equal(run.signals["reservoir"][-1], c.state.v_r)
    np.testing.assert_array_equal(run.signals["action_range"][-1], np.concatenate(c.action_range))
    assert np.all(np.abs(run.signals["action_raw"][-1]) > 0.0)  # W_ar v_r, learned from tick 20
    assert "motor_gain" not in IDRNN(seed=0).signals()  # off by default


def test_horizon_is_algorithm_3_with_that_delay():
    a = IDRNN(seed=3, horizon=4, warmup=10)
    b = IDRNN(seed=3, delay=4, warmup=10)
    assert a.lookahead == 4 and a.preview == 4 and a.delay == 0
    np.testing.assert_array_equal(drive(a, 40), drive(b, 40))
    assert IDRNN(seed=3, delay=6, horizon=4).lookahead == 6


def test_regularize_every_applies_k_mu_on_every_kth_tick():
    """K = 1 is the plain step; with K = 3, ticks 1 and 2 are the plain rank-one update."""
    a = IDRNN(seed=1, warmup=0, mu_a=1e-3, mu_p=1e-3, regularize_every=3)
    b = IDRNN(seed=1, warmup=0, mu_a=3e-3, mu_p=3e-3, regularize_every=1)
    c = IDRNN(seed=1, warmup=0, mu_a=0.0, mu_p=0.0, regularize_every=1)
    ua, ub = drive(a, 1), drive(b, 1)  # tick 0: 3 mu
    np.testing.assert_allclose(ua, ub, rtol=1e-12)
    np.testing.assert_allclose(a.state.P_p, b.state.P_p, rtol=1e-12)
    c.set_state(a.get_state())
    np.testing.assert_array_equal(drive(a, 2, seed=5), drive(c, 2, seed=5))  # ticks 1, 2
    np.testing.assert_array_equal(a.state.P_a, c.state.P_a)


def test_exploration_decays_and_output_stays_the_pure_action():
    c = IDRNN(seed=2, warmup=5, explore_amplitude=0.5, explore_ticks=20, motor_gate=1e-3,
              horizon=2)
    assert c._explore.shape == (20, 1) and np.all(np.abs(c._explore[-1]) < 0.5 * 0.1)
    rng = np.random.default_rng(0)
    for _ in range(40):
        y, r = rng.normal(size=1), rng.normal(size=1)
        before = c.get_state()
        u = c.output(y, r)
        np.testing.assert_array_equal(c.get_state(), before)
        np.testing.assert_allclose(c.step(y, r), u, rtol=1e-10, atol=1e-12)
    # off: no draw, so the other draws (babbling) do not change
    np.testing.assert_array_equal(IDRNN(seed=2, warmup=5)._babble,
                                  IDRNN(seed=2, warmup=5, explore_ticks=20)._babble)


def test_motor_gate_keeps_motor_learning_off_below_the_gain():
    c = IDRNN(seed=0, warmup=0, motor_gate=1e9)
    drive(c, 20)
    assert not c.state.W_ar.any()
    for name, bad in [("motor_gate", -1.0), ("explore_ticks", -1), ("regularize_every", 0),
                      ("horizon", -2), ("diagnostics", -1)]:
        with pytest.raises(ValueError, match=name):
            IDRNN(**{name: bad})


def test_bar_status():
    s = {"median": 4e-4, "below_0.01": 0.95, "below_0.05": 1.0, "diverged": 0.0}
    assert quality.bar_status("rnn-converging", s)[1]
    assert not quality.bar_status("rnn-converging", s | {"median": 1e-3})[1]
    assert not quality.bar_status("rnn-converging", s | {"diverged": 0.01})[1]
    assert not quality.bar_status("rnn-delayed", s | {"below_0.05": 0.6})[1]
    assert set(quality.BARS) == {c.plant for c in CASES}


def test_collect_reuses_runs_already_written(tmp_path, monkeypatch):
    calls = []
    real = quality.evaluate

    def counting(cases, specs, seeds, jobs):
        calls.append((specs[0].label, list(seeds)))
        return real(cases, specs, seeds, 1)

    monkeypatch.setattr(quality, "evaluate", counting)
    case = replace(CASES[0], steps=60)
    plan = [("default", [0, 1]), ("no warm-up", [0])]
    rows = quality.collect(tmp_path, plan, [case], jobs=1)
    assert len(rows) == 3 and len(calls) == 2
    rows2 = quality.collect(tmp_path, plan + [("default", [2])], [case], jobs=1)
    assert calls[-1] == ("default", [2]) and len(rows2) == 4
    again = [r for r in rows2 if r["controller"] == "default" and r["seed"] == 0][0]
    assert again["mae_last100"] == pytest.approx(rows[0]["mae_last100"])


def test_collect_reuses_a_run_under_another_label_with_the_same_parameters(tmp_path,
                                                                            monkeypatch):
    calls = []
    real = quality.evaluate

    def counting(cases, specs, seeds, jobs):
        calls.append((specs[0].label, cases[0].plant, list(seeds)))
        return real(cases, specs, seeds, 1)

    monkeypatch.setattr(quality, "evaluate", counting)
    instantaneous = replace(CASES[0], steps=60)
    delayed = replace(next(c for c in CASES if c.plant == "linear-oscillator"), steps=60)
    # tau 0.15 is Algorithm 2's own value, not Algorithm 3's
    plan = [("default", [0]), ("+ tau 0.15", [0])]
    rows = quality.collect(tmp_path, plan, [instantaneous, delayed], jobs=1)
    assert calls == [("default", "rnn-converging", [0]), ("default", "linear-oscillator", [0]),
                     ("+ tau 0.15", "linear-oscillator", [0])]
    same = {r["controller"]: r for r in rows if r["plant"] == "rnn-converging"}
    assert same["+ tau 0.15"]["mae_last100"] == same["default"]["mae_last100"]
    assert same["+ tau 0.15"]["settings"] == same["default"]["settings"]
    other = {r["controller"]: r["settings"] for r in rows if r["plant"] == "linear-oscillator"}
    assert other["+ tau 0.15"] != other["default"]
    text = (tmp_path / "runs.csv").read_text()
    assert text.count("\n") == 5  # a header and one row per label, plant and seed


def test_a_fault_in_the_motor_gain_is_a_controller_fault():
    c = IDRNN(seed=0, warmup=0, regularizer="exact", mu_a=1.0, regularize_every=1,
              p_reset=False)
    drive(c, 3)
    c.state.P_a[...] = -np.eye(c.n_r)  # I + mu P singular: LAPACK posv fails in the gain
    with pytest.raises(ic.controllers.ControllerFault, match="tick 3"):
        c.step(np.zeros(1), np.zeros(1))


def test_diagnose_reports_the_draw_and_the_run(tmp_path):
    case = replace(CASES[0], steps=600)
    d = quality.diagnose((case, 1000))
    plant = ic.plants.make(case.plant, seed=ic.seeding.seed_streams(1000)[0])
    assert d["cb"] == pytest.approx(abs(float((plant.C @ plant.B)[0, 0])))
    assert d["regime"] in ("converging", "oscillatory", "diverging")
    assert 0.0 <= d["at_limit"] <= 1.0 and d["u_max"] <= 10.0 and d["m_min"] >= 0.0
    text = quality._write_diagnosis(tmp_path / "d.md", [d], "cmd").read_text()
    assert "| rnn-converging | 1000 |" in text


def test_the_default_turns_a_lost_definiteness_into_a_reset():
    c = IDRNN(seed=0, warmup=0, regularize_every=1)
    drive(c, 3)
    c.state.P_a[...] = -1e6 * np.eye(c.n_r)  # y'Py < -lambda: the denominator is negative
    c.state.P_p[...] = -1e6 * np.eye(c.n_r)
    W_ar = c.state.W_ar.copy()
    u = c.output(np.zeros(1), np.zeros(1))
    np.testing.assert_allclose(c.step(np.zeros(1), np.zeros(1)), u)
    assert c.p_resets == 2
    np.testing.assert_array_equal(c.state.W_ar, W_ar)
    np.testing.assert_array_equal(c.state.P_a, c.eta * np.eye(c.n_r))
    off = IDRNN(seed=0, warmup=0, regularize_every=1, p_reset=False)
    drive(off, 3)
    off.state.P_p[...] = -1e6 * np.eye(off.n_r)
    with pytest.raises(ic.controllers.ControllerFault):
        off.step(np.zeros(1), np.zeros(1))


def test_oracle_inverse_tracks_a_draw_exactly_unless_the_limit_binds():
    plant = ic.plants.make("rnn-converging", seed=3)
    _, _, free = oracles.oracle_inverse(plant, 300, u_limit=1e6)
    assert free < 1e-9
    _, u, tight = oracles.oracle_inverse(plant, 300, u_limit=1e-3)
    assert tight > 0.1 and np.abs(u).max() <= 1e-3


def test_predictability_separates_a_deterministic_signal_from_noise():
    rng = np.random.default_rng(0)
    u = rng.normal(size=2000)
    linear, nonlinear = np.zeros(2000), np.zeros(2000)
    for k in range(1, 2000):  # functions of y[k-1], u[k-1]: predictable
        linear[k] = 0.8 * linear[k - 1] + 0.5 * u[k - 1]
        nonlinear[k] = 0.8 * nonlinear[k - 1] + np.tanh(u[k - 1])
    noise = oracles.predictability(rng.normal(size=2000), u)  # white noise: not
    assert oracles.predictability(linear, u) < 1e-6
    assert noise > 0.5 and oracles.predictability(nonlinear, u) < 0.2 * noise


def test_quick_experiment_writes_every_table(tmp_path):
    written = quality.run(tmp_path, seeds=1, jobs=1, quick=True)
    names = {p.name for p in written}
    assert names == {"runs.csv", "bars.md", "ablation.md", "selection.md", "diagnosis.md",
                     "attempts.md"}
    attempts = (tmp_path / "quality-quick" / "attempts.md").read_text()
    for label, _, _, plant in quality.ATTEMPTS:
        assert f"| {label.removeprefix('tried: ')} |" in attempts and f"## {plant}" in attempts
    assert "| - |" not in attempts  # every row ran
    selection = (tmp_path / "quality-quick" / "selection.md").read_text()
    for label, *_ in quality.SELECTION + quality.ROBUSTNESS:
        assert f"| {label} |" in selection
    assert "## Robustness" in selection
    more = selection.split("## The delayed rows closest to the default, on more tuning seeds")[1]
    for label in quality.MORE_SEEDS_ROWS:  # each with its pairs against the default
        assert re.search(rf"\| {re.escape(label.removeprefix('tried: '))} \|.* \d+ / \d+ \|", more)
    assert "| + tau by algorithm (Algorithm 3's default) |" in more
    diagnosis = (tmp_path / "quality-quick" / "diagnosis.md").read_text()
    assert "Failures by predictability" in diagnosis and "tiny one-step gain" in diagnosis
    assert "## The delayed IDRNN on rnn-delayed" in diagnosis and "hindsight + lags" in diagnosis
    assert "| dead-time growth |" in diagnosis and "by dead-time growth" in diagnosis
    assert "how well its actions alone model the output" in diagnosis
    share = diagnosis.split("## The draws of the random regimes by off-target share")[1]
    assert share.index("| rnn-converging | 0-0 |") < share.index("| rnn-oscillatory | 1000-1000 |")
    bars = (tmp_path / "quality-quick" / "bars.md").read_text()
    assert "What else was tried" in bars and "`oracles.dead_time_growth` above 1" in bars
    assert "`oracles.off_target_share` above 0.1" in bars
    assert re.search(r"A setting of the plant, not adopted \(tried: delay 51: delay=51 with "
                     r"Algorithm 3, .*\n\n"
                     r".*\n.*\n\| rnn-delayed \| 1 \| .* \| \d+ / \d+ \| (yes|NO) \|", bars)
    assert "the default given the plant's full state" in share  # tuning seed 1000 is above
    main, _, roundoff = bars.partition("## Round-off")
    assert "| burst |" in main and len(re.findall(r"\| \d+ of \d+ \|", main)) == 5
    if quality.other_kernel():  # OpenBLAS: every default test run again with another kernel
        assert all(f"| {c.plant} | " in roundoff for c in CASES), roundoff
        assert "by kernel: " + quality.blas_kernel() in roundoff
    else:
        assert "Round-off: not measured" in main


def test_the_bound_says_what_the_bar_lacks_only_where_the_bar_is_missed():
    split = {"under": 76, "under_tracked": 76, "bound": 0.88}
    assert "what the bar lacks" in quality._bound_text(split, 0.9)
    met = quality._bound_text(split | {"bound": 0.93}, 0.9)
    assert "0.93 of the test draws" in met and "lacks" not in met
    assert "would be" in quality._bound_text(split | {"under_tracked": 70}, 0.9)


def test_a_burst_is_counted_among_the_runs_that_end_below_the_bar_only():
    plant = "linear-oscillator"  # threshold 0.05
    rows = [{"controller": "default", "plant": plant, "seed": s, "mae_last100": e,
             "worst_window": w, "status": "finished", "ran_away": False}
            for s, (e, w) in enumerate([(0.01, 0.4), (0.01, 0.6), (0.01, float("inf")),
                                        (0.2, 9.0)])]  # the last run ends above: not counted
    assert quality._burst_count(rows, plant) == (2, 3)
    assert quality._summary(rows, plant)["burst"] == 0.5
    windows = {c.plant: burst_window(c) for c in CASES}
    assert windows == {"rnn-converging": (1000, 100), "rnn-oscillatory": (1000, 100),
                       "rnn-diverging": (1000, 100), "linear-oscillator": (1000, 100),
                       "rnn-delayed": (4000, 100)}
    assert burst_window(replace(CASES[0], steps=600)) == (200, 100)  # the quick run's
    assert burst_window(replace(CASES[0], steps=60)) == (20, 40)  # a run shorter than a window


def test_table_labels_cannot_break_a_markdown_row():
    for label, _, what, *_ in quality.VARIANTS + quality.SELECTION + quality.ATTEMPTS:
        assert "|" not in label + what, label


def test_small_gain_seeds_are_tuning_side_draws_with_a_tiny_one_step_gain():
    seeds = quality.small_gain_seeds(seeds=range(1000, 1400))
    assert seeds and min(seeds) >= 1000  # never a test seed
    plants = [ic.plants.make("rnn-diverging", seed=ic.seeding.seed_streams(s)[0]) for s in seeds]
    assert all(abs(float((p.C @ p.B)[0, 0])) < quality.SMALL_GAIN for p in plants)


def test_a_runaway_output_counts_as_diverged_in_the_tables():
    rows = [{"status": "finished", "mae_last100": e, "ran_away": e > 100} for e in (1e-3, 20.0,
                                                                                  1048.0)]
    rows.append({"status": "controller-fault", "mae_last100": float("inf"), "ran_away": False})
    s = summarise(rows)
    assert s["diverged"] == 0.5 and s["below_0.01"] == 0.25
    assert summarise(rows[:2])["diverged"] == 0.0  # a bounded failure is not a divergence


def test_running_away_tells_a_runaway_from_a_burst_and_a_limit_cycle():
    k = np.arange(3000.0)
    r = np.sin(2 * np.pi * k / 100)
    assert metrics.running_away(0.4 * k, r)  # linear growth, as rnn-diverging seed 44
    burst = np.where((k > 2250) & (k < 2800), 250.0 * np.sin(np.pi * (k - 2250) / 550), r)
    assert not metrics.running_away(burst, r)  # peaked and recovering
    assert not metrics.running_away(100.0 * r, r)  # bounded, however large
    assert not metrics.running_away(0.4 * k[:900], r[:900])  # too short to tell


def test_oracle_inverse_sees_through_an_input_delay():
    plant = ic.plants.make("rnn-delayed", seed=3)
    _, _, one_step = oracles.oracle_inverse(plant, 300, u_limit=1e6)  # u reaches y 51 ticks on
    _, u, through = oracles.oracle_inverse(plant, 300, u_limit=1e6, ahead=plant.delay + 1)
    assert through < 1e-9 < one_step and np.abs(u).max() < 10.0


def test_dead_time_growth_of_a_linear_plant_is_the_norm_of_its_matrix_over_the_dead_time():
    inner = ic.plants.make("linear-oscillator")
    A = np.eye(2) + 0.1 * np.array([[-0.05, -1.0], [1.0, -0.05]])  # PLANTS.md, section 2
    delayed = ic.plants.InputDelay(inner, 4)  # an action reaches y 5 ticks on
    growth = oracles.dead_time_growth(delayed, steps=300, tail=50)
    assert growth == pytest.approx(np.linalg.norm(np.linalg.matrix_power(A, 5), 2), rel=1e-6)
    assert oracles.dead_time_growth(inner, steps=300, tail=50) == pytest.approx(
        np.linalg.norm(A, 2), rel=1e-6)  # no dead time: one tick


def test_dead_time_growth_tells_a_shrinking_draw_from_a_growing_one():
    shrinking = ic.plants.make("rnn-delayed", seed=1)
    growing = ic.plants.make("rnn-delayed", seed=4)
    assert oracles.dead_time_growth(shrinking, steps=400, tail=100) < 0.5
    assert oracles.dead_time_growth(growing, steps=400, tail=100) > 1.0


def _with_hidden_rotation(amplitude: float, period: float = 37.0):
    """y[k+1] = u[k] + z1[k], z a rotation of ``period`` ticks the action cannot touch: the
    exact inverse u[k] = r[k+1] - z1[k] must cancel it."""
    import control

    c, s = np.cos(2 * np.pi / period), np.sin(2 * np.pi / period)
    A = [[0.0, 1.0, 0.0], [0.0, c, -s], [0.0, s, c]]
    sys = control.ss(A, [[1.0], [0.0], [0.0]], [[1.0, 0.0, 0.0]], 0, dt=True)
    return ic.plants.from_iosystem(sys, x0=[0.0, amplitude, 0.0])


def test_off_target_share_is_the_power_of_the_motion_the_action_must_cancel():
    # the action: the target's sine (power 1/2) and the rotation (amplitude^2 / 2)
    assert oracles.off_target_share(_with_hidden_rotation(0.0)) < 1e-12
    for a in (0.5, 1.0, 2.0):
        assert oracles.off_target_share(_with_hidden_rotation(a)) == pytest.approx(
            a**2 / (1 + a**2), abs=0.01)


def test_off_target_share_tells_the_draws_apart_and_is_inf_where_the_inverse_fails():
    assert oracles.off_target_share(ic.plants.make("rnn-oscillatory", seed=1)) < 1e-3
    assert oracles.off_target_share(ic.plants.make("rnn-oscillatory", seed=4)) > 0.5
    # the linear oscillator's one-step inverse runs away (the paper uses the delayed IDRNN)
    assert oracles.off_target_share(ic.plants.make("linear-oscillator")) == np.inf
    with pytest.raises(ValueError, match="tail=400"):
        oracles.off_target_share(ic.plants.make("rnn-oscillatory"), steps=300, tail=400)


def test_predictability_ahead_needs_the_lags_that_reach_it():
    rng = np.random.default_rng(0)
    u = rng.normal(size=1500)
    y = np.r_[np.zeros(10), u[:-10]]  # y[k] = u[k - 10]: known 10 ticks ahead from u's lags
    assert oracles.predictability(y, u, ahead=5, u_lags=12, features=20) < 1e-6
    assert oracles.predictability(y, u, ahead=15, u_lags=12, features=20) > 0.5


def test_hindsight_fit_of_the_delayed_run_reads_the_reservoir_delay_ticks_before():
    """y[k + d] is a linear function of v_r[k] here, so the fit is exact; shifted, it is not."""
    rng = np.random.default_rng(0)
    d, n = 5, 400
    reservoir, u = rng.normal(size=(n, 3)), rng.normal(size=n)
    y = np.zeros(n)
    y[d:] = reservoir[:-d] @ [1.0, -2.0, 0.5]
    fit = quality._hindsight(reservoir, u, y, d, tail=300)
    assert fit["hindsight"] < 1e-6 and fit["hindsight_lags"] < 1e-6
    assert quality._hindsight(reservoir, u, np.roll(y, 1), d, tail=300)["hindsight"] > 0.1


def test_action_model_fit_is_the_best_read_out_of_the_run_own_reservoir_by_action_std():
    """The fit uses the run's own reservoir with the stimuli cut and W_ra rescaled: at the
    IDRNN's own std it is the hindsight fit of those states; a fit of every std, each a
    mean error, and the section groups the draws by the default's error."""
    from ideomotor_ctrl.reservoir import Reservoir

    case = replace(next(c for c in quality.CASES if c.plant == "rnn-delayed"), steps=1300)
    fit = quality.action_model_fit((case, 1000))
    assert len(fit["fits"]) == len(quality.ACTION_STDS)
    assert all(0.0 <= f < 10.0 for f in fit["fits"])
    ctrl, run, _ = quality._diagnosed_run(case, 1000, ())
    assert fit["error"] == run.mae(last=100)
    res = ctrl.reservoir
    W_in = res.W_in.copy()
    W_in[:, 0] = 0.0
    W_in[:, 1:] *= quality.ACTION_STDS[0] / ctrl.gamma
    model = Reservoir(res.W_rr, W_in, leak=res.leak, tau=res.tau, bias=res.bias)
    v, states = np.zeros(res.n_r), []
    for k in range(case.steps):
        u = run.u[k - 51, 0] if k >= 51 else 0.0
        v = model.step(v, np.array([0.0, u]))
        states.append(v)
    y = run.tracked[:, 0]
    start = quality._fit_from(case.steps)
    assert start == 650  # half of a run shorter than twice FIT_FROM
    expected = oracles.hindsight_error(np.array(states)[start:], y[start:])
    assert fit["fits"][0] == pytest.approx(expected, rel=1e-9)
    fits = [{"seed": 1000, "error": 0.01, "fits": [1.0, 2.0, 3.0, 4.0]},
            {"seed": 1001, "error": math.inf, "fits": [5.0, 6.0, 7.0, 8.0]},
            {"seed": 1002, "error": 0.2, "fits": [7.0, 8.0, 9.0, 10.0]}]
    text = quality._action_fit_section(case, fits)
    assert "tuning seeds 1000-1002" in text
    assert "| 0.3 | 1 (1) | 6 (2) | 5 (3) |" in text and "| 10 | 4 (1) | 9 (2) | 8 (3) |" in text

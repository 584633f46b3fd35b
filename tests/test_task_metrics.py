"""The metrics of ordinary control tasks on signals with a known answer, the task references,
and their scenario settings (issue 30 item 8 too: ``last`` above ``steps``, a bogus record)."""

import math
from pathlib import Path

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl import metrics, targets
from ideomotor_ctrl.compare.scenario import ScenarioError, loads, metric_names


def first_order_step(steps=400, tau=20.0, size=2.0, at=100):
    """A step of ``size`` at ``at`` and the exact first-order response with time constant
    ``tau`` ticks."""
    k = np.arange(steps)
    r = np.where(k >= at, size, 0.0)
    y = np.where(k >= at, size * (1 - np.exp(-(k - at) / tau)), 0.0)
    return y, r


def test_settling_time_of_a_first_order_response_is_tau_ln_50():
    y, r = first_order_step()
    # |y - 2| <= 0.02 * 2  <=>  exp(-n / 20) <= 0.02  <=>  n >= 20 ln 50 = 78.2: tick 79.
    assert metrics.settling_time(y, r, dt=0.5) == pytest.approx(79 * 0.5)
    assert metrics.overshoot(y, r) == 0.0


def test_overshoot_of_an_underdamped_response():
    z = 0.3
    k = np.arange(2000) * 0.01
    wd = math.sqrt(1 - z * z)
    y = 1 - np.exp(-z * k) * np.sin(wd * k + math.acos(z)) / wd
    y = np.concatenate([[0.0], y])
    r = np.concatenate([[0.0], np.ones(2000)])
    assert metrics.overshoot(y, r) == pytest.approx(math.exp(-math.pi * z / wd), abs=1e-4)


def test_overshoot_of_a_downward_step_counts_below_the_set_point():
    r = np.array([1.0, 1.0, -1.0, -1.0, -1.0])
    y = np.array([1.0, 1.0, 0.0, -1.5, -1.0])
    assert metrics.overshoot(y, r) == pytest.approx(0.25)
    assert metrics.set_point_steps(r) == [(2, 5, 1.0, -1.0)]


def test_a_step_that_does_not_settle_is_infinite():
    r = np.array([0.0, 1.0, 1.0, 1.0])
    assert metrics.settling_time(np.array([0.0, 0.0, 0.5, 0.9]), r) == math.inf
    assert math.isnan(metrics.settling_time(np.zeros(3), np.zeros(3)))


def test_iae_after_learning_of_a_known_error():
    y, r = first_order_step(steps=2000, tau=20.0, size=1.0, at=0)
    # sum_{n>=100} exp(-n / 20) = exp(-5) / (1 - exp(-1 / 20)).
    exact = math.exp(-5) / (1 - math.exp(-0.05))
    assert metrics.iae_after(y, r, start=100) == pytest.approx(exact, rel=1e-9)


def test_time_to_learn_and_recovery_time():
    e = np.concatenate([np.ones(10), 0.01 * np.ones(10)])
    assert metrics.time_to_learn(e, np.zeros(20), threshold=0.1, dt=0.1) == pytest.approx(1.0)
    assert metrics.time_to_learn(np.ones(5), np.zeros(5), threshold=0.1) == math.inf
    k = np.arange(300)
    y = np.where(k >= 100, 0.5 * np.exp(-(k - 100) / 10.0), 0.0)  # a load, then rejected
    # 0.5 exp(-n / 10) < 0.05  <=>  n > 10 ln 10 = 23.03: from tick 24 on.
    assert metrics.recovery_time(y, np.zeros(300), at=100, threshold=0.05) == 24.0
    assert metrics.recovery_time(0.2 + 0 * y, np.zeros(300), at=100, threshold=0.05) == math.inf


def test_recovery_is_read_up_to_the_next_set_point_change():
    r = np.concatenate([np.zeros(50), np.ones(50)])
    y = np.concatenate([np.zeros(20), 0.3 * np.ones(10), np.zeros(20), np.zeros(50)])
    assert metrics.recovery_time(y, r, at=20, threshold=0.1) == 10.0


def test_recovery_of_a_previewing_controller_ends_its_preview_before_the_next_change():
    # shown r[k + p], a controller moves p ticks before a change (here one at the run's end)
    p, k = 5, np.arange(300)
    y = np.where(k >= 100, 0.5 * np.exp(-(k - 100) / 10.0), 0.0)
    y[-p:] = 0.4  # it answers the change at tick 300 it is already shown
    assert metrics.recovery_time(y, np.zeros(300), at=100, threshold=0.05) == math.inf
    assert metrics.recovery_time(y, np.zeros(300), at=100, threshold=0.05, lookahead=p) == 24.0
    r = np.concatenate([np.zeros(200), np.ones(100)])  # a change inside the run, answered early
    y2 = np.where(k >= 200 - p, r + 0.0, np.where(k >= 100, 0.5 * np.exp(-(k - 100) / 10.0), 0))
    y2[200 - p:200] = 0.5
    assert metrics.recovery_time(y2, r, at=100, threshold=0.05) == math.inf
    assert metrics.recovery_time(y2, r, at=100, threshold=0.05, lookahead=p) == 24.0
    with pytest.raises(ValueError, match="lookahead"):
        metrics.recovery_time(y, np.zeros(300), at=100, threshold=0.05, lookahead=-1)


def test_total_variation_limit_share_and_failure():
    u = np.array([0.0, 10.0, 10.0, -10.0, 5.0])
    assert metrics.total_variation(u) == 45.0
    assert metrics.limit_share(u, -10.0, 10.0) == pytest.approx(0.6)
    sq = targets.square_wave(period=10)(np.arange(100))
    assert not metrics.failed(0.5 * sq, sq)
    assert metrics.failed(-sq, sq)  # error 2 above the amplitude 1
    assert metrics.failed(sq, sq, status="controller-fault")


def test_task_references():
    sq = targets.square_wave(period=6, amplitude=2.0, offset=1.0)(np.arange(7))[:, 0]
    assert sq.tolist() == [3.0, 3.0, 3.0, -1.0, -1.0, -1.0, 3.0]
    steps = targets.random_steps(duration=50, amplitude=1.0, min_change=0.3, seed=4)
    levels = steps(np.arange(0, 5000, 50))[:, 0]
    assert np.all(np.abs(np.diff(levels)) >= 0.3) and levels.min() < 0 < levels.max()
    np.testing.assert_array_equal(levels[:10], steps(np.arange(0, 500, 50))[:, 0])
    assert not np.array_equal(levels, targets.random_steps(duration=50, seed=5)(
        np.arange(0, 5000, 50))[:, 0])
    tri = targets.triangle(period=8, amplitude=1.0)(np.arange(9))[:, 0]
    assert tri.tolist() == [-1.0, -0.5, 0.0, 0.5, 1.0, 0.5, 0.0, -0.5, -1.0]
    ym = targets.reference_model(period=200, time_constant=5.0, gain=2.0)(np.arange(200))[:, 0]
    k = np.arange(100)
    np.testing.assert_allclose(ym[:100], 2.0 * (1 - np.exp(-k / 5.0)), atol=1e-12)
    with pytest.raises(ValueError, match="period"):
        targets.square_wave(period=5)


SCENARIO = '''
[scenario]
name = "t"
steps = 300
seeds = 1
reference = {{ kind = "square-wave", period = 200, amplitude = 0.5 }}
[metrics]
{metrics}
[[plants]]
name = "first-order-lag"
params = {{ load = 2.0, load_time = 15.0 }}
[[controllers]]
name = "pid"
params = {{ kp = 0.1, ki = 0.05, dt = 0.1 }}
{controller}
'''


def test_a_scenario_computes_the_task_metrics():
    from ideomotor_ctrl.compare.runner import run_task

    text = SCENARIO.format(metrics='last = 50\ncontrol = true\nlearn_after = 100\n'
                                   'learn_threshold = 0.05\nrecovery_at = [150]\n'
                                   'recovery_threshold = 0.05\nu_limits = [-10.0, 10.0]',
                           controller="")
    out = run_task(loads(text).tasks()[0])
    names = {"iae_after", "overshoot", "settling_time", "total_variation", "failed",
             "learn_time", "recovery_time", "limit_share"}
    assert names <= set(out["meta"]["metrics"])
    res_y, res_r = out["arrays"]["y"], out["arrays"]["r"]
    assert out["meta"]["metrics"]["overshoot"] == pytest.approx(metrics.overshoot(res_y, res_r,
                                                                          start=100))


def test_step_response_false_leaves_out_overshoot_and_settling():
    sc = loads(SCENARIO.format(metrics="control = true\nstep_response = false", controller=""))
    names = set(metric_names(sc.plants[0].metrics))
    assert {"iae_after", "failed"} <= names and not {"overshoot", "settling_time"} & names


@pytest.mark.parametrize(("metrics_text", "controller", "where"), [
    ("last = 400", "", "metrics.last"),
    ("", 'record = ["bogus"]', "record"),
    ("control = 1", "", "control"),
    ("step_response = 0", "", "step_response"),
    ("recovery_at = [100]", "", "recovery_at"),
    ("recovery_at = [1000]\nrecovery_threshold = 0.1", "", "recovery_at"),
    ("u_limits = [1.0, -1.0]", "", "u_limits"),
    ("learn_after = 300", "", "learn_after"),
])
def test_bad_settings_are_scenario_errors(metrics_text, controller, where):
    with pytest.raises(ScenarioError, match=where):
        loads(SCENARIO.format(metrics=metrics_text, controller=controller))


def test_a_known_record_name_is_accepted():
    sc = loads(SCENARIO.format(metrics="", controller='record = ["p", "saturated"]'))
    assert sc.controllers[0].record == ("p", "saturated")
    assert ic.controllers.names()


def test_the_committed_task_summary_is_that_of_the_committed_reports():
    # studies/control_tasks/summary.md is generated from comparisons/tasks-*/summary.csv: a
    # regenerated report needs a regenerated summary
    summarise = pytest.importorskip("studies.control_tasks.summarise")
    root = Path(__file__).resolve().parents[1]
    committed = (root / "studies" / "control_tasks" / "summary.md").read_text(encoding="utf-8")
    assert summarise.summary(root / "comparisons") == committed, (
        "stale: python -m studies.control_tasks.summarise --out studies/control_tasks/summary.md")


def test_the_summary_judges_recovery_against_twice_the_relay_pid_and_reads_its_goals(tmp_path):
    summarise = pytest.importorskip("studies.control_tasks.summarise")
    family = tmp_path / "tasks-disturbance"
    family.mkdir()
    (family / "summary.csv").write_text(
        "plant,controller,median,diverged,median:recovery_time,max:recovery_time\n"
        "lag-load,idrnn,0.01,0.0,2.5,2.7\nlag-load,pid-relay,0.02,0.0,1.4,1.4\n"
        "noise,idrnn,0.01,0.0,nan,nan\nnoise,pid-relay,0.02,0.0,nan,nan\n"
        "one-slow-load,idrnn,0.01,0.0,2.0,inf\none-slow-load,pid-relay,0.02,0.0,2.0,2.0\n",
        encoding="utf-8")
    lines = summarise.recovery_section(tmp_path)
    assert lines[0].endswith("Met on 1 of 2.")  # the task without a recovery is left out
    assert lines[-2:] == [  # every seed judged: one that never recovers fails its task
        "| tasks-disturbance | lag-load | 2.5 | 2.7 | 1.4 | 2.8 | met |",
        "| tasks-disturbance | one-slow-load | 2 | inf | 2 | 4 | not met |"]
    goals = summarise.goal_section(tmp_path)  # no report of the goals here: none is met
    assert all(line.endswith("| nan | - | not met |") for line in goals[4:])
    assert len(goals[4:]) == len(summarise.GOALS)
    assert summarise.GOALS[0].met(0.02) and not summarise.GOALS[0].met(0.021)
    assert summarise.GOALS[-1].met(0.73) and not summarise.GOALS[-1].met(0.72)
    quality = tmp_path / "quality"  # a share's goal gives its Wilson interval over its runs
    quality.mkdir()
    (quality / "summary.csv").write_text(
        "plant,controller,runs,frac<0.05\nrnn-delayed,idrnn-default,100,0.72\n", encoding="utf-8")
    assert summarise.goal_section(tmp_path)[-1].endswith("| 0.72 | 0.63-0.80 of 100 | not met |")


def test_the_summary_names_each_plant_where_a_report_gives_the_default_a_parameter(tmp_path):
    summarise = pytest.importorskip("studies.control_tasks.summarise")
    for name, rows in {"typed": ['idrnn-default,osc,idrnn,"{""delay"": 20}"',
                                 "idrnn-default,rnn,idrnn,{}", 'pid,osc,pid,"{""kp"": 1}"'],
                       "plain": ["idrnn,lag,idrnn,{}"],
                       "variants": ['idrnn-lms,lag,idrnn,"{""learning"": ""nlms""}"']}.items():
        (tmp_path / name).mkdir()
        (tmp_path / name / "settings.csv").write_text(
            "controller,plant,name,params,recorded\n" + "".join(r + ",{}\n" for r in rows),
            encoding="utf-8")
    lines = summarise.default_section(tmp_path)
    assert lines[4:] == [  # a report without the default's row is left out; a peer's ignored
        "| `comparisons/plain` | 1 | none | met |",
        '| `comparisons/typed` | 2 | osc `{"delay": 20}` | not met |']


@pytest.mark.filterwarnings("ignore:IDRNN.for_plant")  # delay 0 on fopdt's dead time, meant
def test_the_ablation_runs_the_suites_tasks_with_each_variant_only_where_it_changes_something():
    ablation = pytest.importorskip("studies.control_tasks.ablation")
    root = Path(__file__).resolve().parents[1] / "comparisons"
    family = ic.compare.load(root / "tasks-setpoint.toml")
    sc = ablation.ablation_scenario("tasks-setpoint", root)
    assert sc.name == "ablation-tasks-setpoint" and sc.seeds == family.seeds
    assert [p.label for p in sc.plants] == [p.label for p in family.plants]
    assert [p.reference for p in sc.plants] == [p.reference for p in family.plants]
    by_label = {c.label: c for c in sc.controllers}
    assert by_label["default"].params == {} and by_label["default"].plants is None
    # the open-loop future read-out is on only beyond the short horizon
    assert by_label["no-future-moves"].plants == ("fopdt", "non-minimum-phase")
    assert by_label["no-integral-action"].params == {"integral_gain": 0.0}
    for c in sc.controllers[1:]:
        for p in family.plants:
            assert (p.label in c.plants) == ablation.applies(p, c.params)


def test_the_ablation_table_gives_each_variant_over_the_default_and_its_recovery():
    ablation = pytest.importorskip("studies.control_tasks.ablation")
    row = {"median": "0.02", "median:recovery_time": "1.5"}
    results = {"tasks-x": {"lag-load": {"default": {"median": "0.01",
                                                    "median:recovery_time": "1.0"},
                                        "no-integral-action": row}}}
    text = "\n".join(ablation.tables(results))
    cells = ["-"] * len(ablation.VARIANTS)
    cells[list(ablation.VARIANTS).index("no-integral-action")] = "2"
    assert "| tasks-x | lag-load | 0.01 | " + " | ".join(cells) + " |" in text
    cells[list(ablation.VARIANTS).index("no-integral-action")] = "1.5"
    assert "| lag-load | 1 | " + " | ".join(cells) + " |" in text


def test_the_committed_ablations_default_is_the_committed_reports_idrnn():
    # the ablation's default runs the reports' very tasks and seeds: a regenerated report
    # (its numbers moved) needs a regenerated ablation
    summarise = pytest.importorskip("studies.control_tasks.summarise")
    root = Path(__file__).resolve().parents[1]
    text = (root / "studies" / "control_tasks" / "ablation.md").read_text(encoding="utf-8")
    shown = {(cells[0].removeprefix("| "), cells[1]): cells[2] for cells in
             (line.split(" | ") for line in text.splitlines() if line.startswith("| tasks-"))}
    expected = {(family, plant): f"{float(rows['idrnn']['median']):.3g}"
                for family in summarise.FAMILIES
                for plant, rows in summarise._rows(root / "comparisons", family).items()}
    assert shown == expected, (
        "stale: python -m studies.control_tasks.ablation --out studies/control_tasks/ablation.md")


def test_the_seen_share_is_the_part_of_the_horizon_error_the_prediction_carries():
    study = pytest.importorskip("studies.control_tasks.future_read_out")
    k = np.arange(200)
    shown = np.where(k < 100, 0.0, 1.0)  # the reference for y[k + 5], changed at tick 100
    y = np.where(k < 125, 0.0, 0.8)  # the output answers 20 ticks late and stops short
    came = shown - np.r_[y[5:], np.zeros(5)]  # shown[k] - y[k + 5]
    future = shown - 0.5 * came  # a prediction of y[k + 5] that carries half the error
    got = study.seen_share(shown, y, future, horizon=5, start=0)
    held = np.array([t for t in range(195) if 10 <= t < 100 or t >= 110])  # 10 ticks still
    assert got["ticks"] == held.size
    assert got["share"] == pytest.approx(0.5)
    assert got["error"] == pytest.approx(np.abs(came[held]).mean())
    assert got["seen"] == pytest.approx(0.5 * got["error"])
    late = study.seen_share(shown, y, future, horizon=5, start=0, held_for=50)
    assert late["ticks"] == 50 + 45 and late["share"] == pytest.approx(0.5)  # 50-99, 150-194
    window = study.seen_share(shown, y, shown.copy(), horizon=5, start=150, stop=170)
    assert window["ticks"] == 20 and window["share"] == 0.0  # it predicts the set point
    assert math.isnan(study.seen_share(shown, np.r_[np.zeros(5), shown[:-5]], shown,
                                       horizon=5, start=0)["share"])  # no error came

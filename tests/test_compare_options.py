"""Scenario options any comparison may use: the report's columns and diverged rule, the index
read at given ticks, per-controller seeds and streams, and the announced reference timing."""

import math

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.compare import ScenarioError, loads, run_scenario
from ideomotor_ctrl.compare.builders import shown_reference
from ideomotor_ctrl.compare.runner import run_task
from ideomotor_ctrl.compare.summary import cells, header, summarise
from ideomotor_ctrl.seeding import seed_streams

BASE = """
[scenario]
name = "opts"
steps = {steps}
seeds = {seeds}
{reference}
[metrics]
last = 20
{metrics}
{report}
[[plants]]
name = "rnn-converging"
paper = {{ figure = "Fig. 2", value = 0.0006 }}
[[controllers]]
name = "idrnn"
label = "a"
plant_arg = ""
params = {{ n_r = 20, warmup = 10 {params} }}
{more}
"""


def scenario(steps=60, seeds=3, reference="", metrics="", report="", params="", more="",
             check=True):
    return loads(BASE.format(steps=steps, seeds=seeds, reference=reference, metrics=metrics,
                             report=report, params=params, more=more), check=check)


def _meta(seed, err, status="finished", away=False):
    return {"key": f"rnn-converging--a--seed{seed:04d}", "status": status, "running_away": away,
            "task": {"plant": {"label": "rnn-converging"}, "controller": {"label": "a"},
                     "seed": seed},
            "metrics": {"mae_last": err if status == "finished" else math.inf}}


def test_p90_diverged_rule_and_paper_column():
    report = ('[report]\ncolumns = ["runs", "median", "p90", "success", "diverged", "paper"]\n'
              'diverged = "running-away"')
    sc = scenario(seeds=10, report=report, check=False)
    metas = [_meta(s, 10.0 ** -(s + 1)) for s in range(8)]
    metas += [_meta(8, 1e-3, away=True), _meta(9, 0.0, status="diverged")]
    (row,) = summarise(sc, metas)
    assert row["failed"] == pytest.approx(0.2)  # running away counts under this rule
    errs = sorted([10.0 ** -(s + 1) for s in range(8)] + [1e-3, math.inf])  # as measured
    assert row["p90"] == math.inf and row["median"] == pytest.approx(np.median(errs))
    assert row["frac<0.01"] == pytest.approx(0.7)  # 0.1 and the run that ended are not below
    p = sc.plants[0]
    assert header(sc, p, [row]) == ["controller", "runs", "median", "p90", "< 0.01", "< 0.05",
                                    "diverged", "paper"]
    assert cells(sc, p, row)[-1] == "0.0006 (Fig. 2)" and cells(sc, p, row)[-2] == "0.20"
    plain = scenario(seeds=10, check=False)  # the default rule: only the ended run diverged
    (row,) = summarise(plain, metas)
    assert row["failed"] == pytest.approx(0.1)


def test_p90_is_the_higher_value_around_it():
    sc = scenario(seeds=10, report='[report]\ncolumns = ["p90"]', check=False)
    (row,) = summarise(sc, [_meta(s, float(s + 1)) for s in range(10)])
    assert row["p90"] == 10.0  # linear interpolation would give 9.1


def test_report_options_are_checked():
    with pytest.raises(ScenarioError, match=r"\[report\].columns: 'p95' is unknown"):
        scenario(report='[report]\ncolumns = ["p95"]', check=False)
    with pytest.raises(ScenarioError, match=r"\[report\].diverged: 'never' is unknown"):
        scenario(report='[report]\ndiverged = "never"', check=False)


def test_index_at_reads_the_last_window_known_at_each_tick():
    sc = scenario(steps=80, seeds=1, metrics="window = 30\ndelay = 2\nindex_at = [40, 80]")
    out = run_task(sc.tasks()[0])
    m = out["meta"]["metrics"]
    y, r = out["arrays"]["y"], out["arrays"]["r"]
    assert m["index_at_40"] == pytest.approx(np.mean(np.abs(r[8:38] - y[10:40])), rel=1e-12)
    assert m["index_at_80"] == m["index_final"]
    with pytest.raises(ScenarioError, match="index_at: tick 90 is outside"):
        scenario(steps=80, metrics="window = 30\nindex_at = [90]", check=False)
    with pytest.raises(ScenarioError, match="needs the sliding index"):
        scenario(metrics="index_at = [40]", check=False)


def test_a_controller_runs_on_its_own_seeds_only():
    more = '[[controllers]]\nname = "pid"\nlabel = "once"\nseeds = 1\nparams = { kp = 0.1 }'
    sc = scenario(seeds=4, more=more, check=False)
    assert [t["seed"] for t in sc.tasks() if t["controller"]["label"] == "once"] == [0]
    assert len([t for t in sc.tasks() if t["controller"]["label"] == "a"]) == 4
    listed = more.replace("seeds = 1", "seeds = [1, 3]")
    assert [t["seed"] for t in scenario(seeds=4, more=listed, check=False).tasks()
            if t["controller"]["label"] == "once"] == [1, 3]
    with pytest.raises(ScenarioError, match=r"seeds: \[7\] are not seeds of the scenario"):
        scenario(seeds=4, more=more.replace("seeds = 1", "seeds = [1, 7]"), check=False)


def test_seed_stream_draws_the_controller_from_another_stream():
    sc = scenario(steps=40, seeds=1, more="", params="")
    moved = loads(sc.text.replace('plant_arg = ""', 'plant_arg = ""\nseed_stream = 2'))
    base, other = run_task(sc.tasks()[0]), run_task(moved.tasks()[0])
    plant = ic.plants.make("rnn-converging", seed=seed_streams(0)[0])
    direct = ic.simulate(plant, ic.IDRNN(seed=seed_streams(0, 3)[2], n_r=20, warmup=10),
                         ic.targets.sine(period=100), 40)
    np.testing.assert_array_equal(other["arrays"]["u"], direct.u)
    assert not np.array_equal(base["arrays"]["u"], direct.u)
    assert sc.tasks()[0]["config_hash"] != moved.tasks()[0]["config_hash"]


def test_announced_timing_shows_every_controller_the_reference_of_its_tick():
    ref = 'reference = { kind = "sine", period = 30, timing = "announced" }'
    sc = scenario(steps=50, seeds=1, reference=ref, params=", delay = 5",
                  metrics="delay = 5")
    out = run_task(sc.tasks()[0])
    plant = ic.plants.make("rnn-converging", seed=seed_streams(0)[0])
    ctrl = ic.IDRNN(seed=seed_streams(0)[1], n_r=20, warmup=10, delay=5)
    assert ctrl.preview == 5
    shown = shown_reference({"kind": "sine", "period": 30, "timing": "announced"}, 50, 0, 5)
    direct = ic.simulate(plant, ctrl, shown, 50)
    np.testing.assert_array_equal(out["arrays"]["y"], direct.y)
    goal = ic.targets.sine(period=30)(np.arange(50))
    np.testing.assert_array_equal(out["arrays"]["r"], goal)  # scored against r[k] itself
    ahead = run_task(loads(sc.text.replace(', timing = "announced"', "")).tasks()[0])
    assert not np.array_equal(ahead["arrays"]["y"], out["arrays"]["y"])


def test_the_report_shows_the_chosen_columns(tmp_path):
    report = '[report]\ncolumns = ["runs", "median", "p90", "paper"]\ndiverged = "running-away"'
    sc = scenario(steps=40, seeds=2, report=report)
    res = run_scenario(sc, tmp_path / "out")
    text = (tmp_path / "out" / "report.md").read_text()
    assert "| controller | runs | median | p90 | paper |" in text
    assert "0.0006 (Fig. 2)" in text and "runs away at their end" in text
    assert res.ran == 2


def test_burst_threshold_replaces_the_first_success_threshold():
    metas = [_meta(s, e) | {"metrics": {"mae_last": e, "worst_window": w}}
             for s, (e, w) in enumerate([(0.001, 0.7), (0.02, 0.6), (0.02, 0.1), (0.3, 9.0)])]
    first = scenario(seeds=4, metrics="settle = 10", check=False)
    (row,) = summarise(first, metas)
    assert (row["burst"], row["burst_of"]) == (1, 1)  # below 0.01: one run, it burst
    wider = scenario(seeds=4, metrics="settle = 10\nburst_threshold = 0.05", check=False)
    (row,) = summarise(wider, metas)
    assert (row["burst"], row["burst_of"]) == (2, 3)  # below 0.05: three, two above 0.5


def test_a_continuation_starts_where_its_recording_ended():
    """idrnn-from-dra through the runner: the loop starts at the recorded plant state and
    reference tick 300, and is scored against the reference of those ticks."""
    sc = loads("""
[scenario]
name = "cont"
steps = 40
seeds = 1
reference = { kind = "heating-tank", timing = "announced" }
[metrics]
last = 20
delay = 20
[[plants]]
name = "heating-tank"
[[controllers]]
name = "idrnn-from-dra"
seed_stream = 2
streams = { teacher_seed = 1 }
params = { ticks = 300, washout = 50, n_r = 20, delay = 20, warmup = 0 }
[[controllers]]
name = "dra"
params = { delay = 20 }
""")
    tasks = sc.tasks()
    cont = run_task(tasks[0])
    assert cont["meta"]["start_tick"] == 300
    assert set(cont["meta"]["settings"]["initialisation"]["fit_error"]) >= {"W_pr", "W_ar"}
    profile = ic.targets.heating_tank_profile()
    np.testing.assert_array_equal(cont["arrays"]["r"], profile(np.arange(300, 340)))
    longer = loads(sc.text.replace("steps = 40", "steps = 340")).tasks()[1]
    teacher = run_task(longer)  # the DRA alone from tick 0, the teacher's stream and settings
    np.testing.assert_array_equal(cont["arrays"]["y"][0], teacher["arrays"]["y"][300])

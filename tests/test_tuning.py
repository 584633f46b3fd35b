"""Tuning engine: search spaces, disjoint seeds, score, successive halving, the tune command;
every run through the comparisons' executors and result store."""

from pathlib import Path

import numpy as np
import pytest

from ideomotor_ctrl import cli, tuning
from ideomotor_ctrl.compare import executors, load
from ideomotor_ctrl.compare.store import ResultStore
from ideomotor_ctrl.tuning import (
    Choice,
    LogUniform,
    Uniform,
    check_disjoint,
    check_params,
    parse_seeds,
    plant_for,
    sample,
    score,
    tune,
)
from studies.run_toml import check_tuning_seeds


def test_spaces_draw_inside_their_bounds_and_reject_bad_bounds():
    rng = np.random.default_rng(0)
    space = {"a": LogUniform(1e-12, 1e-8), "b": Uniform(0.5, 0.9), "c": Choice([1, 2])}
    draws = [sample(space, rng) for _ in range(200)]
    assert all(1e-12 <= d["a"] <= 1e-8 and 0.5 <= d["b"] <= 0.9 for d in draws)
    assert {d["c"] for d in draws} == {1, 2}
    # log-uniform: about half the draws below the geometric middle
    assert 0.35 < np.mean([d["a"] < 1e-10 for d in draws]) < 0.65
    with pytest.raises(ValueError, match="low < high"):
        LogUniform(1.0, 0.5)
    with pytest.raises(ValueError, match="low < high"):
        Uniform(1.0, 1.0)


def test_disjoint_seeds_and_seed_parsing():
    check_disjoint(range(1000, 1050), range(100))
    with pytest.raises(ValueError, match="overlap on \\[5\\]"):
        check_disjoint([5, 1000], range(10))
    assert parse_seeds("1000-1002,7") == [1000, 1001, 1002, 7]
    with pytest.raises(ValueError, match="--seeds"):
        parse_seeds("-3")


def test_score_orders_errors_and_counts_divergence_as_worst():
    good = [{"mae_last": 1e-4}, {"mae_last": 1e-3}]
    bad = [{"mae_last": 1e-4}, {"mae_last": float("inf")}]
    assert score(good) == pytest.approx(-3.5)
    assert score(bad) == pytest.approx((-4 + 1) / 2)
    assert score(good) < score(bad)


def test_plant_settings_and_parameter_checks():
    with pytest.raises(ValueError, match="unexpected keyword argument .nope.: allowed"):
        check_params({"nope": 1})
    assert plant_for("rnn-delayed").steps == 6000
    assert plant_for("linear-oscillator").params == {"delay": 20, "lambda_f": 0.995}
    assert plant_for("rnn-converging", steps=10).steps == 10
    with pytest.raises(ValueError, match="not registered"):
        plant_for("no-such-plant")


def test_a_registered_plant_runs_through_its_dead_time(monkeypatch):
    """A user's registered plant that declares a dead time gets the dead-time form, as
    ``IDRNN.for_plant`` gives it; a ``delay`` given chooses Algorithm 3 instead."""
    from ideomotor_ctrl import plants

    monkeypatch.setitem(plants._REGISTRY._entries, "my-delayed", (
        lambda seed=None: plants.InputDelay(plants.make("linear-oscillator"), delay=7), ""))
    assert plant_for("my-delayed").params == {"dead_time": 7}
    assert plant_for("my-delayed", delay=9).params == {"delay": 9}
    assert plant_for("linear-oscillator", delay=3).params == {"delay": 3, "lambda_f": 0.995}


def test_tune_runs_through_the_executors_and_the_store(monkeypatch, tmp_path):
    """Every run of a search is a task of the one runner, handed to ``execute``; with a store,
    a second identical search runs nothing and finds the same rows."""
    calls = []
    real = executors.execute

    def counting(tasks, *args, **kwargs):
        calls.extend(t["key"] for t in tasks)
        return real(tasks, *args, **kwargs)

    monkeypatch.setattr(tuning, "execute", counting)
    store = ResultStore(tmp_path / "store")
    kw = {"space": {"sigma": Choice([0.9])}, "trials": 1, "seeds": [1000, 1001],
          "base": {"warmup": 30, "n_r": 20}, "rng": 0, "store": store}
    first = tune([plant_for("rnn-converging", steps=120)], **kw)
    assert len(calls) == 4 and len(store.keys()) == 4
    assert all(k.startswith("rnn-converging--trial-") for k in calls)
    calls.clear()
    again = tune([plant_for("rnn-converging", steps=120)], **kw)
    assert calls == [] and [t.rows for t in again] == [t.rows for t in first]


def test_tune_prefers_the_usable_action_range():
    """An action limit of 1e-3 cannot move the plant: the search must rank it last."""
    res = tune([plant_for("rnn-converging", steps=400)], space={"u_max": Choice([1e-3, 10.0])},
               trials=3, seeds=[1000, 1001], base={"warmup": 100}, include_base=False, rng=1)
    assert len(res) == 3
    assert res[0].params["u_max"] == 10.0 and res[0].seeds == 2
    assert all(t.score <= u.score for t, u in zip(res, res[1:], strict=False)
               if t.seeds == u.seeds)
    if any(t.params["u_max"] == 1e-3 for t in res):
        assert res[-1].params["u_max"] == 1e-3


def test_tune_command_prints_a_table(capsys, tmp_path):
    out = tmp_path / "trials.json"
    rc = cli.main(["tune", "rnn-converging", "--trials", "1", "--seeds", "1000",
                   "--steps", "150", "--base", '{"warmup": 50}', "--space",
                   '{"sigma": [0.9]}', "--store", str(tmp_path / "store"), "--out", str(out)])
    text = capsys.readouterr().out
    assert rc == 0 and "| score | seeds |" in text and out.exists()
    assert cli.main(["tune", "rnn-converging", "--seeds", "x"]) == 2


def test_every_study_scenario_runs_tuning_seeds_only_and_has_its_report():
    """The studies that choose a default run TUNING seeds (studies/run_toml.py refuses others);
    each scenario file loads and its report, made by that command, sits beside it."""
    files = sorted((Path(__file__).parents[1] / "studies").rglob("*.toml"))
    assert len(files) >= 4
    for path in files:
        sc = load(path)
        check_tuning_seeds(sc.name, sc.seeds)
        assert min(sc.seeds) >= tuning.TUNING_SEEDS.start
        assert path.with_suffix(".md").read_text().startswith(f"# Controller comparison: {sc.name}")

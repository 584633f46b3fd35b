"""Tuning engine: search spaces, disjoint seeds, score, successive halving, the tune command."""

from dataclasses import replace

import numpy as np
import pytest

from ideomotor_ctrl import cli
from ideomotor_ctrl.experiments.paper_random import CASES
from ideomotor_ctrl.tuning import (
    Choice,
    LogUniform,
    Uniform,
    case_for,
    check_disjoint,
    parse_seeds,
    sample,
    score,
    spec_for,
    tune,
)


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
    good = [{"mae_last100": 1e-4}, {"mae_last100": 1e-3}]
    bad = [{"mae_last100": 1e-4}, {"mae_last100": float("inf")}]
    assert score(good) == pytest.approx(-3.5)
    assert score(bad) == pytest.approx((-4 + 1) / 2)
    assert score(good) < score(bad)


def test_spec_rejects_unknown_parameters_and_names_settings():
    with pytest.raises(ValueError, match="unknown IDRNN parameters"):
        spec_for({"nope": 1})
    assert spec_for({"sigma": 0.9, "warmup": 10}).settings == "sigma=0.9, warmup=10"
    assert case_for("rnn-delayed").delay == 55
    assert case_for("rnn-converging", steps=10).steps == 10
    with pytest.raises(ValueError, match="not registered"):
        case_for("no-such-plant")


def test_case_for_a_registered_plant_runs_through_its_dead_time(monkeypatch):
    """A user's registered plant that declares a dead time gets the dead-time form, as
    ``IDRNN.for_plant`` gives it; a ``delay`` given chooses Algorithm 3 instead."""
    from ideomotor_ctrl import plants

    monkeypatch.setitem(plants._PLANTS._entries, "my-delayed", (
        lambda seed=None: plants.InputDelay(plants.make("linear-oscillator"), delay=7), ""))
    case = case_for("my-delayed")
    assert (case.steps, case.delay, case.dead_time) == (3000, 0, 7)
    resolved = spec_for({}).factory.resolved(case)
    assert (resolved["delay"], resolved["dead_time"]) == (0, 7)
    case = case_for("my-delayed", delay=9)
    assert (case.delay, case.dead_time) == (9, 0)
    resolved = spec_for({}).factory.resolved(case)
    assert (resolved["delay"], resolved["dead_time"]) == (9, 0)
    assert case_for("linear-oscillator").dead_time == 0


def test_tune_prefers_the_usable_action_range():
    """An action limit of 1e-3 cannot move the plant: the search must rank it last."""
    case = replace(CASES[0], steps=400)
    res = tune([case], space={"u_max": Choice([1e-3, 10.0])}, trials=3, seeds=[1000, 1001],
               base={"warmup": 100}, include_base=False, jobs=1, rng=1)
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
                   '{"sigma": [0.9]}', "--jobs", "1", "--out", str(out)])
    text = capsys.readouterr().out
    assert rc == 0 and "| score | seeds |" in text and out.exists()
    assert cli.main(["tune", "rnn-converging", "--seeds", "x"]) == 2

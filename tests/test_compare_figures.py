"""The report's figures and tables: units on every axis, each controller on its own median
seed, limits set by the controllers that work, and the failed rule applied to all alike."""

from __future__ import annotations

import re

import numpy as np
import pytest

import ideomotor_ctrl as ic
from ideomotor_ctrl.compare.figures import metric_label, trajectory_figure
from ideomotor_ctrl.compare.scenario import loads
from ideomotor_ctrl.compare.summary import column_legend, reference_amplitude, summarise


@pytest.mark.parametrize("name", ic.plants.names())
def test_every_registered_plant_labels_its_signals_with_a_unit(name):
    plant = ic.plants.make(name, seed=0)
    for label in plant.output_labels + plant.input_labels:
        assert re.search(r"\S \([^()]+\)$", label), (name, label)


SCENARIO = """
[scenario]
name = "f"
steps = 200
seeds = 3
reference = { kind = "sine", period = 100 }
[metrics]
last = 50
[report]
columns = ["runs", "median", "failed", "diverged"]
[[plants]]
name = "first-order-lag"
[[controllers]]
name = "pid"
params = { kp = 1.0 }
"""


def _meta(seed, status, error, running_away=False):
    return {"task": {"plant": {"label": "first-order-lag"}, "controller": {"label": "pid"},
                     "seed": seed}, "status": status, "running_away": running_away,
            "metrics": {"mae_last": error, "worst_window": error}}


def test_failed_counts_divergence_and_errors_above_the_references_amplitude():
    sc = loads(SCENARIO)
    assert reference_amplitude(sc.plants[0]) == pytest.approx(1.0, abs=1e-3)
    row = summarise(sc, [_meta(0, "finished", 0.1), _meta(1, "finished", 1.5),
                         _meta(2, "diverged", np.inf)])[0]
    assert row["diverged"] == pytest.approx(1 / 3) and row["failed"] == pytest.approx(2 / 3)
    legend = column_legend(sc, sc.plants[0])
    assert ("failed: the share of runs that diverged, faulted, or ended with an error above"
            in legend)
    assert legend.count(";") == 3


def test_the_trajectory_figure_renders_beside_a_controller_that_runs_away():
    sc = loads(SCENARIO)
    p = sc.plants[0]
    t = np.arange(200)
    good = {"y": np.sin(t / 10)[:, None], "u": np.cos(t / 10)[:, None],
            "r": np.sin(t / 10)[:, None]}
    bad = {"y": 1e6 * t[:, None], "u": 1e6 * t[:, None], "r": np.sin(t / 10)[:, None]}
    runs = {"pid": (good, {"status": "finished"}, 2),
            "other": (bad, {"status": "finished", "running_away": True}, 0)}
    png = trajectory_figure(p, runs, {"pid": "#1f77b4", "other": "#ff7f0e"},
                            ("output y (V)", "drive voltage (V)", 0.1))
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert metric_label(p, "output y (V)") == "mean |r - y| over the last 50 ticks (V)"


def test_the_trajectory_figure_says_so_when_no_run_recorded_a_tick():
    p = loads(SCENARIO).plants[0]
    empty = {"y": np.zeros((0, 1)), "u": np.zeros((0, 1)), "r": np.zeros((0, 1))}
    png = trajectory_figure(p, {"pid": (empty, {"status": "controller-error"}, 0)},
                            {"pid": "#1f77b4"}, ("output y (V)", "drive voltage (V)", 0.1))
    assert png[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_setting_column_shows_the_median_of_what_the_controllers_report():
    sc = loads(SCENARIO.replace('columns = ["runs", "median", "failed", "diverged"]',
                                'columns = ["runs", "median", "setting:fit_error"]'))
    metas = [_meta(s, "finished", 0.1) | {"settings": {"settings": {"fit_error": f}}}
             for s, f in enumerate((0.2, 0.4, 0.3))]
    row = summarise(sc, metas)[0]
    assert row["setting:fit_error"] == pytest.approx(0.3)
    from ideomotor_ctrl.compare.summary import cells, header

    p = sc.plants[0]
    assert header(sc, p, [row])[-1] == "fit_error" and cells(sc, p, row)[-1] == "0.3"

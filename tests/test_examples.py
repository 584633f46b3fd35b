"""The teaching examples under docs/examples run, teach what they say and draw what they should.

Each example ends with assertions of its claims, so a run that exits 0 has checked them; here
each also runs from an empty working directory (which must stay empty: the examples write
nothing there), every axis of every figure it draws must name its signal and unit, and the
numbers the two oldest examples print are checked again.  Running them takes 5-40 s each:
those tests are marked slow.
"""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "docs" / "examples"

# runs an example in this process with the Agg backend, then reports its figures' axis labels
_RUNNER = """
import json, runpy, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
runpy.run_path(sys.argv[1], run_name="__main__")
axes = []
for number in plt.get_fignums():
    for ax in plt.figure(number).axes:
        shared = ax.get_shared_x_axes().get_siblings(ax)
        axes.append({"figure": number, "title": ax.get_title(), "y": ax.get_ylabel(),
                     "x": ax.get_xlabel() or next((o.get_xlabel() for o in shared
                                                   if o.get_xlabel()), "")})
print("AXES " + json.dumps(axes))
"""

CHECKS = {}  # example file -> a function of its printed output (checked after the run)


def check(name):
    def register(fn):
        CHECKS[name] = fn
        return fn

    return register


def _floats(pattern: str, text: str) -> list[float]:
    found = re.search(pattern, text)
    assert found, f"{pattern!r} not in the output:\n{text}"
    return [float(g) for g in found.groups()]


@check("plot_01_learning_a_random_network.py")
def _learning(out):
    babble_prediction, babble_tracking = _floats(
        r"\(babbling\): mean prediction error (\S+), mean tracking error (\S+)", out)
    assert babble_prediction < 0.1 * babble_tracking


@check("plot_02_instantaneous_and_delayed.py")
def _oscillator(out):
    (zero,) = _floats(r"the zero outside the unit circle: (\S+)", out)
    (delayed,) = _floats(r"delayed, delay=23 \(Algorithm 3\): status finished, mean \|y - r\| "
                         r"over the last 100 ticks (\S+),", out)  # for_plant's, from the zero
    assert zero == 1.045 and delayed < 0.05


@check("plot_03_interconnection.py")
def _interconnection(out):
    assert "outputs ['y[0]', 'u[0]', 'y_meas[0]']" in out
    assert "sensor 1, actuator 0, disturbance 1" in out
    before, after = _floats(r"before the disturbance ([\d.]+), last 500 ticks "
                            r"\(disturbance on\) ([\d.]+)", out)
    assert before < 0.05 and after < 0.05
    assert re.search(r"frozen controller: 102 poles", out)
    assert re.search(r"frozen closed loop: 108 poles, spectral radius [\d.]+", out)


@check("plot_04_heating_tank.py")
def _heating_tank(out):
    assert len(re.findall(r": finished, index at tick \d+ \(last 900 ticks\)", out)) == 4


@check("plot_05_rls_and_lms.py")
def _rls_lms(out):
    (floor,) = _floats(r"batch least squares on all \d+ ticks: mean \|error\| (\S+)", out)
    (rls,) = _floats(r"RLS, lambda = 0.999: mean \|error\| over the last 500 ticks (\S+)", out)
    assert floor <= rls < 3 * floor


@check("plot_06_frozen_analysis.py")
def _frozen(out):
    assert "frozen controller: 102 poles" in out and "frozen closed loop: 107 poles" in out
    low, high = _floats(r"stable for loop gains ([\d.]+) < k < ([\d.]+)", out)
    assert low < 1 < high


@check("plot_07_mrac.py")
def _mrac(out):
    assert out.count("MRAC gains at the end") == 2


@check("plot_08_paper_readings.py")
def _readings(out):
    assert "paper-literal: inf" in out or float(_floats(r"paper-literal: (\S+) ", out)[0]) > 0.01
    # one line per parameter in which the presets differ, each naming the readings that cite it
    assert len(re.findall(r"^\w+ = .* \(default .*; readings [\d, -]+\): ", out, re.M)) >= 10


@check("plot_09_user_pendulum.py")
def _pendulum(out):
    mae, free = _floats(r"IDRNN\(delay=10\) ([\d.]+) rad, no control ([\d.]+)", out)
    assert mae < 0.05 * free
    (gap,) = _floats(r"max \|dy\| = (\S+)", out)
    assert gap < 1e-10


@check("plot_10_reward_driven.py")
def _reward(out):
    babbling, end = _floats(r"mean reward: babbling (\S+), last 500 ticks (\S+);", out)
    assert end > 0.95 and end > babbling


@check("plot_11_future_moves.py")
def _future_moves(out):
    (closed,) = _floats(r"future_moves=False: .* over the last 1000 ticks (\S+)", out)
    (default,) = _floats(r"default: .* over the last 1000 ticks (\S+)", out)
    assert default < closed
    seen, came = _floats(r"future_moves=False: in the holds, the mean error line 8 sees (\S+), "
                         r"the mean error that came (\S+)", out)
    assert seen < came


def test_every_example_is_tested():
    scripts = sorted(p.name for p in EXAMPLES.glob("*.py"))
    assert scripts == sorted(CHECKS)
    assert len(scripts) >= 8
    assert all(name.startswith("plot_") for name in scripts)  # the gallery executes plot_*


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_example_page_has_a_title_and_says_what_to_see(name):
    # sphinx-gallery's form: a docstring whose first lines are a title and its underline
    text = (EXAMPLES / name).read_text()
    title, underline = text.split('"""')[1].strip().splitlines()[:2]
    assert set(underline) == {"="} and len(underline) >= len(title), name
    assert "What to see" in text.split('"""')[1], name


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CHECKS))
def test_example_runs_and_labels_its_axes(name, tmp_path):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, "-c", _RUNNER, str(EXAMPLES / name)], cwd=tmp_path,
                          env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert list(tmp_path.iterdir()) == [], "the example wrote into its working directory"
    out = proc.stdout
    axes = json.loads(out.rsplit("AXES ", 1)[1])
    assert axes, "the example draws no figure"
    for ax in axes:  # every axis names its signal and, in parentheses, its unit
        for side in ("x", "y"):
            assert "(" in ax[side] and ax[side].split("(")[0].strip(), (name, side, ax)
    CHECKS[name](out)

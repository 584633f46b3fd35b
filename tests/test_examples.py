"""The teaching examples under docs/examples run, and teach what they say (each script ends
with assertions of its claims; here their printed results are checked too)."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "docs" / "examples"


def _run(name, tmp_path):
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), str(tmp_path)], env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == ["idrnn_interconnection.py",
                                                             "user_pendulum.py"]


@pytest.mark.slow
def test_idrnn_in_an_interconnection_learns_and_is_linearised(tmp_path):
    out = _run("idrnn_interconnection.py", tmp_path)
    assert "outputs ['y[0]', 'u[0]', 'y_meas[0]']" in out
    assert "sensor 1, disturbance 1" in out
    before, after = map(float, re.search(r"before the disturbance ([\d.]+), last 500 ticks "
                                         r"\(disturbance on\) ([\d.]+)", out).groups())
    assert before < 0.05 and after < 0.05
    assert re.search(r"frozen controller: 102 poles", out)
    assert re.search(r"frozen closed loop: 108 poles, spectral radius [\d.]+", out)
    assert (tmp_path / "idrnn_interconnection.png").stat().st_size > 10_000


@pytest.mark.slow
def test_user_pendulum_example(tmp_path):
    out = _run("user_pendulum.py", tmp_path)
    mae, free = map(float, re.search(r"IDRNN\(delay=10\) ([\d.]+) rad, no control ([\d.]+)",
                                     out).groups())
    assert mae < 0.05 * free
    assert "max |dy| = 0.0e+00" in out or float(re.search(r"max \|dy\| = (\S+)", out)[1]) < 1e-10
    assert (tmp_path / "user_pendulum.png").stat().st_size > 5_000

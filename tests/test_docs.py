"""The Sphinx site builds, and the guide's and the README's code runs as pasted (the examples
are run by tests/test_examples.py, skipped here)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_docs_build(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    env = dict(os.environ, IDEOMOTOR_DOCS_SKIP_EXAMPLES="1")
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-q", "-b", "html", "-d", str(tmp_path / "doctrees"),
         str(ROOT / "docs"), str(tmp_path / "html")],
        capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    html = (tmp_path / "html" / "index.html").read_text()
    assert "ideomotor-ctrl" in html
    assert (tmp_path / "html" / "generated" / "ideomotor_ctrl.IDRNN.html").exists()


def test_guide_code_runs():
    # the guide's code blocks, in order, as a reader would paste them
    import re

    import matplotlib

    matplotlib.use("Agg")
    text = (ROOT / "docs" / "guide.rst").read_text()
    blocks = re.findall(r"\.\. code-block:: python\n\n((?:   .*\n|\n)+)", text)
    assert len(blocks) >= 2
    namespace: dict = {}
    for block in blocks:
        exec(compile("\n".join(line[3:] for line in block.splitlines()), "guide.rst", "exec"),
             namespace)
    assert namespace["run"].status == "finished" and namespace["error"] < 1e-6


def test_readme_code_runs():
    # the README's python blocks, in order, as a reader would paste them
    import re

    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 2
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, "README.md", "exec"), namespace)
    assert namespace["run"].status == "finished" and namespace["run"].mae(last=100) < 1e-3
    assert namespace["resp"].outputs.shape[-1] == 1000
    assert namespace["user_run"].mae(last=100) < 0.01
    ic, user_plant = namespace["ic"], namespace["user_plant"]  # from_iosystem's "Which IDRNN"
    wide = ic.plants.from_iosystem(namespace["lag"], u_min=-3, u_max=3)
    # per seed these depend on round-off (the BLAS kernel, its threads): count 10 seeds
    for plant, kw, low, high in [(user_plant, {}, 0, 3), (user_plant, {"tau": 0.1}, 8, 10),
                                 (wide, {"tau": 0.1}, 0, 3)]:
        errors = [ic.simulate(plant, ic.IDRNN.for_plant(plant, seed=s, **kw),
                              ic.targets.sine(period=100), steps=3000).mae(last=100)
                  for s in range(10)]
        assert low <= sum(e < 0.01 for e in errors) <= high, (plant.u_max, kw, errors)

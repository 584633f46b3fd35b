"""Sphinx configuration of the ideomotor-ctrl documentation."""

import os
import runpy
import sys
from pathlib import Path

sys.path.insert(0, os.path.abspath(".."))

project = "ideomotor-ctrl"
author = "the ideomotor-ctrl developers"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.autosummary", "numpydoc",
              "sphinx.ext.mathjax"]
autosummary_generate = True
numpydoc_show_class_members = False
exclude_patterns = ["_build", "examples/output"]
html_theme = "alabaster"


def _run_examples(app):
    """Execute the teaching examples when the docs build (their figures go to _build)."""
    out = Path(app.outdir) / "_examples"
    out.mkdir(parents=True, exist_ok=True)
    for script in sorted((Path(__file__).parent / "examples").glob("*.py")):
        argv = sys.argv
        sys.argv = [str(script), str(out)]
        try:
            runpy.run_path(str(script), run_name="__main__")
        finally:
            sys.argv = argv


def setup(app):
    if os.environ.get("IDEOMOTOR_DOCS_SKIP_EXAMPLES") != "1":
        app.connect("builder-inited", _run_examples)

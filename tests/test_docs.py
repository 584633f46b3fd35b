"""The Sphinx site builds without warnings (the default run without executing the gallery,
a slow test with it), its pages load in headless Chromium, every public name's docstring has
an example, the code of the README, the getting-started page and the guide runs as pasted and
does what the text says, and every citation of a docs page in the package, the comparisons or
the docs resolves to a label that exists (the examples themselves are run by
tests/test_examples.py)."""

import inspect
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from browser import browser_check

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
EXAMPLES = sorted(p.stem for p in (DOCS / "examples").glob("plot_*.py"))


def _rst_python_blocks(page: str) -> list[str]:
    """The ``.. code-block:: python`` blocks of a docs page, dedented, in order."""
    text = (DOCS / page).read_text()
    blocks = re.findall(r"\.\. code-block:: python\n\n((?:   .*\n|\n)+)", text)
    return ["\n".join(line[3:] for line in block.splitlines()) for block in blocks]


def _run_blocks(blocks: list[str], name: str) -> dict:
    import matplotlib

    matplotlib.use("Agg")
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, name, "exec"), namespace)
    return namespace


def _build(out: Path, *, run_examples: bool) -> subprocess.CompletedProcess:
    """``sphinx-build -W --keep-going -b html docs out/html``, the gallery executed or not."""
    pytest.importorskip("sphinx")
    pytest.importorskip("numpydoc")
    pytest.importorskip("sphinx_gallery", reason="pip install -e '.[docs]' for sphinx-gallery")
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    if run_examples:
        env.pop("IDEOMOTOR_DOCS_SKIP_EXAMPLES", None)
    else:
        env["IDEOMOTOR_DOCS_SKIP_EXAMPLES"] = "1"
    return subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
         "-d", str(out / "doctrees"), str(DOCS), str(out / "html")],
        capture_output=True, text=True, env=env, timeout=1800)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The site built without executing the examples (their pages, no figures)."""
    out = tmp_path_factory.mktemp("site")
    return _build(out, run_examples=False), out / "html"


def test_docs_build_without_warnings(site):
    proc, html = site
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "ideomotor-ctrl" in (html / "index.html").read_text()
    assert (html / "generated" / "ideomotor_ctrl.IDRNN.html").exists()
    # the results page is read from the committed reports: each one is on it, by path
    results = (html / "results.html").read_text()
    for report in sorted((ROOT / "comparisons").glob("*/report.md")):
        assert report.relative_to(ROOT).as_posix() in results
    # the table of Algorithms 1-3 is included in the concepts page
    assert "Alg. 2 / 3, line 8" in (html / "concepts.html").read_text()
    # every example has its page, linked from the gallery's index, itself linked from the index
    gallery = (html / "auto_examples" / "index.html").read_text()
    for name in EXAMPLES:
        assert (html / "auto_examples" / f"{name}.html").exists(), name
        assert f"{name}.html" in gallery, name
    assert "auto_examples/index.html" in (html / "index.html").read_text()


# --- the pages in a browser --------------------------------------------------------------

def test_index_and_an_example_page_load_in_chromium(site, tmp_path):
    proc, html = site
    assert proc.returncode == 0, proc.stderr[-3000:]
    index = browser_check(html / "index.html", tmp_path)
    assert index["errors"] == [] and index["bad"] == [], index
    assert "ideomotor-ctrl" in index["title"] and index["text"] > 500, index
    example = browser_check(html / "auto_examples" / f"{EXAMPLES[0]}.html", tmp_path)
    assert example["errors"] == [] and example["bad"] == [], example
    assert example["text"] > 1000, example


@pytest.mark.slow
def test_docs_build_with_the_gallery_executed(tmp_path):
    # what .ci/run builds: every example executed, its figures on its page, no warning
    proc = _build(tmp_path, run_examples=True)
    assert proc.returncode == 0, proc.stderr[-5000:]
    html = tmp_path / "html"
    for name in EXAMPLES:
        page = (html / "auto_examples" / f"{name}.html").read_text()
        figures = re.findall(r'src="(\.\./_images/sphx_glr_[^"]+\.png)"', page)
        assert figures, f"{name}: no figure on its page"
        for figure in figures:
            assert (html / "auto_examples" / figure).resolve().stat().st_size > 5_000, figure
        assert "What to see" in page, name
    check = browser_check(html / "auto_examples" / f"{EXAMPLES[0]}.html", tmp_path)
    assert check["errors"] == [] and check["bad"] == [] and check["images"] >= 1, check
    assert all(w >= 400 and h >= 200 for w, h in check["sizes"] if w > 100), check
    index = browser_check(html / "index.html", tmp_path)
    assert index["errors"] == [] and index["bad"] == [], index


# --- every public name documented with an example -----------------------------------------

def _public_callables():
    """``(qualified name, object)`` of the classes and functions that ``ideomotor_ctrl``,
    ``ideomotor_ctrl.plants`` and ``ideomotor_ctrl.controllers`` export in ``__all__``."""
    import ideomotor_ctrl as ic

    found = []
    for module in (ic, ic.plants, ic.controllers):
        for name in module.__all__:
            obj = getattr(module, name)
            if inspect.isclass(obj) or inspect.isfunction(obj) or inspect.ismethod(obj):
                found.append((f"{module.__name__}.{name}", obj))
    return found


def _has_examples(obj) -> bool:
    return bool(re.search(r"^Examples\n-{3,}\n", inspect.getdoc(obj) or "", re.M))


def test_the_walk_finds_the_public_names():
    names = {name for name, _ in _public_callables()}
    assert {"ideomotor_ctrl.IDRNN", "ideomotor_ctrl.closed_loop",
            "ideomotor_ctrl.plants.from_iosystem", "ideomotor_ctrl.controllers.PID"} <= names
    assert not _has_examples(type("Bare", (), {"__doc__": "No example."}))


@pytest.mark.parametrize("name", [name for name, _ in _public_callables()])
def test_public_name_has_an_example(name):
    obj = dict(_public_callables())[name]
    assert _has_examples(obj), f"{name}: its docstring has no Examples section"


def test_getting_started_code_runs():
    namespace = _run_blocks(_rst_python_blocks("getting-started.rst"), "getting-started.rst")
    run = namespace["run"]  # the text: "finished, and well below 0.01"
    assert run.status == "finished" and namespace["error"] < 1e-3
    assert run.y.shape == run.u.shape == run.r.shape == (3000, 1)


def test_guide_code_runs():
    # the guide's blocks on the installed package, in order; those on studies/ are the next test's
    blocks = [b for b in _rst_python_blocks("guide.rst") if "studies." not in b]
    assert len(blocks) >= 5
    namespace: dict = {}
    import matplotlib

    matplotlib.use("Agg")
    runs, ctrls = [], []
    for block in blocks:
        exec(compile(block, "guide.rst", "exec"), namespace)
        runs.append(namespace["run"])
        ctrls.append(namespace["ctrl"])
    first, diagnosed, seen, delayed, dead_time = runs[:5]
    assert first.status == "finished" and first.mae(last=100) < 0.01
    assert diagnosed.signals["motor_gain"].shape[0] == 1000  # one row a tick
    assert seen.mae(last=100) < 0.01  # the output alone controlled, the state seen
    assert delayed.signals["reservoir"].shape == (1500, 100)
    assert ctrls[4].dead_time == 50  # for_plant took the plant's dead time
    assert dead_time.signals["future"].shape == (600, 1)
    # checkpoint and resume: the resumed half is the uncut run's, bit for bit
    assert np.array_equal(namespace["run"].y, namespace["whole"].y[400:])


def test_guide_studies_code_runs():
    # every block, the oracles of studies/ included, as a reader pastes them at the repository root
    pytest.importorskip("studies.oracles")
    namespace = _run_blocks(_rst_python_blocks("guide.rst"), "guide.rst")
    assert namespace["error"] < 1e-6  # the exact one-step inverse tracks this draw


def test_readme_code_runs():
    # the README's python blocks, in order, as a reader would paste them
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
    # per seed these depend on round-off (the BLAS kernel, its threads): count 6 seeds (6 of 6
    # each here); Algorithm 2 missed this plant before mu_a = 1e-4 bounded P_a, so count that
    # too with the old mu_a (0 of 6 here)
    for plant, kw, low, high in [(user_plant, {}, 5, 6), (wide, {}, 5, 6),
                                 (user_plant, {"delay": 0}, 5, 6),
                                 (wide, {"delay": 0}, 5, 6),
                                 (user_plant, {"delay": 0, "mu_a": 1e-10}, 0, 1)]:
        errors = [ic.simulate(plant, ic.IDRNN.for_plant(plant, seed=s, **kw),
                              ic.targets.sine(period=100), steps=2000).mae(last=100)
                  for s in range(6)]
        assert low <= sum(e < 0.01 for e in errors) <= high, (plant.u_max, kw, errors)


def _resolve(dotted: str):
    """The object ``ideomotor_ctrl.<dotted>`` names (the prefix ``ideomotor_ctrl.`` optional)."""
    import importlib

    parts = dotted.removeprefix("ideomotor_ctrl.").split(".")
    for cut in range(len(parts), -1, -1):
        try:
            obj = importlib.import_module(".".join(["ideomotor_ctrl", *parts[:cut]]))
        except ModuleNotFoundError:
            continue
        for name in parts[cut:]:
            obj = getattr(obj, name)
        return obj
    raise AssertionError(dotted)


def test_the_algorithm_lines_table_names_functions_that_exist():
    # the table of Algorithms 1-3 names, for each line, functions of the package as it is
    text = (DOCS / "algorithm-lines.rst").read_text()
    rows = re.findall(r"^   \* - (.+)\n     - (.+)\n     - (.+)$", text, re.M)
    lines = [row[0] for row in rows]
    for line in ("Alg. 1, line 1", "Alg. 2 / 3, line 8", "Alg. 2 line 16, Alg. 3 line 19"):
        assert line in lines
    names = [name for row in rows[1:] for name in re.findall(r"``([\w.]+)``", row[2])]
    assert len(names) >= 13
    for name in names:
        if "." in name:  # a dotted name is a module, function or method; a bare one a signal
            assert _resolve(name) is not None, name


# --- citations ---------------------------------------------------------------------------

_CITING = [ROOT / "ideomotor_ctrl", ROOT / "comparisons", ROOT / "studies", ROOT / "tests",
           ROOT / "benchmarks", ROOT / "docs" / "history", ROOT / "docs" / "examples",
           ROOT / "README.md"]
_TEXT = {".py", ".md", ".toml", ".rst", ".txt", ".html", ".json", ".csv"}


def _citing_texts():
    for place in _CITING:
        files = [place] if place.is_file() else sorted(place.rglob("*")) if place.exists() else []
        for path in files:
            if path.is_file() and path.suffix in _TEXT:
                yield path, path.read_text(encoding="utf-8", errors="replace")
    for path in sorted(DOCS.glob("*.rst")):
        yield path, path.read_text(encoding="utf-8")


def _numbers(text: str) -> list[int]:
    """``3``, ``1 and 2``, ``3, 4 and 6``, ``8-9``: every number of a cited list."""
    found = []
    for a, b in re.findall(r"(\d+)(?:\s*-\s*(\d+))?", text):
        found += range(int(a), int(b or a) + 1)
    return found


_LIST = r"(\d+(?:\s*-\s*\d+)?(?:\s*(?:,|and)\s*\d+(?:\s*-\s*\d+)?)*)"


def cited_labels(text: str) -> set[str]:
    """The docs labels a text cites: "reading N" of docs/readings.rst, "section N" of
    docs/plants.rst and ``design-*`` of docs/design.rst, the pages of this repository a user
    can read."""
    labels = set()
    flat = " ".join(text.split())
    if "readings.rst" in flat or "reading-" in flat:
        for group in re.findall(r"\breadings?[\s-]+" + _LIST, flat):
            labels |= {f"reading-{n}" for n in _numbers(group)}
    for group in re.findall(r"plants\.rst,? (?:sections?\s+)?" + _LIST, flat):
        labels |= {f"plants-{n}" for n in _numbers(group)}
    labels |= {f"plants-{n}" for n in re.findall(r"\bplants-(\d+)", flat)}
    if "design.rst" in flat or ":ref:`design-" in flat:
        labels |= set(re.findall(r"\b(design-[a-z]+(?:-[a-z]+)*)", flat))
    return labels


def defined_labels() -> set[str]:
    labels = set()
    for path in DOCS.glob("*.rst"):
        labels |= set(re.findall(r"^\.\. _([\w-]+):\s*$", path.read_text(), re.M))
    return labels


_REPO_PATH = re.compile(
    r"``((?:comparisons|docs|studies|tests|benchmarks|ideomotor_ctrl)/[^`\s]*)``")


def test_every_repository_path_the_docs_name_exists():
    # a page that names a table, a study or a module by its path points to a file that is there
    missing = {}
    for page in sorted(DOCS.glob("*.rst")):
        for path in _REPO_PATH.findall(page.read_text()):
            if not (ROOT / path).exists():
                missing.setdefault(path, []).append(page.name)
    assert not missing, missing


def test_citation_forms_are_recognised():
    cited = cited_labels("the paper's reading 9 (docs/readings.rst); readings 1 and 2;"
                         " readings 5, 6 and 8-9; docs/plants.rst section 3;"
                         " docs/plants.rst sections 1 and 2; docs/design.rst, design-rules")
    assert cited == {"reading-9", "reading-1", "reading-2", "reading-5", "reading-6",
                     "reading-8", "plants-3", "plants-1", "plants-2",
                     "design-rules"}


#: The team's notes, kept outside this repository: a user cannot follow a citation of them.
_OUTSIDE = re.compile(r"\b(?:PAPER-NOTES|PLANTS|DESIGN)(?:\.md\b|,? (?:items?|sections?) \d)")


def test_no_text_cites_the_teams_notes_outside_the_repository():
    here = Path(__file__).resolve()
    citing = {path.relative_to(ROOT).as_posix(): _OUTSIDE.findall(text)
              for path, text in _citing_texts() if path.resolve() != here}
    assert _OUTSIDE.search("see PLANTS section 2") and _OUTSIDE.search("PAPER-NOTES.md")
    assert not _OUTSIDE.search("_PLANTS = Registry('plant')")
    assert not {path: found for path, found in citing.items() if found}


def test_every_cited_docs_label_exists():
    defined = defined_labels()
    assert {f"reading-{n}" for n in range(1, 13)} <= defined
    assert {f"plants-{n}" for n in range(1, 8)} <= defined
    missing, cited_somewhere = {}, set()
    for path, text in _citing_texts():
        cited = cited_labels(text)
        cited_somewhere |= cited
        for label in sorted(cited - defined):
            missing.setdefault(label, []).append(path.relative_to(ROOT).as_posix())
    assert cited_somewhere, "no citation found: the patterns no longer match the sources"
    assert not missing, missing

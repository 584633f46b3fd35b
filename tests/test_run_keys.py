"""A run's key is its resolved parameters, the package version and the numerics version: never
the bytes of the source."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import ideomotor_ctrl
from ideomotor_ctrl import controllers
from ideomotor_ctrl.compare import keys, loads
from ideomotor_ctrl.controllers.pid import PID
from ideomotor_ctrl.registry import Registry

PACKAGE = Path(ideomotor_ctrl.__file__).resolve().parent

KEYS_OF_DEFAULT = """
import json
import ideomotor_ctrl
from ideomotor_ctrl.compare import find, load
tasks = load(find(None), check=False).tasks()
print(json.dumps({"file": ideomotor_ctrl.__file__,
                  "keys": {t["key"]: t["config_hash"] for t in tasks}}))
"""


def _keys_in(tree: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", KEYS_OF_DEFAULT], cwd=tree, text=True,
                         capture_output=True, timeout=120,
                         env={"PYTHONPATH": str(tree), "PATH": "", "OPENBLAS_NUM_THREADS": "1"})
    assert out.returncode == 0, out.stderr
    found = json.loads(out.stdout)
    assert Path(found["file"]).resolve().is_relative_to(tree.resolve())  # the copy, not ours
    return found["keys"]


def test_a_docstring_and_comment_edit_leaves_every_key_unchanged(tmp_path):
    """The package copied twice; in one copy a module's docstring and a comment are edited.
    The embedded default scenario's keys, computed in a fresh process in each tree, agree."""
    trees = []
    for name in ("before", "after"):
        shutil.copytree(PACKAGE, tmp_path / name / "ideomotor_ctrl",
                        ignore=shutil.ignore_patterns("__pycache__"))
        trees.append(tmp_path / name)
    edited = trees[1] / "ideomotor_ctrl" / "controllers" / "pid.py"
    text = edited.read_text()
    edited.write_text(text.replace('"""', '"""Edited docstring. ', 1) + "\n# a comment\n")
    assert edited.read_text() != text
    before, after = _keys_in(trees[0]), _keys_in(trees[1])
    assert before and before == after


def _toy(seed=None, gain=2.0, *, offset=0.0):
    return PID(kp=gain + offset)


TOY = """
[scenario]
name = "toy"
steps = 20
seeds = 2
[[plants]]
name = "linear-oscillator"
[[controllers]]
name = "toy"
params = {params}
"""


@pytest.fixture
def toy(monkeypatch):
    """A registered toy controller (removed again after the test)."""
    reg = controllers.register.__self__

    def register(resolve=None):
        monkeypatch.setitem(reg._entries, "toy", (_toy, "a toy"))
        monkeypatch.setitem(reg._resolvers, "toy", resolve)

    return register


def _hashes(params: str) -> list[str]:
    return [t["config_hash"] for t in loads(TOY.format(params=params)).tasks()]


def test_without_resolve_the_signature_defaults_are_the_resolved_parameters(toy):
    toy()
    task = loads(TOY.format(params="{}")).tasks()[0]
    assert task["controller"]["resolved"] == {"gain": 2.0, "offset": 0.0}
    assert _hashes("{}") == _hashes("{ gain = 2.0 }")  # a default given or left out
    assert _hashes("{}") != _hashes("{ gain = 3.0 }")
    assert len(set(_hashes("{}"))) == 2  # one per seed


def test_a_registered_resolve_decides_what_the_key_sees(toy):
    """A resolve callable sees the given parameters and the plant; what it returns is the key."""
    seen = []

    def resolve(params, plant):
        seen.append(plant.name)
        return {"gain": params.get("gain", 2.0), "plant_outputs": plant.n_y}

    toy(resolve)
    given = TOY.replace('"toy"\nparams', '"toy"\nplant_arg = "plant"\nparams')
    task = loads(given.format(params="{ offset = 1.0 }"), check=False).tasks()[0]
    assert task["controller"]["resolved"] == {"gain": 2.0, "plant_outputs": 1}
    assert seen and set(seen) == {"linear-oscillator"}
    hashes = [[t["config_hash"] for t in loads(given.format(params=p), check=False).tasks()]
              for p in ("{ offset = 1.0 }", "{ offset = 5.0 }", "{ gain = 1.0 }")]
    assert hashes[0] == hashes[1] != hashes[2]  # the resolver ignores offset


def test_labels_do_not_count_but_versions_do(toy, monkeypatch):
    toy()
    task = loads(TOY.format(params="{}")).tasks()[0]
    h = keys.config_hash(task)
    renamed = json.loads(json.dumps(task))
    renamed["controller"]["label"] = renamed["plant"]["label"] = "other"
    assert keys.config_hash(renamed) == h
    monkeypatch.setattr(keys, "NUMERICS_VERSION", keys.NUMERICS_VERSION + 1)
    assert keys.config_hash(task) != h
    monkeypatch.undo()
    monkeypatch.setattr(keys, "__version__", "99.0")
    assert keys.config_hash(task) != h
    monkeypatch.undo()
    name = task["controller"]["name"]
    assert name not in keys.CONTROLLER_NUMERICS  # at 0: nothing added to the hash
    monkeypatch.setitem(keys.CONTROLLER_NUMERICS, "another", 5)
    assert keys.config_hash(task) == h  # another controller's version leaves this key alone
    monkeypatch.setitem(keys.CONTROLLER_NUMERICS, name, 1)
    assert keys.config_hash(task) != h  # its own does not


def test_registry_resolve_rejects_a_resolver_that_is_no_callable_or_returns_no_dict():
    reg = Registry("widget")
    with pytest.raises(TypeError, match="resolve=3"):
        reg.register("w", lambda seed=None: None, resolve=3)
    reg.register("w", lambda seed=None, size=1, **p: None, resolve=lambda p, plant: [1])
    with pytest.raises(TypeError, match="returned list"):
        reg.resolve("w", {})
    reg.register("v", lambda seed=None, plant=None, size=1, **p: None)
    assert reg.resolve("v", {"extra": 2}) == {"size": 1, "extra": 2}


def test_the_resolver_sees_the_plant_only_where_the_factory_is_given_it(toy):
    seen = []
    toy(lambda params, plant: seen.append(plant) or dict(params))
    loads(TOY.format(params="{}")).tasks()
    assert seen[-1] is None  # _toy declares no plant keyword
    loads(TOY.format(params="{}").replace('"toy"\nparams', '"toy"\nplant_arg = "gain"\nparams'),
          check=False).tasks()
    assert seen[-1] is not None and seen[-1].name == "linear-oscillator"


def test_idrnn_from_dra_resolves_its_idrnn_as_the_registry_resolves_idrnn(monkeypatch):
    """Wire a resolver into ``idrnn`` and the initialised IDRNN's key follows it."""
    reg = controllers.register.__self__
    text = """
[scenario]
name = "h"
steps = 10
seeds = 1
[[plants]]
name = "heating-tank"
[[controllers]]
name = "idrnn-from-dra"
streams = { teacher_seed = 1 }
params = { delay = 20, ticks = 500 }
"""
    resolved = loads(text, check=False).tasks()[0]["controller"]["resolved"]
    assert resolved["ticks"] == 500 and resolved["washout"] == 100 and resolved["delay"] == 20
    assert "teacher_seed" not in resolved and "reference" not in resolved
    monkeypatch.setitem(reg._resolvers, "idrnn", lambda p, plant: p | {"n_r": 100,
                                                                     "plant": repr(plant)})
    resolved = loads(text, check=False).tasks()[0]["controller"]["resolved"]
    assert resolved["n_r"] == 100 and resolved["ticks"] == 500

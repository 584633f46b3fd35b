"""Scenario files: validated on load, with the file, the key and the reason in every error."""

from __future__ import annotations

from pathlib import Path

import pytest
from compare_helpers import TINY, tiny

from ideomotor_ctrl.compare import ScenarioError, available, find, load, loads

ROOT = Path(__file__).resolve().parents[1]
BASE = TINY.format(name="t", steps=50, seeds=2, n_r=10, steps2=60)


def test_tasks_are_the_cross_product_with_per_plant_params(tmp_path):
    sc = load(tiny(tmp_path, seeds=3))
    tasks = sc.tasks()
    assert len(tasks) == 2 * 2 * 3
    assert len({t["key"] for t in tasks}) == len(tasks)
    lin = [t for t in tasks if t["plant"]["label"] == "linear-oscillator"
           and t["controller"]["label"] == "idrnn-small"]
    assert all(t["controller"]["params"] == {"n_r": 20, "warmup": 20, "delay": 5} for t in lin)
    conv = [t for t in tasks if t["plant"]["label"] == "rnn-converging"]
    assert all("delay" not in t["controller"]["params"] for t in conv)
    assert {t["metrics"]["window"] for t in lin} == {60}
    assert {t["metrics"]["window"] for t in conv} == {0}
    # the configuration hash follows what fixes the numbers, not the key
    assert len({t["config_hash"] for t in tasks}) == len(tasks)


@pytest.mark.parametrize("old, new, key, reason", [
    ('name = "rnn-converging"', 'name = "rnn-nope"', "[[plants]][0].name",
     "unknown plant 'rnn-nope': choose one of"),
    ('name = "idrnn"', 'name = "magic"', "[[controllers]][0].name",
     "unknown controller 'magic': choose one of"),
    ("steps = 50", 'steps = "many"', "[scenario].steps", "must be an integer >= 1"),
    ("seeds = 2", "seeds = 0", "[scenario].seeds", "must be >= 1"),
    ("last = 50", "last = 50\nwindw = 3", "[metrics].windw", "unknown key"),
    ("n_r = 10, warmup = 20", "n_r = -3", "[[controllers]][0].params (idrnn-small on",
     "n_r=-3 is out of range"),
    ("n_r = 10, warmup = 20", "n_rr = 3", "[[controllers]][0].params",
     "unexpected keyword argument 'n_rr'"),
    ("[controllers.per_plant.linear-oscillator]", "[controllers.per_plant.linear-osc]",
     "[[controllers]][0].per_plant.linear-osc", "no plant has this label"),
    ('label = "literal-small"', 'label = "idrnn-small"', "[[controllers]]", "used twice"),
    ('label = "literal-small"', 'label = "a b"', "[[controllers]][1].label",
     "letters, digits"),
    ("[metrics]", '[metrics]\nprimary = "index_final"', "[metrics].primary", "is not computed"),
    ("last = 50", "last = 50\nsettle = 1", "[[plants]][0].metrics.settle",
     "leaves no window of last=50 ticks (delay 0) in a 50-tick run: allowed 0 (off) to 0"),
    ("last = 50", "last = 50\nburst_factor = 0.5", "[metrics].burst_factor",
     "must be a number >= 1"),
    ('description = "test scenario"', 'reference = { kind = "sine", period = -1 }',
     "[scenario].reference", "period=-1"),
    ('description = "test scenario"', 'reference = { kind = "square" }',
     "[scenario].reference.kind", "choose one of"),
])
def test_bad_input_names_file_key_and_reason(old, new, key, reason):
    assert old in BASE
    with pytest.raises(ScenarioError) as err:
        loads(BASE.replace(old, new, 1), source="my.toml")
    msg = str(err.value)
    assert msg.startswith(f"my.toml: {key}"), msg
    assert reason in msg, msg


def test_unknown_names_list_what_exists():
    with pytest.raises(ScenarioError, match=r"'rnn-converging'.*'rnn-delayed'"):
        loads(BASE.replace('name = "rnn-converging"', 'name = "nope"'), source="x.toml")


def test_invalid_toml_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="x.toml: not valid TOML"):
        loads("[scenario\n", source="x.toml")
    with pytest.raises(ScenarioError, match="cannot read"):
        load(tmp_path / "absent.toml")
    with pytest.raises(ScenarioError, match="unknown: choose one of"):
        find("no-such-scenario", folder=tmp_path)


def test_repository_scenarios_are_valid():
    """Every committed scenario parses; those whose names are all registered load fully."""
    files = sorted((ROOT / "comparisons").glob("*.toml"))
    assert {"random-networks", "heating-tank", "everything"} <= {f.stem for f in files}
    for f in files:
        load(f, check=False)
    load(ROOT / "comparisons" / "random-networks.toml")
    sc = load(find(None))  # the embedded default
    assert sc.name == "default" and "default" in available(ROOT / "comparisons")


def test_the_compare_modules_import_each_other_without_a_circle():
    """Every import inside ``compare/`` (at module level or in a function) runs one way."""
    import ast

    import ideomotor_ctrl.compare as compare

    folder = Path(compare.__file__).parent
    graph = {}
    for path in folder.glob("*.py"):
        deps = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                deps |= {node.module} if node.module else {a.name for a in node.names}
        graph[path.stem] = {d.split(".")[0] for d in deps} - {path.stem}
    order, seen = [], set()

    def visit(name, stack=()):
        assert name not in stack, f"import circle: {' -> '.join(stack + (name,))}"
        if name in seen or name not in graph:
            return
        for dep in sorted(graph[name]):
            visit(dep, stack + (name,))
        seen.add(name)
        order.append(name)

    for name in sorted(graph):
        visit(name)
    assert "scenario" not in graph["runner"] and "runner" not in graph["scenario"]


def test_one_seed_on_runs_a_deterministic_controller_once_on_a_plant_without_a_draw():
    from ideomotor_ctrl.compare.scenario import ScenarioError, loads

    text = """
[scenario]
name = "o"
steps = 60
seeds = 3
[[plants]]
name = "rnn-converging"
[[plants]]
name = "first-order-lag"
[[controllers]]
name = "pid"
one_seed_on = ["first-order-lag"]
"""
    tasks = loads(text).tasks()
    seeds = {(t["plant"]["label"], t["seed"]) for t in tasks}
    assert seeds == {("rnn-converging", 0), ("rnn-converging", 1), ("rnn-converging", 2),
                     ("first-order-lag", 0)}
    with pytest.raises(ScenarioError, match="one_seed_on: 'tank' is no plant label"):
        loads(text.replace('["first-order-lag"]', '["tank"]'))


def test_the_standings_subject_and_peers_must_be_controllers_of_the_scenario():
    from ideomotor_ctrl.compare.scenario import ScenarioError, loads

    text = """
[scenario]
name = "s"
steps = 60
seeds = 1
[report]
subject = "b"
against = ["a"]
[[plants]]
name = "rnn-converging"
[[controllers]]
name = "pid"
label = "a"
[[controllers]]
name = "pid"
label = "b"
"""
    assert loads(text).report["subject"] == "b"
    with pytest.raises(ScenarioError, match=r"\[report\].against: 'c' is no controller label"):
        loads(text.replace('against = ["a"]', 'against = ["c"]'))

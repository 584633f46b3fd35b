"""The tables committed under comparisons/ are the ones the code would make now.

A change of a default, a preset or (for the compares) of any source leaves a committed table
stale until its command is run again; these tests name the table and the command.  They read
the committed files and rebuild controllers only: nothing here runs a simulation.
"""

import csv
import json
from pathlib import Path

import pytest

from ideomotor_ctrl.compare import scenario
from ideomotor_ctrl.experiments import heating_tank, paper_random, quality

ROOT = Path(__file__).resolve().parents[1] / "comparisons"
COMPARES = sorted(p.parent.name for p in ROOT.glob("*/scenario.json"))


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_every_compare_and_experiment_folder_is_checked():
    assert set(COMPARES) == {"default", "heating-tank", "random-networks"}
    assert (ROOT / "quality" / "runs.csv").exists()


@pytest.mark.parametrize("name", COMPARES)
def test_committed_compare_was_made_by_this_code(name):
    stored = json.loads((ROOT / name / "scenario.json").read_text())
    path = scenario.find(None if name == "default" else name, folder=ROOT)
    assert scenario.load(path).fingerprint == stored["fingerprint"], (
        f"comparisons/{name} is stale: run `ideomotor-ctrl compare "
        f"{'' if name == 'default' else name} --jobs 2` and commit it")
    assert not Path(stored["source"]).is_absolute(), "a machine's path in a committed file"


def test_committed_quality_runs_were_made_with_the_parameters_of_now():
    rows = _rows(ROOT / "quality" / "runs.csv")
    assert len({(r["controller"], r["plant"]) for r in rows}) > 100
    stale = quality.stale(rows)
    assert not stale, (f"comparisons/quality is stale for (variant, plant) {stale[:5]}: run "
                       "`ideomotor-ctrl reproduce quality --seeds 100`")


def test_committed_random_networks_runs_were_made_with_the_parameters_of_now():
    rows = _rows(ROOT / "paper" / "random-networks-runs.csv")
    assert {r["controller"] for r in rows} == {s.label for s in paper_random.CONTROLLER_SPECS}
    assert not paper_random.stale(rows), "run `ideomotor-ctrl reproduce random-networks`"


def test_committed_heating_tank_runs_were_made_with_the_parameters_of_now():
    rows = _rows(ROOT / "heating-tank" / "paper-experiment-runs.csv")
    assert {r["controller"] for r in rows} == {s.label for s in heating_tank.specs()}
    assert not heating_tank.stale(rows), "run `ideomotor-ctrl reproduce heating-tank --seeds 12`"


def test_a_changed_default_makes_a_stored_run_stale(monkeypatch):
    case = paper_random.CASES[0]
    spec = paper_random.CONTROLLER_SPECS[0]
    row = {"plant": case.plant, "controller": spec.label, "seed": "0",
           "fingerprint": paper_random.setup(case, spec, 0)[2]}
    assert paper_random.stale([row]) == []
    from ideomotor_ctrl.controllers import presets

    monkeypatch.setitem(presets.BY_ALGORITHM["instantaneous"], "tau", 0.2)
    assert paper_random.stale([row]) == [(case.plant, spec.label)]
    assert quality.stale([{"controller": "default", "plant": case.plant, "settings": "x"},
                          {"controller": "gone", "plant": case.plant}]) == [
        ("default", case.plant), ("gone", case.plant)]

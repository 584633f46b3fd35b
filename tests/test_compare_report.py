"""The report: self-contained HTML that headless Chromium renders with every figure loaded and
no console error; Markdown and CSVs; the ``list`` and ``run`` commands."""

from __future__ import annotations

import csv
import json
import re

import pytest
from browser import browser_check
from compare_helpers import tiny

from ideomotor_ctrl.cli import main
from ideomotor_ctrl.compare import load, run_scenario


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    sc = load(tiny(tmp, steps=120, seeds=3, n_r=20, steps2=150))
    res = run_scenario(sc, tmp / "out", command="pytest")
    return sc, tmp / "out", res


def test_report_files_and_tables(report):
    sc, out, res = report
    names = {p.name for p in res.files}
    assert {"report.html", "report.md", "runs.csv", "summary.csv", "settings.csv",
            "keys.csv"} <= names
    assert "timings.csv" not in names and (out / "runs" / "timings.csv").exists()
    with open(out / "runs.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == len(sc.tasks())
    with open(out / "summary.csv") as fh:
        summary = list(csv.DictReader(fh))
    assert len(summary) == 4 and {r["metric"] for r in summary} == {"mae_last"}
    for r in summary:  # the summary is the statistics of the runs table
        vals = sorted(float(x["mae_last"]) for x in rows
                      if x["plant"] == r["plant"] and x["controller"] == r["controller"])
        assert float(r["median"]) == vals[1]
        assert float(r["frac<0.05"]) == sum(v < 0.05 for v in vals) / 3
        assert float(r["diverged"]) == sum(v == float("inf") for v in vals) / 3
        # failed: diverged, or an error above the sine's amplitude (1)
        assert float(r["failed"]) == sum(not v <= 1.0 for v in vals) / 3
    lin = [x for x in rows if x["plant"] == "linear-oscillator"]
    assert all("index_final" in x and x["index_final"] != "" for x in lin)
    md = (out / "report.md").read_text()
    for fig in re.findall(r"\]\((figures/[^)]+)\)", md):
        assert (out / fig).stat().st_size > 1000
    assert md.count("![") == 4 and "Fig. 2" in md
    html = (out / "report.html").read_text()
    assert html.count('src="data:image/png;base64,') == 4
    assert "http://" not in html and "https://" not in html   # readable offline
    settings = list(csv.reader(open(out / "settings.csv")))
    assert settings[0][:2] == ["controller", "plant"] and len(settings) == 5
    recorded = json.loads(settings[2][4])["params"]   # as the controller reported itself
    assert settings[2][:2] == ["idrnn-small", "linear-oscillator"]
    assert recorded["n_r"] == 20 and recorded["preview"] == 5


def test_report_renders_in_headless_chromium(report, tmp_path):
    _, out, _ = report
    check = browser_check(out / "report.html", tmp_path, "report")
    assert check["images"] == 4 and check["bad"] == [], check
    assert all(w >= 400 and h >= 200 for w, h in check["sizes"]), check
    assert check["errors"] == [] and check["console"] == [], check


def test_list_and_run_commands(tmp_path, capsys):
    assert main(["list", "--folder", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "rnn-delayed" in text and "idrnn-paper-literal" in text and "default" in text
    assert main(["run", "rnn-converging", "idrnn", "--steps", "80", "--seed", "2", "--out",
                 str(tmp_path), "-p", "n_r=15"]) == 0
    text = capsys.readouterr().out
    assert "rnn-converging--idrnn--seed0002: finished after 80 ticks" in text
    stem = "rnn-converging--idrnn--seed0002--"  # and the configuration's hash
    assert next(tmp_path.glob(f"{stem}*.png")).stat().st_size > 1000
    assert next(tmp_path.glob(f"{stem}*.npz")).exists()
    assert main(["run", "rnn-converging", "idrnn", "--steps", "80", "--seed", "2", "--out",
                 str(tmp_path), "-p", "n_r=15", "--reference", "constant", "-r",
                 "value=0.5"]) == 0
    assert len(list(tmp_path.glob(f"{stem}*.npz"))) == 2  # another reference: another file
    assert main(["run", "rnn-converging", "idrnn", "--out", str(tmp_path), "--reference",
                 "ramp"]) == 2
    assert "kind 'ramp' needs ['start', 'stop', 'duration']" in capsys.readouterr().err
    assert main(["list", "--folder", str(tmp_path / "none")]) == 2
    assert "is not a folder" in capsys.readouterr().err
    assert main(["run", "rnn-nope", "idrnn", "--out", str(tmp_path)]) == 2
    assert "choose one of" in capsys.readouterr().err


def test_report_names_scenario_files_without_this_machines_absolute_paths(tmp_path, monkeypatch):
    from ideomotor_ctrl.compare.scenario import find
    from ideomotor_ctrl.compare.scenario import shown as _shown

    assert _shown(str(find(None))) == "embedded ideomotor_ctrl/scenarios/default.toml"
    monkeypatch.chdir(tmp_path)
    (tmp_path / "comparisons").mkdir()
    assert _shown(str(tmp_path / "comparisons" / "x.toml")) == "comparisons/x.toml"
    package_side = find(None).parents[2] / "comparisons" / "x.toml"  # beside an editable install
    monkeypatch.chdir(package_side.parents[1])
    assert _shown(str(package_side)) == "comparisons/x.toml"


def test_the_burst_column_counts_the_runs_ending_tracked_that_burst(tmp_path):
    path = tmp_path / "settled.toml"
    path.write_text('[scenario]\nname = "settled"\nsteps = 400\nseeds = 3\n'
                    '[metrics]\nlast = 50\nsettle = 150\nburst_factor = 2\nsuccess = [0.05]\n'
                    '[[plants]]\nname = "rnn-converging"\n'
                    '[[controllers]]\nname = "idrnn"\n'
                    'params = { n_r = 20, warmup = 20, integral_gain = 0.0 }\n')  # both kinds
    out = tmp_path / "out"
    run_scenario(load(path), out, command="pytest")
    runs = list(csv.DictReader(open(out / "runs.csv")))
    ended = [float(r["mae_last"]) < 0.05 for r in runs]
    burst = [e and float(r["worst_window"]) > 2 * 0.05 for e, r in zip(ended, runs, strict=True)]
    assert 0 < sum(burst) < sum(ended)  # both kinds among the runs ending tracked
    (row,) = csv.DictReader(open(out / "summary.csv"))
    assert (row["burst"], row["burst_of"]) == (str(sum(burst)), str(sum(ended)))
    md = (out / "report.md").read_text()
    assert "| failed | burst |" in md and f"| {sum(burst)} of {sum(ended)} |" in md
    assert "over some 50 ticks from tick 150 on was above 2 x 0.05" in md

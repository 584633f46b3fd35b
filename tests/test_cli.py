"""The command line: ``compare --check`` tells fresh reports from stale ones, ``reproduce`` is
``compare``, and the parser reaches every command module directly."""

from pathlib import Path

import pytest
from compare_helpers import tiny

from ideomotor_ctrl import cli


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """A working directory with ``comparisons/tiny.toml`` and its report."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "comparisons").mkdir()
    tiny(tmp_path / "comparisons", steps=50, seeds=1, n_r=10)
    assert cli.main(["compare", "tiny", "--out", "comparisons/tiny"]) == 0
    return tmp_path


def test_check_tells_a_fresh_report_from_a_stale_one(folder, capsys):
    capsys.readouterr()
    assert cli.main(["compare", "--check"]) == 0
    assert "tiny: fresh" in capsys.readouterr().out
    path = folder / "comparisons" / "tiny.toml"
    path.write_text("# a comment changes no run\n" + path.read_text())
    assert cli.main(["compare", "--check", "tiny"]) == 0
    path.write_text(path.read_text().replace("warmup = 20", "warmup = 21"))
    assert cli.main(["compare", "--check", "tiny"]) == 1
    out = capsys.readouterr().out
    assert "tiny: stale: 2 of 4 runs changed" in out and "--idrnn-small--seed0000" in out


def test_check_counts_a_report_without_keys_as_stale_and_names_unknown_scenarios(folder,
                                                                                 capsys):
    (folder / "comparisons" / "tiny" / "keys.csv").unlink()
    assert cli.main(["compare", "--check"]) == 1
    assert cli.main(["compare", "--check", "nope"]) == 2
    assert "scenario 'nope' is unknown" in capsys.readouterr().err


def test_check_reads_the_report_of_out_and_refuses_options_that_would_do_nothing(folder,
                                                                                   capsys):
    assert cli.main(["compare", "tiny", "--out", "elsewhere"]) == 0
    capsys.readouterr()
    assert cli.main(["compare", "--check", "tiny", "--out", "elsewhere"]) == 0
    assert "tiny: fresh (elsewhere)" in capsys.readouterr().out
    assert cli.main(["compare", "--check", "tiny", "--out", "nowhere"]) == 1
    assert "tiny: no committed report: nowhere does not exist" in capsys.readouterr().out
    assert cli.main(["compare", "--check", "--out", "elsewhere"]) == 2
    assert "checked against one scenario, not 0" in capsys.readouterr().err
    assert cli.main(["compare", "--check", "tiny", "--jobs", "2", "--seeds", "1"]) == 2
    assert "--check runs nothing, so --jobs, --seeds would do nothing" in capsys.readouterr().err


def test_reproduce_is_compare(folder):
    assert cli.main(["reproduce", "tiny", "--out", "again"]) == 0
    a = (folder / "comparisons" / "tiny" / "runs.csv").read_text()
    assert a == (folder / "again" / "runs.csv").read_text()
    assert not list((folder / "comparisons" / "tiny").glob("timings.csv"))


def test_compare_writes_to_results_unless_told_where(folder):
    """The main job leaves the committed reports alone: its default folder is results/."""
    committed = folder / "comparisons" / "tiny" / "runs.csv"
    before = committed.stat().st_mtime_ns
    assert cli.main(["compare", "tiny"]) == 0
    assert (folder / "results" / "tiny" / "runs.csv").read_text() == committed.read_text()
    assert committed.stat().st_mtime_ns == before


def test_the_parser_has_every_command_and_one_scenario_to_run():
    parser = cli.build_parser()
    for command in ("compare", "reproduce", "list", "run", "tune"):
        assert parser.parse_args([command] + (["x", "y"] if command == "run" else
                                              ["x"] if command == "tune" else []))
    assert cli.main(["compare", "a", "b"]) == 2


def test_no_module_of_the_package_starts_worker_processes_but_the_executors():
    root = Path(cli.__file__).parent
    starters = [p.relative_to(root).as_posix() for p in root.rglob("*.py")
                if any(w in p.read_text() for w in ("ProcessPoolExecutor", "get_context",
                                                    "import multiprocessing"))]
    assert starters == ["compare/executors.py"]


def test_a_warning_prints_as_one_line_of_the_command(tmp_path, capsys):
    # a dead time one tick short of the plant's: for_plant warns, the run goes on
    assert cli.main(["run", "rnn-delayed", "idrnn", "-p", "dead_time=49", "--steps", "10",
                     "--out", str(tmp_path / "out")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert [line for line in err if "dead_time=49" in line] == [
        "ideomotor-ctrl: warning: IDRNN.for_plant: dead_time=49 on rnn-delayed, whose input is "
        "delayed 50 ticks: Algorithm 2 through the dead time needs the plant's to the tick; "
        "pass dead_time=50"]
    assert not [line for line in err if "return cls.for_plant" in line]  # no source line

"""A run folder: the files flexarm's own commands add count as flexarm's outputs (spec/CLI.md
"Publishing output"), and the folder says what ran (its scenario, the overrides, the version)."""

import json
import subprocess
import sys

import pytest

from flexarm.io import OUTPUT_FILES, check_output_folder, is_output_name


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "flexarm", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize("name", ["report.html", "analysis.json", "analysis.txt", "scenario.toml", "scenario.json",
                                  "analysis_step.png"])
def test_the_files_of_flexarms_other_commands_are_its_outputs(tmp_path, name):
    assert is_output_name(name)
    (tmp_path / name).write_text("x")
    check_output_folder(tmp_path)  # no error


def test_a_stranger_file_is_still_refused(tmp_path):
    from flexarm.io import OutputFolderError

    assert not is_output_name("report.htm") and "notes.txt" not in OUTPUT_FILES
    (tmp_path / "report.html.bak").write_text("x")
    with pytest.raises(OutputFolderError, match="not flexarm's outputs"):
        check_output_folder(tmp_path)


def test_run_report_analyze_then_run_again_into_the_same_folder(tmp_path):
    short = ("--no-plots",)
    assert _cli("run", *short, "--out", "res", cwd=tmp_path).returncode == 0
    p = _cli("report", "res", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    p = _cli("analyze", "res", "--out", "res", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert {"report.html", "analysis.json", "analysis.txt"} <= {x.name for x in (tmp_path / "res").iterdir()}
    p = _cli("run", *short, "--out", "res", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    # the folder is replaced whole: the report of the previous run does not outlive it
    assert not (tmp_path / "res" / "report.html").exists() and (tmp_path / "res" / "trace.csv").is_file()

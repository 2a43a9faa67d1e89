"""A run folder: the files flexarm's own commands add count as flexarm's outputs (spec/CLI.md
"Publishing output"), and the folder says what ran (its scenario, the overrides, the version)."""

import json
import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

from flexarm.cli import source_commit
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


def test_a_run_keeps_its_scenario_overrides_version_and_command(tmp_path):
    import flexarm

    p = _cli("run", "--set", "plant.stiffness=10", "--set", " adaptation.gamma_J = 2", "--out", "k10", "--no-plots",
             cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "overrides           plant.stiffness=10 adaptation.gamma_J = 2" in p.stdout
    run = tmp_path / "k10"
    want = flexarm.load_scenario("benchmark", {"plant.stiffness": 10, "adaptation.gamma_J": 2}).to_dict()
    assert flexarm.load_scenario(run / "scenario.toml").to_dict() == want
    assert json.loads((run / "scenario.json").read_text(encoding="utf-8")) == want
    prov = json.loads((run / "summary.json").read_text(encoding="utf-8"))["provenance"]
    assert prov == {"scenario": "benchmark", "overrides": ["plant.stiffness=10", " adaptation.gamma_J = 2"],
                    "tool": "flexarm", "implementation": "python", "version": flexarm.__version__,
                    "commit": source_commit(), "command": ["flexarm", "run", "--set", "plant.stiffness=10", "--set", " adaptation.gamma_J = 2",
                                "--out", "k10", "--no-plots"]}


def test_report_of_a_run_with_overrides_describes_that_run(tmp_path):
    assert _cli("run", "--set", "plant.stiffness=10", "--out", "k10", "--no-plots", cwd=tmp_path).returncode == 0
    assert _cli("report", "k10", cwd=tmp_path).returncode == 0
    page = (tmp_path / "k10" / "report.html").read_text(encoding="utf-8")
    assert "scenario.toml in the run folder" in page and "= 15.12 rad/s" in page and "30.24" not in page
    assert "overrides plant.stiffness=10" in page


def test_a_folder_without_its_scenario_is_not_read_as_the_built_in_of_its_name(tmp_path):
    assert _cli("run", "--set", "plant.stiffness=10", "--out", "k10", "--no-plots", cwd=tmp_path).returncode == 0
    for name in ("scenario.toml", "scenario.json"):  # as another CLI, or an older flexarm, leaves it
        (tmp_path / "k10" / name).unlink()
    for command in ("report", "analyze"):
        p = _cli(command, "k10", cwd=tmp_path)
        assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
        assert "is not the run of the built-in scenario 'benchmark'" in p.stderr and "--scenario" in p.stderr
    assert not (tmp_path / "k10" / "report.html").exists()
    # the built-in's own run, without its scenario file, is still read (any CLI's folder)
    assert _cli("run", "--out", "b", "--no-plots", cwd=tmp_path).returncode == 0
    for name in ("scenario.toml", "scenario.json"):
        (tmp_path / "b" / name).unlink()
    assert _cli("report", "b", cwd=tmp_path).returncode == 0


def test_the_scenario_files_of_every_built_in_read_back_as_written(tmp_path):
    import flexarm
    from flexarm.cli import _to_toml

    for name in sorted(flexarm.builtin_scenarios()):
        d = flexarm.load_scenario(name).to_dict()
        (tmp_path / "s.toml").write_text(_to_toml(d), encoding="utf-8")
        (tmp_path / "s.json").write_text(json.dumps(d), encoding="utf-8")
        assert flexarm.load_scenario(tmp_path / "s.toml").to_dict() == d, name
        assert flexarm.load_scenario(tmp_path / "s.json").to_dict() == d, name


def test_report_and_analyze_of_a_short_run_need_no_scenario_option(tmp_path):
    assert _cli("run", "--set", "sim.t_final=0.5", "--out", "short", "--no-plots", cwd=tmp_path).returncode == 0
    assert _cli("report", "short", cwd=tmp_path).returncode == 0
    p = _cli("analyze", "short", "--t0", "0.1", cwd=tmp_path)
    assert p.returncode == 0, p.stderr


def _git(cwd, *args) -> str:
    env = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.org", "GIT_COMMITTER_NAME": "t",
           "GIT_COMMITTER_EMAIL": "t@example.org", "HOME": str(cwd), "PATH": os.environ.get("PATH", "")}
    return subprocess.run(["git", *args], cwd=cwd, env=env, check=True, capture_output=True, text=True).stdout.strip()


def test_the_commit_comes_from_the_build_metadata_else_a_git_checkout_else_null(tmp_path, monkeypatch):
    import flexarm.cli as cli

    if shutil.which("git") is None:
        pytest.skip("no git")

    class Dist:  # build metadata of a pip install from git
        def __init__(self, text):
            self.text = text

        def read_text(self, name):
            return self.text if name == "direct_url.json" else None

    from importlib import metadata

    sha = "0123456789abcdef0123456789abcdef01234567"
    monkeypatch.setattr(metadata, "distribution", lambda name: Dist(json.dumps({"url": "x", "vcs_info": {
        "vcs": "git", "commit_id": sha}})))
    assert cli.source_commit() == sha
    monkeypatch.setattr(metadata, "distribution", lambda name: Dist(json.dumps({"url": "x", "dir_info": {}})))
    # a local install without a commit: the source tree decides; a copy outside git has none
    pkg = tmp_path / "src" / "flexarm"
    pkg.mkdir(parents=True)
    (pkg / "cli.py").write_text("# a copy\n")
    monkeypatch.setattr(cli, "__file__", str(pkg / "cli.py"))
    assert cli.source_commit() is None
    _git(tmp_path, "init", "-q")
    assert cli.source_commit() is None  # inside a checkout that does not track the file (an installed copy)
    _git(tmp_path, "add", "src")
    _git(tmp_path, "commit", "-qm", "c")
    assert cli.source_commit() == _git(tmp_path, "rev-parse", "HEAD")
    monkeypatch.setenv("PATH", str(tmp_path / "nowhere"))  # no git at all: null, never an error
    assert cli.source_commit() is None
    # the commit the build wrote beside the package comes before the source tree; empty: look further
    (pkg / "data").mkdir()
    (pkg / "data" / "build_commit.txt").write_text(sha[::-1], encoding="ascii")
    assert cli.source_commit() == sha[::-1]
    (pkg / "data" / "build_commit.txt").write_text("", encoding="ascii")
    assert cli.source_commit() is None


def test_the_installed_package_knows_the_commit_it_was_built_from():
    """python/CMakeLists.txt writes data/build_commit.txt: git's HEAD of the checkout the package was
    built from (empty for a build outside git, an sdist)."""
    import flexarm

    built = pathlib.Path(flexarm.__file__).parent / "data" / "build_commit.txt"
    assert built.is_file()
    text = built.read_text(encoding="ascii")
    repo = pathlib.Path(__file__).resolve().parents[2]
    if shutil.which("git") and subprocess.run(["git", "-C", str(repo), "ls-files", "--error-unmatch", "python/CMakeLists.txt"],
                                              capture_output=True).returncode == 0:
        assert re.fullmatch("[0-9a-f]{40}", text), text  # these tests run from a checkout: the build was in one
    else:
        assert text == "" or re.fullmatch("[0-9a-f]{40}", text), text


def test_a_run_with_overrides_gets_its_own_default_folder(tmp_path, monkeypatch, capsys):
    """Without --out: out/<name> for no --set, out/<name>-<first 8 hex digits of SHA-256 over the --set
    texts as given, joined by a line feed, UTF-8> otherwise (spec/CLI.md "Publishing output"); the
    digests are written out here as the other CLIs must reproduce them."""
    import hashlib

    from flexarm.cli import default_out_dir, main

    assert hashlib.sha256(b"sim.t_final=0.01\n plant.stiffness = 10").hexdigest()[:8] == "2b29bcd7"
    assert str(default_out_dir("benchmark", ["plant.stiffness=10"])) == os.path.join("out", "benchmark-c5935925")
    assert str(default_out_dir("benchmark", ["plant.stiffness=10", "adaptation.gamma_J=2"])) == os.path.join(
        "out", "benchmark-eb897224")
    assert str(default_out_dir("benchmark", [])) == os.path.join("out", "benchmark")
    monkeypatch.chdir(tmp_path)
    runs = {"benchmark": [], "benchmark-768159d0": ["sim.t_final=0.01"],
            "benchmark-2b29bcd7": ["sim.t_final=0.01", " plant.stiffness = 10"],  # spaces and all, as given
            "benchmark-a973927e": ["sim.t_final=0.01", "plant.stiffness=10"]}  # the same value, other text
    for folder, overrides in runs.items():
        argv = ["run", "--no-plots"] + [a for o in overrides for a in ("--set", o)]
        assert main(argv) == 0
        assert capsys.readouterr().out.rstrip().endswith(f"output              {os.path.join('out', folder)}")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == sorted(runs)  # none replaced another
    for folder, overrides in runs.items():
        summary = json.loads((tmp_path / "out" / folder / "summary.json").read_text())
        assert summary["provenance"]["overrides"] == overrides
        assert summary["steps"] == (24_000 if not overrides else 20)

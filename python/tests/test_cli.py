"""The flexarm command end to end: outputs, exit codes, nothing written on bad input."""

import json
import subprocess
import sys

import pytest


def run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "flexarm", *args], cwd=cwd, capture_output=True, text=True)


def test_run_default_writes_everything(tmp_path):
    p = run("run", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    out = tmp_path / "out" / "benchmark"
    names = sorted(f.name for f in out.iterdir())
    assert names == ["deflection.png", "error.png", "estimates.png", "overview.png", "scenario.json", "scenario.toml",
                     "summary.json", "torque.png", "trace.csv", "tracking.png"]
    assert (out / "trace.csv").stat().st_mode & 0o044 == 0o044  # readable by others, like any output file
    for png in out.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "ok" and abs(s["rms_error"] - 0.005961) < 5e-7
    lines = (out / "trace.csv").read_text().splitlines()
    assert lines[0].startswith("t,q,q_ref,theta,J_hat,b_hat,error")
    assert len(lines) == 24002
    assert "RMS tracking error  0.005961 rad" in p.stdout


def test_csv_round_trips(tmp_path):
    import numpy as np

    import flexarm

    r = flexarm.simulate(sim__t_final=0.5)
    path = r.write_csv(tmp_path / "t.csv")
    back = np.loadtxt(path, delimiter=",", skiprows=1)
    assert np.array_equal(back, r.table())


@pytest.mark.parametrize("args, key", [
    (["run", "--set", "plant.stiffness=-1"], "plant.stiffness"),
    (["run", "--set", "plant.stifness=1"], "plant.stifness"),
    (["run", "--set", "adaptation.J_bounds=[2, 1]"], "adaptation.J_bounds"),
    (["run", "--set", "sim.t_final=12.0001"], "sim.t_final"),
    (["run", "--set", "initial.J_hat=5"], "initial.J_hat"),
    (["run", "--set", "sim.dt=0.02"], "sim.dt"),
    (["run", "no_such_scenario"], "scenario"),
    (["run", "--set", "stiffness"], "--set"),
])
def test_bad_input_exit_2_and_nothing_written(tmp_path, args, key):
    p = run(*args, "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert p.returncode == 2
    assert key in p.stderr
    assert not (tmp_path / "o").exists()


def test_unknown_option_is_a_usage_error(tmp_path):
    assert run("run", "--frobnicate", cwd=tmp_path).returncode == 2


def test_divergence_exit_3_keeps_trace(tmp_path):
    p = run("run", "--set", "controller.k_pm=1e7", "--out", "d", cwd=tmp_path)
    assert p.returncode == 3
    assert "diverged" in p.stderr
    s = json.loads((tmp_path / "d" / "summary.json").read_text())
    assert s["status"] == "diverged" and 0 < s["steps"] < 24000
    assert len((tmp_path / "d" / "trace.csv").read_text().splitlines()) == s["steps"] + 2
    assert (tmp_path / "d" / "overview.png").exists()
    assert not list((tmp_path / "d").glob(".*tmp"))


def test_scenario_show_round_trips(tmp_path):
    p = run("scenario", "show", "soft_joint", "--set", "sim.t_final=2", cwd=tmp_path)
    assert p.returncode == 0
    (tmp_path / "s.toml").write_text(p.stdout)
    v = run("scenario", "validate", str(tmp_path / "s.toml"), cwd=tmp_path)
    assert v.returncode == 0 and "4000 steps" in v.stdout
    import flexarm

    assert flexarm.load_scenario(tmp_path / "s.toml") == flexarm.load_scenario("soft_joint", {"sim.t_final": 2})
    assert run("scenario", "list", cwd=tmp_path).stdout.count("\n") >= 6


# --- commands and usage (spec/CLI.md "Commands", "Exit status")


@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_help_is_usage_on_stdout_exit_0(tmp_path, flag):
    p = run(flag, cwd=tmp_path)
    assert p.returncode == 0 and "run" in p.stdout and "scenario" in p.stdout and p.stderr == ""
    sub = run("run", flag, cwd=tmp_path)
    assert sub.returncode == 0 and "--no-plots" in sub.stdout and "--set" in sub.stdout


@pytest.mark.parametrize("args, named", [
    ([], "command"),
    (["frobnicate"], "frobnicate"),
    (["run", "--bogus"], "--bogus"),
    (["run", "--set"], "--set"),
    (["run", "--out"], "--out"),
    (["run", "benchmark", "soft_joint"], "soft_joint"),
    (["run", "--no-plot"], "--no-plot"),  # no abbreviations
    (["scenario"], "scenario"),
    (["scenario", "frob"], "frob"),
    (["scenario", "validate"], "SCENARIO"),
    (["scenario", "list", "benchmark"], "benchmark"),
    (["scenario", "show", "benchmark", "soft_joint"], "soft_joint"),
    (["run", "--out", ""], "--out"),
])
def test_usage_errors_exit_2_with_one_line_naming_the_option(tmp_path, args, named):
    p = run(*args, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("flexarm: usage error") and named in lines[0], p.stderr
    assert p.stdout == "" and list(tmp_path.iterdir()) == []


def test_invalid_input_is_one_line_on_stderr(tmp_path):
    p = run("run", "--set", "plant.stiffness=-1", cwd=tmp_path)
    assert p.returncode == 2 and len(p.stderr.splitlines()) == 1 and "plant.stiffness" in p.stderr
    assert p.stdout == "" and list(tmp_path.iterdir()) == []


def test_scenario_list_names_one_built_in_a_line(tmp_path):
    import flexarm

    p = run("scenario", "list", cwd=tmp_path)
    assert p.returncode == 0
    assert [line.split()[0] for line in p.stdout.splitlines()] == sorted(flexarm.builtin_scenarios())


def test_scenario_validate_says_valid_or_exits_2(tmp_path):
    p = run("scenario", "validate", "soft_joint", cwd=tmp_path)
    assert p.returncode == 0 and p.stdout.startswith("soft_joint: valid")
    (tmp_path / "bad.json").write_text('{"plant": {"stiffness": -1}}')
    p = run("scenario", "validate", "bad.json", cwd=tmp_path)
    assert p.returncode == 2 and "plant.stiffness" in p.stderr and p.stdout == ""
    p = run("scenario", "validate", "soft_joint", "--set", "plant.stiffness=0", cwd=tmp_path)
    assert p.returncode == 2 and "plant.stiffness" in p.stderr


def test_scenario_show_writes_toml_that_reads_back_with_awkward_text(tmp_path):
    import tomllib

    desc = 'quote " backslash \\ tab \t newline \n del \x7f bell \x07 é 𝛑'
    (tmp_path / "s.json").write_text(json.dumps({"description": desc}), encoding="utf-8")
    p = run("scenario", "show", "s.json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert tomllib.loads(p.stdout)["description"] == desc


def test_no_plots_is_accepted_and_draws_none(tmp_path):
    p = run("run", "--set", "sim.t_final=0.1", "--out", "o", "--no-plots", cwd=tmp_path)
    assert p.returncode == 0
    assert sorted(f.name for f in (tmp_path / "o").iterdir()) == ["scenario.json", "scenario.toml", "summary.json",
                                                                  "trace.csv"]


def test_a_closed_stdout_is_no_traceback(tmp_path):
    p = subprocess.run(f"{sys.executable} -m flexarm scenario show | head -c 1", shell=True, cwd=tmp_path,
                       capture_output=True, text=True)
    assert "Traceback" not in p.stderr and "Exception ignored" not in p.stderr


def test_main_returns_the_status_in_process(tmp_path, monkeypatch, capsys):
    from flexarm.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["scenario", "validate", "benchmark"]) == 0
    assert main(["run", "--frobnicate"]) == 2
    assert main(["scenario", "validate", str(tmp_path / "missing.json")]) == 2
    err = capsys.readouterr().err
    assert "--frobnicate" in err and "missing.json" in err


def test_main_gives_back_the_signal_handlers_it_found(tmp_path, monkeypatch):
    import signal

    from flexarm.cli import main

    monkeypatch.chdir(tmp_path)
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    assert main(["run", "--set", "sim.t_final=0.01", "--no-plots"]) == 0
    assert main(["run", "--bogus"]) == 2
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


@pytest.mark.parametrize("command, module", [("analyze", "analysis"), ("study", "study"), ("sweep", "sweep"), ("report", "report")])
def test_module_commands_are_flexarm_commands(command, module, capsys):
    from flexarm.cli import main

    assert main([command, "--help"]) == 0
    assert "usage" in capsys.readouterr().out.lower()
    assert main([command, "--no-such-option"]) == 2

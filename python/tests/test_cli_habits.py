"""Command-line habits: every command in --help, --version, and "did you mean" for a misspelt
command, scenario, key or study."""

import subprocess
import sys

import pytest

import flexarm
from flexarm.cli import main


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "flexarm", *args], capture_output=True, text=True, cwd=cwd)


def test_help_lists_every_command_with_one_line(tmp_path):
    p = _cli("--help", cwd=tmp_path)
    assert p.returncode == 0 and not p.stderr
    for command in ("run", "scenario", "describe", "analyze", "study", "sweep", "report"):
        assert f"\n    {command} " in p.stdout, command


def test_version(tmp_path):
    p = _cli("--version", cwd=tmp_path)
    assert p.returncode == 0 and p.stdout == f"flexarm {flexarm.__version__}\n"


@pytest.mark.parametrize("args, hint", [
    (["runn"], "unknown command 'runn' (did you mean run?)"),
    (["reprot", "out"], "(did you mean report?)"),
    (["run", "benchmrk"], "no built-in scenario of that name (did you mean benchmark?)"),
    (["run", "--set", "plant.stifness=10"], "plant.stifness: unknown key (did you mean plant.stiffness?)"),
    (["run", "--set", "plnt.stiffness=10"], "plnt.stiffness: unknown key (did you mean plant.stiffness?)"),
    (["scenario", "show", "--set", "sim.t_fianl=3"], "sim.t_fianl: unknown key (did you mean sim.t_final?)"),
    (["analyze", "--set", "controller.ks=3"], "controller.ks: unknown key (did you mean controller.k_s?)"),
    (["study", "stifness"], "(did you mean stiffness?)"),
])
def test_a_misspelling_gets_a_suggestion_in_one_line(tmp_path, args, hint, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert hint in err and err.count("\n") == 1, err
    assert not any(tmp_path.iterdir())


def test_no_suggestion_when_nothing_is_close(capsys):
    assert main(["run", "--set", "plant.zzzz=1"]) == 2
    assert capsys.readouterr().err.strip().endswith("plant.zzzz: unknown key")


@pytest.mark.parametrize("command", ["analyze", "study"])
def test_module_help_names_the_flexarm_command(command, capsys):
    assert main([command, "--help"]) == 0
    assert capsys.readouterr().out.startswith(f"usage: flexarm {command} ")

"""Every shipped scenario (spec/scenarios/**/*.toml: a new file is covered by itself) goes through
``flexarm run`` with its plots, ``flexarm analyze`` on the run folder and ``flexarm report`` on it:
exit 0 (3 for a run that stops), never a traceback, no plot is blank, and every axis of the run's
and the analysis's plots is labelled with its unit and shows no offset text.

Each run is cut to a short horizon with ``--set sim.t_final=...``, and the commands run in this process
(``flexarm.cli.main``, output captured at the file descriptors), so the whole file stays cheap: about
110 s on a loaded 2-core machine, a quarter of it the 7-joint Panda's plots."""

from __future__ import annotations

import pathlib
import subprocess

import numpy as np
import pytest

import flexarm
from flexarm import arm
from flexarm.cli import main
from figure_checks import check_figure, record_figures

SCENARIOS = pathlib.Path(__file__).resolve().parents[2] / "spec" / "scenarios"
FILES = sorted(SCENARIOS.rglob("*.toml"))
HORIZON = 0.3  # [s]: hundreds of steps of every scenario; what is checked is the commands, not the long run


def _cli(capfd, *args) -> subprocess.CompletedProcess:
    """``flexarm ARGS`` in this process (as the command runs it: ``flexarm.cli.main``), its output
    captured at the file descriptors; in-process saves three interpreter and matplotlib starts a
    scenario."""
    capfd.readouterr()
    try:
        code = main(list(args))
    except SystemExit as exc:  # pragma: no cover - main returns its status
        code = exc.code
    out, err = capfd.readouterr()
    return subprocess.CompletedProcess(args, code, out, err)


def _clean(p: subprocess.CompletedProcess, what: str) -> None:
    for text in (p.stderr, p.stdout):
        assert "Traceback" not in text and "internal error" not in text, f"{what}:\n{p.stderr}"


def _not_blank(png: pathlib.Path) -> None:
    from matplotlib.image import imread

    img = imread(png)[..., :3]
    ink = np.mean(np.any(img < 0.9, axis=-1))  # share of pixels that are not (nearly) white
    assert img.shape[0] > 200 and img.shape[1] > 300, png
    assert ink > 0.01, f"{png.name} is blank ({ink:.2%} ink)"
    rows = np.any(img < 0.9, axis=(1, 2))
    assert rows[: len(rows) // 2].any() and rows[len(rows) // 2:].any(), f"{png.name} is half empty"


def test_every_scenario_file_is_collected():
    assert len(FILES) >= 12 and SCENARIOS / "benchmark.toml" in FILES
    assert SCENARIOS / "core" / "panda_elastic.toml" in FILES


@pytest.mark.parametrize("path", FILES, ids=[str(p.relative_to(SCENARIOS)) for p in FILES])
def test_run_with_plots_analyze_and_report(path, tmp_path, capfd, monkeypatch):
    sc = flexarm.load_scenario(path)
    if sc.plant.kind == "flexible_joint" and not arm.available:
        pytest.skip("flexarm built without Pinocchio")
    horizon = min(HORIZON, sc.sim.t_final)
    monkeypatch.chdir(tmp_path)
    figures = record_figures(monkeypatch)
    p = _cli(capfd, "run", str(path), "--set", f"sim.t_final={horizon}", "--out", "run")
    _clean(p, "run")
    assert p.returncode in (0, 3), p.stderr
    if p.returncode == 3:  # a run that stops says when, in one line of the documented form
        assert "run stopped at t = " in p.stderr
    run = tmp_path / "run"
    pngs = sorted(run.glob("*.png"))
    assert {"overview.png", "tracking.png", "error.png"} <= {x.name for x in pngs}
    for png in pngs:
        _not_blank(png)
    assert len(figures) == len(pngs)
    for fig in figures:  # every axis labelled with its unit, no offset text
        check_figure(fig, path.name)

    del figures[:]
    p = _cli(capfd, "analyze", "run", "--t0", str(horizon / 4), "--out", "run")
    _clean(p, "analyze")
    assert p.returncode == 0, p.stderr
    assert (run / "analysis.txt").is_file() and p.stdout.startswith("analysis of ")
    for png in run.glob("analysis_*.png"):
        _not_blank(png)
    assert len(figures) == len(list(run.glob("analysis_*.png")))
    if sc.plant.kind == "flexible_joint":  # the arm's linear analysis: Bode and poles, the MIMO view, the RK4 step
        assert {"analysis_linear.png", "analysis_mimo.png", "analysis_step.png"} <= {x.name for x in run.glob("analysis_*.png")}
    for fig in figures:  # the analysis figures too: every axis with its unit, no offset text
        check_figure(fig, f"{path.name} analyze")

    p = _cli(capfd, "report", "run")
    _clean(p, "report")
    assert p.returncode == 0 and not p.stderr, p.stderr
    page = (run / "report.html").read_text(encoding="utf-8")
    assert "scenario.toml in the run folder" in page and "<img" in page


def test_a_failure_inside_a_module_command_is_one_line_not_a_traceback(monkeypatch, capsys):
    from flexarm import analysis, cli

    def broken(argv):
        raise RuntimeError("boom")

    monkeypatch.setattr(analysis, "main", broken)
    assert cli.main(["analyze", "benchmark"]) == 1
    err = capsys.readouterr().err
    assert err == "flexarm: analyze: internal error: RuntimeError: boom\n"

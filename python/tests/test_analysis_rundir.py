"""flexarm analyze RUN_DIR: a run folder read back (trace.csv + summary.json) and checked against its scenario."""

from __future__ import annotations

import json
import math

import pytest

import flexarm
from flexarm import analysis
from flexarm.cli import main
from flexarm.rundir import RunFolderError


def _close(a, b, path=""):
    """Recursively compares two analysis dictionaries: numbers to 1e-9 relative, the rest exactly."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            _close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert (math.isnan(a) and math.isnan(b)) or a == pytest.approx(b, rel=1e-9, abs=1e-12), path
    else:
        assert a == b, path


def test_a_run_folder_gives_the_scenarios_analysis(tmp_path):
    out = tmp_path / "bench"
    assert main(["run", "benchmark", "--out", str(out), "--no-plots"]) == 0
    from_folder = flexarm.analyze(out).to_dict()
    from_scenario = flexarm.analyze("benchmark").to_dict()
    _close(from_folder, from_scenario)


def test_the_command_line_reads_a_run_folder(tmp_path, capsys):
    out = tmp_path / "soft"
    assert main(["run", "soft_joint", "--out", str(out), "--no-plots"]) == 0
    capsys.readouterr()
    assert analysis.main([str(out), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    assert got["scenario"] == "soft_joint"
    assert got["lyapunov"]["applicable"] is True


def test_a_folder_whose_trace_is_not_its_scenarios_run_is_refused(tmp_path, capsys):
    out = tmp_path / "stiff"
    assert main(["run", "benchmark", "--set", "plant.stiffness=30", "--out", str(out), "--no-plots"]) == 0
    for name in ("scenario.toml", "scenario.json"):  # a folder that does not keep its scenario
        (out / name).unlink()
    with pytest.raises(RunFolderError) as e:
        flexarm.analyze(out)  # the summary names "benchmark", whose K is 40
    assert e.value.key == str(out) and "not the run of the built-in scenario" in e.value.rule
    sc = tmp_path / "stiff.json"
    sc.write_text(json.dumps(flexarm.load_scenario("benchmark", {"plant.stiffness": 30.0}).to_dict()))
    a = flexarm.analyze(out, scenario=str(sc))
    assert a.elastic_frequency == pytest.approx(math.sqrt(30.0 * (1 / 0.05 + 1 / 0.35)), rel=1e-12)
    capsys.readouterr()
    assert analysis.main([str(out)]) == 2
    assert "not the run of the built-in scenario" in capsys.readouterr().err


def test_a_folder_that_is_not_a_run_is_refused(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    assert analysis.main([str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err
    assert "is not a run folder" in err and "Traceback" not in err
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "trace.csv").write_text("t,q\n0,abc\n")
    (bad / "summary.json").write_text('{"scenario": "benchmark", "steps": 0}')
    assert analysis.main([str(bad)]) == 2
    assert "trace.csv" in capsys.readouterr().err
    assert analysis.main(["benchmark", "--scenario", "soft_joint"]) == 2
    assert "--scenario" in capsys.readouterr().err


def test_a_thinned_run_folder_is_refused(tmp_path):
    out = tmp_path / "thin"
    assert main(["run", "benchmark", "--set", "sim.record_every=10", "--out", str(out), "--no-plots"]) == 0
    sc = tmp_path / "thin.json"
    sc.write_text(json.dumps(flexarm.load_scenario("benchmark", {"sim.record_every": 10}).to_dict()))
    with pytest.raises(RunFolderError) as e:
        flexarm.analyze(out, scenario=str(sc))
    assert "every sample" in e.value.rule

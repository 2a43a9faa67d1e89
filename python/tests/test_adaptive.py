"""sim.integrator = dopri5 from Python and the command line: the step-size figures in the summary and
summary.json, the output grid, the sweep, and one-line errors for bad keys (the integrator itself is
tested in cpp/tests/test_adaptive.cpp)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import flexarm
from flexarm.cli import main

_SHORT = {"sim.t_final": 0.2}
_FIGURES = ("accepted_steps", "rejected_steps", "min_step", "max_step", "median_step", "derivative_evaluations")


def test_dopri5_keeps_the_grid_and_reports_its_steps():
    rk4 = flexarm.simulate(flexarm.load_scenario("benchmark", {**_SHORT, "sim.dt": 2.5e-5}))
    dp = flexarm.simulate(flexarm.load_scenario("benchmark", {**_SHORT, "sim.integrator": "dopri5", "sim.rtol": 1e-10,
                                                              "sim.atol": 1e-13}))
    np.testing.assert_array_equal(dp.t, np.arange(401) * 5e-4)
    np.testing.assert_allclose(dp.q, rk4.q[::20], rtol=0, atol=1e-8)
    s = dp.summary
    assert s.accepted_steps > 0 and s.rejected_steps >= 0
    assert 0 < s.min_step <= s.median_step <= s.max_step
    assert s.derivative_evaluations > 6 * s.accepted_steps
    assert all(getattr(rk4.summary, k) is None for k in _FIGURES)
    assert not set(_FIGURES) & set(rk4.summary.to_dict())  # an rk4 summary.json is as before


def test_cli_writes_the_figures_and_reads_them_back(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "benchmark", "--set", "sim.integrator=dopri5", "--set", "sim.t_final=0.1", "--out", str(out),
                 "--no-plots"]) == 0
    d = json.loads((out / "summary.json").read_text())
    assert isinstance(d["accepted_steps"], int) and d["median_step"] > 0
    result, summary, _ = flexarm.rundir.read_run(out)
    assert result.summary.accepted_steps == d["accepted_steps"]


def test_batch_runs_dopri5_as_simulate_does():
    """The sweep's batch has a fixed-step path of its own: a dopri5 scenario must not take it."""
    scs = [flexarm.load_scenario("benchmark", {**_SHORT, "sim.integrator": "dopri5", "plant.stiffness": k}) for k in (30.0, 50.0)]
    batch = flexarm._core.simulate_batch([sc.to_dict() for sc in scs], 1)
    for k, sc in enumerate(scs):
        assert batch["rms_error"][k] == flexarm.simulate(sc).summary.rms_error


@pytest.mark.parametrize("setting, words", [
    ("sim.integrator=euler", ("sim.integrator", "rk4", "dopri5")),
    ("sim.rtol=1", ("sim.rtol", "< 1")),
    ("sim.rtol=0", ("sim.rtol", "> 0")),
    ("sim.atol=-1e-9", ("sim.atol", "> 0")),
])
def test_bad_keys_are_one_line_errors(capsys, tmp_path, setting, words):
    assert main(["run", "benchmark", "--set", setting, "--out", str(tmp_path / "r"), "--no-plots"]) == 2
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])
    assert not (tmp_path / "r").exists()


def test_a_python_controller_holds_over_whole_steps():
    """A caller's law (sampled, through the core's SampledRun) under dopri5: every controller sample ends
    a step, so the run agrees with rk4 at a small dt to round-off, not to the jump of the held command."""
    ov = {"sim.t_final": 0.3, "controller.sample_period": 2e-3}

    def law(t, m, r, s):
        return 2.0 * (r[0] - m[0]) - 0.5 * m[1], s

    rk4 = flexarm.simulate(flexarm.load_scenario("benchmark", {**ov, "sim.dt": 2.5e-5}), controller=law).summary
    dp = flexarm.simulate(flexarm.load_scenario("benchmark", {**ov, "sim.integrator": "dopri5", "sim.rtol": 1e-10,
                                                              "sim.atol": 1e-13}), controller=law).summary
    assert dp.accepted_steps >= 150
    for k in ("q_final", "q_dot_final", "theta_final", "theta_dot_final"):
        assert abs(getattr(dp, k) - getattr(rk4, k)) < 1e-9, k

"""A second, independent importer: the Modelica Association's fmusim (Reference-FMUs v0.0.39, built
by scripts/setup.sh fmu from fmu/third_party/fmusim) runs the closed-loop FMU like the core."""
import csv
import os
import subprocess

import numpy as np
import pytest

from conftest import BUILD, core_run, fmu_path

FMUSIM = os.environ.get("FLEXARM_FMUSIM", str(BUILD / "fmusim" / "fmusim"))
COLUMNS = ["q", "theta", "J_hat", "b_hat", "error", "filtered_error", "desired_torque", "motor_torque"]


def fmusim(name, stop_time, *args):
    if not os.access(FMUSIM, os.X_OK):
        pytest.fail(f"{FMUSIM} is missing: scripts/setup.sh fmu builds it")
    out = BUILD / f"fmusim-{name}-{stop_time}.csv"
    proc = subprocess.run([FMUSIM, "--interface-type", "cs", "--stop-time", str(stop_time), "--output-interval", "0.0005",
                           *args, "--output-file", str(out), fmu_path(name)], capture_output=True, text=True)
    rows = list(csv.reader(out.read_text().splitlines()))
    out.unlink()
    return proc, {c: np.array([float(r[j]) for r in rows[1:]]) for j, c in enumerate(rows[0])}


@pytest.mark.parametrize("name", ["flexarm_closed_loop.fmu", "flexarm_closed_loop-fmi3.fmu"])
def test_fmusim_runs_the_closed_loop_like_the_core(name):
    """0.3 s, then a stop time off the grid (0.3003 s: fmusim shortens the last step) and a stop rule
    (fmusim's exit status 0, the trace up to the last sample that passed)."""
    trace = core_run("sim.t_final=0.3")
    proc, r = fmusim(name, 0.3003)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert len(r["time"]) == 602 and r["time"][-1] == 0.3003
    np.testing.assert_allclose(r["time"][:-1], trace["t"], rtol=0, atol=1e-12)
    for c in COLUMNS:
        assert np.max(np.abs(r[c][:-1] - trace[c])) <= 1e-12, c

    stopped = core_run("limits.max_deflection=0.01")
    proc, r = fmusim(name, 0.3, "--start-value", "limits.max_deflection", "0.01")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "deflection_limit" in proc.stdout + proc.stderr
    n = len(stopped["t"])
    assert len(r["time"]) == n + 1  # and once more at the end of the step that stopped, the same values
    for c in COLUMNS:
        assert np.max(np.abs(r[c][:n] - stopped[c])) <= 1e-12, c
        assert r[c][n] == r[c][n - 1], c


def test_fmusim_and_fmpy_take_an_input_jump_off_the_grid_alike(tmp_path):
    """The plant under a torque step at 0.00125 s (between two dt points): both importers shorten a
    step there, and the FMU takes it as a short RK4 step, so both traces agree (1e-12) and the motor
    has accelerated for 0.25 ms at 0.0015 s: theta' = (u / J_m) 0.25 ms, less what the motor's
    damping and the spring take over 0.25 ms (under 1e-3 of it; a jump taken at a dt point would
    give 0 or twice that)."""
    from fmpy import simulate_fmu

    rows = [(0.0, 0.0), (0.00125, 0.0), (0.00125, 0.5), (0.01, 0.5)]
    inputs = tmp_path / "input.csv"
    inputs.write_text('"time","applied_torque"\n' + "".join(f"{t},{u}\n" for t, u in rows))
    proc, r = fmusim("flexarm_plant.fmu", 0.005, "--input-file", str(inputs))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    fp = simulate_fmu(fmu_path("flexarm_plant.fmu"), stop_time=0.005, output_interval=0.0005,
                      input=np.array(rows, dtype=[("time", float), ("applied_torque", float)]),
                      output=["q", "q_dot", "theta", "theta_dot"])
    np.testing.assert_allclose(fp["time"], r["time"], rtol=0, atol=1e-15)
    for c in ("q", "q_dot", "theta", "theta_dot"):
        assert np.max(np.abs(fp[c] - r[c])) <= 1e-12, c
    k = list(np.round(r["time"], 12)).index(0.0015)
    assert np.all(r["theta_dot"][:k] == 0.0)
    assert abs(r["theta_dot"][k] - 0.5 / 0.05 * 0.00025) < 1e-3 * 0.0025


def test_fmusim_ends_a_sampled_controller_between_two_samples():
    """fmusim's last step (0.01 to 0.0103 s) is shorter than controller.sample_period = 1 ms: it is
    taken, and the outputs hold the sample at 0.01 s."""
    proc, r = fmusim("flexarm_controller.fmu", 0.0103, "--start-value", "controller.sample_period", "0.001",
                     "--start-value", "q_ref", "0.1")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert r["time"][-1] == 0.0103 and r["time"][-2] == pytest.approx(0.01, abs=1e-15)
    for c in ("motor_torque", "b_hat", "applied_torque"):
        assert r[c][-1] == r[c][-2], c
    assert r["b_hat"][-1] != r["b_hat"][0]  # the estimates did move (J_hat stays: q_ref is constant)


@pytest.mark.parametrize("name,values", [
    ("flexarm_closed_loop.fmu", {"controller.sample_period": "0.002", "controller.delay_samples": "1", "actuator.max_torque": "3"}),
    ("flexarm_closed_loop-fmi3.fmu", {"controller.sample_period": "0.002"}),
    ("flexarm_link_closed_loop.fmu", {"plant.kind": None}),
    # the link's sampled loop is stable at T = dt (at 1 ms, or with a sample's delay, it diverges: the
    # core's run too; under saturation at 2 ms it holds, test_flexible_link.py)
    ("flexarm_link_closed_loop-fmi3.fmu", {"plant.kind": None, "controller.sample_period": "0.0005"}),
])
def test_fmusim_runs_the_sampled_and_the_link_loops_like_the_core(name, values):
    """Sampled control (delay, saturation) and the flexible link, 0.3003 s (fmusim splits the last
    step): every grid point is the core's row in every column the trace has (1e-12)."""
    core_args = [f"{k}=flexible_link" if v is None else f"{k}={v}" for k, v in values.items()]
    args = [a for k, v in values.items() if v is not None for a in ("--start-value", k, v)]
    trace = core_run(*core_args, "sim.t_final=0.3")
    proc, r = fmusim(name, 0.3003, *args)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert len(r["time"]) == 602 and r["time"][-1] == 0.3003
    np.testing.assert_allclose(r["time"][:-1], trace["t"], rtol=0, atol=1e-12)
    shared = [c for c in r if c != "time" and c in trace]
    assert len(shared) >= 12 and np.max(np.abs(trace["q"])) < 1.0  # a run that holds
    for c in shared:
        assert np.max(np.abs(r[c][:-1] - trace[c])) <= 1e-12, c

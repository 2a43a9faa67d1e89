"""The flexible link behind an elastic joint (plant.drive = elastic) from Python: the shipped scenario,
the linear loop of flexarm.link against the simulation and against the joint's own Jacobian, the
drive train's frequencies, and flexarm analyze (docs/flexible_link.md, "The link behind an elastic joint")."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.linalg import eigh, expm

import flexarm
from flexarm.analysis import closed_loop_jacobian
from flexarm.link import frozen_loop_matrix, link_model

from conftest import SPEC

STACK = SPEC / "scenarios" / "core" / "link_on_elastic_joint.toml"
QUANSER = SPEC / "scenarios" / "core" / "quanser_flexible_link.toml"


def test_the_shipped_scenario_tracks_through_joint_and_link():
    r = flexarm.simulate(STACK)
    assert r.summary.ok, r.summary.reason
    p = r.scenario.plant
    for c in ("root_moment", "eta_1", "eta_3", "tip_deflection"):
        assert c in r.columns, c
    # The profile's theta is the motor, elastic_torque the joint's tau_s; the root moment has its own column.
    np.testing.assert_allclose(r.elastic_torque, p.stiffness * (r.theta - r.q), rtol=0, atol=1e-14)
    np.testing.assert_allclose(r.columns["root_moment"], p.beam_EI * r.root_curvature, rtol=0, atol=1e-15)
    assert np.max(np.abs(r.theta - r.q)) > 1e-3  # the joint deflects
    late = r.t > 9.0
    assert math.sqrt(np.mean(r.error[late] ** 2)) < 0.05 * 0.3
    # The summary's first frequency is the drive train's, below the link's on its hub.
    m = link_model(r.scenario)
    assert r.summary.first_mode_frequency == pytest.approx(m.first_frequency, rel=1e-12)
    rigid = link_model(r.scenario.with_overrides({"plant.drive": "rigid"}))
    assert m.first_frequency < rigid.first_frequency


def test_the_drive_trains_frequencies_are_those_of_its_matrices():
    """omega_drive against the generalised eigenproblem assembled here from the modal model's parts."""
    sc = flexarm.load_scenario(STACK)
    m = link_model(sc)
    r = m.r
    n = r + 2
    M = np.zeros((n, n))
    M[0, 0], M[0, 1:r + 1], M[1:r + 1, 0] = m.M_qq, m.M_qe, m.M_qe
    M[1:r + 1, 1:r + 1] = np.eye(r)
    M[-1, -1] = sc.plant.motor_inertia
    K = np.zeros((n, n))
    K[1:r + 1, 1:r + 1] = np.diag(m.omega_clamped**2)
    k = sc.plant.stiffness
    K[0, 0] += k
    K[-1, -1] += k
    K[0, -1] = K[-1, 0] = -k
    w = np.sqrt(np.clip(eigh(K, M, eigvals_only=True), 0, None))
    np.testing.assert_allclose(m.omega_drive, w[1:], rtol=1e-10)
    assert w[0] < 1e-6 * w[1]  # the motor is free: one rigid-body mode
    # A rigid link behind the joint: the joint's own frequency, sqrt(K (1/J_l + 1/J_m)).
    m0 = link_model(sc.with_overrides({"plant.modes": 0, "link.shaper": "none"}))
    assert m0.r == 0 and len(m0.omega_drive) == 1
    J_l = m.M_qq
    assert m0.first_frequency == pytest.approx(math.sqrt(k * (1 / J_l + 1 / sc.plant.motor_inertia)), rel=1e-12)


def _benchmark_as_link(bench):
    """The lesson's benchmark as a flexible link with no mode behind its elastic joint (a 1 g beam in J_l)."""
    p = bench.plant
    beam_mass = 1e-3
    L = 0.381
    return bench.with_overrides({"plant.kind": "flexible_link", "plant.drive": "elastic", "plant.modes": 0,
                                 "plant.beam_mass": beam_mass, "plant.beam_length": L,
                                 "plant.hub_inertia": p.link_inertia - beam_mass * L * L / 3,
                                 "plant.hub_damping": p.link_damping})


def test_a_rigid_link_behind_the_joint_has_the_joints_closed_loop():
    """frozen_loop_matrix (modes = 0) against the C++ joint loop's Jacobian by finite differences."""
    bench = flexarm.load_scenario()
    sc = _benchmark_as_link(bench)
    m = link_model(sc)
    J_hat, b_hat = 0.3, 0.05
    A = frozen_loop_matrix(m, sc, J_hat, b_hat)  # x = [q, theta, q', theta']
    J = closed_loop_jacobian(bench, 0.7, [0.1, 0.2, 0.3, -0.1, J_hat, b_hat])  # x = [q, q', theta, theta']
    P = np.array([[1, 0, 0, 0], [0, 0, 1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float)  # link order -> joint order
    np.testing.assert_allclose(P @ A @ P.T, J, rtol=1e-6, atol=1e-6 * np.abs(J).max())


@pytest.mark.parametrize("measurement", ["hub", "tip"])
@pytest.mark.parametrize("inner_loop", ["servo", "servo_feedforward"])
def test_the_frozen_loop_is_the_simulation_linearised(measurement, inner_loop):
    """With adaptation off and the reference at rest, the simulated loop is linear: its trace from an
    offset is expm(A t) x0 of flexarm.link.frozen_loop_matrix (RK4's error at dt = 5e-4 s is far below the tolerance)."""
    sc = flexarm.load_scenario(STACK, {"adaptation.gamma_J": 0.0, "adaptation.gamma_b": 0.0, "reference.amplitudes": [0.0, 0.0],
                                       "initial.state": [0.02, 0.0, 0.02, 0.0], "sim.t_final": 2.0,
                                       "link.measurement": measurement, "controller.inner_loop": inner_loop})
    r = flexarm.simulate(sc)
    assert r.summary.ok, r.summary.reason
    m = link_model(sc)
    A = frozen_loop_matrix(m, sc, sc.initial.J_hat, sc.initial.b_hat, measurement)
    n = m.r + 2
    x0 = np.zeros(2 * n)
    x0[0] = x0[n - 1] = 0.02
    worst = size = 0.0
    for k in range(0, len(r), 400):
        x = expm(A * r.t[k]) @ x0
        sim = [r.q[k], *(r.columns[f"eta_{i + 1}"][k] for i in range(m.r)), r.theta[k]]
        worst = max(worst, float(np.max(np.abs(np.asarray(sim) - x[:n]))))
        size = max(size, float(np.max(np.abs(x[:n]))))
    assert worst < 1e-7 * size  # RK4's error: 1.4e-11 (hub), 1.3e-8 (tip, a growing loop) at 5e-4 s, falling 16x per halving
    # The hub law on the hub is stable behind the joint; on the tip angle (non-collocated) it is not.
    assert (max(np.linalg.eigvals(A).real) < 0) == (measurement == "hub")


def test_analyze_reports_the_drive_train(tmp_path):
    a = flexarm.analyze(STACK)
    m = a.model
    assert m.elastic
    assert a.first_frequency == pytest.approx(m.omega_drive[0], rel=1e-12)
    assert a.check("frozen closed loop stable").verdict == "ok"
    assert a.zeros["input"] == "motor torque" and a.zeros["hub_interlaced"] is None
    assert len(a.zeros["poles"]) == m.r + 1
    text = a.report()
    assert "behind an elastic joint" in text and "frequencies of motor, joint and link" in text
    assert a.plot(tmp_path)
    json.dumps(a.to_dict())
    # A rigid link behind the joint analyses too (no mode to tabulate).
    a0 = flexarm.analyze(STACK, overrides={"plant.modes": 0})
    assert a0.modes == () and a0.first_frequency == pytest.approx(a0.model.omega_drive[0])


def test_the_rules_name_their_keys():
    with pytest.raises(flexarm.ScenarioError, match="plant.drive"):
        flexarm.load_scenario(STACK, {"plant.drive": "belt"})
    with pytest.raises(ValueError, match="plant.modes: must be 1 to 30"):
        flexarm.simulate(QUANSER, plant__modes=0)
    with pytest.raises(ValueError, match="initial.state"):
        flexarm.simulate(QUANSER, initial__state=[0.1, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="link.notch_frequency"):
        flexarm.simulate(STACK, plant__modes=0, link__notch="command")
    r = flexarm.simulate(STACK, initial__state=[0.1, 0.0, 0.0, 0.0], sim__t_final=0.5)  # theta may differ from q
    assert r.summary.ok and r.theta[0] == 0.0 and r.q[0] == 0.1


def test_flexarm_run_and_analyze_from_the_command_line(tmp_path):
    p = subprocess.run([sys.executable, "-m", "flexarm", "run", "link_on_elastic_joint", "--out", "res", "--no-plots"],
                       cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    header = (tmp_path / "res" / "trace.csv").read_text().splitlines()[0].split(",")
    assert {"theta", "root_moment", "eta_1"} <= set(header)
    p = subprocess.run([sys.executable, "-m", "flexarm", "analyze", "link_on_elastic_joint"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "frequencies of motor, joint and link" in p.stdout

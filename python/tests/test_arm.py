"""The n-joint arm from Python: shipped scenarios, per-joint columns, the one-joint reduction to the
benchmark golden, and the regressor against the hand-derived two-link arm."""

import json
import math
import pathlib
import re

import numpy as np
import pytest

import flexarm
from flexarm import arm

pytestmark = pytest.mark.skipif(not arm.available, reason="flexarm built without Pinocchio")

SPEC = pathlib.Path(__file__).resolve().parents[2] / "spec"


def test_two_link_scenario_runs_with_per_joint_columns():
    res = flexarm.simulate(SPEC / "scenarios" / "core" / "two_link_planar.toml")
    assert res.summary.ok
    q = arm.joint_array(res, "q")
    assert q.shape == (len(res), 2)
    assert arm.joint_count(res) == 2
    for name in ("q_ref", "theta", "elastic_torque", "motor_torque", "filtered_error"):
        assert arm.joint_array(res, name).shape == (len(res), 2)
    assert "Izz_hat_2" in res.columns and "b_hat_1" in res.columns
    e = arm.joint_array(res, "error")
    # From a model 30 % off: about 0.046 rad RMS in the first second, 0.013 rad over the last 3 s.
    assert np.sqrt(np.mean(e[len(e) // 2:] ** 2)) < 0.02 < np.sqrt(np.mean(e[: len(e) // 6] ** 2))
    assert res.summary.J_hat_final is None or math.isnan(res.summary.J_hat_final)


def test_one_joint_arm_reproduces_the_benchmark_golden():
    golden = json.loads((SPEC / "golden" / "benchmark.json").read_text())
    res = flexarm.simulate(None, plant__kind="flexible_joint", arm__urdf="one_link.urdf", arm__gravity=0.0,
                           arm__stiffness=[40.0], arm__motor_inertia=[0.05], arm__motor_damping=[0.03],
                           arm__link_damping=[0.08],
                           arm__initial_estimates=[1, 0, 0, 0, 0.2, 0, 0.2, 0, 0, 0.18, 0.02],
                           arm__estimate_min=[0, -1e9, -1e9, -1e9, 0, -1e9, 0, -1e9, -1e9, 0.05, 0.0],
                           arm__estimate_max=[1e9] * 9 + [2.0, 2.0])
    names = {"t": "t", "q": "q_1", "q_ref": "q_ref_1", "theta": "theta_1", "J_hat": "Izz_hat_1", "b_hat": "b_hat_1",
             "error": "error_1"}
    cols = golden["columns"]
    worst = 0.0
    for row in golden["head"] + golden["samples"]:
        k = row[0]
        for j, c in enumerate(cols[1:], start=1):
            worst = max(worst, abs(res.columns[names[c]][k] - row[j]))
    assert worst <= golden["tolerance"]["trace_abs"]
    assert abs(res.summary.rms_error - golden["summary"]["rms_error"]) <= golden["tolerance"]["summary_abs"]
    assert abs(res.summary.J_hat_final - golden["summary"]["J_hat_final"]) <= golden["tolerance"]["summary_abs"]


def test_regressor_matches_the_hand_derived_two_link_arm():
    m1, m2, l1, lc1, lc2, g0 = 2.0, 1.5, 1.0, 0.5, 0.4, 9.81
    i1, i2 = 2.0 / 12.0, 1.5 * 0.64 / 12.0
    pi = np.asarray(flexarm._pinocchio.parameters("two_link_planar.urdf"))
    rng = np.random.default_rng(4)
    for _ in range(50):
        q, v, vr, ar = (rng.uniform(-2, 2, 2) for _ in range(4))
        c2 = math.cos(q[1])
        M = np.array([[m1 * lc1**2 + i1 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + i2, m2 * (lc2**2 + l1 * lc2 * c2) + i2],
                      [m2 * (lc2**2 + l1 * lc2 * c2) + i2, m2 * lc2**2 + i2]])
        h = -m2 * l1 * lc2 * math.sin(q[1])
        C = np.array([[h * v[1], h * (v[0] + v[1])], [-h * v[0], 0.0]])
        g = np.array([(m1 * lc1 + m2 * l1) * g0 * math.cos(q[0]) + m2 * lc2 * g0 * math.cos(q[0] + q[1]),
                      m2 * lc2 * g0 * math.cos(q[0] + q[1])])
        Y = flexarm._pinocchio.regressor("two_link_planar.urdf", [], g0, q, v, vr, ar)
        assert np.max(np.abs(Y @ pi - (M @ ar + C @ vr + g))) <= 1e-10


def test_panda_scenario_has_seven_joints():
    res = flexarm.simulate(SPEC / "scenarios" / "core" / "panda_elastic.toml", sim__t_final=0.2)
    assert res.summary.ok
    assert arm.joint_array(res, "q").shape == (len(res), 7)
    assert arm.joint_names("panda_description/urdf/panda.urdf", "panda_finger_joint1, panda_finger_joint2")[0] == "panda_joint1"


def test_a_list_of_the_wrong_length_names_the_key_and_the_joints():
    with pytest.raises(ValueError, match=r"arm\.stiffness: .*shoulder, elbow"):
        flexarm.simulate(SPEC / "scenarios" / "core" / "two_link_planar.toml", arm__stiffness=[800.0])


def test_two_link_run_matches_the_independent_plain_python_reference():
    import sys
    import tomllib

    sys.path.insert(0, str(SPEC / "tools"))
    import two_link_reference as ref

    path = SPEC / "scenarios" / "core" / "two_link_planar.toml"
    sc = tomllib.loads(path.read_text())
    sc["sim"]["t_final"] = 1.0
    rows = ref.Loop(sc).run()
    res = flexarm.simulate(path, sim__t_final=1.0)
    assert len(res) == len(rows)
    worst = 0.0
    for j, name in enumerate(ref.COLUMNS):
        col = res.columns[name]
        worst = max(worst, max(abs(col[k] - rows[k][j]) for k in range(0, len(rows), 10)))
    assert worst <= 1e-9, worst


def test_command_line_writes_per_joint_columns(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "run"
    p = subprocess.run([sys.executable, "-m", "flexarm", "run", "two_link_planar", "--no-plots", "--set", "sim.t_final=0.2",
                        "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    header = (out / "trace.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "q_1", "q_2"]
    assert {"theta_2", "elastic_torque_1", "Izz_hat_2", "b_hat_2"} <= set(header)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok"
    # the printed summary speaks of the arm, not of the one-joint plant's unused defaults
    assert re.search(r"^joints +2$", p.stdout, re.M) and f"{summary['peak_elastic_torque']:.6g} N·m" in p.stdout
    assert "true J_l" not in p.stdout and "elastic frequency" not in p.stdout and "nan" not in p.stdout


def test_golden_vectors_of_the_n_joint_profile():
    """spec/golden_core/two_link_planar.json: written by the plain-Python reference, met by flexarm."""
    import sys
    import tomllib

    sys.path.insert(0, str(SPEC / "tools"))
    import two_link_reference as ref

    golden = json.loads((SPEC / "golden_core" / "two_link_planar.json").read_text())
    path = SPEC / "scenarios" / "core" / "two_link_planar.toml"
    sc = tomllib.loads(path.read_text())
    assert golden["input"] == sc, "spec/golden_core is stale: python3 spec/tools/make_arm_golden.py"
    # The file is the reference's output: its first 200 steps again, bit for bit.
    short = json.loads(json.dumps(sc))
    short["sim"]["t_final"] = 200 * sc["sim"]["dt"]
    assert [[k, *row] for k, row in enumerate(ref.Loop(short).run())] == golden["head"][:201]
    res = flexarm.simulate(path)
    tol = golden["tolerance"]
    assert res.summary.steps == golden["summary"]["steps"]
    assert abs(res.summary.rms_error - golden["summary"]["rms_error"]) <= tol["summary_abs"]
    assert abs(res.summary.max_abs_error - golden["summary"]["max_abs_error"]) <= tol["summary_abs"]
    worst = 0.0
    for row in golden["head"] + golden["samples"]:
        for j, name in enumerate(golden["columns"][1:], start=1):
            worst = max(worst, abs(res.columns[name][row[0]] - row[j]))
    assert worst <= tol["trace_abs"], worst


def _urdf_with_transmissions(tmp_path, shoulder='<drake:rotor_inertia value="4e-5"/><drake:gear_ratio value="100"/>'
                             '<flexarm:stiffness value="800"/>'):
    text = (SPEC / "urdf" / "two_link_planar.urdf").read_text()
    tr = ('<transmission name="t1"><joint name="shoulder"/><actuator name="m1">' + shoulder + '</actuator></transmission>'
          '<transmission name="t2"><joint name="elbow"/><actuator name="m2"><drake:rotor_inertia value="2e-5"/>'
          '<drake:gear_ratio value="100"/></actuator><flexarm:stiffness value="500"/></transmission>')
    path = tmp_path / "two_link_tr.urdf"
    path.write_text(text.replace("</robot>", tr + "</robot>"))
    return path


def test_transmissions_fill_the_joint_data_and_scenario_show_lists_them(tmp_path):
    import subprocess
    import sys

    urdf = _urdf_with_transmissions(tmp_path)
    tr = arm.transmissions(str(urdf))
    assert tr["shoulder"]["motor_inertia"] == pytest.approx(0.4, rel=1e-15)
    assert tr["elbow"]["stiffness"] == 500.0 and "joint_damping" not in tr["elbow"]
    path = SPEC / "scenarios" / "core" / "two_link_planar.toml"
    base = flexarm.simulate(path, sim__t_final=0.5)
    via = flexarm.simulate(path, sim__t_final=0.5, arm__urdf=str(urdf), arm__stiffness=[], arm__motor_inertia=[])
    assert via.summary.ok and abs(via.summary.rms_error - base.summary.rms_error) < 1e-12
    sc = tmp_path / "arm.toml"
    sc.write_text(path.read_text().replace('urdf = "two_link_planar.urdf"', f'urdf = "{urdf}"')
                  .replace("stiffness = [800.0, 500.0]", "stiffness = []").replace("motor_inertia = [0.4, 0.2]", "motor_inertia = []"))
    p = subprocess.run([sys.executable, "-m", "flexarm", "scenario", "show", str(sc)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    rows = {line.split()[1]: line for line in p.stdout.splitlines() if line.startswith("# shoulder") or line.startswith("# elbow")}
    assert "800 (transmission)" in rows["shoulder"] and "0.4 (transmission)" in rows["shoulder"]
    assert "0.3 (scenario)" in rows["shoulder"]  # joint_damping from the scenario's list
    assert "0.1 (URDF damping)" in rows["elbow"]


def test_mechanical_reduction_is_the_gear_ratio_where_drake_gives_none(tmp_path):
    import subprocess
    import sys

    urdf = _urdf_with_transmissions(tmp_path, shoulder='<drake:rotor_inertia value="4e-5"/>'
                                    '<mechanicalReduction> 100 </mechanicalReduction><flexarm:stiffness value="800"/>')
    tr = arm.transmissions(str(urdf))
    assert tr["shoulder"]["mechanical_reduction"] == 100.0 and tr["shoulder"]["gear_ratio"] == 100.0
    assert tr["shoulder"]["motor_inertia"] == pytest.approx(0.4, rel=1e-15)  # N² J_rotor
    assert "mechanical_reduction" not in tr["elbow"] and tr["elbow"]["gear_ratio"] == 100.0  # drake:gear_ratio
    path = SPEC / "scenarios" / "core" / "two_link_planar.toml"
    base = flexarm.simulate(path, sim__t_final=0.5)
    via = flexarm.simulate(path, sim__t_final=0.5, arm__urdf=str(urdf), arm__stiffness=[], arm__motor_inertia=[])
    assert via.summary.ok and abs(via.summary.rms_error - base.summary.rms_error) < 1e-12
    # A bad reduction: exit 2 from the CLI, naming the key, the joint and the rule.
    bad = tmp_path / "bad"
    bad.mkdir()
    bad_urdf = _urdf_with_transmissions(bad, shoulder='<drake:rotor_inertia value="4e-5"/><mechanicalReduction>0</mechanicalReduction>')
    p = subprocess.run([sys.executable, "-m", "flexarm", "run", str(path), "--set", f'arm.urdf="{bad_urdf}"', "--set", "sim.t_final=0.01",
                        "--out", str(tmp_path / "out"), "--no-plots"], capture_output=True, text=True)
    assert p.returncode == 2, p.stderr
    assert "arm.urdf" in p.stderr and "joint 'shoulder'" in p.stderr and "<mechanicalReduction> must be nonzero" in p.stderr, p.stderr


def test_a_joint_without_stiffness_is_named(tmp_path):
    urdf = _urdf_with_transmissions(tmp_path, shoulder='<drake:rotor_inertia value="4e-5"/><drake:gear_ratio value="100"/>')
    with pytest.raises(ValueError, match=r"arm\.stiffness: joint 'shoulder' has no stiffness"):
        flexarm.simulate(SPEC / "scenarios" / "core" / "two_link_planar.toml", arm__urdf=str(urdf), arm__stiffness=[])
    bad = _urdf_with_transmissions(tmp_path, shoulder='<drake:gear_ratio value="-3"/><drake:rotor_inertia value="1e-5"/>')
    with pytest.raises(ValueError, match=r"arm\.urdf: joint 'shoulder' .*must be > 0"):
        flexarm.simulate(SPEC / "scenarios" / "core" / "two_link_planar.toml", arm__urdf=str(bad))


def test_sampled_two_link_warns_of_its_lightly_damped_mode_and_why_it_diverges():
    """docs/arm.md "Sampled control of the two-link arm": the frozen loop's least-damped mode as
    flexarm's warning gives it agrees with the hand-derived linearisation of spec/tools/two_link_modes.py;
    at 1 ms the run's Izz_hat_2 passes the ratio above which that mode is unstable before the run
    diverges, at 0.4 ms and with continuous control it stays below its own."""
    import re
    import sys

    sys.path.insert(0, str(SPEC / "tools"))
    import tomllib

    import two_link_modes as tm

    path = SPEC / "scenarios" / "core" / "two_link_planar.toml"
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    izz2 = tm.ref.TRUE_PI[6]  # Izz_2 = I2 + m2 lc2² about the elbow: 0.32 kg·m²
    for T, diverges in ((1e-3, True), (4e-4, False)):
        res = flexarm.simulate(path, controller__sample_period=T)
        (key, message), = res.summary.warnings
        assert key == "controller.sample_period"
        w, z, wc, zc = (float(x) for x in re.search(
            r"mode: (\S+) rad/s with damping ratio (\S+) sampled every .* s \((\S+) rad/s, (\S+) with continuous", message).groups())
        w_ref, z_ref = tm.least_damped_mode(doc, T)
        wc_ref, zc_ref = tm.least_damped_mode(doc, 0.0)
        assert w == pytest.approx(w_ref, rel=1e-3) and z == pytest.approx(z_ref, rel=1e-3), (message, w_ref, z_ref)
        assert wc == pytest.approx(wc_ref, rel=1e-3) and zc == pytest.approx(zc_ref, rel=1e-3)
        assert 0 < z < zc < 0.02  # lightly damped, and the hold takes damping away
        critical = tm.critical_izz2_ratio(doc, T)
        ratio = res.columns["Izz_hat_2"] / izz2
        assert res.summary.ok != diverges
        if diverges:
            t_cross = res.columns["t"][np.argmax(ratio > critical)]
            assert ratio.max() > critical and t_cross < res.summary.stop_time - 0.5, (critical, t_cross)
        else:
            assert ratio.max() < critical - 0.2, (ratio.max(), critical)
    cont = flexarm.simulate(path)
    assert not cont.summary.warnings
    assert (cont.columns["Izz_hat_2"] / izz2).max() < tm.critical_izz2_ratio(doc, 0.0) - 0.5


def _two_link_mass_matrix(q):
    """M(q) of spec/urdf/two_link_planar.urdf, derived by hand (as in the regressor test above)."""
    m1, m2, l1, lc1, lc2 = 2.0, 1.5, 1.0, 0.5, 0.4
    i1, i2 = 2.0 / 12.0, 1.5 * 0.64 / 12.0
    c2 = math.cos(q[1])
    return np.array([[m1 * lc1**2 + i1 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + i2, m2 * (lc2**2 + l1 * lc2 * c2) + i2],
                     [m2 * (lc2**2 + l1 * lc2 * c2) + i2, m2 * lc2**2 + i2]])


def test_the_summary_gives_the_arms_lowest_elastic_mode(tmp_path):
    """first_mode_frequency (and elastic_frequency) of an arm: the lowest root of det(K_e - w^2 M_e) = 0 at q0,
    M_e = diag(M(q0), J_m), K_e = [[K, -K], [-K, K]], against the hand-derived M and scipy."""
    from scipy.linalg import eigh

    path = SPEC / "scenarios" / "core" / "two_link_planar.toml"
    res = flexarm.simulate(path, sim__t_final=0.05)
    sc = res.scenario
    q0 = [res.columns["q_1"][0], res.columns["q_2"][0]]
    assert q0 == pytest.approx(list(sc.arm.initial_q), abs=1e-15)
    K, Jm = np.diag(sc.arm.stiffness), np.diag(sc.arm.motor_inertia)
    Me = np.block([[_two_link_mass_matrix(q0), np.zeros((2, 2))], [np.zeros((2, 2)), Jm]])
    Ke = np.block([[K, -K], [-K, K]])
    w = np.sqrt(eigh(Ke, Me, eigvals_only=True)[2:])
    assert res.summary.first_mode_frequency == pytest.approx(w[0], rel=1e-10)
    assert res.summary.elastic_frequency == pytest.approx(w[0], rel=1e-10)
    assert w == pytest.approx([47.3867, 86.8567], abs=1e-4)  # as the scenario's comment says
    # One joint: the lesson's omega_e = sqrt(K (1/J_l + 1/J_m)).
    one = flexarm.simulate(None, plant__kind="flexible_joint", arm__urdf="one_link.urdf", arm__gravity=0.0,
                           arm__stiffness=[40.0], arm__motor_inertia=[0.05], sim__t_final=0.05)
    assert one.summary.first_mode_frequency == pytest.approx(math.sqrt(40.0 * (1 / 0.35 + 1 / 0.05)), rel=1e-10)
    # summary.json says the same.
    p = __import__("subprocess").run([__import__("sys").executable, "-m", "flexarm", "run", str(path), "--out", "res",
                                      "--no-plots", "--set", "sim.t_final=0.05"], cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "res" / "summary.json").read_text())
    assert s["elastic_frequency"] == pytest.approx(w[0], rel=1e-10) and s["first_mode_frequency"] == s["elastic_frequency"]
    assert "first elastic mode" in p.stdout


def test_sampled_arm_stops_when_its_estimates_turn_non_finite_before_the_plant_does():
    # Gains near the largest double overflow the estimates at the first update; with two samples of
    # delay the command built from them reaches the plant two samples later, so the estimates alone
    # must stop the run, in the step after the controller sample that first used them.
    dt = 2e-4
    res = flexarm.simulate(SPEC / "scenarios" / "core" / "two_link_planar.toml", sim__t_final=0.05, controller__sample_period=1e-3,
                           controller__delay_samples=2, adaptation__gamma_J=1.7e308, adaptation__gamma_b=1.7e308)
    assert (res.summary.status, res.summary.reason) == ("diverged", "non-finite state")
    estimates = np.column_stack([res.columns[name] for name in res.columns if "_hat_" in name])
    plant = np.column_stack([arm.joint_array(res, name) for name in ("q", "q_dot", "theta", "theta_dot", "applied_torque")])
    assert np.isfinite(plant).all()
    bad = ~np.isfinite(estimates).all(axis=1)
    assert bad[-1] and not bad[:-1].any()
    assert res.summary.stop_time == pytest.approx(res.columns["t"][-1] + dt, abs=1e-12)


def _final_state(res):
    return np.concatenate([arm.joint_array(res, s)[-1] for s in ("q", "q_dot", "theta", "theta_dot")]
                          + [np.array([res.columns[c][-1] for c in res.columns if "_hat_" in c])])


def test_dopri5_runs_the_arm_and_agrees_with_rk4_at_a_small_step():
    """sim.integrator = dopri5 on the two-link arm (continuous and sampled at 1 ms): the output grid
    kept, the step-size figures reported, the final state within 1e-8 of rk4 at dt = 2.5e-5."""
    toml = SPEC / "scenarios" / "core" / "two_link_planar.toml"
    for period in (0.0, 1e-3):
        ov = {"sim.t_final": 0.5, "controller.sample_period": period}
        fine = flexarm.simulate(flexarm.load_scenario(toml, {**ov, "sim.dt": 2.5e-5}))
        dp = flexarm.simulate(flexarm.load_scenario(toml, {**ov, "sim.integrator": "dopri5", "sim.rtol": 1e-10,
                                                           "sim.atol": 1e-13}))
        assert dp.summary.ok and dp.summary.accepted_steps > 0 and fine.summary.accepted_steps is None
        np.testing.assert_array_equal(dp.t, np.arange(2501) * 2e-4)
        a, b = _final_state(dp), _final_state(fine)
        assert np.max(np.abs(a - b) / (1.0 + np.abs(b))) < 1e-8, period
        loose = flexarm.simulate(flexarm.load_scenario(toml, {**ov, "sim.integrator": "dopri5", "sim.rtol": 1e-5,
                                                              "sim.atol": 1e-8}))
        assert loose.summary.accepted_steps < dp.summary.accepted_steps

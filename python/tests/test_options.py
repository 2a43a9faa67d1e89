"""Core-v2 options from Python and the command line, and a controller of your own in the sampled loop."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import flexarm
from flexarm.cli import main


def lesson_controller(sc: flexarm.Scenario):
    """The lesson's two-loop adaptive law (§5) written in Python, as a user would, for the sampled loop."""
    c, a, p = sc.controller, sc.adaptation, sc.plant
    T = c.sample_period
    (J_lo, J_hi), (b_lo, b_hi) = a.J_bounds, a.b_bounds

    def proj(v, r, lo, hi):
        return 0.0 if (v <= lo and r < 0) or (v >= hi and r > 0) else r

    def law(t, meas, ref, state):
        J_hat, b_hat = (sc.initial.J_hat, sc.initial.b_hat) if state is None else (state["next_J"], state["next_b"])
        q, q_dot, theta, theta_dot = meas
        q_d, qd_d, qdd_d = ref
        e = q - q_d
        e_dot = q_dot - qd_d
        q_dot_r = qd_d - c.lambda_ * e
        q_ddot_r = qdd_d - c.lambda_ * e_dot
        s = q_dot - q_dot_r
        tau_s = p.stiffness * (theta - q)
        tau_s_d = J_hat * q_ddot_r + b_hat * q_dot_r - c.k_s * s
        theta_d = q + tau_s_d / p.stiffness
        u = tau_s - c.k_pm * (theta - theta_d) - c.k_dm * (theta_dot - q_dot_r)
        rJ = proj(J_hat, -a.gamma_J * q_ddot_r * s, J_lo, J_hi)
        rb = proj(b_hat, -a.gamma_b * q_dot_r * s, b_lo, b_hi)
        next_J = min(max(J_hat + T * rJ, J_lo), J_hi)
        next_b = min(max(b_hat + T * rb, b_lo), b_hi)
        return u, {"J_hat": J_hat, "b_hat": b_hat, "filtered_error": s, "desired_torque": tau_s_d,
                   "next_J": next_J, "next_b": next_b}

    return law


def test_own_controller_reproduces_the_built_in_sampled_run():
    sc = flexarm.load_scenario("projection_active", {"controller.sample_period": 1e-3, "sim.t_final": 6.0})
    built_in = flexarm.simulate(sc)
    mine = flexarm.simulate(sc, controller=lesson_controller(sc))
    assert list(mine.columns) == list(built_in.columns)
    for col in ("q", "theta", "J_hat", "b_hat", "motor_torque", "filtered_error", "desired_torque"):
        np.testing.assert_allclose(mine.columns[col], built_in.columns[col], rtol=0, atol=1e-12, err_msg=col)
    assert abs(mine.summary.rms_error - built_in.summary.rms_error) < 1e-12
    assert np.any(built_in.J_hat == 0.22)  # the projection acted in both


def composite_controller(sc: flexarm.Scenario):
    """The composite law (docs/composite.md) written in Python for the sampled loop: u = u_s - k_v (theta' - q')."""
    c, a = sc.controller, sc.adaptation
    T = c.sample_period
    (J_lo, J_hi), (b_lo, b_hi) = a.J_bounds, a.b_bounds

    def proj(v, r, lo, hi):
        return 0.0 if (v <= lo and r < 0) or (v >= hi and r > 0) else r

    def law(t, meas, ref, state):
        J_hat, b_hat = (sc.initial.J_hat, sc.initial.b_hat) if state is None else (state["next_J"], state["next_b"])
        q, q_dot, theta, theta_dot = meas
        q_d, qd_d, qdd_d = ref
        e = q - q_d
        q_dot_r = qd_d - c.lambda_ * e
        q_ddot_r = qdd_d - c.lambda_ * (q_dot - qd_d)
        s = q_dot - q_dot_r
        u_s = J_hat * q_ddot_r + b_hat * q_dot_r - c.k_s * s
        u = u_s - c.k_v * (theta_dot - q_dot)
        rJ = proj(J_hat, -a.gamma_J * q_ddot_r * s, J_lo, J_hi)
        rb = proj(b_hat, -a.gamma_b * q_dot_r * s, b_lo, b_hi)
        next_J = min(max(J_hat + T * rJ, J_lo), J_hi)
        next_b = min(max(b_hat + T * rb, b_lo), b_hi)
        return u, {"J_hat": J_hat, "b_hat": b_hat, "filtered_error": s, "desired_torque": u_s,
                   "next_J": next_J, "next_b": next_b}

    return law


def test_the_composite_law_in_python_reproduces_the_built_in_sampled_run():
    """controller.kind = composite, sampled with a delay: the law as docs/composite.md writes it, to 1e-12."""
    sc = flexarm.load_scenario("soft_joint", {"controller.kind": "composite", "controller.k_v": 1.5,
                                              "controller.sample_period": 2e-3, "controller.delay_samples": 1,
                                              "adaptation.J_bounds": [0.05, 0.3], "sim.t_final": 6.0})
    built_in = flexarm.simulate(sc)
    mine = flexarm.simulate(sc, controller=composite_controller(sc))
    assert built_in.summary.ok and list(mine.columns) == list(built_in.columns)
    for col in ("q", "theta", "J_hat", "b_hat", "motor_torque", "filtered_error", "desired_torque"):
        np.testing.assert_allclose(mine.columns[col], built_in.columns[col], rtol=0, atol=1e-12, err_msg=col)
    assert np.any(built_in.J_hat == 0.3)  # the projection acted in both
    lesson = flexarm.simulate(sc.with_overrides({"controller.kind": "two_loop_adaptive"}))
    assert np.abs(lesson.motor_torque - built_in.motor_torque).max() > 0.1  # and it is not the lesson's law


def test_own_controller_needs_sampled_control():
    with pytest.raises(flexarm.ScenarioError) as info:
        flexarm.simulate(flexarm.load_scenario(), controller=lambda t, m, r, s: (0.0, s))
    assert info.value.key == "controller.sample_period"


def test_options_are_scenario_keys_python_arguments_and_cli_flags(tmp_path):
    r = flexarm.simulate(actuator__max_torque=0.6, controller__sample_period=1e-3, sim__t_final=3.0)
    assert 0 < r.summary.saturation_fraction < 1
    assert np.max(np.abs(r.applied_torque)) <= 0.6
    scenario = tmp_path / "sat.toml"
    scenario.write_text('name = "sat"\n[actuator]\nmax_torque = 0.6\n[controller]\nsample_period = 1e-3\n'
                        '[sim]\nt_final = 3.0\n', encoding="utf-8")
    assert main(["run", str(scenario), "--no-plots", "--out", str(tmp_path / "a")]) == 0
    assert main(["run", "--no-plots", "--out", str(tmp_path / "b"), "--set", "actuator.max_torque=0.6",
                 "--set", "controller.sample_period=1e-3", "--set", "sim.t_final=3.0"]) == 0
    for d in ("a", "b"):
        s = json.loads((tmp_path / d / "summary.json").read_text())
        assert s["saturation_fraction"] == pytest.approx(r.summary.saturation_fraction, abs=0)
        header = (tmp_path / d / "trace.csv").read_text().splitlines()[0].split(",")
        assert header[:13] == list(flexarm.PROFILE_COLUMNS) and "applied_torque" in header


def test_core_keys_are_validated_with_their_key(capsys):
    assert main(["run", "--set", "controller.inner_loop=pid"]) == 2
    assert "controller.inner_loop: must be one of servo, servo_feedforward" in capsys.readouterr().err
    assert main(["run", "--set", "sensing.velocity=filtered_difference"]) == 2
    assert "sensing.velocity: needs controller.sample_period > 0" in capsys.readouterr().err
    assert main(["run", "--set", "controller.stiffness=banana"]) == 2
    assert 'controller.stiffness: must be a number or "plant"' in capsys.readouterr().err


def test_a_slow_sample_period_is_flagged(capsys, tmp_path):
    r = flexarm.simulate(controller__sample_period=0.025, sim__t_final=1.0)
    assert [k for k, _ in r.summary.warnings] == ["controller.sample_period"]
    main(["run", "--no-plots", "--out", str(tmp_path), "--set", "controller.sample_period=0.025", "--set", "sim.t_final=1"])
    assert "warning: controller.sample_period" in capsys.readouterr().err


def test_model_mismatch_is_a_scenario():
    exact = flexarm.simulate()
    wrong = flexarm.simulate(controller__stiffness=30.0)
    assert wrong.summary.rms_error != exact.summary.rms_error
    assert flexarm.simulate(controller__stiffness=40.0).summary.rms_error == exact.summary.rms_error


def test_scenario_show_round_trips_core_keys(tmp_path, capsys):
    assert main(["scenario", "show", "--set", "sensing.link_counts=4096", "--set", "controller.stiffness=35"]) == 0
    text = capsys.readouterr().out
    f = tmp_path / "shown.toml"
    f.write_text(text, encoding="utf-8")
    sc = flexarm.load_scenario(f)
    assert sc.sensing.link_counts == 4096 and sc.controller.stiffness == 35.0 and sc.controller.motor_inertia == "plant"
    assert not math.isnan(flexarm.simulate(sc).summary.rms_error)

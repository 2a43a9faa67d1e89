"""A controller of one's own on the flexible link and the n-joint arm: the built-in law rewritten in
Python, driving the same sampled loop (measurement with its noise, quantization, delay and filtered
velocities; the reference at the sample; the command held, delayed and saturated), matches the
built-in sampled run to 1e-12; and a law that returns the wrong thing is told so, naming u, its shape
and t."""

from __future__ import annotations

import numpy as np
import pytest

import flexarm
from flexarm import _core, arm

needs_arm = pytest.mark.skipif(not arm.available, reason="flexarm built without Pinocchio")

#: what the link's and the arm's built-in sampled run see: noise, encoder counts, filtered velocities, one sample's delay
SENSED = {"controller.sample_period": 1e-3, "controller.delay_samples": 1, "sensing.link_noise": 1e-4,
          "sensing.motor_noise": 1e-4, "sensing.seed": 3, "sensing.link_counts": 8192, "sensing.motor_counts": 8192,
          "sensing.velocity": "filtered_difference", "sensing.velocity_cutoff": 300.0}


def proj(a, rate, lo, hi):
    """The box projection of the adaptation rate, per coordinate (control/projection.hpp)."""
    return np.where(((a <= lo) & (rate < 0)) | ((a >= hi) & (rate > 0)), 0.0, rate)


def link_law(sc: flexarm.Scenario):
    """The flexible link's built-in law, written from docs/flexible_link.md: the lesson's adaptive outer
    loop, its desired torque on the hub with a rigid drive; behind an elastic joint the motor servo
    after it, on the motor's encoder."""
    c, a = sc.controller, sc.adaptation
    elastic, K = sc.plant.drive == "elastic", sc.plant.stiffness
    T = c.sample_period
    lo, hi = np.array([a.J_bounds[0], a.b_bounds[0]]), np.array([a.J_bounds[1], a.b_bounds[1]])

    def law(t, meas, ref, state):
        est = np.array([sc.initial.J_hat, sc.initial.b_hat]) if state is None else state["next"]
        q, q_dot, _, _ = meas
        q_d, qd_d, qdd_d = ref
        e = q - q_d
        q_dot_r = qd_d - c.lambda_ * e
        q_ddot_r = qdd_d - c.lambda_ * (q_dot - qd_d)
        s = q_dot - q_dot_r
        tau_d = est[0] * q_ddot_r + est[1] * q_dot_r - c.k_s * s
        u = tau_d
        if elastic:
            theta, theta_dot = meas[2], meas[3]
            u = K * (theta - q) - c.k_pm * (theta - (q + tau_d / K)) - c.k_dm * (theta_dot - q_dot_r)
        rate = proj(est, np.array([-a.gamma_J * q_ddot_r * s, -a.gamma_b * q_dot_r * s]), lo, hi)
        nxt = np.minimum(np.maximum(est + T * rate, lo), hi)
        return u, {"J_hat": est[0], "b_hat": est[1], "filtered_error": s, "desired_torque": tau_d, "next": nxt}

    return law


def arm_law(sc: flexarm.Scenario):
    """The n-joint arm's built-in law (docs/arm.md): Slotine–Li adaptive on the regressor Y (Pinocchio's,
    flexarm._pinocchio.regressor) with the motor servo, on the gains the core resolved for the loop."""
    p = dict(_core.SampledRun(sc.to_dict()).parameters())
    lam, k_s = p["lambda"][0], p["k_s"][0]
    K, k_pm, k_dm = (np.array(p[k]) for k in ("stiffness", "k_pm", "k_dm"))
    gamma, lo, hi = (np.array(p[k]) for k in ("gamma", "estimate_min", "estimate_max"))
    assert p["feedforward"] == [0.0] and p["leakage"] == [0.0] and p["physical_consistency"] == [0.0]
    a0 = np.array(p["initial_estimates"])
    T, n = sc.controller.sample_period, len(K)
    urdf, g = sc.arm.urdf, sc.arm.gravity

    def law(t, meas, ref, state):
        a = a0 if state is None else state["next"]
        q, v, th, th_dot = meas
        q_d, qd_d, qdd_d = ref
        e = q - q_d
        q_dot_r = qd_d - lam * e
        q_ddot_r = qdd_d - lam * (v - qd_d)
        s = v - q_dot_r
        Y = np.asarray(flexarm._pinocchio.regressor(urdf, [], g, q, v, q_dot_r, q_ddot_r))
        tau_d = Y @ a[:10 * n] + a[10 * n:] * q_dot_r - k_s * s
        theta_d = q + tau_d / K
        u = K * (th - q) - k_pm * (th - theta_d) - k_dm * (th_dot - q_dot_r)
        rate = -gamma * np.concatenate([Y.T @ s, q_dot_r * s])
        nxt = np.minimum(np.maximum(a + T * proj(a, rate, lo, hi), lo), hi)
        return u, {"filtered_error": s, "desired_torque": tau_d, "estimates": a, "next": nxt}

    return law


def same_run(mine, built_in, atol=1e-12):
    assert list(mine.columns) == list(built_in.columns)
    for name in built_in.columns:
        np.testing.assert_allclose(mine.columns[name], built_in.columns[name], rtol=0, atol=atol, err_msg=name)
    a, b = mine.summary.to_dict(), built_in.summary.to_dict()
    assert a.keys() == b.keys()
    for k, v in b.items():
        if isinstance(v, float):
            assert a[k] == pytest.approx(v, rel=1e-10, abs=1e-12), k
        else:
            assert a[k] == v, k


def test_the_links_built_in_law_in_python_matches_the_built_in_sampled_run():
    sc = flexarm.load_scenario("quanser_flexible_link", {**SENSED, "sim.t_final": 2.0})
    built_in = flexarm.simulate(sc)
    mine = flexarm.simulate(sc, controller=link_law(sc))
    assert built_in.summary.ok and "eta_dot_3" in built_in.columns and "q_measured" in built_in.columns
    same_run(mine, built_in)
    assert np.all(built_in.applied_torque[:2] == 0.0) and np.any(built_in.applied_torque != 0.0)  # the delay acted


def test_the_links_reference_is_the_shaped_filtered_command_and_its_u_goes_through_the_notch():
    sc = flexarm.load_scenario("quanser_flexible_link", {"controller.sample_period": 1e-3, "link.shaper": "zv",
                                                         "link.prefilter_order": 2, "link.prefilter_cutoff": 30.0,
                                                         "link.notch": "command", "sim.t_final": 0.6})
    built_in = flexarm.simulate(sc)
    mine = flexarm.simulate(sc, controller=link_law(sc))
    same_run(mine, built_in)
    assert np.abs(built_in.q_command - built_in.q_ref).max() > 1e-3  # the shaper and prefilter changed the command
    assert np.abs(built_in.applied_torque - built_in.motor_torque).max() > 1e-6  # the notch filtered the command


def test_the_link_behind_an_elastic_joint_gets_the_motor_command():
    sc = flexarm.load_scenario("link_on_elastic_joint", {**SENSED, "sim.t_final": 1.0})
    built_in = flexarm.simulate(sc)
    mine = flexarm.simulate(sc, controller=link_law(sc))
    assert built_in.summary.ok and "theta_measured" in built_in.columns
    same_run(mine, built_in)


@needs_arm
def test_the_arms_built_in_law_in_python_matches_the_built_in_sampled_run():
    sc = flexarm.load_scenario("two_link_planar", {**SENSED, "sim.t_final": 0.5})
    built_in = flexarm.simulate(sc)
    mine = flexarm.simulate(sc, controller=arm_law(sc))
    assert built_in.summary.ok and "q_measured_2" in built_in.columns
    same_run(mine, built_in)
    assert np.abs(built_in.columns["m_hat_2"] - built_in.columns["m_hat_2"][0]).max() > 1e-6  # it adapted


@needs_arm
@pytest.mark.parametrize("u,error,words", [
    (0.0, ValueError, "u must have shape (2,), one entry per joint (got shape ()"),
    ([1.0, 2.0, 3.0], ValueError, "u must have shape (2,), one entry per joint (got shape (3,)"),
    ([[1.0, 2.0]], ValueError, "got shape (1, 2)"),
    (["a", "b"], TypeError, "u must hold 2 real numbers, one per joint (got list of dtype <U1"),
    ([1.0, float("nan")], ValueError, "u[1] must be a finite number (got nan"),
])
def test_the_arm_refuses_a_command_that_is_not_one_number_per_joint(u, error, words):
    sc = flexarm.load_scenario("two_link_planar", {"controller.sample_period": 1e-3, "sim.t_final": 0.01})
    with pytest.raises(error) as info:
        flexarm.simulate(sc, controller=lambda t, m, r, s: (u, s))
    assert words in str(info.value) and "at t = 0 s" in str(info.value)


@needs_arm
def test_the_arm_hands_vectors_and_records_the_laws_signals():
    sc = flexarm.load_scenario("two_link_planar", {"controller.sample_period": 1e-3, "sim.t_final": 0.01})
    seen = []

    def law(t, m, r, s):
        seen.append((m.shape, r.shape))
        return np.array([1.0, -2.0]), {"filtered_error": [0.5, 0.25], "desired_torque": np.array([3.0, 4.0])}

    res = flexarm.simulate(sc, controller=law)
    assert seen[0] == ((4, 2), (3, 2)) and len(seen) == 11  # t = 0, T, ..., 10 T (the last recorded)
    assert np.all(res.motor_torque_2 == -2.0) and np.all(res.filtered_error_1 == 0.5) and np.all(res.desired_torque_2 == 4.0)
    assert np.all(np.isnan(res.columns["m_hat_1"]))  # not given: not a number
    with pytest.raises(ValueError, match=r"state\['estimates'\] must have shape \(22,\)"):
        flexarm.simulate(sc, controller=lambda t, m, r, s: ([0.0, 0.0], {"estimates": [1.0]}))


def test_the_link_refuses_a_command_that_is_not_a_number_and_the_strain_feedback():
    sc = flexarm.load_scenario("quanser_flexible_link", {"controller.sample_period": 1e-3, "sim.t_final": 0.01})
    with pytest.raises(TypeError, match=r"u must be a real number \(got \[0.0\] of type list at t = 0 s\)"):
        flexarm.simulate(sc, controller=lambda t, m, r, s: ([0.0], s))
    with pytest.raises(ValueError, match=r"u must be a finite number \(got inf at t = 0 s\)"):
        flexarm.simulate(sc, controller=lambda t, m, r, s: (float("inf"), s))
    with pytest.raises(flexarm.ScenarioError) as info:
        flexarm.simulate(sc.with_overrides({"link.strain_gain": 0.5}), controller=lambda t, m, r, s: (0.0, s))
    assert info.value.key == "link.strain_gain"
    with pytest.raises(flexarm.ScenarioError) as info:
        flexarm.simulate(sc.with_overrides({"controller.sample_period": 0.0}), controller=lambda t, m, r, s: (0.0, s))
    assert info.value.key == "controller.sample_period"

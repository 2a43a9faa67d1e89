"""Adaptive payload on the flexible link (link.payload = estimate; docs/flexible_link.md, "Adaptive
payload"): the Lyapunov function of the derivation along a run, the projection, the summary."""

import numpy as np
import pytest

import flexarm

from conftest import SPEC

QUANSER = SPEC / "scenarios" / "core" / "quanser_flexible_link.toml"
PAYLOAD = {"plant.tip_mass": 0.03, "link.payload": "estimate", "link.gamma_m": 5.0, "link.payload_bounds": [0.0, 0.1],
           "link.payload_initial": 0.0, "sim.dt": 5e-4}


def _lyapunov(r):
    """V = M_qq s^2 / 2 + m~^2 / (2 gamma_m) + b~^2 / (2 gamma_b) and the rate the proof gives,
    -(k_s + b_h) s^2 - eps s with eps = M_qe^T eta'' (eta'' from the modal equations at each sample)."""
    from flexarm.link import link_model

    sc = r.scenario
    m = link_model(sc, exact_modes=1, points=2)
    s = r.filtered_error
    mt, bt = r.tip_mass_hat - sc.plant.tip_mass, r.b_hat - sc.plant.hub_damping
    V = 0.5 * m.M_qq * s**2 + mt**2 / (2 * sc.link.gamma_m) + bt**2 / (2 * sc.adaptation.gamma_b)
    # eta'' from the model at each sample: f = -D eta' - K eta, q'' = (u - b_h q' - c^T f) / (M_qq - c^T c), eta'' = f - c q''
    c = m.M_qe
    eta = np.column_stack([r.columns[f"eta_{i + 1}"] for i in range(m.r)])
    eta_d = np.column_stack([r.columns[f"eta_dot_{i + 1}"] for i in range(m.r)])
    f = -2 * sc.plant.modal_damping * m.omega_clamped * eta_d - m.omega_clamped**2 * eta
    q_dd = (r.motor_torque - sc.plant.hub_damping * r.q_dot - f @ c) / (m.M_qq - c @ c)
    eps = (f - np.outer(q_dd, c)) @ c
    rate = -(sc.controller.k_s + sc.plant.hub_damping) * s**2 - eps * s
    return V, rate, eps, s


def test_V_changes_at_the_rate_the_proof_gives_and_falls_where_it_says():
    # V(t) - V(0) against the integral of the rate (trapezoid): equal up to the trapezoid's O(dt^2), which
    # halving dt cuts about 4x.
    errs = {}
    for dt in (5e-4, 2.5e-4):
        r = flexarm.simulate(flexarm.load_scenario(QUANSER, {**PAYLOAD, "sim.t_final": 10.0, "sim.dt": dt}))
        V, rate, eps, s = _lyapunov(r)
        integral = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(r.t))])
        scale = float(V.max())
        errs[dt] = float(np.abs(V - V[0] - integral).max()) / scale
        print(f"dt {dt:g}: V(0) = {V[0]:.4g}, max V = {scale:.4g}, V(T) = {V[-1]:.4g}; "
              f"|V - V(0) - int rate| / max V <= {errs[dt]:.3g}")
    assert errs[2.5e-4] < 3e-5 and errs[5e-4] / errs[2.5e-4] > 3
    # V falls over every step on which the proof's rate is negative by a margin (the flexible torque eps s
    # cannot outweigh the damping k_s + b_h there); it may rise only where eps s is the larger.
    k = 0.5 * (rate[1:] + rate[:-1])
    falls = k < -1e-3 * np.abs(k).max()
    assert np.all(np.diff(V)[falls] < 0)
    rises = np.diff(V) > 1e-12 * scale
    assert np.all((-eps * s)[1:][rises] + (-eps * s)[:-1][rises] > 0)
    # and overall the estimates' part shrinks: m~ from -30 g toward 0
    assert abs(r.tip_mass_hat[-1] - 0.03) < 0.1 * 0.03


def test_the_summary_and_the_command_line_report_the_payload(tmp_path):
    r = flexarm.simulate(flexarm.load_scenario(QUANSER, {**PAYLOAD, "sim.t_final": 2.0}))
    s = r.summary
    assert s.tip_mass_hat_final == pytest.approx(float(r.tip_mass_hat[-1]), abs=1e-15)
    assert s.tip_mass_error == pytest.approx(s.tip_mass_hat_final - 0.03, abs=1e-15)
    assert "tip_mass_error" in s.to_dict()
    off = flexarm.simulate(flexarm.load_scenario(QUANSER, {"sim.t_final": 0.5}))
    assert off.summary.tip_mass_hat_final is None and "tip_mass_hat" not in off.columns
    assert "tip_mass_error" not in off.summary.to_dict()


@pytest.mark.parametrize("key,value,rule", [("link.payload_initial", 0.2, "link.payload_bounds"),
                                            ("link.payload_bounds", [0.1, 0.0], "min must be <= max"),
                                            ("link.payload_bounds", [-0.1, 0.1], ">= 0"),
                                            ("link.payload", "guess", "off, estimate")])
def test_bad_payload_options_are_refused_naming_the_key(key, value, rule):
    with pytest.raises(flexarm.ScenarioError, match=key.replace(".", r"\.")) as e:
        flexarm.simulate(flexarm.load_scenario(QUANSER, {**PAYLOAD, "sim.t_final": 0.1, key: value}))
    assert rule in str(e.value) and e.value.key == key


def test_the_analysis_reports_how_well_the_payload_was_identified():
    from flexarm.link import payload_report

    r = flexarm.simulate(flexarm.load_scenario(QUANSER, PAYLOAD | {"sim.t_final": 30.0}))
    a = flexarm.analyze(r)
    p = a.payload
    assert p == payload_report(r)
    m = r.columns["tip_mass_hat"]
    assert p["true"] == 0.03 and p["final"] == m[-1] and p["error"] == pytest.approx(m[-1] - 0.03, abs=1e-15)
    last = r.t >= 22.5
    assert p["mean_last_quarter"] == pytest.approx(np.mean(m[last]), rel=1e-12)
    # The settling time is the first sample from which |m_hat - m| stays inside the band: check both sides of it.
    k = int(np.searchsorted(r.t, p["settling_time"]))
    assert np.all(np.abs(m[k:] - 0.03) <= p["band"]) and abs(m[k - 1] - 0.03) > p["band"]
    assert p["band"] == pytest.approx(1.5e-3) and not p["on_bound"] and p["excitation"] > 0
    assert "payload (link.payload = estimate" in a.report()
    # Bounds that exclude the truth: the estimate ends on the bound and never settles.
    a2 = flexarm.analyze(flexarm.simulate(flexarm.load_scenario(QUANSER, PAYLOAD | {"sim.t_final": 10.0, "link.payload_bounds": [0.0, 0.01]})))
    assert a2.payload["on_bound"] and a2.payload["settling_time"] is None
    assert flexarm.analyze(flexarm.simulate(flexarm.load_scenario(QUANSER, {"sim.t_final": 1.0}))).payload is None


def test_the_payload_estimate_under_sampled_control_finds_the_same_mass():
    """The sampled loop (1 kHz, the tip-mass law integrated once per sample) against the continuous one."""
    cont = flexarm.simulate(flexarm.load_scenario(QUANSER, PAYLOAD | {"sim.t_final": 60.0}))
    samp = flexarm.simulate(flexarm.load_scenario(QUANSER, PAYLOAD | {"sim.t_final": 60.0, "controller.sample_period": 1e-3}))
    assert samp.summary.ok, samp.summary.reason
    late = samp.t > 40.0
    m_c, m_s = cont.columns["tip_mass_hat"], samp.columns["tip_mass_hat"]
    assert abs(np.mean(m_s[late]) - 0.03) < 1e-3  # within 1 g of the truth, as the continuous loop is
    assert abs(np.mean(m_s[late]) - np.mean(m_c[late])) < 5e-4
    # J_hat = J_0 + L^2 m_hat holds under sampled control too.
    from flexarm.link import link_model

    p = samp.scenario.plant
    J_0 = link_model(samp.scenario.with_overrides({"plant.tip_mass": 0.0}), exact_modes=1, points=2).M_qq
    np.testing.assert_allclose(samp.J_hat, J_0 + p.beam_length**2 * m_s, rtol=0, atol=1e-15)

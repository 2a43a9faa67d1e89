"""Truncation and spillover (Problem 5): the design model's modes, the omitted modes' energy, input
shaping, and the spillover study (docs/flexible_link.md)."""

import math

import numpy as np
import pytest

import flexarm
import flexarm.study as fs
from flexarm.link import closed_loop_matrix, link_model

from conftest import SPEC

QUANSER = SPEC / "scenarios" / "core" / "quanser_flexible_link.toml"
STEP = {"reference.amplitudes": [], "reference.frequencies": [], "reference.phases": [], "reference.offset": 0.3}


def _sc(**over):
    return flexarm.load_scenario(QUANSER, {"sim.t_final": 2.0, **over})


def _impulses(kind, w, z):
    """The shaper's impulses as the literature writes them (Singer and Seering)."""
    K = math.exp(-z * math.pi / math.sqrt(1 - z * z))
    T = math.pi / (w * math.sqrt(1 - z * z))
    if kind == "zv":
        return np.array([1, K]) / (1 + K), np.array([0, T])
    return np.array([1, 2 * K, K * K]) / (1 + K) ** 2, np.array([0, T, 2 * T])


@pytest.mark.parametrize("kind", ["zv", "zvd"])
def test_the_shaped_command_is_the_sum_of_delayed_scaled_references(kind):
    w, z = 25.0, 0.05
    # An offset makes the reference start away from the hub (q(0) = 0): a step at t = 0 the shaper shapes too.
    r = flexarm.simulate(_sc(**{"link.shaper": kind, "link.shaper_frequency": w, "link.shaper_damping": z,
                                "reference.offset": 0.1}))
    A, T = _impulses(kind, w, z)
    # The residual vibration of the mode vanishes: sum A_i exp(z w t_i) exp(i w_d t_i) = 0 (ZVD: also its slope).
    wd = w * math.sqrt(1 - z * z)
    assert abs(np.sum(A * np.exp(z * w * T + 1j * wd * T))) < 1e-12
    p = r.scenario.reference

    def q_d(t):  # the hub's initial angle (at rest) before t = 0
        q = p.offset + sum(a * np.sin(f * t) for a, f in zip(p.amplitudes, p.frequencies))
        return np.where(t < 0, r.scenario.initial.state[0], q)

    expect = sum(a * q_d(r.t - ti) for a, ti in zip(A, T))
    np.testing.assert_allclose(r.q_command, expect, rtol=0, atol=1e-14)
    assert r.q_command[0] == pytest.approx(A[0] * 0.1, abs=1e-15)  # the first impulse's share of the step
    np.testing.assert_allclose(r.q_ref, q_d(r.t), rtol=0, atol=1e-15)  # the error is against the unshaped reference
    np.testing.assert_allclose(r.error, r.q - r.q_ref, rtol=0, atol=1e-15)


def test_a_shaper_tuned_on_the_closed_loop_mode_leaves_it_no_residual_vibration():
    # Frozen estimates (no adaptation): the loop is linear, x' = A x + B q_d, and a step in q_d excites the
    # flexible pole lambda_f through the modal coordinate z_f = w^T x (w its left eigenvector). After the
    # last impulse of a shaper tuned on lambda_f, z_f sits at its steady value: no residual vibration.
    # The impulses fall between grid points, so the shaped step switches up to one dt late: a residual of
    # order omega dt of the unshaped one; dt = 1e-4 s keeps it below 1e-3.
    base = {**STEP, "plant.modes": 1, "adaptation.gamma_J": 0.0, "adaptation.gamma_b": 0.0, "sim.t_final": 1.0,
            "sim.dt": 1e-4}
    sc = _sc(**base)
    m = link_model(sc)
    A = closed_loop_matrix(m, sc, sc.initial.J_hat, sc.initial.b_hat)
    lam, W = np.linalg.eig(A.T)
    k = int(np.argmax(lam.imag))
    wf, lf = W[:, k], lam[k]
    w, z = abs(lf), -lf.real / abs(lf)
    T_last = 2 * math.pi / (w * math.sqrt(1 - z * z))  # ZVD's last impulse; ZV's is at half of it
    swing = {}
    for kind in ("none", "zv", "zvd"):
        r = flexarm.simulate(sc, link__shaper=kind, link__shaper_frequency=w, link__shaper_damping=z)
        x = np.column_stack([r.q, r.eta_1, r.q_dot, r.eta_dot_1])
        zf = x @ wf
        after = r.t > T_last + 1e-9
        swing[kind] = float(np.abs(zf[after] - zf[-1]).max())
    assert swing["zv"] < 1e-3 * swing["none"]
    assert swing["zvd"] < 1e-3 * swing["none"]


def test_the_omitted_modes_energy_is_that_of_the_modes_above_the_design():
    sc = _sc(**{**STEP, "plant.modes": 4, "link.design_modes": 2, "sim.dt": 2.5e-4})
    r = flexarm.simulate(sc)
    m = link_model(sc)
    e = sum(0.5 * (r.columns[f"eta_dot_{i + 1}"] ** 2 + m.omega_clamped[i] ** 2 * r.columns[f"eta_{i + 1}"] ** 2)
            for i in (2, 3))
    np.testing.assert_allclose(r.omitted_energy, e, rtol=1e-12, atol=1e-300)
    assert r.summary.omitted_energy_peak == pytest.approx(e.max(), rel=1e-12)
    assert r.summary.omitted_energy_mean == pytest.approx(e.mean(), rel=1e-9)
    assert r.summary.omitted_energy_peak > 0
    full = flexarm.simulate(sc, link__design_modes=0)
    assert "omitted_energy" not in full.columns and full.summary.omitted_energy_peak == 0.0


@pytest.mark.parametrize("key,value,rule", [("link.design_modes", 4, "at most plant.modes"),
                                            ("link.shaper_damping", 1.0, "< 1"),
                                            ("link.shaper", "notch", "zvd")])
def test_bad_link_options_are_refused_naming_the_key(key, value, rule):
    with pytest.raises(flexarm.ScenarioError, match=key.replace(".", r"\.")) as e:
        flexarm.simulate(_sc(**{key: value}))
    assert rule in str(e.value) and e.value.key == key


def test_the_spillover_study_finds_what_its_numbers_say():
    st = fs.study("spillover", t_final=3.0)
    f = st.facts
    rows = {(r["command"], r["shaper"], r["plant_modes"]): r for r in st.rows}
    assert all(r["status"] == "ok" for r in st.rows)
    # The step reaches the omitted modes far more than the smooth reference.
    assert f["omitted_ratio_step_smooth"] > 5
    # Shaping on the design model's first mode lowers the step's peak modal energy and tip deflection ...
    assert f["peak_cut_zv"] > 3 and f["peak_cut_zvd"] > 3 and f["tip_step"] > 2 * f["tip_zvd"]
    assert f["vibration_cut_zvd"] > 2 and f["omitted_cut_zvd"] > 1.5
    # ... at a price in tracking (its delay), which unit weights make dominate J_c, on both commands.
    assert f["rms_cost_zvd"] > 0.1 and f["Jc_change_step_zvd"] > 0 and f["Jc_change_smooth_zvd"] > 1
    assert rows[("step", "zvd", 5)]["peak_tip_deflection"] < rows[("step", "none", 5)]["peak_tip_deflection"]
    # The notch on the hub torque lowers the step's peak tip deflection but leaves more vibration: the frozen loop
    # says why (the collocated loop's damping of the mode is notched away); against noise fed back it pays.
    assert f["tip_notch"] < f["tip_step"] and f["residual_rise_notch"] > 10
    assert f["damping_mode1_notch"] < 0.25 * f["damping_mode1_loop"]
    assert f["noise_vibration_cut_notch"] > 1.05 and f["noise_tip_notch"] < f["noise_tip"]
    # The low-pass cuts the step's vibration at a price in tracking, a large one on the smooth reference.
    assert f["tip_lowpass"] < 0.6 * f["tip_step"] and f["vibration_cut_lowpass"] > 2
    assert f["rms_cost_lowpass"] > 0 and f["Jc_change_smooth_lowpass"] > 1
    assert all(r["status"] == "ok" for r in st.rows) and len(st.rows) == 13
    for k in ("omitted_peak_step", "peak_cut_zv", "peak_cut_zvd", "omitted_cut_zvd", "residual_rise_notch",
              "damping_mode1_notch", "noise_vibration_cut_notch", "vibration_cut_lowpass"):
        assert f"{f[k]:.3g}" in st.finding, k

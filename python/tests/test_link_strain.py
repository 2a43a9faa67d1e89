"""Direct strain feedback on the flexible link (link.strain_gain) from Python: the frozen loop of
flexarm.link against the simulation, the damping it adds to the modes, and the rules
(docs/flexible_link.md, "Strain feedback")."""

import numpy as np
import pytest
from scipy.linalg import expm

import flexarm
from flexarm.link import frozen_loop_matrix, link_model

from conftest import SPEC

QUANSER = SPEC / "scenarios" / "core" / "quanser_flexible_link.toml"


def _flexible_modes(A, r):
    """(damping ratios, frequencies) of the r fastest oscillatory eigenvalues of A (the flexible modes; the
    slow rigid-body pair, oscillatory at some gains, is left out), slowest first."""
    z = np.linalg.eigvals(A)
    osc = sorted((w for w in z if w.imag > 1e-6), key=abs)[-r:]
    return np.array([-w.real / abs(w) for w in osc]), np.array([abs(w) for w in osc])


@pytest.mark.parametrize("k_eps", [-0.5, 1.0])
def test_the_frozen_loop_with_strain_feedback_is_the_simulation_linearised(k_eps):
    sc = flexarm.load_scenario(QUANSER, {"adaptation.gamma_J": 0.0, "adaptation.gamma_b": 0.0, "reference.amplitudes": [0.0, 0.0],
                                         "initial.state": [0.02, 0.0, 0.02, 0.0], "sim.t_final": 2.0, "link.strain_gain": k_eps})
    r = flexarm.simulate(sc)
    assert r.summary.ok, r.summary.reason
    np.testing.assert_allclose(r.columns["strain_feedback"], k_eps * sc.plant.beam_EI * r.root_curvature, rtol=0, atol=1e-15)
    m = link_model(sc)
    A = frozen_loop_matrix(m, sc, sc.initial.J_hat, sc.initial.b_hat)
    n = m.r + 1
    x0 = np.zeros(2 * n)
    x0[0] = 0.02
    worst = 0.0
    for k in range(0, len(r), 400):
        x = expm(A * r.t[k]) @ x0
        sim = [r.q[k], *(r.columns[f"eta_{i + 1}"][k] for i in range(m.r))]
        worst = max(worst, float(np.max(np.abs(np.asarray(sim) - x[:n]))))
    assert worst < 1e-8 * 0.02


def test_strain_gain_moves_the_damping_of_the_modes():
    """The frozen loop of the Quanser link: k_eps = 0.5 and 1 damp every flexible mode more than k_eps = 0;
    larger gains keep damping modes 2 and 3 more but stiffen mode 1 (its frequency climbs), whose damping
    then falls back; negative gains take damping away but the loop stays stable down to -1."""
    sc = flexarm.load_scenario(QUANSER)
    m = link_model(sc)
    zeta, w = {}, {}
    for k in (-0.9, -0.5, 0.0, 0.5, 1.0, 3.0, 10.0):
        s = sc.with_overrides({"link.strain_gain": k})
        A = frozen_loop_matrix(m, s, s.initial.J_hat, s.initial.b_hat)
        zeta[k], w[k] = _flexible_modes(A, m.r)
        assert max(np.linalg.eigvals(A).real) < 0, k
    assert np.all(zeta[0.5] > zeta[0.0]) and np.all(zeta[1.0] > zeta[0.0])
    assert np.all(np.diff([zeta[k][1:] for k in (0.0, 1.0, 3.0, 10.0)], axis=0) > 0)  # modes 2, 3: more and more
    assert zeta[10.0][0] < zeta[1.0][0] and w[10.0][0] > 2 * w[0.0][0]  # mode 1 stiffens and loses damping again
    assert np.all(zeta[-0.5] < zeta[0.0]) and np.all(zeta[-0.9] < zeta[-0.5])


def test_strain_feedback_in_the_adaptive_run_and_its_analysis():
    off = flexarm.simulate(QUANSER)
    on = flexarm.simulate(QUANSER, link__strain_gain=1.0)
    assert on.summary.ok
    # Less modal motion and tip deflection; the hub tracks somewhat worse (the trade the gain makes).
    assert on.summary.cost_modal + on.summary.cost_modal_rate < 0.8 * (off.summary.cost_modal + off.summary.cost_modal_rate)
    assert on.summary.peak_tip_deflection < 0.85 * off.summary.peak_tip_deflection
    assert on.summary.rms_error > off.summary.rms_error
    a_on, a_off = flexarm.analyze(on), flexarm.analyze(off)
    assert a_on.least_modal_damping > a_off.least_modal_damping


def test_the_rules_name_the_key():
    with pytest.raises(ValueError, match="link.strain_gain: must be > -1"):
        flexarm.simulate(QUANSER, link__strain_gain=-1.0)
    with pytest.raises(ValueError, match="link.strain_gain: must be 0 with plant.drive = elastic"):
        flexarm.simulate(SPEC / "scenarios" / "core" / "link_on_elastic_joint.toml", link__strain_gain=0.5)

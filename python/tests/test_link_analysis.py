"""flexarm analyze for a flexible link, its mode shapes and the composite index J_c (docs/flexible_link.md)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

import flexarm
from flexarm.link import analyze_link, cantilever_frequency_function, composite_index, link_model, plant_matrix

from conftest import SPEC

QUANSER = SPEC / "scenarios" / "core" / "quanser_flexible_link.toml"


def _short(**over):
    return flexarm.load_scenario(QUANSER, {"sim.t_final": 2.0, **over})


def _hub_function(beta, iota, mu, j):
    """det of the boundary conditions in the classic basis cos, sin, cosh, sinh, divided by cosh^2:
    an independent writing of the hub problem (W(0) = 0, W''(0) + iota b^4 W'(0) = 0 at the root,
    W''(1) - j b^4 W'(1) = 0 and W''' (1) + mu b^4 W(1) = 0 at the tip), good for b below about 15."""
    b = beta
    c, s, C, S = math.cos(b), math.sin(b), math.cosh(b), math.sinh(b)
    A = np.array([[1, 0, 1, 0],
                  [-1, iota * b**3, 1, iota * b**3],
                  [-c + j * b**3 * s, -s - j * b**3 * c, C - j * b**3 * S, S - j * b**3 * C],
                  [s + mu * b * c, -c + mu * b * s, S + mu * b * C, C + mu * b * S]])
    return np.linalg.det(A) / C**2


def _roots(f, n, lo=0.05, hi=15.0, step=0.01):
    out, x = [], lo
    fx = f(x)
    while len(out) < n and x < hi:
        y = x + step
        fy = f(y)
        if fx == 0 or fx * fy < 0:
            out.append(brentq(f, x, y, xtol=1e-14, rtol=1e-15))
        x, fx = y, fy
    return np.array(out)


@pytest.mark.parametrize("tip_mass,tip_inertia,hub", [(0.0, 0.0, 2.08e-3), (0.03, 0.0, 2.08e-3), (0.02, 2e-5, 5e-4)])
def test_exact_hub_roots_match_an_independent_solver(tip_mass, tip_inertia, hub):
    sc = _short(**{"plant.tip_mass": tip_mass, "plant.tip_inertia": tip_inertia, "plant.hub_inertia": hub})
    p = sc.plant
    m = link_model(sc, exact_modes=4)
    iota, mu, j = hub / (p.beam_mass * p.beam_length**2), tip_mass / p.beam_mass, tip_inertia / (p.beam_mass * p.beam_length**2)
    ref = _roots(lambda b: _hub_function(b, iota, mu, j), 4)
    np.testing.assert_allclose(m.beta_hub, ref, rtol=1e-9)
    # The clamped basis solves the closed-form cantilever equation with that tip mass and inertia.
    ref_c = _roots(lambda b: float(cantilever_frequency_function(b, mu, j)), p.modes)
    np.testing.assert_allclose(m.beta_clamped, ref_c, rtol=1e-10)
    # The r-mode model's frequencies on the hub are upper bounds of the exact ones and close to them.
    w = m.omega_model_hub
    assert np.all(w >= m.omega_hub[:p.modes] * (1 - 1e-12))
    assert np.all(w / m.omega_hub[:p.modes] - 1 < 1e-3)


def test_analyze_a_link_gives_its_modes_and_link_checks():
    a = flexarm.analyze(_short())
    assert type(a).__name__ == "LinkAnalysis"
    m0 = a.modes[0]
    assert m0.beta_clamped == pytest.approx(1.875104068711961, abs=1e-9)
    assert [round(m.beta_clamped, 4) for m in a.modes] == [1.8751, 4.6941, 7.8548]
    assert all(m.clamped_residual < 1e-12 for m in a.modes)
    assert all(0 <= m.relative_error < 1e-4 for m in a.modes)
    assert m0.exact_hub_hz == pytest.approx(4.649, abs=5e-4)  # docs/flexible_link.md
    assert a.first_frequency == pytest.approx(a.result.summary.elastic_frequency, rel=1e-15)
    names = [c.name for c in a.bandwidth]
    assert "outer loop slower than the first mode on the hub" in names
    assert not any("omega_e" in c.detail or "J_l" in c.requirement for c in a.bandwidth)
    # lambda = 6 and (k_s + b_h)/M_qq = 12.4 rad/s against omega_1 = 29.2 rad/s: ratio 2.35, marginal.
    c = a.check("outer loop slower than the first mode on the hub")
    assert c.verdict == "marginal" and c.value == pytest.approx(29.2118 / ((0.05 + 0.015) / a.model.M_qq), rel=1e-4)
    assert a.check("frozen closed loop stable").verdict == "ok"
    text = a.report()
    assert "first mode on the hub" in text and "composite index" in text
    assert json.loads(json.dumps(a.to_dict()))["kind"] == "flexible_link"


def test_the_linear_link_model_rings_at_the_model_frequencies():
    sc = _short(**{"plant.modal_damping": 0.0, "plant.hub_damping": 0.0})
    m = link_model(sc)
    eig = np.linalg.eigvals(plant_matrix(m, sc))
    im = np.sort(eig.imag[eig.imag > 1e-6])
    np.testing.assert_allclose(im, np.sort(m.omega_model_hub), rtol=1e-10)


def test_the_composite_index_is_the_trapezoid_of_the_trace_over_every_sample():
    r = flexarm.simulate(_short())
    s = r.summary
    ref = composite_index(r)  # numpy's trapezoid over the recorded trace
    for k in ("composite_index", "cost_error", "cost_modal", "cost_modal_rate", "cost_effort"):
        assert getattr(s, k) == pytest.approx(ref[k], rel=1e-10), k
        assert getattr(s, k) > 0
    assert s.composite_index == pytest.approx(s.cost_error + s.cost_modal + s.cost_modal_rate + s.cost_effort, rel=1e-15)
    # Thinning the trace does not change the summary: it is taken over every sample.
    thin = flexarm.simulate(_short(**{"sim.record_every": 7})).summary
    assert thin.composite_index == pytest.approx(s.composite_index, rel=1e-12)
    # Each weight scales its own term only.
    w = flexarm.simulate(_short(**{"link.cost_error": 3.0, "link.cost_effort": 0.0})).summary
    assert w.cost_error == pytest.approx(3 * s.cost_error, rel=1e-12)
    assert w.cost_effort == 0.0 and w.cost_modal == pytest.approx(s.cost_modal, rel=1e-12)
    # The modal terms are twice the time integrals of each mode's strain and kinetic energy.
    m = link_model(r.scenario, exact_modes=1, points=2)
    strain = sum(m.omega_clamped[i] ** 2 * r.columns[f"eta_{i + 1}"] ** 2 for i in range(m.r))
    assert s.cost_modal == pytest.approx(np.trapezoid(strain, r.t) if hasattr(np, "trapezoid") else np.trapz(strain, r.t),
                                         rel=1e-10)


def test_a_joint_run_has_no_link_figures():
    s = flexarm.simulate(sim__t_final=0.5).summary
    assert s.composite_index is None
    assert "composite_index" not in s.to_dict() and "first_mode_frequency" not in s.to_dict()


def test_bad_weight_is_refused_naming_the_key():
    with pytest.raises(flexarm.ScenarioError, match="link.cost_modal"):
        _short(**{"link.cost_modal": -1.0})


def test_the_command_prints_link_figures_and_writes_mode_shapes(tmp_path):
    out = tmp_path / "run"
    p = subprocess.run([sys.executable, "-m", "flexarm", "run", str(QUANSER), "--set", "sim.t_final=1", "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "first mode on hub    29.2118 rad/s (4.6492 Hz)" in p.stdout
    assert "composite index J_c" in p.stdout and "true J_l" not in p.stdout and "elastic frequency" not in p.stdout
    assert (out / "mode_shapes.png").stat().st_size > 1000
    summary = json.loads((out / "summary.json").read_text())
    assert summary["elastic_frequency"] == pytest.approx(29.2118, abs=1e-4) and summary["composite_index"] > 0
    p = subprocess.run([sys.executable, "-m", "flexarm", "analyze", str(QUANSER), "--set", "sim.t_final=1",
                        "--out", str(tmp_path / "an")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "model on hub [Hz]" in p.stdout and "omega_e" not in p.stdout
    assert (tmp_path / "an" / "analysis_mode_shapes.png").exists()

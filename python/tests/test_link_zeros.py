"""Zeros of the flexible link's transfer functions (hub torque -> hub angle, -> tip position) in
flexarm.link: the Rosenbrock pencil against the zero dynamics, the collocated pattern, and the tip zeros
against an independent solution of the continuous beam (docs/flexible_link.md, "Collocated and
non-collocated feedback")."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import flexarm
from flexarm.link import frozen_loop_matrix, link_model, link_zeros, transmission_zeros, zero_dynamics

from conftest import SPEC

QUANSER = SPEC / "scenarios" / "core" / "quanser_flexible_link.toml"


def _model(**over):
    sc = flexarm.load_scenario(QUANSER, over)
    return sc, link_model(sc, exact_modes=1, points=2)


def _continuum_tip_zeros(count, j=0.0):
    """Real zeros s > 0 of hub torque -> tip position of the Euler-Bernoulli beam, in units of
    sqrt(EI / (rho A L^4)). Zero output holds the tip still while the hub turns freely (the torque is
    the free input): V(0) = 0, V(1) = 0, V''(1) + j lambda V'(1) = 0 (tip inertia), V'''(1) = 0 (the tip
    mass does not move, so it drops out), V'''' = -lambda V, lambda = s^2 > 0. The real basis
    e^(+-k x) cos k x, e^(+-k x) sin k x (k = lambda^(1/4) / sqrt 2), the growing ones scaled by e^(-k)."""
    def det(kap):
        k = kap / math.sqrt(2.0)
        lam = kap**4

        def col(sign, trig):
            # f = e^(sign k (x - x0)) trig(k x); derivatives by the complex form Re/Im of e^((sign + i) k x)
            x0 = 1.0 if sign > 0 else 0.0
            mu = complex(sign * k, k)

            def d(x, n):
                v = mu**n * np.exp(mu * x - sign * k * x0)
                return v.real if trig == "cos" else v.imag
            return [d(0.0, 0), d(1.0, 0), d(1.0, 2) + j * lam * d(1.0, 1), d(1.0, 3)]
        M = np.array([col(+1, "cos"), col(+1, "sin"), col(-1, "cos"), col(-1, "sin")]).T
        M = M / np.array([1.0, 1.0, kap**2 + j * lam * kap, kap**3])[:, None]
        return np.linalg.det(M)

    roots, grid = [], np.arange(0.05, 60.0, 0.01)
    vals = [det(g) for g in grid]
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if fa * fb < 0:
            roots.append(brentq(det, a, b, xtol=1e-14) ** 2)  # s = kappa^2 in the frequency scale
            if len(roots) == count:
                break
    return np.array(roots)


def _same(a, b, rtol):
    """Every zero of a has one of b within rtol |z| and the other way round."""
    a, b = np.asarray(a), np.asarray(b)
    assert len(a) == len(b)
    for x, y in ((a, b), (b, a)):
        for z in x:
            assert np.min(np.abs(y - z)) <= rtol * abs(z), z


def test_the_pencil_and_the_zero_dynamics_give_the_same_zeros():
    for over in ({}, {"plant.tip_mass": 0.02, "plant.tip_inertia": 1e-5}, {"plant.modes": 6, "sim.dt": 5e-5, "sim.t_final": 0.1}):
        sc, m = _model(**over)
        for out in ("hub", "tip"):
            a, b = transmission_zeros(m, sc, out), zero_dynamics(m, sc, out)
            assert len(a) == 2 * m.r
            _same(a, b, 1e-8)


def test_the_hub_angle_has_the_clamped_modes_as_zeros_interlacing_with_the_poles():
    # Collocated: the zeros are the link's modes with the hub held, -zeta w_i +- i w_i sqrt(1 - zeta^2),
    # all in the left half-plane, between the poles on the hub: 0 < z_1 < p_1 < z_2 < p_2 < ...
    sc, m = _model(**{"plant.modes": 5, "sim.dt": 1e-4, "sim.t_final": 0.1})
    z = link_zeros(m, sc)
    zeta = sc.plant.modal_damping
    want = np.concatenate([m.omega_clamped * (-zeta + s * 1j * math.sqrt(1 - zeta**2)) for s in (1, -1)])
    _same(z["hub"], want, 1e-9)
    assert z["hub_nmp"] == 0 and z["hub_interlaced"]
    print("hub zeros", np.abs(np.array(z["hub"]))[::2], "poles", z["poles"])


def test_the_tip_position_has_non_minimum_phase_zeros_that_converge_to_the_beams():
    # Non-collocated: real pairs +-s_k (undamped), each pair one zero in the right half-plane. The
    # zeros do not involve the hub (the input is free in the zero dynamics), so a pinned hub has them too,
    # and a tip mass drops out (the tip does not move). The lowest converge to the continuous beam's.
    exact = _continuum_tip_zeros(2)
    for over in ({}, {"plant.tip_mass": 0.02}, {"plant.hub_inertia": 1e-7}):
        sc, m = _model(**{"plant.modes": 20, "plant.modal_damping": 0.0, "sim.dt": 1e-6, "sim.t_final": 1e-3, **over})
        z = np.array(link_zeros(m, sc)["tip"])
        pos = np.sort(z[(np.abs(z.imag) < 1e-6 * np.abs(z)) & (z.real > 0)].real) / m.frequency_scale
        print(over, "tip zeros / sqrt(EI/(rho A L^4))", pos[:3], "beam", exact)
        assert pos[0] == pytest.approx(exact[0], rel=1e-5)
        assert pos[1] == pytest.approx(exact[1], rel=1e-3)
        # symmetric: -s_k is a zero with s_k
        for s in pos[:2]:
            assert np.min(np.abs(z / m.frequency_scale + s)) < 1e-6 * s
    sc, m = _model()
    zz = link_zeros(m, sc)
    assert zz["tip_nmp"] >= 1 and zz["tip_nmp"] <= m.r


def _growth(r, column="tip_deflection", t0=0.5, t1=2.0):
    """Exponential rate of a growing oscillation: the slope of log |peaks| over [t0, t1] [1/s]."""
    y, t = np.abs(r.columns[column]), r.t
    k = np.where((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (t[1:-1] >= t0) & (t[1:-1] <= t1))[0] + 1
    return float(np.polyfit(t[k], np.log(y[k]), 1)[0])


def test_tip_feedback_with_the_hub_laws_gains_grows_at_the_frozen_loops_rate():
    # Estimates frozen: the run is the linear loop; with the tip angle fed back its vibration grows at
    # max Re lambda of frozen_loop_matrix(..., "tip"), and the analysis says the loop is unstable.
    over = {"reference.amplitudes": [], "reference.frequencies": [], "reference.phases": [], "reference.offset": 0.3,
            "adaptation.gamma_J": 0.0, "adaptation.gamma_b": 0.0, "sim.t_final": 2.0, "sim.dt": 2.5e-4}
    hub = flexarm.load_scenario(QUANSER, over)
    tip = hub.with_overrides({"link.measurement": "tip"})
    m = link_model(tip, exact_modes=1, points=2)
    lam = np.linalg.eigvals(frozen_loop_matrix(m, tip, tip.initial.J_hat, tip.initial.b_hat, "tip"))
    lam_hub = np.linalg.eigvals(frozen_loop_matrix(m, hub, hub.initial.J_hat, hub.initial.b_hat, "hub"))
    grow = lam[np.argmax(lam.real)]
    print("frozen loop: tip feedback max Re", grow, "hub feedback max Re", lam_hub.real.max())
    assert lam_hub.real.max() < 0 < grow.real
    r = flexarm.simulate(tip)
    rate = _growth(r)
    print("measured growth rate", rate)
    assert rate == pytest.approx(grow.real, rel=1e-3)
    a = flexarm.analyze(r)
    c = a.check("frozen closed loop stable")
    assert c.verdict == "fail" and "link.measurement = hub" in c.change
    assert flexarm.analyze(flexarm.simulate(hub)).check("frozen closed loop stable").verdict == "ok"

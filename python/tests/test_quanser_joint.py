"""The Quanser Rotary Flexible Joint scenario: its numbers are the ones its sources give (recomputed
here from the cited geometry, masses and gear data, not read from the file), it validates, runs
through the rig's encoders, and its omega_e is sqrt(Ks (1/J_eq + 1/J_l)) of those numbers."""

import math

import numpy as np
import pytest

import flexarm

from conftest import SPEC

RFJ = SPEC / "scenarios" / "core" / "quanser_flexible_joint.toml"
INCH = 0.0254


def spring_stiffness():
    """config_rotflex.m's linearised stiffness of the two springs: medium spring, hub B, arm 2."""
    length, preload, rate = 1.25 * INCH, 1.33, 0.368e3 * 0.85
    d, R, r = 1.00 * INCH, 3.5 * INCH, 1.25 * INCH
    D = r**2 + (R - d) ** 2
    return (2 * R / D**1.5 * (D * d - R * r**2) * preload
            + 2 * R / D**1.5 * (D**1.5 * d - D * length * d + R * r**2 * length) * rate)


def arm_inertia():
    """Main arm (64 g, 11.75 in, about its end) and the short arm (30 g, 6 in) centred 10 in out."""
    main = 0.064 * (11.75 * INCH) ** 2 / 3
    short = 0.030 * (6 * INCH) ** 2 / 12 + 0.030 * (10 * INCH) ** 2
    return main + short


def servo_inertia():
    """config_srv02.m, high gear: Kg^2 eta_g J_m + gears + the module body (ROTFLEX load)."""
    oz_in = 0.2780139 * INCH  # N·m per oz·in
    jm = (5.523e-5 + 1e-5) * oz_in  # rotor + tachometer [kg·m²]
    gear = lambda m, teeth_diameter_in: m * (teeth_diameter_in / 2 * INCH) ** 2 / 2
    jg = gear(0.005, 0.5) + 2 * gear(0.030, 1.5) + gear(0.083, 2.5)
    return 70**2 * 0.90 * jm + jg + 5e-4


def test_the_numbers_are_those_of_the_cited_scripts():
    p = flexarm.load_scenario(RFJ).plant
    assert p.stiffness == pytest.approx(spring_stiffness(), rel=1e-4)
    assert p.link_inertia == pytest.approx(arm_inertia(), rel=1e-4)
    assert p.motor_inertia == pytest.approx(servo_inertia(), rel=1e-4)
    assert p.link_damping == 0.0 and p.motor_damping == 4.0e-3


def test_natural_frequency_from_the_cited_numbers():
    sc = flexarm.load_scenario(RFJ)
    expected = math.sqrt(spring_stiffness() * (1 / servo_inertia() + 1 / arm_inertia()))
    assert sc.elastic_frequency == pytest.approx(expected, rel=1e-4)
    assert sc.elastic_frequency == pytest.approx(28.35, abs=0.01)  # 4.51 Hz, as docs/arm.md says
    # With the servo held, the arm alone rings at sqrt(Ks / J_l): 17.9 rad/s (2.85 Hz).
    assert math.sqrt(sc.plant.stiffness / sc.plant.link_inertia) == pytest.approx(17.906, abs=0.01)


def test_it_runs_through_4096_count_encoders_and_tracks():
    res = flexarm.simulate(RFJ)
    assert res.summary.ok, res.summary.reason
    assert res.summary.elastic_frequency == pytest.approx(28.35, abs=0.01)
    assert len(res) == 24001
    e = np.asarray(res.columns["error"])
    late = np.sqrt(np.mean(e[-8000:] ** 2))
    assert late < 0.005 < np.sqrt(np.mean(e[:2000] ** 2))  # converges from a model 23 % light
    # The encoders change the run: exact sensing gives a different trace, and not a wildly different one.
    exact = flexarm.simulate(RFJ, sensing__link_counts=0, sensing__motor_counts=0)
    diff = np.max(np.abs(np.asarray(exact.columns["q"]) - np.asarray(res.columns["q"])))
    assert 0 < diff < 0.01

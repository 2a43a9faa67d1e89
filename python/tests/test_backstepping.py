"""controller.inner_loop = "backstepping" from Python and the command line (derivation: docs/analysis.md)."""

from __future__ import annotations

import numpy as np
import pytest

import flexarm
from flexarm.cli import main


def test_the_torque_error_falls_far_below_the_servos():
    servo = flexarm.simulate("benchmark")
    bs = flexarm.simulate(flexarm.load_scenario("benchmark", {"controller.inner_loop": "backstepping"}))
    late = servo.t >= 9.0
    eps_servo = np.max(np.abs(servo.elastic_torque - servo.desired_torque)[late])
    eps_bs = np.max(np.abs(bs.elastic_torque - bs.desired_torque)[late])
    assert eps_bs < 0.1 * eps_servo
    assert bs.rho_hat[-1] == pytest.approx(1 / 0.35, rel=1e-3)
    assert {"rho_hat", "beta_hat", "z2"} <= set(bs.columns)


def test_rules_name_their_key(tmp_path, capsys):
    assert main(["run", "benchmark", "--set", "controller.inner_loop=backstepping", "--set", "controller.sample_period=0.001",
                 "--no-plots", "--out", str(tmp_path / "x")]) == 2
    assert "controller.inner_loop" in capsys.readouterr().err
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.load_scenario("benchmark", {"controller.inner_loop": "backstepping", "controller.k_z2": -1.0})
    assert e.value.key == "controller.k_z2"


def test_analyze_says_which_checks_describe_the_servo_loop():
    a = flexarm.analyze(flexarm.load_scenario("benchmark", {"controller.inner_loop": "backstepping", "sim.t_final": 3.0}),
                        t0=1.0)
    assert any(k == "controller.inner_loop" and "servo" in m for k, m in a.warnings)

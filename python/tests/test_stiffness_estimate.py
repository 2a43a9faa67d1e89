"""adaptation.stiffness = "estimate" from Python and the command line (derivation: docs/analysis.md)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import flexarm
from flexarm.cli import main


def test_a_wrong_nominal_stiffness_is_corrected():
    r = flexarm.simulate(flexarm.load_scenario(
        "benchmark", {"adaptation.stiffness": "estimate", "controller.stiffness": 80.0}))
    k_tilde = np.abs(r.K_hat - 40.0)
    assert r.K_hat[0] == 80.0
    assert np.all(np.diff(k_tilde) <= 1e-9)  # |K_hat - K| never grows
    assert r.K_hat[-1] == pytest.approx(40.0, rel=1e-3)


def test_the_trace_has_the_estimate_column_and_bad_values_name_their_key(tmp_path, capsys):
    out = tmp_path / "est"
    assert main(["run", "benchmark", "--set", "adaptation.stiffness=estimate", "--set", "controller.stiffness=20",
                 "--out", str(out), "--no-plots"]) == 0
    with open(out / "trace.csv", newline="") as f:
        header = next(csv.reader(f))
    assert "K_hat" in header
    capsys.readouterr()
    assert main(["run", "benchmark", "--set", "adaptation.stiffness=guess", "--no-plots", "--out", str(tmp_path / "x")]) == 2
    assert "adaptation.stiffness" in capsys.readouterr().err
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.load_scenario("benchmark", {"adaptation.stiffness": "estimate", "controller.sample_period": 1e-3})
    assert e.value.key == "adaptation.stiffness"

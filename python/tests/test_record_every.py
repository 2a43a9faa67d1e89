"""sim.record_every: a thinned trace (every k-th sample and the last), the summary of the full run."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import flexarm
from flexarm.cli import main


def _rows(n_samples: int, every: int) -> np.ndarray:
    """Indices a stride keeps: 0, e, 2e, ... and the last sample."""
    idx = list(range(0, n_samples, every))
    if idx[-1] != n_samples - 1:
        idx.append(n_samples - 1)
    return np.array(idx)


@pytest.mark.parametrize("overrides", [{}, {"controller.sample_period": 2e-3, "actuator.max_torque": 1.5}])
def test_thinned_trace_is_every_kth_row_and_the_summary_is_unchanged(overrides):
    full = flexarm.simulate(flexarm.load_scenario("benchmark", overrides))
    thin = flexarm.simulate(flexarm.load_scenario("benchmark", {**overrides, "sim.record_every": 7}))
    assert thin.summary.to_dict() == full.summary.to_dict()
    keep = _rows(len(full), 7)
    assert len(thin) == len(keep) == 24000 // 7 + 2
    for name in full.columns:
        np.testing.assert_array_equal(thin.columns[name], full.columns[name][keep], err_msg=name)


def test_cli_writes_the_thinned_trace(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "benchmark", "--set", "sim.record_every=100", "--out", str(out), "--no-plots"]) == 0
    with open(out / "trace.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert len(rows) == 1 + 241  # header, t = 0, 0.05, ..., 12
    assert float(rows[1][0]) == 0.0 and float(rows[-1][0]) == pytest.approx(12.0, abs=1e-12)


def test_a_long_run_is_accepted_with_a_stride_and_refused_without(capsys):
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.load_scenario("benchmark", {"sim.t_final": 25000.0})
    assert e.value.key == "sim.t_final" and "sim.record_every = 6" in str(e.value)
    sc = flexarm.load_scenario("benchmark", {"sim.t_final": 25000.0, "sim.record_every": 6})
    assert sc.sim.record_every == 6
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.load_scenario("benchmark", {"sim.record_every": 0})
    assert e.value.key == "sim.record_every"


def test_analyze_needs_every_sample():
    thin = flexarm.simulate(flexarm.load_scenario("benchmark", {"sim.record_every": 10}))
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.analyze(thin)
    assert e.value.key == "sim.record_every"
    # Given the scenario, analyze simulates it with every sample.
    a = flexarm.analyze(thin.scenario)
    assert len(a.result) == 24001

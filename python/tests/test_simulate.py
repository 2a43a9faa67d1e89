"""The Python API against spec/golden and the lesson's figures."""

import numpy as np
import pytest

import flexarm
from conftest import SPEC, golden, golden_names


@pytest.mark.parametrize("name", golden_names())
def test_golden_vectors(name):
    g = golden(name)
    r = flexarm.simulate(SPEC / "scenarios" / f"{name}.toml")
    tol_s, tol_t = g["tolerance"]["summary_abs"], g["tolerance"]["trace_abs"]
    s = r.summary.to_dict()
    assert s["status"] == g["summary"]["status"]
    assert s["steps"] == g["summary"]["steps"]
    for key, want in g["summary"].items():
        if isinstance(want, float):
            assert abs(s[key] - want) <= tol_s, key
    cols = g["columns"]
    for block in ("head", "samples"):
        rows = np.array(g[block])
        k = rows[:, 0].astype(int)
        for j, c in enumerate(cols[1:], start=1):
            dev = np.max(np.abs(r.columns[c][k] - rows[:, j]))
            assert dev <= tol_t, f"{block} {c}: {dev:.3e}"


def test_lesson_figures():
    r = flexarm.simulate()
    assert len(r) == 24001 and r.t[-1] == 12.0
    assert r.summary.rms_error == pytest.approx(0.005961, abs=5e-7)
    assert r.summary.J_hat_final == pytest.approx(0.237432, abs=5e-7)
    assert r.summary.b_hat_final == pytest.approx(0.026717, abs=5e-7)
    assert r.summary.elastic_frequency == pytest.approx(np.sqrt(40 * (1 / 0.05 + 1 / 0.35)), rel=1e-15)


def test_grid_is_k_times_dt_and_rms_is_over_all_samples():
    r = flexarm.simulate()
    k = np.arange(len(r))
    assert np.array_equal(r.t, k * 5e-4)
    assert r.summary.rms_error == pytest.approx(np.sqrt(np.mean(r.error**2)), rel=1e-13)
    assert np.array_equal(r.error, r.q - r.q_ref)
    assert list(r.columns)[:7] == list(flexarm.SEED_COLUMNS)


def test_trace_columns_are_the_controller_signals():
    r = flexarm.simulate(sim__t_final=1.0)
    sc = r.scenario
    lam = sc.controller.lambda_
    qd_dot = sum(a * w * np.cos(w * r.t) for a, w in zip(sc.reference.amplitudes, sc.reference.frequencies))
    q_dot_r = qd_dot - lam * r.error
    np.testing.assert_allclose(r.filtered_error, r.q_dot - q_dot_r, atol=1e-12)
    np.testing.assert_allclose(r.elastic_torque, sc.plant.stiffness * r.deflection, atol=1e-12)


def test_overrides_and_scenario_objects():
    soft = flexarm.simulate("soft_joint")
    same = flexarm.simulate(plant__stiffness=10.0)
    assert soft.summary.rms_error == same.summary.rms_error
    sc = flexarm.load_scenario(overrides={"plant.stiffness": 10})
    assert sc.plant.stiffness == 10.0 and isinstance(sc.plant.stiffness, float)
    assert flexarm.simulate(sc).summary.q_final == soft.summary.q_final


def test_diverging_run_stops_with_reason_and_keeps_trace():
    r = flexarm.simulate(controller__k_pm=1e7)
    assert r.summary.status == "diverged" and r.summary.reason == "non-finite state"
    assert 0 < r.summary.steps < 24000
    assert len(r) == r.summary.steps + 1
    assert np.all(np.isfinite(r.q)) and np.all(np.isfinite(r.theta))
    assert r.summary.stop_time == pytest.approx((r.summary.steps + 1) * 5e-4, abs=1e-15)


def test_deflection_limit_stops_before_the_violation():
    limit = 0.02
    r = flexarm.simulate(limits__max_deflection=limit)
    assert r.summary.status == "deflection_limit"
    assert np.max(np.abs(r.deflection)) <= limit
    full = flexarm.simulate()
    k = r.summary.steps + 1  # the sample that broke the limit
    assert abs(full.deflection[k]) > limit
    np.testing.assert_array_equal(full.q[:k], r.q)


def test_core_derivative_matches_reference_implementation(spec):
    import random
    import sys

    sys.path.insert(0, str(spec / "tools"))
    import reference_impl as ref

    sc = flexarm.load_scenario("rich_excitation")
    d = sc.to_dict()
    rng = random.Random(3)
    for _ in range(200):
        t = rng.uniform(0, 60)
        x = [rng.uniform(-1, 1), rng.uniform(-2, 2), rng.uniform(-1, 1), rng.uniform(-2, 2),
             rng.choice([0.05, 2.0, rng.uniform(0.05, 2)]), rng.choice([0.0, 2.0, rng.uniform(0, 2)])]
        want = ref.derivative(d, ref.reference(d, t), x)
        got = flexarm._core.derivative(d, t, x)
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(flexarm._core.rk4_step(d, t, x, 5e-4), ref.rk4_step(d, t, x, 5e-4), rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("overrides", [{}, {"sim.record_every": 7, "limits.max_deflection": 0.02}],
                         ids=["full", "stride-and-stop"])
def test_the_trace_is_one_block_written_where_numpy_reads_it(overrides):
    """The recorder sizes one block for every column before the run and writes each value once; the
    arrays a run returns are that memory, column after column (no copy, no transposition): views that
    keep the block alive after the result is gone."""
    sc = flexarm.load_scenario("benchmark").with_overrides(overrides)
    r = flexarm.simulate(sc)
    cols = [r.columns[n] for n in r.columns]
    addr = [c.__array_interface__["data"][0] for c in cols]
    # the block's rows: the run's allocation (its horizon at the stride), which a stopped run does not fill
    steps = round(sc.sim.t_final / sc.sim.dt)
    e = sc.sim.record_every
    rows = steps // e + 1 + (1 if steps % e else 0)
    assert all(b - a == rows * 8 for a, b in zip(addr, addr[1:])), (rows, [b - a for a, b in zip(addr, addr[1:])])
    assert all(not c.flags["OWNDATA"] and c.base is not None for c in cols)
    q = r.q.copy()
    kept = r.q
    del r, cols
    np.testing.assert_array_equal(kept, q)  # the block outlives the result while an array holds it

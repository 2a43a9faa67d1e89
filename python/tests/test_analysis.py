"""flexarm.analysis: each analysis against its equation (docs/analysis.md)."""

import json
import math

import numpy as np
import pytest

import flexarm
import flexarm.analysis as fa
from figure_checks import check_figure, check_pole_map, marks_spread, record_figures


@pytest.fixture(scope="module")
def bench():
    return fa.analyze("benchmark")


def test_elastic_frequency_is_problem_1():
    for name in ("benchmark", "soft_joint", "heavy_motor"):
        sc = flexarm.load_scenario(name)
        p = sc.plant
        assert fa.elastic_frequency(p.link_inertia, p.motor_inertia, p.stiffness) == pytest.approx(sc.elastic_frequency, rel=1e-12)
    assert fa.analyze("soft_joint", points=2).elastic_frequency == pytest.approx(math.sqrt(10 * (1 / 0.05 + 1 / 0.35)))


def test_rk4_step_limit_on_the_known_boundary():
    assert fa.rk4_step_limit(-1.0) == pytest.approx(2.785293563, rel=1e-8)  # the real-axis end of the RK4 region
    assert fa.rk4_step_limit(1j) == pytest.approx(2 * math.sqrt(2), rel=1e-8)  # |R(iy)|² = 1 - y⁶/72 + y⁸/576
    assert fa.rk4_step_limit(-100.0) == pytest.approx(0.02785293563, rel=1e-8)
    assert fa.rk4_step_limit(0.0) == math.inf and fa.rk4_step_limit(1.0) == 0.0
    for lam in (-3 + 4j, -1 + 10j, -20 - 2j):
        h = fa.rk4_step_limit(lam)
        assert abs(fa.rk4_amplification(lam * h)) == pytest.approx(1.0, abs=1e-9)
        assert abs(fa.rk4_amplification(lam * h * 0.999)) <= 1.0 + 1e-12


def test_jacobian_of_the_linear_profile_loop_does_not_depend_on_the_step():
    sc = flexarm.load_scenario("benchmark")
    x = [0.1, -0.2, 0.15, 0.3, 0.25, 0.05]
    A1 = fa.closed_loop_jacobian(sc, 1.3, x, rel_step=1e-4)
    A2 = fa.closed_loop_jacobian(sc, 1.3, x, rel_step=1e-7)
    assert np.allclose(A1, A2, rtol=1e-6, atol=1e-6)
    # a column the equations fix: q'' = (K(θ − q) − b_l q')/J_l, so ∂q''/∂θ = K/J_l
    assert A1[1, 2] == pytest.approx(40.0 / 0.35, rel=1e-7)


def test_stiff_servo_eigenvalue_and_the_largest_stable_step():
    """k_pm = 2000, k_dm = 60: an eigenvalue near −1167; RK4 is stable only below 2.785/1167 s."""
    a = fa.analyze(None, overrides={"controller.k_pm": 2000, "controller.k_dm": 60}, points=5)
    assert a.step.limiting_eigenvalue.real == pytest.approx(-1166.8, abs=0.5)
    assert a.step.dt_max == pytest.approx(2.7853 / 1166.8, rel=2e-3)
    # the resolution rule accepts a step that RK4 blows up
    assert 5e-3 <= 2 * math.pi / (20 * a.elastic_frequency)
    assert flexarm.simulate(a.result.scenario, sim__dt=2e-3).summary.ok
    bad = fa.analyze(None, overrides={"controller.k_pm": 2000, "controller.k_dm": 60, "sim.dt": 2.5e-3}, points=5)
    assert bad.result.summary.status == "diverged"
    assert not bad.step.stable and bad.check("integration step inside the RK4 stability region").verdict == "fail"
    assert any(k == "sim.dt" for k, _ in bad.warnings)


def test_benchmark_step_is_stable(bench):
    assert bench.step.stable and bench.step.amplification <= 1.0
    assert bench.step.max_real_part < 0
    assert len(bench.step.times) == 41


def test_lyapunov_identity_along_the_benchmark(bench):
    ly = bench.lyapunov
    assert ly.applicable
    assert ly.max_residual <= 1e-3 * ly.max_Vdot  # central differences of V, dt = 5e-4
    assert ly.integral_residual <= 1e-4
    late = ly.t > 0.1
    assert np.abs(ly.Vdot - ly.identity)[late].max() <= 1e-4 * ly.max_Vdot
    p = bench.result.scenario.plant
    s = bench.result.filtered_error
    assert ly.V[0] == pytest.approx(0.5 * p.link_inertia * s[0] ** 2 + (0.18 - 0.35) ** 2 / 0.8 + (0.02 - 0.08) ** 2 / 0.3)


def test_identity_terms_for_disturbance_friction_and_leakage():
    a = fa.analyze(None, overrides={"disturbance.link_constant": 0.2, "plant.link_coulomb": 0.05,
                                    "adaptation.leakage": 0.1}, points=3)
    ly = a.lyapunov
    assert ly.max_residual > 0.05 * ly.max_Vdot  # the lesson's two terms no longer add up to dV/dt
    assert ly.max_residual_full <= 1e-3 * ly.max_Vdot  # with s·δ_ℓ and the leakage term they do


def test_regressor_reproduces_the_controller_signals(bench):
    _, _, s = fa.regressor(bench.result)
    assert np.abs(s - bench.result.filtered_error).max() <= 1e-12


def test_problem_3_bounds_on_the_benchmark(bench):
    b = bench.bounds
    # the lesson's pointwise radius fails: max |s| after 2 s is about 0.018, the radius about 0.0029
    assert b.max_s_t0 == pytest.approx(0.0180, abs=2e-4)
    assert b.lesson_radius == pytest.approx(0.00289, abs=2e-5)
    assert not b.lesson_holds and b.lesson_violation_fraction > 0.5
    # the mean-square bound and the pointwise bound with the parameter error hold
    assert b.mean_square_holds and b.mean_square <= b.mean_square_bound_l2 <= b.mean_square_bound
    assert b.pointwise_holds and b.max_s_t0 <= b.pointwise_radius + 1e-12
    assert b.a_priori_holds and b.pointwise_radius <= b.a_priori_radius
    # the dropped term is what the lesson's radius misses
    assert b.parameter_term_t0 > 5 * b.eps_bar_t0


def test_bounds_hold_on_the_other_lesson_scenarios():
    for name in ("soft_joint", "fast_adaptation", "setpoint"):
        b = fa.analyze(name, points=2).bounds
        assert b.mean_square_holds and b.pointwise_holds and b.a_priori_holds, name


def test_gram_closed_form_against_quadrature_and_the_long_window_limit(bench):
    ex = bench.excitation
    assert ex.closed_form_error <= 1e-6
    G = fa.gram_closed_form(bench.result.scenario, 0.0, None)[0]
    assert np.allclose(G, np.diag([0.5**2 * 1.2**4 / 2 + 0.2**2 * 0.4**4 / 2, 0.5**2 * 1.2**2 / 2 + 0.2**2 * 0.4**2 / 2]))
    assert ex.lambda_min_long_window == pytest.approx(0.1832)
    assert ex.run_vs_closed_form <= 0.05  # after the transient q_r tracks q_d
    assert ex.exciting
    # a long window approaches the limit
    Gw = fa.gram_closed_form(bench.result.scenario, np.array([5000.0]), 4000.0)[0]
    assert np.allclose(Gw, G, atol=2e-4)
    assert ex.time_constants == pytest.approx(((5.0 + 0.08) / (0.4 * G[0, 0]), (5.0 + 0.08) / (0.15 * G[1, 1])))


def test_setpoint_is_not_exciting():
    a = fa.analyze("setpoint", points=2)
    assert a.excitation.lambda_min_long_window == 0.0
    assert a.excitation.lambda_min_run <= 1e-9
    assert not a.excitation.exciting and "not exciting" in a.excitation.verdict


def test_warning_when_the_bounds_exclude_the_true_parameters(bench):
    a = fa.analyze("projection_active", points=2)
    keys = [k for k, _ in a.warnings]
    assert "adaptation.J_bounds" in keys and "adaptation.b_bounds" in keys
    assert a.lyapunov.max_residual > 10 * a.lyapunov.max_residual_full  # the projection term shows up
    assert bench.warnings == ()


def test_bandwidth_report_verdicts():
    a = fa.analyze("soft_joint", points=3)
    outer = a.check("outer loop slower than the elastic mode")
    assert outer.verdict == "fail" and "controller.k_s" in outer.change
    heavy = fa.analyze("heavy_motor", points=11)
    loop = heavy.check("frozen closed loop stable and damped along the run")
    assert loop.verdict == "marginal" and heavy.step.min_damping < 0.1
    sampled = fa.analyze(None, overrides={"controller.sample_period": 0.03}, points=3)
    rate = sampled.check("controller sample rate resolves omega_e")
    assert rate.verdict == "fail" and "controller.sample_period" in rate.change
    assert not sampled.lyapunov.applicable and sampled.step.loop.startswith("plant")


def test_to_dict_is_json(bench):
    d = json.loads(json.dumps(bench.to_dict(), allow_nan=False))
    assert d["bounds"]["lesson_holds"] is False
    assert d["step"]["stable"] is True
    assert "lesson's radius" in bench.report()


def test_command_line(tmp_path, capsys, monkeypatch):
    figures = record_figures(monkeypatch)
    assert fa.main(["soft_joint", "--out", str(tmp_path), "--points", "3"]) == 0
    out = capsys.readouterr().out
    assert "analysis of soft_joint" in out
    for f in ("analysis.json", "analysis.txt", "analysis_bounds.png", "analysis_lyapunov.png",
              "analysis_excitation.png", "analysis_step.png"):
        assert (tmp_path / f).stat().st_size > 0
    assert len(figures) == len(list(tmp_path.glob("analysis_*.png")))
    for fig in figures:  # V, dV/dt, lambda_min, Re/Im: every axis with its unit, no offset text
        check_figure(fig, "flexarm analyze")
    step = [f for f in figures if "Step-size stability" in " ".join([f.get_suptitle()] + [ax.get_title() for ax in f.axes])]
    assert len(step) == 1
    check_pole_map(step[0], "analysis_step.png")  # not every eigenvalue at the origin
    assert fa.main(["--set", "plant.stiffness=-1"]) == 2
    assert "plant.stiffness" in capsys.readouterr().err
    assert fa.main(["--t0", "99"]) == 2
    assert "t0" in capsys.readouterr().err
    assert fa.main(["no_such_scenario"]) == 2
    with pytest.raises(SystemExit) as e:
        fa.main(["--points", "x"])
    assert e.value.code == 2


def test_the_step_figure_is_a_readable_pole_map(bench):
    """At the benchmark's dt every lambda*dt lies within 0.03 of the origin beside an RK4 region 2.8
    wide: the figure also shows lambda itself [1/s], where the eigenvalues are apart, and lambda*dt at
    the largest stable step, which puts the limiting eigenvalue on the region's boundary."""
    import io

    from flexarm import plots

    fig = plots._step_figure(bench.step)
    plots.png_writer(fig, 100)(io.BytesIO())
    pole_map = next(ax for ax in fig.axes if ax.get_xlabel() == "Re λ [1/s]")
    assert marks_spread(pole_map) >= 0.25
    z = next(ax for ax in fig.axes if ax.get_xlabel() == "Re λ·dt [-]")
    at_limit = next(line for line in z.lines if "largest stable" in line.get_label())
    radius = np.abs(at_limit.get_xdata() + 1j * at_limit.get_ydata()).max()
    assert 2.5 < radius < 3.0  # on the boundary, not at the origin


def test_a_stopped_run_is_analysed_from_a_t0_before_its_end():
    """A run stopped by a safety limit ends before t_final: a t0 past its last sample is refused naming
    t0 (not a numpy error about an empty array), and a t0 before it gives the analyses."""
    overrides = {"limits.max_deflection": 0.05}
    with pytest.raises(flexarm.ScenarioError) as err:
        fa.analyze("benchmark", overrides=overrides)
    assert err.value.key == "t0" and "t = 0.027 s" in str(err.value) and "deflection_limit" in str(err.value)
    a = fa.analyze("benchmark", overrides=overrides, t0=0.01)
    assert a.result.summary.status == "deflection_limit" and len(a.result) == 55


def test_the_bounds_warning_names_what_the_composite_law_estimates():
    """The composite law's J_hat, b_hat estimate J_l + J_m = 0.40 and b_l + b_m = 0.11 (benchmark): bounds
    that hold J_l = 0.35 and b_l = 0.08 but not those sums warn, and bounds around the sums do not."""
    over = {"controller.kind": "composite", "sim.t_final": 1.0,
            "adaptation.J_bounds": [0.05, 0.38], "adaptation.b_bounds": [0.0, 0.1]}
    warned = dict(fa.analyze(None, overrides=over, t0=0.5, points=2).warnings)
    assert "J_l + J_m = 0.4" in warned["adaptation.J_bounds"]
    assert "b_l + b_m = 0.11" in warned["adaptation.b_bounds"]
    two_loop = dict(fa.analyze(None, overrides={**over, "controller.kind": "two_loop_adaptive"}, t0=0.5, points=2).warnings)
    assert "adaptation.J_bounds" not in two_loop and "adaptation.b_bounds" not in two_loop
    wide = dict(fa.analyze(None, overrides={**over, "adaptation.J_bounds": [0.05, 0.5],
                                            "adaptation.b_bounds": [0.0, 0.2]}, t0=0.5, points=2).warnings)
    assert "adaptation.J_bounds" not in wide and "adaptation.b_bounds" not in wide


def test_the_composite_laws_checks_are_its_own():
    """For controller.kind = composite, analyze grades the slow loop with J_l + J_m and b_l + b_m and the fast
    damping k_v against k_v,min (no motor servo to grade). k_v,min is where the frozen loop's elastic pair
    crosses the imaginary axis for a stiff joint: its real part is -/+ (k_v - k_v,min)/(2 J_m) on either side."""
    from flexarm.joint_analysis import composite_kv_min

    stiff = {"controller.kind": "composite", "plant.stiffness": 4e4, "initial.J_hat": 0.3, "sim.dt": 1e-4, "sim.t_final": 1.0}
    lo = composite_kv_min(flexarm.load_scenario(None, stiff), 0.3)
    for f in (0.95, 1.05):
        ev = np.linalg.eigvals(flexarm.linearize(overrides={**stiff, "controller.k_v": f * lo}, what="loop").A)
        elastic = max(ev, key=lambda z: abs(z.imag))
        assert elastic.real == pytest.approx(-(f - 1) * lo / (2 * 0.05), rel=0.02)
    over = {"controller.kind": "composite", "sim.t_final": 3.0}
    a = fa.analyze(None, overrides=over, t0=1.0, points=5)
    names = [c.name for c in a.bandwidth]
    assert "motor servo faster than the outer loop" not in names
    fast = a.check("fast damping above k_v,min")
    J_max = float(np.max(a.result.J_hat))
    assert fast.verdict == "ok" and fast.value == pytest.approx(2.0 / composite_kv_min(a.result.scenario, J_max), rel=1e-12)
    outer = a.check("outer loop slower than the elastic mode")
    assert outer.value == pytest.approx(a.elastic_frequency / ((5.0 + 0.08 + 0.03) / (0.35 + 0.05)), rel=1e-12)
    weak = fa.analyze(None, overrides={**over, "controller.k_v": 0.3}, t0=1.0, points=5)
    assert weak.check("fast damping above k_v,min").verdict == "fail"
    assert weak.check("frozen closed loop stable and damped along the run").key == "controller.k_v"

"""flexarm.study: each study's one-line finding follows from its own table."""

import csv
import json

import numpy as np
import pytest

import flexarm
import flexarm.analysis as fa
import flexarm.study as fs
from figure_checks import check_figure, record_figures


@pytest.fixture(scope="module")
def gain():
    return fs.study("adaptation_gain")


def test_adaptation_gain_finds_where_larger_gains_stop_helping(gain):
    f, rms = gain.column("factor"), gain.column("rms_error")
    i = list(f).index(gain.facts["factor_best"])
    assert np.all(np.diff(rms[: i + 1]) < 0)  # each larger gain helped up to the best factor
    assert rms[i + 1] > rms[i]  # the next one does not
    assert gain.facts["factor_best"] == 7 and gain.facts["rms_best"] < gain.facts["rms_nominal"]
    assert gain.facts["rms_worse"] > gain.facts["rms_nominal"]  # past it, worse than the nominal gains
    assert gain.facts["eps_monotone"] and np.all(np.diff(gain.column("eps_tau_rms")) > 0)
    on = gain.column("on_bound_fraction")
    assert on[: list(f).index(gain.facts["factor_on_bounds"])].max() == 0.0
    assert f"x{gain.facts['factor_best']:g} ({gain.facts['rms_nominal']:.5f} -> {gain.facts['rms_best']:.5f} rad" in gain.finding
    if "factor_dip" in gain.facts:  # the dip happens only with the estimates on the projection bounds
        assert gain.facts["bound_fraction_dip"] > 0 and f"{gain.facts['rms_dip']:.5f}" in gain.finding


def test_stiffness_study_problem_6():
    st = fs.study("stiffness")
    K, defl, rms = st.column("stiffness"), st.column("peak_deflection"), st.column("rms_error")
    assert K[0] == 40 and K[-1] == 10
    assert np.all(np.diff(defl) > 0) and defl[-1] > 3 * defl[0]  # larger deflection at K = 10
    assert rms[-1] > rms[0]
    assert st.rows[-1]["verdict_outer"] == "fail" and st.rows[0]["verdict_outer"] == "marginal"
    eps = st.column("eps_tau_rms")
    word = "grows" if eps[-1] > eps[0] else "falls"
    assert f"eps_tau RMS {word} {eps[0]:.3g} -> {eps[-1]:.3g}" in st.finding
    assert f"peak deflection grows {defl[0]:.3g} -> {defl[-1]:.3g}" in st.finding
    assert all(r["status"] == "ok" for r in st.rows) and "stays stable" in st.finding


def test_motor_inertia_study():
    st = fs.study("motor_inertia")
    ok = [r for r in st.rows if r["status"] == "ok"]
    damping = [r["frozen_min_damping"] for r in ok]
    assert np.all(np.diff(damping) < 0)  # a heavier motor leaves the elastic mode less damped
    first_bad = next(r for r in st.rows if r["status"] != "ok")
    assert st.facts["first_unstable"] == first_bad["motor_inertia"] == 0.25
    assert first_bad["true_estimates_max_real"] > 0  # unstable even with exact estimates
    assert all(r["true_estimates_max_real"] < 0 for r in ok)
    assert f"at J_m = {first_bad['motor_inertia']:g} the run diverged" in st.finding


def test_excitation_study_short_horizon(tmp_path):
    st = fs.study("excitation", t_final=60.0, out_dir=tmp_path)
    by = {r["signal"]: r for r in st.rows}
    assert by["constant"]["lambda_min_long_window"] == 0.0 and by["constant"]["lambda_min_run"] <= 1e-9
    assert by["constant"]["J_hat_12s"] == pytest.approx(by["constant"]["J_hat_60s"], abs=1e-9)  # estimates stop
    assert by["four sines"]["lambda_min_long_window"] > by["two sines"]["lambda_min_long_window"]
    four = by["four sines"]
    moved_away = abs(four["b_hat_60s"] - 0.08) > abs(four["b_hat_12s"] - 0.08)
    assert moved_away and "move b_hat away from b_l" in st.finding
    assert four["eps_tau_rms_late"] > 3 * by["two sines"]["eps_tau_rms_late"]
    rows = list(csv.DictReader((tmp_path / "excitation.csv").open()))
    assert [r["signal"] for r in rows] == list(fs.SIGNALS)
    assert (tmp_path / "finding.txt").read_text().strip() == st.finding
    assert json.loads((tmp_path / "study.json").read_text())["finding"] == st.finding
    assert (tmp_path / "excitation.png").stat().st_size > 0


def test_rich_excitation_scenario_states_what_it_shows():
    """The words of spec/scenarios/rich_excitation.toml, measured."""
    rich = fa.analyze("rich_excitation", points=2)
    bench60 = fa.analyze(None, overrides={"sim.t_final": 60.0}, points=2)
    r, b = rich.result, bench60.result
    assert rich.excitation.lambda_min_long_window == pytest.approx(0.334, abs=5e-4)
    assert bench60.excitation.lambda_min_long_window == pytest.approx(0.183, abs=5e-4)
    assert abs(r.summary.J_hat_final - 0.35) < abs(b.summary.J_hat_final - 0.35)
    assert r.summary.J_hat_final == pytest.approx(0.371, abs=5e-4) and b.summary.J_hat_final == pytest.approx(0.309, abs=5e-4)
    late_r, late_b = r.t >= 2, b.t >= 2
    assert np.sqrt(np.mean(rich.torque_error[late_r] ** 2)) == pytest.approx(0.052, abs=5e-4)
    assert np.sqrt(np.mean(bench60.torque_error[late_b] ** 2)) == pytest.approx(0.0078, abs=5e-5)
    k12 = int(round(12 / r.scenario.sim.dt))
    assert r.b_hat[k12] == pytest.approx(0.041, abs=5e-4) and r.summary.b_hat_final == pytest.approx(0.035, abs=5e-4)
    assert b.summary.b_hat_final == pytest.approx(0.037, abs=5e-4)
    assert "b_hat drifts from b_l" in r.scenario.description


def test_command_line(tmp_path, capsys, monkeypatch):
    figures = record_figures(monkeypatch)
    assert fs.main(["stiffness", "--out", str(tmp_path)]) == 0
    assert len(figures) == 1
    check_figure(figures[0], "study stiffness")  # the swept stiffness in N·m/rad; no offset text
    assert {ax.get_xlabel() for ax in figures[0].axes} == {"joint stiffness K [N·m/rad]"}
    out = capsys.readouterr().out
    assert out.startswith("stiffness,omega_e") and "K 40 -> 10" in out
    assert (tmp_path / "stiffness.csv").exists() and (tmp_path / "stiffness.png").exists()
    assert fs.main(["no_such_study"]) == 2
    assert "study" in capsys.readouterr().err
    assert fs.main(["stiffness", "--t-final", "100"]) == 2
    assert "--t-final" in capsys.readouterr().err
    assert fs.main(["excitation", "--t-final", "1"]) == 2
    assert "t_final" in capsys.readouterr().err
    assert fs.main(["stiffness", "--set", "plant.link_inertia=0"]) == 2
    assert "plant.link_inertia" in capsys.readouterr().err


def test_bandwidth_is_the_closed_forms():
    """linear.bandwidth against hand-checkable closed forms: a/(s + a) at the half-power point is a; the
    second-order w_n^2/(s^2 + 2 zeta w_n s + w_n^2) is w_n sqrt(1 - 2 zeta^2 + sqrt(4 zeta^4 - 4 zeta^2 + 2)); the
    hold-equivalent of a/(s + a) at T, (1 - p)/(z - p) with p = exp(-a T), has cos(w T) = (1 + p^2 - 2 (1 - p)^2)/(2 p);
    the -3 dB default is python-control's."""
    import math

    import control

    from flexarm import linear

    half = -20 * math.log10(math.sqrt(2))
    a = 7.0
    assert linear.bandwidth(control.ss(control.tf([a], [1, a])), dbdrop=half) == pytest.approx(a, rel=1e-12)
    for wn, z in ((3.0, 0.2), (40.0, 0.7)):
        G = control.ss(control.tf([wn**2], [1, 2 * z * wn, wn**2]))
        want = wn * math.sqrt(1 - 2 * z**2 + math.sqrt(4 * z**4 - 4 * z**2 + 2))
        assert linear.bandwidth(G, dbdrop=half) == pytest.approx(want, rel=1e-10)
        assert linear.bandwidth(G) == pytest.approx(control.bandwidth(G), rel=1e-9)
    T = 0.01
    p = math.exp(-a * T)
    Gd = control.ss([[p]], [[1.0]], [[1 - p]], [[0.0]], T)
    want = math.acos((1 + p * p - 2 * (1 - p) ** 2) / (2 * p)) / T
    assert linear.bandwidth(Gd, dbdrop=half) == pytest.approx(want, rel=1e-10)


def test_bandwidth_study_rows_are_the_linear_models(capsys):
    """Each row: the bandwidth is python-control's bandwidth of the same frozen loop q_d -> q, the margins are
    linear.margins', the ratios are omega_e over them; the command line writes the table with its units."""
    import control

    from flexarm import linear

    st = fs.study("bandwidth", factors=(0.5, 1.0, 4.0))
    we = fa.elastic_frequency(0.35, 0.05, 40.0)
    for r in st.rows:
        sc = flexarm.load_scenario(None, {"controller.lambda": r["controller.lambda"]})
        T = flexarm.linearize(sc, what="loop", inputs=["q_d"], outputs=["q"])
        assert r["bandwidth"] == pytest.approx(control.bandwidth(T), rel=1e-9)
        m = linear.margins(sc)
        assert r["phase_margin"] == pytest.approx(m["phase_margin"], rel=1e-12)
        assert r["gain_crossover"] == pytest.approx(m["gain_crossover"], rel=1e-12)
        assert r["omega_e_over_bandwidth"] == pytest.approx(we / r["bandwidth"], rel=1e-12)
        assert r["rule_ratio"] == pytest.approx(we / max(r["controller.lambda"], (5.0 + 0.08) / 0.35), rel=1e-12)
    bw = st.column("bandwidth")
    assert bw[0] < bw[1] < bw[2]  # a faster outer loop has a wider bandwidth: the sweep is not flat
    assert st.facts["bandwidth_nominal"] == bw[1] and f"{bw[1]:.3g} rad/s" in st.finding
    saved = json.loads(json.dumps(st.to_dict(), allow_nan=False))  # study.json
    assert saved["units"]["bandwidth"] == "rad/s" and saved["units"]["phase_margin"] == "deg"
    assert saved["units"]["controller.lambda"] == "1/s" and list(saved["units"]) == list(st.columns)
    assert fs.main(["bandwidth", "--gain", "controller.k_s"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("factor,controller.k_s,outer_rate,bandwidth,") and "controller.k_s 1.25 -> 40" in out
    assert fs.main(["bandwidth", "--gain", "controller.gain"]) == 2
    assert fs.main(["stiffness", "--gain", "controller.k_s"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["flexarm study: error: --gain: must be one of controller.k_s, controller.k_pm, controller.k_dm, "
                   "controller.lambda (got 'controller.gain')",
                   "flexarm study: error: --gain: applies to the bandwidth study only"]

"""flexarm.linearize for the n-joint arm: the core's plant (Pinocchio's analytic derivatives) and frozen loop
against finite differences of the simulated step, and a one-link arm against the one joint."""

import numpy as np
import pytest

control = pytest.importorskip("control")

import flexarm
from flexarm import arm

pytestmark = pytest.mark.skipif(not arm.available or not hasattr(arm._pinocchio, "linearize"),
                                reason="flexarm built without Pinocchio")

# At rest in static equilibrium at initial_q, tracking it (no sine), the estimates exact and frozen (gains 0): the
# loop's state stays put, so one RK4 step's Jacobian is exactly RK4's polynomial of the loop's A.
REST = {"reference.amplitudes": [], "reference.frequencies": [], "arm.estimate_scale": 1.0, "adaptation.gamma_J": 0.0,
        "adaptation.gamma_b": 0.0, "sim.t_final": 0.01}
ONE_LINK = {"plant.kind": "flexible_joint", "arm.urdf": "one_link.urdf", "arm.gravity": 0.0, "arm.stiffness": [40.0],
            "arm.motor_inertia": [0.05], "arm.motor_damping": [0.03], "arm.link_damping": [0.08],
            "arm.initial_estimates": [1, 0, 0, 0, 0.2, 0, 0.2, 0, 0, 0.18, 0.02],
            "arm.estimate_min": [0, -1e9, -1e9, -1e9, 0, -1e9, 0, -1e9, -1e9, 0.05, 0.0],
            "arm.estimate_max": [1e9] * 9 + [2.0, 2.0]}
W20 = np.logspace(-1, 2.5, 20)


def _rk4_map(A, dt):
    Z = A * dt
    Z2 = Z @ Z
    return np.eye(len(A)) + Z + Z2 / 2 + Z2 @ Z / 6 + Z2 @ Z2 / 24


def _step_jacobian(sc, x, steps, h=1e-6):
    d = sc.to_dict()
    cols = []
    for i in range(len(x)):
        up, dn = np.array(x, dtype=float), np.array(x, dtype=float)
        up[i] += h
        dn[i] -= h
        cols.append((np.asarray(arm._pinocchio.step(d, up, steps)) - np.asarray(arm._pinocchio.step(d, dn, steps))) / (2 * h))
    return np.column_stack(cols)


def test_the_arms_plant_is_pinocchios_derivative():
    """The plant's A from Pinocchio's ABA derivatives against central differences of the core's derivative at a moving,
    deflected state (the step the controller's differences use, kArmLinearStep, is as accurate here)."""
    sc = flexarm.load_scenario("two_link_planar")
    x = [0.3, -0.4, 1.2, -0.7, 0.35, -0.45, 0.9, -0.2]
    P = flexarm.linearize(sc, x=x)
    assert P.input_labels == ["u_1", "u_2", "d_l_1", "d_l_2", "d_m_1", "d_m_2"]
    assert P.output_labels == ["q_1", "q_2", "theta_1", "theta_2", "tau_s_1", "tau_s_2"]
    assert P.state_labels == ["q_1", "q_2", "q_dot_1", "q_dot_2", "theta_1", "theta_2", "theta_dot_1", "theta_dot_2"]
    assert P.units["tau_s_2"] == "N·m" and P.units["q_dot_1"] == "rad/s"
    b = arm._pinocchio.linearize(sc.to_dict(), 0.0, np.array(x))
    A, Ac = np.asarray(b["A"]), np.asarray(b["A_central"])
    assert np.array_equal(P.A, A)
    assert np.max(np.abs(A - Ac)) < 1e-9 * np.max(np.abs(A))  # measured 1.2e-11
    Minv = np.asarray(b["B"])[2:4, 2:4]  # d q''/d d_l
    assert np.allclose(Minv, Minv.T, rtol=0, atol=1e-14) and np.all(np.linalg.eigvalsh(Minv) > 0)
    # d q''/dq beyond the springs' -M^-1 K: the q-dependence of M, C and g is in it
    assert np.max(np.abs(A[2:4, :2] + Minv @ np.diag(sc.arm.stiffness))) > 0.1
    # tau_s's rows are K (theta - q) + D (theta_dot - q_dot) with the scenario's K and D
    K, D = sc.arm.stiffness, sc.arm.joint_damping
    assert P.C[4] == pytest.approx([-K[0], 0, -D[0], 0, K[0], 0, D[0], 0], rel=1e-12)


def test_the_arms_loop_is_the_finite_difference_of_its_simulated_step():
    """The frozen loop (A + B F) against central differences of one step of the run (the core's runner), to 1e-6."""
    sc = flexarm.load_scenario("two_link_planar", REST)
    T = flexarm.linearize(sc, what="loop")
    assert T.input_labels == ["q_d_1", "q_d_2", "d_l_1", "d_l_2"] and T.output_labels == ["q_1", "q_2", "e_1", "e_2"]
    x0 = np.array(T.operating_point["x"])
    assert x0[:2] == pytest.approx([0.3, -0.4]) and np.all(x0[2:4] == 0)
    dt = sc.sim.dt
    J = _step_jacobian(sc, x0, 1)
    R = _rk4_map(T.A, dt)
    assert np.max(np.abs(J - R)) < 1e-6
    assert np.max(np.abs(R - np.eye(8))) > 1e-2  # a step that moves: the comparison is not of identities
    # the same at rest elsewhere (q0, held there: q_d = q0), where gravity and the inertia differ
    sc2 = flexarm.load_scenario("two_link_planar", {**REST, "arm.reference_offset": [0.8, 0.5]})
    T2 = flexarm.linearize(sc2, what="loop", q0=[0.8, 0.5])
    x2 = np.array(T2.operating_point["x"])
    assert x2[:2] == pytest.approx([0.8, 0.5]) and x2[4:6] != pytest.approx([0.8, 0.5])  # the springs hold the links
    assert np.max(np.abs(_step_jacobian(sc2, x2, 1) - _rk4_map(T2.A, dt))) < 1e-6
    assert np.max(np.abs(T2.A - T.A)) > 1.0
    assert np.all(np.linalg.eigvals(T.A).real < 0)


def test_the_sampled_arms_loop_is_its_simulated_sample():
    """Sampled at 5 steps (no delay): one sample of the run against the discrete frozen loop; its plant's eigenvalues
    are exp(lambda T); a delay adds n states per sample."""
    over = {**REST, "controller.sample_period": 1e-3}
    sc = flexarm.load_scenario("two_link_planar", over)
    Td = flexarm.linearize(sc, what="loop")
    assert Td.dt == pytest.approx(1e-3)
    J = _step_jacobian(sc, np.array(Td.operating_point["x"]), 5)
    assert np.max(np.abs(J - Td.A)) < 1e-6
    Pc = flexarm.linearize("two_link_planar", overrides=REST)
    Pd = flexarm.linearize(sc)
    want = np.sort_complex(np.exp(np.linalg.eigvals(Pc.A) * 1e-3))
    assert np.max(np.abs(np.sort_complex(np.linalg.eigvals(Pd.A)) - want)) < 1e-10
    P2 = flexarm.linearize(sc, overrides={"controller.delay_samples": 2})
    assert P2.state_labels[8:] == ["u_1_delay_1", "u_2_delay_1", "u_1_delay_2", "u_2_delay_2"]
    assert np.sum(np.abs(np.linalg.eigvals(P2.A)) < 1e-12) == 4


def test_a_one_link_arm_is_the_one_joint():
    """one_link.urdf without gravity is the benchmark's joint: the plant's q/u and theta/u are the closed forms to
    1e-10, and the frozen loop is the one joint's."""
    sc = flexarm.load_scenario(None, ONE_LINK)
    P = flexarm.linearize(sc, inputs=["u_1"], outputs=["q_1", "theta_1"])
    Jl, bl, Jm, bm, K = 0.35, 0.08, 0.05, 0.03, 40.0
    s = 1j * W20
    link, motor = Jl * s**2 + bl * s + K, Jm * s**2 + bm * s + K
    den = link * motor - K**2
    G = np.array([P(si) for si in s])
    for got, want in ((G[:, 0, 0], K / den), (G[:, 1, 0], link / den)):
        assert np.max(np.abs(got / want - 1)) < 1e-10
    bench = flexarm.load_scenario(None)
    x = [0.1, -0.3, 0.12, 0.5]
    Ta = flexarm.linearize(sc, what="loop", x=x)
    Tj = flexarm.linearize(bench, what="loop", x=x)
    assert np.max(np.abs(Ta.A - Tj.A)) < 1e-7 * np.max(np.abs(Tj.A))
    Ca = flexarm.linearize(sc, what="controller", x=x)
    Cj = flexarm.linearize(bench, what="controller", x=x, outputs=["u"], inputs=["q", "q_dot", "theta", "theta_dot", "q_d"])
    assert Ca.input_labels == ["q_1", "q_dot_1", "theta_1", "theta_dot_1", "q_d_1"]
    assert np.max(np.abs(Ca.D - Cj.D)) < 1e-7 * np.max(np.abs(Cj.D))


@pytest.mark.parametrize("args, key", [
    ({"x": [0.0] * 3}, "x"),
    ({"q0": [0.1]}, "q0"),
    ({"q0": [0.1, 0.2], "x": [0.0] * 8}, "q0"),
    ({"what": "loop", "overrides": {"sensing.velocity": "filtered_difference"}}, "sensing.velocity"),
    ({"outputs": ["q_3"]}, "outputs"),
])
def test_what_cannot_be_linearised_is_refused_naming_the_key(args, key):
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.linearize("two_link_planar", **args)
    assert str(e.value).startswith(f"{key}:") and "\n" not in str(e.value)


def test_q0_is_the_arms_only():
    with pytest.raises(flexarm.ScenarioError, match=r"^q0: is the n-joint arm's"):
        flexarm.linearize("benchmark", q0=[0.1])


# --------------------------------------------------------------------------------------------
# flexarm analyze and flexarm report on the arm
# --------------------------------------------------------------------------------------------

SHORT = {"sim.t_final": 0.05}
SPEC = __import__("pathlib").Path(__file__).resolve().parents[2] / "spec"


def _sorted(z):
    return np.array(sorted(np.asarray(z, dtype=complex), key=lambda v: (round(v.real, 6), v.imag)))


def _loop_from_blocks(sc):
    """The frozen loop's A assembled here from the core's raw blocks (_pinocchio.linearize), not through flexarm.linear."""
    b = arm._pinocchio.linearize(sc.to_dict(), 0.0)
    A, B, F = (np.asarray(b[k]) for k in ("A", "B", "F"))
    n = F.shape[0]
    return A, A + B[:, :n] @ F


def test_the_arms_analysis_is_its_linearisation():
    """analyze's figures of two_link_planar against the core's blocks read directly, and the least-damped mode against
    the hand-derived equations of spec/tools/two_link_modes.py (no Pinocchio): docs/arm.md's 104.6 rad/s, 0.0101."""
    import sys
    import tomllib

    sc = flexarm.load_scenario("two_link_planar", SHORT)
    a = flexarm.analyze(sc, points=3)
    assert a.joints == ("shoulder", "elbow")
    A, Acl = _loop_from_blocks(sc)
    assert np.max(np.abs(_sorted(a.loop_eigenvalues) - _sorted(np.linalg.eigvals(Acl)))) < 1e-9 * np.max(np.abs(Acl))
    n = 2
    pos, vel = np.r_[0:n, 2 * n:3 * n], np.r_[n:2 * n, 3 * n:4 * n]
    w2 = np.sort(np.linalg.eigvals(-A[np.ix_(vel, pos)]).real)
    assert [m["omega2"] for m in a.plant_modes] == pytest.approx(list(w2), rel=1e-12)
    assert [m["elastic"] for m in a.plant_modes] == [False, False, True, True]
    sys.path.insert(0, str(SPEC / "tools"))
    import two_link_modes as tm

    with open(SPEC / "scenarios" / "core" / "two_link_planar.toml", "rb") as f:
        doc = tomllib.load(f)
    w, z = tm.least_damped_mode(doc, 0.0)
    assert a.least_damped["frequency"] == pytest.approx(w, rel=1e-4) and a.least_damped["damping"] == pytest.approx(z, rel=1e-3)
    assert round(a.least_damped["frequency"], 1) == 104.6 and round(a.least_damped["damping"], 4) == 0.0101
    # without gravity the elastic modes are the summary's det(K_e - w^2 M_e) = 0 roots (47.39 and 86.86, docs/arm.md),
    # the rigid-body modes 0
    g = flexarm.analyze(sc, overrides={"arm.gravity": 0.0}, points=2)
    assert [m["frequency"] for m in g.plant_modes] == pytest.approx([0, 0, g.elastic_frequency, 86.8567], rel=1e-5, abs=1e-6)
    assert g.plant_modes[2]["frequency"] == pytest.approx(g.result.summary.elastic_frequency, rel=1e-12)
    # sampled at 1 ms: the discrete loop's mode as s = log(z)/T, the warning's and the hand-derived 105.0 rad/s, 0.0056
    sd = flexarm.load_scenario("two_link_planar", {**SHORT, "controller.sample_period": 1e-3})
    ad = flexarm.analyze(sd, points=2)
    wd, zd = tm.least_damped_mode(doc, 1e-3)
    assert ad.sample_period == pytest.approx(1e-3)
    assert ad.least_damped["frequency"] == pytest.approx(wd, rel=1e-4) and ad.least_damped["damping"] == pytest.approx(zd, rel=1e-3)
    assert ad.check("frozen closed loop stable and damped along the run").verdict == "marginal"
    assert ad.check("controller sample rate resolves the fastest elastic mode").verdict == "ok"
    # the transmission zeros q_d -> q: the Rosenbrock matrix loses rank at each
    Tq = flexarm.linearize(sc, what="loop", inputs=["q_d_1", "q_d_2"], outputs=["q_1", "q_2"])
    R = lambda s: np.block([[s * np.eye(Tq.nstates) - Tq.A, -Tq.B], [Tq.C, Tq.D]])  # noqa: E731
    assert len(a.zeros) > 0
    for zero in a.zeros:
        sv = np.linalg.svd(R(zero), compute_uv=False)
        assert sv[-1] < 1e-9 * sv[0], (zero, sv[-1] / sv[0])
    assert np.linalg.svd(R(1.0 + 2.0j), compute_uv=False)[-1] > 1e-6  # and not elsewhere


def test_the_arms_loop_gains_close_to_its_loop_and_their_margins_are_python_controls():
    """Each joint's loop gain L_j (broken at u_j, the others closed): closing it gives the frozen loop, continuous and
    sampled with a delay; its margins are python-control's stability_margins (frequency-response method) on L_j."""
    from flexarm import linear

    for over in ({}, {"controller.sample_period": 1e-3, "controller.delay_samples": 1}):
        sc = flexarm.load_scenario("two_link_planar", {**SHORT, **over})
        T = flexarm.linearize(sc, what="loop")
        ref = _sorted(np.linalg.eigvals(T.A))
        Ls = linear.arm_loop_gains(sc)
        assert [L.input_labels for L in Ls] == [["u_1"], ["u_2"]]
        for L in Ls:
            closed = _sorted(np.linalg.eigvals(L.A - L.B @ L.C))
            assert np.max(np.abs(closed - ref)) < 1e-8 * max(1.0, np.max(np.abs(ref)))
            m = linear.margins(L)
            if L.dt:  # python-control's polynomial method misplaces this lightly damped discrete loop's crossovers (and
                # its frequency-response method needs a grid of 20000 points, 16 s, to agree to 1e-5): L evaluated by
                # python-control at our crossovers instead
                Lz = lambda w: complex(np.squeeze(L(np.exp(1j * w * L.dt))))  # noqa: E731
                assert abs(Lz(m["gain_crossover"])) == pytest.approx(1.0, abs=1e-9)
                assert np.angle(Lz(m["gain_crossover"]), deg=True) == pytest.approx(m["phase_margin"] - 180.0, abs=1e-7) or \
                    np.angle(Lz(m["gain_crossover"]), deg=True) == pytest.approx(m["phase_margin"] + 180.0, abs=1e-7)
                g = Lz(m["phase_crossover"])
                assert g.real < 0 and abs(g.imag) < 1e-9 * abs(g) and 1 / abs(g) == pytest.approx(m["gain_margin"], rel=1e-9)
                continue
            # the polynomial method, exact; it counts w = 0 as a phase crossover (gravity makes L(0) < 0 here)
            gm, pm, _, wpc, wgc, _ = control.stability_margins(L)
            assert m["phase_margin"] == pytest.approx(pm, rel=1e-7) and m["gain_crossover"] == pytest.approx(wgc, rel=1e-7)
            assert m["gain_margin"] == pytest.approx(gm, rel=1e-7) and m["phase_crossover"] == pytest.approx(wpc, rel=1e-7, abs=1e-9)
        mg = linear.loop_margins(sc)
        assert list(mg) == (["continuous u_1", "continuous u_2"] + (["sampled u_1", "sampled u_2"] if over else []))
    with pytest.raises(flexarm.ScenarioError, match=r"^joint: must be a joint number 1 to 2"):
        linear.loop_gain(sc, joint=3)


def test_a_one_link_arms_analysis_is_the_one_joints():
    """one_link.urdf without gravity: analyze gives the one joint's elastic frequency sqrt(K (1/J_m + 1/J_l)), its frozen
    loop's eigenvalues and its loop margins (the same loop gain, broken at u)."""
    sc = flexarm.load_scenario(None, {**ONE_LINK, **SHORT})
    a = flexarm.analyze(sc, points=2)
    j = flexarm.analyze(None, overrides={"sim.t_final": 1.0}, t0=0.5, points=2)
    el = [m["frequency"] for m in a.plant_modes if m["elastic"]]
    assert el == pytest.approx([j.elastic_frequency], rel=1e-10) and round(el[0], 2) == 30.24
    assert a.plant_modes[0]["omega2"] == pytest.approx(0.0, abs=1e-9)  # the free link and motor turning together
    assert np.max(np.abs(_sorted(a.loop_eigenvalues) - _sorted(j.step.eigenvalues_initial))) < 1e-6
    ma, mj = a.margins["continuous u_1"], j.margins["continuous"]
    for k in ("phase_margin", "gain_crossover", "delay_margin"):
        assert ma[k] == pytest.approx(mj[k], rel=1e-7), k
    assert ma["gain_margin"] == mj["gain_margin"] == float("inf")


def test_flexarm_analyze_and_report_on_an_arm_as_a_user_runs_them(tmp_path, capfd, monkeypatch):
    """`flexarm run`, `flexarm analyze` (a scenario, then the run folder, with a root locus) and `flexarm report` on
    two_link_planar as the command runs them (flexarm.cli.main, in this process; python/tests/test_arm_plots.py runs
    them as subprocesses): exit 0, the figures written, the page's margins are analyze's."""
    import json
    import re

    from matplotlib.image import imread

    from flexarm.cli import main

    monkeypatch.chdir(tmp_path)

    def cli(*args):
        capfd.readouterr()
        code = main(list(args))
        out, err = capfd.readouterr()
        assert "Traceback" not in err, err
        return code, out, err

    code, out, err = cli("analyze", "two_link_planar", "--set", "sim.t_final=0.05", "--points", "3")
    assert code == 0, err
    assert out.startswith("analysis of two_link_planar (n-joint arm, 2 joints")
    assert "least-damped mode: 104.6 rad/s" in out
    assert re.search(r"\n  u_2 \(elbow\), continuous: gain margin .*; phase margin [-0-9.]+ deg", out), out
    code, out, _ = cli("scenario", "show", "two_link_planar", "--set", "sim.t_final=0.05")
    (tmp_path / "arm.toml").write_text(out, encoding="utf-8")
    assert cli("run", "arm.toml", "--out", "arm", "--no-plots")[0] == 0
    code, _, err = cli("analyze", "arm", "--scenario", "arm.toml", "--points", "3", "--out", "arm", "--locus", "arm.k_pm")
    assert code == 0, err
    for name in ("analysis_linear.png", "analysis_mimo.png", "analysis_step.png", "analysis_locus.png"):
        img = imread(tmp_path / "arm" / name)
        assert img.shape[0] > 300 and float(np.std(img[..., :3])) > 0.02, name
    saved = json.loads((tmp_path / "arm" / "analysis.json").read_text())
    assert saved["kind"] == "flexible_joint" and list(saved["margins"]) == ["continuous u_1", "continuous u_2"]
    code, _, err = cli("report", "arm", "--scenario", "arm.toml")
    assert code == 0 and not err, err
    page = (tmp_path / "arm" / "report.html").read_text(encoding="utf-8")
    section = page.split("<h2>Linear analysis</h2>", 1)[1].split("<h2>", 1)[0]
    assert section.count("<img") == 2  # analyze's Bode/pole figure and the MIMO view, read from the folder
    for key, m in saved["margins"].items():
        label = key.split(" ")[1]
        row = re.search(rf"<td class=\"l\">{label} \(\w+\), continuous</td><td>([^<]*)</td><td>([^<]*)</td><td>([^<]*)</td>", section)
        assert row and row.group(3) == f"{m['phase_margin']:.4g}", (key, row and row.groups())
    assert 'id="verdict">' in page
    code, _, err = cli("analyze", "arm", "--scenario", "arm.toml", "--out", "bad", "--locus", "controller.k_pm")
    assert code == 2 and err.count("\n") == 1 and "--locus" in err and not (tmp_path / "bad").exists()


def test_the_arms_figures_have_units():
    from figure_checks import check_figure

    from flexarm import linear
    from flexarm.plots import png_writer

    sc = flexarm.load_scenario("two_link_planar", SHORT)
    P = flexarm.linearize(sc, inputs=["u_1", "u_2"], outputs=["q_1", "q_2"])
    mimo = linear.mimo_figure(P)
    for fig in (linear.arm_linear_figure(sc, overrides={"controller.sample_period": 1e-3}), mimo):
        png_writer(fig, 50)(__import__("io").BytesIO())
        check_figure(fig, "arm linear")
    assert fig.axes[0].get_xlabel() == "" and "[rad/s]" in mimo.axes[-1].get_xlabel()
    w = linear._bode_omega([P])[::4]  # each panel is that pair's frequency response (the figure solves all at once)
    for ax, (o, u) in zip(mimo.axes, [(o, u) for o in ("q_1", "q_2") for u in ("u_1", "u_2")]):
        want = 20 * np.log10(np.abs(linear.frequency_response(P[o, u], w)))
        assert np.max(np.abs(ax.lines[0].get_ydata() - want)) < 1e-9
    titles = [ax.get_title() for ax in mimo.axes]
    assert titles == ["u_1 -> q_1 [rad/(N·m)]", "u_2 -> q_1 [rad/(N·m)]", "u_1 -> q_2 [rad/(N·m)]", "u_2 -> q_2 [rad/(N·m)]"]

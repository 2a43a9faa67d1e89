"""flexarm.linearize: the StateSpace models against closed forms, the core's loop, the simulator and python-control."""

import math
import re

import numpy as np
import pytest

control = pytest.importorskip("control")

import flexarm
from flexarm import linear
from flexarm.analysis import closed_loop_jacobian

from conftest import SPEC

QUANSER = SPEC / "scenarios" / "core" / "quanser_flexible_link.toml"
ON_JOINT = SPEC / "scenarios" / "core" / "link_on_elastic_joint.toml"
SETPOINT = {"reference.amplitudes": [], "reference.frequencies": [], "reference.phases": [], "sim.t_final": 3.0}
# 0.1 to 316 rad/s, ten times the elastic mode: above it the plant's q is a small component of (sI - A)^-1 B and
# its evaluation in floating point loses digits (2e-10 relative at 480 rad/s, against the closed form's 1e-16)
W20 = np.logspace(-1, 2.5, 20)


def _rk4_map(A, dt):
    """One RK4 step of x' = A x + b (b held): x+ = R x + S b."""
    Z = A * dt
    I = np.eye(len(A))
    Z2 = Z @ Z
    return I + Z + Z2 / 2 + Z2 @ Z / 6 + Z2 @ Z2 / 24, dt * (I + Z / 2 + Z2 / 6 + Z2 @ Z / 24)


@pytest.mark.parametrize("over", [{}, {"plant.stiffness": 10.0, "plant.motor_inertia": 0.2, "plant.link_damping": 0.3}])
def test_the_plants_transfer_functions_are_the_closed_forms(over):
    sc = flexarm.load_scenario(None, over)
    p = sc.plant
    P = flexarm.linearize(sc, inputs=["u"], outputs=["q", "theta"])
    assert P.input_labels == ["u"] and P.output_labels == ["q", "theta"] and P.dt == 0
    assert P.units == {"q": "rad", "q_dot": "rad/s", "theta": "rad", "theta_dot": "rad/s", "u": "N·m"}
    s = 1j * W20
    link = p.link_inertia * s**2 + p.link_damping * s + p.stiffness
    motor = p.motor_inertia * s**2 + p.motor_damping * s + p.stiffness
    den = link * motor - p.stiffness**2
    G = np.array([P(si) for si in s])  # (20, 2, 1)
    for got, want in ((G[:, 0, 0], p.stiffness / den), (G[:, 1, 0], link / den)):
        assert np.max(np.abs(got / want - 1)) < 1e-10


@pytest.mark.parametrize("over", [{}, {"controller.inner_loop": "servo_feedforward"},
                                  {"controller.stiffness": 30.0, "controller.motor_inertia": 0.06, "plant.joint_damping": 0.4},
                                  {"controller.kind": "composite"},
                                  {"controller.kind": "composite", "controller.k_v": 0.5, "plant.joint_damping": 0.4}])
def test_the_frozen_loop_is_the_cores_loop_derivative(over):
    """The controller written here, closed on the plant, against central differences of the core's derivative."""
    sc = flexarm.load_scenario(None, over)
    x = [0.1, -0.3, 0.12, 0.5, 0.3, 0.05]
    T = flexarm.linearize(sc, what="loop", t=1.0, x=x)
    A = closed_loop_jacobian(sc, 1.0, x)
    assert np.max(np.abs(T.A - A)) < 1e-6 * np.max(np.abs(A))
    C = flexarm.linearize(sc, what="controller", x=x)
    assert C.nstates == 0 and C.output_labels == ["u", "tau_s_d", "e"]
    assert C.input_labels == ["q", "q_dot", "theta", "theta_dot", "q_d", "q_d_dot", "q_d_ddot"]


def test_a_setpoint_step_matches_the_simulation_to_second_order():
    """A step eps of reference.offset from rest, simulated with the estimates adapting, against the frozen loop
    (stepped with the simulator's RK4 so integration error cancels). The estimates' rates are products of two
    deviations, so J_hat and b_hat move by O(eps^2): the loop's state [q, ..., J_hat, b_hat] departs from the
    linear response as eps^2, and q, which feels the estimates only through products with the deviation, as eps^3."""
    T = flexarm.linearize(overrides=SETPOINT, what="loop", inputs=["q_d"], outputs=["q", "theta"])
    R, S = _rk4_map(T.A, 5e-4)
    n = int(round(3.0 / 5e-4)) + 1
    xs = np.zeros((n, 4))
    for k in range(1, n):
        xs[k] = R @ xs[k - 1] + S @ T.B[:, 0]
    eps = np.array([0.4, 0.2, 0.1, 0.05, 0.025])
    state_err, q_err = [], []
    for e in eps:
        r = flexarm.simulate(flexarm.load_scenario(None, {**SETPOINT, "reference.offset": float(e)}))
        lin = e * xs
        assert abs(r.q[-1] - e) < 0.01 * e  # the step is followed (the comparison is not of zeros)
        dq = np.abs(r.q - lin[:, 0]).max()
        dstate = max(dq, np.abs(r.theta - lin[:, 2]).max(), np.abs(r.J_hat - 0.18).max(), np.abs(r.b_hat - 0.02).max())
        state_err.append(dstate)
        q_err.append(dq)
    slope_state = np.polyfit(np.log(eps), np.log(state_err), 1)[0]
    slope_q = np.polyfit(np.log(eps), np.log(q_err), 1)[0]
    assert abs(slope_state - 2.0) < 0.2, slope_state
    assert abs(slope_q - 3.0) < 0.2, slope_q


@pytest.mark.parametrize("T", [1e-3, 5e-3])
def test_the_sampled_plants_eigenvalues_are_exp_lambda_T(T):
    over = {"controller.sample_period": T}
    Pc = flexarm.linearize(x=[0, 0.3, 0, 0.2])
    Pd = flexarm.linearize(overrides=over, x=[0, 0.3, 0, 0.2])
    assert Pd.dt == pytest.approx(T, rel=1e-12) and Pd.nstates == 4
    want = np.sort_complex(np.exp(np.linalg.eigvals(Pc.A) * T))
    assert np.max(np.abs(np.sort_complex(np.linalg.eigvals(Pd.A)) - want)) < 1e-12
    Pd2 = flexarm.linearize(overrides={**over, "controller.delay_samples": 2})
    assert Pd2.state_labels[4:] == ["u_delay_1", "u_delay_2"]
    ev = np.linalg.eigvals(Pd2.A)
    assert np.sum(np.abs(ev) < 1e-12) == 2  # the delay line's two poles at z = 0


@pytest.mark.parametrize("delay,kind", [(0, "two_loop_adaptive"), (2, "two_loop_adaptive"), (1, "composite")])
def test_the_sampled_loop_matches_the_sampled_simulation(delay, kind):
    """The discrete frozen loop (hold and delay as states) against the sampled simulation of a small setpoint
    step, sample by sample: the free decay toward the setpoint is the discrete model's, to 1e-6 of the step."""
    over = {**SETPOINT, "controller.sample_period": 2e-3, "controller.delay_samples": delay, "controller.kind": kind}
    Td = flexarm.linearize(overrides=over, what="loop", inputs=["q_d"], outputs=["q", "theta"])
    eps = 1e-3
    r = flexarm.simulate(flexarm.load_scenario(None, {**over, "reference.offset": eps}))
    m = 4  # plant steps per sample
    n = (len(r.t) - 1) // m + 1
    x = np.zeros(Td.nstates)
    y = []
    for _ in range(n):
        y.append(Td.C @ x)
        x = Td.A @ x + Td.B[:, 0] * eps
    y = np.array(y)
    assert np.abs(r.q[::m][:n] - y[:, 0]).max() < 1e-6 * eps
    assert np.abs(r.theta[::m][:n] - y[:, 1]).max() < 1e-6 * eps
    assert abs(y[-1, 0] - eps) < 0.02 * eps


@pytest.mark.parametrize("over", [{}, {"controller.sample_period": 1e-2, "controller.delay_samples": 1},
                                  {"controller.sample_period": 1e-3, "controller.delay_samples": 2, "plant.stiffness": 10.0}])
@pytest.mark.filterwarnings("ignore:Badly conditioned filter coefficients")  # python-control's own conversion
def test_the_margins_agree_with_python_control(over):
    L = linear.loop_gain(overrides=over)
    m = linear.margins(L)
    # python-control 0.10.2's polynomial method reports a spurious gain crossover for the delayed 1 ms loop
    # (|L| = 0.26 there); its frequency-response method does not
    method = "frd" if over.get("controller.delay_samples") == 2 else "best"
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L, method=method)
    assert math.isfinite(m["phase_margin"])
    assert m["phase_margin"] == pytest.approx(pm, rel=1e-6, abs=1e-6)
    assert m["gain_crossover"] == pytest.approx(wgc, rel=1e-6)
    if math.isinf(gm):
        assert math.isinf(m["gain_margin"])
    else:
        assert m["gain_margin"] == pytest.approx(gm, rel=1e-6) and m["phase_crossover"] == pytest.approx(wpc, rel=1e-6)
    assert m["delay_margin"] == pytest.approx(m["phase_margin"] * math.pi / 180 / m["gain_crossover"])
    # the loop gain closes to the frozen loop: same poles, and the stability verdict is the loop's
    T = flexarm.linearize(overrides=over, what="loop")
    ev = np.linalg.eigvals(T.A)
    stable = bool(np.all(np.abs(ev) < 1)) if T.dt else bool(np.all(ev.real < 0))
    assert m["stable"] is stable
    assert np.max(np.abs(np.sort_complex(np.linalg.eigvals(L.A - L.B @ L.C)) - np.sort_complex(ev))) < 1e-9


def test_the_benchmarks_margins():
    m = linear.margins("benchmark")
    assert m["phase_margin"] == pytest.approx(76.4966, abs=1e-3)
    assert m["gain_crossover"] == pytest.approx(86.508, abs=1e-2)
    assert math.isinf(m["gain_margin"]) and m["stable"]
    # a 10 ms sample with one sample of delay leaves 1.6 degrees: two samples of delay destabilise it
    tight = linear.margins(overrides={"controller.sample_period": 1e-2, "controller.delay_samples": 1})
    assert 0 < tight["phase_margin"] < 2 and tight["stable"]
    assert not linear.margins(overrides={"controller.sample_period": 1e-2, "controller.delay_samples": 2})["stable"]


@pytest.mark.parametrize("path, over", [(QUANSER, {}), (QUANSER, {"plant.modes": 4, "plant.tip_mass": 0.03}),
                                        (ON_JOINT, {})])
def test_the_links_zeros_are_analyzes(path, over):
    from flexarm.link import link_model, link_zeros

    sc = flexarm.load_scenario(path, over)
    z = link_zeros(link_model(sc), sc)  # what flexarm analyze reports
    P = flexarm.linearize(sc)
    assert P.output_labels == ["q", "tip_angle", "tip_deflection"]
    assert P.units["tip_deflection"] == "m"
    for out, nmp in (("q", "hub_nmp"), ("tip_angle", "tip_nmp")):
        got = P[out, "u"].zeros()
        got = got[np.abs(got) < 1e12]
        want = np.array(z["hub" if out == "q" else "tip"])
        assert len(got) == len(want)
        key = lambda v: (round(abs(v), 4), v.real, v.imag)
        got, want = np.array(sorted(got, key=key)), np.array(sorted(want, key=key))
        assert np.max(np.abs(got - want) / np.maximum(1.0, np.abs(want))) < 1e-7
        assert int(np.sum(got.real > 1e-9 * np.abs(got))) == z[nmp]
    assert z["tip_nmp"] > 0  # the tip is non-minimum-phase: the check counts something


def test_the_links_frozen_loop_has_analyzes_poles():
    from flexarm.link import frozen_loop_matrix, link_model

    sc = flexarm.load_scenario(QUANSER)
    T = flexarm.linearize(sc, what="loop")
    A = frozen_loop_matrix(link_model(sc), sc, sc.initial.J_hat, sc.initial.b_hat, sc.link.measurement)
    assert np.array_equal(T.A, A) and T.input_labels == ["d_hub"]
    # a constant hub torque d deflects the held hub by d / (lambda (b_hat + k_s)) at rest
    c = sc.controller
    assert T.dcgain()[0, 0] == pytest.approx(1 / (c.lambda_ * (sc.initial.b_hat + c.k_s)), rel=1e-9)


@pytest.mark.parametrize("args, key", [
    ({"what": "bode"}, "what"),
    ({"outputs": ["q", "tip"]}, "outputs"),
    ({"inputs": []}, "inputs"),
    ({"x": [0, 0, 0]}, "x"),
    ({"t": -1.0}, "t"),
    ({"what": "loop", "overrides": {"controller.inner_loop": "backstepping"}}, "controller.inner_loop"),
    ({"what": "loop", "overrides": {"adaptation.stiffness": "estimate"}}, "adaptation.stiffness"),
    ({"what": "controller", "overrides": {"sensing.velocity": "filtered_difference"}}, "sensing.velocity"),
])
def test_what_cannot_be_linearised_is_refused_naming_the_key(args, key):
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.linearize(**args)
    assert str(e.value).startswith(f"{key}:") and "\n" not in str(e.value)


def test_the_linear_figures_have_units_and_are_drawn(tmp_path, capsys):
    from matplotlib.image import imread

    from flexarm import analysis

    fig = linear.linear_figure(overrides={"controller.sample_period": 1e-2, "controller.delay_samples": 1})
    labels = [(ax.get_xlabel(), ax.get_ylabel()) for ax in fig.axes]
    assert labels[0][1] == "magnitude [dB]" and labels[1][1] == "phase [deg]" and "[rad/s]" in labels[1][0]
    assert labels[2] == ("Re z [-]", "Im z [-]")  # sampled: the z-plane, with the unit circle
    assert any(line.get_label() == "unit circle" for line in fig.axes[2].lines)
    assert linear.linear_figure().axes[2].get_xlabel() == "Re s [1/s]"
    out = tmp_path / "a"
    assert analysis.main(["benchmark", "--set", "sim.t_final=0.5", "--t0", "0.1", "--out", str(out), "--locus", "controller.k_pm"]) == 0
    for name in ("analysis_linear.png", "analysis_locus.png"):
        img = imread(out / name)
        assert img.shape[0] > 300 and float(np.std(img[..., :3])) > 0.02  # drawn, not blank
    capsys.readouterr()
    bad = tmp_path / "b"
    assert analysis.main(["benchmark", "--out", str(bad), "--locus", "controller.gain"]) == 2
    assert analysis.main(["benchmark", "--locus", "controller.k_s"]) == 2
    assert analysis.main(["spec/scenarios/core/quanser_flexible_link.toml", "--set", "sim.t_final=0.2",
                          "--out", str(bad), "--locus", "controller.k_s"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and err[0].endswith("--locus: must be one of controller.k_s, controller.k_pm, controller.k_dm, "
                                             "controller.lambda, arm.k_pm, arm.k_dm (got 'controller.gain')")
    assert "needs --out" in err[1] and "plant.kind: flexible_link" in err[2]
    assert not bad.exists()  # refused before anything is written


_MARGIN_LINE = re.compile(r"gain margin (?:inf \(no phase crossover\)|(?P<gm_db>\S+) dB \(x(?P<gm>\S+)\) at (?P<wpc>\S+) rad/s); "
                          r"phase margin (?P<pm>\S+) deg at (?P<wgc>\S+) rad/s; delay margin (?P<dm>\S+) s; "
                          r"closed loop (?P<stable>stable|UNSTABLE)$")


def _printed(v: float) -> float:
    return float(f"{v:.4g}")


@pytest.mark.parametrize("path, over, names", [
    (None, {}, ["continuous"]),
    (None, {"controller.sample_period": 1e-2, "controller.delay_samples": 1}, ["continuous", "sampled"]),
    (QUANSER, {"sim.t_final": 0.2}, ["continuous"]),
])
def test_analyze_reports_the_margins_linear_margins_gives(path, over, names):
    """analysis.txt's margin lines and analysis.json's margins are linear.margins' of the loop, continuous and as
    sampled (the text to its printed digits, the JSON exactly)."""
    from flexarm import analysis

    sc = flexarm.load_scenario(path, {"sim.t_final": 0.3, **over})
    a = analysis.analyze(sc, t0=0.1, points=3)
    text = a.report().splitlines()
    got = a.to_dict()
    assert list(got["margins"]) == names and got["margins_reason"] is None
    cont = flexarm.load_scenario(path, {k: v for k, v in over.items() if not k.startswith("controller.")})
    want = {"continuous": linear.margins(cont), "sampled": linear.margins(sc)}
    head = text.index("loop margins (loop gain broken at the plant input, at the initial state and estimates; "
                      "flexarm.linear.margins)")
    for i, name in enumerate(names):
        m, line = want[name], text[head + 1 + i]
        assert line.startswith(f"  {name}")
        f = _MARGIN_LINE.search(line)
        assert f, line
        assert float(f["pm"]) == _printed(m["phase_margin"]) and float(f["wgc"]) == _printed(m["gain_crossover"])
        assert float(f["dm"]) == _printed(m["delay_margin"]) and (f["stable"] == "stable") is m["stable"]
        if math.isinf(m["gain_margin"]):
            assert f["gm_db"] is None and got["margins"][name]["gain_margin"] is None
        else:
            assert float(f["gm_db"]) == _printed(m["gain_margin_db"]) and float(f["wpc"]) == _printed(m["phase_crossover"])
        for k in ("phase_margin", "gain_crossover", "delay_margin", "gain_margin_db", "phase_crossover"):
            assert got["margins"][name][k] == (m[k] if math.isfinite(m[k]) else None)
    if len(names) == 2:  # the sampled loop as run differs from the continuous design: the figures are not one copy
        assert want["sampled"]["phase_margin"] < 0.1 * want["continuous"]["phase_margin"]
        assert "sampled (T = 0.01 s, 1 sample(s) of delay; as run)" in text[head + 2]


def test_the_links_loop_gain_closes_to_analyzes_frozen_loop():
    """The link's loop gain (hub or tip measured, with the notch on the command) closes to link.frozen_loop_matrix,
    and its margins are python-control's."""
    from flexarm.link import frozen_loop_matrix, link_model

    for over in ({}, {"link.notch": "command"}, {"link.measurement": "tip"}):
        sc = flexarm.load_scenario(QUANSER, over)
        L = linear.loop_gain(sc)
        m = link_model(sc)
        A = frozen_loop_matrix(m, sc, sc.initial.J_hat, sc.initial.b_hat, sc.link.measurement, linear._link_notch(sc, m.r))
        assert np.max(np.abs(L.A - L.B @ L.C - A)) <= 1e-12 * np.max(np.abs(A))
        got = linear.margins(L)
        _, pm, _, _, wgc, _ = control.stability_margins(L)
        assert got["phase_margin"] == pytest.approx(pm, rel=1e-6) and got["gain_crossover"] == pytest.approx(wgc, rel=1e-6)
        assert got["stable"] is bool(np.all(np.linalg.eigvals(A).real < 0))
    assert not got["stable"]  # the tip-fed loop is unstable (its non-minimum-phase zeros): the verdict is not constant
    mg = linear.loop_margins(QUANSER, overrides={"controller.sample_period": 1e-3, "link.notch": "command"})
    assert list(mg) == ["continuous", "sampled"]  # the sampled notch is linearised (the held command filtered)


@pytest.mark.parametrize("path, over", [(QUANSER, {}), (QUANSER, {"link.measurement": "tip"}), (ON_JOINT, {}),
                                        (QUANSER, {"link.strain_gain": 0.5}), (QUANSER, {"link.notch": "command"})])
def test_the_links_controller_alone_is_its_loops_law(path, over):
    """The link's controller (estimates frozen) applied to the plant's measured signals is link.link_feedback's -F, and
    closed on the plant (through the notch when on) it is the frozen loop."""
    from flexarm.link import link_model, link_feedback

    sc = flexarm.load_scenario(path, over)
    Cc = flexarm.linearize(sc, what="controller")
    assert Cc.output_labels == ["u"] and Cc.input_labels[-3:] == ["q_d", "q_d_dot", "q_d_ddot"]
    m = link_model(sc)
    _, g, R = linear._link_law(sc, m)
    k = len(Cc.input_labels) - 3
    F = link_feedback(m, sc, sc.initial.J_hat, sc.initial.b_hat, sc.link.measurement)
    assert np.max(np.abs(Cc.D[0, :k] @ R + F)) <= 1e-12 * np.max(np.abs(F))
    # closed on the plant from u: the loop's poles
    P = flexarm.linearize(sc, outputs=["q"])
    N = P.nstates
    Acl = np.block([[P.A + P.B @ Cc.D[:, :k] @ R, P.B @ Cc.C], [Cc.B[:, :k] @ R, Cc.A]]) if Cc.nstates else P.A + P.B @ Cc.D[:, :k] @ R
    T = flexarm.linearize(sc, what="loop")
    assert T.nstates == N + Cc.nstates
    assert np.max(np.abs(np.sort_complex(np.linalg.eigvals(Acl)) - np.sort_complex(np.linalg.eigvals(T.A)))) < 1e-8 * np.max(np.abs(T.A))


@pytest.mark.parametrize("delay, notch", [(0, "none"), (2, "none"), (0, "command"), (1, "command")])
@pytest.mark.filterwarnings("ignore:Badly conditioned filter coefficients")  # python-control's own conversion
def test_the_links_sampled_loop_matches_the_sampled_simulation(delay, notch):
    """The link's discrete frozen loop (hold and delay as states, and the notch filtering the held command between
    samples when it is on) against the sampled run's free decay from a hub offset (adaptation off: the run is then
    linear), sample by sample; its margins are python-control's."""
    over = {"controller.sample_period": 2e-3, "controller.delay_samples": delay, "adaptation.gamma_J": 0.0,
            "adaptation.gamma_b": 0.0, "reference.amplitudes": [], "reference.frequencies": [],
            "initial.state": [0.05, 0.0, 0.05, 0.0], "sim.t_final": 0.3, "link.notch": notch}
    sc = flexarm.load_scenario(QUANSER, over)
    T = flexarm.linearize(sc, what="loop")
    filt = ["notch_1", "notch_2"] if notch != "none" else []
    assert T.dt == pytest.approx(2e-3) and T.state_labels[8:] == filt + [f"u_delay_{i + 1}" for i in range(delay)]
    r = flexarm.simulate(sc)
    x = np.zeros(T.nstates)
    x[0] = 0.05
    n = (len(r.t) - 1) // 4 + 1
    y = []
    for _ in range(n):
        y.append(T.C[0] @ x)
        x = T.A @ x
    y = np.array(y)
    assert np.abs(r.q[::4][:n] - y).max() < 1e-8 * 0.05
    assert np.abs(y - 0.05).max() > 0.5 * 0.05  # it decays: the comparison is not of constants
    L = linear.loop_gain(sc)
    m = linear.margins(L)
    # python-control's polynomial method misplaces the crossovers of this lightly damped discrete loop (a gain margin
    # 1.0006 at 12.9 rad/s where L = -0.17 - 0.74j); its frequency-response method agrees with ours
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L, method="frd")
    if notch == "none":
        assert m["phase_margin"] == pytest.approx(pm, rel=1e-6) and m["gain_crossover"] == pytest.approx(wgc, rel=1e-6)
    else:  # python-control's frd grid is coarse about the notch (its PM 53.755 deg against 53.764 here): L evaluated
        # by python-control at our crossover instead, |L| = 1 and the phase PM - 180 deg there
        g = complex(np.squeeze(L(np.exp(1j * m["gain_crossover"] * L.dt))))
        assert abs(g) == pytest.approx(1.0, abs=1e-9) and m["phase_margin"] == pytest.approx(pm, rel=1e-3)
        assert np.remainder(np.angle(g, deg=True), 360.0) - 180.0 == pytest.approx(m["phase_margin"], abs=1e-7)
    if notch == "none":  # with the notch's zeros on the axis (zeta_z = 0) L passes 6e-5 right of the origin at the notch
        # frequency (Im L = 0 at 29.213 rad/s, Re L = +5.9e-5): python-control's interpolated grid puts it left (a
        # "gain margin" of 3093, 70 dB), a degenerate crossing the exact evaluation does not count
        assert math.isinf(gm) == math.isinf(m["gain_margin"])
    assert np.max(np.abs(np.sort_complex(np.linalg.eigvals(L.A - L.B @ L.C)) - np.sort_complex(np.linalg.eigvals(T.A)))) < 1e-9

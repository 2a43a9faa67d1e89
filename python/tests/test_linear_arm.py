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

"""Linear models of a scenario as python-control state-space systems (docs/analysis.md, "Linear analysis").

    >>> import flexarm
    >>> P = flexarm.linearize("benchmark")                    # the one-joint plant: u, d_l, d_m -> q, theta, tau_s
    >>> P.input_labels, P.output_labels
    (['u', 'd_l', 'd_m'], ['q', 'theta', 'tau_s'])
    >>> P.units["tau_s"]
    'N·m'
    >>> T = flexarm.linearize("benchmark", what="loop")       # frozen closed loop: q_d, d_l -> q, e
    >>> m = flexarm.linear.margins("benchmark")               # gain, phase and delay margin of the loop gain

``what`` is

- ``"plant"``: the plant alone about the operating point ``x`` (default: the scenario's initial state),
  inputs u (motor torque), d_l and d_m (link- and motor-side disturbance torques);
- ``"controller"``: the two-loop law with its estimates frozen (at ``x``'s J_hat, b_hat, default the
  initial estimates): a static gain from the measurement [q, q_dot, theta, theta_dot] and the reference
  [q_d, q_d_dot, q_d_ddot] to u, tau_s_d and e;
- ``"loop"``: plant and controller closed, estimates frozen; inputs q_d, q_d_dot, q_d_ddot (the
  reference's value and the derivatives the controller reads, independent signals: q_d alone is a change
  of reference.offset), d_l, d_m.

With sampled control (controller.sample_period = T > 0) the plant and the loop are discrete at T: the
plant integrated exactly between samples with the command held (zero-order hold), the disturbances held
too, and the delay_samples commands in flight as states (``u_delay_1`` the newest); ``dt`` is T. The
controller is then a static gain at T.

Every state, input and output has its unit in ``sys.units``; ``sys.operating_point`` holds the state,
estimates and time it was taken at. Flexible links (plant.kind = "flexible_link"): the modal plant with
the hub angle, the tip angle q + w(L)/L and the tip deflection w(L) as outputs, and the frozen loop
(continuous control) from a hub disturbance torque, sampled (the notch filtering the held command) with the hold and the delay
as the one joint's; the link's controller alone (the law on the measured angle, through the notch on the
command when it is on). The n-joint arm (plant.kind = "flexible_joint"): the
core's linearisation about ``x`` = [q, q_dot, theta, theta_dot] (each per joint), or at rest in a
configuration ``q0`` (theta = q0 + K^-1 g(q0)), by default the initial state: the plant (inputs u_j, d_l_j,
d_m_j; outputs q_j, theta_j, tau_s_j) from Pinocchio's analytic derivatives of the articulated-body
algorithm, the controller (estimates frozen: u_j from the measured state and q_d_j, central differences)
and the frozen loop (q_d_j, d_l_j -> q_j, e_j), discrete at T with the hold and the delay when sampled.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from . import beam
from .numerics import plant_jacobian, reference_derivatives
from .scenario import Scenario, ScenarioError, load_scenario

__all__ = ["linearize", "loop_gain", "arm_loop_gains", "margins", "loop_margins", "Margins", "bandwidth", "frequency_response", "WHAT",
           "margins_or_reason", "margin_label", "margins_lines"]

WHAT = ("plant", "controller", "loop")

#: Units of every signal name linearize uses.
UNITS = {
    "q": "rad", "q_dot": "rad/s", "theta": "rad", "theta_dot": "rad/s", "tau_s": "N·m", "deflection": "rad",
    "u": "N·m", "d_l": "N·m", "d_m": "N·m", "e": "rad", "tau_s_d": "N·m", "s": "rad/s",
    "q_d": "rad", "q_d_dot": "rad/s", "q_d_ddot": "rad/s²",
    "tip_angle": "rad", "tip_deflection": "m", "d_hub": "N·m",
}

_PLANT_STATES = ("q", "q_dot", "theta", "theta_dot")
_MEASURED = ("q", "q_dot", "theta", "theta_dot")
_REFERENCE = ("q_d", "q_d_dot", "q_d_ddot")


def _control():
    try:
        import control
    except ImportError:  # pragma: no cover - a dependency
        raise ImportError("flexarm.linearize needs python-control (pip install control)") from None
    return control


def _scenario(scenario: Any, overrides: Mapping[str, Any] | None) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario.with_overrides(overrides) if overrides else scenario
    return load_scenario(scenario, dict(overrides or {}))


def _pick(kind: str, given: Sequence[str] | None, default: Sequence[str], available: Sequence[str]) -> list[str]:
    names = list(default if given is None else ([given] if isinstance(given, str) else given))
    if not names:
        raise ScenarioError(kind, "must name at least one signal")
    for n in names:
        if n not in available:
            raise ScenarioError(kind, f"{n!r} is not one of {', '.join(available)}")
    if len(set(names)) != len(names):
        raise ScenarioError(kind, "names a signal twice")
    return names


def _state_sys(A, B, C, D, dt, states, inputs, outputs, name, units, point):
    ct = _control()
    sys = ct.ss(np.atleast_2d(A) if np.size(A) else np.zeros((0, 0)), B, C, D, dt, states=list(states),
                inputs=list(inputs), outputs=list(outputs), name=name)
    sys.units = {n: units[n] for n in (*states, *inputs, *outputs)}
    sys.operating_point = point
    return sys


# --------------------------------------------------------------------------------------------
# The one-joint plant and the two-loop controller
# --------------------------------------------------------------------------------------------

def _joint_point(sc: Scenario, x: Sequence[float] | None) -> tuple[np.ndarray, float, float]:
    if x is None:
        return np.array(sc.initial.state, dtype=float), float(sc.initial.J_hat), float(sc.initial.b_hat)
    v = np.asarray(x, dtype=float).ravel()
    if v.shape not in ((4,), (6,)) or not np.all(np.isfinite(v)):
        raise ScenarioError("x", "must be 4 finite numbers [q, q_dot, theta, theta_dot] or 6 with J_hat, b_hat "
                                 f"(got {list(np.asarray(x).ravel())})")
    if len(v) == 6:
        return v[:4], float(v[4]), float(v[5])
    return v, float(sc.initial.J_hat), float(sc.initial.b_hat)


def _joint_plant(sc: Scenario, x4: np.ndarray) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """(A, B over [u, d_l, d_m], output rows by name) of the one-joint plant about x4."""
    p = sc.plant
    A = plant_jacobian(sc, x4)
    B = np.zeros((4, 3))
    B[3, 0] = B[3, 2] = 1.0 / p.motor_inertia
    B[1, 1] = 1.0 / p.link_inertia
    K, D = p.stiffness, p.joint_damping
    rows = {"q": np.eye(4)[0], "q_dot": np.eye(4)[1], "theta": np.eye(4)[2], "theta_dot": np.eye(4)[3],
            "tau_s": np.array([-K, -D, K, D]), "deflection": np.array([-1.0, 0.0, 1.0, 0.0])}
    return A, B, rows


def _own(v: Any, plant: float) -> float:
    return plant if v is None or v == "plant" else float(v)


def _controller_rows(sc: Scenario, J_hat: float, b_hat: float, drive: tuple[float, float, float] | None = None
                     ) -> dict[str, np.ndarray]:
    """The two-loop law with frozen estimates as rows over [q, q_dot, theta, theta_dot, q_d, q_d_dot, q_d_ddot]
    (control/two_loop_adaptive.hpp; controller.kind = composite: control/composite.hpp, tau_s_d holding its slow
    law u_s): e, s, tau_s_d, u. ``drive``: the plant's (K, J_m, b_m) the controller's
    "plant" values stand for (default the one joint's)."""
    c, p = sc.controller, sc.plant
    lam = c.lambda_
    pK, pJ, pb = drive if drive is not None else (p.stiffness, p.motor_inertia, p.motor_damping)
    K, J_m, b_m = _own(c.stiffness, pK), _own(c.motor_inertia, pJ), _own(c.motor_damping, pb)
    unit = np.eye(7)
    q, qd, th, thd, r, rd, rdd = unit
    e = q - r
    e_dot = qd - rd
    q_dot_r = rd - lam * e
    q_ddot_r = rdd - lam * e_dot
    s = qd - q_dot_r
    tau_d = J_hat * q_ddot_r + b_hat * q_dot_r - c.k_s * s
    if c.kind == "composite":  # control/composite.hpp: u = u_s - k_v (theta_dot - q_dot), u_s in the tau_s_d row
        return {"u": tau_d - c.k_v * (thd - qd), "tau_s_d": tau_d, "e": e, "s": s}
    theta_d = q + tau_d / K
    u = K * (th - q) - c.k_pm * (th - theta_d) - c.k_dm * (thd - q_dot_r)
    if c.inner_loop == "servo_feedforward":
        u = u + J_m * q_ddot_r + b_m * q_dot_r
    return {"u": u, "tau_s_d": tau_d, "e": e, "s": s}


def _reference_now(sc: Scenario, t: float) -> np.ndarray:
    a, b, c = reference_derivatives(sc, np.array([t]))
    return np.array([a[0], b[0], c[0]])


def _check_joint(sc: Scenario, what: str) -> None:
    c, g = sc.controller, sc.adaptation
    if what == "plant":
        return
    if c.inner_loop == "backstepping":
        raise ScenarioError("controller.inner_loop", "backstepping is a dynamic law with its own states; "
                                                     f"linearize(what={what!r}) reads the servo and servo_feedforward loops")
    if g.stiffness == "estimate":
        raise ScenarioError("adaptation.stiffness", "estimate adds the stiffness estimator's states; "
                                                    f"linearize(what={what!r}) reads a known stiffness")
    if sc.sensing.velocity != "exact":
        raise ScenarioError("sensing.velocity", f"{sc.sensing.velocity} adds the velocity filters' states; "
                                                f"linearize(what={what!r}) reads exact velocities")


def _sample(sc: Scenario) -> tuple[float, int]:
    """(T, delay samples) with T = m dt as the core runs it."""
    m = max(1, int(round(sc.controller.sample_period / sc.sim.dt)))
    return m * sc.sim.dt, int(sc.controller.delay_samples)


def _zoh(A: np.ndarray, B: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation with the input held over T: [[Ad, Bd], [0, I]] = expm([[A, B], [0, 0]] T)."""
    from scipy.linalg import expm

    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    E = expm(M * T)
    return E[:n, :n], E[:n, n:]


def _with_delay(Ad: np.ndarray, Bd: np.ndarray, d: int, delayed: int = 0):
    """Append d delay states for input column ``delayed``: x+ = Ad x + Bd_u z_d + Bd_rest w, z_1+ = u, z_i+ = z_(i-1)."""
    if d == 0:
        return Ad, Bd
    n, m = Bd.shape
    A = np.zeros((n + d, n + d))
    B = np.zeros((n + d, m))
    A[:n, :n] = Ad
    A[:n, n + d - 1] = Bd[:, delayed]
    B[:n] = Bd
    B[:n, delayed] = 0.0
    B[n, delayed] = 1.0
    for i in range(1, d):
        A[n + i, n + i - 1] = 1.0
    return A, B


def _saturation_slope(sc: Scenario, u0: float) -> float:
    lim = sc.actuator.max_torque
    return 0.0 if lim > 0 and abs(u0) > lim else 1.0


def _joint(sc: Scenario, what: str, t: float, x, inputs, outputs):
    _check_joint(sc, what)
    x4, J_hat, b_hat = _joint_point(sc, x)
    point = {"t": float(t), "x": [float(v) for v in x4], "J_hat": J_hat, "b_hat": b_hat}
    sampled = sc.sampled
    T, d = _sample(sc) if sampled else (0.0, 0)
    A, B, rows = _joint_plant(sc, x4)
    name = f"{sc.name} {what}"
    if what == "controller":
        cr = _controller_rows(sc, J_hat, b_hat)
        ins = _pick("inputs", inputs, (*_MEASURED, *_REFERENCE), (*_MEASURED, *_REFERENCE))
        outs = _pick("outputs", outputs, ("u", "tau_s_d", "e"), tuple(cr))
        idx = [(*_MEASURED, *_REFERENCE).index(n) for n in ins]
        D = np.array([cr[o][idx] for o in outs])
        return _state_sys(np.zeros((0, 0)), np.zeros((0, len(ins))), np.zeros((len(outs), 0)), D, T if sampled else 0,
                          (), ins, outs, name, UNITS, point)
    if what == "plant":
        ins = _pick("inputs", inputs, ("u", "d_l", "d_m"), ("u", "d_l", "d_m"))
        outs = _pick("outputs", outputs, ("q", "theta", "tau_s"), tuple(rows))
        Bs = B[:, [("u", "d_l", "d_m").index(n) for n in ins]]
        C = np.array([rows[o] for o in outs])
        states = list(_PLANT_STATES)
        if sampled:
            Ad, Bd = _zoh(A, B, T)
            Ad, Bd = _with_delay(Ad, Bd, d, 0)
            Bs = Bd[:, [("u", "d_l", "d_m").index(n) for n in ins]]
            C = np.hstack([C, np.zeros((len(outs), d))])
            states += [f"u_delay_{i + 1}" for i in range(d)]
            A = Ad
        units = {**UNITS, **{f"u_delay_{i + 1}": "N·m" for i in range(d)}}
        return _state_sys(A, Bs, C, np.zeros((len(outs), len(ins))), T if sampled else 0, states, ins, outs, name,
                          units, point)
    # the frozen closed loop: u = sat'(u0) (Km x + Kr r)
    cr = _controller_rows(sc, J_hat, b_hat)
    r0 = _reference_now(sc, t)
    u0 = float(cr["u"] @ np.concatenate([x4, r0]))
    g = _saturation_slope(sc, u0)
    point["u"] = u0
    all_in = (*_REFERENCE, "d_l", "d_m")
    out_rows = {**rows, **{k: v for k, v in cr.items()}}
    ins = _pick("inputs", inputs, ("q_d", "d_l"), all_in)
    outs = _pick("outputs", outputs, ("q", "e"), tuple(out_rows))
    Km, Kr = g * cr["u"][:4], g * cr["u"][4:]
    # signals [x (4), r (3), d_l, d_m]: the plant's input column u carries Km x + Kr r
    Bu, Bdist = B[:, [0]], B[:, 1:]
    if not sampled:
        Acl = A + Bu @ Km[None, :]
        Bfull = np.hstack([Bu @ Kr[None, :], Bdist])
        C_rows, D_rows = [], []
        for o in outs:
            row = out_rows[o]
            if o in rows:
                C_rows.append(row)
                D_rows.append(np.zeros(5))
            else:  # a controller signal: its measurement part on x, its reference part direct
                C_rows.append(row[:4])
                D_rows.append(np.concatenate([row[4:], [0.0, 0.0]]))
        sel = [all_in.index(n) for n in ins]
        return _state_sys(Acl, Bfull[:, sel], np.array(C_rows), np.array(D_rows)[:, sel], 0, _PLANT_STATES, ins,
                          outs, name, UNITS, point)
    Ad, Bd = _zoh(A, B, T)  # over [u, d_l, d_m]
    n = 4
    N = n + d
    Acl = np.zeros((N, N))
    Bcl = np.zeros((N, 5))
    # u_k = Km x_k + Kr r_k enters x directly (d = 0) or the delay line's first state
    if d == 0:
        Acl[:n, :n] = Ad + Bd[:, [0]] @ Km[None, :]
        Bcl[:n, :3] = Bd[:, [0]] @ Kr[None, :]
    else:
        Acl[:n, :n] = Ad
        Acl[:n, N - 1] = Bd[:, 0]
        Acl[n, :n] = Km
        Bcl[n, :3] = Kr
        for i in range(1, d):
            Acl[n + i, n + i - 1] = 1.0
    Bcl[:n, 3:] = Bd[:, 1:]
    C_rows, D_rows = [], []
    for o in outs:
        row = out_rows[o]
        if o in rows:
            C_rows.append(np.concatenate([row, np.zeros(d)]))
            D_rows.append(np.zeros(5))
        else:
            C_rows.append(np.concatenate([row[:4], np.zeros(d)]))
            D_rows.append(np.concatenate([row[4:], [0.0, 0.0]]))
    sel = [all_in.index(nm) for nm in ins]
    states = [*_PLANT_STATES, *[f"u_delay_{i + 1}" for i in range(d)]]
    units = {**UNITS, **{f"u_delay_{i + 1}": "N·m" for i in range(d)}}
    return _state_sys(Acl, Bcl[:, sel], np.array(C_rows), np.array(D_rows)[:, sel], T, states, ins, outs, name,
                      units, point)


# --------------------------------------------------------------------------------------------
# The flexible link
# --------------------------------------------------------------------------------------------

def _link_notch(sc: Scenario, r: int) -> tuple[float, float, float] | None:
    """(w, zeta_z, zeta_p) of the link's notch on the command, or None (as analyze_link reads it)."""
    if sc.link.notch == "none":
        return None
    return (sc.link.notch_frequency or float(beam.link_model(sc.with_overrides({"plant.modes": sc.link.design_modes or r}),
                                                           exact_modes=1, points=2).first_frequency),
            sc.link.notch_zero_damping, sc.link.notch_pole_damping)


def _link_loop_gain(sc: Scenario):
    """The link's loop gain broken at the drive's input: u = -F x (link.link_feedback), through the notch when it
    is on (states z1, z2: z' = [[0, 1], [-w^2, -2 zeta_p w]] z + [0, 1] v, v = -F x, u = v + 2 (zeta_z - zeta_p) w z2);
    L's output is -u, so that closing it with u_in = -L gives link.frozen_loop_matrix. Sampled control: the plant
    discrete at T with the hold and the delay, and the notch (when on) filtering the held command between samples as
    the core runs it; broken at the controller's output, before the delay line."""
    m = beam.link_model(sc, exact_modes=1, points=2)
    A, B, _ = beam.input_output(m, sc, sc.link.measurement)
    F = beam.link_feedback(m, sc, sc.initial.J_hat, sc.initial.b_hat, sc.link.measurement)
    N = A.shape[0]
    notch = _link_notch(sc, m.r)
    P = linearize(sc)  # the plant's state names and units (discrete at T when sampled)
    states, units = list(P.state_labels), dict(P.units)
    if sc.sampled:  # broken at the controller's output, before the delay line (and the notch on the held command)
        ct = _control()
        T, d = _sample(sc)
        Ad, Bd, k = _link_sampled_plant(sc, m, A, B)
        AL, BL = _with_delay(Ad, Bd[:, :1], d, 0)
        CL = np.concatenate([F, np.zeros(k + d)])[None, :]
        states = states[:N] + ["notch_1", "notch_2"][:k] + states[N:]
        units.update({"notch_1": "N·m·s²", "notch_2": "N·m·s"})
        L = ct.ss(AL, BL, CL, np.zeros((1, 1)), T, states=states, inputs=["u"], outputs=["-u"],
                  name=f"{sc.name} loop gain")
        L.units = {**{k: units[k] for k in states}, "u": "N·m", "-u": "N·m"}
        L.operating_point = {"t": 0.0, "J_hat": float(sc.initial.J_hat), "b_hat": float(sc.initial.b_hat)}
        return L
    if notch is None:
        AL, BL, CL = A, B[:, None], F[None, :]
    else:
        w, zz, zp = notch
        AL = np.zeros((N + 2, N + 2))
        AL[:N, :N] = A
        AL[N, N + 1] = 1.0
        AL[N + 1, :N] = -F
        AL[N + 1, N] = -w * w
        AL[N + 1, N + 1] = -2 * zp * w
        BL = np.concatenate([B, [0.0, 0.0]])[:, None]
        CL = np.concatenate([F, [0.0, -2 * (zz - zp) * w]])[None, :]
        states += ["notch_1", "notch_2"]
        units.update({"notch_1": "N·m·s²", "notch_2": "N·m·s"})
    ct = _control()
    L = ct.ss(AL, BL, CL, np.zeros((1, 1)), 0, states=states, inputs=["u"], outputs=["-u"], name=f"{sc.name} loop gain")
    L.units = {**{k: units[k] for k in states}, "u": "N·m", "-u": "N·m"}
    L.operating_point = {"t": 0.0, "J_hat": float(sc.initial.J_hat), "b_hat": float(sc.initial.b_hat)}
    return L


def _link_law(sc: Scenario, m) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The link's law at its frozen estimates: (input names, the gain row u = g . [inputs], the matrix of the inputs over
    the link's state at zero reference). Inputs: the measured angle y and its rate (named by link.measurement), the
    motor's theta and theta_dot with an elastic drive, the root curvature w''(0) [1/m] with strain feedback, then the
    reference q_d, q_d_dot, q_d_ddot (on y)."""
    meas = "q" if sc.link.measurement == "hub" else "tip_angle"
    _, _, C = beam.input_output(m, sc, sc.link.measurement)
    n = len(C) // 2
    Cd = np.concatenate([np.zeros(n), C[:n]])
    cr = _controller_rows(sc, sc.initial.J_hat, sc.initial.b_hat, (m.K, m.J_m, m.b_m) if m.elastic else None)
    names = [meas, f"{meas}_dot"]
    rows = [C, Cd]
    if m.elastic:
        th, thd = np.zeros(2 * n), np.zeros(2 * n)
        th[n - 1], thd[2 * n - 1] = 1.0, 1.0
        names += ["theta", "theta_dot"]
        rows += [th, thd]
        g = np.concatenate([cr["u"][:4], cr["u"][4:]])
    else:  # the hub torque is the outer loop's tau_s_d
        g = np.concatenate([cr["tau_s_d"][:2], cr["tau_s_d"][4:]])
        if sc.link.strain_gain != 0.0:
            curv = np.zeros(2 * n)
            curv[1:m.r + 1] = m.phi_root_curvature
            names.append("root_curvature")
            rows.append(curv)
            g = np.concatenate([g[:2], [sc.link.strain_gain * sc.plant.beam_EI], g[2:]])
    return [*names, *_REFERENCE], g, np.array(rows)


def _link_controller(sc: Scenario, m, inputs, outputs, point, name):
    """The link's law alone, estimates frozen: a static gain from the measurement and the reference to u, or through
    the notch on the command (states notch_1, notch_2) when link.notch is on; discrete at T when sampled (the notch
    is then refused: the sampled loop runs no notch model here)."""
    names, g, _ = _link_law(sc, m)
    units = {**UNITS, "tip_angle_dot": "rad/s", "root_curvature": "1/m", "notch_1": "N·m·s²", "notch_2": "N·m·s"}
    ins = _pick("inputs", inputs, names, names)
    outs = _pick("outputs", outputs, ("u",), ("u",))
    gi = g[[names.index(i) for i in ins]][None, :]
    notch = _link_notch(sc, m.r)
    T = _sample(sc)[0] if sc.sampled else 0.0
    if notch is None:
        return _state_sys(np.zeros((0, 0)), np.zeros((0, len(ins))), np.zeros((1, 0)), gi, T, (), ins, outs, name, units,
                          point)
    if sc.sampled:
        raise ScenarioError("link.notch", "the notch's sampled form is not linearised: linearize the link's controller "
                                          "with the notch under continuous control (sample_period = 0)")
    w, zz, zp = notch  # z' = [[0, 1], [-w^2, -2 zeta_p w]] z + [0, 1] v, u = v + 2 (zeta_z - zeta_p) w z2, v = g . inputs
    A = np.array([[0.0, 1.0], [-w * w, -2 * zp * w]])
    B = np.vstack([np.zeros_like(gi), gi])
    C = np.array([[0.0, 2 * (zz - zp) * w]])
    return _state_sys(A, B, C, gi, 0, ("notch_1", "notch_2"), ins, outs, name, units, point)


def _link_sampled_plant(sc: Scenario, m, A, B):
    """The link's plant as the sampled loop runs it, discrete at T: the held command v (after the delay) through the
    notch when it is on (its states notch_1, notch_2 integrated with the plant between samples: the core filters the
    held command continuously), and a hub torque d_hub, held. Returns (Ad, Bd over [v, d_hub], the notch's state
    count, the hub torque's column of the continuous plant)."""
    T, _ = _sample(sc)
    N0 = A.shape[0]
    M, _, _ = beam._mass_stiffness_damping(m, sc)
    Bh = np.zeros(N0)
    Bh[N0 // 2:] = np.linalg.inv(M)[:, 0]  # a torque on the hub
    notch = _link_notch(sc, m.r)
    if notch is None:
        Ad, Bd = _zoh(A, np.column_stack([B, Bh]), T)
        return Ad, Bd, 0
    w, zz, zp = notch  # z' = [[0, 1], [-w^2, -2 zeta_p w]] z + [0, 1] v, u = v + 2 (zeta_z - zeta_p) w z2
    Aa = np.zeros((N0 + 2, N0 + 2))
    Aa[:N0, :N0] = A
    Aa[:N0, N0 + 1] = 2 * (zz - zp) * w * B
    Aa[N0, N0 + 1] = 1.0
    Aa[N0 + 1, N0] = -w * w
    Aa[N0 + 1, N0 + 1] = -2 * zp * w
    Ba = np.zeros((N0 + 2, 2))
    Ba[:N0, 0], Ba[N0 + 1, 0], Ba[:N0, 1] = B, 1.0, Bh
    Ad, Bd = _zoh(Aa, Ba, T)
    return Ad, Bd, 2


def _link_sampled_loop(sc: Scenario, m, A, B, rows, states, units, inputs, outputs, point, name):
    """The link's frozen loop sampled at T: the plant (and the notch on the held command, when on) integrated exactly
    with the command and d_hub held, the delay_samples commands in flight as states, u_k = -F x_k (link.link_feedback,
    the law on the measured angle)."""
    T, d = _sample(sc)
    F = beam.link_feedback(m, sc, sc.initial.J_hat, sc.initial.b_hat, sc.link.measurement)
    Ad, Bd, k = _link_sampled_plant(sc, m, A, B)
    F = np.concatenate([F, np.zeros(k)])
    N0 = len(F)
    N = N0 + d
    Acl = np.zeros((N, N))
    Bcl = np.zeros((N, 1))
    Bcl[:N0, 0] = Bd[:, 1]
    if d == 0:
        Acl[:, :] = Ad - np.outer(Bd[:, 0], F)
    else:
        Acl[:N0, :N0] = Ad
        Acl[:N0, N - 1] = Bd[:, 0]
        Acl[N0, :N0] = -F
        for i in range(1, d):
            Acl[N0 + i, N0 + i - 1] = 1.0
    ins = _pick("inputs", inputs, ("d_hub",), ("d_hub",))
    outs = _pick("outputs", outputs, ("q", "tip_angle"), tuple(rows))
    C = np.array([np.concatenate([rows[o], np.zeros(k + d)]) for o in outs])
    filt = ["notch_1", "notch_2"][:k]
    delays = [f"u_delay_{i + 1}" for i in range(d)]
    units = {**units, "notch_1": "N·m·s²", "notch_2": "N·m·s", **{s: "N·m" for s in delays}}
    return _state_sys(Acl, Bcl, C, np.zeros((len(outs), 1)), T, states + filt + delays, ins, outs, name, units, point)


def _link(sc: Scenario, what: str, t: float, x, inputs, outputs):
    m = beam.link_model(sc, exact_modes=1, points=2)
    r = m.r
    n = r + 1 + (1 if m.elastic else 0)
    A, B, C_hub = beam.input_output(m, sc, "hub")
    _, _, C_tip = beam.input_output(m, sc, "tip")
    defl = np.zeros(2 * n)
    defl[1:r + 1] = m.phi_tip
    rows = {"q": C_hub, "tip_angle": C_tip, "tip_deflection": defl}
    names = ["q", *[f"eta_{i + 1}" for i in range(r)]] + (["theta"] if m.elastic else [])
    states = names + [("q_dot" if s == "q" else "theta_dot" if s == "theta" else s.replace("eta", "eta_dot")) for s in names]
    units = {**UNITS, **{s: ("rad" if s in ("q", "theta") else "rad/s" if s in ("q_dot", "theta_dot") else
                             "√kg·m" if s.startswith("eta_") and "dot" not in s else "√kg·m/s") for s in states}}
    if m.elastic:
        rows["theta"] = np.eye(2 * n)[n - 1]
    point = {"t": float(t), "J_hat": float(sc.initial.J_hat), "b_hat": float(sc.initial.b_hat)}
    if x is not None:
        raise ScenarioError("x", "the flexible link's model is linear: it has no operating point to choose")
    name = f"{sc.name} {what}"
    if what == "controller":
        return _link_controller(sc, m, inputs, outputs, point, name)
    if what == "plant":
        ins = _pick("inputs", inputs, ("u",), ("u",))
        outs = _pick("outputs", outputs, ("q", "tip_angle", "tip_deflection"), tuple(rows))
        C = np.array([rows[o] for o in outs])
        Bm = B[:, None]
        if sc.sampled:
            T, d = _sample(sc)
            A, Bm = _with_delay(*_zoh(A, Bm, T), d, 0)
            C = np.hstack([C, np.zeros((len(outs), d))])
            states = states + [f"u_delay_{i + 1}" for i in range(d)]
            units.update({f"u_delay_{i + 1}": "N·m" for i in range(d)})
            return _state_sys(A, Bm, C, np.zeros((len(outs), 1)), T, states, ins, outs, name, units, point)
        return _state_sys(A, Bm, C, np.zeros((len(outs), 1)), 0, states, ins, outs, name, units, point)
    notch = _link_notch(sc, r)
    if sc.sampled:
        return _link_sampled_loop(sc, m, A, B, rows, states, units, inputs, outputs, point, name)
    Acl = beam.frozen_loop_matrix(m, sc, sc.initial.J_hat, sc.initial.b_hat, sc.link.measurement, notch)
    N = Acl.shape[0]
    M, _, _ = beam._mass_stiffness_damping(m, sc)
    Bd = np.zeros(N)
    Bd[n:2 * n] = np.linalg.inv(M)[:, 0]  # a torque on the hub
    if N > 2 * n:
        states = states + ["notch_1", "notch_2"]
        units.update({"notch_1": "N·m·s²", "notch_2": "N·m·s"})
    ins = _pick("inputs", inputs, ("d_hub",), ("d_hub",))
    outs = _pick("outputs", outputs, ("q", "tip_angle"), tuple(rows))
    C = np.array([np.concatenate([rows[o], np.zeros(N - 2 * n)]) for o in outs])
    return _state_sys(Acl, Bd[:, None], C, np.zeros((len(outs), 1)), 0, states, ins, outs, name, units, point)


# --------------------------------------------------------------------------------------------
# The n-joint arm (the core's linearisation: Pinocchio's analytic derivatives of the plant)
# --------------------------------------------------------------------------------------------

def _arm_blocks(sc: Scenario, t: float, x, q0) -> dict:
    """The core's blocks of the arm at the operating point: A, B over [u, d_l, d_m], F = du/dX, G = du/dq_d, ..."""
    from . import arm as _arm_mod

    p = _arm_mod._need()
    if x is not None and q0 is not None:
        raise ScenarioError("q0", "and x both give the operating point: give one")
    args = {}
    for key, v in (("x", x), ("q0", q0)):
        if v is None:
            continue
        a = np.asarray(v, dtype=float).ravel()
        if not np.all(np.isfinite(a)):
            raise ScenarioError(key, f"must be finite numbers (got {list(np.asarray(v).ravel())})")
        args[key] = a
    try:
        out = p.linearize(sc.to_dict(), t, **args)
    except ValueError as e:
        msg = str(e)
        for key in ("x", "q0"):
            if msg.startswith(key + " must"):
                raise ScenarioError(key, msg[len(key) + 1:]) from None
        raise
    return {k: (np.asarray(v) if not isinstance(v, (str, int, float, list)) else v) for k, v in out.items()}


def _delay_line(Ad: np.ndarray, Bd: np.ndarray, d: int, cols: Sequence[int]):
    """d delay stages for the input columns ``cols`` (each stage one per column, stage 1 the newest)."""
    if d == 0:
        return Ad, Bd
    N, m = Bd.shape
    k = len(cols)
    A = np.zeros((N + d * k, N + d * k))
    B = np.zeros((N + d * k, m))
    A[:N, :N] = Ad
    A[:N, N + (d - 1) * k:] = Bd[:, cols]
    B[:N] = Bd
    B[:N, cols] = 0.0
    B[N + np.arange(k), cols] = 1.0
    for i in range(1, d):
        A[N + i * k + np.arange(k), N + (i - 1) * k + np.arange(k)] = 1.0
    return A, B


def _arm(sc: Scenario, what: str, t: float, x, q0, inputs, outputs):
    if what != "plant" and sc.sensing.velocity != "exact":
        raise ScenarioError("sensing.velocity", f"{sc.sensing.velocity} adds the velocity filters' states; "
                                                f"linearize(what={what!r}) reads exact velocities")
    b = _arm_blocks(sc, t, x, q0)
    A, B, F, G = b["A"], b["B"], b["F"], b["G"]
    n = G.shape[0]
    J = range(1, n + 1)
    sig = lambda name: [f"{name}_{j}" for j in J]  # noqa: E731
    states = [*sig("q"), *sig("q_dot"), *sig("theta"), *sig("theta_dot")]
    I = np.eye(4 * n)
    rows: dict[str, np.ndarray] = {s: I[i] for i, s in enumerate(states)}
    # tau_s,j = K_j (theta_j - q_j) + D_j (theta_dot_j - q_dot_j), K_j and D_j read off the motor's row of A
    # (theta_ddot_j = (u_j - B_m,j theta_dot_j - tau_s,j + d_m,j) / J_m,j: its q and q_dot entries are K_j/J_m,j, D_j/J_m,j)
    for j in range(n):
        Jm_inv = B[3 * n + j, j]
        Kj, Dj = A[3 * n + j, j] / Jm_inv, A[3 * n + j, n + j] / Jm_inv
        r = np.zeros(4 * n)
        r[j], r[n + j], r[2 * n + j], r[3 * n + j] = -Kj, -Dj, Kj, Dj
        rows[f"tau_s_{j + 1}"] = r
        dr = np.zeros(4 * n)
        dr[j], dr[2 * n + j] = -1.0, 1.0
        rows[f"deflection_{j + 1}"] = dr
    units = {}
    for base, unit in (("q", "rad"), ("q_dot", "rad/s"), ("theta", "rad"), ("theta_dot", "rad/s"), ("tau_s", "N·m"),
                       ("deflection", "rad"), ("u", "N·m"), ("d_l", "N·m"), ("d_m", "N·m"), ("e", "rad"), ("q_d", "rad")):
        units.update({s: unit for s in sig(base)})
    point = {"t": float(t), "x": [float(v) for v in b["X"][:4 * n]], "estimates": [float(v) for v in b["X"][4 * n:]],
             "u": [float(v) for v in b["u"]], "saturated": [bool(v) for v in b["saturated"]],
             "central_difference_step": float(b["step"]), "joints": list(b["joints"])}
    T, d = float(b["sample_period"]), int(b["delay"])
    name = f"{sc.name} {what}"
    plant_in = [*sig("u"), *sig("d_l"), *sig("d_m")]
    if what == "controller":
        meas = list(states)
        cin = [*meas, *sig("q_d")]
        ins = _pick("inputs", inputs, cin, cin)
        outs = _pick("outputs", outputs, sig("u"), sig("u"))
        full = np.hstack([F, G])
        D = full[[sig("u").index(o) for o in outs]][:, [cin.index(i) for i in ins]]
        return _state_sys(np.zeros((0, 0)), np.zeros((0, len(ins))), np.zeros((len(outs), 0)), D, T, (), ins, outs, name,
                          units, point)
    if what == "plant":
        ins = _pick("inputs", inputs, plant_in, plant_in)
        outs = _pick("outputs", outputs, [*sig("q"), *sig("theta"), *sig("tau_s")], tuple(rows))
        C = np.array([rows[o] for o in outs])
        if T:
            Ad, Bd = _with_delay_arm(A, B, T, d, n)
            A, B = Ad, Bd
            C = np.hstack([C, np.zeros((len(outs), d * n))])
            delays = [f"u_{j}_delay_{i + 1}" for i in range(d) for j in J]
            states = states + delays
            units.update({s: "N·m" for s in delays})
        Bs = B[:, [plant_in.index(i) for i in ins]]
        return _state_sys(A, Bs, C, np.zeros((len(outs), len(ins))), T, states, ins, outs, name, units, point)
    # the frozen closed loop: u = F X + G q_d
    loop_in = [*sig("q_d"), *sig("d_l"), *sig("d_m")]
    ins = _pick("inputs", inputs, [*sig("q_d"), *sig("d_l")], loop_in)
    out_rows = {**rows, **{f"e_{j}": rows[f"q_{j}"] for j in J}, **{f"u_{j}": F[j - 1] for j in J}}
    outs = _pick("outputs", outputs, [*sig("q"), *sig("e")], tuple(out_rows))
    Bu, Bw = B[:, :n], B[:, n:]
    Dfull = np.zeros((len(outs), 3 * n))
    for i, o in enumerate(outs):  # e_j = q_j - q_d,j; u_j = F_j X + G_j q_d
        if o.startswith("e_"):
            Dfull[i, int(o[2:]) - 1] = -1.0
        elif o.startswith("u_"):
            Dfull[i, :n] = G[int(o[2:]) - 1]
    sel = [loop_in.index(i) for i in ins]
    if not T:
        Acl = A + Bu @ F
        Bcl = np.hstack([Bu @ G, Bw])
        C = np.array([out_rows[o] for o in outs])
        return _state_sys(Acl, Bcl[:, sel], C, Dfull[:, sel], 0, states, ins, outs, name, units, point)
    Ad, Bd = _zoh(A, B, T)
    N = 4 * n + d * n
    Acl = np.zeros((N, N))
    Bcl = np.zeros((N, 3 * n))
    Bcl[:4 * n, n:] = Bd[:, n:]
    if d == 0:
        Acl[:, :] = Ad + Bd[:, :n] @ F
        Bcl[:, :n] = Bd[:, :n] @ G
    else:
        Acl[:4 * n, :4 * n] = Ad
        Acl[:4 * n, N - n:] = Bd[:, :n]
        Acl[4 * n:5 * n, :4 * n] = F
        Bcl[4 * n:5 * n, :n] = G
        for i in range(1, d):
            Acl[4 * n + i * n + np.arange(n), 4 * n + (i - 1) * n + np.arange(n)] = 1.0
    delays = [f"u_{j}_delay_{i + 1}" for i in range(d) for j in J]
    units.update({s: "N·m" for s in delays})
    C = np.array([np.concatenate([out_rows[o], np.zeros(d * n)]) for o in outs])
    return _state_sys(Acl, Bcl[:, sel], C, Dfull[:, sel], T, states + delays, ins, outs, name, units, point)


def _with_delay_arm(A, B, T, d, n):
    Ad, Bd = _zoh(A, B, T)
    return _delay_line(Ad, Bd, d, list(range(n)))


# --------------------------------------------------------------------------------------------
# The entry point
# --------------------------------------------------------------------------------------------

def linearize(scenario: Scenario | str | Mapping[str, Any] | None = None, *, what: str = "plant", t: float = 0.0,
              x: Sequence[float] | None = None, inputs: Sequence[str] | str | None = None,
              outputs: Sequence[str] | str | None = None, overrides: Mapping[str, Any] | None = None,
              q0: Sequence[float] | None = None):
    """A python-control ``StateSpace`` of the scenario's plant, controller or frozen closed loop (module docstring).

    ``t``: the time of the operating point (the reference's value there sets the loop's command, which
    matters only under saturation); ``x``: [q, q_dot, theta, theta_dot] or with [J_hat, b_hat] appended
    (default: the scenario's initial state and estimates); ``inputs``/``outputs``: signal names, a subset
    in any order (the defaults are listed in the module docstring). Raises :class:`ScenarioError` naming
    the argument or scenario key that cannot be linearised. ``q0`` (the n-joint arm only): linearise at rest
    in the configuration q0 [rad per joint], the springs holding the links against gravity.
    """
    sc = _scenario(scenario, overrides)
    if what not in WHAT:
        raise ScenarioError("what", f"must be one of {', '.join(WHAT)} (got {what!r})")
    if not (isinstance(t, (int, float)) and math.isfinite(t) and t >= 0):
        raise ScenarioError("t", f"must be a finite time >= 0 (got {t!r})")
    kind = sc.plant.kind
    if kind == "flexible_joint":
        return _arm(sc, what, float(t), x, q0, inputs, outputs)
    if q0 is not None:
        raise ScenarioError("q0", f"is the n-joint arm's configuration (plant.kind = flexible_joint), not {kind}'s: give x")
    if kind == "flexible_joint_1":
        return _joint(sc, what, float(t), x, inputs, outputs)
    if kind == "flexible_link":
        return _link(sc, what, float(t), x, inputs, outputs)
    raise ScenarioError("plant.kind", f"{kind}: linearize reads flexible_joint_1, flexible_link and flexible_joint")


# --------------------------------------------------------------------------------------------
# Loop gain and margins
# --------------------------------------------------------------------------------------------

def arm_loop_gains(scenario: Scenario | str | Mapping[str, Any] | None = None, *, t: float = 0.0,
                   x: Sequence[float] | None = None, q0: Sequence[float] | None = None,
                   overrides: Mapping[str, Any] | None = None) -> list:
    """The n-joint arm's loop gains, one per joint: L_j broken at u_j with the other joints' loops closed (the
    loop-at-a-time loop gain), L_j = -F_j P_j, with P_j the plant from u_j to its state with u_i = F_i X (i != j) and
    F the frozen controller's du/dX, so that closing every L_j (u_j = -L_j) gives linearize(what="loop"). Discrete at
    T, hold and delay included, when sampled (the break is at the controller's output, before the delay line).
    Operating point as linearize's (``x`` or ``q0``, default the initial state)."""
    sc = _scenario(scenario, overrides)
    if sc.plant.kind != "flexible_joint":
        raise ScenarioError("plant.kind", f"{sc.plant.kind}: arm_loop_gains reads the n-joint arm (flexible_joint)")
    _check_arm_loop(sc)
    K = linearize(sc, what="controller", t=t, x=x, q0=q0)
    n = len(K.output_labels)
    plant_states = list(K.input_labels[:4 * n])
    P = linearize(sc, t=t, x=x, q0=q0, inputs=[f"u_{j + 1}" for j in range(n)], outputs=plant_states)
    F = np.asarray(K.D[:, :4 * n], dtype=float)
    A, B, C = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C))
    ct = _control()
    out = []
    for j in range(n):
        others = [i for i in range(n) if i != j]
        Aj = A + B[:, others] @ F[others] @ C
        L = ct.ss(Aj, B[:, [j]], -F[[j]] @ C, np.zeros((1, 1)), P.dt, states=list(P.state_labels),
                  inputs=[f"u_{j + 1}"], outputs=[f"-u_{j + 1}"], name=f"{sc.name} loop gain at u_{j + 1}")
        L.units = {**{k: P.units[k] for k in P.state_labels}, f"u_{j + 1}": "N·m", f"-u_{j + 1}": "N·m"}
        L.operating_point = P.operating_point
        out.append(L)
    return out


def _check_arm_loop(sc: Scenario) -> None:
    if sc.sensing.velocity != "exact":
        raise ScenarioError("sensing.velocity", f"{sc.sensing.velocity} adds the velocity filters' states; "
                                                "the arm's loop is linearised with exact velocities")


def loop_gain(scenario: Scenario | str | Mapping[str, Any] | None = None, *, t: float = 0.0,
              x: Sequence[float] | None = None, overrides: Mapping[str, Any] | None = None, joint: int | None = None):
    """The loop gain L broken at the plant's input (one-joint plant): L = -C P, with P the plant from u to the
    measurement and C the frozen controller's measurement gain, so that the loop is 1/(1 + L) in
    python-control's negative-feedback convention. Discrete at T (hold and delay included) when sampled.
    A flexible link (continuous control): broken at the drive's input, the law on the measured angle
    (link.measurement) and through the notch when it is on; its closed loop is link.frozen_loop_matrix.
    The n-joint arm: the loop gain of ``joint`` (1 to n, default 1) broken at its u_j, the other joints' loops
    closed (:func:`arm_loop_gains`)."""
    sc = _scenario(scenario, overrides)
    if sc.plant.kind == "flexible_joint":
        Ls = arm_loop_gains(sc, t=t, x=x)
        j = 1 if joint is None else joint
        if not (isinstance(j, int) and not isinstance(j, bool) and 1 <= j <= len(Ls)):
            raise ScenarioError("joint", f"must be a joint number 1 to {len(Ls)} (got {joint!r})")
        return Ls[j - 1]
    if joint is not None:
        raise ScenarioError("joint", f"is the n-joint arm's (plant.kind = flexible_joint), not {sc.plant.kind}'s")
    if sc.plant.kind == "flexible_link":
        if x is not None:
            raise ScenarioError("x", "the flexible link's model is linear: it has no operating point to choose")
        return _link_loop_gain(sc)
    if sc.plant.kind != "flexible_joint_1":
        raise ScenarioError("plant.kind", f"{sc.plant.kind}: loop_gain reads the one-joint loop (flexible_joint_1) "
                                          "and the flexible link")
    _check_joint(sc, "loop")
    P = linearize(sc, what="plant", t=t, x=x, inputs=["u"], outputs=list(_MEASURED))
    x4, J_hat, b_hat = _joint_point(sc, x)
    Km = _controller_rows(sc, J_hat, b_hat)["u"][:4]
    ct = _control()
    L = ct.ss(P.A, P.B, -Km[None, :] @ P.C, np.zeros((1, 1)), P.dt, states=P.state_labels, inputs=["u"],
              outputs=["-u"], name=f"{sc.name} loop gain")
    L.units = {**P.units, "-u": "N·m"}
    L.operating_point = P.operating_point
    return L


def frequency_response(sys, omega: np.ndarray) -> np.ndarray:
    """G(jω) (continuous) or G(e^(jωT)) (discrete) of a SISO StateSpace at the frequencies ω [rad/s], by solving
    (sI - A) v = B at each one (no transfer-function polynomials)."""
    A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
    dt = sys.dt if sys.dt else 0.0
    s = np.exp(1j * omega * dt) if dt else 1j * omega
    n = A.shape[0]
    if n == 0:
        return np.full(len(omega), D[0, 0], dtype=complex)
    M = s[:, None, None] * np.eye(n)[None] - A[None]  # one batched solve over the frequencies
    v = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (len(s), n, B.shape[1])))
    return (C[None] @ v)[:, 0, 0] + D[0, 0]


class Margins(dict):
    """Gain margin (ratio and dB), phase margin [deg], delay margin [s], their crossover frequencies [rad/s],
    the least distance of L from -1 (stability margin) and whether the closed loop is stable. Keys:
    gain_margin, gain_margin_db, phase_crossover, phase_margin, gain_crossover, delay_margin, stability_margin,
    stable, dt. Missing crossovers are inf (margins) or nan (frequencies)."""

    def report(self) -> str:
        def f(v, unit=""):
            return "inf" if v == math.inf else ("-" if not math.isfinite(v) else f"{v:.4g}{unit}")

        gm = ("gain margin inf (no phase crossover)" if self["gain_margin"] == math.inf else
              f"gain margin {f(self['gain_margin_db'], ' dB')} (x{f(self['gain_margin'])}) at {f(self['phase_crossover'])} rad/s")
        return (f"{gm}; "
                f"phase margin {f(self['phase_margin'], ' deg')} at {f(self['gain_crossover'])} rad/s; "
                f"delay margin {f(self['delay_margin'], ' s')}; closed loop {'stable' if self['stable'] else 'UNSTABLE'}")


def _grid(L) -> np.ndarray:
    poles = np.abs(np.linalg.eigvals(L.A)) if L.nstates else np.array([1.0])
    if L.dt:
        wn = math.pi / L.dt
        return np.concatenate([np.logspace(-4, math.log10(wn) - 1e-9, 4000)])
    if L.dt == 0:
        pass
    p = poles[poles > 0]
    lo = (p.min() if len(p) else 1.0) * 1e-4
    hi = (p.max() if len(p) else 1.0) * 1e3
    return np.logspace(math.log10(lo), math.log10(hi), 4000)


def margins(source: Any = None, *, t: float = 0.0, x: Sequence[float] | None = None,
            overrides: Mapping[str, Any] | None = None) -> Margins:
    """The margins of the loop gain (``source``: a scenario, name or file, or a SISO StateSpace L), from its
    frequency response on a log grid of ω, each crossing refined by bisection (Brent): the gain crossovers
    |L| = 1 and the phase crossovers Im L = 0 with Re L < 0. As python-control's ``stability_margins``
    reports them: of several crossovers, the phase margin with the least |PM| and the gain margin with the
    least |log GM|. Delay margin PM/ω_c (the extra delay that takes the phase margin away)."""
    from scipy.optimize import brentq

    ct = _control()
    L = source if isinstance(source, ct.StateSpace) else loop_gain(source, t=t, x=x, overrides=overrides)
    w = _grid(L)
    G = frequency_response(L, w)

    def Lw(v):
        return frequency_response(L, np.array([v]))[0]

    mag = np.abs(G) - 1.0
    wc = [brentq(lambda v: abs(Lw(v)) - 1.0, w[i], w[i + 1], xtol=1e-14, rtol=1e-13)
          for i in np.nonzero(np.diff(np.sign(mag)))[0]]
    im = G.imag
    w180 = []
    for i in np.nonzero(np.diff(np.sign(im)))[0]:
        if G[i].real < 0 or G[i + 1].real < 0:
            v = brentq(lambda v: Lw(v).imag, w[i], w[i + 1], xtol=1e-14, rtol=1e-13)
            if Lw(v).real <= 0:
                w180.append(v)
    # L(0) is real: on the negative real axis it is a phase crossover at w = 0, as python-control counts it (an open
    # loop that gravity makes unstable, the arm's, has one); not when L has a pole at w = 0 (a free rigid body)
    ev = np.linalg.eigvals(L.A) if L.nstates else np.zeros(0)
    dc = np.abs(ev - 1.0) if L.dt else np.abs(ev)
    if not np.any(dc <= 1e-9 * max(1.0, float(np.max(np.abs(ev), initial=0.0)))):
        g0 = Lw(0.0)
        if np.isfinite(g0) and g0.real < 0:
            w180.insert(0, 0.0)
    pm = [float(np.remainder(np.angle(Lw(v), deg=True), 360.0) - 180.0) for v in wc]
    gm = [1.0 / abs(Lw(v)) for v in w180]
    if pm:
        j = int(np.argmin(np.abs(pm)))
        PM, WC = pm[j], wc[j]
    else:
        PM, WC = math.inf, math.nan
    if gm:
        j = int(np.argmin(np.abs(np.log(gm))))
        GM, WPC = gm[j], w180[j]
    else:
        GM, WPC = math.inf, math.nan
    cl = np.linalg.eigvals(L.A - L.B @ L.C) if L.nstates else np.array([])
    stable = bool(np.all(np.abs(cl) < 1.0)) if L.dt else bool(np.all(cl.real < 0))
    delay = PM * math.pi / 180.0 / WC if pm and PM > 0 else (0.0 if pm else math.inf)
    return Margins(gain_margin=GM, gain_margin_db=20 * math.log10(GM) if math.isfinite(GM) else math.inf,
                   phase_crossover=WPC, phase_margin=PM, gain_crossover=WC, delay_margin=delay,
                   stability_margin=float(np.min(np.abs(G + 1.0))), stable=stable, dt=float(L.dt or 0.0))


def loop_margins(scenario: Any = None, *, overrides: Mapping[str, Any] | None = None) -> dict[str, Margins]:
    """The margins of the scenario's loop gain at its initial state and estimates, by name: ``"continuous"`` (the
    loop with continuous control, whatever the scenario's sample period) and, when the control is sampled,
    ``"sampled"`` (the discrete loop at T, hold and delay included: the loop as it runs). Raises
    :class:`ScenarioError` naming the key when the loop cannot be linearised (margins, loop_gain)."""
    import dataclasses

    sc = _scenario(scenario, overrides)
    out: dict[str, Margins] = {}
    cont = (dataclasses.replace(sc, controller=dataclasses.replace(sc.controller, sample_period=0.0, delay_samples=0))
            if sc.sampled else sc)
    if sc.plant.kind == "flexible_joint":  # one loop gain per joint, keys "continuous u_j" and "sampled u_j"
        for name, v in (("continuous", cont), *((("sampled", sc),) if sc.sampled else ())):
            for j, L in enumerate(arm_loop_gains(v), 1):
                out[f"{name} u_{j}"] = margins(L)
        return out
    out["continuous"] = margins(cont)
    if sc.sampled:
        out["sampled"] = margins(sc)
    return out


def margins_or_reason(sc: Scenario) -> tuple[dict, str]:
    """(loop_margins of the scenario, "") or ({}, why not) when its loop cannot be linearised (the analyses' form)."""
    try:
        return loop_margins(sc), ""
    except ScenarioError as e:
        return {}, str(e)


def margin_label(sc: Scenario, name: str) -> str:
    """What a margins entry describes: the continuous loop, or the sampled one with its period and delay (the arm's:
    which joint's loop, "continuous u_j" or "sampled u_j")."""
    if " u_" in name:
        from .arm import joint_names

        variant, signal = name.split(" ", 1)
        joint = joint_names(sc.arm.urdf, sc.arm.locked_joints)[int(signal[2:]) - 1]
        return f"{signal} ({joint}), {margin_label(sc, variant)}"
    if name == "sampled":
        T, d = _sample(sc)
        return f"sampled (T = {T:g} s, {d} sample(s) of delay; as run)"
    return "continuous" + (" (the same gains without sampling)" if sc.sampled else "")


def margins_lines(sc: Scenario, margins: Mapping[str, Any], reason: str) -> list[str]:
    """The text report's lines for the loop margins (the numbers as Margins.report prints them)."""
    where = ("each joint's loop gain broken at its u_j, the other joints' loops closed" if sc.plant.kind == "flexible_joint"
             else "loop gain broken at the plant input")
    lines = [f"loop margins ({where}, at the initial state and estimates; flexarm.linear.margins)"]
    if not margins:
        return lines + [f"  not linearised: {reason}"]
    return lines + [f"  {margin_label(sc, k)}: {m.report()}" for k, m in margins.items()]


def bandwidth(sys, dbdrop: float = -3.0) -> float:
    """The closed loop's bandwidth [rad/s] of a SISO StateSpace (continuous or discrete): the first frequency at
    which |G| falls ``dbdrop`` dB below its DC gain |G(0)| (python-control's ``bandwidth`` convention, -3 dB; pass
    -20 log10(sqrt(2)) for the half-power point), on a log grid refined by Brent's method. inf when |G| stays
    above (up to the Nyquist frequency pi/T when discrete); nan when the DC gain is 0 or infinite."""
    from scipy.optimize import brentq

    dt = sys.dt if sys.dt else 0.0
    g0 = abs(frequency_response(sys, np.array([0.0]))[0])
    if not (math.isfinite(g0) and g0 > 0):
        return math.nan
    level = g0 * 10 ** (dbdrop / 20)
    w = _grid(sys)
    G = np.abs(frequency_response(sys, w)) - level
    below = np.nonzero(G < 0)[0]
    if not len(below):
        return math.inf
    i = int(below[0])
    if i == 0:  # the grid starts far below every pole: only a zero at the origin's neighbourhood gets here
        return float(w[0])
    f = lambda v: abs(frequency_response(sys, np.array([v]))[0]) - level  # noqa: E731
    return float(brentq(f, w[i - 1], w[i], xtol=1e-14, rtol=1e-13))


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------

#: The gains a root locus can sweep (``flexarm analyze --locus KEY``): the one joint's four, and for the n-joint arm
#: controller.k_s, controller.lambda and the per-joint servo gains arm.k_pm, arm.k_dm (every joint's scaled together).
LOCUS_KEYS = ("controller.k_s", "controller.k_pm", "controller.k_dm", "controller.lambda", "arm.k_pm", "arm.k_dm")
ARM_LOCUS_KEYS = ("controller.k_s", "controller.lambda", "arm.k_pm", "arm.k_dm")
JOINT_LOCUS_KEYS = LOCUS_KEYS[:4]


def _omega(P, L) -> np.ndarray:
    if P.dt:
        return np.logspace(-1, math.log10(math.pi / P.dt) - 1e-6, 600)
    return np.logspace(-1, 3.5, 600)


def _phase_deg(G: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.angle(G)))


def linear_figure(scenario: Any = None, *, x: Sequence[float] | None = None, overrides: Mapping[str, Any] | None = None):
    """Bode of u -> q, u -> theta and of the loop gain L with its margins, and the frozen closed loop's poles and
    zeros (q_d -> q) on one map: the s-plane, or the z-plane with the unit circle when sampled (one-joint plant)."""
    from matplotlib.figure import Figure

    sc = _scenario(scenario, overrides)
    P = linearize(sc, x=x, inputs=["u"], outputs=["q", "theta"])
    L = loop_gain(sc, x=x)
    T = linearize(sc, what="loop", x=x, inputs=["q_d"], outputs=["q"])
    m = margins(L)
    w = _omega(P, L)
    fig = Figure(figsize=(11, 7), layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=[1.35, 1])
    ax_m, ax_p, ax_z = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[:, 1])
    curves = [("u -> q [rad/(N·m)]", frequency_response(P["q", "u"], w)),
              ("u -> theta [rad/(N·m)]", frequency_response(P["theta", "u"], w)),
              ("loop gain L (broken at u)", frequency_response(L, w))]
    for label, G in curves:
        ax_m.semilogx(w, 20 * np.log10(np.abs(G)), label=label)
        ax_p.semilogx(w, _phase_deg(G), label=label)
    ax_m.axhline(0.0, color="0.5", lw=0.7)
    ax_p.axhline(-180.0, color="0.5", lw=0.7)
    if math.isfinite(m["gain_crossover"]):
        for ax in (ax_m, ax_p):
            ax.axvline(m["gain_crossover"], color="tab:green", ls="--", lw=0.8,
                       label=f"PM {m['phase_margin']:.3g} deg at {m['gain_crossover']:.4g} rad/s" if ax is ax_p else None)
    if math.isfinite(m["phase_crossover"]):
        for ax in (ax_m, ax_p):
            ax.axvline(m["phase_crossover"], color="tab:red", ls=":", lw=0.8,
                       label=f"GM {m['gain_margin_db']:.3g} dB at {m['phase_crossover']:.4g} rad/s" if ax is ax_m else None)
    ax_m.set_ylabel("magnitude [dB]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency ω [rad/s]" + (f" (up to the Nyquist frequency π/T = {math.pi / P.dt:.4g})" if P.dt else ""))
    gm = "GM inf" if math.isinf(m["gain_margin"]) else f"GM {m['gain_margin_db']:.3g} dB"
    dm = f"delay margin {1e3 * m['delay_margin']:.3g} ms" if math.isfinite(m["delay_margin"]) else "delay margin inf"
    fig.suptitle(f"{sc.name}: linear analysis ({'discrete, T = ' + format(P.dt, 'g') + ' s' if P.dt else 'continuous'}), "
                 f"loop gain PM {m['phase_margin']:.3g} deg, {gm}, {dm}")
    ax_m.set_title("Bode: plant and loop gain")
    poles, zeros = np.linalg.eigvals(T.A), T.zeros()
    zeros = zeros[np.isfinite(zeros) & (np.abs(zeros) < 1e9)]
    if T.dt:
        th = np.linspace(0, 2 * np.pi, 400)
        ax_z.plot(np.cos(th), np.sin(th), color="0.5", lw=0.8, label="unit circle")
        ax_z.set_xlabel("Re z [-]")
        ax_z.set_ylabel("Im z [-]")
        ax_z.set_title("Closed loop q_d -> q, estimates frozen (z)")
    else:
        ax_z.axvline(0.0, color="0.5", lw=0.8)
        ax_z.set_xlabel("Re s [1/s]")
        ax_z.set_ylabel("Im s [rad/s]")
        ax_z.set_title("Closed loop q_d -> q, estimates frozen (s)")
    ax_z.plot(poles.real, poles.imag, "x", color="tab:red", ms=9, mew=2, label=f"poles ({len(poles)})")
    if len(zeros):
        ax_z.plot(zeros.real, zeros.imag, "o", mfc="none", color="tab:blue", ms=9, mew=1.5, label=f"zeros ({len(zeros)})")
    ax_z.axhline(0.0, color="0.5", lw=0.8)
    if T.dt:  # the unit disc and a margin; a zero far outside is counted, not drawn to scale
        ax_z.set_xlim(-1.6, 1.6)
        ax_z.set_ylim(-1.3, 1.3)
        ax_z.set_aspect("equal")
        far = int(np.sum(np.abs(zeros) > 1.5))
        if far:
            ax_z.text(0.02, 0.02, f"{far} zero(s) outside the view: " + ", ".join(f"{v.real:.3g}" if abs(v.imag) < 1e-9 else
                                                                           f"{v:.3g}" for v in zeros[np.abs(zeros) > 1.5]),
                      transform=ax_z.transAxes, fontsize="small")
    for ax in (ax_m, ax_p, ax_z):
        ax.grid(True, alpha=0.4, which="both" if ax is not ax_z else "major")
        ax.legend(loc="best", fontsize="small")
    return fig


def locus_figure(scenario: Any = None, key: str = "controller.k_s", *, factors: Sequence[float] | None = None,
                 x: Sequence[float] | None = None, overrides: Mapping[str, Any] | None = None):
    """Root locus of the frozen closed loop over one gain (``key``, one of LOCUS_KEYS): its poles as the gain runs
    from 0.1 to 10 times the scenario's value (``factors``), the scenario's own marked."""
    from matplotlib.figure import Figure

    if key not in LOCUS_KEYS:
        raise ScenarioError("--locus", f"must be one of {', '.join(LOCUS_KEYS)} (got {key!r})")
    sc = _scenario(scenario, overrides)
    import dataclasses

    f = np.logspace(-1, 1, 61) if factors is None else np.asarray(factors, dtype=float)
    section, name = key.split(".")
    field = "lambda_" if name == "lambda" else name
    if sc.plant.kind == "flexible_joint":
        if key not in ARM_LOCUS_KEYS:
            raise ScenarioError("--locus", f"the n-joint arm's gains are {', '.join(ARM_LOCUS_KEYS)} (got {key!r}; its servo "
                                           "gains are per joint, arm.k_pm and arm.k_dm)")
        k0 = getattr(getattr(sc, section), field)
        k0 = np.asarray(k0, dtype=float) if isinstance(k0, (list, tuple)) else float(k0)

        def variant(fk):  # every joint's gain scaled together; validated like any scenario
            v = k0 * float(fk)
            return sc.with_overrides({key: [float(g) for g in v] if isinstance(v, np.ndarray) else v})

        shown = k0 if isinstance(k0, float) else k0[0]
        what = key if isinstance(k0, float) else f"{key} (joint 1's; every joint's scaled together)"
    elif sc.plant.kind == "flexible_joint_1":
        if key not in JOINT_LOCUS_KEYS:
            raise ScenarioError("--locus", f"the one joint's gains are {', '.join(JOINT_LOCUS_KEYS)} (got {key!r})")
        k0 = shown = float(getattr(getattr(sc, section), field))
        what = key

        def variant(fk):  # the gain replaced in place: a positive multiple of a validated gain stays valid
            return dataclasses.replace(sc, controller=dataclasses.replace(sc.controller, **{field: k0 * float(fk)}))
    else:
        raise ScenarioError("plant.kind", f"{sc.plant.kind}: the root locus reads the one-joint loop (flexible_joint_1) "
                                          "and the n-joint arm (flexible_joint)")
    rows = []
    for fk in f:
        T = linearize(variant(fk), what="loop", x=x)
        rows.append(np.sort_complex(np.linalg.eigvals(T.A)))
    ev = np.array([r[:min(len(r) for r in rows)] for r in rows])
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax = fig.subplots()
    sampled = bool(linearize(sc, what="loop", x=x).dt)
    if sampled:
        th = np.linspace(0, 2 * np.pi, 400)
        ax.plot(np.cos(th), np.sin(th), color="0.5", lw=0.8, label="unit circle")
    else:
        ax.axvline(0.0, color="0.5", lw=0.8)
    sc_ = ax.scatter(ev.real.ravel(), ev.imag.ravel(), c=np.repeat(np.log10(f * shown), ev.shape[1]), s=8, cmap="viridis")
    T0 = np.linalg.eigvals(linearize(sc, what="loop", x=x).A)
    ax.plot(T0.real, T0.imag, "x", color="tab:red", ms=10, mew=2, label=f"{key} = {shown:g} (the scenario)")
    fig.colorbar(sc_, ax=ax, label=f"log10 {what}")
    ax.set_xlabel("Re z [-]" if sampled else "Re s [1/s]")
    ax.set_ylabel("Im z [-]" if sampled else "Im s [rad/s]")
    ax.set_title(f"Root locus of the frozen closed loop over {what} ({f[0] * shown:.3g} to {f[-1] * shown:.3g})")
    ax.grid(True, alpha=0.4)
    ax.legend(loc="best", fontsize="small")
    return fig


# --------------------------------------------------------------------------------------------
# The n-joint arm's figures (flexarm analyze, flexarm report)
# --------------------------------------------------------------------------------------------

def transmission_zeros(sys) -> np.ndarray:
    """The finite transmission zeros of a square StateSpace (SISO: its zeros): the finite generalised eigenvalues
    of the Rosenbrock pencil [[A, B], [C, D]] - z [[I, 0], [0, 0]] (scipy.linalg.eigvals; python-control's
    MIMO zeros need slycot). Continuous or discrete alike (s or z)."""
    from scipy.linalg import eigvals

    A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
    if B.shape[1] != C.shape[0]:
        raise ScenarioError("outputs", f"transmission zeros need as many outputs as inputs (got {C.shape[0]} and {B.shape[1]})")
    n, m = A.shape[0], B.shape[1]
    if n == 0:
        return np.zeros(0, dtype=complex)
    M = np.block([[A, B], [C, D]])
    N = np.zeros_like(M)
    N[:n, :n] = np.eye(n)
    z = eigvals(M, N)
    scale = max(1.0, float(np.max(np.abs(np.linalg.eigvals(A)))))
    return np.sort_complex(z[np.isfinite(z) & (np.abs(z) < 1e8 * scale)])


def _bode_omega(systems) -> np.ndarray:
    """A frequency grid for Bode plots of these systems: 0.1 rad/s to 3 times their fastest pole (at least 10^3.5),
    or up to the Nyquist frequency pi/T when discrete."""
    dt = next((s.dt for s in systems if s.dt), 0)
    if dt:
        return np.logspace(-1, math.log10(math.pi / dt) - 1e-6, 800)
    fast = max([float(np.max(np.abs(np.linalg.eigvals(s.A)))) for s in systems if s.nstates] or [1.0])
    return np.logspace(-1, max(3.5, math.log10(3 * fast)), 800)


def _ratio_unit(sys, out: str, inp: str) -> str:
    u = getattr(sys, "units", {})
    return f"{u.get(out, '?')}/({u.get(inp, '?')})" if "·" in u.get(inp, "") else f"{u.get(out, '?')}/{u.get(inp, '?')}"


def arm_linear_figure(scenario: Any = None, *, x: Sequence[float] | None = None, q0: Sequence[float] | None = None,
                      overrides: Mapping[str, Any] | None = None):
    """The n-joint arm's linear analysis on one figure: Bode of each joint's plant u_j -> q_j (the other joints
    open) and of its loop gain L_j (broken at u_j, the other loops closed) with the gain crossovers and phase
    margins, and the frozen closed loop's poles and transmission zeros q_d -> q (the s-plane, or the z-plane with
    the unit circle when sampled). Signal names and units are the StateSpace's."""
    from matplotlib.figure import Figure

    sc = _scenario(scenario, overrides)
    P = linearize(sc, x=x, q0=q0)
    n = len(P.input_labels) // 3
    ins, outs = P.input_labels[:n], P.output_labels[:n]
    Ls = arm_loop_gains(sc, x=x, q0=q0)
    T = linearize(sc, what="loop", x=x, q0=q0, inputs=[f"q_d_{j + 1}" for j in range(n)], outputs=outs)
    ms = [margins(L) for L in Ls]
    w = _bode_omega([P, *Ls])
    fig = Figure(figsize=(12, 7.5), layout="constrained")
    gs = fig.add_gridspec(2, 2, width_ratios=[1.35, 1])
    ax_m, ax_p, ax_z = fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[:, 1])
    colours = [f"C{j % 10}" for j in range(n)]
    for j in range(n):
        Gp = frequency_response(P[outs[j], ins[j]], w)
        GL = frequency_response(Ls[j], w)
        lp = f"{ins[j]} -> {outs[j]} [{_ratio_unit(P, outs[j], ins[j])}]"
        ll = f"L at {ins[j]} [1]"
        ax_m.semilogx(w, 20 * np.log10(np.abs(Gp)), ls="--", lw=0.9, color=colours[j], label=lp)
        ax_m.semilogx(w, 20 * np.log10(np.abs(GL)), lw=1.2, color=colours[j], label=ll)
        ax_p.semilogx(w, _phase_deg(Gp), ls="--", lw=0.9, color=colours[j])
        ax_p.semilogx(w, _phase_deg(GL), lw=1.2, color=colours[j])
        m = ms[j]
        if math.isfinite(m["gain_crossover"]):
            ax_m.plot([m["gain_crossover"]], [0.0], "o", color=colours[j], ms=5)
            ax_p.plot([m["gain_crossover"]], [m["phase_margin"] - 180.0], "o", color=colours[j], ms=5,
                      label=f"{ins[j]}: PM {m['phase_margin']:.3g} deg at {m['gain_crossover']:.4g} rad/s")
    ax_m.axhline(0.0, color="0.5", lw=0.7)
    ax_p.axhline(-180.0, color="0.5", lw=0.7)
    ax_m.set_ylabel("magnitude [dB]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency ω [rad/s]" + (f" (up to the Nyquist frequency π/T = {math.pi / P.dt:.4g})" if P.dt else ""))
    ax_m.set_title("Bode: plant u_j -> q_j (dashed) and loop gain L_j at u_j (solid)")
    pm = min((m["phase_margin"] for m in ms), key=abs)
    kind = f"discrete, T = {P.dt:g} s" if P.dt else "continuous"
    fig.suptitle(f"{sc.name}: linear analysis of the arm ({kind}; {n} joints, estimates frozen), "
                 f"least phase margin {pm:.3g} deg")
    poles, zeros = np.linalg.eigvals(T.A), transmission_zeros(T)
    if T.dt:
        th = np.linspace(0, 2 * np.pi, 400)
        ax_z.plot(np.cos(th), np.sin(th), color="0.5", lw=0.8, label="unit circle")
        ax_z.set_xlabel("Re z [-]")
        ax_z.set_ylabel("Im z [-]")
    else:
        ax_z.axvline(0.0, color="0.5", lw=0.8)
        ax_z.set_xlabel("Re s [1/s]")
        ax_z.set_ylabel("Im s [rad/s]")
    ax_z.set_title(f"Closed loop q_d -> q ({n} x {n}), estimates frozen ({'z' if T.dt else 's'})")
    ax_z.plot(poles.real, poles.imag, "x", color="tab:red", ms=9, mew=2, label=f"poles ({len(poles)})")
    if len(zeros):
        ax_z.plot(zeros.real, zeros.imag, "o", mfc="none", color="tab:blue", ms=9, mew=1.5,
                  label=f"transmission zeros ({len(zeros)})")
    ax_z.axhline(0.0, color="0.5", lw=0.8)
    if T.dt:  # the unit disc and a margin
        ax_z.set_xlim(-1.6, 1.6)
        ax_z.set_ylim(-1.3, 1.3)
        ax_z.set_aspect("equal")
        inside = (np.abs(zeros.real) <= 1.6) & (np.abs(zeros.imag) <= 1.3)
    else:  # the poles' extent: a zero far to the left is counted, not drawn to scale
        span = max(float(np.max(np.abs(poles))), 1e-12)
        x0, x1 = min(float(poles.real.min()), 0.0) - 0.1 * span, max(float(poles.real.max()), 0.0) + 0.1 * span
        tall = max(0.3 * span, 1.15 * float(np.abs(poles.imag).max()))
        ax_z.set_xlim(x0, x1)
        ax_z.set_ylim(-tall, tall)
        inside = (zeros.real >= x0) & (zeros.real <= x1) & (np.abs(zeros.imag) <= tall)
    if np.any(~inside):
        ax_z.text(0.02, 0.02, f"{int(np.sum(~inside))} zero(s) outside the view: " + ", ".join(
            f"{v.real:.4g}" if abs(v.imag) < 1e-9 * max(1.0, abs(v)) else f"{v:.3g}" for v in zeros[~inside]),
            transform=ax_z.transAxes, fontsize="small")
    for ax in (ax_m, ax_p, ax_z):
        ax.grid(True, alpha=0.4, which="both" if ax is not ax_z else "major")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize="x-small", ncol=2 if ax is ax_m and n > 3 else 1)
    return fig


def mimo_figure(sys, *, title: str | None = None):
    """A MIMO view of a StateSpace: one magnitude plot [dB] per input (columns) and output (rows), each labelled
    with the signals' names and the units of the ratio from ``sys.units``; the diagonal in red. The axes share their
    scales; the layout is fixed (a constraint solver over 49 axes of a 7-joint arm takes a minute)."""
    from matplotlib.figure import Figure

    ins, outs = list(sys.input_labels), list(sys.output_labels)
    w = _bode_omega([sys])[::4]
    ni, no = len(ins), len(outs)
    size = max(1.9, min(3.2, 18.0 / max(ni, no)))
    fig = Figure(figsize=(1.2 + size * ni, 1.0 + 0.8 * size * no))
    fig.subplots_adjust(left=0.9 / (1.2 + size * ni), right=0.98, bottom=0.6 / (1.0 + 0.8 * size * no),
                        top=1 - 0.6 / (1.0 + 0.8 * size * no), wspace=0.12, hspace=0.45)
    axes = np.atleast_2d(fig.subplots(no, ni, sharex=True, sharey=True, squeeze=False))
    small = "x-small" if max(ni, no) <= 4 else 6
    A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
    z = np.exp(1j * w * sys.dt) if sys.dt else 1j * w  # every pair at once: C (zI - A)^-1 B + D, one batched solve
    Gall = (C[None] @ np.linalg.solve(z[:, None, None] * np.eye(len(A))[None] - A[None],
                                      np.broadcast_to(B.astype(complex), (len(z), *B.shape))) + D[None]
            if len(A) else np.broadcast_to(D.astype(complex), (len(z), *D.shape)))
    for i, o in enumerate(outs):
        for j, u in enumerate(ins):
            ax = axes[i, j]
            G = Gall[:, i, j]
            with np.errstate(divide="ignore"):
                ax.semilogx(w, 20 * np.log10(np.abs(G)), lw=1.0, color="tab:red" if i == j else "tab:blue")
            ax.set_title(f"{u} -> {o} [{_ratio_unit(sys, o, u)}]", fontsize=small, pad=2)
            ax.grid(True, alpha=0.4, which="major")
            ax.tick_params(labelsize=small)
            ax.set_ylabel("magnitude [dB]" if j == 0 else "[dB]", fontsize=small, labelpad=1)
            if i == no - 1:
                ax.set_xlabel("ω [rad/s]", fontsize=small, labelpad=1)
    from matplotlib.ticker import LogLocator, MaxNLocator, NullLocator

    # few ticks, no minor ones: the shared axes' tick objects are most of the drawing time of a 7 x 7 grid
    axes[0, 0].xaxis.set_major_locator(LogLocator(numticks=4))
    axes[0, 0].xaxis.set_minor_locator(NullLocator())
    axes[0, 0].yaxis.set_major_locator(MaxNLocator(4))
    fig.suptitle(title or f"{sys.name}: |G(jω)| of every input-output pair" + (f" (discrete, T = {sys.dt:g} s)" if sys.dt else ""))
    return fig

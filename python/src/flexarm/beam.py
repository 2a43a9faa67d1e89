"""The flexible link's modal model (plant.kind = "flexible_link"; docs/flexible_link.md): the model the
core builds, the frequency equation, the linear loop's matrices, the transfer-function zeros and the
mode-shape figure. The link's analyses are in flexarm.link, which re-exports these names.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core
from .scenario import Scenario

__all__ = ["LinkModel", "link_model", "cantilever_frequency_function", "plant_matrix", "closed_loop_matrix",
           "input_output", "frozen_loop_matrix", "link_feedback", "link_zeros", "transmission_zeros", "zero_dynamics",
           "mode_shape_figure"]


@dataclass(frozen=True)
class LinkModel:
    """The modal model the core builds for a scenario (cpp/include/flexarm/plant/beam_modes.hpp)."""

    M_qq: float  #: rigid-body inertia about the hub [kg·m²]
    M_qe: np.ndarray  #: hub-mode coupling (r)
    beta_clamped: np.ndarray  #: roots beta_n L of the clamped (hub held) problem (r)
    omega_clamped: np.ndarray  #: its frequencies [rad/s] (r)
    omega_model_hub: np.ndarray  #: the r-mode model's non-zero frequencies on its hub [rad/s] (r)
    modes_model_hub: np.ndarray  #: their mode vectors over [q, eta_1..eta_r] ((r + 1) x r)
    beta_hub: np.ndarray  #: exact roots of the hub frequency equation
    omega_hub: np.ndarray  #: exact frequencies on the hub [rad/s]
    phi_tip: np.ndarray
    phi_root_curvature: np.ndarray
    frequency_scale: float  #: sqrt(EI / (rho A L^4)) [1/s]
    xi: np.ndarray  #: x / L of the sampled shapes
    shapes: np.ndarray  #: phi_i(x) at xi [1/sqrt(kg)] (r x len(xi))
    length: float
    omega_drive: np.ndarray = field(default_factory=lambda: np.zeros(0))  #: the drive train's non-zero frequencies
    #: [rad/s]: with plant.drive = elastic those of motor, joint and link with the motor free (r + 1); else omega_model_hub
    elastic: bool = False  #: plant.drive = elastic (the link behind an elastic joint)
    K: float = 0.0  #: joint stiffness (elastic drive) [N·m/rad]
    D: float = 0.0  #: joint damping (elastic drive) [N·m·s/rad]
    J_m: float = 0.0  #: motor inertia (elastic drive) [kg·m²]
    b_m: float = 0.0  #: motor damping (elastic drive) [N·m·s/rad]

    @property
    def r(self) -> int:
        return len(self.omega_clamped)

    @property
    def first_frequency(self) -> float:
        """The lowest non-zero frequency of the simulated drive train [rad/s] (the first mode on the hub, or with an
        elastic drive of motor, joint and link)."""
        return float(self.omega_drive[0])

    @property
    def highest_frequency(self) -> float:
        return float(self.omega_drive[-1])

    def hub_shapes(self) -> np.ndarray:
        """w(x) = x q + sum phi_i(x) eta_i of each model mode on the hub, scaled to max |w| = 1 (r x len(xi))."""
        v = self.modes_model_hub
        w = np.outer(v[0], self.xi * self.length) + v[1:].T @ self.shapes
        return w / (np.abs(w).max(axis=1, keepdims=True) * np.where(w[:, -1:] < 0, -1.0, 1.0))


def link_model(scenario: Scenario, exact_modes: int | None = None, points: int = 201) -> LinkModel:
    """The scenario's modal model, with ``exact_modes`` exact hub roots (default: plant.modes + 2)."""
    r = int(scenario.plant.modes)
    xi = np.linspace(0.0, 1.0, points)
    d = _core.link_model(scenario.to_dict(), int(exact_modes or r + 2), xi.tolist())
    return LinkModel(M_qq=float(d["M_qq"]), M_qe=np.asarray(d["M_qe"]), beta_clamped=np.asarray(d["beta_clamped"]),
                     omega_clamped=np.asarray(d["omega_clamped"]), omega_model_hub=np.asarray(d["omega_model_hub"]),
                     modes_model_hub=np.asarray(d["modes_model_hub"]).reshape(r + 1, r),
                     beta_hub=np.asarray(d["beta_hub"]), omega_hub=np.asarray(d["omega_hub"]),
                     phi_tip=np.asarray(d["phi_tip"]), phi_root_curvature=np.asarray(d["phi_root_curvature"]),
                     frequency_scale=float(d["frequency_scale"]), xi=xi,
                     shapes=np.asarray(d["shapes"]).reshape(r, points), length=float(scenario.plant.beam_length),
                     omega_drive=np.asarray(d["omega_drive"]), elastic=scenario.plant.drive == "elastic",
                     K=float(scenario.plant.stiffness), D=float(scenario.plant.joint_damping),
                     J_m=float(scenario.plant.motor_inertia), b_m=float(scenario.plant.motor_damping))


def cantilever_frequency_function(beta: float | np.ndarray, mu: float = 0.0, j: float = 0.0) -> np.ndarray:
    """The clamped-free frequency equation with a tip mass mu = m_t/(rho A L) and tip inertia
    j = J_t/(rho A L^3), in its closed scalar form, divided by cosh(beta) (bounded):
    1 + cos b cosh b + mu b (cos b sinh b - sin b cosh b) - j b^3 (cos b sinh b + sin b cosh b)
    + mu j b^4 (1 - cos b cosh b) = 0."""
    b = np.asarray(beta, dtype=float)
    c, s = np.cos(b), np.sin(b)
    th = np.tanh(b)
    sech = 1.0 / np.cosh(b)
    return (sech + c + mu * b * (c * th - s) - j * b**3 * (c * th + s) + mu * j * b**4 * (sech - c))


# --------------------------------------------------------------------------------------------
# The linear loop
# --------------------------------------------------------------------------------------------

def _mass_stiffness_damping(m: LinkModel, scenario: Scenario) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, K, D) over [q, eta_1..eta_r], then theta with an elastic drive (the joint spring between q and theta)."""
    r = m.r
    M = np.eye(r + 1)
    M[0, 0] = m.M_qq
    M[0, 1:] = M[1:, 0] = m.M_qe
    K = np.diag(np.concatenate([[0.0], m.omega_clamped**2]))
    D = np.diag(np.concatenate([[scenario.plant.hub_damping], 2 * scenario.plant.modal_damping * m.omega_clamped]))
    if not m.elastic:
        return M, K, D
    n = r + 2
    grow = [np.pad(X, ((0, 1), (0, 1))) for X in (M, K, D)]
    M, K, D = grow
    M[n - 1, n - 1] = m.J_m
    spring = np.zeros((n, n))
    spring[0, 0] = spring[n - 1, n - 1] = 1.0
    spring[0, n - 1] = spring[n - 1, 0] = -1.0
    K = K + m.K * spring
    D = D + m.D * spring
    D[n - 1, n - 1] += m.b_m
    return M, K, D


def _dofs(m: LinkModel) -> int:
    return m.r + 1 + (1 if m.elastic else 0)


def plant_matrix(m: LinkModel, scenario: Scenario, k_q: float = 0.0, k_v: float = 0.0) -> np.ndarray:
    """x' = A x of the link with a hub torque u = -k_q q - k_v q' (x = [q, eta, q', eta'], 2 (r + 1); with an
    elastic drive x = [q, eta, theta, q', eta', theta'] and k_q, k_v act on the hub too)."""
    M, K, D = _mass_stiffness_damping(m, scenario)
    n = _dofs(m)
    K, D = K.copy(), D.copy()
    K[0, 0] += k_q
    D[0, 0] += k_v
    Mi = np.linalg.inv(M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ D]])


def closed_loop_matrix(m: LinkModel, scenario: Scenario, J_hat: float, b_hat: float) -> np.ndarray:
    """The continuous loop of a rigid drive with the estimates frozen: u = J_hat q_r'' + b_hat q_r' - k_s s gives
    du/dq = -lambda (b_hat + k_s) and du/dq' = -(lambda J_hat + k_s)."""
    if m.elastic:
        raise ValueError("closed_loop_matrix is for plant.drive = rigid; use frozen_loop_matrix")
    c = scenario.controller
    return plant_matrix(m, scenario, c.lambda_ * (b_hat + c.k_s), c.lambda_ * J_hat + c.k_s)


def input_output(m: LinkModel, scenario: Scenario, measurement: str = "hub") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of the open link, x' = A x + B u, y = C x with u the drive's torque (on the hub, or with an elastic
    drive on the motor) and y the angle the controller measures: the hub angle q ("hub") or the tip's angle seen
    from the hub, q + w(L)/L ("tip")."""
    M, K, D = _mass_stiffness_damping(m, scenario)
    n = _dofs(m)
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ D]])
    B = np.concatenate([np.zeros(n), Mi[:, n - 1 if m.elastic else 0]])
    c = np.zeros(n)
    c[0] = 1.0
    if measurement == "tip":
        c[1:m.r + 1] = m.phi_tip / m.length
    elif measurement != "hub":
        raise ValueError(f"measurement must be hub or tip (got {measurement!r})")
    return A, B, np.concatenate([c, np.zeros(n)])


def frozen_loop_matrix(m: LinkModel, scenario: Scenario, J_hat: float, b_hat: float, measurement: str = "hub",
                       notch: tuple[float, float, float] | None = None) -> np.ndarray:
    """The continuous loop with the estimates frozen and the reference at rest, on the measured angle y:
    u = -k_q y - k_v y' (k_q = lambda (b_hat + k_s), k_v = lambda J_hat + k_s), through a notch
    (w, zeta_z, zeta_p) on the command when given (states z after x: z1' = z2, z2' = v - w^2 z1 - 2 zeta_p w z2,
    u = v + 2 (zeta_z - zeta_p) w z2). With measurement = "hub" and no notch it is closed_loop_matrix.
    With an elastic drive the command is the motor servo's, on the measured y and the motor's theta (the
    controller's K, J_m, b_m): tau_d = -k_q y - k_v y', u = (K - k_pm)(theta - y) + (k_pm / K) tau_d
    - k_dm (theta' + lambda y) [- J_m lambda y' - b_m lambda y with servo_feedforward]. With a rigid drive and
    link.strain_gain = k_eps the hub torque adds k_eps EI w''(0) (direct strain feedback)."""
    A, B, _ = input_output(m, scenario, measurement)
    F = link_feedback(m, scenario, J_hat, b_hat, measurement)
    if notch is None:
        return A - np.outer(B, F)
    w, zz, zp = notch
    g = 2 * (zz - zp) * w
    N = A.shape[0]
    out = np.zeros((N + 2, N + 2))
    out[:N, :N] = A - np.outer(B, F)
    out[:N, N + 1] = B * g
    out[N, N + 1] = 1.0
    out[N + 1, :N] = -F
    out[N + 1, N] = -w * w
    out[N + 1, N + 1] = -2 * zp * w
    return out


def link_feedback(m: LinkModel, scenario: Scenario, J_hat: float, b_hat: float, measurement: str = "hub") -> np.ndarray:
    """The frozen law at rest as a row F over the link's state, u = -F x (before the notch): frozen_loop_matrix's
    command."""
    c = scenario.controller
    _, _, C = input_output(m, scenario, measurement)
    n = _dofs(m)
    Cd = np.concatenate([np.zeros(n), C[:n]])  # y'
    F = c.lambda_ * (b_hat + c.k_s) * C + (c.lambda_ * J_hat + c.k_s) * Cd  # tau_d = -F x
    if m.elastic:
        def own(v, plant):  # the controller's nominal value, or "plant": the plant's
            return plant if v is None or v == "plant" else float(v)

        K, J_m, b_m = own(c.stiffness, m.K), own(c.motor_inertia, m.J_m), own(c.motor_damping, m.b_m)
        th, thd = np.zeros(2 * n), np.zeros(2 * n)
        th[n - 1], thd[2 * n - 1] = 1.0, 1.0
        G = (K - c.k_pm) * (th - C) - (c.k_pm / K) * F - c.k_dm * (thd + c.lambda_ * C)  # u = G x
        if c.inner_loop == "servo_feedforward":
            G = G - J_m * c.lambda_ * Cd - b_m * c.lambda_ * C
        F = -G
    elif scenario.link.strain_gain != 0.0:  # direct strain feedback: u += k_eps EI w''(0) = k_eps EI sum phi_i''(0) eta_i
        F = F.copy()
        F[1:m.r + 1] -= scenario.link.strain_gain * scenario.plant.beam_EI * m.phi_root_curvature
    return F


def _show_zero(z: complex) -> str:
    if abs(z.imag) <= 1e-9 * max(1.0, abs(z)):
        return f"{z.real:.5g}"
    return f"{z.real:.4g} {'+' if z.imag > 0 else '-'} {abs(z.imag):.5g}i"


def link_zeros(m: LinkModel, scenario: Scenario) -> dict[str, Any]:
    """The zeros of hub torque -> hub angle and -> tip position (transmission_zeros), those with Re s > 0
    counted as non-minimum-phase, and whether the hub angle's zeros interlace with the poles on the
    imaginary axis (0 < |z_1| < omega_1 < |z_2| < omega_2 < ...: the collocated pattern). With an elastic
    drive the input is the motor's torque, the poles those of the drive train, and the hub is not collocated
    with it (the joint spring lies between): hub_interlaced is None."""
    hub, tip = transmission_zeros(m, scenario, "hub"), transmission_zeros(m, scenario, "tip")
    poles = np.sort(m.omega_drive)
    hz = np.sort(np.abs(hub[hub.imag > 0]))
    inter = None if m.elastic else bool(len(hz) == len(poles) and all(hz[i] < poles[i] for i in range(len(poles)))
                                        and all(poles[i] < hz[i + 1] for i in range(len(poles) - 1)))
    tol = 1e-9
    return {"input": "motor torque" if m.elastic else "hub torque", "poles": [float(w) for w in poles],
            "hub": [complex(x) for x in hub], "hub_nmp": int(np.sum(hub.real > tol * np.abs(hub))),
            "hub_interlaced": inter,
            "tip": [complex(x) for x in tip], "tip_nmp": int(np.sum(tip.real > tol * np.abs(tip)))}


def transmission_zeros(m: LinkModel, scenario: Scenario, output: str = "tip") -> np.ndarray:
    """Zeros of the transfer function hub torque -> hub angle ("hub") or -> tip position L q + w(L) ("tip")
    of the linearised modal model: the finite generalised eigenvalues of the Rosenbrock pencil
    [[A, B], [C, 0]] - s [[I, 0], [0, 0]] (2r of them, sorted by |s|, then by the real part)."""
    from scipy.linalg import eigvals

    A, B, C = input_output(m, scenario, output)
    n = A.shape[0]
    P = np.block([[A, B[:, None]], [C[None, :], np.zeros((1, 1))]])
    Q = np.zeros((n + 1, n + 1))
    Q[:n, :n] = np.eye(n)
    z = eigvals(P, Q)
    z = z[np.isfinite(z) & (np.abs(z) < 1e12)]
    return np.array(sorted(z, key=lambda x: (round(abs(x), 6), x.real, x.imag)))


def zero_dynamics(m: LinkModel, scenario: Scenario, output: str = "tip") -> np.ndarray:
    """The same zeros computed another way: the motions the output y = c^T [q; eta] = 0 allows. With
    q = -a^T eta (a = 0 for the hub, phi_i(L) / L for the tip) the modal equations, which the torque does
    not enter, become (I - M_qe a^T) eta'' + D eta' + K eta = 0: their eigenvalues (companion form)."""
    r = m.r
    a = np.zeros(r) if output == "hub" else m.phi_tip / m.length
    Mz = np.eye(r) - np.outer(m.M_qe, a)
    K = np.diag(m.omega_clamped**2)
    D = np.diag(2 * scenario.plant.modal_damping * m.omega_clamped)
    Mi = np.linalg.inv(Mz)
    comp = np.block([[np.zeros((r, r)), np.eye(r)], [-Mi @ K, -Mi @ D]])
    z = np.linalg.eigvals(comp)
    return np.array(sorted(z, key=lambda x: (round(abs(x), 6), x.real, x.imag)))


# --------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------

def mode_shape_figure(m: LinkModel):
    """The clamped basis phi_i(x) and the model's modes on the hub w(x) = x q + sum phi_i eta_i."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 6.5), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    x = m.xi * m.length
    for i in range(m.r):
        phi = m.shapes[i] / np.abs(m.shapes[i]).max()
        ax1.plot(x, phi, label=f"phi_{i + 1}: {m.omega_clamped[i] / (2 * math.pi):.4g} Hz")
    ax1.set_title("Clamped basis (hub held), scaled to max |phi| = 1")
    ax1.set_ylabel(r"mode shape $\phi_i(x)$ / max [1]")
    w = m.hub_shapes()
    for i in range(m.r):
        ax2.plot(x, w[i], label=f"mode {i + 1}: {m.omega_model_hub[i] / (2 * math.pi):.4g} Hz")
    ax2.set_title("Modes of the link on its hub (the r-mode model), scaled to max |w| = 1")
    ax2.set_ylabel("w(x) / max [1]")
    ax2.set_xlabel("x [m] (hub axis at 0)")
    for ax in (ax1, ax2):
        ax.axhline(0, color="0.5", lw=0.6)
        ax.grid(True, alpha=0.4)
        ax.legend(loc="best", fontsize="small")
    return fig

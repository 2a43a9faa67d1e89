"""The two-link planar arm's loop linearised at its start, from the hand-derived equations of
two_link_reference.py (no Pinocchio, no flexarm): the least-damped mode with the estimates frozen,
with continuous control and with the controller sampled every T under a zero-order hold.

It explains why spec/scenarios/core/two_link_planar.toml diverges when the controller is sampled
at 1 ms (docs/arm.md "Sampled control of the two-link arm"): the loop has a lightly damped mode
near 104 rad/s, the hold lowers its damping, and adaptation raises Izz_hat_2 until it goes unstable.

    python3 spec/tools/two_link_modes.py spec/scenarios/core/two_link_planar.toml
"""

from __future__ import annotations

import cmath
import sys

import numpy as np
from scipy.linalg import expm

sys.path.insert(0, __import__("os").path.dirname(__file__))
import two_link_reference as ref  # noqa: E402

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib


def _control(loop: ref.Loop, x, a):
    """u(x) of the two-loop law at t = 0 with the estimates a (9, the reference's order)."""
    X = list(x) + list(a)
    q, v, th, thd = X[0:2], X[2:4], X[4:6], X[6:8]
    qd, qd_dot, qd_ddot = loop.reference(0.0)
    e = [q[j] - qd[j] for j in range(2)]
    vr = [qd_dot[j] - loop.lam * e[j] for j in range(2)]
    ar = [qd_ddot[j] - loop.lam * (v[j] - qd_dot[j]) for j in range(2)]
    s = [v[j] - vr[j] for j in range(2)]
    Y = ref.regressor(q, v, vr, ar, loop.g0)
    u = []
    for j in range(2):
        tau_d = sum(Y[j][i] * a[i] for i in range(9)) - loop.ks * s[j]
        theta_d = q[j] + tau_d / loop.K[j]
        u.append(loop.K[j] * (th[j] - q[j]) - loop.kpm[j] * (th[j] - theta_d) - loop.kdm[j] * (thd[j] - vr[j]))
    return np.array(u)


def _plant(loop: ref.Loop, x, u):
    q, v, th, thd = x[0:2], x[2:4], x[4:6], x[6:8]
    tau_s = [loop.K[j] * (th[j] - q[j]) + loop.D[j] * (thd[j] - v[j]) for j in range(2)]
    M, C, g = ref.mass_coriolis_gravity(ref.TRUE_PI, q, v, loop.g0)
    rhs = [tau_s[j] - loop.Bl[j] * v[j] - C[j][0] * v[0] - C[j][1] * v[1] - g[j] for j in range(2)]
    qdd = ref.solve2(M, rhs)
    thdd = [(u[j] - loop.Bm[j] * thd[j] - tau_s[j]) / loop.Jm[j] for j in range(2)]
    return np.array(list(v) + qdd + list(thd) + thdd)


def _jacobian(f, x, steps):
    cols = []
    for i in range(len(x)):
        up, dn = np.array(x, float), np.array(x, float)
        up[i] += steps[i]
        dn[i] -= steps[i]
        cols.append((f(up) - f(dn)) / (2 * steps[i]))
    return np.column_stack(cols)


def least_damped_mode(scenario: dict, sample_period: float = 0.0, estimates=None) -> tuple[float, float]:
    """(natural frequency [rad/s], damping ratio) of the least-damped mode of the loop linearised at
    the scenario's initial state, the estimates frozen (default: their initial values a_hat(0))."""
    loop = ref.Loop(scenario)
    x0 = np.array(loop.x0[:8])
    a = np.array(loop.x0[8:] if estimates is None else estimates, float)
    u0 = _control(loop, x0, a)
    hx = 1e-6 * np.maximum(1.0, np.abs(x0))
    A = _jacobian(lambda x: _plant(loop, x, u0), x0, hx)
    F = _jacobian(lambda x: _control(loop, x, a), x0, hx)
    B = _jacobian(lambda u: _plant(loop, x0, u), u0, 1e-6 * np.maximum(1.0, np.abs(u0)))
    T = sample_period
    if T <= 0:
        s = np.linalg.eigvals(A + B @ F)
    else:
        E = expm(np.block([[A, B], [np.zeros((2, 10))]]) * T)
        z = np.linalg.eigvals(E[:8, :8] + E[:8, 8:] @ F)
        s = np.array([cmath.log(zi) / T for zi in z])
    worst = (0.0, 1.0)
    for si in s:
        w = abs(si)
        if w > 1e-9 and -si.real / w < worst[1]:
            worst = (w, -si.real / w)
    return worst


def critical_izz2_ratio(scenario: dict, sample_period: float = 0.0) -> float:
    """The ratio Izz_hat_2 / Izz_2 (the other estimates at a_hat(0)) above which the frozen loop is
    unstable (bisection to 1e-6)."""
    loop = ref.Loop(scenario)
    a0 = np.array(loop.x0[8:], float)
    true_izz2 = ref.TRUE_PI[6]

    def zeta(ratio):
        a = a0.copy()
        a[6] = ratio * true_izz2
        return least_damped_mode(scenario, sample_period, a)[1]

    lo, hi = a0[6] / true_izz2, 20.0
    if zeta(lo) <= 0:
        return lo
    while hi - lo > 1e-6:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if zeta(mid) > 0 else (lo, mid)
    return lo


def main(argv):
    with open(argv[1], "rb") as f:
        sc = tomllib.load(f)
    print(f"{'T [s]':>8} {'omega [rad/s]':>14} {'zeta':>8} {'unstable above Izz_hat_2/Izz_2':>32}")
    for T in (0.0, 2e-4, 4e-4, 6e-4, 8e-4, 1e-3):
        w, z = least_damped_mode(sc, T)
        print(f"{T:8g} {w:14.2f} {z:8.4f} {critical_izz2_ratio(sc, T):32.3f}")


if __name__ == "__main__":
    main(sys.argv)

"""The benchmark's closed-loop ODE as a right-hand side for scipy.integrate.solve_ivp.

Written apart from reference_impl.py (vectorised reference, projection inside the derivative, no
clamp) so that scipy's answer is an independent check of the golden vectors, and a fair baseline
for `make bench`.
"""

import numpy as np


def rhs_factory(sc):
    pl, c, ad = sc["plant"], sc["controller"], sc["adaptation"]
    a = np.array(sc["reference"]["amplitudes"], float)
    w = np.array(sc["reference"]["frequencies"], float)
    ph = np.array(sc["reference"]["phases"] or [0.0] * len(a), float)
    off = sc["reference"]["offset"]
    K, Jl, bl, Jm, bm = pl["stiffness"], pl["link_inertia"], pl["link_damping"], pl["motor_inertia"], pl["motor_damping"]
    (Jlo, Jhi), (blo, bhi) = ad["J_bounds"], ad["b_bounds"]

    def ref(t):
        arg = w * t + ph
        return off + a @ np.sin(arg), (a * w) @ np.cos(arg), -(a * w * w) @ np.sin(arg)

    def rhs(t, x):
        q, qd, th, thd, Jh, bh = x
        r0, r1, r2 = ref(t)
        e, ed = q - r0, qd - r1
        vr = r1 - c["lambda"] * e
        ar = r2 - c["lambda"] * ed
        s = qd - vr
        tau = K * (th - q)
        tau_d = Jh * ar + bh * vr - c["k_s"] * s
        u = tau - c["k_pm"] * (th - (q + tau_d / K)) - c["k_dm"] * (thd - vr)
        dJ, db = -ad["gamma_J"] * ar * s, -ad["gamma_b"] * vr * s
        if (Jh <= Jlo and dJ < 0) or (Jh >= Jhi and dJ > 0):
            dJ = 0.0
        if (bh <= blo and db < 0) or (bh >= bhi and db > 0):
            db = 0.0
        return [qd, (tau - bl * qd) / Jl, thd, (u - bm * thd - tau) / Jm, dJ, db]

    return rhs, ref

"""Plain-Python reference implementation of the canonical one-joint benchmark.

It depends on nothing but the standard library and follows spec/SEMANTICS.md line by line. It
exists to produce the golden vectors, independently of the C++ core that the Python package
binds; spec/tests checks its answers against scipy's adaptive solvers.
"""

from __future__ import annotations

import copy
import json
import math
import pathlib
import tomllib

SPEC = pathlib.Path(__file__).resolve().parents[1]
SCHEMA = json.loads((SPEC / "schema" / "scenario.schema.json").read_text(encoding="utf-8"))


def profile_key(prop: dict) -> bool:
    """True for the keys of the one-joint profile that every implementation runs (no "x-profile")."""
    return prop.get("x-profile") != "core"


def core_keys(schema: dict = SCHEMA) -> list[tuple[str, str, object]]:
    """(section, key, default) of every key outside the one-joint profile ("x-profile": "core" on the
    key or on its whole section), in the schema's order; section "" for a top-level key."""
    out = []
    for section, prop in schema["properties"].items():
        if prop.get("type") == "object" and isinstance(prop.get("properties"), dict):
            whole = not profile_key(prop)
            out += [(section, k, v.get("default")) for k, v in prop["properties"].items() if whole or not profile_key(v)]
        elif not profile_key(prop):
            out.append(("", section, prop.get("default")))
    return out


def defaults() -> dict:
    """The fully resolved default scenario of the one-joint profile, read from the schema.

    Keys marked "x-profile": "core" (the options of core v2) are left out: this reference runs only
    the continuous one-joint profile, and a scenario that sets one of them is not its to compute.
    """
    out: dict = {}
    for key, prop in SCHEMA["properties"].items():
        if not profile_key(prop):
            continue
        if prop.get("type") == "object":
            out[key] = {k: copy.deepcopy(v["default"]) for k, v in prop["properties"].items() if profile_key(v)}
        else:
            out[key] = copy.deepcopy(prop["default"])
    return out


def resolve(partial: dict) -> dict:
    """Defaults overlaid with a (trusted, valid) partial scenario; phases filled with zeros."""
    out = defaults()
    for key, value in partial.items():
        if key not in out or (isinstance(value, dict) and not set(value) <= set(out[key])):
            raise ValueError(f"{key}: a core-profile option; the reference implementation runs the one-joint profile only")
        if isinstance(value, dict):
            out[key].update(copy.deepcopy(value))
        else:
            out[key] = copy.deepcopy(value)
    ref = out["reference"]
    if not ref["phases"]:
        ref["phases"] = [0.0] * len(ref["amplitudes"])
    return out


def uses_core_options(path: pathlib.Path) -> bool:
    """Whether a scenario file sets a key outside the one-joint profile."""
    with open(path, "rb") as fh:
        partial = tomllib.load(fh)
    base = defaults()
    return any(key not in base or (isinstance(value, dict) and not set(value) <= set(base[key]))
               for key, value in partial.items())


def load(path: pathlib.Path) -> dict:
    with open(path, "rb") as fh:
        return resolve(tomllib.load(fh))


def reference(sc: dict, t: float) -> tuple[float, float, float]:
    ref = sc["reference"]
    q, qd, qdd = ref["offset"], 0.0, 0.0
    for a, w, p in zip(ref["amplitudes"], ref["frequencies"], ref["phases"]):
        sn, cs = math.sin(w * t + p), math.cos(w * t + p)
        q += a * sn
        qd += a * w * cs
        qdd -= a * w * w * sn
    return q, qd, qdd


def projection(value: float, rate: float, low: float, high: float) -> float:
    if (value <= low and rate < 0.0) or (value >= high and rate > 0.0):
        return 0.0
    return rate


def derivative(sc: dict, r: tuple[float, float, float], x: list[float]) -> list[float]:
    pl, c, ad = sc["plant"], sc["controller"], sc["adaptation"]
    q, q_dot, theta, theta_dot, J_hat, b_hat = x
    q_d, qd_d, qdd_d = r
    e = q - q_d
    e_dot = q_dot - qd_d
    q_dot_r = qd_d - c["lambda"] * e
    q_ddot_r = qdd_d - c["lambda"] * e_dot
    s = q_dot - q_dot_r
    tau_s = pl["stiffness"] * (theta - q)
    tau_s_d = J_hat * q_ddot_r + b_hat * q_dot_r - c["k_s"] * s
    theta_d = q + tau_s_d / pl["stiffness"]
    u = tau_s - c["k_pm"] * (theta - theta_d) - c["k_dm"] * (theta_dot - q_dot_r)
    q_ddot = (tau_s - pl["link_damping"] * q_dot) / pl["link_inertia"]
    theta_ddot = (u - pl["motor_damping"] * theta_dot - tau_s) / pl["motor_inertia"]
    J_lo, J_hi = ad["J_bounds"]
    b_lo, b_hi = ad["b_bounds"]
    return [
        q_dot,
        q_ddot,
        theta_dot,
        theta_ddot,
        projection(J_hat, -ad["gamma_J"] * q_ddot_r * s, J_lo, J_hi),
        projection(b_hat, -ad["gamma_b"] * q_dot_r * s, b_lo, b_hi),
    ]


def rk4_step(sc: dict, t: float, x: list[float], dt: float) -> list[float]:
    half = 0.5 * dt
    r0, rh, r1 = reference(sc, t), reference(sc, t + half), reference(sc, t + dt)
    k1 = derivative(sc, r0, x)
    k2 = derivative(sc, rh, [xi + half * ki for xi, ki in zip(x, k1)])
    k3 = derivative(sc, rh, [xi + half * ki for xi, ki in zip(x, k2)])
    k4 = derivative(sc, r1, [xi + dt * ki for xi, ki in zip(x, k3)])
    nxt = [xi + dt / 6.0 * (a + 2.0 * b + 2.0 * c + d) for xi, a, b, c, d in zip(x, k1, k2, k3, k4)]
    J_lo, J_hi = sc["adaptation"]["J_bounds"]
    b_lo, b_hi = sc["adaptation"]["b_bounds"]
    nxt[4] = min(max(nxt[4], J_lo), J_hi)
    nxt[5] = min(max(nxt[5], b_lo), b_hi)
    return nxt


def simulate(sc: dict) -> dict:
    """Run the canonical grid; returns the sampled trace columns and the summary."""
    dt = sc["sim"]["dt"]
    n = round(sc["sim"]["t_final"] / dt)
    limit = sc["limits"]["max_deflection"]
    x = list(sc["initial"]["state"]) + [sc["initial"]["J_hat"], sc["initial"]["b_hat"]]
    cols = {c: [] for c in ("t", "q", "q_ref", "theta", "J_hat", "b_hat", "error")}
    status, reason, stop_time = "ok", "", n * dt

    def record(k: int, x: list[float]) -> None:
        t = k * dt
        q_ref = reference(sc, t)[0]
        for name, value in zip(cols, (t, x[0], q_ref, x[2], x[4], x[5], x[0] - q_ref)):
            cols[name].append(value)

    record(0, x)
    for k in range(n):
        nxt = rk4_step(sc, k * dt, x, dt)
        if not all(math.isfinite(v) for v in nxt):
            status, reason, stop_time = "diverged", "non-finite state", (k + 1) * dt
            break
        if limit > 0.0 and abs(nxt[2] - nxt[0]) > limit:
            status, reason, stop_time = "deflection_limit", "|theta - q| exceeds limits.max_deflection", (k + 1) * dt
            break
        x = nxt
        record(k + 1, x)
    err = cols["error"]
    summary = {
        "status": status,
        "reason": reason,
        "stop_time": stop_time,
        "steps": len(err) - 1,
        "rms_error": math.sqrt(math.fsum(e * e for e in err) / len(err)),
        "max_abs_error": max(abs(e) for e in err),
        "J_hat_final": x[4],
        "b_hat_final": x[5],
        "q_final": x[0],
        "q_dot_final": x[1],
        "theta_final": x[2],
        "theta_dot_final": x[3],
    }
    return {"trace": cols, "summary": summary}

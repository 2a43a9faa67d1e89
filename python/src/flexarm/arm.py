"""The n-joint elastic-joint arm (``plant.kind = "flexible_joint"``, docs/arm.md).

Run an arm scenario with :func:`flexarm.simulate` like any other; its trace has one column per
joint and signal (``q_1`` … ``q_n``, ``theta_1`` …) and one per estimate (``Izz_hat_1``,
``b_hat_1``, …). :func:`joint_array` gathers a signal's columns into a (samples × n) array.
The arm needs flexarm built with Pinocchio: ``make run`` builds the core only, ``make arm`` adds the
arm (``make test`` and ``scripts/setup.sh python`` build both); see :data:`available`. Importing
this module imports the extension ``_pinocchio``, which hands the core the arm's simulator.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

try:
    from . import _pinocchio  # hands _core the arm (python/src/arm_handle.hpp)
except ImportError:  # built without Pinocchio
    _pinocchio = None

__all__ = ["available", "joint_array", "joint_count", "joint_names", "estimate_names", "joint_table", "transmissions"]

#: Whether this build of flexarm runs ``plant.kind = "flexible_joint"``.
available: bool = _pinocchio is not None


#: The command that adds the arm to a flexarm built without it (make run builds the core only).
ADD_COMMAND = "make arm"
_MISSING = (f"this flexarm is built without the n-joint arm (Pinocchio); `{ADD_COMMAND}` adds it (a few minutes: "
            "Pinocchio's wheels and a C++ build; or scripts/setup.sh arm)")


def require() -> None:
    """Raises ScenarioError("plant.kind", ...) naming the command that adds the arm when this build has none."""
    if _pinocchio is None:
        from .errors import ScenarioError

        raise ScenarioError("plant.kind", f"flexible_joint: {_MISSING}")


def _need() -> Any:
    require()
    return _pinocchio


def joint_count(result) -> int:
    """n, the number of joints of an arm run (1 for a one-joint run)."""
    cols = result.columns
    return sum(1 for c in cols if re.fullmatch(r"q_\d+", c)) or 1


def joint_array(result, name: str) -> np.ndarray:
    """The (samples × n) array of signal ``name`` ("q", "theta", "elastic_torque", ...) of every joint."""
    n = joint_count(result)
    cols = result.columns
    if f"{name}_1" not in cols:
        if name in cols:
            return cols[name][:, None]
        raise KeyError(f"no per-joint signal {name!r} in this trace")
    return np.column_stack([cols[f"{name}_{j}"] for j in range(1, n + 1)])


def joint_names(urdf: str, locked_joints: str = "") -> list[str]:
    """The arm's joints in the order of every per-joint list of [arm]."""
    locked = [s.strip() for s in locked_joints.split(",") if s.strip()]
    return list(_need().joint_names(urdf, locked))


def estimate_names(n: int) -> list[str]:
    """Trace columns of the 11 n estimates, in the order of ``arm.initial_estimates``."""
    return list(_need().estimate_names(n))


def transmissions(urdf: str) -> dict[str, dict[str, Any]]:
    """The URDF's ``<transmission>`` data by joint (docs/arm.md "URDF transmissions")."""
    return {k: dict(v) for k, v in _need().transmissions(urdf).items()}


#: The per-joint elastic data of [arm]: key, unit, the transmission tag that can give it, the default.
_JOINT_DATA = (("stiffness", "N·m/rad", "stiffness", None), ("joint_damping", "N·m·s/rad", "joint_damping", 0.0),
               ("motor_inertia", "kg·m²", "motor_inertia", None), ("motor_damping", "N·m·s/rad", "motor_damping", 0.0),
               ("link_damping", "N·m·s/rad", None, "urdf"))


def joint_table(arm_section) -> list[dict[str, Any]]:
    """One row per joint of the arm of an ``[arm]`` section: its name and, for each of K, D, J_m,
    B_m and B_l, the value the run uses and where it comes from ("scenario", "transmission",
    "default", "URDF damping" or "missing"), by the rule of docs/arm.md."""
    p = _need()
    locked = [s.strip() for s in arm_section.locked_joints.split(",") if s.strip()]
    names = list(p.joint_names(arm_section.urdf, locked))
    tr = transmissions(arm_section.urdf)
    urdf_damping = list(p.urdf_damping(arm_section.urdf, locked))
    rows = []
    for j, name in enumerate(names):
        row: dict[str, Any] = {"joint": name, "transmission": tr.get(name, {}).get("transmission")}
        for key, _, tag, default in _JOINT_DATA:
            given = getattr(arm_section, key)
            if given:
                row[key] = (given[j] if j < len(given) else None, "scenario")
            elif tag and tag in tr.get(name, {}):
                row[key] = (tr[name][tag], "transmission")
            elif default == "urdf":
                row[key] = (urdf_damping[j], "URDF damping")
            elif default is not None:
                row[key] = (default, "default")
            else:
                row[key] = (None, "missing")
        rows.append(row)
    return rows


def describe_joints(arm_section) -> str:
    """The joint table as comment lines (``flexarm scenario show``)."""
    rows = joint_table(arm_section)
    head = f"# {'joint':<20}" + "".join(f" {k + ' [' + u + ']':>26}" for k, u, _, _ in _JOINT_DATA)
    lines = [f"# joints of {arm_section.urdf} ({_need().locate_urdf(arm_section.urdf)}), in the order of every [arm] list:", head]
    for r in rows:
        cells = []
        for key, _, _, _ in _JOINT_DATA:
            v, src = r[key]
            cells.append(f" {('-' if v is None else f'{v:.6g}') + ' (' + src + ')':>26}")
        lines.append(f"# {r['joint']:<20}" + "".join(cells))
    return "\n".join(lines) + "\n"

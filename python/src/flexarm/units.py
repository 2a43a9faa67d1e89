"""The unit of every trace column (SI; the core's signal registry names the same ones).

:func:`column_unit` gives the unit of one column of any plant kind's trace, :func:`trace_units`
those of a whole :class:`~flexarm.Result` (``Result.units``). ``"1"`` is a dimensionless signal.
"""

from __future__ import annotations

import re
from typing import Iterable

__all__ = ["SIGNAL_UNITS", "SUMMARY_UNITS", "column_unit", "trace_units", "key_unit", "key_label"]

#: The unit of each signal, by its name (an arm's per-joint columns are NAME_j).
SIGNAL_UNITS = {
    "t": "s",
    # the plant
    "q": "rad", "q_dot": "rad/s", "theta": "rad", "theta_dot": "rad/s", "elastic_torque": "N·m",
    # the reference and the tracking error
    "q_ref": "rad", "error": "rad", "q_command": "rad",
    # the controller
    "J_hat": "kg·m²", "b_hat": "N·m·s/rad", "filtered_error": "rad/s", "desired_torque": "N·m",
    "motor_torque": "N·m",
    "K_hat": "N·m/rad", "rho_hat": "1/(kg·m²)", "beta_hat": "1/s", "z2": "N·m/s",
    # the actuator, the sensors, the disturbances
    "applied_torque": "N·m", "saturated": "1",
    "q_measured": "rad", "q_dot_measured": "rad/s", "theta_measured": "rad", "theta_dot_measured": "rad/s",
    "d_link": "N·m", "d_motor": "N·m", "d_hub": "N·m",
    # a flexible link
    "tip_position": "m", "tip_deflection": "m", "root_curvature": "1/m", "root_strain": "1", "root_moment": "N·m",
    "omitted_energy": "J", "tip_mass_hat": "kg", "strain_feedback": "N·m",
    "eta": "m·kg^0.5", "eta_dot": "m·kg^0.5/s",
}

#: An arm's estimates of each body (``m_hat_j`` ... ``Izz_hat_j``) and joint (``b_hat_j``).
_ARM_ESTIMATE_UNITS = {"m": "kg", "mcx": "kg·m", "mcy": "kg·m", "mcz": "kg·m",
                       **{i: "kg·m²" for i in ("Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")}, "b": "N·m·s/rad"}

_NUMBERED = re.compile(r"(.+?)_([1-9][0-9]*)")


def column_unit(name: str) -> str | None:
    """The unit of a trace column (``"rad"``, ``"N·m"``, ``"1"``), or None for a name flexarm does
    not write."""
    if name in SIGNAL_UNITS:
        return SIGNAL_UNITS[name]
    m = _NUMBERED.fullmatch(name)
    if m is None:
        return None
    base = m.group(1)
    if base.endswith("_hat") and base[:-4] in _ARM_ESTIMATE_UNITS:
        return _ARM_ESTIMATE_UNITS[base[:-4]]
    return SIGNAL_UNITS.get(base)


def trace_units(columns: Iterable[str]) -> dict[str, str]:
    """``{column: unit}`` of every column; a column of no known name has the unit ``""``."""
    return {c: column_unit(c) or "" for c in columns}


#: The unit of each figure of summary.json ("" for a count, a text, or a cost whose unit its weights set).
SUMMARY_UNITS = {
    "stop_time": "s", "rms_error": "rad", "max_abs_error": "rad", "J_hat_final": "kg·m²", "b_hat_final": "N·m·s/rad",
    "q_final": "rad", "q_dot_final": "rad/s", "theta_final": "rad", "theta_dot_final": "rad/s",
    "peak_deflection": "rad", "peak_elastic_torque": "N·m", "saturation_fraction": "1", "elastic_frequency": "rad/s",
    "first_mode_frequency": "rad/s", "peak_tip_deflection": "m", "omitted_energy_peak": "J",
    "omitted_energy_mean": "J", "tip_mass_hat_final": "kg", "tip_mass_error": "kg",
    "min_step": "s", "max_step": "s", "median_step": "s",
}


def key_unit(key: str) -> str | None:
    """The unit of a scenario key (``"plant.stiffness"`` -> ``"N·m/rad"``; ``"1"`` for a
    dimensionless number), from the core's description table; None for a key of no number."""
    from . import _core

    section, _, name = key.rpartition(".")
    for row in _core.describe():
        if row["section"] == section and row["key"] == name:
            if row["kind"] not in ("number", "integer", "number_or_plant", "list", "bounds"):
                return None
            return row["unit"] or "1"
    return None


def key_label(key: str) -> str:
    """An axis label of a scenario key: ``"plant.stiffness [N·m/rad]"``."""
    unit = key_unit(key)
    return f"{key} [{unit}]" if unit else key

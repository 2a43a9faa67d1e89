"""The option matrix of docs/options.md: which scenario options run on which plant kind, with
continuous and with sampled control.

Each option is a set of overrides (or, for a controller of one's own, a Python law) and a check of
what it must do to the run. A cell is "yes" when the scenario is accepted and runs; its check must
then hold (python/tests/test_option_matrix.py runs every one). It is "no (KEY)" when the scenario is
refused with a ScenarioError naming KEY. The table is made by running the cells, never by hand:

    python spec/tools/option_matrix.py           prints the table
    python spec/tools/option_matrix.py --write   writes it into docs/options.md, between its markers
"""

from __future__ import annotations

import dataclasses
import math
import pathlib
import sys
from typing import Any, Callable

import numpy as np

import flexarm
from flexarm.errors import ScenarioError

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "options.md"
BEGIN, END = "<!-- option-matrix: begin (spec/tools/option_matrix.py --write) -->", "<!-- option-matrix: end -->"

#: plant kind -> (shipped scenario, overrides that keep the run short)
KINDS = {"one joint": ("benchmark", {"sim.t_final": 0.5}),
         "flexible link": ("quanser_flexible_link", {"sim.t_final": 0.5}),
         "n-joint arm": ("two_link_planar", {"sim.t_final": 0.2})}
T = 1e-3  #: the sample period of the sampled column [s]
MODES = {"continuous": {}, "sampled": {"controller.sample_period": T}}


def columns(r, name: str) -> list[np.ndarray]:
    """The column `name`, or its per-joint columns name_1, name_2, ... (an arm)."""
    if name in r.columns:
        return [r.columns[name]]
    out = [r.columns[f"{name}_{i}"] for i in range(1, 100) if f"{name}_{i}" in r.columns]
    assert out, f"no column {name} in the trace"
    return out


def differs(a, b, names=("q", "theta")) -> bool:
    return any(not np.array_equal(x, y) for n in names for x, y in zip(columns(a, n), columns(b, n)))


# Each check gets (run with the option, run without it, the scenario's overrides) and raises
# AssertionError when the option did not do what it says.

def check_delay(r, base, sc):
    d, m = 2, round(T / sc.sim.dt)  # the command computed at sample k reaches the plant at sample k + d
    for u, applied in zip(columns(r, "motor_torque"), columns(r, "applied_torque")):
        assert np.array_equal(applied[d * m:], u[:-d * m]), "applied torque is not the command d samples late"
        assert np.all(applied[:d * m] == 0.0)
    assert differs(r, base)


def estimates(r) -> list[str]:
    return [c for c in r.columns if c.endswith("_hat") or "_hat_" in c]


def check_saturation(r, base, sc):
    lim = sc.actuator.max_torque
    for applied in columns(r, "applied_torque"):
        assert np.max(np.abs(applied)) <= lim * (1 + 1e-12)
    assert 0 < np.mean(r.columns["saturated"] > 0) < 1, "the limit bites never or always"
    cont = flexarm.simulate(sc.with_overrides({"adaptation.on_saturation": "continue"}))
    assert any(not np.array_equal(r.columns[c], cont.columns[c]) for c in estimates(r)), "freezing the estimates changed nothing"


def check_quantization(r, base, sc):
    step = 2 * math.pi / 4096
    for qm, q in zip(columns(r, "q_measured"), columns(r, "q")):
        k = qm / step
        assert np.max(np.abs(k - np.round(k))) < 1e-6, "the measured angle is not on the encoder's grid"
        assert np.max(np.abs(qm - q)) <= step  # within one count of the true angle
        assert not np.array_equal(qm, q)


def check_noise(r, base, sc):
    e = np.concatenate([qm - q for qm, q in zip(columns(r, "q_measured"), columns(r, "q"))])
    assert 0.7e-3 < np.std(e) < 1.3e-3, f"measurement noise std {np.std(e):.3g}, set 1e-3"
    again = flexarm.simulate(sc)
    assert np.array_equal(again.table(), r.table()), "one seed, two runs"
    other = flexarm.simulate(sc.with_overrides({"sensing.seed": 8}))
    assert differs(r, other), "another seed, the same run"


def check_filtered_velocity(r, base, sc):
    for vm, v in zip(columns(r, "q_dot_measured"), columns(r, "q_dot")):
        assert not np.array_equal(vm, v)
        assert np.sqrt(np.mean((vm - v) ** 2)) < 0.3 * np.sqrt(np.mean(v ** 2)) + 1e-3, "the filtered velocity does not track"


def check_leakage(r, base, sc):
    est = estimates(r)
    assert est and any(not np.array_equal(r.columns[c], base.columns[c]) for c in est), "the estimates did not change"


def check_disturbance(r, base, sc):
    t = r.columns["t"]
    d = r.columns["d_link"] if "d_link" in r.columns else r.columns["d_hub"]
    assert np.all(d[t < 0.1 - 1e-12] == 0.0) and np.all(d[t >= 0.1 + 1e-12] == 0.5)
    assert differs(r, base)


def check_limits(r, base, sc):
    lim = sc.limits.max_velocity
    assert r.summary.status == "velocity_limit" and r.summary.reason
    assert 1 < len(r) < len(base), "the trace does not end at the stop"
    n = len(r)  # the trace ends with the last sample that passed (spec/SEMANTICS.md, "Stopping")

    def speed(run):
        return np.max(np.abs(np.array(columns(run, "q_dot") + columns(run, "theta_dot"))), axis=0)

    assert np.all(speed(r) <= lim) and speed(base)[n] > lim, "the run did not stop at the first sample over the limit"
    assert np.array_equal(r.table(), base.table()[:n]), "the trace before the stop is not the run's"
    assert r.summary.stop_time == base.columns["t"][n]


def check_record_every(r, base, sc):
    assert len(r) == (len(base) - 1) // 4 + 1
    for name in base.columns:
        assert np.array_equal(r.columns[name], base.columns[name][::4]), name


def check_dopri5(r, base, sc):
    for name in ("q", "theta"):
        for a, b in zip(columns(r, name), columns(base, name)):
            assert np.max(np.abs(a - b)) < 1e-5, f"{name}: dopri5 and rk4 disagree"
    s = r.summary.to_dict()
    assert (s["accepted_steps"] or 0) > 0 and (s["derivative_evaluations"] or 0) > 0, "the summary has no step-size figures"
    assert differs(r, base), "the run is rk4's"


def integral(y, t) -> float:
    """int y dt by the trapezoid rule over the samples."""
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def check_own_controller(r, base, sc):
    """The plant got the law's 0.25 N·m: the recorded command is it, and the momentum balance of the
    driven body holds with it over the run (to the trapezoid rule's error), where 0 or 0.5 N·m would
    miss by 0.25 N·m times the run's length. The driven body: the motor, J_m theta'' = u - B_m theta' -
    tau_s (the one joint, each joint of the arm, the link with an elastic drive), or the hub and link
    with a rigid drive, d/dt (M_qq q' + M_qe . eta') = u - B_h q' (the modes' stiffness acts on eta alone)."""
    for u in columns(r, "motor_torque"):
        assert np.all(u == 0.25), "the recorded command is not the law's"
    t = r.columns["t"]
    if sc.plant.kind == "flexible_link" and sc.plant.drive == "rigid":
        m = flexarm._core.link_model(sc.to_dict(), 0, [])
        q_dot = r.columns["q_dot"]
        p = m["M_qq"] * q_dot + sum(m["M_qe"][i] * r.columns[f"eta_dot_{i + 1}"] for i in range(len(m["M_qe"])))
        balances = [(p[-1] - p[0], integral(0.25 - sc.plant.hub_damping * q_dot, t))]
    else:
        if sc.plant.kind == "flexible_joint":
            J_m, B_m = sc.arm.motor_inertia, sc.arm.motor_damping
        else:
            J_m, B_m = [sc.plant.motor_inertia], [sc.plant.motor_damping]
        balances = [(J * (th_dot[-1] - th_dot[0]), integral(0.25 - B * th_dot - tau_s, t))
                    for J, B, th_dot, tau_s in zip(J_m, B_m, columns(r, "theta_dot"), columns(r, "elastic_torque"), strict=True)]
    for change, impulse in balances:
        assert abs(change - impulse) < 1e-3 * 0.25 * t[-1], f"momentum change {change:.9g} != impulse {impulse:.9g}: not the law's torque"
    assert differs(r, base)


def check_composite(r, base, sc):
    assert differs(r, base)


def check_backstepping(r, base, sc):
    assert differs(r, base)


def check_stiffness_estimate(r, base, sc):
    k_tilde = np.abs(r.columns["K_hat"] - sc.plant.stiffness)
    assert r.columns["K_hat"][0] == 80.0 and k_tilde[-1] < 0.5 * k_tilde[0], "K_hat did not move toward K"
    assert np.all(np.diff(k_tilde) <= 1e-9), "|K_hat - K| grew"


def zero_quarter(t, measured, reference, state):
    """A controller of one's own: 0.25 N·m on every joint."""
    n = np.size(reference) // 3 if np.ndim(reference) else 1
    return (0.25 if n <= 1 else np.full(n, 0.25)), state


@dataclasses.dataclass(frozen=True)
class Option:
    name: str
    overrides: dict
    check: Callable
    controller: Callable | None = None
    per_kind: dict = dataclasses.field(default_factory=dict)  #: kind -> overrides that depend on the plant's scale


OPTIONS = [
    Option("delay (2 samples)", {"controller.delay_samples": 2}, check_delay),
    # below the base run's peak torque (about half; the arm's shoulder holds gravity), so the limit bites part of the time
    Option("saturation, estimates frozen", {"adaptation.on_saturation": "freeze"}, check_saturation,
           per_kind={"one joint": {"actuator.max_torque": 7.0}, "flexible link": {"actuator.max_torque": 0.017},
                     "n-joint arm": {"actuator.max_torque": 50.0}}),
    Option("encoder quantization", {"sensing.link_counts": 4096, "sensing.motor_counts": 4096}, check_quantization),
    Option("seeded measurement noise", {"sensing.link_noise": 1e-3, "sensing.motor_noise": 1e-3, "sensing.seed": 7}, check_noise),
    Option("filtered-difference velocities", {"sensing.velocity": "filtered_difference", "sensing.velocity_cutoff": 200.0},
           check_filtered_velocity),
    Option("leakage", {"adaptation.leakage": 0.5}, check_leakage),
    Option("disturbance (link step)", {"disturbance.link_step": 0.5, "disturbance.link_step_time": 0.1}, check_disturbance),
    # about half the base run's peak link velocity, so the run stops part of the way
    Option("safety limit (velocity)", {}, check_limits,
           per_kind={"one joint": {"limits.max_velocity": 0.4}, "flexible link": {"limits.max_velocity": 0.25},
                     "n-joint arm": {"limits.max_velocity": 0.35}}),
    Option("record_every", {"sim.record_every": 4}, check_record_every),
    Option("dopri5 (error-controlled)", {"sim.integrator": "dopri5", "sim.rtol": 1e-9, "sim.atol": 1e-12}, check_dopri5),
    Option("a controller of one's own (Python)", {}, check_own_controller, controller=zero_quarter),
    Option("composite controller", {"controller.kind": "composite"}, check_composite),
    Option("backstepping inner loop", {"controller.inner_loop": "backstepping"}, check_backstepping),
    Option("stiffness estimate (from a wrong nominal)", {"adaptation.stiffness": "estimate", "controller.stiffness": 80.0},
           check_stiffness_estimate),
]


@dataclasses.dataclass
class Cell:
    kind: str
    mode: str
    option: Option
    refused_key: str = ""  #: "" when the scenario runs
    result: Any = None
    base: Any = None
    scenario: Any = None

    @property
    def text(self) -> str:
        return "yes" if not self.refused_key else f"no ({self.refused_key})"


_base_runs: dict = {}


def cell(kind: str, mode: str, option: Option) -> Cell:
    name, short = KINDS[kind]
    over = {**short, **MODES[mode]}
    try:
        sc = flexarm.load_scenario(name, {**over, **option.overrides, **option.per_kind.get(kind, {})})
        r = flexarm.simulate(sc, controller=option.controller)
    except ScenarioError as e:
        return Cell(kind, mode, option, refused_key=str(e).split(":", 1)[0])
    if (kind, mode) not in _base_runs:
        _base_runs[kind, mode] = flexarm.simulate(flexarm.load_scenario(name, over))
    return Cell(kind, mode, option, result=r, base=_base_runs[kind, mode], scenario=sc)


def cells() -> list[Cell]:
    return [cell(k, m, o) for o in OPTIONS for k in KINDS for m in MODES]


def table(all_cells: list[Cell]) -> str:
    heads = [f"{k}, {m}" for k in KINDS for m in MODES]
    lines = ["| option | " + " | ".join(heads) + " |", "|---|" + "---|" * len(heads)]
    for o in OPTIONS:
        row = [c.text for c in all_cells if c.option is o]
        lines.append(f"| {o.name} | " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def write(text: str) -> None:
    doc = DOC.read_text()
    i, j = doc.index(BEGIN) + len(BEGIN), doc.index(END)
    DOC.write_text(doc[:i] + "\n" + text + doc[j:])


def documented() -> str:
    doc = DOC.read_text()
    return doc[doc.index(BEGIN) + len(BEGIN):doc.index(END)].lstrip("\n")


if __name__ == "__main__":
    t = table(cells())
    if sys.argv[1:] == ["--write"]:
        write(t)
    print(t, end="")

"""flexarm_closed_loop (FMI 2.0 and 3.0 co-simulation) against the core and the spec's golden vectors."""
import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import core_run, flexible_link_row, fmu_path, golden, invalid_cases, modelica_unit, schema

FMUS = ["flexarm_closed_loop.fmu", "flexarm_closed_loop-fmi3.fmu"]
FMU = FMUS[0]
FMI3_TYPES = {"Float64": "Real", "Int64": "Integer"}
# The sections of plant.kind = flexible_joint_1, the kind the FMUs run.
ONE_JOINT_SECTIONS = {"plant", "controller", "adaptation", "initial", "reference", "actuator", "disturbance", "sensing", "sim",
                      "limits"}
# Rows the closed-loop FMU leaves out (fmu/src/table.hpp, fmu_parameter): t_final is the master's,
# an FMU records no trace, the stiffness estimate and backstepping add states only simulate()
# integrates, the FMU runs one plant and one controller kind; and the flexible link's rows.
NOT_PARAMETERS = {"sim.t_final", "sim.record_every", "sim.integrator", "sim.rtol", "sim.atol", "adaptation.stiffness", "adaptation.gamma_K",
                  "adaptation.stiffness_filter", "controller.k_z1", "controller.k_z2", "adaptation.gamma_rho",
                  "adaptation.gamma_beta", "plant.kind", "controller.kind",
                  "controller.k_v"}  # the composite controller's key: the FMUs run two_loop_adaptive
DT = 5e-4
COLUMNS = ["q", "theta", "J_hat", "b_hat", "q_dot", "theta_dot", "q_ref", "error", "filtered_error", "elastic_torque",
           "desired_torque", "motor_torque"]


def expected_parameters(uses, max_sines=8, link=False):
    """The FMI parameters the schema (generated from the core's description table) implies:
    {name: (type, start, unit)}. Checked against the XML, so the two lists cannot drift apart.
    link: the flexible link's ([link] too, and the rows marked flexible_link)."""
    out = {}
    sections = ONE_JOINT_SECTIONS | ({"link"} if link else set())
    for section, body in schema()["properties"].items():
        if body.get("type") != "object" or section not in sections:
            continue
        for key, p in body["properties"].items():
            name = f"{section}.{key}"
            if not uses(name) or (flexible_link_row(p) and not link):
                continue
            unit = modelica_unit(p.get("x-unit", ""))
            d = p["default"]
            if p.get("x-string-values") == ["plant"]:
                out[name] = ("Real", None, unit)  # start: the plant's value (checked below)
                out[name + "_from_plant"] = ("Boolean", True, "")
            elif p["type"] == "number":
                out[name] = ("Real", d, unit)
            elif p["type"] == "integer":
                out[name] = ("Integer", d, "")
            elif p["type"] == "string":
                out[name] = ("String", d, "")
            elif p["type"] == "array" and p.get("maxItems") == 2:
                out[name + "[1]"] = ("Real", d[0], unit)
                out[name + "[2]"] = ("Real", d[1], unit)
            elif p["type"] == "array" and p.get("maxItems") == 4:
                for i, u in enumerate(unit.split(", ")):
                    out[f"{name}[{i + 1}]"] = ("Real", d[i], u)
            elif p["type"] == "array":
                for i in range(max_sines):
                    out[f"{name}[{i + 1}]"] = ("Real", d[i] if i < len(d) else 0.0, unit)
    return out


def parameters_of(path):
    md = read_model_description(path)
    return md, {v.name: v for v in md.modelVariables if v.causality == "parameter"}


@pytest.fixture(params=FMUS)
def fmu(request):
    return request.param


def test_validates_without_messages(fmu):
    assert validate_fmu(fmu_path(fmu)) == []


def test_parameters_are_the_description_table(fmu):
    md, params = parameters_of(fmu_path(fmu))
    want = expected_parameters(lambda name: name not in NOT_PARAMETERS)
    assert set(params) == set(want)
    plant_defaults = {k: v["default"] for k, v in schema()["properties"]["plant"]["properties"].items()}
    for name, (type_, start, unit) in want.items():
        v = params[name]
        assert FMI3_TYPES.get(v.type, v.type) == type_, name
        if start is None:
            start = plant_defaults[name.split(".")[1]]
        if type_ == "Real":
            assert float(v.start) == start, name
            assert (v.unit or "") == unit, name
        elif type_ == "Integer":
            assert int(v.start) == start, name
        elif type_ == "Boolean":
            assert v.start in (True, "true"), name
        else:
            assert v.start == start, name
    declared = {u.name for u in md.unitDefinitions}
    assert {v.unit for v in md.modelVariables if v.unit} <= declared


def compare(result, trace, stride=1, tol=1e-9, columns=COLUMNS):
    """Largest |FMU - core| over the columns, at matching communication points."""
    n = len(result)
    worst = 0.0
    for c in columns:
        ref = trace[c][::stride][:n]
        assert len(ref) == n
        worst = max(worst, float(np.max(np.abs(result[c] - ref))))
    np.testing.assert_allclose(result["time"], trace["t"][::stride][:n], rtol=0, atol=1e-12)
    assert worst <= tol
    return worst


@pytest.mark.parametrize("stride", [1, 20])
def test_benchmark_trace_matches_the_core(stride, fmu):
    dt = 5e-4
    result = simulate_fmu(fmu_path(fmu), stop_time=12.0, output_interval=stride * dt, output=COLUMNS)
    assert len(result) == 24000 // stride + 1
    worst = compare(result, core_run(), stride)
    print(f"{fmu}: max |FMU - core| = {worst:.3g} (communication step {stride} dt)")


def test_benchmark_matches_the_golden_vectors(fmu):
    g = golden("benchmark")
    tol = g["tolerance"]["trace_abs"]
    result = simulate_fmu(fmu_path(fmu), stop_time=12.0, output_interval=5e-4, output=["q", "theta", "J_hat", "b_hat", "q_ref", "error"])
    cols = g["columns"]
    for row in g["head"] + g["samples"]:
        k = int(row[0])
        for name in ("q", "theta", "J_hat", "b_hat", "q_ref", "error"):
            assert abs(result[name][k] - row[cols.index(name)]) <= tol, (k, name)
    s = g["summary"]
    assert abs(result["J_hat"][-1] - s["J_hat_final"]) <= g["tolerance"]["summary_abs"]
    rms = math.sqrt(float(np.mean(result["error"] ** 2)))
    assert abs(rms - s["rms_error"]) <= g["tolerance"]["summary_abs"]


def test_core_options_match_the_core(fmu):
    overrides = {"plant.stiffness": 10.0, "plant.joint_damping": 0.05, "plant.link_coulomb": 0.02, "actuator.max_torque": 8.0,
                 "disturbance.link_step": 0.3, "disturbance.link_step_time": 1.0, "sensing.link_counts": 4096,
                 "adaptation.leakage": 0.1, "controller.inner_loop": "servo_feedforward"}
    trace = core_run(*(f"{k}={v}" for k, v in overrides.items()))
    result = simulate_fmu(fmu_path(fmu), stop_time=3.0, output_interval=5e-4, start_values=overrides,
                          output=COLUMNS + ["applied_torque", "saturated", "d_link", "q_measured"])
    compare(result, trace)
    for c in ("applied_torque", "saturated", "d_link", "q_measured"):
        assert np.max(np.abs(result[c] - trace[c][: len(result)])) <= 1e-9, c
    assert result["saturated"].max() == 1.0  # the option is exercised


def test_controller_model_not_from_plant():
    trace = core_run("controller.stiffness=36")
    result = simulate_fmu(fmu_path(FMU), stop_time=2.0, output_interval=5e-4,
                          start_values={"controller.stiffness": 36.0, "controller.stiffness_from_plant": False}, output=COLUMNS)
    compare(result, trace)
    default = simulate_fmu(fmu_path(FMU), stop_time=2.0, output_interval=5e-4, start_values={"controller.stiffness": 36.0},
                           output=COLUMNS)
    compare(default, core_run())  # _from_plant stays true: the value is not used


def flatten(overlay):
    out = {}
    for section, body in overlay.items():
        if not isinstance(body, dict):
            return None
        for key, value in body.items():
            name = f"{section}.{key}"
            if isinstance(value, list):
                default = schema()["properties"][section]["properties"][key]["default"]
                if len(value) != len(default) or not all(isinstance(x, (int, float)) for x in value):
                    return None  # a length rule: FMI variables have fixed sizes
                out.update({f"{name}[{i + 1}]": float(x) for i, x in enumerate(value)})
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                out[name] = float(value)
            else:
                return None
    return out


def applicable_cases(fmus=(FMU,)):
    names = set(parameters_of(fmu_path(FMU))[1])
    out = []
    for case in invalid_cases():
        values = flatten(case["overlay"])
        if values and set(values) <= names:
            out += [pytest.param(f, case, values, id=f"{f}-{case['name']}") for f in fmus]
    return out


@pytest.mark.parametrize("fmu_name,case,values", applicable_cases(FMUS))
def test_invalid_parameters_are_refused_naming_the_key(fmu_name, case, values, capsys):
    call = "fmi3ExitInitializationMode" if "fmi3" in fmu_name else "fmi2ExitInitializationMode"
    with pytest.raises(Exception, match=call):
        simulate_fmu(fmu_path(fmu_name), stop_time=0.01, start_values=values)
    logged = capsys.readouterr().out
    assert f"[ERROR] {case['key']}: " in logged
    assert case["rule"] in logged


def test_enough_invalid_cases_apply():
    assert len(applicable_cases()) >= 12


# ---- sampled control (controller.sample_period > 0): the core's sampled loop on its runner

SAMPLED_OPTIONS = {"controller.delay_samples": 2, "actuator.max_torque": 6.0, "sensing.link_counts": 4096,
                   "sensing.motor_noise": 1e-4, "sensing.seed": 7, "sensing.velocity": "filtered_difference",
                   "sensing.velocity_cutoff": 300.0, "disturbance.link_step": 0.3, "disturbance.link_step_time": 0.5,
                   "plant.link_coulomb": 0.02, "adaptation.on_saturation": "freeze"}
SAMPLED_COLUMNS = COLUMNS + ["applied_torque"]


@pytest.mark.parametrize("stride", [1, 4])
def test_sampled_benchmark_is_the_cores_bit_for_bit(fmu, stride):
    """Sampled control at T = 2 ms = 4 dt, 12 s, outputs every dt and every T: every communication
    point is the core's row (asserted 1e-12, the same operations in the same order: equal)."""
    T = 0.002
    trace = core_run(f"controller.sample_period={T}")
    result = simulate_fmu(fmu_path(fmu), stop_time=12.0, output_interval=stride * 5e-4, start_values={"controller.sample_period": T},
                          output=COLUMNS)
    assert len(result) == 24000 // stride + 1
    assert compare(result, trace, stride, tol=1e-12) == 0.0


def test_sampled_options_are_the_cores(fmu):
    """Delay of 2 samples, saturation with the estimates frozen, encoder counts, noise, filtered
    velocities, a disturbance step and Coulomb friction, T = 1 ms, 3 s."""
    T = 0.001
    trace = core_run(f"controller.sample_period={T}", "sim.t_final=3", *(f"{k}={v}" for k, v in SAMPLED_OPTIONS.items()))
    result = simulate_fmu(fmu_path(fmu), stop_time=3.0, output_interval=5e-4,
                          start_values={"controller.sample_period": T, **SAMPLED_OPTIONS}, output=SAMPLED_COLUMNS + ["saturated"])
    assert compare(result, trace, tol=1e-12, columns=SAMPLED_COLUMNS) == 0.0
    assert result["saturated"].max() == 1.0  # saturation is exercised


def test_sampled_changed_parameters_are_the_cores(fmu):
    values = {"plant.stiffness": 60.0, "controller.k_s": 4.0, "controller.sample_period": 0.0015}
    trace = core_run(*(f"{k}={v}" for k, v in values.items()), "sim.t_final=2")
    result = simulate_fmu(fmu_path(fmu), stop_time=2.0, output_interval=5e-4, start_values=values, output=COLUMNS)
    assert compare(result, trace, tol=1e-12) == 0.0
    assert np.max(np.abs(result["q"] - core_run("controller.sample_period=0.0015", "sim.t_final=2")["q"])) > 1e-3


def test_sampled_stop_rule_ends_the_run_like_the_core(fmu, capsys):
    values = {"controller.sample_period": 0.002, "limits.max_deflection": 0.02}
    trace = core_run(*(f"{k}={v}" for k, v in values.items()))
    result = simulate_fmu(fmu_path(fmu), stop_time=12.0, output_interval=5e-4, start_values=values, output=COLUMNS)
    assert "deflection_limit: |theta - q| exceeds limits.max_deflection at t = " in capsys.readouterr().out
    n = len(trace["t"])
    assert n < 24001 and len(result) == n + 1  # and once more after the step that stopped, the same values
    assert all(result[c][-1] == result[c][-2] for c in COLUMNS)
    assert compare(result[:-1], trace, tol=1e-12) == 0.0


def test_a_sampled_step_off_the_grid_splits_one_plant_step():
    """Communication steps of 0.3 dt, 0.7 dt, then dt: the samples stay on t_k = k dt (the law at
    every 4th), so from 1 dt on the trace is the core's to the split step's RK4 error (measured
    8.2e-11 in motor_torque, 6.5e-13 in theta), and the controller's outputs hold between samples."""
    from test_conformance import Instance

    T = 0.002
    trace = core_run(f"controller.sample_period={T}", "sim.t_final=0.02")
    f = Instance(FMU)
    try:
        f.set(controller__sample_period=T)
        f.fmu.exitInitializationMode()
        t, rows = 0.0, []
        for h in [0.3 * DT, 0.7 * DT] + [DT] * 39:
            f.step(t, h)
            t += h
            rows.append([t] + f.get("q", "theta", "motor_torque", "J_hat"))
        rows = np.array(rows)
        assert rows[0, 3] == rows[1, 3] == trace["motor_torque"][0]  # held between samples
        on_grid = rows[1:]
        np.testing.assert_allclose(on_grid[:, 0], trace["t"][1:], rtol=0, atol=1e-15)
        for j, c in enumerate(("q", "theta", "motor_torque", "J_hat"), start=1):
            assert np.max(np.abs(on_grid[:, j] - trace[c][1:])) <= 1e-9, c
        assert np.max(np.abs(on_grid[:, 1] - trace["q"][1:])) > 0.0  # a split step is not the whole step
    finally:
        f.close()


def test_stop_rule_ends_the_run_like_the_core(capsys):
    trace = core_run("limits.max_deflection=0.02")
    result = simulate_fmu(fmu_path(FMU), stop_time=12.0, output_interval=5e-4, start_values={"limits.max_deflection": 0.02},
                          output=COLUMNS)
    assert "deflection_limit" in capsys.readouterr().out
    # FMI 2: FMPy records the last successful time once more after a discarded step: drop that repeat.
    assert result["time"][-1] == result["time"][-2]
    result = result[:-1]
    assert len(result) == len(trace["t"])  # up to the last sample that passed, as in the core's trace
    compare(result, trace)


def test_stop_rule_ends_the_fmi3_run(capsys):
    """FMI 3: fmi3DoStep returns fmi3OK with terminateSimulation and the last successful time (not
    fmi3Discard, which means "as before the call"); the outputs stay at the last sample that passed."""
    trace = core_run("limits.max_deflection=0.02")
    result = simulate_fmu(fmu_path(FMUS[1]), stop_time=12.0, output_interval=5e-4, start_values={"limits.max_deflection": 0.02},
                          output=COLUMNS)
    assert "deflection_limit: |theta - q| exceeds limits.max_deflection at t = 0.0145 s" in capsys.readouterr().out
    # FMPy records the outputs once more at the end of the step that stopped: the last sample's values.
    assert result["time"][-1] == pytest.approx(result["time"][-2] + 5e-4, abs=1e-15)
    assert all(result[c][-1] == result[c][-2] for c in COLUMNS)
    result = result[:-1]
    assert len(result) == len(trace["t"])
    compare(result, trace)


def test_no_parameter_the_one_joint_fmus_do_not_read():
    """Neither the flexible link's rows nor a kind key with one legal value are parameters."""
    flexible = {f"plant.{k}" for k, p in schema()["properties"]["plant"]["properties"].items() if flexible_link_row(p)}
    assert len(flexible) >= 10
    for name in ("flexarm_closed_loop.fmu", "flexarm_plant-fmi3.fmu", "flexarm_controller.fmu"):
        params = set(parameters_of(fmu_path(name))[1])
        assert not params & (flexible | {"plant.kind", "controller.kind"}), name

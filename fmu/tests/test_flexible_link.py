"""flexarm_link_closed_loop and flexarm_link_plant (plant.kind = flexible_link; FMI 2.0 and 3.0
co-simulation) against the core's runs of the same scenario."""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import core_run, fmu_path
from test_closed_loop import NOT_PARAMETERS, expected_parameters

LOOP = ["flexarm_link_closed_loop.fmu", "flexarm_link_closed_loop-fmi3.fmu"]
PLANT = ["flexarm_link_plant.fmu", "flexarm_link_plant-fmi3.fmu"]
DT = 5e-4
LINK = "plant.kind=flexible_link"
# Rows the link's FMUs leave out besides the one joint's: the one-joint plant's rigid link and
# friction (FlexibleLink does not read them) and the weights of the summary's J_c (no summary).
LINK_NOT_PARAMETERS = NOT_PARAMETERS | {"plant.link_inertia", "plant.link_damping", "plant.link_coulomb", "plant.motor_coulomb",
                                        "plant.coulomb_velocity", "link.cost_error", "link.cost_modal", "link.cost_modal_rate",
                                        "link.cost_effort"}
PLANT_SECTIONS = ("plant.", "disturbance.", "limits.", "initial.state", "sim.dt")


def run(name, stop_time, values=None, **kw):
    md = read_model_description(fmu_path(name))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    return simulate_fmu(fmu_path(name), stop_time=stop_time, output_interval=DT, start_values=values or {}, output=outputs, **kw)


def worst(result, trace, points=None):
    """Largest |FMU - core| over every column the core's trace has, at every communication point;
    the FMU's other outputs (options off, modes above plant.modes) must read 0."""
    n = len(result) if points is None else points
    assert len(trace["t"]) >= n
    np.testing.assert_allclose(result["time"][:n], trace["t"][:n], rtol=0, atol=1e-12)
    out = 0.0
    for c in result.dtype.names[1:]:
        if c in trace:
            out = max(out, float(np.max(np.abs(result[c][:n] - trace[c][:n]))))
        else:
            assert np.all(result[c] == 0.0), c
    return out


@pytest.mark.parametrize("name", LOOP + PLANT)
def test_validates_without_messages(name):
    assert validate_fmu(fmu_path(name)) == []


@pytest.mark.parametrize("name", LOOP + PLANT)
def test_parameters_are_the_links_rows_of_the_table(name):
    md = read_model_description(fmu_path(name))
    params = {v.name: v for v in md.modelVariables if v.causality == "parameter"}
    if "link_plant" in name:
        want = expected_parameters(lambda n: n.startswith(PLANT_SECTIONS) and n not in LINK_NOT_PARAMETERS, link=True)
    else:
        want = expected_parameters(lambda n: n not in LINK_NOT_PARAMETERS, link=True)
    assert set(params) == set(want)
    for n in ("plant.beam_length", "plant.modes", "plant.drive", "plant.stiffness"):
        assert n in params
    for n in ("plant.link_inertia", "plant.link_coulomb", "link.cost_error", "plant.kind", "controller.k_v"):
        assert n not in params
    for v in md.modelVariables:
        assert (v.description or "").strip(), v.name
    assert float(params["plant.beam_length"].start) == expected_parameters(lambda n: True, link=True)["plant.beam_length"][1]


@pytest.mark.parametrize("name", LOOP)
def test_closed_loop_is_the_cores_at_every_point(name):
    """Continuous control, the defaults, 2 s: every column of the core's trace, bit for bit."""
    trace = core_run(LINK, "sim.t_final=2")
    result = run(name, 2.0)
    assert len(result) == 4001
    assert worst(result, trace) == 0.0
    assert np.max(np.abs(result["eta_1"])) > 0.0 and np.all(result["eta_30"] == 0.0)


@pytest.mark.parametrize("name", LOOP)
def test_sampled_closed_loop_with_delay_and_saturation_is_the_cores(name):
    values = {"controller.sample_period": 0.002, "controller.delay_samples": 1, "actuator.max_torque": 1.0,
              "sensing.link_noise": 1e-4, "sensing.velocity": "filtered_difference"}
    trace = core_run(LINK, "sim.t_final=2", *(f"{k}={v}" for k, v in values.items()))
    result = run(name, 2.0, values)
    assert worst(result, trace) == 0.0
    assert result["saturated"].max() == 1.0  # saturation is exercised


@pytest.mark.parametrize("name", LOOP)
def test_changed_parameters_elastic_drive_and_filters_are_the_cores(name):
    values = {"plant.drive": "elastic", "plant.modes": 2, "plant.beam_length": 0.8, "link.shaper": "zv", "link.notch": "command",
              "link.payload": "estimate", "link.measurement": "tip"}
    trace = core_run(LINK, "sim.t_final=1", *(f"{k}={v}" for k, v in values.items()))
    result = run(name, 1.0, values)
    assert worst(result, trace) == 0.0
    assert np.all(result["eta_3"] == 0.0) and np.max(np.abs(result["tip_mass_hat"])) > 0.0


@pytest.mark.parametrize("name", LOOP)
def test_stop_rule_ends_the_run_like_the_core(name, capsys):
    """The root moment (elastic_torque with a rigid drive) peaks at 0.043 N.m: a limit of 0.03 stops the run."""
    values = {"limits.max_elastic_torque": 0.03}
    trace = core_run(LINK, "sim.t_final=2", *(f"{k}={v}" for k, v in values.items()))
    result = run(name, 2.0, values)
    assert "elastic_torque_limit: |tau_s| exceeds limits.max_elastic_torque at t = " in capsys.readouterr().out
    n = len(trace["t"])
    assert 1 < n < 4001 and len(result) == n + 1  # and once more after the step that stopped, the same values
    assert all(result[c][-1] == result[c][-2] for c in result.dtype.names[1:])
    assert worst(result, trace, n) == 0.0


@pytest.mark.parametrize("name", LOOP)
def test_an_invalid_link_parameter_is_refused_naming_the_key(name, capsys):
    with pytest.raises(Exception, match="ExitInitializationMode"):
        simulate_fmu(fmu_path(name), stop_time=0.01, start_values={"plant.modes": 31})
    assert "[ERROR] plant.modes: must be 1 to 30" in capsys.readouterr().out


@pytest.mark.parametrize("name", PLANT)
@pytest.mark.parametrize("drive", ["rigid", "elastic"])
def test_plant_under_a_constant_torque_is_the_cores(name, drive):
    values = {"plant.drive": drive, "plant.modes": 3}
    trace = core_run(LINK, "sim.t_final=1", f"plant.drive={drive}", "plant.modes=3", "--plant-torque", "0.2")
    result = run(name, 1.0, values, input=np.array([(0.0, 0.2)], dtype=[("time", float), ("applied_torque", float)]))
    assert worst(result, trace) == 0.0
    assert np.max(np.abs(result["tip_deflection"])) > 0.0


def test_plant_input_jump_off_the_grid_splits_one_step():
    """A torque step at 0.00125 s (between dt points): FMPy ends a step there, the FMU splits that
    RK4 step. Against the FMU at sim.dt = dt / 2 (0.00125 s on its grid) the difference is RK4's
    (under 1e-3 of the motion at 0.005 s), while the step taken at 0.001 or 0.0015 s would move the
    hub by a fifth more or less (20 % of the motion)."""
    rows = np.array([(0.0, 0.0), (0.00125, 0.0), (0.00125, 0.2), (0.01, 0.2)], dtype=[("time", float), ("applied_torque", float)])
    coarse = run(PLANT[0], 0.005, input=rows)
    fine = simulate_fmu(fmu_path(PLANT[0]), stop_time=0.005, output_interval=DT, start_values={"sim.dt": DT / 2}, input=rows,
                        output=["q", "q_dot"])
    assert coarse["q"][-1] > 0.0
    assert abs(coarse["q"][-1] - fine["q"][-1]) < 1e-3 * abs(fine["q"][-1])
    early = np.array([(0.0, 0.0), (0.001, 0.0), (0.001, 0.2), (0.01, 0.2)], dtype=rows.dtype)
    assert abs(run(PLANT[0], 0.005, input=early)["q"][-1] - fine["q"][-1]) > 0.1 * abs(fine["q"][-1])


@pytest.mark.parametrize("name", PLANT)
def test_plant_stop_rule_ends_the_run_like_the_core(name, capsys):
    trace = core_run(LINK, "sim.t_final=1", "limits.max_velocity=0.5", "--plant-torque", "0.2")
    result = run(name, 1.0, {"limits.max_velocity": 0.5}, input=np.array([(0.0, 0.2)], dtype=[("time", float), ("applied_torque", float)]))
    assert "velocity_limit" in capsys.readouterr().out
    n = len(trace["t"])
    assert 1 < n < 2001 and len(result) == n + 1
    assert worst(result, trace, n) == 0.0

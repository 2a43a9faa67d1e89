"""flexarm_controller driving flexarm_plant reproduces the core's sampled-control run
(controller.sample_period = the communication step)."""
import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import core_run, fmu_path
from master import MEASURED, cosimulate

# Both sides run the same floating-point operations in the same order (RK4 of the plant with the
# held torque, the controller once per sample): agreement is expected to the last bit, and is
# asserted to 1e-12 absolute, three orders below the spec's 1e-9.
TOL = 1e-12
DT = 5e-4
COMPARED = MEASURED + ["elastic_torque", "J_hat", "b_hat", "motor_torque", "desired_torque", "filtered_error"]

PLANT_KEYS = ("plant.", "disturbance.", "limits.", "initial.state", "sim.dt")


def split(overrides):
    plant = {k: v for k, v in overrides.items() if k.startswith(PLANT_KEYS)}
    controller = {k: v for k, v in overrides.items() if not k.startswith(PLANT_KEYS)}
    return plant, controller


def run_pair(fmi, t_final, T, overrides):
    suffix = "-fmi3.fmu" if fmi == 3 else ".fmu"
    plant, controller = split(overrides)
    return cosimulate(fmu_path("flexarm_plant" + suffix), fmu_path("flexarm_controller" + suffix), t_final, T, DT, plant,
                      {"controller.sample_period": T, **controller})


def worst_difference(pair, trace, T, columns=COMPARED):
    m = round(T / DT)
    rows = np.arange(len(pair["t"])) * m
    assert rows[-1] == len(trace["t"]) - 1
    np.testing.assert_array_equal(np.array(pair["t"]), trace["t"][rows])
    return max(float(np.max(np.abs(np.array(pair[c]) - trace[c][rows]))) for c in columns)


@pytest.mark.parametrize("name", ["flexarm_plant.fmu", "flexarm_controller.fmu", "flexarm_plant-fmi3.fmu", "flexarm_controller-fmi3.fmu"])
def test_validates_without_messages(name):
    assert validate_fmu(fmu_path(name)) == []


@pytest.mark.parametrize("fmi", [2, 3])
def test_pair_reproduces_the_sampled_benchmark(fmi):
    T = 0.002
    trace = core_run(f"controller.sample_period={T}")
    worst = worst_difference(run_pair(fmi, 12.0, T, {}), trace, T)
    print(f"FMI {fmi}: max |pair - core| = {worst:.3g} over 12 s at T = {T} s")
    assert worst <= TOL


@pytest.mark.parametrize("fmi", [2, 3])
def test_pair_reproduces_the_sampled_options(fmi):
    T = 0.001
    overrides = {"controller.delay_samples": 2, "actuator.max_torque": 6.0, "sensing.link_counts": 4096,
                 "sensing.motor_noise": 1e-4, "sensing.seed": 7, "sensing.velocity": "filtered_difference",
                 "sensing.velocity_cutoff": 300.0, "disturbance.link_step": 0.3, "disturbance.link_step_time": 0.5,
                 "plant.link_coulomb": 0.02, "adaptation.on_saturation": "freeze"}
    trace = core_run(f"controller.sample_period={T}", "sim.t_final=3", *(f"{k}={v}" for k, v in overrides.items()))
    pair = run_pair(fmi, 3.0, T, overrides)
    worst = worst_difference(pair, trace, T, COMPARED + ["applied_torque"])
    assert worst <= TOL
    assert np.max(np.abs(trace["saturated"])) == 1.0  # saturation is exercised


def test_controller_period_zero_takes_the_communication_step():
    trace = core_run(f"controller.sample_period={DT}", "sim.t_final=1")
    pair = cosimulate(fmu_path("flexarm_plant.fmu"), fmu_path("flexarm_controller.fmu"), 1.0, DT, DT)
    assert worst_difference(pair, trace, DT) <= TOL


def test_plant_refuses_an_invalid_parameter(capsys):
    with pytest.raises(Exception):
        simulate_fmu(fmu_path("flexarm_plant.fmu"), stop_time=0.01, start_values={"plant.motor_inertia": -0.05})
    assert "[ERROR] plant.motor_inertia: must be > 0" in capsys.readouterr().out


def test_controller_refuses_an_invalid_parameter(capsys):
    with pytest.raises(Exception):
        simulate_fmu(fmu_path("flexarm_controller.fmu"), stop_time=0.01, start_values={"controller.delay_samples": 1})
    assert "[ERROR] controller.delay_samples: needs controller.sample_period > 0" in capsys.readouterr().out


def test_controller_refuses_a_step_past_its_next_sample(capsys):
    with pytest.raises(Exception):
        simulate_fmu(fmu_path("flexarm_controller.fmu"), stop_time=0.01, output_interval=0.003,
                     start_values={"controller.sample_period": 0.002})
    assert ("communication step from 0 s to 0.003 s passes the next controller sample at 0.002 s: a step must end at or before "
            "each sample (controller.sample_period = 0.002 s)") in capsys.readouterr().out


@pytest.mark.parametrize("fmi", [2, 3])
def test_controller_holds_its_outputs_between_samples(fmi):
    """Steps shorter than the period (a master's step at an input event or its stop time): the
    outputs hold the last sample's values, nothing is sampled until the next sample instant, and
    two steps 0.4 T + 0.6 T leave the controller where one step T does."""
    from master import Unit

    name = "flexarm_controller" + ("-fmi3.fmu" if fmi == 3 else ".fmu")
    T = 0.002
    outputs = ["motor_torque", "applied_torque", "J_hat", "b_hat", "filtered_error"]
    inputs = ["q", "q_dot", "theta", "theta_dot", "q_ref"]
    runs = []
    # (step, the plant's q after it)
    for steps in ([(T, 0.011), (T, 0.012)], [(0.4 * T, 0.5), (0.6 * T, 0.011), (T, 0.012)]):
        c = Unit(fmu_path(name), "controller", {"controller.sample_period": T})
        try:
            c.set_reals(inputs, [0.01, 0.1, 0.02, 0.3, 0.05])
            first = c.get_reals(outputs)
            t, rows = 0.0, []
            for h, q in steps:
                c.step(t, h)
                t += h
                c.set_reals(["q"], [q])
                rows.append(c.get_reals(outputs))
            runs.append((first, rows))
        finally:
            c.close()
    (first, whole), (_, split) = runs
    assert split[0] == first  # held between samples although the input changed
    assert split[1] == whole[0] and split[2] == whole[1]
    assert whole[1] != whole[0]


def test_plant_alone_keeps_the_elastic_energy_without_damping():
    """An undamped, unforced plant conserves 0.5 (J_l q'^2 + J_m theta'^2 + K (theta - q)^2): RK4 at
    dt = 5e-4 keeps it to about 1e-9 relative over 2 s (dissipation of order (w dt)^6)."""
    params = {"plant.link_damping": 0.0, "plant.motor_damping": 0.0, "initial.state[3]": 0.01}
    r = simulate_fmu(fmu_path("flexarm_plant.fmu"), stop_time=2.0, output_interval=DT, start_values=params,
                     output=["q", "q_dot", "theta", "theta_dot"])
    energy = 0.5 * (0.35 * r["q_dot"] ** 2 + 0.05 * r["theta_dot"] ** 2 + 40.0 * (r["theta"] - r["q"]) ** 2)
    assert abs(energy[-1] - energy[0]) / energy[0] < 1e-8
    assert np.ptp(r["q"]) > 1e-3  # the spring did move the link

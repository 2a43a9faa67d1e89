"""A small co-simulation master for the FMU tests: flexarm_controller driving flexarm_plant, FMI 2.0
or 3.0, the way a host (Simulink's FMU blocks, say) connects them:

    at each communication point t_j (j = 0, 1, ...), every T = controller.sample_period:
      plant outputs (q, q_dot, theta, theta_dot) and q_d(t_j) -> controller inputs
      controller output applied_torque                       -> plant input
      both units step from t_j to t_j + T
"""
import pathlib
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
from crosscheck import reference  # noqa: E402  q_d, q_d', q_d'' of the default scenario


class Unit:
    """One FMU instance, set up by variable name, for either FMI version."""

    def __init__(self, path, name, parameters):
        self.md = read_model_description(path)
        self.fmi3 = self.md.fmiVersion.startswith("3")
        self.vars = {v.name: v for v in self.md.modelVariables}
        directory = extract(path)
        cls = FMU3Slave if self.fmi3 else FMU2Slave
        token = self.md.instantiationToken if self.fmi3 else self.md.guid
        self.fmu = cls(guid=token, unzipDirectory=directory, modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        for key, value in parameters.items():
            self.set(key, value)
        self.fmu.exitInitializationMode()

    def set(self, name, value):
        v = self.vars[name]
        vr = [v.valueReference]
        if v.type in ("Real", "Float64"):
            (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(vr, [float(value)])
        elif v.type in ("Integer", "Int64"):
            (self.fmu.setInt64 if self.fmi3 else self.fmu.setInteger)(vr, [int(value)])
        elif v.type == "Boolean":
            self.fmu.setBoolean(vr, [bool(value)])
        else:
            self.fmu.setString(vr, [str(value)])

    def set_reals(self, names, values):
        vrs = [self.vars[n].valueReference for n in names]
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(vrs, [float(x) for x in values])

    def get_reals(self, names):
        vrs = [self.vars[n].valueReference for n in names]
        return (self.fmu.getFloat64 if self.fmi3 else self.fmu.getReal)(vrs)

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


MEASURED = ["q", "q_dot", "theta", "theta_dot"]
RECORDED = ["J_hat", "b_hat", "motor_torque", "applied_torque", "desired_torque", "filtered_error", "theta_d"]


def cosimulate(plant_fmu, controller_fmu, t_final, T, dt, plant_parameters=None, controller_parameters=None):
    """Runs the pair; returns {signal: list} sampled at t_j = j T (T a whole multiple of dt)."""
    m = round(T / dt)
    plant = Unit(plant_fmu, "plant", {"sim.dt": dt, **(plant_parameters or {})})
    controller = Unit(controller_fmu, "controller", controller_parameters or {})
    out = {name: [] for name in ["t", *MEASURED, "elastic_torque", *RECORDED]}
    try:
        n = round(t_final / T)
        for j in range(n + 1):
            t = (j * m) * dt  # the core's grid t_k = k dt at k = j m
            y = plant.get_reals(MEASURED + ["elastic_torque"])
            controller.set_reals(MEASURED + ["q_ref", "q_ref_dot", "q_ref_ddot"], list(y[:4]) + list(reference(t)))
            c = controller.get_reals(RECORDED)
            for name, value in zip(["t", *MEASURED, "elastic_torque", *RECORDED], [t, *y, *c]):
                out[name].append(value)
            if j == n:
                break
            plant.set_reals(["applied_torque"], [c[RECORDED.index("applied_torque")]])
            controller.step(t, T)
            plant.step(t, T)
    finally:
        plant.close()
        controller.close()
    return out

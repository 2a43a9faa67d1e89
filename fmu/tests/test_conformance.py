"""What any FMI importer may rely on (FMI 2.0 and 3.0): derivatives and outputs valid whenever the
standard lets them be read, any communication step size, FMU state, descriptions, units, metadata,
and a binary and sources that stand on their own."""
import pathlib
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Slave

from conftest import ROOT, core_run, fmu_path

NAMES = ["flexarm_closed_loop", "flexarm_plant", "flexarm_controller", "flexarm_link_closed_loop", "flexarm_link_plant"]
ALL_FMUS = [n + s for n in NAMES for s in (".fmu", "-fmi3.fmu")]
DT = 5e-4
DERS = ["der(q)", "der(q_dot)", "der(theta)", "der(theta_dot)"]
STATES = ["q", "q_dot", "theta", "theta_dot"]


class Instance:
    """One FMU instance driven by hand (FMPy's low-level classes), left in initialization mode."""

    def __init__(self, name, kind="cs"):
        path = fmu_path(name)
        self.md = read_model_description(path)
        self.fmi3 = self.md.fmiVersion.startswith("3")
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.start = {v.name: v.start for v in self.md.modelVariables}
        ident = (self.md.modelExchange if kind == "me" else self.md.coSimulation).modelIdentifier
        cls = FMU3Slave if self.fmi3 else (FMU2Model if kind == "me" else FMU2Slave)
        token = self.md.instantiationToken if self.fmi3 else self.md.guid
        self.fmu = cls(guid=token, unzipDirectory=extract(path), modelIdentifier=ident, instanceName=name)
        self.fmu.instantiate()
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=0.0)
        else:
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()

    def get(self, *names):
        vrs = [self.vr[n] for n in names]
        return list((self.fmu.getFloat64 if self.fmi3 else self.fmu.getReal)(vrs))

    def set(self, **values):
        names = [n.replace("__", ".") for n in values]
        vrs = [self.vr[n] for n in names]
        (self.fmu.setFloat64 if self.fmi3 else self.fmu.setReal)(vrs, [float(v) for v in values.values()])

    def step(self, t, h):
        return self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def plant_accelerations(p, y, u):
    """q'' and theta'' of the plant in the core's order of operations (no friction, no disturbance)."""
    q, q_dot, theta, theta_dot, tau_s = y
    J_l, b_l, J_m, b_m = (float(p[f"plant.{k}"]) for k in ("link_inertia", "link_damping", "motor_inertia", "motor_damping"))
    return (tau_s - b_l * q_dot + 0.0) / J_l, (u - b_m * theta_dot - tau_s + 0.0) / J_m


# ---- A. der() through GetReal

@pytest.mark.parametrize("name", ["flexarm_plant.fmu", "flexarm_plant-fmi3.fmu"])
def test_cosimulation_derivatives_are_current(name):
    u = 0.5
    f = Instance(name)
    try:
        f.set(applied_torque=u)
        der0 = f.get(*DERS)  # initialization mode: from the start values and the input
        assert der0 == [0.0, 0.0, 0.0, u / float(f.start["plant.motor_inertia"])]
        f.fmu.exitInitializationMode()
        t = 0.0
        for h in (DT, 3 * DT, 2.5 * DT):
            f.step(t, h)
            t += h
            y = f.get(*STATES, "elastic_torque")
            der = f.get(*DERS)
            assert der[0] == y[1] and der[2] == y[3]
            assert [der[1], der[3]] == list(plant_accelerations(f.start, y, u))
            assert der[3] != 0.0 and der[1] != 0.0
    finally:
        f.close()


def test_model_exchange_derivatives_through_getreal_equal_getderivatives():
    f = Instance("flexarm_plant.fmu", kind="me")
    try:
        f.set(applied_torque=0.5)
        assert f.get(*DERS)[3] == 0.5 / float(f.start["plant.motor_inertia"])
        f.fmu.exitInitializationMode()
        f.fmu.enterContinuousTimeMode()
        x = np.array([0.01, -0.2, 0.03, 0.4])
        f.fmu.setTime(0.1)
        f.fmu.setContinuousStates(_ptr(x), 4)
        xdot = np.zeros(4)
        f.fmu.getDerivatives(_ptr(xdot), 4)
        assert f.get(*DERS) == list(xdot)
        assert xdot[0] == x[1] and xdot[2] == x[3]
    finally:
        f.close()


def _ptr(a):
    from ctypes import POINTER, c_double
    return a.ctypes.data_as(POINTER(c_double))


# ---- B. outputs in initialization mode

@pytest.mark.parametrize("name", ["flexarm_closed_loop.fmu", "flexarm_closed_loop-fmi3.fmu"])
def test_outputs_in_initialization_mode_are_those_of_the_start(name):
    outputs = ["J_hat", "motor_torque", "filtered_error", "q_ref", "desired_torque"]
    f = Instance(name)
    try:
        f.set(initial__J_hat=0.3)
        during = f.get(*outputs)
        assert during[0] == 0.3 and during[1] != 0.0
        f.fmu.exitInitializationMode()
        assert f.get(*outputs) == during
    finally:
        f.close()


def test_controller_outputs_in_initialization_mode_follow_the_inputs():
    f = Instance("flexarm_controller.fmu")
    try:
        f.set(q_ref=0.1)
        during = f.get("motor_torque", "error")
        assert during[1] == -0.1 and during[0] != 0.0
        f.fmu.exitInitializationMode()
        assert f.get("motor_torque", "error") == during
    finally:
        f.close()


@pytest.mark.parametrize("name", ["flexarm_closed_loop.fmu", "flexarm_plant-fmi3.fmu"])
def test_an_invalid_parameter_read_back_in_initialization_mode_can_be_corrected(name, capsys):
    f = Instance(name)
    try:
        f.set(plant__stiffness=-40.0)
        with pytest.raises(Exception, match="Get(Real|Float64)"):
            f.get("q")
        assert "plant.stiffness: must be > 0 (got -40)" in capsys.readouterr().out
        f.set(plant__stiffness=40.0)
        assert f.get("q") == [0.0]
        f.fmu.exitInitializationMode()
    finally:
        f.close()


# ---- D. any communication step size

def rk4(f, t, x, h):
    half = 0.5 * h
    k1 = f(t, x)
    k2 = f(t + half, x + half * k1)
    k3 = f(t + half, x + half * k2)
    k4 = f(t + h, x + h * k3)
    return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def test_a_step_off_the_grid_is_whole_steps_then_one_shorter_step():
    """The co-simulation plant against RK4 written out here over the plant's own derivative (its
    model-exchange interface): 2.5 dt = dt, dt, 0.5 dt; the next step, dt, finishes the grid step it
    split (0.5 dt to 3 dt) and goes on 0.5 dt to 3.5 dt: the grid stays t_k = k dt."""
    u = 0.5
    me = Instance("flexarm_plant.fmu", kind="me")
    cs = Instance("flexarm_plant.fmu")
    try:
        me.set(applied_torque=u)
        cs.set(applied_torque=u)
        me.fmu.exitInitializationMode()
        me.fmu.enterContinuousTimeMode()
        cs.fmu.exitInitializationMode()

        def f(t, x):
            me.fmu.setTime(t)
            me.fmu.setContinuousStates(_ptr(np.ascontiguousarray(x)), 4)
            xdot = np.zeros(4)
            me.fmu.getDerivatives(_ptr(xdot), 4)
            return xdot

        x = np.zeros(4)
        h = 2.5 * DT
        for t, step in ((0.0, DT), (DT, DT), (2 * DT, h - 2.0 * DT)):
            x = rk4(f, t, x, step)
        cs.step(0.0, h)
        np.testing.assert_array_equal(cs.get(*STATES), x)
        s = h - 2.0 * DT  # where the step ended in grid step 2
        t = 2.0 * DT + s
        end = t + DT
        x = rk4(f, t, x, DT - s)
        x = rk4(f, 3.0 * DT, x, end - 3.0 * DT)
        cs.step(h, DT)
        np.testing.assert_array_equal(cs.get(*STATES), x)
    finally:
        me.close()
        cs.close()


@pytest.mark.parametrize("name", ["flexarm_closed_loop.fmu", "flexarm_closed_loop-fmi3.fmu"])
def test_a_stop_time_off_the_grid_ends_with_a_shorter_step(name):
    """As fmusim does at its stop time (0.0103 s = 20.6 dt): every earlier point is the core's row
    (to 1e-12: the FMU evaluates the reference at each point). Against a run at dt / 5 (0.0103 s
    on its grid) the last point differs by RK4's error at dt, as the last grid point 0.01 s does:
    the short step adds none of its own (measured: the two differences within 2 %)."""
    columns = ["q", "theta", "J_hat", "motor_torque"]
    result = simulate_fmu(fmu_path(name), stop_time=0.0103, output_interval=DT, output=columns)
    trace = core_run("sim.t_final=0.011")
    assert result["time"][-1] == pytest.approx(0.0103, abs=1e-15)
    assert len(result) == 22
    fine = simulate_fmu(fmu_path(name), stop_time=0.0103, output_interval=DT / 5, start_values={"sim.dt": DT / 5}, output=columns)
    assert fine["time"][-1] == pytest.approx(0.0103, abs=1e-15)
    for c in columns:
        assert np.max(np.abs(result[c][:-1] - trace[c][:21])) <= 1e-12, c
        at_grid = abs(result[c][20] - fine[c][100])
        assert 0.0 < abs(result[c][-1] - fine[c][-1]) <= 1.5 * at_grid, c


@pytest.mark.parametrize("name", ["flexarm_closed_loop.fmu", "flexarm_plant-fmi3.fmu"])
def test_a_step_needing_too_many_rk4_steps_is_refused(name, capsys):
    with pytest.raises(Exception, match="DoStep"):
        simulate_fmu(fmu_path(name), stop_time=1e7, output_interval=1e7)
    assert ("communication step 1e+07 s needs 2e+10 RK4 steps of sim.dt = 0.0005 s; at most 1000000 are taken in one step"
            in capsys.readouterr().out)


# ---- FMU state: roll back and repeat

# (FMU, inputs, controller.sample_period: None continuous; with a period, sensor noise and a
# filtered difference too, so the sensor's state is part of the FMU state)
STATE_CASES = [("flexarm_closed_loop.fmu", {}, None), ("flexarm_closed_loop-fmi3.fmu", {}, 2 * DT),
               ("flexarm_link_closed_loop.fmu", {}, None), ("flexarm_link_closed_loop-fmi3.fmu", {}, 2 * DT),
               ("flexarm_plant.fmu", {"applied_torque": 0.5}, None), ("flexarm_link_plant-fmi3.fmu", {"applied_torque": 0.2}, None),
               ("flexarm_controller-fmi3.fmu", {"q": 0.01, "q_ref": 0.1}, DT)]


@pytest.mark.parametrize("name,inputs,period", STATE_CASES)
def test_a_rolled_back_step_repeats_bit_for_bit(name, inputs, period):
    f = Instance(name)
    try:
        if period:
            f.fmu.setString([f.vr["sensing.velocity"]], ["filtered_difference"])
            f.set(sensing__link_noise=1e-3, controller__sample_period=period)
        f.fmu.exitInitializationMode()
        if inputs:
            f.set(**inputs)
        outputs = [v.name for v in f.md.modelVariables if v.causality == "output"]
        t = 0.0
        for _ in range(5):
            f.step(t, DT)
            t += DT
        state = f.fmu.getFMUState()
        serialized = f.fmu.serializeFMUState(state)

        def run():
            rows = []
            for k in range(6):
                f.step(t + k * DT, DT)
                rows.append(f.get(*outputs))
            return np.array(rows)

        first = run()
        f.fmu.setFMUState(state)
        again = run()
        f.fmu.setFMUState(f.fmu.deserializeFMUState(serialized))
        third = run()
        np.testing.assert_array_equal(again, first)
        np.testing.assert_array_equal(third, first)
        assert np.ptp(first, axis=0).max() > 0.0  # the steps did change the outputs
        f.fmu.freeFMUState(state)
    finally:
        f.close()


def test_a_state_of_another_fmu_is_refused(capsys):
    a, b = Instance("flexarm_plant.fmu"), Instance("flexarm_closed_loop.fmu")
    try:
        data = a.fmu.serializeFMUState(a.fmu.getFMUState())
        with pytest.raises(Exception, match="DeSerializeFMUstate"):
            b.fmu.deSerializeFMUstate(data)
    finally:
        a.close()
        b.close()


@pytest.mark.parametrize("name", ALL_FMUS)
def test_state_capabilities_are_declared(name):
    md = read_model_description(fmu_path(name))
    for iface in filter(None, (md.coSimulation, md.modelExchange)):
        assert iface.canGetAndSetFMUstate and iface.canSerializeFMUstate


# ---- E, units, start values, metadata

@pytest.mark.parametrize("name", ALL_FMUS)
def test_every_variable_is_described(name):
    md = read_model_description(fmu_path(name))
    assert [v.name for v in md.modelVariables if not (v.description or "").strip()] == []


# Modelica's unit grammar (Modelica Language Specification, "Unit Expressions"), as the importers read it.
_FACTOR = r"[A-Za-z]+-?[0-9]*"
_NUM = rf"(1|{_FACTOR}(\.{_FACTOR})*)"
MODELICA_UNIT = re.compile(rf"^{_NUM}(/({_FACTOR}|\({_NUM}\)))?$")


@pytest.mark.parametrize("name", ALL_FMUS)
def test_units_use_the_modelica_syntax(name):
    md = read_model_description(fmu_path(name))
    units = {u.name for u in md.unitDefinitions} | {v.unit for v in md.modelVariables if v.unit}
    assert [u for u in units if not MODELICA_UNIT.match(u)] == []
    if name.startswith("flexarm_plant"):
        assert {"N.m", "kg.m2", "rad/s2", "N.m.s/rad"} <= units


def significant_digits(text):
    return len(text.lower().split("e")[0].lstrip("-+").replace(".", "").strip("0")) or 1


@pytest.mark.parametrize("name", ALL_FMUS)
def test_start_values_are_the_shortest_that_read_back(name):
    md = read_model_description(fmu_path(name))
    for v in md.modelVariables:
        if v.type in ("Real", "Float64") and v.start is not None:
            assert significant_digits(v.start) == significant_digits(repr(float(v.start))), (v.name, v.start)
    starts = {v.name: v.start for v in md.modelVariables}
    if name.startswith("flexarm_plant"):
        assert starts["plant.link_inertia"] == "0.35"


def project_version():
    return re.search(r'^version = "([^"]+)"', (ROOT / "python" / "pyproject.toml").read_text(), re.M).group(1)


@pytest.mark.parametrize("name", ALL_FMUS)
def test_metadata_names_version_date_and_licence(name):
    md = read_model_description(fmu_path(name))
    assert md.version == project_version()
    assert md.generationTool == f"flexarm {project_version()}"
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", md.generationDateAndTime)
    assert md.license.startswith("MIT")


# ---- the binary and the sources stand on their own

@pytest.mark.parametrize("name", ["flexarm_plant.fmu", "flexarm_closed_loop-fmi3.fmu"])
def test_binary_links_the_cxx_runtime_statically(name, tmp_path):
    readelf = shutil.which("readelf")
    assert readelf, "readelf (binutils) is needed"
    with zipfile.ZipFile(fmu_path(name)) as z:
        lib = next(n for n in z.namelist() if n.startswith("binaries/") and n.endswith(".so"))
        z.extract(lib, tmp_path)
    dynamic = subprocess.run([readelf, "-d", str(tmp_path / lib)], capture_output=True, text=True, check=True).stdout
    needed = re.findall(r"\(NEEDED\).*\[(.*)\]", dynamic)
    assert needed and not [n for n in needed if n.startswith(("libstdc++", "libgcc_s"))]
    # ... and keeps it inside: it exports the FMI functions only (an exported runtime symbol is
    # bound to the importer's libstdc++ when one is loaded, and two runtimes' streams do not mix).
    nm = subprocess.run([shutil.which("nm"), "-D", "--defined-only", str(tmp_path / lib)], capture_output=True, text=True, check=True).stdout
    exported = [line.split()[-1] for line in nm.splitlines() if line.strip()]
    prefix = "fmi3" if "fmi3" in name else "fmi2"
    assert exported and [s for s in exported if not s.startswith(prefix)] == []


@pytest.mark.parametrize("name,units", [("flexarm_plant.fmu", ["fmi2.cpp", "unit_plant.cpp"]),
                                        ("flexarm_closed_loop-fmi3.fmu", ["fmi3.cpp", "unit_closed_loop.cpp"])])
def test_sources_need_only_a_cxx17_compiler(name, units, tmp_path):
    """Every header the sources include is in sources/ (Eigen's with its licence); nothing else on
    the include path (the compiler's dependency list, which leaves out its own headers)."""
    with zipfile.ZipFile(fmu_path(name)) as z:
        z.extractall(tmp_path)
    src = tmp_path / "sources"
    assert (src / "Eigen" / "COPYING.MPL2").read_text().startswith("Mozilla Public License Version 2.0")
    assert (src / "Eigen" / "COPYING.APACHE").exists() and (src / "Eigen" / "README.md").exists()
    assert (src / "LICENSE-FMI-headers.txt").exists()
    md = read_model_description(fmu_path(name))
    if md.fmiVersion.startswith("3"):
        build = read_model_description(fmu_path(name)).buildConfigurations
        assert sorted(build[0].sourceFileSets[0].sourceFiles) == sorted(units)
    else:  # FMI 2 lists C files for the importer's C compiler: none here
        assert b"<SourceFiles" not in (tmp_path / "modelDescription.xml").read_bytes()
    cxx = shutil.which("g++") or shutil.which("c++")
    proc = subprocess.run([cxx, "-std=c++17", "-MM", "-I", str(src), *(str(src / u) for u in units)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    deps = [pathlib.Path(d) for d in proc.stdout.replace("\\\n", " ").split() if not d.endswith(":")]
    assert deps and [d for d in deps if src.resolve() not in d.resolve().parents] == []
    assert any("Eigen" in d.parts for d in deps)

"""flexarm's FMI 2.0 FMUs laid out as the FMI Cross-Check rules (version 4.1) ask, with reference
results computed by the core, checked with FMPy's copy of the cross-check validation, and imported by
two tools (FMPy and the Modelica Association's fmusim) whose results are checked against them.

    python fmu/crosscheck.py [--build fmu/build] [--out out/fmu-crosscheck] [--stop-time 1]  (at most 2 s: a CSV file of the rules is at most 1 MB)

Writes, for each model (ClosedLoop, Plant, Controller, LinkClosedLoop and LinkPlant in co-simulation,
Plant in model exchange):
    OUT/fmus/2.0/TYPE/linux64/flexarm/VERSION/MODEL/
        MODEL.fmu  MODEL_ref.csv  MODEL_ref.opt  [MODEL_in.csv]  README.md
    OUT/results/2.0/TYPE/linux64/IMPORTER/IMPORTER_VERSION/flexarm/VERSION/MODEL/
        passed | failed,  MODEL_out.csv,  README.md (what was compared, the largest difference)
Each FMU runs with its own default parameters (the rules allow only the input file). A result passes
when FMPy's validate_cross_check_result finds no problem (the rules' epsilon band) and, in
co-simulation, the reference columns agree with the core to 1e-12 at every communication point: all
of them for ClosedLoop, Plant, LinkClosedLoop and LinkPlant; for Controller its estimates J_hat and b_hat (the signals it
computes from the inputs, motor_torque say, are recorded by an importer after a step, before the
next inputs are set, so they mix the estimates of one point with the inputs of the one before: the
band checks them).
Exit status 0 when every check passes, 1 otherwise; a table of the checks on stdout.
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import pathlib
import shutil
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
PLATFORM = "linux64"
TOOL = "flexarm"
STEP = 0.0005  # every FMU's default sim.dt and communication step
PLANT_TORQUE = 0.5  # [N.m] the Plant's input: a constant motor torque (the core's --plant-torque run)
LINK_TORQUE = 0.2  # [N.m] the LinkPlant's input: a constant hub torque
STRICT = 1e-12  # co-simulation: the FMU's values against the core's at every communication point


def reference(t, amplitudes=(0.5, 0.2), frequencies=(1.2, 0.4), offset=0.0):
    """q_d, q_d', q_d'' at t (the default scenario's reference), in the core's order of operations."""
    q, q_dot, q_ddot = offset, 0.0, 0.0
    for a, w in zip(amplitudes, frequencies):
        sn, cs = math.sin(w * t), math.cos(w * t)
        q += a * sn
        q_dot += a * w * cs
        q_ddot -= a * w * w * sn
    return q, q_dot, q_ddot


def core(build, *args):
    """The core's own run (fmu/tests/reference_run.cpp): {column: list of floats}."""
    proc = subprocess.run([str(build / "flexarm_fmu_reference"), *args], capture_output=True, text=True)
    if proc.returncode not in (0, 3):
        raise RuntimeError(f"flexarm_fmu_reference {' '.join(args)}: {proc.stderr.strip()}")
    rows = list(csv.reader(proc.stdout.splitlines()))
    return {name: [float(r[j]) for r in rows[1:]] for j, name in enumerate(rows[0])}


def write_csv(path, columns):
    """The rules' CSV: names in double quotes, numbers unquoted (shortest round trip), time first."""
    names = list(columns)
    with open(path, "w", newline="") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for row in zip(*(columns[n] for n in names)):
            f.write(",".join(repr(float(x)) for x in row) + "\n")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [float(r[j]) for r in rows[1:]] for j, name in enumerate(rows[0])}


def models(build, stop_time):
    """(type, model, FMU file, reference columns, input columns or None, what the reference is,
    the columns checked to 1e-12 in co-simulation)."""
    n = round(stop_time / STEP)
    ct = core(build, f"sim.t_final={stop_time}")
    closed = {"time": ct["t"], **{c: ct[c] for c in ("q", "theta", "error", "J_hat", "b_hat", "filtered_error",
                                                     "desired_torque", "motor_torque")}}
    pt = core(build, "--plant-torque", repr(PLANT_TORQUE), f"sim.t_final={stop_time}")
    plant = {"time": pt["t"], **{c: pt[c] for c in ("q", "q_dot", "theta", "theta_dot")}}
    plant_in = {"time": [0.0, stop_time], "applied_torque": [PLANT_TORQUE] * 2, "d_link": [0.0] * 2, "d_motor": [0.0] * 2}
    # The controller alone, fed the plant's signals of the core's run sampled at every step (its
    # default sample_period 0 takes a sample at the start of each communication step).
    st = core(build, f"controller.sample_period={STEP}", f"sim.t_final={stop_time}")
    refs = [reference(t) for t in st["t"]]
    controller_in = {"time": st["t"], "q": st["q"], "q_dot": st["q_dot"], "theta": st["theta"], "theta_dot": st["theta_dot"],
                     "q_ref": [r[0] for r in refs], "q_ref_dot": [r[1] for r in refs], "q_ref_ddot": [r[2] for r in refs]}
    controller = {"time": st["t"], **{c: st[c] for c in ("J_hat", "b_hat", "filtered_error", "desired_torque", "motor_torque")}}
    # The flexible link (plant.kind = flexible_link): its closed loop, and its plant under a constant hub torque.
    lt = core(build, "plant.kind=flexible_link", f"sim.t_final={stop_time}")
    link_closed = {"time": lt["t"], **{c: lt[c] for c in ("q", "tip_deflection", "eta_1", "error", "J_hat", "b_hat", "motor_torque")}}
    lp = core(build, "plant.kind=flexible_link", "--plant-torque", repr(LINK_TORQUE), f"sim.t_final={stop_time}")
    link_plant = {"time": lp["t"], **{c: lp[c] for c in ("q", "q_dot", "tip_deflection", "eta_1", "eta_dot_1")}}
    link_in = {"time": [0.0, stop_time], "applied_torque": [LINK_TORQUE] * 2, "d_link": [0.0] * 2, "d_motor": [0.0] * 2}
    assert all(len(c) == n + 1 for c in (*closed.values(), *plant.values(), *controller.values(), *link_closed.values(),
                                         *link_plant.values()))
    return [
        ("cs", "ClosedLoop", "flexarm_closed_loop.fmu", closed, None,
         "the core's run of the default scenario (the lesson's benchmark)", list(closed)[1:]),
        ("cs", "Plant", "flexarm_plant.fmu", plant, plant_in,
         f"the core's plant alone under a constant motor torque of {PLANT_TORQUE} N.m (RK4 at sim.dt)", list(plant)[1:]),
        ("me", "Plant", "flexarm_plant.fmu", plant, plant_in,
         f"the core's plant alone under a constant motor torque of {PLANT_TORQUE} N.m (RK4 at sim.dt)", []),
        ("cs", "Controller", "flexarm_controller.fmu", controller, controller_in,
         "the controller's signals in the core's run with a controller sample at every step, fed that run's plant signals",
         ["J_hat", "b_hat"]),
        ("cs", "LinkClosedLoop", "flexarm_link_closed_loop.fmu", link_closed, None,
         "the core's run of the default scenario with plant.kind = flexible_link", list(link_closed)[1:]),
        ("cs", "LinkPlant", "flexarm_link_plant.fmu", link_plant, link_in,
         f"the core's flexible link alone under a constant hub torque of {LINK_TORQUE} N.m (RK4 at sim.dt)", list(link_plant)[1:]),
    ]


def lay_out(out, build, version, stop_time):
    """The fmus/ tree; returns [(type, model, model_dir, strict columns)]."""
    laid = []
    for kind, model, fmu, ref, inputs, what, strict in models(build, stop_time):
        d = out / "fmus" / "2.0" / kind / PLATFORM / TOOL / version / model
        d.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(build / fmu, d / f"{model}.fmu")
        write_csv(d / f"{model}_ref.csv", ref)
        if inputs is not None:
            write_csv(d / f"{model}_in.csv", inputs)
        (d / f"{model}_ref.opt").write_text(f"StartTime, 0.0\nStopTime, {stop_time!r}\nStepSize, {STEP!r}\nRelTol, 1e-06\n")
        (d / "README.md").write_text(
            f"# {model} ({'co-simulation' if kind == 'cs' else 'model exchange'}, FMI 2.0)\n\n"
            f"flexarm {version}'s {fmu}, with its default parameters. {model}_ref.csv: {what}, "
            f"every {STEP} s to {stop_time} s (fmu/crosscheck.py in the flexarm repository writes this folder).\n")
        laid.append((kind, model, d, strict))
    return laid


def import_fmpy(kind, model, d, stop_time):
    from fmpy import simulate_fmu

    ref = read_csv(d / f"{model}_ref.csv")
    names = [n for n in ref if n != "time"]
    args = {}
    if (d / f"{model}_in.csv").exists():
        import numpy as np

        raw = read_csv(d / f"{model}_in.csv")
        args["input"] = np.array(list(zip(*raw.values())), dtype=[(n, float) for n in raw])
    if kind == "me":
        args.update(solver="CVode", relative_tolerance=1e-10)
    r = simulate_fmu(str(d / f"{model}.fmu"), fmi_type="CoSimulation" if kind == "cs" else "ModelExchange",
                     stop_time=stop_time, output_interval=STEP, output=names, **args)
    return {n: [float(x) for x in r[n]] for n in ("time", *names)}


def import_fmusim(kind, model, d, stop_time, fmusim, scratch):
    ref = read_csv(d / f"{model}_ref.csv")
    names = [n for n in ref if n != "time"]
    out = scratch / f"fmusim-{kind}-{model}.csv"
    cmd = [str(fmusim), "--interface-type", kind, "--stop-time", repr(stop_time), "--output-interval", repr(STEP),
           "--output-file", str(out)]
    if (d / f"{model}_in.csv").exists():
        cmd += ["--input-file", str(d / f"{model}_in.csv")]
    if kind == "me":
        cmd += ["--solver", "cvode", "--tolerance", "1e-10"]
    proc = subprocess.run([*cmd, str(d / f"{model}.fmu")], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"fmusim exit {proc.returncode}: {(proc.stdout + proc.stderr).strip()[-300:]}")
    r = read_csv(out)
    out.unlink()
    return {n: r[n] for n in ("time", *names)}


def largest_difference(result, ref, columns):
    """The largest |result - reference| over columns at the reference's times, and where."""
    times = {round(t / STEP): i for i, t in enumerate(result["time"])}
    worst, where = 0.0, ""
    for k, t in enumerate(ref["time"]):
        i = times.get(round(t / STEP))
        if i is None or abs(result["time"][i] - t) > 1e-9 * STEP:
            return math.inf, f"no result at t = {t!r} s"
        for n in columns:
            e = abs(result[n][i] - ref[n][k])
            if not e <= worst:  # NaN counts as the worst
                worst, where = (e if e == e else math.inf), f"{n} at t = {t!r} s"
    return worst, where


def check_result(out, kind, model, d, strict_columns, importer, importer_version, version, result):
    """Writes the results/ folder of one import and returns (passed, detail)."""
    from fmpy.cross_check.validate_vendor_repo import validate_cross_check_result

    rd = out / "results" / "2.0" / kind / PLATFORM / importer / importer_version / TOOL / version / model
    rd.mkdir(parents=True, exist_ok=True)
    for name in ("passed", "failed"):
        (rd / name).unlink(missing_ok=True)
    write_csv(rd / f"{model}_out.csv", result)
    ref = read_csv(d / f"{model}_ref.csv")
    columns = [n for n in ref if n != "time"]
    worst, where = largest_difference(result, ref, columns)
    (rd / "passed").write_text("")  # validate_cross_check_result compares only a result marked passed
    problems = validate_cross_check_result(str(rd))
    strict, _ = largest_difference(result, ref, strict_columns) if strict_columns else (0.0, "")
    ok = not problems and strict <= STRICT
    detail = "; ".join(problems) or (f"largest difference {worst:.3g} ({where})" if where else "largest difference 0")
    if strict_columns:
        detail += f", {'' if strict <= STRICT else 'NOT '}within {STRICT:g} in {', '.join(strict_columns)}"
    if not ok:
        (rd / "passed").unlink()
        (rd / "failed").write_text(detail + "\n")
    (rd / "README.md").write_text(f"# {model} imported by {importer} {importer_version}\n\n"
                                  f"{'passed' if ok else 'failed'}: {detail}.\n")
    return ok, detail


def main(argv=None):
    p = argparse.ArgumentParser(prog="fmu/crosscheck.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--build", type=pathlib.Path, default=HERE / "build", help="the FMU build folder (default fmu/build)")
    p.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out") / "fmu-crosscheck",
                   help="the folder to write (default out/fmu-crosscheck)")
    p.add_argument("--stop-time", type=float, default=1.0, help="StopTime of every model [s] (default 1)")
    p.add_argument("--fmusim", type=pathlib.Path, default=None, help="fmusim (default BUILD/fmusim/fmusim)")
    a = p.parse_args(argv)
    n = a.stop_time / STEP
    if not (math.isfinite(a.stop_time) and 0 < a.stop_time <= 2 and abs(n - round(n)) < 1e-9):
        p.error(f"--stop-time: must be a whole multiple of {STEP} s in (0, 2] (the rules cap a CSV file at 1 MB)")
    import fmpy
    from fmpy import read_model_description
    from fmpy.cross_check.validate_vendor_repo import validate_test_fmu

    fmusim = a.fmusim or a.build / "fmusim" / "fmusim"
    for need in (a.build / "flexarm_fmu_reference", a.build / "flexarm_closed_loop.fmu", fmusim):
        if not os.access(need, os.R_OK):
            print(f"fmu/crosscheck.py: {need} is missing: build the FMUs (cmake -S fmu -B fmu/build && "
                  "cmake --build fmu/build) and fmusim (scripts/setup.sh fmu)", file=sys.stderr)
            return 2
    version = read_model_description(str(a.build / "flexarm_closed_loop.fmu")).generationTool.split()[-1]
    words = subprocess.run([str(fmusim), "--version"], capture_output=True, text=True).stdout.split()  # fmusim 0.0.39 (x86_64-linux)
    fmusim_version = words[1] if len(words) > 1 else "unknown"
    shutil.rmtree(a.out, ignore_errors=True)
    a.out.mkdir(parents=True)
    rows, failures = [], 0
    for kind, model, d, strict in lay_out(a.out, a.build, version, a.stop_time):
        problems = validate_test_fmu(str(d))
        rows.append((kind, model, "fmus/ layout and files", "ok" if not problems else "; ".join(problems)))
        failures += bool(problems)
        for importer, iv, run in (("FMPy", fmpy.__version__, lambda: import_fmpy(kind, model, d, a.stop_time)),
                                  ("fmusim", fmusim_version, lambda: import_fmusim(kind, model, d, a.stop_time, fmusim, a.out))):
            try:
                ok, detail = check_result(a.out, kind, model, d, strict, importer, iv, version, run())
            except Exception as e:  # an importer that fails is a failed cross-check, said in the table
                ok, detail = False, f"{type(e).__name__}: {e}"
            rows.append((kind, model, f"{importer} {iv}", ("passed: " if ok else "FAILED: ") + detail))
            failures += not ok
    width = max(len(r[2]) for r in rows)
    for kind, model, what, verdict in rows:
        print(f"{kind}  {model:<10}  {what:<{width}}  {verdict}")
    print(f"{a.out}: {len(rows) - failures} of {len(rows)} checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

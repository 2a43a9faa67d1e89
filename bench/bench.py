"""make bench: the lesson's 24,000-step benchmark through each implementation, timed in one run.

Tables, each a set of ratios measured in the same run (the machine may be shared: read the ratios,
not the absolute times):
- against scipy's solve_ivp (RK45, rtol 1e-9) on the same ODE with a plain-Python right-hand side;
- a single run against the lesson's own C++ lab loop, compiled at bench time from the lesson text
  (bench/lab.py; skipped with a note where the text is absent), in interleaved rounds;
- the cost per call of a controller written in Python (flexarm.simulate(..., controller=fn));
- a sweep of 1,024 variants through flexarm.sweep against the same runs one by one in a Python loop;
- `flexarm run benchmark` on the command line with its plots against `--no-plots`, in interleaved rounds
  (wall and CPU time of the command, the spread over the rounds, the load beside them; target: with
  plots <= 2 s on a 2-core machine); `python bench/bench.py --cli` runs this row alone;
- the 7-joint Panda arm (spec/scenarios/core/panda_elastic.toml, 10 s, 50,000 RK4 steps) from Python,
  continuous and sampled at 1 kHz, against Pinocchio's own Python bindings inside scipy's solve_ivp on
  the same model and controller, and one controller update (regressor + law) timed in C++
  (skipped with a note when flexarm is built without Pinocchio or `pin` is missing); single-thread
  code on a shared machine, so compared by CPU time, wall time beside it.
- work against precision: the final-state error (against a DOP853 rtol 1e-13 reference) and CPU time
  of flexarm's fixed-step rk4 at several dt and of its error-controlled dopri5 (sim.integrator) at
  rtol 1e-4 ... 1e-10, on the benchmark and the Quanser flexible link, in interleaved rounds with the
  spread and the load; `python bench/bench.py --work-precision` runs this row alone;
- the same on the 7-joint Panda over 1 s, with pin + scipy solve_ivp (RK45, DOP853, LSODA, Radau) on
  the same closed loop beside flexarm, each row also as a ratio to pin + solve_ivp RK45 rtol 1e-6 of
  the same round (`python bench/bench.py --arm-work-precision` alone).
Writes bench/results/latest.json. `python bench/bench.py --arm` runs the arm rows alone, `--cli` the
command-line row alone, `--tables` the one-joint tables (implementations, single run, Python
controller, sweep) alone.
"""

from __future__ import annotations

import json
import os
import pathlib
import re
import shutil
import statistics
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "spec" / "tools"))
sys.path.insert(0, str(ROOT / "bench"))


def median_seconds(fn, repeats: int, warmup: int = 2) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def median_cpu_seconds(fn, repeats: int, warmup: int = 2) -> float:
    """Median CPU time of this thread: steadier than wall time while other processes share the cores."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.thread_time()
        fn()
        times.append(time.thread_time() - t0)
    return statistics.median(times)


def median_process_seconds(fn, repeats: int, warmup: int = 2) -> float:
    """Median CPU time of the process (all its threads)."""
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return statistics.median(times)


def bench_scipy(repeats: int = 3, **tolerances) -> tuple[float, dict]:
    import numpy as np
    from scipy.integrate import solve_ivp
    from scipy_model import rhs_factory

    sc = json.loads((ROOT / "spec" / "scenarios" / "json" / "benchmark.json").read_text())
    rhs, _ = rhs_factory(sc)
    x0 = sc["initial"]["state"] + [sc["initial"]["J_hat"], sc["initial"]["b_hat"]]
    t = np.arange(24001) * sc["sim"]["dt"]
    out = {}

    def run():
        out["sol"] = solve_ivp(rhs, (0.0, 12.0), x0, method="RK45", t_eval=t, **tolerances)

    sec = median_seconds(run, repeats=repeats, warmup=0)
    return sec, {"J_hat_final": float(out["sol"].y[4, -1]), "nfev": int(out["sol"].nfev)}


def _golden_J_hat() -> float:
    return json.loads((ROOT / "spec" / "golden" / "benchmark.json").read_text())["summary"]["J_hat_final"]


def bench_python(repeats: int = 50) -> tuple[float, dict]:
    import flexarm

    sc = flexarm.load_scenario()
    out = {}

    def run():
        out["r"] = flexarm.simulate(sc)

    sec = median_seconds(run, repeats=repeats, warmup=3)
    return sec, {"J_hat_final": out["r"].summary.J_hat_final}


def bench_cpp(repeats: int = 50) -> tuple[float, dict] | None:
    exe = ROOT / "cpp" / "build" / "flexarm-bench"
    if not exe.exists():
        return None
    line = subprocess.run([str(exe), str(repeats)], capture_output=True, text=True, check=True).stdout
    data = json.loads(line)
    return data["median_ms"] / 1e3, {}


def bench_java() -> tuple[float, dict] | None:
    jar = ROOT / "java" / "target" / "flexarm.jar"
    if not jar.exists() or not shutil.which("java"):
        return None
    p = subprocess.run(["java", "-cp", str(jar), "org.flexarm.bench.Benchmark"], capture_output=True, text=True)
    if p.returncode != 0:
        return None
    m = re.search(r"median ([0-9.]+) ms", p.stdout)
    return (float(m.group(1)) / 1e3, {}) if m else None


def _load() -> float:
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def _interleaved(fns: dict, rounds: int) -> dict:
    """Each timer's seconds over `rounds` rounds that run every timer once in turn (load drifts alike
    for all): median, min and max, and the per-round ratio of each to the first (median, min, max),
    with the load average before each round."""
    names = list(fns)
    per = {n: [] for n in names}
    loads = []
    for _ in range(rounds):
        loads.append(_load())
        for n in names:
            per[n].append(fns[n]())
    first = names[0]
    ratios = {n: [a / b for a, b in zip(per[n], per[first])] for n in names}
    return {"rounds": rounds, "seconds": per, "median_s": {n: statistics.median(v) for n, v in per.items()},
            "min_s": {n: min(v) for n, v in per.items()}, "max_s": {n: max(v) for n, v in per.items()},
            "ratio_to_first": {n: statistics.median(v) for n, v in ratios.items()},
            "ratio_min": {n: min(v) for n, v in ratios.items()}, "ratio_max": {n: max(v) for n, v in ratios.items()},
            "load_average": {"min": min(loads), "max": max(loads)}}


def _spread(res: dict, name: str, invert: bool = False, digits: int = 2) -> str:
    """'median (min-max)' of the ratio to the first timer (of first/this when invert: "times faster")."""
    m, lo, hi = res["ratio_to_first"][name], res["ratio_min"][name], res["ratio_max"][name]
    if invert:
        m, lo, hi = 1.0 / m, 1.0 / hi, 1.0 / lo
    return f"{m:.{digits}f}x ({lo:.{digits}f}-{hi:.{digits}f})"


def _load_text(res: dict) -> str:
    la = res["load_average"]
    return f"{res['rounds']} interleaved rounds, load average {la['min']:.1f} to {la['max']:.1f}"


def bench_single_run(rounds: int = 7) -> tuple[list, list[str]]:
    """A single benchmark run against the lesson's C++ lab loop (target: the Python API <= 0.7x)."""
    import flexarm
    from flexarm import _core

    import lab

    notes = []
    compiled, note = lab.open_lab()
    if compiled is None:
        return [], [note]
    sc = flexarm.load_scenario()
    d = sc.to_dict()
    with compiled:
        notes.append(compiled.note)
        first = compiled.time(5)
        timers = {"lesson's C++ lab loop (baseline)": lambda: compiled.time(15)["loop_cpu_ms"] / 1e3,
                  "flexarm.simulate (Python API, trace)": lambda: median_cpu_seconds(lambda: flexarm.simulate(sc), 15, 2),
                  "flexarm summary only (simulate_batch of 1)":
                      lambda: median_cpu_seconds(lambda: _core.simulate_batch([d], 1), 15, 2)}
        res = _interleaved(timers, rounds)
    rows = [(name, res["median_s"][name], res["ratio_to_first"][name], res["ratio_min"][name], res["ratio_max"][name])
            for name in timers]
    notes.append(_load_text(res))
    notes.append(f"lab's main() with its CSV output: {first['main_cpu_ms']:.1f} ms CPU; lab J_hat(t_f + dt) = "
                 f"{first['J_hat_final']:.6f} (one extra step), RMS {first['rms_error']:.6f}")
    return rows, notes


def bench_python_controller() -> dict:
    """Cost per call of a control law written in Python, in the sampled loop (T = 1 ms)."""
    import flexarm

    sc = flexarm.load_scenario(None, {"controller.sample_period": 1e-3})
    c, a, p = sc.controller, sc.adaptation, sc.plant
    T, (J_lo, J_hi), (b_lo, b_hi) = c.sample_period, a.J_bounds, a.b_bounds

    def law(t, meas, ref, state):  # the lesson's two-loop adaptive law (section 5), sampled
        J_hat, b_hat = (sc.initial.J_hat, sc.initial.b_hat) if state is None else state
        q, q_dot, theta, theta_dot = meas
        e, e_dot = q - ref[0], q_dot - ref[1]
        q_dot_r, q_ddot_r = ref[1] - c.lambda_ * e, ref[2] - c.lambda_ * e_dot
        s = q_dot - q_dot_r
        tau_d = J_hat * q_ddot_r + b_hat * q_dot_r - c.k_s * s
        u = p.stiffness * (theta - q) - c.k_pm * (theta - q - tau_d / p.stiffness) - c.k_dm * (theta_dot - q_dot_r)
        rJ, rb = -a.gamma_J * q_ddot_r * s, -a.gamma_b * q_dot_r * s
        rJ = 0.0 if (J_hat <= J_lo and rJ < 0) or (J_hat >= J_hi and rJ > 0) else rJ
        rb = 0.0 if (b_hat <= b_lo and rb < 0) or (b_hat >= b_hi and rb > 0) else rb
        return u, (min(max(J_hat + T * rJ, J_lo), J_hi), min(max(b_hat + T * rb, b_lo), b_hi))

    calls = round(sc.sim.t_final / T)

    def timed(fn):
        def once():
            t0 = time.thread_time()
            fn()
            return time.thread_time() - t0
        return once

    flexarm.simulate(sc, controller=law)  # warm-up
    res = _interleaved({"built in": timed(lambda: flexarm.simulate(sc)),
                        "own": timed(lambda: flexarm.simulate(sc, controller=law)),
                        "noop": timed(lambda: flexarm.simulate(sc, controller=lambda t, m, r, s: (0.0, s)))}, 5)
    own, builtin, noop = (res["median_s"][k] for k in ("own", "built in", "noop"))
    ref = flexarm.simulate(sc).summary.rms_error
    mine = flexarm.simulate(sc, controller=law).summary.rms_error
    return {"calls": calls, "own_s": own, "builtin_s": builtin, "noop_s": noop,
            "per_call_us": (own - builtin) / calls * 1e6, "loop_per_call_us": (noop - builtin) / calls * 1e6,
            "rms_error_own_minus_builtin": mine - ref, "rounds": res}


def bench_sweep(n_side: int = 32, rounds: int = 5) -> dict:
    """1,024 variants of the benchmark (32 stiffnesses x 32 outer gains) through flexarm.sweep, and
    the same runs one by one through flexarm.simulate in a Python loop, in interleaved rounds (wall
    time; the loop is the first timer, so each ratio is loop / this = "times faster")."""
    import tempfile

    import flexarm
    from flexarm.sweep import Sweep, run_sweep

    sw = Sweep(None, grid={"plant.stiffness": {"linspace": [20.0, 60.0, n_side]},
                           "controller.k_s": {"linspace": [2.0, 8.0, n_side]}})
    n = len(sw)
    variants = sw.variants()
    scenarios = [sw.scenario.with_overrides(v) for v in variants]
    out = {"variants": n, "cpus": os.cpu_count()}
    keep, cpu = {}, {"loop": [], "sweep": []}

    def wall(name, fn):
        def once():
            t0, c0 = time.perf_counter(), time.process_time()
            keep[name] = fn()
            if name in cpu:
                cpu[name].append(time.process_time() - c0)
            return time.perf_counter() - t0
        return once

    run_sweep(sw, progress=False)  # warm-up: the thread pool and the first imports
    flexarm.simulate(scenarios[0])
    with tempfile.TemporaryDirectory() as tmp:
        res = _interleaved({
            "loop": wall("loop", lambda: [flexarm.simulate(s).summary.rms_error for s in scenarios]),
            "sweep": wall("sweep", lambda: run_sweep(sw, progress=False)),
            # a new folder each round: a sweep into a folder that holds its results resumes, running nothing
            "parquet": wall("parquet", lambda: run_sweep(sw, pathlib.Path(tempfile.mkdtemp(dir=tmp)) / "s", progress=False)),
            "one thread": wall("one thread", lambda: run_sweep(sw, threads=1, progress=False))}, rounds)
    out["rounds"] = res
    out["sweep_s"], out["loop_s"] = res["median_s"]["sweep"], res["median_s"]["loop"]
    out["sweep_parquet_s"], out["sweep_one_thread_s"] = res["median_s"]["parquet"], res["median_s"]["one thread"]
    out["sweep_cpu_s"], out["loop_cpu_s"] = statistics.median(cpu["sweep"]), statistics.median(cpu["loop"])
    t0 = time.perf_counter()
    for v in variants[: n // 8]:
        flexarm.simulate(sw.scenario, **{k.replace(".", "__"): x for k, x in v.items()})
    out["loop_with_overrides_s"] = (time.perf_counter() - t0) * 8
    rms = keep["sweep"].column("rms_error").to_pylist()
    out["max_rms_difference"] = max(abs(a - b) for a, b in zip(rms, keep["loop"]))
    out["speedup"] = 1.0 / res["ratio_to_first"]["sweep"]
    out["speedup_min"], out["speedup_max"] = 1.0 / res["ratio_max"]["sweep"], 1.0 / res["ratio_min"]["sweep"]
    out["cpu_ratio"] = out["loop_cpu_s"] / out["sweep_cpu_s"]
    return out


def bench_cli_run(rounds: int = 7) -> dict:
    """`flexarm run benchmark` as a user runs it (a new interpreter each time), with its plots and with
    --no-plots, in interleaved rounds so that a change of load hits both alike. Each command's wall time
    and CPU time (its own and its children's, from the OS); median and spread (min, max) over the rounds.
    The commands run the flexarm this interpreter imports."""
    import resource
    import tempfile

    kinds = {"with plots": [], "--no-plots": []}
    per = {k: {"wall_s": [], "cpu_s": []} for k in kinds}
    loads = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(rounds + 1):  # the first round warms the file cache and is not counted
            for kind in kinds:
                cmd = [sys.executable, "-m", "flexarm", "run", "benchmark", "--out", str(pathlib.Path(tmp) / kind.strip("-"))]
                if kind == "--no-plots":
                    cmd.append("--no-plots")
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
                wall = time.perf_counter() - t0
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                if i:
                    per[kind]["wall_s"].append(wall)
                    per[kind]["cpu_s"].append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
            if i and hasattr(os, "getloadavg"):
                loads.append(os.getloadavg()[0])
    out = {"rounds": rounds, "load_average": {"min": min(loads, default=float("nan")), "max": max(loads, default=float("nan"))}}
    for kind, v in per.items():
        out[kind] = {m: {"median": statistics.median(x), "min": min(x), "max": max(x)} for m, x in v.items()}
    out["plots_wall_s"] = statistics.median(a - b for a, b in zip(per["with plots"]["wall_s"], per["--no-plots"]["wall_s"]))
    out["plots_cpu_s"] = statistics.median(a - b for a, b in zip(per["with plots"]["cpu_s"], per["--no-plots"]["cpu_s"]))
    return out


def print_cli_run(c: dict) -> None:
    print(f"\n`flexarm run benchmark` from the command line ({c['rounds']} interleaved rounds; load average "
          f"{c['load_average']['min']:.1f} to {c['load_average']['max']:.1f}; target with plots <= 2 s on 2 idle cores):")
    for kind in ("with plots", "--no-plots"):
        w, u = c[kind]["wall_s"], c[kind]["cpu_s"]
        print(f"  {kind:<12} wall {w['median']:6.2f} s (min {w['min']:.2f}, max {w['max']:.2f})   "
              f"CPU {u['median']:6.2f} s (min {u['min']:.2f}, max {u['max']:.2f})")
    print(f"  the plots' share: {c['plots_wall_s']:.2f} s wall, {c['plots_cpu_s']:.2f} s CPU (median per-round difference)")


_FINAL = ("q_final", "q_dot_final", "theta_final", "theta_dot_final", "J_hat_final", "b_hat_final")


def _final_error(s, ref) -> float:
    """max_i |x_i - x_ref,i| / (1 + |x_ref,i|) over the final state the summary reports."""
    return max(abs(getattr(s, k) - ref[k]) / (1.0 + abs(ref[k])) for k in _FINAL)


def bench_work_precision(rounds: int = 5) -> dict:
    """Work against precision on the benchmark (12 s) and the Quanser flexible link (12 s): each
    configuration's final-state error against a tight reference and its CPU time (this thread, the whole
    flexarm.simulate call), median and spread over interleaved rounds. The reference is flexarm's dopri5 at
    rtol 1e-13; on the benchmark it is checked against scipy's DOP853 at rtol 1e-13 on the independent
    right-hand side of spec/tools/scipy_model.py, on the link against rk4 at dt = 2.5e-5."""
    import numpy as np
    from scipy.integrate import solve_ivp
    from scipy_model import rhs_factory

    import flexarm

    out = {"rounds": rounds, "cases": {}}
    loads = []
    for case, name in (("benchmark", "benchmark"), ("Quanser flexible link", "quanser_flexible_link")):
        base = flexarm.load_scenario(name)
        dt0 = base.sim.dt

        def scenario(integrator, dt, rtol=1e-6):
            return flexarm.load_scenario(name, {"sim.integrator": integrator, "sim.dt": dt, "sim.rtol": rtol,
                                                "sim.atol": rtol * 1e-3})

        ref_run = flexarm.simulate(scenario("dopri5", dt0, 1e-13)).summary
        ref = {k: getattr(ref_run, k) for k in _FINAL}
        check = {}
        if name == "benchmark":
            sc = json.loads((ROOT / "spec" / "scenarios" / "json" / "benchmark.json").read_text())
            rhs, _ = rhs_factory(sc)
            x0 = sc["initial"]["state"] + [sc["initial"]["J_hat"], sc["initial"]["b_hat"]]
            sol = solve_ivp(rhs, (0.0, sc["sim"]["t_final"]), x0, method="DOP853", rtol=1e-13, atol=1e-16)
            check["scipy DOP853 rtol 1e-13"] = max(abs(v - ref[k]) / (1.0 + abs(ref[k])) for k, v in zip(_FINAL, sol.y[:, -1]))
        else:
            check["flexarm rk4 dt 2.5e-5"] = _final_error(flexarm.simulate(scenario("rk4", 2.5e-5)).summary, ref)
        configs = {}
        for dt in (1e-3, 5e-4, 2.5e-4, 1e-4):
            try:
                configs[f"rk4 dt {dt:g}"] = scenario("rk4", dt)
            except flexarm.ScenarioError:  # dt does not resolve the elastic mode
                pass
        for e in range(4, 11):
            configs[f"dopri5 rtol 1e-{e} (dt {dt0:g})"] = scenario("dopri5", dt0, 10.0 ** -e)
        for e in range(4, 11):
            try:
                configs[f"dopri5 rtol 1e-{e} (dt {10 * dt0:g})"] = scenario("dopri5", 10 * dt0, 10.0 ** -e)
            except flexarm.ScenarioError:
                pass
        for label in list(configs):  # the link checks dt against its highest mode when the run starts
            try:
                flexarm.simulate(configs[label])
            except flexarm.ScenarioError:
                del configs[label]
        times = {k: [] for k in configs}
        errors, evals = {}, {}
        for i in range(rounds + 1):  # the first round warms up and is not counted
            if i and hasattr(os, "getloadavg"):
                loads.append(os.getloadavg()[0])
            for label, sc in configs.items():
                t0 = time.thread_time()
                r = flexarm.simulate(sc)
                t1 = time.thread_time()
                if i:
                    times[label].append(t1 - t0)
                errors[label] = _final_error(r.summary, ref)
                evals[label] = r.summary.derivative_evaluations or 4 * r.summary.steps
        out["cases"][case] = {"reference": f"flexarm dopri5 rtol 1e-13, atol 1e-16 (dt {dt0:g})", "reference_check": check,
                              "rows": [{"configuration": k, "final_state_error": errors[k], "evaluations": evals[k],
                                        "cpu_s": {"median": statistics.median(v), "min": min(v), "max": max(v)}}
                                       for k, v in times.items()]}
    out["load_average"] = {"min": min(loads, default=float("nan")), "max": max(loads, default=float("nan"))}
    return out


def print_work_precision(wp: dict) -> None:
    print(f"\nwork against precision, 12 s runs ({wp['rounds']} interleaved rounds, CPU time of flexarm.simulate; "
          f"load average {wp['load_average']['min']:.1f} to {wp['load_average']['max']:.1f}):")
    for case, c in wp["cases"].items():
        checks = ", ".join(f"{k} {v:.1e}" for k, v in c["reference_check"].items())
        print(f"  {case}: final-state error against {c['reference']} (it differs from {checks})")
        print(f"    {'configuration':<32} {'error':>9} {'evaluations':>12} {'CPU median':>11} {'(min, max)':>18}")
        for r in c["rows"]:
            t = r["cpu_s"]
            print(f"    {r['configuration']:<32} {r['final_state_error']:>9.1e} {r['evaluations']:>12,} "
                  f"{t['median'] * 1e3:>8.2f} ms ({t['min'] * 1e3:.2f}, {t['max'] * 1e3:.2f})")


PANDA = ROOT / "spec" / "scenarios" / "core" / "panda_elastic.toml"


def _pin_closed_loop(sc):
    """The n-joint two-loop adaptive loop written against Pinocchio's Python bindings, as a user
    would without flexarm: the right-hand side of the whole state [q, v, theta, theta_dot, a_hat]
    for scipy. The same model, regressor (two regressor calls) and law as docs/arm.md."""
    import numpy as np
    import pinocchio as pin

    from flexarm import _pinocchio

    a, c, ad, ref = sc.arm, sc.controller, sc.adaptation, sc.reference
    full = pin.buildModelFromUrdf(_pinocchio.locate_urdf(a.urdf))
    locked = [full.getJointId(j.strip()) for j in a.locked_joints.split(",") if j.strip()]
    model = pin.buildReducedModel(full, locked, pin.neutral(full)) if locked else full
    model.gravity.linear = np.array([0.0, 0.0, -a.gravity])
    model.armature[:] = 0.0
    weightless = model.copy()
    weightless.gravity.linear = np.zeros(3)
    data = model.createData()
    n = model.nv
    K, Jm = np.array(a.stiffness), np.array(a.motor_inertia)
    D = np.array(a.joint_damping) if a.joint_damping else np.zeros(n)
    Bm = np.array(a.motor_damping) if a.motor_damping else np.zeros(n)
    Bl = np.array(a.link_damping) if a.link_damping else np.array(model.damping)
    kpm = np.array(a.k_pm) if a.k_pm else np.full(n, c.k_pm)
    kdm = np.array(a.k_dm) if a.k_dm else np.full(n, c.k_dm)
    off = np.array(a.reference_offset) if a.reference_offset else np.zeros(n)
    scale = np.array(a.reference_scale) if a.reference_scale else np.ones(n)
    pi = np.concatenate([model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)])
    gamma = np.concatenate([np.full(10 * n, ad.gamma_J), np.full(n, ad.gamma_b)])
    lo = np.full(11 * n, -np.inf)
    for j in range(n):
        lo[[10 * j, 10 * j + 4, 10 * j + 6, 10 * j + 9]] = 0.0
    lo[10 * n:] = 0.0
    amp, w, ph = np.array(ref.amplitudes), np.array(ref.frequencies), np.array(ref.phases or [0.0] * len(ref.amplitudes))
    q0 = np.array(a.initial_q) if a.initial_q else np.zeros(n)
    th0 = q0 + pin.computeGeneralizedGravity(model, data, q0) / K
    x0 = np.concatenate([q0, np.zeros(n), th0, np.zeros(n), a.estimate_scale * np.concatenate([pi, Bl])])
    zero = np.zeros(n)

    def rhs(t, x):
        q, v, th, thd, est = x[:n], x[n:2 * n], x[2 * n:3 * n], x[3 * n:4 * n], x[4 * n:]
        arg = w * t + ph
        r, rd, rdd = ref.offset + amp @ np.sin(arg), (amp * w) @ np.cos(arg), -(amp * w * w) @ np.sin(arg)
        e = q - (off + scale * r)
        vr = scale * rd - c.lambda_ * e
        ar = scale * rdd - c.lambda_ * (v - scale * rd)
        s = v - vr
        Y = pin.computeJointTorqueRegressor(model, data, q, 0.5 * (v + vr), ar).copy()
        Y -= pin.computeJointTorqueRegressor(weightless, data, q, 0.5 * (v - vr), zero)
        tau_d = Y @ est[:10 * n] + est[10 * n:] * vr - c.k_s * s
        u = K * (th - q) - kpm * (th - q - tau_d / K) - kdm * (thd - vr)
        rate = np.concatenate([-gamma[:10 * n] * (Y.T @ s), -gamma[10 * n:] * vr * s])
        rate[(est <= lo) & (rate < 0)] = 0.0
        tau_s = K * (th - q) + D * (thd - v)
        qdd = pin.aba(model, data, q, v, tau_s - Bl * v)
        return np.concatenate([v, qdd, thd, (u - Bm * thd - tau_s) / Jm, rate])

    return rhs, x0, n


def _arm_final_state(res, n: int):
    """The final state of a flexarm arm run in the order of _pin_closed_loop's x: q, q', theta, theta', a_hat."""
    import numpy as np

    from flexarm import arm

    parts = [arm.joint_array(res, s)[-1] for s in ("q", "q_dot", "theta", "theta_dot")]
    return np.concatenate(parts + [np.array([res.columns[c][-1] for c in res.columns if "_hat_" in c])])


def bench_arm_work_precision(rounds: int = 5, t_final: float = 1.0) -> tuple[dict | None, str]:
    """Work against precision on the 7-joint Panda (spec/scenarios/core/panda_elastic.toml over a short
    horizon, t_final): flexarm rk4 at several dt and dopri5 at rtol 1e-4 ... 1e-10 (the whole
    flexarm.simulate call, trace included), and pin + scipy solve_ivp (RK45, DOP853, LSODA, Radau; the
    right-hand side of _pin_closed_loop, Pinocchio's Python bindings with the same law, no t_eval: the
    solver's own steps only) at rtol 1e-4 ... 1e-10 (Radau 1e-4, 1e-6, 1e-8), atol = 1e-3 rtol. Final-state error (the whole state
    of 105 entries, max_i |x_i - x_ref,i| / (1 + |x_ref,i|)) against flexarm dopri5 at rtol 1e-13, checked
    against scipy's DOP853 at rtol 1e-13 on the Pinocchio right-hand side. CPU time of the process over
    `rounds` interleaved rounds (one more to warm up), each row's time also as a ratio to the baseline
    pin + solve_ivp RK45 rtol 1e-6 of the same round."""
    import numpy as np

    import flexarm
    from flexarm import arm

    if not arm.available:
        return None, "skipped: the Panda work-precision rows (flexarm built without Pinocchio)"
    try:
        import pinocchio  # noqa: F401
        from scipy.integrate import solve_ivp
    except ImportError as e:
        return None, f"skipped: the Panda work-precision rows ({e})"

    def scenario(integrator, dt, rtol=1e-6):
        return flexarm.load_scenario(PANDA, {"sim.t_final": t_final, "sim.integrator": integrator, "sim.dt": dt,
                                             "sim.rtol": rtol, "sim.atol": rtol * 1e-3})

    base = scenario("rk4", flexarm.load_scenario(PANDA).sim.dt)
    dt0 = base.sim.dt
    rhs, x0, n = _pin_closed_loop(base)
    ref = _arm_final_state(flexarm.simulate(scenario("dopri5", dt0, 1e-13)), n)

    def error(x):
        return float(np.max(np.abs(x - ref) / (1.0 + np.abs(ref))))

    if error(x0) == 0.0:
        raise RuntimeError("the Panda does not move from x0")
    check = {}
    sol = solve_ivp(rhs, (0.0, t_final), x0, method="DOP853", rtol=1e-13, atol=1e-16)
    check["pin + scipy DOP853 rtol 1e-13"] = error(sol.y[:, -1])
    check["flexarm rk4 dt 2.5e-5"] = error(_arm_final_state(flexarm.simulate(scenario("rk4", 2.5e-5)), n))

    flex, scipy_rows = {}, {}
    for dt in (5e-4, dt0, 1e-4, 5e-5):
        try:
            flex[f"flexarm rk4 dt {dt:g}"] = scenario("rk4", dt)
        except flexarm.ScenarioError:  # dt does not resolve the fastest elastic mode
            pass
    grids = [dt0] + [g for g in (5e-4,) if g > dt0]
    for g in grids:
        for e in range(4, 11):
            try:
                flex[f"flexarm dopri5 rtol 1e-{e} (dt {g:g})"] = scenario("dopri5", g, 10.0 ** -e)
            except flexarm.ScenarioError:
                break
    for method in ("RK45", "DOP853", "LSODA", "Radau"):
        # Radau (implicit, a finite-difference Jacobian of 105 columns) takes 2 to 18 s a run at 1e-4 ... 1e-8
        # on a shared 2-core machine (1 s horizon), more at 1e-10: every other decade to 1e-8
        for e in (range(4, 9, 2) if method == "Radau" else range(4, 11)):
            scipy_rows[f"pin + solve_ivp {method} rtol 1e-{e}"] = (method, 10.0 ** -e)
    baseline = "pin + solve_ivp RK45 rtol 1e-6"

    def run_flex(sc):
        return lambda: _arm_final_state(flexarm.simulate(sc), n)

    def run_scipy(method, rtol):
        def go():
            s = solve_ivp(rhs, (0.0, t_final), x0, method=method, rtol=rtol, atol=rtol * 1e-3)
            go.nfev = int(s.nfev)
            if s.status != 0:
                raise RuntimeError(f"solve_ivp {method} rtol {rtol:g}: {s.message}")
            return s.y[:, -1]
        return go

    fns = {baseline: run_scipy("RK45", 1e-6)}
    fns.update({k: run_flex(sc) for k, sc in flex.items()})
    fns.update({k: run_scipy(*v) for k, v in scipy_rows.items() if k != baseline})
    times = {k: [] for k in fns}
    errors, loads = {}, []
    for i in range(rounds + 1):  # the first round warms up and is not counted
        if i and hasattr(os, "getloadavg"):
            loads.append(os.getloadavg()[0])
        for label, fn in fns.items():
            c0 = time.process_time()
            x = fn()
            c1 = time.process_time()
            if i:
                times[label].append(c1 - c0)
            errors[label] = error(x)
    evals = {}
    for k, sc in flex.items():
        s = flexarm.simulate(sc).summary
        evals[k] = s.derivative_evaluations or 4 * s.steps
    for k, fn in fns.items():
        if hasattr(fn, "nfev"):
            evals[k] = fn.nfev
    base_t = times[baseline]
    rows = []
    for k, v in times.items():
        r = [b / a for a, b in zip(v, base_t)]
        rows.append({"configuration": k, "final_state_error": errors[k], "evaluations": evals.get(k),
                     "cpu_s": {"median": statistics.median(v), "min": min(v), "max": max(v)},
                     "baseline_over_this": {"median": statistics.median(r), "min": min(r), "max": max(r)}})

    def best(prefix, tol):
        ok = [r for r in rows if r["configuration"].startswith(prefix) and r["final_state_error"] <= tol]
        return min(ok, key=lambda r: r["cpu_s"]["median"]) if ok else None

    matched = []
    for e in range(4, 11):
        tol = 10.0 ** -e
        f, p = best("flexarm", tol), best("pin", tol)
        m = {"error_at_most": tol, "flexarm": f and f["configuration"], "pin_solve_ivp": p and p["configuration"]}
        if f and p:
            r = [b / a for a, b in zip(times[f["configuration"]], times[p["configuration"]])]
            m["pin_over_flexarm"] = {"median": statistics.median(r), "min": min(r), "max": max(r)}
        matched.append(m)
    return {"t_final": t_final, "dt": dt0, "rounds": rounds, "baseline": baseline,
            "reference": f"flexarm dopri5 rtol 1e-13, atol 1e-16 (dt {dt0:g})", "reference_check": check,
            "load_average": {"min": min(loads, default=float("nan")), "max": max(loads, default=float("nan"))},
            "rows": rows, "matched_error": matched}, ""


def print_arm_work_precision(wp: dict) -> None:
    checks = ", ".join(f"{k} {v:.1e}" for k, v in wp["reference_check"].items())
    print(f"\n7-joint Panda, work against precision over {wp['t_final']:g} s ({wp['rounds']} interleaved rounds, CPU time "
          f"of the process; load average {wp['load_average']['min']:.1f} to {wp['load_average']['max']:.1f}):")
    print(f"  final-state error against {wp['reference']} (it differs from {checks})")
    print(f"  {'configuration':<40} {'error':>9} {'evaluations':>12} {'CPU median':>11} {'(min, max)':>20} "
          f"{'baseline/this':>14} {'(min, max)':>14}")
    for r in wp["rows"]:
        t, b = r["cpu_s"], r["baseline_over_this"]
        ev = f"{r['evaluations']:,}" if r["evaluations"] is not None else ""
        print(f"  {r['configuration']:<40} {r['final_state_error']:>9.1e} {ev:>12} {t['median'] * 1e3:>8.1f} ms "
              f"({t['min'] * 1e3:.1f}, {t['max'] * 1e3:.1f}) {b['median']:>13.2f}x ({b['min']:.2f}, {b['max']:.2f})")
    print(f"  at matched error (the cheapest row of each side that reaches it; baseline {wp['baseline']}):")
    for m in wp["matched_error"]:
        if "pin_over_flexarm" in m:
            r = m["pin_over_flexarm"]
            print(f"    error <= {m['error_at_most']:.0e}: {m['pin_solve_ivp']} / {m['flexarm']} = {r['median']:.1f}x "
                  f"({r['min']:.1f}, {r['max']:.1f})")
        else:
            print(f"    error <= {m['error_at_most']:.0e}: flexarm {m['flexarm']}, pin + solve_ivp {m['pin_solve_ivp']}")


def bench_arm() -> tuple[dict | None, str]:
    import flexarm
    from flexarm import arm

    if not arm.available:
        return None, "skipped: the 7-joint arm (flexarm built without Pinocchio)"
    sc = flexarm.load_scenario(PANDA)
    out = {"steps": sc.sim.steps, "t_final": sc.sim.t_final, "dt": sc.sim.dt}
    res = {}

    def continuous():
        res["c"] = flexarm.simulate(sc)

    def sampled():
        res["s"] = flexarm.simulate(sc, controller__sample_period=1e-3)

    # Single-thread code on a shared machine: compared by the process's CPU time (every thread's, so
    # a BLAS thread numpy starts counts too), with wall time beside it; interleaved rounds, the
    # solve_ivp loop first, so each ratio is its time / flexarm's.
    a = sc.arm
    locked = [j.strip() for j in a.locked_joints.split(",") if j.strip()]
    per, _ = arm._pinocchio.control_update_seconds(a.urdf, locked, a.gravity, list(a.stiffness), list(a.motor_inertia), 20000)
    out["control_update_us"] = per * 1e6
    timers, walls = {}, {}

    def cpu(name, fn):
        def once():
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            walls.setdefault(name, []).append(time.perf_counter() - t0)
            return time.process_time() - c0
        return once

    try:
        import pinocchio  # noqa: F401
        from scipy.integrate import solve_ivp
        import numpy as np

        rhs, x0, n = _pin_closed_loop(sc)
        grid = np.arange(round(sc.sim.t_final / 1e-3) + 1) * 1e-3

        def scipy_run():
            res["scipy"] = solve_ivp(rhs, (0.0, sc.sim.t_final), x0, method="RK45", rtol=1e-6, atol=1e-9, t_eval=grid)

        timers["pin + solve_ivp"] = cpu("pin + solve_ivp", scipy_run)
        note = ""
    except ImportError as e:
        note = f"skipped: the solve_ivp baseline ({e})"
    timers["continuous"] = cpu("continuous", continuous)
    timers["sampled"] = cpu("sampled", sampled)
    pd = _arm_pd_loop(sc)
    timers.update(pd or {})
    continuous()  # warm-up
    rounds = _interleaved(timers, 5)
    out["vs_plain_pd"] = {}
    for name in pd or {}:
        kind = name.rsplit(", ", 1)[1]
        r = [a / b for a, b in zip(rounds["seconds"][kind], rounds["seconds"][name])]
        out["vs_plain_pd"][name] = {"median": statistics.median(r), "min": min(r), "max": max(r)}
    out["rounds"] = rounds
    out["continuous_s"], out["sampled_1khz_s"] = rounds["median_s"]["continuous"], rounds["median_s"]["sampled"]
    out["continuous_wall_s"] = statistics.median(walls["continuous"])
    out["sampled_1khz_wall_s"] = statistics.median(walls["sampled"])
    out["continuous_rms_error"] = res["c"].summary.rms_error
    out["sampled_rms_error"] = res["s"].summary.rms_error
    if note:
        return out, note
    sol = res["scipy"]
    out["scipy_s"] = rounds["median_s"]["pin + solve_ivp"]
    out["scipy_wall_s"] = statistics.median(walls["pin + solve_ivp"])
    out["scipy_nfev"] = int(sol.nfev)
    q = arm.joint_array(res["c"], "q")
    out["scipy_max_q_difference"] = float(np.max(np.abs(sol.y[:n, -1] - q[-1])))
    out["speedup_continuous"] = 1.0 / rounds["ratio_to_first"]["continuous"]
    out["speedup_sampled"] = 1.0 / rounds["ratio_to_first"]["sampled"]
    return out, ""


def _arm_pd_loop(sc):
    """Timers of the plain-PD loop on Pinocchio (cpp/bench/arm_pd_loop.cpp, built by make bench) on the
    scenario's plant, continuous and sampled at 1 kHz: each returns the CPU seconds of one run of its
    loop (the program's own clock, so neither its start nor the URDF's parsing counts). None when it is
    not built."""
    import numpy as np

    from flexarm import _pinocchio

    exe = ROOT / "cpp" / "build" / "flexarm-arm-pd-loop"
    if not exe.exists():
        print("skipped: the plain-PD Pinocchio loop (make bench builds cpp/build/flexarm-arm-pd-loop)", file=sys.stderr)
        return None
    a, c, ref = sc.arm, sc.controller, sc.reference
    n = len(a.stiffness)

    def per_joint(v, default):
        return list(v) if v else [default] * n

    args = {"urdf": _pinocchio.locate_urdf(a.urdf), "locked": [j.strip() for j in a.locked_joints.split(",") if j.strip()],
            "gravity": a.gravity, "K": list(a.stiffness), "D": per_joint(a.joint_damping, 0.0), "J_m": list(a.motor_inertia),
            "b_m": per_joint(a.motor_damping, 0.0), "b_l": list(a.link_damping or []),
            "k_pm": per_joint(a.k_pm, c.k_pm), "k_dm": per_joint(a.k_dm, c.k_dm), "q0": per_joint(a.initial_q, 0.0),
            "offset": per_joint(a.reference_offset, 0.0), "scale": per_joint(a.reference_scale, 1.0),
            "amplitudes": list(ref.amplitudes), "frequencies": list(ref.frequencies),
            "phases": list(ref.phases or [0.0] * len(ref.amplitudes)), "ref_offset": ref.offset,
            "dt": sc.sim.dt, "steps": sc.sim.steps, "repeats": 1}

    def timer(sample_steps, gravity):
        def once():
            p = subprocess.run([str(exe), json.dumps({**args, "sample_steps": sample_steps, "gravity_feedforward": gravity})],
                               capture_output=True, text=True, check=True)
            res = json.loads(p.stdout)
            assert res["finite"] and np.all(np.isfinite(res["q_final"])), "the plain-PD loop diverged"
            return res["cpu_s"][0]
        return once

    m = round(1e-3 / sc.sim.dt)
    return {"plain PD + gravity, continuous": timer(0, True), "plain PD + gravity, sampled": timer(m, True),
            "plain PD, continuous": timer(0, False), "plain PD, sampled": timer(m, False)}


def run_arm_rows() -> dict | None:
    """The 7-joint arm rows: measured and printed."""
    am, note = bench_arm()
    if note:
        print(note, file=sys.stderr)
    if am:
        print(f"\n7-joint Panda arm, {am['t_final']:g} s at dt = {am['dt']:g} ({am['steps']} RK4 steps), from Python "
              "(CPU time of the process; wall time in brackets):")
        print(f"  flexarm, controller continuous  {am['continuous_s']:8.3f} s  ({am['continuous_wall_s']:.3f} s)")
        print(f"  flexarm, controller at 1 kHz    {am['sampled_1khz_s']:8.3f} s  ({am['sampled_1khz_wall_s']:.3f} s)")
        if "scipy_s" in am:
            print(f"  pin + scipy solve_ivp (RK45, rtol 1e-6, atol 1e-9, {am['scipy_nfev']} evaluations) {am['scipy_s']:8.3f} s "
                  f"({am['scipy_wall_s']:.3f} s): "
                  f"its time / flexarm's {_spread(am['rounds'], 'continuous', invert=True)} continuous, "
                  f"{_spread(am['rounds'], 'sampled', invert=True)} sampled; "
                  f"final q differs by {am['scipy_max_q_difference']:.1e} rad")
        print(f"  ({_load_text(am['rounds'])})")
        if am.get("vs_plain_pd"):
            print("  a plain motor PD loop on Pinocchio in C++ (cpp/bench/arm_pd_loop.cpp: pinocchio::aba, RK4, no regressor; "
                  "+ gravity: g(q_d) feed-forward, one RNEA per evaluation):")
            r = am["rounds"]["median_s"]
            for name, v in am["vs_plain_pd"].items():
                print(f"    {name:<32} {r[name]:8.3f} s: flexarm's time / its {v['median']:.2f}x ({v['min']:.2f}-{v['max']:.2f})")
        print(f"  one controller update (regressor + law + adaptation rate), 7 joints, in C++: {am['control_update_us']:.2f} us")
    return am


def bench_implementations(rounds: int = 5) -> tuple[list, dict]:
    """The benchmark through each implementation in interleaved rounds: each round runs every one once
    (the compiled ones their own median of a few runs), each timed against the round's scipy baseline."""
    impls = {"scipy solve_ivp RK45 rtol 1e-9 (baseline)": lambda: bench_scipy(1, rtol=1e-9),
             "scipy solve_ivp RK45 rtol 1e-9 atol 1e-9": lambda: bench_scipy(1, rtol=1e-9, atol=1e-9),
             "flexarm Python API (C++ core)": lambda: bench_python(15),
             "flexarm C++ core": lambda: bench_cpp(15),
             "flexarm Java (warm JIT)": bench_java}
    infos = {}
    for label in list(impls):
        r = impls[label]()
        if r is None:
            print(f"skipped: {label} (not built)", file=sys.stderr)
            del impls[label]
            continue
        infos[label] = r[1]

    def timer(label):
        def once():
            sec, info = impls[label]()
            infos[label] = info
            return sec
        return once

    res = _interleaved({label: timer(label) for label in impls}, rounds)
    return [(label, res["median_s"][label], infos[label]) for label in impls], res


def print_implementations(rows: list, res: dict) -> None:
    golden = _golden_J_hat()
    print(f"{'implementation':<44} {'median':>12}  {'vs baseline: median (min-max)':<30} {'J_hat - golden':>15}")
    for label, sec, info in rows:
        dev = f"{info['J_hat_final'] - golden:>15.1e}" if "J_hat_final" in info else f"{'':>15}"
        print(f"{label:<44} {sec * 1e3:>9.3f} ms  {_spread(res, label, invert=True, digits=1):<30} {dev}")
    print(f"({_load_text(res)}; {os.cpu_count()} cpus. Absolute times grow when others share the machine; "
          "the ratios are measured within each round)")


def main() -> int:
    if sys.argv[1:] == ["--arm"]:  # the arm rows alone (bench/results is left as it is)
        run_arm_rows()
        return 0
    if sys.argv[1:] == ["--cli"]:  # the command-line row alone (bench/results is left as it is)
        print_cli_run(bench_cli_run())
        return 0
    if sys.argv[1:] == ["--work-precision"]:  # the work-precision rows alone (bench/results is left as it is)
        print_work_precision(bench_work_precision())
        awp, note = bench_arm_work_precision()
        print(note, file=sys.stderr) if note else print_arm_work_precision(awp)
        return 0
    if sys.argv[1:] == ["--arm-work-precision"]:  # the Panda's work-precision rows alone
        awp, note = bench_arm_work_precision()
        print(note, file=sys.stderr) if note else print_arm_work_precision(awp)
        return 0
    tables_only = sys.argv[1:] == ["--tables"]  # the one-joint tables alone (bench/results is left as it is)
    rows, res = bench_implementations()
    print_implementations(rows, res)
    base = rows[0][1]
    load = _load()

    single, notes = bench_single_run()
    if single:
        print(f"\n{'single run (CPU time)':<44} {'median':>12}  vs lab loop: median (min-max)")
        for label, sec, ratio, lo, hi in single:
            print(f"{label:<44} {sec * 1e3:>9.3f} ms  {ratio:.2f}x ({lo:.2f}-{hi:.2f})")
    for n in notes:
        print(f"  {n}", file=sys.stderr if n.startswith("skipped") else sys.stdout)

    pc = bench_python_controller()
    print(f"\ncontroller in Python, sampled at 1 ms ({pc['calls']} calls): {pc['per_call_us']:.1f} us per call "
          f"({pc['loop_per_call_us']:.1f} us of it the loop itself, with a law that returns 0); run {pc['own_s'] * 1e3:.0f} ms "
          f"against {pc['builtin_s'] * 1e3:.1f} ms built in, {_spread(pc['rounds'], 'own', digits=1)} its time; "
          f"RMS error differs by {pc['rms_error_own_minus_builtin']:.1e} ({_load_text(pc['rounds'])}, CPU time)")

    sw = bench_sweep()
    sr = sw["rounds"]
    print(f"\nsweep of {sw['variants']} benchmark variants ({sw['cpus']} cpus; wall time, median; {_load_text(sr)}):")
    print(f"  flexarm.sweep, all cores       {sw['sweep_s']:8.3f} s   ({_spread(sr, 'sweep', invert=True)} faster than the loop; "
          f"CPU {sw['sweep_cpu_s']:.2f} s, {sw['cpu_ratio']:.2f}x less than the loop's)")
    print(f"  flexarm.sweep, to Parquet      {sw['sweep_parquet_s']:8.3f} s   ({_spread(sr, 'parquet', invert=True)} faster)")
    print(f"  flexarm.sweep, one thread      {sw['sweep_one_thread_s']:8.3f} s   ({_spread(sr, 'one thread', invert=True)} faster)")
    print(f"  flexarm.simulate in a loop     {sw['loop_s']:8.3f} s   (Scenario objects built beforehand; CPU {sw['loop_cpu_s']:.2f} s)")
    print(f"  the loop with keyword overrides{sw['loop_with_overrides_s']:8.3f} s   (estimated from 1/8 of it)")
    print(f"  largest |RMS sweep - RMS loop| {sw['max_rms_difference']:.1e} rad")
    if tables_only:
        return 0

    cli = bench_cli_run()
    print_cli_run(cli)

    wp = bench_work_precision()
    print_work_precision(wp)
    awp, note = bench_arm_work_precision()
    if note:
        print(note, file=sys.stderr)
    else:
        print_arm_work_precision(awp)
        wp["panda"] = awp

    am = run_arm_rows()

    out = ROOT / "bench" / "results"
    out.mkdir(exist_ok=True)
    (out / "latest.json").write_text(json.dumps(
        {"machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0], "load_average": load},
         "rows": [{"implementation": l, "median_s": s, "speedup_vs_scipy": base / s, **i} for l, s, i in rows],
         "implementations": res,
         "single_run_vs_lab": [{"implementation": l, "median_s": s, "ratio_to_lab_loop": r, "ratio_min": lo, "ratio_max": hi}
                               for l, s, r, lo, hi in single],
         "notes": notes, "python_controller": pc, "sweep": sw, "cli_run": cli, "work_precision": wp, "arm": am}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

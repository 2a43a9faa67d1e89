"""make bench: the lesson's 24,000-step benchmark through each implementation, timed in one run.

Baseline: scipy's solve_ivp (RK45, rtol 1e-9) on the same ODE with a plain-Python right-hand side,
measured in the same run. Prints a table of median times and ratios, and writes bench/results/.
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


def median_seconds(fn, repeats: int, warmup: int = 2) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def bench_scipy(**tolerances) -> tuple[float, dict]:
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

    sec = median_seconds(run, repeats=3, warmup=0)
    return sec, {"J_hat_final": float(out["sol"].y[4, -1]), "nfev": int(out["sol"].nfev)}


def _golden_J_hat() -> float:
    return json.loads((ROOT / "spec" / "golden" / "benchmark.json").read_text())["summary"]["J_hat_final"]


def bench_python() -> tuple[float, dict]:
    import flexarm

    sc = flexarm.load_scenario()
    out = {}

    def run():
        out["r"] = flexarm.simulate(sc)

    sec = median_seconds(run, repeats=50, warmup=3)
    return sec, {"J_hat_final": out["r"].summary.J_hat_final}


def bench_cpp() -> tuple[float, dict] | None:
    exe = ROOT / "cpp" / "build" / "flexarm-bench"
    if not exe.exists():
        return None
    line = subprocess.run([str(exe), "50"], capture_output=True, text=True, check=True).stdout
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


def main() -> int:
    rows = []
    base, info = bench_scipy(rtol=1e-9)
    rows.append(("scipy solve_ivp RK45 rtol 1e-9 (baseline)", base, info))
    tight, info = bench_scipy(rtol=1e-9, atol=1e-9)
    rows.append(("scipy solve_ivp RK45 rtol 1e-9 atol 1e-9", tight, info))
    for label, fn in (("flexarm Python API (C++ core)", bench_python), ("flexarm C++ core", bench_cpp),
                      ("flexarm Java (warm JIT)", bench_java)):
        r = fn()
        if r is None:
            print(f"skipped: {label} (not built)", file=sys.stderr)
            continue
        rows.append((label, r[0], r[1]))
    golden = _golden_J_hat()
    print(f"{'implementation':<44} {'median':>12} {'vs baseline':>12} {'J_hat - golden':>15}")
    for label, sec, info in rows:
        dev = f"{info['J_hat_final'] - golden:>15.1e}" if "J_hat_final" in info else f"{'':>15}"
        print(f"{label:<44} {sec * 1e3:>9.3f} ms {base / sec:>11.1f}x {dev}")
    out = ROOT / "bench" / "results"
    out.mkdir(exist_ok=True)
    (out / "latest.json").write_text(json.dumps(
        {"machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0]},
         "rows": [{"implementation": l, "median_s": s, "speedup_vs_scipy": base / s, **i} for l, s, i in rows]}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

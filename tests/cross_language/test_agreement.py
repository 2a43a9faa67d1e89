"""Every implementation's command line runs the same scenarios; all agree with each other and with
spec/golden within the stated tolerances, and all reject the same bad input naming the same key.

Needs every implementation built (scripts/test.sh runs this suite last). The Wolfram Language
package runs under Mathics3, which takes 0.2-0.5 s of CPU a step and about 0.7 s to write a trace row,
so it runs the first 20 steps (of the golden `head`) of each scenario instead of the whole horizon;
wolfram/tests/test_golden.wl holds its numerics to the goldens in process (the benchmark's first 50
steps, all 200 of projection_active's head).
"""

from __future__ import annotations

import csv
import json
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

# On several pytest-xdist workers (scripts/test.sh runs --dist loadgroup) this file's tests run on one
# worker, so that each (tool, scenario) run of the `runs` fixture is made once.
pytestmark = pytest.mark.xdist_group("agreement")

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPEC = ROOT / "spec"
SEED = ["t", "q", "q_ref", "theta", "J_hat", "b_hat", "error"]
SCENARIOS = ["benchmark", "soft_joint", "heavy_motor"]
# Mathics3 takes about a second a step and its row here, and wolfram/tests/test_golden.wl holds its
# numerics to the goldens in process: through its command line it runs the first 20 steps.
SHORT_STEPS = {"wolfram": 20}


def short_args(impl: str) -> list[str]:
    steps = SHORT_STEPS.get(impl, 200)
    return ["--set", f"sim.t_final={steps * 5e-4:g}"]


def _cli(name: str) -> list[str]:
    cmds = {
        "python": [sys.executable, "-m", "flexarm"],
        "cpp": [str(ROOT / "cpp" / "build" / "flexarm-cpp")],
        "java": ["java", "-jar", str(ROOT / "java" / "target" / "flexarm.jar")],
        "octave": [str(ROOT / "octave" / "flexarm")],
        "wolfram": [str(ROOT / "wolfram" / "flexarm")],
    }
    return cmds[name]


def _present(impl: str) -> bool:
    """An implementation is part of the project when its folder has a test.sh (Python and C++ always)."""
    return impl in ("python", "cpp") or (ROOT / impl / "test.sh").exists()


FULL = [i for i in ("python", "cpp", "java", "octave") if _present(i)]
ALL = FULL + [i for i in ("wolfram",) if _present(i)]
# The contract files (test_cli_contract.py, test_cli_fuzz.py) run the tools of FLEXARM_TOOLS (a comma
# list; default every tool): scripts/test.sh runs a port's slice with its own suite. This file always
# runs every tool, since its tests compare them.
_TOOLS = [t for t in os.environ.get("FLEXARM_TOOLS", "").split(",") if t]
if set(_TOOLS) - {"python", "cpp", "java", "octave", "wolfram"}:
    raise RuntimeError(f"FLEXARM_TOOLS={os.environ['FLEXARM_TOOLS']!r}: the tools are python, cpp, java, octave, wolfram")
CONTRACT = [i for i in ALL if not _TOOLS or i in _TOOLS]


def _scenario_arg(impl: str, name: str) -> str:
    # Python and Java read TOML; the others read the JSON form.
    if impl in ("python", "java"):
        return str(SPEC / "scenarios" / f"{name}.toml")
    return str(SPEC / "scenarios" / "json" / f"{name}.json")


def run(impl: str, args: list[str], out: pathlib.Path, timeout: float = 900) -> subprocess.CompletedProcess:
    extra = ["--no-plots"] if impl == "python" else []
    try:
        return subprocess.run(_cli(impl) + ["run"] + args + ["--out", str(out)] + extra, capture_output=True, text=True,
                              timeout=timeout, cwd=out.parent)
    except FileNotFoundError as exc:
        pytest.fail(f"{impl} is not built ({exc}); run scripts/test.sh {impl} first")


def read_trace(path: pathlib.Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[:7] == SEED, f"{path}: header {header[:7]}"
    data = np.array([[float(v) for v in r[:7]] for r in rows[1:]])
    return {c: data[:, j] for j, c in enumerate(SEED)}


def golden(name: str) -> dict:
    return json.loads((SPEC / "golden" / f"{name}.json").read_text())


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """(impl, scenario, horizon) -> (trace, summary), each implementation run once per case."""
    cache: dict = {}

    def get(impl: str, name: str, short: bool):
        key = (impl, name, short)
        if key not in cache:
            out = tmp_path_factory.mktemp(f"{impl}-{name}-{'short' if short else 'full'}") / "out"
            p = run(impl, [_scenario_arg(impl, name)] + (short_args(impl) if short else []), out)
            assert p.returncode == 0, f"{impl} {name}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
            cache[key] = (read_trace(out / "trace.csv"), json.loads((out / "summary.json").read_text()))
        return cache[key]

    return get


def _check_rows(trace, rows, tol, what):
    rows = np.array(rows)
    k = rows[:, 0].astype(int)
    assert len(trace["t"]) > k.max(), f"{what}: trace has {len(trace['t'])} samples"
    for j, c in enumerate(SEED, start=1):
        dev = np.max(np.abs(trace[c][k] - rows[:, j]))
        assert dev <= tol, f"{what}: column {c} off by {dev:.3e} (tolerance {tol:g})"


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("impl", FULL)
def test_full_horizon_matches_golden(runs, impl, name):
    g = golden(name)
    trace, summary = runs(impl, name, False)
    assert summary["status"] == "ok" and summary["steps"] == g["summary"]["steps"]
    assert len(trace["t"]) == g["summary"]["steps"] + 1
    for key in ("rms_error", "max_abs_error", "J_hat_final", "b_hat_final", "q_final", "theta_final"):
        assert abs(summary[key] - g["summary"][key]) <= g["tolerance"]["summary_abs"], f"{impl} {name} {key}"
    _check_rows(trace, g["samples"], g["tolerance"]["trace_abs"], f"{impl} {name}")


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("impl", ALL)
def test_first_200_steps_match_golden(runs, impl, name):
    g = golden(name)
    trace, summary = runs(impl, name, True)
    steps = SHORT_STEPS.get(impl, 200)
    assert summary["steps"] == steps and len(trace["t"]) == steps + 1
    _check_rows(trace, g["head"][:steps + 1], g["tolerance"]["trace_abs"], f"{impl} {name} head")


@pytest.mark.parametrize("name", SCENARIOS)
def test_implementations_agree_sample_by_sample(runs, name):
    tol = golden(name)["tolerance"]["trace_abs"]
    base, _ = runs("cpp", name, False)
    for impl in FULL:
        trace, _ = runs(impl, name, False)
        for c in SEED:
            dev = np.max(np.abs(trace[c] - base[c]))
            assert dev <= tol, f"{impl} vs cpp, {name}, column {c}: {dev:.3e}"
    short_base, _ = runs("cpp", name, True)
    for impl in ALL:
        trace, _ = runs(impl, name, True)
        n = len(trace["t"])
        for c in SEED:
            assert np.max(np.abs(trace[c] - short_base[c][:n])) <= tol, f"{impl} vs cpp, {name}, first {n - 1} steps, column {c}"


def _cases():
    return json.loads((SPEC / "invalid" / "cases.json").read_text())["cases"]


# The cases `run` is given one process each (exit 2, the key named, nothing written): an unknown key,
# a plant rule and a sim rule; `scenario validate` reads every case in one process (spec/CLI.md: it reads a
# scenario exactly as `run` reads it), which saves a process start a case for each tool.
RUN_CASES = ("unknown_key", "negative_stiffness", "steps_not_integer")


@pytest.mark.parametrize("impl", FULL)
def test_every_invalid_case_is_rejected_by_every_cli(tmp_path, impl):
    cases = _cases()
    assert {c["name"] for c in cases} >= set(RUN_CASES)
    names = []
    for case in cases:
        path = tmp_path / f"{case['name']}.json"
        path.write_text(json.dumps(case["overlay"]))
        names.append(path.name)
    p = subprocess.run(_cli(impl) + ["scenario", "validate", *names], capture_output=True, text=True, timeout=900,
                       cwd=tmp_path)
    assert p.returncode == 2 and p.stderr == "", f"{impl}: exit {p.returncode}\n{p.stderr}"
    lines = p.stdout.split("\n")
    assert lines[-1] == "" and len(lines) == len(cases) + 1, f"{impl}: {len(lines) - 1} lines for {len(cases)} files"
    for case, name, line in zip(cases, names, lines):
        assert line.startswith(f"{name}: invalid: "), f"{impl} {case['name']}: {line!r}"
        assert case["key"] in line[len(name):], f"{impl} {case['name']}: key {case['key']} not named: {line!r}"
    for case in cases:
        if case["name"] not in RUN_CASES:
            continue
        out = tmp_path / f"out-{case['name']}"
        p = run(impl, [str(tmp_path / f"{case['name']}.json")], out)
        assert p.returncode == 2, f"{impl} {case['name']}: exit {p.returncode}\n{p.stderr}"
        assert case["key"] in p.stderr + p.stdout, f"{impl} {case['name']}: key {case['key']} not named: {p.stderr}"
        assert not out.exists(), f"{impl} {case['name']}: wrote {out}"
    assert sorted(x.name for x in tmp_path.iterdir()) == sorted(names), f"{impl}: wrote into the scenarios' folder"


@pytest.mark.skipif("wolfram" not in ALL, reason="no wolfram/ implementation in this tree")
def test_wolfram_rejects_bad_input(tmp_path):
    for case in [c for c in _cases() if c["name"] in RUN_CASES]:
        path = tmp_path / f"{case['name']}.json"
        path.write_text(json.dumps(case["overlay"]))
        out = tmp_path / f"out-{case['name']}"
        p = run("wolfram", [str(path)], out)
        assert p.returncode == 2 and case["key"] in p.stderr + p.stdout, f"{case['name']}: {p.returncode} {p.stderr}"
        assert not out.exists()


@pytest.mark.parametrize("override, status", [("limits.max_deflection=0.02", "deflection_limit"),
                                              ("controller.k_pm=1e7", "diverged")])
@pytest.mark.parametrize("impl", FULL)
def test_stopped_runs_stop_every_cli_at_the_same_sample(tmp_path, impl, override, status):
    import flexarm

    out = tmp_path / "out"
    p = run(impl, [_scenario_arg(impl, "benchmark"), "--set", override], out)
    assert p.returncode == 3, f"{impl}: exit {p.returncode} {p.stderr}"
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == status
    key, value = flexarm.scenario.parse_override(override)
    ref = flexarm.simulate(flexarm.load_scenario(None, {key: value})).summary
    assert s["steps"] == ref.steps and abs(s["stop_time"] - ref.stop_time) < 1e-12
    assert len(read_trace(out / "trace.csv")["t"]) == ref.steps + 1
    expected = ref.to_dict()
    for k, g in golden("benchmark")["summary"].items():  # the figures SEMANTICS.md names
        if isinstance(g, float):
            assert (s[k] is None) == (expected[k] is None), f"{impl} {k}: {s[k]} vs {expected[k]}"

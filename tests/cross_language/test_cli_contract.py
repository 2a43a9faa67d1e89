"""Every command line follows spec/CLI.md alike: the cases of spec/invalid/cli_cases.json, and the
process-level rules (signals, concurrent runs into one folder, a full disk, a folder that is not
flexarm's), run through each tool. Each (class, tool) pair is one test, so a failure says which
rule which tool breaks.
"""

from __future__ import annotations

import hashlib
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import pytest

from test_agreement import CONTRACT, ROOT, SPEC, _cli

CASES = json.loads((SPEC / "invalid" / "cli_cases.json").read_text())["cases"]
TOML_READERS = {"python", "cpp", "java"}
CORE_PROFILE = {"python", "cpp"}
# Wolfram runs under Mathics3, which takes seconds to start: its timeouts are longer.
TIMEOUT = {"wolfram": 300}
# Horizons of the concurrent runs and of the write over the file size limit: Mathics3 takes about
# 0.2-0.5 s a step and about 0.7 s to write a trace row (Wolfram's 20 steps give a trace of about 6 KB).
SHORT_T = {"python": 0.5, "cpp": 0.5, "java": 0.5, "octave": 0.5, "wolfram": 0.01}
# The full disk's run: its four files must take more than the tmpfs's four pages (16 KiB).
FULL_DISK_T = {"wolfram": 0.02}


def _expand(arg: str, paths: dict[str, pathlib.Path]) -> str:
    for name, path in paths.items():
        arg = arg.replace("{" + name + "}", str(path))
    return arg


def _write_files(case: dict, folder: pathlib.Path) -> dict[str, pathlib.Path]:
    paths: dict[str, pathlib.Path] = {}
    for name, text in case["files"].items():
        if text == "BIG":
            text = "{" + " " * (2 * 1024 * 1024) + "}"
        elif text == "DEEP":
            text = '{"plant": {"stiffness": ' + "[" * 100000 + "]" * 100000 + "}}"
        p = folder / name
        p.write_text(text, encoding="utf-8")
        paths[name] = p
    d = folder / "a_folder"
    d.mkdir()
    paths["dir"] = d
    return paths


def _expected_exit(case: dict, impl: str) -> int:
    e = case["exit"]
    if e == "toml":
        return 0 if impl in TOML_READERS else 2
    if e == "core":
        return 0 if impl in CORE_PROFILE else 2
    return e


def _run(impl: str, args: list[str], cwd: pathlib.Path, prefix: list[str] = [], **kw) -> subprocess.CompletedProcess:
    """The tool (after the command ``prefix``, if any) in a session of its own: on a timeout the whole
    session is killed (killing a wrapper alone left its interpreter running, in a process group of its
    own, for as long as its run)."""
    with subprocess.Popen(prefix + _cli(impl) + args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          start_new_session=True, **kw) as proc:
        try:
            stdout, stderr = proc.communicate(timeout=TIMEOUT.get(impl, 120))
        except subprocess.TimeoutExpired:
            _kill_session(proc.pid)
            proc.communicate()
            raise
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


@pytest.mark.parametrize("case", CASES, ids=[f"{c['class']}-{c['name']}" for c in CASES])
@pytest.mark.parametrize("impl", CONTRACT)
def test_cli_case(tmp_path, impl, case):
    files = tmp_path / "files"
    files.mkdir()
    paths = _write_files(case, files)
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    args = [_expand(a, paths) for a in case["args"]]
    out = tmp_path / "out"
    simulates = args[:1] == ["run"] and case["class"] != "usage"
    if simulates:
        args += ["--out", str(out), "--no-plots"]
    p = _run(impl, args, cwd)
    want = _expected_exit(case, impl)
    assert p.returncode == want, f"{impl} {case['name']}: exit {p.returncode}, expected {want}\nstdout: {p.stdout[-800:]}\nstderr: {p.stderr[-800:]}"
    assert "Traceback" not in p.stderr and "terminate called" not in p.stderr, p.stderr
    if want == 2:
        names = [_expand(n, paths) for n in case["names"].split("|") if n]
        assert len(p.stderr.strip().splitlines()) == 1, f"{impl} {case['name']}: not one line: {p.stderr[-2000:]}"
        assert not names or any(n in p.stderr for n in names), f"{impl} {case['name']}: {names} not named in: {p.stderr}"
        assert not out.exists(), f"{impl} {case['name']}: wrote {out}"
        assert not (cwd / "out").exists(), f"{impl} {case['name']}: wrote out/ in the working folder"
    elif simulates:
        assert (out / "trace.csv").is_file() and (out / "summary.json").is_file()


@pytest.fixture(scope="module")
def earlier_run(tmp_path_factory):
    """impl -> the folder of a short run of the benchmark published by that tool, made once a tool
    (a Mathics3 start costs tens of seconds): the trace's columns are read from it, and the tests
    that need an earlier run in DIR copy it there (earlier_run_in)."""
    made: dict[str, pathlib.Path] = {}

    def get(impl: str) -> pathlib.Path:
        if impl not in made:
            folder = tmp_path_factory.mktemp(f"earlier-{impl}")
            out = folder / "out"
            p = _run(impl, ["run", "--set", f"sim.t_final={SHORT_T[impl] / 10}", "--out", str(out), "--no-plots"], folder)
            assert p.returncode == 0, f"{impl}: the earlier run: exit {p.returncode}\n{p.stderr[-800:]}"
            assert {"trace.csv", "summary.json"} <= {f.name for f in out.iterdir()}, f"{impl}: {sorted(out.iterdir())}"
            made[impl] = out
        return made[impl]

    return get


def earlier_run_in(earlier_run, impl: str, out: pathlib.Path) -> dict[str, bytes]:
    """A copy of the tool's earlier run as DIR ``out``; gives its files' bytes."""
    shutil.copytree(earlier_run(impl), out)
    return {f.name: f.read_bytes() for f in out.iterdir()}


@pytest.mark.parametrize("impl", CONTRACT)
def test_the_trace_has_the_profile_columns(earlier_run, impl):
    import flexarm

    header = (earlier_run(impl) / "trace.csv").read_text().splitlines()[0].split(",")
    assert header == list(flexarm.PROFILE_COLUMNS)


@pytest.mark.parametrize("command", ["run", "validate"])
def test_the_trace_size_rule_counts_the_columns_of_the_plant_alike(tmp_path, command):
    """A flexible link's 22 columns (not the profile's 13) are counted, before anything is allocated,
    by every tool that runs the core profile, with the same words; scenario validate says it as run
    does, and nothing is written."""
    tools = sorted(CORE_PROFILE & set(CONTRACT))
    if not tools:
        pytest.skip(f"no tool of the core profile among {CONTRACT} (FLEXARM_TOOLS)")
    args = ["--set", 'plant.kind="flexible_link"', "--set", "sim.t_final=3500"]
    errors = {}
    for impl in tools:
        out = tmp_path / f"out-{impl}"
        argv = ["run", "benchmark", *args, "--out", str(out), "--no-plots"] if command == "run" else \
            ["scenario", "validate", "benchmark", *args]
        p = _run(impl, argv, tmp_path)
        assert p.returncode == 2 and p.stderr.count("\n") == 1, f"{impl}: exit {p.returncode}: {p.stderr}"
        assert not out.exists()
        errors[impl] = p.stderr.partition("sim.t_final: ")[2]
    assert all("7,000,001 samples of 22 columns" in e and "sim.record_every = 3" in e for e in errors.values()), errors
    assert len(set(errors.values())) == 1, errors


def test_a_relative_arm_urdf_names_the_file_beside_the_scenario_file_alike(tmp_path):
    """In every tool that reads an arm (spec/CLI.md "URDF files"): a relative arm.urdf read from a
    scenario file names the file beside it, whatever the working folder; a value given by --set is
    looked up as before."""
    robots, work = tmp_path / "robots", tmp_path / "work"
    robots.mkdir()
    work.mkdir()
    (robots / "mine.urdf").write_text((SPEC / "urdf" / "two_link_planar.urdf").read_text())
    (robots / "arm.toml").write_text('name = "arm"\n[plant]\nkind = "flexible_joint"\n[arm]\nurdf = "mine.urdf"\n')
    tools = sorted(CORE_PROFILE & TOML_READERS & set(CONTRACT))
    if not tools:
        pytest.skip(f"no tool that reads an arm among {CONTRACT} (FLEXARM_TOOLS)")
    for impl in tools:
        p = _run(impl, ["scenario", "show", str(robots / "arm.toml")], work)
        assert p.returncode == 0, f"{impl}: {p.stderr}"
        assert f'urdf = "{robots / "mine.urdf"}"' in p.stdout.splitlines(), f"{impl}: {p.stdout[-600:]}"
        p = _run(impl, ["scenario", "show", str(robots / "arm.toml"), "--set", 'arm.urdf="two_link_planar.urdf"'], work)
        assert 'urdf = "two_link_planar.urdf"' in p.stdout.splitlines(), f"{impl}: {p.stdout[-600:]} {p.stderr}"


def _leftovers(folder: pathlib.Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".tmp" in p.name)


@pytest.mark.parametrize("sig, code, to", [(signal.SIGTERM, 143, "process"), (signal.SIGINT, 130, "process"),
                                          (signal.SIGINT, 130, "group")],
                         ids=["SIGTERM", "SIGINT", "SIGINT-to-the-process-group"])
@pytest.mark.parametrize("impl", CONTRACT)
def test_a_signal_publishes_nothing_and_leaves_no_temporary_file(tmp_path, earlier_run, impl, sig, code, to):
    """The signal sent to the tool (a wrapper hands it on), or to its process group as a terminal's
    Ctrl-C is: exit 128 + signal, nothing published, no temporary file, no process left running. With
    SIGTERM an earlier run is in the folder first: it is left exactly as it was."""
    out = tmp_path / "out"
    earlier = {}
    if sig == signal.SIGTERM:
        earlier = earlier_run_in(earlier_run, impl, out)
    proc = subprocess.Popen(_cli(impl) + ["run", "--set", "sim.t_final=2000", "--out", str(out), "--no-plots"],
                            cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    time.sleep(8.0 if impl == "wolfram" else 3.0)
    assert proc.poll() is None, f"{impl} ended early: {proc.stderr.read()}"
    if to == "group":
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    try:
        rc = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    left_running = [_cmdline(p) for p in _session(proc.pid)]  # a wrapper exits only after its interpreter has
    time.sleep(1.0)  # an interpreter left running would write now
    _kill_session(proc.pid)
    assert rc == code, f"{impl}: exit {rc} after {sig.name}"
    assert left_running == [], f"{impl}: {left_running} still running after the tool exited"
    assert "Traceback" not in proc.stderr.read()
    if earlier:
        assert {f.name: f.read_bytes() for f in out.iterdir()} == earlier, f"{impl}: the earlier run changed after {sig.name}"
    else:
        assert not out.exists(), f"{impl}: published after {sig.name}"
    assert _leftovers(tmp_path) == [], f"{impl}: left {_leftovers(tmp_path)}"


@pytest.mark.parametrize("impl", CONTRACT)
def test_concurrent_runs_into_one_folder_leave_one_whole_run(tmp_path, impl):
    out = tmp_path / "out"
    procs = [subprocess.Popen(_cli(impl) + ["run", "--set", f"plant.stiffness={k}", "--set", f"sim.t_final={SHORT_T[impl]}", "--out", str(out),
                                            "--no-plots"], cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for k in (30, 40, 50)]
    codes = [p.wait(timeout=TIMEOUT.get(impl, 120)) for p in procs]
    assert all(c in (0, 2) for c in codes) and 0 in codes, f"{impl}: exits {codes}"
    rows = (out / "trace.csv").read_text().splitlines()
    summary = json.loads((out / "summary.json").read_text())
    assert len(rows) == summary["steps"] + 2 == round(SHORT_T[impl] / 5e-4) + 2, f"{impl}: {len(rows)} rows for {summary['steps']} steps"
    header = rows[0].split(",")
    errors = [float(r.split(",")[header.index("error")]) for r in rows[1:]]
    rms = (sum(e * e for e in errors) / len(errors)) ** 0.5
    assert abs(rms - summary["rms_error"]) < 1e-12, f"{impl}: the trace and the summary come from different runs"
    assert _leftovers(tmp_path) == []


def _can_mount() -> bool:
    return sys.platform.startswith("linux") and os.geteuid() == 0 and shutil.which("mount") is not None


@pytest.mark.skipif(not _can_mount(), reason="mounting a small tmpfs needs root on Linux")
@pytest.mark.parametrize("impl", CONTRACT)
def test_a_full_disk_fails_and_publishes_nothing(tmp_path, impl):
    disk = tmp_path / "disk"
    disk.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(disk)], capture_output=True).returncode != 0:
        pytest.skip("mount -t tmpfs was refused here")
    try:
        out = disk / "out"
        # the run's four files take more than the disk's four pages (Wolfram's 40 steps too)
        p = _run(impl, ["run", "--set", f"sim.t_final={FULL_DISK_T.get(impl, 0.1)}", "--out", str(out), "--no-plots"], tmp_path)
        assert p.returncode == 1, f"{impl}: exit {p.returncode} on a full disk\n{p.stdout}\n{p.stderr}"
        assert not (out / "trace.csv").exists() and not (out / "summary.json").exists(), f"{impl}: published on a full disk"
        assert _leftovers(disk) == [], f"{impl}: left {_leftovers(disk)}"
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)


# The file size limit of the write that fails: the Java VM writes its own files of up to 32 KiB.
FILE_LIMIT_KIB = {"java": 64}


@pytest.mark.parametrize("impl", CONTRACT)
def test_a_write_over_the_file_size_limit_fails_and_publishes_nothing(tmp_path, earlier_run, impl):
    """A write that fails as on a full disk, without mounting one (ulimit -f: the trace outgrows the
    limit): exit 1 with one line, nothing published, no temporary folder, the earlier run untouched."""
    out = tmp_path / "out"
    earlier = earlier_run_in(earlier_run, impl, out)
    limited = ["bash", "-c", f'ulimit -f {FILE_LIMIT_KIB.get(impl, 4)} && exec "$@"', "bash"]
    p = _run(impl, ["run", "--set", f"sim.t_final={SHORT_T[impl]}", "--out", str(out), "--no-plots"], tmp_path, prefix=limited)
    assert p.returncode == 1, f"{impl}: exit {p.returncode} when the write fails\n{p.stdout[-800:]}\n{p.stderr[-800:]}"
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr, f"{impl}: {p.stderr[-2000:]}"
    assert {f.name: f.read_bytes() for f in out.iterdir()} == earlier, f"{impl}: the earlier run changed"
    assert _leftovers(tmp_path) == [], f"{impl}: left {_leftovers(tmp_path)}"


@pytest.mark.parametrize("impl", CONTRACT)
def test_a_folder_holding_other_files_is_refused(tmp_path, impl):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("not flexarm's")
    p = _run(impl, ["run", "--set", "sim.t_final=0.1", "--out", str(out), "--no-plots"], tmp_path)
    assert p.returncode == 2 and "mine" in p.stderr, f"{impl}: exit {p.returncode} {p.stderr}"
    assert sorted(x.name for x in out.iterdir()) == ["notes.txt"]


# The files of a run folder that flexarm's other tools and commands may add (spec/CLI.md).
OTHER_OUTPUTS = ["report.html", "scenario.toml", "scenario.json", "trace.parquet", "analysis.json", "analysis.txt"]
# The name each tool gives itself in summary.json's provenance (spec/CLI.md, "Publishing output").
TOOL_NAMES = {"python": "flexarm", "cpp": "flexarm-cpp", "java": "flexarm-java", "octave": "flexarm-octave",
              "wolfram": "flexarm-wolfram"}


@pytest.mark.parametrize("impl", CONTRACT)
def test_a_run_with_set_writes_the_folder_named_after_its_overrides_and_replaces_flexarms_outputs(tmp_path, impl):
    """spec/CLI.md "Publishing output", three rules in one run (a run costs Mathics3 about 25 s of CPU):
    with --set and no --out the default DIR is out/<name>-<hash>, the hash the first 8 hex digits of
    the SHA-256 of the --set texts exactly as given (a space kept, the --set= form's text after the
    '='), joined by a line feed; and every tool treats all of flexarm's outputs as its own, so that
    folder holding what `flexarm report` (report.html) or a Python run (scenario.toml, trace.parquet,
    ...) wrote is replaced whole; and the run folder says what ran: scenario.toml and scenario.json
    read back (with the Python reader) as the scenario that ran, and summary.json's provenance holds
    the scenario and the overrides as given, the tool and the command line."""
    import re

    import flexarm

    texts = ["sim.t_final=0.01", "plant.stiffness = 10"]
    want = "benchmark-" + hashlib.sha256("\n".join(texts).encode("utf-8")).hexdigest()[:8]
    out = tmp_path / "out" / want
    out.mkdir(parents=True)
    for name in OTHER_OUTPUTS:
        (out / name).write_text("an earlier run's\n")
    args = ["run", "--set", texts[0], f"--set={texts[1]}", "--no-plots"]
    p = _run(impl, args, tmp_path)
    assert p.returncode == 0, f"{impl}: exit {p.returncode}\n{p.stderr[-800:]}"
    assert [x.name for x in tmp_path.iterdir()] == ["out"], f"{impl}: {sorted(x.name for x in tmp_path.iterdir())}"
    assert [x.name for x in (tmp_path / "out").iterdir()] == [want], f"{impl}: {list((tmp_path / 'out').iterdir())}"
    assert (out / "trace.csv").is_file() and (out / "summary.json").is_file()
    kept = [f.name for f in out.iterdir() if f.read_text(errors="replace") == "an earlier run's\n"]
    assert kept == [], f"{impl}: the earlier folder's {kept} survived the run"
    assert sorted(f.name for f in out.iterdir()) == ["scenario.json", "scenario.toml", "summary.json", "trace.csv"]
    want_sc = flexarm.load_scenario("benchmark", {"sim.t_final": 0.01, "plant.stiffness": 10}).to_dict()
    for name in ("scenario.toml", "scenario.json"):
        assert flexarm.load_scenario(out / name).to_dict() == want_sc, f"{impl}: {name}"
    prov = json.loads((out / "summary.json").read_text(encoding="utf-8"))["provenance"]
    assert set(prov) == {"scenario", "overrides", "tool", "implementation", "version", "commit", "command"}, prov
    assert (prov["scenario"], prov["overrides"], prov["tool"], prov["implementation"]) == \
        ("benchmark", texts, TOOL_NAMES[impl], impl), prov
    assert prov["version"] == flexarm.__version__ and prov["command"] == [prov["tool"], *args], prov
    # the commit: the ports that run from this source tree (Octave, Wolfram) give git's HEAD, the
    # built ones (Python, C++, Java) the commit of their build
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    in_git = head.returncode == 0
    if impl in ("octave", "wolfram") and in_git:
        assert prov["commit"] == head.stdout.strip(), prov
    elif impl in ("python", "cpp", "java") and in_git:
        assert isinstance(prov["commit"], str) and re.fullmatch("[0-9a-f]{40}", prov["commit"]), prov
    else:
        assert prov["commit"] is None or re.fullmatch("[0-9a-f]{40}", prov["commit"]), prov



# The tools that suggest the closest word for a misspelt key, scenario name or command as the Python
# tool does (difflib's choice; python/tests/test_cli_habits.py holds its own cases, these among them):
# every one (spec/CLI.md, "misspelt words").
SUGGESTING = {"python", "cpp", "java", "octave", "wolfram"}


@pytest.mark.parametrize("args, hint", [(["run", "--set", "plant.stifness=10"], "plant.stifness: unknown key (did you mean plant.stiffness?)"),
                                        (["run", "--set", "plnt.stiffness=10"], "(did you mean plant.stiffness?)"),
                                        (["run", "benchmrk"], "(did you mean benchmark?)"),
                                        (["runn"], "unknown command 'runn' (did you mean run?)")],
                         ids=["key", "section", "scenario", "command"])
@pytest.mark.parametrize("impl", [i for i in CONTRACT if i in SUGGESTING])
def test_a_misspelt_word_gets_the_closest_one_as_a_suggestion(tmp_path, impl, args, hint):
    p = _run(impl, args, tmp_path)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, f"{impl}: exit {p.returncode}\n{p.stderr[-800:]}"
    assert hint in p.stderr, f"{impl}: {p.stderr}"
    assert list(tmp_path.iterdir()) == []

def _session(sid: int) -> list[int]:
    """The processes of session ``sid`` (a run started with start_new_session: the tool, its
    interpreter in its own process group, helpers)."""
    pids = []
    for d in pathlib.Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rpartition(")")[2].split()
            except OSError:
                continue
            if int(fields[3]) == sid:
                pids.append(int(d.name))
    return pids


def _kill_session(sid: int) -> None:
    """SIGKILL to every process of session sid; one that ended between the listing and the kill is
    no error (the kill loop then raised ProcessLookupError and failed the test at random)."""
    for pid in _session(sid):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def _cmdline(pid: int) -> str:
    try:
        return pathlib.Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")[:200]
    except OSError:
        return str(pid)


def _dead_pid() -> int:
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


# The killed run's horizon: long enough that its temporary folder lives a while (Python, C++,
# Java and Octave write it after the simulation, Wolfram before).
KILLED_T = {"python": 100, "cpp": 100, "java": 100, "octave": 100, "wolfram": 2000}


@pytest.mark.skipif(not pathlib.Path("/proc/self/stat").exists(), reason="finds a run's processes in /proc")
@pytest.mark.parametrize("impl", CONTRACT)
def test_a_sigkilled_runs_folder_is_removed_by_the_next_run(tmp_path, impl):
    """spec/CLI.md: SIGKILL leaves .DIRNAME.tmp-PID-RANDOM behind; the next run into DIR removes it
    (its PID is gone) and publishes, and leaves alone a live run's folder, a link, and a folder
    holding anything else."""
    out = tmp_path / "out"
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "trace.csv").write_text("precious")
    dead = _dead_pid()
    kept = {f".out.tmp-{os.getpid()}-live": "dir", f".out.tmp-{dead}-link": "link", f".out.tmp-{dead}-notes": "notes"}
    for name, kind in kept.items():
        if kind == "link":
            (tmp_path / name).symlink_to(victim)
        else:
            (tmp_path / name).mkdir()
            (tmp_path / name / "trace.csv").write_text("old")
            if kind == "notes":
                (tmp_path / name / "notes.txt").write_text("mine")

    def temporary() -> list[str]:
        return sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".out.") and p.name not in kept)

    def scratch_left() -> list[str]:
        return sorted(p.name for p in scratch.iterdir())

    scratch = tmp_path / "scratch"  # TMPDIR: a wrapper's own scratch folder of a killed run goes too
    scratch.mkdir()
    env = dict(os.environ, TMPDIR=str(scratch))
    proc = subprocess.Popen(_cli(impl) + ["run", "--set", f"sim.t_final={KILLED_T[impl]}", "--out", str(out), "--no-plots"],
                            cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env=env)
    try:
        deadline = time.monotonic() + TIMEOUT.get(impl, 120)
        while not temporary() and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.005)
        _kill_session(proc.pid)
    finally:
        _kill_session(proc.pid)
        proc.wait(timeout=60)
    for _ in range(200):  # the interpreter of a wrapper is in its own process group
        if not _session(proc.pid):
            break
        time.sleep(0.05)
    assert proc.returncode == -signal.SIGKILL, f"{impl}: ended before the kill ({proc.returncode}): {proc.stderr.read()[-800:]}"
    left = temporary()
    assert left and all(n.startswith(".out.tmp-") for n in left) and not out.exists(), f"{impl}: {left}"

    p = _run(impl, ["run", "--set", f"sim.t_final={SHORT_T[impl] / 10}", "--out", str(out), "--no-plots"], tmp_path, env=env)
    assert p.returncode == 0, f"{impl}: exit {p.returncode}\n{p.stderr[-800:]}"
    assert scratch_left() == [], f"{impl}: left {scratch_left()} in TMPDIR"
    assert (out / "trace.csv").is_file() and (out / "summary.json").is_file()
    assert temporary() == [], f"{impl}: the killed run's {temporary()} is still there"
    assert (tmp_path / f".out.tmp-{os.getpid()}-live" / "trace.csv").read_text() == "old", f"{impl}: removed a live run's folder"
    assert (tmp_path / f".out.tmp-{dead}-link").is_symlink() and (victim / "trace.csv").read_text() == "precious"
    assert sorted(x.name for x in (tmp_path / f".out.tmp-{dead}-notes").iterdir()) == ["notes.txt", "trace.csv"]

"""Publishing a run's output (spec/CLI.md "Publishing output"), process by process: a signal
while the files are written, concurrent runs into one folder (with and without plots), a full disk, a folder that is not flexarm's,
stale plots, and a stopped run (exit 3 publishes its trace and summary)."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import pytest

import flexarm


def cmd(*args) -> list[str]:
    return [sys.executable, "-m", "flexarm", *args]


def run(*args, cwd, timeout=300):
    return subprocess.run(cmd(*args), cwd=cwd, capture_output=True, text=True, timeout=timeout)


def leftovers(folder: pathlib.Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


def snapshot(folder: pathlib.Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def consistent(folder: pathlib.Path) -> dict:
    """The trace and the summary of ``folder`` come from one run; returns the summary."""
    rows = (folder / "trace.csv").read_text().splitlines()
    summary = json.loads((folder / "summary.json").read_text())
    assert len(rows) == summary["steps"] + 2
    header = rows[0].split(",")
    e = [float(r.split(",")[header.index("error")]) for r in rows[1:]]
    assert abs((sum(x * x for x in e) / len(e)) ** 0.5 - summary["rms_error"]) < 1e-12
    if (folder / "scenario.toml").exists() and summary["status"] == "ok":  # the scenario beside them is that run's
        sim = flexarm.load_scenario(folder / "scenario.toml").sim
        assert sim.steps == summary["steps"]
    return summary


@pytest.fixture(scope="module")
def _earlier_run_once(tmp_path_factory) -> pathlib.Path:
    folder = tmp_path_factory.mktemp("earlier")
    p = run("run", "--set", "sim.t_final=0.05", "--out", "out", cwd=folder)
    assert p.returncode == 0, p.stderr
    return folder / "out"


@pytest.fixture
def earlier_run(tmp_path, _earlier_run_once) -> pathlib.Path:
    """out/ holding a short earlier run, trace, summary and plots (one run, copied for each test)."""
    shutil.copytree(_earlier_run_once, tmp_path / "out")
    return tmp_path / "out"


def _wait_for(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_while_writing_publishes_nothing_and_leaves_no_temporary_folder(tmp_path, earlier_run, sig, code):
    before = snapshot(earlier_run)
    # 1,000,001 samples: the trace takes seconds to write, so the signal normally comes while it is
    # written. On a starved machine it may land only after the swap has committed; then the new run
    # stands whole (spec/CLI.md) and the attempt is made again, up to three times.
    for attempt in range(3):
        proc = subprocess.Popen(cmd("run", "--set", "sim.t_final=500", "--out", "out", "--no-plots"), cwd=tmp_path,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
        try:
            assert _wait_for(lambda: leftovers(tmp_path) or proc.poll() is not None, 240), "no temporary folder appeared"
            assert proc.poll() is None, f"the run ended before the signal: {proc.stderr.read()}"
            proc.send_signal(sig)
            rc = proc.wait(timeout=120)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
        err = proc.stderr.read()
        assert "Traceback" not in err and leftovers(tmp_path) == [], err
        if rc == 0:  # too late: the run had published; it is whole, and it is the new one
            assert consistent(earlier_run)["steps"] == 1_000_000
            earlier_run_again = run("run", "--set", "sim.t_final=0.05", "--out", "out", cwd=tmp_path)
            assert earlier_run_again.returncode == 0, earlier_run_again.stderr
            before = snapshot(earlier_run)
            continue
        assert rc == code, err
        assert f"interrupted by {sig.name}" in err
        assert snapshot(earlier_run) == before  # the earlier run is intact
        return
    pytest.fail("in three attempts the signal never came before the run had published")


# A signal while simulating: tests/cross_language/test_cli_contract.py sends SIGTERM, SIGINT and a
# process group's SIGINT to every command line, this one included.


def test_concurrent_runs_into_one_folder_leave_one_whole_run(tmp_path, earlier_run):
    for attempt in range(2):
        procs = [subprocess.Popen(cmd("run", "--set", f"plant.stiffness={k}", "--set", f"sim.t_final={t}", "--out", "out",
                                      *(["--no-plots"] if k != 50 else [])),
                                  cwd=tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                 for k, t in ((30, 0.5), (40, 0.25), (50, 0.3))]
        codes = [p.wait(timeout=300) for p in procs]
        assert codes == [0, 0, 0], [p.stderr.read() for p in procs]
        summary = consistent(tmp_path / "out")
        names = sorted(p.name for p in (tmp_path / "out").iterdir())
        # the plots are there exactly when the run that drew them is the one published
        if summary["steps"] == 600:
            assert "overview.png" in names
        else:
            assert names == ["scenario.json", "scenario.toml", "summary.json", "trace.csv"]
        assert leftovers(tmp_path) == []


def test_no_plots_leaves_no_earlier_plot_beside_the_new_trace(tmp_path, earlier_run):
    assert (earlier_run / "overview.png").exists()
    p = run("run", "--set", "sim.t_final=0.1", "--out", "out", "--no-plots", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in earlier_run.iterdir()) == ["scenario.json", "scenario.toml", "summary.json", "trace.csv"]
    assert consistent(earlier_run)["steps"] == 200 and leftovers(tmp_path) == []


def test_a_folder_holding_other_files_is_refused_before_the_run(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("not flexarm's")
    (mine / "trace.csv").write_text("old")
    t = time.monotonic()
    p = run("run", "--set", "sim.t_final=2000", "--out", "mine", cwd=tmp_path)  # refused before it simulates
    assert p.returncode == 2 and "mine" in p.stderr and "notes.txt" in p.stderr
    assert len(p.stderr.splitlines()) == 1 and time.monotonic() - t < 60
    assert snapshot(mine) == {"notes.txt": b"not flexarm's", "trace.csv": b"old"} and leftovers(tmp_path) == []


def test_a_link_as_the_output_folder_is_refused(tmp_path, earlier_run):
    (tmp_path / "link").symlink_to(earlier_run)
    before = snapshot(earlier_run)
    p = run("run", "--set", "sim.t_final=0.1", "--out", "link", cwd=tmp_path)
    assert p.returncode == 2 and "link" in p.stderr and "symbolic link" in p.stderr
    assert snapshot(earlier_run) == before


def test_a_stopped_run_publishes_its_trace_summary_and_plots(tmp_path, earlier_run):
    p = run("run", "--set", "limits.max_deflection=0.02", "--out", "out", cwd=tmp_path)
    assert p.returncode == 3, p.stderr
    s = consistent(earlier_run)
    assert s["status"] == "deflection_limit" and (earlier_run / "overview.png").exists()
    assert leftovers(tmp_path) == []


def test_missing_parent_folders_are_created(tmp_path):
    p = run("run", "--set", "sim.t_final=0.05", "--out", "a/b/c", "--no-plots", cwd=tmp_path)
    assert p.returncode == 0 and consistent(tmp_path / "a" / "b" / "c")["steps"] == 100


def test_an_unwritable_parent_is_exit_1_with_one_line(tmp_path):
    if os.geteuid() == 0:
        target = "/proc/flexarm-out"  # not even root can create a folder here
    else:
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        target = str(ro / "out")
    p = run("run", "--set", "sim.t_final=0.05", "--out", target, "--no-plots", cwd=tmp_path)
    assert p.returncode == 1, p.stderr
    assert len(p.stderr.splitlines()) == 1 and "nothing published" in p.stderr and "Traceback" not in p.stderr


def _mount_tmpfs(folder: pathlib.Path, size: str) -> None:
    if not sys.platform.startswith("linux") or shutil.which("mount") is None:
        pytest.skip("mounting a small tmpfs needs Linux and mount(8)")
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(folder)], capture_output=True,
                       text=True)
    if p.returncode != 0:
        pytest.skip(f"mount -t tmpfs was refused here: {p.stderr.strip()}")


def test_a_full_disk_is_exit_1_publishes_nothing_and_keeps_the_earlier_run(tmp_path):
    disk = tmp_path / "disk"
    disk.mkdir()
    _mount_tmpfs(disk, "64k")
    try:
        p = run("run", "--set", "sim.t_final=0.05", "--out", str(disk / "out"), "--no-plots", cwd=tmp_path)
        assert p.returncode == 0, p.stderr  # a small earlier run fits
        before = snapshot(disk / "out")
        p = run("run", "--set", "sim.t_final=2", "--out", str(disk / "out"), cwd=tmp_path)
        assert p.returncode == 1, p.stderr
        lines = p.stderr.splitlines()
        assert len(lines) == 1 and "No space left on device" in lines[0] and "nothing published" in lines[0]
        assert snapshot(disk / "out") == before
        assert leftovers(disk) == []
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)

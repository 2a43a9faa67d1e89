"""A sweep killed with SIGKILL part way resumes where it stopped: no row lost or repeated."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip("pyarrow")

from flexarm.sweep import load_sweep, read_results, run_sweep  # noqa: E402

ARGS = ["--grid", "plant.stiffness={linspace=[20, 60, 30]}", "--random", "plant.link_inertia={uniform=[0.3, 0.4]}",
        "--samples", "10", "--seed", "5", "--set", "sim.t_final=3", "--threads", "1", "--chunk", "3", "--no-progress"]


def _sweep(out, *extra):
    return subprocess.Popen([sys.executable, "-m", "flexarm.sweep", *ARGS, "--out", str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_sigkill_then_resume_loses_and_repeats_no_row(tmp_path):
    out = tmp_path / "killed"
    proc = _sweep(out)
    parts = out / "parts"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if parts.is_dir() and len(list(parts.glob("part-*.parquet"))) >= 5:
            break
        time.sleep(0.005)
    assert proc.poll() is None, "the sweep ended before it could be killed: make it longer"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    written = read_results(out)
    assert 5 * 3 <= written.num_rows < 300 and not (out / "results.parquet").exists()

    proc = _sweep(out)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    resumed = read_results(out)
    assert resumed.column("index").to_pylist() == list(range(300))
    assert not list(parts.glob(".*")), "a temporary chunk file was left"
    # the resumed rows are the rows of a run that was never killed
    sweep = load_sweep(None, grid=[("plant.stiffness", {"linspace": [20, 60, 30]})],
                       random=[("plant.link_inertia", {"uniform": [0.3, 0.4]})], samples=10, seed=5,
                       overrides=[("sim.t_final", 3)])
    assert resumed.equals(run_sweep(sweep, progress=False))


@pytest.mark.parametrize("threads", ["1", "2"])
def test_sigterm_keeps_the_written_chunks_and_exits_143(tmp_path, threads):
    """Also with the variants on two threads of the core: SIGTERM is not left waiting for them."""
    out = tmp_path / "stopped"
    proc = _sweep(out, "--threads", threads)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "parts").is_dir() and list((out / "parts").glob("part-*.parquet")):
            break
        time.sleep(0.005)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert "rerun to resume" in err
    assert 0 < read_results(out).num_rows < 300

"""Atomic output: a failed or interrupted write leaves the old file or none, never half a file."""

import pytest

from flexarm.io import atomic_write, atomic_write_text


def _half_then_fail(fh):
    fh.write(b"t,q,q_ref\n0,0,")
    raise KeyboardInterrupt  # what a Ctrl-C in the middle of a write looks like


def test_interrupted_write_leaves_no_file(tmp_path):
    target = tmp_path / "trace.csv"
    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, _half_then_fail)
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_interrupted_write_keeps_the_previous_file(tmp_path):
    target = atomic_write_text(tmp_path / "summary.json", '{"status": "ok"}\n')
    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, _half_then_fail)
    assert target.read_text() == '{"status": "ok"}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


# --- the output folder of a run (spec/CLI.md "Publishing output")

import errno  # noqa: E402
import os  # noqa: E402
import signal  # noqa: E402
import time  # noqa: E402

from flexarm import io as fio  # noqa: E402
from flexarm.io import OutputFolder, OutputFolderError, check_output_folder, deferred_signals  # noqa: E402


def _text(s):
    return lambda fh: fh.write(s.encode())


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if ".tmp-" in p.name or ".old-" in p.name)


def test_a_run_publishes_its_folder_whole(tmp_path):
    out = tmp_path / "res"
    with OutputFolder(out) as f:
        f.write("trace.csv", _text("t\n0\n"))
        assert not out.exists()  # nothing is visible before the swap
        [temp] = _leftovers(tmp_path)
        prefix = f".res.tmp-{os.getpid()}-"  # the process id, then 12 random hex digits
        assert temp.startswith(prefix) and len(temp) == len(prefix) + 12
        f.write("summary.json", _text("{}\n"))
        f.publish()
    assert sorted(p.name for p in out.iterdir()) == ["summary.json", "trace.csv"]
    assert _leftovers(tmp_path) == []
    assert (out / "trace.csv").stat().st_mode & 0o044 == 0o044


def test_publishing_replaces_every_earlier_output_stale_plots_included(tmp_path):
    out = tmp_path / "res"
    with OutputFolder(out) as f:
        for name in ("trace.csv", "summary.json", "overview.png", "error.png"):
            f.write(name, _text("old"))
        f.publish()
    with OutputFolder(out) as f:
        f.write("trace.csv", _text("new"))
        f.write("summary.json", _text("new"))
        f.publish()
    assert sorted(p.name for p in out.iterdir()) == ["summary.json", "trace.csv"]
    assert (out / "trace.csv").read_text() == "new" and _leftovers(tmp_path) == []


def test_a_failure_before_the_swap_publishes_nothing_and_leaves_nothing(tmp_path):
    out = tmp_path / "res"
    with OutputFolder(out) as f:
        f.write("trace.csv", _text("old"))
        f.publish()

    def disk_full(fh):
        fh.write(b"t,q\n")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(OSError) as info:
        with OutputFolder(out) as f:
            f.write("summary.json", _text("{}"))
            f.write("trace.csv", disk_full)
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(out / "trace.csv")
    assert [p.name for p in out.iterdir()] == ["trace.csv"] and (out / "trace.csv").read_text() == "old"
    assert _leftovers(tmp_path) == []


def test_an_interrupt_while_writing_removes_the_temporary_folder(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        with OutputFolder(tmp_path / "res") as f:
            f.write("trace.csv", _half_then_fail)
    assert list(tmp_path.iterdir()) == []


def test_a_taken_temporary_name_is_skipped_and_a_planted_link_never_followed(tmp_path, monkeypatch):
    victim = tmp_path / "victim"
    victim.mkdir()
    planted = tmp_path / f".res.tmp-{os.getpid()}-aaaaaaaaaaaa"
    planted.symlink_to(victim)
    names = iter(["aaaaaaaaaaaa", "bbbbbbbbbbbb"])
    monkeypatch.setattr(fio.secrets, "token_hex", lambda n: next(names))
    with OutputFolder(tmp_path / "res") as f:
        assert f.temp.name == f".res.tmp-{os.getpid()}-bbbbbbbbbbbb"
        f.write("trace.csv", _text("x"))
        f.publish()
    assert list(victim.iterdir()) == []
    assert planted.is_symlink()


def test_files_are_created_new_never_through_a_link(tmp_path):
    target = tmp_path / "elsewhere.csv"
    with OutputFolder(tmp_path / "res") as f:
        (f.temp / "trace.csv").symlink_to(target)
        with pytest.raises(OSError):
            f.write("trace.csv", _text("x"))
    assert not target.exists() and _leftovers(tmp_path) == []


def test_only_output_names_are_written(tmp_path):
    with OutputFolder(tmp_path / "res") as f:
        for bad in ("notes.txt", "../trace.csv", ".png", "a/b.png"):
            with pytest.raises(ValueError):
                f.write(bad, _text("x"))


@pytest.mark.parametrize("setup, says", [
    (lambda d: (d.mkdir(), (d / "notes.txt").write_text("mine")), "not flexarm's outputs"),
    (lambda d: (d.mkdir(), (d / "plots.png").mkdir()), "not flexarm's outputs"),
    (lambda d: (d.mkdir(), (d / ".hidden").write_text("")), "not flexarm's outputs"),
    (lambda d: d.write_text("a file"), "not a folder"),
    (lambda d: d.symlink_to(d.parent), "symbolic link"),
])
def test_a_folder_that_is_not_flexarms_is_refused(tmp_path, setup, says):
    d = tmp_path / "res"
    setup(d)
    with pytest.raises(OutputFolderError) as info:
        check_output_folder(d, "res")
    assert info.value.key == "res" and says in info.value.rule


def test_a_folder_of_flexarm_outputs_or_none_is_accepted(tmp_path):
    check_output_folder(tmp_path / "absent")
    d = tmp_path / "res"
    d.mkdir()
    check_output_folder(d)
    for name in ("trace.csv", "summary.json", "overview.png", "x.png"):
        (d / name).write_text("")
    check_output_folder(d)


def test_the_previous_run_is_kept_if_something_else_appeared_in_it(tmp_path):
    out = tmp_path / "res"
    with OutputFolder(out) as f:
        f.write("trace.csv", _text("old"))
        f.publish()
    (out / "notes.txt").write_text("added meanwhile")
    with OutputFolder(out) as f:
        f.write("trace.csv", _text("new"))
        f.publish()
    assert (out / "trace.csv").read_text() == "new"
    [old] = [p for p in tmp_path.iterdir() if ".old-" in p.name]
    assert [p.name for p in old.iterdir()] == ["notes.txt"] and "kept" in f.warnings[0]


def test_signals_are_deferred_inside_a_block_and_raised_after_it(tmp_path):
    # raise_signal delivers to this thread before it returns (os.kill may reach another thread of the
    # process, which a loaded machine can leave unscheduled); the Python handler then runs at the next
    # bytecode boundary, so the busy loops give it every chance to run where it would
    def spin(seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            pass

    fio.install_signal_handlers()
    try:
        with pytest.raises(fio.Interrupted) as info:
            with deferred_signals():
                signal.raise_signal(signal.SIGTERM)
                spin(0.2)  # inside the block the handler only notes the signal
                marker = True
        assert marker and info.value.signum == signal.SIGTERM and info.value.exit_status == 143
        with pytest.raises(fio.Interrupted) as info:
            signal.raise_signal(signal.SIGINT)
            spin(5.0)
        assert info.value.exit_status == 130
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)


def test_a_signal_before_the_swap_publishes_nothing(tmp_path):
    fio.install_signal_handlers()
    try:
        out = tmp_path / "res"
        with pytest.raises(fio.Interrupted):
            with OutputFolder(out) as f:
                f.write("trace.csv", _text("x"))
                with deferred_signals():
                    signal.raise_signal(signal.SIGTERM)
                    for _ in range(1000):
                        pass
                    f.publish()
        assert not out.exists() and _leftovers(tmp_path) == []
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)


def test_the_trace_writer_matches_the_library_writer(tmp_path):
    import flexarm

    r = flexarm.simulate(sim__t_final=0.5)
    with OutputFolder(tmp_path / "res") as f:
        f.write("trace.csv", lambda fh: fio.write_trace(fh, r))
        f.publish()
    assert (tmp_path / "res" / "trace.csv").read_bytes() == r.write_csv(tmp_path / "t.csv").read_bytes()
    import numpy as np

    back = np.loadtxt(tmp_path / "res" / "trace.csv", delimiter=",", skiprows=1)
    assert np.array_equal(back, r.table())


def _dead_pid() -> int:
    """The id of a process that has exited (and been reaped)."""
    import subprocess

    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


def test_a_killed_runs_folder_is_removed_by_the_next_run_and_nothing_else(tmp_path):
    dead, live = _dead_pid(), os.getpid()
    left = {name: tmp_path / name for name in (
        f".res.tmp-{dead}-0123abcd",        # a run killed by SIGKILL: removed
        f".res.old-{dead}-x_y-1",           # DIR set aside when it was killed: removed
        f".res.tmp-{live}-0123abcd",        # a live run's folder: kept
        f".res.tmp-{dead}",                 # not the pattern: kept
        f".res.tmp-{dead}-has-notes",       # holds something else: kept
        f".other.tmp-{dead}-0123abcd",      # another DIR's: kept
        f".res.tmp-{dead}-link",            # a link: kept, never followed
    )}
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "trace.csv").write_text("precious")
    for name, p in left.items():
        if name.endswith("-link"):
            p.symlink_to(victim)
        else:
            p.mkdir()
            (p / "trace.csv").write_text("old")
            (p / "overview.png").write_text("old")
    (left[f".res.tmp-{dead}-has-notes"] / "notes.txt").write_text("mine")
    with OutputFolder(tmp_path / "res") as f:
        f.write("trace.csv", _text("new"))
        f.publish()
    assert (tmp_path / "res" / "trace.csv").read_text() == "new"
    gone = {f".res.tmp-{dead}-0123abcd", f".res.old-{dead}-x_y-1"}
    for name, p in left.items():
        assert p.is_symlink() or p.exists() != (name in gone), name
    assert (victim / "trace.csv").read_text() == "precious"
    assert fio.remove_leftovers(tmp_path / "res") == []

"""Hostile input on the new surfaces (spec/CLI.md "Paths and names"): nothing outside flexarm's own
files is deleted or replaced, names stay inside out/, report pages escape every field, sweep folders
survive concurrent and altered chunks, and the Python API refuses what it cannot do."""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import stat
import subprocess
import sys

import pytest

import flexarm
from flexarm import cli, report
from flexarm.paths import PathError, check_name

pytest.importorskip("pyarrow")

import pyarrow as pa  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

from flexarm import sweep as sweep_mod  # noqa: E402
from flexarm.sweep import Sweep, SweepError, read_results, run_sweep  # noqa: E402

ARGS = ["--grid", "plant.stiffness=[20, 30, 40]", "--random", "plant.link_inertia={uniform=[0.3, 0.4]}",
        "--samples", "2", "--seed", "3", "--set", "sim.t_final=0.5", "--no-progress"]


def _sweep_obj() -> Sweep:
    return Sweep(None, grid={"plant.stiffness": [20, 30, 40]}, random={"plant.link_inertia": {"uniform": [0.3, 0.4]}},
                 samples=2, seed=3, overrides={"sim.t_final": 0.5})


@pytest.fixture(scope="module")
def clean_rows():
    return run_sweep(_sweep_obj(), progress=False)


def _victim(tmp_path):
    """A folder of someone else's files, dotfiles included."""
    v = tmp_path / "victim"
    v.mkdir()
    for name in (".bashrc", ".part-000000000.parquet.abcdefgh.tmp", "thesis.tex", "part-000000000.parquet"):
        (v / name).write_text(f"precious {name}")
    return v


def _intact(v) -> bool:
    return sorted(p.name for p in v.iterdir()) == sorted(
        [".bashrc", ".part-000000000.parquet.abcdefgh.tmp", "thesis.tex", "part-000000000.parquet"]) and all(
        (v / n).read_text() == f"precious {n}" for n in os.listdir(v))


def _one_line_error(err: str, *words: str) -> None:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])


# ------------------------------------------------------------------------------------------------
# 1. nothing outside flexarm's own files deleted; names stay inside out/


def test_parts_linked_to_another_folder_is_refused_and_its_files_kept(tmp_path, capsys):
    out = tmp_path / "sw"
    assert sweep_mod.main([*ARGS, "--out", str(out), "--chunk", "2"]) == 0
    victim = _victim(tmp_path)
    shutil.rmtree(out / "parts")
    (out / "results.parquet").unlink()
    os.symlink(victim, out / "parts")
    capsys.readouterr()
    assert sweep_mod.main([*ARGS, "--out", str(out)]) == 2  # resume
    _one_line_error(capsys.readouterr().err, str(out / "parts"), "symbolic link")
    assert sweep_mod.main([*ARGS, "--out", str(out), "--fresh"]) == 2
    assert sweep_mod.main(["--grid", "plant.stiffness=[5]", "--out", str(out), "--fresh"]) == 2  # another sweep
    assert _intact(victim) and os.path.islink(out / "parts")


def test_sweep_folder_that_is_a_link_or_holds_links_is_refused(tmp_path, capsys):
    victim = _victim(tmp_path)
    os.symlink(victim, tmp_path / "linked")
    assert sweep_mod.main([*ARGS, "--out", str(tmp_path / "linked"), "--fresh"]) == 2
    _one_line_error(capsys.readouterr().err, "symbolic link")
    out = tmp_path / "sw"
    assert sweep_mod.main([*ARGS, "--out", str(out)]) == 0
    (out / "results.parquet").unlink()
    os.symlink(victim / "thesis.tex", out / "results.parquet")  # --fresh would have unlinked it
    assert sweep_mod.main([*ARGS, "--out", str(out), "--fresh"]) == 2
    _one_line_error(capsys.readouterr().err, "results.parquet", "symbolic link")
    assert _intact(victim)


def test_resume_and_fresh_delete_only_the_sweeps_own_files(tmp_path, capsys, clean_rows):
    out = tmp_path / "sw"
    assert sweep_mod.main([*ARGS, "--out", str(out), "--chunk", "2"]) == 0
    parts = out / "parts"
    (parts / ".part-000000002.parquet.k2j4h6g8.tmp").write_bytes(b"cut short")  # a chunk a kill cut short
    (parts / ".nfs000123").write_text("not flexarm's")
    (out / ".notes").write_text("not flexarm's")
    assert sweep_mod.main([*ARGS, "--out", str(out)]) == 0
    assert not (parts / ".part-000000002.parquet.k2j4h6g8.tmp").exists()
    assert (parts / ".nfs000123").read_text() == "not flexarm's" and (out / ".notes").exists()
    (parts / "mine.txt").write_text("not a chunk")
    assert sweep_mod.main([*ARGS, "--out", str(out), "--fresh"]) == 2  # refused before deleting anything
    _one_line_error(capsys.readouterr().err, "mine.txt")
    assert len(list(parts.glob("part-*.parquet"))) == 3
    (parts / "mine.txt").unlink()
    assert sweep_mod.main(["--grid", "plant.stiffness=[20]", "--set", "sim.t_final=0.5", "--no-progress",
                           "--out", str(out), "--fresh"]) == 0
    assert read_results(out).num_rows == 1 and (parts / ".nfs000123").exists() and (out / ".notes").exists()


@pytest.mark.parametrize("name", ["../../escaped", "..", "a/b", "/tmp/x", ".hidden", "with space", "x" * 101, ""])
def test_a_sweep_name_is_one_folder_name(tmp_path, monkeypatch, capsys, name):
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    with pytest.raises(SweepError) as exc:
        Sweep(None, grid={"plant.stiffness": [20]}, name=name)
    assert exc.value.key == "name"
    (work / "s.toml").write_text(f'name = {json.dumps(name)}\n[grid]\n"plant.stiffness" = [20]\n')
    assert sweep_mod.main(["s.toml", "--no-progress"]) == 2
    _one_line_error(capsys.readouterr().err, "name:")
    assert sweep_mod.main(["--grid", "plant.stiffness=[20]", "--name", name, "--no-progress"]) == 2
    assert sorted(os.listdir(tmp_path)) == ["a"] and sorted(os.listdir(work)) == ["s.toml"]


def test_one_name_rule_for_scenarios_and_sweeps():
    assert check_name("name", "gains_2.v-1") == "gains_2.v-1"
    for bad in ("../x", "-x", "é", "x" * 101):
        with pytest.raises(PathError):
            check_name("name", bad)
    with pytest.raises(flexarm.ScenarioError) as exc:
        flexarm.load_scenario(None, {"name": "x" * 5000})
    assert exc.value.key == "name" and "at most 100 characters" in exc.value.rule
    assert flexarm.load_scenario(None, {"name": "x" * 100}).name == "x" * 100


# ------------------------------------------------------------------------------------------------
# 2. special files are never replaced


def _specials(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    out = [fifo]
    if os.geteuid() == 0:  # a character device of our own, never the real /dev/null
        dev = tmp_path / "null"
        os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        out.append(dev)
    return out


def _same_special(path, st) -> bool:
    now = os.lstat(path)
    return stat.S_IFMT(now.st_mode) == stat.S_IFMT(st.st_mode) and now.st_ino == st.st_ino


def _run_folder(path, scenario=None):
    sc = scenario or flexarm.load_scenario(None, {"sim.t_final": 1.0})
    r = flexarm.simulate(sc)
    path.mkdir(exist_ok=True)
    r.write_csv(path / "trace.csv")
    r.write_summary(path / "summary.json")
    (path / "scenario.json").write_text(json.dumps(sc.to_dict()))
    return r


def test_report_out_and_write_csv_refuse_fifos_and_devices(tmp_path, capsys):
    run = tmp_path / "run"
    r = _run_folder(run)
    for special in _specials(tmp_path):
        st = os.lstat(special)
        assert report.main([str(run), "--out", str(special)]) == 2
        _one_line_error(capsys.readouterr().err, str(special), "regular files")
        with pytest.raises(PathError, match="regular files"):
            r.write_csv(special)
        with pytest.raises(PathError):
            r.write_summary(special)
        assert _same_special(special, st)
    assert not (run / "report.html").exists()
    assert not [n for n in os.listdir(tmp_path) if n.endswith(".tmp")]


def test_analyze_out_refuses_a_fifo_in_its_folder(tmp_path, capsys):
    out = tmp_path / "an"
    out.mkdir()
    os.mkfifo(out / "analysis.json")
    st = os.lstat(out / "analysis.json")
    assert cli.main(["analyze", "--set", "sim.t_final=3", "--t0", "1", "--points", "5", "--out", str(out)]) == 2
    _one_line_error(capsys.readouterr().err, "analysis.json", "is a FIFO")
    assert _same_special(out / "analysis.json", st) and os.listdir(out) == ["analysis.json"]


def test_write_csv_never_writes_through_or_replaces_a_link(tmp_path):
    r = _run_folder(tmp_path / "run")
    target = tmp_path / "elsewhere.csv"
    target.write_text("someone's data")
    os.symlink(target, tmp_path / "link.csv")
    with pytest.raises(PathError, match="symbolic link"):
        r.write_csv(tmp_path / "link.csv")
    assert os.path.islink(tmp_path / "link.csv") and target.read_text() == "someone's data"
    assert r.write_csv(tmp_path / "plain.csv").is_file()  # a regular file is replaced as before


# ------------------------------------------------------------------------------------------------
# 3. report pages escape every field; a link leaving a run folder is refused

PAYLOADS = ["<script>alert(1)</script>", '<meta http-equiv="refresh" content="0;url=data:,x">', "<form action=x>",
            '"><img src=x>']


def _no_raw_markup(page: str) -> None:
    low = page.lower()
    assert "<script" not in low and "<form" not in low and "http-equiv=\"refresh" not in low
    assert "<img src=x" not in low and "&lt;script&gt;" in low


def test_sweep_report_escapes_every_field_of_the_folder(tmp_path):
    out = tmp_path / "sw"
    run_sweep(_sweep_obj(), out, progress=False)
    meta = json.loads((out / "sweep.json").read_text())
    meta["spec"]["name"] = PAYLOADS[0]
    meta["spec"]["scenario"]["name"] = PAYLOADS[1]
    meta["spec"]["random"]["plant.link_inertia"] = {"uniform": [PAYLOADS[2], 0.4]}
    (out / "sweep.json").write_text(json.dumps(meta))
    t = pq.read_table(out / "results.parquet")
    n = t.num_rows
    t = t.set_column(t.column_names.index("reason"), "reason", pa.array([PAYLOADS[3]] * n))
    t = t.set_column(t.column_names.index("status"), "status", pa.array([PAYLOADS[0]] * n))
    pq.write_table(t, out / "results.parquet")
    assert report.main([str(out)]) == 0
    page = (out / "report.html").read_text(encoding="utf-8")
    _no_raw_markup(page)
    assert "&lt;meta http-equiv=" in page and "&lt;form action=x&gt;" in page


def test_sweep_report_refuses_a_wrongly_typed_sweep_json(tmp_path, capsys):
    out = tmp_path / "sw"
    run_sweep(_sweep_obj(), out, progress=False)
    meta = json.loads((out / "sweep.json").read_text())
    meta["spec"]["samples"] = "<form>"
    (out / "sweep.json").write_text(json.dumps(meta))
    assert report.main([str(out)]) == 2
    _one_line_error(capsys.readouterr().err, "sweep.json", "wrong type")
    meta["spec"]["samples"] = 2
    meta["spec"]["grid"] = {"<b>x</b>": [1.0]}  # a key the results do not have
    (out / "sweep.json").write_text(json.dumps(meta))
    assert report.main([str(out)]) == 2
    _one_line_error(capsys.readouterr().err, "no column")
    assert not (out / "report.html").exists()


def test_run_report_escapes_summary_fields(tmp_path):
    run = tmp_path / "run"
    _run_folder(run)
    s = json.loads((run / "summary.json").read_text())
    s["reason"] = PAYLOADS[0]
    s[PAYLOADS[2]] = PAYLOADS[1]
    s["warnings"] = [{"key": PAYLOADS[3], "message": PAYLOADS[0]}]
    (run / "summary.json").write_text(json.dumps(s))
    assert report.main([str(run)]) == 0
    page = (run / "report.html").read_text(encoding="utf-8")
    _no_raw_markup(page)
    assert "&lt;form action=x&gt;" in page


@pytest.mark.parametrize("key, value", [("rms_error", "<x>"), ("rms_error", [1]), ("steps", True),
                                        ("warnings", None), ("warnings", ["text"]), ("status", 3)])
def test_run_report_refuses_wrongly_typed_summary_fields(tmp_path, capsys, key, value):
    run = tmp_path / "run"
    _run_folder(run)
    s = json.loads((run / "summary.json").read_text())
    s[key] = value
    (run / "summary.json").write_text(json.dumps(s))
    code = report.main([str(run)])
    err = capsys.readouterr().err
    if key == "warnings" and value is None:  # no warnings: the page is written
        assert code == 0
        return
    assert code == 2
    _one_line_error(err, "summary.json", key)
    assert not (run / "report.html").exists()


@pytest.mark.parametrize("name", ["summary.json", "trace.csv", "scenario.json"])
def test_run_folder_file_that_links_out_of_the_folder_is_refused(tmp_path, capsys, name):
    run = tmp_path / "run"
    _run_folder(run)
    secret = tmp_path / "secret"
    shutil.move(run / name, secret)
    os.symlink(secret, run / name)
    assert report.main([str(run)]) == 2
    _one_line_error(capsys.readouterr().err, name, "symbolic link")
    assert not (run / "report.html").exists()
    assert cli.main(["analyze", str(run)]) == 2
    _one_line_error(capsys.readouterr().err, name, "symbolic link")


def test_sweep_folder_file_that_links_out_is_refused_by_the_report(tmp_path, capsys):
    out = tmp_path / "sw"
    run_sweep(_sweep_obj(), out, progress=False)
    shutil.move(out / "sweep.json", tmp_path / "elsewhere.json")
    os.symlink(tmp_path / "elsewhere.json", out / "sweep.json")
    assert report.main([str(out)]) == 2
    _one_line_error(capsys.readouterr().err, "sweep.json", "symbolic link")
    assert not (out / "report.html").exists()


# ------------------------------------------------------------------------------------------------
# 4. sweep folders: one sweep at a time; chunks checked on resume


def test_a_sweep_folder_in_use_is_refused_at_once(tmp_path, capsys):
    out = tmp_path / "sw"
    out.mkdir()
    fd = os.open(out / ".sweep.lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        assert sweep_mod.main([*ARGS, "--out", str(out)]) == 2
        _one_line_error(capsys.readouterr().err, f"sweep folder {out} is in use by another sweep")
        assert sorted(os.listdir(out)) == [".sweep.lock"]
    finally:
        os.close(fd)
    assert sweep_mod.main([*ARGS, "--out", str(out)]) == 0  # the lock is gone with its holder


def test_two_sweeps_into_one_folder_at_once_leave_one_whole_result(tmp_path, clean_rows):
    out = tmp_path / "sw"
    cmd = [sys.executable, "-m", "flexarm.sweep", *ARGS, "--threads", "1", "--out", str(out)]
    procs = [subprocess.Popen(cmd + ["--chunk", c], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for c in ("1", "2")]
    results = [(p.wait(timeout=120), p.stderr.read()) for p in procs]
    for p in procs:
        p.stdout.close()
        p.stderr.close()
    assert all(code in (0, 2) for code, _ in results) and any(code == 0 for code, _ in results), results
    for code, err in results:
        if code == 2:
            assert "is in use by another sweep" in err
    assert read_results(out).equals(clean_rows)
    assert sweep_mod.main([*ARGS, "--out", str(out)]) == 0  # and a rerun is fine


def test_overlapping_chunks_of_two_chunk_sizes_are_discarded_not_fatal(tmp_path, capsys, clean_rows):
    a, b = tmp_path / "a", tmp_path / "b"
    assert sweep_mod.main([*ARGS, "--out", str(a), "--chunk", "2"]) == 0
    assert sweep_mod.main([*ARGS, "--out", str(b), "--chunk", "3"]) == 0
    shutil.copy(b / "parts" / "part-000000003.parquet", a / "parts")  # rows 3-5 over a's 2-3 and 4-5
    (a / "results.parquet").unlink()
    capsys.readouterr()
    assert sweep_mod.main([*ARGS, "--out", str(a)]) == 0
    err = capsys.readouterr().err
    assert "part-000000003.parquet: discarded" in err and "another chunk" in err
    assert read_results(a).equals(clean_rows)


def _rewrite_chunk(path, change):
    t = pq.read_table(path)
    meta = t.schema.metadata
    pq.write_table(change(t).replace_schema_metadata(meta), path)


def test_altered_or_foreign_chunks_are_discarded_and_rerun(tmp_path, capsys, clean_rows):
    out = tmp_path / "sw"
    assert sweep_mod.main([*ARGS, "--out", str(out), "--chunk", "2"]) == 0
    parts = out / "parts"
    # altered figures (the metadata kept): caught by the chunk's digest
    col = "rms_error"
    _rewrite_chunk(parts / "part-000000000.parquet",
                   lambda t: t.set_column(t.column_names.index(col), col, pa.array([1.0] * t.num_rows)))
    # more rows than the sweep has (indices 2..9 for a 6-variant sweep)
    _rewrite_chunk(parts / "part-000000002.parquet",
                   lambda t: pa.concat_tables([t] * 4).set_column(0, "index", pa.array(range(2, 10), pa.int64())))
    # a chunk of no sweep of this folder (no digest at all)
    t = pq.read_table(parts / "part-000000004.parquet")
    pq.write_table(t.replace_schema_metadata(None), parts / "part-000000004.parquet")
    (out / "results.parquet").unlink()
    capsys.readouterr()
    assert sweep_mod.main([*ARGS, "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert err.count("discarded") == 3 and "altered" in err and "index range" in err and "another sweep" in err
    assert read_results(out).equals(clean_rows)


# ------------------------------------------------------------------------------------------------
# 5. the Python API refuses what it cannot do


@pytest.mark.parametrize("name", ["benchmark", "two_link_planar", "quanser_flexible_link"])
def test_own_controller_without_sampled_control_is_refused(name):
    """A controller of one's own runs sampled on every plant kind (docs/options.md): continuous control
    is refused naming controller.sample_period, before anything runs."""
    sc = flexarm.load_scenario(name, {"controller.sample_period": 0.0})
    with pytest.raises(flexarm.ScenarioError) as exc:
        flexarm.simulate(sc, controller=lambda t, m, r, s: (0.0, s))
    assert exc.value.key == "controller.sample_period"


def test_own_controller_on_the_arm_gives_one_torque_per_joint():
    sc = flexarm.load_scenario("two_link_planar", {"controller.sample_period": 1e-3, "sim.t_final": 0.01})
    with pytest.raises(ValueError, match=r"u must have shape \(2,\)"):
        flexarm.simulate(sc, controller=lambda t, m, r, s: (0.0, s))


@pytest.mark.parametrize("u, state", [("1.5", None), (None, None), (True, None), ([1.5], None),
                                      (0.0, {"J_hat": "0.3"})])
def test_controller_outputs_must_be_real_numbers(u, state):
    sc = flexarm.load_scenario(None, {"controller.sample_period": 1e-3, "sim.t_final": 0.01})
    with pytest.raises(TypeError, match="must be a real number"):
        flexarm.simulate(sc, controller=lambda t, m, r, s: (u, state))
    with pytest.raises(TypeError, match=r"must return \(u, state\)"):
        flexarm.simulate(sc, controller=lambda t, m, r, s: 1.5)
    import numpy as np

    r = flexarm.simulate(sc, controller=lambda t, m, r, s: (np.float32(0.0), {"J_hat": np.array(0.3)}))
    assert r.summary.steps == sc.sim.steps and float(r.J_hat[-1]) == pytest.approx(0.3)


@pytest.mark.parametrize("kwargs, key", [({"chunk_size": -5}, "chunk_size"), ({"chunk_size": 0}, "chunk_size"),
                                         ({"chunk_size": 2.5}, "chunk_size"), ({"chunk_size": True}, "chunk_size"),
                                         ({"threads": -1}, "threads"), ({"threads": "4"}, "threads"),
                                         ({"progress": "yes"}, "progress"), ({"fresh": 1}, "fresh"),
                                         ({"out": 5}, "out"), ({"executor": "local"}, "executor")])
def test_run_sweep_arguments_are_checked(tmp_path, kwargs, key):
    with pytest.raises(SweepError) as exc:
        run_sweep(_sweep_obj(), **kwargs)
    assert exc.value.key == key
    with pytest.raises(SweepError) as exc:
        run_sweep({"grid": {}}, progress=False)
    assert exc.value.key == "sweep"
    assert not os.listdir(tmp_path)

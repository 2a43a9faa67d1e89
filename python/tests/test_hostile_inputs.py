"""Hostile input, part two (spec/CLI.md "Reading input", "URDF files", "Sizes"): URDF paths that are
FIFOs or devices, URDFs no rigid body has, relative URDFs beside the scenario file, sizes refused
before anything is allocated, and run folders whose trace was altered."""

from __future__ import annotations

import csv
import os
import pathlib
import shutil
import threading

import pytest

import flexarm
from flexarm import arm, cli, urdf
from flexarm.scenario import ScenarioError, load_scenario

DATA = pathlib.Path(flexarm.__file__).parent / "data"
ONE_LINK = (DATA / "urdf" / "one_link.urdf").read_text()
needs_arm = pytest.mark.skipif(not arm.available, reason="flexarm built without Pinocchio")


def _one_line_error(err: str, *words: str) -> None:
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    for w in words:
        assert w in lines[0], (w, lines[0])


def _arm_toml(folder: pathlib.Path, urdf_name: str, name: str = "arm.toml") -> pathlib.Path:
    p = folder / name
    p.write_text(f'name = "one"\n[plant]\nkind = "flexible_joint"\n[arm]\nurdf = "{urdf_name}"\ngravity = 0.0\n'
                 'stiffness = [40.0]\nmotor_inertia = [0.05]\n[sim]\nt_final = 0.05\n')
    return p


def _validate(capsys, *args) -> tuple[int, str, str]:
    rc = cli.main(["scenario", "validate", *args])
    out, err = capsys.readouterr()
    return rc, out, err


# ------------------------------------------------------------------------------------------------
# URDF files: special files refused before reading, the size cap, names, inertias

def test_a_urdf_that_is_a_fifo_is_refused_without_waiting(tmp_path, capsys):
    os.mkfifo(tmp_path / "pipe.urdf")
    sc = _arm_toml(tmp_path, "pipe.urdf")
    done = []
    t = threading.Thread(target=lambda: done.append(_validate(capsys, str(sc))), daemon=True)
    t.start()
    t.join(20)
    assert not t.is_alive(), "a FIFO as arm.urdf blocked"
    rc, _, err = done[0]
    assert rc == 2
    _one_line_error(err, "arm.urdf", "must be a regular file", "FIFO")


def test_a_urdf_that_is_a_device_is_refused(tmp_path):
    dev = tmp_path / "zero.urdf"
    try:
        os.mknod(dev, 0o600 | 0o020000, os.makedev(1, 5))  # a character device of its own, never the real /dev/zero
    except (PermissionError, OSError):
        pytest.skip("no permission to make a device node here")
    with pytest.raises(ScenarioError) as e:
        urdf.check_urdf(str(dev))
    assert e.value.key == "arm.urdf" and "character device" in e.value.rule


def test_a_urdf_larger_than_the_cap_is_refused_unread(tmp_path):
    big = tmp_path / "big.urdf"
    with open(big, "wb") as fh:
        fh.truncate(urdf.MAX_URDF_BYTES + 1)  # sparse: nothing to read, and nothing is
    with pytest.raises(ScenarioError) as e:
        urdf.check_urdf(str(big))
    assert e.value.key == "arm.urdf" and "larger than 16,777,216 bytes" in e.value.rule


@pytest.mark.parametrize("value", ["one_link.urdf\0junk", "one\x01link.urdf"])
def test_control_characters_in_arm_urdf_are_refused(value):
    with pytest.raises(ScenarioError) as e:
        urdf.check_urdf(value)
    assert e.value.key == "arm.urdf" and "control characters" in e.value.rule


def _urdf_with(tmp_path, **inertia) -> str:
    text = ONE_LINK
    if "mass" in inertia:
        text = text.replace('<mass value="1.0"/>', f'<mass value="{inertia.pop("mass")}"/>')
    attrs = {"ixx": "0.2", "iyy": "0.2", "izz": "0.35", "ixy": "0", "ixz": "0", "iyz": "0", **inertia}
    text = text.replace('<inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.35"/>',
                        "<inertia " + " ".join(f'{k}="{v}"' for k, v in attrs.items()) + "/>")
    p = tmp_path / "bad.urdf"
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize("change, words", [
    ({"mass": "nan"}, ["link 'link'", "<mass value> must be finite"]),
    ({"mass": "-1"}, ["link 'link'", "mass must be >= 0"]),
    ({"mass": "0"}, ["link 'link'", "a mass of 0 needs an inertia of 0"]),
    ({"mass": "0", "ixx": "0", "iyy": "0", "izz": "0"}, ["joint 'joint'", "moves link 'link', which has no mass"]),
    ({"izz": "0.5"}, ["link 'link'", "triangle inequality ixx + iyy >= izz"]),
    ({"ixy": "0.3"}, ["link 'link'", "positive semi-definite"]),
    ({"ixx": "abc"}, ["link 'link'", "<inertia ixx> must be a number"]),
])
def test_an_inertia_no_rigid_body_has_is_named_with_its_link_and_rule(tmp_path, change, words):
    path = _urdf_with(tmp_path, **change)
    with pytest.raises(ScenarioError) as e:
        urdf.check_urdf(path)
    assert e.value.key == "arm.urdf"
    for w in words:
        assert w in e.value.rule, (w, e.value.rule)


def test_a_locked_massless_joint_is_not_refused(tmp_path):
    path = _urdf_with(tmp_path, mass="0", ixx="0", iyy="0", izz="0")
    assert urdf.check_urdf(path, locked_joints="joint") == path


def test_the_shipped_urdfs_pass():
    for f in (DATA / "urdf").glob("*.urdf"):
        urdf.check_urdf(str(f))


def test_malformed_xml_and_names_with_control_characters(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text(ONE_LINK.replace("</robot>", ""))
    with pytest.raises(ScenarioError, match="is not well-formed XML"):
        urdf.check_urdf(str(bad))
    bad.write_text(ONE_LINK.replace('name="link"', 'name="li&#x9;nk"'))
    with pytest.raises(ScenarioError, match="the link name 'li\\\\tnk' must not hold control characters"):
        urdf.check_urdf(str(bad))


@needs_arm
def test_urdf_parser_console_output_is_folded_into_the_one_error_line(tmp_path, capfd):
    (tmp_path / "nochild.urdf").write_text(ONE_LINK.replace('<child link="link"/>', ""))
    sc = _arm_toml(tmp_path, "nochild.urdf")
    rc = cli.main(["scenario", "validate", str(sc)])
    _, err = capfd.readouterr()
    assert rc == 2
    _one_line_error(err, "arm.urdf", "the URDF parser:", "missing a parent and/or child link")


# ------------------------------------------------------------------------------------------------
# relative arm.urdf beside the scenario file; scenario validate checks an arm as run does

@needs_arm
def test_a_relative_urdf_resolves_against_the_scenario_files_folder(tmp_path, monkeypatch):
    folder = tmp_path / "robots"
    folder.mkdir()
    (folder / "mine.urdf").write_text(ONE_LINK)
    sc_path = _arm_toml(folder, "mine.urdf")
    elsewhere = tmp_path / "work"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the working folder holds no mine.urdf
    sc = load_scenario(sc_path)
    assert sc.arm.urdf == str(folder / "mine.urdf")
    assert flexarm.simulate(sc).summary.ok
    # a name not beside the scenario file is looked up as before (the shipped URDFs)
    assert load_scenario(_arm_toml(folder, "one_link.urdf", "shipped.toml")).arm.urdf == "one_link.urdf"


@needs_arm
def test_scenario_validate_checks_an_arm_as_run_does(tmp_path, capsys):
    sc = _arm_toml(tmp_path, "missing.urdf")
    rc, _, err = _validate(capsys, str(sc))
    assert rc == 2
    _one_line_error(err, "arm.urdf", "no URDF file 'missing.urdf'")
    rc, _, err = _validate(capsys, "two_link_planar", "--set", "arm.stiffness=[1.0]")
    assert rc == 2
    _one_line_error(err, "arm.stiffness", "one entry per joint: 2")
    rc, out, _ = _validate(capsys, "two_link_planar", "benchmark", "--set", "arm.stiffness=[1.0]")
    assert rc == 2 and out.splitlines()[0].startswith("two_link_planar: invalid: arm.stiffness")
    rc, out, _ = _validate(capsys, "two_link_planar")
    assert rc == 0 and "first elastic mode 47.3867 rad/s at q0" in out  # the arm's, not the one-joint default's


# ------------------------------------------------------------------------------------------------
# sizes refused before anything is allocated

@needs_arm
def test_the_trace_size_rule_counts_the_arms_real_columns(capsys):
    # scenario validate applies run's checks (so a regression here never starts the 12 GB run)
    rc, _, err = _validate(capsys, "panda_elastic", "--set", "sim.t_final=2000")
    assert rc == 2
    _one_line_error(err, "sim.t_final", "10,000,001 samples of 148 columns", "sim.record_every = 13")
    # the record_every it names is enough
    names, _ = flexarm.simulation.check_run(load_scenario("panda_elastic", {"sim.t_final": 2000, "sim.record_every": 13}))
    assert len(names) == 148


def test_sweep_counts_are_refused_before_allocating():
    from flexarm.sweep import MAX_VARIANTS, Sweep, SweepError

    with pytest.raises(SweepError) as e:
        Sweep(None, grid={"plant.stiffness": {"linspace": [10, 40, 1e9]}})
    assert e.value.key == "grid.plant.stiffness" and "at most 1,000,000" in e.value.rule
    with pytest.raises(SweepError) as e:
        Sweep(None, samples=10 ** 12)
    assert e.value.key == "samples"
    with pytest.raises(SweepError) as e:
        Sweep(None, grid={"plant.stiffness": {"linspace": [10, 40, 1000]},
                          "plant.link_inertia": {"linspace": [0.2, 0.5, 1001]}})
    assert e.value.key == "grid.plant.link_inertia" and f"{MAX_VARIANTS:,}" in e.value.rule


def test_analyze_points_are_refused_before_the_run(capsys, monkeypatch):
    from flexarm import analysis

    def never(*a, **k):
        raise AssertionError("simulated before --points was checked")

    monkeypatch.setattr(analysis, "simulate", never)
    rc = analysis.main(["benchmark", "--points", "1000000000"])
    _one_line_error(capsys.readouterr().err, "points", "at most 10,000")
    assert rc == 2


# ------------------------------------------------------------------------------------------------
# run folders whose trace was altered

@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    d = tmp_path_factory.mktemp("run") / "r"
    assert cli.main(["run", "benchmark", "--set", "sim.t_final=0.3", "--out", str(d),
                     "--no-plots"]) == 0
    return d


def _altered(run_folder, tmp_path, edit) -> pathlib.Path:
    d = tmp_path / "r"
    shutil.copytree(run_folder, d)
    rows = list(csv.reader(open(d / "trace.csv", newline="")))
    edit(rows)
    with open(d / "trace.csv", "w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    return d


def _col(rows, name):
    return rows[0].index(name)


@pytest.mark.parametrize("edit, words", [
    (lambda r: r[5].__setitem__(_col(r, "t"), "0.5"), ["column t: sample 4 is t = 0.5", "0.002"]),
    (lambda r: r[3].__setitem__(_col(r, "t"), r[2][_col(r, "t")]), ["column t: sample 2"]),
    (lambda r: r[7].__setitem__(_col(r, "q_dot"), "nan"), ["column q_dot: sample 6 is nan"]),
    (lambda r: r[9].__setitem__(_col(r, "elastic_torque"), "inf"), ["column elastic_torque: sample 8 is inf"]),
    (lambda r: r[7].__setitem__(_col(r, "q_dot"), repr(float(r[7][_col(r, "q_dot")]) + 1e-6)),
     ["not the run of the scenario", "column q_dot: sample 6 differs by 1e-06"]),
    (lambda r: [row.__setitem__(_col(r, "q_dot"), repr(1.01 * float(row[_col(r, "q_dot")]))) for row in r[1:]],
     ["column q_dot: sample 1 differs by"]),
    (lambda r: r[9].__setitem__(_col(r, "elastic_torque"), repr(float(r[9][_col(r, "elastic_torque")]) * (1 + 1e-6))),
     ["column elastic_torque: sample 8 is", "not the elastic torque 40 x (theta - q)"]),
    (lambda r: [row.pop(_col(r, "q_dot")) for row in r[::-1]], ["lacks the column q_dot"]),
    (lambda r: [row.__setitem__(slice(None), row[:1] + row[2:] + row[1:2]) for row in r], ["in another order"]),
    (lambda r: [row.append("extra" if i == 0 else "1") for i, row in enumerate(r)], ["column 'extra' no run writes"]),
])
def test_analyze_refuses_a_trace_whose_columns_were_altered(run_folder, tmp_path, capsys, edit, words):
    from flexarm import analysis

    d = _altered(run_folder, tmp_path, edit)
    rc = analysis.main([str(d), "--t0", "0.1"])
    assert rc == 2
    _one_line_error(capsys.readouterr().err, "trace.csv", *words)


@pytest.mark.parametrize("name", ["quanser_flexible_link", "link_on_elastic_joint",
                                  pytest.param("two_link_planar", marks=needs_arm)])
def test_a_run_folder_whose_elastic_torque_breaks_the_spring_law_is_refused(tmp_path, name):
    # read back as report reads it: each kind's law (a joint's K, D; a rigid link drive's EI w''(0))
    from flexarm.rundir import RunFolderError, read_run

    d = tmp_path / "r"
    assert cli.main(["run", name, "--set", "sim.t_final=0.02", "--out", str(d), "--no-plots"]) == 0
    read_run(d)  # the run as written satisfies it
    col = "elastic_torque_2" if name == "two_link_planar" else "elastic_torque"
    _altered_in_place(d, lambda r: r[5].__setitem__(_col(r, col), repr(float(r[5][_col(r, col)]) + 1e-3)))
    with pytest.raises(RunFolderError) as e:
        read_run(d)
    assert e.value.key.endswith("trace.csv") and f"column {col}: sample 4 is" in e.value.rule, e.value.rule


def _altered_in_place(d, edit) -> None:
    rows = list(csv.reader(open(d / "trace.csv", newline="")))
    edit(rows)
    with open(d / "trace.csv", "w", newline="") as fh:
        csv.writer(fh).writerows(rows)


def test_the_unaltered_run_folder_is_read(run_folder, capsys):
    from flexarm import analysis

    assert analysis.main([str(run_folder), "--t0", "0.1", "--points", "3"]) == 0


def test_a_trace_larger_than_the_cap_is_refused_unread(run_folder, tmp_path):
    from flexarm.rundir import MAX_TRACE_BYTES, RunFolderError, read_run

    d = tmp_path / "r"
    shutil.copytree(run_folder, d)
    with open(d / "trace.csv", "r+b") as fh:
        fh.truncate(MAX_TRACE_BYTES + 1)  # sparse
    with pytest.raises(RunFolderError) as e:
        read_run(d)
    assert "trace.csv" in e.value.key and "larger than" in e.value.rule


@needs_arm
def test_a_sweep_refuses_a_variant_whose_trace_does_not_fit_before_any_runs(monkeypatch):
    from flexarm import sweep as sweep_mod
    from flexarm.sweep import Sweep, SweepError, run_sweep

    def never(*a, **k):
        raise AssertionError("a variant ran before the trace sizes were checked")

    monkeypatch.setattr(sweep_mod, "run_chunk", never)
    sw = Sweep("panda_elastic", grid={"sim.t_final": [0.1, 2000.0]})
    with pytest.raises(SweepError) as e:
        run_sweep(sw, progress=False)
    assert e.value.key == "sim.t_final" and "variant 1" in e.value.rule and "148 columns" in e.value.rule


# ------------------------------------------------------------------------------------------------
# study options: counts, ranges and types checked before anything runs

@pytest.mark.parametrize("name, kwargs, key, words", [
    ("stiffness", {"values": list(range(1, 1002))}, "values", "1 to 100 numbers (got 1,001)"),
    ("stiffness", {"values": [40.0, -1.0]}, "values", "entry 1 must be a finite number > 0"),
    ("stiffness", {"values": [40.0, "30"]}, "values", "entry 1 must be a number (got '30')"),
    ("stiffness", {"values": "40"}, "values", "must be a list of numbers"),
    ("stiffness", {"values": [1e300]}, "values", "entry 0 (1e+300): sim.dt"),
    ("motor_inertia", {"values": [float("nan")]}, "values", "finite number > 0"),
    ("adaptation_gain", {"factors": [1.0, 1e9]}, "factors", "must lie in [1e-06, 1e+06]"),
    ("bandwidth", {"factors": []}, "factors", "1 to 100 numbers (got 0)"),
    ("stiffness", {"value": [10.0]}, "value", "is not an option of the stiffness study (it takes: values)"),
])
def test_study_options_are_checked_before_any_run(monkeypatch, name, kwargs, key, words):
    from flexarm import study as study_mod

    def never(*a, **k):
        raise AssertionError("a study ran before its options were checked")

    monkeypatch.setattr(study_mod, "_run_row", never)
    monkeypatch.setattr(study_mod.linear, "linearize", never)
    with pytest.raises(ScenarioError) as e:
        study_mod.study(name, **kwargs)
    assert e.value.key == key and words in e.value.rule, str(e.value)


def test_a_sweep_counts_the_columns_of_each_variant_when_a_swept_key_adds_columns(monkeypatch):
    # the base (one mode) keeps 7,000,001 samples of 18 columns, which fits; three modes write 22, which do not
    from flexarm import sweep as sweep_mod
    from flexarm.sweep import Sweep, SweepError, run_sweep

    def never(*a, **k):
        raise AssertionError("a variant ran before the trace sizes were checked")

    monkeypatch.setattr(sweep_mod, "run_chunk", never)
    sw = Sweep("quanser_flexible_link", overrides={"plant.modes": 1, "sim.t_final": 3500.0},
               grid={"plant.modes": [1, 3]})
    with pytest.raises(SweepError) as e:
        run_sweep(sw, progress=False)
    assert e.value.key == "plant.modes", str(e.value)
    assert "variant 1 (plant.modes = 3)" in e.value.rule and "7,000,001 samples of 22 columns" in e.value.rule


@pytest.mark.parametrize("u", [float("nan"), float("inf"), -float("inf")])
def test_a_controller_command_that_is_not_finite_is_refused(u):
    sc = load_scenario(None, {"controller.sample_period": 1e-3, "sim.t_final": 0.01})
    calls = []

    def controller(t, m, r, s):
        calls.append(t)
        return (0.0 if len(calls) < 3 else u), None

    with pytest.raises(ValueError, match=r"u must be a finite number \(got (nan|inf|-inf) at t = 0.002 s\)"):
        flexarm.simulate(sc, controller=controller)


# ------------------------------------------------------------------------------------------------
# a path that loops or whose name is too long is bad input (exit 2, one line), not an internal error

@pytest.mark.parametrize("argv", [
    ["report", "{loop}"], ["report", "{long}"], ["analyze", "{long}"], ["sweep", "{long}.toml", "--no-progress"],
    ["sweep", "--grid", "plant.stiffness=[20]", "--out", "{long}", "--no-progress"],
    ["scenario", "validate", "two_link_planar", "--set", 'arm.urdf="{loop}"'],
])
def test_a_path_that_loops_or_is_too_long_is_bad_input(tmp_path, monkeypatch, capsys, argv):
    monkeypatch.chdir(tmp_path)
    os.symlink("b", tmp_path / "a")
    os.symlink("a", tmp_path / "b")
    paths = {"{loop}": str(tmp_path / "a"), "{long}": "y" * 5000}
    args = [next((a.replace(k, v) for k, v in paths.items() if k in a), a) for a in argv]
    if args[0] == "scenario" and not arm.available:
        pytest.skip("flexarm built without Pinocchio")
    assert cli.main(args) == 2
    err = capsys.readouterr().err
    _one_line_error(err)
    assert "Too many levels of symbolic links" in err or "File name too long" in err, err
    assert "internal error" not in err


def test_the_sampled_loop_of_the_core_refuses_continuous_runs_non_finite_commands_and_calls_out_of_order():
    from flexarm import _core

    with pytest.raises(ValueError, match="controller.sample_period: must be > 0 for a controller of your own"):
        _core.SampledRun(load_scenario("quanser_flexible_link").to_dict())
    sc = load_scenario(None, {"controller.sample_period": 1e-3, "sim.t_final": 0.002})
    run = _core.SampledRun(sc.to_dict())
    with pytest.raises(ValueError, match="finish: the run is not done"):
        run.finish()
    with pytest.raises(ValueError, match=r"u: must be a finite number \(got nan\)"):
        run.advance([float("nan")], [0.0], [0.0], [0.3, 0.02])
    with pytest.raises(ValueError, match=r"u: must have 1 entries \(got 2\)"):
        run.advance([0.0, 0.0], [0.0], [0.0], [0.3, 0.02])
    with pytest.raises(ValueError, match=r"estimates: must have 2 entries \(got 1\)"):
        run.advance([0.0], [0.0], [0.0], [0.3])
    while not run.done():
        run.advance([0.0], [0.0], [0.0], [0.3, 0.02])
    with pytest.raises(ValueError, match="advance: the run is done"):
        run.advance([0.0], [0.0], [0.0], [0.3, 0.02])
    names, columns, summary, _ = run.finish()
    assert summary["steps"] == sc.sim.steps and len(columns["t"]) == sc.sim.steps + 1
    with pytest.raises(ValueError, match="finish: called twice"):
        run.finish()


def test_an_arm_scenario_without_the_arm_names_the_command_that_adds_it(tmp_path, monkeypatch, capsys):
    """A package built without the arm (make run) refuses an arm scenario with exit 2, no traceback and
    nothing written, naming make arm; the Python API raises ScenarioError on plant.kind."""
    monkeypatch.setattr(arm, "_pinocchio", None)
    with pytest.raises(ScenarioError) as e:
        flexarm.simulate("two_link_planar")
    assert e.value.key == "plant.kind" and "`make arm` adds it" in str(e.value)
    out = tmp_path / "arm"
    for argv in (["run", "two_link_planar", "--no-plots", "--out", str(out)], ["analyze", "two_link_planar"]):
        assert cli.main(argv) == 2
        err = capsys.readouterr().err
        assert "plant.kind: flexible_joint: this flexarm is built without the n-joint arm" in err and "make arm" in err
        assert "Traceback" not in err
    assert not out.exists()

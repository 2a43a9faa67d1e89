"""Reading input by spec/CLI.md, one class of rule at a time: file kind, special files, size,
syntax, nesting, duplicate keys, numbers, overflow, huge integers, whitespace, the step limit,
and --set. In-process through load_scenario/parse_override, and through the command line where
the exit status and the one line on stderr are the point."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import threading
import time

import pytest

from flexarm import scenario as sc
from flexarm.scenario import ScenarioError, load_scenario, parse_override

MIB = 1024 * 1024


def cli(*args, cwd, timeout=120):
    return subprocess.run([sys.executable, "-m", "flexarm", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


def error(source, overrides=()) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        load_scenario(source, overrides)
    return info.value


def write(tmp_path, name, text) -> pathlib.Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


GOOD_JSON = '{"plant": {"stiffness": 30}, "sim": {"t_final": 0.1}}'
GOOD_TOML = "[plant]\nstiffness = 30\n[sim]\nt_final = 0.1\n"


# --- file kind


@pytest.mark.parametrize("name, text", [("s.json", GOOD_JSON), ("S.JSON", GOOD_JSON), ("s.Json", GOOD_JSON),
                                        ("s.toml", GOOD_TOML), ("S.TOML", GOOD_TOML), ("s.tOmL", GOOD_TOML)])
def test_the_extension_in_any_case_decides_the_format(tmp_path, name, text):
    assert load_scenario(write(tmp_path, name, text)).plant.stiffness == 30


@pytest.mark.parametrize("name", ["s.yaml", "s.txt", "s", "s.json.bak", "s.tom"])
def test_any_other_extension_is_an_error_naming_the_file(tmp_path, name):
    e = error(write(tmp_path, name, GOOD_JSON))
    assert e.key == "scenario" and name in e.rule and ".toml or .json" in e.rule


def test_json_text_in_a_toml_file_is_read_as_toml(tmp_path):
    e = error(write(tmp_path, "s.toml", GOOD_JSON))
    assert e.key == "scenario" and "not valid TOML" in e.rule


def test_a_file_wins_over_a_built_in_name_and_a_folder_does_not(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "soft_joint").mkdir()
    assert load_scenario("soft_joint") == load_scenario(sc.builtin_scenarios()["soft_joint"])
    e = error("no_such_scenario")
    assert e.key == "scenario" and "no file 'no_such_scenario'" in e.rule and "soft_joint" in e.rule


# --- special files


def test_a_folder_is_refused(tmp_path):
    d = tmp_path / "dir.json"
    d.mkdir()
    e = error(d)
    assert e.key == "scenario" and "must be a regular file" in e.rule and "folder" in e.rule


def test_dev_zero_is_refused_without_reading_it():
    t = time.monotonic()
    e = error("/dev/zero")
    assert e.key == "scenario" and "/dev/zero" in e.rule and "character device" in e.rule
    assert time.monotonic() - t < 5


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    result = []
    t = threading.Thread(target=lambda: result.append(error(fifo)), daemon=True)
    t.start()
    t.join(10)
    assert not t.is_alive(), "reading a FIFO blocked"
    assert "must be a regular file" in result[0].rule and "FIFO" in result[0].rule


def test_a_link_to_a_regular_file_is_read(tmp_path):
    target = write(tmp_path, "real.json", GOOD_JSON)
    (tmp_path / "link.json").symlink_to(target)
    assert load_scenario(tmp_path / "link.json").plant.stiffness == 30


def test_dev_zero_through_the_command_line(tmp_path):
    p = cli("run", "/dev/zero", "--out", "o", cwd=tmp_path, timeout=60)
    assert p.returncode == 2 and "/dev/zero" in p.stderr and len(p.stderr.splitlines()) == 1
    assert not (tmp_path / "o").exists()


# --- size


def test_a_file_of_exactly_1_mib_is_read(tmp_path):
    p = tmp_path / "big.json"
    p.write_text("{" + " " * (MIB - 2) + "}")
    assert p.stat().st_size == MIB
    assert load_scenario(p).name == "benchmark"


def test_a_file_over_1_mib_is_refused_naming_it(tmp_path):
    p = tmp_path / "big.json"
    p.write_text("{" + " " * (MIB - 1) + "}")
    e = error(p)
    assert e.key == "scenario" and "big.json" in e.rule and "1 MiB" in e.rule


def test_the_size_limit_holds_without_reading_more(tmp_path, monkeypatch):
    """Even when the file's size is not known in advance (it says 0, like a file of /proc), no
    more than 1 MiB and one byte is read."""
    p = tmp_path / "big.json"
    p.write_bytes(b"{" + b" " * (3 * MIB) + b"}")
    real_fstat, real_read = os.fstat, os.read
    read = [0]

    def fstat(fd):
        st = real_fstat(fd)
        return os.stat_result((st.st_mode, st.st_ino, st.st_dev, st.st_nlink, st.st_uid, st.st_gid, 0,
                               st.st_atime, st.st_mtime, st.st_ctime))

    def counting_read(fd, n):
        b = real_read(fd, n)
        read[0] += len(b)
        return b

    monkeypatch.setattr(sc.os, "fstat", fstat)
    monkeypatch.setattr(sc.os, "read", counting_read)
    e = error(p)
    monkeypatch.undo()
    assert "1 MiB" in e.rule
    assert read[0] == MIB + 1


# --- syntax


@pytest.mark.parametrize("name, text, says", [
    ("s.json", GOOD_JSON + " xyz", "not valid JSON"),
    ("s.json", GOOD_JSON + "{}", "not valid JSON"),
    ("s.json", '{"plant": ', "not valid JSON"),
    ("s.json", '{"plant": {"stiffness": NaN}}', "NaN"),
    ("s.json", '{"plant": {"stiffness": -Infinity}}', "Infinity"),
    ("s.json", "\ufeff" + GOOD_JSON, "not valid JSON"),
    ("s.json", "", "not valid JSON"),
    ("s.toml", "[plant]\nstiffness = 40 40\n", "not valid TOML"),
    ("s.toml", "[plant\n", "not valid TOML"),
])
def test_a_file_that_does_not_parse_is_an_error_naming_it(tmp_path, name, text, says):
    e = error(write(tmp_path, name, text))
    assert e.key == "scenario" and repr(str(tmp_path / name)) in e.rule and says in e.rule


def test_trailing_whitespace_after_json_is_fine(tmp_path):
    assert load_scenario(write(tmp_path, "s.json", GOOD_JSON + " \n\t\r\n")).plant.stiffness == 30


def test_text_that_is_not_utf8_is_an_error_naming_the_file(tmp_path):
    p = tmp_path / "s.json"
    p.write_bytes(b'{"name": "\xff"}')
    e = error(p)
    assert e.key == "scenario" and "not UTF-8" in e.rule and "s.json" in e.rule


def test_a_top_level_value_that_is_not_a_table(tmp_path):
    assert error(write(tmp_path, "s.json", "[1, 2]")).key == "scenario"
    assert error(write(tmp_path, "s.json", '"text"')).key == "scenario"


# --- nesting


def _nested_json(levels: int) -> str:
    """A document nested ``levels`` deep: the top object, the plant table, then brackets."""
    n = levels - 2
    return '{"plant": {"stiffness": ' + "[" * n + "1" + "]" * n + "}}"


def test_nesting_up_to_64_levels_is_a_type_error_of_the_key(tmp_path):
    e = error(write(tmp_path, "s.json", _nested_json(64)))
    assert e.key == "plant.stiffness" and "must be a number" in e.rule
    e = error(write(tmp_path, "s.toml", "[plant]\nstiffness = " + "[" * 62 + "1" + "]" * 62 + "\n"))
    assert e.key == "plant.stiffness" and "must be a number" in e.rule


def test_a_list_of_lists_for_a_list_of_numbers(tmp_path):
    e = error(write(tmp_path, "s.json", '{"reference": {"amplitudes": [[0.5], [0.2]], "frequencies": [1.2, 0.4]}}'))
    assert e.key == "reference.amplitudes" and "must be a list of numbers" in e.rule


@pytest.mark.parametrize("name, text", [
    ("s.json", _nested_json(65)),
    ("s.toml", "[plant]\nstiffness = " + "[" * 63 + "1" + "]" * 63 + "\n"),
    ("deep.json", '{"plant": {"stiffness": ' + "[" * 100000 + "]" * 100000 + "}}"),
    ("deep.toml", "x = " + "[" * 100000 + "]" * 100000 + "\n"),
    ("inline.toml", "x = " + "{a = " * 5000 + "1" + "}" * 5000 + "\n"),
    ("dotted.toml", "a" + ".a" * 100000 + " = 1\n"),
    ("header.toml", "[" + ".".join(["a"] * 100000) + "]\n"),
])
def test_a_document_nested_deeper_than_64_levels_is_refused_before_it_is_parsed(tmp_path, name, text):
    t = time.monotonic()
    e = error(write(tmp_path, name, text))
    assert e.key == "scenario" and name in e.rule and "deeper than 64 levels" in e.rule
    assert time.monotonic() - t < 10  # the parser never sees it (a 100,000-part dotted key takes it minutes)


def test_deep_nesting_through_the_command_line_is_one_line(tmp_path):
    write(tmp_path, "s.json", '{"plant": {"stiffness": ' + "[" * 100000 + "]" * 100000 + "}}")
    p = cli("scenario", "validate", "s.json", cwd=tmp_path)
    assert p.returncode == 2 and "s.json" in p.stderr and len(p.stderr.splitlines()) == 1


# --- duplicate keys


@pytest.mark.parametrize("name, text, key", [
    ("s.json", '{"plant": {"stiffness": 30, "stiffness": 20}}', "plant.stiffness"),
    ("s.json", '{"plant": {"stiffness": 30}, "plant": {"link_inertia": 0.3}}', "plant"),
    ("s.json", '{"name": "a", "name": "a"}', "name"),
    ("s.json", '{"x": {"y": {"z": 1, "z": 1}}}', "x.y.z"),
    ("s.toml", "[plant]\nstiffness = 30\nstiffness = 20\n", "plant.stiffness"),
    ("s.toml", "plant.stiffness = 30\nplant.stiffness = 20\n", "plant.stiffness"),
    ("s.toml", "[plant]\nstiffness = 30\n[plant]\nlink_inertia = 0.3\n", "plant"),
    ("s.toml", "plant = {stiffness = 30, link_inertia = 0.3, stiffness = 20}\n", "plant.stiffness"),
    ("s.toml", 'name = "a"\nname = "b"\n', "name"),
    ("s.toml", "[plant]\n\"stiffness\" = 30\nstiffness = 20\n", "plant.stiffness"),
    ("s.toml", "[sim]\ndt = 5e-4\n[plant]\nstiffness = 30 # first\nlink_damping = 0.1\nstiffness = 20\n",
     "plant.stiffness"),
])
def test_a_key_given_twice_is_an_error_naming_the_key(tmp_path, name, text, key):
    e = error(write(tmp_path, name, text))
    assert e.key == key and e.rule.startswith("duplicate key"), str(e)


# --- numbers, overflow, huge integers


@pytest.mark.parametrize("value, says", [("true", "must be a number"), ('"40"', "must be a number"),
                                         ("[40]", "must be a number"), ("{}", "must be a number")])
def test_only_numbers_where_a_number_belongs(tmp_path, value, says):
    e = error(write(tmp_path, "s.json", '{"plant": {"stiffness": %s}}' % value))
    assert e.key == "plant.stiffness" and says in e.rule
    assert load_scenario(write(tmp_path, "i.json", '{"plant": {"stiffness": 30}}')).plant.stiffness == 30.0


@pytest.mark.parametrize("name, text, key", [
    ("s.json", '{"plant": {"stiffness": 1e400}}', "plant.stiffness"),
    ("s.json", '{"plant": {"link_damping": -1e400}}', "plant.link_damping"),
    ("s.json", '{"adaptation": {"J_bounds": [0.05, 1e400]}}', "adaptation.J_bounds"),
    ("s.json", '{"sensing": {"seed": 1e400}}', "sensing.seed"),
    ("s.toml", "[plant]\nstiffness = 1e400\n", "plant.stiffness"),
    ("s.toml", "[sensing]\nlink_counts = -1.5e999\n", "sensing.link_counts"),
    ("s.toml", "[plant]\nstiffness = inf\n", "plant.stiffness"),
])
def test_a_number_that_does_not_fit_a_double_names_the_key(tmp_path, name, text, key):
    e = error(write(tmp_path, name, text))
    assert e.key == key and "must be a finite number" in e.rule, str(e)


def test_the_literal_is_shown_as_written(tmp_path):
    assert "(got 1e400)" in str(error(write(tmp_path, "s.json", '{"plant": {"stiffness": 1e400}}')))


@pytest.mark.parametrize("name, text, key", [
    ("s.json", '{"plant": {"stiffness": 9007199254740993}}', "plant.stiffness"),
    ("s.json", '{"plant": {"stiffness": -100000000000000000000000000000}}', "plant.stiffness"),
    ("s.json", '{"initial": {"state": [0, 0, 9007199254740993, 0]}}', "initial.state"),
    ("s.toml", "[plant]\nstiffness = 9007199254740993\n", "plant.stiffness"),
    ("s.json", '{"plant": {"stiffness": ' + "9" * 5000 + "}}", "plant.stiffness"),
    ("s.json", '{"plant": {"stiffness": -' + "9" * 200000 + "}}", "plant.stiffness"),
    ("s.toml", "[plant]\nstiffness = " + "9" * 5000 + "\n", "plant.stiffness"),
    ("s.toml", "[plant]\nstiffness = " + "9_" * 3000 + "9\n", "plant.stiffness"),
    ("s.toml", "plant = {stiffness = " + "9" * 200000 + "}\n", "plant.stiffness"),
])
def test_an_integer_above_2_53_names_the_key(tmp_path, name, text, key):
    t = time.monotonic()
    e = error(write(tmp_path, name, text))
    assert e.key == key and "must be an integer of magnitude at most 2^53" in e.rule, str(e)[:300]
    assert len(str(e)) < 300 and time.monotonic() - t < 5


def test_2_53_itself_is_an_integer_in_range(tmp_path):
    e = error(write(tmp_path, "s.json", '{"plant": {"stiffness": 9007199254740992}}'))
    assert "2^53" not in e.rule  # refused by a rule of the run (the step is far too coarse), not by the reader


# --- keys, text


def test_keys_match_exactly(tmp_path):
    assert error(write(tmp_path, "s.json", '{"plant": {" stiffness": 30}}')).key == "plant. stiffness"
    assert error(write(tmp_path, "s.json", '{"Plant": {}}')).key == "Plant"
    assert error(write(tmp_path, "s.toml", '[plant]\n"stiffness " = 30\n')).key == "plant.stiffness "


def test_a_lone_surrogate_escape_names_the_key(tmp_path):
    e = error(write(tmp_path, "s.json", '{"description": "a\\ud800b"}'))
    assert e.key == "description" and "Unicode" in e.rule


def test_a_message_is_one_line_on_the_command_line(tmp_path):
    write(tmp_path, "s.json", '{"plant": {"stiff\\nness": 1}, "description": "x"}')
    p = cli("scenario", "validate", "s.json", cwd=tmp_path)
    assert p.returncode == 2 and len(p.stderr.splitlines()) == 1 and "stiff\\nness" in p.stderr


# --- the step limit


def test_a_trace_too_large_to_keep_is_refused_before_it_is_allocated(tmp_path):
    e = error(None, {"sim.t_final": 15000.0})
    assert e.key == "sim.t_final" and "MB" in e.rule
    t = time.monotonic()
    p = cli("run", "--set", "sim.t_final=15000", "--out", "o", cwd=tmp_path)
    assert p.returncode == 2 and "sim.t_final" in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.splitlines()) == 1 and not (tmp_path / "o").exists()
    assert time.monotonic() - t < 60


def test_the_largest_trace_allowed_passes_validation():
    s = load_scenario(None, {"sim.t_final": 5000.0})  # 10,000,000 steps: 10,000,001 samples
    assert s.sim.steps == 10_000_000
    assert error(None, {"sim.t_final": 5000.0005}).key == "sim.t_final"


# --- --set


def test_set_trims_spaces_around_the_key_the_equals_and_the_value():
    assert parse_override("  plant.stiffness   =   30  ") == ("plant.stiffness", 30)
    assert parse_override("name =  my_run ") == ("name", "my_run")


@pytest.mark.parametrize("text, value", [
    ("plant.stiffness=10", 10), ("sim.dt=1e-3", 1e-3), ("adaptation.J_bounds=[0.05, 2.0]", [0.05, 2.0]),
    ('name="text"', "text"), ("name=my_run", "my_run"), ("plant.stiffness=10 abc", "10 abc"),
    ("description=a = b", "a = b"), ("description=1\nw = 2", "1\nw = 2"), ("description=", ""),
])
def test_set_values_are_toml_values_or_else_the_bare_string(text, value):
    assert parse_override(text)[1] == value


def test_set_of_a_whole_section_is_an_error_naming_it():
    for text in ("plant={stiffness=10}", "plant=3", " sim = {} "):
        with pytest.raises(ScenarioError) as info:
            load_scenario(None, [parse_override(text)])
        assert info.value.key == text.partition("=")[0].strip(" \t\r\n") and "set one key" in info.value.rule


def test_set_never_resets_the_other_keys_of_a_section():
    base = load_scenario("soft_joint")
    s = load_scenario("soft_joint", [parse_override("plant.link_damping=0.2")])
    assert s.plant.link_damping == 0.2 and s.plant.stiffness == base.plant.stiffness


@pytest.mark.parametrize("key", ["plant.stiffness.x", "plant.", ".stiffness", "plant..stiffness", "stiffness",
                                 "nmae", "a.b.c.d"])
def test_set_keys_must_be_section_dot_key_or_a_top_level_key(key):
    with pytest.raises(ScenarioError) as info:
        load_scenario(None, [parse_override(f"{key}=1")])
    assert info.value.key == key and "must be a key such as plant.stiffness or name" in info.value.rule


def test_set_of_an_unknown_section_or_key():
    with pytest.raises(ScenarioError) as info:
        load_scenario(None, [parse_override("plnt.stiffness=1")])
    assert info.value.key == "plnt.stiffness" and "unknown key" in info.value.rule
    with pytest.raises(ScenarioError) as info:
        load_scenario(None, [parse_override("plant.stiffnes=1")])
    assert info.value.key == "plant.stiffnes"


def test_set_needs_an_equals_sign_and_a_key():
    for text in ("stiffness", "=3", " = 3"):
        with pytest.raises(ScenarioError) as info:
            parse_override(text)
        assert info.value.key == "--set"


def test_set_the_last_of_a_key_wins():
    s = load_scenario(None, [parse_override("plant.stiffness=10"), parse_override("plant.stiffness=20")])
    assert s.plant.stiffness == 20


@pytest.mark.parametrize("value, says", [("1e400", "must be a finite number"),
                                         ("9" * 5000, "must be an integer of magnitude at most 2^53"),
                                         ("[" * 5000 + "]" * 5000, "nested deeper than 64"),
                                         ("[[1]]", "must be a number")])
def test_set_values_follow_the_reading_rules(value, says):
    with pytest.raises(ScenarioError) as info:
        load_scenario(None, [parse_override(f"plant.stiffness={value}")])
    assert info.value.key == "plant.stiffness" and says in info.value.rule


def test_set_through_the_command_line(tmp_path):
    p = cli("run", "--set", " plant.stiffness = 30 ", "--set", "sim.t_final=0.1", "--out", "o", "--no-plots",
            cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    p = cli("run", "--set", "plant={stiffness=10}", "--out", "o2", cwd=tmp_path)
    assert p.returncode == 2 and "plant" in p.stderr and not (tmp_path / "o2").exists()


def test_every_spec_case_is_named(spec, tmp_path):
    """The overlays of spec/invalid/cases.json, written as files and read back."""
    for case in json.loads((spec / "invalid" / "cases.json").read_text())["cases"]:
        e = error(write(tmp_path, f"{case['name']}.json", json.dumps(case["overlay"])))
        assert e.key == case["key"], case["name"]

"""wolfram/CoreKeys.wl, the core-profile keys the Wolfram package loads at its start, is what
wolfram/make_core_keys.py writes from the schema of this tree (run it after a schema change)."""
import importlib.util
import json
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
spec = importlib.util.spec_from_file_location("make_core_keys", ROOT / "wolfram" / "make_core_keys.py")
make_core_keys = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_core_keys)


def test_the_wolfram_core_keys_are_written_from_this_schema():
    schema = json.loads((ROOT / "spec" / "schema" / "scenario.schema.json").read_text(encoding="utf-8"))
    assert (ROOT / "wolfram" / "CoreKeys.wl").read_text(encoding="utf-8") == make_core_keys.text(schema)
    keys = {(s, k): d for s, k, d in make_core_keys.core_keys(schema)}
    # a key marked core on itself, one of a section marked core as a whole, and a key of the
    # one-joint profile that is not core
    assert keys[("plant", "beam_length")] == 0.381 and ("arm", "stiffness") in keys
    assert ("plant", "stiffness") not in keys


def test_json_values_take_the_form_import_gives_them():
    wl = make_core_keys.wl
    assert [wl(0.0), wl(3), wl(1e-06), wl(2.5e20), wl(True), wl(None)] == ["0.0", "3", "1.*^-6", "2.5*^20", "True", "Null"]
    assert wl('a"b\\c') == '"a\\"b\\\\c"' and wl([0.0, 0.5]) == "{0.0, 0.5}" and wl({"k": 1}) == '{"k" -> 1}'

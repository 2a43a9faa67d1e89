"""Fuzzed scenario files and ``--set`` values through every command line (spec/CLI.md).

The generators of python/tests/test_fuzz_reader.py (imported, not copied) write a few hundred JSON
scenario files -- valid ones, and malformed, wrongly typed, out of range, duplicated, over-nested,
overflowing, huge-integer and non-finite ones, and texts cut or corrupted after writing -- and each
tool validates all of them in one process start, ``scenario validate FILE FILE ...``. Every file's
line must be ``FILE: valid`` or ``FILE: invalid: MESSAGE`` naming a key (of the table, or of the
document) or the file, and the five tools must agree on which files are valid: the C++ tool exactly
as the Python one; Java, Octave and Wolfram (the one-joint profile) too, except that a file the
Python tool accepts and that sets a key marked ``"x-profile": "core"`` away from its default is
refused by them with the profile message of spec/SEMANTICS.md, naming a core key.

Then a few dozen fuzzed ``--set KEY=VALUE`` values (fewer for Wolfram, whose interpreter takes
seconds to start), one process each: the same outcomes and the same agreement, VALUE read by the
Java and Octave tools by the ports' smaller rule of spec/CLI.md (``port_value`` here says it).

No tracebacks, crashes or hangs: each process has a timeout. The examples are derandomized (the
same every run).
"""

from __future__ import annotations

import concurrent.futures
import importlib.util
import json
import pathlib
import re
import subprocess
import sys
import time

import pytest

from test_agreement import CONTRACT, ROOT, SPEC, _cli

pytest.importorskip("hypothesis")
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


def _load_generators():
    path = ROOT / "python" / "tests" / "test_fuzz_reader.py"
    spec = importlib.util.spec_from_file_location("flexarm_fuzz_generators", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look themselves up there
    spec.loader.exec_module(module)
    return module


fz = _load_generators()
# On several pytest-xdist workers (--dist loadgroup) this file's tests share one worker, so the fuzzed
# files are drawn and read by Python once.
pytestmark = pytest.mark.xdist_group("cli_fuzz")

CORE_PROFILE = {"python", "cpp"}
PROFILE_RULE = "supported by the C++ and Python implementations only (this one runs the one-joint profile)"
FILES = 60 * fz.DEPTH  # fuzzed scenario files, each through every tool (300 at `make fuzz`'s depth 5)
SETS = {"python": 30, "cpp": 40, "java": 30, "octave": 20, "wolfram": 4}  # fuzzed --set values, one process each
#: --set values on which TOML readers part ways (each is read as the value of "v = VALUE"); the
#: first SPECIAL_FOR[impl] of them go through each tool too, before the fuzzed ones.
SPECIAL_SETS = [
    "plant.stiffness=10 # a comment", "reference.amplitudes=[0.5, # x\n 0.2]", "description=1979-05-27",
    'description="""text"""', "description=" + "[" * 64 + "]" * 64, "description=" + "[" * 40 + "x" + "]" * 40,
    "reference.amplitudes=[0.5,\n0.2]", "name='''x'''", "name=01", "description=1__0", "plant.stiffness=5\r",
    "description=1979-13-45", "name=07:32:00", "description=" + "[" * 63, 'description="\\ud800"',
    "description={a=1, a=2}", "description={a=1,\nb=2}", "description={a.b=1}", 'name="x" # c',
    "plant.stiffness=1\nw = 2", "description=" + "[" * 40 + "]" * 40,
    "name='my_run'", "reference.amplitudes=[0.5, 2]", "reference.amplitudes=[0.5, [0.2]]", 'description="caf\\u00e9"',
]
SPECIAL_FOR = {"python": len(SPECIAL_SETS), "cpp": len(SPECIAL_SETS), "java": len(SPECIAL_SETS),
               "octave": len(SPECIAL_SETS), "wolfram": 5}
TIMEOUT = {"wolfram": 1200}  # a hang guard: two Mathics3 processes validate 30 files each, slower on a loaded machine
WORKERS = 2
#: Seconds each tool took for the files and for its --set values (printed at the end with -s).
TIMES: dict[str, dict[str, float]] = {}


# --------------------------------------------------------------------------------------------
# the schema's core keys and their defaults


sys.path.insert(0, str(SPEC / "tools"))
from reference_impl import core_keys  # noqa: E402

CORE = {f"{s}.{k}" if s else k: d for s, k, d in core_keys()}
CORE_SECTIONS = {k.partition(".")[0] for k in CORE} - {r["section"] for r in fz.TABLE if r["section"] and f"{r['section']}.{r['key']}" not in CORE}


def _same(a, b) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def core_changes(data: dict) -> list[str]:
    """The core keys a (parsed, valid) document sets away from their defaults."""
    out = []
    for section, value in data.items():
        if isinstance(value, dict):
            for key, v in value.items():
                k = f"{section}.{key}"
                if k in CORE and not _same(v, CORE[k]):
                    out.append(k)
        elif section in CORE and not _same(value, CORE[section]):
            out.append(section)
    return out


# --------------------------------------------------------------------------------------------
# the files


PROFILE_ROWS = {name: [r for r in rows if f"{name}.{r['key']}" not in CORE]
                for name, rows in fz.ROWS.items() if name and name not in CORE_SECTIONS}
PROFILE_ROWS = {k: v for k, v in PROFILE_ROWS.items() if v}
CORE_ROWS = st.sampled_from([r for r in fz.TABLE if r["section"] and f"{r['section']}.{r['key']}" in CORE])
NON_FINITE = st.sampled_from(["NaN", "Infinity", "-Infinity", "nan", "inf", "-inf", "1e400", "-1e999"])


@st.composite
def profile_documents(draw):
    """A document of one-joint-profile keys only, valid in type (a value may still be out of range),
    sometimes mutated like the reader fuzz's documents."""
    entries: list = []
    for key in fz.TOP_KEYS:
        if draw(st.booleans()):
            entries.append((key, draw(fz.VALID[key])))
    for section in draw(st.lists(st.sampled_from(sorted(PROFILE_ROWS)), unique=True, max_size=5)):
        chosen = draw(st.lists(st.sampled_from(PROFILE_ROWS[section]), unique_by=lambda r: r["key"], max_size=4))
        entries.append((section, fz.Section(tuple((r["key"], draw(fz.VALID[fz._row_key(r)])) for r in chosen))))
    doc = fz.Doc(entries)
    if draw(st.integers(min_value=0, max_value=3)) == 0:
        fz._mutate(draw, doc)
    return doc


def _non_finite(text: str, token: str, where: float) -> str:
    """The text with one of its number literals replaced by a non-finite token."""
    import re

    spots = [m.span() for m in re.finditer(r"(?<=[:\[,] )-?[0-9][0-9.eE+-]*", text)]
    if not spots:
        return text.rstrip().rstrip("}") + (', ' if len(text) > 3 else '') + f'"plant": {{"stiffness": {token}}}}}\n'
    a, b = spots[min(int(where * len(spots)), len(spots) - 1)]
    return text[:a] + token + text[b:]


@st.composite
def scenario_texts(draw):
    """(text, doc, known invalid) of one JSON file: the reader fuzz's documents and edits, documents
    of profile keys only, and non-finite tokens put in place of a number."""
    kind = draw(st.sampled_from(["fuzz", "fuzz", "profile", "profile", "core", "core", "non_finite"]))
    if kind == "fuzz":
        doc, edit = draw(fz.cases())
        text, invalid = fz.render(doc, edit, "json", "")
        return text, doc, invalid
    doc = draw(profile_documents())
    if kind == "core":  # and one core key, at a value of its type (its default now and then)
        r = draw(CORE_ROWS)
        value = draw(fz.VALID[fz._row_key(r)])
        sections = [i for i, (k, v) in enumerate(doc.entries) if k == r["section"] and isinstance(v, fz.Section)]
        if sections:
            name, sec = doc.entries[sections[0]]
            kept = tuple(e for e in sec.entries if e[0] != r["key"])
            doc.entries[sections[0]] = (name, fz.Section(kept + ((r["key"], value),)))
        else:
            doc.entries.append((r["section"], fz.Section(((r["key"], value),))))
    text, invalid = fz.json_text(doc), doc.invalid
    if kind == "non_finite":
        text, invalid = _non_finite(text, draw(NON_FINITE), draw(st.floats(0, 1))), True
    return text, doc, invalid


def _collect(strategy, n: int) -> list:
    got: list = []

    @fz.fuzz(n)
    @given(strategy)
    def collect(x):
        got.append(x)

    collect()
    return got


def _file_outcome(path: pathlib.Path):
    """The Python reader's outcome of a scenario file, with the checks the Python tool's `scenario
    validate` makes as a run does (check_run: an arm's URDF and model, the trace size: spec/CLI.md)."""
    from flexarm.scenario import ScenarioError, load_scenario
    from flexarm.simulation import check_run

    out = fz.read_outcome(path)
    if out.ok:
        try:
            check_run(load_scenario(path))
        except ScenarioError as exc:
            return fz.Outcome(False, exc.key, str(exc))
    return out


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    """FILES files in one folder: name -> (text, doc, known invalid, in-process outcome). The documents
    the Python tool accepts with one-joint profile keys only come first, 12 a depth of them, so that
    every tool is tried on enough documents it must accept (about one generated document in nine is
    one), then 3 a depth of those it accepts that use core keys (the ports refuse them for their
    profile only); then the others in the order generated."""
    folder = tmp_path_factory.mktemp("cli_fuzz")
    seen: set[str] = set()
    candidates = []
    probe = folder / "probe.json"
    for text, doc, invalid in _collect(scenario_texts(), 3 * FILES)[FILES // 2:]:
        if text in seen:
            continue
        seen.add(text)
        probe.write_bytes(text.encode("utf-8", "surrogatepass"))
        out = _file_outcome(probe)
        candidates.append((text, doc, invalid, out, out.ok and not core_changes(json.loads(text))))
    probe.unlink()
    first = [c for c in candidates if c[4]][:12 * fz.DEPTH]
    # then documents the Python tool accepts that use core keys (a port refuses them for its profile
    # only), 3 a depth: left to the draw, a sample of 60 once held none
    first += [c for c in candidates if c[3].ok and not c[4]][:3 * fz.DEPTH]
    chosen = first + [c for c in candidates if not any(c is f for f in first)][:FILES - len(first)]
    files: dict[str, tuple] = {}
    for text, doc, invalid, out, _ in chosen:
        name = f"f{len(files):03d}.json"
        (folder / name).write_bytes(text.encode("utf-8", "surrogatepass"))
        files[name] = (text, doc, invalid, out)
    assert len(files) == FILES
    return folder, files


# --------------------------------------------------------------------------------------------
# reading a tool's lines


def _flat(s: str) -> str:
    """A key or message as compared here: line breaks, tabs and runs of spaces as one space (the
    tools show a line break in a key as a space, Python as an escape)."""
    return " ".join(s.translate(str.maketrans("\t\r\n\x0b\x0c", "     ")).split(" ")).strip()


def _shown(key: str) -> set[str]:
    escaped = "".join(c if c.isprintable() else repr(c)[1:-1] for c in key)
    return {_flat(key), _flat(escaped)}


def names_a_key_or_file(message: str, name: str, text: str, doc) -> bool:
    if name in message:
        return True
    keys = fz.KNOWN | fz.doc_keys(doc) | fz._reference_keys(text, "json")
    flat = _flat(message)
    if any(flat.startswith(s + ": ") for k in keys for s in _shown(k)):
        return True
    # a key as spelled in a text that was cut or corrupted after writing (escapes kept)
    key = message.partition(": ")[0]
    parts = [p for p in key.split(".") if p]
    shown_text = _flat(text.encode("utf-8", "surrogatepass").decode("utf-8", "replace"))
    return bool(parts) and all(_flat(p) in shown_text for p in parts)


def _validate(impl: str, names: list[str], cwd: pathlib.Path) -> subprocess.CompletedProcess:
    return subprocess.run(_cli(impl) + ["scenario", "validate", *names], cwd=cwd, capture_output=True,
                          timeout=TIMEOUT.get(impl, 180))


def lines_of(impl: str, folder: pathlib.Path, names: list[str]) -> dict[str, str]:
    """name -> "valid" or the message, from one process (two for Wolfram, one a core)."""
    chunks = [names[i::WORKERS] for i in range(WORKERS)] if impl == "wolfram" else [names]
    with concurrent.futures.ThreadPoolExecutor(max_workers=len(chunks)) as pool:
        results = list(pool.map(lambda c: _validate(impl, c, folder), chunks))
    out: dict[str, str] = {}
    for chunk, p in zip(chunks, results):
        stdout = p.stdout.decode("utf-8", "replace")
        stderr = p.stderr.decode("utf-8", "replace")
        assert p.returncode in (0, 2), f"{impl}: exit {p.returncode}\nstderr: {stderr[-2000:]}"
        assert stderr == "", f"{impl}: wrote to stderr: {stderr[-2000:]}"
        lines = stdout.split("\n")
        assert lines[-1] == "" and len(lines) == len(chunk) + 1, f"{impl}: {len(lines) - 1} lines for {len(chunk)} files:\n{stdout[-3000:]}"
        for name, line in zip(chunk, lines):
            assert line.startswith(f"{name}: "), f"{impl}: line for {name}: {line!r}"
            rest = line[len(name) + 2:]
            assert rest == "valid" or rest.startswith("invalid: "), f"{impl}: {line!r}"
            out[name] = "valid" if rest == "valid" else rest[len("invalid: "):]
        assert p.returncode == (0 if all(out[n] == "valid" for n in chunk) else 2), f"{impl}: exit {p.returncode}"
    return out


@pytest.fixture(scope="module")
def python_lines(sample):
    folder, files = sample
    t0 = time.monotonic()
    got = lines_of("python", folder, sorted(files))
    TIMES.setdefault("python", {})["files"] = time.monotonic() - t0
    return got


def _expected_valid(impl: str, python_valid: bool, changes: list[str]) -> bool:
    return python_valid and (impl in CORE_PROFILE or not changes)


@pytest.mark.parametrize("impl", CONTRACT)
def test_fuzzed_files_through_the_command_line(sample, python_lines, impl):
    folder, files = sample
    names = sorted(files)
    if impl == "python":
        got = python_lines
    else:
        t0 = time.monotonic()
        got = lines_of(impl, folder, names)
        TIMES.setdefault(impl, {})["files"] = time.monotonic() - t0
    counts = {"valid": 0, "invalid": 0, "profile": 0}
    for name in names:
        text, doc, invalid, inproc = files[name]
        what = f"{impl} {name}: {got[name][:400]!r}\n{text[:600]!r}"
        p_valid = python_lines[name] == "valid"
        if impl == "python":
            assert p_valid == inproc.ok, f"python CLI and reader disagree: {what}"
        if invalid:
            assert got[name] != "valid", f"accepted a document that breaks a rule ({doc.reasons}): {what}"
        changes = core_changes(json.loads(text)) if p_valid else []
        want = _expected_valid(impl, p_valid, changes)
        if want:
            assert got[name] == "valid", f"refused, where the Python tool accepts it: {what}"
            counts["valid"] += 1
            continue
        assert got[name] != "valid", f"accepted, where the Python tool refuses it{' (core keys ' + str(changes) + ')' if changes else ''}: {what}"
        counts["invalid"] += 1
        message = got[name]
        assert names_a_key_or_file(message, name, text, doc), f"names neither a key nor the file: {what}"
        if p_valid:  # refused for the profile only
            counts["profile"] += 1
            key = message.partition(": ")[0]
            assert message.endswith(PROFILE_RULE) and key in CORE, f"refused without the profile message of a core key: {what}"
    print(f"cli fuzz: {impl}: {counts}")
    # the sample reaches every kind of outcome
    assert counts["valid"] >= 8 * fz.DEPTH and counts["invalid"] >= 20 * fz.DEPTH, counts
    if impl not in CORE_PROFILE:
        assert counts["profile"] >= fz.DEPTH, counts


# --------------------------------------------------------------------------------------------
# --set values


def _encodable(s: str) -> bool:
    if "\x00" in s:
        return False
    try:
        s.encode("utf-8")
    except UnicodeEncodeError:
        return False
    return True


TABLE_ROWS = [r for r in fz.TABLE]


@st.composite
def set_texts(draw) -> str:
    """KEY=VALUE with spaces around the parts: the reader fuzz's --set keys and values, or a key of
    the table with a value of its type or of another, written as TOML."""
    pad = draw(st.sampled_from(["", " ", "  "]))
    kind = draw(st.sampled_from(["fuzz", "good", "good", "bad"]))
    if kind == "fuzz":
        key, value = draw(fz.set_keys), draw(fz.set_values)
    else:
        r = draw(st.sampled_from(TABLE_ROWS))
        key = fz._row_key(r)
        value = fz._toml_value(draw((fz.VALID if kind == "good" else fz.BAD)[key]))
    return f"{pad}{key}{pad}={pad}{value}{pad}"


@pytest.fixture(scope="module")
def set_values():
    """--set values, derandomized, in an order that mixes their kinds."""
    out: list[str] = []
    seen: set[str] = set()
    for text in _collect(set_texts(), 400)[100:]:
        plain = "".join(text.split(" "))  # one of the texts that differ only in their spaces
        if _encodable(text) and plain not in seen:
            seen.add(plain)
            out.append(text)
    return out


#: The tools that read a --set VALUE by the ports' rule of spec/CLI.md ("--set in the ports"): true,
#: false, a JSON number, string or flat array, a 'single-quoted' string; any other value starting
#: with a quote, a bracket or a brace is refused naming the key; other text is the bare string.
PORT_SETS = {"java", "octave"}
_JSON_NUMBER = re.compile(r"-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][+-]?[0-9]+)?")


def port_value(text: str, key: str):
    """``VALUE`` (its blanks trimmed) by the ports' rule: the value, or ScenarioError naming ``key``."""
    from flexarm import scenario as sc

    refused = sc.ScenarioError(key, "a --set value here is a number, true, false, a string or a flat list of them")
    if text in ("true", "false"):
        return text == "true"
    if _JSON_NUMBER.fullmatch(text) or text[:1] in ('"', "["):
        try:
            value = sc._parse_json(text, key)  # the files' JSON reader: overflow, 2^53, no NaN
        except sc.ScenarioError:
            raise refused from None
        items = value if isinstance(value, list) else [value]
        if any(x is None or isinstance(x, (list, dict)) for x in items) or value is None:
            raise refused
        try:
            sc._check_tree(value, key, "--set")  # a string with half a surrogate pair
        except sc.ScenarioError:
            raise refused from None
        return value
    literal = re.fullmatch(r"'([^'\r\n]*)'", text)
    if literal:
        return literal.group(1)
    if text[:1] in ("'", "{"):
        raise refused
    return text


def _set_reference(text: str, impl: str):
    """The Python reader's outcome of ``--set TEXT`` on the benchmark: (valid, key or changed core keys).
    For the Python and C++ tools, whose `scenario validate` checks what a run checks before it allocates
    (an arm's URDF and model, the trace size: spec/CLI.md), those checks too. For the ports, VALUE is
    read by their rule (port_value), then validated by the Python reader alike."""
    from flexarm.scenario import ScenarioError, load_scenario, parse_override
    from flexarm.simulation import check_run

    try:
        given, sep, raw = text.partition("=")
        if impl in PORT_SETS and sep:
            key, _ = parse_override(given + "=0")  # the key's own rules
            value = port_value(raw.strip(" \t\r\n"), key)
        else:
            key, value = parse_override(text)
        scenario = load_scenario(None, [(key, value)])
        if impl in CORE_PROFILE:
            check_run(scenario)
    except ScenarioError as exc:
        return False, exc.key, []
    changes = core_changes({key.partition(".")[0]: {key.partition(".")[2]: value}} if "." in key else {key: value})
    return True, key, changes


def _set_one(impl: str, text: str, cwd: pathlib.Path) -> subprocess.CompletedProcess:
    return subprocess.run(_cli(impl) + ["scenario", "validate", "base.json", f"--set={text}"], cwd=cwd,
                          capture_output=True, timeout=TIMEOUT.get(impl, 120))


@pytest.mark.parametrize("impl", CONTRACT)
def test_fuzzed_set_values_through_the_command_line(tmp_path, set_values, impl):
    (tmp_path / "base.json").write_text("{}\n")
    # One value known to be valid first, so that both outcomes are exercised whatever the sample holds.
    values = ["plant.stiffness = 30"] + SPECIAL_SETS[: SPECIAL_FOR[impl]] + set_values[: SETS[impl]]
    t0 = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=WORKERS) as pool:
        results = list(pool.map(lambda v: _set_one(impl, v, tmp_path), values))
    TIMES.setdefault(impl, {})["sets"] = time.monotonic() - t0
    outcomes = {"valid": 0, "invalid": 0}
    for text, p in zip(values, results):
        stdout = p.stdout.decode("utf-8", "replace")
        stderr = p.stderr.decode("utf-8", "replace")
        what = f"{impl} --set={text!r}: exit {p.returncode}\nstdout: {stdout[-500:]}\nstderr: {stderr[-500:]}"
        assert p.returncode in (0, 2), what
        assert "Traceback" not in stderr and "terminate called" not in stderr, what
        valid, key, changes = _set_reference(text, impl)
        if _expected_valid(impl, valid, changes):
            assert p.returncode == 0 and stdout.startswith("base.json: valid") and stderr == "", what
            outcomes["valid"] += 1
            continue
        assert p.returncode == 2 and stdout == "", what
        outcomes["invalid"] += 1
        lines = stderr.split("\n")
        assert len(lines) == 2 and lines[1] == "", f"not one line: {what}"
        given_key = text.partition("=")[0].strip(" \t\r\n")
        shown = _flat(lines[0])
        candidates = {key, given_key, "--set"} | set(changes) | fz.KNOWN
        assert any(s and s in shown for k in candidates for s in _shown(k)), f"names no key: {what}"
        if valid:
            assert PROFILE_RULE in lines[0], f"refused without the profile message: {what}"
    print(f"cli fuzz --set: {impl}: {outcomes}")
    assert outcomes["invalid"] >= 1 and outcomes["valid"] >= 1, outcomes


@pytest.fixture(scope="module", autouse=True)
def _print_times():
    """Prints how long each tool took, when the module ends (run with -s to see it)."""
    yield
    for impl, t in sorted(TIMES.items()):
        print(f"cli fuzz: {impl}: {FILES} files in {t.get('files', 0):.1f} s, "
              f"{SPECIAL_FOR[impl] + SETS[impl]} --set values in {t.get('sets', 0):.1f} s")

"""Fuzzing the scenario reader (spec/CLI.md "Reading input" and "--set").

Hypothesis generates scenario documents, as JSON and as TOML text: valid ones from the core's
description table, and mutated ones (wrong types, numbers that overflow a double, integers above
2^53 or thousands of digits long, nesting deeper than the schema or than 64 levels, keys given
twice, unknown keys, keys with spaces, trailing garbage, cut or corrupted text), and ``--set``
values. Every document is read in-process through ``load_scenario`` on a file; the outcome must be
a Scenario or a ScenarioError naming a real key (a key of the table, a key of the document) or
"scenario" for the file as a whole -- never another exception. A document the generator knows to
be invalid (a wrong type, a duplicate, an unknown key, ...) must be refused.

A sample of the same documents goes through ``python -m flexarm scenario validate`` (exit 0 and
"SCENARIO: valid", or exit 2 and one line naming the key the in-process reader named). When it is
built, the C++ reader's harness ``cpp/build/fuzz_reader`` takes 2,000 of the documents (each must
be a scenario or an error naming a key) and 2,000 ``--set`` texts (each must have Python's outcome).

The runs are derandomized (the same examples every time) and keep no example database. The counts
here are those of the test suite (depth 1); ``make fuzz`` runs five times as many (FLEXARM_FUZZ_DEPTH=5).
"""

from __future__ import annotations

import atexit
import concurrent.futures
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from hypothesis.configuration import set_hypothesis_home_dir  # noqa: E402

from flexarm.scenario import SECTIONS, TABLE, Scenario, ScenarioError, load_scenario, parse_override  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
# Hypothesis keeps its caches in a folder of its own, not in the working folder.
_HYPOTHESIS_HOME = tempfile.mkdtemp(prefix="flexarm-hypothesis-")
set_hypothesis_home_dir(_HYPOTHESIS_HOME)
atexit.register(shutil.rmtree, _HYPOTHESIS_HOME, True)
SECTION_NAMES = [s[0] for s in SECTIONS]
TOP_KEYS = [r["key"] for r in TABLE if not r["section"]]
TABLE_KEYS = {f"{r['section']}.{r['key']}" if r["section"] else r["key"] for r in TABLE}
ROWS = {r["section"]: [x for x in TABLE if x["section"] == r["section"]] for r in TABLE}
KNOWN = TABLE_KEYS | set(SECTION_NAMES) | {"scenario"}

_FUZZ = settings(deadline=None, derandomize=True, database=None, print_blob=False,
                phases=[Phase.explicit, Phase.generate, Phase.shrink],
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.filter_too_much, HealthCheck.large_base_example])


# Fuzz depth: the test suite draws DEPTH = 1, a fifth of what `make fuzz` draws (FLEXARM_FUZZ_DEPTH=5,
# the budgets this suite had before); the same derandomized strategies at either depth, so a failure
# found by `make fuzz` reproduces there.
DEPTH = int(os.environ.get("FLEXARM_FUZZ_DEPTH", "1"))


def fuzz(examples: int) -> settings:
    return settings(_FUZZ, max_examples=examples)


# --------------------------------------------------------------------------------------------
# documents


@dataclass(frozen=True)
class Raw:
    """A literal written into the document text as is (1e400, a 5000-digit integer, deep brackets)."""

    text: str


@dataclass
class Doc:
    """A generated scenario: its entries (key, value) in order; a section's value is a list of
    entries too (so a key may appear twice)."""

    entries: list
    invalid: bool = False  # the generator knows the document breaks a rule
    reasons: list = field(default_factory=list)


@dataclass(frozen=True)
class Section:
    entries: tuple


def _row_key(r) -> str:
    return f"{r['section']}.{r['key']}" if r["section"] else r["key"]


finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
positive = st.floats(min_value=1e-3, max_value=1e3, allow_nan=False, allow_infinity=False)
small_ints = st.integers(min_value=-5, max_value=200)


def valid_value(r) -> st.SearchStrategy:
    """A value of the right type for the row (near its default, or anywhere in range)."""
    kind, default = r["kind"], r["default"]
    if kind == "text":
        if r["key"] == "name":
            return st.from_regex(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,12}", fullmatch=True)
        return st.text(max_size=20)
    if kind == "choice":
        return st.sampled_from(r["choices"].split("|"))
    if kind == "integer":
        return st.one_of(st.just(default), st.integers(min_value=0, max_value=5000))
    if kind == "number":
        return st.one_of(st.just(default), positive, small_ints, finite)
    if kind == "number_or_plant":
        return st.one_of(st.just("plant"), st.just(default), positive)
    n = {"bounds": 2, "state": 4}.get(kind)
    if n:
        return st.one_of(st.just(list(default)), st.lists(st.one_of(positive, small_ints), min_size=n, max_size=n))
    return st.one_of(st.just(list(default)), st.lists(positive, max_size=4))


def _deep(n: int, inner: str = "1") -> Raw:
    return Raw("[" * n + inner + "]" * n)


huge_int = st.one_of(st.integers(min_value=2 ** 53 + 1, max_value=2 ** 80), st.integers(min_value=-(2 ** 80), max_value=-(2 ** 53) - 1))
long_digits = st.integers(min_value=4301, max_value=6000).map(lambda n: Raw("9" * n))
overflow = st.sampled_from([Raw("1e400"), Raw("-1e400"), Raw("1.5e999"), Raw("-2E+500")])
deep = st.integers(min_value=2, max_value=300).map(_deep)
odd_text = st.text(max_size=12)
plain_dict = st.dictionaries(st.sampled_from(["a", "b", "x"]), small_ints, min_size=1, max_size=2)


def bad_value(r) -> st.SearchStrategy:
    """A value of the wrong type (or out of what a literal may hold) for the row: always an error."""
    kind = r["kind"]
    if kind in ("number", "integer", "number_or_plant"):
        options = [st.booleans(), st.lists(finite, min_size=1, max_size=2), plain_dict, overflow, huge_int,
                   long_digits, deep]
        options.append(odd_text.filter(lambda s: s != "plant") if kind == "number_or_plant" else odd_text)
        if kind == "integer":
            options.append(st.sampled_from([0.5, 1.25, -3.5]))
        return st.one_of(options)
    if kind in ("text", "choice"):
        options = [st.booleans(), small_ints, finite, st.lists(odd_text, max_size=2), plain_dict, overflow, deep,
                   st.just(Raw('"\\ud800"'))]  # a lone surrogate escape (JSON reads it; TOML refuses it)
        if kind == "choice":
            options.append(odd_text.filter(lambda s: s not in r["choices"].split("|")))
        return st.one_of(options)
    n = {"bounds": 2, "state": 4}.get(kind)
    options = [finite, odd_text, st.booleans(), plain_dict,
               st.lists(st.one_of(odd_text, st.booleans()), min_size=1, max_size=3),
               st.lists(st.lists(finite, min_size=1, max_size=2), min_size=1, max_size=2),
               st.just([Raw("1e400")]), huge_int.map(lambda v: [v]), deep]
    if n:
        options.append(st.lists(finite, min_size=n + 1, max_size=n + 2))
    return st.one_of(options)


VALID = {_row_key(r): valid_value(r) for r in TABLE}
BAD = {_row_key(r): bad_value(r) for r in TABLE}


unknown_key = st.one_of(
    st.sampled_from(["stifness", " stiffness", "stiffness ", "plant ", "Name", "lambda_", "x", "k-1", "a b", "é",
                     "1", "true"]),
    st.text(alphabet=st.characters(codec="utf-8", exclude_characters="\x00"), min_size=1, max_size=8),
)


UNKNOWN_IN = {name: unknown_key.filter(lambda k, known=frozenset(r["key"] for r in rows): k not in known)
              for name, rows in ROWS.items() if name}
UNKNOWN_SECTION = unknown_key.filter(lambda k: k not in KNOWN and k not in TOP_KEYS)
SECTION_ROWS = {name: st.sampled_from(rows) for name, rows in ROWS.items()}
SECTION_CHOICES = {name: st.lists(st.sampled_from(rows), unique_by=lambda r: r["key"], max_size=4)
                   for name, rows in ROWS.items() if name}
SECTION_LISTS = st.lists(st.sampled_from(SECTION_NAMES), unique=True, max_size=5)
UNKNOWN_VALUE = st.one_of(finite, odd_text)
NOT_TABLE = st.one_of(finite, odd_text)


@st.composite
def documents(draw) -> Doc:
    """A scenario document: some sections and keys with values of the right type, then mutations."""
    entries: list = []
    for key in TOP_KEYS:
        if draw(st.booleans()):
            entries.append((key, draw(VALID[key])))
    for section in draw(SECTION_LISTS):
        chosen = draw(SECTION_CHOICES[section])
        entries.append((section, Section(tuple((r["key"], draw(VALID[_row_key(r)])) for r in chosen))))
    doc = Doc(entries)
    for _ in range(draw(st.integers(min_value=0, max_value=3))):
        _mutate(draw, doc)
    return doc


def _sections(doc: Doc) -> list[int]:
    return [i for i, (k, v) in enumerate(doc.entries) if isinstance(v, Section) and k in ROWS]


MUTATIONS = st.sampled_from(["bad_value", "unknown_key", "unknown_section", "duplicate", "duplicate_section", "deep",
                             "section_not_table"])


def _mutate(draw, doc: Doc) -> None:
    what = draw(MUTATIONS)
    sections = _sections(doc)
    if what in ("bad_value", "unknown_key", "duplicate", "deep") and not sections:
        what = "unknown_section"
    if what == "bad_value":
        i = draw(st.sampled_from(sections))
        name, sec = doc.entries[i]
        r = draw(SECTION_ROWS[name])
        kept = tuple(e for e in sec.entries if e[0] != r["key"])
        doc.entries[i] = (name, Section(kept + ((r["key"], draw(BAD[_row_key(r)])),)))
    elif what == "unknown_key":
        i = draw(st.sampled_from(sections))
        name, sec = doc.entries[i]
        key = draw(UNKNOWN_IN[name])
        doc.entries[i] = (name, Section(sec.entries + ((key, draw(UNKNOWN_VALUE)),)))
    elif what == "unknown_section":
        key = draw(UNKNOWN_SECTION)
        doc.entries.append((key, Section((("stiffness", 1.0),))))
    elif what == "duplicate":
        i = draw(st.sampled_from(sections))
        name, sec = doc.entries[i]
        if not sec.entries:
            r = draw(SECTION_ROWS[name])
            sec = Section(((r["key"], draw(VALID[_row_key(r)])),))
        k, v = draw(st.sampled_from(sec.entries))
        doc.entries[i] = (name, Section(sec.entries + ((k, v),)))
    elif what == "duplicate_section":
        if sections:
            doc.entries.append(doc.entries[draw(st.sampled_from(sections))])
        else:
            doc.entries.append(("plant", Section(())))
            doc.entries.append(("plant", Section(())))
    elif what == "deep":
        i = draw(st.sampled_from(sections))
        name, sec = doc.entries[i]
        r = draw(SECTION_ROWS[name])
        kept = tuple(e for e in sec.entries if e[0] != r["key"])
        doc.entries[i] = (name, Section(kept + ((r["key"], draw(deep)),)))
    else:  # section_not_table
        name = draw(st.sampled_from(SECTION_NAMES))
        doc.entries = [e for e in doc.entries if e[0] != name] + [(name, draw(NOT_TABLE))]
    doc.invalid = True
    doc.reasons.append(what)


def doc_keys(doc: Doc) -> set[str]:
    """Every dotted key the document holds (of its sections and of table values within them)."""
    out: set[str] = set()

    def walk(prefix: str, value) -> None:
        if isinstance(value, Section):
            items = value.entries
        elif isinstance(value, dict):
            items = tuple(value.items())
        else:
            return
        for k, v in items:
            out.add(f"{prefix}.{k}" if prefix else k)
            walk(f"{prefix}.{k}" if prefix else k, v)

    for k, v in doc.entries:
        out.add(k)
        walk(k, v)
    return out


# --- JSON text


def _json_value(v) -> str:
    if isinstance(v, Raw):
        return v.text
    if isinstance(v, Section):
        return "{" + ", ".join(f"{json.dumps(k)}: {_json_value(x)}" for k, x in v.entries) + "}"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)}: {_json_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(_json_value(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return str(v)
    return json.dumps(v, ensure_ascii=False)


def json_text(doc: Doc) -> str:
    return "{" + ",\n ".join(f"{json.dumps(k, ensure_ascii=False)}: {_json_value(v)}" for k, v in doc.entries) + "}\n"


# --- TOML text


def _toml_key(k: str) -> str:
    if k and all(c.isascii() and (c.isalnum() or c in "_-") for c in k):
        return k
    return json.dumps(k)  # a basic string; its escapes are TOML's


def _toml_value(v) -> str:
    if isinstance(v, Raw):
        return v.text
    if isinstance(v, Section):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.entries) + "}"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return str(v)
    return json.dumps(v)


def toml_text(doc: Doc, style: str) -> str:
    """``style``: "headers" ([plant] tables), "dotted" (plant.stiffness = ...) or "inline" (plant = {...})."""
    lines = [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in doc.entries if not isinstance(v, Section)]
    for k, v in doc.entries:
        if not isinstance(v, Section):
            continue
        if style == "headers":
            lines += ["", f"[{_toml_key(k)}]"] + [f"{_toml_key(a)} = {_toml_value(x)}" for a, x in v.entries]
        elif style == "dotted" and v.entries:
            lines += [f"{_toml_key(k)}.{_toml_key(a)} = {_toml_value(x)}" for a, x in v.entries]
        else:
            lines.append(f"{_toml_key(k)} = {_toml_value(v)}")
    return "\n".join(lines) + "\n"


garbage = st.one_of(st.sampled_from(["x", "}", "]", "{", "[", ",", "=", "\"", "'", "#", "\\", "\x00", "\ufeff",
                                     "}}", " 1", "\n[plant]\n", "\nstiffness = 2\n", "1e400", "true"]),
                    st.text(max_size=6))


#: (kind, TOML style, file suffix) of the four texts written for each generated document
FORMATS = [("json", "", ".json"), ("toml", "headers", ".toml"), ("toml", "dotted", ".TOML"), ("toml", "inline", ".Toml")]
EDITS = st.sampled_from(["none"] * 6 + ["append", "truncate", "insert", "replace"])


@dataclass(frozen=True)
class Edit:
    """What is done to a document's text after writing it: nothing, garbage appended, the text
    cut, or garbage inserted or replacing a character (at a fraction ``where`` of the text)."""

    kind: str
    junk: str
    where: float


@st.composite
def cases(draw) -> tuple[Doc, Edit]:
    return draw(documents()), Edit(draw(EDITS), draw(garbage), draw(st.floats(min_value=0, max_value=1)))


def render(doc: Doc, edit: Edit, kind: str, style: str) -> tuple[str, bool]:
    """(text, known invalid) of the document in one format, after the edit."""
    text = json_text(doc) if kind == "json" else toml_text(doc, style)
    invalid = doc.invalid
    if edit.kind == "append":
        text += edit.junk
        if kind == "json" and edit.junk.strip(" \t\r\n"):
            invalid = True  # trailing content after the JSON document
    elif edit.kind != "none" and text:
        at = min(int(edit.where * len(text)), len(text) - 1)
        if edit.kind == "truncate":
            text = text[:at]
        elif edit.kind == "insert":
            text = text[:at] + edit.junk + text[at:]
        else:
            text = text[:at] + edit.junk + text[at + 1:]
        invalid = False  # an edit may fix or break anything: no claim
    return text, invalid


# --------------------------------------------------------------------------------------------
# the oracle


def _reference_keys(text: str, kind: str) -> set[str]:
    """The dotted keys of the text as the standard library reads it (if it does)."""
    try:
        data = json.loads(text) if kind == "json" else tomllib.loads(text)
    except Exception:  # noqa: BLE001 - any failure: no keys from here
        return set()
    out: set[str] = set()
    stack = [("", data, 0)]
    while stack:
        prefix, v, depth = stack.pop()
        if isinstance(v, dict) and depth < 70:
            for k, x in v.items():
                key = f"{prefix}.{k}" if prefix else k
                out.add(key)
                stack.append((key, x, depth + 1))
    return out


@dataclass
class Outcome:
    ok: bool
    key: str = ""
    message: str = ""


def read_outcome(path: pathlib.Path) -> Outcome:
    """load_scenario on the file: a Scenario or a ScenarioError; anything else fails the test."""
    try:
        sc = load_scenario(path)
    except ScenarioError as exc:
        return Outcome(False, exc.key, str(exc))
    assert isinstance(sc, Scenario)
    return Outcome(True)


def names_a_key(key: str, text: str, kind: str, doc: Doc) -> bool:
    """Whether ``key`` is a key of the table or of the document: one the generator wrote, one the
    standard library reads from the text, or (in a text cut or corrupted after writing) a dotted
    key each of whose parts is written in the text."""
    if key in KNOWN or key in doc_keys(doc) or key in _reference_keys(text, kind):
        return True
    parts = key.split(".")
    return all(parts) and all(p in text for p in parts)


def check(text: str, kind: str, doc: Doc, invalid: bool, path: pathlib.Path) -> Outcome:
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    out = read_outcome(path)
    if invalid:
        assert not out.ok, f"accepted a document that breaks a rule ({doc.reasons}):\n{text[:2000]}"
    if not out.ok:
        assert names_a_key(out.key, text, kind, doc), f"error names {out.key!r}, not a key of the document or the table: {out.message}\n{text[:2000]}"
        assert out.message.startswith(f"{out.key}: ") and len(out.message) > len(out.key) + 2
        if out.key == "scenario":
            assert repr(str(path)) in out.message or "no file" in out.message, out.message
    return out


# --------------------------------------------------------------------------------------------
# in-process fuzzing: 520 documents a depth, each in four formats (2,080 texts), and 400 --set values


@pytest.fixture(scope="module")
def fuzz_dir(tmp_path_factory) -> pathlib.Path:
    return tmp_path_factory.mktemp("fuzz")


DOCUMENTS = 520 * DEPTH  # generated documents; each is read in the four formats: 2,080 texts a depth


def test_every_document_reads_as_a_scenario_or_an_error_naming_a_key(fuzz_dir):
    seen = {"texts": 0, "ok": 0, "error": 0, "scenario": 0, "invalid": 0}

    @fuzz(DOCUMENTS)
    @given(cases())
    def run(case):
        doc, edit = case
        for kind, style, suffix in FORMATS:
            text, invalid = render(doc, edit, kind, style)
            out = check(text, kind, doc, invalid, fuzz_dir / f"doc{suffix}")
            seen["texts"] += 1
            seen["invalid"] += invalid
            seen["ok" if out.ok else "error"] += 1
            seen["scenario"] += out.key == "scenario"

    run()
    # at least 2,000 texts a depth, and the generator reaches every kind of outcome
    assert seen["texts"] >= 2000 * DEPTH, seen
    assert (seen["ok"] >= 40 * DEPTH and seen["error"] >= 800 * DEPTH and seen["scenario"] >= 40 * DEPTH
            and seen["invalid"] >= 400 * DEPTH), seen


set_keys = st.one_of(st.sampled_from(sorted(TABLE_KEYS)), st.sampled_from(SECTION_NAMES),
                     st.sampled_from(["plant.", ".stiffness", "plant..stiffness", "plant.stiffness.x", "stiffness",
                                      "plnt.stiffness", " plant.stiffness ", "name ", "", " "]),
                     st.text(max_size=10))
set_values = st.one_of(
    finite.map(repr), small_ints.map(str), st.sampled_from(["[0.05, 2.0]", "[]", "\"text\"", "true", "{stiffness=10}",
                                                             "10 abc", "1e400", "-1e400", "nan", "inf", "9" * 5000,
                                                             str(2 ** 53 + 1), "[[1]]", "1 # c", "'lit'", "\"\"\"x\"\"\"",
                                                             "[1,\n2]", "1\nw = 2", "plant", "my_run"]),
    st.integers(min_value=1, max_value=200).map(lambda n: "[" * n + "]" * n),
    st.text(max_size=12),
)


@fuzz(400 * DEPTH)
@given(set_keys, set_values, st.sampled_from(["", " ", "  "]))
def test_every_set_value_reads_as_a_scenario_or_an_error_naming_its_key(key, value, pad):
    text = f"{pad}{key}{pad}={pad}{value}{pad}"
    given_key = text.partition("=")[0].strip(" \t\r\n")  # what --set ignores around a key
    try:
        pair = parse_override(text)
        sc = load_scenario(None, [pair])
    except ScenarioError as exc:
        allowed = KNOWN | {"--set", given_key}
        assert exc.key in allowed, f"--set {text!r}: error names {exc.key!r}: {exc}"
        return
    assert isinstance(sc, Scenario)
    k = given_key
    assert k in TABLE_KEYS, f"--set {text!r} accepted a key that is not a table key"
    assert "." in k or k in TOP_KEYS
    assert pair[0] == k  # spaces around the key are ignored


def test_set_never_resets_a_section():
    sc = load_scenario("soft_joint", [parse_override("plant.link_damping=0.2")])
    assert sc.plant.stiffness == load_scenario("soft_joint").plant.stiffness
    with pytest.raises(ScenarioError) as info:
        load_scenario("soft_joint", [parse_override("plant={stiffness=10}")])
    assert info.value.key == "plant" and "set one key" in info.value.rule


# --------------------------------------------------------------------------------------------
# the same documents through the command line, and through the C++ reader


def _sample(n: int) -> list[tuple[str, str, Doc, bool]]:
    """``n`` texts for the process-level checks, from documents drawn by the same strategy
    (derandomized), the formats taken in turn."""
    got: list = []

    @fuzz(2 * n)
    @given(cases())
    def collect(case):
        got.append(case)

    collect()
    out: list[tuple[str, str, Doc, bool]] = []
    seen: set[str] = set()
    for i, (doc, edit) in enumerate(got[n // 2:]):  # past the simplest examples
        kind, style, _ = FORMATS[i % len(FORMATS)]
        text, invalid = render(doc, edit, kind, style)
        if text not in seen and len(out) < n:
            seen.add(text)
            out.append((kind, text, doc, invalid))
    return out


@pytest.fixture(scope="module")
def cli_sample(tmp_path_factory):
    """The documents the command line is given, those the reader accepts first, so that each of the four
    batches (every fourth document) holds one or more of them: about one generated document in eight is
    valid, and a batch of ten without one would test refusals only (the check at the end of each batch
    still fails when the sample has fewer than four)."""
    sample = _sample(40 * DEPTH)
    d = tmp_path_factory.mktemp("outcomes")
    ok = []
    for i, (kind, text, _doc, _invalid) in enumerate(sample):
        path = d / f"case{i:03d}.{kind}"
        path.write_bytes(text.encode("utf-8", "surrogatepass"))
        ok.append(read_outcome(path).ok)
    return [c for c, good in zip(sample, ok) if good] + [c for c, good in zip(sample, ok) if not good]


def _validate(path: pathlib.Path, cwd: pathlib.Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "flexarm", "scenario", "validate", str(path)], cwd=cwd,
                          capture_output=True, text=True, errors="replace", timeout=120)


@pytest.mark.parametrize("batch", range(4))
def test_the_command_line_agrees_with_the_reader(tmp_path, cli_sample, batch):
    """10 documents a batch a depth (40 in all): exit 0 and "SCENARIO: valid", or exit 2 and one line that
    names the key the in-process reader names."""
    cases = cli_sample[batch::4]
    jobs = []
    for i, (kind, text, doc, invalid) in enumerate(cases):
        path = tmp_path / f"case{i:03d}.{kind}"
        path.write_bytes(text.encode("utf-8", "surrogatepass"))
        jobs.append((path, text, doc, invalid, read_outcome(path)))
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(lambda j: _validate(j[0], tmp_path), jobs))
    for (path, text, doc, invalid, expected), p in zip(jobs, results):
        what = f"{path.name}: {text[:300]!r}\nstdout: {p.stdout[-500:]}\nstderr: {p.stderr[-500:]}"
        assert "Traceback" not in p.stderr, what
        if expected.ok:
            assert p.returncode == 0 and p.stdout.startswith(f"{path}: valid"), what
            assert p.stderr == "", what
        else:
            assert p.returncode == 2, what
            assert p.stdout == "", what
            lines = p.stderr.splitlines()
            assert len(lines) == 1 and lines[0].startswith("flexarm: "), what
            key_shown = "".join(c if c.isprintable() else repr(c)[1:-1] for c in expected.key)
            assert key_shown[:200] in lines[0], what
    assert any(e.ok for *_, e in jobs) and any(not e.ok for *_, e in jobs)


FUZZ_READER = ROOT / "cpp" / "build" / "fuzz_reader"


@pytest.mark.skipif(not (FUZZ_READER.is_file() and os.access(FUZZ_READER, os.X_OK)),
                    reason="cpp/build/fuzz_reader is not built (the C++ reader's fuzz harness)")
def test_the_cpp_reader_gives_every_document_an_outcome_that_names_a_key(tmp_path):
    sample = _sample(2000 * DEPTH)
    names: dict[str, tuple[str, str, Doc]] = {}
    for i, (kind, text, doc, _invalid) in enumerate(sample):
        name = f"case{i:04d}.{kind}"
        (tmp_path / name).write_bytes(text.encode("utf-8", "surrogatepass"))
        names[name] = (kind, text, doc)
    p = subprocess.run([str(FUZZ_READER), str(tmp_path)], capture_output=True, timeout=600)
    assert p.returncode == 0, p.stderr.decode(errors="replace")
    outcomes = {}
    for line in p.stdout.decode("utf-8", "replace").split("\n")[:-1]:  # a key may hold \x1c, \x85, ...
        name, _, outcome = line.partition("\t")
        outcomes[name] = outcome
    assert set(outcomes) == set(names), sorted(set(names) ^ set(outcomes))[:10]
    for name, outcome in outcomes.items():
        kind, text, doc = names[name]
        what = f"{name}: {outcome}\n{text[:500]!r}"
        assert not outcome.startswith("internal"), what
        if outcome == "ok":
            continue
        assert outcome.startswith("invalid "), what
        message = outcome[len("invalid "):]
        key = message.partition(": ")[0]
        # the harness writes a message on one line: tab, CR and LF in a key become spaces
        flat = str.maketrans("\t\r\n", "   ")
        keys = {k.translate(flat) for k in KNOWN | doc_keys(doc) | _reference_keys(text, kind)}
        flat_text = text.translate(flat)
        written = [part for part in key.split(".") if part]  # a key as spelled in the file (escapes kept)
        assert name in message or key in keys or (written and all(part in flat_text for part in written)), what


SET_TEXTS = 2000 * DEPTH


@pytest.mark.skipif(not (FUZZ_READER.is_file() and os.access(FUZZ_READER, os.X_OK)),
                    reason="cpp/build/fuzz_reader is not built (the C++ reader's fuzz harness)")
def test_the_cpp_reader_takes_every_set_value_as_python_does():
    """2,000 --set texts a depth through the C++ command line's --set path in-process (one harness call):
    each is a scenario or an error naming the key given, and accepted by C++ exactly when Python
    accepts it, both naming the same key when they refuse."""
    texts: list[str] = []

    @fuzz(2 * SET_TEXTS)
    @given(set_keys, set_values, st.sampled_from(["", " ", "  "]))
    def collect(key, value, pad):
        texts.append(f"{pad}{key}{pad}={pad}{value}{pad}")

    collect()
    texts = [t for t in dict.fromkeys(texts) if "\0" not in t][:SET_TEXTS]
    assert len(texts) == SET_TEXTS
    p = subprocess.run([str(FUZZ_READER), "--set"], input="\0".join(texts).encode("utf-8", "surrogatepass"),
                       capture_output=True, timeout=600)
    assert p.returncode == 0, p.stderr.decode(errors="replace")
    lines = p.stdout.decode("utf-8", "replace").split("\n")[:-1]
    outcomes = {}
    for line in lines:
        index, _, outcome = line.partition("\t")
        if index.isdigit():
            outcomes[int(index)] = outcome
    assert sorted(outcomes) == list(range(SET_TEXTS))
    flat = str.maketrans("\t\r\n", "   ")
    accepted = refused = 0
    for i, text in enumerate(texts):
        cpp = outcomes[i]
        what = f"--set {text[:300]!r}: C++ {cpp[:300]!r}"
        assert not cpp.startswith("internal"), what
        try:
            load_scenario(None, [parse_override(text)])
            py_key = None
        except ScenarioError as exc:
            py_key = exc.key
        if py_key is None:
            assert cpp == "ok", what + ", Python accepts it"
            accepted += 1
            continue
        assert cpp.startswith("invalid "), what + f", Python refuses it naming {py_key!r}"
        refused += 1
        cpp_key = cpp[len("invalid "):].partition(": ")[0]
        assert cpp_key == py_key.translate(flat), what + f", Python names {py_key!r}"
    assert accepted >= 100 * DEPTH and refused >= 1000 * DEPTH, (accepted, refused)

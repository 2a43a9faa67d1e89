"""Fuzzing the readers of issue 23's surfaces (spec/CLI.md "URDF files", "Run folders read back",
"Sweep folders"), as test_fuzz_reader.py fuzzes the scenario reader: URDF documents through an arm's
checks and its model, sweep files, run folders read back and sweep folders resumed and reported,
each mutated by Hypothesis from a real one. Every input gives a result or a ScenarioError (a
RunFolderError, SweepError, ReportError) whose message is one line -- never another exception.

The runs are derandomized and keep no example database; the counts are the suite's (depth 1),
scaled by FLEXARM_FUZZ_DEPTH as test_fuzz_reader.py's are.
"""

from __future__ import annotations

import atexit
import csv
import io
import itertools
import json
import os
import pathlib
import shutil
import tempfile

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, Phase, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.configuration import set_hypothesis_home_dir  # noqa: E402

import flexarm  # noqa: E402
from flexarm import arm, cli, urdf  # noqa: E402
from flexarm.scenario import ScenarioError, load_scenario  # noqa: E402

# a discarded chunk says so in a warning: expected here
pytestmark = pytest.mark.filterwarnings("ignore::flexarm.sweep.SweepWarning")

_HOME = tempfile.mkdtemp(prefix="flexarm-hypothesis-")
set_hypothesis_home_dir(_HOME)
atexit.register(shutil.rmtree, _HOME, True)
DEPTH = int(os.environ.get("FLEXARM_FUZZ_DEPTH", "1"))
_FUZZ = settings(deadline=None, derandomize=True, database=None, print_blob=False,
                 phases=[Phase.explicit, Phase.generate, Phase.shrink],
                 suppress_health_check=list(HealthCheck))


def fuzz(examples: int) -> settings:
    return settings(_FUZZ, max_examples=examples * DEPTH)


DATA = pathlib.Path(flexarm.__file__).parent / "data"
ONE_LINK = (DATA / "urdf" / "one_link.urdf").read_text()
_SCRATCH = pathlib.Path(tempfile.mkdtemp(prefix="flexarm-fuzz-hostile-"))
atexit.register(shutil.rmtree, _SCRATCH, True)
_COUNTER = itertools.count()


def _fresh(name: str) -> pathlib.Path:
    """A new path each call (the URDF check remembers a file by its path, inode, size and time)."""
    d = _SCRATCH / f"{next(_COUNTER)}"
    d.mkdir()
    return d / name


def _refused(exc: ScenarioError) -> None:
    """A refusal is one line naming a key."""
    text = str(exc)
    assert exc.key and "\n" not in text and "\r" not in text, repr(text)
    assert "Traceback" not in text


# ------------------------------------------------------------------------------------------------
# strategies

# Texts from a fixed alphabet (letters, digits, XML and TOML punctuation, control characters, a few
# non-ASCII ones): cheap to draw, no codec tables to build.
_ALPHABET = "ab_-.09 /'\"<>&=[]{}#,:\\\x00\x01\t\n\r\x7f\u00e9\u00a0\u2028\U0001f600"
_CHARS = st.sampled_from(list(_ALPHABET))
_TEXT = st.text(alphabet=_CHARS, max_size=12)
_NUMBER_TEXT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10 ** 30, 10 ** 30).map(str),
    st.sampled_from(["", " ", "nan", "-inf", "1e400", "-0", "0x10", "1_0", "abc", "1.0 2.0", "\u00a0", "0.2e", "--1"]),
)
_ATTRS = ["mass value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz"]


@st.composite
def urdf_documents(draw) -> bytes:
    """The one-link URDF with its figures replaced, elements dropped, names altered, or the text cut
    or corrupted."""
    text = ONE_LINK
    for attr in draw(st.lists(st.sampled_from(_ATTRS), max_size=4, unique=True)):
        value = draw(_NUMBER_TEXT).replace('"', "&quot;").replace("<", "&lt;").replace("&", "&amp;")
        if attr == "mass value":
            text = text.replace('<mass value="1.0"/>', f'<mass value="{value}"/>')
        else:
            text = text.replace(f'{attr}="', f'{attr}="{value}" x{attr}="', 1)
    for element in draw(st.lists(st.sampled_from(['<child link="link"/>', '<parent link="base"/>', "<inertial>",
                                                  "</inertial>", "</robot>", '<mass value="1.0"/>']),
                                 max_size=2, unique=True)):
        text = text.replace(element, "", 1)
    if draw(st.booleans()):
        name = draw(_TEXT)
        text = text.replace('name="link"', f'name="{name}"', 1)
    data = text.encode("utf-8", "surrogatepass")
    how = draw(st.sampled_from(["keep", "keep", "cut", "garbage", "flip"]))
    if how == "cut":
        data = data[:draw(st.integers(0, len(data)))]
    elif how == "garbage":
        at = draw(st.integers(0, len(data)))
        data = data[:at] + draw(st.binary(max_size=20)) + data[at:]
    elif how == "flip" and data:
        at = draw(st.integers(0, len(data) - 1))
        data = data[:at] + bytes([draw(st.integers(0, 255))]) + data[at + 1:]
    return data


_JSONISH = st.recursive(
    st.none() | st.booleans() | st.integers(-2 ** 70, 2 ** 70) | st.floats(allow_nan=False, allow_infinity=False)
    | _TEXT,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(_TEXT, inner, max_size=3),
    max_leaves=8)

_SWEEP_KEYS = ["plant.stiffness", "plant.link_inertia", "sim.t_final", "sim.record_every", "plant.kind",
               "controller.lambda", "plant.nope", "nosection", "plant.modes"]


@st.composite
def sweep_specs(draw) -> dict:
    """Sweep documents: known and unknown keys, grids and distributions of any type and size."""
    grid_value = st.one_of(
        st.lists(st.one_of(st.floats(allow_nan=True), st.integers(-10 ** 20, 10 ** 20), _TEXT,
                           st.booleans()), max_size=4),
        st.fixed_dictionaries({draw(st.sampled_from(["linspace", "logspace", "range", "values"])):
                               st.lists(st.one_of(st.floats(allow_nan=True), st.integers(-10 ** 12, 10 ** 12)),
                                        max_size=4)}),
        _JSONISH)
    dist = st.one_of(
        st.fixed_dictionaries({draw(st.sampled_from(["uniform", "normal", "loguniform", "choice", "bad"])):
                               st.lists(st.one_of(st.floats(allow_nan=True), st.integers(-10 ** 12, 10 ** 12)),
                                        max_size=3)}),
        _JSONISH)
    doc: dict = {}
    if draw(st.booleans()):
        doc["grid"] = draw(st.dictionaries(st.sampled_from(_SWEEP_KEYS), grid_value, max_size=3))
    if draw(st.booleans()):
        doc["random"] = draw(st.dictionaries(st.sampled_from(_SWEEP_KEYS), dist, max_size=2))
    for key, value in (("samples", st.one_of(st.integers(-5, 10 ** 13), _JSONISH)),
                       ("seed", st.one_of(st.integers(-5, 10 ** 20), _JSONISH)),
                       ("name", st.one_of(_TEXT, _JSONISH)),
                       ("scenario", st.one_of(st.sampled_from(["benchmark", "soft_joint", "nope", "../x"]), _JSONISH)),
                       ("set", st.dictionaries(st.sampled_from(_SWEEP_KEYS), _JSONISH, max_size=2)),
                       ("extra", _JSONISH)):
        if draw(st.integers(0, 3)) == 0:
            doc[key] = draw(value)
    return doc


def _toml_text(doc: dict) -> str:
    """A TOML text of a sweep document (values as JSON where TOML has the same spelling), or broken
    text where it has none: the reader must refuse it in one line either way."""
    lines = []
    tables = {k: v for k, v in doc.items() if isinstance(v, dict)}
    for k, v in doc.items():
        if k not in tables:
            lines.append(f"{k} = {json.dumps(v)}")
    for k, v in tables.items():
        lines.append(f"[{k}]")
        for kk, vv in v.items():
            lines.append(f'"{kk}" = {json.dumps(vv)}')
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------------------------
# URDF documents through the checks of arm.urdf and the arm's model

@pytest.fixture(scope="module")
def arm_base():
    p = _SCRATCH / "arm.toml"
    p.write_text('name = "one"\n[plant]\nkind = "flexible_joint"\n[arm]\nurdf = "one_link.urdf"\ngravity = 0.0\n'
                 'stiffness = [40.0]\nmotor_inertia = [0.05]\n[sim]\nt_final = 0.01\n')
    return load_scenario(p)


def test_urdf_documents_give_a_model_or_one_line_naming_arm_urdf(arm_base):
    @fuzz(40)
    @given(urdf_documents())
    def check(data):
        path = _fresh("robot.urdf")
        path.write_bytes(data)
        try:
            urdf.check_urdf(str(path))
        except ScenarioError as exc:
            _refused(exc)
            assert exc.key == "arm.urdf", str(exc)
            return
        if not arm.available:
            return
        try:  # the model built from a file that passes: a run of one controller sample
            flexarm.simulation.check_run(arm_base.with_overrides({"arm.urdf": str(path)}))
        except ScenarioError as exc:
            _refused(exc)

    check()


# ------------------------------------------------------------------------------------------------
# sweep files

def test_sweep_files_give_a_sweep_or_one_line():
    from flexarm.sweep import Sweep, load_sweep

    @fuzz(40)
    @given(sweep_specs(), st.sampled_from(["mapping", "toml", "cut"]), st.integers(0, 400))
    def check(doc, form, cut):
        try:
            if form == "mapping":
                sw = load_sweep(doc)
            else:
                path = _fresh("s.toml")
                text = _toml_text(doc)
                path.write_text(text[:cut] if form == "cut" else text, encoding="utf-8", errors="surrogatepass")
                sw = load_sweep(path)
        except ScenarioError as exc:
            _refused(exc)
            return
        assert isinstance(sw, Sweep) and 1 <= len(sw) <= 1_000_000

    check()


# ------------------------------------------------------------------------------------------------
# run folders read back

@pytest.fixture(scope="module")
def run_folder():
    d = _SCRATCH / "run"
    assert cli.main(["run", "benchmark", "--set", "sim.t_final=0.05", "--out", str(d), "--no-plots"]) == 0
    return d


_SUMMARY_KEYS = ["status", "steps", "rms_error", "warnings", "scenario", "reason", "stop_time", "peak_deflection",
                 "first_mode_frequency", "J_hat_final"]


@st.composite
def run_folder_edits(draw):
    """(file, edit) pairs: summary.json fields replaced, trace.csv cells, rows or the header altered,
    scenario.toml keys replaced, files cut or removed."""
    edits = []
    for _ in range(draw(st.integers(1, 3))):
        what = draw(st.sampled_from(["summary_field", "summary_text", "cell", "row", "header", "scenario", "cut",
                                     "remove"]))
        if what == "summary_field":
            edits.append((what, draw(st.sampled_from(_SUMMARY_KEYS)), draw(_JSONISH)))
        elif what == "summary_text":
            edits.append((what, None, draw(st.text(alphabet=_CHARS, max_size=30))))
        elif what == "cell":
            edits.append((what, (draw(st.integers(0, 120)), draw(st.integers(0, 14))), draw(_NUMBER_TEXT)))
        elif what == "row":
            edits.append((what, draw(st.integers(0, 120)), draw(st.sampled_from(["drop", "dup"]))))
        elif what == "header":
            edits.append((what, draw(st.integers(0, 14)), draw(_TEXT)))
        elif what == "scenario":
            edits.append((what, draw(st.sampled_from(["plant.stiffness", "sim.dt", "sim.t_final", "sim.record_every",
                                                      "name"])), draw(_NUMBER_TEXT)))
        else:
            edits.append((what, draw(st.sampled_from(["trace.csv", "summary.json", "scenario.toml"])),
                          draw(st.integers(0, 2000))))
    return edits


def _apply_run_edits(d: pathlib.Path, edits) -> None:
    for what, where, value in edits:
        if what == "summary_field":
            s = json.loads((d / "summary.json").read_text())
            s[where] = value
            (d / "summary.json").write_text(json.dumps(s))
        elif what == "summary_text":
            (d / "summary.json").write_text(value, errors="surrogatepass")
        elif what in ("cell", "row", "header"):
            rows = list(csv.reader(io.StringIO((d / "trace.csv").read_text(errors="replace"), newline="")))
            if what == "cell" and 1 + where[0] < len(rows) and where[1] < len(rows[1 + where[0]]):
                rows[1 + where[0]][where[1]] = value
            elif what == "row" and 1 + where < len(rows):
                if value == "drop":
                    del rows[1 + where]
                else:
                    rows.insert(1 + where, rows[1 + where])
            elif what == "header" and rows and where < len(rows[0]):
                rows[0][where] = value
            buf = io.StringIO()
            csv.writer(buf, lineterminator="\n").writerows(rows)
            (d / "trace.csv").write_text(buf.getvalue(), errors="surrogatepass")
        elif what == "scenario":
            text = (d / "scenario.toml").read_text()
            section, _, key = where.rpartition(".")
            lines = text.splitlines()
            head = f"[{section}]" if section else None
            inside = head is None
            for i, line in enumerate(lines):
                if line.startswith("["):
                    inside = line.strip() == head
                elif inside and line.split("=")[0].strip() == key:
                    lines[i] = f"{key} = {value}"
                    break
            (d / "scenario.toml").write_text("\n".join(lines) + "\n", errors="surrogatepass")
        elif what == "cut" and (d / where).exists():
            data = (d / where).read_bytes()
            (d / where).write_bytes(data[:value])
        elif what == "remove" and (d / where).exists():
            (d / where).unlink()


def test_run_folders_read_back_give_a_run_or_one_line(run_folder):
    from flexarm.rundir import read_run

    @fuzz(30)
    @given(run_folder_edits())
    def check(edits):
        d = _fresh("r")
        shutil.copytree(run_folder, d)
        _apply_run_edits(d, edits)
        try:
            result, summary, _ = read_run(d)
        except ScenarioError as exc:
            _refused(exc)
            return
        assert isinstance(summary, dict) and len(result) >= 1

    check()


# ------------------------------------------------------------------------------------------------
# sweep folders resumed and reported

pa = pytest.importorskip("pyarrow")
import pyarrow.parquet as pq  # noqa: E402


def _small_sweep():
    from flexarm.sweep import Sweep

    return Sweep(None, grid={"plant.stiffness": [20, 40]}, samples=2, seed=1, overrides={"sim.t_final": 0.05},
                 name="fz")


@pytest.fixture(scope="module")
def sweep_folder():
    from flexarm.sweep import read_results, run_sweep

    d = _SCRATCH / "sweep"
    run_sweep(_small_sweep(), out=d, chunk_size=1, progress=False)
    (d / "results.parquet").unlink()  # a sweep interrupted: its chunks only
    return d, read_results(d)


@st.composite
def sweep_folder_edits(draw):
    edits = []
    for _ in range(draw(st.integers(1, 3))):
        what = draw(st.sampled_from(["spec_field", "spec_text", "chunk_bytes", "chunk_cut", "chunk_column",
                                     "chunk_meta", "chunk_remove", "stray"]))
        if what == "spec_field":
            edits.append((what, draw(st.sampled_from(["name", "scenario", "grid", "random", "samples", "seed",
                                                      "variants", "digest"])), draw(_JSONISH)))
        elif what == "spec_text":
            edits.append((what, None, draw(st.text(alphabet=_CHARS, max_size=30))))
        elif what == "chunk_column":
            edits.append((what, draw(st.integers(0, 3)), (draw(st.sampled_from(["index", "rms_error", "status",
                                                                                  "plant.stiffness"])),
                                                           draw(st.one_of(st.floats(), st.integers(-5, 10))))))
        elif what == "chunk_meta":
            edits.append((what, draw(st.integers(0, 3)), draw(st.binary(max_size=12))))
        else:
            edits.append((what, draw(st.integers(0, 3)), draw(st.binary(max_size=40))))
    return edits


def _readable(part: pathlib.Path) -> bool:
    try:
        pq.read_table(part)
        return True
    except (pa.ArrowException, OSError):
        return False


def _apply_sweep_edits(d: pathlib.Path, edits) -> None:
    parts = sorted((d / "parts").glob("part-*.parquet"))
    for what, where, value in edits:
        part = parts[where % len(parts)] if parts and isinstance(where, int) else None
        if what == "spec_field":
            meta = json.loads((d / "sweep.json").read_text())
            target = meta.get("spec") if isinstance(meta.get("spec"), dict) else meta
            target[where] = value
            (d / "sweep.json").write_text(json.dumps(meta))
        elif what == "spec_text":
            (d / "sweep.json").write_text(value, errors="surrogatepass")
        elif part is None or not part.exists():
            continue
        elif what in ("chunk_column", "chunk_meta") and not _readable(part):
            continue  # an earlier edit broke it already
        elif what == "chunk_bytes":
            data = part.read_bytes()
            at = len(value) % max(1, len(data))
            part.write_bytes(data[:at] + value + data[at + len(value):])
        elif what == "chunk_cut":
            part.write_bytes(part.read_bytes()[:len(value) * 20])
        elif what == "chunk_column":
            t = pq.read_table(part)
            name, v = value
            if name in t.column_names:
                i = t.column_names.index(name)
                try:
                    t = t.set_column(i, name, pa.array([v] * t.num_rows, type=t.schema.field(i).type))
                except (pa.ArrowException, OverflowError, TypeError, ValueError):
                    continue
                pq.write_table(t, part)  # the chunk's metadata kept
        elif what == "chunk_meta":
            t = pq.read_table(part)
            meta = dict(t.schema.metadata or {})
            for k in list(meta)[:1]:
                meta[k] = value
            pq.write_table(t.replace_schema_metadata(meta), part)
        elif what == "chunk_remove":
            part.unlink()
        elif what == "stray":
            (d / "parts" / f"part-{999 + where:09d}.parquet").write_bytes(value)


def test_sweep_folders_resume_to_the_same_rows_or_one_line(sweep_folder):
    from flexarm import report
    from flexarm.sweep import run_sweep

    base, clean = sweep_folder

    @fuzz(10)
    @given(sweep_folder_edits())
    @example([("chunk_bytes", 0, b"\x00\x00\x00")])  # a page header overwritten: pyarrow's OSError, named in one line
    def check(edits):
        d = _fresh("sw")
        shutil.copytree(base, d)
        _apply_sweep_edits(d, edits)
        try:  # what the report reads first
            spec = report.read_spec(d)
            table = flexarm.sweep.read_results(d)
            report._check_columns(table, list(spec["grid"]) + list(spec["random"]), d)
        except ScenarioError as exc:
            _refused(exc)
        try:  # a resume keeps the chunks that pass their checks and reruns the rest: the same rows
            rows = run_sweep(_small_sweep(), out=d, chunk_size=1, progress=False)
        except ScenarioError as exc:
            _refused(exc)
            return
        assert rows.equals(clean)

    check()

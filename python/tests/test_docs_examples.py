"""The README and docs/*.md are executed: every ```sh and ```python block runs, and every output the
docs show is compared with the real one.

How a block runs. Each block is one test, named by its file and the line of its opening fence
(``README.md:49``). It runs in a fresh copy of a folder holding the repository's ``examples/`` and
``spec/`` and the run folder ``flexarm run`` wrote (``out/benchmark``: the state the README's tour
starts from, after ``make run``), so nothing it writes lands in the repository. ``flexarm`` on the
PATH is this interpreter's ``python -m flexarm``.
A shell block runs line by line, as it runs when pasted into a terminal: each command (a line, with
its ``\\`` continuations) is one ``bash -c`` and must exit 0, or the status its comment gives,
``# exit 2`` or ``# exit 3`` (on the command's line or on an indented comment line right below it);
a quoted text after it, ``# exit 2: "plant.stiffness: must be > 0"``, must appear in what the
command prints, and a command that exits 2 must leave the folder as it was. A block whose lines are
not commands on their own (a loop, a here-document) runs as one ``bash -e`` script instead.
A Python block runs with this interpreter, statement by statement; an expression statement whose
comment shows a value (``r.summary.rms_error  # 0.006317...``, ``# 'ok'``, not prose) must have it.

How an output is compared. A plain ``` block is the output of the code block just before it when
only one paragraph ("prints:") stands between them; a plain block that shows the output of a
command named in the text says so with a marker (below). What the command prints (stdout and stderr
together, as a terminal shows them) must equal the block after whitespace normalisation (line
breaks count as spaces, so a wrapped line matches), every number with exactly the digits shown;
``...`` in the block, as a line or inside one, stands for any text the docs leave out (an excerpt,
a time that varies); right after a number (``0.005961...``) it leaves out further digits.

Markers. An HTML comment on the line before a block's fence (invisible on the rendered page):

- ``<!-- docs-test: skip (reason) -->``: the block is not run (or, for a plain block, not compared),
  for what must not run in a test: ``make test``, a CMake build, minutes of CPU. The reason is
  required and the test reports it; keep skips few and prefer a shorter command in the docs.
- ``<!-- docs-test: output of `COMMAND` -->``: the plain block below is COMMAND's output; COMMAND
  may carry ``# exit N``, and is the one the paragraph above shows unless a ``(note)`` after it says
  why not. A command some block already ran is not run again.

A plain block whose paragraph names a ``flexarm`` command or says "prints" must be checked or
skipped with a reason (``test_every_shown_output_is_checked``), so a new output block cannot stay
unchecked by accident."""

from __future__ import annotations

import dataclasses
import difflib
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOC_FILES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
TIMEOUT = 600  # [s] per command: a hung command fails instead of hanging the suite

FENCE = re.compile(r"^```\s*([\w+-]*)\s*$")
MARKER = re.compile(r"^\s*<!--\s*docs-test:\s*(.*?)\s*-->\s*$")
EXIT = re.compile(r'(?:^|\s)#\s*exit\s+(\d+)\b(?::?\s*"([^"]*)")?')
# A Python block runs statement by statement; an expression statement with a comment has its value's
# repr written to a side file, so that a comment showing the value (``# (0.005961..., 0.237431...)``)
# is compared with it. Numpy scalars are shown as the Python numbers they print as.
DRIVER = r"""
import ast, io, json, sys, tokenize
path, claims = sys.argv[1], sys.argv[2]
source = open(path, encoding="utf-8").read()
comments = {t.start[0]: t.string[1:].strip()
            for t in tokenize.generate_tokens(io.StringIO(source).readline) if t.type == tokenize.COMMENT}
def plain(v):
    if isinstance(v, tuple):
        return tuple(plain(x) for x in v)
    if getattr(v, "ndim", None) == 0 and hasattr(v, "item"):
        return v.item()
    return v
sys.argv = [path]
scope = {"__name__": "__main__", "__file__": path}
seen = []
for node in ast.parse(source, path).body:
    if isinstance(node, ast.Expr) and node.end_lineno in comments:
        value = eval(compile(ast.Expression(node.value), path, "eval"), scope)
        seen.append({"line": node.end_lineno, "comment": comments[node.end_lineno], "repr": repr(plain(value))})
    else:
        exec(compile(ast.Module([node], []), path, "exec"), scope)
with open(claims, "w", encoding="utf-8") as f:
    json.dump(seen, f)
"""


@dataclasses.dataclass
class Block:
    path: pathlib.Path
    line: int  # 1-based line of the opening fence
    lang: str  # "sh", "python", "" (plain), ...
    text: str
    before: str  # the paragraph just above the fence (marker excluded)
    marker: str | None = None
    output: Block | None = None  # the plain block showing this block's output

    @property
    def id(self) -> str:
        return f"{self.path.relative_to(ROOT).as_posix()}:{self.line}"


def parse(path: pathlib.Path) -> list[Block]:
    """The fenced blocks of a Markdown file, each with its marker and the paragraph above it; a code
    block followed, after one paragraph, by an unmarked plain block gets it as its output."""
    lines = path.read_text(encoding="utf-8").splitlines()
    blocks: list[Block] = []
    gaps: list[list[str]] = []  # the text between the previous block (or the top) and each block
    i, gap = 0, []
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            gap.append(lines[i])
            i += 1
            continue
        start, body = i, []
        i += 1
        while i < len(lines) and not lines[i].startswith("```"):
            body.append(lines[i])
            i += 1
        i += 1  # the closing fence
        marker = None
        text_above = [x for x in gap]
        while text_above and not text_above[-1].strip():
            text_above.pop()
        if text_above and MARKER.match(text_above[-1]):
            marker = MARKER.match(text_above.pop()).group(1)
            while text_above and not text_above[-1].strip():
                text_above.pop()
        paragraph: list[str] = []
        for x in reversed(text_above):
            if not x.strip():
                break
            paragraph.insert(0, x)
        blocks.append(Block(path, start + 1, m.group(1), "\n".join(body), "\n".join(paragraph), marker))
        gaps.append(text_above)
        gap = []
    for prev, block, between in zip(blocks, blocks[1:], gaps[1:]):
        paragraphs = "\n".join(between).strip().split("\n\n")
        if (prev.lang in ("sh", "python") and block.lang == "" and block.marker is None
                and len(paragraphs) == 1 and not paragraphs[0].lstrip().startswith(("#", "|"))):
            prev.output = block
    return blocks


def _marker(block: Block) -> tuple[str, str, str]:
    """(kind, command, reason) of a block's marker; a marker that does not parse fails its test."""
    if block.marker is None:
        return "", "", ""
    m = re.fullmatch(r"skip\s*\((.*\S.*)\)", block.marker)
    if m:
        return "skip", "", m.group(1).strip()
    m = re.fullmatch(r"output of `([^`]+)`(?:\s*\((.*)\))?", block.marker)
    if m and block.lang == "":
        return "output", m.group(1).strip(), (m.group(2) or "").strip()
    pytest.fail(f"{block.id}: docs-test marker {block.marker!r} is not 'skip (reason)' or, on a plain "
                "block, 'output of `COMMAND`'")


BLOCKS = [b for path in DOC_FILES for b in parse(path)]
RUNNABLE = [b for b in BLOCKS if b.lang in ("sh", "python")]
OUTPUTS = [b for b in BLOCKS if b.lang == "" and b.marker is not None and b.marker.startswith("output")]


# ------------------------------------------------------------------------------------------ running


def _environment(bin_dir: pathlib.Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    env.pop("FORCE_COLOR", None)
    return env


@pytest.fixture(scope="session")
def docs_base(tmp_path_factory) -> dict:
    """The folder every block starts from, a copy of which each block gets: examples/, spec/ and the
    benchmark's run folder written by ``flexarm run`` (what ``make run`` leaves behind), with a
    ``flexarm`` on the PATH that is this interpreter's package."""
    root = tmp_path_factory.mktemp("docs")
    bin_dir = root / "bin"
    bin_dir.mkdir()
    shim = bin_dir / "flexarm"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m flexarm "$@"\n', encoding="utf-8")
    shim.chmod(0o755)
    base = root / "base"
    base.mkdir()
    shutil.copytree(ROOT / "examples", base / "examples")
    shutil.copytree(ROOT / "spec", base / "spec")
    state = {"root": root, "base": base, "env": _environment(bin_dir), "ran": {}, "copies": 0}
    rc, out = _bash("flexarm run", base, state)
    assert rc == 0, f"flexarm run (the state the docs start from) exited {rc}:\n{out}"
    return state


def _bash(command: str, cwd: pathlib.Path, state: dict) -> tuple[int, str]:
    p = subprocess.run(["bash", "-c", command], cwd=cwd, env=state["env"], stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=TIMEOUT)
    state["ran"].setdefault(_key(command), (p.returncode, p.stdout))
    return p.returncode, p.stdout


def _key(command: str) -> str:
    """A command without its comments, whitespace normalised: what a marker names it by."""
    return _normalised(re.sub(r"(^|\s)#.*$", "", command, flags=re.M))


def _workspace(state: dict) -> pathlib.Path:
    state["copies"] += 1
    work = state["root"] / f"w{state['copies']}"
    shutil.copytree(state["base"], work, symlinks=True)
    return work


def commands(text: str) -> list[tuple[str, int, str]] | None:
    """A shell block's commands as (command, expected exit status, text its output must contain), or
    None when its lines are not commands on their own (the block then runs as one script)."""
    out: list[list] = []
    pending = ""
    for line in text.splitlines():
        if not line.strip():
            continue
        if pending:
            line, pending = pending + "\n" + line, ""
        if line.rstrip().endswith("\\"):
            pending = line
            continue
        stripped = line.strip()
        if stripped.startswith("#"):
            m = EXIT.search(stripped)
            if m and out:  # an indented comment below a command: its exit status
                out[-1][1], out[-1][2] = int(m.group(1)), m.group(2) or ""
            continue
        m = EXIT.search(line)
        out.append([line, int(m.group(1)) if m else 0, (m.group(2) or "") if m else ""])
    if pending:
        return None
    for cmd, _, _ in out:
        if subprocess.run(["bash", "-n", "-c", cmd], capture_output=True).returncode != 0:
            return None
    return [tuple(c) for c in out]


def shows_a_value(comment: str) -> bool:
    """Whether a comment after a Python expression shows its value (``(0.005961..., 0.237431...)``,
    ``'ok'``) rather than saying something about it (``numpy arrays, one entry per sample``)."""
    bare = re.sub(r"'[^']*'|\"[^\"]*\"", "", comment)
    words = set(re.findall(r"[A-Za-z_]{2,}", bare)) - {"inf", "nan", "True", "False", "None"}
    return bool(re.match(r"""[-+(\['"0-9]""", comment)) and not words


def _files(folder: pathlib.Path) -> dict[str, tuple[int, int]]:
    return {p.relative_to(folder).as_posix(): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in folder.rglob("*") if p.is_file() and not p.is_symlink()}


def _normalised(text: str) -> str:
    return " ".join(text.split())


def run_block(block: Block, state: dict) -> str:
    """Runs a block in a fresh workspace; returns everything it printed."""
    work = _workspace(state)
    if block.lang == "python":
        script = work / f"{block.path.stem}_{block.line}.py"
        script.write_text(block.text + "\n", encoding="utf-8")
        claims = work / "docs_test_values.json"
        p = subprocess.run([sys.executable, "-c", DRIVER, script.name, str(claims)], cwd=work, env=state["env"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=TIMEOUT)
        assert p.returncode == 0, f"{block.id}: the Python block exited {p.returncode}:\n{p.stdout}"
        for seen in json.loads(claims.read_text(encoding="utf-8")):
            if shows_a_value(seen["comment"]):
                assert _pattern(seen["comment"]).fullmatch(_normalised(seen["repr"])), (
                    f"{block.path.relative_to(ROOT).as_posix()}:{block.line + seen['line']}: the comment shows "
                    f"{seen['comment']}, the value is {seen['repr']}")
        return p.stdout
    lines = commands(block.text)
    if lines is None:
        rc, out = _bash("set -e\n" + block.text, work, state)
        assert rc == 0, f"{block.id}: the shell block exited {rc}:\n{out}"
        return out
    printed = []
    for cmd, expected, message in lines:
        before = _files(work)
        rc, out = _bash(cmd, work, state)
        if expected == 2:  # invalid input: the command writes nothing (spec/CLI.md)
            assert _files(work) == before, f"{block.id}: `{cmd.strip()}` exited 2 but wrote into the folder"
        printed.append(out)
        assert rc == expected, f"{block.id}: `{cmd.strip()}` exited {rc}, the docs say {expected}:\n{out}"
        assert "Traceback (most recent call last)" not in out, f"{block.id}: `{cmd.strip()}` printed a traceback:\n{out}"
        if message:
            assert _normalised(message) in _normalised(out), (
                f'{block.id}: `{cmd.strip()}` does not print "{message}" as its comment says; it printed:\n{out}')
    return "".join(printed)


# ---------------------------------------------------------------------------------------- comparing


def _pattern(shown: str) -> re.Pattern:
    """The shown output as a pattern: whitespace normalised, ``...`` any text; a number a space
    away from ``...`` is whole (``2.08 ...`` does not match ``2.085``), a number ``...`` continues
    has its digits shown (``0.005961...`` matches ``0.005961082929``)."""
    raw = _normalised(shown).split("...")
    parts = []
    for k, part in enumerate(raw):
        if k:
            parts.append(r".*?")
        piece = part.strip()
        if not piece:
            continue
        head = r"(?<![0-9.])" if piece[0].isdigit() and k and part[0] == " " else ""
        tail = r"(?![0-9])" if piece[-1].isdigit() and k < len(raw) - 1 and part[-1] == " " else ""
        parts.append(head + re.escape(piece) + tail)
    return re.compile("".join(parts), re.S)


def assert_shown(shown: Block, printed: str, what: str) -> None:
    if _pattern(shown.text).fullmatch(_normalised(printed)):
        return
    hint = ""
    out_lines = [_normalised(x) for x in printed.splitlines() if x.strip()]
    for line in shown.text.splitlines():
        if line.strip() in ("", "...") or _pattern("... " + line + " ...").fullmatch(" " + _normalised(printed) + " "):
            continue
        close = difflib.get_close_matches(_normalised(line.replace("...", "")), out_lines, n=1, cutoff=0.3)
        hint = f"first line not printed as shown:\n  shown:   {_normalised(line)}\n  printed: {close[0] if close else '(nothing like it)'}\n"
        break
    pytest.fail(f"{shown.id}: the output shown differs from what {what} prints\n{hint}"
                f"--- shown\n{shown.text}\n--- printed\n{printed}")


# -------------------------------------------------------------------------------------------- tests


@pytest.mark.parametrize("block", RUNNABLE, ids=[b.id for b in RUNNABLE])
def test_doc_block_runs_as_shown(block: Block, docs_base):
    kind, _, reason = _marker(block)
    if kind == "skip":
        pytest.skip(f"{block.id}: {reason}")
    printed = run_block(block, docs_base)
    if block.output is not None:
        assert_shown(block.output, printed, f"the block at {block.id}")


@pytest.mark.parametrize("block", OUTPUTS, ids=[b.id for b in OUTPUTS])
def test_doc_output_is_what_its_command_prints(block: Block, docs_base):
    _, command, _ = _marker(block)
    [(cmd, expected, message)] = commands(command) or [(command, 0, "")]
    cmd = _key(cmd)
    if cmd in docs_base["ran"]:
        rc, printed = docs_base["ran"][cmd]
    else:
        rc, printed = _bash(cmd, _workspace(docs_base), docs_base)
    assert rc == expected, f"{block.id}: `{cmd}` exited {rc}, the docs say {expected}:\n{printed}"
    if message:
        assert _normalised(message) in _normalised(printed)
    assert_shown(block, printed, f"`{cmd}`")


def _names_output(paragraph: str) -> bool:
    return bool(re.search(r"`(flexarm|make run)\b[^`]*`", paragraph) or re.search(r"\bprints:?\s*$", paragraph))


def test_every_shown_output_is_checked():
    unchecked = [b.id for b in BLOCKS
                 if b.lang == "" and b.marker is None and _names_output(b.before)
                 and not any(c.output is b for c in BLOCKS)]
    assert not unchecked, (f"plain blocks that look like a command's output but are not compared: {unchecked}; "
                           "give them a `<!-- docs-test: output of `COMMAND` -->` or `skip (reason)` marker")


def test_the_docs_have_blocks_and_markers_parse():
    assert len(RUNNABLE) >= 8 and any(b.output for b in RUNNABLE) and OUTPUTS
    skips = [b for b in BLOCKS if _marker(b)[0] == "skip"]
    assert len(skips) <= len(BLOCKS) // 4, f"{len(skips)} of {len(BLOCKS)} blocks skipped: keep skips few"
    for b in OUTPUTS:  # the command checked is the one the text shows, or the marker says why not
        _, command, note = _marker(b)
        assert note or _key(command) in _normalised(b.before), (
            f"{b.id}: the marker's `{_key(command)}` is not the command the paragraph above shows")


def test_the_comparison_holds_numbers_to_their_digits():
    shown = Block(ROOT, 1, "", "ratio 2.08 ...\n...\nmax |error| 0.039147 rad", "")
    assert _pattern(shown.text).fullmatch(_normalised("ratio 2.08 (needs 5)\nx\nmax |error|  0.039147 rad"))
    for wrong in ("ratio 2.085 (needs 5)\nmax |error| 0.039147 rad", "ratio 2.08\nmax |error| 0.0391470 rad",
                  "ratio 2.08\nmax |error| 0.039148 rad", "ratio 2.08\nmax |error| 0.039147 rad\nmore"):
        assert not _pattern(shown.text).fullmatch(_normalised(wrong)), wrong
    wrapped = Block(ROOT, 1, "", "K 40 -> 10 with the same\ngains: omega_e falls 30.2", "")
    assert _pattern(wrapped.text).fullmatch("K 40 -> 10 with the same gains: omega_e falls 30.2")


def test_a_shell_block_is_run_line_by_line_with_its_exit_comments():
    text = ('flexarm scenario list          # the lesson\'s experiments\n'
            'flexarm run --set plant.stiffness=-1   # exit 2: "plant.stiffness: must be > 0", nothing written\n'
            'flexarm run --set limits.max_deflection=0.05 \\\n  --no-plots\n'
            '    # exit 3: "deflection_limit"; the trace is kept\n')
    assert commands(text) == [
        ("flexarm scenario list          # the lesson's experiments", 0, ""),
        ('flexarm run --set plant.stiffness=-1   # exit 2: "plant.stiffness: must be > 0", nothing written', 2,
         "plant.stiffness: must be > 0"),
        ("flexarm run --set limits.max_deflection=0.05 \\\n  --no-plots", 3, "deflection_limit"),
    ]
    assert commands("for k in 10 40; do\n  flexarm run --set plant.stiffness=$k\ndone\n") is None


def test_a_python_comment_showing_a_value_is_compared_with_it():
    assert shows_a_value("(0.005961..., 0.237431...)") and shows_a_value("'ok'") and shows_a_value("-1e-3")
    assert not shows_a_value("numpy arrays, one entry per sample t_k = k·dt")
    assert not shows_a_value("the quantized link angle") and not shows_a_value("or r.plot() for a matplotlib Figure")
    assert _pattern("(0.005961..., 0.237431...)").fullmatch("(0.005961082929011193, 0.23743198685270833)")
    assert not _pattern("(0.005961..., 0.237431...)").fullmatch("(0.005962082929011193, 0.23743198685270833)")


def test_a_command_that_exits_2_must_write_nothing(docs_base):
    writes = Block(ROOT / "README.md", 1, "sh", "touch written; exit 2   # exit 2", "")
    with pytest.raises(AssertionError, match="exited 2 but wrote into the folder"):
        run_block(writes, docs_base)
    refuses = Block(ROOT / "README.md", 1, "sh", 'flexarm run --set plant.stiffness=0   # exit 2: "must be > 0"', "")
    run_block(refuses, docs_base)

"""The README's sweep example runs as written: its file is shipped (examples/stiffness_gain.toml) and
the command line reaches the report although the sweep exits 3."""

import pathlib
import re
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")

pytest.importorskip("pyarrow")


def _without_comments(text: str) -> list[str]:
    return [line.split("  #")[0].rstrip() for line in text.splitlines() if line.strip() and not line.startswith("#")]


def test_the_readme_shows_the_shipped_sweep_file():
    m = re.search(r"The sweep file `examples/stiffness_gain.toml`[^\n]*\n\n```toml\n(.*?)```", README, re.S)
    assert m, "the README shows the sweep file"
    shipped = (ROOT / "examples" / "stiffness_gain.toml").read_text(encoding="utf-8")
    assert _without_comments(m.group(1)) == _without_comments(shipped)


def test_the_readme_sweep_command_line_runs_to_the_report(tmp_path):
    [line] = [x for x in README.splitlines() if x.startswith("flexarm sweep ")]
    command = line.split("   #")[0].replace("flexarm ", f"{sys.executable} -m flexarm ")
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    p = subprocess.run(["bash", "-c", command], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "variants   1024 (deflection_limit 292, ok 732)" in p.stdout  # as the README prints it
    assert "292 of 1024 variants did not run to the end" in p.stderr
    assert (tmp_path / "out" / "sweep" / "report.html").is_file()
    assert "report     out/sweep/report.html" in p.stdout

"""docs/tutorial.ipynb: kept without outputs in git, and every cell runs (nbclient, a real kernel) and
shows what its text promises. The notebook's runs are short: the whole file takes a few seconds."""

from __future__ import annotations

import os
import pathlib

import pytest

NOTEBOOK = pathlib.Path(__file__).resolve().parents[2] / "docs" / "tutorial.ipynb"

if os.environ.get("CI"):  # CI installs requirements.txt: a missing client is a failure there
    import nbclient
    import nbformat
else:
    nbclient = pytest.importorskip("nbclient", reason="nbclient and ipykernel (requirements.txt) run the notebook")
    nbformat = pytest.importorskip("nbformat")


def _read():
    return nbformat.read(NOTEBOOK, as_version=4)


def test_the_notebook_is_stored_without_outputs():
    nb = _read()
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert len(code) >= 8
    for c in code:
        assert c.outputs == [] and c.execution_count is None, f"a cell keeps its outputs: {c.source[:60]!r}"


def _text(cell) -> str:
    out = []
    for o in cell.outputs:
        if o.output_type == "stream":
            out.append(o.text)
        elif "data" in o and "text/plain" in o.data:
            out.append(o.data["text/plain"])
    return "".join(out)


def test_the_notebook_runs_and_shows_each_part(tmp_path):
    nb = _read()
    nbclient.NotebookClient(nb, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()  # a failing cell raises
    code = [c for c in nb.cells if c.cell_type == "code"]
    text = "\n".join(_text(c) for c in code)
    for expected in ("RMS tracking error 0.005961 rad",  # the benchmark, as the README prints it
                     "elastic frequency 15.12 rad/s (benchmark 30.24)",  # the soft joint
                     "4 s at 1 kHz: adaptive",  # sampled control
                     "first mode 29.21 rad/s",  # the flexible link
                     "controller.k_s"):  # the sweep's table
        assert expected in text, f"{expected!r} not among the notebook's outputs"
    assert "2 joints, RMS error" in text or "built without Pinocchio" in text  # the arm
    images = [o for c in code for o in c.outputs if "data" in o and "image/png" in o.data]
    assert len(images) == 2  # the benchmark's and the link's overview
    assert not list(tmp_path.iterdir())  # the notebook writes nothing where it runs

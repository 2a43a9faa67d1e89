"""The package's modules are layered and import no cycle (python/.importlinter, checked by import-linter).

The contract lists every module in a layer; a module imports only from the layers below its own, at the
top of a file or inside a function, so a cycle among the package's modules breaks the contract.
"""

import pathlib
import shutil
import sys

import pytest

pytest.importorskip("importlinter")
from importlinter.cli import lint_imports  # noqa: E402

import flexarm  # noqa: E402

CONFIG = pathlib.Path(__file__).resolve().parents[1] / ".importlinter"
PACKAGE = pathlib.Path(flexarm.__file__).parent


def _lint(config: pathlib.Path) -> int:
    return lint_imports(config_filename=str(config), no_cache=True, no_logo=True)


def test_every_module_has_a_layer():
    text = CONFIG.read_text(encoding="utf-8")
    layers = text.split("layers =", 1)[1].split(";", 1)[0]
    named = {m.strip() for line in layers.splitlines() for m in line.split("|") if m.strip()}
    modules = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__"}
    assert modules - named == set(), "modules without a layer in python/.importlinter"
    assert named - modules == set(), "layers naming no module"


def test_the_layers_are_kept(capsys):
    assert _lint(CONFIG) == 0, capsys.readouterr().out


def test_a_cycle_breaks_the_contract(tmp_path, monkeypatch, capsys):
    # A copy of the package under another name, in which the numerics import the analyses' façade.
    copy = tmp_path / "flexarm_layers_probe"
    copy.mkdir()
    for p in PACKAGE.glob("*.py"):
        shutil.copy(p, copy / p.name)
    numerics = copy / "numerics.py"
    numerics.write_text(numerics.read_text(encoding="utf-8") + "\n\ndef _probe():\n    from .analysis import analyze\n",
                        encoding="utf-8")
    config = tmp_path / ".importlinter"
    config.write_text(CONFIG.read_text(encoding="utf-8").replace("flexarm", copy.name), encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert _lint(config) == 1
    out = capsys.readouterr().out
    assert f"- {copy.name}.numerics -> {copy.name}.analysis" in out  # the import named, with its line
    assert copy.name not in sys.modules  # read, never imported

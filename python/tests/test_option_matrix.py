"""docs/options.md's matrix (option x plant kind x continuous/sampled) is the measured one: every "yes"
cell runs and its check holds (the option did what it says), every "no" cell is refused with a
ScenarioError naming a key the cell set, the plant kind or the sample period. The cells and their
checks are spec/tools/option_matrix.py's, which also writes the table."""

from __future__ import annotations

import pathlib
import sys

import pytest

from flexarm import arm

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "spec" / "tools"))
import option_matrix as om  # noqa: E402

CELLS = [(o.name, k, m) for o in om.OPTIONS for k in om.KINDS for m in om.MODES]
needs_arm = pytest.mark.skipif(not arm.available, reason="flexarm built without Pinocchio")


def _option(name):
    return next(o for o in om.OPTIONS if o.name == name)


@needs_arm
def test_the_documented_matrix_is_the_measured_one():
    assert om.documented() == om.table(om.cells()), "docs/options.md is stale: python spec/tools/option_matrix.py --write"


@pytest.mark.parametrize("name,kind,mode", CELLS, ids=[f"{k}-{m}-{n}" for n, k, m in CELLS])
def test_each_cell_does_what_the_matrix_says(name, kind, mode):
    if kind == "n-joint arm" and not arm.available:
        pytest.skip("flexarm built without Pinocchio")
    o = _option(name)
    c = om.cell(kind, mode, o)
    if c.refused_key:
        allowed = set(o.overrides) | set(o.per_kind.get(kind, {})) | {"plant.kind", "controller.sample_period"}
        assert c.refused_key in allowed, c.refused_key
    else:
        o.check(c.result, c.base, c.scenario)

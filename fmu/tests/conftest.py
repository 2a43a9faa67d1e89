"""Shared helpers of the FMU tests: where the build is, the core's own runs, the spec files."""
import csv
import io
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("FLEXARM_FMU_BUILD", ROOT / "fmu" / "build"))
SPEC = ROOT / "spec"


def fmu_path(name):
    path = BUILD / name
    if not path.exists():
        pytest.fail(f"{path} is missing: build it with cmake -S fmu -B fmu/build && cmake --build fmu/build")
    return str(path)


def core_run(*overrides):
    """The core's trace (simulate()) of the default scenario with KEY=VALUE overrides: {column: array}."""
    proc = subprocess.run([str(BUILD / "flexarm_fmu_reference"), *overrides], capture_output=True, text=True)
    assert proc.returncode in (0, 3), proc.stderr
    rows = list(csv.reader(io.StringIO(proc.stdout)))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, j] for j, name in enumerate(header)}


def schema():
    return json.loads((SPEC / "schema" / "scenario.schema.json").read_text())


def invalid_cases():
    return json.loads((SPEC / "invalid" / "cases.json").read_text())["cases"]


def golden(name):
    return json.loads((SPEC / "golden" / f"{name}.json").read_text())


def modelica_unit(unit):
    """A unit of the description table in the Modelica syntax the FMUs declare: N·m·s²/rad³ -> N.m.s2/rad3."""
    head, _, inner = unit.partition(" per (")
    out = head.replace("\u00b7", ".").replace("\u00b2", "2").replace("\u00b3", "3")
    if inner:
        inner = modelica_unit(inner[:-1])
        out = f"{out}/({inner})" if "/" not in out else out.replace("/", "/(", 1) + f".{inner})"
    return out


def flexible_link_row(prop):
    """A row the description table marks as the flexible link's (not read by the one-joint FMUs)."""
    return prop.get("description", "").startswith("flexible_link:")

"""Regenerate spec/golden_core/<name>.json, the golden vectors of the n-joint profile, from the
independent plain-Python two-link reference (two_link_reference.py: hand-derived dynamics and
regressor, no Pinocchio, no flexarm code).

    python3 spec/tools/make_arm_golden.py          # rewrite
    python3 spec/tools/make_arm_golden.py --check  # exit 1 if the file on disk differs

The file holds the scenario as read from its TOML ("input", so a test in any language can rebuild
it without a TOML reader), the first HEAD steps sample by sample, about ROWS samples over the whole
horizon, and a summary: steps, the RMS and largest tracking error over every joint and sample, and
the final values of the columns.
"""

from __future__ import annotations

import json
import math
import pathlib
import sys

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

import two_link_reference as ref

SPEC = pathlib.Path(__file__).resolve().parents[1]
SCENARIOS = ["two_link_planar"]
HEAD = 200
ROWS = 100
TOLERANCE = {
    "summary_abs": 1e-9,
    "trace_abs": 1e-9,
    "note": "The reference and flexarm differ in the order of operations (hand-written dynamics against "
    "Pinocchio's recursive algorithms, about 1e-15 per step); the tolerance leaves six orders of "
    "magnitude for that and none for a different model or controller.",
}


def build(name: str) -> str:
    path = SPEC / "scenarios" / "core" / f"{name}.toml"
    sc = tomllib.loads(path.read_text(encoding="utf-8"))
    loop = ref.Loop(sc)
    rows = loop.run()
    n = len(rows) - 1
    sum_sq, max_abs = 0.0, 0.0
    for row in rows:
        q_d, _, _ = loop.reference(row[0])
        for j in range(2):
            e = row[1 + j] - q_d[j]
            sum_sq += e * e
            max_abs = max(max_abs, abs(e))
    stride = max(1, n // ROWS)
    ks = list(range(0, n + 1, stride))
    if ks[-1] != n:
        ks.append(n)
    doc = {
        "scenario": name,
        "generator": "spec/tools/make_arm_golden.py (spec/tools/two_link_reference.py)",
        "input": sc,
        "tolerance": TOLERANCE,
        "summary": {"status": "ok", "steps": n, "rms_error": math.sqrt(sum_sq / (2 * (n + 1))), "max_abs_error": max_abs,
                    **{c: rows[-1][i] for i, c in enumerate(ref.COLUMNS) if c != "t"}},
        "columns": ["k", *ref.COLUMNS],
        "head": [[k, *rows[k]] for k in range(HEAD + 1)],
        "samples": [[k, *rows[k]] for k in ks],
    }
    return json.dumps(doc, indent=1) + "\n"


def main(argv: list[str]) -> int:
    check = "--check" in argv
    out_dir = SPEC / "golden_core"  # spec/golden holds the one-joint profile only
    stale = []
    for name in SCENARIOS:
        text = build(name)
        target = out_dir / f"{name}.json"
        if check:
            if not target.exists() or target.read_text(encoding="utf-8") != text:
                stale.append(str(target))
        else:
            out_dir.mkdir(parents=True, exist_ok=True)
            target.write_text(text, encoding="utf-8")
    for s in stale:
        print(f"stale: {s}", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

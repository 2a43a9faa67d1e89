"""Writes wolfram/CoreKeys.wl, the keys of the scenario schema that only the C++ core and the
Python package run ("x-profile": "core" on the key or on its whole section), with their defaults,
as a Wolfram Language list the package loads.

The package used to read them from spec/schema/scenario.schema.json at every start; under Mathics3
that took about 4 s of CPU (the JSON import and the walk over it), a third of a command-line run
that is refused. spec/tests/test_wolfram_core_keys.py checks that the file is what this script
writes from the schema of the same tree.

    python wolfram/make_core_keys.py           writes wolfram/CoreKeys.wl
    python wolfram/make_core_keys.py --check   exits 1 if the file is not up to date
"""

from __future__ import annotations

import json
import math
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
SCHEMA = HERE.parent / "spec" / "schema" / "scenario.schema.json"
TARGET = HERE / "CoreKeys.wl"
sys.path.insert(0, str(HERE.parent / "spec" / "tools"))
from reference_impl import core_keys  # noqa: E402  (the schema's split into the profile and core keys)


def wl(value: object) -> str:
    """The Wolfram Language form of a JSON value, as Import[..., "JSON"] gives it (a JSON number
    with a fraction or an exponent is a machine real, an object a list of rules)."""
    if value is None:
        return "Null"
    if value is True:
        return "True"
    if value is False:
        return "False"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"not a JSON number: {value!r}")
        mantissa, _, exponent = repr(value).partition("e")
        if "." not in mantissa:
            mantissa += "."
        return mantissa + (f"*^{int(exponent)}" if exponent else "")
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "{" + ", ".join(wl(v) for v in value) + "}"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{wl(k)} -> {wl(v)}" for k, v in value.items()) + "}"
    raise ValueError(f"not a JSON value: {value!r}")


def text(schema: dict) -> str:
    rows = ",\n".join(f"  {{{wl(s)}, {wl(k)}, {wl(d)}}}" for s, k, d in core_keys(schema))
    return ("(* CoreKeys.wl -- written by make_core_keys.py from spec/schema/scenario.schema.json; do\n"
            "   not edit.  The keys only the C++ core and the Python package run, {section, key,\n"
            "   default}, section \"\" for a top-level key (FlexArm.wl loads this list). *)\n"
            "{\n" + rows + "\n}\n")


def main(argv: list[str]) -> int:
    want = text(json.loads(SCHEMA.read_text(encoding="utf-8")))
    if argv == ["--check"]:
        if not TARGET.exists() or TARGET.read_text(encoding="utf-8") != want:
            print(f"{TARGET.name} is not what {pathlib.Path(__file__).name} writes from the schema: "
                  f"run python wolfram/{pathlib.Path(__file__).name}", file=sys.stderr)
            return 1
        return 0
    if argv:
        print(__doc__, file=sys.stderr)
        return 2
    TARGET.write_text(want, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

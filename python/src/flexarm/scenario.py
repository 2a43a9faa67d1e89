"""Scenarios: loading (TOML or JSON), overrides, validation, and the typed, immutable result.

Every key, its kind, unit, default, rule and description come from the C++ core's description
table (``_core.describe()``, written once in ``cpp/include/flexarm/core/describe.hpp``): this module
checks keys and types against it and builds its dataclasses from it, and the core checks the
rules (``_core.check_fields`` for one section, ``_core.check`` for a whole scenario), so each rule is
written once. ``spec/schema/scenario.schema.json`` is generated from the same table
(:mod:`flexarm.describe`).
"""

from __future__ import annotations

import ast
import copy
import json
import math
import os
import pathlib
import re
import stat
from dataclasses import dataclass, field, fields, make_dataclass
from importlib import resources
from typing import Any, Mapping, Sequence

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from . import _core
from .errors import ScenarioError
from .paths import check_name
from .urdf import beside

__all__ = [
    "Scenario", "ScenarioError", "Plant", "Controller", "Gains", "Adaptation", "Initial", "Reference", "Actuator",
    "Disturbance", "Sensing", "Sim", "Limits", "load_scenario", "builtin_scenarios", "parse_override", "TABLE",
    "SECTIONS",
]

_DATA = resources.files("flexarm") / "data"

#: The description table of the C++ core (cpp/include/flexarm/core/describe.hpp): one dict per key.
TABLE: tuple[dict, ...] = tuple(_core.describe())
#: (name, description, core) of each section, in schema order.
SECTIONS: tuple[tuple[str, str, bool], ...] = tuple(tuple(s) for s in _core.sections())


def _field_name(section: str, key: str) -> str:
    return "lambda_" if (section, key) == ("controller", "lambda") else key


def _key_name(field_name: str) -> str:
    return "lambda" if field_name == "lambda_" else field_name


def _python_default(row: dict) -> Any:
    v = row["default"]
    return tuple(v) if isinstance(v, list) else v


_CLASS_NAMES = {"plant": "Plant", "controller": "Controller", "adaptation": "Adaptation", "initial": "Initial",
                "reference": "Reference", "actuator": "Actuator", "disturbance": "Disturbance", "sensing": "Sensing",
                "sim": "Sim", "limits": "Limits", "arm": "Arm",
                "link": "LinkControl"}


def _section_doc(section: str, doc: str) -> str:
    rows = [r for r in TABLE if r["section"] == section]
    lines = [doc or f"The [{section}] section of a scenario."]
    lines.append("")
    for r in rows:
        unit = f" [{r['unit']}]" if r["unit"] else ""
        lines.append(f"{_field_name(section, r['key'])}{unit}: {r['doc']}")
    return "\n".join(lines)


def _make_section_class(section: str, doc: str):
    rows = [r for r in TABLE if r["section"] == section]

    def __post_init__(self):
        # Coerce to the stored types, check each value's type, then the core's per-key rules.
        for r in rows:
            name = _field_name(section, r["key"])
            value = _check_value(f"{section}.{r['key']}", r, getattr(self, name))
            object.__setattr__(self, name, tuple(value) if isinstance(value, list) else value)
        if section == "reference" and not self.phases:
            object.__setattr__(self, "phases", (0.0,) * len(self.amplitudes))
        d = _defaults()
        d[section] = {r["key"]: (list(v) if isinstance(v, tuple) else v)
                      for r in rows for v in [getattr(self, _field_name(section, r["key"]))]}
        broken = _core.check_fields(d)
        if broken is not None:
            raise ScenarioError(*broken)

    cls = make_dataclass(_CLASS_NAMES[section],
                         [(_field_name(section, r["key"]), Any, field(default=_python_default(r))) for r in rows],
                         namespace={"__post_init__": __post_init__, "__doc__": _section_doc(section, doc)},
                         frozen=True)
    cls.__module__ = __name__
    return cls


def _defaults() -> dict:
    """The fully resolved default scenario (a nested dict), from the description table."""
    out: dict[str, Any] = {}
    for r in TABLE:
        if r["section"]:
            out.setdefault(r["section"], {})[r["key"]] = copy.deepcopy(r["default"])
        else:
            out[r["key"]] = r["default"]
    return out


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


_MAX_EXACT_INT = 2 ** 53


def _number(key: str, value: Any) -> float:
    if not _is_number(value):
        raise ScenarioError(key, f"must be a number (got {value!r})")
    if isinstance(value, float) and not math.isfinite(value):  # 1e400 in a file, or inf
        raise ScenarioError(key, f"must be a finite number (got {value!r})")
    if isinstance(value, int) and abs(value) > _MAX_EXACT_INT:
        raise ScenarioError(key, f"must be an integer of magnitude at most 2^53 (got {_abbreviate(str(value))})")
    try:
        return float(value)
    except OverflowError:  # pragma: no cover - guarded above
        raise ScenarioError(key, f"must be a finite number (got {value})") from None


def _check_value(key: str, row: Mapping[str, Any], value: Any) -> Any:
    """Type check of one value against its table row; returns it in the stored form."""
    kind = row["kind"]
    if kind in ("text", "choice"):
        if not isinstance(value, str):
            raise ScenarioError(key, f"must be a string (got {value!r})")
        return value
    if kind == "number":
        return _number(key, value)
    if kind == "integer":
        x = _number(key, value)
        if not float(x).is_integer():
            raise ScenarioError(key, f"must be a whole number (got {value!r})")
        return int(x)
    if kind == "number_or_plant":
        if isinstance(value, str):
            if value != "plant":
                raise ScenarioError(key, f'must be a number or "plant" (got {value!r})')
            return value
        return _number(key, value)
    # bounds, state, list
    if not isinstance(value, (list, tuple)) or not all(_is_number(v) for v in value):
        raise ScenarioError(key, f"must be a list of numbers (got {value!r})")
    want = {"bounds": 2, "state": 4}.get(kind)
    if want is not None and len(value) != want:
        raise ScenarioError(key, f"must have {want} entries (got {len(value)})")
    return [_number(key, v) for v in value]


_ROWS = {(r["section"], r["key"]): r for r in TABLE}
_SECTION_NAMES = [s[0] for s in SECTIONS]


def closest(word: str, choices: Sequence[str]) -> str | None:
    """The one of ``choices`` closest to a misspelt ``word`` (difflib), or None when none is close."""
    import difflib

    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6) if isinstance(word, str) else []
    return close[0] if close else None


def did_you_mean(word: str, choices: Sequence[str]) -> str:
    """`` (did you mean X?)`` for the closest of ``choices`` to a misspelt ``word``, else ``""``."""
    close = closest(word, choices)
    return f" (did you mean {close}?)" if close else ""


def _unknown_key(key: str) -> str:
    """The rule of an unknown key, with the closest known key when there is one."""
    section, dot, sub = key.partition(".") if isinstance(key, str) else ("", "", "")
    if dot and section in _SECTION_NAMES:  # a known section: the closest of its keys
        close = closest(sub, [k for sec, k in _ROWS if sec == section])
        return "unknown key" + (f" (did you mean {section}.{close}?)" if close else "")
    names = [f"{sec}.{k}" if sec else k for sec, k in _ROWS] + ([] if dot else _SECTION_NAMES)
    return "unknown key" + did_you_mean(key, names)


def _resolve(raw: Mapping[str, Any]) -> dict:
    """Check keys and types of a partial scenario against the table and fill in defaults."""
    if not isinstance(raw, Mapping):
        raise ScenarioError("scenario", "must be a table of keys")
    out = _defaults()
    for key, value in raw.items():
        if ("", key) in _ROWS:
            out[key] = _check_value(key, _ROWS[("", key)], value)
            continue
        if key not in _SECTION_NAMES:
            raise ScenarioError(key, _unknown_key(key))
        if not isinstance(value, Mapping):
            raise ScenarioError(key, "must be a table of keys")
        for sub, v in value.items():
            dotted = f"{key}.{sub}"
            if (key, sub) not in _ROWS:
                raise ScenarioError(dotted, _unknown_key(dotted))
            out[key][sub] = _check_value(dotted, _ROWS[(key, sub)], v)
    return out


_SECTION_CLASSES = {name: _make_section_class(name, doc) for name, doc, _core_only in SECTIONS}
Plant = _SECTION_CLASSES["plant"]
Controller = _SECTION_CLASSES["controller"]
Gains = Controller  #: the name of the controller section's class before core v2
Adaptation = _SECTION_CLASSES["adaptation"]
Initial = _SECTION_CLASSES["initial"]
Reference = _SECTION_CLASSES["reference"]
Actuator = _SECTION_CLASSES["actuator"]
Disturbance = _SECTION_CLASSES["disturbance"]
Sensing = _SECTION_CLASSES["sensing"]
Sim = _SECTION_CLASSES["sim"]
Limits = _SECTION_CLASSES["limits"]
Arm = _SECTION_CLASSES["arm"]
LinkControl = _SECTION_CLASSES["link"]
Sim.steps = property(lambda self: round(self.t_final / self.dt), doc="N = round(t_final / dt).")


def _section_to_dict(section: str, obj: Any) -> dict:
    return {_key_name(f.name): (list(v) if isinstance(v, tuple) else v)
            for f in fields(obj) for v in [getattr(obj, f.name)]}


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. Build one with :func:`load_scenario`; it is immutable."""

    name: str = "benchmark"
    description: str = ""
    plant: Any = field(default_factory=Plant)
    controller: Any = field(default_factory=Controller)
    adaptation: Any = field(default_factory=Adaptation)
    initial: Any = field(default_factory=Initial)
    reference: Any = field(default_factory=Reference)
    actuator: Any = field(default_factory=Actuator)
    disturbance: Any = field(default_factory=Disturbance)
    sensing: Any = field(default_factory=Sensing)
    sim: Any = field(default_factory=Sim)
    limits: Any = field(default_factory=Limits)
    arm: Any = field(default_factory=Arm)
    link: Any = field(default_factory=LinkControl)

    def __post_init__(self):
        broken = _core.check(self.to_dict())
        if broken is not None:
            raise ScenarioError(*broken)
        check_name("name", self.name)  # the core checks the letters; this adds the length (spec/CLI.md)

    def to_dict(self, profile_only: bool = False) -> dict:
        """The fully resolved nested dict (every key). With ``profile_only``, core-profile keys
        appear only where they differ from their defaults (the form of spec/scenarios/json)."""
        out: dict[str, Any] = {"name": self.name, "description": self.description}
        for section in _SECTION_NAMES:
            out[section] = _section_to_dict(section, getattr(self, section))
        if profile_only:
            for r in TABLE:
                if r["core"] and out[r["section"]][r["key"]] == r["default"]:
                    del out[r["section"]][r["key"]]
            for section in _SECTION_NAMES:
                if not out[section]:
                    del out[section]
        return out

    @classmethod
    def _from_resolved(cls, d: Mapping[str, Any]) -> "Scenario":
        kwargs: dict[str, Any] = {"name": d["name"], "description": d["description"]}
        for section, klass in _SECTION_CLASSES.items():
            kwargs[section] = klass(**{_field_name(section, k): v for k, v in d[section].items()})
        return cls(**kwargs)

    def with_overrides(self, overrides: Mapping[str, Any]) -> "Scenario":
        """A new, validated scenario with dotted keys replaced, e.g. ``{"plant.stiffness": 10}``."""
        return load_scenario(self.to_dict(), overrides)

    @property
    def elastic_frequency(self) -> float:
        """omega_e = sqrt(K (1/J_m + 1/J_l)) [rad/s] (lesson §9, problem 1); for a flexible link, the
        lowest non-zero frequency of its simulated modal model on the hub (docs/flexible_link.md)."""
        p = self.plant
        if p.kind == "flexible_link":
            return float(_core.link_model(self.to_dict(), 1, [])["omega_model_hub"][0])
        return math.sqrt(p.stiffness * (1.0 / p.motor_inertia + 1.0 / p.link_inertia))

    @property
    def sampled(self) -> bool:
        """Whether the controller runs sampled (controller.sample_period > 0)."""
        return self.controller.sample_period > 0


# ---------------------------------------------------------------------------------------------
# Reading scenario files and --set values (spec/CLI.md "Reading input" and "--set KEY=VALUE").

#: A scenario file larger than this is refused, without reading more of it.
MAX_FILE_BYTES = 1 << 20
#: A document nested deeper than this (tables and arrays) is refused before it is parsed.
MAX_DEPTH = 64
_LONG_LITERAL = 4000  # an integer literal this long cannot be converted quickly (nor at all above 4300 digits)


def _abbreviate(text: str) -> str:
    return text if len(text) <= 40 else f"{text[:20]}... ({len(text)} characters)"


class _Literal(float):
    """A number literal that does not fit a finite double (``1e400``), shown as written."""

    def __new__(cls, value: float, text: str):
        obj = super().__new__(cls, value)
        obj.text = _abbreviate(text)
        return obj

    def __repr__(self) -> str:
        return self.text

    __str__ = __repr__

    def __reduce__(self):
        return (_Literal, (float(self), self.text))


class _LongInt(int):
    """An integer literal too long to convert (a JSON integer of thousands of digits), shown
    abbreviated; its value only stands for "far above 2^53"."""

    def __new__(cls, text: str):
        obj = super().__new__(cls, -(2 ** 64) if text.startswith("-") else 2 ** 64)
        obj.text = _abbreviate(text)
        return obj

    def __repr__(self) -> str:
        return self.text

    __str__ = __repr__

    def __format__(self, spec: str) -> str:
        return self.text

    def __reduce__(self):
        return (_LongInt, (self.text,))


def _parse_float(text: str) -> float:
    value = float(text)
    return value if math.isfinite(value) else _Literal(value, text)


def _parse_json_int(text: str) -> int:
    return _LongInt(text) if len(text) > _LONG_LITERAL else int(text)


def _reject_constant(text: str):
    raise ValueError(f"{text} is not a JSON value (JSON has no NaN or Infinity)")


class _JsonObject(dict):
    """A JSON object; ``duplicate`` is the first key given twice in it, if any."""

    duplicate: str | None = None


def _json_object(pairs: list[tuple[str, Any]]) -> _JsonObject:
    obj = _JsonObject(pairs)
    if len(obj) != len(pairs):
        seen: set[str] = set()
        for k, _ in pairs:
            if k in seen:
                obj.duplicate = k
                break
            seen.add(k)
    return obj


class _TooDeep(Exception):
    pass


_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]', re.S)


def _json_depth_check(text: str) -> None:
    """Refuse JSON nested deeper than MAX_DEPTH, before the parser sees it."""
    depth = 0
    for m in _JSON_TOKEN.finditer(text):
        c = m.group()
        if c in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                raise _TooDeep
        elif c in "]}":
            depth -= 1


_TOML_TOKEN = re.compile(r'''
      (?P<mls>"""(?:[^\\]|\\.)*?"{3,5} | \'\'\'.*?\'{3,5})
    | (?P<str>"(?:[^"\\\n]|\\.)*" | '[^'\n]*')
    | (?P<comment>\#[^\n]*)
    | (?P<nl>\n)
    | (?P<punct>[\[\]{}=,.])
    | (?P<bare>[^\s\[\]{}=,.\#"']+)
''', re.S | re.X)
_TOML_INT = re.compile(r"[+-]?(?:0[xob])?[0-9A-Fa-f_]+\Z")


class _TomlScan:
    """One pass over TOML text, before it is parsed: refuses nesting deeper than MAX_DEPTH (tables
    from headers and dotted keys, arrays, inline tables: the parser slows down quadratically on
    long dotted keys), finds the key of an integer literal too long to convert, and records the
    dotted keys defined on each line, to name the key of a duplicate-key error. Malformed text is
    scanned as well as it goes; the parser reports it."""

    def __init__(self, text: str):
        self.line_keys: dict[int, list[tuple[int, str]]] = {}  # line -> (column, dotted key)
        self.long_int_key: str | None = None
        header: list[str] = []
        stack: list[tuple[str, int, list[str], int]] = []  # (bracket, depth to restore, prefix, inner depth)
        mode, key, hparts = "key", [], []
        prefix: list[str] = []
        vdepth = 1
        line, line_start = 1, 0
        for m in _TOML_TOKEN.finditer(text):
            kind, tok = m.lastgroup, m.group()
            if kind == "comment":
                continue
            if kind == "nl":
                line, line_start = line + 1, m.end()
                if not stack:
                    mode, key = "key", []
                continue
            if mode == "header":
                if tok == "]":
                    header, mode = hparts, "after"
                elif kind in ("str", "bare"):
                    hparts.append(_toml_key_part(tok))
                    if len(hparts) + 1 > MAX_DEPTH:
                        raise _TooDeep
                if kind == "mls":
                    line += tok.count("\n")
                continue
            if mode == "after":  # the rest of a header line
                continue
            if mode == "key":
                if tok == "[" and not stack and not key:
                    mode, hparts = "header", []
                elif kind in ("str", "bare"):
                    key.append(_toml_key_part(tok))
                    if len(key) > MAX_DEPTH:
                        raise _TooDeep
                elif tok == "=":
                    base = stack[-1][3] if stack else 1 + len(header)
                    vdepth = base + max(len(key), 1) - 1
                    if vdepth > MAX_DEPTH:
                        raise _TooDeep
                    prefix = (stack[-1][2] if stack else header) + key
                    self.line_keys.setdefault(line, []).append((m.start() - line_start + 1, ".".join(prefix)))
                    mode, key = "value", []
                elif tok == "}" and stack:
                    _, vdepth, prefix, _ = stack.pop()
                    mode = "value"
                continue
            # a value
            if tok in ("[", "{"):
                stack.append((tok, vdepth, prefix, vdepth + 1))
                vdepth += 1
                if vdepth > MAX_DEPTH:
                    raise _TooDeep
                if tok == "{":
                    mode, key = "key", []
            elif tok in ("]", "}"):
                if stack:
                    _, vdepth, prefix, _ = stack.pop()
            elif tok == ",":
                if stack and stack[-1][0] == "{":
                    mode, key = "key", []
            elif kind == "mls":
                line += tok.count("\n")
            elif kind == "bare" and len(tok) > _LONG_LITERAL and self.long_int_key is None and _TOML_INT.match(tok):
                self.long_int_key = ".".join(prefix) or None

    def key_at(self, line: int, column: int | None = None, name: str | None = None) -> str | None:
        """The dotted key defined at ``line`` (before ``column``, or ending in ``name``)."""
        for ln in range(line, 0, -1):
            keys = self.line_keys.get(ln)
            if not keys:
                continue
            if name is not None:
                for _, k in keys:
                    if k == name or k.endswith("." + name):
                        return k
            if column is not None and ln == line:
                before = [k for c, k in keys if c < column]
                if before:
                    return before[-1]
            return keys[-1][1]
        return None


def _toml_key_part(tok: str) -> str:
    if tok.startswith("'"):
        return tok[1:-1]
    if tok.startswith('"'):
        try:
            return tomllib.loads(f"k = {tok}")["k"]
        except (tomllib.TOMLDecodeError, ValueError):
            return tok[1:-1]
    return tok


_TOML_WHERE = re.compile(r"\(at line (\d+), column (\d+)\)")
_TOML_TWICE = re.compile(r"Cannot declare (\(.*\)) twice")
_TOML_INLINE_DUP = re.compile(r"Duplicate inline table key '(.*)'")


def _toml_duplicate_key(exc: Exception, scan: _TomlScan) -> str | None:
    """The dotted key of a TOML error that says a key is defined twice, or None."""
    msg = str(exc)
    m = _TOML_TWICE.search(msg)
    if m:
        try:
            parts = ast.literal_eval(m.group(1))
            return ".".join(parts) if isinstance(parts, tuple) and all(isinstance(p, str) for p in parts) else None
        except (ValueError, SyntaxError):
            return None
    if not any(s in msg for s in ("Cannot overwrite a value", "Duplicate inline table key",
                                  "Cannot mutate immutable namespace")):
        return None
    where = _TOML_WHERE.search(msg)
    if not where:
        return None
    inline = _TOML_INLINE_DUP.search(msg)
    return scan.key_at(int(where.group(1)), int(where.group(2)), inline.group(1) if inline else None)


def _check_tree(value: Any, key: str, what: str) -> None:
    """After parsing: a key given twice in a JSON object (``KEY: duplicate key``), text that is not
    valid Unicode (a lone surrogate escape), nesting deeper than MAX_DEPTH. ``key`` is the dotted
    key of ``value`` ("" at the top), ``what`` names the document for errors of the whole document."""
    stack = [(value, key, 1)]
    while stack:
        v, k, depth = stack.pop()
        if isinstance(v, (dict, list)) and depth > MAX_DEPTH:
            raise ScenarioError("scenario", f"{what} is nested deeper than {MAX_DEPTH} levels")
        if isinstance(v, dict):
            if getattr(v, "duplicate", None) is not None:
                raise ScenarioError(f"{k}.{v.duplicate}" if k else v.duplicate, "duplicate key")
            items = list(v.items())
            for sub, x in reversed(items):
                _check_text(sub, k or "scenario", what)
                stack.append((x, f"{k}.{sub}" if k else sub, depth + 1))
        elif isinstance(v, list):
            stack.extend((x, k, depth + 1) for x in reversed(v))
        elif isinstance(v, str):
            _check_text(v, k or "scenario", what)


def _check_text(text: str, key: str, what: str) -> None:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        raise ScenarioError(key, f"must be valid Unicode text (a lone surrogate in {what})") from None


def _parse_json(text: str, shown: str) -> Any:
    try:
        _json_depth_check(text)
        return json.loads(text, object_pairs_hook=_json_object, parse_float=_parse_float,
                          parse_int=_parse_json_int, parse_constant=_reject_constant)
    except _TooDeep:
        raise ScenarioError("scenario", f"{shown} is nested deeper than {MAX_DEPTH} levels") from None
    except RecursionError:
        raise ScenarioError("scenario", f"{shown} is nested too deeply to read") from None
    except ValueError as exc:  # JSONDecodeError, a NaN token
        raise ScenarioError("scenario", f"{shown} is not valid JSON: {exc}") from None


def _parse_toml(text: str, shown: str) -> Any:
    try:
        scan = _TomlScan(text)
    except _TooDeep:
        raise ScenarioError("scenario", f"{shown} is nested deeper than {MAX_DEPTH} levels") from None
    try:
        return tomllib.loads(text, parse_float=_parse_float)
    except tomllib.TOMLDecodeError as exc:
        dup = _toml_duplicate_key(exc, scan)
        if dup and dup.isprintable():  # a key of control characters is named through the file
            raise ScenarioError(dup, f"duplicate key (in {shown}: {exc})") from None
        if dup:
            raise ScenarioError("scenario", f"{shown} has a duplicate key: {exc}") from None
        raise ScenarioError("scenario", f"{shown} is not valid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError("scenario", f"{shown} is nested too deeply to read") from None
    except ValueError:  # an integer literal too long to convert
        if scan.long_int_key:
            raise ScenarioError(scan.long_int_key, "must be an integer of magnitude at most 2^53 "
                                                   "(got an integer literal thousands of digits long)") from None
        raise ScenarioError("scenario", f"{shown} holds an integer literal too long to read "
                                        "(integers must have magnitude at most 2^53)") from None


_KINDS = {".toml": "TOML", ".json": "JSON"}


def _resolve_source(source: str | pathlib.Path) -> tuple[pathlib.Path, str]:
    """The file to read for SCENARIO and the name to show: a file of that name wins over a
    built-in scenario; a folder of that name does not."""
    shown = str(source)
    path = pathlib.Path(source)
    builtin = builtin_scenarios()
    try:
        st = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        if shown in builtin:
            return builtin[shown], shown
        raise ScenarioError("scenario", f"no file {shown!r} and no built-in scenario of that name"
                                        f"{did_you_mean(shown, sorted(builtin))} "
                                        f"(built-in: {', '.join(sorted(builtin))})") from None
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the name
        raise ScenarioError("scenario", f"cannot read {shown!r}: {getattr(exc, 'strerror', None) or exc}") from None
    if stat.S_ISDIR(st.st_mode) and shown in builtin:
        return builtin[shown], shown
    return path, shown


def _special_kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _open_regular(path: pathlib.Path, shown: str) -> int:
    """Open SCENARIO for reading; a folder, FIFO or device is refused (opened without blocking, never read)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    except OSError as exc:
        raise ScenarioError("scenario", f"cannot read {shown!r}: {exc.strerror}") from None
    try:
        mode = os.fstat(fd).st_mode
    except OSError as exc:
        os.close(fd)
        raise ScenarioError("scenario", f"cannot read {shown!r}: {exc.strerror}") from None
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise ScenarioError("scenario", f"{shown!r} must be a regular file (it is {_special_kind(mode)})")
    return fd


def _read_limited(fd: int, shown: str) -> bytes:
    """At most MAX_FILE_BYTES; a larger file is refused after reading one byte more, at most."""
    too_big = ScenarioError("scenario", f"{shown!r} is larger than 1 MiB (1,048,576 bytes), the largest "
                                        f"scenario file read")
    try:
        if os.fstat(fd).st_size > MAX_FILE_BYTES:
            raise too_big
        chunks, total = [], 0
        while total <= MAX_FILE_BYTES:
            b = os.read(fd, min(1 << 16, MAX_FILE_BYTES + 1 - total))
            if not b:
                break
            chunks.append(b)
            total += len(b)
    except OSError as exc:
        raise ScenarioError("scenario", f"cannot read {shown!r}: {exc.strerror}") from None
    if total > MAX_FILE_BYTES:
        raise too_big
    return b"".join(chunks)


def parse_document(text: str, kind: str, shown: str = "the scenario") -> Any:
    """Parse scenario text (``kind`` "TOML" or "JSON") by the rules of spec/CLI.md; raises
    :class:`ScenarioError` naming the key, or key "scenario" with ``shown`` in the message."""
    data = _parse_json(text, shown) if kind == "JSON" else _parse_toml(text, shown)
    _check_tree(data, "", shown)
    return data


def _read(source: str | pathlib.Path) -> Any:
    path, shown = _resolve_source(source)
    fd = _open_regular(path, shown)
    try:
        kind = _KINDS.get(path.suffix.lower())
        if kind is None:
            raise ScenarioError("scenario", f"{shown!r} must end in .toml or .json (in any letter case; the "
                                            f"extension decides the format)")
        data = _read_limited(fd, shown)
    finally:
        os.close(fd)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError("scenario", f"{shown!r} is not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                                        f"{exc.start})") from None
    return parse_document(text, kind, repr(shown))


#: What --set ignores around KEY and VALUE (spec/CLI.md): spaces, tabs and line breaks, nothing else.
_SET_BLANKS = " \t\r\n"


def parse_override(text: str) -> tuple[str, Any]:
    """``"plant.stiffness=10"`` -> ``("plant.stiffness", 10)``. Spaces, tabs and line breaks around
    the key, the ``=`` and the value are ignored; the value is read as a TOML value, or else taken as
    the bare string."""
    key, sep, value = text.partition("=")
    key, value = key.strip(_SET_BLANKS), value.strip(_SET_BLANKS)
    if not sep or not key:
        raise ScenarioError("--set", f"needs KEY=VALUE (got {text!r})")
    _check_text(key, "--set", "--set")
    try:
        _TomlScan(f"v = {value}")
        parsed = tomllib.loads(f"v = {value}", parse_float=_parse_float)
        result = parsed["v"] if list(parsed) == ["v"] else value
    except _TooDeep:
        raise ScenarioError(key, f"the value is nested deeper than {MAX_DEPTH} levels") from None
    except tomllib.TOMLDecodeError:
        result = value
    except ValueError:  # an integer too long to convert
        raise ScenarioError(key, "must be an integer of magnitude at most 2^53 (got an integer literal "
                                 "thousands of digits long)") from None
    except RecursionError:
        raise ScenarioError(key, "the value is nested too deeply to read") from None
    _check_tree(result, key, "--set")
    return key, result


def _first_key(section: str) -> str:
    rows = [r for r in TABLE if r["section"] == section]
    return next((r["key"] for r in rows if not r["core"] and r["kind"] == "number"), rows[0]["key"])


def _apply_overrides(raw: Any, overrides: Mapping[str, Any] | Sequence[tuple[str, Any]]) -> Any:
    """Set dotted keys: ``SECTION.KEY`` or a top-level key. A whole section cannot be set, so a
    section is never reset; the last of a key wins."""
    items = list(overrides.items() if isinstance(overrides, Mapping) else overrides)
    if not items:
        return raw
    if not isinstance(raw, Mapping):
        raise ScenarioError("scenario", "must be a table of keys")
    raw = copy.deepcopy(dict(raw))
    for key, value in items:
        parts = key.split(".") if isinstance(key, str) else []
        if len(parts) == 1 and key in _SECTION_NAMES:
            raise ScenarioError(key, f"set one key, such as {key}.{_first_key(key)} (a whole section cannot be set)")
        if len(parts) == 1 and ("", key) in _ROWS:
            raw[key] = value
        elif len(parts) == 2 and all(parts):
            if parts[0] not in _SECTION_NAMES:
                raise ScenarioError(key, _unknown_key(key))
            section = raw.get(parts[0], {})
            if not isinstance(section, Mapping):
                raise ScenarioError(parts[0], "must be a table of keys")
            raw[parts[0]] = section = dict(section)
            section[parts[1]] = value
        else:
            raise ScenarioError(str(key), "must be a key such as plant.stiffness or name")
    return raw


def builtin_scenarios() -> dict[str, pathlib.Path]:
    """Scenarios shipped with flexarm (the lesson's experiments), by name."""
    folder = _DATA / "scenarios"
    return {p.name[:-5]: pathlib.Path(str(p)) for p in folder.iterdir() if p.name.endswith(".toml")}


def _urdf_beside(raw: Any, path: pathlib.Path) -> Any:
    """A relative ``arm.urdf`` of a scenario file names the file beside it when there is one
    (spec/CLI.md "URDF files"): that file's absolute path replaces it."""
    arm = raw.get("arm") if isinstance(raw, Mapping) else None
    urdf = arm.get("urdf") if isinstance(arm, Mapping) else None
    if not isinstance(urdf, str):
        return raw
    found = beside(urdf, path)
    if found == urdf:
        return raw
    return {**raw, "arm": {**arm, "urdf": found}}


def load_scenario(source: str | pathlib.Path | Mapping[str, Any] | None = None,
                  overrides: Mapping[str, Any] | Sequence[tuple[str, Any]] = ()) -> Scenario:
    """Load, override and validate a scenario.

    ``source``: None (the lesson's benchmark), a TOML or JSON file, a built-in scenario name
    (see :func:`builtin_scenarios`), or a (partial) scenario dict. ``overrides``: dotted keys, e.g.
    ``{"plant.stiffness": 10.0}``. Raises :class:`ScenarioError` naming the key and the rule.
    """
    if source is None:
        raw: dict = _read(builtin_scenarios()["benchmark"])
    elif isinstance(source, Mapping):
        raw = copy.deepcopy(dict(source))
    else:
        raw = _read(source)
        raw = _urdf_beside(raw, _resolve_source(source)[0])
    resolved = _resolve(_apply_overrides(raw, overrides))
    return Scenario._from_resolved(resolved)

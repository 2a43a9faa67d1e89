"""Scenarios: loading (TOML or JSON), overrides, validation, and the typed, immutable result.

The keys, defaults, units and ranges are those of ``spec/schema/scenario.schema.json`` (shipped as
``flexarm/data/scenario.schema.json``): this module checks keys and types against it, and the C++
core's ``Scenario::validate`` checks the numeric rules, so each rule is written once.
"""

from __future__ import annotations

import copy
import json
import math
import pathlib
from dataclasses import asdict, dataclass, field, fields
from importlib import resources
from typing import Any, Mapping, Sequence

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

from . import _core

__all__ = [
    "Scenario", "ScenarioError", "Plant", "Gains", "Adaptation", "Initial", "Reference", "Sim", "Limits",
    "load_scenario", "builtin_scenarios", "parse_override", "SCHEMA",
]

_DATA = resources.files("flexarm") / "data"
SCHEMA: dict = json.loads((_DATA / "scenario.schema.json").read_text(encoding="utf-8"))


class ScenarioError(ValueError):
    """An invalid scenario: ``key`` is the dotted key, ``rule`` the rule it breaks."""

    def __init__(self, key: str, rule: str):
        super().__init__(f"{key}: {rule}")
        self.key = key
        self.rule = rule


@dataclass(frozen=True)
class Plant:
    """J_l q'' + b_l q' = tau_s,  J_m theta'' + b_m theta' + tau_s = u,  tau_s = K (theta - q)."""

    link_inertia: float = 0.35  #: J_l [kg·m²]
    link_damping: float = 0.08  #: b_l [N·m·s/rad]
    motor_inertia: float = 0.05  #: J_m [kg·m²]
    motor_damping: float = 0.03  #: b_m [N·m·s/rad]
    stiffness: float = 40.0  #: K [N·m/rad]


@dataclass(frozen=True)
class Gains:
    """Outer loop s = e' + lambda e and motor servo gains."""

    lambda_: float = 3.0  #: lambda [1/s] (scenario key ``controller.lambda``)
    k_s: float = 5.0  #: [N·m·s/rad]
    k_pm: float = 120.0  #: [N·m/rad]
    k_dm: float = 4.0  #: [N·m·s/rad]


@dataclass(frozen=True)
class Adaptation:
    """Update laws J_hat' = -gamma_J q_ddot_r s, b_hat' = -gamma_b q_dot_r s, projected on the bounds."""

    gamma_J: float = 0.40
    gamma_b: float = 0.15
    J_bounds: tuple[float, float] = (0.05, 2.0)  #: [kg·m²]
    b_bounds: tuple[float, float] = (0.0, 2.0)  #: [N·m·s/rad]


@dataclass(frozen=True)
class Initial:
    J_hat: float = 0.18  #: [kg·m²]
    b_hat: float = 0.02  #: [N·m·s/rad]
    state: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  #: [q, q_dot, theta, theta_dot]


@dataclass(frozen=True)
class Reference:
    """q_d(t) = offset + sum_i amplitudes[i] sin(frequencies[i] t + phases[i])."""

    amplitudes: tuple[float, ...] = (0.5, 0.2)  #: [rad]
    frequencies: tuple[float, ...] = (1.2, 0.4)  #: [rad/s]
    phases: tuple[float, ...] = ()  #: [rad]; empty means all zero (filled in on construction)
    offset: float = 0.0  #: [rad]

    def __post_init__(self):
        if not self.phases:
            object.__setattr__(self, "phases", (0.0,) * len(self.amplitudes))


@dataclass(frozen=True)
class Sim:
    dt: float = 5.0e-4  #: [s]
    t_final: float = 12.0  #: [s]

    @property
    def steps(self) -> int:
        """N = round(t_final / dt)."""
        return round(self.t_final / self.dt)


@dataclass(frozen=True)
class Limits:
    max_deflection: float = 0.0  #: |theta - q| limit [rad]; 0 = off


_SECTIONS = {"plant": Plant, "controller": Gains, "adaptation": Adaptation, "initial": Initial,
             "reference": Reference, "sim": Sim, "limits": Limits}


def _field_name(section: str, key: str) -> str:
    return "lambda_" if (section, key) == ("controller", "lambda") else key


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. Build one with :func:`load_scenario`; it is immutable."""

    name: str = "benchmark"
    description: str = ""
    plant: Plant = field(default_factory=Plant)
    controller: Gains = field(default_factory=Gains)
    adaptation: Adaptation = field(default_factory=Adaptation)
    initial: Initial = field(default_factory=Initial)
    reference: Reference = field(default_factory=Reference)
    sim: Sim = field(default_factory=Sim)
    limits: Limits = field(default_factory=Limits)

    def to_dict(self) -> dict:
        """The fully resolved nested dict (the JSON form of spec/scenarios/json)."""
        out: dict[str, Any] = {"name": self.name, "description": self.description}
        for section in _SECTIONS:
            values = asdict(getattr(self, section))
            out[section] = {("lambda" if k == "lambda_" else k): (list(v) if isinstance(v, tuple) else v)
                            for k, v in values.items()}
        return out

    @classmethod
    def _from_resolved(cls, d: Mapping[str, Any]) -> "Scenario":
        kwargs: dict[str, Any] = {"name": d["name"], "description": d["description"]}
        for section, klass in _SECTIONS.items():
            kwargs[section] = klass(**{_field_name(section, k): (tuple(float(x) for x in v) if isinstance(v, list) else float(v))
                                       for k, v in d[section].items()})
        return cls(**kwargs)

    def with_overrides(self, overrides: Mapping[str, Any]) -> "Scenario":
        """A new, validated scenario with dotted keys replaced, e.g. ``{"plant.stiffness": 10}``."""
        return load_scenario(self.to_dict(), overrides)

    @property
    def elastic_frequency(self) -> float:
        """omega_e = sqrt(K (1/J_m + 1/J_l)) [rad/s] (lesson §9, problem 1)."""
        p = self.plant
        return math.sqrt(p.stiffness * (1.0 / p.motor_inertia + 1.0 / p.link_inertia))


def _defaults() -> dict:
    out: dict[str, Any] = {}
    for key, prop in SCHEMA["properties"].items():
        if prop.get("type") == "object":
            out[key] = {k: copy.deepcopy(v["default"]) for k, v in prop["properties"].items()}
        else:
            out[key] = copy.deepcopy(prop["default"])
    return out


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_value(key: str, prop: Mapping[str, Any], value: Any) -> Any:
    kind = prop["type"]
    if kind == "string":
        if not isinstance(value, str):
            raise ScenarioError(key, f"must be a string (got {value!r})")
        return value
    if kind == "number":
        if not _is_number(value):
            raise ScenarioError(key, f"must be a number (got {value!r})")
        return float(value)
    if kind == "array":
        if not isinstance(value, (list, tuple)) or not all(_is_number(v) for v in value):
            raise ScenarioError(key, f"must be a list of numbers (got {value!r})")
        lo, hi = prop.get("minItems", 0), prop.get("maxItems")
        if len(value) < lo or (hi is not None and len(value) > hi):
            want = f"{lo}" if lo == hi else f"at least {lo}"
            raise ScenarioError(key, f"must have {want} entries (got {len(value)})")
        return [float(v) for v in value]
    raise AssertionError(f"schema kind {kind} of {key} not handled")  # pragma: no cover


def _resolve(raw: Mapping[str, Any]) -> dict:
    """Check keys and types of a partial scenario against the schema and fill in defaults."""
    if not isinstance(raw, Mapping):
        raise ScenarioError("scenario", "must be a table of keys")
    out = _defaults()
    props = SCHEMA["properties"]
    for key, value in raw.items():
        if key not in props:
            raise ScenarioError(key, "unknown key")
        prop = props[key]
        if prop.get("type") != "object":
            out[key] = _check_value(key, prop, value)
            continue
        if not isinstance(value, Mapping):
            raise ScenarioError(key, "must be a table of keys")
        for sub, v in value.items():
            dotted = f"{key}.{sub}"
            if sub not in prop["properties"]:
                raise ScenarioError(dotted, "unknown key")
            out[key][sub] = _check_value(dotted, prop["properties"][sub], v)
    return out


def parse_override(text: str) -> tuple[str, Any]:
    """``"plant.stiffness=10"`` -> ``("plant.stiffness", 10)``; values are read as TOML values."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ScenarioError("--set", f"needs KEY=VALUE (got {text!r})")
    try:
        return key, tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        return key, value.strip()


def _apply_overrides(raw: dict, overrides: Mapping[str, Any] | Sequence[tuple[str, Any]]) -> dict:
    items = overrides.items() if isinstance(overrides, Mapping) else overrides
    raw = copy.deepcopy(raw)
    for key, value in items:
        parts = key.split(".")
        if len(parts) > 2 or not all(parts):
            raise ScenarioError(key, "must be a key such as plant.stiffness or name")
        if len(parts) == 1:
            raw[key] = value
            continue
        section = raw.setdefault(parts[0], {})
        if not isinstance(section, dict):
            raise ScenarioError(parts[0], "must be a table of keys")
        section[parts[1]] = value
    return raw


def builtin_scenarios() -> dict[str, pathlib.Path]:
    """Scenarios shipped with flexarm (the lesson's experiments), by name."""
    folder = _DATA / "scenarios"
    return {p.name[:-5]: pathlib.Path(str(p)) for p in folder.iterdir() if p.name.endswith(".toml")}


def _read(source: str | pathlib.Path) -> dict:
    path = pathlib.Path(source)
    if not path.exists():
        builtin = builtin_scenarios()
        if str(source) in builtin:
            path = builtin[str(source)]
        else:
            raise ScenarioError("scenario", f"no file {str(source)!r} and no built-in scenario of that name "
                                            f"(built-in: {', '.join(sorted(builtin))})")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError("scenario", f"cannot read {str(path)!r}: {exc.strerror}") from None
    try:
        if path.suffix.lower() == ".json":
            return json.loads(text)
        return tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
        kind = "JSON" if path.suffix.lower() == ".json" else "TOML"
        raise ScenarioError("scenario", f"{str(path)!r} is not valid {kind}: {exc}") from None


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
    resolved = _resolve(_apply_overrides(raw, overrides))
    scenario = Scenario._from_resolved(resolved)
    broken = _core.check(scenario.to_dict())
    if broken is not None:
        raise ScenarioError(*broken)
    return scenario

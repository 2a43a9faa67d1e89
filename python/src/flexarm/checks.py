"""What the analyses share: one graded check, lookup by name, and the JSON-ready form of a result.

``Check`` is one bandwidth-separation (or other) item; an analysis result that keeps its checks in
``bandwidth`` gets ``check(name)`` from ``ChecksByName``; ``json_ready`` turns a result's dictionary
into what ``json.dumps(..., allow_nan=False)`` writes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Check:
    """One graded item: a measured value against its requirement."""

    name: str
    key: str  #: the scenario key to change when it fails ("" when none)
    value: float
    requirement: str
    verdict: str  #: "ok", "marginal", "fail" or "n/a"
    detail: str
    change: str = ""  #: what to change when the verdict is not "ok"


class ChecksByName:
    """``check(name)`` for a result whose checks are its ``bandwidth`` tuple."""

    bandwidth: tuple

    def check(self, name: str) -> Check:
        for c in self.bandwidth:
            if c.name == name:
                return c
        raise KeyError(name)


def json_ready(v: Any) -> Any:
    """Complex numbers as [re, im], non-finite numbers as None, numpy scalars as Python's; arrays are left
    out of dictionaries (and None elsewhere): a result's to_dict() keeps lists, never arrays."""
    if isinstance(v, np.ndarray):
        return None
    if isinstance(v, (complex, np.complexfloating)):
        return [json_ready(float(v.real)), json_ready(float(v.imag))]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, (list, tuple)):
        return [json_ready(x) for x in v]
    if isinstance(v, dict):
        return {k: json_ready(x) for k, x in v.items() if not isinstance(x, np.ndarray)}
    return v

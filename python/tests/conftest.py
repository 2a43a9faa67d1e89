import json
import pathlib

import pytest

SPEC = pathlib.Path(__file__).resolve().parents[2] / "spec"


@pytest.fixture(scope="session")
def spec() -> pathlib.Path:
    return SPEC


def golden(name: str) -> dict:
    return json.loads((SPEC / "golden" / f"{name}.json").read_text(encoding="utf-8"))


def golden_names() -> list[str]:
    return sorted(p.stem for p in (SPEC / "golden").glob("*.json"))

import json
import pathlib
import signal

import pytest

# A test run started in the background inherits SIGINT ignored (a shell does that for `cmd &`), and
# flexarm rightly keeps an inherited ignore; the signal tests stand for a terminal's Ctrl-C, so the
# tests and the tools they start get SIGINT as a terminal gives it.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

SPEC = pathlib.Path(__file__).resolve().parents[2] / "spec"


@pytest.fixture(scope="session")
def spec() -> pathlib.Path:
    return SPEC


def golden(name: str) -> dict:
    return json.loads((SPEC / "golden" / f"{name}.json").read_text(encoding="utf-8"))


def golden_names() -> list[str]:
    return sorted(p.stem for p in (SPEC / "golden").glob("*.json"))

"""Atomic output: a failed or interrupted write leaves the old file or none, never half a file."""

import pytest

from flexarm.io import atomic_write, atomic_write_text


def _half_then_fail(fh):
    fh.write(b"t,q,q_ref\n0,0,")
    raise KeyboardInterrupt  # what a Ctrl-C in the middle of a write looks like


def test_interrupted_write_leaves_no_file(tmp_path):
    target = tmp_path / "trace.csv"
    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, _half_then_fail)
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_interrupted_write_keeps_the_previous_file(tmp_path):
    target = atomic_write_text(tmp_path / "summary.json", '{"status": "ok"}\n')
    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, _half_then_fail)
    assert target.read_text() == '{"status": "ok"}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]

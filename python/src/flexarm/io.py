"""Output files, written atomically: a temporary file in the target folder, then a rename."""

from __future__ import annotations

import os
import pathlib
import tempfile
from typing import Callable, IO

import numpy as np

__all__ = ["atomic_write", "atomic_write_text", "write_trace_csv"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str | pathlib.Path, write: Callable[[IO[bytes]], None]) -> pathlib.Path:
    """Call ``write(file)`` on a temporary file beside ``path``, then rename it to ``path``.

    A killed or failed run leaves either the old file or none, never half a file.
    """
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        pathlib.Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: str | pathlib.Path, text: str) -> pathlib.Path:
    return atomic_write(path, lambda fh: fh.write(text.encode("utf-8")))


def write_trace_csv(result, path: str | pathlib.Path) -> pathlib.Path:
    """Trace CSV: seed columns first, every number in %.17g (reads back exactly)."""
    names = list(result.columns)

    def write(fh: IO[bytes]) -> None:
        fh.write((",".join(names) + "\n").encode())
        np.savetxt(fh, result.table(), fmt="%.17g", delimiter=",")

    return atomic_write(path, write)

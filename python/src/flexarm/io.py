"""Output files and folders.

Two ways to write:

* :func:`atomic_write` (library use, ``Result.write_csv`` and friends): one file, written to a
  temporary file beside it and renamed over it, so a reader sees the old file or the new one.
* :class:`OutputFolder` (the command line, spec/CLI.md "Publishing output"): every file of a run
  is written into a new folder ``.DIRNAME.tmp-<pid>-<random>`` beside DIR, created exclusively;
  when every file is complete the folder replaces DIR (DIR is renamed aside, the new folder
  renamed to DIR, the old one removed). On any failure and on SIGINT/SIGTERM the temporary folder
  is removed and nothing is published. A run killed with SIGKILL leaves its folder behind; the
  next run into DIR removes it (:func:`remove_leftovers`).

Signals: :func:`install_signal_handlers` makes SIGINT and SIGTERM raise :class:`Interrupted`.
Inside :func:`deferred_signals` a signal is only noted, and raised when the block ends, so the
creation and removal of the temporary folder and the swap are never cut in half. A signal that
arrives during the swap itself lets it finish; the run has then finished and is published.
"""

from __future__ import annotations

import contextlib
import errno
import os
import pathlib
import re
import secrets
import shutil
import signal
import stat
from typing import IO, Callable, Iterator

import numpy as np

__all__ = ["atomic_write", "atomic_write_text", "write_trace_csv", "write_trace", "write_trace_parquet",
           "write_trace_parquet_to", "optional_module", "TRACE_FILES", "OutputFolder",
           "OutputFolderError", "is_output_name", "check_output_folder", "Interrupted",
           "install_signal_handlers", "restore_signal_handlers", "deferred_signals", "remove_leftovers"]


# --------------------------------------------------------------------------------------------
# signals


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived (raised by the handlers of :func:`install_signal_handlers`)."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum

    @property
    def exit_status(self) -> int:
        return 128 + self.signum


class _SignalState:
    depth = 0  # nesting of deferred_signals blocks
    pending: int | None = None


def _handler(signum, frame):
    if _SignalState.depth > 0:
        if _SignalState.pending is None:
            _SignalState.pending = signum
        return
    raise Interrupted(signum)


def install_signal_handlers() -> dict:
    """SIGINT and SIGTERM raise :class:`Interrupted` (in the main thread; a no-op elsewhere).
    A signal ignored when the process started (SIGINT of a background job) stays ignored.
    Returns the previous handlers, for :func:`restore_signal_handlers`."""
    previous = {}
    try:
        for s in (signal.SIGINT, signal.SIGTERM):
            old = signal.getsignal(s)
            if old is not signal.SIG_IGN:
                signal.signal(s, _handler)
                previous[s] = old
    except ValueError:  # not the main thread
        pass
    return previous


def restore_signal_handlers(previous: dict) -> None:
    for s, old in previous.items():
        signal.signal(s, old if old is not None else signal.SIG_DFL)


@contextlib.contextmanager
def deferred_signals(raise_pending: bool = True) -> Iterator[None]:
    """Note SIGINT/SIGTERM instead of raising; raise the noted one when the outermost block ends."""
    _SignalState.depth += 1
    try:
        yield
    finally:
        _SignalState.depth -= 1
        if _SignalState.depth == 0 and _SignalState.pending is not None:
            signum, _SignalState.pending = _SignalState.pending, None
            if raise_pending:
                raise Interrupted(signum)


def _signal_pending() -> bool:
    return _SignalState.pending is not None


def _discard_pending() -> None:
    _SignalState.pending = None


# --------------------------------------------------------------------------------------------
# single files (library use)


def atomic_write(path: str | pathlib.Path, write: Callable[[IO[bytes]], None]) -> pathlib.Path:
    """Call ``write(file)`` on a temporary file beside ``path``, then rename it to ``path``.

    A killed or failed run leaves either the old file or none, never half a file. ``path`` must be
    absent or a regular file: a link, folder, FIFO or device there is refused and left as it is
    (:class:`flexarm.paths.PathError`; spec/CLI.md "Paths and names").
    """
    from .paths import write_file

    return write_file(path, write)


def atomic_write_text(path: str | pathlib.Path, text: str) -> pathlib.Path:
    return atomic_write(path, lambda fh: fh.write(text.encode("utf-8")))


_CHUNK_ROWS = 1 << 14


def write_trace(fh: IO[bytes], result) -> None:
    """The trace CSV into ``fh``: header, then every number in %.17g (reads back exactly; non-finite
    numbers as nan, inf, -inf), a block of rows at a time (no copy of the whole table)."""
    names = list(result.columns)
    columns = [np.asarray(result.columns[n], dtype=float) for n in names]
    fh.write((",".join(names) + "\n").encode())
    row = ",".join(["%.17g"] * len(names)) + "\n"
    n = len(columns[0]) if columns else 0
    for start in range(0, n, _CHUNK_ROWS):
        block = np.column_stack([c[start:start + _CHUNK_ROWS] for c in columns])
        fh.write(((row * len(block)) % tuple(block.ravel().tolist())).encode())


def write_trace_csv(result, path: str | pathlib.Path) -> pathlib.Path:
    """Trace CSV at ``path``, written atomically (see :func:`write_trace`)."""
    return atomic_write(path, lambda fh: write_trace(fh, result))


def optional_module(name: str, what: str):
    """Import ``name`` (pandas, xarray, pyarrow), or raise ImportError saying ``what`` needs it."""
    import importlib

    try:
        return importlib.import_module(name)
    except ImportError:
        raise ImportError(f"{what} needs {name}, which is not installed (pip install {name}; "
                          f"requirements.txt pins the version flexarm is tested with)") from None


#: Trace formats: the file name of each in a run folder (``flexarm run --format``).
TRACE_FILES = {"csv": "trace.csv", "parquet": "trace.parquet"}


def write_trace_parquet_to(fh: IO[bytes], result) -> None:
    """The trace as Parquet into ``fh``: one float64 column per signal in trace order, each field's
    unit in its metadata (``unit``), and the file's metadata ``flexarm.units`` (JSON, column ->
    unit) and ``flexarm.scenario``."""
    import json

    pa = optional_module("pyarrow", "a Parquet trace")
    import pyarrow.parquet as pq

    from .units import trace_units

    units = trace_units(result.columns)
    fields = [pa.field(n, pa.float64(), metadata={"unit": units[n]}) for n in result.columns]
    schema = pa.schema(fields, metadata={"flexarm.units": json.dumps(units, ensure_ascii=False),
                                         "flexarm.scenario": result.scenario.name})
    table = pa.Table.from_arrays([pa.array(np.asarray(result.columns[n], dtype=float)) for n in result.columns],
                                 schema=schema)
    pq.write_table(table, fh)


def write_trace_parquet(result, path: str | pathlib.Path) -> pathlib.Path:
    """Parquet trace at ``path``, written atomically (see :func:`write_trace_parquet_to`)."""
    optional_module("pyarrow", "a Parquet trace")
    return atomic_write(path, lambda fh: write_trace_parquet_to(fh, result))


# --------------------------------------------------------------------------------------------
# the output folder of a run (spec/CLI.md "Publishing output")


class OutputFolderError(Exception):
    """DIR cannot take a run's outputs (it is a link, a file, or holds other files): exit 2."""

    def __init__(self, shown: str, rule: str):
        super().__init__(f"{shown}: {rule}")
        self.key = shown
        self.rule = rule


#: The files flexarm writes into a run folder: ``flexarm run`` (the trace, the summary, the resolved
#: scenario), ``flexarm report`` and ``flexarm analyze --out`` (spec/CLI.md "Publishing output").
OUTPUT_FILES = ("trace.csv", "trace.parquet", "summary.json", "scenario.toml", "scenario.json", "report.html",
                "analysis.json", "analysis.txt")


def is_output_name(name: str) -> bool:
    """The names a flexarm output folder may hold: :data:`OUTPUT_FILES` and ``*.png``."""
    return name in OUTPUT_FILES or (name.endswith(".png") and len(name) > 4 and "/" not in name)


def check_output_folder(path: str | pathlib.Path, shown: str | None = None) -> None:
    """Refuse a DIR flexarm may not replace: one that exists and is a link, not a folder, or holds
    anything other than flexarm's outputs. Raises :class:`OutputFolderError` naming DIR."""
    path = pathlib.Path(path)
    shown = str(path) if shown is None else shown
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as exc:
        raise OutputFolderError(shown, f"output folder cannot be read ({exc.strerror})") from None
    if stat.S_ISLNK(st.st_mode):
        raise OutputFolderError(shown, "output folder is a symbolic link; flexarm replaces the folder, "
                                       "so give the folder itself")
    if not stat.S_ISDIR(st.st_mode):
        raise OutputFolderError(shown, "output folder exists and is not a folder")
    try:
        with os.scandir(path) as entries:
            for e in entries:
                if not is_output_name(e.name) or not e.is_file(follow_symlinks=False):
                    raise OutputFolderError(shown, f"output folder holds files that are not flexarm's outputs "
                                                   f"({e.name!r}); flexarm replaces the whole folder, so give "
                                                   f"an empty or new one")
    except OSError as exc:
        raise OutputFolderError(shown, f"output folder cannot be read ({exc.strerror})") from None


def _fsync_dir(path: pathlib.Path) -> None:
    fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    try:
        os.fsync(fd)
    except OSError as exc:
        if exc.errno not in (errno.EINVAL, errno.ENOTSUP):  # a file system that cannot sync folders
            raise
    finally:
        os.close(fd)


#: The rest of a leftover's name after ".DIRNAME": a temporary or set-aside folder and the
#: process id of the run that made it (spec/CLI.md, "Publishing output").
_LEFTOVER = re.compile(r"\.(?:tmp|old)-([0-9]+)-[A-Za-z0-9_-]+")


def _process_exists(pid_text: str) -> bool:
    """Whether a process of that id runs (kill(pid, 0) does not fail with ESRCH); any id that is
    no usable process id counts as running, so its folder is never taken for a leftover."""
    try:
        pid = int(pid_text)
        if pid <= 0:
            return True
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OSError, ValueError, OverflowError):
        return True
    return True


def remove_leftovers(path: str | pathlib.Path) -> list[str]:
    """Remove the folders a run killed by SIGKILL left beside DIR (spec/CLI.md): each entry named
    exactly ``.DIRNAME.tmp-PID-RANDOM`` or ``.DIRNAME.old-PID-RANDOM`` that is a folder (not a
    link), owned by this user, holding only flexarm's outputs, and whose PID is no running process.
    Never follows a link; anything else is left alone, and a failure is not an error. Returns the
    names removed."""
    path = pathlib.Path(os.path.abspath(path))
    prefix = f".{path.name}"
    removed: list[str] = []
    try:
        with os.scandir(path.parent) as it:
            names = [e.name for e in it if e.name.startswith(prefix)]
    except OSError:
        return removed
    for name in names:
        m = _LEFTOVER.fullmatch(name, len(prefix))
        if not m or _process_exists(m.group(1)):
            continue
        full = os.path.join(path.parent, name)
        with deferred_signals(raise_pending=False):
            try:
                st = os.lstat(full)
                if not stat.S_ISDIR(st.st_mode) or st.st_uid != os.geteuid():
                    continue
                fd = os.open(full, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC)
                try:
                    if os.fstat(fd).st_ino != st.st_ino:
                        continue  # replaced meanwhile
                    inside = os.listdir(fd)
                    if not all(is_output_name(n) and stat.S_ISREG(os.stat(n, dir_fd=fd, follow_symlinks=False).st_mode)
                               for n in inside):
                        continue
                    for n in inside:
                        os.unlink(n, dir_fd=fd)
                finally:
                    os.close(fd)
                os.rmdir(full)
                removed.append(name)
            except OSError:
                continue
    return removed


class OutputFolder:
    """The outputs of one run, published into DIR all at once (or not at all).

    ::

        with OutputFolder("out/benchmark") as out:
            out.write("trace.csv", lambda fh: ...)
            out.publish()

    Leaving the block without :meth:`publish` (an exception, a signal) removes the temporary folder.
    ``warnings`` lists what the clean-up of the previous outputs could not remove.
    """

    def __init__(self, path: str | pathlib.Path):
        self.path = pathlib.Path(os.path.abspath(path))
        if not self.path.name:
            raise OutputFolderError(str(path), "must name a folder")
        self.parent = self.path.parent
        self.temp: pathlib.Path | None = None
        self.published = False
        self.warnings: list[str] = []

    def __enter__(self) -> "OutputFolder":
        self.parent.mkdir(parents=True, exist_ok=True)
        remove_leftovers(self.path)
        with deferred_signals():
            for _ in range(100):
                candidate = self.parent / f".{self.path.name}.tmp-{os.getpid()}-{secrets.token_hex(6)}"
                try:
                    os.mkdir(candidate, 0o777)  # fails on anything of that name, a link included
                except FileExistsError:
                    continue
                self.temp = candidate
                break
            else:
                raise FileExistsError(errno.EEXIST, "every temporary name tried is taken", str(self.parent))
        return self

    def __exit__(self, *exc) -> None:
        if not self.published:
            self.discard()

    def discard(self) -> None:
        """Remove the temporary folder (never raises)."""
        with deferred_signals():
            if self.temp is not None:
                shutil.rmtree(self.temp, ignore_errors=True)
                self.temp = None

    def write(self, name: str, write: Callable[[IO[bytes]], None]) -> pathlib.Path:
        """Create ``name`` new in the temporary folder (never through a link), fill it with
        ``write(file)``, flush, sync and close it; every step's error is raised."""
        if not is_output_name(name):
            raise ValueError(f"not an output file name: {name!r}")
        if self.temp is None or self.published:
            raise RuntimeError("no temporary folder to write into")
        target = self.temp / name
        try:
            fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666)
            with os.fdopen(fd, "wb") as fh:
                write(fh)
                fh.flush()
                os.fsync(fh.fileno())
        except OSError as exc:  # name the file as it would have been published
            raise OSError(exc.errno, f"cannot write: {exc.strerror or exc}", str(self.path / name)) from None
        return target

    def publish(self) -> None:
        """Swap the temporary folder in as DIR; then remove the previous outputs."""
        if self.temp is None or self.published:
            raise RuntimeError("nothing to publish")
        _fsync_dir(self.temp)
        with deferred_signals():
            if _signal_pending():
                return  # interrupted before the swap: the block's end raises, __exit__ discards
            aside: list[pathlib.Path] = []
            last: OSError | None = None
            for _ in range(1000):
                try:
                    os.rename(self.temp, self.path)  # succeeds when DIR is absent (or an empty folder)
                    self.published = True
                    break
                except OSError as exc:
                    if exc.errno not in (errno.EEXIST, errno.ENOTEMPTY, errno.ENOTDIR, errno.EISDIR):
                        raise
                    last = exc
                try:
                    st = os.lstat(self.path)
                except FileNotFoundError:
                    continue  # moved away meanwhile (a concurrent run)
                if not stat.S_ISDIR(st.st_mode):
                    raise OSError(errno.ENOTDIR, "is no longer a folder; not replaced", str(self.path))
                old = self.parent / f".{self.path.name}.old-{os.getpid()}-{secrets.token_hex(6)}"
                try:
                    os.rename(self.path, old)
                    aside.append(old)
                except FileNotFoundError:
                    pass  # a concurrent run moved it first
                except OSError as exc:  # the name aside is taken: the next attempt draws another
                    last = exc
            if not self.published:
                raise last or OSError(errno.EBUSY, "cannot publish", str(self.path))
            self.temp = None
            _discard_pending()  # the run is published: a signal during the swap comes too late to stop it
        try:
            _fsync_dir(self.parent)
        except OSError:
            pass  # published; syncing the parent folder is a courtesy
        for old in aside:
            self._remove_old(old)

    def _remove_old(self, old: pathlib.Path) -> None:
        with deferred_signals(raise_pending=False):
            try:
                with os.scandir(old) as entries:
                    for e in entries:
                        if is_output_name(e.name) and e.is_file(follow_symlinks=False):
                            os.unlink(e.path)
                os.rmdir(old)
            except OSError as exc:
                self.warnings.append(f"kept {old} (the previous contents of {self.path}): {exc.strerror}")

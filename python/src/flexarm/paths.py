"""The path rules every surface follows (spec/CLI.md "Paths and names").

* **Names.** A scenario or sweep name is 1 to :data:`NAME_MAX` characters of ``A-Z a-z 0-9 _ . -``,
  starting with a letter, a digit or ``_`` (:func:`check_name`), so it is always one folder name
  inside ``out/``: never ``..``, never a path.
* **Outputs** are written only as regular files: a new temporary file beside the target, created
  exclusively and never through a link, is renamed over it (:func:`write_file`, :func:`write_in`).
  A target that exists and is a link, a folder, a FIFO, a device or a socket is refused
  (:class:`PathError`, exit 2) and left as it is.
* **Deletion** only ever touches regular files whose names are the names flexarm gives its own
  files, looked at inside a folder opened without following a link (:func:`remove_own`).
* **Reading inside a folder** flexarm reads (a run folder, a sweep folder): the file must be a
  regular file in that folder, not a link, and not larger than a stated cap (:func:`read_inside`).
"""

from __future__ import annotations

import contextlib
import errno
import os
import pathlib
import re
import secrets
import stat
from typing import IO, Callable, Iterable, Iterator

from .errors import ScenarioError

__all__ = ["PathError", "NAME_MAX", "check_name", "kind_of", "check_output_file", "write_file", "write_in",
           "temp_name_pattern", "remove_own", "open_folder", "entry_kind", "read_inside", "open_inside"]

#: The longest scenario or sweep name (a folder name, with room for the temporary names beside it).
NAME_MAX = 100

_NAME_CHARS = re.compile(r"[A-Za-z0-9_.-]+")


class PathError(ScenarioError):
    """A path that breaks a rule of this module: ``key`` is the path (or the key that named it),
    ``rule`` the rule broken. Invalid input: exit 2, nothing written."""


def _shown(text: str) -> str:
    return text if len(text) <= 40 else f"{text[:20]}... ({len(text)} characters)"


def check_name(key: str, name: object) -> str:
    """``name`` if it obeys the name rule, else :class:`PathError` naming ``key``."""
    if not isinstance(name, str) or not name:
        raise PathError(key, "must be a non-empty string of letters, digits, '_', '.', '-'")
    if len(name) > NAME_MAX:
        raise PathError(key, f"must be at most {NAME_MAX} characters (got {len(name)})")
    if name[0] in ".-":
        raise PathError(key, f"must start with a letter, digit or '_' (got {_shown(name)!r})")
    if not _NAME_CHARS.fullmatch(name) or not name.isascii():
        raise PathError(key, f"must contain only letters, digits, '_', '.', '-' (got {_shown(name)!r})")
    return name


def kind_of(mode: int) -> str:
    """What a file of this mode is, for an error message."""
    for test, name in ((stat.S_ISLNK, "a symbolic link"), (stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISREG, "a regular file")):
        if test(mode):
            return name
    return "not a regular file"


_OUTPUT_RULE = "flexarm writes its outputs only as regular files, never onto a link or a special file"


def _check_target(st: os.stat_result | None, shown: str) -> None:
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise PathError(shown, f"is {kind_of(st.st_mode)}; {_OUTPUT_RULE}, so it is left as it is")


def _lstat_in(dir_fd: int, name: str) -> os.stat_result | None:
    try:
        return os.stat(name, dir_fd=dir_fd, follow_symlinks=False)
    except FileNotFoundError:
        return None


def check_output_file(path: str | os.PathLike, shown: str | None = None) -> None:
    """Refuse an output file flexarm may not (re)place: one that exists and is not a regular file
    (looked at without following a link). Raises :class:`PathError` naming the path."""
    shown = str(path) if shown is None else shown
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    _check_target(st, shown)


def temp_name_pattern(name: str) -> re.Pattern:
    """The names of the temporary files :func:`write_in` makes for ``name``."""
    return re.compile(r"\." + re.escape(name) + r"\.[a-z0-9_]{8}\.tmp")


def write_in(dir_fd: int, name: str, write: Callable[[IO[bytes]], None], shown: str | None = None) -> None:
    """Write the file ``name`` of the folder open as ``dir_fd``: ``write(file)`` fills a new
    temporary file ``.NAME.XXXXXXXX.tmp`` there (created exclusively, never through a link), which
    is flushed, synced and renamed over ``name``. ``name`` must be absent or a regular file."""
    shown = name if shown is None else shown
    if "/" in name or name in ("", ".", ".."):
        raise ValueError(f"not a file name: {name!r}")
    _check_target(_lstat_in(dir_fd, name), shown)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC
    for _ in range(100):
        tmp = f".{name}.{secrets.token_hex(4)}.tmp"
        try:
            fd = os.open(tmp, flags, 0o666, dir_fd=dir_fd)  # the umask gives the usual mode
            break
        except FileExistsError:
            continue
    else:
        raise FileExistsError(f"every temporary name tried for {shown} is taken")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        _check_target(_lstat_in(dir_fd, name), shown)  # replaced by something else meanwhile
        os.replace(tmp, name, src_dir_fd=dir_fd, dst_dir_fd=dir_fd)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp, dir_fd=dir_fd)
        raise


def write_file(path: str | os.PathLike, write: Callable[[IO[bytes]], None]) -> pathlib.Path:
    """:func:`write_in` for a path: its folder is created when missing."""
    path = pathlib.Path(path)
    if not path.name or path.name in (".", ".."):
        raise PathError(str(path), "must name a file")
    check_output_file(path)  # before creating any folder
    path.parent.mkdir(parents=True, exist_ok=True)
    dir_fd = os.open(path.parent, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    try:
        write_in(dir_fd, path.name, write, str(path))
    finally:
        os.close(dir_fd)
    return path


def open_folder(path: str | os.PathLike, dir_fd: int | None = None, shown: str | None = None) -> int:
    """A folder opened without following a link (``O_NOFOLLOW``); a link or a non-folder is a
    :class:`PathError` naming it."""
    shown = str(path) if shown is None else shown
    try:
        return os.open(path, os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW | os.O_CLOEXEC, dir_fd=dir_fd)
    except OSError as exc:
        try:
            st = os.stat(path, dir_fd=dir_fd, follow_symlinks=False)
        except OSError:
            raise exc from None
        if stat.S_ISDIR(st.st_mode):
            raise
        raise PathError(shown, f"is {kind_of(st.st_mode)}, not a folder") from None


def entry_kind(dir_fd: int, name: str) -> int | None:
    """The mode of the entry ``name`` of a folder, not following a link (None: no such entry)."""
    st = _lstat_in(dir_fd, name)
    return None if st is None else st.st_mode


def remove_own(dir_fd: int, names: Iterable[str]) -> list[str]:
    """Unlink each of ``names`` in the folder open as ``dir_fd`` that is a regular file (a link,
    folder or special file of that name is left alone). Returns the names removed."""
    removed = []
    for name in names:
        mode = entry_kind(dir_fd, name)
        if mode is not None and stat.S_ISREG(mode):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(name, dir_fd=dir_fd)
                removed.append(name)
    return removed


@contextlib.contextmanager
def open_inside(folder: str | os.PathLike | int, name: str, limit: int | None = None,
                shown: str | None = None) -> Iterator[IO[bytes]]:
    """The file ``name`` of ``folder`` (a path or an open folder's descriptor), opened for reading:
    it must be a regular file of that folder, not a link (which could lead out of it), and not
    larger than ``limit`` bytes. Raises :class:`PathError` naming it, or FileNotFoundError."""
    if shown is None:
        shown = name if isinstance(folder, int) else str(pathlib.Path(folder) / name)
    own = not isinstance(folder, int)
    dir_fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC) if own else folder
    try:
        try:
            fd = os.open(name, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC, dir_fd=dir_fd)
        except OSError as exc:
            st = _lstat_in(dir_fd, name)
            if st is not None and stat.S_ISLNK(st.st_mode):
                raise PathError(shown, "is a symbolic link; flexarm reads only the regular files inside the folder, "
                                       "never a link that may lead out of it") from None
            if st is None:
                raise FileNotFoundError(exc.errno, exc.strerror, shown) from None
            raise OSError(exc.errno, exc.strerror, shown) from None
        fh = os.fdopen(fd, "rb")
        with fh:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode):
                raise PathError(shown, f"is {kind_of(st.st_mode)}; flexarm reads only regular files there")
            if limit is not None and st.st_size > limit:
                raise PathError(shown, f"is larger than {limit:,} bytes ({st.st_size:,})")
            os.set_blocking(fd, True)
            yield fh
    finally:
        if own:
            os.close(dir_fd)


def read_inside(folder: str | os.PathLike | int, name: str, limit: int, shown: str | None = None) -> bytes:
    """The bytes of :func:`open_inside` (at most ``limit``; a file that grows past it is refused)."""
    with open_inside(folder, name, limit, shown) as fh:
        data = fh.read(limit + 1)
    if len(data) > limit:
        raise PathError(shown or name, f"is larger than {limit:,} bytes")
    return data


#: errno values of an OSError that a path given by the user caused (a link loop, a name too long, a
#: file where a folder must be, ...): input errors (exit 2), not failures of the environment.
INPUT_ERRNOS = frozenset({errno.ELOOP, errno.ENAMETOOLONG, errno.ENOTDIR, errno.EISDIR, errno.EEXIST})


def input_path_error(exc: BaseException) -> str | None:
    """The one-line message of an OSError that the path given caused (see INPUT_ERRNOS), else None."""
    if isinstance(exc, OSError) and exc.errno in INPUT_ERRNOS:
        name = exc.filename if isinstance(exc.filename, str) else ""
        shown = name if len(name) <= 200 else name[:100] + "..." + name[-20:]
        return f"{shown + ': ' if shown else ''}{exc.strerror}"
    return None


"""The URDF file of an arm (``plant.kind = "flexible_joint"``), checked before the model is built.

spec/CLI.md "URDF files": ``arm.urdf`` must name a regular file (a folder, FIFO or device is
refused before anything is read) of at most :data:`MAX_URDF_BYTES`; its text must be well-formed
XML whose robot, link and joint names hold no control character; every ``<inertial>`` must be
one a rigid body can have: a finite mass >= 0, the inertia symmetric positive definite and its
moments satisfying the triangle inequalities (I_xx + I_yy >= I_zz, I_yy + I_zz >= I_xx,
I_xx + I_zz >= I_yy); a mass of 0 only with an inertia of 0 (a massless frame, such as a tool
point); and every moving joint must carry some mass. Each error names ``arm.urdf``, the link
and the rule, in one line.

A relative ``arm.urdf`` read from a scenario file names a file beside that scenario file when
there is one (:func:`beside`); else it is looked up as any other: the working folder, then
``$FLEXARM_URDF_PATH``, the shipped URDFs and example-robot-data's robots folder.
"""

from __future__ import annotations

import contextlib
import math
import os
import pathlib
import stat
import sys
import tempfile
import xml.etree.ElementTree as ET
import xml.parsers.expat
from typing import Any, Iterator

from .errors import ScenarioError
from .paths import kind_of

__all__ = ["MAX_URDF_BYTES", "locate", "beside", "check_urdf", "check_text", "console_captured"]

#: A URDF file larger than this is refused without reading more of it (the largest of
#: example-robot-data's is about 0.2 MB).
MAX_URDF_BYTES = 16 << 20

KEY = "arm.urdf"
#: Relative tolerance of the inertia rules (the rounding of a URDF's printed digits).
_TOL = 1e-6


def check_text(key: str, text: str) -> None:
    """A text key that names files or joints holds no NUL or other control character."""
    bad = next((c for c in text if not c.isprintable()), None)
    if bad is not None:
        raise ScenarioError(key, f"must not hold control characters (got {ascii(bad)} in {ascii(text[:60])})")


def beside(urdf: str, scenario_file: pathlib.Path) -> str:
    """``urdf`` resolved against the folder of the scenario file it was read from: the absolute
    path of the file beside it when there is one, else ``urdf`` unchanged."""
    if not urdf or os.path.isabs(urdf) or "\0" in urdf:
        return urdf
    candidate = scenario_file.parent / urdf
    try:
        os.stat(candidate)
    except (OSError, ValueError):
        return urdf
    return os.path.abspath(candidate)


def _search_dirs() -> list[pathlib.Path]:
    dirs = [pathlib.Path(d) for d in os.environ.get("FLEXARM_URDF_PATH", "").split(":") if d]
    return dirs + [pathlib.Path(__file__).parent / "data" / "urdf"]


def locate(urdf: str) -> str:
    """The file ``arm.urdf`` names, found as the C++ core finds it (its ``locate_urdf``)."""
    try:
        from . import _pinocchio
    except ImportError:  # built without Pinocchio: the search path this package knows
        _pinocchio = None
    if _pinocchio is not None:
        try:
            return str(_pinocchio.locate_urdf(urdf))
        except RuntimeError:  # the path cannot be looked at (a link loop, a name too long): read names why
            return urdf
    if os.path.exists(urdf) or os.path.isabs(urdf):
        return urdf
    for d in _search_dirs():
        if (d / urdf).exists():
            return str(d / urdf)
    return urdf


def _kind(mode: int) -> str:
    return kind_of(mode)


def read_urdf(path: str, shown: str) -> bytes:
    """The bytes of a URDF file: a regular file (opened without blocking, a FIFO or device never
    read) of at most :data:`MAX_URDF_BYTES`."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY | os.O_CLOEXEC)
    except FileNotFoundError:
        raise ScenarioError(KEY, f"no URDF file {shown!r} (as given, nor in $FLEXARM_URDF_PATH, the shipped URDFs "
                                 f"or example-robot-data's robots folder)") from None
    except OSError as exc:
        raise ScenarioError(KEY, f"cannot read {shown!r}: {exc.strerror}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise ScenarioError(KEY, f"{shown!r} must be a regular file (it is {_kind(st.st_mode)})")
        if st.st_size > MAX_URDF_BYTES:
            raise ScenarioError(KEY, f"{shown!r} is larger than {MAX_URDF_BYTES:,} bytes ({st.st_size:,}), the largest "
                                     f"URDF file read")
        os.set_blocking(fd, True)
        chunks, total = [], 0
        while total <= MAX_URDF_BYTES:
            b = os.read(fd, min(1 << 16, MAX_URDF_BYTES + 1 - total))
            if not b:
                break
            chunks.append(b)
            total += len(b)
        if total > MAX_URDF_BYTES:
            raise ScenarioError(KEY, f"{shown!r} is larger than {MAX_URDF_BYTES:,} bytes, the largest URDF file read")
        return b"".join(chunks)
    except OSError as exc:
        raise ScenarioError(KEY, f"cannot read {shown!r}: {exc.strerror}") from None
    finally:
        os.close(fd)


def _float(text: Any, where: str) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise ScenarioError(KEY, f"{where} must be a number (got {text!r})") from None
    if not math.isfinite(v):
        raise ScenarioError(KEY, f"{where} must be finite (got {text!r})")
    return v


def _check_inertial(link: str, inertial: ET.Element, shown: str) -> float:
    """The link's mass, after checking its <inertial>."""
    where = f"{shown}: link {link!r}"
    m_el = inertial.find("mass")
    mass = _float(m_el.get("value") if m_el is not None else None, f"{where}: <mass value>")
    if mass < 0:
        raise ScenarioError(KEY, f"{where}: mass must be >= 0 (got {mass:g})")
    i_el = inertial.find("inertia")
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    vals = {n: _float(i_el.get(n, "0") if i_el is not None else "0", f"{where}: <inertia {n}>") for n in names}
    xx, yy, zz = vals["ixx"], vals["iyy"], vals["izz"]
    scale = max(abs(v) for v in vals.values())
    if mass == 0:
        if scale != 0:
            raise ScenarioError(KEY, f"{where}: a mass of 0 needs an inertia of 0 (a massless frame); got "
                                     f"ixx={xx:g} iyy={yy:g} izz={zz:g}")
        return 0.0
    import numpy as np

    inertia = np.array([[xx, vals["ixy"], vals["ixz"]], [vals["ixy"], yy, vals["iyz"]], [vals["ixz"], vals["iyz"], zz]])
    low = float(np.linalg.eigvalsh(inertia)[0])
    if not low >= -(_TOL * scale + 1e-12):
        raise ScenarioError(KEY, f"{where}: the inertia must be positive semi-definite (its smallest principal "
                                 f"moment is {low:.6g} kg·m²); no rigid body has it")
    for a, b, c, an, bn, cn in ((xx, yy, zz, "ixx", "iyy", "izz"), (yy, zz, xx, "iyy", "izz", "ixx"),
                                (xx, zz, yy, "ixx", "izz", "iyy")):
        if a + b < c - (_TOL * scale + 1e-12):
            raise ScenarioError(KEY, f"{where}: the inertia breaks the triangle inequality {an} + {bn} >= {cn} "
                                     f"({a:g} + {b:g} < {c:g}); no rigid body has it")
    return mass


def _parse(data: bytes) -> ET.Element:
    """The element tree of an XML document, read without namespace processing (as urdfdom reads
    it: ``<flexarm:stiffness>`` needs no ``xmlns`` declaration)."""
    builder = ET.TreeBuilder()
    parser = xml.parsers.expat.ParserCreate()
    parser.StartElementHandler = builder.start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    parser.Parse(data, True)
    return builder.close()


def check_xml(data: bytes, shown: str, locked: frozenset = frozenset()) -> None:
    """The checks of the module docstring on the text of a URDF file."""
    try:
        root = _parse(data)
    except xml.parsers.expat.ExpatError as exc:
        raise ScenarioError(KEY, f"{shown!r} is not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise ScenarioError(KEY, f"{shown!r} is not a URDF file (its root element is <{root.tag}>, not <robot>)")
    for el in [root, *root.iter("link"), *root.iter("joint")]:
        name = el.get("name")
        if name is not None and not name.isprintable():
            raise ScenarioError(KEY, f"{shown}: the {el.tag} name {ascii(name)} must not hold control characters")
    masses: dict[str, float] = {}
    for link in root.findall("link"):
        name = link.get("name", "")
        inertial = link.find("inertial")
        masses[name] = _check_inertial(name, inertial, shown) if inertial is not None else 0.0
    joints = [(j.get("name", ""), j.get("type", ""), j.find("parent"), j.find("child")) for j in root.findall("joint")]
    children: dict[str, list[str]] = {}
    for _, kind, parent, child in joints:
        if parent is not None and child is not None:
            children.setdefault(parent.get("link", ""), []).append(child.get("link", ""))

    def carried(link: str) -> float:  # the link and every link after it
        seen, stack, total = set(), [link], 0.0
        while stack:
            x = stack.pop()
            if x in seen:
                continue
            seen.add(x)
            total += masses.get(x, 0.0)
            stack.extend(children.get(x, []))
        return total

    for name, kind, _, child in joints:
        if kind not in ("fixed", "floating", "planar") and name not in locked and child is not None and not carried(child.get("link", "")) > 0:
            raise ScenarioError(KEY, f"{shown}: joint {name!r} moves link {child.get('link', '')!r}, which has no mass "
                                     f"(a moving joint must carry a mass > 0, or be in arm.locked_joints)")


_CHECKED: dict[tuple, None] = {}


def check_urdf(urdf: str, locked_joints: str = "") -> str:
    """Check the URDF file ``arm.urdf`` names (module docstring); returns the path read. A file
    already checked (the same path, inode, size and modification time) is not read again."""
    check_text(KEY, urdf)
    check_text("arm.locked_joints", locked_joints)
    locked = frozenset(s.strip() for s in locked_joints.split(",") if s.strip())
    if not urdf:
        raise ScenarioError(KEY, "must name a URDF file when plant.kind = flexible_joint")
    path = locate(urdf)
    try:
        st = os.stat(path)
        ident = (path, locked, st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns) if stat.S_ISREG(st.st_mode) else None
    except OSError:
        ident = None
    if ident is not None and ident in _CHECKED:
        return path
    check_xml(read_urdf(path, urdf), urdf, locked)
    if ident is not None:
        if len(_CHECKED) > 64:
            _CHECKED.clear()
        _CHECKED[ident] = None
    return path


@contextlib.contextmanager
def console_captured() -> Iterator[list[str]]:
    """Whatever the C++ URDF parser (urdfdom) prints on the standard error stream meanwhile is
    captured, not shown: the list yielded receives its lines (the first one names the fault), so
    an error is one line. The stream is the process's, so another thread's output meanwhile is
    captured too."""
    lines: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no standard error stream to capture
        yield lines
        return
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            text = tmp.read(1 << 16).decode("utf-8", "replace")
            lines.extend(ln.strip() for ln in text.splitlines() if ln.strip() and not ln.strip().startswith("at line "))

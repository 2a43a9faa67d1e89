"""Sweeps and Monte Carlo: many variants of one scenario, run in the C++ core on threads or on Dask.

A sweep is a base scenario, a grid (every combination of the listed values) and random samples
(``samples`` draws from stated distributions, seeded), over any scenario key::

    >>> from flexarm.sweep import Sweep, run_sweep
    >>> sw = Sweep("benchmark", grid={"plant.stiffness": [10, 20, 40]},
    ...            random={"plant.link_inertia": {"uniform": [0.2, 0.5]}}, samples=4, seed=1,
    ...            overrides={"sim.t_final": 2.0})
    >>> len(sw)
    12
    >>> table = run_sweep(sw, out=None, progress=False)   # a pyarrow.Table, one row per variant
    >>> table.num_rows
    12

With ``out=DIR`` the rows are written to Parquet chunk by chunk (``DIR/parts/``), each chunk
atomically, so a sweep killed part way resumes where it stopped when run again with the same
arguments: no row is lost or repeated. A sweep holds a lock on its folder (a second sweep into it
meanwhile is refused), and a resumed sweep checks every chunk it finds (its sweep, index range,
swept values and a digest of its values) and reruns the variants of any chunk that fails. ``executor=client.get_executor()`` (or ``scheduler=ADDRESS``)
runs the chunks on a Dask cluster; a worker that dies loses no scenario, as the scheduler gives
its chunks to another. A variant that breaks a scenario rule gets the status ``invalid`` and its
reason; it does not stop the sweep.

Sweep file (TOML)::

    name = "stiffness_study"       # default: the file's stem
    scenario = "benchmark"         # built-in name or file (relative to this file)
    samples = 100                  # random draws per grid point (default 1)
    seed = 7
    [set]                          # fixed overrides of the base scenario
    "sim.t_final" = 6.0
    [grid]                         # a list, or {linspace = [a, b, n]}, {logspace = [a, b, n]} (geometric)
    "plant.stiffness" = [10, 20, 40]
    "controller.k_s" = { linspace = [1.0, 10.0, 4] }
    [random]                       # {uniform = [lo, hi]}, {normal = [mean, std]},
    "plant.link_inertia" = { uniform = [0.2, 0.5] }   # {lognormal = [mu, sigma]},
    "sensing.seed" = { integers = [0, 1000] }         # {integers = [lo, hi]} (inclusive), {choice = [...]}

Keys may also be nested (``[grid.plant] stiffness = [...]``). The command line::

    flexarm sweep [SWEEP_FILE] [--scenario S] [--set K=V] [--grid K=VALUES] [--random K=DIST]
                            [--samples N] [--seed S] [--name NAME] [--out DIR] [--fresh]
                            [--threads N] [--chunk N] [--scheduler ADDRESS] [--no-progress]

Exit status: 0 every variant ran to the end (status ok); 3 the sweep finished but some variant
stopped, diverged or was invalid (all rows are written); 2 invalid sweep or usage (nothing is
written); 1 an environment failure; 130/143 interrupted (the chunks already written are kept and
a rerun resumes from them).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import copy
import hashlib
import itertools
import json
import math
import os
import pathlib
import re
import signal
import stat
import sys
import time
import warnings
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from . import _core
from .scenario import SECTIONS, TABLE, Scenario, ScenarioError, _check_value, load_scenario, parse_override

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

__all__ = ["Sweep", "SweepError", "SweepBusy", "SweepWarning", "run_sweep", "read_results", "load_sweep", "OUTPUT_COLUMNS", "main"]

EXIT_OK, EXIT_FAILURE, EXIT_INVALID, EXIT_STOPPED = 0, 1, 2, 3

#: The figures of each row, after its index and swept inputs (all from the core's batch).
OUTPUT_COLUMNS = ("status", "reason", "stop_time", "steps", "rms_error", "max_abs_error", "J_hat_final",
                  "b_hat_final", "q_final", "q_dot_final", "theta_final", "theta_dot_final", "peak_deflection",
                  "peak_elastic_torque", "saturation_fraction", "warnings")

_ROWS = {(r["section"], r["key"]): r for r in TABLE}
_SECTION_NAMES = {s[0] for s in SECTIONS}
_DISTRIBUTIONS = ("uniform", "normal", "lognormal", "integers", "choice")
_GRID_FORMS = ("linspace", "logspace")
SPEC_FILE, PARTS_DIR, RESULTS_FILE = "sweep.json", "parts", "results.parquet"
#: The most variants a sweep may have (grid points x samples), checked before any is made.
MAX_VARIANTS = 1_000_000


class SweepError(ScenarioError):
    """An invalid sweep: ``key`` names the sweep key, option or file, ``rule`` the rule broken."""


def _row(key: str) -> dict:
    section, dot, sub = key.partition(".")
    row = _ROWS.get((section, sub)) if dot else _ROWS.get(("", key))
    if row is None or key in ("name", "description"):
        raise SweepError(key, "not a scenario key that can be swept (see `flexarm describe`)")
    return row


def _checked(where: str, key: str, row: dict, value: Any) -> Any:
    """One swept value, type-checked against its key's row (the core checks its rule per variant)."""
    try:
        return _check_value(key, row, value)
    except ScenarioError as exc:
        raise SweepError(where, exc.rule) from None


def _flatten(table: Mapping[str, Any], where: str) -> dict[str, Any]:
    """``{"plant": {"stiffness": v}}`` or ``{"plant.stiffness": v}`` -> ``{"plant.stiffness": v}``."""
    if not isinstance(table, Mapping):
        raise SweepError(where, "must be a table of scenario keys")
    out: dict[str, Any] = {}
    for key, value in table.items():
        if key in _SECTION_NAMES and isinstance(value, Mapping) and not (set(value) & set(_DISTRIBUTIONS + _GRID_FORMS)):
            for sub, v in value.items():
                out[f"{key}.{sub}"] = v
        else:
            out[key] = value
    return out


def _grid_values(key: str, spec: Any) -> list:
    """The checked values of one grid key, in the stored form of its kind."""
    row = _row(key)
    if isinstance(spec, Mapping):
        if len(spec) != 1 or next(iter(spec)) not in _GRID_FORMS:
            raise SweepError(f"grid.{key}", "must be a list of values, {linspace = [a, b, n]} or {logspace = [a, b, n]}")
        form, args = next(iter(spec.items()))
        if (not isinstance(args, (list, tuple)) or len(args) != 3
                or not all(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args)
                or not float(args[2]).is_integer() or args[2] < 1):
            raise SweepError(f"grid.{key}", f"{form} needs [a, b, n] with numbers a, b and a whole n >= 1")
        a, b, n = float(args[0]), float(args[1]), int(args[2])
        if n > MAX_VARIANTS:
            raise SweepError(f"grid.{key}", f"{form} n must be at most {MAX_VARIANTS:,}, the most variants of a sweep "
                                            f"(got {n:,})")
        if form == "logspace" and not (a > 0 and b > 0):
            raise SweepError(f"grid.{key}", "logspace needs a > 0 and b > 0")
        values = (np.linspace(a, b, n) if form == "linspace" else np.geomspace(a, b, n)).tolist()
    elif isinstance(spec, (list, tuple)):
        values = list(spec)
    else:
        raise SweepError(f"grid.{key}", f"must be a list of values (got {spec!r})")
    if not values:
        raise SweepError(f"grid.{key}", "must list at least one value")
    return [_checked(f"grid.{key}", key, row, v) for v in values]


@dataclass(frozen=True)
class Distribution:
    """One random key's law: uniform [lo, hi], normal [mean, std], lognormal [mu, sigma] (of ln x),
    integers [lo, hi] (inclusive) or choice [values...]."""

    kind: str
    args: tuple

    def draw(self, rng: np.random.Generator, n: int) -> list:
        a = self.args
        if self.kind == "uniform":
            return rng.uniform(a[0], a[1], n).tolist()
        if self.kind == "normal":
            return rng.normal(a[0], a[1], n).tolist()
        if self.kind == "lognormal":
            return rng.lognormal(a[0], a[1], n).tolist()
        if self.kind == "integers":
            return [int(v) for v in rng.integers(int(a[0]), int(a[1]), n, endpoint=True)]
        return [a[int(i)] for i in rng.integers(0, len(a), n)]

    def to_json(self) -> dict:
        return {self.kind: list(self.args)}


def _distribution(key: str, spec: Any) -> Distribution:
    row = _row(key)
    where = f"random.{key}"
    if isinstance(spec, Distribution):
        spec = spec.to_json()
    if not isinstance(spec, Mapping) or len(spec) != 1 or next(iter(spec)) not in _DISTRIBUTIONS:
        raise SweepError(where, "must be one of {uniform = [lo, hi]}, {normal = [mean, std]}, {lognormal = [mu, sigma]}, "
                                "{integers = [lo, hi]}, {choice = [values]}")
    kind, args = next(iter(spec.items()))
    if not isinstance(args, (list, tuple)) or not args:
        raise SweepError(where, f"{kind} needs a list of arguments")
    if kind == "choice":
        return Distribution(kind, tuple(_checked(where, key, row, v) for v in args))
    if len(args) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in args):
        raise SweepError(where, f"{kind} needs two finite numbers")
    lo, hi = args
    if row["kind"] not in ("number", "integer"):
        raise SweepError(where, f"{kind} draws numbers; {key} is not a number (use choice)")
    if kind == "integers":
        if not (float(lo).is_integer() and float(hi).is_integer()) or lo > hi:
            raise SweepError(where, "integers needs whole numbers lo <= hi")
    elif row["kind"] == "integer":
        raise SweepError(where, f"{key} is an integer key: use integers or choice")
    if kind == "uniform" and not lo <= hi:
        raise SweepError(where, "uniform needs lo <= hi")
    if kind in ("normal", "lognormal") and hi < 0:
        raise SweepError(where, f"{kind} needs a standard deviation >= 0")
    return Distribution(kind, (lo, hi))


@dataclass(frozen=True)
class Sweep:
    """A base scenario and the variants to run: every grid point times ``samples`` random draws.

    ``scenario``: a :class:`~flexarm.Scenario`, a file or built-in name (None: the benchmark).
    ``grid``: dotted key -> list of values (or ``{"linspace": [a, b, n]}``, ``{"logspace": ...}``).
    ``random``: dotted key -> ``{"uniform": [lo, hi]}``, ``{"normal": [mean, std]}``,
    ``{"lognormal": [mu, sigma]}``, ``{"integers": [lo, hi]}`` or ``{"choice": [...]}``.
    ``overrides``: fixed dotted-key overrides of the base. The variants are ordered with the first
    grid key slowest and the random draws fastest; the draws depend on ``seed`` only.
    """

    scenario: Any = None
    grid: Mapping[str, Any] = field(default_factory=dict)
    random: Mapping[str, Any] = field(default_factory=dict)
    samples: int = 1
    seed: int = 0
    overrides: Mapping[str, Any] = field(default_factory=dict)
    name: str | None = None

    def __post_init__(self):
        base = self.scenario if isinstance(self.scenario, Scenario) else load_scenario(self.scenario)
        if self.overrides:
            base = base.with_overrides(dict(self.overrides))
        object.__setattr__(self, "scenario", base)
        object.__setattr__(self, "overrides", {})
        grid = {k: _grid_values(k, v) for k, v in _flatten(self.grid, "grid").items()}
        rand = {k: _distribution(k, v) for k, v in _flatten(self.random, "random").items()}
        both = set(grid) & set(rand)
        if both:
            raise SweepError(sorted(both)[0], "is both in grid and in random")
        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or self.samples < 1:
            raise SweepError("samples", f"must be a whole number >= 1 (got {self.samples!r})")
        if self.samples > MAX_VARIANTS:
            raise SweepError("samples", f"must be at most {MAX_VARIANTS:,}, the most variants of a sweep (got {self.samples:,})")
        total = self.samples
        for k, v in grid.items():
            total *= len(v)
            if total > MAX_VARIANTS:
                raise SweepError(f"grid.{k}", f"makes more than {MAX_VARIANTS:,} variants (grid points x samples), the "
                                              f"most of a sweep")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise SweepError("seed", f"must be a whole number >= 0 (got {self.seed!r})")
        object.__setattr__(self, "grid", grid)
        object.__setattr__(self, "random", rand)
        if self.name is None:
            object.__setattr__(self, "name", f"{base.name}_sweep")
        from .paths import PathError, check_name

        try:
            check_name("name", self.name)
        except PathError as exc:
            raise SweepError("name", exc.rule + " (the sweep's folder is out/<name>)") from None

    @property
    def keys(self) -> list[str]:
        """The swept keys: grid keys, then random keys."""
        return list(self.grid) + list(self.random)

    def __len__(self) -> int:
        return math.prod(len(v) for v in self.grid.values()) * self.samples

    def variants(self) -> list[dict[str, Any]]:
        """Each variant's values of the swept keys, in row order."""
        points = list(itertools.product(*self.grid.values())) or [()]
        n = len(points) * self.samples
        rng = np.random.default_rng(self.seed)
        draws = {k: d.draw(rng, n) for k, d in self.random.items()}
        out = []
        for i in range(n):
            v = dict(zip(self.grid, points[i // self.samples]))
            for k in self.random:
                v[k] = draws[k][i]
            out.append(v)
        return out

    def spec(self) -> dict:
        """JSON form that identifies the sweep (a rerun resumes only the same spec)."""
        return {"name": self.name, "scenario": self.scenario.to_dict(), "grid": self.grid,
                "random": {k: d.to_json() for k, d in self.random.items()}, "samples": self.samples, "seed": self.seed,
                "variants": len(self)}


def scenario_dict(base: Mapping[str, Any], values: Mapping[str, Any]) -> dict:
    """The resolved scenario dict of one variant: ``base`` with the dotted keys of ``values`` set."""
    out = dict(base)
    copied: set[str] = set()
    for key, v in values.items():
        section, _, sub = key.partition(".")
        if section not in copied:
            out[section] = dict(out[section])
            copied.add(section)
        out[section][sub] = list(v) if isinstance(v, tuple) else v
    return out


def _warnings_text(ws: Sequence) -> str:
    return "; ".join(f"{k}: {m}" for k, m in ws)


def run_chunk(base: Mapping[str, Any], indices: Sequence[int], values: Sequence[Mapping[str, Any]],
              threads: int = 0) -> dict[str, list]:
    """Runs one chunk of variants in the core; plain Python in and out, so it can run on a Dask worker.

    Returns the chunk's columns: ``index``, the swept keys, then :data:`OUTPUT_COLUMNS`.
    """
    kinds = {base.get("plant", {}).get("kind")} | {v["plant.kind"] for v in values if "plant.kind" in v}
    if "flexible_joint" in kinds:  # on a Dask worker too: hand the core the arm
        from . import arm

        arm.require()
    out = _core.simulate_batch([scenario_dict(base, v) for v in values], threads)
    cols: dict[str, list] = {"index": list(indices)}
    for key in (values[0] if values else {}):
        cols[key] = [v[key] for v in values]
    for name in OUTPUT_COLUMNS:
        if name == "warnings":
            cols[name] = [_warnings_text(w) for w in out["warnings"]]
        elif name in ("status", "reason"):
            cols[name] = list(out[name])
        elif name == "steps":
            cols[name] = [int(x) for x in out[name]]
        else:
            cols[name] = np.asarray(out[name]).tolist()
    return cols


def _schema(sweep: Sweep):
    import pyarrow as pa

    arrow = {"number": pa.float64(), "integer": pa.int64(), "choice": pa.string(), "text": pa.string(),
             "list": pa.list_(pa.float64()), "bounds": pa.list_(pa.float64()), "state": pa.list_(pa.float64())}
    fields = [pa.field("index", pa.int64())]
    for key in sweep.keys:
        kind = _row(key)["kind"]
        if kind == "number_or_plant":  # a number or "plant": kept as text
            fields.append(pa.field(key, pa.string()))
        else:
            fields.append(pa.field(key, arrow[kind]))
    for name in OUTPUT_COLUMNS:
        t = pa.string() if name in ("status", "reason", "warnings") else pa.int64() if name == "steps" else pa.float64()
        fields.append(pa.field(name, t))
    return pa.schema(fields)


def _column(f, values: list) -> list:
    """One column's values in the stored form of its field (a number-or-"plant" key as text)."""
    import pyarrow as pa

    if f.type == pa.string() and f.name not in ("status", "reason", "warnings"):
        return [x if isinstance(x, str) else repr(float(x)) for x in values]
    return [list(x) if isinstance(x, tuple) else x for x in values]


def _to_table(cols: Mapping[str, list], schema):
    import pyarrow as pa

    return pa.Table.from_pydict({f.name: _column(f, cols[f.name]) for f in schema}, schema=schema)


#: sweep.json is refused above this size.
MAX_SPEC_BYTES = 64 << 20
#: The lock file of a sweep folder: a sweep holds an exclusive flock on it while it runs.
LOCK_FILE = ".sweep.lock"
_CHUNK_NAME = re.compile(r"part-([0-9]{9})\.parquet")
_CHUNK_TEMP = re.compile(r"\.part-[0-9]{9}\.parquet\.[a-z0-9_]{8}\.tmp")
_OWN_FILES = (SPEC_FILE, RESULTS_FILE, "report.html")


class SweepBusy(SweepError):
    """Another sweep holds the folder's lock."""

    def __str__(self) -> str:
        return f"sweep folder {self.key} is in use by another sweep ({self.rule})"


def _chunk_digest(spec_digest: str, table) -> str:
    """sha256 over the sweep's digest and every value of the chunk, column by column."""
    h = hashlib.sha256(spec_digest.encode())
    for name in table.column_names:
        h.update(name.encode() + b"\0")
        h.update(json.dumps(table.column(name).to_pylist(), allow_nan=True, separators=(",", ":")).encode() + b"\0")
    return h.hexdigest()


class _Store:
    """The sweep folder: sweep.json (the spec), parts/part-<first index>.parquet (one per chunk,
    each written atomically), results.parquet (every row, by index, once the sweep is complete),
    .sweep.lock (held by the sweep that runs there).

    The folder and parts/ are opened without following a link; files are written only as regular
    files (:mod:`flexarm.paths`); only files of the names above that are regular files are ever
    deleted. On resume every chunk is checked (the sweep's digest, its columns, its index range,
    its swept values and a digest of its contents): a chunk that fails is discarded and rerun."""

    def __init__(self, path: pathlib.Path, spec: dict, fresh: bool, sweep: "Sweep", schema):
        from .paths import PathError, open_folder

        self.path, self.shown = path, str(path)
        self.schema, self.sweep = schema, sweep
        text = json.dumps(spec, indent=1, sort_keys=True, allow_nan=False)
        self.digest = hashlib.sha256(text.encode()).hexdigest()
        self.fd = self.parts_fd = self.lock_fd = -1
        self.tables: list = []  # the chunks kept from before, then the new ones
        self.discarded: list[str] = []
        try:
            st = os.lstat(path)
        except FileNotFoundError:
            path.parent.mkdir(parents=True, exist_ok=True)
            try:
                os.mkdir(path)
            except FileExistsError:
                pass
            st = os.lstat(path)
        if stat.S_ISLNK(st.st_mode):
            raise SweepError(self.shown, "is a symbolic link: give the sweep folder itself")
        if not stat.S_ISDIR(st.st_mode):
            raise SweepError(self.shown, "exists and is not a folder")
        try:
            self.fd = open_folder(path)
            self._lock()
            self._check(fresh)
            try:
                os.mkdir(PARTS_DIR, dir_fd=self.fd)
            except FileExistsError:
                pass  # a folder (checked above) or a link, which open_folder refuses
            self.parts_fd = open_folder(PARTS_DIR, dir_fd=self.fd, shown=str(path / PARTS_DIR))
            self._check_parts(fresh)
            from .paths import write_in

            body = json.dumps({"digest": self.digest, "spec": spec}, indent=1, allow_nan=False) + "\n"
            write_in(self.fd, SPEC_FILE, lambda fh: fh.write(body.encode("utf-8")), str(path / SPEC_FILE))
        except PathError as exc:
            self.close()
            raise SweepError(exc.key, exc.rule) from None
        except BaseException:
            self.close()
            raise

    def _lock(self) -> None:
        import fcntl

        try:
            self.lock_fd = os.open(LOCK_FILE, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o666, dir_fd=self.fd)
        except OSError as exc:
            raise SweepError(str(self.path / LOCK_FILE), f"cannot be opened as the sweep's lock file ({exc.strerror})") from None
        if not stat.S_ISREG(os.fstat(self.lock_fd).st_mode):
            raise SweepError(str(self.path / LOCK_FILE), "must be a regular file (the sweep's lock file)")
        try:
            fcntl.flock(self.lock_fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise SweepBusy(self.shown, "wait for it to end, or choose another --out") from None

    def close(self) -> None:
        """Release the lock and the folders (the lock file stays)."""
        for attr in ("parts_fd", "fd", "lock_fd"):  # closing the lock file releases the lock
            fd = getattr(self, attr)
            if fd >= 0:
                os.close(fd)
                setattr(self, attr, -1)

    def _check(self, fresh: bool) -> None:
        """The top of the folder: empty (dotfiles aside), or a sweep's own files of the right kinds."""
        from .paths import entry_kind, kind_of, read_inside, remove_own

        names = [n for n in os.listdir(self.fd) if not n.startswith(".")]
        if not names:
            return
        known = {*_OWN_FILES, PARTS_DIR}
        other = sorted(n for n in names if n not in known)
        if other or SPEC_FILE not in names:
            raise SweepError(self.shown, f"holds files that are not a sweep's ({', '.join(other) or 'no sweep.json'}): "
                                         "choose another --out")
        for n in names:
            mode = entry_kind(self.fd, n)
            want = stat.S_ISDIR if n == PARTS_DIR else stat.S_ISREG
            if mode is not None and not want(mode):
                raise SweepError(str(self.path / n), f"is {kind_of(mode)}; a sweep folder holds only the regular files "
                                                     f"and the parts folder flexarm writes: choose another --out")
        try:
            old = json.loads(read_inside(self.fd, SPEC_FILE, MAX_SPEC_BYTES, str(self.path / SPEC_FILE)).decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError):
            old = None
        same = isinstance(old, dict) and old.get("digest") == self.digest
        if not same and not fresh:
            raise SweepError(self.shown, "holds a different sweep: choose another --out, or --fresh to replace it")
        if fresh:
            remove_own(self.fd, [RESULTS_FILE, "report.html"])

    def _check_parts(self, fresh: bool) -> None:
        """parts/: chunk files, and the temporary files of chunks cut short (removed). Any other
        entry (a link or folder of a chunk's name, a file of another name) is not a sweep's, and the
        folder is refused before anything is deleted; other dotfiles are left alone."""
        from .paths import entry_kind, remove_own

        chunks, temps, other = [], [], []
        for n in os.listdir(self.parts_fd):
            mode = entry_kind(self.parts_fd, n)
            regular = mode is not None and stat.S_ISREG(mode)
            if _CHUNK_NAME.fullmatch(n) and regular:
                chunks.append(n)
            elif _CHUNK_TEMP.fullmatch(n) and regular:
                temps.append(n)
            elif not n.startswith("."):
                other.append(n)
        if other:
            raise SweepError(str(self.path / PARTS_DIR), f"holds files that are not a sweep's chunks "
                                                         f"({', '.join(sorted(other)[:5])}): choose another --out")
        remove_own(self.parts_fd, temps)  # the lock is held: no sweep is writing them
        if fresh:
            remove_own(self.parts_fd, chunks)
            chunks = []
        self._chunks = sorted(chunks)

    def _chunk_fault(self, name: str, table, variants: Sequence[Mapping[str, Any]], taken: set[int]) -> str | None:
        """Why a chunk read back cannot be kept (None: it is this sweep's, whole and unaltered)."""
        meta = table.schema.metadata or {}
        if meta.get(b"flexarm.sweep") != self.digest.encode():
            return "it belongs to another sweep (or was written by an older flexarm)"
        if not table.schema.remove_metadata().equals(self.schema):
            return "its columns are not this sweep's"
        idx = table.column("index").to_pylist()
        first = int(_CHUNK_NAME.fullmatch(name).group(1))
        if (not idx or idx[0] != first or any(b <= a for a, b in zip(idx, idx[1:])) or idx[-1] >= len(variants)
                or idx[0] < 0):
            return f"its index range does not fit its name and the sweep's {len(variants)} variants"
        if taken.intersection(idx):
            return "its rows are in another chunk already"
        if meta.get(b"flexarm.digest") != _chunk_digest(self.digest, table.replace_schema_metadata(None)).encode():
            return "its contents were altered"
        for f in self.schema:
            if f.name in self.sweep.keys:
                want = _column(f, [variants[i][f.name] for i in idx])
                if table.column(f.name).to_pylist() != want:
                    return f"its values of {f.name} are not the sweep's"
        return None

    def done(self, variants: Sequence[Mapping[str, Any]]) -> set[int]:
        """The indices of the chunks kept; a chunk that fails a check is discarded (and rerun)."""
        import warnings

        import pyarrow.parquet as pq

        from .paths import PathError, open_inside, remove_own

        taken: set[int] = set()
        for name in self._chunks:
            try:
                with open_inside(self.parts_fd, name, shown=str(self.path / PARTS_DIR / name)) as fh:
                    table = pq.read_table(fh)
                fault = self._chunk_fault(name, table, variants, taken)
            except PathError as exc:
                fault = exc.rule
            except Exception as exc:  # noqa: BLE001 - a chunk Parquet cannot read is not kept
                fault = f"it cannot be read ({type(exc).__name__})"
            if fault is None:
                table = table.replace_schema_metadata(None)
                self.tables.append(table)
                taken.update(table.column("index").to_pylist())
            else:
                remove_own(self.parts_fd, [name])
                self.discarded.append(name)
                warnings.warn(f"{self.path / PARTS_DIR / name}: discarded, {fault}; its variants run again",
                              SweepWarning, stacklevel=3)
        return taken

    def write(self, table) -> None:
        import pyarrow.parquet as pq

        from .paths import write_in

        first = table.column("index")[0].as_py()
        meta = {b"flexarm.sweep": self.digest.encode(), b"flexarm.digest": _chunk_digest(self.digest, table).encode()}
        name = f"part-{first:09d}.parquet"
        write_in(self.parts_fd, name, lambda fh: pq.write_table(table.replace_schema_metadata(meta), fh),
                 str(self.path / PARTS_DIR / name))
        self.tables.append(table)

    def finish(self):
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.parquet as pq

        from .paths import write_in

        table = pa.concat_tables(self.tables) if self.tables else self.schema.empty_table()
        table = table.take(pc.sort_indices(table, sort_keys=[("index", "ascending")]))
        if table.column("index").to_pylist() != list(range(len(self.sweep))):
            raise SweepError(self.shown, "its chunks do not hold every variant once")  # cannot happen: checked
        write_in(self.fd, RESULTS_FILE, lambda fh: pq.write_table(table, fh), str(self.path / RESULTS_FILE))
        return table


class SweepWarning(UserWarning):
    """A chunk of a sweep folder discarded on resume (altered, foreign or overlapping)."""


def read_results(path: str | pathlib.Path):
    """Every row of a sweep folder as one pyarrow.Table sorted by index (results.parquet when the
    sweep is complete, else the chunks written so far)."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    from .paths import PathError, open_inside

    path = pathlib.Path(path)

    def read(folder: pathlib.Path, name: str):
        try:
            with open_inside(folder, name) as fh:
                return pq.read_table(fh).replace_schema_metadata(None)
        except PathError as exc:
            raise SweepError(exc.key, exc.rule) from None
        except (pa.ArrowException, OSError) as exc:  # a corrupt file is an OSError of pyarrow's (thrift, page headers)
            raise SweepError(str(folder / name), f"is not a Parquet file flexarm can read ({type(exc).__name__})") from None

    if os.path.lexists(path / RESULTS_FILE):
        return read(path, RESULTS_FILE)
    parts = sorted(p.name for p in (path / PARTS_DIR).glob("part-*.parquet")) if (path / PARTS_DIR).is_dir() else []
    if not parts:
        raise SweepError(str(path), "holds no sweep results")
    table = pa.concat_tables([read(path / PARTS_DIR, p) for p in parts])
    table = table.take(pc.sort_indices(table, sort_keys=[("index", "ascending")]))
    idx = table.column("index").to_numpy()
    if len(idx) > 1 and np.any(idx[1:] == idx[:-1]):
        raise SweepError(str(path), "holds a row twice (chunks of two sweeps: rerun the sweep to check its chunks)")
    return table


def _chunks(indices: Sequence[int], size: int) -> list[list[int]]:
    return [list(indices[i:i + size]) for i in range(0, len(indices), size)]


def _progress(total: int, initial: int, enabled: bool | None, desc: str):
    from .progress import progress_bar

    return progress_bar(total=total, initial=initial, enabled=enabled, desc=desc, unit="run")


def run_sweep(sweep: Sweep, out: str | pathlib.Path | None = None, *, threads: int = 0, chunk_size: int | None = None,
              executor: cf.Executor | None = None, scheduler: str | None = None, progress: bool | None = None,
              fresh: bool = False):
    """Run every variant of ``sweep``; returns a pyarrow.Table, one row per variant, by index.

    ``out``: a folder for the Parquet results (resumed when it holds the same sweep; ``fresh``
    replaces a different one). ``threads``: core threads for a local sweep (0 = all cores).
    ``executor``: run the chunks there instead (``distributed.Client(...).get_executor()``, or any
    concurrent.futures executor); ``scheduler``: the address of a Dask scheduler to connect to.
    ``progress``: a bar with rate and time left (None: when stderr is a terminal).
    """
    _check_arguments(sweep, out, threads, chunk_size, executor, scheduler, progress, fresh)
    schema = _schema(sweep)
    variants = sweep.variants()
    _check_trace_sizes(sweep, variants)
    store = _Store(pathlib.Path(out), sweep.spec(), fresh, sweep, schema) if out is not None else None
    try:
        return _run(sweep, store, schema, variants, threads, chunk_size, executor, scheduler, progress)
    finally:
        if store is not None:
            store.close()


_SIM_KEYS = ("sim.t_final", "sim.dt", "sim.record_every")


#: Keys whose value may change a run's columns by any amount (another plant, another robot).
_STRUCTURE_KEYS = ("plant.kind", "arm.urdf", "arm.locked_joints")
#: A variant of at most MAX_TRACE_VALUES // _SAFE_COLUMNS samples fits with any plant of at most this many
#: columns (a 7-joint arm writes 148): its own columns are counted only above it, or when a structure key is swept.
_SAFE_COLUMNS = 1000


def _check_trace_sizes(sweep: Sweep, variants: Sequence[Mapping[str, Any]]) -> None:
    """Each variant's trace fits the trace-size rule (spec/CLI.md) with the columns that variant
    writes, before any variant runs: a swept key that changes the columns (``plant.modes``, a sensing
    option, ``arm.urdf``, ...) is counted with a run of one controller sample of that variant, once for
    each combination of the swept keys other than sim.t_final, sim.dt, sim.record_every. A variant of at
    most MAX_TRACE_VALUES // _SAFE_COLUMNS samples fits whatever its columns, unless a structure key
    (another plant or robot) is swept: then its columns are counted for each value of those keys."""
    from .simulation import MAX_TRACE_VALUES, check_run, trace_columns

    names, _ = check_run(sweep.scenario)
    swept = [k for k in _SIM_KEYS if k in sweep.keys]
    other = [k for k in sweep.keys if k not in _SIM_KEYS]
    if not swept and not other:
        return
    structural = any(k in _STRUCTURE_KEYS for k in other)
    columns: dict[tuple, int] = {}
    sim = sweep.scenario.sim
    for i, v in enumerate(variants):
        t_final, dt = v.get("sim.t_final", sim.t_final), v.get("sim.dt", sim.dt)
        every = v.get("sim.record_every", sim.record_every)
        if not (dt > 0 and every >= 1 and t_final / dt <= 5e7):
            continue  # the core refuses it, naming its key, when the variant runs
        n = round(t_final / dt)
        rows = n // every + 1 + (1 if n % every else 0)
        cols = len(names)
        long = rows > MAX_TRACE_VALUES // _SAFE_COLUMNS
        if other and (structural or long):
            # a long variant is counted with all its values (its check costs a few percent of its run); a short
            # one only with its structure keys, which alone can add more than _SAFE_COLUMNS columns
            counted = other if long else [k for k in other if k in _STRUCTURE_KEYS]
            key = tuple(repr(v[k]) for k in counted)
            if key not in columns:
                try:
                    values = {k: v[k] for k in [*swept, *counted]}  # sim.dt decides whether the variant is valid
                    columns[key] = len(trace_columns(sweep.scenario.with_overrides(values))[0])
                except ScenarioError:
                    continue  # an invalid variant: it fails when it runs, naming its key
            cols = columns[key]
        if rows * cols > MAX_TRACE_VALUES:
            # the sim key when the base's columns alone do not fit, else the key that adds the columns
            key = swept[0] if swept and rows * len(names) > MAX_TRACE_VALUES else other[0]
            shown = [k for k in sweep.keys if k in swept or cols != len(names)]
            raise SweepError(key,
                             f"variant {i} ({', '.join(f'{k} = {v[k]!r}' for k in shown)}) would keep a "
                             f"trace of {rows:,} samples of {cols} columns; at most "
                             f"{MAX_TRACE_VALUES:,} values are recorded")


def _check_arguments(sweep, out, threads, chunk_size, executor, scheduler, progress, fresh) -> None:
    """run_sweep's arguments, each checked before anything runs or is written."""
    def whole(v) -> bool:
        return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))

    if not isinstance(sweep, Sweep):
        raise SweepError("sweep", f"must be a Sweep (got {type(sweep).__name__})")
    if out is not None and not isinstance(out, (str, os.PathLike)):
        raise SweepError("out", f"must be a folder path or None (got {type(out).__name__})")
    if out is not None and (not str(out).strip() or "\0" in str(out)):
        raise SweepError("out", f"must name a folder (got {str(out)!r})")
    if not whole(threads) or threads < 0:
        raise SweepError("threads", f"must be a whole number >= 0, 0 for all cores (got {threads!r})")
    if chunk_size is not None and (not whole(chunk_size) or chunk_size < 1):
        raise SweepError("chunk_size", f"must be a whole number >= 1 or None (got {chunk_size!r})")
    if executor is not None and not isinstance(executor, cf.Executor):
        raise SweepError("executor", f"must be a concurrent.futures.Executor (got {type(executor).__name__})")
    if scheduler is not None and (not isinstance(scheduler, str) or not scheduler.strip()):
        raise SweepError("scheduler", f"must be the address of a Dask scheduler (got {scheduler!r})")
    if progress is not None and not isinstance(progress, bool):
        raise SweepError("progress", f"must be True, False or None (got {progress!r})")
    if not isinstance(fresh, bool):
        raise SweepError("fresh", f"must be True or False (got {fresh!r})")


def _run(sweep, store, schema, variants, threads, chunk_size, executor, scheduler, progress):
    import pyarrow as pa

    done = store.done(variants) if store else set()
    todo = [i for i in range(len(variants)) if i not in done]
    base = sweep.scenario.to_dict()
    client = None
    if scheduler is not None and executor is None:
        from distributed import Client

        client = Client(scheduler)
        executor = client.get_executor()
    remote = executor is not None
    size = chunk_size or (16 if remote else 128)
    tables = []
    bar = _progress(len(variants), len(done), progress, sweep.name)
    try:
        if not remote:
            for chunk in _chunks(todo, size):
                cols = run_chunk(base, chunk, [variants[i] for i in chunk], threads)
                table = _to_table(cols, schema)
                if store:
                    store.write(table)
                else:
                    tables.append(table)
                bar.update(len(chunk))
        else:
            futures = {executor.submit(run_chunk, base, chunk, [variants[i] for i in chunk], 1): chunk
                       for chunk in _chunks(todo, size)}
            try:
                for fut in cf.as_completed(futures):
                    table = _to_table(fut.result(), schema)
                    if store:
                        store.write(table)
                    else:
                        tables.append(table)
                    bar.update(len(futures[fut]))
            except BaseException:
                for fut in futures:
                    fut.cancel()
                raise
    finally:
        bar.close()
        if client is not None:
            client.close()
    if store:
        return store.finish()
    import pyarrow.compute as pc

    table = pa.concat_tables(tables) if tables else schema.empty_table()
    return table.take(pc.sort_indices(table, sort_keys=[("index", "ascending")]))


def load_sweep(source: str | pathlib.Path | Mapping[str, Any] | None = None, *, scenario: str | None = None,
               overrides: Sequence[tuple[str, Any]] = (), grid: Sequence[tuple[str, Any]] = (),
               random: Sequence[tuple[str, Any]] = (), samples: int | None = None, seed: int | None = None,
               name: str | None = None) -> Sweep:
    """A sweep from a TOML file (or a dict of the same form), with command-line additions on top."""
    where = "sweep"
    if source is None:
        raw: dict = {}
    elif isinstance(source, Mapping):
        raw = copy.deepcopy(dict(source))
    else:
        path = pathlib.Path(source)
        where = str(path)
        if path.suffix.lower() != ".toml":
            raise SweepError(where, "a sweep file must be .toml")
        if not path.is_file():
            raise SweepError(where, "no such file")
        if path.stat().st_size > 1 << 20:
            raise SweepError(where, "is larger than 1 MiB")
        try:
            raw = tomllib.loads(path.read_text(encoding="utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise SweepError(where, f"is not valid TOML: {exc}") from None
        raw.setdefault("name", path.stem)
        base = raw.get("scenario")
        if isinstance(base, str) and not pathlib.Path(base).is_absolute() and (path.parent / base).is_file():
            raw["scenario"] = str(path.parent / base)
    known = {"name", "scenario", "samples", "seed", "set", "grid", "random"}
    unknown = sorted(set(raw) - known)
    if unknown:
        raise SweepError(unknown[0], f"unknown sweep key (known: {', '.join(sorted(known))})")
    fixed = _flatten(raw.get("set", {}), "set")
    fixed.update(dict(overrides))
    g = _flatten(raw.get("grid", {}), "grid")
    g.update(dict(grid))
    r = _flatten(raw.get("random", {}), "random")
    r.update(dict(random))
    base = scenario if scenario is not None else raw.get("scenario")
    if base is not None and not isinstance(base, str):
        raise SweepError("scenario", "must be a built-in scenario name or a file")
    return Sweep(scenario=base, grid=g, random=r, samples=samples if samples is not None else raw.get("samples", 1),
                 seed=seed if seed is not None else raw.get("seed", 0), overrides=fixed,
                 name=name if name is not None else raw.get("name"))


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        self.print_usage(sys.stderr)
        self.exit(EXIT_INVALID, f"flexarm sweep: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="flexarm sweep", description="Run a grid or Monte Carlo sweep of a scenario; rows to Parquet.")
    p.add_argument("sweep", nargs="?", help="sweep file (.toml); optional when the keys are given below")
    p.add_argument("--scenario", help="base scenario: file or built-in name (default: the sweep file's, else benchmark)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="fixed override of the base, e.g. --set sim.t_final=6 (repeatable)")
    p.add_argument("--grid", action="append", default=[], metavar="KEY=VALUES",
                   help="grid values as a TOML list or table: --grid plant.stiffness=[10,20,40], "
                        "--grid 'controller.k_s={linspace=[1,10,4]}' (repeatable)")
    p.add_argument("--random", action="append", default=[], metavar="KEY=DIST",
                   help="random key: --random 'plant.link_inertia={uniform=[0.2,0.5]}' (normal, lognormal, integers, choice)")
    p.add_argument("--samples", type=int, help="random draws per grid point (default 1)")
    p.add_argument("--seed", type=int, help="seed of the random draws (default 0)")
    p.add_argument("--name", help="sweep name (default: the file's stem, else <scenario>_sweep)")
    p.add_argument("--out", metavar="DIR", help="results folder (default: out/<sweep name>/); rerun to resume")
    p.add_argument("--fresh", action="store_true", help="replace a different sweep already in DIR")
    p.add_argument("--threads", type=int, default=0, help="core threads for a local sweep (default: all cores)")
    p.add_argument("--chunk", type=int, help="variants per chunk (default 128 locally, 16 on Dask)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask scheduler (tcp://host:8786)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (it is off when stderr is not a terminal)")
    return p


def _pairs(items: Iterable[str], option: str) -> list[tuple[str, Any]]:
    out = []
    for text in items:
        key, value = parse_override(text)
        if option != "--set" and isinstance(value, str):
            raise SweepError(f"{option} {key}", f"must be a TOML list or table (got {value!r})")
        out.append((key, value))
    return out


def _print_table_summary(table, seconds: float, out_dir) -> None:
    status = table.column("status").to_pylist()
    counts = {s: status.count(s) for s in sorted(set(status))}
    rms = np.array(table.column("rms_error").to_pylist(), dtype=float)
    finite = rms[np.isfinite(rms) & (np.array(status) == "ok")]
    print(f"variants   {table.num_rows} ({', '.join(f'{k} {v}' for k, v in counts.items())})")
    if finite.size:
        print(f"RMS error  min {finite.min():.6g}  median {np.median(finite):.6g}  max {finite.max():.6g} rad "
              "(runs that ended ok)")
    print(f"time       {seconds:.2f} s")
    if out_dir is not None:
        print(f"output     {out_dir}")


def main(argv: Sequence[str] | None = None) -> int:
    """``flexarm sweep``: see the module docstring. Returns the exit status."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    interrupted = {}

    def on_signal(signum, frame):
        interrupted["signal"] = signum
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, on_signal)
    try:
        if args.threads < 0:
            raise SweepError("--threads", "must be >= 0")
        if args.chunk is not None and args.chunk < 1:
            raise SweepError("--chunk", "must be >= 1")
        sweep = load_sweep(args.sweep, scenario=args.scenario, overrides=_pairs(args.overrides, "--set"),
                           grid=_pairs(args.grid, "--grid"), random=_pairs(args.random, "--random"),
                           samples=args.samples, seed=args.seed, name=args.name)
        out_dir = pathlib.Path(args.out) if args.out else pathlib.Path("out") / sweep.name
        t0 = time.perf_counter()
        with warnings.catch_warnings():  # a chunk discarded on resume: one line on stderr
            warnings.simplefilter("always", SweepWarning)
            warnings.showwarning = lambda message, *_a, **_k: print(f"flexarm sweep: warning: {message}",
                                                                     file=sys.stderr)
            table = run_sweep(sweep, out_dir, threads=args.threads, chunk_size=args.chunk, scheduler=args.scheduler,
                              progress=False if args.no_progress else None, fresh=args.fresh)
        _print_table_summary(table, time.perf_counter() - t0, out_dir)
        bad = [s for s in table.column("status").to_pylist() if s != "ok"]
        if bad:
            print(f"flexarm sweep: {len(bad)} of {table.num_rows} variants did not run to the end "
                  "(see the status and reason columns)", file=sys.stderr)
            return EXIT_STOPPED
        return EXIT_OK
    except SweepBusy as exc:
        print(f"flexarm sweep: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except ScenarioError as exc:
        print(f"flexarm sweep: invalid sweep: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except KeyboardInterrupt:
        sig = interrupted.get("signal", signal.SIGINT)
        print("flexarm sweep: interrupted; the chunks written so far are kept, rerun to resume", file=sys.stderr)
        return 128 + int(sig)
    except OSError as exc:
        from .paths import input_path_error

        said = input_path_error(exc)
        print(f"flexarm sweep: {'invalid sweep: ' + said if said else exc}", file=sys.stderr)
        return EXIT_FAILURE if said is None else EXIT_INVALID
    except Exception as exc:  # noqa: BLE001 - a failed task or worker, reported in one line
        print(f"flexarm sweep: failed: {type(exc).__name__}: {exc}; the chunks written so far are kept", file=sys.stderr)
        return EXIT_FAILURE
    finally:
        signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

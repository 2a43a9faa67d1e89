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
arguments: no row is lost or repeated. ``executor=client.get_executor()`` (or ``scheduler=ADDRESS``)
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
import signal
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from . import _core
from .scenario import SECTIONS, TABLE, Scenario, ScenarioError, _check_value, load_scenario, parse_override

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

__all__ = ["Sweep", "SweepError", "run_sweep", "read_results", "load_sweep", "OUTPUT_COLUMNS", "main"]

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
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise SweepError("seed", f"must be a whole number >= 0 (got {self.seed!r})")
        object.__setattr__(self, "grid", grid)
        object.__setattr__(self, "random", rand)
        if self.name is None:
            object.__setattr__(self, "name", f"{base.name}_sweep")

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


def _to_table(cols: Mapping[str, list], schema):
    import pyarrow as pa

    data = {}
    for f in schema:
        v = cols[f.name]
        if f.type == pa.string() and f.name not in ("status", "reason", "warnings"):
            v = [x if isinstance(x, str) else repr(float(x)) for x in v]
        data[f.name] = v
    return pa.Table.from_pydict(data, schema=schema)


class _Store:
    """The sweep folder: sweep.json (the spec), parts/part-<first index>.parquet (one per chunk,
    each written atomically), results.parquet (every row, by index, once the sweep is complete)."""

    def __init__(self, path: pathlib.Path, spec: dict, fresh: bool):
        self.path = path
        self.parts = path / PARTS_DIR
        text = json.dumps(spec, indent=1, sort_keys=True, allow_nan=False)
        self.digest = hashlib.sha256(text.encode()).hexdigest()
        if path.exists() and not path.is_dir():
            raise SweepError(str(path), "exists and is not a folder")
        if path.exists() and any(path.iterdir()):
            known = {SPEC_FILE, PARTS_DIR, RESULTS_FILE, "report.html"}
            other = sorted(p.name for p in path.iterdir() if p.name not in known and not p.name.startswith("."))
            if other or not (path / SPEC_FILE).is_file():
                raise SweepError(str(path), f"holds files that are not a sweep's ({', '.join(other) or 'no sweep.json'}): "
                                            "choose another --out")
            old = json.loads((path / SPEC_FILE).read_text(encoding="utf-8"))
            if old.get("digest") != self.digest:
                if not fresh:
                    raise SweepError(str(path), "holds a different sweep: choose another --out, or --fresh to replace it")
            if fresh:
                self._clear()
        self.parts.mkdir(parents=True, exist_ok=True)
        for tmp in self.parts.glob(".*"):  # a chunk cut short by a kill
            tmp.unlink(missing_ok=True)
        from .io import atomic_write_text

        atomic_write_text(path / SPEC_FILE, json.dumps({"digest": self.digest, "spec": spec}, indent=1, allow_nan=False) + "\n")

    def _clear(self) -> None:
        for p in self.parts.glob("*") if self.parts.exists() else []:
            p.unlink()
        (self.path / RESULTS_FILE).unlink(missing_ok=True)
        (self.path / "report.html").unlink(missing_ok=True)

    def done(self) -> set[int]:
        import pyarrow.parquet as pq

        out: set[int] = set()
        for p in sorted(self.parts.glob("part-*.parquet")):
            out.update(pq.read_table(p, columns=["index"]).column("index").to_pylist())
        return out

    def write(self, table) -> None:
        import pyarrow.parquet as pq

        from .io import atomic_write

        first = table.column("index")[0].as_py()
        atomic_write(self.parts / f"part-{first:09d}.parquet", lambda fh: pq.write_table(table, fh))

    def finish(self):
        import pyarrow.parquet as pq

        from .io import atomic_write

        table = read_results(self.path, parts_only=True)
        atomic_write(self.path / RESULTS_FILE, lambda fh: pq.write_table(table, fh))
        return table


def read_results(path: str | pathlib.Path, parts_only: bool = False):
    """Every row of a sweep folder as one pyarrow.Table sorted by index (results.parquet when the
    sweep is complete, else the chunks written so far)."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    path = pathlib.Path(path)
    if not parts_only and (path / RESULTS_FILE).is_file():
        return pq.read_table(path / RESULTS_FILE)
    parts = sorted((path / PARTS_DIR).glob("part-*.parquet"))
    if not parts:
        raise SweepError(str(path), "holds no sweep results")
    table = pa.concat_tables([pq.read_table(p) for p in parts])
    table = table.take(pc.sort_indices(table, sort_keys=[("index", "ascending")]))
    idx = table.column("index").to_numpy()
    if len(idx) > 1 and np.any(idx[1:] == idx[:-1]):
        raise SweepError(str(path), "holds a row twice")  # cannot happen: chunks are disjoint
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
    import pyarrow as pa

    schema = _schema(sweep)
    variants = sweep.variants()
    store = _Store(pathlib.Path(out), sweep.spec(), fresh) if out is not None else None
    done = store.done() if store else set()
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
        table = run_sweep(sweep, out_dir, threads=args.threads, chunk_size=args.chunk, scheduler=args.scheduler,
                          progress=False if args.no_progress else None, fresh=args.fresh)
        _print_table_summary(table, time.perf_counter() - t0, out_dir)
        bad = [s for s in table.column("status").to_pylist() if s != "ok"]
        if bad:
            print(f"flexarm sweep: {len(bad)} of {table.num_rows} variants did not run to the end "
                  "(see the status and reason columns)", file=sys.stderr)
            return EXIT_STOPPED
        return EXIT_OK
    except ScenarioError as exc:
        print(f"flexarm sweep: invalid sweep: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except KeyboardInterrupt:
        sig = interrupted.get("signal", signal.SIGINT)
        print("flexarm sweep: interrupted; the chunks written so far are kept, rerun to resume", file=sys.stderr)
        return 128 + int(sig)
    except OSError as exc:
        print(f"flexarm sweep: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # noqa: BLE001 - a failed task or worker, reported in one line
        print(f"flexarm sweep: failed: {type(exc).__name__}: {exc}; the chunks written so far are kept", file=sys.stderr)
        return EXIT_FAILURE
    finally:
        signal.signal(signal.SIGTERM, old)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

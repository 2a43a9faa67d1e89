"""A run folder read back: the trace (``trace.csv`` or ``trace.parquet``) and ``summary.json`` as a
:class:`~flexarm.Result`.

The scenario comes from ``scenario.toml``/``scenario.json`` in the folder (``flexarm run`` writes
both), else the one given, else the built-in scenario the summary names, and then only when the trace
is that scenario's run (a folder of a run with overrides is refused, never read as the built-in). Any of the five command lines may have written the folder: they
share the trace columns and the summary figures (spec/CLI.md).
"""

from __future__ import annotations

import csv
import json
import math
import os
import pathlib
from typing import Any, Mapping

import numpy as np

from .scenario import Scenario, ScenarioError, builtin_scenarios, load_scenario
from .simulation import INTEGRATION_FIGURES, LINK_FIGURES, Result, Summary, simulate, trace_columns

__all__ = ["RunFolderError", "read_run", "read_trace", "read_trace_parquet"]

#: summary.json is refused above this size (a real one is a few kB).
MAX_SUMMARY_BYTES = 1 << 20
#: trace.csv (or trace.parquet) is refused above this size, before it is read (about a million samples of the
#: one-joint profile; analyze and report read it whole).
MAX_TRACE_BYTES = 256 << 20
#: The columns the analyses read: finite in a run that finished (status "ok").
_READ_COLUMNS = ("t", "q", "q_dot", "theta", "theta_dot", "elastic_torque")


class RunFolderError(ScenarioError):
    """A run folder that cannot be read: ``key`` names the folder or the file."""


def read_trace(path: pathlib.Path) -> dict[str, np.ndarray]:
    """The columns of a trace CSV (header, then one row per sample; nan/inf spelled as CLI.md says).
    It must be a regular file of its folder, not a link (spec/CLI.md "Paths and names")."""
    import io

    from .paths import PathError, open_inside

    try:
        with open_inside(path.parent, path.name, MAX_TRACE_BYTES, shown=str(path)) as raw, \
                io.TextIOWrapper(raw, encoding="utf-8", newline="") as fh:
            header = next(csv.reader(fh), None)
            if not header:
                raise RunFolderError(str(path), "has no header row")
            data = np.loadtxt(fh, delimiter=",", ndmin=2)
    except PathError as exc:
        rule = exc.rule + (" (keep fewer samples: sim.record_every)" if "larger than" in exc.rule else "")
        raise RunFolderError(exc.key, rule) from None
    except (UnicodeDecodeError, ValueError) as exc:
        raise RunFolderError(str(path), f"is not a trace CSV of numbers ({exc})") from None
    if data.size == 0:
        data = np.empty((0, len(header)))
    if data.shape[1] != len(header):
        raise RunFolderError(str(path), f"rows have {data.shape[1]} values for {len(header)} columns")
    return {name: data[:, j] for j, name in enumerate(header)}


def read_trace_parquet(path: pathlib.Path) -> dict[str, np.ndarray]:
    """The columns of a Parquet trace (``flexarm run --format parquet``): numeric columns, read as
    float64. A regular file of its folder, not a link, like trace.csv."""
    from .paths import PathError, open_inside

    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise RunFolderError(str(path), "is a Parquet trace, and reading it needs pyarrow, which is not installed "
                                        "(pip install pyarrow)") from None
    try:
        with open_inside(path.parent, path.name, MAX_TRACE_BYTES, shown=str(path)) as raw:
            table = pq.read_table(raw)
    except PathError as exc:
        rule = exc.rule + (" (keep fewer samples: sim.record_every)" if "larger than" in exc.rule else "")
        raise RunFolderError(exc.key, rule) from None
    except (pa.ArrowException, OSError, ValueError) as exc:
        raise RunFolderError(str(path), f"is not a Parquet trace ({type(exc).__name__}: {exc})") from None
    columns: dict[str, np.ndarray] = {}
    for name, col in zip(table.column_names, table.columns):
        if not (pa.types.is_floating(col.type) or pa.types.is_integer(col.type)):
            raise RunFolderError(str(path), f"{name}: must be a column of numbers (got {col.type})")
        if name in columns:
            raise RunFolderError(str(path), f"{name}: duplicate column")
        columns[name] = col.to_numpy().astype(float)  # nulls become nan
    if not columns:
        raise RunFolderError(str(path), "has no columns")
    return columns


def _trace_file(run_dir: pathlib.Path) -> pathlib.Path | None:
    """The folder's trace: trace.csv or trace.parquet (a folder holding both is refused)."""
    from .io import TRACE_FILES

    found = [run_dir / name for name in TRACE_FILES.values() if os.path.lexists(run_dir / name)]
    if len(found) > 1:
        raise RunFolderError(str(run_dir), "holds both trace.csv and trace.parquet; a run writes one of them, so "
                                           "which is this run's trace is not known: remove the other")
    return found[0] if found else None


def run_scenario(run_dir: pathlib.Path, summary: Mapping[str, Any], scenario: Any) -> tuple[Scenario, str]:
    """(folder, its summary, a scenario given or None) => the run's scenario and where it came from."""
    for name in ("scenario.toml", "scenario.json"):
        if scenario is None and (run_dir / name).is_symlink():
            raise RunFolderError(str(run_dir / name), "is a symbolic link; flexarm reads only the regular files "
                                                      "inside the folder, never a link that may lead out of it")
        if scenario is None and (run_dir / name).is_file():
            return load_scenario(run_dir / name), f"{name} in the run folder"
    if scenario is not None:
        sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        return sc, "given" if isinstance(scenario, Scenario) else f"--scenario {scenario}"
    name = summary.get("scenario")
    if isinstance(name, str) and name in builtin_scenarios():
        return load_scenario(name), f"the built-in scenario {name!r} (the run folder holds no scenario file)"
    raise RunFolderError(str(run_dir), "holds no scenario file and names no built-in scenario: pass --scenario")


def summary_object(d: Mapping[str, Any], sc: Scenario):
    """A :class:`~flexarm.Summary` from a summary.json mapping (figures it lacks become nan)."""
    fields = Summary.__dataclass_fields__
    kw = {k: (math.nan if d.get(k) is None and k not in ("status", "reason", "scenario") else d.get(k)) for k in fields
          if k != "warnings"}
    kw["elastic_frequency"] = sc.elastic_frequency
    if d.get("first_mode_frequency") is not None:  # a flexible link: its first mode on the hub
        kw["elastic_frequency"] = d["first_mode_frequency"]
    for k in LINK_FIGURES + INTEGRATION_FIGURES:
        kw[k] = d.get(k)
    kw["scenario"] = sc.name
    kw["warnings"] = tuple((w["key"], w["message"]) for w in d.get("warnings") or [] if isinstance(w, Mapping))
    for k in ("peak_deflection", "peak_elastic_torque", "saturation_fraction"):
        if kw.get(k) is None:
            kw[k] = math.nan
    return Summary(**kw)


def _check_summary_types(d: Mapping[str, Any], shown: str) -> None:
    """Each figure of summary.json a number or null, the texts strings, warnings a list of
    {key, message} objects: anything else is an error naming the field."""
    for k in Summary.__dataclass_fields__:
        v = d.get(k)
        if k in ("scenario", "status", "reason"):
            ok = v is None or isinstance(v, str)
            want = "a string"
        elif k == "warnings":
            ok = v is None or (isinstance(v, list) and all(isinstance(w, Mapping) and isinstance(w.get("key"), str)
                                                            and isinstance(w.get("message"), str) for w in v))
            want = "a list of {key, message} objects"
        else:
            ok = v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))
            want = "a number or null"
        if not ok:
            raise RunFolderError(shown, f"{k}: must be {want} (got {type(v).__name__})")


def read_run(run_dir: str | pathlib.Path, scenario: Any = None):
    """(run folder, optional scenario) => (Result, its summary mapping, where the scenario came from).

    The trace must fit the scenario: as many samples as its steps (or fewer, for a stopped run).
    """
    run_dir = pathlib.Path(run_dir)
    trace_path, summary_path = _trace_file(run_dir), run_dir / "summary.json"
    if trace_path is None or not summary_path.is_file():
        raise RunFolderError(str(run_dir), "is not a run folder (needs trace.csv or trace.parquet, and summary.json)")
    from .paths import PathError, read_inside

    try:
        summary = json.loads(read_inside(run_dir, summary_path.name, MAX_SUMMARY_BYTES, str(summary_path)).decode("utf-8"))
    except PathError as exc:
        raise RunFolderError(exc.key, exc.rule) from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise RunFolderError(str(summary_path), f"is not valid JSON: {exc}") from None
    if not isinstance(summary, dict):
        raise RunFolderError(str(summary_path), "is not a JSON object")
    _check_summary_types(summary, str(summary_path))
    columns = read_trace_parquet(trace_path) if trace_path.suffix == ".parquet" else read_trace(trace_path)
    sc, source = run_scenario(run_dir, summary, scenario)
    rows = len(columns.get("t", ()))
    steps = summary.get("steps")
    every = sc.sim.record_every
    expect = sc.sim.steps // every + 1 + (1 if sc.sim.steps % every else 0)
    if (not isinstance(steps, int) or (every == 1 and steps + 1 != rows)
            or (summary.get("status") == "ok" and (steps != sc.sim.steps or rows != expect))):
        raise RunFolderError(str(run_dir), f"its trace ({rows} samples) does not fit the scenario ({source}: "
                                           f"{sc.sim.steps} steps): pass the run's scenario with --scenario")
    _check_columns(trace_path, columns, sc, summary, source)
    result = Result(scenario=sc, columns=columns, summary=summary_object(summary, sc))
    if source.startswith("the built-in scenario"):
        _check_same_run(run_dir, result, source)
    _check_elastic_torque(trace_path, columns, sc, source)
    return result, summary, source


def _check_same_run(run_dir: pathlib.Path, result, source: str) -> None:
    """A folder without its scenario (another CLI's, or an older flexarm's) is read with the built-in
    scenario its summary names only when the trace is that scenario's run: a run with ``--set``
    overrides is refused, never described as the built-in."""
    ref = simulate(result.scenario)
    n = min(len(ref), len(result))
    for c in [c for c in ref.columns if c in ("q", "theta", "J_hat", "b_hat") or c.startswith(("q_", "theta_"))]:
        if c not in result.columns:
            raise RunFolderError(str(run_dir), f"its trace lacks the column {c} of {source}: pass the run's "
                                               "scenario with --scenario")
        d = float(np.max(np.abs(result.columns[c][:n] - ref.columns[c][:n]))) if n else 0.0
        if not d <= 1e-9:
            raise RunFolderError(str(run_dir), f"its trace is not the run of {source}: {c} differs by {d:.3g}; "
                                               "pass the run's scenario with --scenario")


def _check_columns(path: pathlib.Path, columns: Mapping[str, np.ndarray], sc: Scenario, summary: Mapping[str, Any],
                   source: str) -> None:
    """The trace has exactly the columns a run of its scenario writes, in order; its t the
    run's sample times (t_0, t_e, t_2e, ..., rising, finite); and in a run that finished, the
    columns the analyses read are finite. Else an error naming the file and the column."""
    want, _ = trace_columns(sc)
    have = list(columns)
    if have != want:
        missing = [c for c in want if c not in columns]
        extra = [c for c in have if c not in want]
        what = (f"lacks the column {missing[0]}" if missing else f"has a column {extra[0]!r} no run writes" if extra
                else "has its columns in another order")
        raise RunFolderError(str(path), f"{what} (a run of the scenario from {source} writes {len(want)} columns: "
                                        f"{', '.join(want[:8])}{', ...' if len(want) > 8 else ''})")
    t = columns["t"]
    if len(t):
        every, dt, n = sc.sim.record_every, sc.sim.dt, sc.sim.steps
        k = np.minimum(np.arange(len(t)) * every, n).astype(float)
        expect = k * dt
        tol = 1e-9 * max(1.0, sc.sim.t_final)
        bad = ~(np.abs(t - expect) <= tol)
        if summary.get("status") != "ok" and len(t) > 1:
            bad[-1] = not (t[-1] > t[-2] and t[-1] <= sc.sim.t_final + tol)  # a stopped run's last sample
        if bad.any():
            i = int(np.argmax(bad))
            raise RunFolderError(str(path), f"column t: sample {i} is t = {float(t[i])!r}, not the run's sample time "
                                            f"{expect[i]:.17g} s (t rises by sim.dt x sim.record_every = "
                                            f"{dt * every:g} s)")
    if summary.get("status") == "ok":
        for c in _READ_COLUMNS:
            if c in columns and not np.isfinite(columns[c]).all():
                i = int(np.argmax(~np.isfinite(columns[c])))
                raise RunFolderError(str(path), f"column {c}: sample {i} is {float(columns[c][i])!r} in a run that "
                                                f"finished (status ok)")


def _elastic_torque_laws(sc: Scenario) -> list[tuple[str, str, str, str, str, float, float]]:
    """(elastic torque, q, q_dot, theta, theta_dot, K, D) of each spring whose torque the trace
    records: tau_s = K (theta - q) + D (theta' - q') of a linear joint (the one-joint plant, each
    joint of an arm, a link's elastic drive). A link on a rigid drive records its root moment instead
    (EI w''(0)): (elastic_torque, root_curvature, EI)."""
    kind = sc.plant.kind
    if kind == "flexible_joint_1" or (kind == "flexible_link" and sc.plant.drive == "elastic"):
        return [("elastic_torque", "q", "q_dot", "theta", "theta_dot", sc.plant.stiffness, sc.plant.joint_damping)]
    if kind == "flexible_link":
        return [("elastic_torque", "root_curvature", "", "", "", sc.plant.beam_EI, 0.0)]
    K, D = tuple(sc.arm.stiffness), tuple(sc.arm.joint_damping)
    laws = []
    for j in range(1, len(K) + 1):
        d = D[j - 1] if len(D) == len(K) else 0.0 if not D else math.nan
        laws.append((f"elastic_torque_{j}", f"q_{j}", f"q_dot_{j}", f"theta_{j}", f"theta_dot_{j}", K[j - 1], d))
    return laws


def _check_elastic_torque(path: pathlib.Path, columns: Mapping[str, np.ndarray], sc: Scenario, source: str) -> None:
    """Each elastic-torque column is what its scenario's spring law makes of the trace's own
    positions and velocities (:func:`_elastic_torque_laws`), to 1e-9 of the terms' size: a column
    altered to other finite values is refused, naming it and the first sample that breaks the law.
    Samples where a term is not finite (a run that diverged) are not compared."""
    for tau, a, ad, b, bd, k, d in _elastic_torque_laws(sc):
        if tau not in columns or a not in columns or not math.isfinite(k) or not math.isfinite(d):
            continue
        with np.errstate(all="ignore"):
            if b:
                spring, damper = k * (columns[b] - columns[a]), d * (columns[bd] - columns[ad])
                law = f"{k:g} x ({b} - {a})" + (f" + {d:g} x ({bd} - {ad})" if d else "")
            else:
                spring, damper = k * columns[a], np.zeros_like(columns[a])
                law = f"{k:g} x {a}"
            want = spring + damper
            have = columns[tau]
            ok = np.abs(have - want) <= 1e-9 * (np.abs(spring) + np.abs(damper) + np.abs(have)) + 1e-300
            ok |= ~np.isfinite(want)
        if not ok.all():
            i = int(np.argmax(~ok))
            raise RunFolderError(str(path), f"column {tau}: sample {i} is {float(have[i])!r}, not the elastic torque "
                                            f"{law} = {float(want[i])!r} N·m of the trace's own columns and the scenario "
                                            f"({source}); pass the run's scenario with --scenario")

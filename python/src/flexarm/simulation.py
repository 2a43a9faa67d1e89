"""simulate: run a scenario on the C++ core and get numpy arrays, a summary, CSV and plots."""

from __future__ import annotations

import json
import math
import pathlib
from dataclasses import asdict, dataclass
from typing import Any, Callable, Mapping

import numpy as np

from . import _core
from .scenario import Scenario, ScenarioError, load_scenario

__all__ = ["Summary", "Result", "simulate", "SEED_COLUMNS", "PROFILE_COLUMNS", "MAX_TRACE_VALUES", "trace_columns",
           "trace_rows", "check_run"]

#: The columns the lesson's labs write, first in every trace CSV.
SEED_COLUMNS = ("t", "q", "q_ref", "theta", "J_hat", "b_hat", "error")
#: Every trace column of a one-joint-profile run, in CSV order (spec/CLI.md).
PROFILE_COLUMNS = tuple(_core.profile_columns())


#: The summary figures only a flexible-link run has (first_mode_frequency: an arm run too).
LINK_FIGURES = ("first_mode_frequency", "composite_index", "cost_error", "cost_modal", "cost_modal_rate", "cost_effort",
                "peak_tip_deflection", "omitted_energy_peak", "omitted_energy_mean", "tip_mass_hat_final", "tip_mass_error")
#: The step-size history only a run with sim.integrator = dopri5 has.
INTEGRATION_FIGURES = ("accepted_steps", "rejected_steps", "min_step", "max_step", "median_step", "derivative_evaluations")


@dataclass(frozen=True)
class Summary:
    """The figures of one run (spec/SEMANTICS.md "Outputs")."""

    scenario: str
    status: str  #: "ok", "diverged", "deflection_limit", "elastic_torque_limit" or "velocity_limit"
    reason: str
    stop_time: float  #: [s] time of the failing sample, or t_final
    steps: int  #: RK4 steps completed = samples - 1
    rms_error: float  #: [rad] sqrt(mean e_k²) over the samples
    max_abs_error: float  #: [rad]
    J_hat_final: float  #: [kg·m²]
    b_hat_final: float  #: [N·m·s/rad]
    q_final: float
    q_dot_final: float
    theta_final: float
    theta_dot_final: float
    peak_deflection: float  #: max |theta - q| over the samples [rad]
    peak_elastic_torque: float  #: max |tau_s| over the samples [N·m]
    saturation_fraction: float  #: share of the samples whose command saturated
    elastic_frequency: float  #: omega_e [rad/s]; a flexible link's or an arm's: its first_mode_frequency
    warnings: tuple = ()  #: (key, message) of each advisory finding (a sample period too slow, ...)
    # plant.kind = "flexible_link" only (None otherwise; docs/flexible_link.md "The composite index"):
    first_mode_frequency: float | None = None  #: lowest non-zero frequency of the simulated link on its hub (with plant.drive = elastic, of motor, joint and link); an arm's lowest elastic mode at q0, links and motors free, without gravity's stiffness [rad/s]
    composite_index: float | None = None  #: J_c = cost_error + cost_modal + cost_modal_rate + cost_effort
    cost_error: float | None = None  #: int Q_q e^2 dt
    cost_modal: float | None = None  #: int eta^T Q_eta eta dt, Q_eta = link.cost_modal diag(omega_i^2)
    cost_modal_rate: float | None = None  #: int eta_dot^T Q_d eta_dot dt, Q_d = link.cost_modal_rate I
    cost_effort: float | None = None  #: int R u^2 dt, u the applied hub torque
    peak_tip_deflection: float | None = None  #: max |w(L)| [m]
    omitted_energy_peak: float | None = None  #: max energy of the plant's modes above link.design_modes [J]
    omitted_energy_mean: float | None = None  #: its mean over the samples [J]
    tip_mass_hat_final: float | None = None  #: link.payload = estimate: the tip-mass estimate at the end [kg]
    tip_mass_error: float | None = None  #: and its error against plant.tip_mass [kg]
    # sim.integrator = "dopri5" only (None otherwise; spec/SEMANTICS.md "Integration"):
    accepted_steps: int | None = None  #: steps the error control accepted
    rejected_steps: int | None = None  #: and rejected
    min_step: float | None = None  #: smallest accepted step [s]
    max_step: float | None = None  #: largest accepted step [s]
    median_step: float | None = None  #: median accepted step [s]
    derivative_evaluations: int | None = None  #: evaluations of the closed loop's derivative, the output grid's included

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: a non-finite figure (a diverged run's RMS, say) becomes None."""
        out = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in asdict(self).items()
               if not (k in LINK_FIGURES + INTEGRATION_FIGURES and v is None)}
        out["warnings"] = [{"key": k, "message": m} for k, m in self.warnings]
        return {**out, "implementation": "python"}


@dataclass(frozen=True)
class Result:
    """A run: its scenario, the trace (one numpy array per column, one entry per sample) and summary.

    Columns are attributes: ``result.t``, ``result.q``, ``result.q_ref``, ``result.theta``,
    ``result.J_hat``, ``result.b_hat``, ``result.error``, ``result.q_dot``, ``result.theta_dot``,
    ``result.filtered_error``, ``result.elastic_torque``, ``result.desired_torque``,
    ``result.motor_torque``, and the columns options add (``applied_torque``, ``saturated``,
    ``q_measured``, ``d_link``, ...); ``result.deflection`` is ``theta - q``.
    """

    scenario: Scenario
    columns: dict[str, np.ndarray]
    summary: Summary

    def __getattr__(self, name: str) -> np.ndarray:
        columns = self.__dict__.get("columns", {})
        if name in columns:
            return columns[name]
        raise AttributeError(name)

    @property
    def deflection(self) -> np.ndarray:
        """theta - q [rad]."""
        return self.columns["theta"] - self.columns["q"]

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self.__dict__.get("columns", {})))

    def __len__(self) -> int:
        return len(self.columns["t"])

    def table(self) -> np.ndarray:
        """All columns as one (samples × columns) array in CSV order."""
        return np.column_stack([self.columns[c] for c in self.columns])

    @property
    def units(self) -> dict[str, str]:
        """``{column: unit}`` of every trace column (``"t": "s"``, ``"q": "rad"``, ...; ``"1"``: dimensionless)."""
        from .units import trace_units

        return trace_units(self.columns)

    def to_pandas(self):
        """The trace as a pandas DataFrame: indexed by ``t`` [s], one column per signal, the units in
        ``df.attrs["units"]`` (``{"t": "s", "q": "rad", ...}``). Needs pandas."""
        from .io import optional_module

        pd = optional_module("pandas", "Result.to_pandas()")
        units = self.units
        df = pd.DataFrame({c: v for c, v in self.columns.items() if c != "t"},
                          index=pd.Index(self.columns["t"], name="t"))
        df.attrs["units"] = units
        df.attrs["scenario"] = self.scenario.name
        return df

    def to_xarray(self):
        """The trace as an xarray Dataset: coordinate ``t``, one variable per signal, each with its
        unit in ``attrs["units"]`` (the coordinate's too). Needs xarray."""
        from .io import optional_module

        xr = optional_module("xarray", "Result.to_xarray()")
        units = self.units
        data = {c: ("t", v, {"units": units[c]}) for c, v in self.columns.items() if c != "t"}
        return xr.Dataset(data, coords={"t": ("t", self.columns["t"], {"units": units["t"]})},
                          attrs={"scenario": self.scenario.name})

    def write_csv(self, path: str | pathlib.Path) -> pathlib.Path:
        from .io import write_trace_csv

        return write_trace_csv(self, path)

    def write_parquet(self, path: str | pathlib.Path) -> pathlib.Path:
        """The trace as Parquet at ``path`` (written atomically): one float64 column per signal, each
        field's unit in its metadata (``unit``) and all of them in the file's (``flexarm.units``,
        JSON). Needs pyarrow."""
        from .io import write_trace_parquet

        return write_trace_parquet(self, path)

    def write_summary(self, path: str | pathlib.Path) -> pathlib.Path:
        from .io import atomic_write_text

        return atomic_write_text(path, json.dumps(self.summary.to_dict(), indent=2, allow_nan=False) + "\n")

    def plot(self, out_dir: str | pathlib.Path | None = None):
        """The overview figure; with ``out_dir``, also write the PNG plots there (returns their paths)."""
        from . import plots

        if out_dir is None:
            return plots.overview_figure(self)
        return plots.save_plots(self, out_dir)


#: The most values (samples x columns) a run's trace may hold: 10,000,001 samples of the 13 columns
#: of the one-joint profile, about 1.04 GB of doubles (spec/CLI.md "Reading input", step limit).
MAX_TRACE_VALUES = 10_000_001 * 13


def trace_rows(scenario: Scenario) -> int:
    """The samples a run of ``scenario`` keeps: t_0, t_e, t_2e, ... and t_N (e = sim.record_every)."""
    n, every = scenario.sim.steps, scenario.sim.record_every
    return n // every + 1 + (1 if n % every else 0)


def _core_call(fn: Callable, *args: Any) -> Any:
    try:
        return fn(*args)
    except ValueError as e:  # a rule checked when the run starts (the link's sim.dt, link.design_modes, ...)
        key, sep, rule = str(e).partition(": ")
        if sep and key and " " not in key:
            raise ScenarioError(key, rule) from None
        raise


def trace_columns(scenario: Scenario) -> tuple[list[str], dict]:
    """The trace columns of a run of ``scenario`` and its summary figures after one step (one
    controller sample), from a run that short: every rule the model checks when it is built (an arm's per-joint lists, ...) is
    checked too. An arm's URDF file is checked first (:func:`flexarm.urdf.check_urdf`)."""
    if scenario.plant.kind == "flexible_joint":
        from . import arm  # imported, it hands the core the arm's simulator
        from .urdf import check_urdf

        arm.require()
        check_urdf(scenario.arm.urdf, scenario.arm.locked_joints)
    d = scenario.to_dict()
    dt = scenario.sim.dt
    steps = max(1, round(scenario.controller.sample_period / dt))  # one controller sample at least
    d["sim"] = dict(d["sim"], t_final=min(scenario.sim.t_final, steps * dt), record_every=1)
    if scenario.plant.kind != "flexible_joint":
        names, _, summary, _ = _core_call(_core.simulate, d)
        return list(names), dict(summary)
    from .urdf import console_captured

    try:
        with console_captured() as console:
            names, _, summary, _ = _core_call(_core.simulate, d)
    except ScenarioError as exc:
        if console and exc.key == "arm.urdf":  # what the URDF parser said, in the one line
            raise ScenarioError(exc.key, f"{exc.rule} (the URDF parser: {console[0]})") from None
        raise
    return list(names), dict(summary)


def check_run(scenario: Scenario) -> tuple[list[str], dict]:
    """What a run checks before it allocates (spec/CLI.md): the URDF of an arm, the rules of its
    model, and the size of its trace with its real columns (at most :data:`MAX_TRACE_VALUES`
    values). Returns :func:`trace_columns`."""
    names, summary = trace_columns(scenario)
    rows, cols = trace_rows(scenario), len(names)
    if rows * cols > MAX_TRACE_VALUES:
        every = scenario.sim.record_every
        need = -(-rows * cols * every // MAX_TRACE_VALUES) + 1
        raise ScenarioError("sim.t_final", f"the trace would hold {rows:,} samples of {cols} columns "
                                           f"({rows * cols * 8 / 1e9:.3g} GB); at most {MAX_TRACE_VALUES:,} values "
                                           f"are recorded: shorten sim.t_final, raise sim.dt or keep every k-th "
                                           f"sample with sim.record_every = {need}")
    return names, summary


def _result(scenario: Scenario, out: tuple) -> Result:
    names, columns, s, warnings = out
    we = s["first_mode_frequency"] if "first_mode_frequency" in s else scenario.elastic_frequency
    summary = Summary(scenario=scenario.name, elastic_frequency=we, warnings=tuple(tuple(w) for w in warnings), **s)
    return Result(scenario=scenario, columns={n: columns[n] for n in names}, summary=summary)


#: The plant kinds a controller of your own runs with: the sampled loops of the one joint, the
#: flexible link and the n-joint arm.
OWN_CONTROLLER_KINDS = ("flexible_joint_1", "flexible_link", "flexible_joint")

_CALL = "controller(t, measurement, reference, state)"


def _real(value: Any, what: str, t: float) -> float:
    """``value`` as a float when it is a real number (int, float, a numpy number or 0-d array); a
    string, bool, None or anything else is a TypeError naming ``what``."""
    v = value
    if isinstance(v, np.ndarray) and v.shape == ():
        v = v[()]
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise TypeError(f"{_CALL}: {what} must be a real number (got {value!r} of type {type(value).__name__} "
                        f"at t = {t:.17g} s)")
    return float(v)


def _vector(value: Any, what: str, n: int, t: float) -> list[float]:
    """``value`` as n floats when it is a sequence or array of n real numbers (shape (n,)); other
    entries are a TypeError, another shape a ValueError, each naming ``what``, its shape and t."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError):  # a ragged nesting: no shape
        raise ValueError(f"{_CALL}: {what} must be an array of shape ({n},), one entry per joint (got {value!r} "
                         f"at t = {t:.17g} s)") from None
    if a.dtype.kind not in "iuf":
        raise TypeError(f"{_CALL}: {what} must hold {n} real numbers, one per joint (got {type(value).__name__} of "
                        f"dtype {a.dtype} at t = {t:.17g} s)")
    if a.shape != (n,):
        raise ValueError(f"{_CALL}: {what} must have shape ({n},), one entry per joint (got shape {a.shape} "
                         f"at t = {t:.17g} s)")
    return [float(x) for x in a]


def _finite(u: list[float], t: float) -> None:
    """A command no motor can give is refused, not integrated into a diverged run."""
    for j, v in enumerate(u):
        if not math.isfinite(v):
            what = "u" if len(u) == 1 else f"u[{j}]"
            raise ValueError(f"{_CALL}: {what} must be a finite number (got {v!r} at t = {t:.17g} s)")


def _run_own_controller(scenario: Scenario, controller: Callable) -> tuple:
    """The sampled loop with a Python controller: the plant integrates in C++ between samples.

    The one joint and the flexible link hand the law scalars (``measurement`` =
    ``[q, q_dot, theta, theta_dot]``, ``reference`` = ``[q_d, q_d', q_d'']``, ``u`` a number); the
    n-joint arm numpy arrays of shape (4, n) and (3, n), one row per signal, and ``u`` of shape (n,)."""
    if scenario.plant.kind == "flexible_joint":
        from . import arm  # imported, it hands the core the arm's loop

        arm.require()
    run = _core_call(_core.SampledRun, scenario.to_dict())
    n = run.joints()
    per_joint = scenario.plant.kind == "flexible_joint"
    estimates = run.estimate_names()
    state: Any = None
    nan = math.nan
    while not run.done():
        t = run.time()
        if per_joint:
            meas, ref = np.reshape(run.measurement(), (4, n)), np.reshape(run.reference(), (3, n))
        else:
            meas, ref = run.measurement(), run.reference()
        out = controller(t, meas, ref, state)
        if not isinstance(out, (tuple, list)) or len(out) != 2:
            raise TypeError(f"{_CALL} must return (u, state) (got {type(out).__name__} at t = {t:.17g} s)")
        u, state = out
        fe, td, est = [nan] * n, [nan] * n, [nan] * len(estimates)
        if isinstance(state, Mapping):
            if per_joint:
                if "filtered_error" in state:
                    fe = _vector(state["filtered_error"], "state['filtered_error']", n, t)
                if "desired_torque" in state:
                    td = _vector(state["desired_torque"], "state['desired_torque']", n, t)
                if "estimates" in state:
                    est = _vector(state["estimates"], "state['estimates']", len(estimates), t)
            else:
                fe, td = ([_real(state[k], f"state[{k!r}]", t)] if k in state else [nan]
                          for k in ("filtered_error", "desired_torque"))
                est = [_real(state[k], f"state[{k!r}]", t) if k in state else nan for k in estimates]
        u = _vector(u, "u", n, t) if per_joint else [_real(u, "u", t)]
        _finite(u, t)
        run.advance(u, fe, td, est)
    return run.finish()


def simulate(scenario: Scenario | str | pathlib.Path | None = None, *, controller: Callable | None = None,
             **overrides: Any) -> Result:
    """Simulate a scenario (a :class:`Scenario`, a file or built-in name, or None for the benchmark).

    Keyword overrides use ``__`` for the dot: ``simulate(plant__stiffness=10)``.

    ``controller``: your own control law, ``controller(t, measurement, reference, state) -> (u, state)``,
    called once per controller sample (the scenario must set ``controller.sample_period > 0``), for
    every plant kind. ``measurement`` is ``[q, q_dot, theta, theta_dot]`` as the sensors give it (the
    measurement the built-in law would see: noise, quantization, filtered velocities; a flexible
    link's hub, or tip with ``link.measurement = tip``, and its motor), ``reference`` is
    ``[q_d, q_d', q_d'']`` (a link's shaped and prefiltered command), ``state`` is what your last call
    returned (None at first). ``u`` is held (zero-order hold), delayed and saturated as the scenario
    says (a link's hub torque with a rigid drive, its motor's with an elastic one). When ``state`` is
    a mapping, its ``J_hat``, ``b_hat``, ``filtered_error`` and ``desired_torque`` entries are
    recorded in the trace. For the n-joint arm (plant.kind = flexible_joint) ``measurement`` and
    ``reference`` are numpy arrays of shape (4, n) and (3, n), one row per signal, ``u`` has shape
    (n,), and the recorded entries are ``filtered_error`` and ``desired_torque`` (n each) and
    ``estimates`` (the 11 n of ``arm.initial_estimates``' order).
    """
    if not isinstance(scenario, Scenario) or overrides:
        base = scenario.to_dict() if isinstance(scenario, Scenario) else scenario
        scenario = load_scenario(base, {k.replace("__", "."): v for k, v in overrides.items()})
    if controller is not None:
        if not callable(controller):
            raise TypeError(f"controller must be a function {_CALL} -> (u, state) (got {type(controller).__name__})")
        if scenario.plant.kind not in OWN_CONTROLLER_KINDS:
            raise ScenarioError("plant.kind", f"a controller of your own runs with plant.kind = "
                                              f"{', '.join(OWN_CONTROLLER_KINDS)} (this scenario's plant is "
                                              f"{scenario.plant.kind})")
        if not scenario.sampled:
            raise ScenarioError("controller.sample_period", "must be > 0 for a controller of your own (it runs sampled)")
        check_run(scenario)
        return _result(scenario, _run_own_controller(scenario, controller))
    check_run(scenario)
    return _result(scenario, _core_call(_core.simulate, scenario.to_dict()))

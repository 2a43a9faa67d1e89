"""Analyses of a run: what an engineer checks before trusting the adaptive controller (docs/analysis.md).

    >>> import flexarm.analysis as fa
    >>> a = fa.analyze("benchmark")          # a Result, a Scenario, a built-in name or a file
    >>> round(a.elastic_frequency, 2)
    30.24
    >>> a.bounds.lesson_holds                # the lesson's pointwise radius of Problem 3
    False
    >>> a.bounds.mean_square_holds and a.bounds.pointwise_holds
    True

Each part is one dataclass: the bandwidth-separation checks (``a.bandwidth``), the RK4 step-size
stability of the linearised closed loop (``a.step``), the Lyapunov function and its identity
(``a.lyapunov``), the ultimate bounds of Problem 3 (``a.bounds``), the excitation of the regressor
(``a.excitation``) and the warnings (``a.warnings``). ``a.to_dict()`` is JSON-ready, ``a.report()``
is the text report, ``a.plot(out_dir)`` writes the figures.

Command line: ``flexarm analyze [SCENARIO] [--set KEY=VALUE ...] [--t0 S] [--window S]
[--out DIR] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
from typing import Any, Mapping, Sequence

import numpy as np

from .io import atomic_write, atomic_write_text
# The façade: the per-kind analyses, their numerics and types, importable from here as before.
from .joint_analysis import (DAMPING_MARGINAL, SAMPLES_PER_ELASTIC_PERIOD, SEPARATION_MARGINAL,  # noqa: F401
                             SEPARATION_OK, STEPS_PER_ELASTIC_PERIOD, Analysis, Check, Excitation, Lyapunov,
                             StepStability, UltimateBounds, analyze_joint)
from .linear import LOCUS_KEYS, locus_figure, margin_label, margins_lines  # noqa: F401
from .linear import margins_or_reason as loop_margins  # noqa: F401
from .link import analyze_link
from .numerics import (closed_loop_jacobian, default_window, elastic_frequency, gram_closed_form,  # noqa: F401
                       gram_windowed, plant_jacobian, reference_derivatives, regressor, rk4_amplification,
                       rk4_step_limit)
from .paths import PathError, check_output_file
from .rundir import RunFolderError, read_run
from .scenario import Scenario, ScenarioError, load_scenario, parse_override
from .simulation import Result, simulate

__all__ = [
    "Analysis", "Check", "StepStability", "Lyapunov", "UltimateBounds", "Excitation", "analyze",
    "elastic_frequency", "rk4_amplification", "rk4_step_limit", "closed_loop_jacobian", "reference_derivatives",
    "regressor", "gram_closed_form", "gram_windowed", "main",
]

#: The most samples the step-size check linearises (``analyze(points=...)``, ``--points``).
MAX_POINTS = 10_000


def _supported(sc: Scenario) -> Scenario:
    """Every plant kind is analysed: the one joint, the flexible link and the n-joint arm (which needs Pinocchio)."""
    if sc.plant.kind == "flexible_joint":
        from .arm import require

        require()
    return sc


def _as_result(source: Any, overrides: Mapping[str, Any] | None, scenario: Any = None) -> Result:
    """The run to analyse. The analyses differentiate the trace, so they need every sample: a
    scenario is simulated with sim.record_every = 1, and a thinned Result is refused. A run folder
    (any CLI's trace.csv and summary.json) is read back and checked against its scenario."""
    every = {"sim.record_every": 1}
    if isinstance(source, (str, pathlib.Path)) and pathlib.Path(source).is_dir():
        if overrides:
            raise ScenarioError("--set", "applies to a scenario, not to a run folder (pass the run's scenario with --scenario)")
        return _from_run_folder(pathlib.Path(source), scenario)
    if scenario is not None:
        raise ScenarioError("--scenario", "is for run folders; give the scenario itself as the source")
    if isinstance(source, Result):
        _supported(source.scenario)
        if overrides:
            return simulate(source.scenario.with_overrides({**dict(overrides), **every}))
        if source.scenario.sim.record_every != 1:
            raise ScenarioError("sim.record_every", "analyze needs every sample of the run (got a trace that keeps "
                                f"every {source.scenario.sim.record_every}th); simulate it with sim.record_every = 1")
        return source
    if isinstance(source, Scenario):
        return simulate(_supported(source.with_overrides({**dict(overrides or {}), **every})))
    return simulate(_supported(load_scenario(source, {**dict(overrides or {}), **every})))


def _from_run_folder(folder: pathlib.Path, scenario: Any) -> Result:
    result, _, source = read_run(folder, scenario)
    sc = _supported(result.scenario)
    if sc.sim.record_every != 1:
        raise RunFolderError(str(folder), "its trace keeps every "
                             f"{sc.sim.record_every}th sample; analyze needs every sample (sim.record_every = 1)")
    need = ("t", "q", "q_dot", "theta", "theta_dot", "J_hat", "b_hat", "error", "elastic_torque", "desired_torque")
    if sc.plant.kind == "flexible_link":  # the link's analyses read the hub's columns
        need = ("t", "q", "J_hat", "b_hat", "error")
    arm = sc.plant.kind == "flexible_joint"
    if arm:  # the arm's read every joint's state and the estimates
        from .arm import estimate_names, joint_names

        n = len(joint_names(sc.arm.urdf, sc.arm.locked_joints))
        need = ("t", *[f"{g}_{j + 1}" for g in ("q", "q_dot", "theta", "theta_dot") for j in range(n)], *estimate_names(n))
    missing = [c for c in need if c not in result.columns]
    if missing:
        raise RunFolderError(str(folder / "trace.csv"), f"lacks the columns {', '.join(missing)}")
    # The trace must be the scenario's run: the same samples, within the five implementations' agreement
    # (the goldens' trace tolerance), in every column the analyses read.
    ref = simulate(sc)
    n = min(len(ref), len(result))
    read = need[1:] if arm else ("q", "theta", "J_hat", "b_hat", "q_dot", "theta_dot", "elastic_torque")
    for c in [c for c in read if c in ref.columns and c in result.columns]:
        diff = np.abs(result.columns[c][:n] - ref.columns[c][:n])
        bad = ~(diff <= 1e-9)
        if bad.any():
            i = int(np.argmax(bad))
            trace = next((folder / f for f in ("trace.csv", "trace.parquet") if (folder / f).is_file()), folder)
            raise RunFolderError(str(trace), f"its trace is not the run of the scenario ({source}): column {c}: "
                                 f"sample {i} differs by {float(diff[i]):.3g}; pass the run's scenario with --scenario")
    return result


def analyze(source: Result | Scenario | str | pathlib.Path | Mapping[str, Any] | None = None, *,
            overrides: Mapping[str, Any] | None = None, t0: float = 2.0, window: float | None = None,
            points: int = 41, scenario: Any = None) -> Analysis:
    """Analyse a run (a :class:`Result`, or a run folder any flexarm CLI wrote) or simulate a scenario
    first (a Scenario, name, file, mapping, None).

    ``scenario``: for a run folder without a scenario file, the scenario it was run from (default:
    the built-in scenario its summary names);

    ``t0``: the transient skipped by the pointwise radii and the excitation verdict [s];
    ``window``: the Gram-matrix window W [s] (default: the reference's longest period);
    ``points``: how many samples along the run are linearised for the step-size check.
    """
    # before anything runs or is read
    if not isinstance(points, int) or isinstance(points, bool) or points < 1:
        raise ScenarioError("points", f"must be an integer >= 1 (got {points})")
    if points > MAX_POINTS:
        raise ScenarioError("points", f"must be at most {MAX_POINTS:,} (each point is one linearisation; got {points:,})")
    result = _as_result(source, overrides, scenario)
    sc = result.scenario
    if sc.plant.kind == "flexible_link":  # the link's own analyses (flexarm.link); t0 and window are the joint's
        with np.errstate(all="ignore"):
            return analyze_link(result)
    if sc.plant.kind == "flexible_joint":  # the arm's (flexarm.arm_analysis): linear analysis and the frozen loop
        from .arm_analysis import analyze_arm

        with np.errstate(all="ignore"):
            return analyze_arm(result, points)
    if not (isinstance(t0, (int, float)) and math.isfinite(t0) and 0 <= t0 < sc.sim.t_final):
        raise ScenarioError("t0", f"must be in [0, t_final = {sc.sim.t_final:g}) (got {t0})")
    if window is not None and not (isinstance(window, (int, float)) and 0 < window <= sc.sim.t_final):
        raise ScenarioError("window", f"must be in (0, t_final = {sc.sim.t_final:g}] (got {window})")
    if len(result) < 3:
        raise ScenarioError("sim.t_final", "the run has fewer than 3 samples")
    t_end = float(result.t[-1])  # a stopped run ends before t_final
    if not t0 < t_end:
        raise ScenarioError("t0", f"must be before the run's last sample, t = {t_end:g} s, for the bounds after "
                                  f"it (got {t0:g}; the run {result.summary.status})")
    with np.errstate(all="ignore"):  # a diverged run's trace overflows; its figures become inf/nan
        return analyze_joint(result, float(t0), window, points)


def save_plots(a: Analysis, out_dir: str | pathlib.Path) -> list[pathlib.Path]:
    """Write the analysis figures as PNG files into ``out_dir``; returns their paths (each kind's ``plot``)."""
    return a.plot(out_dir)


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------

class _Parser(argparse.ArgumentParser):
    def error(self, message):  # usage errors exit 2, as everywhere in flexarm
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="flexarm analyze",
                 description="Analyse a scenario: bandwidth separation, RK4 step-size stability, Lyapunov identity, "
                             "the ultimate bounds of Problem 3, excitation, loop margins; a flexible link's modes; an "
                             "n-joint arm's linear analysis (docs/analysis.md).")
    ap.add_argument("scenario", nargs="?", default=None,
                    help="built-in name, .toml/.json file, or a run folder (trace.csv or trace.parquet, and "
                         "summary.json) (default: benchmark)")
    ap.add_argument("--scenario", dest="run_scenario", default=None, metavar="SCENARIO",
                    help="for a run folder without a scenario file: the scenario it was run from")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="override a scenario key, e.g. --set plant.stiffness=10 (repeatable)")
    ap.add_argument("--t0", type=float, default=2.0, help="transient skipped by the pointwise radii [s] (default 2)")
    ap.add_argument("--window", type=float, default=None, help="Gram-matrix window W [s]")
    ap.add_argument("--points", type=int, default=41, help="samples linearised for the step-size check")
    ap.add_argument("--out", type=pathlib.Path, default=None, help="write analysis.json, analysis.txt and plots here")
    ap.add_argument("--json", action="store_true", help="print the JSON instead of the text report")
    ap.add_argument("--locus", default=None, metavar="KEY",
                    help="with --out: also write analysis_locus.png, the frozen loop's root locus over KEY, 0.1 to 10 "
                         "times its value (controller.k_s, k_pm, k_dm or lambda; for an n-joint arm controller.k_s, "
                         "controller.lambda, arm.k_pm or arm.k_dm, every joint's scaled together)")
    return ap


def _locus(a: Any, key: str) -> Any:
    """The root-locus figure over ``key`` of the analysed run's frozen loop (flexarm.linear.locus_figure)."""
    return locus_figure(a.result.scenario, key)


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.locus is not None:  # checked before anything runs or is written
        if args.locus not in LOCUS_KEYS:
            print(f"flexarm analyze: error: --locus: must be one of {', '.join(LOCUS_KEYS)} "
                  f"(got {args.locus!r})", file=sys.stderr)
            return 2
        if args.out is None:
            print("flexarm analyze: error: --locus: needs --out DIR (the figure is written there)", file=sys.stderr)
            return 2
    try:
        overrides = dict(parse_override(o) for o in args.overrides)
        a = analyze(args.scenario, overrides=overrides, t0=args.t0, window=args.window, points=args.points,
                    scenario=args.run_scenario)
        locus = None if args.locus is None else _locus(a, args.locus)  # refused (exit 2) before anything is written
    except ScenarioError as e:
        print(f"flexarm analyze: error: {e}", file=sys.stderr)
        return 2
    except (FileNotFoundError, KeyError, ValueError) as e:
        print(f"flexarm analyze: error: scenario: {e}", file=sys.stderr)
        return 2
    text = json.dumps(a.to_dict(), indent=2, allow_nan=False) + "\n" if args.json else a.report()
    if args.out is not None:
        try:  # an output that is a link, FIFO or device is refused (spec/CLI.md "Paths and names")
            for name in ("analysis.json", "analysis.txt"):
                check_output_file(args.out / name)
            args.out.mkdir(parents=True, exist_ok=True)
            atomic_write_text(args.out / "analysis.json", json.dumps(a.to_dict(), indent=2, allow_nan=False) + "\n")
            atomic_write_text(args.out / "analysis.txt", a.report())
            a.plot(args.out)
            if locus is not None:
                from .plots import png_writer

                atomic_write(args.out / "analysis_locus.png", png_writer(locus, 100))
        except PathError as e:
            print(f"flexarm analyze: error: {e}", file=sys.stderr)
            return 2
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())

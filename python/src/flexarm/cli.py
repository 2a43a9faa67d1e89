"""The ``flexarm`` command (spec/CLI.md).

    flexarm run [SCENARIO] [--set KEY=VALUE ...] [--out DIR] [--no-plots] [--format csv|parquet]
    flexarm scenario list
    flexarm scenario show [SCENARIO] [--set KEY=VALUE ...]
    flexarm scenario validate SCENARIO [SCENARIO ...] [--set KEY=VALUE ...]
    flexarm describe [--schema]
    flexarm analyze [SCENARIO] ...       the lesson's analyses (flexarm.analysis)
    flexarm study NAME ...               a parameter study (flexarm.study)
    flexarm sweep SWEEP.toml ...         a sweep or Monte Carlo, local or on Dask (flexarm.sweep)
    flexarm report RUN_DIR|SWEEP_DIR     one self-contained HTML page (flexarm.report)
    flexarm --help

Exit status: 0 ok; 1 an environment failure (a write failed, an internal error; nothing is
published); 2 invalid input or usage (one line on stderr naming the key, option or file; nothing is
written); 3 the run stopped (diverged or a safety limit; its trace, summary and plots are
published); 130 and 143 interrupted by SIGINT and SIGTERM (nothing is published, no temporary
file is left).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
from typing import Sequence

from .scenario import ScenarioError, builtin_scenarios, load_scenario, parse_override

EXIT_OK, EXIT_FAILURE, EXIT_INVALID, EXIT_STOPPED = 0, 1, 2, 3
_MAX_MESSAGE = 600  # characters of one error line (a value quoted in it is cut in the middle)


class UsageError(Exception):
    """A command line that does not follow the usage: exit 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        raise UsageError(message)

    def exit(self, status: int = 0, message: str | None = None):
        if status:  # argparse's own failures are usage errors; --help exits 0 through here
            raise UsageError((message or "").strip() or "invalid command line")
        if message:
            sys.stderr.write(message)
        raise SystemExit(0)


def _parser() -> argparse.ArgumentParser:
    common = dict(allow_abbrev=False)
    from . import __version__

    p = _Parser(prog="flexarm", description="Adaptive control of flexible-joint robots: simulate the lesson's "
                                            "benchmark and its experiments.",
                epilog="Each command has its own --help (flexarm run --help). "
                       "Exit status: 0 ok, 1 environment failure, 2 invalid input or usage, 3 run stopped "
                       "(diverged or a safety limit), 130/143 interrupted. See spec/CLI.md.", **common)
    p.add_argument("--version", action="version", version=f"flexarm {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    scenario_help = "scenario file (.toml or .json) or built-in name (default: benchmark)"
    set_help = "override one key, e.g. --set plant.stiffness=10 (repeatable; the last of a key wins)"

    run = sub.add_parser("run", help="simulate a scenario; publish its trace, summary.json, scenario.toml and plots in DIR",
                         **common)
    run.add_argument("scenario", nargs="?", metavar="SCENARIO", help=scenario_help)
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE", help=set_help)
    run.add_argument("--out", metavar="DIR", help="output folder, replaced whole (default: out/<scenario name>; with --set, "
                          "out/<scenario name>-<first 8 hex digits of the SHA-256 of the --set texts>)")
    run.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    run.add_argument("--format", choices=("csv", "parquet"), default="csv",
                     help="the trace as trace.csv (default) or trace.parquet (float64 columns, units in its metadata; "
                          "needs pyarrow)")

    sc = sub.add_parser("scenario", help="list, show or validate scenarios", **common)
    actions = sc.add_subparsers(dest="action", metavar="ACTION", parser_class=_Parser)
    actions.add_parser("list", help="built-in scenario names, one a line", **common)
    show = actions.add_parser("show", help="the resolved scenario as TOML", **common)
    show.add_argument("scenario", nargs="?", metavar="SCENARIO", help=scenario_help)
    show.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE", help=set_help)
    validate = actions.add_parser("validate", help='exit 0 and "SCENARIO: valid", or exit 2 and the error; with '
                                  'several, one line each ("SCENARIO: valid" or "SCENARIO: invalid: KEY: RULE"), '
                                  'exit 2 if any is invalid', **common)
    validate.add_argument("scenario", metavar="SCENARIO", nargs="+",
                          help="scenario file (.toml or .json) or built-in name; several are validated in turn")
    validate.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                          help=set_help)

    ds = sub.add_parser("describe", help="every scenario key (from the core's description table), or the JSON schema",
                        **common)
    ds.add_argument("--schema", action="store_true", help="print spec/schema/scenario.schema.json as generated")
    for name, text in _MODULE_HELP.items():  # listed here; main() hands them to their own modules
        sub.add_parser(name, help=text, add_help=False, **common)
    return p


#: The one-line help of the commands with a module of their own (each has its own --help).
_MODULE_HELP = {
    "analyze": "the lesson's analyses of a scenario or a run folder: bandwidth separation, RK4 step, Lyapunov, "
               "bounds, excitation",
    "study": "a parameter study (stiffness, adaptation_gain, motor_inertia, excitation, ...): table, plots, finding",
    "sweep": "a grid or Monte Carlo sweep of a scenario, local or on Dask; results to Parquet",
    "report": "one self-contained HTML page of a run folder or a sweep folder",
}


def _check_command(argv: Sequence[str]) -> None:
    """A first word that is no command: a usage error naming the closest command."""
    from .scenario import did_you_mean

    commands = ["run", "scenario", "describe", *_MODULE_COMMANDS]
    if argv and not argv[0].startswith("-") and argv[0] not in commands:
        raise UsageError(f"unknown command {argv[0]!r}{did_you_mean(argv[0], commands)}; "
                         f"commands: {', '.join(commands)}")


def _one_line(text: str) -> str:
    """A message as one printable line of bounded length."""
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    if len(text) > _MAX_MESSAGE:
        half = _MAX_MESSAGE // 2
        text = f"{text[:half]} ... {text[-half:]}"
    return text


def _error(text: str) -> None:
    print(f"flexarm: {_one_line(text)}", file=sys.stderr)


def _load(args):
    return load_scenario(args.scenario, [parse_override(o) for o in args.overrides])


_TOML_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _toml_string(s: str) -> str:
    out = []
    for c in s:
        if c in _TOML_ESCAPES:
            out.append(_TOML_ESCAPES[c])
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04X}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def _toml_value(v) -> str:
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


def _to_toml(d: dict) -> str:
    lines = [f"{k} = {_toml_value(v)}" for k, v in d.items() if not isinstance(v, dict)]
    for section, values in d.items():
        if isinstance(values, dict):
            lines += ["", f"[{section}]"] + [f"{k} = {_toml_value(v)}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


def _fixed(v: float) -> str:
    """Six decimals like the lesson's labs, unless the number is too large for that (a diverged run)."""
    return f"{v:.6f}" if abs(v) < 1e6 else f"{v:.6g}"


def _print_summary(result, out_dir: pathlib.Path, overrides: Sequence[str] = ()) -> None:
    s, p = result.summary, result.scenario.plant
    rows = [
        ("scenario", s.scenario),
        ("status", s.status + (f" at t = {s.stop_time:g} s ({s.reason})" if not s.ok else "")),
        ("steps", f"{s.steps} of {result.scenario.sim.steps} (last sample t = {s.steps * result.scenario.sim.dt:g} s)"),
        ("RMS tracking error", f"{_fixed(s.rms_error)} rad"),
        ("max |error|", f"{_fixed(s.max_abs_error)} rad"),
    ]
    if s.composite_index is not None:  # a flexible link: the estimates stand for M_qq and b_h; omega_1 on the hub
        import numpy as np

        from .beam import link_model

        m = link_model(result.scenario, exact_modes=1, points=2)
        w1 = s.first_mode_frequency
        rows += [
            ("final J_hat", f"{s.J_hat_final:.6f} kg·m²   (rigid-body inertia M_qq = {m.M_qq:.6g})"),
            ("final b_hat", f"{s.b_hat_final:.6f} N·m·s/rad (hub damping b_h = {p.hub_damping:g})"),
            ("first mode, drive train" if m.elastic else "first mode on hub",
             f"{w1:.4f} rad/s ({w1 / (2 * 3.141592653589793):.4f} Hz)"),
            ("peak tip deflection", f"{s.peak_tip_deflection * 1e3:.4f} mm"),
            ("composite index J_c", f"{s.composite_index:.6g} (error {s.cost_error:.4g}, modal {s.cost_modal:.4g}, "
                                    f"modal rate {s.cost_modal_rate:.4g}, effort {s.cost_effort:.4g})"),
        ]
        if m.elastic:  # the link behind an elastic joint: how far the joint winds up
            rows.append(("peak joint torque", f"{float(np.max(np.abs(result.elastic_torque))):.4f} N·m "
                                              f"(K = {p.stiffness:g} N·m/rad, peak theta - q "
                                              f"{float(np.max(np.abs(result.theta - result.q))):.4g} rad)"))
        if s.tip_mass_hat_final is not None:  # link.payload = estimate
            rows.append(("payload estimate", f"{s.tip_mass_hat_final * 1e3:.4f} g (true tip mass {p.tip_mass * 1e3:g} g, "
                                             f"error {s.tip_mass_error * 1e3:+.4f} g)"))
    elif p.kind == "flexible_joint":  # an arm: its estimates and joints are in the trace, per joint
        from . import arm

        rows += [
            ("joints", str(arm.joint_count(result))),
            ("first elastic mode", f"{s.first_mode_frequency:.4f} rad/s at q0 (links and motors free, no gravity stiffness)"),
            ("peak deflection", f"{s.peak_deflection:.6g} rad (largest |theta_i - q_i|)"),
            ("peak elastic torque", f"{s.peak_elastic_torque:.6g} N·m"),
        ]
    elif result.scenario.controller.kind == "composite":  # its estimates stand for link and motor (docs/composite.md)
        rows += [
            ("final J_hat", f"{s.J_hat_final:.6f} kg·m²   (true J_l + J_m = {p.link_inertia + p.motor_inertia:g})"),
            ("final b_hat", f"{s.b_hat_final:.6f} N·m·s/rad (true b_l + b_m = {p.link_damping + p.motor_damping:g})"),
            ("elastic frequency", f"{s.elastic_frequency:.4f} rad/s"),
        ]
    else:
        rows += [
            ("final J_hat", f"{s.J_hat_final:.6f} kg·m²   (true J_l = {p.link_inertia:g})"),
            ("final b_hat", f"{s.b_hat_final:.6f} N·m·s/rad (true b_l = {p.link_damping:g})"),
            ("elastic frequency", f"{s.elastic_frequency:.4f} rad/s"),
        ]
    if overrides:  # what the run changed from its scenario, as given
        rows.append(("overrides", " ".join(overrides)))
    rows += [
        ("output", str(out_dir)),
    ]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")


def overrides_hash(overrides: Sequence[str]) -> str:
    """The first 8 hex digits of SHA-256 over the ``--set`` texts as given, joined by a line feed,
    as UTF-8 (spec/CLI.md, "Publishing output"; an argument the OS passed as bytes that are not
    UTF-8 counts with those very bytes)."""
    import hashlib

    return hashlib.sha256("\n".join(overrides).encode("utf-8", "surrogateescape")).hexdigest()[:8]


def default_out_dir(name: str, overrides: Sequence[str] = ()) -> pathlib.Path:
    """``out/<name>``, or ``out/<name>-<overrides_hash>`` for a run with ``--set`` overrides: runs
    of one scenario with different overrides do not replace each other."""
    return pathlib.Path("out") / (f"{name}-{overrides_hash(overrides)}" if overrides else name)


def _out_dir(args, scenario) -> tuple[pathlib.Path, str]:
    if args.out is None:
        path = default_out_dir(scenario.name, args.overrides)
        return path, str(path)
    if not args.out.strip() or "\0" in args.out:
        raise UsageError(f"--out: needs a folder (got {args.out!r})")
    path = pathlib.Path(args.out)
    if not pathlib.Path(os.path.abspath(path)).name:
        raise UsageError(f"--out: {args.out!r} names no folder flexarm could replace")
    return path, args.out


def source_commit() -> str | None:
    """The commit flexarm was built from: the package's build metadata (a pip install from git records
    it in direct_url.json), else the commit the build found (data/build_commit.txt: git's HEAD of the
    checkout it was built from), else ``git rev-parse HEAD`` of the source tree this package is
    imported from when that is a git checkout tracking it, else None. Never raises."""
    import json as _json
    import re
    import subprocess

    sha = re.compile(r"[0-9a-f]{40}(?:[0-9a-f]{24})?")
    try:
        from importlib import metadata

        text = metadata.distribution("flexarm").read_text("direct_url.json")
        commit = _json.loads(text).get("vcs_info", {}).get("commit_id") if text else None
        if isinstance(commit, str) and sha.fullmatch(commit):
            return commit
    except Exception:  # noqa: BLE001 - no metadata, or metadata of another form: look further
        pass
    here = pathlib.Path(__file__).resolve().parent
    try:  # written by the build (python/CMakeLists.txt); empty when it was built outside git
        built = (here / "data" / "build_commit.txt").read_text(encoding="ascii").strip()
        if sha.fullmatch(built):
            return built
    except Exception:  # noqa: BLE001 - no such file (a source tree), or unreadable: look further
        pass
    try:  # the source tree: only when git tracks this very file (not a package installed inside a checkout)
        tracked = subprocess.run(["git", "-C", str(here), "ls-files", "--error-unmatch", pathlib.Path(__file__).name],
                                 capture_output=True, timeout=5, stdin=subprocess.DEVNULL)
        if tracked.returncode != 0:
            return None
        head = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True,
                              timeout=5, stdin=subprocess.DEVNULL)
        commit = head.stdout.strip()
        return commit if head.returncode == 0 and sha.fullmatch(commit) else None
    except Exception:  # noqa: BLE001 - no git, a timeout, an unreadable folder: no commit
        return None


def _provenance(args) -> dict:
    """What ran, for summary.json: the scenario and the overrides as given, the tool, its version and
    commit (or None), the command line. The resolved scenario is beside it, in scenario.toml and scenario.json."""
    from . import __version__

    return {"scenario": args.scenario if args.scenario is not None else "benchmark",
            "overrides": list(args.overrides), "tool": "flexarm", "implementation": "python",
            "version": __version__, "commit": source_commit(), "command": ["flexarm", *getattr(args, "argv", [])]}


def _run(args) -> int:
    from .io import (TRACE_FILES, OutputFolder, check_output_folder, deferred_signals, optional_module, write_trace,
                     write_trace_parquet_to)

    scenario = _load(args)
    out_dir, shown = _out_dir(args, scenario)
    check_output_folder(out_dir, shown)  # before simulating: a folder flexarm may not replace is exit 2
    if args.format == "parquet":
        optional_module("pyarrow", "--format parquet")  # before simulating: exit 1, nothing written
    write_trace_to = write_trace_parquet_to if args.format == "parquet" else write_trace

    from .simulation import simulate

    result = simulate(scenario)
    summary = result.summary.to_dict()
    summary["provenance"] = _provenance(args)
    summary_text = json.dumps(summary, indent=2, allow_nan=False) + "\n"
    resolved = scenario.to_dict()
    scenario_toml = _to_toml(resolved).encode("utf-8")
    scenario_json = (json.dumps(resolved, indent=2, ensure_ascii=False, allow_nan=False) + "\n").encode("utf-8")
    plots = None
    if not args.no_plots:  # the overview is drawn beside the trace's writing (flexarm.plots.start_plots)
        from .plots import start_plots

        plots = start_plots(result)
    try:
        with OutputFolder(out_dir) as folder:
            folder.write(TRACE_FILES[args.format], lambda fh: write_trace_to(fh, result))
            folder.write("summary.json", lambda fh: fh.write(summary_text.encode("utf-8")))
            folder.write("scenario.toml", lambda fh: fh.write(scenario_toml))
            folder.write("scenario.json", lambda fh: fh.write(scenario_json))
            if plots is not None:
                plots.write(folder.write)
            folder.publish()
    finally:
        if plots is not None:
            plots.close()
    # Published: a signal from here on comes after the run has finished and is not an interruption.
    with deferred_signals(raise_pending=False):
        for w in folder.warnings:
            _error(f"warning: {w}")
        _print_summary(result, out_dir, [o.strip() for o in args.overrides])
        for key, message in result.summary.warnings:
            _error(f"warning: {key}: {message}")
        if not result.summary.ok:
            _error(f"run stopped at t = {result.summary.stop_time:.12g} s: {result.summary.status} "
                   f"({result.summary.reason}); trace kept up to the last valid sample")
            return EXIT_STOPPED
        return EXIT_OK


def _scenario(args) -> int:
    if args.action is None:
        raise UsageError("scenario: needs an action: list, show or validate")
    if args.action == "list":
        for name, path in sorted(builtin_scenarios().items()):
            desc = load_scenario(path).description
            print(f"{name:<16} {desc}")
        return EXIT_OK
    if args.action == "validate" and len(args.scenario) > 1:
        return _validate_each(args.scenario, args.overrides)
    if args.action == "validate":
        args.scenario = args.scenario[0]
    scenario = _load(args)
    if args.action == "show":
        print(_to_toml(scenario.to_dict()), end="")
        if scenario.plant.kind == "flexible_joint":
            from . import arm

            if arm.available:
                from .urdf import check_urdf, console_captured

                try:
                    check_urdf(scenario.arm.urdf, scenario.arm.locked_joints)  # never a FIFO or device
                    with console_captured():
                        table = arm.describe_joints(scenario.arm)
                    print(table, end="")
                except ValueError as e:  # the URDF cannot be read: say so, the TOML above stands
                    print(_one_line(f"# joints: {e}"))
    else:
        from .simulation import check_run

        _, figures = check_run(scenario)  # as run checks it: an arm's URDF and model, the trace size
        kind = scenario.plant.kind
        if kind == "flexible_joint":
            mode = f"first elastic mode {figures['first_mode_frequency']:.4f} rad/s at q0"
        else:
            mode = (f"{'first mode on the hub' if kind == 'flexible_link' else 'elastic frequency'} "
                    f"{scenario.elastic_frequency:.4f} rad/s")
        print(_one_line(f"{args.scenario}: valid (scenario {scenario.name}, {scenario.sim.steps} steps of "
                        f"{scenario.sim.dt:g} s, {mode})"))
    return EXIT_OK


def _validate_each(scenarios: Sequence[str], overrides: Sequence[str]) -> int:
    """``scenario validate`` of several scenarios (spec/CLI.md): each read as ``run`` reads it, the
    ``--set`` values applied to each; one line each on stdout; exit 2 if any is invalid."""
    status = EXIT_OK
    for name in scenarios:
        try:
            from .simulation import check_run

            check_run(load_scenario(name, [parse_override(o) for o in overrides]))
        except ScenarioError as exc:
            print(_one_line(f"{name}: invalid: {exc}"))
            status = EXIT_INVALID
        else:
            print(_one_line(f"{name}: valid"))
    return status


def _dispatch(argv: Sequence[str] | None) -> int:
    _check_command(list(sys.argv[1:] if argv is None else argv))
    args, extra = _parser().parse_known_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    if extra and getattr(args, "action", None) == "validate" and not any(x.startswith("-") for x in extra):
        args.scenario += extra  # scenarios after a --set (argparse takes one run of positionals)
    elif extra:
        raise UsageError(f"unrecognized arguments: {' '.join(extra)}")
    if args.command is None:
        raise UsageError("needs a command: run, scenario, describe, analyze, study, sweep or report")
    if args.command == "describe":
        from .describe import markdown_table, schema_text

        print(schema_text() if args.schema else markdown_table(), end="")
        return EXIT_OK
    return _run(args) if args.command == "run" else _scenario(args)


#: Commands with a module of their own: each has its own arguments and ``main(argv) -> int``.
_MODULE_COMMANDS = {"analyze": "analysis", "study": "study", "sweep": "sweep", "report": "report"}


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (never raises, except SystemExit from --help)."""
    from .io import Interrupted, deferred_signals, install_signal_handlers, restore_signal_handlers

    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in _MODULE_COMMANDS:
        import importlib

        module = importlib.import_module(f".{_MODULE_COMMANDS[args[0]]}", __package__)
        try:
            return module.main(args[1:])
        except SystemExit as exc:  # argparse's --help and usage errors
            return int(exc.code or 0) if not isinstance(exc.code, str) else 2
        except KeyboardInterrupt:
            _error(f"{args[0]}: interrupted by SIGINT")
            return 130
        except OSError as exc:
            from .paths import input_path_error

            said = input_path_error(exc)
            if said is None:
                _error(f"{args[0]}: {type(exc).__name__}: {exc}")
                return EXIT_FAILURE
            _error(f"{args[0]}: invalid input: {said}")
            return EXIT_INVALID
        except Exception as exc:  # noqa: BLE001 - never a traceback (spec/CLI.md)
            _error(f"{args[0]}: internal error: {type(exc).__name__}: {exc}")
            return EXIT_FAILURE

    previous = install_signal_handlers()
    try:
        try:
            return _main(argv)
        except Interrupted as exc:  # a signal while an error was being reported
            return exc.exit_status
    finally:
        with deferred_signals(raise_pending=False):  # the status is decided: a signal now is too late
            restore_signal_handlers(previous)


def _main(argv: Sequence[str] | None) -> int:
    from .io import Interrupted, OutputFolderError

    for stream in (sys.stdout, sys.stderr):
        try:
            stream.reconfigure(errors="backslashreplace")
        except (AttributeError, ValueError):
            pass
    try:
        return _dispatch(argv)
    except UsageError as exc:
        _error(f"usage error: {exc} (see flexarm --help)")
        return EXIT_INVALID
    except ScenarioError as exc:
        _error(f"invalid scenario: {exc}")
        return EXIT_INVALID
    except OutputFolderError as exc:
        _error(f"{exc}; nothing written")
        return EXIT_INVALID
    except Interrupted as exc:
        _error(f"interrupted by {exc}; nothing published")
        return exc.exit_status
    except KeyboardInterrupt:  # SIGINT before the handlers were installed
        _error("interrupted by SIGINT; nothing published")
        return 130
    except BrokenPipeError:
        try:  # the reader of stdout went away: nothing more to say, and no error at exit
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except OSError:
            pass
        return EXIT_FAILURE
    except ImportError as exc:  # an optional dependency (pyarrow for --format parquet) is not installed
        _error(f"{exc}; nothing written")
        return EXIT_FAILURE
    except MemoryError:
        _error("out of memory (the run's trace does not fit; shorten sim.t_final or raise sim.dt); "
               "nothing published")
        return EXIT_FAILURE
    except OSError as exc:
        from .paths import input_path_error

        said = input_path_error(exc)
        if said is not None:
            _error(f"invalid input: {said}; nothing written")
            return EXIT_INVALID
        where = f"{exc.filename}: " if exc.filename else ""
        _error(f"{where}{exc.strerror or exc}; nothing published")
        return EXIT_FAILURE
    except SystemExit:
        raise
    except Exception as exc:  # noqa: BLE001 - never a traceback
        _error(f"internal error: {type(exc).__name__}: {exc}; nothing published")
        return EXIT_FAILURE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

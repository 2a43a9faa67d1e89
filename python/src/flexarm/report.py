"""One self-contained HTML page for a run folder or a sweep folder (viewable offline: no network request).

    flexarm report RUN_DIR|SWEEP_DIR [--out FILE] [--scenario S] [--x KEY --y KEY] [--worst N]

A run folder (``trace.csv`` and ``summary.json`` of ``flexarm run``) gives the plots, the summary
table and the bandwidth-separation verdict of :mod:`flexarm.analysis`. The run's scenario is read
from ``scenario.toml``/``scenario.json`` in the folder, else ``--scenario``, else the built-in of the
summary's name; it must have the run's grid. A sweep folder (of :mod:`flexarm.sweep`) gives the
table, heat maps of the RMS error and a stability map over two swept keys (``--x``, ``--y``; by
default the first two that vary), and the worst cases, each linked to its scenario (TOML inline and
as a download). Images are PNG data URIs and the page's Content-Security-Policy forbids any fetch.

Exit status: 0 written; 2 invalid input (not a run or sweep folder, unknown key; nothing written);
1 a write failed.
"""

from __future__ import annotations

import argparse
import base64
import io
import json
import math
import pathlib
import sys
from typing import Any, Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from .report_html import render
from .rundir import RunFolderError, read_run
from .units import SUMMARY_UNITS, key_label
from .scenario import Scenario, ScenarioError, builtin_scenarios, load_scenario

__all__ = ["run_report", "sweep_report", "write_report", "main"]

EXIT_OK, EXIT_FAILURE, EXIT_INVALID = 0, 1, 2
REPORT_FILE = "report.html"

class ReportError(ScenarioError):
    """Invalid input: ``key`` names the folder, file or option."""


def _num(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    return str(v)


def _png(fig: Figure) -> str:
    from .plots import png_writer

    buf = io.BytesIO()
    png_writer(fig, 96)(buf)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _img(fig: Figure, alt: str) -> dict:
    """An image of the page: its alt text and its PNG data URI (the template escapes both)."""
    return {"alt": alt, "src": _png(fig)}


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


def _toml(d: Mapping[str, Any]) -> str:
    lines = [f"{k} = {_toml_value(v)}" for k, v in d.items() if not isinstance(v, Mapping)]
    for section, values in d.items():
        if isinstance(values, Mapping):
            lines += ["", f"[{section}]"] + [f"{k} = {_toml_value(v)}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------------------------
# A run
# ------------------------------------------------------------------------------------------------

def _provenance(prov: Any) -> dict | None:
    """What ran, from summary.json's provenance object (flexarm run writes it), as texts."""
    if not isinstance(prov, Mapping):
        return None
    text = lambda v: " ".join(map(str, v)) if isinstance(v, list) else "" if v is None else str(v)  # noqa: E731
    return {k: text(prov.get(k, "?")) for k in ("tool", "version", "commit", "implementation", "scenario", "overrides", "command")}


def _margin_cell(v: float, unit_scale: float = 1.0) -> str:
    """A margin as the text report prints it (4 significant digits; inf, or – for a missing crossover)."""
    v = float(v)
    return "inf" if v == math.inf else ("–" if not math.isfinite(v) else f"{v * unit_scale:.4g}")


def _same_margins(saved: Any, margins: Mapping[str, Any]) -> bool:
    """Whether analysis.json's margins are these (so its figure is of this loop)."""
    if not isinstance(saved, Mapping) or set(saved) != set(margins):
        return False
    for name, m in margins.items():
        got = saved[name]
        if not isinstance(got, Mapping):
            return False
        for k in ("phase_margin", "gain_crossover", "gain_margin_db", "phase_crossover", "delay_margin"):
            v, w = got.get(k), float(m[k])
            if not math.isfinite(w):
                if v is not None:
                    return False
            elif not (isinstance(v, (int, float)) and abs(v - w) <= 1e-9 * max(1.0, abs(w))):
                return False
    return True


def _saved_linear_figure(run_dir: pathlib.Path | None, margins: Mapping[str, Any], name: str = "analysis_linear.png"
                         ) -> bytes | None:
    """The figure ``name`` of the run folder (flexarm analyze --out wrote it) when analysis.json beside it has these
    margins; None when it is missing, not a regular file of the folder, or of another loop."""
    from .paths import PathError, read_inside

    if run_dir is None:
        return None
    try:
        saved = json.loads(read_inside(run_dir, "analysis.json", 1 << 24).decode("utf-8"))
        if not _same_margins(saved.get("margins") if isinstance(saved, Mapping) else None, margins):
            return None
        png = read_inside(run_dir, name, 1 << 25)
    except (PathError, OSError, ValueError):
        return None
    if not png.startswith(b"\x89PNG\r\n\x1a\n"):
        return None
    return png


def _linear(sc: Scenario, run_dir: pathlib.Path | None = None) -> dict[str, Any]:
    """The linear section: the loop margins (flexarm.linear.loop_margins, as analyze prints them) and the Bode and
    pole-zero figure (flexarm.linear.linear_figure for the one joint, arm_linear_figure and the plant's MIMO view
    for the n-joint arm): the run folder's analysis_linear.png (analysis_mimo.png) when analyze wrote it for this
    loop, else drawn for the page."""
    from .analysis import loop_margins, margin_label
    from .linear import arm_linear_figure, linear_figure, linearize, mimo_figure

    margins, reason = loop_margins(sc)
    rows = [[margin_label(sc, k), _margin_cell(m["gain_margin_db"]), _margin_cell(m["phase_crossover"]),
             _margin_cell(m["phase_margin"]), _margin_cell(m["gain_crossover"]), _margin_cell(m["delay_margin"]),
             {"text": "stable" if m["stable"] else "UNSTABLE", "cls": "ok" if m["stable"] else "fail"}]
            for k, m in margins.items()]
    image, extra = None, []

    def shown(file: str, draw, alt: str) -> dict:
        png = _saved_linear_figure(run_dir, margins, file)
        return ({"alt": alt, "src": "data:image/png;base64," + base64.b64encode(png).decode("ascii")} if png
                else _img(draw(), alt))

    arm = sc.plant.kind == "flexible_joint"
    if margins and sc.plant.kind == "flexible_joint_1":
        image = shown("analysis_linear.png", lambda: linear_figure(sc),
                      f"Bode of the plant and the loop gain, poles and zeros of the frozen loop of {sc.name}")
    elif margins and arm:
        image = shown("analysis_linear.png", lambda: arm_linear_figure(sc),
                      f"Bode of each joint's plant and loop gain, poles and transmission zeros of the frozen loop of {sc.name}")

        def mimo():
            from .arm import joint_names

            n = len(joint_names(sc.arm.urdf, sc.arm.locked_joints))
            P = linearize(sc, inputs=[f"u_{j + 1}" for j in range(n)], outputs=[f"q_{j + 1}" for j in range(n)])
            return mimo_figure(P, title=f"{sc.name}: plant |q_i/u_j| at the initial state, every pair"
                                     + (f" (discrete, T = {P.dt:g} s)" if P.dt else ""))

        extra.append(shown("analysis_mimo.png", mimo, f"magnitude of every input-output pair of the plant of {sc.name}"))
    note = ("Each joint's loop gain broken at its u_j with the other joints' loops closed (the loop is 1/(1 + L)), "
            if arm else "The loop gain broken at the plant input (the loop is 1/(1 + L)), ") + (
            "at the initial state and estimates; gain margin inf: no phase crossover; delay margin: the extra delay the "
            "phase margin allows.")
    return {"margins": rows, "margins_reason": reason, "margins_note": note, "linear_image": image,
            "linear_extra": extra}


def run_report(run_dir: str | pathlib.Path, scenario: Any = None) -> str:
    """The HTML page of a run folder."""
    from . import analysis, plots

    run_dir = pathlib.Path(run_dir)
    try:
        result, summary, source = read_run(run_dir, scenario)
    except RunFolderError as exc:
        raise ReportError(exc.key, exc.rule) from None
    sc = result.scenario
    ctx: dict[str, Any] = {
        "title": f"flexarm run {sc.name}", "name": sc.name, "folder": run_dir.name, "source": source,
        "summary": [[k, _num(v), SUMMARY_UNITS.get(k, "")] for k, v in summary.items()
                    if k not in ("warnings", "provenance")],
        "provenance": _provenance(summary.get("provenance")),
        "warnings": [(w.get("key"), w.get("message")) for w in summary.get("warnings") or []
                     if isinstance(w, Mapping)] if isinstance(summary.get("warnings"), list) else [],
        "not_checked": None,
    }
    try:
        a = analysis.analyze(result, t0=min(2.0, 0.25 * sc.sim.t_final))  # a short run has a short transient
    except Exception as exc:  # noqa: BLE001 - an analysis that cannot run is reported, not fatal
        ctx["not_checked"] = str(exc)
    else:
        verdicts = [c.verdict for c in a.bandwidth if c.verdict != "n/a"]
        ctx["overall"] = "fail" if "fail" in verdicts else "marginal" if "marginal" in verdicts else "ok"
        ctx["elastic_frequency"] = f"{a.elastic_frequency:.4g}"
        ctx["checks"] = [[c.name, {"text": c.verdict, "cls": "na" if c.verdict == "n/a" else c.verdict},
                          c.detail, c.requirement, c.change] for c in a.bandwidth]
    ctx.update(_linear(sc, run_dir))
    ctx["images"] = [_img(plots.overview_figure(result), f"overview of {sc.name}")]
    ctx["scenario_toml"] = _toml(sc.to_dict())
    return render("run", **ctx)


# ------------------------------------------------------------------------------------------------
# A sweep
# ------------------------------------------------------------------------------------------------

def _varying(table, keys: Sequence[str]) -> list[str]:
    out = []
    for k in keys:
        vals = table.column(k).to_pylist()
        if len({json.dumps(v) for v in vals}) > 1:
            out.append(k)
    return out


def _is_number_column(values: list) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _maps(table, x: str, y: str | None, grid_keys: Sequence[str]) -> tuple[list[dict], str]:
    """Heat maps (grid keys) or scatter maps (random keys) of RMS error and of stability, and a
    note when there is none."""
    status = np.array(table.column("status").to_pylist())
    rms = np.array(table.column("rms_error").to_pylist(), dtype=float)
    ok = status == "ok"
    xs = table.column(x).to_pylist()
    out = []
    if y is None:
        if not _is_number_column(xs):
            return [], "No map: the swept key is not a number."
        xv = np.array(xs, dtype=float)
        fig = Figure(figsize=(8, 3.8), layout="constrained")
        ax = fig.subplots()
        ax.semilogy(xv[ok], rms[ok], "o", ms=3, label="ok")
        bad = ~ok & np.isfinite(rms) & (rms > 0)
        if bad.any():
            ax.semilogy(xv[bad], rms[bad], "x", color="tab:red", label="stopped")
        ax.set_xlabel(key_label(x))
        ax.set_ylabel("RMS error [rad]")
        ax.grid(True, alpha=0.4)
        ax.legend(fontsize="small")
        ax.set_title(f"RMS error over {x}")
        return [_img(fig, f"RMS error over {x}")], ""
    ys = table.column(y).to_pylist()
    if not (_is_number_column(xs) and _is_number_column(ys)):
        return [], "No map: a swept key is not a number."
    xv, yv = np.array(xs, dtype=float), np.array(ys, dtype=float)
    if x in grid_keys and y in grid_keys:
        ux, uy = np.unique(xv), np.unique(yv)
        med = np.full((len(uy), len(ux)), np.nan)
        share = np.full((len(uy), len(ux)), np.nan)
        for i, b in enumerate(uy):
            for j, a in enumerate(ux):
                cell = (xv == a) & (yv == b)
                if cell.any():
                    good = cell & ok & np.isfinite(rms)
                    med[i, j] = np.median(rms[good]) if good.any() else np.nan
                    share[i, j] = ok[cell].mean()
        for title, data, cmap, label in (("RMS error (median of the runs that ended ok)", med, "viridis", "RMS error [rad]"),
                                         ("Stability: share of runs that ended ok", share, "RdYlGn",
                                          "share of runs ok [1]")):
            fig = Figure(figsize=(8, 5.2), layout="constrained")
            ax = fig.subplots()
            if cmap == "viridis":  # a log scale; a few runs near the edge of stability would wash out the rest
                from matplotlib.colors import LogNorm

                finite = data[np.isfinite(data) & (data > 0)]
                lo, hi = (np.percentile(finite, [0, 95]) if finite.size else (1e-3, 1.0))
                im = ax.imshow(data, origin="lower", aspect="auto", cmap=cmap, norm=LogNorm(lo, max(hi, lo * 1.0001)))
            else:
                im = ax.imshow(data, origin="lower", aspect="auto", cmap=cmap, vmin=0.0, vmax=1.0)
            for values, set_ticks in ((ux, ax.set_xticks), (uy, ax.set_yticks)):
                step = max(1, -(-len(values) // 10))  # at most about 10 labels
                set_ticks(range(0, len(values), step), _tick_texts(values[::step]))
            ax.set_xlabel(key_label(x))
            ax.set_ylabel(key_label(y))
            cb = fig.colorbar(im, ax=ax, extend="max" if cmap == "viridis" else "neither")
            cb.set_label(label)
            if len(ux) * len(uy) <= 150:
                for i in range(len(uy)):
                    for j in range(len(ux)):
                        if np.isfinite(data[i, j]):
                            ax.text(j, i, f"{data[i, j]:.2g}", ha="center", va="center", fontsize=7, color="w"
                                    if cmap == "viridis" else "k")
            ax.set_title(title)
            out.append(_img(fig, title))
        return out, ""
    for title, colour in (("RMS error", "rms"), ("Stability", "status")):
        fig = Figure(figsize=(8, 5.2), layout="constrained")
        ax = fig.subplots()
        if colour == "rms":
            good = ok & np.isfinite(rms) & (rms > 0)
            from matplotlib.colors import LogNorm

            lo, hi = (float(rms[good].min()), float(rms[good].max())) if good.any() else (1e-3, 1.0)
            sc = ax.scatter(xv[good], yv[good], c=rms[good], s=14, cmap="viridis", norm=LogNorm(lo, max(hi, lo * 1.0001)))
            fig.colorbar(sc, ax=ax).set_label("RMS error [rad]")
        else:
            ax.scatter(xv[ok], yv[ok], s=14, color="tab:green", label="ok")
            if (~ok).any():
                ax.scatter(xv[~ok], yv[~ok], s=20, marker="x", color="tab:red", label="stopped, diverged or invalid")
            ax.legend(fontsize="small")
        ax.set_xlabel(key_label(x))
        ax.set_ylabel(key_label(y))
        ax.set_title(f"{title} over {x} and {y}")
        out.append(_img(fig, f"{title} over {x} and {y}"))
    return out, ""


def _tick_texts(values) -> list[str]:
    """Tick labels of a heat map's cells: each cell's value with the fewest significant digits (2 to 6)
    that keep the labels apart (6.5, 8.6 rather than 6.539, 8.551)."""
    def text(v: float, digits: int) -> str:
        if v == 0 or 1e-4 <= abs(v) < 1e6:  # plain digits: 400, not 4e+02
            return np.format_float_positional(v, precision=digits, unique=True, fractional=False, trim="-")
        return f"{v:.{digits}g}"

    for digits in range(2, 7):
        texts = [text(float(v), digits) for v in values]
        if len(set(texts)) == len(texts):
            return texts
    return texts


def _kind(key: str) -> str:
    from .sweep import _row

    return _row(key)["kind"]


def _case_scenario(base: Mapping[str, Any], values: Mapping[str, Any], name: str) -> dict:
    from .sweep import scenario_dict

    def stored(v):  # a number-or-"plant" key is a text column: "30.0" was the number 30.0
        try:
            return float(v) if isinstance(v, str) and v != "plant" else v
        except ValueError:
            return v

    d = scenario_dict(base, {k: stored(v) if _kind(k) == "number_or_plant" else v for k, v in values.items()})
    d["name"] = name
    return d


def read_spec(sweep_dir: pathlib.Path) -> dict:
    """The spec of a sweep folder's sweep.json (a regular file of the folder, not a link), its
    fields checked for the types the page needs."""
    from .paths import read_inside
    from .sweep import MAX_SPEC_BYTES, SPEC_FILE

    shown = str(sweep_dir / SPEC_FILE)
    try:
        meta = json.loads(read_inside(sweep_dir, SPEC_FILE, MAX_SPEC_BYTES).decode("utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        raise ReportError(str(sweep_dir), f"is not a sweep folder (needs a readable {SPEC_FILE})") from None
    spec = meta.get("spec") if isinstance(meta, dict) else None
    types = {"name": str, "scenario": dict, "grid": dict, "random": dict, "samples": int, "seed": int, "variants": int}
    if not isinstance(spec, dict) or not all(isinstance(spec.get(k), t) for k, t in types.items()):
        raise ReportError(shown, "is not the sweep.json of a flexarm sweep (a field is missing or of the wrong type)")
    if not isinstance(spec["scenario"].get("name"), str) or not all(isinstance(v, list) for v in spec["grid"].values()):
        raise ReportError(shown, "is not the sweep.json of a flexarm sweep (a field is missing or of the wrong type)")
    return spec


def _check_columns(table, keys: Sequence[str], sweep_dir: pathlib.Path) -> None:
    """The results have the columns the page shows, of the types it needs."""
    import pyarrow as pa

    text = ("status", "reason")
    numbers = ("index", "stop_time", "rms_error", "max_abs_error", "peak_deflection", "peak_elastic_torque",
               "saturation_fraction")
    for name in (*text, *numbers, *keys):
        if name not in table.column_names:
            raise ReportError(str(sweep_dir), f"its results have no column {name!r}: not the results of its sweep.json")
        t = table.schema.field(name).type
        if (name in text and not pa.types.is_string(t)) or (name in numbers and not (pa.types.is_floating(t)
                                                                                    or pa.types.is_integer(t))):
            raise ReportError(str(sweep_dir), f"its results column {name!r} has the wrong type ({t})")
    if not pa.types.is_integer(table.schema.field("index").type):
        raise ReportError(str(sweep_dir), "its results column 'index' has the wrong type")


def sweep_report(sweep_dir: str | pathlib.Path, x: str | None = None, y: str | None = None, worst: int = 10) -> str:
    """The HTML page of a sweep folder."""
    from .sweep import read_results

    sweep_dir = pathlib.Path(sweep_dir)
    spec = read_spec(sweep_dir)
    table = read_results(sweep_dir)
    keys = list(spec["grid"]) + list(spec["random"])
    _check_columns(table, keys, sweep_dir)
    for opt, k in (("--x", x), ("--y", y)):
        if k is not None and k not in keys:
            raise ReportError(opt, f"{k!r} is not a swept key (swept: {', '.join(keys)})")
    if y is not None and x is None:
        raise ReportError("--y", "needs --x")
    varying = _varying(table, keys)
    if x is None:
        x, y = (varying + [None, None])[:2] if varying else (None, None)
    n, total = table.num_rows, spec["variants"]
    status = table.column("status").to_pylist()
    counts = {s: status.count(s) for s in sorted(set(status))}
    name = spec["name"]
    ctx: dict[str, Any] = {"title": f"flexarm sweep {name}", "name": name, "rows": n, "total": total,
                           "scenario": spec["scenario"]["name"], "samples": spec["samples"], "seed": spec["seed"],
                           "counts": [[k, v] for k, v in counts.items()], "rms": None}
    rms = np.array(table.column("rms_error").to_pylist(), dtype=float)
    fin = rms[np.isfinite(rms) & (np.array(status) == "ok")]
    if fin.size:
        ctx["rms"] = [f"{fin.min():.6g}", f"{np.median(fin):.6g}", f"{fin.max():.6g}"]
    ctx["swept"] = ([[k, "grid", _num(v)] for k, v in spec["grid"].items()]
                    + [[k, "random", json.dumps(v)] for k, v in spec["random"].items()])
    if x is None:
        ctx["images"], ctx["map_note"] = [], "No map: no swept key varies."
    else:
        ctx["images"], ctx["map_note"] = _maps(table, x, y, list(spec["grid"]))
    # worst cases: runs that did not end ok first (earliest stop first), then the largest RMS error
    records = table.to_pylist()
    order = sorted(range(n), key=lambda i: (records[i]["status"] == "ok",
                                            records[i]["stop_time"] if records[i]["status"] != "ok" else 0.0,
                                            -(records[i]["rms_error"] if math.isfinite(records[i]["rms_error"]) else math.inf)))
    shown = order[:max(0, worst)]
    figs = ["rms_error", "max_abs_error", "peak_deflection", "peak_elastic_torque", "saturation_fraction"]
    ctx["worst_header"] = ["index", "status", *keys, "stop time", *figs]
    ctx["worst_rows"] = [[{"text": records[i]["index"], "href": f"#case-{records[i]['index']}"}, records[i]["status"],
                          *[_num(records[i][k]) for k in keys], _num(records[i]["stop_time"]),
                          *[_num(records[i][f]) for f in figs]] for i in shown]
    base = spec["scenario"]
    ctx["cases"] = []
    for i in shown:
        r = records[i]
        case = _case_scenario(base, {k: r[k] for k in keys}, f"{name}_case{r['index']}")
        text = _toml(case)
        ctx["cases"].append({"index": r["index"], "status": r["status"], "reason": r["reason"], "name": case["name"],
                             "toml": text,
                             "href": "data:application/toml;base64," + base64.b64encode(text.encode()).decode("ascii")})
    limit = 2000
    ctx["limit"], ctx["limited"] = limit, n > limit
    cols = ["index", *keys, *[c for c in table.column_names if c not in ("index", *keys, "warnings")]]
    ctx["all_header"] = cols
    ctx["all_rows"] = [[_num(rec[c]) for c in cols] for rec in records[:limit]]
    return render("sweep", **ctx)


def write_report(folder: str | pathlib.Path, out: str | pathlib.Path | None = None, **kwargs) -> pathlib.Path:
    """Writes the report of a run or sweep folder (default ``FOLDER/report.html``); returns its path."""
    from .io import atomic_write_text
    from .paths import check_output_file
    from .sweep import SPEC_FILE

    folder = pathlib.Path(folder)
    check_output_file(pathlib.Path(out) if out else folder / REPORT_FILE)  # before any work
    if not folder.is_dir():
        raise ReportError(str(folder), "is not a folder")
    if (folder / SPEC_FILE).is_file():
        text = sweep_report(folder, **kwargs)
    else:
        if kwargs.get("x") or kwargs.get("y"):
            raise ReportError("--x", "maps are drawn for sweep folders only")
        text = run_report(folder, scenario=kwargs.get("scenario"))
    return atomic_write_text(pathlib.Path(out) if out else folder / REPORT_FILE, text)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        self.print_usage(sys.stderr)
        self.exit(EXIT_INVALID, f"flexarm report: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="flexarm report", description="Write one self-contained HTML page for a run or a sweep folder.")
    p.add_argument("folder", help="a run folder (trace.csv or trace.parquet, summary.json) or a sweep folder "
                                  "(sweep.json, parts/)")
    p.add_argument("--out", metavar="FILE", help="the page (default: FOLDER/report.html)")
    p.add_argument("--scenario", help="a run's scenario, when its folder holds none (file or built-in name)")
    p.add_argument("--x", metavar="KEY", help="sweep: the swept key across the maps")
    p.add_argument("--y", metavar="KEY", help="sweep: the swept key up the maps")
    p.add_argument("--worst", type=int, default=10, metavar="N", help="sweep: how many worst cases to list (default 10)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """``flexarm report``: see the module docstring. Returns the exit status."""
    try:
        args = _parser().parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    try:
        folder = pathlib.Path(args.folder)
        if args.worst < 0:
            raise ReportError("--worst", "must be >= 0")
        kwargs: dict[str, Any] = {}
        if folder.is_dir() and (folder / "sweep.json").is_file():
            if args.scenario:
                raise ReportError("--scenario", "is for run folders; a sweep folder holds its scenario")
            kwargs = {"x": args.x, "y": args.y, "worst": args.worst}
        else:
            kwargs = {"scenario": args.scenario, "x": args.x, "y": args.y}
        path = write_report(folder, args.out, **kwargs)
        print(f"report     {path}")
        return EXIT_OK
    except ScenarioError as exc:
        print(f"flexarm report: invalid input: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except OSError as exc:
        from .paths import input_path_error

        said = input_path_error(exc)
        print(f"flexarm report: {'invalid input: ' + said if said else exc}", file=sys.stderr)
        return EXIT_FAILURE if said is None else EXIT_INVALID


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

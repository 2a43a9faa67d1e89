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
import html
import io
import json
import math
import pathlib
import sys
from typing import Any, Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from .rundir import RunFolderError, read_run
from .scenario import Scenario, ScenarioError, builtin_scenarios, load_scenario

__all__ = ["run_report", "sweep_report", "write_report", "main"]

EXIT_OK, EXIT_FAILURE, EXIT_INVALID = 0, 1, 2
REPORT_FILE = "report.html"

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:2rem auto;max-width:72rem;padding:0 1rem;color:#222}
h1{font-size:1.6rem}h2{font-size:1.25rem;margin-top:2rem;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:.85rem;margin:.5rem 0}
td,th{border:1px solid #ccc;padding:.2rem .5rem;text-align:right}th{background:#f3f3f3}
td.l,th.l{text-align:left}
.ok{color:#176b2c;font-weight:600}.marginal{color:#9a6700;font-weight:600}.fail{color:#b3261e;font-weight:600}
.na{color:#666}img{max-width:100%;height:auto;border:1px solid #eee}
pre{background:#f7f7f7;padding:.6rem;overflow:auto;font-size:.8rem}.note{color:#555;font-size:.9rem}
"""
_CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"


class ReportError(ScenarioError):
    """Invalid input: ``key`` names the folder, file or option."""


def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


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
    return _e(v)


def _png(fig: Figure) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=96)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _img(fig: Figure, alt: str) -> str:
    return f'<p><img alt="{_e(alt)}" src="{_png(fig)}"></p>'


def _page(title: str, body: list[str]) -> str:
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta http-equiv=\"Content-Security-Policy\" content=\"{_CSP}\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{_e(title)}</title><style>{_CSS}</style></head><body>\n"
            + "\n".join(body) + "\n</body></html>\n")


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], left: int = 1) -> str:
    """Cells are HTML already; the first ``left`` columns are left-aligned."""
    head = "".join(f'<th class="l">{_e(h)}</th>' if i < left else f"<th>{_e(h)}</th>" for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(f'<td class="l">{c}</td>' if i < left else f"<td>{c}</td>" for i, c in enumerate(r))
                   + "</tr>" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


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

def run_report(run_dir: str | pathlib.Path, scenario: Any = None) -> str:
    """The HTML page of a run folder."""
    from . import analysis, plots

    run_dir = pathlib.Path(run_dir)
    try:
        result, summary, source = read_run(run_dir, scenario)
    except RunFolderError as exc:
        raise ReportError(exc.key, exc.rule) from None
    sc = result.scenario
    body = [f"<h1>flexarm run: {_e(sc.name)}</h1>",
            f'<p class="note">Folder {_e(run_dir.name)}; scenario from {_e(source)}.</p>', "<h2>Summary</h2>"]
    body.append(_table(["figure", "value"], [[_e(k), _num(v)] for k, v in summary.items()
                                             if k not in ("warnings", "provenance")]))
    prov = summary.get("provenance")
    if isinstance(prov, dict):  # what ran (flexarm run writes it)
        overrides = prov.get("overrides") or []
        body.append(f'<p class="note">Run with {_e(prov.get("tool", "?"))} {_e(prov.get("version", "?"))} '
                    f'({_e(prov.get("implementation", "?"))}): scenario {_e(prov.get("scenario"))}, '
                    f'{"overrides " + _e(" ".join(map(str, overrides))) if overrides else "no overrides"}; '
                    f'command <code>{_e(" ".join(map(str, prov.get("command") or [])))}</code>.</p>')
    for w in summary.get("warnings", []):
        body.append(f'<p class="marginal">warning: {_e(w.get("key"))}: {_e(w.get("message"))}</p>')
    body.append("<h2>Bandwidth separation</h2>")
    try:
        a = analysis.analyze(result, t0=min(2.0, 0.25 * sc.sim.t_final))  # a short run has a short transient
    except Exception as exc:  # noqa: BLE001 - an analysis that cannot run is reported, not fatal
        body.append(f'<p class="fail">not checked: {_e(exc)}</p>')
    else:
        verdicts = [c.verdict for c in a.bandwidth if c.verdict != "n/a"]
        overall = "fail" if "fail" in verdicts else "marginal" if "marginal" in verdicts else "ok"
        body.append(f'<p>Verdict: <span class="{overall}" id="verdict">{overall}</span> '
                    f"(elastic frequency &omega;<sub>e</sub> = {a.elastic_frequency:.4g} rad/s)</p>")
        body.append(_table(["check", "verdict", "measured", "requirement", "change"],
                           [[_e(c.name), f'<span class="{"na" if c.verdict == "n/a" else c.verdict}">{_e(c.verdict)}</span>',
                             _e(c.detail), _e(c.requirement), _e(c.change)] for c in a.bandwidth], left=5))
    body.append("<h2>Plots</h2>")
    body.append(_img(plots.overview_figure(result), f"overview of {sc.name}"))
    body.append("<h2>Scenario</h2>")
    body.append(f"<pre>{_e(_toml(sc.to_dict()))}</pre>")
    return _page(f"flexarm run {sc.name}", body)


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


def _maps(table, x: str, y: str | None, grid_keys: Sequence[str]) -> list[str]:
    """Heat maps (grid keys) or scatter maps (random keys) of RMS error and of stability."""
    status = np.array(table.column("status").to_pylist())
    rms = np.array(table.column("rms_error").to_pylist(), dtype=float)
    ok = status == "ok"
    xs = table.column(x).to_pylist()
    out = []
    if y is None:
        if not _is_number_column(xs):
            return ['<p class="note">No map: the swept key is not a number.</p>']
        xv = np.array(xs, dtype=float)
        fig = Figure(figsize=(8, 3.8), layout="constrained")
        ax = fig.subplots()
        ax.semilogy(xv[ok], rms[ok], "o", ms=3, label="ok")
        bad = ~ok & np.isfinite(rms) & (rms > 0)
        if bad.any():
            ax.semilogy(xv[bad], rms[bad], "x", color="tab:red", label="stopped")
        ax.set_xlabel(x)
        ax.set_ylabel("RMS error [rad]")
        ax.grid(True, alpha=0.4)
        ax.legend(fontsize="small")
        ax.set_title(f"RMS error over {x}")
        return [_img(fig, f"RMS error over {x}")]
    ys = table.column(y).to_pylist()
    if not (_is_number_column(xs) and _is_number_column(ys)):
        return ['<p class="note">No map: a swept key is not a number.</p>']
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
                                         ("Stability: share of runs that ended ok", share, "RdYlGn", "share ok")):
            fig = Figure(figsize=(8, 5.2), layout="constrained")
            ax = fig.subplots()
            if cmap == "viridis":  # a few runs near the edge of stability would wash out the rest
                shown = np.log10(data)
                finite = shown[np.isfinite(shown)]
                lo, hi = (np.percentile(finite, [0, 95]) if finite.size else (None, None))
                im = ax.imshow(shown, origin="lower", aspect="auto", cmap=cmap, vmin=lo, vmax=hi)
            else:
                im = ax.imshow(data, origin="lower", aspect="auto", cmap=cmap, vmin=0.0, vmax=1.0)
            for values, set_ticks in ((ux, ax.set_xticks), (uy, ax.set_yticks)):
                step = max(1, -(-len(values) // 12))  # at most about 12 labels
                set_ticks(range(0, len(values), step), [f"{v:.4g}" for v in values[::step]])
            ax.set_xlabel(x)
            ax.set_ylabel(y)
            cb = fig.colorbar(im, ax=ax, extend="max" if cmap == "viridis" else "neither")
            cb.set_label(f"log10 {label}" if cmap == "viridis" else label)
            if len(ux) * len(uy) <= 150:
                for i in range(len(uy)):
                    for j in range(len(ux)):
                        if np.isfinite(data[i, j]):
                            ax.text(j, i, f"{data[i, j]:.2g}", ha="center", va="center", fontsize=7, color="w"
                                    if cmap == "viridis" else "k")
            ax.set_title(title)
            out.append(_img(fig, title))
        return out
    for title, colour in (("RMS error", "rms"), ("Stability", "status")):
        fig = Figure(figsize=(8, 5.2), layout="constrained")
        ax = fig.subplots()
        if colour == "rms":
            good = ok & np.isfinite(rms) & (rms > 0)
            sc = ax.scatter(xv[good], yv[good], c=np.log10(rms[good]), s=14, cmap="viridis")
            fig.colorbar(sc, ax=ax).set_label("log10 RMS error [rad]")
        else:
            ax.scatter(xv[ok], yv[ok], s=14, color="tab:green", label="ok")
            if (~ok).any():
                ax.scatter(xv[~ok], yv[~ok], s=20, marker="x", color="tab:red", label="stopped, diverged or invalid")
            ax.legend(fontsize="small")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title(f"{title} over {x} and {y}")
        out.append(_img(fig, f"{title} over {x} and {y}"))
    return out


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


def sweep_report(sweep_dir: str | pathlib.Path, x: str | None = None, y: str | None = None, worst: int = 10) -> str:
    """The HTML page of a sweep folder."""
    from .sweep import SPEC_FILE, read_results

    sweep_dir = pathlib.Path(sweep_dir)
    try:
        meta = json.loads((sweep_dir / SPEC_FILE).read_text(encoding="utf-8"))
        spec = meta["spec"]
    except (OSError, json.JSONDecodeError, KeyError):
        raise ReportError(str(sweep_dir), f"is not a sweep folder (needs a readable {SPEC_FILE})") from None
    table = read_results(sweep_dir)
    keys = list(spec["grid"]) + list(spec["random"])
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
    body = [f"<h1>flexarm sweep: {_e(name)}</h1>",
            f'<p class="note">{n} of {total} variants of the scenario {_e(spec["scenario"]["name"])}'
            f'{"" if n == total else " (the sweep is not complete: rerun it to resume)"}; '
            f'{spec["samples"]} random draw(s) per grid point, seed {spec["seed"]}.</p>',
            "<h2>Outcome</h2>",
            _table(["status", "runs"], [[_e(k), str(v)] for k, v in counts.items()])]
    rms = np.array(table.column("rms_error").to_pylist(), dtype=float)
    fin = rms[np.isfinite(rms) & (np.array(status) == "ok")]
    if fin.size:
        body.append(f"<p>RMS error over the runs that ended ok: min {fin.min():.6g}, median {np.median(fin):.6g}, "
                    f"max {fin.max():.6g} rad.</p>")
    body.append("<h2>Swept keys</h2>")
    rows = [[_e(k), "grid", _e(_num(v))] for k, v in spec["grid"].items()]
    rows += [[_e(k), "random", _e(json.dumps(v))] for k, v in spec["random"].items()]
    body.append(_table(["key", "kind", "values"], rows, left=3))
    body.append("<h2>Maps</h2>")
    if x is None:
        body.append('<p class="note">No map: no swept key varies.</p>')
    else:
        body += _maps(table, x, y, list(spec["grid"]))
    # worst cases: runs that did not end ok first (earliest stop first), then the largest RMS error
    records = table.to_pylist()
    order = sorted(range(n), key=lambda i: (records[i]["status"] == "ok",
                                            records[i]["stop_time"] if records[i]["status"] != "ok" else 0.0,
                                            -(records[i]["rms_error"] if math.isfinite(records[i]["rms_error"]) else math.inf)))
    shown = order[:max(0, worst)]
    figs = ["rms_error", "max_abs_error", "peak_deflection", "peak_elastic_torque", "saturation_fraction"]
    body.append(f"<h2>Worst {len(shown)} cases</h2>")
    body.append(_table(["index", "status", *keys, "stop time", *figs],
                       [[f'<a href="#case-{records[i]["index"]}">{records[i]["index"]}</a>', _e(records[i]["status"]),
                         *[_num(records[i][k]) for k in keys], _num(records[i]["stop_time"]),
                         *[_num(records[i][f]) for f in figs]] for i in shown], left=2))
    base = spec["scenario"]
    for i in shown:
        r = records[i]
        case = _case_scenario(base, {k: r[k] for k in keys}, f"{name}_case{r['index']}")
        text = _toml(case)
        href = "data:application/toml;base64," + base64.b64encode(text.encode()).decode("ascii")
        body.append(f'<h3 id="case-{r["index"]}">Case {r["index"]}: {_e(r["status"])}</h3>')
        if r["reason"]:
            body.append(f"<p>{_e(r['reason'])}</p>")
        body.append(f'<p><a download="{_e(case["name"])}.toml" href="{href}">{_e(case["name"])}.toml</a> — '
                    f"run it with <code>flexarm run {_e(case['name'])}.toml</code></p>")
        body.append(f"<details><summary>scenario</summary><pre>{_e(text)}</pre></details>")
    limit = 2000
    body.append(f"<h2>All runs{'' if n <= limit else f' (the first {limit})'}</h2>")
    cols = ["index", *keys, *[c for c in table.column_names if c not in ("index", *keys, "warnings")]]
    body.append("<details><summary>table</summary>")
    body.append(_table(cols, [[_num(rec[c]) for c in cols] for rec in records[:limit]], left=1))
    body.append("</details>")
    return _page(f"flexarm sweep {name}", body)


def write_report(folder: str | pathlib.Path, out: str | pathlib.Path | None = None, **kwargs) -> pathlib.Path:
    """Writes the report of a run or sweep folder (default ``FOLDER/report.html``); returns its path."""
    from .io import atomic_write_text
    from .sweep import SPEC_FILE

    folder = pathlib.Path(folder)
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
    p.add_argument("folder", help="a run folder (trace.csv, summary.json) or a sweep folder (sweep.json, parts/)")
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
        print(f"flexarm report: {exc}", file=sys.stderr)
        return EXIT_FAILURE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

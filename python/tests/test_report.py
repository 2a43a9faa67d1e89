"""flexarm.report: one self-contained page for a run or a sweep; its links lead to real scenarios."""

from __future__ import annotations

import base64
import io
import re

import numpy as np
import pytest

import flexarm
from flexarm import analysis
from flexarm.report import main
from figure_checks import check_figure, record_figures

pytest.importorskip("pyarrow")

from flexarm.sweep import Sweep, run_sweep  # noqa: E402


def _images(page: str) -> list[np.ndarray]:
    from matplotlib.image import imread

    srcs = re.findall(r'<img [^>]*src="([^"]+)"', page)
    assert srcs and all(s.startswith("data:image/png;base64,") for s in srcs)
    return [imread(io.BytesIO(base64.b64decode(s.split(",", 1)[1])), format="png") for s in srcs]


def _self_contained(page: str) -> None:
    assert "Content-Security-Policy" in page and "default-src 'none'" in page
    text = re.sub(r'"data:[^"]*"', '""', page)  # base64 may hold any two characters
    assert not re.search(r"(?i)(https?:|//[a-z0-9.-]+/|<script|<link|@import|url\()", text)
    for img in _images(page):
        assert img.shape[0] > 100 and float(np.std(img[..., :3])) > 0.02  # drawn, not blank


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("sw") / "gains"
    sw = Sweep(None, grid={"plant.stiffness": [5.0, 20.0, 40.0], "controller.k_s": [1.0, 5.0, 400.0]},
               overrides={"sim.t_final": 2.0, "controller.k_pm": 2000.0}, name="gains")
    table = run_sweep(sw, out, progress=False)
    assert "ok" in table.column("status").to_pylist() and set(table.column("status").to_pylist()) != {"ok"}
    return out


def test_sweep_report_maps_and_worst_cases_that_rerun_to_their_rows(sweep_dir, monkeypatch):
    figures = record_figures(monkeypatch)
    assert main([str(sweep_dir), "--worst", "4"]) == 0
    page = (sweep_dir / "report.html").read_text(encoding="utf-8")
    _self_contained(page)
    assert len(_images(page)) == 2  # the RMS heat map and the stability map
    for fig in figures:  # the swept keys' units on the axes, the colour bars' units, no offset text
        check_figure(fig, "sweep report")
    heat = figures[0].axes[0]
    assert heat.get_xlabel() == "plant.stiffness [N·m/rad]" and heat.get_ylabel() == "controller.k_s [N·m·s/rad]"
    assert [t.get_text() for t in heat.get_yticklabels()] == ["1", "5", "400"]
    assert "RMS error [rad]" in {ax.get_ylabel() for ax in figures[0].axes}
    from flexarm.report import _tick_texts

    assert _tick_texts([6.5392, 8.5513, 10.5634]) == ["6.5", "8.6", "11"]
    assert _tick_texts([1.0, 1.01, 1.02]) == ["1", "1.01", "1.02"] and _tick_texts([2e-7, 4e-7]) == ["2e-07", "4e-07"]
    assert "RMS error (median" in page and "Stability: share of runs" in page
    links = re.findall(r'href="#(case-\d+)"', page)
    assert len(links) == 4 and all(f'id="{a}"' in page for a in links)
    from flexarm.sweep import read_results

    rows = {r["index"]: r for r in read_results(sweep_dir).to_pylist()}
    tomls = re.findall(r'download="[^"]+" href="data:application/toml;base64,([^"]+)"', page)
    assert len(tomls) == 4
    first = rows[int(links[0].split("-")[1])]
    assert first["status"] != "ok"  # stopped runs come first
    for link, b64 in zip(links, tomls):
        path = sweep_dir.parent / f"{link}.toml"
        path.write_bytes(base64.b64decode(b64))
        s = flexarm.simulate(flexarm.load_scenario(path)).summary
        row = rows[int(link.split("-")[1])]
        assert s.status == row["status"] and s.steps == row["steps"]
        if s.ok:
            assert abs(s.rms_error - row["rms_error"]) < 1e-12


def test_sweep_report_over_random_keys_and_errors(tmp_path, capsys, monkeypatch):
    out = tmp_path / "mc"
    run_sweep(Sweep(None, random={"plant.link_inertia": {"uniform": [0.2, 0.5]}, "plant.stiffness": {"uniform": [10, 40]}},
                    samples=12, overrides={"sim.t_final": 1.0}), out, progress=False)
    figures = record_figures(monkeypatch)
    assert main([str(out), "--out", str(tmp_path / "mc.html")]) == 0
    for fig in figures:
        check_figure(fig, "Monte Carlo report")
    page = (tmp_path / "mc.html").read_text(encoding="utf-8")
    _self_contained(page)
    assert "RMS error over plant.link_inertia and plant.stiffness" in page
    assert main([str(out), "--x", "plant.damping"]) == 2
    assert "not a swept key" in capsys.readouterr().err
    assert main([str(tmp_path / "nothing")]) == 2
    assert main([str(tmp_path)]) == 2  # neither a run nor a sweep folder
    assert not (tmp_path / "report.html").exists()


def _run_folder(path, scenario: flexarm.Scenario, with_file: bool):
    r = flexarm.simulate(scenario)
    r.write_csv(path / "trace.csv")
    r.write_summary(path / "summary.json")
    if with_file:
        (path / "scenario.json").write_text(__import__("json").dumps(scenario.to_dict()))
    return r


def test_run_report_plots_summary_and_the_bandwidth_verdict(tmp_path, capsys):
    sc = flexarm.load_scenario("soft_joint", {"sim.t_final": 3.0})
    _run_folder(tmp_path, sc, with_file=True)
    assert main([str(tmp_path)]) == 0
    page = (tmp_path / "report.html").read_text(encoding="utf-8")
    _self_contained(page)
    checks = analysis.analyze(sc).bandwidth
    verdicts = {c.verdict for c in checks}
    want = "fail" if "fail" in verdicts else "marginal" if "marginal" in verdicts else "ok"
    assert f'id="verdict">{want}<' in page
    assert all(c.name in page for c in checks)
    assert "rms_error" in page and "Bandwidth separation" in page
    assert '<th>unit</th>' in page  # the summary table says each figure's unit
    for figure, unit in (("rms_error", "rad"), ("J_hat_final", "kg·m²"), ("elastic_frequency", "rad/s")):
        assert re.search(rf'<td class="l">{figure}</td><td>[^<]*</td><td>{unit}</td>', page), figure


def test_run_report_needs_the_runs_scenario(tmp_path, capsys):
    sc = flexarm.load_scenario(None, {"sim.t_final": 2.0})
    _run_folder(tmp_path, sc, with_file=False)
    assert main([str(tmp_path)]) == 2  # the built-in benchmark has another grid
    assert "pass the run's scenario with --scenario" in capsys.readouterr().err
    assert not (tmp_path / "report.html").exists()
    (tmp_path.parent / "given.json").write_text(__import__("json").dumps(sc.to_dict()))
    assert main([str(tmp_path), "--scenario", str(tmp_path.parent / "given.json")]) == 0
    assert (tmp_path / "report.html").is_file()


def _margin_rows(page: str) -> dict[str, list[str]]:
    """The linear section's margins table: loop -> its cells, as the page shows them (unescaped)."""
    import html

    section = page.split("<h2>Linear analysis</h2>", 1)[1].split("<h2>", 1)[0]
    rows = re.findall(r"<tr>(.*?)</tr>", section, flags=re.S)
    cells = [[html.unescape(re.sub(r"<[^>]+>", "", c)) for c in re.findall(r"<t[dh][^>]*>(.*?)</t[dh]>", r, flags=re.S)]
             for r in rows]
    assert cells[0] == ["loop", "gain margin [dB]", "phase crossover [rad/s]", "phase margin [deg]",
                        "gain crossover [rad/s]", "delay margin [s]", "closed loop"]
    return {r[0].split(" ")[0]: r[1:] for r in cells[1:]}


def test_run_report_holds_the_margins_linear_margins_gives(tmp_path):
    """A sampled benchmark run's page: the margins of the continuous and the sampled loop as linear.margins gives
    them (to the printed digits), the Bode/pole-zero figure drawn; a loop that cannot be linearised says why."""
    from flexarm import linear

    over = {"sim.t_final": 0.3, "controller.sample_period": 1e-2, "controller.delay_samples": 1}
    sc = flexarm.load_scenario(None, over)
    _run_folder(tmp_path, sc, with_file=True)
    assert main([str(tmp_path)]) == 0
    page = (tmp_path / "report.html").read_text(encoding="utf-8")
    _self_contained(page)
    assert len(_images(page)) == 2  # the linear figure and the overview
    rows = _margin_rows(page)
    assert list(rows) == ["continuous", "sampled"]
    for name, m in (("continuous", linear.margins(None, overrides={"sim.t_final": 0.3})), ("sampled", linear.margins(sc))):
        cells = rows[name]
        want = ["inf" if m["gain_margin"] == float("inf") else f"{m['gain_margin_db']:.4g}",
                "–" if m["gain_margin"] == float("inf") else f"{m['phase_crossover']:.4g}",
                f"{m['phase_margin']:.4g}", f"{m['gain_crossover']:.4g}", f"{m['delay_margin']:.4g}", "stable"]
        assert cells == want, name
    assert rows["sampled"][0] != "inf"  # the sampled loop has a gain margin: the two rows differ
    from flexarm.report import _linear

    # the run folder's analysis_linear.png is the page's when analysis.json beside it has these margins
    import json
    import math

    fake = b"\x89PNG\r\n\x1a\n" + b"analyze's figure"
    (tmp_path / "analysis_linear.png").write_bytes(fake)
    saved = {k: {n: (v if not isinstance(v, float) or math.isfinite(v) else None) for n, v in m.items()}
             for k, m in linear.loop_margins(sc).items()}
    (tmp_path / "analysis.json").write_text(json.dumps({"margins": saved}))
    uri = "data:image/png;base64," + base64.b64encode(fake).decode("ascii")
    assert _linear(sc, tmp_path)["linear_image"]["src"] == uri
    saved["sampled"]["phase_margin"] += 1e-3  # another loop's figure: drawn again
    (tmp_path / "analysis.json").write_text(json.dumps({"margins": saved}))
    drawn = _linear(sc, tmp_path)["linear_image"]["src"]
    assert drawn != uri and drawn.startswith("data:image/png;base64,iVBOR")
    bs = _linear(flexarm.load_scenario(None, {"controller.inner_loop": "backstepping"}))
    assert bs["margins"] == [] and bs["linear_image"] is None
    assert bs["margins_reason"].startswith("controller.inner_loop: backstepping is a dynamic law")

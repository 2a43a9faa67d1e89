"""An arm's plots (one axis per joint and per unit), and analyze and report on an arm: never a traceback."""

import io
import subprocess
import sys

import numpy as np
import pytest

import flexarm
from flexarm import arm, plots

pytestmark = pytest.mark.skipif(not arm.available, reason="flexarm built without Pinocchio")


@pytest.fixture(scope="module")
def two_link():
    return flexarm.simulate("two_link_planar", sim__t_final=0.2)


def _draw(fig):
    fig.savefig(io.BytesIO(), format="png", dpi=40)  # mathtext parses the labels here
    return fig


def test_every_plot_of_an_arm_draws_with_one_axis_per_joint_and_units(two_link):
    figs = dict(plots._figures(two_link))
    assert sorted(figs) == ["deflection.png", "error.png", "estimates.png", "overview.png", "torque.png",
                            "tracking.png"]
    for name, fig in figs.items():
        _draw(fig)
        shown = [ax for ax in fig.axes if ax.get_visible()]
        assert all("[" in ax.get_ylabel() and "]" in ax.get_ylabel() for ax in shown), name
        assert any(ax.get_xlabel() == "time [s]" for ax in shown), name
    assert len(figs["tracking.png"].axes) == 2 and len(figs["overview.png"].axes) == 4 * 2
    units = {ax.get_ylabel() for ax in figs["estimates.png"].axes}
    assert units == {"mass [kg]", "first moment [kg·m]", "inertia [kg·m²]", "damping [N·m·s/rad]"}
    # each joint's axis holds that joint's signal only
    ax = figs["tracking.png"].axes[1]
    assert {line.get_label() for line in ax.get_lines()} == {"$q_{d,2}$", "$q_{2}$", r"$\theta_{2}$"}


def test_labels_have_one_subscript_each():
    assert plots._sym("q", "_3", "d") == "$q_{d,3}$"
    assert plots._sym("q", "") == "$q$" and plots._sym("e", "_1") == "$e_{1}$"


def test_thinning_keeps_every_peak():
    t = np.linspace(0.0, 1.0, 100_001)
    y = np.sin(40 * t)
    y[54_321] = 7.0
    tt, yy = plots._thin(t, y)
    assert len(tt) <= plots._MAX_POINTS + 2 and np.all(np.diff(tt) > 0)
    assert yy.max() == 7.0 and yy.min() == y.min()


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "flexarm", *args], capture_output=True, text=True, cwd=cwd)


def test_run_with_plots_then_report_and_analyze_of_an_arm(tmp_path):
    p = _cli("scenario", "show", "two_link_planar", "--set", "sim.t_final=0.2", cwd=tmp_path)
    (tmp_path / "arm.toml").write_text(p.stdout, encoding="utf-8")
    p = _cli("run", "arm.toml", "--out", "arm", cwd=tmp_path)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr
    assert (tmp_path / "arm" / "overview.png").stat().st_size > 10_000
    p = _cli("analyze", "arm", "--scenario", "arm.toml", "--points", "3", cwd=tmp_path)
    assert p.returncode == 0 and not p.stderr, p.stderr
    assert p.stdout.startswith("analysis of two_link_planar (n-joint arm")
    p = _cli("report", "arm", "--scenario", "arm.toml", cwd=tmp_path)
    assert p.returncode == 0 and not p.stderr, p.stderr
    page = (tmp_path / "arm" / "report.html").read_text(encoding="utf-8")
    assert "not linearised" not in page and "not checked" not in page and page.count("<img") >= 3

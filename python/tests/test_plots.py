"""The one-joint plots draw thinned lines that keep what a reader sees: every extreme, the first and the last sample."""

import numpy as np
import pytest

import flexarm
from flexarm import plots


def _check_thin(t, y):
    tt, yy = plots._thin(t, y)
    assert len(tt) <= plots._MAX_POINTS + 4 and np.all(np.diff(tt) > 0)
    assert (tt[0], tt[-1]) == (t[0], t[-1]) and np.array_equal(yy[[0, -1]], y[[0, -1]], equal_nan=True)
    assert np.nanmin(yy) == np.nanmin(y) and np.nanmax(yy) == np.nanmax(y)
    assert np.all(np.isin(tt, t))


@pytest.mark.parametrize("n", [4001, 6000, 24_001])
def test_thinning_keeps_extremes_and_both_ends(n):
    t = np.linspace(0.0, 12.0, n)
    rising = t**2  # the first sample is the minimum of its bucket, the last the maximum
    wave = 1.0 - np.cos(3 * t) + 0.01 * t  # both ends lie inside their buckets, away from the extremes
    spiky = np.sin(5 * t)
    spiky[n // 3], spiky[2 * n // 3] = 4.0, -4.0
    flat = np.full(n, 0.25)  # every bucket's minimum is its maximum
    holes = np.sin(t)
    holes[:50] = np.nan
    for y in (rising, wave, spiky, flat, holes, -wave):
        _check_thin(t, y)


def test_every_one_joint_line_is_thinned_and_keeps_its_signal(monkeypatch):
    r = flexarm.simulate("benchmark", sim__t_final=0.3)
    monkeypatch.setattr(plots, "_MAX_POINTS", 64)  # the short run's 601 samples stand for a long run's
    signals = [*r.columns.values(), r.theta - r.q]
    ranges = {(float(np.min(s)), float(np.max(s))) for s in signals}
    lines = 0
    for name, fig in plots._figures(r):
        for ax in fig.axes:
            for line in ax.get_lines():
                t, y = (np.asarray(v, dtype=float) for v in line.get_data())
                if len(t) == 2 and y[0] == y[1]:
                    continue  # a reference level (axhline)
                assert len(t) <= 64 + 4, (name, line.get_label())
                assert (t[0], t[-1]) == (r.t[0], r.t[-1]), (name, line.get_label())
                assert (float(y.min()), float(y.max())) in ranges, (name, line.get_label())
                lines += 1
    assert lines >= 2 * 9  # overview and panels: q_d, q, theta, the two estimates, e, deflection, u, tau_s


def _margins(fig):
    """[in] The space between the figure's edges and what it draws (left, bottom, right, top)."""
    box = fig.get_tightbbox(fig.canvas.get_renderer())
    w, h = fig.get_size_inches()
    return box.x0, box.y0, w - box.x1, h - box.y1


def test_run_plots_are_laid_out_without_constrained_layout_and_half_drawn_in_a_child(monkeypatch):
    """The run's one-joint figures get margins measured from their texts (_fit_column: nothing cut off
    at any edge, no more than a few points of white) and no overlap between a row's title and the
    row above; what a forked child draws (the overview, the estimates) is byte for byte what is
    drawn here."""
    import io

    from figure_checks import check_figure, record_figures

    r = flexarm.simulate("soft_joint", sim__t_final=0.3)
    figures = record_figures(monkeypatch)
    forked = {}
    names = plots.write_plots(r, lambda n, fill: fill(_Sink(forked, n)), parallel=True)
    assert names == ["overview.png", *(f"{stem}.png" for stem in plots.PANELS)] and set(forked) == set(names)
    assert len(figures) == len(names) - len(plots._CHILD_PLOTS)  # the child's figures are not drawn here
    for name in plots._CHILD_PLOTS:
        here = io.BytesIO()
        plots.png_writer(plots._figure(r, name), 110)(here)
        assert forked[name] == here.getvalue(), name
    assert len(figures) == len(names)  # with those drawn here
    for fig in figures:
        assert fig.get_layout_engine() is None
        check_figure(fig, "run plot")
        assert all(0.0 <= m <= 0.15 for m in _margins(fig)), _margins(fig)
        renderer = fig.canvas.get_renderer()
        rows = sorted((ax for ax in fig.axes if ax.get_title()), key=lambda ax: -ax.get_position().y0)
        for upper, lower in zip(rows, rows[1:]):  # a title sits below the axes above it
            assert lower.title.get_window_extent(renderer).y1 < upper.get_window_extent(renderer).y0


def test_a_failing_child_leaves_its_figures_to_this_process(monkeypatch):
    """A child that fails, at once or after one of its figures, is no error: pngs() is None (the
    caller then draws those figures itself, where an error, if any, is raised as without the child),
    and the child is reaped."""
    import os

    r = flexarm.simulate("soft_joint", sim__t_final=0.05)
    parent = os.getpid()

    def fails_in_the_child(result):
        if os.getpid() != parent:
            raise RuntimeError("the child fails")
        raise AssertionError("not called here")

    monkeypatch.setattr(plots, "overview_figure", fails_in_the_child)
    for names in (("overview.png",), ("error.png", "overview.png")):  # nothing sent; one of two sent
        worker = plots._PlotWorker(r, names)
        pid = worker.pid
        assert worker.pngs() is None and worker.pid is None
        with pytest.raises(ChildProcessError):
            os.waitpid(pid, os.WNOHANG)
        worker.close()  # a second close is harmless


class _Sink:
    """A binary file that keeps its bytes in ``store[name]``."""

    def __init__(self, store, name):
        self.store, self.name = store, name
        store[name] = b""

    def write(self, data):
        self.store[self.name] += bytes(data)
        return len(data)

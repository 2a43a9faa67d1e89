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

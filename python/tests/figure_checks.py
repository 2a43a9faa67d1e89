"""Checks of a drawn matplotlib figure a control engineer would put in a paper: every axis label
carries a unit, and no axis shows offset or multiplier text beside its ticks."""

from __future__ import annotations

import re

_UNIT = re.compile(r"\[[^\[\]]+\]")


def _drawn(ax) -> bool:
    return ax.get_visible() and bool(ax.lines or ax.images or ax.collections or ax.get_ylabel())


def check_figure(fig, what: str) -> None:
    """Call after the figure was saved (offset texts are set while it draws)."""
    title = fig.get_suptitle() if hasattr(fig, "get_suptitle") else ""
    where = f"{what} {title!r}"
    axes = [ax for ax in fig.axes if _drawn(ax)]
    assert axes, f"{where}: no axes drawn"
    xlabels = [ax.get_xlabel() for ax in axes if ax.get_xlabel()]
    assert xlabels, f"{where}: no axis has an x label"
    for ax in axes:
        y = ax.get_ylabel()
        assert y, f"{where}: an axis ({ax.get_title()!r}) has no y label"
        for label in (y, ax.get_xlabel()):
            assert not label or _UNIT.search(label), f"{where}: axis label {label!r} has no [unit]"
        for axis in (ax.xaxis, ax.yaxis):
            text = axis.get_offset_text().get_text()
            assert text == "", f"{where}: axis {axis.get_label_text()!r} shows offset text {text!r}"


def record_figures(monkeypatch) -> list:
    """Every figure flexarm writes as PNG from now on (``flexarm.plots.png_writer``) lands in the list;
    the run's overview is drawn in this process, not in a forked child (whose figure would not land here)."""
    from flexarm import plots

    monkeypatch.setattr(plots, "_can_fork", lambda: False)
    seen: list = []
    original = plots.png_writer

    def writer(fig, dpi=110):
        seen.append(fig)
        return original(fig, dpi)

    monkeypatch.setattr(plots, "png_writer", writer)
    return seen


def marks_spread(ax) -> float:
    """How far apart the marks of ``ax`` (its lines drawn with markers and no line) lie, as the
    larger of their x and y extents in fractions of the axis (0: all on one spot)."""
    import numpy as np

    pts = [np.column_stack([line.get_xdata(), line.get_ydata()]) for line in ax.lines
           if line.get_linestyle() in ("None", "none", "", " ") and line.get_marker() not in (None, "None", "none", "")]
    if not pts:
        return 0.0
    frac = ax.transLimits.transform(np.concatenate(pts).astype(float))  # data -> axes fractions
    return float(np.max(np.ptp(frac, axis=0)))


def check_pole_map(fig, what: str) -> None:
    """Some axis of ``fig`` shows its marks (eigenvalues, poles) spread over at least a quarter of
    its width or height: a map whose marks all sit on one spot tells nothing."""
    spreads = [marks_spread(ax) for ax in fig.axes]
    assert spreads and max(spreads) >= 0.25, f"{what}: every mark sits on one spot (spread {max(spreads, default=0):.3f} of the axis)"

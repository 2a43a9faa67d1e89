"""Plots of a run (matplotlib, no pyplot state: works headless and inside notebooks)."""

from __future__ import annotations

import pathlib
from typing import IO, Callable, Iterator

import numpy as np

from matplotlib.figure import Figure

from .beam import link_model, mode_shape_figure
from .io import atomic_write
from .linear import linear_figure
from .numerics import regressor
from .scenario import ScenarioError

__all__ = ["overview_figure", "save_plots", "write_plots", "start_plots", "PendingPlots", "plain_ticks", "png_writer", "PANELS", "analysis_figures",
           "save_analysis_plots"]


_MAX_POINTS = 4000  # points drawn per line; more do not show at these sizes


def _thin(t, y):
    """(t, y) with at most about _MAX_POINTS points: each bucket of samples keeps its minimum and
    maximum, in time order, so peaks and the envelope stay as they are; the first and the last
    sample are always kept, so every line starts and ends where its signal does."""
    n = len(t)
    if n <= _MAX_POINTS:
        return t, y
    k = -(-n // (_MAX_POINTS // 2))
    m = n // k * k
    lo = np.where(np.isnan(y), np.inf, y)  # a gap is no extreme
    hi = np.where(np.isnan(y), -np.inf, y)
    base = np.arange(0, m, k)
    idx = [[0, n - 1], base + lo[:m].reshape(-1, k).argmin(axis=1), base + hi[:m].reshape(-1, k).argmax(axis=1)]
    if m < n:  # the samples after the last full bucket: one bucket more
        idx += [[m + lo[m:].argmin(), m + hi[m:].argmax()]]
    idx = np.unique(np.concatenate(idx))
    return t[idx], y[idx]


def _series(r, base: str) -> list[tuple[str, "object"]]:
    """(suffix, column) of a signal: the column itself, or one column a joint (``q_1 ... q_n``)."""
    if base in r.columns:
        return [("", r.columns[base])]
    out, i = [], 1
    while f"{base}_{i}" in r.columns:
        out.append((f"_{i}", r.columns[f"{base}_{i}"]))
        i += 1
    return out


def _sym(base: str, sfx: str, sub: str = "") -> str:
    """A mathtext symbol with one subscript: ``_sym("q", "_2", "d")`` is ``$q_{d,2}$`` (never ``q_d_2``,
    which mathtext refuses as a double subscript)."""
    parts = [x for x in (sub, sfx.lstrip("_")) if x]
    return f"${base}_{{{','.join(parts)}}}$" if parts else f"${base}$"


_THETA = r"\theta"


def _tracking(ax, r):
    for sfx, col in _series(r, "q_ref"):
        ax.plot(*_thin(r.t, col), "--", color="0.3", label=_sym("q", sfx, "d"))
    for sfx, col in _series(r, "q"):
        ax.plot(*_thin(r.t, col), label=_sym("q", sfx) + " (link)")
    for sfx, col in _series(r, "theta"):
        ax.plot(*_thin(r.t, col), alpha=0.75, label=_sym(_THETA, sfx) + " (motor)")
    ax.set_ylabel("angle [rad]")
    ax.set_title("Tracking")


def _is_link(r) -> bool:
    return r.scenario.plant.kind == "flexible_link"


def _estimates(ax, r):
    """The inertia estimate on the left axis, the damping estimate on a right one (one axis per unit),
    each against its true value (dotted) in its line's colour."""
    if "J_hat" not in r.columns:  # an arm: every estimate column (its own plots have one axis per unit)
        for name in [c for c in r.columns if "_hat" in c][:12]:
            ax.plot(*_thin(r.t, r.columns[name]), label=name)
        ax.set_title("Parameter estimates (the first 12)")
        ax.set_ylabel("estimate [kg, kg·m, kg·m², N·m·s/rad]")
        return
    if _is_link(r):  # the estimates stand for the rigid-body inertia and the hub friction
        J, b = link_model(r.scenario, exact_modes=1, points=2).M_qq, r.scenario.plant.hub_damping
        names = (r"$\hat J$", r"$\hat b$", rf"$M_{{qq}}$ = {J:.4g}", rf"$b_h$ = {b:g}")
        ax.set_title("Estimates against the rigid-body inertia and the hub damping")
    else:  # the one-joint estimates against the true values
        J, b = r.scenario.plant.link_inertia, r.scenario.plant.link_damping
        names = (r"$\hat J_\ell$", r"$\hat b_\ell$", rf"$J_\ell$ = {J:g}", rf"$b_\ell$ = {b:g}")
        ax.set_title("Parameter estimates against the true values")
    twin = ax.twinx()
    (lj,) = ax.plot(*_thin(r.t, r.J_hat), color="tab:blue", label=names[0])
    (lb,) = twin.plot(*_thin(r.t, r.b_hat), color="tab:orange", label=names[1])
    tj = ax.axhline(J, ls=":", color="tab:blue", label=names[2])
    tb = twin.axhline(b, ls=":", color="tab:orange", label=names[3])
    ax.set_ylabel("inertia [kg·m²]", color="tab:blue")
    twin.set_ylabel("damping [N·m·s/rad]", color="tab:orange")
    ax.legend([lj, tj, lb, tb], [h.get_label() for h in (lj, tj, lb, tb)], loc="best", fontsize="small")


def _error(ax, r):
    for sfx, col in _series(r, "error"):
        ax.plot(*_thin(r.t, col), label=f"{_sym('e', sfx)} = {_sym('q', sfx)} − {_sym('q', sfx, 'd')}")
    ax.set_ylabel("error [rad]")
    ax.set_title(f"Tracking error (RMS {r.summary.rms_error:.6f} rad)")


def _deflection(ax, r):
    if _is_link(r):
        ax.plot(*_thin(r.t, r.tip_deflection * 1e3), label="w(L) (tip)")
        ax.set_ylabel("deflection [mm]")
        ax.set_title("Tip deflection")
        return
    for (sfx, q), (_, th) in zip(_series(r, "q"), _series(r, "theta")):
        ax.plot(*_thin(r.t, th - q), label=f"{_sym(_THETA, sfx)} − {_sym('q', sfx)}")
    limit = r.scenario.limits.max_deflection
    if limit > 0:
        for sign in (1, -1):
            ax.axhline(sign * limit, ls="--", color="tab:red", label="limit" if sign > 0 else None)
    ax.set_ylabel("deflection [rad]")
    ax.set_title("Joint deflection")


def _torque(ax, r):
    if _is_link(r):
        ax.plot(*_thin(r.t, r.motor_torque), label="u (hub)")
        ax.plot(*_thin(r.t, r.elastic_torque), alpha=0.8, label="EI w''(0) (root moment)")
        ax.set_ylabel("torque [N·m]")
        ax.set_title("Hub torque and root bending moment")
        return
    for sfx, col in _series(r, "motor_torque"):
        ax.plot(*_thin(r.t, col), label=_sym("u", sfx) + " (motor)")
    for sfx, col in _series(r, "elastic_torque"):
        ax.plot(*_thin(r.t, col), alpha=0.8, label=_sym(r"\tau", sfx, "s") + " (elastic)")
    ax.set_ylabel("torque [N·m]")
    ax.set_title("Motor and elastic torque")


#: file stem -> drawing function
PANELS = {"tracking": _tracking, "estimates": _estimates, "error": _error, "deflection": _deflection, "torque": _torque}


def _finish(ax):
    ax.grid(True, alpha=0.4)
    if ax.get_legend() is None:
        ax.legend(loc="best", fontsize="small")
    ax.set_xlabel("time [s]")


def plain_ticks(fig: Figure) -> Figure:
    """Tick labels as plain numbers on every linear axis of ``fig``: no offset ("+3.133") and no
    multiplier ("1e-5") beside the axis, whose values a reader would have to add up."""
    from matplotlib.ticker import ScalarFormatter

    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            fmt = axis.get_major_formatter()
            if isinstance(fmt, ScalarFormatter):
                fmt.set_useOffset(False)
                fmt.set_scientific(False)
    return fig


def png_writer(fig: Figure, dpi: int = 110) -> Callable[[IO[bytes]], None]:
    """``fill(file)``: ``fig`` as PNG into the file, its ticks plain (:func:`plain_ticks`)."""
    return lambda fh: plain_ticks(fig).savefig(fh, format="png", dpi=dpi)


# ------------------------------------------------------------------------------------------------
# Margins measured once: what constrained layout finds for a column of axes, without its two extra
# passes over every artist (it costs more than half of a figure's savefig)
# ------------------------------------------------------------------------------------------------

_PAD = 4.0 / 72  # [in] around the figure and between neighbouring decorations (constrained layout's 3 pt, and 1 more)


def _tick_params(axis) -> tuple[bool, float, float, float]:
    """(labels shown, label size [pt], pad [pt], tick length outside the axes [pt]) of ``axis``'s major
    ticks, from its settings rather than from Tick objects (the draw makes those)."""
    import matplotlib as mpl

    kw, name = axis._major_tick_kw, axis.axis_name
    shown = kw.get("label1On", True) or kw.get("label2On", False)
    size = mpl.font_manager.FontProperties(size=kw.get("labelsize", mpl.rcParams[f"{name}tick.labelsize"])).get_size_in_points()
    length = kw.get("size", mpl.rcParams[f"{name}tick.major.size"])
    direction = kw.get("tickdir", mpl.rcParams[f"{name}tick.direction"])
    out = length if direction == "out" else length / 2 if direction == "inout" else 0.0
    return bool(shown), size, kw.get("pad", mpl.rcParams[f"{name}tick.major.pad"]), out


def _tick_label_extent(renderer, axis, horizontal: bool) -> float:
    """[px] The widest (``horizontal``) or tallest tick label ``axis`` will draw, from its locator and
    formatter as the draw calls them, measured with the renderer's text metrics (cached by font)."""
    from matplotlib.font_manager import FontProperties

    shown, size, _, _ = _tick_params(axis)
    if not axis.get_visible() or not shown:
        return 0.0
    lo, hi = sorted(axis.get_view_interval())
    locs = [x for x in axis.get_majorticklocs() if lo - 1e-9 * abs(hi - lo) <= x <= hi + 1e-9 * abs(hi - lo)]
    labels = [t for t in axis.get_major_formatter().format_ticks(locs) if t]
    if not labels:
        return 0.0
    if not horizontal:  # a text's line is as tall as "lp" (how matplotlib lays out every line), digits or not
        labels = labels + ["lp"]
    prop = FontProperties(size=size)
    ext = [renderer.get_text_width_height_descent(t, prop, ismath=False) for t in labels]
    return max(w for w, _, _ in ext) if horizontal else max(h for _, h, _ in ext)


def _text_height(renderer, text) -> float:
    """[px] The height of a drawn text across its reading direction (0 for an empty one)."""
    if not text.get_text() or not text.get_visible():
        return 0.0
    bb = text.get_window_extent(renderer)
    return bb.width if text.get_rotation() % 180 == 90 else bb.height


def _fit_column(fig: Figure) -> Figure:
    """Lay out a figure of one column of axes (``fig.subplots(n, 1)``, twin axes allowed) with margins
    measured from its own texts: titles, axis labels and the tick labels its locators will draw.
    Such a figure comes out as constrained layout lays it out (a few points more white at most),
    but it is drawn once when saved: constrained layout adds a layout pass that measures every
    artist twice, more than half of savefig's time. Ticks are made plain first (:func:`plain_ticks`)."""
    import matplotlib as mpl
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    plain_ticks(fig)
    fig.set_layout_engine("none")
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    renderer = canvas.get_renderer()
    dpi = fig.dpi
    pt = dpi / 72  # px per point
    W, H = fig.get_size_inches()
    rows = sorted({ax.get_subplotspec().rowspan.start for ax in fig.axes
                   if ax.get_subplotspec() is not None and ax.get_visible()})
    for ax in fig.axes:  # the titles at the axes' top (nothing is drawn above an axes here): matplotlib
        if ax.get_title():  # otherwise measures every axis again at each draw to place them
            ax.set_title(ax.get_title(), y=1.0, fontsize=ax.title.get_fontsize())
    sup = fig._suptitle
    top_sup = 0.0
    if sup is not None and sup.get_text():  # the suptitle one pad below the top, the axes one pad below it
        sup.set_y(1 - _PAD / H)
        top_sup = _text_height(renderer, sup) / dpi + _PAD
    for _ in range(2):  # tick locations depend on the axes' length: once more with the fitted one
        left = right = 0.0
        above = {r: 0.0 for r in rows}
        below = {r: 0.0 for r in rows}
        for ax in fig.axes:
            spec = ax.get_subplotspec()
            if spec is None or not ax.get_visible():
                continue
            r = spec.rowspan.start
            y = ax.yaxis  # its tick labels and label, left (or right: a twin's)
            width, label = _tick_label_extent(renderer, y, True), _text_height(renderer, y.label)
            _, _, pad, out = _tick_params(y)
            need = (width + (pad + out) * pt + (label + y.labelpad * pt if label else 0.0)) / dpi
            if y.get_label_position() == "right" or y.get_ticks_position() == "right":
                right = max(right, need)
            else:
                left = max(left, need)
            title = max(_text_height(renderer, t) for t in (ax.title, ax._left_title, ax._right_title))
            if title:
                above[r] = max(above[r], title / dpi + mpl.rcParams["axes.titlepad"] / 72)
            if not ax.xaxis.get_visible():  # a twin's hidden x axis
                continue
            height = _tick_label_extent(renderer, ax.xaxis, False)
            xl = _text_height(renderer, ax.xaxis.label)
            _, _, pad, out = _tick_params(ax.xaxis)
            below[r] = max(below[r], (out * pt + (height + pad * pt if height else 0.0)
                                      + (xl + ax.xaxis.labelpad * pt if xl else 0.0)) / dpi)
        n = len(rows)
        top_in = _PAD + top_sup + above[rows[0]]
        bottom_in = _PAD + below[rows[-1]]
        gap = max([below[a] + above[b] + _PAD for a, b in zip(rows, rows[1:])] or [0.0])
        axes_h = max((H - top_in - bottom_in - (n - 1) * gap) / n, 0.1 * H / n)
        fig.subplots_adjust(left=min((_PAD + left) / W, 0.45), right=max(1 - (_PAD + right) / W, 0.55),
                            top=1 - top_in / H, bottom=bottom_in / H, hspace=gap / axes_h if n > 1 else 0.2)
    return fig


# ------------------------------------------------------------------------------------------------
# An n-joint arm: small multiples, one axis per joint and per unit
# ------------------------------------------------------------------------------------------------

def _is_arm(r) -> bool:
    return r.scenario.plant.kind == "flexible_joint"


def _joint_labels(r) -> list[str]:
    from . import arm

    n = arm.joint_count(r)
    try:
        names = arm.joint_names(r.scenario.arm.urdf, r.scenario.arm.locked_joints)
    except Exception:  # noqa: BLE001 - a folder read back without its URDF: number the joints
        names = []
    return [f"joint {j}" + (f" ({names[j - 1]})" if len(names) == n else "") for j in range(1, n + 1)]


def _arm_tracking(ax, r, j):
    c = r.columns
    ax.plot(*_thin(r.t, c[f"q_ref_{j}"]), "--", color="0.3", label=_sym("q", f"_{j}", "d"))
    ax.plot(*_thin(r.t, c[f"q_{j}"]), label=_sym("q", f"_{j}"))
    ax.plot(*_thin(r.t, c[f"theta_{j}"]), alpha=0.75, label=_sym(_THETA, f"_{j}"))
    ax.set_ylabel("angle [rad]")


def _arm_error(ax, r, j):
    ax.plot(*_thin(r.t, r.columns[f"error_{j}"]), label=_sym("e", f"_{j}"))
    ax.set_ylabel("error [rad]")


def _arm_deflection(ax, r, j):
    ax.plot(*_thin(r.t, r.columns[f"theta_{j}"] - r.columns[f"q_{j}"]),
            label=f"{_sym(_THETA, f'_{j}')} − {_sym('q', f'_{j}')}")
    limit = r.scenario.limits.max_deflection
    if limit > 0:
        for sign in (1, -1):
            ax.axhline(sign * limit, ls="--", color="tab:red", label="limit" if sign > 0 else None)
    ax.set_ylabel("deflection [rad]")


def _arm_torque(ax, r, j):
    ax.plot(*_thin(r.t, r.columns[f"motor_torque_{j}"]), label=_sym("u", f"_{j}"))
    ax.plot(*_thin(r.t, r.columns[f"elastic_torque_{j}"]), alpha=0.8, label=_sym(r"\tau", f"_{j}", "s"))
    ax.set_ylabel("torque [N·m]")


#: file stem -> (title, drawing function of one joint's axis)
ARM_PANELS = {"tracking": ("Tracking", _arm_tracking), "error": ("Tracking error", _arm_error),
              "deflection": ("Joint deflection", _arm_deflection), "torque": ("Motor and elastic torque", _arm_torque)}

#: Estimates of an arm by unit: (row label, unit, the estimate names of one body/joint without _hat_j).
_ARM_ESTIMATES = (("mass", "kg", ("m",)), ("first moment", "kg·m", ("mcx", "mcy", "mcz")),
                  ("inertia", "kg·m²", ("Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz")),
                  ("damping", "N·m·s/rad", ("b",)))


def _arm_grid(n: int) -> tuple[int, int]:
    cols = min(n, 4)
    return -(-n // cols), cols


def _arm_finish(ax, bottom: bool):
    ax.grid(True, alpha=0.4)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize="x-small")
    if bottom:
        ax.set_xlabel("time [s]")


def _arm_panel_figure(r, stem: str) -> Figure:
    """One axis per joint for one panel (a grid of at most 4 columns)."""
    from . import arm

    title, draw = ARM_PANELS[stem]
    n, labels = arm.joint_count(r), _joint_labels(r)
    rows, cols = _arm_grid(n)
    fig = Figure(figsize=(3.4 * cols + 1, 2.6 * rows + 0.6), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.set_visible(False)
            continue
        draw(ax, r, k + 1)
        ax.set_title(labels[k], fontsize="medium")
        _arm_finish(ax, bottom=k + cols >= n)
    fig.suptitle(f"{title}: {r.scenario.name}")
    return fig


def _arm_estimates_figure(r) -> Figure:
    """One row per unit (mass, first moment, inertia, damping), one column per body and joint."""
    from . import arm

    n, labels = arm.joint_count(r), _joint_labels(r)
    groups = [(name, unit, [e for e in stems if f"{e}_hat_1" in r.columns]) for name, unit, stems in _ARM_ESTIMATES]
    groups = [g for g in groups if g[2]]
    fig = Figure(figsize=(2.6 * n + 1.2, 2.2 * len(groups) + 0.8), layout="constrained")
    axes = fig.subplots(len(groups), n, sharex=True, squeeze=False)
    for i, (name, unit, stems) in enumerate(groups):
        for j in range(1, n + 1):
            ax = axes[i, j - 1]
            for e in stems:
                col = r.columns.get(f"{e}_hat_{j}")
                if col is not None:
                    ax.plot(*_thin(r.t, col), label=e if len(stems) > 1 else None)
            ax.set_ylabel(f"{name} [{unit}]")
            ax.ticklabel_format(axis="y", useOffset=False)
            if i == 0:
                ax.set_title(f"{labels[j - 1]}, link {j}", fontsize="small")
            _arm_finish(ax, bottom=i == len(groups) - 1)
            if j > 1 and ax.get_legend() is not None:
                ax.get_legend().remove()  # one legend a row
    fig.suptitle(f"Parameter estimates of each body and joint: {r.scenario.name}")
    return fig


def _arm_overview_figure(r) -> Figure:
    """Tracking, error, deflection and torque (rows) of every joint (columns)."""
    from . import arm

    n, labels = arm.joint_count(r), _joint_labels(r)
    fig = Figure(figsize=(2.6 * n + 1.2, 9), layout="constrained")
    axes = fig.subplots(len(ARM_PANELS), n, sharex=True, squeeze=False)
    for i, (title, draw) in enumerate(ARM_PANELS.values()):
        for j in range(1, n + 1):
            ax = axes[i, j - 1]
            draw(ax, r, j)
            if i == 0:
                ax.set_title(labels[j - 1], fontsize="small")
            _arm_finish(ax, bottom=i == len(ARM_PANELS) - 1)
    status = "" if r.summary.ok else f" — stopped: {r.summary.status} at t = {r.summary.stop_time:g} s"
    fig.suptitle(f"flexarm: {r.scenario.name}{status} (RMS tracking error {r.summary.rms_error:.6f} rad)")
    return fig


def overview_figure(result) -> Figure:
    """All panels stacked in one figure (an arm: one column per joint). A one-joint run's or a link's
    figure has its margins fitted to its texts at its size (no layout engine): resized, it keeps them."""
    if _is_arm(result):
        return _arm_overview_figure(result)
    fig = Figure(figsize=(9, 13))
    axes = fig.subplots(len(PANELS), 1, sharex=True)
    for ax, draw in zip(axes, PANELS.values()):
        draw(ax, result)
        _finish(ax)
    for ax in axes[:-1]:  # the axes share time: its label once, at the bottom
        ax.set_xlabel("")
    status = "" if result.summary.ok else f" — stopped: {result.summary.status} at t = {result.summary.stop_time:g} s"
    fig.suptitle(f"flexarm: {result.scenario.name}{status}")
    return _fit_column(fig)


def _png(fig: Figure) -> Callable[[IO[bytes]], None]:
    return png_writer(fig, 110)


def _names(result) -> list[str]:
    """The file names of every plot of ``result``, in the order they are drawn."""
    names = ["overview.png", *(f"{stem}.png" for stem in PANELS)]
    return names + ["mode_shapes.png"] if not _is_arm(result) and _is_link(result) else names


def _figure(result, name: str) -> Figure:
    """The figure of one of :func:`_names`."""
    if name == "overview.png":
        return overview_figure(result)
    if name == "mode_shapes.png":
        return mode_shape_figure(link_model(result.scenario))
    stem = name[: -len(".png")]
    if _is_arm(result):
        return _arm_estimates_figure(result) if stem == "estimates" else _arm_panel_figure(result, stem)
    fig = Figure(figsize=(8, 3.6))
    ax = fig.subplots()
    PANELS[stem](ax, result)
    _finish(ax)
    return _fit_column(fig)


def _figures(result, skip: tuple[str, ...] = ()) -> Iterator[tuple[str, Figure]]:
    """(file name, figure) of every plot but those in ``skip``: overview.png, then one PNG per panel."""
    for name in _names(result):
        if name not in skip:
            yield name, _figure(result, name)


#: What a forked child draws beside this process (about half of the drawing: the overview has as
#: many axes as the five panels together, and the estimates panel a twin axis).
_CHILD_PLOTS = ("overview.png", "estimates.png")


def _can_fork() -> bool:
    """A second core and fork(): the overview can be drawn beside the panels."""
    import os
    import threading

    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    # fork() copies only this thread: with others running, a lock one of them holds could stay held
    return hasattr(os, "fork") and cores >= 2 and threading.active_count() == 1


class _PlotWorker:
    """Plots drawn in a forked child while this process draws the others: the child inherits the
    run, draws the figures ``names`` and sends their PNGs through a pipe. Whatever goes wrong in the
    child (it exits non-zero, or sends less), :meth:`pngs` returns None and the caller draws the
    figures itself, so an error is raised where it would be without the worker."""

    def __init__(self, result, names: tuple[str, ...]):
        import os
        import signal

        self.pid = None
        read, write = os.pipe()
        try:
            pid = os.fork()
        except OSError:
            os.close(read)
            os.close(write)
            self.fd, self.names = None, names
            return
        if pid == 0:  # the child: never returns, never runs the parent's exit handlers
            code = 1
            try:
                os.close(read)
                for sig in (signal.SIGINT, signal.SIGTERM):
                    signal.signal(sig, signal.SIG_DFL)
                for name in names:  # each PNG as its length (8 bytes, big-endian) and its bytes
                    buf = __import__("io").BytesIO()
                    _png(_figure(result, name))(buf)
                    data = memoryview(len(buf.getvalue()).to_bytes(8, "big") + buf.getvalue())
                    while data:
                        data = data[os.write(write, data):]
                code = 0
            except BaseException:  # noqa: BLE001 - reported by the parent drawing the figure itself
                pass
            finally:
                os._exit(code)
        os.close(write)
        self.pid, self.fd, self.names = pid, read, names

    def pngs(self) -> dict[str, bytes] | None:
        """name -> PNG, or None when the child did not make them all."""
        import os

        if self.fd is None:
            return None
        chunks = []
        try:
            while True:
                chunk = os.read(self.fd, 1 << 20)
                if not chunk:
                    break
                chunks.append(chunk)
        finally:
            os.close(self.fd)
            self.fd = None
            status = self._reap()
        data, out = b"".join(chunks), {}
        for name in self.names:
            size = int.from_bytes(data[:8], "big")
            if status != 0 or len(data) < 8 + size:
                return None
            out[name], data = data[8:8 + size], data[8 + size:]
        return out if not data else None

    def _reap(self) -> int | None:
        import os

        if self.pid is None:
            return None
        pid, self.pid = self.pid, None
        _, status = os.waitpid(pid, 0)
        return os.waitstatus_to_exitcode(status)

    def close(self) -> None:
        """Stop the child if it is still running (an error or an interruption here): never raises."""
        import os
        import signal

        try:
            if self.fd is not None:
                os.close(self.fd)
                self.fd = None
            if self.pid is not None:
                os.kill(self.pid, signal.SIGKILL)
                self._reap()
        except OSError:
            pass


class PendingPlots:
    """The plots of a run, under way: made by :func:`start_plots`, finished by :meth:`write` (or
    dropped by :meth:`close`). With a worker, some figures (:data:`_CHILD_PLOTS`) are drawn in a
    forked child from the start on, while this process writes the trace and draws the others."""

    def __init__(self, result, parallel: bool | None = None):
        if parallel is None:
            parallel = _can_fork()
        self.result = result
        self.worker = _PlotWorker(result, _CHILD_PLOTS) if parallel and not _is_arm(result) else None

    def write(self, write: Callable[[str, Callable[[IO[bytes]], None]], object]) -> list[str]:
        """Hand every plot to ``write(name, fill)``; returns the names, in :func:`_names`' order."""
        if self.worker is None:
            names = []
            for name, fig in _figures(self.result):
                write(name, _png(fig))
                names.append(name)
            return names
        try:
            for name, fig in _figures(self.result, skip=_CHILD_PLOTS):
                write(name, _png(fig))
            drawn = self.worker.pngs()
        finally:
            self.close()
        for name in _CHILD_PLOTS:
            if drawn is None:  # the child failed: drawn here, where an error, if any, is raised
                write(name, _png(_figure(self.result, name)))
            else:
                write(name, lambda fh, data=drawn[name]: fh.write(data))
        return _names(self.result)

    def close(self) -> None:
        """Stop the worker, if any (never raises)."""
        if self.worker is not None:
            self.worker.close()


def start_plots(result, parallel: bool | None = None) -> PendingPlots:
    """Begin the plots of ``result``: with ``parallel`` (default: when there is a second core) half
    of a one-joint run's or a link's figures are drawn in a forked child process from now on; the
    files are the same either way."""
    return PendingPlots(result, parallel)


def write_plots(result, write: Callable[[str, Callable[[IO[bytes]], None]], object], *,
                parallel: bool | None = None) -> list[str]:
    """Hand every plot to ``write(name, fill)`` (``fill(file)`` writes the PNG); returns the names.

    The command line passes :meth:`flexarm.io.OutputFolder.write`, so the plots are published with
    the trace or not at all (it starts them with :func:`start_plots` before it writes the trace).
    ``parallel``: as for :func:`start_plots`.
    """
    return start_plots(result, parallel).write(write)


def save_plots(result, out_dir: str | pathlib.Path) -> list[pathlib.Path]:
    """Write overview.png and one PNG per panel into ``out_dir`` (each atomically); returns the paths."""
    out = pathlib.Path(out_dir)
    return [atomic_write(out / name, _png(fig)) for name, fig in _figures(result)]


# --------------------------------------------------------------------------------------------
# The analysis figures (flexarm.analysis: Analysis.plot, flexarm analyze --out)
# --------------------------------------------------------------------------------------------

def analysis_figures(a) -> dict[str, Figure]:
    """The figures of a one-joint Analysis by file stem (Lyapunov, bounds, excitation, step, and the linear one)."""
    r, b, ly, ex, st = a.result, a.bounds, a.lyapunov, a.excitation, a.step
    figs = {}
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(ly.t, ly.V, label="V(t)")
    ax1.set_yscale("log")
    ax1.set_ylabel("V [J]")
    ax1.set_title("Lyapunov function")
    if ly.applicable:
        ax2.plot(ly.t, ly.Vdot, label="dV/dt (from the trace)")
        ax2.plot(ly.t, ly.identity, "--", label=r"$-(k_s+b_\ell)s^2 + s\varepsilon_\tau$")
        ax2.set_ylim(np.percentile(ly.identity, 0.5) * 1.2, max(np.percentile(ly.identity, 99.5) * 1.2, 1e-12))
    ax2.set_ylabel("dV/dt [W]")
    figs["analysis_lyapunov"] = fig
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(r.t, a.torque_error, lw=0.8)
    ax1.set_ylabel(r"$\varepsilon_\tau = \tau_s - \tau_{s,d}$ [N·m]")
    ax1.set_ylim(-3 * b.eps_bar_t0, 3 * b.eps_bar_t0)
    ax1.set_title("Torque-realisation error (clipped to 3 eps_bar after t0)")
    _, _, s = regressor(r)
    ax2.plot(r.t, np.abs(s), lw=0.8, label="|s|")
    ax2.axhline(b.lesson_radius, color="tab:red", ls="--", label=f"lesson radius {b.lesson_radius:.3g}")
    ax2.axhline(b.pointwise_radius, color="tab:green", ls="--", label=f"with parameter error {b.pointwise_radius:.3g}")
    ax2.axvline(b.t0, color="0.5", ls=":")
    ax2.set_ylim(0, 2 * max(b.max_s_t0, b.pointwise_radius))
    ax2.set_ylabel("|s| [rad/s]")
    ax2.set_title("Problem 3: ultimate bounds on |s|")
    figs["analysis_bounds"] = fig
    fig = Figure(figsize=(8, 4), layout="constrained")
    ax = fig.subplots()
    ax.plot(ex.t, ex.lambda_min, label="run: [q_r'', q_r']")
    ax.plot(ex.t, ex.lambda_min_reference, "--", label="closed form: [q_d'', q_d']")
    ax.axhline(ex.lambda_min_long_window, color="0.5", ls=":", label="long-window limit")
    ax.set_ylabel(r"$\lambda_{min}$ of the windowed Gram matrix [SI units of $\varphi\varphi^T$]")
    ax.set_title(f"Excitation (W = {ex.window:.3g} s)")
    figs["analysis_excitation"] = fig
    figs["analysis_step"] = _step_figure(st)
    for f in figs.values():
        for ax in f.axes:
            ax.grid(True, alpha=0.4)
            if ax.get_legend_handles_labels()[0] and ax.get_legend() is None:
                ax.legend(loc="best", fontsize="small")
        if f is not figs["analysis_step"]:  # the step figure labels its own axes
            f.axes[-1].set_xlabel("time [s]")
    try:  # Bode, margins, poles and zeros (flexarm.linear); a loop linearize cannot read gets no figure
        figs["analysis_linear"] = linear_figure(r.scenario)
    except ScenarioError:
        pass
    return figs


def _rk4_boundary(points: int = 361, reach: float = 3.0, grid: int = 1500) -> np.ndarray:
    """The RK4 stability boundary |1 + z + z²/2 + z³/6 + z⁴/24| = 1 in the left half-plane (complex z):
    along each ray from the origin, the first |z| where |R(z)| exceeds 1 (as
    flexarm.numerics.rk4_step_limit does for one ray; here every ray at once), refined by bisection."""
    def amplification(z):  # rk4_amplification by Horner's rule: the same polynomial, fewer operations
        return np.abs(1 + z * (1 + z * (0.5 + z * (1 / 6 + z / 24))))

    u = np.exp(1j * np.linspace(0.5 * np.pi, 1.5 * np.pi, points))[:, None]
    r = np.linspace(reach / grid, reach, grid)
    amp = amplification(u * r)
    first = np.argmax(amp > 1.0 + 1e-12, axis=1)  # every ray leaves the region before |z| = 3
    lo, hi = r[np.maximum(first - 1, 0)], r[first]
    lo[first == 0] = 0.0
    u = u[:, 0]
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        out = amplification(u * mid) > 1.0 + 1e-12
        hi, lo = np.where(out, mid, hi), np.where(out, lo, mid)
    return 0.5 * (lo + hi) * u


def _step_figure(st) -> Figure:
    """Step-size stability in two panels: the frozen loop's eigenvalues at t = 0 in the λ-plane [1/s],
    where a pole map is readable, and the RK4 stability region in z = λ·dt, with λ·dt at the run's dt
    and at the largest stable dt at t = 0 (the limiting eigenvalue then sits on the boundary).

    At the run's dt every λ·dt is a few hundredths from the origin beside a region about 2.8 wide, so
    the z-plane alone would show every eigenvalue at the origin."""
    fig = Figure(figsize=(10, 4.4), layout="constrained")
    ax_l, ax_z = fig.subplots(1, 2)
    lam = np.array(st.eigenvalues_initial, dtype=complex)
    if lam.size:
        ax_l.plot(lam.real, lam.imag, "x", color="tab:red", ms=8, mew=1.5, label="eigenvalues λ at t = 0")
        span = max(np.max(np.abs(lam)), 1e-12)
        ax_l.set_xlim(min(lam.real.min(), 0.0) - 0.12 * span, max(lam.real.max(), 0.0) + 0.12 * span)
        tall = max(0.6 * span, 1.15 * float(np.abs(lam.imag).max()))
        ax_l.set_ylim(-tall, tall)
    ax_l.axvline(0.0, color="0.5", lw=0.8)
    ax_l.set_xlabel("Re λ [1/s]")
    ax_l.set_ylabel("Im λ [rad/s]")
    ax_l.set_title("Frozen closed loop at t = 0")
    edge = _rk4_boundary()
    ax_z.plot(edge.real, edge.imag, color="0.3", label="RK4 stability boundary")
    z = lam * st.dt
    ax_z.plot(z.real, z.imag, "x", color="tab:red", ms=8, mew=1.5, label=f"λ·dt at the run's dt = {st.dt:g} s")
    if np.isfinite(st.dt_max_initial) and st.dt_max_initial > 0:
        zm = lam * st.dt_max_initial
        ax_z.plot(zm.real, zm.imag, "o", mfc="none", color="tab:blue",
                  label=f"λ·dt at the largest stable dt = {st.dt_max_initial:.3g} s")
    # the region (about 2.8 wide) in full, and every λ·dt, also one outside it (a dt too large)
    reach = np.abs(z[np.isfinite(z)]) if z.size else np.zeros(1)
    r = max(3.2, 1.1 * float(reach.max(initial=0.0)))
    ax_z.set_xlim(-r, max(0.6, 1.1 * float(z.real.max(initial=0.0))))
    ax_z.set_ylim(-r, r)
    ax_z.set_aspect("equal")
    ax_z.set_xlabel("Re λ·dt [-]")
    ax_z.set_ylabel("Im λ·dt [-]")
    ax_z.set_title("RK4 stability region")
    for ax in (ax_l, ax_z):  # below each panel, clear of the marks
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize="small", frameon=False)
    fig.suptitle(f"Step-size stability: largest stable dt {st.dt_max:.3g} s along the run")
    return fig


def save_analysis_plots(a, out_dir: str | pathlib.Path) -> list[pathlib.Path]:
    """Write the analysis figures as PNG files into ``out_dir``; returns their paths."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for stem, fig in analysis_figures(a).items():
        paths.append(atomic_write(out / f"{stem}.png", png_writer(fig, 100)))
    return paths

"""Plots of a run (matplotlib, no pyplot state: works headless and inside notebooks)."""

from __future__ import annotations

import pathlib
from typing import IO, Callable, Iterator

from matplotlib.figure import Figure

from .io import atomic_write

__all__ = ["overview_figure", "save_plots", "write_plots", "PANELS"]


def _series(r, base: str) -> list[tuple[str, "object"]]:
    """(suffix, column) of a signal: the column itself, or one column a joint (``q_1 ... q_n``)."""
    if base in r.columns:
        return [("", r.columns[base])]
    out, i = [], 1
    while f"{base}_{i}" in r.columns:
        out.append((f"_{i}", r.columns[f"{base}_{i}"]))
        i += 1
    return out


def _tracking(ax, r):
    for sfx, col in _series(r, "q_ref"):
        ax.plot(r.t, col, "--", color="0.3", label=rf"$q_d{sfx}$")
    for sfx, col in _series(r, "q"):
        ax.plot(r.t, col, label=rf"$q{sfx}$ (link)")
    for sfx, col in _series(r, "theta"):
        ax.plot(r.t, col, alpha=0.75, label=rf"$\theta{sfx}$ (motor)")
    ax.set_ylabel("angle [rad]")
    ax.set_title("Tracking")


def _is_link(r) -> bool:
    return r.scenario.plant.kind == "flexible_link"


def _estimates(ax, r):
    if _is_link(r):  # the estimates stand for the rigid-body inertia and the hub friction
        from .link import link_model

        M_qq = link_model(r.scenario, exact_modes=1, points=2).M_qq
        (lj,) = ax.plot(r.t, r.J_hat, label=r"$\hat J$")
        (lb,) = ax.plot(r.t, r.b_hat, label=r"$\hat b$")
        ax.axhline(M_qq, ls=":", color=lj.get_color(), label=rf"$M_{{qq}}$ = {M_qq:.4g}")
        ax.axhline(r.scenario.plant.hub_damping, ls=":", color=lb.get_color(),
                   label=rf"$b_h$ = {r.scenario.plant.hub_damping:g}")
        ax.set_title("Estimates against the rigid-body inertia and the hub damping")
    elif "J_hat" in r.columns:  # the one-joint estimates against the true values
        p = r.scenario.plant
        (lj,) = ax.plot(r.t, r.J_hat, label=r"$\hat J_\ell$")
        (lb,) = ax.plot(r.t, r.b_hat, label=r"$\hat b_\ell$")
        ax.axhline(p.link_inertia, ls=":", color=lj.get_color(), label=rf"$J_\ell$ = {p.link_inertia:g}")
        ax.axhline(p.link_damping, ls=":", color=lb.get_color(), label=rf"$b_\ell$ = {p.link_damping:g}")
        ax.set_title("Parameter estimates against the true values")
    else:  # an arm: every estimate column
        for name in [c for c in r.columns if "_hat" in c][:12]:
            ax.plot(r.t, r.columns[name], label=name)
        ax.set_title("Parameter estimates (the first 12)")
    ax.set_ylabel("estimate")


def _error(ax, r):
    for sfx, col in _series(r, "error"):
        ax.plot(r.t, col, label=rf"$e{sfx} = q{sfx} - q_d{sfx}$")
    ax.set_ylabel("error [rad]")
    ax.set_title(f"Tracking error (RMS {r.summary.rms_error:.6f} rad)")


def _deflection(ax, r):
    if _is_link(r):
        ax.plot(r.t, r.tip_deflection * 1e3, label="w(L) (tip)")
        ax.set_ylabel("deflection [mm]")
        ax.set_title("Tip deflection")
        return
    for (sfx, q), (_, th) in zip(_series(r, "q"), _series(r, "theta")):
        ax.plot(r.t, th - q, label=rf"$\theta{sfx} - q{sfx}$")
    limit = r.scenario.limits.max_deflection
    if limit > 0:
        for sign in (1, -1):
            ax.axhline(sign * limit, ls="--", color="tab:red", label="limit" if sign > 0 else None)
    ax.set_ylabel("deflection [rad]")
    ax.set_title("Joint deflection")


def _torque(ax, r):
    if _is_link(r):
        ax.plot(r.t, r.motor_torque, label="u (hub)")
        ax.plot(r.t, r.elastic_torque, alpha=0.8, label="EI w''(0) (root moment)")
        ax.set_ylabel("torque [N·m]")
        ax.set_title("Hub torque and root bending moment")
        return
    for sfx, col in _series(r, "motor_torque"):
        ax.plot(r.t, col, label=rf"$u{sfx}$ (motor)")
    for sfx, col in _series(r, "elastic_torque"):
        ax.plot(r.t, col, alpha=0.8, label=rf"$\tau_s{sfx}$ (elastic)")
    ax.set_ylabel("torque [N·m]")
    ax.set_title("Motor and elastic torque")


#: file stem -> drawing function
PANELS = {"tracking": _tracking, "estimates": _estimates, "error": _error, "deflection": _deflection, "torque": _torque}


def _finish(ax):
    ax.grid(True, alpha=0.4)
    ax.legend(loc="best", fontsize="small")
    ax.set_xlabel("time [s]")


def overview_figure(result) -> Figure:
    """All panels stacked in one figure."""
    fig = Figure(figsize=(9, 13), layout="constrained")
    axes = fig.subplots(len(PANELS), 1, sharex=True)
    for ax, draw in zip(axes, PANELS.values()):
        draw(ax, result)
        _finish(ax)
    status = "" if result.summary.ok else f" — stopped: {result.summary.status} at t = {result.summary.stop_time:g} s"
    fig.suptitle(f"flexarm: {result.scenario.name}{status}")
    return fig


def _png(fig: Figure) -> Callable[[IO[bytes]], None]:
    return lambda fh: fig.savefig(fh, format="png", dpi=110)


def _figures(result) -> Iterator[tuple[str, Figure]]:
    """(file name, figure) of every plot: overview.png, then one PNG per panel."""
    yield "overview.png", overview_figure(result)
    for stem, draw in PANELS.items():
        fig = Figure(figsize=(8, 3.6), layout="constrained")
        ax = fig.subplots()
        draw(ax, result)
        _finish(ax)
        yield f"{stem}.png", fig
    if _is_link(result):
        from .link import link_model, mode_shape_figure

        yield "mode_shapes.png", mode_shape_figure(link_model(result.scenario))


def write_plots(result, write: Callable[[str, Callable[[IO[bytes]], None]], object]) -> list[str]:
    """Hand every plot to ``write(name, fill)`` (``fill(file)`` writes the PNG); returns the names.

    The command line passes :meth:`flexarm.io.OutputFolder.write`, so the plots are published with
    the trace or not at all.
    """
    names = []
    for name, fig in _figures(result):
        write(name, _png(fig))
        names.append(name)
    return names


def save_plots(result, out_dir: str | pathlib.Path) -> list[pathlib.Path]:
    """Write overview.png and one PNG per panel into ``out_dir`` (each atomically); returns the paths."""
    out = pathlib.Path(out_dir)
    return [atomic_write(out / name, _png(fig)) for name, fig in _figures(result)]

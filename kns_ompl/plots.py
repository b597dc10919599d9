"""Matplotlib figures drawn from scenarios and waypoint arrays only (no planning here).

Obstacles are drawn to scale: discs and boxes with their physical size, a
dashed outline where the robot's centre may not go (grown by the robot radius).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from .scenario import Scenario

__all__ = ["draw_scenario", "draw_paths", "plot_paths", "new_figure", "save_figure", "draw_frame"]

PATH_STYLES = ["-", "--", "-.", ":"]


def new_figure(nrows: int = 1, ncols: int = 1, size: float = 5.0):
    """A non-interactive figure (Agg backend) and its axes array."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(size * ncols, size * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def save_figure(fig, out_file, dpi: int = 120) -> Path:
    """Write ``fig`` to ``out_file`` atomically (temporary file, then rename); returns the path."""
    out = Path(out_file)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.tmp{out.suffix}")
    fig.savefig(tmp, dpi=dpi)
    tmp.replace(out)
    return out


def draw_scenario(ax, scenario: Scenario, show_grown: bool = True) -> None:
    """Draw obstacles to scale, start (green) and goal (red) on ``ax``."""
    from matplotlib.patches import Circle, FancyBboxPatch, Rectangle

    r = scenario.robot_radius
    for x, y, rad in scenario.discs:
        ax.add_patch(Circle((x, y), rad, facecolor="0.35", edgecolor="black", lw=0.8, zorder=2))
        if show_grown and r > 0:
            ax.add_patch(Circle((x, y), rad + r, fill=False, ls="--", lw=0.6, edgecolor="0.5", zorder=2))
    for x0, y0, x1, y1 in scenario.boxes:
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor="0.35", edgecolor="black", lw=0.8, zorder=2))
        if show_grown and r > 0:
            ax.add_patch(FancyBboxPatch((x0, y0), x1 - x0, y1 - y0, boxstyle=f"round,pad={r}", fill=False,
                                        ls="--", lw=0.6, edgecolor="0.5", zorder=2))
    draw_frame(ax, scenario.start, scenario.goal, scenario.bounds)
    ax.grid(True, lw=0.3, alpha=0.5)


def draw_frame(ax, start, goal, bounds) -> None:
    """Start (green) and goal (red) markers at ``(x, y)`` of ``start``/``goal``, limits ``bounds`` (2, >=2) [m]."""
    ax.plot(*start[:2], marker="o", color="tab:green", ms=8, zorder=5, label="start")
    ax.plot(*goal[:2], marker="*", color="tab:red", ms=12, zorder=5, label="goal")
    lo, hi = bounds
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def draw_paths(ax, paths: Mapping[str, np.ndarray], markers: bool = True) -> None:
    """Draw each labelled (N, 2) path; the label gains its length in metres."""
    for i, (label, path) in enumerate(paths.items()):
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        length = float(np.hypot(*np.diff(path, axis=0).T).sum()) if len(path) > 1 else 0.0
        ax.plot(path[:, 0], path[:, 1], PATH_STYLES[i % len(PATH_STYLES)], lw=1.6, zorder=4,
                marker="." if markers and len(path) < 400 else None, ms=3, label=f"{label} ({length:.2f} m)")


def plot_paths(scenario: Scenario, paths: Mapping[str, np.ndarray], out_file, title: str | None = None) -> Path:
    """One figure: the scenario with ``paths`` drawn over it, saved to ``out_file`` (PNG)."""
    fig, axes = new_figure()
    ax = axes[0, 0]
    draw_scenario(ax, scenario)
    draw_paths(ax, paths)
    ax.set_title(title or scenario.name)
    ax.legend(loc="best", fontsize=8)
    return save_figure(fig, out_file)

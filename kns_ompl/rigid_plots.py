"""Pictures of rigid-body problems: SE(2) from above, SE(3) and R^3 in a matplotlib 3-D view.

- SE(2): the obstacles' outline where they cut a plane through the robot
  (the middle of the heights both occupy; triangles crossing it, as segments), each path of positions, and the
  robot's footprint (its triangles projected on the plane) at the waypoints.
- SE(3)/R^3: the obstacle triangles (light, translucent), each path, and the
  robot at a few waypoints of the first path.

Reads only the scenario and the arrays, like :mod:`kns_ompl.plots`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from .plots import PATH_STYLES, draw_frame, new_figure, save_figure
from .rigid_world import RigidWorld

__all__ = ["plot_rigid_paths", "ROBOT_POSES_3D", "MAX_FOOTPRINTS", "MAX_PLOT_TRIANGLES"]

ROBOT_POSES_3D = 5        # [-] robot drawings along the first path in 3-D
MAX_FOOTPRINTS = 40       # [-] most footprints drawn per SE(2) path
MAX_PLOT_TRIANGLES = 20000  # [-] obstacle triangles drawn in 3-D (evenly thinned beyond)


def plot_rigid_paths(scenario, paths: Mapping[str, np.ndarray], out_file, title: str | None = None) -> Path:
    """One figure of ``scenario`` with the labelled state arrays ``paths``, saved to ``out_file``."""
    world = RigidWorld.from_scenario(scenario)
    if scenario.space == "SE2":
        fig, axes = new_figure()
        _draw_top_view(axes[0, 0], scenario, world, paths)
        axes[0, 0].set_title(title or scenario.name)
        return save_figure(fig, out_file)
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 6), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    _draw_3d(ax, scenario, world, paths)
    ax.set_title(title or scenario.name)
    return save_figure(fig, out_file)


def _obstacle_triangles(scenario) -> np.ndarray:
    """(T, 3, 3) [m]: every obstacle's triangles."""
    tris = [s.triangles() for s in scenario.obstacles]
    return np.concatenate([m.vertices[m.faces] for m in tris]) if tris else np.zeros((0, 3, 3))


def _plane_section(triangles: np.ndarray, z: float = 0.0) -> np.ndarray:
    """Segments (S, 2, 2) where ``triangles`` (T, 3, 3) cross the plane at height ``z`` [m]."""
    segments = []
    d = triangles[:, :, 2] - z
    for tri, dz in zip(triangles, d):
        points = []
        for i, j in ((0, 1), (1, 2), (2, 0)):
            if (dz[i] < 0) != (dz[j] < 0):
                t = dz[i] / (dz[i] - dz[j])
                points.append(tri[i, :2] + t * (tri[j, :2] - tri[i, :2]))
        if len(points) == 2:
            segments.append(points)
    return np.array(segments, dtype=float).reshape(-1, 2, 2)


def _draw_top_view(ax, scenario, world, paths) -> None:
    from matplotlib.collections import LineCollection, PolyCollection

    tris = _obstacle_triangles(scenario)
    robot_z = world.robot_shape.triangles().vertices[:, 2]
    if len(tris):  # cut in the middle of the heights both robot and obstacles occupy
        z = (max(robot_z.min(), tris[:, :, 2].min()) + min(robot_z.max(), tris[:, :, 2].max())) / 2
        tris = _plane_section(tris, z)
    section = tris.reshape(-1, 2, 2) if len(tris) else np.zeros((0, 2, 2))
    ax.add_collection(LineCollection(section, colors="black", linewidths=0.8, zorder=2))
    for i, (label, path) in enumerate(paths.items()):
        path = np.asarray(path, dtype=float)
        if not len(path):
            continue
        color = f"C{i % 10}"
        step = max(1, len(path) // MAX_FOOTPRINTS)
        polys = []
        for q in path[::step]:
            robot = world.robot_triangles(q)
            polys += list(robot.vertices[robot.faces][:, :, :2])
        ax.add_collection(PolyCollection(polys, facecolors=color, edgecolors="none", alpha=0.15, zorder=3))
        length = float(np.linalg.norm(np.diff(path[:, :2], axis=0), axis=1).sum())
        ax.plot(path[:, 0], path[:, 1], PATH_STYLES[i % len(PATH_STYLES)], color=color, lw=1.5, marker=".",
                ms=3, zorder=4, label=f"{label} ({length:.2f} m)")
    draw_frame(ax, scenario.start, scenario.goal, scenario.bounds)
    ax.legend(loc="best", fontsize=8)


def _draw_3d(ax, scenario, world, paths) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    tris = _obstacle_triangles(scenario)
    if len(tris) > MAX_PLOT_TRIANGLES:
        tris = tris[:: len(tris) // MAX_PLOT_TRIANGLES + 1]
    ax.add_collection3d(Poly3DCollection(tris, facecolors="0.7", edgecolors="0.5", linewidths=0.1, alpha=0.25))
    first = True
    for i, (label, path) in enumerate(paths.items()):
        path = np.asarray(path, dtype=float)
        if not len(path):
            continue
        color = f"C{i % 10}"
        length = float(np.linalg.norm(np.diff(path[:, :3], axis=0), axis=1).sum())
        ax.plot(path[:, 0], path[:, 1], path[:, 2], color=color, lw=1.5, label=f"{label} ({length:.2f} m)")
        if first:
            for q in path[np.unique(np.linspace(0, len(path) - 1, ROBOT_POSES_3D).round().astype(int))]:
                robot = world.robot_triangles(q)
                ax.add_collection3d(Poly3DCollection(robot.vertices[robot.faces], facecolors=color,
                                                     edgecolors="none", alpha=0.6))
            first = False
    ax.scatter(*scenario.start[:3], color="tab:green", s=40, label="start")
    ax.scatter(*scenario.goal[:3], color="tab:red", marker="*", s=80, label="goal")
    lo, hi = scenario.bounds
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-9)))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left", fontsize=8)

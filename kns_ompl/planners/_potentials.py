"""Artificial potential field maths, pure numpy (no OMPL), in pipeline order.

Grid model (the paper's planner, after PythonRobotics' potential_field_planning):

- attractive potential, a cone:  U_att(q) = 0.5 * kp * |q - goal|
- repulsive potential from the NEAREST obstacle only:
  U_rep(q) = 0.5 * eta * (1/d - 1/rho)^2  if d <= rho, else 0,  d clamped below at d_min,
  where d is the distance to a disc's CENTRE (the paper's obstacles are points)
  or to a box's boundary (0 inside the box).
- steepest descent over the 8-connected grid, neighbours tried in :data:`MOTIONS`
  order, the first one tried winning ties.

Continuous model (the paper's Pseudocode 1): P <- P + step * normalize(F_att + F_rep)
with the forces of the same potentials, :func:`attractive_force` (constant pull
0.5 * kp) and :func:`repulsive_force` (summed over obstacles within range).
"""

from __future__ import annotations

import math

import numpy as np

from ..geometry import distance_to_disc_centres, signed_distance_to_boxes

__all__ = [
    "MOTIONS",
    "grid_frame",
    "grid_points",
    "obstacle_distance",
    "attractive_potential",
    "repulsive_potential",
    "potential_map",
    "potential_map_loop",
    "descend",
    "attractive_force",
    "repulsive_force",
]

# 8-connected moves in the order they are tried; on equal potential the earlier one wins.
MOTIONS = np.array([(1, 0), (0, 1), (-1, 0), (0, -1), (-1, -1), (-1, 1), (1, -1), (1, 1)], dtype=int)


def grid_frame(start, goal, discs, boxes, resolution: float, margin: float):
    """Origin [m] and shape (nx, ny) of the potential grid.

    The grid covers the bounding box of start, goal, disc centres and box
    corners, grown by ``margin`` [m] on every side, with ``round(width /
    resolution)`` cells per axis (cell i at ``origin + i * resolution``).
    """
    pts = [np.asarray(start, float), np.asarray(goal, float)]
    pts += list(np.asarray(discs, float).reshape(-1, 3)[:, :2])
    b = np.asarray(boxes, float).reshape(-1, 4)
    pts += list(b[:, :2]) + list(b[:, 2:])
    pts = np.array(pts)
    lo = pts.min(axis=0) - margin
    hi = pts.max(axis=0) + margin
    shape = tuple(int(round(w)) for w in (hi - lo) / resolution)
    return lo, shape


def grid_points(origin, shape, resolution: float) -> np.ndarray:
    """Cell coordinates [m], shape (nx, ny, 2)."""
    xs = origin[0] + np.arange(shape[0]) * resolution
    ys = origin[1] + np.arange(shape[1]) * resolution
    return np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1)


def obstacle_distance(points, discs, boxes) -> np.ndarray:
    """Distance [m] from each point to the nearest obstacle, in the APF model.

    Discs count by their centre (point obstacles, as in the paper); boxes by
    their boundary, 0 inside. ``inf`` with no obstacles. Shape ``points.shape[:-1]``.
    """
    p = np.asarray(points, dtype=float)
    out = np.full(p.shape[:-1], np.inf)
    discs = np.asarray(discs, float).reshape(-1, 3)
    boxes = np.asarray(boxes, float).reshape(-1, 4)
    if len(discs):
        out = np.minimum(out, distance_to_disc_centres(p, discs).min(axis=-1))
    if len(boxes):
        out = np.minimum(out, np.maximum(signed_distance_to_boxes(p, boxes), 0.0).min(axis=-1))
    return out


def attractive_potential(points, goal, kp: float) -> np.ndarray:
    """Cone potential 0.5 * kp * |q - goal|, shape ``points.shape[:-1]``."""
    p = np.asarray(points, dtype=float)
    return 0.5 * kp * np.hypot(p[..., 0] - goal[0], p[..., 1] - goal[1])


def repulsive_potential(distance, eta: float, influence: float, min_distance: float) -> np.ndarray:
    """0.5 * eta * (1/d - 1/rho)^2 for d <= rho (d clamped at ``min_distance``), 0 beyond."""
    d = np.asarray(distance, dtype=float)
    dq = np.maximum(d, min_distance)
    with np.errstate(divide="ignore"):
        u = 0.5 * eta * (1.0 / dq - 1.0 / influence) ** 2
    return np.where(d <= influence, u, 0.0)


def potential_map(points, goal, distance, kp, eta, influence, min_distance, bounds=None) -> np.ndarray:
    """Total potential at grid ``points`` (nx, ny, 2), given their obstacle ``distance`` (nx, ny).

    Cells outside ``bounds`` ``[[xmin, ymin], [xmax, ymax]]`` get ``inf``.
    """
    pts = np.asarray(points, dtype=float)
    u = attractive_potential(pts, goal, kp) + repulsive_potential(distance, eta, influence, min_distance)
    if bounds is not None:
        lo, hi = np.asarray(bounds, float)
        outside = np.any((pts < lo - 1e-9) | (pts > hi + 1e-9), axis=-1)
        u[outside] = np.inf
    return u


def potential_map_loop(points, goal, discs, boxes, kp, eta, influence, min_distance) -> np.ndarray:
    """Reference: the same map as :func:`potential_map`, one cell at a time in plain Python.

    Slow on purpose (it is what the vectorised version is tested and timed
    against); no bounds masking.
    """
    pts = np.asarray(points, dtype=float)
    nx, ny = pts.shape[:2]
    out = np.zeros((nx, ny))
    for i in range(nx):
        for j in range(ny):
            x, y = float(pts[i, j, 0]), float(pts[i, j, 1])
            u = 0.5 * kp * math.hypot(x - goal[0], y - goal[1])
            d = math.inf
            for cx, cy, _r in discs:
                d = min(d, math.hypot(x - cx, y - cy))
            for x0, y0, x1, y1 in boxes:
                dx = max(x0 - x, 0.0, x - x1)
                dy = max(y0 - y, 0.0, y - y1)
                d = min(d, math.hypot(dx, dy))
            if d <= influence:
                dq = max(d, min_distance)
                u += 0.5 * eta * (1.0 / dq - 1.0 / influence) ** 2
            out[i, j] = u
    return out


def descend(pmap, start_cell, goal, origin, resolution, step_allowed=None, stop=None):
    """Steepest descent over the 8-connected grid from ``start_cell`` towards ``goal``.

    Each step moves to the neighbour of least potential (ties: first in
    :data:`MOTIONS`), skipping cells off the grid, with infinite potential, or
    for which ``step_allowed(cell_from, cell_to)`` is false. Stops when the cell
    is closer than one ``resolution`` to ``goal``.

    Returns
    -------
    cells : list of (int, int)
        Visited cells after ``start_cell``.
    reason : str
        ``"reached"``; ``"local minimum"`` (a cell would be visited twice: the
        descent would cycle forever); ``"blocked"`` (no admissible neighbour);
        or ``"stopped"`` (``stop()`` returned true).
    """
    nx, ny = pmap.shape
    ix, iy = int(start_cell[0]), int(start_cell[1])
    visited = {(ix, iy)}
    cells = []
    gx, gy = float(goal[0]), float(goal[1])
    while np.hypot(origin[0] + ix * resolution - gx, origin[1] + iy * resolution - gy) >= resolution:
        if stop is not None and stop():
            return cells, "stopped"
        candidates = []
        for k, (dx, dy) in enumerate(MOTIONS):
            jx, jy = ix + dx, iy + dy
            if 0 <= jx < nx and 0 <= jy < ny and np.isfinite(pmap[jx, jy]):
                candidates.append((pmap[jx, jy], k, jx, jy))
        candidates.sort()
        for _, _, jx, jy in candidates:
            if step_allowed is None or step_allowed((ix, iy), (jx, jy)):
                break
        else:
            return cells, "blocked"
        if (jx, jy) in visited:
            return cells, "local minimum"
        visited.add((jx, jy))
        ix, iy = jx, jy
        cells.append((ix, iy))
    return cells, "reached"


def attractive_force(q, goal, kp: float) -> np.ndarray:
    """Minus the gradient of the cone 0.5 * kp * |q - goal|: magnitude 0.5 * kp towards the goal, (2,).

    Zero at the goal itself.
    """
    diff = np.asarray(goal, float) - np.asarray(q, float)
    norm = float(np.hypot(diff[0], diff[1]))
    return 0.5 * kp * diff / norm if norm > 0 else np.zeros(2)


def repulsive_force(q, obstacle_points, distances, eta: float, influence: float, min_distance: float) -> np.ndarray:
    """Minus the gradient of the repulsive potential, summed over obstacles within ``influence``.

    Each contributes eta * (1/d - 1/rho) / d^2 along (q - its nearest point).

    ``obstacle_points`` (k, 2) are the nearest obstacle points [m],
    ``distances`` (k,) the robot-to-obstacle distances [m] (clamped at
    ``min_distance``). Returns (2,).
    """
    q = np.asarray(q, float)
    pts = np.asarray(obstacle_points, float).reshape(-1, 2)
    d = np.maximum(np.asarray(distances, float), min_distance)
    near = d <= influence
    if not near.any():
        return np.zeros(2)
    away = q - pts[near]
    norm = np.hypot(away[:, 0], away[:, 1])
    away = np.divide(away, norm[:, None], out=np.zeros_like(away), where=norm[:, None] > 0)
    mag = eta * (1.0 / d[near] - 1.0 / influence) / d[near] ** 2
    return (mag[:, None] * away).sum(axis=0)

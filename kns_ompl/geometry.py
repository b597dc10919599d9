"""Analytic 2-D distances between points and disc / axis-aligned box obstacles.

Pure numpy, vectorised over points. These are the reference answers that the
FCL checker is tested against, and the distance fields behind the potential
maps of the APF planners.

Shapes: ``points`` (..., 2) [m]; ``discs`` (K, 3) rows (x, y, radius) [m];
``boxes`` (B, 4) rows (xmin, ymin, xmax, ymax) [m].
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "distance_to_disc_centres",
    "signed_distance_to_discs",
    "signed_distance_to_boxes",
    "signed_distance_to_obstacles",
]


def _pts(points) -> np.ndarray:
    return np.asarray(points, dtype=float)


def distance_to_disc_centres(points, discs) -> np.ndarray:
    """Distance [m] from each point to each disc centre, shape (..., K)."""
    p = _pts(points)
    d = np.asarray(discs, dtype=float).reshape(-1, 3)
    return np.hypot(p[..., 0, None] - d[:, 0], p[..., 1, None] - d[:, 1])


def signed_distance_to_discs(points, discs) -> np.ndarray:
    """Signed distance [m] from each point to each disc boundary, (..., K); negative inside."""
    d = np.asarray(discs, dtype=float).reshape(-1, 3)
    return distance_to_disc_centres(points, d) - d[:, 2]


def signed_distance_to_boxes(points, boxes) -> np.ndarray:
    """Signed distance [m] from each point to each box boundary, (..., B); negative inside.

    Outside a box this is the Euclidean distance to its nearest point; inside it
    is minus the distance to the nearest side.
    """
    p = _pts(points)
    b = np.asarray(boxes, dtype=float).reshape(-1, 4)
    centre = np.stack([(b[:, 0] + b[:, 2]) / 2, (b[:, 1] + b[:, 3]) / 2], axis=-1)
    half = np.stack([(b[:, 2] - b[:, 0]) / 2, (b[:, 3] - b[:, 1]) / 2], axis=-1)
    q = np.abs(p[..., None, :] - centre) - half  # (..., B, 2)
    outside = np.hypot(*np.moveaxis(np.maximum(q, 0.0), -1, 0))
    inside = np.minimum(np.max(q, axis=-1), 0.0)
    return outside + inside


def signed_distance_to_obstacles(points, discs=(), boxes=(), robot_radius: float = 0.0) -> np.ndarray:
    """Signed clearance [m] of a disc robot centred at each point, shape (...).

    ``min`` over obstacles of the signed boundary distance, minus ``robot_radius``;
    ``+inf`` where there are no obstacles. Negative means the robot overlaps an
    obstacle by that much.
    """
    p = _pts(points)
    parts = [np.full(p.shape[:-1], np.inf)]
    discs = np.asarray(discs, dtype=float).reshape(-1, 3)
    boxes = np.asarray(boxes, dtype=float).reshape(-1, 4)
    if len(discs):
        parts.append(signed_distance_to_discs(p, discs).min(axis=-1))
    if len(boxes):
        parts.append(signed_distance_to_boxes(p, boxes).min(axis=-1))
    return np.minimum.reduce(parts) - robot_radius

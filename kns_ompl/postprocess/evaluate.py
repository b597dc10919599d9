"""Measure a path in a world: the paper's quality measures plus motion-checked validity.

One function shared by ``kns-ompl simplify`` and the benchmark harness, so
that every post-processed path is measured the same way.
"""

from __future__ import annotations

from ..collision import World
from ..metrics import path_measures

__all__ = ["evaluate"]


def evaluate(path, world: World) -> dict:
    """All measures of ``path`` among ``world``'s obstacles.

    Parameters
    ----------
    path : (N, 2) array_like [m]
        Waypoints joined by straight segments.
    world : World
        Obstacles, robot radius, bounds and checking resolution [m].

    Returns
    -------
    dict
        :func:`kns_ompl.metrics.path_measures` with clearance sampled at
        ``world.resolution``: the minimum clearance (and so the safety score)
        is FCL's, the mean clearance and the collision risk average the
        planar formula (FCL's value up to rounding, see
        :meth:`World.planar_clearances`). Keys: ``length`` [m], ``waypoints``,
        ``turns``, ``curvature`` [1/m], ``max_curvature`` [1/m], ``jerk``
        [m/s^3], ``min_clearance`` [m], ``mean_clearance`` [m],
        ``collision_risk``, ``safety_score``, and ``valid``: the world's motion check
        (:meth:`World.path_valid`: every state at ``world.resolution`` along
        every segment inside the bounds and collision-free). An empty path is
        not valid.

    Raises
    ------
    PathError
        Wrong shape or a NaN/infinite coordinate.
    """
    measures = path_measures(path, world.planar_clearances, world.resolution, exact_min=world.min_clearance)
    measures["valid"] = bool(measures["waypoints"] > 0 and world.path_valid(path))
    return measures

"""Measure a path in a world: the paper's quality measures plus motion-checked validity.

One function shared by ``kns-ompl simplify`` and the benchmark harness, so
that every post-processed path is measured the same way.
"""

from __future__ import annotations

from ..collision import World
from ..metrics import path_measures

__all__ = ["evaluate", "evaluate_rigid"]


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
    if getattr(world, "space", "R2") != "R2":
        return evaluate_rigid(path, world)
    measures = path_measures(path, world.planar_clearances, world.resolution, exact_min=world.min_clearance)
    measures["valid"] = bool(measures["waypoints"] > 0 and world.path_valid(path))
    return measures


def evaluate_rigid(path, world) -> dict:
    """:func:`evaluate` of a rigid-body path: state rows ``path`` (N, d) in a :class:`~kns_ompl.rigid_world.RigidWorld`.

    The geometric measures (length [m], turns, curvature, jerk) are those of
    the path of the robot's position (x, y; and z in SE(3)/R^3). The
    clearances are FCL distances of the whole robot at the states of
    :meth:`RigidWorld.sample_path` (position steps and turns within the
    world's resolution); ``valid`` is :meth:`RigidWorld.path_valid` (every
    state and every motion, conservative advancement).
    """
    from ..ompl_adapter import as_waypoints

    path = as_waypoints(path, world.dimension)
    k = 2 if world.space == "SE2" else 3
    states = world.sample_path(path)
    measures = path_measures(path[:, :k], None, world.resolution,
                             sampled=(states[:, :k], world.clearances(states)))
    measures["valid"] = bool(len(path) > 0 and world.path_valid(path))
    return measures

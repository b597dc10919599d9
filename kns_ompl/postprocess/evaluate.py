"""Measure a path in a world: the paper's quality measures plus exact validity.

One function shared by ``kns-ompl simplify``, ``kns-ompl plan`` and the benchmark
harness, so that every path is measured the same way; the harness's OMPL
properties come from the same exact check (:func:`solution_properties`).
"""

from __future__ import annotations

from ..collision import World
from ..errors import PathError
from ..metrics import as_path, path_measures

__all__ = ["evaluate", "solution_properties"]


def evaluate(path, world: World) -> dict:
    """All measures of ``path`` among ``world``'s obstacles.

    Parameters
    ----------
    path : (N, 2) array_like [m]
        Waypoints joined by straight segments.
    world : World
        Obstacles, robot radius, bounds and sampling resolution [m].

    Returns
    -------
    dict
        :func:`kns_ompl.metrics.path_measures`. Keys: ``length`` [m],
        ``waypoints``, ``turns``, ``curvature`` [1/m], ``max_curvature``
        [1/m], ``jerk`` [m/s^3], ``min_clearance`` [m], ``mean_clearance``
        [m], ``collision_risk``, ``safety_score`` and ``valid``.

        ``valid`` and ``min_clearance`` (so also ``safety_score``) come from
        one exact check, :meth:`World.path_check`: ``min_clearance`` is the
        least clearance over every point of every segment (the swept disc's
        distance to the obstacles; negative: minus the deepest penetration),
        and ``valid`` is every waypoint inside the bounds and
        ``min_clearance > 0``. They agree with ``PathChecker.path_valid`` and
        OMPL's ``PathGeometric.check()`` under the exact motion validator. An
        empty path is not valid. ``mean_clearance`` and ``collision_risk`` are
        arc-length averages over states at most ``world.resolution`` apart
        (:meth:`World.planar_clearances`).

    Raises
    ------
    PathError
        Wrong shape (not (N, 2)) or a NaN/infinite coordinate.
    """
    p = as_path(path)
    if p.shape[1] != 2:
        raise PathError(f"the collision world is planar: expected waypoints of shape (N, 2), got {p.shape}")
    valid, clearance = world.path_check(p)
    measures = path_measures(p, world.planar_clearances, world.resolution, exact_min_clearance=clearance)
    measures["valid"] = valid
    return measures


def solution_properties(path, world: World) -> dict:
    """The harness's OMPL validity properties of a solution ``path`` (N, 2) [m], from the exact check.

    ``correct solution BOOLEAN`` is OMPL's ``PathGeometric.check()`` under the
    exact motion validator (:meth:`World.path_valid`); ``correct solution
    strict BOOLEAN`` is OMPL's check with 4x the segment count factor, which
    for an exact validator is the same answer.
    """
    valid = world.path_valid(as_path(path))
    return {"correct solution BOOLEAN": valid, "correct solution strict BOOLEAN": valid}

"""Collision checking of a disc robot among disc and box obstacles with python-fcl.

Obstacles are extruded into tall FCL prisms (``Cylinder`` for discs, ``Box`` for
boxes) and the robot is an FCL ``Sphere`` moving in the z = 0 plane, so FCL's
3-D distances are exactly the planar ones (signed: negative = penetration
depth). One :class:`World` serves OMPL (through
:class:`kns_ompl.ompl_adapter.FclStateValidityChecker`), the post-processors
and the metrics.

A World is not thread-safe: it moves one robot object between queries.
"""

from __future__ import annotations

import math

import fcl
import numpy as np

from .scenario import Scenario

__all__ = ["World", "default_resolution", "max_undetected_penetration"]

PRISM_HEIGHT = 100.0  # [m] extrusion height of the planar obstacles; far above any planar penetration


def default_resolution(robot_radius: float, discs, boxes) -> float:
    """Spacing [m] of the states checked along a motion, derived from the geometry.

    Half the smallest of: the robot radius and each obstacle's half-width (disc
    radius, half the shorter box side). With this spacing a straight segment
    whose checked states are all valid cannot pass through an obstacle's
    interior, and it can overlap a grown obstacle by at most
    :func:`max_undetected_penetration` (5 mm for the paper's 1.0 m discs and
    0.5 m robot).
    """
    sizes = [float(robot_radius)] if robot_radius > 0 else []
    sizes += list(np.asarray(discs, float).reshape(-1, 3)[:, 2])
    b = np.asarray(boxes, float).reshape(-1, 4)
    sizes += list(np.minimum(b[:, 2] - b[:, 0], b[:, 3] - b[:, 1]) / 2)
    return 0.5 * min(sizes) if sizes else 1.0


def max_undetected_penetration(resolution: float, grown_radius: float) -> float:
    """Deepest overlap [m] with a grown disc of ``grown_radius`` that checks at ``resolution`` can miss."""
    half = min(resolution / 2.0, grown_radius)
    return grown_radius - math.sqrt(grown_radius**2 - half**2)


class World:
    """A disc robot among disc and box obstacles, as a python-fcl collision manager.

    Parameters
    ----------
    discs : (K, 3) array_like [m]
        Rows ``(x, y, radius)``.
    boxes : (B, 4) array_like [m]
        Rows ``(xmin, ymin, xmax, ymax)``.
    robot_radius : float [m]
        0 for a point robot.
    bounds : (2, 2) array_like [m], optional
        ``[[xmin, ymin], [xmax, ymax]]`` the robot centre must stay in; ``None``
        for unbounded.
    resolution : float [m], optional
        Spacing of the states checked along a motion; default
        :func:`default_resolution`.
    """

    def __init__(self, discs=(), boxes=(), robot_radius: float = 0.5, bounds=None, resolution=None):
        self.discs = np.asarray(discs, dtype=float).reshape(-1, 3)
        self.boxes = np.asarray(boxes, dtype=float).reshape(-1, 4)
        self.robot_radius = float(robot_radius)
        self.bounds = None if bounds is None else np.asarray(bounds, dtype=float).reshape(2, 2)
        self.resolution = float(resolution) if resolution else default_resolution(
            self.robot_radius, self.discs, self.boxes)
        self._objects = [self._disc_object(d) for d in self.discs] + [self._box_object(b) for b in self.boxes]
        self._manager = fcl.DynamicAABBTreeCollisionManager()
        if self._objects:
            self._manager.registerObjects(self._objects)
        self._manager.setup()
        self._robot = fcl.CollisionObject(fcl.Sphere(self.robot_radius), fcl.Transform())
        self._signed_request = fcl.DistanceRequest(enable_signed_distance=True)
        self._nearest_request = fcl.DistanceRequest(enable_nearest_points=True)

    @classmethod
    def from_scenario(cls, scenario: Scenario, margin: float = 0.0) -> "World":
        """The world of ``scenario``, optionally with every obstacle grown by ``margin`` [m]."""
        return cls(scenario.discs, scenario.boxes, scenario.robot_radius + margin, scenario.bounds,
                   scenario.collision_resolution)

    def inflated(self, margin: float) -> "World":
        """The same world with every obstacle grown by ``margin`` [m] (same checking resolution)."""
        if margin == 0:
            return self
        return World(self.discs, self.boxes, self.robot_radius + margin, self.bounds, self.resolution)

    @property
    def obstacle_count(self) -> int:
        return len(self._objects)

    # --- single states -------------------------------------------------------------
    def in_bounds(self, q) -> bool:
        if self.bounds is None:
            return True
        return bool(self.bounds[0, 0] <= q[0] <= self.bounds[1, 0] and self.bounds[0, 1] <= q[1] <= self.bounds[1, 1])

    def in_collision(self, q) -> bool:
        """True when the robot centred at ``q`` (2,) [m] touches or overlaps an obstacle."""
        if not self._objects:
            return False
        self._place(q)
        data = fcl.CollisionData()
        self._manager.collide(self._robot, data, fcl.defaultCollisionCallback)
        return bool(data.result.is_collision)

    def is_valid(self, q) -> bool:
        """True when ``q`` is inside the bounds and collision-free."""
        return self.in_bounds(q) and not self.in_collision(q)

    def clearance(self, q) -> float:
        """Signed distance [m] from the robot at ``q`` to the nearest obstacle (``inf`` if none).

        Negative values are the penetration depth.
        """
        if not self._objects:
            return math.inf
        self._place(q)
        data = fcl.DistanceData()
        self._manager.distance(self._robot, data, fcl.defaultDistanceCallback)
        if data.result.min_distance > 0:  # exact (analytic sphere-cylinder / sphere-box)
            return float(data.result.min_distance)
        data = fcl.DistanceData(request=self._signed_request)  # penetration depth via GJK/EPA
        self._manager.distance(self._robot, data, fcl.defaultDistanceCallback)
        return min(float(data.result.min_distance), 0.0)

    def nearest_obstacle_points(self, q, max_distance: float = math.inf):
        """Per obstacle within ``max_distance`` [m] of the robot: its nearest point and the distance.

        Returns
        -------
        points : (k, 2) ndarray [m]
            Nearest point on each such obstacle's boundary.
        distances : (k,) ndarray [m]
            Robot-surface-to-obstacle distance (0 when touching or overlapping).
        """
        self._place(q)
        points, distances = [], []
        for obj in self._objects:
            result = fcl.DistanceResult()
            dist = fcl.distance(self._robot, obj, self._nearest_request, result)
            if dist <= max_distance:
                points.append(np.asarray(result.nearest_points[1][:2], dtype=float))
                distances.append(max(float(dist), 0.0))
        return np.array(points, dtype=float).reshape(-1, 2), np.array(distances, dtype=float)

    # --- many states ---------------------------------------------------------------
    def clearances(self, points) -> np.ndarray:
        """:meth:`clearance` for each row of ``points`` (M, 2) [m]; shape (M,)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        return np.array([self.clearance(p) for p in pts], dtype=float)

    def sample_segment(self, q0, q1, resolution: float | None = None) -> np.ndarray:
        """States along the segment q0 -> q1 at spacing <= ``resolution``, both ends included; (n, 2)."""
        q0 = np.asarray(q0, dtype=float)
        q1 = np.asarray(q1, dtype=float)
        step = resolution or self.resolution
        n = max(1, math.ceil(float(np.hypot(*(q1 - q0))) / step))
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        return q0 + t * (q1 - q0)

    def motion_valid(self, q0, q1, resolution: float | None = None) -> bool:
        """True when every state checked along q0 -> q1 (ends included) is valid."""
        return all(self.is_valid(q) for q in self.sample_segment(q0, q1, resolution))

    def path_valid(self, path, resolution: float | None = None) -> bool:
        """True when every segment of ``path`` (N, 2) passes :meth:`motion_valid`."""
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(path) == 1:
            return self.is_valid(path[0])
        return all(self.motion_valid(a, b, resolution) for a, b in zip(path[:-1], path[1:]))

    # --- internals -----------------------------------------------------------------
    def _place(self, q) -> None:
        self._robot.setTranslation(np.array([q[0], q[1], 0.0]))

    @staticmethod
    def _disc_object(disc) -> fcl.CollisionObject:
        x, y, r = disc
        return fcl.CollisionObject(fcl.Cylinder(r, PRISM_HEIGHT), fcl.Transform(np.array([x, y, 0.0])))

    @staticmethod
    def _box_object(box) -> fcl.CollisionObject:
        x0, y0, x1, y1 = box
        shape = fcl.Box(x1 - x0, y1 - y0, PRISM_HEIGHT)
        return fcl.CollisionObject(shape, fcl.Transform(np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.0])))

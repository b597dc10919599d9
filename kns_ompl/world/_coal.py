"""Shapes and meshes as coal objects, and the coal collision scene of a rigid world (the default backend).

coal (PyPI ``coal``, the maintained successor of hpp-fcl) answers a *margin query*
-- "is the robot at least ``m`` away from every obstacle?" -- as one collision query
with ``CollisionRequest.security_margin = m``, at about the cost of a plain collision
query and a fraction of a distance query's. :class:`CoalScene` asks it of the robot's
convex hull first (the hull contains the robot, so a clear hull proves a clear robot;
2-10x cheaper on a mesh robot) and of the robot's mesh only when the hull is too close.
That is what makes :mod:`kns_ompl.world._motion`'s exact motion check cheap.

Geometry: spheres, boxes, cylinders and capsules are coal's primitives (planar discs
tall cylinders), polygons and meshes ``BVHModelOBBRSS`` triangle models, built once per
mesh object (meshes are cached per file), as is a mesh robot's hull.
"""

from __future__ import annotations

import math
import weakref

import coal
import eigenpy
import numpy as np

from ..problem.meshes import TriangleMesh
from ..problem.shapes import Shape
from ._geometry import shape_geometry

__all__ = ["CoalScene", "bvh", "geometry", "transform", "convex_hull"]

_BVHS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()   # TriangleMesh -> coal.BVHModelOBBRSS
_HULLS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # TriangleMesh -> (coal.ConvexBase, (H, 3))


def bvh(mesh: TriangleMesh) -> coal.BVHModelOBBRSS:
    """The coal BVH of the triangles of ``mesh`` (built once per mesh object)."""
    model = _BVHS.get(mesh)
    if model is None:
        model = coal.BVHModelOBBRSS()
        model.beginModel(len(mesh.faces), len(mesh.vertices))
        model.addVertices(np.ascontiguousarray(mesh.vertices, dtype=np.float64))
        model.addTriangles(np.ascontiguousarray(mesh.faces, dtype=np.int64))
        model.endModel()
        _BVHS[mesh] = model
    return model


def convex_hull(mesh: TriangleMesh) -> tuple[coal.ConvexBase, np.ndarray]:
    """The convex hull of ``mesh``'s vertices as a coal geometry, and its vertices (H, 3) [m] (built once)."""
    hull = _HULLS.get(mesh)
    if hull is None:
        points = coal.StdVec_Vec3s()
        for p in np.unique(np.asarray(mesh.vertices, dtype=float), axis=0):
            points.append(p)
        geometry_ = coal.Convex.convexHull(points, True, None)
        hull = _HULLS[mesh] = (geometry_, np.asarray(geometry_.points(), dtype=float).reshape(-1, 3))
    return hull


def geometry(shape: Shape):
    """The coal geometry of ``shape`` in its own frame (discs: tall cylinders; polygons and meshes: triangles)."""
    return shape_geometry(coal, shape, bvh)


def transform(shape: Shape) -> coal.Transform3s:
    """The coal transform of ``shape``'s pose (identity for a mesh or a polygon, whose triangles are already placed)."""
    tf = coal.Transform3s()
    if shape.kind not in ("mesh", "polygon"):
        from ..problem.space import quaternion_matrix

        tf.setRotation(quaternion_matrix(shape.quaternion))
        tf.setTranslation(np.asarray(shape.center, dtype=float))
    return tf


class CoalScene:
    """A robot among fixed obstacles with coal (see the module notes).

    Parameters
    ----------
    robot : Shape
        Its geometry in the robot's frame; :meth:`set_pose` places that frame.
    obstacles : list of Shape
        In the world frame.
    plain : {"fcl", "coal"}
        Who answers the plain collision queries (:meth:`collide`): python-fcl (default: 1.2-1.6x
        faster than coal on OMPL.app's meshes, measured) or coal. Margin and distance queries are
        always coal's.

    Attributes
    ----------
    queries : int
        Collision, margin and distance queries answered so far (a margin query that needs the
        robot after its hull counts twice).
    hull_points : (H, 3) ndarray [m] or None
        Vertices of the robot's convex hull (a mesh or polygon robot), for sweep bounds.
    has_hull : bool
        Margin queries ask a convex hull first (a mesh robot).
    """

    name = "coal"

    def __init__(self, robot: Shape, obstacles: list[Shape], plain: str = "fcl"):
        self._robot = geometry(robot)
        self._tf = coal.Transform3s()
        self._pose = (np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]))
        self._quaternion = eigenpy.Quaternion(1.0, 0.0, 0.0, 0.0)  # reused: coal takes Eigen's quaternion
        self._stale = False  # coal's transform lags the last pose
        hull = None
        self.hull_points = None
        self.has_hull = robot.kind == "mesh"
        if robot.kind in ("mesh", "polygon"):
            mesh = robot.triangles()
            hull, self.hull_points = convex_hull(mesh) if robot.kind == "mesh" else (None, mesh.vertices)
        # per obstacle: its transform, robot-vs-obstacle collision (and hull-vs-obstacle) and distance functors
        self._pairs = []
        self._distances = []
        self._geometries = [self._robot, hull]  # the functors point at them: keep them alive
        for shape in obstacles:
            g, tf = geometry(shape), transform(shape)
            self._geometries.append(g)
            hull_pair = coal.ComputeCollision(hull, g) if hull is not None else None
            self._pairs.append((coal.ComputeCollision(self._robot, g), hull_pair, tf))
            self._distances.append((coal.ComputeDistance(self._robot, g), tf))
        self._request = coal.CollisionRequest()
        self._request.enable_contact = False
        self._margin_request = coal.CollisionRequest()
        self._margin_request.enable_contact = False
        self._result = coal.CollisionResult()
        self._drequest = coal.DistanceRequest()
        self._dresult = coal.DistanceResult()
        self._queries = 0
        self._fcl = None
        if plain == "fcl":
            from ._fcl import FclScene

            self._fcl = FclScene(robot, obstacles)
            self.collide = self._fcl.collide  # the hot path: no wrapper
            self._fcl_pose = self._fcl.set_pose

    @property
    def queries(self) -> int:
        return self._queries + (self._fcl.queries if self._fcl is not None else 0)

    @property
    def obstacle_count(self) -> int:
        return len(self._pairs)

    def set_pose(self, translation: np.ndarray, quaternion: np.ndarray) -> None:
        """Place the robot's frame: translation (3,) [m], unit quaternion ``(w, x, y, z)`` (4,).

        python-fcl's copy is set at once; coal's at its next query (the caller leaves both arrays
        unchanged until the next pose).
        """
        self._pose = (translation, quaternion)
        self._stale = True
        if self._fcl is not None:
            self._fcl_pose(translation, quaternion)

    def _coal_pose(self):
        if self._stale:
            translation, quaternion = self._pose
            q = self._quaternion
            q.w, q.x, q.y, q.z = quaternion.tolist()
            self._tf.setQuatRotation(q)
            self._tf.setTranslation(translation)
            self._stale = False
        return self._tf

    def collide(self) -> bool:
        """True when the robot touches or overlaps an obstacle (python-fcl's answer unless ``plain="coal"``)."""
        self._queries += 1
        tf, request, result = self._coal_pose(), self._request, self._result
        for pair, _, other in self._pairs:
            result.clear()
            if pair(tf, other, request, result):
                return True
        return False

    def clear_by(self, margin: float) -> bool:
        """True when the robot is at least ``margin`` [m] from every obstacle (hull first, then the robot)."""
        self._queries += 1
        tf, request, result = self._coal_pose(), self._margin_request, self._result
        request.security_margin = margin
        for pair, hull_pair, other in self._pairs:
            if hull_pair is not None:
                result.clear()
                if not hull_pair(tf, other, request, result):
                    continue
                self._queries += 1
            result.clear()
            if pair(tf, other, request, result):
                return False
        return True

    def hull_clear_by(self, margin: float) -> bool:
        """True when the robot's convex hull (it contains the robot) is at least ``margin`` [m] from every obstacle;
        for a robot without a hull (a primitive), :meth:`clear_by`. Cheap whatever the margin."""
        if not self.has_hull:
            return self.clear_by(margin)
        self._queries += 1
        tf, request, result = self._coal_pose(), self._margin_request, self._result
        request.security_margin = margin
        for _, hull_pair, other in self._pairs:
            result.clear()
            if hull_pair(tf, other, request, result):
                return False
        return True

    def distance(self) -> float:
        """Distance [m] from the robot to the nearest obstacle (0 in contact, ``inf`` without obstacles)."""
        self._queries += 1
        tf, request, result = self._coal_pose(), self._drequest, self._dresult
        least = math.inf
        for compute, other in self._distances:
            result.clear()
            least = min(least, float(compute(tf, other, request, result)))
        return max(least, 0.0)

    def nearest_points(self, max_distance: float = math.inf) -> tuple[np.ndarray, np.ndarray]:
        """Per obstacle within ``max_distance`` [m]: its nearest point (k, 3) [m] and the distance (k,) [m]."""
        request = coal.DistanceRequest()  # coal always computes the nearest points
        points, distances = [], []
        tf = self._coal_pose()
        for compute, other in self._distances:
            result = coal.DistanceResult()
            d = float(compute(tf, other, request, result))
            if d <= max_distance:
                points.append(np.asarray(result.getNearestPoint2(), dtype=float))
                distances.append(max(d, 0.0))
        return np.array(points, dtype=float).reshape(-1, 3), np.array(distances, dtype=float)

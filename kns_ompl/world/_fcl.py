"""Shapes and meshes as python-fcl objects, and the python-fcl collision scene of a rigid world.

:class:`FclScene` is one of the two backends of :class:`~kns_ompl.world.RigidWorld`
(``backend="fcl"``): a robot object moved between queries and the obstacles behind
FCL's dynamic AABB tree (one obstacle is queried directly). A margin query
(:meth:`FclScene.clear_by`) is a distance query: python-fcl has no security margin.
Mesh BVHs are built once per mesh object (meshes are cached per file).
"""

from __future__ import annotations

import math
import weakref

import fcl
import numpy as np

from ..problem.meshes import TriangleMesh
from ..problem.shapes import Shape
from ._geometry import shape_geometry

__all__ = ["bvh", "geometry", "transform", "collision_object", "FclScene"]

_BVHS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # TriangleMesh -> fcl.BVHModel


def bvh(mesh: TriangleMesh) -> fcl.BVHModel:
    """The FCL ``BVHModel`` of the triangles of ``mesh`` (built once per mesh object; FCL copies the arrays)."""
    model = _BVHS.get(mesh)
    if model is None:
        model = fcl.BVHModel()
        model.beginModel(len(mesh.vertices), len(mesh.faces))
        model.addSubModel(np.ascontiguousarray(mesh.vertices, dtype=np.float64),
                          np.ascontiguousarray(mesh.faces, dtype=np.int32))
        model.endModel()
        _BVHS[mesh] = model
    return model


def geometry(shape: Shape) -> fcl.CollisionGeometry:
    """The FCL geometry of ``shape`` in its own frame (discs: tall cylinders; polygons and meshes: triangles)."""
    return shape_geometry(fcl, shape, bvh)


def transform(shape: Shape) -> fcl.Transform:
    """The FCL transform of ``shape``'s pose (identity for a mesh or a polygon, whose triangles are already placed)."""
    if shape.kind in ("mesh", "polygon"):
        return fcl.Transform()
    q = shape.quaternion
    return fcl.Transform(np.array([q[3], q[0], q[1], q[2]], dtype=float), np.asarray(shape.center, dtype=float))


def collision_object(shape: Shape) -> fcl.CollisionObject:
    """A new FCL object of ``shape`` at its pose."""
    return fcl.CollisionObject(geometry(shape), transform(shape))


class FclScene:
    """A robot among fixed obstacles with python-fcl (see the module notes).

    Parameters
    ----------
    robot : Shape
        Its geometry in the robot's frame; :meth:`set_pose` places that frame.
    obstacles : list of Shape
        In the world frame.

    Attributes
    ----------
    queries : int
        Collision and distance queries answered so far.
    hull_points : (H, 3) ndarray [m] or None
        The distinct vertices of a mesh or polygon robot (their farthest from an axis is the hull's),
        for sweep bounds.
    """

    name = "fcl"

    def __init__(self, robot: Shape, obstacles: list[Shape]):
        self._robot = fcl.CollisionObject(geometry(robot), fcl.Transform())
        self.hull_points = (np.unique(np.asarray(robot.triangles().vertices, dtype=float), axis=0)
                            if robot.kind in ("mesh", "polygon") else None)
        self._objects = [collision_object(s) for s in obstacles]
        self._single = self._objects[0] if len(self._objects) == 1 else None
        self._manager = fcl.DynamicAABBTreeCollisionManager()
        if self._objects:
            self._manager.registerObjects(self._objects)
            self._manager.setup()
        self._crequest = fcl.CollisionRequest()
        self._drequest = fcl.DistanceRequest()
        self.queries = 0

    @property
    def obstacle_count(self) -> int:
        return len(self._objects)

    def set_pose(self, translation: np.ndarray, quaternion: np.ndarray) -> None:
        """Place the robot's frame: translation (3,) [m], unit quaternion ``(w, x, y, z)`` (4,) (copied)."""
        self._robot.setQuatRotation(quaternion)
        self._robot.setTranslation(translation)

    def collide(self) -> bool:
        """True when the robot touches or overlaps an obstacle."""
        self.queries += 1
        if self._single is not None:
            return fcl.collide(self._robot, self._single, self._crequest) > 0
        if not self._objects:
            return False
        data = fcl.CollisionData()
        self._manager.collide(self._robot, data, fcl.defaultCollisionCallback)
        return bool(data.result.is_collision)

    def distance(self) -> float:
        """Distance [m] from the robot to the nearest obstacle (0 in contact, ``inf`` without obstacles)."""
        self.queries += 1
        if self._single is not None:
            return max(float(fcl.distance(self._robot, self._single, self._drequest)), 0.0)
        if not self._objects:
            return math.inf
        data = fcl.DistanceData()
        self._manager.distance(self._robot, data, fcl.defaultDistanceCallback)
        return max(float(data.result.min_distance), 0.0)

    def clear_by(self, margin: float) -> bool:
        """True when the robot is at least ``margin`` [m] from every obstacle (a distance query)."""
        return self.distance() >= margin

    has_hull = False

    def hull_clear_by(self, margin: float) -> bool:
        """:meth:`clear_by` (no hull here)."""
        return self.clear_by(margin)

    def nearest_points(self, max_distance: float = math.inf) -> tuple[np.ndarray, np.ndarray]:
        """Per obstacle within ``max_distance`` [m]: its nearest point (k, 3) [m] and the distance (k,) [m]."""
        request = fcl.DistanceRequest(enable_nearest_points=True)
        points, distances = [], []
        for obj in self._objects:
            result = fcl.DistanceResult()
            d = fcl.distance(self._robot, obj, request, result)
            if d <= max_distance:
                points.append(np.asarray(result.nearest_points[1], dtype=float))
                distances.append(max(float(d), 0.0))
        return np.array(points, dtype=float).reshape(-1, 3), np.array(distances, dtype=float)

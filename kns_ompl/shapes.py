"""Solid shapes of rigid-body worlds: robots and obstacles as python-fcl geometry.

A :class:`Shape` is plain data (kind, sizes, pose, mesh), so scenarios stay
picklable; :meth:`Shape.collision_object` builds the FCL object and
:meth:`Shape.triangles` the surface for pictures.

Kinds and their sizes [m]:

- ``sphere`` (``disc`` in the plane): ``radius``;
- ``box``: ``size = [sx, sy, sz]`` centred on the pose;
- ``cylinder`` and ``capsule``: ``radius`` and ``length`` along the local z axis;
- ``polygon`` (SE(2) robots and planar obstacles): a convex polygon ``points`` (K, 2),
  extruded by ``height`` along z and centred on z = 0;
- ``mesh``: the triangles of a file (:func:`kns_ompl.meshes.load_mesh`).

Planar obstacles (a ``disc``, or a 2-D ``box`` in an SE(2)/R(2) world) are
extruded by :data:`PRISM_HEIGHT`, as in :mod:`kns_ompl.collision`, so FCL's 3-D
distances are the planar ones.
"""

from __future__ import annotations

import dataclasses
import math

import fcl
import numpy as np

from .collision import PRISM_HEIGHT
from .meshes import TriangleMesh

__all__ = ["Shape", "quaternion_matrix", "SHAPE_KINDS"]

SHAPE_KINDS = ("sphere", "disc", "box", "cylinder", "capsule", "polygon", "mesh")
IDENTITY_QUATERNION = (0.0, 0.0, 0.0, 1.0)  # (qx, qy, qz, qw), OMPL.app's order


def quaternion_matrix(q) -> np.ndarray:
    """Rotation matrix (3, 3) of the unit quaternion ``q = (qx, qy, qz, qw)`` (normalised first)."""
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


@dataclasses.dataclass(frozen=True, eq=False)
class Shape:
    """One solid: its kind, sizes and pose in its parent frame.

    Attributes
    ----------
    kind : str
        One of :data:`SHAPE_KINDS`.
    radius, length : float [m]
        Sphere/disc, cylinder and capsule sizes.
    size : (3,) ndarray [m]
        Box side lengths.
    points : (K, 2) ndarray [m]
        Convex polygon, counter-clockwise or clockwise.
    height : float [m]
        Extrusion of a polygon (and of planar obstacles) along z.
    center : (3,) ndarray [m]
    quaternion : (4,) ndarray
        Orientation ``(qx, qy, qz, qw)``.
    mesh : TriangleMesh or None
        For ``kind == "mesh"``, in the parent frame (the pose is not applied again).
    """

    kind: str
    radius: float = 0.0
    length: float = 0.0
    size: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    points: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 2)))
    height: float = PRISM_HEIGHT
    center: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(3))
    quaternion: np.ndarray = dataclasses.field(default_factory=lambda: np.array(IDENTITY_QUATERNION))
    mesh: TriangleMesh | None = None

    # --- FCL --------------------------------------------------------------------------
    def geometry(self) -> fcl.CollisionGeometry:
        """The FCL geometry in the shape's own frame."""
        kind = self.kind
        if kind in ("sphere",):
            return fcl.Sphere(self.radius)
        if kind == "disc":
            return fcl.Cylinder(self.radius, self.height)
        if kind == "box":
            return fcl.Box(*map(float, self.size))
        if kind == "cylinder":
            return fcl.Cylinder(self.radius, self.length)
        if kind == "capsule":
            return fcl.Capsule(self.radius, self.length)
        return self.triangles().bvh()  # polygon prism, mesh

    def transform(self) -> fcl.Transform:
        if self.kind == "mesh":
            return fcl.Transform()
        q = self.quaternion
        return fcl.Transform(np.array([q[3], q[0], q[1], q[2]], dtype=float), np.asarray(self.center, dtype=float))

    def collision_object(self) -> fcl.CollisionObject:
        """A new FCL object at the shape's pose."""
        return fcl.CollisionObject(self.geometry(), self.transform())

    # --- geometry for pictures and bounds ----------------------------------------------
    def triangles(self) -> TriangleMesh:
        """The surface as triangles at the shape's pose (cylinders and spheres faceted, for pictures)."""
        if self.kind == "mesh":
            return self.mesh
        if self.kind == "polygon":
            local = _prism(self.points, self.height)
        else:
            local = _primitive_triangles(self)
        return local.transformed(quaternion_matrix(self.quaternion), self.center)

    def reach(self) -> float:
        """Largest distance [m] of a point of the shape from its frame's origin (the pose's centre included)."""
        if self.kind == "mesh":
            return float(np.linalg.norm(self.mesh.vertices, axis=1).max())
        offset = float(np.linalg.norm(self.center))
        if self.kind == "sphere":
            return offset + self.radius
        if self.kind == "disc":
            return offset + math.hypot(self.radius, self.height / 2)
        if self.kind == "box":
            return offset + float(np.linalg.norm(self.size)) / 2
        if self.kind in ("cylinder", "capsule"):
            cap = self.radius if self.kind == "capsule" else 0.0
            return offset + math.hypot(self.radius, self.length / 2) + cap
        return offset + math.hypot(float(np.linalg.norm(self.points, axis=1).max()), self.height / 2)


def _prism(points: np.ndarray, height: float) -> TriangleMesh:
    """A convex polygon (K, 2) extruded over z in [-height/2, height/2]: side walls and fan caps."""
    k = len(points)
    lo = np.column_stack([points, np.full(k, -height / 2)])
    hi = np.column_stack([points, np.full(k, height / 2)])
    vertices = np.vstack([lo, hi])
    faces = []
    for i in range(k):
        j = (i + 1) % k
        faces += [(i, j, k + j), (i, k + j, k + i)]
    for i in range(1, k - 1):
        faces += [(0, i + 1, i), (k, k + i, k + i + 1)]
    return TriangleMesh(vertices, np.array(faces, dtype=np.int64), "polygon")


def _primitive_triangles(shape: Shape) -> TriangleMesh:
    import trimesh

    if shape.kind == "sphere":
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=shape.radius)
    elif shape.kind == "disc":
        mesh = trimesh.creation.cylinder(radius=shape.radius, height=shape.height, sections=32)
    elif shape.kind == "box":
        mesh = trimesh.creation.box(extents=shape.size)
    elif shape.kind == "cylinder":
        mesh = trimesh.creation.cylinder(radius=shape.radius, height=shape.length, sections=32)
    else:
        mesh = trimesh.creation.capsule(height=shape.length, radius=shape.radius, count=[16, 16])
    return TriangleMesh.from_trimesh(mesh, shape.kind)

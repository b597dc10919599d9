"""A shape as the geometry of a collision library with FCL's primitive classes (python-fcl, coal)."""

from __future__ import annotations

from collections.abc import Callable
from types import ModuleType

from ..problem.shapes import Shape

__all__ = ["shape_geometry"]


def shape_geometry(lib: ModuleType, shape: Shape, mesh_geometry: Callable):
    """``shape`` in its own frame as ``lib``'s geometry: discs as tall cylinders, polygons and meshes as
    ``mesh_geometry(shape.triangles())`` (the library's BVH of the triangles)."""
    kind = shape.kind
    if kind == "sphere":
        return lib.Sphere(shape.radius)
    if kind == "disc":
        return lib.Cylinder(shape.radius, shape.height)
    if kind == "box":
        return lib.Box(*map(float, shape.size))
    if kind == "cylinder":
        return lib.Cylinder(shape.radius, shape.length)
    if kind == "capsule":
        return lib.Capsule(shape.radius, shape.length)
    return mesh_geometry(shape.triangles())  # polygon prism, mesh

"""Scenarios of rigid bodies in SE(2), SE(3) and R^3: the ``space`` key of a scenario file.

A scenario file with ``space = "SE2"``, ``"SE3"`` or ``"R3"`` is read here
(``scenarios/README.md`` documents the format); ``space = "R2"`` or no
``space`` is the planar disc world of :mod:`kns_ompl.scenario`. OMPL.app's
``.cfg`` problem files become the same :class:`RigidScenario`
(:mod:`kns_ompl.omplapp`).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ._validate import Reader
from .errors import ScenarioError
from .meshes import load_mesh
from .scenario import MAX_CHECKS_ACROSS, MAX_COORDINATE
from .shapes import IDENTITY_QUATERNION, Shape

__all__ = ["RigidScenario", "rigid_scenario_from_dict", "RIGID_SPACES", "axis_angle_quaternion",
           "DEFAULT_RIGID_GOAL_TOLERANCE"]

RIGID_SPACES = ("SE2", "SE3", "R3")
DEFAULT_RIGID_GOAL_TOLERANCE = 1e-3   # [state-space distance] OMPL's goal threshold around the goal state
ROBOT_HEIGHT = 1.0                    # [m] z extent of a 2-D box or polygon robot in SE(2)
BOUNDS_MARGIN = 0.05                  # [-] default bounds: the obstacles' box grown by this fraction per side

_TOP_FIELDS = frozenset({
    "name", "description", "source", "notes", "space", "robot", "start", "goal", "goal_tolerance",
    "bounds", "obstacles", "collision", "planners",
})
_SHAPE_FIELDS = {
    "sphere": {"radius"}, "disc": {"radius"}, "box": {"size", "min", "max"},
    "cylinder": {"radius", "length"}, "capsule": {"radius", "length"}, "polygon": {"points", "height"},
    "mesh": {"file"},
}
_POSE_FIELDS = {"center", "quaternion"}
_LIMITS = {"minimum": -MAX_COORDINATE, "maximum": MAX_COORDINATE}  # the disc world's physical limits


@dataclasses.dataclass(frozen=True, eq=False)
class RigidScenario:
    """A validated rigid-body planning problem.

    Attributes
    ----------
    name : str
    space : {"SE2", "SE3", "R3"}
    start, goal : (d,) ndarray
        ``(x, y, theta)`` [m, rad] for SE(2), ``(x, y, z, qx, qy, qz, qw)`` for
        SE(3), ``(x, y, z)`` [m] for R^3.
    bounds : (2, k) ndarray [m]
        Box of the robot's position (k = 2 for SE(2), else 3).
    robot : Shape
        In the robot's frame.
    obstacles : tuple of Shape
    goal_tolerance : float
    collision_resolution : float or None [m]
        Spacing of sampled states for clearances and pictures (validity is exact).
    planner_params : dict
        ``{planner: {parameter: value}}``.
    planners : tuple of (str, dict)
        The planners an OMPL.app ``[planner]`` section lists, in order (empty for scenario files).
    unsupported_planners : tuple of str
        Planners of that section that OMPL's Python bindings lack (skipped).
    benchmark : dict
        ``time_limit`` [s], ``mem_limit`` [MB], ``run_count`` from an OMPL.app ``[benchmark]`` section.
    """

    name: str
    space: str
    start: np.ndarray
    goal: np.ndarray
    bounds: np.ndarray
    robot: Shape
    obstacles: tuple = ()
    goal_tolerance: float = DEFAULT_RIGID_GOAL_TOLERANCE
    collision_resolution: float | None = None
    planner_params: dict = dataclasses.field(default_factory=dict)
    planners: tuple = ()
    unsupported_planners: tuple = ()
    benchmark: dict = dataclasses.field(default_factory=dict)
    description: str = ""
    source: str = ""
    notes: str = ""
    path: str = ""

    @property
    def obstacle_count(self) -> int:
        return len(self.obstacles)

    @property
    def robot_radius(self) -> float:
        """Radius [m] of a sphere robot; for other robots of their bounding sphere about the reference point."""
        return self.robot.radius if self.robot.kind in ("sphere", "disc") else self.robot.reach()

    def fingerprint(self) -> list:
        """Plain data that changes whenever the problem does (for a benchmark's resume key)."""
        import hashlib

        digest = hashlib.sha256()
        for shape in (self.robot, *self.obstacles):
            tri = shape.triangles()
            digest.update(np.ascontiguousarray(tri.vertices, dtype=float).tobytes())
            digest.update(np.ascontiguousarray(tri.faces, dtype=np.int64).tobytes())
        return [self.space, self.start.tolist(), self.goal.tolist(), self.bounds.tolist(), digest.hexdigest(),
                self.goal_tolerance, self.collision_resolution, self.planner_params]

    def params_for(self, planner: str) -> dict:
        return dict(self.planner_params.get(planner, {}))

    def replace(self, **changes) -> "RigidScenario":
        return dataclasses.replace(self, **changes)


def axis_angle_quaternion(axis, theta: float) -> np.ndarray:
    """``(qx, qy, qz, qw)`` of a rotation by ``theta`` [rad] about ``axis`` (3,), as OMPL's ``setAxisAngle``."""
    axis = np.asarray(axis, dtype=float)
    norm = float(np.linalg.norm(axis))
    if norm == 0.0:
        return np.array(IDENTITY_QUATERNION)
    s = math.sin(theta / 2) / norm
    return np.array([axis[0] * s, axis[1] * s, axis[2] * s, math.cos(theta / 2)])


def rigid_scenario_from_dict(data: dict, source: str = "<scenario>", default_name: str = "scenario") -> RigidScenario:
    """Validate a scenario mapping whose ``space`` is SE2, SE3 or R3."""
    r = Reader(source, ScenarioError)
    r.reject_unknown(data, _TOP_FIELDS)
    space = r.string(data, "space", choices=RIGID_SPACES)
    base = Path(source).parent if source and not source.startswith("<") else Path(".")
    planar = space == "SE2"
    robot = read_shape(r, r.table(data, "robot"), "robot", space, base, robot=True)
    items = r.array(data, "obstacles", default=[])
    obstacles = []
    for i, item in enumerate(items):
        if not isinstance(item, dict):
            raise r.fail(f"obstacles[{i}]", 'expected a table such as { type = "mesh", file = "env.dae" }')
        obstacles.append(read_shape(r, item, f"obstacles[{i}]", space, base, robot=False))
    start = read_state(r, data, "start", space)
    goal = read_state(r, data, "goal", space)
    k = 2 if planar else 3
    if "bounds" in data:
        raw = r.array(data, "bounds")
        if len(raw) != 2:
            raise r.fail("bounds", f"expected [[min {k} values], [max {k} values]]")
        corners = dict(enumerate(raw))
        bounds = np.array([r.vector(corners, i, k, "bounds", **_LIMITS) for i in (0, 1)])
    else:
        bounds = default_bounds(obstacles, start, goal, k)
    collision = r.table(data, "collision", default={})
    r.reject_unknown(collision, {"resolution"}, "collision")
    resolution = None
    if "resolution" in collision:
        resolution = r.number(collision, "resolution", "collision", minimum=0.0, exclusive_minimum=True,
                              maximum=MAX_COORDINATE)
    planners = r.table(data, "planners", default={})
    params = {name: r.table(planners, name, "planners") for name in planners}
    scenario = RigidScenario(
        name=r.string(data, "name", default=default_name), space=space, start=start, goal=goal, bounds=bounds,
        robot=robot, obstacles=tuple(obstacles),
        goal_tolerance=r.number(data, "goal_tolerance", default=DEFAULT_RIGID_GOAL_TOLERANCE, minimum=0.0,
                                exclusive_minimum=True),
        collision_resolution=resolution, planner_params=params,
        description=r.string(data, "description", default=""), source=r.string(data, "source", default=""),
        notes=r.string(data, "notes", default=""), path=source,
    )
    check_scenario(r, scenario)
    return scenario


def wrap_angle(theta: float) -> float:
    """``theta`` [rad] in [-pi, pi), the range of OMPL's SO2 states."""
    return (float(theta) + math.pi) % (2 * math.pi) - math.pi


def read_state(r: Reader, data: dict, field: str, space: str) -> np.ndarray:
    """A start/goal state: SE2 ``[x, y, theta]`` (theta wrapped to [-pi, pi)), SE3 ``[x, y, z, qx, qy, qz, qw]`` (normalised), R3 ``[x, y, z]``."""
    n = {"SE2": 3, "SE3": 7, "R3": 3}[space]
    q = np.array(r.vector(data, field, n, **_LIMITS), dtype=float)
    if space == "SE2":
        q[2] = wrap_angle(q[2])
    if space == "SE3":
        norm = float(np.linalg.norm(q[3:]))
        if norm == 0.0:
            raise r.fail(field, "the quaternion (qx, qy, qz, qw) is zero")
        q[3:] /= norm
    return q


def read_shape(r: Reader, item: dict, where: str, space: str, base: Path, robot: bool) -> Shape:
    """One robot or obstacle table -> :class:`Shape` (sizes checked > 0, mesh files loaded)."""
    planar = space == "SE2"
    kind = r.string(item, "type", where, choices=tuple(_SHAPE_FIELDS))
    r.reject_unknown(item, _SHAPE_FIELDS[kind] | _POSE_FIELDS | {"type"}, where)
    if kind == "polygon" and not planar:
        raise r.fail(f"{where}.type", "a polygon is a planar shape: use it in an SE2 scenario")
    pose = {}
    if "center" in item:
        dim = 2 if planar and kind in ("disc", "box", "polygon") else 3
        center = r.vector(item, "center", dim, where, **_LIMITS)
        pose["center"] = np.array([*center, 0.0][:3], dtype=float)
    if "quaternion" in item:
        q = np.array(r.vector(item, "quaternion", 4, where), dtype=float)
        if not np.linalg.norm(q) > 0:
            raise r.fail(f"{where}.quaternion", "the quaternion (qx, qy, qz, qw) is zero")
        pose["quaternion"] = q / np.linalg.norm(q)

    def positive(key):
        return r.number(item, key, where, minimum=0.0, exclusive_minimum=True, maximum=MAX_COORDINATE)

    if kind in ("sphere", "disc"):
        return Shape(kind="disc" if kind == "disc" and planar and not robot else "sphere",
                     radius=positive("radius"), **pose)
    if kind == "box":
        return _read_box(r, item, where, planar, ROBOT_HEIGHT if robot else None, pose)
    if kind in ("cylinder", "capsule"):
        return Shape(kind=kind, radius=positive("radius"), length=positive("length"), **pose)
    if kind == "polygon":
        points = np.array([r.vector(dict(enumerate(r.array(item, "points", where))), i, 2, f"{where}.points",
                                     **_LIMITS)
                           for i in range(len(item["points"]))], dtype=float)
        _check_convex(r, points, f"{where}.points")
        height = positive("height") if "height" in item else (ROBOT_HEIGHT if robot else None)
        return Shape(kind="polygon", points=points, **({"height": height} if height else {}), **pose)
    field = f"{where}.file"
    file = Path(r.string(item, "file", where))
    mesh = load_mesh(file if file.is_absolute() else base / file, field, r.source)
    if robot:
        mesh = mesh.centred()
    if pose:
        from .shapes import quaternion_matrix

        mesh = mesh.transformed(quaternion_matrix(pose.get("quaternion", IDENTITY_QUATERNION)), pose.get("center"))
    return Shape(kind="mesh", mesh=mesh)


def _read_box(r: Reader, item: dict, where: str, prism: bool, height: float | None, pose: dict) -> Shape:
    """A box from ``size`` (+ pose) or ``min``/``max`` (axis-aligned).

    In SE(2) boxes are 2-D: an obstacle becomes a tall prism, a robot a slab of ``height`` [m].
    """
    dim = 2 if prism else 3
    if "size" in item:
        if "min" in item or "max" in item:
            raise r.fail(where, "give either size (with center) or min and max, not both")
        size = np.array(r.vector(item, "size", dim, where, **_LIMITS), dtype=float)
        if np.any(size <= 0):
            raise r.fail(f"{where}.size", f"{size.tolist()} must be > 0 on every axis")
    else:
        lo = np.array(r.vector(item, "min", dim, where, **_LIMITS), dtype=float)
        hi = np.array(r.vector(item, "max", dim, where, **_LIMITS), dtype=float)
        if np.any(hi <= lo):
            raise r.fail(f"{where}.max", f"{hi.tolist()} must exceed min {lo.tolist()} on every axis")
        if "center" in item:
            raise r.fail(where, "give either min and max or size with center, not both")
        size = hi - lo
        pose = {**pose, "center": np.array([*((lo + hi) / 2), 0.0][:3])}
    if prism:
        from .collision import PRISM_HEIGHT

        size = np.array([size[0], size[1], height or PRISM_HEIGHT])
    return Shape(kind="box", size=size, **pose)


def _check_convex(r: Reader, points: np.ndarray, where: str) -> None:
    if len(points) < 3:
        raise r.fail(where, f"a polygon needs at least 3 points, got {len(points)}")
    edges = np.roll(points, -1, axis=0) - points
    cross = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1, axis=0)[:, 0]
    if not (np.all(cross > 0) or np.all(cross < 0)):
        raise r.fail(where, "the polygon must be convex with distinct corners (use a mesh file for other shapes)")


def default_bounds(obstacles, start, goal, k: int) -> np.ndarray:
    """Box around the obstacles' surfaces and the start and goal positions, grown by :data:`BOUNDS_MARGIN`."""
    pts = [start[None, :k], goal[None, :k]]
    pts += [s.triangles().vertices[:, :k] for s in obstacles if s.kind != "disc" and not
            (s.kind == "box" and k == 2)]
    for s in obstacles:
        if s.kind == "disc" or (s.kind == "box" and k == 2):
            half = s.radius if s.kind == "disc" else float(np.linalg.norm(s.size[:2])) / 2
            pts.append(np.array([s.center[:k] - half, s.center[:k] + half]))
    pts = np.vstack(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    grow = BOUNDS_MARGIN * np.maximum(hi - lo, 1.0)
    return np.array([lo - grow, hi + grow])


def check_scenario(r: Reader, scenario: RigidScenario) -> None:
    """Bounds non-empty and within the limits; start and goal inside them and collision-free (one line naming the field)."""
    lo, hi = scenario.bounds
    if np.any(hi <= lo):
        raise r.fail("bounds", f"max {hi.tolist()} must exceed min {lo.tolist()} on every axis")
    if np.any(np.abs(scenario.bounds) > MAX_COORDINATE):
        raise r.fail("bounds", f"coordinates must lie within +-{MAX_COORDINATE:g} m")
    resolution = scenario.collision_resolution
    if resolution is not None and float(np.linalg.norm(hi - lo)) / resolution > MAX_CHECKS_ACROSS:
        raise r.fail("collision.resolution", f"{resolution:g} m gives more than {MAX_CHECKS_ACROSS:g} sampled "
                                             "states across the bounds; give a coarser one")
    from .rigid_world import RigidWorld

    world = RigidWorld.from_scenario(scenario)
    for field, q in (("start", scenario.start), ("goal", scenario.goal)):
        if not world.in_bounds(q):
            raise r.fail(field, f"position {_fmt(q[:lo.size])} is outside the bounds {_fmt(lo)}..{_fmt(hi)}")
        if world.in_collision(q):
            raise r.fail(field, f"the robot at {_fmt(q)} collides with an obstacle")


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:g}" for x in np.ravel(v)) + ")"

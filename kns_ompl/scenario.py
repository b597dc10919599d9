"""Scenario files: a 2-D world with a disc robot, obstacles, start, goal and planner settings.

The format (TOML) is documented in ``scenarios/README.md``. :func:`load_scenario`
takes a built-in name (``"SE01"``) or a file path and validates every field;
any problem raises :class:`~kns_ompl.errors.ScenarioError` with one line naming
the file and the field.
"""

from __future__ import annotations

import dataclasses
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ._validate import Reader, ceil_significant, load_toml_or_yaml
from .errors import ScenarioError
from .geometry import signed_distance_to_boxes, signed_distance_to_discs

__all__ = ["Scenario", "load_scenario", "scenario_from_dict", "scenario_to_toml", "builtin_scenarios",
           "DEFAULTS", "MAX_COORDINATE", "MAX_CHECKS_ACROSS"]

DEFAULT_ROBOT_RADIUS = 0.5      # [m]
DEFAULT_DISC_RADIUS = 1.0       # [m] the paper's obstacles are points; this is their physical size
DEFAULT_BOUNDS_MARGIN = 15.0    # [m] bounds = bbox(start, goal, obstacles) grown by this
DEFAULT_GOAL_TOLERANCE = 1e-3   # [m] radius of OMPL's goal region around the goal state
#: [m] every coordinate (start, goal, bounds, obstacle centres and corners) and size lies within
#: +-MAX_COORDINATE: larger worlds overflow the grid and collision arithmetic long before they are useful.
MAX_COORDINATE = 1e6
#: [-] most collision checks along the bounds' diagonal (its length over the collision resolution):
#: the path measures (validity, clearance) and OMPL's discrete motion checks sample at that resolution,
#: so above it one measure or motion check can outlast any time limit.
MAX_CHECKS_ACROSS = 1e5
DEFAULTS = {
    "robot_radius": DEFAULT_ROBOT_RADIUS,
    "disc radius": DEFAULT_DISC_RADIUS,
    "bounds margin": DEFAULT_BOUNDS_MARGIN,
    "goal_tolerance": DEFAULT_GOAL_TOLERANCE,
}

_TOP_FIELDS = frozenset({
    "name", "description", "source", "notes", "robot_radius", "start", "goal",
    "goal_tolerance", "bounds", "obstacles", "collision", "planners",
})
_COLLISION_FIELDS = frozenset({"resolution"})
_LIMITS = {"minimum": -MAX_COORDINATE, "maximum": MAX_COORDINATE}
_OBSTACLE_FIELDS = {"disc": frozenset({"type", "center", "radius"}), "box": frozenset({"type", "min", "max"})}


@dataclasses.dataclass(frozen=True, eq=False)
class Scenario:
    """A validated planning problem in the plane.

    Attributes
    ----------
    name : str
    start, goal : (2,) ndarray [m]
    bounds : (2, 2) ndarray [m]
        ``[[xmin, ymin], [xmax, ymax]]`` for the robot centre.
    robot_radius : float [m]
    discs : (K, 3) ndarray [m]
        Rows ``(x, y, radius)``.
    boxes : (B, 4) ndarray [m]
        Rows ``(xmin, ymin, xmax, ymax)``, axis-aligned.
    goal_tolerance : float [m]
    collision_resolution : float or None [m]
        Spacing of the states OMPL checks along a motion; ``None`` derives it
        from the geometry (see :func:`kns_ompl.collision.default_resolution`).
    planner_params : dict
        ``{planner name: {parameter: value}}`` defaults for this world.
    """

    name: str
    start: np.ndarray
    goal: np.ndarray
    bounds: np.ndarray
    robot_radius: float = DEFAULT_ROBOT_RADIUS
    discs: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))
    boxes: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 4)))
    goal_tolerance: float = DEFAULT_GOAL_TOLERANCE
    collision_resolution: float | None = None
    planner_params: dict = dataclasses.field(default_factory=dict)
    description: str = ""
    source: str = ""
    notes: str = ""
    path: str = ""

    @property
    def obstacle_count(self) -> int:
        return len(self.discs) + len(self.boxes)

    def params_for(self, planner: str) -> dict:
        """Parameters the scenario sets for ``planner`` (a registry name), possibly empty."""
        return dict(self.planner_params.get(planner, {}))

    def replace(self, **changes) -> "Scenario":
        return dataclasses.replace(self, **changes)


def builtin_dir() -> Path:
    """Folder holding the built-in scenario files (installed copy, else the checkout's ``scenarios/``)."""
    installed = resources.files("kns_ompl") / "_builtin_scenarios"
    if installed.is_dir():
        return Path(str(installed))
    return Path(__file__).resolve().parent.parent / "scenarios"


def builtin_scenarios() -> list[str]:
    """Names of the built-in scenarios, sorted (``["SE01", ..., "SE12", ...]``)."""
    folder = builtin_dir()
    return sorted(p.stem for p in folder.glob("*.toml")) if folder.is_dir() else []


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in scenario by name or a scenario file by path.

    Raises
    ------
    ScenarioError
        Unknown name, unreadable file, or any invalid field (one line).
    """
    if isinstance(name_or_path, Scenario):
        return name_or_path
    text = str(name_or_path)
    path = Path(text)
    if not path.suffix:
        names = {n.lower(): n for n in builtin_scenarios()}
        if text.lower() in names:
            path = builtin_dir() / f"{names[text.lower()]}.toml"
        elif not path.exists():
            raise ScenarioError(
                f"unknown scenario {text!r}: not a file and not a built-in "
                f"(built-ins: {', '.join(builtin_scenarios())})")
    data = load_toml_or_yaml(path, ScenarioError)
    return scenario_from_dict(data, source=str(path), default_name=path.stem)


def scenario_from_dict(data: dict, source: str = "<scenario>", default_name: str = "scenario") -> Scenario:
    """Validate a parsed scenario mapping and build a :class:`Scenario`."""
    r = Reader(source, ScenarioError)
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: top level must be a table")
    r.reject_unknown(data, _TOP_FIELDS)
    name = r.string(data, "name", default=default_name)
    robot_radius = r.number(data, "robot_radius", default=DEFAULT_ROBOT_RADIUS, minimum=0.0, maximum=MAX_COORDINATE)
    start = np.array(r.vector(data, "start", 2, **_LIMITS))
    goal = np.array(r.vector(data, "goal", 2, **_LIMITS))
    goal_tolerance = r.number(data, "goal_tolerance", default=DEFAULT_GOAL_TOLERANCE, minimum=0.0,
                              exclusive_minimum=True)
    discs, boxes = _read_obstacles(r, data)

    if "bounds" in data:
        raw = r.array(data, "bounds")
        if len(raw) != 2:
            raise r.fail("bounds", "expected [[xmin, ymin], [xmax, ymax]]")
        corners = dict(enumerate(raw))
        bounds = np.array([r.vector(corners, i, 2, "bounds", **_LIMITS) for i in (0, 1)])
        if np.any(bounds[1] <= bounds[0]):
            raise r.fail("bounds", f"max {bounds[1].tolist()} must exceed min {bounds[0].tolist()} on both axes")
    else:
        bounds = _default_bounds(start, goal, discs, boxes)

    collision = r.table(data, "collision", default={})
    r.reject_unknown(collision, _COLLISION_FIELDS, "collision")
    resolution = None
    if "resolution" in collision:
        resolution = r.number(collision, "resolution", "collision", minimum=0.0, exclusive_minimum=True,
                              maximum=MAX_COORDINATE)
    _check_checks_across(r, bounds, resolution, robot_radius, discs, boxes)

    planners = r.table(data, "planners", default={})
    planner_params = {}
    for pname in planners:
        planner_params[pname] = r.table(planners, pname, "planners")

    scenario = Scenario(
        name=name, start=start, goal=goal, bounds=bounds, robot_radius=robot_radius,
        discs=discs, boxes=boxes, goal_tolerance=goal_tolerance, collision_resolution=resolution,
        planner_params=planner_params,
        description=r.string(data, "description", default=""),
        source=r.string(data, "source", default=""),
        notes=r.string(data, "notes", default=""),
        path=source,
    )
    _check_endpoint(r, scenario, "start", start)
    _check_endpoint(r, scenario, "goal", goal)
    return scenario


def scenario_to_toml(scenario: Scenario) -> str:
    """The scenario file (TOML) of ``scenario``: loading it gives the same world, value for value.

    Numbers are written as Python's shortest round-trip text, so start, goal,
    bounds and obstacles read back bit-identical; ``bounds`` and the collision
    resolution (when set) are always written out.
    """
    s = scenario

    def num(v) -> str:
        return repr(float(v))

    def vec(v) -> str:
        return "[" + ", ".join(num(x) for x in v) + "]"

    lines = [f"name = {_toml_string(s.name)}"]
    lines += [f"{key} = {_toml_string(value)}" for key, value in
              (("description", s.description), ("source", s.source), ("notes", s.notes)) if value]
    lines += [f"robot_radius = {num(s.robot_radius)}", f"start = {vec(s.start)}", f"goal = {vec(s.goal)}"]
    if s.goal_tolerance != DEFAULT_GOAL_TOLERANCE:
        lines.append(f"goal_tolerance = {num(s.goal_tolerance)}")
    lines += [f"bounds = [{vec(s.bounds[0])}, {vec(s.bounds[1])}]", "obstacles = ["]
    lines += [f'  {{ type = "disc", center = {vec(d[:2])}, radius = {num(d[2])} }},' for d in s.discs]
    lines += [f'  {{ type = "box", min = {vec(b[:2])}, max = {vec(b[2:])} }},' for b in s.boxes]
    lines.append("]")
    if s.collision_resolution is not None:
        lines += ["", "[collision]", f"resolution = {num(s.collision_resolution)}"]
    for planner, params in s.planner_params.items():
        lines += ["", f"[planners.{_toml_key(planner)}]"]
        lines += [f"{_toml_key(k)} = {_toml_value(v)}" for k, v in params.items()]
    return "\n".join(lines) + "\n"


def _toml_string(text: str) -> str:
    import json

    return json.dumps(str(text), ensure_ascii=False)  # a JSON string is a TOML basic string


def _toml_key(key: str) -> str:
    bare = key.replace("-", "").replace("_", "")
    return key if bare.isascii() and bare.isalnum() else _toml_string(key)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {type(value).__name__} to a scenario file")


def _read_obstacles(r: Reader, data: dict) -> tuple[np.ndarray, np.ndarray]:
    items = r.array(data, "obstacles")
    if not items:
        raise r.fail("obstacles", "empty; a scenario needs at least one disc or box obstacle")
    discs, boxes = [], []
    for i, item in enumerate(items):
        where = f"obstacles[{i}]"
        if not isinstance(item, dict):
            raise r.fail(where, "expected a table such as { type = \"disc\", center = [x, y], radius = 1.0 }")
        kind = r.string(item, "type", where, choices=tuple(_OBSTACLE_FIELDS))
        r.reject_unknown(item, _OBSTACLE_FIELDS[kind], where)
        if kind == "disc":
            cx, cy = r.vector(item, "center", 2, where, **_LIMITS)
            radius = r.number(item, "radius", where, default=DEFAULT_DISC_RADIUS, minimum=0.0,
                              exclusive_minimum=True, maximum=MAX_COORDINATE)
            discs.append((cx, cy, radius))
        else:
            lo = r.vector(item, "min", 2, where, **_LIMITS)
            hi = r.vector(item, "max", 2, where, **_LIMITS)
            if hi[0] <= lo[0] or hi[1] <= lo[1]:
                raise r.fail(f"{where}.max", f"{list(hi)} must exceed min {list(lo)} on both axes")
            boxes.append((*lo, *hi))
    return np.array(discs, dtype=float).reshape(-1, 3), np.array(boxes, dtype=float).reshape(-1, 4)


def _check_checks_across(r: Reader, bounds, resolution, robot_radius, discs, boxes) -> None:
    """Refuse bounds so wide for the collision resolution that sampling one motion takes too long."""
    from .collision import default_resolution

    step = resolution if resolution is not None else default_resolution(robot_radius, discs, boxes)
    diagonal = float(np.hypot(*(bounds[1] - bounds[0])))
    if diagonal / step > MAX_CHECKS_ACROSS:
        given = "" if resolution is not None else " (derived from the smallest robot or obstacle size)"
        raise r.fail("collision.resolution",
                     f"checking motions every {step:g} m{given} across bounds {diagonal:.6g} m wide takes "
                     f"{diagonal / step:.3g} checks (limit {MAX_CHECKS_ACROSS:g}); set [collision] resolution "
                     f">= {ceil_significant(diagonal / MAX_CHECKS_ACROSS):g} or give smaller bounds")


def _default_bounds(start, goal, discs, boxes) -> np.ndarray:
    pts = [start, goal]
    pts += [d[:2] - d[2] for d in discs] + [d[:2] + d[2] for d in discs]
    pts += [b[:2] for b in boxes] + [b[2:] for b in boxes]
    pts = np.array(pts)
    return np.array([pts.min(axis=0) - DEFAULT_BOUNDS_MARGIN, pts.max(axis=0) + DEFAULT_BOUNDS_MARGIN])


def _check_endpoint(r: Reader, s: Scenario, field: str, q: np.ndarray) -> None:
    lo, hi = s.bounds
    if np.any(q < lo) or np.any(q > hi):
        raise r.fail(field, f"{_fmt(q)} is outside bounds {_fmt(lo)}..{_fmt(hi)}")
    for kind, shapes, dist in (
        ("disc", s.discs, signed_distance_to_discs(q, s.discs)),
        ("box", s.boxes, signed_distance_to_boxes(q, s.boxes)),
    ):
        clearance = dist - s.robot_radius
        if len(shapes) and clearance.min() <= 0:
            j = int(np.argmin(clearance))
            raise r.fail(field, f"robot at {_fmt(q)} overlaps the {kind} {_fmt(shapes[j])} "
                                f"(clearance {clearance[j]:.3f} m)")


def _fmt(v: Any) -> str:
    return "(" + ", ".join(f"{x:g}" for x in np.ravel(v)) + ")"

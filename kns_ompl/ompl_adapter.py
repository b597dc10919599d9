"""Everything that touches the OMPL Python bindings' quirks, in one place.

- :class:`FclStateValidityChecker`: an ``ompl.base.StateValidityChecker`` over a
  :class:`~kns_ompl.collision.World`, with a real (FCL) clearance.
- :func:`make_problem`: scenario -> ``og.SimpleSetup`` with bounds, checker,
  exact motion validator (or OMPL's sampled one), start and goal.
- Conversions between states / ``PathGeometric`` and numpy arrays: R^n arrays
  (:func:`path_to_array`, :func:`array_to_path`) and, for any state space,
  the per-space coordinate rule (:func:`space_layout`, :func:`states_to_array`).
- :func:`goal_point`: the goal state of a problem definition, for planners that
  steer towards a point.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from .collision import World
from .errors import ConfigError, PathError
from .motion_validator import ExactMotionValidator
from .scenario import Scenario

__all__ = [
    "FclStateValidityChecker",
    "OmplProblem",
    "make_problem",
    "MOTION_CHECKS",
    "make_space",
    "state_to_array",
    "array_to_state",
    "path_to_array",
    "array_to_path",
    "goal_point",
    "motion_check_states",
    "check_path",
    "mean_state_clearance",
    "quiet_ompl",
    "seed_ompl",
    "as_waypoints",
    "motions_valid",
    "ompl_version",
    "SpaceLayout",
    "space_layout",
    "states_to_array",
    "geometric_copy",
    "states_to_path",
    "COORDS",
]


def quiet_ompl(level=ou.LOG_WARN) -> None:
    """Set OMPL's console log level (default: warnings and errors only)."""
    ou.setLogLevel(level)


def ompl_version() -> str:
    """Installed OMPL version, e.g. ``"2.0.1"``."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ompl")
    except PackageNotFoundError:  # pragma: no cover - source builds
        return "unknown"


class FclStateValidityChecker(ob.StateValidityChecker):
    """OMPL validity checker backed by python-fcl.

    ``isValid`` is true when the robot centre is inside the bounds and its disc
    touches no obstacle;
    ``clearance`` is the signed FCL distance [m] to the nearest obstacle, so
    OMPL's own clearance-aware code (``PathGeometric.clearance``, the benchmark's
    "solution clearance", ``PathSimplifier``) sees the real geometry.
    """

    def __init__(self, si: ob.SpaceInformation, world: World):
        super().__init__(si)
        self.world = world

    @property
    def world(self) -> World:
        return self._world

    @world.setter
    def world(self, world: World) -> None:
        self._world = world
        self._is_valid = world.is_valid  # bound once: isValid is the hottest call of a planning run

    def isValid(self, state) -> bool:  # noqa: N802 - OMPL's name
        return self._is_valid((state[0], state[1]))

    def clearance(self, state) -> float:
        return self.world.clearance((state[0], state[1]))


@dataclasses.dataclass
class OmplProblem:
    """A scenario set up for OMPL: the ``SimpleSetup`` and the objects it relies on."""

    scenario: Scenario
    world: World
    setup: og.SimpleSetup
    checker: FclStateValidityChecker
    #: The exact motion validator set on ``si``; None with ``motion="sampled"`` (OMPL's own).
    motion_validator: ExactMotionValidator | None = None

    @property
    def si(self) -> ob.SpaceInformation:
        return self.setup.getSpaceInformation()

    @property
    def space(self) -> ob.StateSpace:
        return self.setup.getStateSpace()

    @property
    def space_name(self) -> str:
        """``"R2"``, or ``"SE2"``, ``"SE3"``, ``"R3"`` for rigid-body scenarios."""
        return getattr(self.scenario, "space", "R2")

    def solution_array(self) -> np.ndarray:
        """The current solution path as an (N, d) array: (N, 2) [m] in R^2, OMPL.app's state rows otherwise."""
        return self.path_array(self.setup.getSolutionPath())

    def path_array(self, path: og.PathGeometric) -> np.ndarray:
        """``path`` as an (N, d) array of this problem's states."""
        if self.space_name == "R2":
            return path_to_array(path)
        from ._rigid_adapter import rigid_path_to_array

        return rigid_path_to_array(self.space_name, path)

    def array_path(self, states) -> og.PathGeometric:
        """The inverse of :meth:`path_array`: a new ``PathGeometric`` through the rows of ``states``."""
        if self.space_name == "R2":
            return array_to_path(self.si, states)
        from ._rigid_adapter import rigid_array_to_path

        return rigid_array_to_path(self.space_name, self.si, states)


def make_space(bounds) -> ob.RealVectorStateSpace:
    """An R^2 state space with ``bounds`` ``[[xmin, ymin], [xmax, ymax]]`` [m]."""
    bounds = np.asarray(bounds, dtype=float).reshape(2, 2)
    space = ob.RealVectorStateSpace(2)
    rv = ob.RealVectorBounds(2)
    for axis in range(2):
        rv.setLow(axis, float(bounds[0, axis]))
        rv.setHigh(axis, float(bounds[1, axis]))
    space.setBounds(rv)
    return space


#: Motion checks :func:`make_problem` can set: ``"exact"`` (swept capsule, the default) or
#: ``"sampled"`` (OMPL's ``DiscreteMotionValidator`` at ``world.resolution``).
MOTION_CHECKS = ("exact", "sampled")


def make_problem(scenario: Scenario, world: World | None = None, motion: str = "exact") -> OmplProblem:
    """Build the OMPL ``SimpleSetup`` for ``scenario``.

    A rigid-body scenario (``space`` SE2, SE3 or R3) gets
    :func:`kns_ompl._rigid_adapter.make_rigid_problem` (``"exact"``: the
    conservative motion check of its :class:`~kns_ompl.rigid_world.RigidWorld`).

    The state space is R^2 within the scenario bounds; state validity is the
    FCL world; the goal region is a disc of ``scenario.goal_tolerance`` around
    the goal.

    Parameters
    ----------
    scenario : Scenario
    world : World, optional
        Default ``World.from_scenario(scenario)``.
    motion : {"exact", "sampled"}
        ``"exact"`` (default): an :class:`~kns_ompl.motion_validator.ExactMotionValidator`
        over ``world``, so every ``si.checkMotion`` (planners, ``PathSimplifier``,
        ``PathGeometric.check``) tests the whole swept disc. ``"sampled"``: OMPL's
        ``DiscreteMotionValidator``, states at most ``world.resolution`` apart
        (may clip an obstacle between them; for comparison). Either way the
        state-checking resolution is set to ``world.resolution``.

    Raises
    ------
    ConfigError
        For another ``motion``.
    """
    if getattr(scenario, "space", "R2") != "R2":  # SE2, SE3, R3: rigid bodies
        from ._rigid_adapter import make_rigid_problem

        return make_rigid_problem(scenario, world, motion)
    if motion not in MOTION_CHECKS:
        raise ConfigError(f"motion check must be one of {', '.join(MOTION_CHECKS)}, got {motion!r}")
    world = world or World.from_scenario(scenario)
    space = make_space(scenario.bounds)
    setup = og.SimpleSetup(space)
    si = setup.getSpaceInformation()
    checker = FclStateValidityChecker(si, world)
    setup.setStateValidityChecker(checker)
    # OMPL takes the spacing as a fraction of the extent in (0, 1); a spacing wider than half the
    # world checks at half the extent (finer than asked, never coarser)
    si.setStateValidityCheckingResolution(min(world.resolution / space.getMaximumExtent(), 0.5))
    validator = None
    if motion == "exact":
        validator = ExactMotionValidator(si, world)
        si.setMotionValidator(validator)
    setup.setStartAndGoalStates(array_to_state(space, scenario.start), array_to_state(space, scenario.goal),
                                scenario.goal_tolerance)
    setup.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    return OmplProblem(scenario, world, setup, checker, validator)


def state_to_array(state, dim: int = 2) -> np.ndarray:
    """Coordinates of a real-vector state as a (dim,) array."""
    return np.array([state[i] for i in range(dim)], dtype=float)


def array_to_state(space: ob.StateSpace, q) -> ob.State:
    """A newly allocated state of the R^n ``space`` holding the coordinates ``q``.

    Raises :class:`PathError` naming the space type for any other space
    (arrays are R^n waypoints; other spaces keep their states).
    """
    _require_rn(space)
    state = space.allocState()
    for i, value in enumerate(np.asarray(q, dtype=float).ravel()):
        state[i] = float(value)
    return state


def _require_rn(space) -> None:
    if not isinstance(space, ob.RealVectorStateSpace):
        raise PathError(f"waypoint arrays are R^n coordinates, but the state space is {type(space).__name__}; "
                        "post-process its PathGeometric (process_path) instead")


def path_to_array(path: og.PathGeometric, dim: int = 2) -> np.ndarray:
    """Waypoints of an R^n ``path`` as an (N, dim) float array [m] (a copy).

    Raises :class:`PathError` naming the state type for a path of another
    space (its coordinates: ``postprocess.StatePath.from_geometric(path, si).coords()``).
    """
    n = path.getStateCount()
    if n and not isinstance(path.getState(0), ob.RealVectorStateType):
        raise PathError(f"path_to_array reads R^n paths, but the path holds {type(path.getState(0)).__name__} "
                        "states; use kns_ompl.postprocess.StatePath.from_geometric(path, si).coords()")
    out = np.empty((n, dim), dtype=float)
    for i in range(n):
        s = path.getState(i)
        for j in range(dim):
            out[i, j] = s[j]
    return out


def array_to_path(si: ob.SpaceInformation, waypoints) -> og.PathGeometric:
    """A new ``PathGeometric`` on ``si`` through the rows of ``waypoints`` (N, d).

    Raises :class:`PathError` for a space other than R^n, a wrongly shaped array or non-finite values.
    """
    space = si.getStateSpace()
    _require_rn(space)
    arr = as_waypoints(waypoints, si.getStateDimension())
    path = og.PathGeometric(si)
    for q in arr:
        path.append(array_to_state(space, q))
    return path


def as_waypoints(waypoints, dim: int | None = None, finite: bool = True) -> np.ndarray:
    """Validate an (N, d) waypoint array: real numbers, 2-D, finite; returns it as float (no copy if possible).

    One pass over the data when it is valid; the first bad waypoint is looked
    for only on failure. :class:`PathError` for a ragged sequence, strings or
    other non-numbers, complex values, a wrong shape or (unless ``finite`` is
    False, for a caller whose own pass over the data checks it) a NaN/infinite
    coordinate, naming the first such waypoint.
    """
    try:
        arr = np.asarray(waypoints)
    except (ValueError, TypeError):
        raise PathError("waypoints must be an (N, d) array of numbers, got a ragged sequence") from None
    if arr.dtype.kind not in "biuf":
        what = "complex numbers" if arr.dtype.kind == "c" else f"dtype {arr.dtype}"
        raise PathError(f"waypoints must be real numbers, got {what}")
    if arr.ndim != 2 or (dim is not None and arr.shape[1] != dim) or (dim is None and arr.shape[1] < 2 and len(arr)):
        want = f"(N, {dim})" if dim else "(N, d) with d >= 2"
        raise PathError(f"waypoints must be an array of shape {want}, got shape {arr.shape}")
    arr = arr.astype(float, copy=False)
    if finite and not np.isfinite(arr).all():
        raise PathError(f"waypoint {int(np.argmin(np.isfinite(arr).all(axis=1)))} has a non-finite coordinate")
    return arr


#: Coordinate views of a state (:func:`states_to_array`): ``position`` (the
#: real-vector components) or ``reals`` (every real value of the state).
COORDS = ("position", "reals")

#: Real values per state of the leaf spaces whose layout is known (beyond R^n).
_LEAF_REALS = {"SO2StateSpace": 1, "SO3StateSpace": 4, "TimeStateSpace": 1}


@dataclasses.dataclass(frozen=True)
class SpaceLayout:
    """Where a state space keeps its real values, and which of them are the position.

    Attributes
    ----------
    type_name : str
        The space's class, e.g. ``"SE3StateSpace"``.
    reals : int
        Number of real values of a state, in ``getValueAddressAtIndex`` order
        (SE(3): x, y, z, qx, qy, qz, qw).
    position : tuple of int
        Indices (into the reals) of the position part: every component of
        every ``RealVectorStateSpace`` in the space (x, y for SE(2), Dubins
        and Reeds-Shepp; x, y, z for SE(3); all of R^n). A space with no
        real-vector component (SO(2), SO(3) alone) uses all its reals.
    euclidean : bool
        True for a ``RealVectorStateSpace``: the reals are the whole state
        and its metric is Euclidean on them.
    straight : bool
        True when the space's ``interpolate`` moves the position part along a
        straight segment (R^n, SE(2), SE(3) and compounds of real-vector and
        rotation spaces); False for Dubins and Reeds-Shepp (car curves).
    """

    type_name: str
    reals: int
    position: tuple
    euclidean: bool
    straight: bool = True

    def columns(self, coords: str) -> tuple:
        """Indices of the reals shown by the coordinate view ``coords`` (:data:`COORDS`)."""
        if coords not in COORDS:
            raise ConfigError(f"coords {coords!r} is not one of {', '.join(COORDS)}")
        return self.position if coords == "position" else tuple(range(self.reals))


def space_layout(space: ob.StateSpace) -> SpaceLayout:
    """The :class:`SpaceLayout` of ``space`` (R^n, SO(2), SO(3), time, and compounds of them).

    Raises
    ------
    PathError
        For a space with a component whose real values are not known (e.g.
        ``DiscreteStateSpace``, a user-defined space) or with no real value at
        all, naming the space type.
    """
    reals, position = _layout(space, 0)
    type_name = type(space).__name__
    if reals == 0:
        raise PathError(f"state space {type_name} ({space.getName()}): it has no real coordinates, "
                        "so paths on it cannot be post-processed")
    return SpaceLayout(type_name, reals, tuple(position) or tuple(range(reals)),
                       isinstance(space, ob.RealVectorStateSpace), not _curved(space))


def _curved(space) -> bool:
    """True when ``space`` or one of its subspaces interpolates along curves (Dubins, Reeds-Shepp)."""
    if isinstance(space, (ob.DubinsStateSpace, ob.ReedsSheppStateSpace)):
        return True
    return space.isCompound() and any(_curved(space.getSubspace(i)) for i in range(space.getSubspaceCount()))


def _layout(space, offset: int) -> tuple[int, list]:
    """(real values, position indices shifted by ``offset``) of ``space``, recursively."""
    if isinstance(space, ob.RealVectorStateSpace):
        n = int(space.getDimension())
        return n, list(range(offset, offset + n))
    if space.isCompound():
        total, position = 0, []
        for i in range(space.getSubspaceCount()):
            n, pos = _layout(space.getSubspace(i), offset + total)
            total += n
            position += pos
        return total, position
    name = type(space).__name__
    if name not in _LEAF_REALS:
        raise PathError(f"state space {name} ({space.getName()}) is not supported by the post-processors: "
                        "supported are RealVector, SO2, SO3, Time and compound spaces of them "
                        "(SE2, SE3, Dubins, Reeds-Shepp)")
    return _LEAF_REALS[name], []


def states_to_array(space: ob.StateSpace, states, columns) -> np.ndarray:
    """The real values ``columns`` of each state as an (N, len(columns)) float array (a copy).

    Generic access through ``getValueAddressAtIndex`` (``copyToReals`` cannot
    fill a Python list), so it works for any space :func:`space_layout` accepts.
    """
    value = space.getValueAddressAtIndex
    columns = list(columns)
    flat = np.fromiter((value(state, j) for state in states for j in columns), dtype=float,
                       count=len(states) * len(columns))
    return flat.reshape(len(states), len(columns))


def geometric_copy(path) -> og.PathGeometric:
    """A new ``og.PathGeometric`` owning copies of the states of ``path``.

    A control path (``oc.PathControl``) gives its ``asGeometric()``: its
    states only, the controls and their durations are dropped.
    """
    if hasattr(path, "asGeometric"):
        return path.asGeometric()
    return og.PathGeometric(path)


def states_to_path(si: ob.SpaceInformation, states) -> og.PathGeometric:
    """A new ``PathGeometric`` on ``si`` holding copies of ``states``."""
    return og.PathGeometric(si, list(states))


def motion_check_states(space: ob.StateSpace, waypoints, count_factor: int | None = None) -> np.ndarray:
    """The states ``PathGeometric.check()`` tests along ``waypoints`` with OMPL's sampled validator, (M, d).

    OMPL's check tests the first state, then each motion with the
    ``DiscreteMotionValidator``: its end state and the states at ``j / nd`` of
    the way, ``j = 1 .. nd - 1``, where ``nd = factor * ceil(|q1 - q0| /
    longest valid segment)``. The arithmetic here is OMPL's (Euclidean
    ``distance``, ``interpolate`` as ``q0 + (q1 - q0) * t``), so the states are
    bit for bit those OMPL passes to ``isValid``; the order differs (OMPL
    bisects), which cannot change the verdict. ``count_factor`` defaults to the
    space's valid segment count factor (OMPL's "strict" check uses 4 times it).
    """
    p = np.asarray(waypoints, dtype=float)
    if len(p) < 2:
        return p.copy()
    interior, _ = _motion_interior_states(space, p, count_factor)
    return np.vstack([p[:1], p[1:], interior])


def _motion_interior_states(space: ob.StateSpace, p: np.ndarray, count_factor: int | None = None):
    """The interior states the ``DiscreteMotionValidator`` checks on each motion of ``p`` (N >= 2, d).

    Returns ``(states (M, d), motion (M,) int)``: each state with the index
    of the motion ``p[i] -> p[i + 1]`` it lies on.
    """
    factor = space.getValidSegmentCountFactor() if count_factor is None else int(count_factor)
    q0, q1 = p[:-1], p[1:]
    diff = q0 - q1
    dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
    longest = space.getLongestValidSegmentLength()
    if not longest > 0:  # before the space's setup(): the value setup() will compute
        longest = space.getMaximumExtent() * space.getLongestValidSegmentFraction()
    nd = factor * np.ceil(dist / longest).astype(np.int64)
    counts = np.maximum(nd - 1, 0)
    seg = np.repeat(np.arange(len(nd)), counts)
    j = np.arange(len(seg)) - np.repeat(np.cumsum(counts) - counts, counts) + 1
    t = j / nd[seg]
    return q0[seg] + (q1[seg] - q0[seg]) * t[:, None], seg


def motions_valid(si: ob.SpaceInformation, waypoints) -> np.ndarray:
    """``si.checkMotion(w[i], w[i + 1])`` for every motion of ``waypoints`` (N, d), in one call; (N - 1,) bool.

    Vectorised when the answer is known without OMPL: a motion validator
    offering ``motions_valid(waypoints)`` answers itself (the default
    :class:`~kns_ompl.motion_validator.ExactMotionValidator`: one exact
    ``World.motions_valid``); OMPL's
    ``DiscreteMotionValidator`` over an :class:`FclStateValidityChecker`
    tests the states it would test (the end state and the interior states of
    :func:`motion_check_states`, bit for bit) with one
    :meth:`World.states_valid`. Any other combination: one ``checkMotion``
    per motion.
    """
    p = np.asarray(waypoints, dtype=float)
    if len(p) < 2:
        return np.ones(0, dtype=bool)
    validator = si.getMotionValidator()
    batch = getattr(validator, "motions_valid", None)  # e.g. ExactMotionValidator: one exact world call
    ok = batch(p) if batch is not None else None
    if ok is not None:
        return np.asarray(ok, dtype=bool)
    checker = si.getStateValidityChecker()
    space = si.getStateSpace()
    # OMPL's DiscreteMotionValidator is not bound: it comes back as the base class
    default = type(validator) is ob.MotionValidator and isinstance(space, ob.RealVectorStateSpace)
    if not (default and isinstance(checker, FclStateValidityChecker)
            and type(checker).isValid is FclStateValidityChecker.isValid):
        return np.array([bool(si.checkMotion(array_to_state(space, a), array_to_state(space, b)))
                         for a, b in zip(p[:-1], p[1:])], dtype=bool)
    interior, motion = _motion_interior_states(space, p)
    world = checker.world
    ok = world.states_valid(p[1:])
    bad_interior = motion[~world.states_valid(interior)]
    ok[bad_interior] = False
    return ok


def check_path(world: World, space: ob.StateSpace, waypoints, count_factor: int | None = None) -> bool:
    """``PathGeometric.check()`` under OMPL's sampled motion validator (``make_problem(..., motion="sampled")``).

    For the default exact validator, ``check()`` is :meth:`World.path_valid`.

    Tests exactly the states OMPL tests (:func:`motion_check_states`) with
    :meth:`World.states_valid`, the checker's own rule, at once instead of one
    Python callback per state. True for an empty path, as OMPL.
    """
    states = motion_check_states(space, waypoints, count_factor)
    return bool(world.states_valid(states).all()) if len(states) else True


def mean_state_clearance(world: World, waypoints) -> float:
    """``PathGeometric.clearance()`` on an array: the MEAN checker clearance over the states [m].

    OMPL averages (it does not take the minimum); the sum runs in OMPL's order
    so the value is bit for bit OMPL's. ``inf`` for an empty path, as OMPL.
    """
    if not len(waypoints):
        return float("inf")
    total = 0.0
    for value in world.clearances(waypoints).tolist():
        total += value
    return total / len(waypoints)


def goal_point(pdef: ob.ProblemDefinition, dim: int = 2) -> np.ndarray | None:
    """The goal state of ``pdef`` as a (dim,) array, or ``None`` when the goal is not a single state."""
    goal = pdef.getGoal()
    if goal is None or not hasattr(goal, "getState"):
        return None
    return state_to_array(goal.getState(), dim)


def seed_ompl(seed: int) -> None:
    """Seed OMPL's random number generators for the planners and samplers created after this call.

    OMPL logs an error when the seed changes after sampling began; the new
    seed still takes effect (the same seed gives the same samples again), so
    the message is silenced here.
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 1 <= seed <= 2**64 - 1:
        raise ConfigError(f"seed must be an integer between 1 and 2**64 - 1 (OMPL's seeds), got {seed!r}")
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(int(seed))
    finally:
        ou.setLogLevel(previous)

"""OMPL glue for rigid-body problems (SE(2), SE(3), R^3); part of :mod:`kns_ompl.ompl_adapter`.

- :func:`make_rigid_problem`: a :class:`~kns_ompl.rigid_scenario.RigidScenario`
  -> ``og.SimpleSetup`` on ``SE2StateSpace`` / ``SE3StateSpace`` /
  ``RealVectorStateSpace(3)`` with the scenario's position bounds, an FCL
  validity checker with real clearance, an
  :class:`~kns_ompl.motion_validator.ExactMotionValidator` asking
  :meth:`RigidWorld.motion_valid` (conservative: never accepts a colliding
  motion), start and goal.
- :func:`rigid_state_to_array` / :func:`rigid_array_to_state`: states <-> the
  arrays of OMPL.app's path files (``x y theta``, ``x y z qx qy qz qw``).

Binding quirks (ompl 2.0.1, nanobind): ``ob.State(space)`` has no constructor
(states come from ``space.allocState()``); SE(3) rotations are written through
``state.rotation().x`` ...; the 3-argument ``checkMotion(s1, s2, lastValid)``
cannot be overridden from Python and falls back to the 2-argument one.
"""

from __future__ import annotations

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from .motion_validator import ExactMotionValidator
from .rigid_world import STATE_DIMENSIONS, RigidWorld

__all__ = ["RigidStateValidityChecker", "make_rigid_problem", "make_rigid_space",
           "rigid_state_to_array", "rigid_array_to_state", "rigid_path_to_array", "rigid_array_to_path"]


def make_rigid_space(space: str, bounds) -> ob.StateSpace:
    """The OMPL state space ``space`` ("SE2", "SE3", "R3") with position ``bounds`` (2, k) [m]."""
    bounds = np.asarray(bounds, dtype=float)
    k = bounds.shape[1]
    state_space = {"SE2": ob.SE2StateSpace, "SE3": ob.SE3StateSpace}.get(space)
    state_space = state_space() if state_space else ob.RealVectorStateSpace(3)
    rv = ob.RealVectorBounds(k)
    for axis in range(k):
        rv.setLow(axis, float(bounds[0, axis]))
        rv.setHigh(axis, float(bounds[1, axis]))
    state_space.setBounds(rv)
    return state_space


def rigid_state_to_array(space: str, state) -> np.ndarray:
    """``(x, y, theta)``, ``(x, y, z, qx, qy, qz, qw)`` or ``(x, y, z)`` of an OMPL state."""
    if space == "SE2":
        return np.array([state.getX(), state.getY(), state.getYaw()])
    if space == "SE3":
        r = state.rotation()
        return np.array([state.getX(), state.getY(), state.getZ(), r.x, r.y, r.z, r.w])
    return np.array([state[0], state[1], state[2]], dtype=float)


def rigid_array_to_state(space: str, state_space: ob.StateSpace, q):
    """A newly allocated state of ``state_space`` holding ``q`` (the SE(3) quaternion is normalised)."""
    q = np.asarray(q, dtype=float)
    state = state_space.allocState()
    if space == "SE2":
        state.setXY(float(q[0]), float(q[1]))
        state.setYaw(float(q[2]))
    elif space == "SE3":
        state.setXYZ(float(q[0]), float(q[1]), float(q[2]))
        w = q[3:] / np.linalg.norm(q[3:])
        r = state.rotation()
        r.x, r.y, r.z, r.w = (float(v) for v in w)
    else:
        for i in range(3):
            state[i] = float(q[i])
    return state


def rigid_path_to_array(space: str, path: og.PathGeometric) -> np.ndarray:
    """States of ``path`` as an (N, d) array (d = 3 for SE(2) and R^3, 7 for SE(3))."""
    out = np.empty((path.getStateCount(), STATE_DIMENSIONS[space]))
    for i in range(len(out)):
        out[i] = rigid_state_to_array(space, path.getState(i))
    return out


def rigid_array_to_path(space: str, si: ob.SpaceInformation, states) -> og.PathGeometric:
    """A new ``PathGeometric`` on ``si`` through the state rows ``states`` (N, d)."""
    from .ompl_adapter import as_waypoints

    path = og.PathGeometric(si)
    state_space = si.getStateSpace()
    for q in as_waypoints(states, STATE_DIMENSIONS[space]):
        path.append(rigid_array_to_state(space, state_space, q))
    return path


class RigidStateValidityChecker(ob.StateValidityChecker):
    """``isValid``: the robot's position is in bounds and FCL finds no collision; ``clearance``: FCL distance [m]."""

    def __init__(self, si: ob.SpaceInformation, world: RigidWorld):
        super().__init__(si)
        self.world = world
        self._space = world.space

    def isValid(self, state) -> bool:  # noqa: N802 - OMPL's name
        return self.world.is_valid(rigid_state_to_array(self._space, state))

    def clearance(self, state) -> float:
        return self.world.clearance(rigid_state_to_array(self._space, state))


def make_rigid_problem(scenario, world: RigidWorld | None = None, motion: str = "exact"):
    """The ``OmplProblem`` of a rigid-body scenario (see the module notes).

    ``motion="exact"`` (default) sets the conservative motion validator;
    ``"sampled"`` keeps OMPL's ``DiscreteMotionValidator`` (states
    ``world.resolution`` apart; may accept a motion that clips an obstacle;
    for comparison, as OMPL.app checks). OMPL's state-checking resolution is
    ``world.resolution`` of the space's extent either way.
    """
    from .errors import ConfigError
    from .ompl_adapter import MOTION_CHECKS, OmplProblem

    if motion not in MOTION_CHECKS:
        raise ConfigError(f"motion check must be one of {', '.join(MOTION_CHECKS)}, got {motion!r}")

    world = world or RigidWorld.from_scenario(scenario)
    space = make_rigid_space(scenario.space, scenario.bounds)
    setup = og.SimpleSetup(space)
    si = setup.getSpaceInformation()
    checker = RigidStateValidityChecker(si, world)
    setup.setStateValidityChecker(checker)
    validator = None
    if motion == "exact":
        validator = ExactMotionValidator(si, world, lambda state: rigid_state_to_array(scenario.space, state))
        si.setMotionValidator(validator)
    si.setStateValidityCheckingResolution(min(0.5, world.resolution / space.getMaximumExtent()))
    to_state = lambda q: rigid_array_to_state(scenario.space, space, q)  # noqa: E731
    setup.setStartAndGoalStates(to_state(scenario.start), to_state(scenario.goal), scenario.goal_tolerance)
    setup.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    return OmplProblem(scenario, world, setup, checker, validator)

"""An exact ``ompl.base.MotionValidator`` over any world that checks straight motions itself.

OMPL's default ``DiscreteMotionValidator`` checks states at a resolution along a
motion, so a short cut can clip an obstacle between two checked states.
:class:`ExactMotionValidator` instead asks the world for the whole motion:

- :class:`~kns_ompl.collision.World` (a disc robot translating among discs
  and boxes) sweeps a capsule, and its distance to the obstacles is
  closed-form, so the answer is exact;
- a world of another kind supplies its own check through the same two
  methods (:class:`MotionWorld`), exact or conservative (never accepting a
  colliding motion), e.g. FCL continuous collision for rigid bodies.

Set on a ``SpaceInformation`` (``si.setMotionValidator``), it is what every
OMPL planner, ``PathSimplifier``, ``PathGeometric.check`` and our
post-processors call through ``si.checkMotion``.

Binding quirk (ompl 2.x, nanobind): OMPL's 3-argument
``checkMotion(s1, s2, lastValid)``, which KPIECE1, BKPIECE1 and LBKPIECE1
call, cannot be overridden from Python; the binding answers it with the
2-argument ``checkMotion`` and leaves ``lastValid`` as the caller set it.
KPIECE1 and BKPIECE1 set (end state, 0), so they never keep the valid part
of a rejected motion: conservative, just less progress per rejected
extension. LBKPIECE1 leaves the fraction uninitialised (see
``docs/postprocessors.md``, Validity). OMPL's own motion counters
(``getValidMotionCount`` ...) are C++ members a Python subclass cannot
update, so this class counts in Python and overrides their getters.
"""

from __future__ import annotations

from typing import Callable, Protocol

import numpy as np
from ompl import base as ob

__all__ = ["MotionWorld", "ExactMotionValidator", "planar_coordinates"]


class MotionWorld(Protocol):
    """What :class:`ExactMotionValidator` needs from a world: exact or conservative motion checks.

    ``q0``, ``q1`` are the coordinates the validator's ``coordinates``
    function reads from OMPL states (planar: ``(x, y)`` [m]).
    """

    def motion_valid(self, q0, q1) -> bool:
        """True only when the straight motion q0 -> q1 is collision-free and in bounds."""

    def motions_valid(self, q0, q1) -> np.ndarray:
        """:meth:`motion_valid` of each row pair of ``q0``, ``q1`` (M, d); (M,) bool."""


def planar_coordinates(state) -> tuple[float, float]:
    """``(x, y)`` [m] of an R^2 state."""
    return state[0], state[1]


class ExactMotionValidator(ob.MotionValidator):
    """``ob.MotionValidator`` that asks ``world.motion_valid`` about each whole motion.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
    world : MotionWorld
        E.g. a :class:`~kns_ompl.collision.World`.
    coordinates : callable, optional
        ``coordinates(state) -> q``, what ``world`` expects; default
        :func:`planar_coordinates`.
    """

    def __init__(self, si: ob.SpaceInformation, world: MotionWorld,
                 coordinates: Callable = planar_coordinates):
        super().__init__(si)
        self.world = world
        self.coordinates = coordinates
        self._valid = 0
        self._invalid = 0

    def checkMotion(self, s1, s2) -> bool:  # noqa: N802 - OMPL's name
        coordinates = self.coordinates
        if self.world.motion_valid(coordinates(s1), coordinates(s2)):
            self._valid += 1
            return True
        self._invalid += 1
        return False

    def motions_valid(self, waypoints) -> np.ndarray | None:
        """:meth:`checkMotion` of every motion ``w[i] -> w[i + 1]`` of ``waypoints`` (N, 2) [m] at once; (N-1,) bool.

        One ``world.motions_valid`` call, counted like the single checks. None
        when the validator reads other coordinates than an R^2 state's (the
        caller then checks motion by motion).
        """
        if self.coordinates is not planar_coordinates:
            return None
        p = np.asarray(waypoints, dtype=float)
        ok = np.asarray(self.world.motions_valid(p[:-1], p[1:]), dtype=bool)
        valid = int(np.count_nonzero(ok))
        self._valid += valid
        self._invalid += len(ok) - valid
        return ok

    # OMPL's counters, kept in Python (the C++ ones only its own validators update)
    def getValidMotionCount(self) -> int:  # noqa: N802
        return self._valid

    def getInvalidMotionCount(self) -> int:  # noqa: N802
        return self._invalid

    def getCheckedMotionCount(self) -> int:  # noqa: N802
        return self._valid + self._invalid

    def getValidMotionFraction(self) -> float:  # noqa: N802
        """Valid / checked motions, 0 before any check (OMPL's convention)."""
        return self._valid / (self._valid + self._invalid) if self._valid else 0.0

    def resetMotionCounter(self) -> None:  # noqa: N802
        self._valid = 0
        self._invalid = 0

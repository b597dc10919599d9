"""The path a post-processor works on: OMPL states with their SpaceInformation.

:class:`StatePath` holds the ``SpaceInformation``, owned copies of the states
and a lazily computed ``(N, k)`` coordinate view (:meth:`StatePath.coords`,
per space: :func:`kns_ompl.ompl_adapter.space_layout`). Every question about
the world goes through the ``SpaceInformation``: ``isValid``, ``checkMotion``
(so the space's own interpolation, e.g. a Dubins curve, is what is checked)
and ``distance``.

:class:`ArrayPath` is the same interface over a plain ``(N, d)`` R^n array
(``postprocess.apply``): its coordinates are the array, its checks go
through the :class:`PathChecker`, and it allocates OMPL states only if a
post-processor asks for :attr:`ArrayPath.states`.

A post-processor returns either an index selection (1-D increasing integer
array; the pipeline then returns the ORIGINAL states, bit for bit) or a new
:class:`StatePath` (e.g. with moved or inserted states).
"""

from __future__ import annotations

import functools

import numpy as np

from ..errors import ConfigError, PathError
from ..ompl_adapter import array_to_path, as_waypoints, space_layout, states_to_array, states_to_path
from ._checker import PathChecker

__all__ = ["StatePath", "ArrayPath", "kernel_coords", "as_selection", "run_on_array", "accepts_arrays"]


class StatePath:
    """States of one path on a ``SpaceInformation``, with coordinate views.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
    states : sequence of ompl.base.State
        States of ``si``'s space, used as given (not copied). States are
        shared with :meth:`select` results: never modify one in place.
    owner : object, optional
        What owns the states (e.g. the ``og.PathGeometric`` they belong to),
        kept alive as long as this path and its selections. New states are
        best made inside a ``PathGeometric`` (``og.PathGeometric(si, states)``
        copies, ``interpolate`` inserts), which frees them when it goes.
    """

    def __init__(self, si, states, owner=None):
        self.si = si
        self.states = list(states)
        self._owner = owner  # keeps the object that owns (and frees) the states alive
        self._layout = None
        self._coords: dict[str, np.ndarray] = {}

    @classmethod
    def from_geometric(cls, path, si) -> "StatePath":
        """The states of a copy of an ``og.PathGeometric`` (or of an ``oc.PathControl``'s ``asGeometric()``).

        The copy owns the states (OMPL frees them with it), so the input path
        may change afterwards.
        """
        from ..ompl_adapter import geometric_copy

        copy = geometric_copy(path)
        return cls(si, copy.getStates(), owner=copy)

    def __len__(self) -> int:
        return len(self.states)

    @property
    def space(self):
        return self.si.getStateSpace()

    @property
    def layout(self):
        """The space's :class:`~kns_ompl.ompl_adapter.SpaceLayout` (``PathError`` for an unsupported space)."""
        if self._layout is None:
            self._layout = space_layout(self.space)
        return self._layout

    def coords(self, coords: str = "position") -> np.ndarray:
        """(N, k) read-only float array of the states' coordinates [m, or the space's units].

        ``"position"``: the real-vector components (x, y for SE(2), Dubins and
        Reeds-Shepp; x, y, z for SE(3); all of R^n); ``"reals"``: every real
        value (SE(2): x, y, yaw [rad]; SE(3): x, y, z, qx, qy, qz, qw).
        """
        if coords not in self._coords:
            if "reals" not in self._coords:  # every view is read from the reals, once
                reals = states_to_array(self.space, self.states, self.layout.columns("reals"))
                reals.flags.writeable = False
                self._coords["reals"] = reals
            view = self._coords["reals"][:, list(self.layout.columns(coords))]
            view.flags.writeable = False
            self._coords[coords] = view
        return self._coords[coords]

    def validate(self) -> "StatePath":
        """Raise :class:`PathError` naming the first state with a NaN/infinite real value; returns self."""
        bad = ~np.isfinite(self.coords("reals")).all(axis=1)
        if bad.any():
            raise PathError(f"state {int(np.argmax(bad))} of the path has a non-finite coordinate")
        return self

    def is_valid(self, i: int) -> bool:
        """``si.isValid`` of state ``i``."""
        return bool(self.si.isValid(self.states[i]))

    def motion_valid(self, i: int, j: int) -> bool:
        """``si.checkMotion`` from state ``i`` to state ``j``."""
        return bool(self.si.checkMotion(self.states[i], self.states[j]))

    def distance(self, i: int, j: int) -> float:
        """``si.distance`` between states ``i`` and ``j`` (the space's metric)."""
        return float(self.si.distance(self.states[i], self.states[j]))

    def length(self) -> float:
        """Sum of the distances between consecutive states (``PathGeometric.length()``)."""
        return float(sum(self.distance(i, i + 1) for i in range(len(self) - 1)))

    def select(self, indices) -> "StatePath":
        """The path through states ``indices`` (the same state objects, in that order)."""
        return StatePath(self.si, [self.states[i] for i in np.asarray(indices, dtype=np.int64).tolist()],
                         owner=self._owner)

    def with_states(self, states, owner=None) -> "StatePath":
        """A path on the same ``SpaceInformation`` through ``states`` (used as given), owned by ``owner``."""
        return StatePath(self.si, states, owner)

    def to_geometric(self):
        """A new ``og.PathGeometric`` holding copies of the states."""
        return states_to_path(self.si, self.states)


class ArrayPath(StatePath):
    """:class:`StatePath` interface over an (N, d) waypoint array of R^d.

    Coordinates are the array for every view; validity goes through
    ``checker`` (``si.isValid``/``si.checkMotion`` when it carries a
    ``SpaceInformation``, else its world); :attr:`states` are allocated on
    ``checker.si`` only when first asked for.
    """

    def __init__(self, waypoints: np.ndarray, checker: PathChecker | None = None):
        self.array = waypoints
        self.checker = checker
        self._states = None
        self._owner = None

    def __len__(self) -> int:
        return len(self.array)

    @property
    def si(self):
        if self.checker is None:
            raise ConfigError("this post-processor needs OMPL's SpaceInformation; "
                              "give a checker built from an OMPL problem")
        return self.checker.require_si("on an array path")

    @property
    def states(self):
        if self._states is None:
            self._owner = array_to_path(self.si, self.array)
            self._states = self._owner.getStates()
        return self._states

    def coords(self, coords: str = "position") -> np.ndarray:
        return self.array

    def validate(self) -> "ArrayPath":
        return self

    def _checker(self) -> PathChecker:
        if self.checker is None:
            raise ConfigError("this post-processor needs a PathChecker (collision world / OMPL problem)")
        return self.checker

    def is_valid(self, i: int) -> bool:
        return self._checker().is_valid(self.array[i])

    def motion_valid(self, i: int, j: int) -> bool:
        return self._checker().motion_valid(self.array[i], self.array[j])

    def distance(self, i: int, j: int) -> float:
        return float(np.linalg.norm(self.array[j] - self.array[i]))

    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.array, axis=0), axis=1).sum())

    def select(self, indices) -> "ArrayPath":
        return ArrayPath(self.array[np.asarray(indices, dtype=np.int64)], self.checker)

    def with_states(self, states, owner=None) -> StatePath:
        return StatePath(self.si, states, owner)


def kernel_coords(path: StatePath, coords: str) -> np.ndarray:
    """``path.coords(coords)`` with at least 2 columns (a 1-D view, e.g. SO(2) alone, gets a zero column).

    The KNS and RDP kernels take (N, d >= 2) arrays; a zero column changes
    neither angles nor distances.
    """
    view = path.coords(coords)
    if view.shape[1] >= 2:
        return view
    return np.hstack([view, np.zeros((len(view), 2 - view.shape[1]))])


def as_selection(result, n: int, who: str) -> np.ndarray | None:
    """``result`` as an index array if it is an index selection of a path of ``n`` states, else ``None``.

    Raises :class:`ConfigError` (naming ``who``) for indices that are not
    strictly increasing integers in ``[0, n)``.
    """
    if isinstance(result, StatePath):
        return None
    idx = np.asarray(result)
    if idx.ndim != 1 or (idx.size and not np.issubdtype(idx.dtype, np.integer)):
        raise ConfigError(f"post-processor {who} returned {type(result).__name__} of shape {idx.shape}: "
                          "expected increasing state indices or a StatePath")
    idx = idx.astype(np.int64, copy=False)
    if idx.size and (idx[0] < 0 or idx[-1] >= n or (np.diff(idx) <= 0).any()):
        raise ConfigError(f"post-processor {who} returned indices that are not increasing within 0..{n - 1}")
    return idx


def run_on_array(fn, waypoints: np.ndarray, checker: PathChecker | None, who: str, **params) -> np.ndarray:
    """Run a ``"path"``-interface post-processor on a validated (N, d) array; returns a new (M, d) array.

    An index selection gathers the kept rows (no OMPL state is allocated
    unless ``fn`` asks for :attr:`ArrayPath.states`); a returned path gives
    its real coordinates.
    """
    result = fn(ArrayPath(waypoints, checker), checker, **params)
    keep = as_selection(result, len(waypoints), who)
    if keep is not None:
        return waypoints[keep]
    out = result.array if isinstance(result, ArrayPath) else result.coords("reals")
    return np.array(as_waypoints(out, waypoints.shape[1] or None), dtype=float)


def accepts_arrays(fn):
    """Let a ``"path"``-interface function also be called on an (N, d) array, returning the kept rows."""

    @functools.wraps(fn)
    def wrapper(path, checker=None, **params):
        if isinstance(path, StatePath):
            return fn(path, checker, **params)
        return run_on_array(fn, as_waypoints(path), checker, fn.__name__, **params)

    return wrapper

"""``kns-taut``: KNS, then the shortest route through a lattice around the path, pulled taut.

The algorithm, top to bottom (every step keeps a valid path valid and never
lengthens it, and the end states never move):

1. **Checked KNS** (the paper's step): the KNS keep-mask of the path
   (Pseudocode 2, 30 deg); every shortcut it makes that is not a valid motion
   is undone (its dropped waypoints come back).
2. **Route.**

   ``route="free"`` (the default) looks for the shortest route, not only the
   input's: the shortest subsequence of the waypoints whose consecutive
   waypoints see each other (valid motions between waypoints up to
   :data:`SHORTCUT_WINDOW` apart, dynamic programming), then the shortest
   chain through a lattice spanning that path, the start-goal chord and the
   path's mirror image across it (:func:`._taut_route.lattice_route`),
   shortcut the same way; a second lattice around that chain when it is
   shorter (:data:`LATTICES`). States and motions that cannot lie on a path
   shorter than the best so far are never checked.

   ``route="keep"`` passes every obstacle on the same side as the input:
   greedy farthest jump over the waypoints, where a jump ``i -> j`` needs a
   valid motion from ``i`` to every waypoint ``i+1..j`` (a fan of valid
   motions sweeps the replaced part).
3. **Tightening rounds**, one batch of motion checks each, until a round gains
   less than ``tolerance`` times the input's length, or ``max_iterations``
   rounds or ``max_checks`` motion checks are spent:

   a. *delete*: every interior waypoint whose neighbours see each other is
      dropped, no two neighbours in one round;
   b. *cut corners*: each other interior waypoint ``v`` (neighbours ``a``,
      ``b``, neither dropped) is replaced by the two states at distance ``d``
      from it towards ``a`` and ``b`` (or depths proportional to the two
      segments), for the probe of :data:`CUT_DEPTHS` that gains most among
      those whose cut is a valid motion (``route="keep"``: with every shallower
      probe valid too). Cuts of different corners never overlap, so all are
      made at once. Repeated cuts converge to the taut path: straight segments
      tangent to the obstacles and polygons circumscribing their round parts.

Only the operations of :mod:`._taut_ops` are used, so it runs on any OMPL
state space (:class:`~._taut_ops.SpaceOps`); our own worlds use the exact,
vectorised :class:`~._taut_ops.DiscWorldOps`, which gives the same answers.

Deterministic and scale-free: no random numbers; every budget counts work
(motion checks, rounds), never time; every length threshold is a fraction of
the input's length, so a world scaled by any factor gives the same path scaled.
``time_budget`` is only a safety net far above the time a path needs: when it
binds, the result says so (:class:`TautStats`, and a ``RuntimeWarning`` from
the registered post-processor), since only then can the output depend on the
machine.
"""

from __future__ import annotations

import dataclasses
import time
import warnings

import numpy as np

from ..errors import ConfigError
from ..kernels import kns_mask
from ._checker import PathChecker
from ._path import ArrayPath, PathView, StatePath
from ._registry import Param, register
from ._taut_ops import DiscWorldOps, SpaceOps, position_coordinates
from ._taut_route import EDGE_PENALTY, lattice_route, shortest_subsequence

__all__ = ["taut", "kns_taut", "TautStats", "ROUTES", "DEFAULT_TOLERANCE", "DEFAULT_MAX_ITERATIONS",
           "DEFAULT_MAX_CHECKS", "SPACE_MAX_CHECKS", "DEFAULT_TIME_BUDGET"]

ROUTES = ("free", "keep")
DEFAULT_TOLERANCE = 1e-5        # [-] least gain of a cut, and of a round, as a fraction of the input's length
DEFAULT_MAX_ITERATIONS = 100    # tightening rounds at most
DEFAULT_MAX_CHECKS = 50_000     # motion checks at most, every stage together (planar fast path: ~5 us each)
SPACE_MAX_CHECKS = 1200         # the same through a SpaceInformation (si.checkMotion: 0.1-200 ms each on meshes)
DEFAULT_TIME_BUDGET = 60.0      # [s] wall-clock safety net (a planar path needs ms, a mesh path seconds)
KNS_THRESHOLD = 30.0            # [deg] KNS turning-angle threshold of step 1 (the kns default)
#: [-] cut depths probed, as fractions of the deepest cut
CUT_DEPTHS = np.array([1 / 64, 1 / 32, 1 / 16, 1 / 8, 1 / 4, 1 / 2, 3 / 4, 1.0])
FAN_WIDTH = 16                  # route="keep": farthest jump looked at from each waypoint, in waypoints
SHORTCUT_WINDOW = 32            # route="free": motions tried between waypoints up to this many apart
LATTICES = (12, 12)             # route="free": stations of each lattice searched, each around the last route found
SUBSEQUENCE_SHARE = 0.25        # route="free": share of the budget left a waypoint subsequence search may spend
LATTICE_SHARE = 0.5             # route="free": share of the budget left a lattice may spend


@dataclasses.dataclass
class TautStats:
    """What one :func:`taut` call spent.

    Attributes
    ----------
    checks : int
        Motion checks made, every stage together.
    rounds : int
        Tightening rounds made.
    stopped_by : str
        What ended the work: ``"converged"`` (a round gained less than the
        tolerance), ``"max_iterations"``, ``"max_checks"`` (some stage was cut
        short or skipped to stay within the budget) or ``"time_budget"`` (the
        wall-clock guard: only then can the output depend on the machine's
        speed). The last limit met wins.
    guard_bound : bool
        Whether the wall-clock guard ``time_budget`` bound at some stage.
    """

    checks: int = 0
    rounds: int = 0
    stopped_by: str = "converged"
    guard_bound: bool = False


class _Counted:
    """``ops`` with its motion checks counted against ``max_checks``, and the wall-clock guard."""

    def __init__(self, ops, max_checks: int, time_budget: float, stats: TautStats):
        self._ops = ops
        self.exact = ops.exact
        self.left = int(max_checks)
        self.deadline = time.perf_counter() + time_budget
        self.stats = stats
        for name in ("count", "take", "concat", "distance", "steps", "interpolate", "coords"):
            setattr(self, name, getattr(ops, name))

    def motion_valid(self, a, b) -> np.ndarray:
        """``ops.motion_valid``, counted."""
        n = self._ops.count(a)
        self.left -= n
        self.stats.checks += n
        return self._ops.motion_valid(a, b)

    def fits(self, checks: int) -> bool:
        """Whether ``checks`` more motion checks are within the budget (else records that the budget bound)."""
        if checks > self.left:
            self.stats.stopped_by = "max_checks"
            return False
        return True

    def out_of_time(self) -> bool:
        if time.perf_counter() > self.deadline:
            self.stats.stopped_by = "time_budget"
            self.stats.guard_bound = True
            return True
        return False


def taut(path, ops, tolerance: float = DEFAULT_TOLERANCE, max_iterations: int = DEFAULT_MAX_ITERATIONS,
         time_budget: float = DEFAULT_TIME_BUDGET, route: str = "free", max_checks: int = DEFAULT_MAX_CHECKS,
         stats: TautStats | None = None):
    """Shorten a path, a batch of ``ops`` (see :mod:`._taut_ops`); returns a new batch.

    Parameters
    ----------
    path : batch of N states
        A valid path gives a valid result.
    ops : DiscWorldOps or SpaceOps
    tolerance : float [-], > 0
        Fraction of the input's length: the least gain of a corner cut and of a round.
    max_iterations : int, >= 0
        Tightening rounds (0: steps 1-2 only).
    time_budget : float [s], > 0
        Wall-clock safety net, checked between stages and rounds.
    route : {"free", "keep"}
    max_checks : int, >= 0
        Motion checks at most, every stage together (a stage that does not
        fit is skipped; the KNS check always runs).
    stats : TautStats, optional
        Filled with what the call spent.

    Returns
    -------
    batch of M states
        First and last states are the input's; no longer than the input.
    """
    stats = stats if stats is not None else TautStats()
    if ops.count(path) <= 2:
        return path
    work = _Counted(ops, max_checks, time_budget, stats)
    scale = _length(path, ops)
    p = _checked_kns(path, work)
    if route == "keep":
        p = _fan_shortcut(p, work)
    else:
        p = _free_route(p, work, scale)
    return _tighten(p, work, tolerance * scale, max_iterations, keep=route == "keep")


def _free_route(p, ops, scale: float):
    """Step 2, ``route="free"``: the waypoint subsequence, then lattice chains while they get shorter."""
    idx, limited = shortest_subsequence(p, ops, SHORTCUT_WINDOW, int(SUBSEQUENCE_SHARE * ops.left),
                                        EDGE_PENALTY * scale)
    p = ops.take(p, idx)
    for stations in LATTICES:
        if ops.count(p) <= 2 or ops.out_of_time():
            break
        bound = _length(p, ops)
        chain, short = lattice_route(p, ops, bound, int(LATTICE_SHARE * ops.left), stations)
        limited |= short
        if chain is None:
            break
        idx, short = shortest_subsequence(chain, ops, ops.count(chain), int(SUBSEQUENCE_SHARE * ops.left),
                                          EDGE_PENALTY * scale)
        limited |= short
        chain = ops.take(chain, idx)
        if not _length(chain, ops) < bound:
            break
        p = chain
    if limited:
        ops.stats.stopped_by = "max_checks"
    return p


def _tighten(p, ops, tol: float, max_iterations: int, keep: bool):
    """Step 3: rounds of deletions and corner cuts until a round gains less than ``tol`` [m]."""
    length = _length(p, ops)
    for _ in range(max_iterations):
        if ops.count(p) <= 2 or ops.out_of_time():
            break
        q = _round(p, ops, tol, keep)
        if q is None:
            break
        ops.stats.rounds += 1
        p, before, length = q, length, _length(q, ops)
        if before - length < tol:
            break
    else:
        if max_iterations > 0:
            ops.stats.stopped_by = "max_iterations"
    return p


def _length(p, ops) -> float:
    return float(ops.steps(p).sum()) if ops.count(p) > 1 else 0.0


def _checked_kns(p, ops):
    """KNS keep-mask, with each shortcut that is not a valid motion undone."""
    keep = np.flatnonzero(kns_mask(ops.coords(p), KNS_THRESHOLD, "pseudocode"))
    jumps = np.flatnonzero(np.diff(keep) > 1)
    if len(jumps):
        ok = ops.motion_valid(ops.take(p, keep[jumps]), ops.take(p, keep[jumps + 1]))
        mask = np.zeros(ops.count(p), dtype=bool)
        mask[keep] = True
        for j in jumps[~ok]:
            mask[keep[j]:keep[j + 1]] = True
        keep = np.flatnonzero(mask)
    return ops.take(p, keep)


def _fan_shortcut(p, ops):
    """Greedy farthest jump ``i -> j`` such that ``i`` sees every waypoint ``i+1..j`` (up to :data:`FAN_WIDTH`).

    The width shrinks until the fan's checks fit the budget left.
    """
    n = ops.count(p)
    i_idx, j_idx = np.nonzero(np.triu(np.ones((n, n), dtype=bool), 2)
                              & ~np.triu(np.ones((n, n), dtype=bool), min(FAN_WIDTH, n - 1) + 1))
    width = min(FAN_WIDTH, n - 1)
    while width >= 2 and np.count_nonzero(j_idx - i_idx <= width) > ops.left:
        width -= 1
        ops.stats.stopped_by = "max_checks"
    near = np.flatnonzero(j_idx - i_idx <= width)
    sees = np.eye(n, k=1, dtype=bool)
    if len(near):
        sees[i_idx[near], j_idx[near]] = ops.motion_valid(ops.take(p, i_idx[near]), ops.take(p, j_idx[near]))
    kept, i = [0], 0
    while i < n - 1:
        j = i + 1
        while j + 1 < n and sees[i, j + 1]:
            j += 1
        kept.append(j)
        i = j
    return ops.take(p, kept)


def _round(p, ops, tol: float, keep: bool):
    """One tightening round (one batch of motion checks): deletions, then corner cuts; None past the budget.

    Corner ``v`` (neighbours ``a``, ``b``) is probed at the :data:`CUT_DEPTHS`
    of each of two families: *symmetric* (the same depth ``d`` towards both
    neighbours, up to half the shorter segment) and *proportional* (depths
    ``f |va| / 2`` and ``f |vb| / 2``: a cut parallel to ``a -> b``, which reaches
    further along the longer segment), ``f`` in :data:`CUT_DEPTHS`. The
    depths are finer near the corner, where a cut close to an obstacle fits.
    """
    n = ops.count(p)
    a, v, b = ops.take(p, range(n - 2)), ops.take(p, range(1, n - 1)), ops.take(p, range(2, n))
    la, lb = ops.distance(v, a), ops.distance(v, b)
    f = CUT_DEPTHS
    half = 0.5 * np.minimum(la, lb)
    da = np.stack([half[:, None] * f, 0.5 * la[:, None] * f], axis=1)       # (n-2, 2 families, levels) [m]
    db = np.stack([half[:, None] * f, 0.5 * lb[:, None] * f], axis=1)
    corners = np.flatnonzero(half > 0)
    rep = np.repeat(corners, 2 * len(CUT_DEPTHS))
    ra, rb = da[corners].ravel(), db[corners].ravel()
    pa = ops.interpolate(ops.take(v, rep), ops.take(a, rep), ra / la[rep])
    pb = ops.interpolate(ops.take(v, rep), ops.take(b, rep), rb / lb[rep])
    gain = (ra + rb - ops.distance(pa, pb)).reshape(-1, 2, len(CUT_DEPTHS))
    hopeful = np.flatnonzero(gain.max(axis=(1, 2)) >= tol)   # corners whose best cut could gain the tolerance
    probes = (hopeful[:, None] * 2 * len(CUT_DEPTHS) + np.arange(2 * len(CUT_DEPTHS))).ravel()
    if not ops.fits(n - 2 + len(probes)):
        return None
    ok = ops.motion_valid(ops.concat(a, ops.take(pa, probes)), ops.concat(b, ops.take(pb, probes)))
    sees = ok[:n - 2]
    valid = np.zeros((len(corners), 2, len(CUT_DEPTHS)), dtype=bool)
    valid[hopeful] = ok[n - 2:].reshape(-1, 2, len(CUT_DEPTHS))
    # deletions: interior waypoint i + 1 whose neighbours see each other, never two neighbours at once
    dropped = np.zeros(n, dtype=bool)
    for i in np.flatnonzero(sees).tolist():
        if not dropped[i]:
            dropped[i + 1] = True
    # cuts: the valid probe of most gain (keep: only probes whose shallower probes of the family are valid too),
    # on corners next to no deletion
    if keep:
        valid &= np.cumprod(valid, axis=2).astype(bool)
    score = np.where(valid, gain, -np.inf).reshape(len(corners), -1)
    best = np.argmax(score, axis=1)
    top = score[np.arange(len(corners)), best]
    free = ~(dropped[corners + 1] | dropped[corners] | dropped[corners + 2])
    use = np.flatnonzero(free & (top >= tol))
    cut = corners[use]
    chosen = use * 2 * len(CUT_DEPTHS) + best[use]
    pa, pb = ops.take(pa, chosen), ops.take(pb, chosen)
    if len(cut) and not ops.exact:
        cut, pa, pb = _valid_pieces(p, ops, cut, pa, pb)
    if not len(cut) and not dropped.any():
        return p
    # the waypoints in order, dropped ones left out, each cut corner replaced by its pair (pa, pb)
    stay = np.ones(n, dtype=bool)
    stay[cut + 1] = False
    stay &= ~dropped
    kept = np.flatnonzero(stay)
    m = len(cut)
    place = np.concatenate([kept, cut + 0.75, cut + 1.25])
    source = np.concatenate([kept, n + np.arange(m), n + m + np.arange(m)])
    return ops.take(ops.concat(p, pa, pb), source[np.argsort(place, kind="stable")])


def _valid_pieces(p, ops, cut, pa, pb):
    """The cuts whose remaining pieces of the old segments are valid motions too.

    With a sampled motion check a piece of a valid motion need not be valid.
    Segment ``i -> i+1`` keeps the piece from its start (``pb`` of a cut corner
    ``i``, else waypoint ``i``) to its end (``pa`` of a cut corner ``i + 1``);
    both cuts next to an invalid piece are undone, until every piece is valid.
    """
    n = ops.count(p)
    active = np.ones(len(cut), dtype=bool)
    slot = np.full(n, -1)
    slot[cut + 1] = np.arange(len(cut))
    while active.any():
        lo, hi = slot[:-1], slot[1:]
        on_lo, on_hi = (lo >= 0) & active[lo], (hi >= 0) & active[hi]
        pieces = np.flatnonzero(on_lo | on_hi)
        start = ops.concat(ops.take(p, pieces), ops.take(pb, lo[pieces]))
        end = ops.concat(ops.take(p, pieces + 1), ops.take(pa, hi[pieces]))
        m = len(pieces)
        first = np.where(on_lo[pieces], m + np.arange(m), np.arange(m))
        last = np.where(on_hi[pieces], m + np.arange(m), np.arange(m))
        bad = pieces[~ops.motion_valid(ops.take(start, first), ops.take(end, last))]
        if not len(bad):
            break
        for k in np.concatenate([lo[bad], hi[bad]]):
            if k >= 0:
                active[k] = False
    keep = np.flatnonzero(active)
    return cut[keep], ops.take(pa, keep), ops.take(pb, keep)


@register("kns-taut", needs_checker=True, interface="path",
          description="KNS, then the shortest route through a lattice around the path, pulled taut against "
                      "the obstacles (valid in, valid out, deterministic)",
          margin=Param(0.0, "m", "clearance every new segment keeps (obstacles grown by margin); "
                       "input segments are kept as they are", minimum=0.0, grows_obstacles=True),
          tolerance=Param(DEFAULT_TOLERANCE, "", "least length gain of a corner cut and of a tightening round, "
                          "as a fraction of the input's length", minimum=1e-12, maximum=1.0),
          max_iterations=Param(DEFAULT_MAX_ITERATIONS, "", "tightening rounds at most (0 = KNS and route only)",
                               minimum=0),
          time_budget=Param(DEFAULT_TIME_BUDGET, "s", "wall-clock safety net over every stage (warns when it "
                            "binds; the work budgets are max_iterations and max_checks)", minimum=1e-6),
          route=Param("free", "", "free: the shortest route found through a lattice spanning the path, the "
                      "start-goal chord and the path's mirror image; keep: pass every obstacle on the same side "
                      "as the input", choices=ROUTES),
          max_checks=Param(None, "", f"motion checks at most, every stage together; unset: {DEFAULT_MAX_CHECKS} "
                           f"on our planar worlds, {SPACE_MAX_CHECKS} through a SpaceInformation",
                           minimum=0, integer=True))
def kns_taut(path: PathView, checker: PathChecker, margin: float = 0.0, tolerance: float = DEFAULT_TOLERANCE,
             max_iterations: int = DEFAULT_MAX_ITERATIONS, time_budget: float = DEFAULT_TIME_BUDGET,
             route: str = "free", max_checks: int | None = None) -> StatePath | np.ndarray:
    """KNS, then the shortest route found, pulled taut against the obstacles (see the module docstring).

    Parameters
    ----------
    path : StatePath or (N, d) ndarray
        States of any supported space (or R^n waypoints [m]); not modified.
    checker : PathChecker
        An (N, 2) array with a checker that has one of our worlds runs on the
        exact vectorised capsule check (:class:`DiscWorldOps`); every other
        path goes through the ``SpaceInformation`` (:class:`SpaceOps`:
        ``si.checkMotion``, ``si.distance``, the space's ``interpolate``).
    margin : float [m], >= 0
        Every new segment is checked against obstacles grown by ``margin``
        (needs the checker's world; on states, their position coordinates).
        Refused (``ConfigError``) on Dubins / Reeds-Shepp spaces, whose
        motions are curves.
    tolerance : float [-], > 0
        Fraction of the input's length.
    max_iterations : int, >= 0
    time_budget : float [s], > 0
        Safety net; a ``RuntimeWarning`` says when it bound.
    route : {"free", "keep"}
    max_checks : int, >= 0, optional
        Unset: :data:`DEFAULT_MAX_CHECKS` on the planar fast path,
        :data:`SPACE_MAX_CHECKS` through a ``SpaceInformation``.

    Returns
    -------
    StatePath (an ``ArrayPath`` for array input), or all indices
        Same end states, never longer than ``path``; valid whenever ``path``
        is. Paths of 0, 1 or 2 states come back unchanged (all indices).
    """
    if len(path) <= 2:
        return np.arange(len(path))
    stats = TautStats()
    args = (tolerance, max_iterations, time_budget, route)
    if isinstance(path, ArrayPath) and checker is not None and checker.world is not None and path.array.shape[1] == 2:
        ops = DiscWorldOps.from_world(checker.world, margin)
        out = taut(path.array, ops, *args, DEFAULT_MAX_CHECKS if max_checks is None else max_checks, stats)
        result = ArrayPath(out, checker) if _length(out, ops) <= _length(path.array, ops) else np.arange(len(path))
    else:
        ops = SpaceOps(path.si, _margin_check(path, checker, margin))
        out = taut(list(path.states), ops, *args, SPACE_MAX_CHECKS if max_checks is None else max_checks, stats)
        result = path.with_states(out) if _length(out, ops) <= _length(list(path.states), ops) \
            else np.arange(len(path))
    if stats.guard_bound:
        warnings.warn(f"post-processor kns-taut: the wall-clock guard time_budget={time_budget:g} s bound after "
                      f"{stats.checks} motion checks and {stats.rounds} rounds; this result depends on the "
                      f"machine's speed (raise time_budget, or lower max_checks / max_iterations)",
                      RuntimeWarning, stacklevel=2)
    return result


def _margin_check(path: StatePath, checker: PathChecker | None, margin: float):
    """``f(s0, s1)`` checking a motion with obstacles grown by ``margin``; None (``si.checkMotion``) for 0."""
    if margin <= 0:
        return None
    if checker is None:
        raise ConfigError("post-processor kns-taut: margin needs a PathChecker with a collision world")
    if not path.layout.straight:
        raise ConfigError(f"post-processor kns-taut: margin checks new segments as straight segments, but "
                          f"{path.layout.type_name} moves along curves; use margin=0")
    grown, space = checker.inflated(margin), path.space

    def check(s0, s1):
        q = position_coordinates(space, [s0, s1])
        return grown.motion_valid(q[0], q[1])

    return check

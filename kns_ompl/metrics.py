"""Path-quality measures of the KNS paper (section 1.2, Tables 1-5), pure numpy.

A *path* is an ``(N, d)`` float array of waypoints [m], ``d >= 2``, joined by
straight segments. Every measure here is defined for any ``d >= 2`` (Menger
curvature and turning angles live in the plane of each waypoint triple); the
clearance-based measures work in whatever dimension ``clearance_fn`` accepts.

Clearance is supplied by the caller, so this module imports neither OMPL nor
FCL: ``clearance_fn(points)`` maps an ``(M, d)`` array to ``(M,)`` signed
distances [m] from the robot placed at each point to the nearest obstacle
surface (negative = penetration, ``+inf`` = no obstacle). Segments are sampled
at spacing ``<= resolution`` [m] (:func:`sample_path`), so clearance is checked
along the segments and not only at the waypoints.

Degenerate paths (N = 0, 1, 2, repeated consecutive points) give defined,
NaN-free values; see each function and ``docs/metrics.md``. The only
non-finite value ever returned is ``+inf`` clearance (empty path, or a
``clearance_fn`` that reports ``+inf`` for an obstacle-free world).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .errors import PathError

__all__ = [
    "as_path",
    "TURN_TOLERANCE_DEG",
    "NOMINAL_SPEED",
    "SAFE_DISTANCE",
    "RISK_DISTANCE",
    "DUPLICATE_TOLERANCE",
    "ZERO_CURVATURE_TOLERANCE",
    "CURVATURE_LABELS",
    "JERK_LABELS",
    "COLLISION_RISK_LABELS",
    "SAFETY_SCORE_LABELS",
    "path_length",
    "waypoint_count",
    "turning_angles",
    "count_turns",
    "sample_path",
    "clearance_profile",
    "min_clearance",
    "mean_clearance",
    "menger_curvatures",
    "curvature",
    "max_curvature",
    "jerk",
    "collision_risk",
    "safety_score",
    "is_valid_path",
    "classify_curvature",
    "classify_jerk",
    "classify_collision_risk",
    "classify_safety_score",
    "path_measures",
    "shape_measures",
    "clearance_summary",
]

# --------------------------------------------------------------------------
# Constants
# --------------------------------------------------------------------------

#: Turning angle [deg] above which an interior waypoint counts as a turn.
TURN_TOLERANCE_DEG: float = 1.0
#: Constant speed [m/s] of the time parametrisation used by :func:`jerk`.
NOMINAL_SPEED: float = 1.0
#: Clearance [m] at and beyond which :func:`safety_score` is 1.
SAFE_DISTANCE: float = 0.5
#: Clearance [m] at and beyond which a sample contributes no :func:`collision_risk`.
RISK_DISTANCE: float = 2.0
#: Consecutive waypoints closer than this [m] are treated as one point by the
#: shape measures (turns, curvature, jerk), so repeats do not fake a turn.
DUPLICATE_TOLERANCE: float = 1e-9
#: Curvatures [1/m] at or below this are labelled "Zero curvature" (round-off).
ZERO_CURVATURE_TOLERANCE: float = 1e-9

#: Table 1 labels, in band order.
CURVATURE_LABELS = (
    "Zero curvature",
    "Small curvature",
    "Moderate curvature",
    "High curvature",
    "Infinite curvature",
)
#: Table 2 labels, in band order.
JERK_LABELS = ("Low jerk", "Moderate jerk", "High jerk", "Very high jerk")
#: Table 3 labels, in band order.
COLLISION_RISK_LABELS = (
    "Very low probability of collision",
    "Low probability of collision",
    "Moderate probability of collision",
    "High probability of collision",
)
#: Table 4 labels, from safest to least safe.
SAFETY_SCORE_LABELS = ("Very/highly safe", "Generally safe", "Marginally safe", "Unsafe path")

ClearanceFn = Callable[[np.ndarray], np.ndarray]

# --------------------------------------------------------------------------
# Validation helpers
# --------------------------------------------------------------------------


def as_path(path) -> np.ndarray:
    """Return *path* as a float (N, d) array, d >= 2, finite, or raise PathError (a ValueError)."""
    try:
        arr = np.asarray(path)
    except Exception as exc:  # ragged nested lists, etc.
        raise PathError(f"path is not an array of numbers: {exc}") from None
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise PathError(f"path must hold real numbers, got dtype {arr.dtype}")
    if np.issubdtype(arr.dtype, np.complexfloating):
        raise PathError("path must hold real numbers, got complex values")
    if arr.ndim != 2:
        raise PathError(f"path must be a 2-D (N, d) array, got shape {arr.shape}")
    if arr.shape[1] < 2:
        raise PathError(f"path points must have d >= 2 coordinates, got shape {arr.shape}")
    arr = arr.astype(float, copy=False)
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(arr), axis=1))[0])
        raise PathError(f"path has non-finite coordinates (NaN or inf) at waypoint {bad}")
    return arr


def _positive(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0.0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def _nonnegative(value, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not np.isfinite(v) or v < 0.0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return v


def _distinct(p: np.ndarray) -> np.ndarray:
    """Drop waypoints within DUPLICATE_TOLERANCE of their predecessor."""
    if len(p) < 2:
        return p
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    keep = np.concatenate(([True], seg > DUPLICATE_TOLERANCE))
    return p[keep]


def _unit_angle(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Angle [rad] between rows of u and v (non-zero), accurate near 0 and pi.

    Kahan's formula ``2 atan2(|u^ - v^|, |u^ + v^|)`` with unit vectors.
    """
    uh = u / np.linalg.norm(u, axis=1, keepdims=True)
    vh = v / np.linalg.norm(v, axis=1, keepdims=True)
    return 2.0 * np.arctan2(np.linalg.norm(uh - vh, axis=1), np.linalg.norm(uh + vh, axis=1))


# --------------------------------------------------------------------------
# Length and waypoints
# --------------------------------------------------------------------------


def path_length(path) -> float:
    """Total Euclidean length of the polyline (paper eq. 1).

    .. math:: L = \\sum_{i=0}^{N-2} \\lVert p_{i+1} - p_i \\rVert_2

    Parameters
    ----------
    path : (N, d) array_like
        Waypoints [m].

    Returns
    -------
    float
        Length [m]; 0.0 for N < 2. Repeated points add nothing.

    Raises
    ------
    ValueError
        If *path* is not 2-D with d >= 2 or has non-finite coordinates.
    """
    p = as_path(path)
    if len(p) < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def waypoint_count(path) -> int:
    """Number of waypoints N (repeated points included), as int."""
    return int(as_path(path).shape[0])


# --------------------------------------------------------------------------
# Turns
# --------------------------------------------------------------------------


def turning_angles(path) -> np.ndarray:
    """Turning (deflection) angle [deg] at each interior waypoint.

    .. math:: \\theta_i = \\angle(p_i - p_{i-1},\\; p_{i+1} - p_i) \\in [0, 180]

    0 means the path goes straight on, 180 a full reversal. Consecutive
    waypoints within :data:`DUPLICATE_TOLERANCE` are merged first, so a
    repeated point creates no (fake) turn.

    Parameters
    ----------
    path : (N, d) array_like
        Waypoints [m], d >= 2.

    Returns
    -------
    (max(0, n - 2),) ndarray
        Angles [deg], where n is the number of distinct consecutive waypoints.
    """
    p = _distinct(as_path(path))
    if len(p) < 3:
        return np.zeros(0)
    seg = np.diff(p, axis=0)
    return np.degrees(_unit_angle(seg[:-1], seg[1:]))


def count_turns(path, tolerance_deg: float = TURN_TOLERANCE_DEG) -> int:
    """Number of interior waypoints whose turning angle exceeds *tolerance_deg*.

    Parameters
    ----------
    path : (N, d) array_like
        Waypoints [m].
    tolerance_deg : float, default TURN_TOLERANCE_DEG (1 deg)
        Angles ``<= tolerance_deg`` count as going straight (absorbs round-off
        and the tiny wiggles of a densely sampled straight path).

    Returns
    -------
    int
        0 for fewer than 3 distinct waypoints.
    """
    tol = _nonnegative(tolerance_deg, "tolerance_deg")
    return int(np.count_nonzero(turning_angles(path) > tol))


# --------------------------------------------------------------------------
# Sampling and clearance
# --------------------------------------------------------------------------


def sample_path(path, resolution: float) -> np.ndarray:
    """Points along every segment at spacing ``<= resolution``, waypoints included.

    Segment ``k`` of length ``l_k`` is split into ``n_k = max(1, ceil(l_k / resolution))``
    equal pieces; the samples are ``p_k + (j / n_k)(p_{k+1} - p_k)`` for
    ``j = 0 .. n_k - 1``, followed by the last waypoint.

    Parameters
    ----------
    path : (N, d) array_like
        Waypoints [m].
    resolution : float
        Maximum sample spacing [m], > 0.

    Returns
    -------
    (M, d) ndarray
        ``M = 0`` for N = 0, ``M = 1`` for N = 1, otherwise ``M = 1 + sum n_k``.
        A repeated waypoint appears once per occurrence (zero spacing).
    """
    p = as_path(path)
    res = _positive(resolution, "resolution")
    if len(p) < 2:
        return p.copy()
    seg = np.diff(p, axis=0)
    length = np.linalg.norm(seg, axis=1)
    n = np.maximum(1, np.ceil(length / res)).astype(np.int64)
    k = np.repeat(np.arange(len(seg)), n)  # segment of each sample
    start = np.cumsum(n) - n
    frac = (np.arange(k.size) - start[k]) / n[k]
    pts = p[k] + frac[:, None] * seg[k]
    return np.vstack([pts, p[-1:]])


def _arc_weights(points: np.ndarray) -> np.ndarray:
    """Trapezoid weights (M,) over arc length; uniform if the total length is 0."""
    m = len(points)
    if m == 0:
        return np.zeros(0)
    if m == 1:
        return np.ones(1)
    ds = np.linalg.norm(np.diff(points, axis=0), axis=1)
    w = np.zeros(m)
    w[:-1] += ds / 2.0
    w[1:] += ds / 2.0
    if w.sum() <= 0.0:
        return np.ones(m)
    return w


def _weighted_mean(values: np.ndarray, weights: np.ndarray) -> float:
    """Weighted mean that ignores zero-weight samples (so 0 * inf is never formed)."""
    used = weights > 0
    v, w = values[used], weights[used]
    if np.any(np.isposinf(v)):
        return float("inf")
    return float(np.sum(w * v) / np.sum(w))


def _eval_clearance(points: np.ndarray, clearance_fn: ClearanceFn) -> np.ndarray:
    if len(points) == 0:
        return np.zeros(0)
    c = np.asarray(clearance_fn(points), dtype=float)
    if c.size != len(points):
        raise ValueError(
            f"clearance_fn must return one value per point: got shape {c.shape} for {len(points)} points"
        )
    c = c.reshape(len(points))
    if np.any(np.isnan(c)) or np.any(np.isneginf(c)):
        raise ValueError("clearance_fn returned NaN or -inf")
    return c


def clearance_profile(path, clearance_fn: ClearanceFn, resolution: float):
    """Signed clearance sampled along the path.

    Parameters
    ----------
    path : (N, d) array_like
        Waypoints [m].
    clearance_fn : callable
        ``clearance_fn(points: (M, d) ndarray) -> (M,) ndarray`` of signed
        distances [m] from the robot at each point to the nearest obstacle
        surface (negative = penetration, ``+inf`` allowed for no obstacles).
        Called once, vectorised; not called for an empty path.
    resolution : float
        Sample spacing bound [m] (see :func:`sample_path`).

    Returns
    -------
    points : (M, d) ndarray
        The samples of :func:`sample_path`.
    s : (M,) ndarray
        Arc length [m] of each sample from the start.
    clearance : (M,) ndarray
        Signed clearance [m] at each sample.

    Raises
    ------
    ValueError
        Bad path or resolution; ``clearance_fn`` output of the wrong size or
        containing NaN / -inf.
    """
    pts = sample_path(path, resolution)
    c = _eval_clearance(pts, clearance_fn)
    if len(pts) == 0:
        s = np.zeros(0)
    else:
        s = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))))
    return pts, s, c


def min_clearance(path, clearance_fn: ClearanceFn, resolution: float) -> float:
    """Minimum signed clearance [m] over the samples of the path.

    .. math:: c_{min} = \\min_j \\mathrm{clearance\\_fn}(q_j)

    over samples ``q_j`` at spacing ``<= resolution`` (waypoints included).
    ``+inf`` for an empty path (minimum over an empty set). This is the
    paper's definition of clearance ("the minimum distance between the path
    and obstacles", section 4).
    """
    _, _, c = clearance_profile(path, clearance_fn, resolution)
    return float(c.min()) if c.size else float("inf")


def mean_clearance(path, clearance_fn: ClearanceFn, resolution: float) -> float:
    """Arc-length-weighted mean signed clearance [m] along the path.

    .. math:: \\bar c = \\frac{1}{L} \\int_0^L c(s)\\, ds

    by the trapezoid rule on the samples (independent of how unevenly the
    samples are spaced). For a zero-length path (N = 1 or all points
    repeated) it is the plain mean of the samples; ``+inf`` for an empty path
    or where ``clearance_fn`` reports ``+inf``.
    """
    pts, _, c = clearance_profile(path, clearance_fn, resolution)
    if c.size == 0:
        return float("inf")
    return _weighted_mean(c, _arc_weights(pts))


# --------------------------------------------------------------------------
# Curvature and jerk
# --------------------------------------------------------------------------


def menger_curvatures(path) -> np.ndarray:
    """Menger curvature [1/m] of each consecutive distinct waypoint triple.

    .. math:: \\kappa_i = \\frac{4 A(p_{i-1}, p_i, p_{i+1})}{|p_i - p_{i-1}|\\,|p_{i+1} - p_i|\\,|p_{i+1} - p_{i-1}|}
              = \\frac{2 \\sin\\theta_i}{|p_{i+1} - p_{i-1}|}

    the reciprocal radius of the circle through the three points (``theta_i``
    is the turning angle). Evaluated in the second form, which is accurate for
    nearly straight triples. Collinear triples give 0 -- including a full
    reversal (theta = 180 deg), which Menger curvature cannot see; the turn
    count flags those. Repeated points are merged first.

    Returns
    -------
    (max(0, n - 2),) ndarray
        n = number of distinct consecutive waypoints.
    """
    p = _distinct(as_path(path))
    if len(p) < 3:
        return np.zeros(0)
    seg = np.diff(p, axis=0)
    theta = _unit_angle(seg[:-1], seg[1:])
    chord = np.linalg.norm(p[2:] - p[:-2], axis=1)
    out = np.zeros(len(chord))
    ok = chord > DUPLICATE_TOLERANCE
    out[ok] = 2.0 * np.sin(theta[ok]) / chord[ok]
    return np.maximum(out, 0.0)


def curvature(path) -> float:
    """Mean Menger curvature [1/m] over interior distinct waypoints (Table 1).

    0.0 when the path has fewer than 3 distinct waypoints. Points sampled on a
    circular arc of radius R give exactly 1/R; a right angle with legs s
    gives sqrt(2)/s.
    """
    k = menger_curvatures(path)
    return float(k.mean()) if k.size else 0.0


def max_curvature(path) -> float:
    """Largest Menger curvature [1/m] over interior distinct waypoints; 0.0 if none."""
    k = menger_curvatures(path)
    return float(k.max()) if k.size else 0.0


def jerk(path, speed: float = NOMINAL_SPEED) -> float:
    """Mean jerk magnitude [m/s^3] of the path traversed at constant speed.

    Time parametrisation: the distinct waypoints are reached at
    ``t_i = s_i / v`` (``s_i`` cumulative arc length, ``v`` = *speed*).
    Non-uniform finite differences then give

    * velocity on segment k: ``u_k = (p_{k+1} - p_k) / dt_k``, ``dt_k = l_k / v``;
    * acceleration at interior waypoint i: ``a_i = (u_i - u_{i-1}) / ((dt_{i-1} + dt_i) / 2)``;
    * jerk on segment i between interior waypoints i, i+1: ``j_i = (a_{i+1} - a_i) / dt_i``.

    The result is the time-weighted mean
    ``J = sum_i |j_i| dt_i / sum_i dt_i = sum_i |a_{i+1} - a_i| / sum_i dt_i``
    (equal to the plain mean of ``|j_i|`` for uniform spacing, and not
    dominated by a single very short segment otherwise).

    Known answers: a straight line gives 0; points equally spaced on a
    circular arc of radius R give exactly ``v^3 / R^2`` (the continuous
    value), since ``|a_i| = v^2 / R`` and it rotates by the step angle.

    Parameters
    ----------
    path : (N, d) array_like
        Waypoints [m].
    speed : float, default NOMINAL_SPEED (1 m/s)
        Constant speed v [m/s], > 0. Jerk scales as v^3.

    Returns
    -------
    float
        Mean |jerk| [m/s^3]; 0.0 with fewer than 4 distinct waypoints (at
        least two accelerations are needed; nothing is assumed about motion
        before the start or after the goal).
    """
    v = _positive(speed, "speed")
    p = _distinct(as_path(path))
    if len(p) < 4:
        return 0.0
    seg = np.diff(p, axis=0)
    dt = np.linalg.norm(seg, axis=1) / v
    vel = seg / dt[:, None]
    acc = np.diff(vel, axis=0) / ((dt[:-1] + dt[1:]) / 2.0)[:, None]
    dacc = np.linalg.norm(np.diff(acc, axis=0), axis=1)
    return float(dacc.sum() / dt[1:-1].sum())


# --------------------------------------------------------------------------
# Collision risk, safety score, validity
# --------------------------------------------------------------------------


def _risk_from_clearance(c: np.ndarray, weights: np.ndarray, risk_distance: float) -> float:
    if c.size == 0:
        return 0.0
    r = np.clip(1.0 - c / risk_distance, 0.0, 1.0)  # +inf clearance -> 0
    return float(np.clip(_weighted_mean(r, weights), 0.0, 1.0))


def _safety_from_min(cmin: float, safe_distance: float) -> float:
    return float(np.clip(cmin / safe_distance, 0.0, 1.0))


def collision_risk(
    path, clearance_fn: ClearanceFn, resolution: float, risk_distance: float = RISK_DISTANCE
) -> float:
    """Collision-risk index in [0, 1] (Table 3), 0 = no obstacle within reach.

    .. math:: R = \\frac{1}{L} \\int_0^L \\max\\!\\Big(0,\\; 1 - \\frac{c(s)}{d_r}\\Big) ds, \\quad \\text{clipped to } [0, 1]

    A linear proximity-risk field (1 at contact or inside an obstacle, 0 at
    clearance ``>= d_r``), averaged over arc length by the trapezoid rule on
    the samples. For a zero-length path it is the plain mean over samples;
    0.0 for an empty path.

    Parameters
    ----------
    path, clearance_fn, resolution
        As in :func:`clearance_profile`.
    risk_distance : float, default RISK_DISTANCE (2 m)
        ``d_r`` [m], > 0: clearance beyond which a point carries no risk.
    """
    d = _positive(risk_distance, "risk_distance")
    pts, _, c = clearance_profile(path, clearance_fn, resolution)
    return _risk_from_clearance(c, _arc_weights(pts), d)


def safety_score(
    path, clearance_fn: ClearanceFn, resolution: float, safe_distance: float = SAFE_DISTANCE
) -> float:
    """Clearance-based safety score in [0, 1] (Table 4), 1 = very safe.

    .. math:: S = \\min\\!\\Big(1,\\; \\max\\!\\Big(0,\\; \\frac{c_{min}}{d_s}\\Big)\\Big)

    1 when the robot keeps at least ``d_s`` from every obstacle along the
    whole sampled path, 0 at contact or penetration, linear in between. 1.0
    for an empty path (``c_min = +inf``).

    Parameters
    ----------
    path, clearance_fn, resolution
        As in :func:`clearance_profile`.
    safe_distance : float, default SAFE_DISTANCE (0.5 m)
        ``d_s`` [m], > 0.
    """
    d = _positive(safe_distance, "safe_distance")
    return _safety_from_min(min_clearance(path, clearance_fn, resolution), d)


def is_valid_path(path, clearance_fn: ClearanceFn, resolution: float) -> bool:
    """True when every sample has clearance > 0 (no contact, no penetration).

    False for an empty path (it connects nothing).
    """
    _, _, c = clearance_profile(path, clearance_fn, resolution)
    return bool(c.size > 0 and c.min() > 0.0)


# --------------------------------------------------------------------------
# Band classifiers (Tables 1-4)
# --------------------------------------------------------------------------


def _measure(x, name: str) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {x!r}") from None
    if np.isnan(v):
        raise ValueError(f"{name} must not be NaN")
    return v


def classify_curvature(k: float) -> str:
    """Table 1 label of a curvature value k [1/m].

    ``k <= ZERO_CURVATURE_TOLERANCE`` zero; ``k < 0.1`` small; ``0.1 <= k <= 1``
    moderate; ``k > 1`` high; ``k = +inf`` infinite. (Table 1 prints the small
    band as ``0 < k < 1``, overlapping the moderate band ``0.1 <= k <= 1``; we
    read it as ``0 < k < 0.1``.)

    Raises
    ------
    ValueError
        For NaN or k < 0.
    """
    k = _measure(k, "curvature")
    if k < 0:
        raise ValueError(f"curvature must be >= 0, got {k}")
    if k <= ZERO_CURVATURE_TOLERANCE:
        return CURVATURE_LABELS[0]
    if k < 0.1:
        return CURVATURE_LABELS[1]
    if k <= 1.0:
        return CURVATURE_LABELS[2]
    if np.isfinite(k):
        return CURVATURE_LABELS[3]
    return CURVATURE_LABELS[4]


def classify_jerk(j: float) -> str:
    """Table 2 label of a jerk value j [m/s^3].

    ``[0, 1]`` low, ``(1, 5]`` moderate, ``(5, 20]`` high, ``> 20`` very high
    (shared band edges go to the lower band, matching the table's "> 20").

    Raises
    ------
    ValueError
        For NaN or j < 0.
    """
    j = _measure(j, "jerk")
    if j < 0:
        raise ValueError(f"jerk must be >= 0, got {j}")
    if j <= 1.0:
        return JERK_LABELS[0]
    if j <= 5.0:
        return JERK_LABELS[1]
    if j <= 20.0:
        return JERK_LABELS[2]
    return JERK_LABELS[3]


def classify_collision_risk(r: float) -> str:
    """Table 3 label of a collision risk r in [0, 1].

    ``[0, 0.1)`` very low, ``[0.1, 0.4)`` low, ``[0.4, 0.7)`` moderate,
    ``[0.7, 1]`` high. The table prints the first band as "0.0 - 0.9" (a
    misprint for 0.0 - 0.09) and leaves gaps 0.09..0.1, 0.39..0.4, 0.69..0.7;
    the half-open bands fill them.

    Raises
    ------
    ValueError
        For NaN or r outside [0, 1].
    """
    r = _measure(r, "collision risk")
    if not 0.0 <= r <= 1.0:
        raise ValueError(f"collision risk must be in [0, 1], got {r}")
    if r < 0.1:
        return COLLISION_RISK_LABELS[0]
    if r < 0.4:
        return COLLISION_RISK_LABELS[1]
    if r < 0.7:
        return COLLISION_RISK_LABELS[2]
    return COLLISION_RISK_LABELS[3]


def classify_safety_score(s: float) -> str:
    """Table 4 label of a safety score s in [0, 1].

    ``s > 0.9`` very/highly safe ("1, close to 1"), ``0.7 <= s <= 0.9``
    generally safe, ``0.4 <= s < 0.7`` marginally safe, ``s < 0.4`` unsafe.

    Raises
    ------
    ValueError
        For NaN or s outside [0, 1].
    """
    s = _measure(s, "safety score")
    if not 0.0 <= s <= 1.0:
        raise ValueError(f"safety score must be in [0, 1], got {s}")
    if s > 0.9:
        return SAFETY_SCORE_LABELS[0]
    if s >= 0.7:
        return SAFETY_SCORE_LABELS[1]
    if s >= 0.4:
        return SAFETY_SCORE_LABELS[2]
    return SAFETY_SCORE_LABELS[3]


# --------------------------------------------------------------------------
# All measures at once
# --------------------------------------------------------------------------


def path_measures(
    path,
    clearance_fn: ClearanceFn,
    resolution: float,
    *,
    speed: float = NOMINAL_SPEED,
    tolerance_deg: float = TURN_TOLERANCE_DEG,
    risk_distance: float = RISK_DISTANCE,
    safe_distance: float = SAFE_DISTANCE,
    exact_min: Callable[[np.ndarray, np.ndarray], float] | None = None,
    exact_min_clearance: float | None = None,
) -> dict:
    """All measures of one path, sampling clearance once.

    ``exact_min(points, clearance) -> float``, optional, recomputes the
    minimum clearance over the samples when ``clearance_fn`` is a fast
    stand-in for a slower exact one (e.g. planar formulas for FCL): the mean
    and the risk use ``clearance_fn``, the minimum, safety score and
    ``valid`` use ``exact_min``.

    ``exact_min_clearance`` [m], optional, is the path's minimum clearance
    when the caller knows it exactly (over every point of every segment, e.g.
    :meth:`kns_ompl.collision.World.path_check`); it then replaces the sampled
    minimum (and ``exact_min``) for ``min_clearance``, ``safety_score`` and
    ``valid``.

    Returns
    -------
    dict
        Plain Python scalars under stable keys: ``length`` [m] (float),
        ``waypoints`` (int), ``turns`` (int), ``curvature`` [1/m],
        ``max_curvature`` [1/m], ``jerk`` [m/s^3], ``min_clearance`` [m],
        ``mean_clearance`` [m], ``collision_risk`` [0-1], ``safety_score``
        [0-1] (floats) and ``valid`` (bool). Never NaN; the clearances are
        ``+inf`` only for an empty path or an obstacle-free ``clearance_fn``.
    """
    p = as_path(path)
    pts = sample_path(p, resolution)
    c = _eval_clearance(pts, clearance_fn)
    clearance = clearance_summary(c, _arc_weights(pts), risk_distance=risk_distance, safe_distance=safe_distance,
                                  exact_min=(lambda cc: exact_min(pts, cc)) if exact_min is not None else None,
                                  min_clearance=exact_min_clearance)
    return {"length": path_length(p), "waypoints": waypoint_count(p),
            **shape_measures(p, speed=speed, tolerance_deg=tolerance_deg), **clearance,
            "valid": bool(c.size > 0 and clearance["min_clearance"] > 0.0)}


def shape_measures(path, *, speed: float = NOMINAL_SPEED, tolerance_deg: float = TURN_TOLERANCE_DEG) -> dict:
    """The Euclidean shape measures of a path: ``turns``, ``curvature``, ``max_curvature`` [1/m], ``jerk`` [m/s^3].

    ``path`` is an (N, d) array, d >= 2 (for a state path, its position
    part). Same values as in :func:`path_measures`.
    """
    p = as_path(path)
    tol = _nonnegative(tolerance_deg, "tolerance_deg")
    v = _positive(speed, "speed")
    kappa = menger_curvatures(p)
    return {"turns": count_turns(p, tol), "curvature": float(kappa.mean()) if kappa.size else 0.0,
            "max_curvature": float(kappa.max()) if kappa.size else 0.0, "jerk": jerk(p, v)}


def clearance_summary(clearance, weights=None, *, risk_distance: float = RISK_DISTANCE,
                      safe_distance: float = SAFE_DISTANCE, exact_min: Callable | None = None,
                      min_clearance: float | None = None) -> dict:
    """Clearance measures of sampled clearances: min and mean clearance [m], collision risk, safety score.

    Parameters
    ----------
    clearance : (M,) array_like [m]
        Clearance of the M samples of a path.
    weights : (M,) array_like, optional
        Weights of the samples in the mean and the risk (default uniform).
    exact_min : callable, optional
        ``exact_min(clearance) -> float`` replaces the minimum (and so the
        safety score) when there are samples, see :func:`path_measures`.
    min_clearance : float, optional
        The exact minimum [m], when known; replaces both (``exact_min_clearance``
        of :func:`path_measures`).

    Returns
    -------
    dict
        As in :func:`path_measures`; ``+inf`` clearances and a risk of 0 for
        no samples.
    """
    c = np.asarray(clearance, dtype=float).ravel()
    dr = _positive(risk_distance, "risk_distance")
    ds = _positive(safe_distance, "safe_distance")
    w = np.ones(c.size) if weights is None else np.asarray(weights, dtype=float)
    cmin = float(c.min()) if c.size else float("inf")
    if min_clearance is not None:
        cmin = float(min_clearance)
    elif exact_min is not None and c.size:
        cmin = float(exact_min(c))
    return {"min_clearance": cmin, "mean_clearance": _weighted_mean(c, w) if c.size else float("inf"),
            "collision_risk": _risk_from_clearance(c, w, dr), "safety_score": _safety_from_min(cmin, ds)}

"""KNS (Kenneth-Nnanna-Saleh) waypoint reduction: pure-array kernel.

Implements section 3.1 / Pseudocode 2 of the paper: one pass over the
*original* path; every interior waypoint ``P_i`` is kept or dropped by
comparing its turning angle with a threshold; the first and last waypoints
are always kept.

Turning angle (paper eq. 7-10), for interior waypoint ``P_i``::

    u = P_a - P_i,   v = P_i - P_b
    theta_i = arccos(clip(u.v / sqrt(|u|^2 |v|^2), -1, 1))     [deg]

where ``P_a`` / ``P_b`` are the nearest waypoints before / after ``P_i``
that differ from it (``a = i-1`` and ``b = i+1`` unless waypoints repeat),
so a straight continuation gives 0 deg and a U-turn 180 deg, and a corner
keeps its angle when its vertex is repeated.  (The
denominator is evaluated as one square root of the product, which makes
straight and reversed diagonal grid steps exactly 0 and 180 deg.  A 45 deg
grid turn still evaluates to 45.00000000000001 deg and 90/135 deg turns to
exactly 90.0/135.0, so a threshold of exactly 45 puts 45 deg turns on the
"greater" side.)

The paper contradicts itself on the keep/drop direction, so both readings
are offered (see :data:`RULES`):

``"pseudocode"`` (default, Pseudocode 2)
    keep ``P_i`` iff ``theta_i <= threshold``.
``"text"`` (section 3.1 prose)
    drop ``P_i`` iff ``theta_i <= threshold``, i.e. keep iff
    ``theta_i > threshold``.

Implementations
---------------
``_kns_mask_numpy``
    Vectorised numpy reference using ``arccos`` exactly as eq. 10.
``_kns_mask_jit``
    Compiled single pass (numba, see :mod:`._jit`) that classifies each
    waypoint without arccos/sqrt/division by comparing ``c|c|`` with
    ``cos(t)|cos(t)|`` (see the comment block above ``_kns_classify_2d``);
    waypoints whose cosine lies within ``_COS_BAND`` of ``cos(t)`` (and
    those next to a repeated waypoint, and extreme ones) get their cosine
    recomputed bit-identically to the reference and are decided by the
    reference ``arccos`` expression, so the mask is *exactly* the reference
    mask.
:func:`kns_mask` dispatches to the compiled loop when numba is available
and not disabled (``KNS_OMPL_DISABLE_JIT=1``), else to the numpy reference.

Degenerate and extreme inputs
-----------------------------
* ``N <= 2``: nothing interior, every waypoint is kept.
* Repeated waypoints (zero-length steps) are skipped: every copy of a
  repeated waypoint gets the angle between its nearest distinct neighbours.
  Only a waypoint with no distinct neighbour on one side (a repeat of the
  first or last waypoint, or an all-equal path) gets 0 deg (no turn): kept
  under ``"pseudocode"``, dropped under ``"text"``.
* Steps so short that ``|u|^2 |v|^2`` underflows below the smallest normal
  float (``|u| |v|`` below ~1e-154) are handled like overflow below: the
  path is rescaled by a power of two and recomputed.  (Only if the rescaled
  product is still exactly 0, for paths mixing ~1e-160 steps with ~1e150
  coordinates, does such a waypoint get 0 deg.)
* Non-finite coordinates raise ``ValueError`` naming the first offending
  waypoint index.
* Steps so long that ``|u|^2 |v|^2`` overflows (``|u| |v|`` above ~1e154)
  are handled by rescaling a private copy of the whole path by an exact
  power of two (angles are scale invariant) and recomputing, so no NaN is
  ever produced.
"""

from __future__ import annotations

import contextlib
import math
from typing import Any

import numpy as np

from ._jit import USE_JIT, jit

__all__ = [
    "DEFAULT_THRESHOLD_DEG",
    "RULES",
    "THRESHOLD_RANGE_DEG",
    "turning_angles",
    "kns_mask",
    "kns_indices",
    "kns_mask_iterated",
]

# --------------------------------------------------------------------------
# Constants
# --------------------------------------------------------------------------
#: Default angle threshold [deg].  The paper gives no value; 30 deg is this
#: library's choice.
DEFAULT_THRESHOLD_DEG = 30.0
#: Valid threshold range [deg] (closed interval).
THRESHOLD_RANGE_DEG = (0.0, 180.0)
#: Valid names of the keep/drop rule.
RULES = ("pseudocode", "text")
#: Half-width of the cosine band [-] (cosine is dimensionless) around
#: cos(threshold) inside which the fast path defers to the arccos reference.
#: The reference's own rounding moves its boundary by < ~2e-15, so 1e-12 is a
#: wide safety margin while catching almost no elements of real paths.
_COS_BAND = 1e-12
#: Target binary exponent of max |coordinate| after rescaling [-]:
#: 2**240 keeps |u|^2 |v|^2 (< d^2 * 2**964) finite for any d < 2**29.
_RESCALE_EXP = 240
#: Smallest positive normal float64 [length^4]: on a first attempt a product
#: |u|^2 |v|^2 below it (underflow, or subnormal with lost precision) makes
#: the kernel rescale the path.
_TINY = float(np.finfo(np.float64).tiny)


# --------------------------------------------------------------------------
# Validation helpers (shared with the RDP kernel)
# --------------------------------------------------------------------------
def _as_path(path: Any) -> np.ndarray:
    """Return ``path`` as a C-contiguous float64 ``(N, d)`` array, ``d >= 2``.

    The input is never modified; a copy is made only when the dtype or
    memory layout requires it.  Finiteness is *not* checked here.

    Raises
    ------
    ValueError
        If the array is not 2-D, has fewer than 2 columns or is not real.
    """
    arr = np.asarray(path)
    if arr.ndim != 2:
        raise ValueError(
            f"path must be a 2-D array of shape (N, d); got ndim={arr.ndim}"
        )
    if arr.shape[1] < 2:
        raise ValueError(
            f"path must have d >= 2 coordinates per waypoint; got d={arr.shape[1]}"
        )
    if arr.dtype.kind not in "biuf":
        raise ValueError(f"path must be real-valued; got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def _first_nonfinite_numpy(p: np.ndarray) -> int:
    """Index of the first waypoint with a NaN/inf coordinate, or -1."""
    if p.size == 0 or (math.isfinite(p.max()) and math.isfinite(p.min())):
        return -1  # max/min propagate NaN and expose +-inf, no temporaries
    ok = np.isfinite(p).all(axis=1)
    if ok.all():
        return -1
    return int(np.argmin(ok))


def _raise_nonfinite(index: int) -> None:
    raise ValueError(f"path waypoint {index} has a non-finite coordinate")


def _check_threshold(threshold_deg: Any) -> float:
    try:
        t = float(threshold_deg)
    except (TypeError, ValueError):
        raise ValueError(
            f"threshold_deg must be a real number; got {threshold_deg!r}"
        ) from None
    lo, hi = THRESHOLD_RANGE_DEG
    if not (math.isfinite(t) and lo <= t <= hi):
        raise ValueError(
            f"threshold_deg must be finite and in [{lo}, {hi}] deg; got {t!r}"
        )
    return t


def _check_rule(rule: Any) -> bool:
    """Validate ``rule``; return ``True`` for ``"text"`` (inverted keep)."""
    if rule not in RULES:
        raise ValueError(
            f"unknown KNS rule {rule!r}; valid rules are {', '.join(map(repr, RULES))}"
        )
    return rule == "text"


def _rescaled(p: np.ndarray) -> np.ndarray:
    """Copy of ``p`` scaled by a power of two so max |coord| ~ 2**240.

    ``np.ldexp`` is exact for any exponent (also from subnormal inputs).
    """
    m = float(np.max(np.abs(p)))
    _, e = math.frexp(m)
    return np.ldexp(p, _RESCALE_EXP - e)


# --------------------------------------------------------------------------
# Numpy reference
# --------------------------------------------------------------------------
def _cosines_numpy(p: np.ndarray, strict: bool = True):
    """Cosines of the turning angles, reference arithmetic.

    Parameters
    ----------
    p : (N, d) float64 ndarray, N >= 3, finite.
    strict : bool, default True
        First attempt: report ``retry`` on overflow *and* underflow.  On the
        second attempt (rescaled path) ``False``: a product ``|u|^2 |v|^2``
        that is still 0 gives 0 deg.

    Returns
    -------
    c : (N-2,) float64 ndarray
        ``u.v / sqrt(|u|^2 |v|^2)``, unclipped, with ``u`` / ``v`` the steps
        to the nearest distinct neighbours; 1.0 where ``zero_angle``.  (One
        square root of the product, so e.g. a straight diagonal grid step
        gives exactly 1.0.)
    zero_angle : (N-2,) bool ndarray
        No distinct neighbour on one side, or ``sqrt(|u|^2 |v|^2) == 0``.
    retry : bool
        ``strict`` and some waypoint with distinct neighbours on both sides
        has a non-finite ``u.v`` or ``|u|^2 |v|^2``, or one below ``_TINY``
        (result unusable: rescale and call again with ``strict=False``).
    """
    with np.errstate(all="ignore"):  # overflow/underflow are detected and handled
        # Step vectors D_j = P_{j+1} - P_j, column by column (contiguous).
        # With a / b the last / first non-zero step before / after P_i,
        # u_i = -D_a and v_i = -D_b exactly, so u.v = D_a.D_b and
        # |u|^2 = |D_a|^2 bit for bit (negation is exact).
        cols = [np.diff(p[:, k]) for k in range(p.shape[1])]
        sq = cols[0] * cols[0]
        nonzero = cols[0] != 0.0
        for dk in cols[1:]:  # explicit column order, mirrored by the loops
            sq += dk * dk
            nonzero |= dk != 0.0
        if nonzero.all():  # no repeated waypoint: a = i-1, b = i
            a, b, both = slice(None, -1), slice(1, None), np.True_
        else:  # forward / backward fill of the last / next non-zero step
            m = nonzero.shape[0]
            steps = np.arange(m)
            last = np.maximum.accumulate(np.where(nonzero, steps, -1))[:-1]
            first = np.minimum.accumulate(np.where(nonzero, steps, m)[::-1])[::-1][1:]
            both = (last >= 0) & (first < m)
            a, b = np.where(both, last, 0), np.where(both, first, 0)
        dot = cols[0][a] * cols[0][b]
        for dk in cols[1:]:
            dot += dk[a] * dk[b]
        r = sq[a] * sq[b]
        bad = ~(np.isfinite(dot) & (r >= _TINY) & (r < math.inf))
        retry = bool(strict and (bad & both).any())
        den = np.sqrt(r)
        zero_angle = (den == 0.0) | ~both
        c = np.divide(dot, den, out=np.ones_like(dot), where=~zero_angle)
    return c, zero_angle, retry


def _theta_deg_from_cos(c: np.ndarray) -> np.ndarray:
    """Reference angle [deg] from cosines (eq. 10, cosine clipped to [-1, 1])."""
    return np.degrees(np.arccos(np.clip(c, -1.0, 1.0)))


def _turning_angles_checked(p: np.ndarray) -> np.ndarray:
    """Turning angles [deg] of a validated, finite ``(N, d)`` path."""
    if p.shape[0] < 3:
        return np.zeros(0, dtype=np.float64)
    c, zero_angle, retry = _cosines_numpy(p)
    if retry:
        c, zero_angle, _ = _cosines_numpy(_rescaled(p), strict=False)
    theta = _theta_deg_from_cos(c)
    theta[zero_angle] = 0.0
    return theta


def turning_angles(path: Any) -> np.ndarray:
    """Turning angle at every interior waypoint (paper eq. 7-10).

    Parameters
    ----------
    path : array_like, shape (N, d), d >= 2
        Waypoints [any length unit]; not modified.

    Returns
    -------
    (max(N-2, 0),) float64 ndarray
        ``theta[i-1]`` is the angle [deg] at waypoint ``i`` between
        ``u = P_a - P_i`` and ``v = P_i - P_b``, ``P_a`` / ``P_b`` the
        nearest waypoints before / after it that differ from ``P_i``: 0 for
        a straight continuation, 90 for a right angle, 180 for a U-turn.
        The cosine is clipped to [-1, 1]; a waypoint with no distinct
        neighbour on one side gives 0.  Never NaN.

    Raises
    ------
    ValueError
        Bad shape/dtype, or a non-finite coordinate (message names the first
        offending waypoint index).
    """
    p = _as_path(path)
    bad = _first_nonfinite_numpy(p)
    if bad >= 0:
        _raise_nonfinite(bad)
    return _turning_angles_checked(p)


def _kns_mask_numpy(
    path: Any, threshold_deg: float = DEFAULT_THRESHOLD_DEG, rule: str = "pseudocode"
) -> np.ndarray:
    """Pure-numpy reference implementation of :func:`kns_mask`."""
    p = _as_path(path)
    t = _check_threshold(threshold_deg)
    text = _check_rule(rule)
    bad = _first_nonfinite_numpy(p)
    if bad >= 0:
        _raise_nonfinite(bad)
    n = p.shape[0]
    mask = np.ones(n, dtype=bool)
    if n < 3:
        return mask
    le = _turning_angles_checked(p) <= t
    mask[1:-1] = ~le if text else le
    return mask


# --------------------------------------------------------------------------
# Compiled single pass
# --------------------------------------------------------------------------
# The compiled path never evaluates arccos (nor sqrt/division) for most
# waypoints.  With g = dot*|dot| and r = |u|^2 |v|^2 (so g/r = c|c|, monotone
# in the cosine c), waypoint i is classified in one vectorisable pass:
#   g > h_hi*r  ->  c > cos(t) + band  ->  theta < t   (definitely "le")
#   g < h_lo*r  ->  c < cos(t) - band  ->  theta > t   (definitely "gt")
#   otherwise (or r outside [_R_MIN, _R_MAX]: a repeated neighbour (r = 0),
#   tiny, huge, non-finite)  ->  "ambiguous": its cosine is recomputed with
#   exactly the reference operations, between its nearest distinct
#   neighbours, and decided by the reference arccos expression.
# The pass compares the immediate neighbours only (branch-free, so it
# vectorises); that is the reference definition wherever neither adjacent
# step is zero, and every waypoint next to a zero step has r = 0.
# The rounding errors of g and r (a few ulp) are far below the band, so the
# definite decisions agree with the reference by a wide margin.

#: Range [length^4] of r = |u|^2 |v|^2 in which g and h*r are normal floats
#: with full relative precision; outside it the waypoint is re-checked.
_R_MIN = 1e-250
_R_MAX = 1e250
# Codes written by the classification pass (uint8, later viewed as bool).
_AMBIGUOUS = 2


def _quiet_fallback():
    """Silence float warnings only when the loops run as plain Python."""
    return contextlib.nullcontext() if USE_JIT else np.errstate(all="ignore")


@jit
def _kns_classify_2d(x, h_lo, h_hi, text, out):  # pragma: no cover - jitted
    """Classify interior waypoints of a flattened (N, 2) path; see above.

    Writes ``out[i]`` in {0, 1, 2} (drop, keep, ambiguous) for interior i
    and returns the number of ambiguous waypoints.
    """
    n = x.shape[0] // 2
    n_amb = 0
    for i in range(1, n - 1):
        j = 2 * i
        ux = x[j - 2] - x[j]
        uy = x[j - 1] - x[j + 1]
        vx = x[j] - x[j + 2]
        vy = x[j + 1] - x[j + 3]
        dot = ux * vx + uy * vy
        r = (ux * ux + uy * uy) * (vx * vx + vy * vy)
        g = dot * abs(dot)
        ok = (r > _R_MIN) & (r < _R_MAX)
        le = ok & (g > h_hi * r)
        gt = ok & (g < h_lo * r)
        definite = le | gt
        out[i] = np.uint8(le ^ text) if definite else np.uint8(_AMBIGUOUS)
        n_amb += 1 - definite
    return n_amb


@jit
def _kns_classify_nd(x, d, h_lo, h_hi, text, out):  # pragma: no cover - jitted
    """Same as ``_kns_classify_2d`` for a flattened (N, d) path, any d."""
    n = x.shape[0] // d
    n_amb = 0
    for i in range(1, n - 1):
        j = d * i
        u = x[j - d] - x[j]
        v = x[j] - x[j + d]
        dot = u * v
        nu2 = u * u
        nv2 = v * v
        for k in range(1, d):
            u = x[j - d + k] - x[j + k]
            v = x[j + k] - x[j + d + k]
            dot += u * v
            nu2 += u * u
            nv2 += v * v
        r = nu2 * nv2
        g = dot * abs(dot)
        ok = (r > _R_MIN) & (r < _R_MAX)
        le = ok & (g > h_hi * r)
        gt = ok & (g < h_lo * r)
        definite = le | gt
        out[i] = np.uint8(le ^ text) if definite else np.uint8(_AMBIGUOUS)
        n_amb += 1 - definite
    return n_amb


@jit
def _same_waypoint(x, d, j):  # pragma: no cover - jitted
    """True when the step from waypoint ``j`` to ``j + 1`` is zero."""
    for k in range(d * j, d * j + d):
        if x[k + d] - x[k] != 0.0:
            return False
    return True


@jit
def _kns_exact_cos(x, d, idx, c_out, strict):  # pragma: no cover - jitted
    """Reference cosines (bit-identical to ``_cosines_numpy``) at ``idx``.

    ``idx`` (increasing) are waypoint indices of a flattened (N, d) path.
    Each waypoint is measured to its nearest distinct neighbours; all
    copies of a repeated waypoint form one run, found once (O(N) in total).
    Writes 1.0 where there is no distinct neighbour on one side (or, with
    ``strict`` false, where ``|u|^2 |v|^2`` is 0).  Returns False as soon as
    a non-finite coordinate next to an ``idx`` waypoint, a non-finite
    intermediate (overflow) or, with ``strict``, a product below ``_TINY``
    (underflow) is met.
    """
    n = x.shape[0] // d
    run_end = -1
    c = 1.0
    for m in range(idx.shape[0]):
        i = idx[m]
        for k in range(d * (i - 1), d * (i + 2)):
            if not abs(x[k]) < math.inf:
                return False
        if i > run_end:  # a new run: its bounds and its cosine
            lo = i
            while lo > 0 and _same_waypoint(x, d, lo - 1):
                lo -= 1
            run_end = i
            while run_end < n - 1 and _same_waypoint(x, d, run_end):
                run_end += 1
            c = 1.0
            if lo > 0 and run_end < n - 1:
                ja = d * (lo - 1)  # step D_a = P_lo - P_{lo-1}
                jb = d * run_end  # step D_b = P_{run_end+1} - P_run_end
                ua = x[ja + d] - x[ja]
                vb = x[jb + d] - x[jb]
                dot = ua * vb
                nu2 = ua * ua
                nv2 = vb * vb
                for k in range(1, d):
                    ua = x[ja + d + k] - x[ja + k]
                    vb = x[jb + d + k] - x[jb + k]
                    dot += ua * vb
                    nu2 += ua * ua
                    nv2 += vb * vb
                r = nu2 * nv2
                if not (abs(dot) < math.inf and r < math.inf):
                    return False
                if strict and r < _TINY:
                    return False
                den = math.sqrt(r)
                if den != 0.0:
                    c = dot / den
        c_out[m] = c
    return True


def _kns_mask_jit(
    path: Any, threshold_deg: float = DEFAULT_THRESHOLD_DEG, rule: str = "pseudocode"
) -> np.ndarray:
    """Compiled implementation of :func:`kns_mask` (same result, faster).

    Without numba the same loops run as plain Python (slow, still correct).
    """
    p = _as_path(path)
    t = _check_threshold(threshold_deg)
    text = _check_rule(rule)
    n, d = p.shape
    if n < 3:
        bad = _first_nonfinite_numpy(p)
        if bad >= 0:
            _raise_nonfinite(bad)
        return np.ones(n, dtype=bool)
    c_t = math.cos(math.radians(t))
    c_lo, c_hi = c_t - _COS_BAND, c_t + _COS_BAND
    h_lo, h_hi = c_lo * abs(c_lo), c_hi * abs(c_hi)
    for attempt in range(2):
        x = p.reshape(-1)
        out = np.empty(n, dtype=np.uint8)
        with _quiet_fallback():
            if d == 2:
                n_amb = _kns_classify_2d(x, h_lo, h_hi, text, out)
            else:
                n_amb = _kns_classify_nd(x, d, h_lo, h_hi, text, out)
        out[0] = out[n - 1] = 1
        if n_amb == 0:
            break
        idx = np.flatnonzero(out == _AMBIGUOUS)
        c = np.empty(idx.shape[0], dtype=np.float64)
        with _quiet_fallback():
            finite = _kns_exact_cos(x, d, idx, c, attempt == 0)
        if finite:
            le = _theta_deg_from_cos(c) <= t
            out[idx] = ~le if text else le
            break
        bad = _first_nonfinite_numpy(p)
        if bad >= 0:
            _raise_nonfinite(bad)
        p = _rescaled(p)  # over/underflow: same rescaling as the reference
    return out.view(np.bool_)


# --------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------
def kns_mask(
    path: Any, threshold_deg: float = DEFAULT_THRESHOLD_DEG, rule: str = "pseudocode"
) -> np.ndarray:
    """Boolean keep-mask of the KNS waypoint reduction (one pass).

    Parameters
    ----------
    path : array_like, shape (N, d), d >= 2
        Waypoints [any length unit]; not modified.
    threshold_deg : float, default ``DEFAULT_THRESHOLD_DEG`` (30 deg)
        Angle threshold [deg], finite, in [0, 180].  The paper gives no
        value; the default is this library's choice.
    rule : {"pseudocode", "text"}, default "pseudocode"
        ``"pseudocode"`` (Pseudocode 2): keep ``P_i`` iff
        ``theta_i <= threshold``.  ``"text"`` (section 3.1): keep iff
        ``theta_i > threshold``.  ``theta_i`` is :func:`turning_angles` of
        the *input* path (not of the running output).

    Returns
    -------
    (N,) bool ndarray
        ``True`` for kept waypoints; the first and last are always ``True``;
        for ``N <= 2`` all are ``True``.  Identical to the numpy/arccos
        reference, including at angles exactly equal to the threshold
        (where the reference's rounding decides, e.g. a 45 deg grid turn
        evaluates to 45.00000000000001 deg).

    Raises
    ------
    ValueError
        Bad shape/dtype, threshold outside [0, 180] or non-finite, unknown
        rule, or a non-finite coordinate ("path waypoint 17 has a non-finite
        coordinate").
    """
    if USE_JIT:
        return _kns_mask_jit(path, threshold_deg, rule)
    return _kns_mask_numpy(path, threshold_deg, rule)


def kns_indices(
    path: Any, threshold_deg: float = DEFAULT_THRESHOLD_DEG, rule: str = "pseudocode"
) -> np.ndarray:
    """Indices of the waypoints kept by :func:`kns_mask`.

    Returns
    -------
    (M,) intp ndarray
        Strictly increasing; for ``N >= 1`` starts with 0 and ends with
        ``N - 1``.
    """
    return np.flatnonzero(kns_mask(path, threshold_deg, rule))


def kns_mask_iterated(
    path: Any,
    threshold_deg: float = DEFAULT_THRESHOLD_DEG,
    rule: str = "pseudocode",
    passes: int = 1,
) -> np.ndarray:
    """Apply :func:`kns_mask` repeatedly, each pass on the previous output.

    Parameters
    ----------
    path, threshold_deg, rule
        As for :func:`kns_mask`.
    passes : int, >= 1
        Maximum number of passes; stops early once a pass removes nothing.
        ``passes=1`` equals :func:`kns_mask`.

    Returns
    -------
    (N,) bool ndarray
        Keep-mask relative to the original path.
    """
    if isinstance(passes, bool) or not isinstance(passes, (int, np.integer)) or passes < 1:
        raise ValueError(f"passes must be an integer >= 1; got {passes!r}")
    p = _as_path(path)
    keep = np.arange(p.shape[0])
    for _ in range(int(passes)):
        sub = kns_mask(p[keep], threshold_deg, rule)
        if sub.all():
            break
        keep = keep[sub]
    mask = np.zeros(p.shape[0], dtype=bool)
    mask[keep] = True
    return mask

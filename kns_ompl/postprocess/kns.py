"""KNS (Kenneth-Nnanna-Saleh) waypoint reduction as registry entries ``kns`` and ``kns-safe``.

``kns`` is the paper's algorithm (section 3.1, Pseudocode 2): one pass over
the path, every interior waypoint kept or dropped by comparing its turning
angle (eq. 10) with a threshold; the first and last waypoints are always
kept. It knows nothing about obstacles, so its shortcuts may cut through
them (the metrics measure whether they do).

``kns-safe`` drops a waypoint only where the shortcut it creates is a valid
motion, so a valid input path gives a valid output path; it can repeat
(``passes``) and keep a clearance on its shortcuts (``margin``). See
:func:`kns_safe` and ``docs/postprocessors.md``.

The turning angles and the keep rule live in :mod:`._kns_kernel`.
"""

from __future__ import annotations

import numpy as np

from ._checker import PathChecker
from ._kns_kernel import DEFAULT_THRESHOLD_DEG, RULES, THRESHOLD_RANGE_DEG, kns_mask, kns_rows
from ._registry import Param, register

__all__ = ["kns", "kns_safe", "DEFAULT_THRESHOLD_DEG", "RULES"]

_THRESHOLD = Param(DEFAULT_THRESHOLD_DEG, "deg", "threshold on the turning angle (eq. 10); the paper gives no value",
                   minimum=THRESHOLD_RANGE_DEG[0], maximum=THRESHOLD_RANGE_DEG[1])
_RULE = Param("pseudocode", "", "pseudocode: keep a waypoint iff its angle <= threshold (Pseudocode 2); "
              "text: drop it iff its angle <= threshold (section 3.1)", choices=RULES)


@register("kns", description="KNS waypoint reduction, one pass (the paper's algorithm; ignores obstacles)",
          threshold=_THRESHOLD, rule=_RULE)
def kns(path, checker: PathChecker | None = None, threshold: float = DEFAULT_THRESHOLD_DEG,
        rule: str = "pseudocode") -> np.ndarray:
    """Keep the waypoints the KNS rule keeps.

    Parameters
    ----------
    path : (N, d) ndarray [m]
        Finite waypoints, d >= 2; not modified (ValueError naming the first
        non-finite waypoint otherwise).
    checker : PathChecker, optional
        Unused (plain KNS ignores obstacles).
    threshold : float [deg], in [0, 180]
    rule : {"pseudocode", "text"}

    Returns
    -------
    (M, d) ndarray, M <= N
        A new array: the kept rows of ``path``, in order, first and last
        included; paths of 0, 1 or 2 waypoints come back unchanged (copied).
    """
    return kns_rows(path, threshold, rule)


kns.checks_finite = True  # its one pass over the path raises PathError on NaN/inf

@register("kns-safe", needs_checker=True,
          description="KNS that drops a waypoint only where the shortcut is a valid motion (valid in, valid out)",
          threshold=_THRESHOLD, rule=_RULE,
          passes=Param(1, "", "number of passes, each on the previous pass's output; 0 = until a pass drops nothing",
                       minimum=0),
          margin=Param(0.0, "m", "clearance every new shortcut must keep (obstacles grown by margin); "
                       "original segments are kept as they are", minimum=0.0))
def kns_safe(path, checker: PathChecker, threshold: float = DEFAULT_THRESHOLD_DEG, rule: str = "pseudocode",
             passes: int = 1, margin: float = 0.0) -> np.ndarray:
    """KNS with every shortcut checked: a valid input path gives a valid output path.

    One pass walks the interior waypoints in order, keeping ``K``, the last
    kept waypoint (initially the first). Waypoint ``P_i`` is dropped iff KNS
    drops it (angles of this pass's input) *and* the motion ``K -> P_{i+1}``
    is valid; otherwise it is kept and becomes ``K``. Every pair of
    consecutive output waypoints is therefore an input segment or a checked
    shortcut. With ``passes=1`` and no obstacle in the way this is exactly
    :func:`kns`.

    Parameters
    ----------
    path : (N, d) ndarray [m]
        Finite waypoints; not modified.
    checker : PathChecker
        Motion checks (``SpaceInformation.checkMotion`` when the checker
        carries one, else the collision world).
    threshold : float [deg], in [0, 180]
    rule : {"pseudocode", "text"}
    passes : int, >= 0
        Number of passes; 0 repeats until a pass drops nothing (at most N - 2
        passes, since each pass that continues drops a waypoint).
    margin : float [m], >= 0
        Clearance each new shortcut must keep: shortcuts are checked with
        ``checker.inflated(margin)`` (obstacles grown by ``margin``, needs the
        checker's world). It constrains only the shortcuts this function
        creates; input segments closer than ``margin`` are kept as they are.

    Returns
    -------
    (M, d) ndarray, M <= N
        A new array: a subsequence of ``path`` with the same end points, no
        longer than ``path``. Deterministic.
    """
    p = np.asarray(path, dtype=float)
    shortcut = checker.inflated(margin) if margin > 0 else checker
    keep = np.arange(len(p))
    done = 0
    while len(keep) > 2 and (passes == 0 or done < passes):
        sub = _safe_pass(p[keep], kns_mask(p[keep], threshold, rule), shortcut)
        done += 1
        if len(sub) == len(keep):
            break
        keep = keep[sub]
    return p[keep]


def _safe_pass(p: np.ndarray, kns_keep: np.ndarray, checker: PathChecker) -> np.ndarray:
    """Indices of ``p`` kept by one checked pass, given the KNS keep-mask of ``p``."""
    kept = [0]
    for i in range(1, len(p) - 1):
        if kns_keep[i] or not checker.motion_valid(p[kept[-1]], p[i + 1]):
            kept.append(i)
    kept.append(len(p) - 1)
    return np.asarray(kept)

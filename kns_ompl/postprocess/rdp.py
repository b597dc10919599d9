"""Ramer-Douglas-Peucker waypoint reduction as registry entry ``rdp`` (paper section 2.2).

Keeps the end points; splits a sub-path at its interior point farthest from
the chord while that distance exceeds ``epsilon``, and drops every interior
point of a sub-path whose farthest point is within ``epsilon``. Like KNS it
ignores obstacles. The two distance variants, their reference libraries and
the non-recursive kernel are in :mod:`._rdp_kernel`.
"""

from __future__ import annotations

import numpy as np

from ._checker import PathChecker
from ._rdp_kernel import VARIANTS, rdp_rows
from ._registry import Param, register

__all__ = ["rdp", "DEFAULT_EPSILON"]

#: Default distance tolerance [m]: with the "line" variant on the grid-APF
#: paths it reproduces Table 7's RDP column (to 0.02 m on 10 of 12 scenarios).
DEFAULT_EPSILON = 1.0


@register("rdp", description="Ramer-Douglas-Peucker waypoint reduction (ignores obstacles)",
          epsilon=Param(DEFAULT_EPSILON, "m", "distance tolerance: a chord is split iff a point is farther "
                        "than epsilon", minimum=0.0),
          variant=Param("line", "", "line: distance to the infinite line through the chord's end points "
                        "(PyPI rdp); segment: distance to the chord segment (shapely/GEOS)", choices=VARIANTS))
def rdp(path, checker: PathChecker | None = None, epsilon: float = DEFAULT_EPSILON,
        variant: str = "line") -> np.ndarray:
    """Keep the waypoints Ramer-Douglas-Peucker keeps.

    Parameters
    ----------
    path : (N, d) ndarray [m]
        Finite waypoints, d >= 2; not modified.
    checker : PathChecker, optional
        Unused.
    epsilon : float [m], >= 0
    variant : {"line", "segment"}

    Returns
    -------
    (M, d) ndarray, M <= N
        A new array: the kept rows, first and last included; paths of 0, 1
        or 2 waypoints come back unchanged (copied).
    """
    return rdp_rows(path, epsilon, variant)


rdp.checks_finite = True  # its min/max pass raises PathError on NaN/inf

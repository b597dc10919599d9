"""Path post-processors behind one interface: KNS, RDP and OMPL's PathSimplifier operations.

Array interface (plain functions, the input is never modified)::

    from kns_ompl import postprocess
    short = postprocess.apply("kns", path, checker, threshold=30)      # (M, d) ndarray
    name, params = postprocess.parse_spec("rdp:epsilon=1.0")

``PathGeometric`` interface (copy by default; ``in_place=True`` modifies and
returns the given path, as OMPL's ``PathSimplifier`` does)::

    out = postprocess.process_path(path_geometric, "kns-safe", checker, passes=0)

``checker`` is a :class:`PathChecker` (a collision world and, for the OMPL
entries, the problem's ``SpaceInformation``).
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ._checker import PathChecker
from ._registry import ENTRY_POINT_GROUP, Param, PostProcessor, get, names, register

__all__ = [
    "PathChecker", "Param", "PostProcessor", "register", "get", "names", "apply", "parse_spec",
    "process_path", "ENTRY_POINT_GROUP",
]


@register("none", description="the raw path, unchanged")
def _identity(path, checker=None):
    return np.array(path, dtype=float, copy=True)


def parse_spec(spec: str) -> tuple[str, dict]:
    """``"kns:threshold=30,rule=text"`` -> ``("kns", {"threshold": 30, "rule": "text"})``.

    The name must be registered and the parameters known to it (validated).
    """
    from ..cli._common import parse_value

    name, _, rest = str(spec).strip().partition(":")
    pp = get(name.strip())
    params = {}
    for item in filter(None, (s.strip() for s in rest.split(","))):
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"post-processor spec {spec!r}: expected NAME:KEY=VALUE[,KEY=VALUE]")
        params[key.strip()] = parse_value(value.strip())
    pp.resolve(params)
    return pp.name, params


def apply(name: str, path, checker: PathChecker | None = None, **params) -> np.ndarray:
    """Run post-processor ``name`` on an (N, d) waypoint array; returns a new (M, d) array.

    ``name`` may carry parameters (``"rdp:epsilon=0.5"``); keyword ``params``
    override them.
    """
    from ..ompl_adapter import as_waypoints

    if ":" in str(name):
        name, spec_params = parse_spec(name)
        params = {**spec_params, **params}
    pp = get(name)
    values = pp.resolve(params)
    arr = as_waypoints(path)
    if pp.needs_checker and checker is None:
        raise ConfigError(f"post-processor {name} needs a PathChecker (collision world / OMPL problem)")
    out = pp.fn(np.array(arr, copy=True), checker, **values)
    return np.asarray(out, dtype=float)


def process_path(path, name: str, checker: PathChecker, in_place: bool = False, **params):
    """Run post-processor ``name`` on an ``ompl.geometric.PathGeometric``.

    ``checker`` must carry the path's ``SpaceInformation`` (e.g.
    ``PathChecker.from_setup(ss)``); the bindings do not expose it from the
    path. Returns a new ``PathGeometric``; with ``in_place=True`` the given
    path is overwritten and returned.
    """
    from ..ompl_adapter import array_to_path, path_to_array

    si = checker.require_si("process_path") if checker is not None else None
    if si is None:
        raise ConfigError("process_path needs a PathChecker carrying the path's SpaceInformation")
    out = array_to_path(si, apply(name, path_to_array(path), checker, **params))
    if not in_place:
        return out
    path.clear()
    for i in range(out.getStateCount()):
        path.append(out.getState(i))
    return path

"""Exact shortest collision-free path length for a disc robot in 2-D.

The robot is a disc of radius ``robot_radius`` moving among disc obstacles and
axis-aligned box obstacles.  In configuration space (the plane of the robot
centre) every obstacle grows by ``robot_radius + clearance``:

* a disc of radius ``r`` becomes a disc of radius ``r + robot_radius + clearance``;
* a box becomes its Minkowski sum with a disc of radius
  ``robot_radius + clearance``: a rounded rectangle, represented *exactly* as
  the original box, four corner circles and the four offset straight sides.

The shortest path among such convex obstacles is made of straight segments
tangent to the grown obstacles and arcs along their circular boundary parts.
:func:`shortest_path` builds that tangent visibility graph and runs Dijkstra
on it; the answer is exact up to floating-point round-off.
:func:`grid_shortest_length` is an independent brute-force check on a fine
occupancy grid (biased slightly upwards, see its docstring).

Only numpy is needed (scipy is used by the grid check when available).
See ``docs/shortest-path.md`` for the method and its correctness argument.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ShortestPath", "shortest_path", "grid_shortest_length"]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ShortestPath:
    """Result of :func:`shortest_path`.

    Attributes
    ----------
    length : float
        Length of the shortest collision-free path of the robot centre [m];
        ``inf`` when no path exists.
    found : bool
        True when a path exists.
    waypoints : ndarray, shape (M, 2)
        The path [m], from start to goal, with arcs sampled at (at most)
        ``arc_resolution`` spacing; shape (0, 2) when no path exists.
    status : str
        ``"ok"`` or ``"unreachable: ..."`` saying why no path was found.
    """

    length: float
    found: bool
    waypoints: np.ndarray
    status: str = "ok"


# --------------------------------------------------------------------------
# input handling
# --------------------------------------------------------------------------


def _point(p, name: str) -> np.ndarray:
    a = np.asarray(p, dtype=float).reshape(-1)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a finite (2,) point, got {p!r}")
    return a


def _scene(start, goal, discs, boxes, bounds, robot_radius, clearance):
    """Validated inputs of both solvers: start, goal, discs, boxes, bounds and the inflation [m]."""
    inflate = float(robot_radius) + float(clearance)
    if not math.isfinite(inflate) or robot_radius < 0 or inflate < 0:
        raise ValueError("robot_radius must be >= 0 and robot_radius + clearance >= 0")
    return (_point(start, "start"), _point(goal, "goal"), _discs(discs), _boxes(boxes), _bounds(bounds),
            inflate)


def _rows(values, width: int, what: str) -> np.ndarray:
    """A finite (K, width) float array from ``values`` (None or empty -> (0, width))."""
    a = np.asarray(values if values is not None else (), dtype=float)
    if a.size == 0:
        return np.zeros((0, width))
    a = np.atleast_2d(a)
    if a.ndim != 2 or a.shape[1] != width or not np.all(np.isfinite(a)):
        raise ValueError(f"{what}, got shape {a.shape}")
    return a


def _discs(discs) -> np.ndarray:
    a = _rows(discs, 3, "discs must be a finite (K, 3) array of (x, y, radius)")
    if np.any(a[:, 2] < 0):
        raise ValueError("disc radii must be >= 0")
    return a


def _boxes(boxes) -> np.ndarray:
    a = _rows(boxes, 4, "boxes must be a finite (B, 4) array of (xmin, ymin, xmax, ymax)")
    if np.any(a[:, 2] < a[:, 0]) or np.any(a[:, 3] < a[:, 1]):
        raise ValueError("boxes need xmin <= xmax and ymin <= ymax")
    return a


def _bounds(bounds):
    if bounds is None:
        return None
    b = np.asarray(bounds, dtype=float)
    if b.shape != (2, 2) or not np.all(np.isfinite(b)) or np.any(b[1] < b[0]):
        raise ValueError(f"bounds must be ((xmin, ymin), (xmax, ymax)) with min <= max, got {bounds!r}")
    return b


# --------------------------------------------------------------------------
# vectorised geometry
# --------------------------------------------------------------------------


def _sdf_discs(p: np.ndarray, discs: np.ndarray) -> np.ndarray:
    """Signed distance (N, K) from points (N, 2) to discs (K, 3)."""
    d = p[:, None, :] - discs[None, :, :2]
    return np.hypot(d[..., 0], d[..., 1]) - discs[None, :, 2]


def _sdf_boxes(p: np.ndarray, boxes: np.ndarray, r: float) -> np.ndarray:
    """Signed distance (N, B) from points (N, 2) to boxes (B, 4) grown by r."""
    qx = np.maximum(boxes[None, :, 0] - p[:, None, 0], p[:, None, 0] - boxes[None, :, 2])
    qy = np.maximum(boxes[None, :, 1] - p[:, None, 1], p[:, None, 1] - boxes[None, :, 3])
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    inside = np.minimum(np.maximum(qx, qy), 0.0)
    return outside + inside - r


def _seg_point_dist(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Distance (S, K) from points c (K, 2) to segments a->b (S, 2)."""
    d = b - a
    l2 = np.einsum("ij,ij->i", d, d)
    ac = c[None, :, :] - a[:, None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.einsum("skj,sj->sk", ac, d) / l2[:, None]
    t = np.where(l2[:, None] > 0.0, np.clip(t, 0.0, 1.0), 0.0)
    e = ac - t[..., None] * d[:, None, :]
    return np.hypot(e[..., 0], e[..., 1])


def _clip_interval(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Liang-Barsky: parameter interval (tlo, thi), shape (S, B), of the part
    of segments a->b (S, 2) inside the closed boxes [lo, hi] (B, 2); empty
    when tlo > thi."""
    d = b - a
    tlo = np.zeros((a.shape[0], lo.shape[0]))
    thi = np.ones_like(tlo)
    for k in range(2):
        dk = d[:, k][:, None]
        ak = a[:, k][:, None]
        par = np.abs(dk) <= 0.0
        with np.errstate(invalid="ignore", divide="ignore"):
            t1 = (lo[None, :, k] - ak) / dk
            t2 = (hi[None, :, k] - ak) / dk
        inside = (ak >= lo[None, :, k]) & (ak <= hi[None, :, k])
        t_in = np.where(par, np.where(inside, 0.0, np.inf), np.minimum(t1, t2))
        t_out = np.where(par, np.where(inside, 1.0, -np.inf), np.maximum(t1, t2))
        tlo = np.maximum(tlo, t_in)
        thi = np.minimum(thi, t_out)
    return tlo, thi


def _seg_box_blocked(a, b, boxes, r, tol) -> np.ndarray:
    """(S,) True where segment a->b enters the interior of a grown box."""
    s = a.shape[0]
    if boxes.shape[0] == 0 or s == 0:
        return np.zeros(s, dtype=bool)
    lo, hi = boxes[:, :2], boxes[:, 2:]
    tlo, thi = _clip_interval(a, b, lo, hi)
    hits = tlo <= thi
    # distance segment <-> box when disjoint: endpoints to box, corners to segment
    da = np.maximum(_sdf_boxes(a, boxes, 0.0), 0.0)
    db = np.maximum(_sdf_boxes(b, boxes, 0.0), 0.0)
    dist = np.minimum(da, db)
    for cx, cy in ((0, 1), (2, 1), (2, 3), (0, 3)):
        corners = boxes[:, [cx, cy]]
        dc = _seg_point_dist(a, b, corners)  # (S, B) - corner j vs box j only
        dist = np.minimum(dist, dc)
    dist = np.where(hits, 0.0, dist)
    blocked = dist < r - tol
    # zero-inflation (polygon) case: crossing the open box interior
    shrink = np.minimum(tol, 0.5 * (hi - lo))
    tlo2, thi2 = _clip_interval(a, b, lo + shrink, hi - shrink)
    seglen = np.hypot(*(b - a).T)[:, None]
    core = (hi - lo > 2 * tol).all(axis=1)[None, :]
    span = np.where(thi2 > tlo2, thi2 - tlo2, 0.0)
    blocked |= core & (span * seglen > tol)
    return blocked.any(axis=1)


class _World:
    """Grown obstacles and the free-space tests used by the graph."""

    def __init__(self, discs, boxes, inflate, bounds, tol):
        self.discs = discs.copy()
        self.discs[:, 2] += inflate
        self.boxes = boxes
        self.r = float(inflate)
        self.bounds = bounds
        self.tol = tol

    def min_sdf(self, p: np.ndarray) -> np.ndarray:
        """(N,) smallest signed distance to any grown obstacle (inf if none);
        points outside ``bounds`` get the (negative) bounds margin."""
        out = np.full(p.shape[0], np.inf)
        if self.discs.shape[0]:
            out = np.minimum(out, _sdf_discs(p, self.discs).min(axis=1))
        if self.boxes.shape[0]:
            out = np.minimum(out, _sdf_boxes(p, self.boxes, self.r).min(axis=1))
        if self.bounds is not None:
            m = np.minimum(p - self.bounds[0], self.bounds[1] - p).min(axis=1)
            out = np.minimum(out, m)
        return out

    def free_points(self, p: np.ndarray) -> np.ndarray:
        return self.min_sdf(p) >= -self.tol

    def free_segments(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(S,) True where segment a->b avoids every grown obstacle interior
        (touching allowed within ``tol``) and stays in bounds."""
        ok = np.ones(a.shape[0], dtype=bool)
        if a.shape[0] == 0:
            return ok
        if self.discs.shape[0]:
            d = _seg_point_dist(a, b, self.discs[:, :2])
            ok &= ~(d < self.discs[None, :, 2] - self.tol).any(axis=1)
        ok &= ~_seg_box_blocked(a, b, self.boxes, self.r, self.tol)
        if self.bounds is not None:  # bounds are convex: endpoints suffice
            for q in (a, b):
                m = np.minimum(q - self.bounds[0], self.bounds[1] - q).min(axis=1)
                ok &= m >= -self.tol
        return ok

    def boundary_lines(self):
        """x = const and y = const lines containing every straight boundary
        piece of the grown boxes and the bounds."""
        xs, ys = [], []
        if self.boxes.shape[0]:
            xs += list(self.boxes[:, 0] - self.r) + list(self.boxes[:, 2] + self.r)
            ys += list(self.boxes[:, 1] - self.r) + list(self.boxes[:, 3] + self.r)
        if self.bounds is not None:
            xs += [self.bounds[0, 0], self.bounds[1, 0]]
            ys += [self.bounds[0, 1], self.bounds[1, 1]]
        return np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)

    def inside_message(self, p: np.ndarray, name: str) -> str | None:
        q = p[None, :]
        if self.discs.shape[0]:
            s = _sdf_discs(q, self.discs)[0]
            k = int(np.argmin(s))
            if s[k] < -self.tol:
                x, y, rr = self.discs[k]
                return (f"{name} ({p[0]:g}, {p[1]:g}) is inside grown disc {k} "
                        f"(centre ({x:g}, {y:g}), grown radius {rr:g} m)")
        if self.boxes.shape[0]:
            s = _sdf_boxes(q, self.boxes, self.r)[0]
            k = int(np.argmin(s))
            if s[k] < -self.tol:
                return (f"{name} ({p[0]:g}, {p[1]:g}) is inside grown box {k} "
                        f"({', '.join(f'{v:g}' for v in self.boxes[k])}; rounded by {self.r:g} m)")
        if self.bounds is not None:
            m = np.minimum(p - self.bounds[0], self.bounds[1] - p).min()
            if m < -self.tol:
                return f"{name} ({p[0]:g}, {p[1]:g}) is outside bounds {self.bounds.tolist()}"
        return None


# --------------------------------------------------------------------------
# tangent visibility graph
# --------------------------------------------------------------------------


def _tangent_segments(c: np.ndarray, r: np.ndarray, tol: float):
    """All tangent segments between pairs of circles (zero radius = point).

    Returns (i, j, pi, pj, ti, tj): vertex indices, endpoints (S, 2) and the
    polar angles of the endpoints about their circle centres.
    """
    v = c.shape[0]
    ii, jj = np.triu_indices(v, k=1)
    dvec = c[jj] - c[ii]
    d = np.hypot(dvec[:, 0], dvec[:, 1])
    keep = d > tol
    ii, jj, dvec, d = ii[keep], jj[keep], dvec[keep], d[keep]
    u = dvec / d[:, None]
    perp = np.stack([-u[:, 1], u[:, 0]], axis=1)
    ri, rj = r[ii], r[jj]
    small_i, small_j = ri <= tol, rj <= tol
    out = []
    for s in (1.0, -1.0):  # +1 outer, -1 inner bitangents
        k = (ri - s * rj) / d
        for sg in (1.0, -1.0):
            ok = np.abs(k) <= 1.0 + 1e-12
            if s < 0:  # inner == outer if a radius is zero
                ok &= ~(small_i | small_j)
            if sg < 0:  # both tangents coincide if both radii are zero
                ok &= ~(small_i & small_j)
            kk = np.clip(k[ok], -1.0, 1.0)
            n = kk[:, None] * u[ok] + sg * np.sqrt(1.0 - kk * kk)[:, None] * perp[ok]
            pi = c[ii[ok]] + ri[ok, None] * n
            pj = c[jj[ok]] + s * rj[ok, None] * n
            ti = np.arctan2(n[:, 1], n[:, 0])
            tj = np.arctan2(s * n[:, 1], s * n[:, 0])
            out.append((ii[ok], jj[ok], pi, pj, ti, tj))
    cat = [np.concatenate([o[m] for o in out]) for m in range(6)]
    return tuple(cat)


def _circle_events(cv, rv, c, r, xs, ys, tol):
    """Angles where the circle (cv, rv) crosses other circles or the lines."""
    ev = []
    d = np.hypot(*(c - cv).T)
    m = (r > tol) & (d > tol) & (d < rv + r) & (d > np.abs(rv - r))
    if np.any(m):
        base = np.arctan2(c[m, 1] - cv[1], c[m, 0] - cv[0])
        cosphi = np.clip((d[m] ** 2 + rv * rv - r[m] ** 2) / (2.0 * d[m] * rv), -1.0, 1.0)
        phi = np.arccos(cosphi)
        ev += [base + phi, base - phi]
    if xs.size:
        cx = (xs - cv[0]) / rv
        cx = cx[np.abs(cx) < 1.0]
        a = np.arccos(cx)
        ev += [a, -a]
    if ys.size:
        cy = (ys - cv[1]) / rv
        cy = cy[np.abs(cy) < 1.0]
        a = np.arcsin(cy)
        ev += [a, math.pi - a]
    if not ev:
        return np.zeros(0)
    return np.mod(np.concatenate(ev), _TWO_PI)


def shortest_path(start, goal, discs, boxes=(), robot_radius: float = 0.0, bounds=None,
                  clearance: float = 0.0, arc_resolution: float = 0.05, *,
                  strict: bool = True) -> ShortestPath:
    """Exact shortest collision-free path of a disc robot among discs and boxes.

    Parameters
    ----------
    start, goal : array_like, shape (2,)
        Start and goal of the robot centre [m].
    discs : array_like, shape (K, 3)
        Disc obstacles as rows (x, y, radius) [m].  May be empty.
    boxes : array_like, shape (B, 4), optional
        Axis-aligned box obstacles as rows (xmin, ymin, xmax, ymax) [m].
    robot_radius : float, optional
        Radius of the robot disc [m].
    bounds : ((xmin, ymin), (xmax, ymax)), optional
        Rectangle [m] the robot *centre* must stay in; ignored when None.
    clearance : float, optional
        Extra margin [m] added to the robot radius when growing obstacles.
    arc_resolution : float, optional
        Maximum spacing [m] of the samples along arcs in ``waypoints``
        (does not affect ``length``, which is exact).
    strict : bool, optional
        When True (default) a start or goal inside a grown obstacle (or
        outside ``bounds``) raises ValueError; when False it returns
        ``found=False``, ``length=inf`` and the reason in ``status``.

    Returns
    -------
    ShortestPath
        ``length`` [m] (``inf`` if unreachable), ``found``, ``waypoints``
        (M, 2) [m] and ``status``.

    Raises
    ------
    ValueError
        Malformed input, or (``strict``) start/goal not in free space; the
        one-line message names which point and which obstacle.

    Notes
    -----
    Grown discs have radius ``radius + robot_radius + clearance``; grown
    boxes are rounded rectangles handled exactly as four corner circles plus
    straight sides.  Nodes of the visibility graph are the start, the goal and
    the tangent points of all start/goal-to-circle tangents and
    circle-to-circle bitangents; edges are the collision-free tangent segments
    and the collision-free arcs between consecutive tangent points on each
    circle.  Dijkstra gives the length.  Touching an obstacle boundary is
    allowed (tolerance ``1e-9`` relative to the scene size).
    """
    s, g, dd, bb, bd, inflate = _scene(start, goal, discs, boxes, bounds, robot_radius, clearance)
    if not arc_resolution > 0:
        raise ValueError("arc_resolution must be > 0")

    pts = [s, g]
    if dd.shape[0]:
        pts.append(dd[:, :2])
    if bb.shape[0]:
        pts += [bb[:, :2], bb[:, 2:]]
    scale = float(np.abs(np.vstack(pts)).max()) + (float(dd[:, 2].max()) if dd.shape[0] else 0.0) + inflate
    tol = 1e-9 * max(1.0, scale)

    world = _World(dd, bb, inflate, bd, tol)
    for p, name in ((s, "start"), (g, "goal")):
        msg = world.inside_message(p, name)
        if msg is not None:
            if strict:
                raise ValueError(msg)
            return ShortestPath(math.inf, False, np.zeros((0, 2)), "unreachable: " + msg)
    if np.allclose(s, g, rtol=0.0, atol=tol):
        return ShortestPath(0.0, True, np.vstack([s, g]), "ok")

    # vertices: 0 start, 1 goal, then grown disc circles, then box corners
    gd = world.discs[world.discs[:, 2] > tol] if dd.shape[0] else world.discs
    corners = np.zeros((0, 2))
    if bb.shape[0]:
        corners = np.concatenate([bb[:, [0, 1]], bb[:, [2, 1]], bb[:, [2, 3]], bb[:, [0, 3]]])
    c = np.vstack([s, g, gd[:, :2], corners])
    r = np.concatenate([[0.0, 0.0], gd[:, 2], np.full(corners.shape[0], inflate)])
    r = np.where(r <= tol, 0.0, r)
    nv = c.shape[0]

    vi, vj, pi, pj, ti, tj = _tangent_segments(c, r, tol)
    ok = world.free_segments(pi, pj)
    vi, vj, pi, pj, ti, tj = vi[ok], vj[ok], pi[ok], pj[ok], ti[ok], tj[ok]

    # nodes: one per zero-radius vertex, one per tangent point otherwise
    node_pos: list[np.ndarray] = [c[k] for k in range(nv)]  # node k == vertex k centre
    per_vertex: dict[int, list[tuple[float, int]]] = {}

    def node_for(v: int, theta: float, p: np.ndarray) -> int:
        if r[v] == 0.0:
            return v
        node_pos.append(p)
        nid = len(node_pos) - 1
        per_vertex.setdefault(v, []).append((float(theta) % _TWO_PI, nid))
        return nid

    # edges: (u, w, length, kind, data)
    edges: list[tuple[int, int, float, tuple]] = []
    seglen = np.hypot(*(pj - pi).T)
    for k in range(vi.shape[0]):
        a = node_for(int(vi[k]), ti[k], pi[k])
        b = node_for(int(vj[k]), tj[k], pj[k])
        edges.append((a, b, float(seglen[k]), ("seg",)))

    # arcs between consecutive tangent points on each circle
    xs, ys = world.boundary_lines()
    arc_jobs = []
    mids = []
    for v, lst in per_vertex.items():
        if len(lst) < 2:
            continue
        ev = _circle_events(c[v], r[v], np.delete(c, v, axis=0), np.delete(r, v), xs, ys, tol)
        tang = np.array([t for t, _ in lst])
        ids = np.array([n for _, n in lst])
        ang = np.concatenate([tang, ev])
        is_t = np.concatenate([np.ones(tang.size, bool), np.zeros(ev.size, bool)])
        nid = np.concatenate([ids, np.full(ev.size, -1)])
        order = np.argsort(ang, kind="stable")
        ang, is_t, nid = ang[order], is_t[order], nid[order]
        nxt = np.append(ang[1:], ang[0] + _TWO_PI)
        mid = 0.5 * (ang + nxt)
        mids.append(c[v] + r[v] * np.stack([np.cos(mid), np.sin(mid)], axis=1))
        arc_jobs.append((v, ang, is_t, nid))
    if arc_jobs:
        free_all = world.free_points(np.vstack(mids))
        off = 0
        for v, ang, is_t, nid in arc_jobs:
            m = ang.size
            blocked = ~free_all[off:off + m]
            off += m
            tpos = np.flatnonzero(is_t)
            cum = np.concatenate([[0], np.cumsum(blocked)])
            for q in range(tpos.size):
                p0 = tpos[q]
                if q + 1 < tpos.size:
                    p1 = tpos[q + 1]
                    nb = cum[p1] - cum[p0]
                    a0, a1 = ang[p0], ang[p1]
                else:  # wrap-around arc
                    p1 = tpos[0]
                    nb = (cum[m] - cum[p0]) + cum[p1]
                    a0, a1 = ang[p0], ang[p1] + _TWO_PI
                if nb == 0:
                    edges.append((int(nid[p0]), int(nid[p1]), float(r[v] * (a1 - a0)),
                                  ("arc", v, float(a0), float(a1))))

    # Dijkstra (heapq) from start (node 0) to goal (node 1)
    nn = len(node_pos)
    adj: list[list[tuple[int, float, int, bool]]] = [[] for _ in range(nn)]
    for e, (a, b, w, _) in enumerate(edges):
        adj[a].append((b, w, e, True))
        adj[b].append((a, w, e, False))
    dist = [math.inf] * nn
    prev: list[tuple[int, int, bool] | None] = [None] * nn
    dist[0] = 0.0
    heap = [(0.0, 0)]
    while heap:
        du, u = heapq.heappop(heap)
        if du > dist[u]:
            continue
        if u == 1:
            break
        for w_, wt, e, fwd in adj[u]:
            nd = du + wt
            if nd < dist[w_]:
                dist[w_] = nd
                prev[w_] = (u, e, fwd)
                heapq.heappush(heap, (nd, w_))
    if not math.isfinite(dist[1]):
        return ShortestPath(math.inf, False, np.zeros((0, 2)),
                            "unreachable: goal is not connected to start in free space")

    # reconstruct and sample
    chain = []
    u = 1
    while u != 0:
        pu, e, fwd = prev[u]
        chain.append((e, fwd))
        u = pu
    chain.reverse()
    out = [s]
    for e, fwd in chain:
        a, b, w, data = edges[e]
        if data[0] == "seg":
            out.append(node_pos[b] if fwd else node_pos[a])
        else:
            _, v, a0, a1 = data
            nseg = max(1, int(math.ceil(r[v] * (a1 - a0) / arc_resolution)))
            th = np.linspace(a0, a1, nseg + 1)[1:] if fwd else np.linspace(a1, a0, nseg + 1)[1:]
            out.extend(c[v] + r[v] * np.stack([np.cos(th), np.sin(th)], axis=1))
    wp = np.vstack(out)
    wp[-1] = g
    # drop consecutive duplicates (zero-length edges)
    keep = np.ones(wp.shape[0], dtype=bool)
    keep[1:] = np.hypot(*np.diff(wp, axis=0).T) > tol
    keep[-1] = True
    wp = wp[keep]
    if wp.shape[0] == 1:
        wp = np.vstack([wp, g])
    return ShortestPath(float(dist[1]), True, wp, "ok")


# --------------------------------------------------------------------------
# brute-force grid check
# --------------------------------------------------------------------------

# undirected 16-neighbourhood offsets (each used in both directions)
_OFFSETS_16 = ((1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2))


def grid_shortest_length(start, goal, discs, boxes=(), robot_radius: float = 0.0, bounds=None,
                         cell: float = 0.05, clearance: float = 0.0) -> float:
    """Approximate shortest path length on a 16-connected occupancy grid.

    Brute-force check of :func:`shortest_path`.  Grid nodes (spacing ``cell``,
    aligned so that ``start`` is a node) are free when their clearance to every
    grown obstacle is >= 0 and they are in ``bounds``; an edge joins free
    nodes whose offset is one of (+-1, 0), (0, +-1), (+-1, +-1), (+-1, +-2),
    (+-2, +-1) and whose midpoint is free.  Dijkstra (``scipy.sparse.csgraph``
    when available, else heapq) gives the grid length, to which the distance
    from the goal to its grid node is added.

    Parameters
    ----------
    start, goal : array_like, shape (2,)
        Start and goal of the robot centre [m].
    discs : array_like, shape (K, 3)
        Disc obstacles (x, y, radius) [m].
    boxes : array_like, shape (B, 4), optional
        Box obstacles (xmin, ymin, xmax, ymax) [m].
    robot_radius : float, optional
        Robot radius [m].
    bounds : ((xmin, ymin), (xmax, ymax)), optional
        Region of the robot centre [m].  When None the grid covers the
        bounding box of start, goal and the grown obstacles plus a margin,
        which contains every shortest path (it lies in their convex hull).
    cell : float, optional
        Grid spacing [m].
    clearance : float, optional
        Extra obstacle margin [m].

    Returns
    -------
    float
        Approximate shortest length [m]; ``inf`` when the grid finds no path.

    Notes
    -----
    Expected bias: a 16-connected grid path is at most 1/cos(atan(1/2)/2)
    - 1 = 2.7 % longer than a straight segment of the same direction
    (worst case for directions half-way between 0 and 26.6 degrees; about 1.3
    % between 26.6 and 45 degrees), so the result is typically 0-2.7 % above
    the exact length, plus O(cell) from snapping the goal and from the
    obstacle boundary being resolved to the grid (free nodes may lie up to a
    cell inside the true free space boundary, and midpoint-checked edges may
    graze an obstacle by a small fraction of a cell, which biases slightly
    *below*).
    """
    s, g, dd, bb, bd, inflate = _scene(start, goal, discs, boxes, bounds, robot_radius, clearance)
    if not cell > 0:
        raise ValueError("cell must be > 0")
    world = _World(dd, bb, inflate, bd, 0.0)

    if bd is not None:
        lo, hi = bd[0].copy(), bd[1].copy()
    else:
        parts = [s[None], g[None]]
        if dd.shape[0]:
            rr = world.discs[:, 2:3]
            parts += [world.discs[:, :2] - rr, world.discs[:, :2] + rr]
        if bb.shape[0]:
            parts += [bb[:, :2] - inflate, bb[:, 2:] + inflate]
        allp = np.vstack(parts)
        pad = 4 * cell
        lo, hi = allp.min(axis=0) - pad, allp.max(axis=0) + pad
    # grid aligned with start
    n_lo = np.floor((s - lo) / cell + 1e-9).astype(int)
    n_hi = np.floor((hi - s) / cell + 1e-9).astype(int)
    gx = s[0] + cell * np.arange(-n_lo[0], n_hi[0] + 1)
    gy = s[1] + cell * np.arange(-n_lo[1], n_hi[1] + 1)
    nx, ny = gx.size, gy.size
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    P = np.stack([X.ravel(), Y.ravel()], axis=1)
    free = (world.min_sdf(P) >= 0.0).reshape(nx, ny)
    idx = np.arange(nx * ny).reshape(nx, ny)
    si = idx[n_lo[0], n_lo[1]]
    if not free.ravel()[si]:
        return math.inf
    # goal: nearest free node among the 3x3 block around the nearest node
    kg = np.rint((g - np.array([gx[0], gy[0]])) / cell).astype(int)
    best, gi = math.inf, -1
    for ax in range(kg[0] - 1, kg[0] + 2):
        for ay in range(kg[1] - 1, kg[1] + 2):
            if 0 <= ax < nx and 0 <= ay < ny and free[ax, ay]:
                dg = math.hypot(gx[ax] - g[0], gy[ay] - g[1])
                if dg < best:
                    best, gi = dg, int(idx[ax, ay])
    if gi < 0:
        return math.inf

    rows, cols, wts = [], [], []
    for ox, oy in _OFFSETS_16:
        xa = slice(max(0, -ox), nx - max(0, ox))
        xb = slice(max(0, ox), nx - max(0, -ox))
        ya = slice(max(0, -oy), ny - max(0, oy))
        yb = slice(max(0, oy), ny - max(0, -oy))
        both = free[xa, ya] & free[xb, yb]
        ia = idx[xa, ya][both]
        ib = idx[xb, yb][both]
        mid = 0.5 * (P[ia] + P[ib])
        okm = world.min_sdf(mid) >= 0.0
        rows.append(ia[okm])
        cols.append(ib[okm])
        wts.append(np.full(int(okm.sum()), cell * math.hypot(ox, oy)))
    rows = np.concatenate(rows)
    cols = np.concatenate(cols)
    wts = np.concatenate(wts)

    try:
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra
    except ImportError:  # pragma: no cover - scipy is normally present
        dist_g = _heap_dijkstra(nx * ny, rows, cols, wts, si, gi)
    else:
        graph = coo_matrix((wts, (rows, cols)), shape=(nx * ny, nx * ny)).tocsr()
        dist_g = float(dijkstra(graph, directed=False, indices=si)[gi])
    return dist_g + best


def _heap_dijkstra(n, rows, cols, wts, src, dst) -> float:  # pragma: no cover
    order = np.argsort(np.concatenate([rows, cols]), kind="stable")
    a = np.concatenate([rows, cols])[order]
    b = np.concatenate([cols, rows])[order]
    w = np.concatenate([wts, wts])[order]
    start = np.searchsorted(a, np.arange(n + 1))
    dist = np.full(n, np.inf)
    dist[src] = 0.0
    heap = [(0.0, src)]
    while heap:
        d0, u = heapq.heappop(heap)
        if d0 > dist[u]:
            continue
        if u == dst:
            return float(d0)
        for k in range(start[u], start[u + 1]):
            nd = d0 + w[k]
            if nd < dist[b[k]]:
                dist[b[k]] = nd
                heapq.heappush(heap, (nd, int(b[k])))
    return math.inf

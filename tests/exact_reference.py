"""Independent exact clearance of a disc robot along straight segments, plain numpy.

Written for the tests only, without the project's code, and by a different
route than ``kns_ompl.geometry``: a disc by closest point on the segment; a box
by its four edges (segment-segment distances) when the segment misses it, and
by the vertices of a small linear programme (the deepest point) when it enters.
"""

import numpy as np


def point_segment_distance(p, a, b):
    """Distance from point p (2,) to segment a -> b."""
    ab, ap = b - a, p - a
    den = float(ab @ ab)
    t = 0.0 if den == 0.0 else min(1.0, max(0.0, float(ap @ ab) / den))
    return float(np.linalg.norm(ap - t * ab))


def _cross(u, v):
    return u[0] * v[1] - u[1] * v[0]


def segments_intersect(a, b, c, d):
    """True when closed segments a-b and c-d share a point."""
    def orient(p, q, r):
        v = _cross(q - p, r - p)
        return 0 if v == 0 else (1 if v > 0 else -1)

    def on(p, q, r):  # r on segment p-q, given collinear
        return min(p[0], q[0]) <= r[0] <= max(p[0], q[0]) and min(p[1], q[1]) <= r[1] <= max(p[1], q[1])

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 != o2 and o3 != o4:
        return True
    return ((o1 == 0 and on(a, b, c)) or (o2 == 0 and on(a, b, d)) or (o3 == 0 and on(c, d, a))
            or (o4 == 0 and on(c, d, b)))


def segment_segment_distance(a, b, c, d):
    if segments_intersect(a, b, c, d):
        return 0.0
    return min(point_segment_distance(a, c, d), point_segment_distance(b, c, d),
               point_segment_distance(c, a, b), point_segment_distance(d, a, b))


def _inside(p, box):
    x0, y0, x1, y1 = box
    return x0 <= p[0] <= x1 and y0 <= p[1] <= y1


def segment_disc(a, b, disc):
    """Signed distance from segment a-b to a disc (x, y, r): negative inside, by the deepest point."""
    return point_segment_distance(np.asarray(disc[:2], float), a, b) - disc[2]


def segment_box(a, b, box):
    """Signed distance from segment a-b to an axis-aligned box (x0, y0, x1, y1)."""
    x0, y0, x1, y1 = box
    corners = [np.array(c, float) for c in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]
    edges = list(zip(corners, corners[1:] + corners[:1]))
    touches = _inside(a, box) or _inside(b, box) or any(segments_intersect(a, b, c, d) for c, d in edges)
    if not touches:
        return min(segment_segment_distance(a, b, c, d) for c, d in edges)
    # deepest point: maximise min(x - x0, x1 - x, y - y0, y1 - y) over t in [0, 1]; each is linear in t,
    # so the maximum of their minimum is at t = 0, t = 1 or where two of them are equal
    ab = b - a
    lines = [(a[0] - x0, ab[0]), (x1 - a[0], -ab[0]), (a[1] - y0, ab[1]), (y1 - a[1], -ab[1])]  # c + s t
    ts = [0.0, 1.0]
    for i in range(4):
        for j in range(i + 1, 4):
            (ci, si), (cj, sj) = lines[i], lines[j]
            if si != sj:
                t = (cj - ci) / (si - sj)
                if 0.0 <= t <= 1.0:
                    ts.append(t)
    depth = max(min(c + s * t for c, s in lines) for t in ts)
    return -max(depth, 0.0)


def path_clearance(path, discs, boxes, robot_radius):
    """Least signed clearance [m] over every point of every segment of ``path`` (N, 2)."""
    p = np.asarray(path, float)
    segs = list(zip(p[:-1], p[1:])) if len(p) > 1 else [(p[0], p[0])]
    best = np.inf
    for a, b in segs:
        for d in np.asarray(discs, float).reshape(-1, 3):
            best = min(best, segment_disc(a, b, d))
        for bx in np.asarray(boxes, float).reshape(-1, 4):
            best = min(best, segment_box(a, b, bx))
    return best - robot_radius


def path_valid(path, discs, boxes, robot_radius, bounds):
    """Every waypoint inside ``bounds`` [[x0, y0], [x1, y1]] and clearance > 0 (touching collides)."""
    p = np.asarray(path, float)
    (x0, y0), (x1, y1) = np.asarray(bounds, float)
    inside = bool(np.all((p[:, 0] >= x0) & (p[:, 0] <= x1) & (p[:, 1] >= y0) & (p[:, 1] <= y1)))
    return len(p) > 0 and inside and path_clearance(p, discs, boxes, robot_radius) > 0.0

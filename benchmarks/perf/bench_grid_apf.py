"""Grid APF potential map: vectorised numpy vs a plain per-cell Python loop, side by side.

    python benchmarks/perf/bench_grid_apf.py [--scenario SE09] [--repeats 7]

Prints medians [ms] and the ratio; both maps are checked to agree and to give
the identical descent path.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from kns_ompl.planners import _potentials as pot
from kns_ompl.planners.grid_apf import ETA, INFLUENCE, KP, MARGIN, MIN_DISTANCE, RESOLUTION
from kns_ompl.scenario import load_scenario


def median_ms(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), out


def run(scenario="SE09", repeats=7):
    s = load_scenario(scenario)
    origin, shape = pot.grid_frame(s.start, s.goal, s.discs, s.boxes, RESOLUTION, MARGIN)
    xs, ys = pot.grid_axes(origin, shape, RESOLUTION)

    def fast():
        dist = pot.obstacle_distance(xs, ys, s.discs, s.boxes)
        return pot.potential_map(xs, ys, s.goal, dist, KP, ETA, INFLUENCE, MIN_DISTANCE)

    def slow():
        return pot.potential_map_loop(xs, ys, s.goal, s.discs, s.boxes, KP, ETA, INFLUENCE, MIN_DISTANCE)

    cell0 = np.rint((s.start - origin) / RESOLUTION).astype(int)
    t_fast, m_fast = median_ms(fast, repeats)
    t_slow, m_slow = median_ms(slow, max(3, repeats // 2))
    t_descent, (cells, _) = median_ms(lambda: pot.descend(m_fast, cell0, s.goal, origin, RESOLUTION), repeats)
    same_path = pot.descend(m_slow, cell0, s.goal, origin, RESOLUTION)[0] == cells
    return {
        "scenario": scenario, "cells": int(np.prod(shape)), "obstacles": s.obstacle_count,
        "numpy_ms": t_fast, "python_ms": t_slow, "ratio": t_slow / t_fast, "descent_ms": t_descent,
        "max_abs_diff": float(np.abs(m_fast - m_slow).max()), "same_path": same_path,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="SE09")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    r = run(args.scenario, args.repeats)
    print(f"# Grid APF potential map on {r['scenario']}: {r['cells']} cells, {r['obstacles']} obstacles, "
          f"{os.cpu_count()} cores, numpy {np.__version__}")
    print("| implementation | median [ms] | ratio |")
    print("|---|---:|---:|")
    print(f"| per-cell Python loop | {r['python_ms']:.1f} | 1.0 |")
    print(f"| vectorised numpy | {r['numpy_ms']:.2f} | {r['ratio']:.0f}x faster |")
    print(f"\ndescent on the map: {r['descent_ms']:.2f} ms; maps agree to {r['max_abs_diff']:.1e}; "
          f"identical path: {r['same_path']}")


if __name__ == "__main__":
    main()

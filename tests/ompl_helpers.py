"""Small OMPL helpers shared by the tests (bounds, an R^2 demo problem, a benchmark run read back from SQLite)."""

from __future__ import annotations

import sqlite3

from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot


def real_bounds(dim: int, low: float, high: float) -> ob.RealVectorBounds:
    """``RealVectorBounds(dim)`` with every axis in ``[low, high]``."""
    bounds = ob.RealVectorBounds(dim)
    bounds.setLow(low)
    bounds.setHigh(high)
    return bounds


def point(space, x: float, y: float):
    """A new state of the R^2 ``space`` at ``(x, y)``."""
    state = space.allocState()
    state[0], state[1] = x, y
    return state


def wall_demo() -> og.SimpleSetup:
    """OMPL's R^2 demo kind: a point in [0, 1]^2, a Python validity function (a wall x in (0.4, 0.6) up to
    y = 0.8), OMPL's default (sampled) motion validator; start (0.1, 0.1), goal (0.9, 0.1)."""
    space = ob.RealVectorStateSpace(2)
    space.setBounds(real_bounds(2, 0.0, 1.0))
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: not (0.4 < s[0] < 0.6 and s[1] < 0.8))
    ss.setStartAndGoalStates(point(space, 0.1, 0.1), point(space, 0.9, 0.1))
    ss.getSpaceInformation().setStateValidityCheckingResolution(0.005)
    return ss


def benchmark_database(bench: ot.Benchmark, folder, max_time: float, runs: int):
    """Run ``bench`` (no progress, no simplification), save its log in ``folder`` and load it with
    ``readBenchmarkLog``; returns the database's path (``folder / "bench.db"``)."""
    request = ot.Request()
    request.maxTime, request.runCount, request.displayProgress, request.simplify = max_time, runs, False, False
    bench.benchmark(request)
    bench.saveResultsToFile(str(folder / "bench.log"))
    ot.readBenchmarkLog(str(folder / "bench.db"), [str(folder / "bench.log")], False)
    return folder / "bench.db"


def benchmark_rows(bench: ot.Benchmark, folder, max_time: float, runs: int) -> list[tuple]:
    """Run ``bench`` (:func:`benchmark_database`).

    Returns ``(planner name, solved, solution length)`` per run, in run order
    (length ``None`` when no run solved: OMPL then writes no length column).
    """
    with sqlite3.connect(benchmark_database(bench, folder, max_time, runs)) as db:
        columns = {row[1] for row in db.execute("PRAGMA table_info(runs)")}
        length = "runs.solution_length" if "solution_length" in columns else "NULL"
        return db.execute(f"SELECT plannerConfigs.name, runs.solved, {length} FROM runs "
                          "JOIN plannerConfigs ON runs.plannerid = plannerConfigs.id ORDER BY runs.id").fetchall()

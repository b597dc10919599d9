"""The guard of the entry points that replace a solution: a valid raw path never comes back invalid.

In ``ompl.tools.Benchmark`` with ``wrapped_allocator`` (kns, rdp, kns-safe, kns-taut) on SE(2), SE(3)
and an R^2 demo with OMPL's own sampled motion validator: no run logs ``correct solution 0`` whose
raw planner path was valid; ``guard=False`` reproduces the raw algorithm.
"""

from __future__ import annotations

import sqlite3
from pathlib import Path

import numpy as np
import pytest
from ompl import geometric as og
from ompl import tools as ot
from ompl import util as ou
from ompl_helpers import benchmark_database, point, wall_demo
from rigid_problems import write_problems

from kns_ompl.ompl_bridge import make_problem, path_to_array, seed_ompl
from kns_ompl.planners import make_planner
from kns_ompl.postprocess import (
    PathChecker,
    PostProcessedPlanner,
    StatePath,
    postprocess_solution,
    process_path,
    wrapped_allocator,
)
from kns_ompl.postprocess._guard import guard_result
from kns_ompl.problem import load_scenario

POSTS = ("kns", "rdp", "kns-safe", "kns-taut")


@pytest.fixture(scope="module")
def setups(tmp_path_factory):
    cfgs = write_problems(tmp_path_factory.mktemp("guard-problems"))
    return {"SE2": make_problem(load_scenario(cfgs["SE2"])).setup,
            "SE3": make_problem(load_scenario(cfgs["SE3"])).setup,
            "R2": wall_demo()}


def _benchmark(ss, folder: Path, guard: bool, runs: int, max_time: float):
    """Rows (planner, status, correct solution) of a Benchmark of RRTConnect + each of POSTS, and each run's
    raw path validity (``raw_solution.check()``) and guard count from the post-run event."""
    seed_ompl(3)
    bench = ot.Benchmark(ss, "guard")
    for post in POSTS:
        bench.addPlannerAllocator(wrapped_allocator("rrtconnect", post, guard=guard))
    events = []
    bench.setPostRunEvent(lambda planner, run: events.append(
        (planner.raw_solution is not None and bool(planner.raw_solution.check()),
         planner.last_run.get("guard_undone"))))
    with sqlite3.connect(benchmark_database(bench, folder, max_time, runs)) as db:
        rows = db.execute("SELECT plannerConfigs.name, runs.status, runs.correct_solution FROM runs JOIN "
                          "plannerConfigs ON runs.plannerid = plannerConfigs.id ORDER BY runs.id").fetchall()
    return rows, events


@pytest.mark.slow
@pytest.mark.parametrize("space, runs", [("R2", 3), ("SE2", 1), ("SE3", 3)])
def test_no_valid_raw_path_is_logged_as_an_incorrect_solution(setups, space, runs, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # Benchmark writes *.console files into the working directory
    rows, events = _benchmark(setups[space], tmp_path, True, runs, 10.0)  # the SE2 maze takes seconds a run
    assert len(rows) == len(events) == runs * len(POSTS)
    for (planner, _, correct), (raw_valid, _) in zip(rows, events):
        assert raw_valid, f"{space} {planner}: the raw RRTConnect path should be valid"
        assert correct == 1, f"{space} {planner}: a valid raw path was logged as correct solution 0"
    if space in ("R2", "SE2"):  # plain kns cuts the corners of these paths: the guard had work to do
        assert sum(undone for (planner, *_), (_, undone) in zip(rows, events) if planner.endswith("_kns")) > 0


@pytest.mark.slow
def test_without_the_guard_the_raw_algorithm_is_logged(setups, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rows, events = _benchmark(setups["R2"], tmp_path, False, 3, 5.0)
    assert all(undone == 0 for _, undone in events)
    kns = [correct for planner, _, correct in rows if planner.endswith("_kns")]
    assert 0 in kns  # kns ignores the wall: unguarded, some of its paths cross it


def test_guard_false_reproduces_the_raw_algorithm_and_the_guard_only_restores_waypoints():
    ss = wall_demo()
    si = ss.getSpaceInformation()
    checker = PathChecker(None, si)
    for guard in (False, True):
        seed_ompl(5)
        wrapper = PostProcessedPlanner(si, "rrtconnect", "kns", guard=guard)
        ss.setPlanner(wrapper)
        ss.clear()
        assert ss.solve(5.0)
        raw = wrapper.raw_solution
        out = path_to_array(ss.getSolutionPath())
        np.testing.assert_array_equal(out, path_to_array(process_path(raw, "kns", checker, guard=False))
                                      if not guard else path_to_array(process_path(raw, "kns", checker, guard=True)))
        raw_rows = path_to_array(raw)
        # every output waypoint is an input waypoint, in order, the end points included
        positions = [int(np.flatnonzero((raw_rows == row).all(axis=1))[0]) for row in out]
        assert positions == sorted(positions) and positions[0] == 0 and positions[-1] == len(raw_rows) - 1
        if guard:
            assert ss.getSolutionPath().check()


def test_selection_guard_restores_only_the_colliding_shortcut():
    """A hand-made R^2 path around a wall: a selection that shortcuts through it gets those waypoints back."""
    ss = wall_demo()
    si = ss.getSpaceInformation()
    si.setup()
    rows = np.array([[0.1, 0.1], [0.2, 0.5], [0.3, 0.9], [0.7, 0.9], [0.8, 0.5], [0.9, 0.1]])
    path = og.PathGeometric(si)
    for x, y in rows:
        path.append(point(si.getStateSpace(), x, y))
    assert path.check()
    view = StatePath.from_geometric(path, si)
    guarded, report = guard_result(view, np.array([0, 1, 5]))  # 1 -> 5 crosses the wall
    assert report.undone == 1 and report.motions == 2 and not report.whole
    np.testing.assert_array_equal(guarded.coords(), rows)
    guarded, report = guard_result(view, np.array([0, 2, 3, 5]))  # both shortcuts are free
    assert report.undone == 0
    np.testing.assert_array_equal(guarded.coords(), rows[[0, 2, 3, 5]])
    straight = view.with_states([view.states[0], view.states[-1]])  # a new path through the wall
    guarded, report = guard_result(view, straight)
    assert report.whole and report.undone == 1 and guarded is view


def test_in_place_entry_points_are_guarded_and_new_paths_are_raw(tmp_path):
    ss = wall_demo()
    si = ss.getSpaceInformation()
    checker = PathChecker(None, si)
    seed_ompl(5)
    ss.setPlanner(make_planner("rrtconnect", si))
    assert ss.solve(5.0) and ss.getSolutionPath().check()
    raw = og.PathGeometric(ss.getSolutionPath())
    unguarded = process_path(raw, "kns", checker)
    console = tmp_path / "ompl.console"
    handler = ou.OutputHandlerFile(str(console))  # OMPL's messages, whatever handler earlier tests left
    ou.useOutputHandler(handler)
    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_WARN)
    try:
        out = postprocess_solution(ss, "kns")
    finally:
        ou.setLogLevel(previous)
        ou.restorePreviousOutputHandler()
        del handler
    assert out.check() and ss.getSolutionPath().check()
    assert not unguarded.check()  # the raw algorithm crosses the wall on this seed: the guard said so, once
    text = console.read_text()
    assert text.count("post-processor kns:") == 1 and "restored" in text
    inplace = og.PathGeometric(raw)
    process_path(inplace, "kns", checker, in_place=True)
    assert inplace.check()
    raw_in_place = og.PathGeometric(raw)
    process_path(raw_in_place, "kns", checker, in_place=True, guard=False)
    np.testing.assert_array_equal(path_to_array(raw_in_place), path_to_array(unguarded))

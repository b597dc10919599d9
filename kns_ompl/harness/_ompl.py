"""The harness's calls into the OMPL bindings, in one place (like :mod:`kns_ompl.ompl_adapter`).

- :func:`status_names`: OMPL's ``PlannerStatus`` strings, the ``status`` enum of logs and databases.
- :func:`plan_run`: one timed, memory-limited ``SimpleSetup.solve`` and OMPL's usual run
  properties, computed the way ``ompl::tools::Benchmark`` computes them.
- :func:`planner_settings`, :func:`setup_text`: the "common properties" and the setup
  description that OMPL's ``Benchmark`` records per planner and per experiment.

Memory limit: OMPL's ``Benchmark`` stops a run when the process's resident memory exceeds
its memory at the start plus ``maxMem``. A Python termination-condition callback would do
the same but deadlocks multi-threaded planners (PRM); here a watchdog thread polls the
resident set size and calls ``terminate()`` on the C++ timed condition instead.
"""

from __future__ import annotations

import contextlib
import os
import threading
import time

import numpy as np
from ompl import base as ob
from ompl import util as ou

from ..ompl_adapter import OmplProblem, mean_state_clearance, path_to_array
from ..postprocess.evaluate import solution_properties

__all__ = ["CRASH", "status_names", "process_memory", "MemoryWatchdog", "plan_run", "planner_settings",
           "setup_text", "messages_to"]

CRASH = ob.PlannerStatus.CRASH.value
MB = 1024.0 * 1024.0
WATCH_INTERVAL = 0.01   # [s] between two memory checks during a run


@contextlib.contextmanager
def messages_to(path):
    """OMPL's console messages go to ``path`` (appended) inside the ``with`` block; ``None``: unchanged."""
    if path is None:
        yield
        return
    handler = ou.OutputHandlerFile(str(path))
    ou.useOutputHandler(handler)
    try:
        yield
    finally:
        ou.restorePreviousOutputHandler()
        del handler


def status_names() -> list[str]:
    """``PlannerStatus(i).asString()`` for every status value ``i``, as OMPL writes its enum line."""
    count = ob.PlannerStatus.TYPE_COUNT.value
    return [ob.PlannerStatus(ob.PlannerStatus.PlannerStatusType(i)).asString() for i in range(count)]


def process_memory() -> int:
    """Resident set size of this process [bytes] (OMPL's ``getProcessMemoryUsage``); 0 if unknown."""
    try:
        with open("/proc/self/statm", "rb") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):  # not Linux
        return 0


class MemoryWatchdog:
    """Terminate ``ptc`` once the process grows by more than ``limit_mb`` [MB] during the ``with`` block.

    ``reached`` tells afterwards whether it did.
    """

    def __init__(self, ptc: ob.PlannerTerminationCondition, limit_mb: float, interval: float = WATCH_INTERVAL):
        self.ptc = ptc
        self.limit = float(limit_mb) * MB
        self.interval = interval
        self.reached = False
        self._stop = threading.Event()
        self._thread = None

    def _watch(self, baseline: int) -> None:
        while not self._stop.wait(self.interval):
            if process_memory() - baseline > self.limit:
                self.reached = True
                self.ptc.terminate()
                return

    def __enter__(self) -> "MemoryWatchdog":
        baseline = process_memory()
        if baseline:
            self._thread = threading.Thread(target=self._watch, args=(baseline,), daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()


def plan_run(problem: OmplProblem, planner: ob.Planner, time_limit: float, memory_limit: float
             ) -> tuple[dict, np.ndarray | None, str | None]:
    """Plan once on a fresh ``problem`` and measure the run as ``ompl::tools::Benchmark`` does.

    Parameters
    ----------
    problem : OmplProblem
        Not solved before.
    planner : ompl.base.Planner
    time_limit : float [s]
    memory_limit : float [MB]
        Resident memory the run may add before planning is stopped.

    Returns
    -------
    properties : dict
        ``{"time REAL": ..., ...}``: time, memory, status, solved, valid segment fraction,
        graph states/motions, memory limit reached and, when a path exists, approximate
        solution, solution difference/length/smoothness/clearance/segments and correct
        solution (strict). Booleans as bool, missing values absent.
    path : (N, 2) ndarray or None
        The solution path [m] (exact or approximate); None without one.
    error : str or None
        The exception text when the planner raised (status is then ``Crash``).
    """
    setup, si = problem.setup, problem.si
    setup.setPlanner(planner)
    error = None
    status = CRASH
    reached = False
    elapsed = 0.0
    try:
        setup.setup()
        validator = si.getMotionValidator()
        validator.resetMotionCounter()
        t0 = time.perf_counter()  # as OMPL's RunPlanner: the clock starts before the condition's
        try:
            ptc = ob.timedPlannerTerminationCondition(float(time_limit))
            with MemoryWatchdog(ptc, memory_limit) as watchdog:
                status = setup.solve(ptc).getStatus().value
        finally:
            elapsed = time.perf_counter() - t0
        reached = watchdog.reached
        fraction = validator.getValidMotionFraction()
    except Exception as exc:  # a planner bug: recorded as OMPL records a crash
        error = f"{planner.getName()}: {type(exc).__name__}: {exc}"
        fraction = None
    props = {
        "time REAL": elapsed,
        "memory REAL": process_memory() / MB,
        "status ENUM": status,
        "solved BOOLEAN": error is None and setup.haveExactSolutionPath(),
        "valid segment fraction REAL": fraction,
        "memory limit reached BOOLEAN": reached,
    }
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    props["graph states INTEGER"] = data.numVertices()
    props["graph motions INTEGER"] = data.numEdges()
    if error is not None or not setup.haveSolutionPath():
        return props, None, error
    pdef = setup.getProblemDefinition()
    path = setup.getSolutionPath()
    waypoints = path_to_array(path, si.getStateDimension())
    world = problem.world
    # clearance() on the array: the same states and values as OMPL's per-state callbacks
    props.update({
        "approximate solution BOOLEAN": pdef.hasApproximateSolution(),
        "solution difference REAL": pdef.getSolutionDifference(),
        "solution length REAL": path.length(),
        "solution smoothness REAL": path.smoothness(),
        "solution clearance REAL": mean_state_clearance(world, waypoints),
        "solution segments INTEGER": path.getStateCount() - 1,
    })
    props.update(solution_properties(waypoints, world))  # the exact check: same verdict as the post-processors'
    return props, waypoints, None


def _declared(text: str, header: str) -> dict[str, str]:
    """``key = value`` lines that follow the line starting with ``header`` in OMPL's printed settings."""
    out = {}
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith(header):
            for item in lines[i + 1:]:
                key, sep, value = item.partition(" = ")
                if not sep or not key or " " in key:
                    break
                out[key] = value
            break
    return out


def planner_settings(problem: OmplProblem, planner: ob.Planner) -> dict[str, str]:
    """OMPL's "common properties" of a planner: its declared parameters and the space information's.

    Sets the planner up on ``problem`` (as ``Benchmark`` does before recording them), so
    derived values such as RRTConnect's default range appear. Parameters of the Python APF
    planners (``getParameters()``) are added in OMPL's number format.
    """
    problem.setup.setPlanner(planner)
    problem.setup.setup()
    settings = _declared(problem.setup.print(), "Declared parameters:")
    settings.update(_declared(planner.printSettings(), "Declared parameters for planner"))
    if hasattr(planner, "getParameters"):
        settings.update({k: f"{v:.6g}" if isinstance(v, float) else str(v)
                         for k, v in planner.getParameters().items()})
    return dict(sorted(settings.items()))


def setup_text(problem: OmplProblem, planners: list[ob.Planner]) -> str:
    """The experiment's setup description as ``Benchmark`` writes it.

    ``SimpleSetup.print()`` of the problem (without a planner), then "Properties of
    benchmarked planners:" and each planner's ``printProperties()``. ``problem`` must be
    fresh: printing samples states.
    """
    problem.si.setup()
    text = problem.setup.print().rstrip("\n") + "\n\nProperties of benchmarked planners:\n"
    return text + "".join(p.printProperties() for p in planners)

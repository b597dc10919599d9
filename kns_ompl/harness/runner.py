"""Runs of the benchmark: picklable tasks, one paired run per task, and where the runs execute.

Paired design: :func:`run_task` plans once, then applies every configured
post-processor to a copy of that raw path, timing each and measuring each
result with :func:`kns_ompl.postprocess.evaluate.evaluate`. It builds its own
OMPL objects from the plain :class:`Task` record (OMPL objects do not pickle),
so a task runs the same in this process, in a worker process or on another
machine.

Executor seam: an executor turns an iterable of tasks into an iterator of
``(task, result)`` pairs in the order they finish, through one method,
``results(tasks)``, and is a context manager (``close()`` stops its workers).
It owns failures of its workers: a task whose worker died is retried once and
then reported as :func:`crashed_run`. :class:`LocalExecutor` runs the tasks
in this process (``jobs=1``) or in a pool of ``jobs`` processes;
:class:`~kns_ompl.harness.executors.DaskExecutor` on a Dask cluster. Other
executors only need the same two methods.
"""

from __future__ import annotations

import collections
import contextlib
import dataclasses
import hashlib
import math
import multiprocessing
import signal
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import TYPE_CHECKING, Iterable, Iterator

import numpy as np

from ..ompl_adapter import OmplProblem, make_problem, seed_ompl
from ..planners import make_planner
from ..scenario import Scenario
from .properties import POST_MEASURES, post_property_names

if TYPE_CHECKING:
    from .config import PlannerSpec

__all__ = [
    "Request", "Task", "derive_seed", "build_planner", "run_task", "crashed_run", "LocalExecutor",
    "prepare_process", "release_process", "CONSOLE_FILE",
    "DEFAULT_RUNS", "DEFAULT_TIME_LIMIT", "DEFAULT_MEMORY_LIMIT", "DEFAULT_SEED",
]

#: OMPL messages of the runs go to this file in the output folder (OMPL's ``*.console``).
CONSOLE_FILE = "benchmark.console"

DEFAULT_RUNS = 100              # runs per planner and experiment (OMPL's Request::runCount)
DEFAULT_TIME_LIMIT = 5.0        # [s] per run (OMPL's Request::maxTime)
DEFAULT_MEMORY_LIMIT = 4096.0   # [MB] per run (OMPL's Request::maxMem)
DEFAULT_SEED = 1


@dataclasses.dataclass(frozen=True)
class Request:
    """What every run of a benchmark gets, as OMPL's ``Benchmark::Request``.

    Attributes
    ----------
    time_limit : float
        Planning time per run [s]; 5.0 by default.
    memory_limit : float
        Memory a run may add to its process before planning is stopped [MB]; 4096 by default.
    runs : int
        Runs per planner and experiment; 100 by default.
    seed : int
        Root of the runs' seeds (:func:`derive_seed`); 1 by default.
    """

    time_limit: float = DEFAULT_TIME_LIMIT
    memory_limit: float = DEFAULT_MEMORY_LIMIT
    runs: int = DEFAULT_RUNS
    seed: int = DEFAULT_SEED


@dataclasses.dataclass(frozen=True)
class Task:
    """One run: plain data, picklable, self-contained (the scenario travels with it).

    Attributes
    ----------
    experiment : str
        Experiment name (the scenario's label in the config).
    scenario : Scenario
    planner : PlannerSpec
    postprocessors : tuple of PostSpec
    run : int
        Run index within (experiment, planner), from 0.
    seed : int
        OMPL seed of this run, from :func:`derive_seed`.
    time_limit : float [s]
    memory_limit : float [MB]
    """

    experiment: str
    scenario: Scenario
    planner: PlannerSpec
    postprocessors: tuple
    run: int
    seed: int
    time_limit: float = DEFAULT_TIME_LIMIT
    memory_limit: float = DEFAULT_MEMORY_LIMIT

    @property
    def key(self) -> tuple[str, str, int]:
        """``(experiment, planner label, run)``: unique within a benchmark."""
        return self.experiment, self.planner.label, self.run


def derive_seed(*parts) -> int:
    """A seed in [1, 2**31 - 1] from ``parts`` (BLAKE2b of their text; independent of order of execution).

    >>> derive_seed(1, "SE01", "RRTConnect", 0) == derive_seed(1, "SE01", "RRTConnect", 0)
    True
    """
    text = "\x1f".join(str(p) for p in parts).encode()
    value = int.from_bytes(hashlib.blake2b(text, digest_size=8).digest(), "big")
    return value % (2**31 - 1) + 1


def build_planner(problem: OmplProblem, spec: PlannerSpec):
    """Planner ``spec`` on ``problem``: the scenario's parameters for it, then the config's, named ``spec.label``."""
    params = {**problem.scenario.params_for(spec.name), **spec.params}
    planner = make_planner(spec.name, problem.si, **params)
    planner.setName(spec.label)
    return planner


def _clean(value):
    """A property value as stored: bool -> 0/1, numpy -> Python, NaN/inf -> None (OMPL's empty value)."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return int(bool(value))
    if isinstance(value, (int, np.integer)):
        return int(value)
    value = float(value)
    return value if math.isfinite(value) else None


def run_task(task: Task) -> dict:
    """Plan once, post-process the raw path with every configured post-processor, measure everything.

    OMPL is seeded with ``task.seed`` before anything is built, and each
    post-processor with ``derive_seed(task.seed, label)`` before it runs, so
    the same task gives the same values (timings and memory aside) in any
    process and any order, as long as the planner stops on its own rather
    than at the time limit.

    Returns
    -------
    dict
        ``key`` (:attr:`Task.key`), ``properties`` (``{"name TYPE": value}``:
        :data:`BASE_PROPERTIES` and, per post-processor, :func:`post_property_names`;
        booleans as 0/1, missing or non-finite values as None), ``warnings``
        (one line per planner or post-processor that raised) and ``seconds``
        (wall-clock time of the whole run [s]).
    """
    from .. import postprocess
    from ..postprocess.evaluate import evaluate
    from ._ompl import plan_run

    t_start = time.perf_counter()
    seed_ompl(task.seed)
    problem = make_problem(task.scenario)
    planner = build_planner(problem, task.planner)
    props, raw, error = plan_run(problem, planner, task.time_limit, task.memory_limit)
    warnings = [error] if error else []
    props["run index INTEGER"] = task.run
    props["seed INTEGER"] = task.seed
    checker = postprocess.PathChecker.from_problem(problem)
    for spec in task.postprocessors:
        names = post_property_names(spec.prefix)
        values = dict.fromkeys(names)
        if raw is not None:
            seed_ompl(derive_seed(task.seed, spec.label))
            try:
                t0 = time.perf_counter()
                out = postprocess.apply_to_problem(problem, spec.name, raw, checker, **spec.params)
                elapsed = time.perf_counter() - t0
                measures = evaluate(out, problem.world)
            except Exception as exc:  # a failing post-processor leaves its properties empty
                warnings.append(f"post-processor {spec.label}: {type(exc).__name__}: {exc}")
            else:
                for name, (_, _, key) in zip(names, POST_MEASURES):
                    values[name] = elapsed if key is None else measures[key]
        props.update(values)
    return {
        "key": task.key,
        "properties": {k: _clean(v) for k, v in sorted(props.items())},
        "warnings": warnings,
        "seconds": time.perf_counter() - t_start,
    }


def crashed_run(task: Task, reason: str) -> dict:
    """The result recorded for a task whose worker died: OMPL's ``Crash`` status, nothing measured."""
    from ._ompl import CRASH

    props = {"status ENUM": CRASH, "solved BOOLEAN": 0, "run index INTEGER": task.run, "seed INTEGER": task.seed}
    return {"key": task.key, "properties": props, "warnings": [f"run {task.key}: {reason}"], "seconds": 0.0}


# --------------------------------------------------------------------------------------
# Executors
# --------------------------------------------------------------------------------------

_MESSAGES = contextlib.ExitStack()


def prepare_process(console: str | Path | None = None, quiet: bool = True) -> None:
    """Make this process ready to run tasks: OMPL's messages to ``console`` (appended), numba kernels loaded.

    Called once in each worker process; ``quiet`` also sets OMPL's log level to warnings.
    """
    from .. import postprocess
    from ..ompl_adapter import quiet_ompl
    from ._ompl import messages_to

    if quiet:
        quiet_ompl()
    _MESSAGES.enter_context(messages_to(console))
    postprocess.warm_up()


def release_process() -> None:
    """Undo :func:`prepare_process`: OMPL's messages go where they went before."""
    _MESSAGES.close()


def _ready() -> None:
    """No-op task: makes the pool start a worker (see :meth:`LocalExecutor.start`)."""


def _prepare_worker(console) -> None:
    """Pool initializer: Ctrl-C is the main process's to handle (it stops the workers); then prepare."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    prepare_process(console)


IN_FLIGHT_PER_JOB = 2  # tasks queued per worker process


class LocalExecutor:
    """Run tasks on this machine: in this process (``jobs=1``) or in ``jobs`` worker processes.

    Parameters
    ----------
    jobs : int, default 1
        Number of processes; 1 runs the tasks one after the other in this process.
    console : path, optional
        File that receives OMPL's messages during the runs (appended; every process
        writes to it). ``None`` leaves them on the console.
    run : callable, default run_task
        ``run(task) -> result``, a picklable module-level function.

    Notes
    -----
    Workers are forked from this process once it has loaded the compiled kernels, so
    they start at once (elsewhere they are spawned); each builds its own OMPL objects
    per task. The pool starts with :meth:`start`, or with the first
    :meth:`results`. At most ``IN_FLIGHT_PER_JOB * jobs``
    tasks are in flight, so a worker finds its next task queued while this process
    records the last result.
    When a worker dies (a crash inside OMPL), the tasks in flight are retried one at a
    time; a task whose worker dies again is reported by :func:`crashed_run`.
    """

    def __init__(self, jobs: int = 1, console: str | Path | None = None, run=run_task):
        if int(jobs) < 1:
            raise ValueError(f"jobs must be >= 1, got {jobs}")
        self.jobs = int(jobs)
        self.run = run
        self.console = None if console is None else str(console)
        self._pool: ProcessPoolExecutor | None = None
        self._prepared = False

    def __enter__(self) -> "LocalExecutor":
        return self

    def __exit__(self, kind, value, tb) -> None:
        self.close(force=kind is not None)

    def start(self) -> None:
        """Start the worker processes now (optional), so they get ready while the caller prepares tasks."""
        if self.jobs > 1 and self._pool is None:
            self._pool = self._new_pool()
            for _ in range(self.jobs):
                self._pool.submit(_ready)

    def results(self, tasks: Iterable[Task]) -> Iterator[tuple[Task, dict]]:
        """Run ``tasks``; yields ``(task, result of run_task)`` as each finishes."""
        if self.jobs == 1:
            return self._serial(tasks)
        return self._parallel(tasks)

    def close(self, force: bool = False) -> None:
        """Stop the workers and restore OMPL's console; ``force`` abandons the tasks in flight."""
        if self._pool is not None:
            self._stop_pool(self._pool, force)
            self._pool = None
        if self._prepared:
            release_process()
            self._prepared = False

    # -- serial --------------------------------------------------------------------------
    def _serial(self, tasks):
        if not self._prepared:
            prepare_process(self.console, quiet=False)
            self._prepared = True
        for task in tasks:
            yield task, self.run(task)

    # -- process pool ---------------------------------------------------------------------
    def _new_pool(self) -> ProcessPoolExecutor:
        from .. import postprocess

        if "fork" in multiprocessing.get_all_start_methods():
            postprocess.warm_up()  # once here; the forked workers inherit the loaded kernels
            ctx = multiprocessing.get_context("fork")
        else:  # pragma: no cover - platforms without fork
            ctx = multiprocessing.get_context("spawn")
        return ProcessPoolExecutor(max_workers=self.jobs, mp_context=ctx, initializer=_prepare_worker,
                                   initargs=(self.console,))

    @staticmethod
    def _stop_pool(pool: ProcessPoolExecutor, force: bool = True) -> None:
        if force:  # there is no public way to stop a busy worker
            for proc in list((getattr(pool, "_processes", None) or {}).values()):
                if proc.is_alive():
                    proc.terminate()
        pool.shutdown(wait=True, cancel_futures=True)

    def _parallel(self, tasks):
        queue = collections.deque(tasks)
        retry: collections.deque = collections.deque()
        attempts: dict = {}
        inflight: dict = {}
        self._pool = self._pool or self._new_pool()
        while queue or retry or inflight:
            while retry and not inflight:  # a suspect runs alone, so a second death is its own
                task = retry.popleft()
                inflight[self._pool.submit(self.run, task)] = task
            while not retry and queue and len(inflight) < IN_FLIGHT_PER_JOB * self.jobs:
                task = queue.popleft()
                inflight[self._pool.submit(self.run, task)] = task
            done, _ = wait(inflight, return_when=FIRST_COMPLETED)
            suspects = []
            for future in done:
                task = inflight.pop(future)
                try:
                    result = future.result()
                except BrokenProcessPool:
                    suspects.append(task)
                    continue
                yield task, result
            if not suspects:
                continue
            wait(inflight)
            for future, task in list(inflight.items()):
                if isinstance(future.exception(), BrokenProcessPool):
                    suspects.append(task)
                else:
                    yield task, future.result()
            inflight.clear()
            self._stop_pool(self._pool)
            self._pool = self._new_pool()
            for task in suspects:
                attempts[task.key] = attempts.get(task.key, 0) + 1
                if attempts[task.key] >= 2:
                    yield task, crashed_run(task, "the worker process died (twice)")
                else:
                    retry.append(task)

"""Run a benchmark config: experiments into ``benchmark.db``, one OMPL log per finished experiment.

:func:`run_benchmark` is what ``kns-ompl bench`` calls. Each scenario of the
config is one OMPL experiment; its runs (planners x runs) go to an executor
(:class:`~kns_ompl.harness.runner.LocalExecutor` unless another is given),
and this process, the only writer, commits every result to the database as it
arrives. When all runs of an experiment are in the database, its log is
written from the database, so log and database hold the same numbers.
"""

from __future__ import annotations

import dataclasses
import datetime
import hashlib
import json
import socket
import subprocess
import time
from pathlib import Path

from ..ompl_adapter import make_problem, ompl_version
from .config import BenchmarkConfig
from .db import BenchmarkDB, ExperimentRecord, PlannerRecord, check_database, parse_settings
from .lock import output_lock
from .logfile import block_text, format_log, log_name, write_log
from .progress import Progress
from .runner import CONSOLE_FILE, LocalExecutor, Task, build_planner, derive_seed

__all__ = ["run_benchmark", "BenchmarkSummary", "ExperimentPlan", "plan_experiments", "export_log", "DB_FILE"]

DB_FILE = "benchmark.db"
#: Changes when the runs' properties change meaning, so --resume never mixes the two.
PROPERTIES_VERSION = 1


@dataclasses.dataclass
class ExperimentPlan:
    """One experiment of a config: its database rows (written with the first run) and its tasks."""

    name: str
    config_hash: str
    record: ExperimentRecord
    planners: dict          # planner label -> PlannerRecord
    tasks: list             # every Task, in execution order
    done: set = dataclasses.field(default_factory=set)   # (planner label, run index) in the database
    repaired: int = 0       # surplus runs (duplicates, beyond the config) that --resume deleted

    @property
    def pending(self) -> list:
        return [t for t in self.tasks if (t.planner.label, t.run) not in self.done]

    @property
    def complete(self) -> bool:
        return len(self.done) >= len(self.tasks)


@dataclasses.dataclass
class BenchmarkSummary:
    """What :func:`run_benchmark` did.

    ``experiments``: ``[{"name", "id", "runs", "done", "resumed", "repaired", "log"}]`` (``repaired``:
    surplus runs ``--resume`` deleted: duplicates, or runs beyond the config); ``ran``: runs
    executed now; ``skipped``: runs found finished in the database (``--resume``);
    ``warnings``: ``{message: count}``; ``seconds``: wall-clock time.
    """

    database: Path
    experiments: list
    ran: int
    skipped: int
    warnings: dict
    seconds: float


def _cpu_info() -> str:
    """What OMPL's ``machine::getCPUInfo`` gives on Linux: ``lscpu``; else the ``model name`` line."""
    try:
        return subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        pass
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line + "\n"
    except OSError:
        pass
    return ""


def _fingerprint(config: BenchmarkConfig, name: str, scenario) -> str:
    """``cfg-`` and 16 hex digits identifying everything that decides an experiment's rows."""
    s = scenario
    data = {
        "version": PROPERTIES_VERSION, "experiment": name,
        "scenario": [s.start.tolist(), s.goal.tolist(), s.bounds.tolist(), s.robot_radius, s.discs.tolist(),
                     s.boxes.tolist(), s.goal_tolerance, s.collision_resolution, s.planner_params],
        "planners": [(p.name, p.label, p.params) for p in config.planners],
        "postprocessors": [(p.name, p.label, p.resolved) for p in config.postprocessors],
        "runs": config.runs, "time_limit": config.time_limit, "memory_limit": config.memory_limit,
        "seed": config.seed,
    }
    text = json.dumps(data, sort_keys=True, default=str)
    return "cfg-" + hashlib.blake2b(text.encode(), digest_size=8).hexdigest()


def _setup_header(config: BenchmarkConfig, name: str, scenario) -> str:
    from ..postprocess import format_spec

    try:
        from importlib.metadata import version

        kns = version("kns-ompl")
    except Exception:  # pragma: no cover - not installed
        kns = "unknown"
    lines = [f"kns-ompl {kns} benchmark {config.name!r} ({config.source}), experiment {name}",
             f"scenario {scenario.name}: {scenario.description or 'no description'}"
             + (f" ({scenario.path})" if scenario.path else ""),
             f"runs seeded from {config.seed}: derive_seed(seed, experiment, planner, run); "
             f"post-processor seeds derive_seed(run seed, label)",
             "post-processors, each applied to a copy of every run's raw path:"]
    lines += [f"  {p.label} = {format_spec(p.name, p.resolved)}" for p in config.postprocessors]
    return "\n".join(lines) + "\n\n"


def plan_experiments(config: BenchmarkConfig) -> list[ExperimentPlan]:
    """Experiment records, planner records (with OMPL's common properties) and tasks of ``config``.

    Builds each scenario's OMPL problem and planners here, once, to read the setup
    description and the planners' settings as OMPL's ``Benchmark`` records them.
    """
    from ._ompl import planner_settings, setup_text

    host, cpu = socket.gethostname(), block_text(_cpu_info())
    date = datetime.datetime.now().strftime("%Y-%m-%d %H:%M:%S")
    plans = []
    for name, scenario in config.scenarios:
        planners, instances = {}, []
        for spec in config.planners:
            problem = make_problem(scenario)
            planner = build_planner(problem, spec)
            planners[spec.label] = PlannerRecord(f"geometric_{spec.label}", planner_settings(problem, planner))
            instances.append(planner)
        key = _fingerprint(config, name, scenario)
        record = ExperimentRecord(
            name=name, timelimit=config.time_limit, memorylimit=config.memory_limit, runcount=config.runs,
            version=f"OMPL {ompl_version()}", hostname=host, cpuinfo=cpu, date=date, seed=str(config.seed),
            setup=block_text(_setup_header(config, name, scenario) + setup_text(make_problem(scenario), instances)),
            properties={"config_hash TEXT": key, "obstacles INTEGER": scenario.obstacle_count,
                        "robot_radius REAL": float(scenario.robot_radius)})
        tasks = [Task(name, scenario, spec, config.postprocessors, run,
                      derive_seed(config.seed, name, spec.label, run), config.time_limit, config.memory_limit)
                 for run in range(config.runs) for spec in config.planners]
        plans.append(ExperimentPlan(name, key, record, planners, tasks))
    return plans


def export_log(db: BenchmarkDB, experiment_id: int, out_dir, planner_order: list[str] | None = None) -> Path:
    """Write the OMPL log of experiment ``experiment_id`` from the database into ``out_dir``."""
    experiment = db.experiment(experiment_id)
    ids = db.planner_ids(experiment_id)
    order = [n for n in (planner_order or []) if n in ids] + [n for n in ids if n not in (planner_order or [])]
    planners = []
    for name in order:
        props, rows = db.planner_runs(experiment_id, ids[name])
        planners.append({"name": name, "settings": parse_settings(db.settings(ids[name])),
                         "properties": props, "rows": rows})
    text = format_log(experiment, {"status": db.enum("status")}, planners)
    return write_log(Path(out_dir) / log_name(experiment["name"], experiment_id), text)


def run_benchmark(config: BenchmarkConfig, out_dir, jobs: int = 1, resume: bool = False, executor=None,
                  progress: bool | None = None) -> BenchmarkSummary:
    """Run ``config``, writing ``out_dir/benchmark.db`` and one ``.log`` per finished experiment.

    Parameters
    ----------
    config : BenchmarkConfig
    out_dir : path
        Created if missing. An existing database keeps its experiments; new ones are added.
    jobs : int, default 1
        Worker processes of the default :class:`LocalExecutor` (1 = this process).
    resume : bool, default False
        Complete the latest experiment of the same name and configuration found in the
        database instead of starting a new one; only its missing runs are run.
    executor : optional
        Anything with ``results(tasks)`` and ``close()`` (see :mod:`.runner`), such as a
        :class:`~.executors.DaskExecutor`; by default ``LocalExecutor(jobs)``, with OMPL's
        messages in ``out_dir/benchmark.console``. It is closed on return.
    progress : bool, optional
        Show a progress bar; default: on a terminal outside CI.

    Interrupting (Ctrl-C) stops the workers and leaves every finished run committed;
    run again with ``resume=True`` to finish.

    Raises
    ------
    FolderInUse
        Another process is running a benchmark into ``out_dir`` (:mod:`.lock`).
    ConfigError
        ``out_dir/benchmark.db`` exists but is not a benchmark database (left untouched).
    """
    from ._ompl import messages_to

    t0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with output_lock(out):  # one writer per folder: a second process fails here, before touching anything
        check_database(out / DB_FILE)
        executor = executor or LocalExecutor(jobs, console=out / CONSOLE_FILE)
        with executor:
            if hasattr(executor, "start"):
                executor.start()  # workers get ready while the experiments are prepared
            with messages_to(out / CONSOLE_FILE):
                plans = plan_experiments(config)
            summary = _run_plans(config, plans, out, resume, executor, progress)
    summary.seconds = time.perf_counter() - t0
    return summary


def _run_plans(config: BenchmarkConfig, plans: list, out: Path, resume: bool, executor, progress) -> BenchmarkSummary:
    """Resume bookkeeping, then run the pending tasks on ``executor``, committing each run."""
    from ._ompl import status_names

    summary = BenchmarkSummary(out / DB_FILE, [], 0, 0, {}, 0.0)
    with BenchmarkDB(out / DB_FILE, enums={"status": status_names()}) as db:
        resumed = set()
        for plan in plans:
            found = db.find_experiment(plan.name, plan.config_hash) if resume else None
            if found is not None:
                plan.record.id = found
                ids = db.planner_ids(found)
                for rec in plan.planners.values():  # new runs join the planner rows of the earlier ones
                    rec.id = ids.get(rec.name)
                names = {rec.name: label for label, rec in plan.planners.items()}
                surplus = db.surplus_runs(found, {(plan.planners[t.planner.label].name, t.run) for t in plan.tasks})
                if surplus:  # two writers or an older version left duplicates: keep each run's first row
                    db.delete_runs(surplus)
                    plan.repaired = len(surplus)
                plan.done = {(names[n], i) for n, i in db.finished_runs(found) if n in names}
                resumed.add(plan.name)
                summary.skipped += len(plan.done)
        by_key = {(plan.name, label): (plan, rec) for plan in plans for label, rec in plan.planners.items()}
        totals = {spec.label: len(config.scenarios) * config.runs for spec in config.planners}
        done = {label: sum(1 for plan in plans for (lab, _) in plan.done if lab == label) for label in totals}
        logs = {}
        with Progress(totals, done, enabled=progress) as bar:
            for plan in plans:
                if plan.complete and plan.record.id is not None:
                    logs[plan.name] = _log(db, plan, out)
            pending = [task for plan in plans for task in plan.pending]
            for task, result in executor.results(pending):
                plan, planner = by_key[(task.experiment, task.planner.label)]
                db.add_run(plan.record, planner, result["properties"], result["seconds"])
                plan.done.add((task.planner.label, task.run))
                summary.ran += 1
                for message in result["warnings"]:
                    if message not in summary.warnings:
                        bar.write(f"warning: {message}")
                    summary.warnings[message] = summary.warnings.get(message, 0) + 1
                bar.update(task.planner.label)
                if plan.complete:
                    logs[plan.name] = _log(db, plan, out)
        for plan in plans:
            summary.experiments.append({"name": plan.name, "id": plan.record.id, "runs": len(plan.tasks),
                                        "done": len(plan.done), "resumed": plan.name in resumed,
                                        "repaired": plan.repaired, "log": logs.get(plan.name)})
    return summary


def _log(db: BenchmarkDB, plan: ExperimentPlan, out: Path) -> Path:
    return export_log(db, plan.record.id, out, [rec.name for rec in plan.planners.values()])

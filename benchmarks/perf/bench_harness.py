"""Speed benchmark of the benchmark harness (``kns-ompl bench``): overhead per run and ``--jobs`` scaling.

Overhead: a config of ``OVERHEAD_RUNS`` grid-APF runs on SE09 (post-processors
``kns`` and ``rdp``, plus the raw path ``none``) runs in a fresh process with
``run_benchmark(..., jobs=1)``.  Its wall time is compared with the sum of the
planning and post-processing times the harness records (``time`` and every
``<post> time`` column), and the difference is split by wrapping the harness's
stages (nothing in the harness is changed): start-up once per process
(OMPL console, numba kernels), once per experiment (setup text, log file) and
per run (problem set-up, OMPL's run properties, measuring each path, the
database commit).  "per run" is everything but the once-per-process and
once-per-experiment parts, divided by the run count.

Throughput: ``benchmarks/perf/harness100.toml`` (100 runs, the paper's
post-processors) with ``--jobs 1`` and ``--jobs 2``, each in a fresh process
that does what ``kns-ompl bench CONFIG --out DIR --jobs N`` does
(``run_benchmark``), wall time measured by the parent, in the order 1, 2, 2, 1
(full) or 1, 2 (quick); ratio of medians.  Also the steady-state ratio (time
between the 10th and the last finished run, so without start-up) and, before
and after, the same ratio for a pure-Python CPU loop run twice in one process
and once in each of two processes: what this machine gave two processes then.

Usage::

    python benchmarks/perf/bench_harness.py [--quick]

or ``run(quick) -> list[dict]`` from a driver.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import multiprocessing
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

try:  # imported as part of a package
    from . import _common as C
except ImportError:  # run as a script / imported by file path
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import _common as C  # type: ignore[no-redef]

C.ensure_repo_on_path()

HERE = Path(__file__).resolve().parent
CONFIG_100 = HERE / "harness100.toml"
#: Runs of the overhead config (full, quick).
OVERHEAD_RUNS = 100
QUICK_OVERHEAD_RUNS = 20
OVERHEAD_CONFIG = {
    "name": "overhead", "runs": OVERHEAD_RUNS, "time_limit": 5.0, "memory_limit": 1024, "seed": 1,
    "scenarios": ["SE09"], "planners": ["grid-apf"], "postprocessors": ["kns", "rdp"],
}
#: Targets of the issue: overhead per run [ms], --jobs 2 / --jobs 1 speed-up [-].
TARGET_OVERHEAD_MS = 5.0
TARGET_SPEEDUP = 1.7
#: Iterations of the calibration loop [-] (about 0.5 s of one core).
CPU_LOOP = 15_000_000

# Harness stages timed in the overhead run: (label, module, attribute, kind).
# kind "process": once per process; "experiment": once per experiment; "run": per run.
STAGES = (
    ("start-up: OMPL console, numba kernels", "kns_ompl.harness.runner", "prepare_process", "process"),
    ("experiment set-up text (SimpleSetup.print, planner properties)", "kns_ompl.harness.benchmark",
     "plan_experiments", "experiment"),
    ("experiment log file", "kns_ompl.harness.benchmark", "_log", "experiment"),
    ("problem set-up (make_problem)", "kns_ompl.harness.runner", "make_problem", "run"),
    ("planner set-up (build_planner)", "kns_ompl.harness.runner", "build_planner", "run"),
    ("run properties besides planning (plan_run)", "kns_ompl.harness._ompl", "plan_run", "run"),
    ("measuring each path (evaluate)", "kns_ompl.postprocess.evaluate", "evaluate", "run"),
    ("database commit (add_run)", "kns_ompl.harness.db", "BenchmarkDB.add_run", "run"),
)


# --------------------------------------------------------------------------
# Overhead (runs in a fresh process: python bench_harness.py --measure OUT RUNS)
# --------------------------------------------------------------------------
@contextlib.contextmanager
def _timed_stages(totals: dict):
    """Wrap every ``STAGES`` callable so its wall time adds up in ``totals[label]`` [s]."""
    import importlib

    undo = []
    for label, module, attr, _kind in STAGES:
        owner = importlib.import_module(module)
        *path, name = attr.split(".")
        for part in path:
            owner = getattr(owner, part)
        original = getattr(owner, name)
        totals[label] = 0.0

        def wrapper(*args, _f=original, _label=label, **kw):
            t0 = time.perf_counter()
            try:
                return _f(*args, **kw)
            finally:
                totals[_label] += time.perf_counter() - t0

        setattr(owner, name, wrapper)
        undo.append((owner, name, original))
    try:
        yield totals
    finally:
        for owner, name, original in undo:
            setattr(owner, name, original)


def _recorded_seconds(db_path: Path) -> tuple[float, float, int]:
    """Sums [s] of the planning ``time`` and of every ``<post> time`` column, and the run count."""
    with contextlib.closing(sqlite3.connect(db_path)) as con:
        cols = [r[1] for r in con.execute("PRAGMA table_info(runs)")]
        post = [c for c in cols if c.endswith("_time")]
        plan, n = con.execute("SELECT COALESCE(SUM(time), 0), COUNT(*) FROM runs").fetchone()
        pp = sum(con.execute(f"SELECT COALESCE(SUM({c}), 0) FROM runs").fetchone()[0] for c in post)
    return float(plan), float(pp), int(n)


def measure_overhead(out_dir: str, runs: int) -> dict:
    """Run the overhead config in this process (jobs=1); wall time, recorded times and stage totals [s]."""
    from kns_ompl.harness import config_from_dict, run_benchmark

    config = config_from_dict(dict(OVERHEAD_CONFIG, runs=runs), source="bench_harness")
    totals: dict = {}
    with _timed_stages(totals):
        t0 = time.perf_counter()
        run_benchmark(config, out_dir, jobs=1, progress=False)
        wall = time.perf_counter() - t0
    plan, post, n = _recorded_seconds(Path(out_dir) / "benchmark.db")
    return {"wall_s": wall, "planning_s": plan, "postprocessing_s": post, "runs": n, "stages_s": totals}


def _overhead_row(runs: int, tmp: Path) -> dict:
    out = tmp / "overhead"
    proc = subprocess.run([sys.executable, __file__, "--measure", str(out), str(runs)],
                          capture_output=True, text=True, check=True)
    m = json.loads(proc.stdout.strip().splitlines()[-1])
    n = m["runs"]
    stages = m["stages_s"]
    kinds = {label: kind for label, *_, kind in STAGES}
    stages["run properties besides planning (plan_run)"] -= m["planning_s"]  # the planning itself is recorded
    overhead = m["wall_s"] - m["planning_s"] - m["postprocessing_s"]
    once = sum(v for k, v in stages.items() if kinds[k] != "run")
    per_run = (overhead - once) / n
    stages["other (run loop, progress, pickling, ...)"] = overhead - sum(stages.values())
    kinds["other (run loop, progress, pickling, ...)"] = "run"
    return {
        "bench": "harness", "row": "overhead", "runs": n, "wall_ms": 1e3 * m["wall_s"],
        "recorded_ms": 1e3 * (m["planning_s"] + m["postprocessing_s"]),
        "overhead_ms": 1e3 * overhead, "once_ms": 1e3 * once,
        "overhead_per_run_ms": 1e3 * per_run, "amortised_per_run_ms": 1e3 * overhead / n,
        "stages": [{"stage": k, "kind": kinds[k], "total_ms": 1e3 * v,
                    "per_run_ms": 1e3 * v / n if kinds[k] == "run" else None}
                   for k, v in sorted(stages.items(), key=lambda kv: -kv[1])],
    }


# --------------------------------------------------------------------------
# Throughput
# --------------------------------------------------------------------------
#: Finished runs [-] before the steady-state window of the throughput row opens.
STEADY_AFTER = 10


def measure_jobs(out_dir: str, jobs: int) -> dict:
    """Run ``CONFIG_100`` in this process with ``jobs`` workers; the time [s] at which each run was committed."""
    from kns_ompl.harness import BenchmarkDB, load_config, run_benchmark

    stamps = []
    original = BenchmarkDB.add_run
    t0 = time.perf_counter()

    def add_run(self, *args, **kw):
        stamps.append(time.perf_counter() - t0)
        return original(self, *args, **kw)

    BenchmarkDB.add_run = add_run
    try:
        run_benchmark(load_config(CONFIG_100), out_dir, jobs=jobs, progress=False)
    finally:
        BenchmarkDB.add_run = original
    return {"stamps_s": stamps}


def _bench_wall(jobs: int, out: Path) -> tuple[float, float]:
    """(process wall time [s], steady-state time per run [s]) of one fresh ``measure_jobs`` process."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, __file__, "--measure-jobs", str(out), str(jobs)],
                          capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t0
    stamps = json.loads(proc.stdout.strip().splitlines()[-1])["stamps_s"]
    return wall, (stamps[-1] - stamps[STEADY_AFTER - 1]) / (len(stamps) - STEADY_AFTER)


def _cpu_loop(n: int) -> float:
    t0 = time.perf_counter()
    s = 0
    for i in range(n):
        s += i
    return time.perf_counter() - t0


def _cpu_scaling() -> float:
    """(2 loops in 1 process) / (1 loop in each of 2 processes): ~2 on two idle cores."""
    serial = _cpu_loop(CPU_LOOP) + _cpu_loop(CPU_LOOP)
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(2) as pool:
        t0 = time.perf_counter()
        pool.map(_cpu_loop, [CPU_LOOP, CPU_LOOP])
        parallel = time.perf_counter() - t0
    return serial / parallel


def _throughput_row(quick: bool, tmp: Path) -> dict:
    order = (1, 2) if quick else (1, 2, 2, 1)
    cpu = _cpu_scaling()
    walls: dict = {1: [], 2: []}
    steady: dict = {1: [], 2: []}
    for k, jobs in enumerate(order):
        wall, per_run = _bench_wall(jobs, tmp / f"jobs{jobs}-{k}")
        walls[jobs].append(wall)
        steady[jobs].append(per_run)
    one, two = statistics.median(walls[1]), statistics.median(walls[2])
    _, _, n = _recorded_seconds(tmp / "jobs1-0" / "benchmark.db")
    return {"bench": "harness", "row": "throughput", "runs": n, "jobs1_ms": 1e3 * one, "jobs2_ms": 1e3 * two,
            "speedup": C.ratio(one, two), "repeats": len(walls[1]), "cpu_scaling": cpu,
            "steady1_ms": 1e3 * statistics.median(steady[1]), "steady2_ms": 1e3 * statistics.median(steady[2]),
            "steady_speedup": C.ratio(statistics.median(steady[1]), statistics.median(steady[2])),
            "cpu_scaling_after": _cpu_scaling()}


def run(quick: bool = False) -> list[dict]:
    """The overhead row (with its stage breakdown) and the ``--jobs`` throughput row."""
    with tempfile.TemporaryDirectory(prefix="kns-bench-harness-") as tmp:
        runs = QUICK_OVERHEAD_RUNS if quick else OVERHEAD_RUNS
        return [_overhead_row(runs, Path(tmp)), _throughput_row(quick, Path(tmp))]


def targets(rows: list[dict]) -> list[dict]:
    """The issue's two harness targets."""
    over = next(r for r in rows if r["row"] == "overhead")
    thr = next(r for r in rows if r["row"] == "throughput")
    return [
        {"what": f"harness overhead per run ({over['runs']} grid-APF runs, 3 paths measured per run)",
         "value": f"{over['overhead_per_run_ms']:.1f} ms", "target": f"<= {TARGET_OVERHEAD_MS:.0f} ms",
         "met": over["overhead_per_run_ms"] <= TARGET_OVERHEAD_MS},
        {"what": f"`--jobs 2` vs `--jobs 1` wall time, {thr['runs']} runs (steady state "
                 f"{C.fmt_ratio(thr['steady_speedup'])}; a CPU loop on 2 processes: {thr['cpu_scaling']:.2f}x "
                 f"before, {thr['cpu_scaling_after']:.2f}x after)",
         "value": C.fmt_ratio(thr["speedup"]), "target": f">= {TARGET_SPEEDUP}x",
         "met": thr["speedup"] >= TARGET_SPEEDUP},
    ]


def markdown(rows: list[dict]) -> str:
    over = next(r for r in rows if r["row"] == "overhead")
    thr = next(r for r in rows if r["row"] == "throughput")
    lines = [
        f"Overhead, {over['runs']} grid-APF runs on SE09 (`kns`, `rdp`, `none` measured per run), jobs 1: "
        f"wall {over['wall_ms']:.0f} ms, recorded planning + post-processing {over['recorded_ms']:.0f} ms, "
        f"overhead {over['overhead_ms']:.0f} ms = {over['once_ms']:.0f} ms once + "
        f"**{over['overhead_per_run_ms']:.1f} ms per run** ({over['amortised_per_run_ms']:.1f} ms per run "
        "with the one-off start-up spread over the runs).",
        "",
        "| stage (not counted as planning or post-processing) | once per | total [ms] | per run [ms] |",
        "|---|---|---:|---:|",
    ]
    for s in over["stages"]:
        per = "-" if s["per_run_ms"] is None else f"{s['per_run_ms']:.2f}"
        lines.append(f"| {s['stage']} | {s['kind']} | {s['total_ms']:.0f} | {per} |")
    lines += [
        "",
        f"Throughput, `kns-ompl bench benchmarks/perf/harness100.toml --jobs N` ({thr['runs']} runs), "
        f"median of {thr['repeats']} fresh process(es) per N; steady state: per run from the "
        f"{STEADY_AFTER}th finished run on.",
        "",
        "| | `--jobs 1` | `--jobs 2` | ratio |",
        "|---|---:|---:|---:|",
        f"| wall time, start-up included | {thr['jobs1_ms'] / 1e3:.2f} s | {thr['jobs2_ms'] / 1e3:.2f} s "
        f"| {C.fmt_ratio(thr['speedup'])} |",
        f"| steady state, per run | {thr['steady1_ms']:.1f} ms | {thr['steady2_ms']:.1f} ms "
        f"| {C.fmt_ratio(thr['steady_speedup'])} |",
        f"| pure-Python CPU loop, 2 loops (before / after) | 1 process | 2 processes "
        f"| {thr['cpu_scaling']:.2f}x / {thr['cpu_scaling_after']:.2f}x |",
    ]
    return "\n".join(lines)


def print_report(rows: list[dict]) -> None:
    print("Benchmark harness: overhead per run and --jobs throughput")
    print(markdown(rows))
    for t in targets(rows):
        print(f"target {t['target']}: {t['what']}: {t['value']} -> {'met' if t['met'] else 'MISSED'}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help=f"{QUICK_OVERHEAD_RUNS} overhead runs, one --jobs 1 / --jobs 2 pair")
    ap.add_argument("--measure", nargs=2, metavar=("OUT", "RUNS"), help=argparse.SUPPRESS)
    ap.add_argument("--measure-jobs", nargs=2, metavar=("OUT", "JOBS"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.measure or args.measure_jobs:  # the fresh processes of the two rows
        with contextlib.redirect_stdout(sys.stderr):
            if args.measure:
                result = measure_overhead(args.measure[0], int(args.measure[1]))
            else:
                result = measure_jobs(args.measure_jobs[0], int(args.measure_jobs[1]))
        print(json.dumps(result))
        return 0
    C.print_machine_info(C.machine_info(("numpy", "numba", "ompl", "python-fcl")))
    print_report(run(quick=args.quick))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""``kns-ompl bench CONFIG --out DIR``: run a benchmark config into DIR/benchmark.db and OMPL logs."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import ConfigError


def register(sub) -> None:
    p = sub.add_parser("bench", help="run a benchmark config (OMPL logs + Planner Arena database)",
                       description="Run every planner of a benchmark config on every scenario, applying every "
                                   "post-processor to each run's raw path. Writes DIR/benchmark.db (Planner "
                                   "Arena's format) and one OMPL .log per finished experiment into DIR.")
    p.add_argument("config", help="benchmark config file (.toml or .yaml); format in docs/benchmark.md")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--jobs", type=int, default=1, metavar="N", help="worker processes (default 1: serial)")
    p.add_argument("--resume", action="store_true",
                   help="complete an interrupted run of the same config in DIR instead of adding a new one")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..harness import load_config, run_benchmark
    from . import EXIT_INTERRUPTED

    if args.jobs < 1:
        raise ConfigError(f"--jobs must be >= 1, got {args.jobs}")
    cpus = os.cpu_count() or 1
    if args.jobs > 4 * cpus:
        raise ConfigError(f"--jobs {args.jobs} is more than 4x the {cpus} CPUs of this machine")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {args.out!r} is a file, not a folder")
    config = load_config(args.config)
    try:
        summary = run_benchmark(config, out, jobs=args.jobs, resume=args.resume)
    except KeyboardInterrupt:
        print(f"kns-ompl bench: interrupted; the finished runs are in {out / 'benchmark.db'}; "
              f"run again with --resume to finish", file=sys.stderr)
        return EXIT_INTERRUPTED
    for e in summary.experiments:
        state = "resumed, " if e["resumed"] else ("new (nothing to resume), " if args.resume else "")
        log = f" -> {e['log']}" if e["log"] else ""
        print(f"{e['name']:<14} experiment {e['id']}: {state}{e['done']}/{e['runs']} runs{log}")
    skipped = f", {summary.skipped} already done" if summary.skipped else ""
    print(f"{summary.ran} runs in {summary.seconds:.1f} s{skipped}; database {summary.database}")
    if summary.warnings:
        total = sum(summary.warnings.values())
        print(f"kns-ompl bench: warning: {total} problems in the runs ({len(summary.warnings)} distinct, "
              f"printed above)", file=sys.stderr)
    return 0

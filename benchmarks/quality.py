"""Path quality of every post-processor: excess over the exact shortest path, exact validity, time.

    python benchmarks/quality.py                  # full run, rewrites docs/path-quality.md and its plot
    python benchmarks/quality.py --quick          # 4 scenarios, 4 worlds, 1 RRTConnect seed, no rigid; prints only

Inputs: the scenarios SE01-SE12 (SE04 as Table 7 ran it, ``SE04-table7``; the Table 6 ``SE04`` is
reported beside it) and the 40 worlds of ``kns-ompl worlds --count 40 --seed 11``, planned with
grid APF (deterministic, once) and RRTConnect (seeds 1, 2, 3; 1 s). Only exact solutions count.
Every post-processor in the registry runs with its defaults on the same raw path, plus the
variants in ``EXTRA_SPECS``; the randomised OMPL entries get ``seed_ompl(1)`` first.

Measures per path, all by code independent of the project's collision checking
(``tests/oracles/segment_distance.py``, the exact swept-disc distance, a test oracle: this script
puts ``tests/`` on ``sys.path`` to import it):

- excess = length / shortest - 1, shortest from :func:`kns_ompl.geometry.shortest_path.shortest_path`;
- colliding: some segment passes closer than the robot radius to an obstacle (any penetration);
- clearance: the least segment distance to an obstacle minus the robot radius [m];
- new segments below the margin: for specs with ``margin``, segments that are not a piece of an
  input segment and pass closer than robot radius + margin;
- time: the least of ``--repeat`` calls of ``postprocess.apply`` [ms] (after one warm-up call per
  post-processor; a call slower than ``SLOW`` is not repeated). The post-processors run side by
  side: for each path every spec in turn, so load changes hit all of them alike. The table gives
  the median over paths, and the median over paths of the time / ``ompl-max``'s time on the same path.

Rigid bodies (full run, or ``--rigid``): the generated SE(2) maze and SE(3) window problems of
``benchmarks/rigid/make_problems.py`` (written to a temporary folder), RRTConnect seeds 1-3 (5 s),
then ``RIGID_SPECS`` through ``process_path`` on the same ``PathGeometric``. Validity is a dense
re-check: FCL collision of every state of :meth:`RigidWorld.sample_path` at a tenth of the world's
resolution (and the bounds), independent of the motion validator the post-processors use.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))  # the test oracle tests/oracles/segment_distance.py

from oracles.segment_distance import new_segments, segment_distances  # noqa: E402

from kns_ompl import load_scenario, make_problem  # noqa: E402
from kns_ompl.ompl_bridge import quiet_ompl, seed_ompl  # noqa: E402
from kns_ompl.planning import solve  # noqa: E402
from kns_ompl.postprocess import PathChecker, apply, names, parse_spec, process_path  # noqa: E402
from kns_ompl.problem.random_worlds import generate_worlds  # noqa: E402
from kns_ompl.reproduction.compute import shortest_for  # noqa: E402

SE = ["SE01", "SE02", "SE03", "SE04-table7", "SE05", "SE06", "SE07", "SE08", "SE09", "SE10", "SE11", "SE12"]
SE_EXTRA = ["SE04"]                        # Table 6's SE04, reported beside the SE mean
WORLDS = (40, 11)                          # count, seed of the generated worlds
RRT_SEEDS = (1, 2, 3)
RRT_TIME = 1.0                             # [s] RRTConnect time limit
EXTRA_SPECS = ["kns-safe:passes=0", "kns-taut:margin=0.25", "kns-taut:route=keep"]
RANDOMISED = {"ompl-reduce", "ompl-shortcut", "ompl-max"}
REFERENCE = "ompl-max"                     # the time ratio column divides by this spec's time on the same path
SLOW = 0.2                                 # [s] a call this slow is not repeated
RIGID_SPECS = ["ompl-max", "ompl-rope", "kns-taut", "kns-taut:route=keep"]
RIGID_TIME = 5.0                           # [s] RRTConnect time limit on the rigid problems
RIGID_DENSE = 0.1                          # dense re-check: states this fraction of the world's resolution apart
DOC = REPO / "docs" / "path-quality.md"
PLOT = REPO / "docs" / "path-quality.png"
BEGIN, END = "<!-- quality-table:begin -->", "<!-- quality-table:end -->"
RIGID_BEGIN, RIGID_END = "<!-- rigid-table:begin -->", "<!-- rigid-table:end -->"


def raw_paths(scenarios, quick: bool):
    """[(group, scenario, problem, planner, raw path, shortest length)] for every exact solution."""
    out, dropped = [], 0
    for group, sc in scenarios:
        problem = make_problem(sc)
        best = shortest_for(sc).length
        runs = [("grid-apf", None)] + [("rrtconnect", s) for s in (RRT_SEEDS[:1] if quick else RRT_SEEDS)]
        for planner, seed in runs:
            if seed is not None:
                seed_ompl(seed)
            result = solve(problem, planner, time_limit=RRT_TIME)
            if result.exact:
                out.append((group, sc, problem, planner, result.path, best))
            else:
                dropped += 1
    return out, dropped


def _timed(spec: str, raw, checker, repeat: int):
    """(output, least time [s]) of up to ``repeat`` calls of ``apply(spec, raw, checker)``."""
    name = parse_spec(spec)[0]
    times, out = [], None
    while len(times) < repeat and sum(times) < SLOW:
        if name in RANDOMISED:
            seed_ompl(1)
        t0 = time.perf_counter()
        out = apply(spec, raw, checker)
        times.append(time.perf_counter() - t0)
    return out, min(times)


def measure(specs: list[str], cases, repeat: int) -> dict[str, list[dict]]:
    """Rows per spec; for each path the specs run side by side (interleaved), each ``repeat`` times."""
    rows = {spec: [] for spec in specs}
    for group, sc, problem, planner, raw, best in cases:
        checker = PathChecker.from_problem(problem)
        for spec in specs:
            margin = float(parse_spec(spec)[1].get("margin", 0.0))
            out, took = _timed(spec, raw, checker, repeat)
            dist = segment_distances(out[:-1], out[1:], sc.discs, sc.boxes) - sc.robot_radius
            length = float(np.sqrt((np.diff(out, axis=0) ** 2).sum(axis=1)).sum())
            raw_length = float(np.sqrt((np.diff(raw, axis=0) ** 2).sum(axis=1)).sum())
            fresh = new_segments(out, raw)
            rows[spec].append({"group": group, "scenario": sc.name, "planner": planner, "excess": length / best - 1,
                               "colliding": bool((dist < 0).any()), "clearance": float(dist.min()),
                               "below_margin": bool(margin > 0 and (dist[fresh] <= margin).any()),
                               "longer": length > raw_length * (1 + 1e-12),
                               "ends_moved": not (np.array_equal(out[0], raw[0]) and np.array_equal(out[-1], raw[-1])),
                               "waypoints": len(out), "time": took})
    return rows


def summarise(spec: str, rows: list[dict], reference: list[dict] | None, planner: str) -> dict:
    mine = [r for r in rows if r["planner"] == planner]
    ref = [r for r in (reference or []) if r["planner"] == planner]

    def stat(group, key, fn):
        values = [r[key] for r in mine if r["group"] == group]
        return fn(values) if values else float("nan")

    ratio = [a["time"] / b["time"] for a, b in zip(mine, ref) if a["group"] == "SE" and b["time"] > 0]
    return {"spec": spec, "planner": planner,
            "se_mean": stat("SE", "excess", np.mean), "se_max": stat("SE", "excess", np.max),
            "se04": stat("SE04", "excess", np.mean),
            "w_mean": stat("W", "excess", np.mean), "w_max": stat("W", "excess", np.max),
            "col_se": sum(r["colliding"] for r in mine if r["group"] != "W"),
            "col_w": sum(r["colliding"] for r in mine if r["group"] == "W"),
            "below_margin": sum(r["below_margin"] for r in mine),
            "longer": sum(r["longer"] for r in mine), "ends_moved": sum(r["ends_moved"] for r in mine),
            "waypoints": float(np.mean([r["waypoints"] for r in mine])),
            "clearance": float(np.mean([r["clearance"] for r in mine])),
            "time_se": 1e3 * stat("SE", "time", np.median), "time": 1e3 * float(np.median([r["time"] for r in mine])),
            "ratio_se": float(np.median(ratio)) if ratio else float("nan"),
            "paths": len(mine)}


def table(summaries: list[dict], planner: str) -> str:
    head = ("| post-processor | SE mean / max | SE04 (Table 6) | random worlds mean / max | colliding SE + random "
            "| new segments below margin | mean waypoints | mean clearance [m] | median time SE / all [ms] "
            f"| SE time / `{REFERENCE}` |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n")
    lines = []
    for s in (s for s in summaries if s["planner"] == planner):
        lines.append(f"| `{s['spec']}` | {100 * s['se_mean']:.2f} % / {100 * s['se_max']:.2f} % | "
                     f"{100 * s['se04']:.2f} % | {100 * s['w_mean']:.3f} % / {100 * s['w_max']:.2f} % | "
                     f"{s['col_se']} + {s['col_w']} | {s['below_margin'] if 'margin' in s['spec'] else '-'} | "
                     f"{s['waypoints']:.1f} | {s['clearance']:.3f} | {s['time_se']:.2f} / {s['time']:.2f} | "
                     f"{s['ratio_se']:.2f} |")
    return head + "\n".join(lines) + "\n"


def rigid_runs(seeds, specs, out_dir: Path) -> list[dict]:
    """One row per (problem, seed, spec) on the generated rigid problems."""
    from ompl import geometric as og

    sys.path.insert(0, str(REPO / "benchmarks" / "rigid"))
    import make_problems  # noqa: PLC0415 (the benchmark's own generator)

    rows = []
    for cfg in (make_problems.maze_planar(out_dir), make_problems.window_3d(out_dir)):
        sc = load_scenario(str(cfg))
        problem = make_problem(sc)
        world, checker = problem.world, PathChecker.from_problem(problem)
        for seed in seeds:
            seed_ompl(seed)
            result = solve(problem, "rrtconnect", time_limit=RIGID_TIME)
            if not result.exact:
                continue
            raw = og.PathGeometric(problem.setup.getSolutionPath())
            for spec in ["none"] + list(specs):
                if parse_spec(spec)[0] in RANDOMISED:
                    seed_ompl(1)
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    t0 = time.perf_counter()
                    out = process_path(raw, spec, checker)
                    took = time.perf_counter() - t0
                states = problem.path_array(out)
                dense = world.sample_path(states, RIGID_DENSE * world.resolution)
                ends = problem.path_array(raw)[[0, -1]]
                rows.append({"problem": sc.name, "space": sc.space, "seed": seed, "spec": spec,
                             "length": out.length(), "states": out.getStateCount(), "time": took,
                             "valid": bool(world.states_valid(dense).all()), "dense_states": len(dense),
                             "ends_kept": bool(np.array_equal(states[[0, -1]], ends)),
                             "guard": any("wall-clock guard" in str(w.message) for w in caught)})
                print(f"  {sc.name} seed {seed} {spec}: {out.length():.3f} m, {took:.2f} s", file=sys.stderr)
    return rows


def rigid_table(rows: list[dict], specs) -> str:
    head = ("RRTConnect paths (seeds " + ", ".join(map(str, sorted({r["seed"] for r in rows}))) +
            f", {RIGID_TIME:g} s); per post-processor the length and the time of one `process_path` call "
            "(\"(guard)\": the wall-clock guard bound; \"colliding\": the dense re-check failed):\n\n"
            "| problem | seed | raw | " + " | ".join(f"`{s}`" for s in specs) + " |\n"
            "|---|---|---|" + "---|" * len(specs) + "\n")
    lines = []
    runs = sorted({(r["problem"], r["space"], r["seed"]) for r in rows})
    for problem, space, seed in runs:
        mine = {r["spec"]: r for r in rows if (r["problem"], r["seed"]) == (problem, seed)}
        cells = []
        for s in specs:
            r = mine[s]
            flags = ("" if r["valid"] else " **colliding**") + (" (guard)" if r["guard"] else "") + \
                ("" if r["ends_kept"] else " **ends moved**")
            cells.append(f"{r['length']:.2f} m, {r['time']:.2f} s{flags}")
        lines.append(f"| {problem} ({space}) | {seed} | {mine['none']['length']:.2f} m | " + " | ".join(cells) + " |")
    return head + "\n".join(lines) + "\n"


def rigid_summary(rows: list[dict], specs) -> str:
    by = {}
    for r in rows:
        by.setdefault((r["problem"], r["seed"]), {})[r["spec"]] = r
    lines = []
    for s in specs:
        if s == REFERENCE:
            continue
        ok = sum(1 for run in by.values() if run[s]["length"] <= run[REFERENCE]["length"] * (1 + 1e-9))
        lines.append(f"- `{s}`: no longer than `{REFERENCE}` in {ok} of {len(by)} runs; "
                     f"valid by the dense re-check in {sum(run[s]['valid'] for run in by.values())} of {len(by)}; "
                     f"end states kept in {sum(run[s]['ends_kept'] for run in by.values())} of {len(by)}; "
                     f"median time {np.median([run[s]['time'] for run in by.values()]):.2f} s "
                     f"(`{REFERENCE}`: {np.median([run[REFERENCE]['time'] for run in by.values()]):.2f} s); "
                     f"wall-clock guard bound in {sum(run[s]['guard'] for run in by.values())}.")
    return "\n".join(lines) + "\n"


def plot(summaries: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 5), sharey=True)
    for ax, planner in zip(axes, ("grid-apf", "rrtconnect")):
        for s in (s for s in summaries if s["planner"] == planner and s["spec"] != "none"):
            excess = 100 * s["se_mean"]
            ax.scatter(s["time_se"], excess, s=40, color="C3" if s["col_se"] + s["col_w"] else "C0")
            ax.annotate(s["spec"], (s["time_se"], excess), fontsize=7, xytext=(4, 2), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("symlog", linthresh=0.1)
        ax.set_xlabel("median time per SE path [ms]")
        ax.set_title(f"{planner} paths: SE01-SE12 mean (red: some output collides, SE or random)", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("mean excess over the shortest path [%]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _replace(doc: str, begin: str, end: str, block: str) -> str:
    return re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda _: f"{begin}\n\n{block}\n{end}", doc, flags=re.S)


def write_doc(summaries, dropped: int, elapsed: float, repeat: int, load, rigid_rows) -> None:
    doc = DOC.read_text()
    block = (f"Grid APF paths (one per environment):\n\n{table(summaries, 'grid-apf')}\n"
             f"RRTConnect paths (seeds {', '.join(map(str, RRT_SEEDS))}, {RRT_TIME:g} s):\n\n"
             f"{table(summaries, 'rrtconnect')}\n"
             f"{dropped} planning runs without an exact solution are left out (grid APF stops in a local "
             f"minimum in some generated worlds). Time per path is the least of {repeat} calls (one when it takes "
             f"over {SLOW:g} s), every post-processor in turn on the same path. Load average (1 min, 2 cores) "
             f"{load[0]:.1f} at the start and {load[1]:.1f} at the end. Whole run: {elapsed:.0f} s.\n")
    doc = _replace(doc, BEGIN, END, block)
    if rigid_rows:
        specs = ["none"] + RIGID_SPECS
        doc = _replace(doc, RIGID_BEGIN, RIGID_END,
                       rigid_table(rigid_rows, specs[1:]) + "\n" + rigid_summary(rigid_rows, RIGID_SPECS))
    DOC.write_text(doc)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a few scenarios only, no rigid problems; does not "
                        "write the docs")
    parser.add_argument("--repeat", type=int, default=3, help="timed calls per path (the least counts); default 3")
    parser.add_argument("--specs", help="post-processor specs separated by ';' "
                                         "(default: every registered one and EXTRA_SPECS)")
    parser.add_argument("--rigid", action=argparse.BooleanOptionalAction, default=None,
                        help="run the rigid problems (default: in the full run only)")
    args = parser.parse_args(argv)
    quiet_ompl()
    load_start = os.getloadavg()[0]
    t0 = time.perf_counter()
    count, seed = WORLDS
    se, extra, worlds = (SE[:4], [], generate_worlds(4, seed)) if args.quick else \
        (SE, SE_EXTRA, generate_worlds(count, seed))
    scenarios = [("SE", load_scenario(n)) for n in se] + [("SE04", load_scenario(n)) for n in extra] + \
        [("W", w) for w in worlds]
    cases, dropped = raw_paths(scenarios, args.quick)
    specs = args.specs.split(";") if args.specs else names() + EXTRA_SPECS
    for spec in specs:
        apply(spec, cases[0][4], PathChecker.from_problem(cases[0][2]))  # warm-up (kernels compile)
    rows = measure(specs, cases, args.repeat)
    summaries = [summarise(spec, rows[spec], rows.get(REFERENCE), planner)
                 for spec in specs for planner in ("grid-apf", "rrtconnect")]
    for planner in ("grid-apf", "rrtconnect"):
        print(f"\n{planner}\n" + table(summaries, planner))
    bad = [(s["spec"], s["planner"]) for s in summaries if s["longer"] or s["ends_moved"]]
    if bad:
        print(f"longer than the input or moved end states: {bad}")
    rigid_rows = []
    if args.rigid or (args.rigid is None and not args.quick):
        with tempfile.TemporaryDirectory() as tmp:
            rigid_rows = rigid_runs(RRT_SEEDS[:1] if args.quick else RRT_SEEDS, RIGID_SPECS, Path(tmp))
        print("\nrigid\n" + rigid_table(rigid_rows, RIGID_SPECS) + "\n" + rigid_summary(rigid_rows, RIGID_SPECS))
    elapsed = time.perf_counter() - t0
    load = (load_start, os.getloadavg()[0])
    print(f"load average {load[0]:.1f} -> {load[1]:.1f}; {elapsed:.0f} s")
    if not args.quick:
        write_doc(summaries, dropped, elapsed, args.repeat, load, rigid_rows)
        plot(summaries, PLOT)
        print(f"wrote {DOC.relative_to(REPO)} and {PLOT.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

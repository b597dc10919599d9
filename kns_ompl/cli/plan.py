"""``kns-ompl plan SCENARIO``: plan once and report status, length, waypoints and validity."""

from __future__ import annotations

import sys

from ..metrics import min_clearance
from ..planners import planner_names
from ..planning import plan
from ._common import check_output_file, parse_assignments, print_json


def register(sub) -> None:
    p = sub.add_parser("plan", help="plan on one scenario and report the path",
                       description="Plan on a built-in scenario (e.g. SE01) or a scenario file.")
    p.add_argument("scenario", help="built-in scenario name or path to a .toml file")
    p.add_argument("--planner", default="grid-apf", type=str.lower, choices=planner_names(), metavar="NAME",
                   help=f"planner (default grid-apf): {', '.join(planner_names())}")
    p.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="planner parameter, repeatable (e.g. --param range=2.0)")
    p.add_argument("--time", type=float, default=5.0, metavar="SECONDS", help="time limit (default 5)")
    p.add_argument("--seed", type=int, default=None, help="seed for OMPL's random sampling")
    p.add_argument("--plot", metavar="FILE.png", help="draw obstacles, start, goal and path")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..errors import ConfigError

    if not args.time > 0:
        raise ConfigError(f"--time must be > 0, got {args.time}")
    plot_file = check_output_file(args.plot)
    params = parse_assignments(args.param)
    result, problem = plan(args.scenario, args.planner, params, args.time, args.seed)
    world = problem.world
    valid = bool(result.solved and world.path_valid(result.path))
    clearance = min_clearance(result.path, world.clearances, world.resolution) if result.solved else None
    record = {
        "scenario": result.scenario, "planner": args.planner, "planner_name": result.planner_name,
        "status": result.status, "exact": result.exact, "length": result.length,
        "waypoints": int(len(result.path)), "valid": valid, "min_clearance": clearance,
        "time_ms": result.time * 1e3, "path": result.path.tolist(),
    }
    if plot_file is not None and result.solved:
        from ..plots import plot_paths

        plot_paths(problem.scenario, {args.planner: result.path}, plot_file,
                   title=f"{result.scenario}: {result.planner_name} ({result.status})")
    if args.json:
        print_json(record)
    else:
        print(f"scenario   {record['scenario']}")
        print(f"planner    {args.planner} ({result.planner_name})")
        print(f"status     {record['status']}")
        print(f"length     {record['length']:.2f} m")
        print(f"waypoints  {record['waypoints']}")
        valid_text = "yes" if valid else "no"
        if clearance is not None:
            valid_text += f" (min clearance {clearance:.2f} m along the path)"
        print(f"valid      {valid_text}")
        print(f"time       {record['time_ms']:.1f} ms")
        if plot_file is not None and result.solved:
            print(f"plot       {plot_file}")
    if not result.exact:
        if result.solved:
            why = f"stopped {result.approximate_gap:.2f} m short of the goal ({result.status})"
        else:
            why = f"found no path to the goal within {args.time:g} s ({result.status})"
        print(f"kns-ompl plan: error: {result.scenario}: {args.planner} {why}", file=sys.stderr)
        return 1
    return 0

"""``kns-ompl postprocessors``: list the registered post-processors, their parameters, defaults and units."""

from __future__ import annotations

from ._common import print_json


def register(sub) -> None:
    p = sub.add_parser("postprocessors", help="list the path post-processors and their parameters",
                       description="List the registered path post-processors (built-ins and plug-ins) with "
                                   "their parameters, defaults and units; use them as NAME:KEY=VALUE,... "
                                   "in kns-ompl simplify --post.")
    p.add_argument("--json", action="store_true", help="print a JSON list")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..postprocess import get, names

    entries = [get(name).describe() for name in names()]
    if args.json:
        print_json(entries)
        return 0
    for entry in entries:
        print(f"{entry['name']:<14} {entry['description']}")
        for key, p in entry["params"].items():
            default = "unset" if p["default"] is None else str(p["default"])
            unit = f" {p['unit']}" if p["unit"] and p["unit"] != "-" else ""
            allowed = _allowed(p)
            print(f"    {key} = {default}{unit}{allowed}  {p['help']}")
    return 0


def _allowed(p: dict) -> str:
    if p["choices"]:
        return f"  [{' | '.join(map(str, p['choices']))}]"
    lo, hi = p["minimum"], p["maximum"]
    kind = "integer" if p["integer"] else "number"
    if lo is None and hi is None:
        return ""
    if hi is None:
        return f"  [{kind} >= {lo:g}]"
    return f"  [{kind} in {lo:g}..{hi:g}]" if lo is not None else f"  [{kind} <= {hi:g}]"

"""Helpers shared by the subcommands: parameter parsing, JSON output, file arguments."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

from .._io import jsonable
from .._validate import parse_value
from ..errors import ConfigError
from ..limits import MAX_SEED, MAX_TIME_LIMIT

__all__ = ["parse_value", "parse_assignments", "print_json", "print_result", "check_output_file", "check_output_dir",
           "jsonable", "add_planning_arguments", "check_time_limit", "seed_argument", "no_exact_solution_message",
           "process_started"]

_IMPORTED = time.perf_counter()  # the fallback start of the process's clock


def process_started() -> float:
    """When this process started, as a ``time.perf_counter()`` value (``--time`` counts from it).

    Linux: from ``/proc/self/stat`` (the start in clock ticks since boot) and
    ``/proc/uptime``, so the interpreter's start-up and every import count; elsewhere
    (or unreadable) the import of this module.
    """
    try:
        with open("/proc/self/stat", "rb") as fh:
            fields = fh.read().rsplit(b")", 1)[1].split()
        with open("/proc/uptime", "rb") as fh:
            uptime = float(fh.read().split()[0])
        age = uptime - int(fields[19]) / os.sysconf("SC_CLK_TCK")  # field 22 of stat: starttime
    except (OSError, ValueError, IndexError):
        return _IMPORTED
    return time.perf_counter() - age if age >= 0.0 else _IMPORTED


def parse_assignments(items: list[str] | None, what: str = "--param") -> dict:
    """``["range=2", "goal_bias=0.1"]`` -> ``{"range": 2, "goal_bias": 0.1}``."""
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise ConfigError(f"{what} {item!r}: expected NAME=VALUE")
        parsed = parse_value(value)
        if isinstance(parsed, float) and not math.isfinite(parsed):
            raise ConfigError(f"{what} {item!r}: {key.strip()} must be a finite number, got {value.strip()!r}")
        out[key.strip()] = parsed
    return out


def print_json(obj) -> None:
    json.dump(jsonable(obj), sys.stdout, indent=None, separators=(",", ":"), allow_nan=False)
    sys.stdout.write("\n")


def print_result(obj, as_text, pngs, page, as_json: bool) -> None:
    """``obj`` as JSON (``--json``), else ``as_text(obj)`` and one ``plot``/``html`` line per file written."""
    if as_json:
        print_json(obj)
        return
    print(as_text(obj))
    for png in pngs:
        print(f"plot {png}")
    if page is not None:
        print(f"html {page}")


def check_output_file(path: str | None, suffixes=(".png", ".svg", ".pdf")) -> Path | None:
    """Validate an output file argument: known suffix, parent creatable; returns a Path or None."""
    if path is None:
        return None
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise ConfigError(f"output file {path!r}: unsupported type; use one of {', '.join(suffixes)}")
    if p.exists() and p.is_dir():
        raise ConfigError(f"output file {path!r} is a directory")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"output file {path!r}: cannot create its folder: {exc.strerror}") from None
    return p


def check_output_dir(path: str, flag: str = "--out") -> Path:
    """Validate an output folder argument and create it; returns the Path.

    Refused with one line: an empty path, an existing file, a folder that cannot be
    created (a file on the way, no permission) or written to.
    """
    if not str(path).strip():
        raise ConfigError(f"{flag} {path!r}: expected a folder path")
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{flag} {path!r} is a file, not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"{flag} {path!r}: cannot create the folder: {exc.strerror or exc}") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise ConfigError(f"{flag} {path!r}: the folder is not writable")
    return out


def seed_argument(text: str) -> int:
    """argparse type of ``--seed``: an integer in [1, 2**64 - 1] (OMPL's seed range)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 1 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be between 1 and 2**64 - 1 (OMPL's seeds), got {value}")
    return value


class _PlannerNames:
    """The planner names as argparse ``choices``, looked up (importing OMPL) only when an argument is checked."""

    def _names(self) -> list[str]:
        from ..planners import planner_names

        return planner_names()

    def __contains__(self, name) -> bool:
        return name in self._names()

    def __iter__(self):
        return iter(self._names())


def add_planning_arguments(p, plot_help: str = "draw obstacles, start, goal and the path") -> None:
    """The options shared by commands that plan once: scenario, planner, params, time, seed, plot."""
    p.add_argument("scenario", help="built-in scenario name, path to a .toml file or an OMPL.app .cfg")
    p.add_argument("--planner", default=None, type=str.lower, choices=_PlannerNames(), metavar="NAME",
                   help="planner (default grid-apf in R2; for SE2/SE3 the .cfg's first planner, else rrtconnect): "
                        "%(choices)s")
    p.add_argument("--param", action="append", metavar="NAME=VALUE",
                   help="planner parameter, repeatable (e.g. --param range=2.0)")
    p.add_argument("--time", type=float, default=5.0, metavar="SECONDS",
                   help="time limit [s] for the process's start, loading, set-up and planning together "
                        "(default 5)")
    p.add_argument("--seed", type=seed_argument, default=None,
                   help="seed for OMPL's random sampling (planners and randomised OMPL simplifiers)")
    p.add_argument("--plot", metavar="FILE.png", help=plot_help)


def check_time_limit(seconds: float) -> float:
    if not (seconds > 0 and math.isfinite(seconds)):
        raise ConfigError(f"--time must be > 0 and finite, got {seconds}")
    if seconds > MAX_TIME_LIMIT:
        raise ConfigError(f"--time must be <= {MAX_TIME_LIMIT:g} s, got {seconds:g}")
    return seconds


def no_exact_solution_message(command: str, result, planner: str, time_limit: float) -> str:
    """One stderr line for a plan that did not reach the goal."""
    if result.solved:
        why = f"stopped {result.approximate_gap:.2f} m short of the goal ({result.status})"
    else:
        why = f"found no path to the goal within {time_limit:g} s ({result.status})"
    return f"kns-ompl {command}: error: {result.scenario}: {planner} {why}"

"""OMPL benchmark logs: the text ``ompl::tools::Benchmark::saveResultsToStream`` writes.

:func:`format_log` lays out one experiment in OMPL 2's format (version line,
experiment properties, host, date, setup and CPU blocks, seed, limits, the
``status`` enum, then per planner its common properties, property names, one
``"; "``-separated line per run and, when the planner reports progress, its
progress property names and one line per run of ``","``-terminated values and
``";"``-terminated samples); :func:`write_log` writes it atomically.
``ompl.tools.readBenchmarkLog`` parses the result into the same rows the
harness's database holds.
"""

from __future__ import annotations

from pathlib import Path

from .._io import write_text_atomic
from .properties import format_number, format_value

__all__ = ["format_log", "write_log", "log_name", "block_text"]


def log_name(experiment: str, experiment_id: int) -> str:
    """File name of an experiment's log: ``"SE01-3.log"`` (name, database id)."""
    return f"{experiment}-{experiment_id}.log"


def block_text(text: str | None) -> str:
    """``text`` as a multi-line log value holds it: ``\n``-terminated lines, none starting with ``|>>>``.

    Store this form, and ``readBenchmarkLog`` reads back exactly what was stored.
    """
    lines = [(" " + line if line.startswith("|>>>") else line) for line in (text or "").splitlines()]
    return "".join(line + "\n" for line in lines)


def _block(text: str | None) -> str:
    return "<<<|\n" + block_text(text) + "|>>>\n"


def format_log(experiment: dict, enums: dict[str, list[str]], planners: list[dict]) -> str:
    """One experiment as an OMPL benchmark log.

    Parameters
    ----------
    experiment : dict
        An ``experiments`` row (:meth:`BenchmarkDB.experiment`): ``name``, ``version``
        (``"OMPL 2.0.1"``), ``properties`` (``[(name TYPE, value)]``), ``hostname``,
        ``date``, ``setup``, ``cpuinfo``, ``seed``, ``timelimit`` [s], ``memorylimit`` [MB],
        ``runcount``, ``totaltime`` [s].
    enums : dict
        ``{"status": [descriptions by value]}``.
    planners : list of dict
        ``name``, ``settings`` (``["k = v", ...]``), ``properties`` (``["name TYPE", ...]``)
        and ``rows`` (one tuple of values per run, in property order); optionally
        ``progress_properties`` (``["time REAL", "best cost REAL", ...]``) and ``progress``
        (per run, in row order, its samples: one tuple of values per sample).
    """
    library, _, version = str(experiment["version"]).partition(" ")
    out = [f"{library} version {version}", f"Experiment {experiment['name']}"]
    props = experiment.get("properties", [])
    out.append(f"{len(props)} experiment properties")
    out += [f"{name} = {format_value(value)}" for name, value in props]
    out += [f"Running on {experiment['hostname'] or 'UNKNOWN'}", f"Starting at {experiment['date']}"]
    text = "\n".join(out) + "\n" + _block(experiment["setup"]) + _block(experiment["cpuinfo"])
    out = [
        f"{experiment['seed']} is the random seed",
        f"{format_number(experiment['timelimit'])} seconds per run",
        f"{format_number(experiment['memorylimit'])} MB per run",
        f"{int(experiment['runcount'])} runs per planner",
        f"{format_number(experiment['totaltime'])} seconds spent to collect the data",
        f"{len(enums)} enum type" + ("s" if len(enums) != 1 else ""),
    ]
    out += ["|".join([name, *values]) for name, values in enums.items()]
    out.append(f"{len(planners)} planners")
    for planner in planners:
        out.append(planner["name"])
        out.append(f"{len(planner['settings'])} common properties")
        out += planner["settings"]
        out.append(f"{len(planner['properties'])} properties for each run")
        out += planner["properties"]
        out.append(f"{len(planner['rows'])} runs")
        out += ["".join(format_value(v) + "; " for v in row) for row in planner["rows"]]
        if planner.get("progress_properties"):
            out.append(f"{len(planner['progress_properties'])} progress properties for each run")
            out += planner["progress_properties"]
            out.append(f"{len(planner['progress'])} runs")
            out += ["".join("".join(format_value(v) + "," for v in sample) + ";" for sample in run)
                    for run in planner["progress"]]
        out.append(".")
    return text + "\n".join(out) + "\n"


def write_log(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (a temporary file in the same folder, then a rename)."""
    return write_text_atomic(path, text)

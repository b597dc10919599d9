"""Summaries of a benchmark database: a table per planner x post-processor and Planner-Arena-like box plots.

Reads only the database (any database in OMPL's schema). Post-processors are
found by their columns (``<prefix>_length``, ``<prefix>_time``,
``<prefix>_waypoints``, ``<prefix>_valid``); a database without them (e.g.
one made by OMPL's own ``Benchmark``) is summarised by its ``solution length``
and ``time``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .db import BenchmarkDB
from .logfile import log_name

__all__ = ["summarize", "format_table", "plot_report", "MEASURES"]

#: Summarised per post-processor: column suffix -> (label, unit).
MEASURES = {
    "length": ("length", "m"), "time": ("time", "s"), "waypoints": ("waypoints", ""), "valid": ("valid", ""),
    "turns": ("turns", ""), "curvature": ("curvature", "1/m"), "max_curvature": ("max curvature", "1/m"),
    "jerk": ("jerk", "m/s^3"), "min_clearance": ("min clearance", "m"), "mean_clearance": ("mean clearance", "m"),
    "collision_risk": ("collision risk", ""), "safety_score": ("safety score", ""),
}
_REQUIRED = ("length", "time", "waypoints", "valid")


def _stats(values) -> dict:
    """mean, median, q1, q3, iqr, std, min, max and n of the non-NULL ``values`` (None when empty)."""
    v = np.array([x for x in values if x is not None], dtype=float)
    if v.size == 0:
        return dict.fromkeys(("mean", "median", "q1", "q3", "iqr", "std", "min", "max"), None) | {"n": 0}
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return {"mean": float(v.mean()), "median": float(med), "q1": float(q1), "q3": float(q3),
            "iqr": float(q3 - q1), "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
            "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


def _prefixes(columns: list[str]) -> list[str]:
    """Post-processor column prefixes, in column order (``none`` first)."""
    have = set(columns)
    found = [c[: -len("_length")] for c in columns if c.endswith("_length")]
    found = [p for p in found if all(f"{p}_{s}" in have for s in _REQUIRED)]
    return sorted(found, key=lambda p: p != "none")


def _load(db_path):
    path = Path(db_path)
    if not path.is_file():
        from ..errors import ConfigError

        raise ConfigError(f"{path}: no such database")
    import sqlite3

    try:
        with BenchmarkDB(path, readonly=True) as db:
            columns, rows = db.runs()
    except sqlite3.DatabaseError as exc:
        from ..errors import ConfigError

        raise ConfigError(f"{path}: not a benchmark database ({exc})") from None
    return columns, rows


def summarize(db_path) -> list[dict]:
    """One row per experiment x planner x post-processor, in database order.

    Returns
    -------
    list of dict
        ``experiment``, ``experiment_id``, ``planner`` (without OMPL's ``geometric_``),
        ``post`` (the label with ``-`` for spaces; ``"-"`` for OMPL's own columns),
        ``runs``, ``solved`` (fraction with an exact solution), ``plan_time`` (stats of
        the planning time [s]) and ``measures``: ``{suffix: stats}`` for every
        :data:`MEASURES` column present; stats hold ``mean``, ``median``, ``q1``, ``q3``,
        ``iqr``, ``std``, ``min``, ``max`` (None without values) and ``n``. ``valid``
        stats are over 0/1, so their mean is the fraction of valid paths.
    """
    columns, rows = _load(db_path)
    index = {c: i for i, c in enumerate(columns)}
    prefixes = _prefixes(columns)
    groups: dict = {}
    for row in rows:
        groups.setdefault((row[0], row[1], row[2]), []).append(row)
    out = []
    for (exp_id, exp, planner), runs in groups.items():
        col = lambda name: [r[index[name]] for r in runs] if name in index else []  # noqa: E731
        base = {"experiment": exp, "experiment_id": exp_id, "planner": planner.replace("geometric_", "", 1),
                "runs": len(runs), "solved": _stats(col("solved"))["mean"], "plan_time": _stats(col("time"))}
        if not prefixes:
            measures = {"length": _stats(col("solution_length")), "time": _stats(col("time"))}
            out.append(base | {"post": "-", "measures": measures})
            continue
        for p in prefixes:
            measures = {s: _stats(col(f"{p}_{s}")) for s in MEASURES if f"{p}_{s}" in index}
            out.append(base | {"post": p.replace("_", "-"), "measures": measures})
    return out


def _num(value, scale: float = 1.0, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return f"{value * scale:.{digits}f}"


def format_table(rows: list[dict]) -> str:
    """The summary as text: per row the length and post-processing time (mean, median, IQR) and the other
    measures' means; planning time (median) and solved share on each planner's first row."""
    head = (f"{'experiment':<12} {'planner':<14} {'post':<14} {'runs':>4} {'solved':>6} {'plan ms':>8} | "
            f"{'length m':>8} {'median':>7} {'IQR':>6} | {'time ms':>8} {'median':>8} {'IQR':>8} | "
            f"{'wpts':>5} {'valid':>5} {'clear m':>7} {'turns':>5} {'curv':>6} {'jerk':>7} {'risk':>5} {'safety':>6}")
    lines = [head, "-" * len(head)]
    previous = None
    for r in rows:
        m = r["measures"]
        get = lambda key, stat="mean": (m.get(key) or {}).get(stat)  # noqa: E731
        first = (r["experiment_id"], r["planner"]) != previous
        previous = (r["experiment_id"], r["planner"])
        solved = f"{_num(r['solved'], 100, 0)}%" if first and r["solved"] is not None else ""
        plan = _num(r["plan_time"]["median"], 1e3, 1) if first else ""
        valid = get("valid")
        lines.append(
            f"{r['experiment'][:12]:<12} {r['planner'][:14]:<14} {r['post'][:14]:<14} {r['runs']:>4} {solved:>6} "
            f"{plan:>8} | {_num(get('length')):>8} {_num(get('length', 'median')):>7} "
            f"{_num(get('length', 'iqr')):>6} | {_num(get('time'), 1e3, 3):>8} "
            f"{_num(get('time', 'median'), 1e3, 3):>8} {_num(get('time', 'iqr'), 1e3, 3):>8} | "
            f"{_num(get('waypoints', 'median'), digits=0):>5} "
            f"{(_num(valid, 100, 0) + '%') if valid is not None else '-':>5} {_num(get('min_clearance')):>7} "
            f"{_num(get('turns'), digits=1):>5} {_num(get('curvature'), digits=3):>6} {_num(get('jerk'), digits=3):>7} "
            f"{_num(get('collision_risk')):>5} {_num(get('safety_score')):>6}")
    return "\n".join(lines)


def _palette(n: int) -> list:
    """``n`` distinct colours, none of them grey (grey is the planning time)."""
    from matplotlib import colormaps

    tab20 = colormaps["tab20"].colors
    colours = [c for i, c in enumerate(tab20) if i not in (14, 15)]  # tab20's greys
    ordered = colours[0::2] + colours[1::2]
    return [ordered[i % len(ordered)] for i in range(n)]


def plot_report(db_path, out_dir) -> list[Path]:
    """Box plots per experiment, as Planner Arena draws them: path length and time per planner and
    post-processor (planning time as the first, grey box of each planner's time group). One PNG per
    experiment, named like its log (``SE01-3.png``); returns the files written."""
    from ..plots import new_figure, save_figure

    columns, rows = _load(db_path)
    index = {c: i for i, c in enumerate(columns)}
    prefixes = _prefixes(columns)
    colors = dict(zip(prefixes, _palette(len(prefixes))))
    # (label, column, colour) of the boxes in each planner's group, per panel
    if prefixes:
        length_series = [(p.replace("_", "-"), f"{p}_length", colors[p]) for p in prefixes]
        time_series = [("planning", "time", "0.6")] + [(p.replace("_", "-"), f"{p}_time", colors[p])
                                                       for p in prefixes]
    else:  # a database of OMPL's own benchmark
        length_series, time_series = [("solution", "solution_length", "C0")], [("planning", "time", "0.6")]
    experiments: dict = {}
    for row in rows:
        planner = row[2].replace("geometric_", "", 1)
        experiments.setdefault((row[0], row[1]), {}).setdefault(planner, []).append(row)
    written = []
    for (exp_id, exp), planners in experiments.items():
        fig, axes = new_figure(2, 1)
        fig.set_size_inches(max(6.0, 0.4 * len(planners) * (len(time_series) + 1) + 2.0), 9.0)
        for ax, series, ylabel in ((axes[0, 0], length_series, "path length [m]"),
                                   (axes[1, 0], time_series, "time [s]")):
            data, positions, box_colors, ticks = [], [], [], []
            for g, (planner, runs) in enumerate(planners.items()):
                start = g * (len(series) + 1)
                for j, (label, column, color) in enumerate(series):
                    values = [r[index[column]] for r in runs if column in index and r[index[column]] is not None]
                    if values:
                        data.append(values)
                        positions.append(start + j)
                        box_colors.append(color)
                        ticks.append((start + j, label))
                ax.text(start + (len(series) - 1) / 2, 1.01, planner, transform=ax.get_xaxis_transform(),
                        ha="center", va="bottom", fontsize=9, fontweight="bold")
            if data:
                parts = ax.boxplot(data, positions=positions, widths=0.7, patch_artist=True,
                                   medianprops={"color": "black", "linewidth": 1.5}, flierprops={"markersize": 3})
                for patch, color in zip(parts["boxes"], box_colors):
                    patch.set_facecolor(color)
            ax.set_xticks([t for t, _ in ticks], [label for _, label in ticks], rotation=45, ha="right",
                          fontsize=8)
            ax.set_xlim(-1, max(positions, default=0) + 1)
            ax.set_ylabel(ylabel)
            ax.grid(True, axis="y", lw=0.3, alpha=0.6)
        axes[1, 0].set_yscale("log")
        fig.suptitle(f"{exp}: path length and time (planning, then each post-processor) per planner")
        written.append(save_figure(fig, Path(out_dir) / log_name(exp, exp_id).replace(".log", ".png")))
    return written

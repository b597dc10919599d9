"""Paired comparison of post-processors in a benchmark database: which is better, by how much, how sure.

The harness applies every post-processor to the very same raw path, so run
``r`` of planner ``P`` gives one *pair* of values for any two post-processors
``K`` and ``B``. For each experiment, planner, pair and metric this module
computes (``docs/metrics.md#comparing-post-processors`` gives every formula):

- the paired differences ``d_r = x_K,r - x_B,r``, their median and a bootstrap
  percentile 95 % interval (fixed seed, so the numbers repeat exactly);
- the paired ratios ``x_K,r / x_B,r`` (for positive metrics), median and interval;
- the Wilcoxon signed-rank p-value (``scipy.stats.wilcoxon``, scipy's defaults),
  Holm-corrected over the pairs;
- win / tie / loss counts.

Then, per planner, pair and metric, pooled over experiments: the median of the
per-experiment medians (bootstrap over experiments), a two-sided sign test of
the per-experiment medians, Holm-corrected over the pairs.

**Invalid outputs** (a path that collides, leaves the bounds, or a
post-processor that raised) lose on every metric: their value is the worst
possible one (``+inf`` where lower is better, ``-inf`` where higher is better),
two invalid outputs tie, and each is listed. Runs without an exact raw
solution (no path, or an approximate one that stops short of the goal) are
not pairs and are left out, with a note.

Databases: one written by the harness (``kns-ompl bench``: per-run columns
``<prefix>_<measure>``), or one loaded from logs of ``ompl.tools.Benchmark``
with planners wrapped by :func:`kns_ompl.postprocess.wrapped_allocator`
(entries ``geometric_<P>_<post>`` next to ``geometric_<P>``): those are paired
by run index, which pairs different raw paths, and the result says so.

Everything here reads the database through plain SQLite (read-only) and works
on numpy arrays; :mod:`._compare_plots` draws the pictures.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ._compare_db import DEFAULT_METRICS, METRICS, Group, Metric, load_groups, load_worlds, worlds_of
from ._compare_stats import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    CONFIDENCE,
    bootstrap_median_ci,
    fmt_number,
    holm,
    median,
    paired_record,
    paired_records,
    paired_values,
    pooled_record,
    sign_test_p,
    wilcoxon_p,
)

__all__ = [
    "Metric", "METRICS", "DEFAULT_METRICS", "BOOTSTRAP_SEED", "BOOTSTRAP_RESAMPLES", "CONFIDENCE",
    "Group", "load_groups", "compare", "compare_groups", "paired_values", "paired_record", "pooled_record",
    "paired_records", "median", "bootstrap_median_ci", "holm", "wilcoxon_p", "sign_test_p", "format_comparison",
    "load_worlds", "worlds_of",
]


def _available(g: Group, metric: Metric) -> bool:
    """``metric`` is recorded in group ``g`` (for some output), so every output there is compared on it."""
    if metric.name == "valid":
        return True
    if metric.name == "excess":
        return g.shortest is not None
    return any(not np.all(np.isnan(g.values[p][metric.column])) for p in g.posts)


def _metric_values(g: Group, post: str, metric: Metric) -> np.ndarray:
    """The compared values of ``post`` on ``metric`` in group ``g`` (:func:`paired_values`)."""
    if metric.name == "valid":
        return g.valid[post].astype(float)
    if metric.name == "excess":
        x = g.values[post]["length"] / g.shortest - 1.0
    else:
        x = g.values[post][metric.column]
    return paired_values(x, g.valid[post], metric.better)


def _pairs(posts: list[str], baseline: str | None) -> list[tuple[str, str]]:
    """(post, baseline) pairs: each post-processor against ``baseline``, or every pair (the later one as post)."""
    if baseline is not None:
        return [(p, baseline) for p in posts if p != baseline] if baseline in posts else []
    return [(posts[j], posts[i]) for i in range(len(posts)) for j in range(i + 1, len(posts))]


def compare_groups(groups: list[Group], metrics=None, baseline: str | None = None, notes=None) -> dict:
    """The comparison of :func:`compare`, from already loaded groups."""
    notes = list(notes or [])
    posts_all = list(dict.fromkeys(p for g in groups for p in g.posts))
    if baseline is not None and baseline not in posts_all:
        raise ConfigError(f"--baseline {baseline}: not a post-processor of this database; valid: "
                          + ", ".join(posts_all))
    explicit = metrics is not None
    names = list(dict.fromkeys(metrics)) if explicit else list(DEFAULT_METRICS)
    unknown = [m for m in names if m not in METRICS]
    if unknown:
        raise ConfigError(f"--metric {unknown[0]}: unknown metric; valid: {', '.join(METRICS)}")
    available = {m: any(_available(g, METRICS[m]) for g in groups) for m in names}
    absent = [m for m in names if not available[m]]
    if absent and explicit:
        reasons = [n for n in notes if n.startswith("excess omitted")]
        why = (f"no experiment has an exact shortest length ({'; '.join(reasons) or 'no planar world'})"
               if absent[0] == "excess" else "this database does not record it")
        raise ConfigError(f"--metric {absent[0]}: {why}")
    if absent:
        notes.append(f"not compared (not in this database): {', '.join(absent)}")
    names = [m for m in names if available[m]]

    records, invalid = [], []
    for g in groups:
        for post in g.posts:
            for run in g.runs[~g.valid[post]]:
                reason = "no result" if np.isnan(g.values[post]["length"][list(g.runs).index(run)]) else "invalid"
                invalid.append({"experiment": g.experiment, "experiment_id": g.experiment_id, "planner": g.planner,
                                "post": post, "run_index": int(run), "reason": reason})
        pairs = _pairs(g.posts, baseline)
        for name in names:
            metric = METRICS[name]
            if not _available(g, metric):
                continue
            values = {p: _metric_values(g, p, metric) for p in g.posts}
            stats = paired_records([(values[post], values[base]) for post, base in pairs], metric.better,
                                   metric.ratio)
            block = [{"experiment": g.experiment, "experiment_id": g.experiment_id, "planner": g.planner,
                      "post": post, "baseline": base, "metric": name, "unit": metric.unit, "better": metric.better,
                      "pairing": g.pairing, "invalid_post": int(np.sum(~g.valid[post])),
                      "invalid_baseline": int(np.sum(~g.valid[base])), **st, "test": "wilcoxon"}
                     for (post, base), st in zip(pairs, stats)]
            _holm_into(block)
            records += block

    pooled = []
    planners = list(dict.fromkeys(g.planner for g in groups))
    for planner in planners:
        for name in names:
            metric = METRICS[name]
            block = []
            mine = [r for r in records if r["planner"] == planner and r["metric"] == name and r["n"] > 0]
            for post, base in list(dict.fromkeys((r["post"], r["baseline"]) for r in mine)):
                rows = [r for r in mine if r["post"] == post and r["baseline"] == base]
                stats = pooled_record([r["median_difference"] for r in rows],
                                      [r["median_ratio"] for r in rows] if metric.ratio else None, metric.better)
                block.append({"planner": planner, "post": post, "baseline": base, "metric": name, "unit": metric.unit,
                              "better": metric.better, "runs": sum(r["n"] for r in rows), **stats, "test": "sign"})
            _holm_into(block)
            pooled += block

    return {"pairing": sorted({g.pairing for g in groups}), "baseline": baseline, "metrics": [
                {"name": m, "unit": METRICS[m].unit, "better": METRICS[m].better, "ratio": METRICS[m].ratio,
                 "description": METRICS[m].description} for m in names],
            "bootstrap": {"seed": BOOTSTRAP_SEED, "resamples": BOOTSTRAP_RESAMPLES, "confidence": CONFIDENCE},
            "experiments": [{"experiment": e, "experiment_id": i, "shortest": s} for i, e, s in dict.fromkeys(
                (g.experiment_id, g.experiment, g.shortest) for g in groups)],
            "planners": planners, "posts": posts_all, "notes": notes,
            "records": records, "pooled": pooled, "levels": _levels(groups), "invalid": invalid}


def _holm_into(block: list[dict]) -> None:
    tested = [r for r in block if r["p_value"] is not None]
    for r, p in zip(tested, holm([r["p_value"] for r in tested])):
        r["p_holm"] = float(p)
    for r in block:
        r.setdefault("p_holm", None)


def _levels(groups: list[Group]) -> list[dict]:
    """Per planner and post-processor, pooled levels for the Pareto plot (over valid outputs only).

    ``time``, ``excess`` and ``length_ratio`` (length / the raw path's length): per experiment the
    median over the valid outputs, then :func:`median` over experiments with a bootstrap interval;
    ``valid_share`` is over every paired run.
    """
    out = []
    for planner in dict.fromkeys(g.planner for g in groups):
        mine = [g for g in groups if g.planner == planner]
        for post in dict.fromkeys(p for g in mine for p in g.posts):
            row = {"planner": planner, "post": post}
            per: dict = {"time": [], "excess": [], "length_ratio": []}
            valid = [g.valid[post] for g in mine if post in g.posts]
            for g in (g for g in mine if post in g.posts):
                ok = g.valid[post]
                series = {"time": g.values[post]["time"],
                          "length_ratio": g.values[post]["length"] / g.values["none"]["length"]}
                if g.shortest is not None:
                    series["excess"] = g.values[post]["length"] / g.shortest - 1.0
                for key, x in series.items():
                    x = x[ok & ~np.isnan(x)]
                    if x.size:
                        per[key].append(float(np.median(x)))
            for key, values in per.items():
                low, high = bootstrap_median_ci(values)
                row[key] = {"median": median(values) if values else None, "ci_low": None if not values else low,
                            "ci_high": None if not values else high, "experiments": len(values)}
            total = sum(v.size for v in valid)
            row["valid_share"] = float(sum(v.sum() for v in valid) / total) if total else None
            out.append(row)
    return out


def compare(db_path, metrics=None, baseline: str | None = None, config=None) -> dict:
    """Compare the post-processors of a benchmark database, pair by pair, on every metric.

    Parameters
    ----------
    db_path : path
        A database of ``kns-ompl bench``, or of ``ompl.tools.Benchmark`` logs with wrapped planners.
    metrics : list of str, optional
        Names from :data:`METRICS`; default :data:`DEFAULT_METRICS` (those the database lacks
        left out, with a note). A named metric the database lacks is an error.
    baseline : str, optional
        Compare each post-processor with this one only; default every pair.
    config : path, optional
        The benchmark config the database ran (or a file of configs): the worlds for
        ``excess``, checked against each experiment's recorded ``config_hash``.

    Returns
    -------
    dict
        ``records``: one per experiment, planner, pair and metric (:func:`paired_record` plus
        ``experiment``, ``experiment_id``, ``planner``, ``post``, ``baseline``, ``metric``, ``unit``,
        ``better``, ``pairing``, ``invalid_post``, ``invalid_baseline``, ``p_holm``, ``test``);
        ``pooled``: one per planner, pair and metric (:func:`pooled_record`, ``p_holm``);
        ``levels`` (the Pareto plot's points), ``invalid`` (every invalid output), ``notes``,
        ``metrics``, ``experiments``, ``planners``, ``posts``, ``pairing``, ``baseline``, ``bootstrap``.

    Raises
    ------
    ConfigError
        Missing or not a benchmark database, nothing to pair, unknown metric or baseline.
    """
    if metrics is not None:  # names first: a typo fails before the database is read
        unknown = [m for m in metrics if m not in METRICS]
        if unknown:
            raise ConfigError(f"--metric {unknown[0]}: unknown metric; valid: {', '.join(METRICS)}")
    worlds = load_worlds(config) if config is not None else None
    groups, notes = load_groups(db_path, worlds)
    return compare_groups(groups, metrics, baseline, notes)


# -- text ------------------------------------------------------------------------------------------
_fmt = fmt_number


def format_comparison(result: dict) -> str:
    """The pooled comparison as text: per planner and metric one line per pair, then the notes."""
    head = (f"{'planner':<14} {'metric':<14} {'post':<16} {'baseline':<16} {'exps':>4} {'runs':>5} "
            f"{'median diff':>11} {'95% CI':>21} {'ratio':>6} {'p':>8} {'p_holm':>8} {'W/T/L exps':>10}")
    lines = [head, "-" * len(head)]
    for r in result["pooled"]:
        ci = f"[{_fmt(r['ci_low'])}, {_fmt(r['ci_high'])}]"
        wtl = f"{r['wins']}/{r['ties']}/{r['losses']}"
        lines.append(f"{r['planner']:<14} {r['metric']:<14} {r['post']:<16} {r['baseline']:<16} "
                     f"{r['experiments']:>4} {r['runs']:>5} {_fmt(r['median_difference']):>11} {ci:>21} "
                     f"{_fmt(r['median_ratio']):>6} {_fmt(r['p_value']):>8} {_fmt(r['p_holm']):>8} {wtl:>10}")
    counts: dict = {}
    for item in result["invalid"]:
        counts[(item["planner"], item["post"])] = counts.get((item["planner"], item["post"]), 0) + 1
    if counts:
        lines.append("")
        lines.append("invalid outputs (count as losses on every metric; --json lists each): "
                     + ", ".join(f"{p} {k} {n}" for (p, k), n in counts.items()))
    for note in result["notes"]:
        lines.append(f"note: {note}")
    return "\n".join(lines)

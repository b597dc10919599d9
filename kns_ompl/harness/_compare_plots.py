"""Pictures and the HTML page of ``kns-ompl compare``: a Pareto plot per planner and a win-matrix heat map.

Everything here reads the result of :func:`kns_ompl.harness.compare.compare`
(plain dicts and numbers) and draws with matplotlib's Agg backend; nothing is
computed that the ``--json`` output does not hold.
"""

from __future__ import annotations

import html
import math
import re
from pathlib import Path

import numpy as np

from ._compare_stats import fmt_number

__all__ = ["plot_pareto", "plot_win_matrix", "write_html", "win_matrix", "PARETO_FILE", "WINS_FILE", "HTML_FILE"]

PARETO_FILE = "compare-pareto-{planner}.png"
WINS_FILE = "compare-wins.png"
HTML_FILE = "comparison.html"
#: Holm-corrected p below this marks a cell of the win matrix and a table cell [-].
ALPHA = 0.05


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", name)


def _colours(posts: list[str]) -> dict:
    from .report import _palette

    return dict(zip(posts, ["0.45"] + _palette(len(posts) - 1)))


def _interval(level: dict) -> tuple[float, float, float] | None:
    """(median, lower error, upper error) of a level, None without a finite median."""
    mid = level.get("median")
    if mid is None or not math.isfinite(mid):
        return None
    low = level["ci_low"] if level["ci_low"] is not None and math.isfinite(level["ci_low"]) else mid
    high = level["ci_high"] if level["ci_high"] is not None and math.isfinite(level["ci_high"]) else mid
    return mid, max(mid - low, 0.0), max(high - mid, 0.0)


def plot_pareto(result: dict, out_dir) -> list[Path]:
    """One PNG per planner: each post-processor's median quality against its median time, with intervals.

    Panels: the excess over the exact shortest length (experiments that have one) and the length
    relative to the raw path (every experiment). A point is the median over experiments of the
    per-experiment medians over valid outputs (``result["levels"]``), its bars the bootstrap 95 %
    intervals; the legend gives each post-processor's share of valid outputs.
    """
    from ..plots import new_figure, save_figure

    written = []
    posts = result["posts"]
    colours = _colours(posts)
    for planner in result["planners"]:
        levels = [lv for lv in result["levels"] if lv["planner"] == planner]
        panels = [("excess", "excess over the exact shortest length [%]", 100.0)] if any(
            lv["excess"]["experiments"] for lv in levels) else []
        panels.append(("length_ratio", "length / raw path length", 1.0))
        fig, axes = new_figure(1, len(panels), size=5.2)
        fig.set_size_inches(5.6 * len(panels) + 1.8, 4.8)
        for ax, (key, label, scale) in zip(axes[0], panels):
            experiments = max((lv[key]["experiments"] for lv in levels), default=0)
            for lv in levels:
                x, y = _interval(lv["time"]), _interval(lv[key])
                if x is None or y is None or x[0] <= 0:
                    continue
                share = lv["valid_share"]
                name = f"{lv['post']} ({100 * share:.0f} % valid)" if share is not None else lv["post"]
                ax.errorbar([x[0]], [y[0] * scale], xerr=[[x[1]], [x[2]]], yerr=[[y[1] * scale], [y[2] * scale]],
                            fmt="o", ms=6, capsize=3, color=colours.get(lv["post"], "k"), label=name)
                ax.annotate(lv["post"], (x[0], y[0] * scale), textcoords="offset points", xytext=(5, 4), fontsize=8)
            ax.set_xscale("log")
            ax.set_xlabel("median post-processing time [s]")
            ax.set_ylabel(label)
            ax.set_title(f"{label.split(' [')[0]} ({experiments} experiments)", fontsize=10)
            ax.grid(True, which="both", lw=0.3, alpha=0.6)
        handles, labels = axes[0, -1].get_legend_handles_labels()
        if handles:
            fig.legend(handles, labels, loc="outside right center", fontsize=8, title="post-processor",
                       title_fontsize=8)
        fig.suptitle(f"{planner}: quality against time, medians over experiments (valid outputs), 95 % intervals",
                     fontsize=11)
        written.append(save_figure(fig, Path(out_dir) / PARETO_FILE.format(planner=_safe(planner))))
    return written


def win_matrix(result: dict, planner: str, metric: str) -> tuple[list[str], np.ndarray, np.ndarray, np.ndarray]:
    """Posts, share of paired runs where the row beats the column, runs compared, and the pooled ``p_holm``.

    Summed over the experiments of ``planner``; NaN where a pair was not compared.
    """
    posts = result["posts"]
    k = len(posts)
    wins, runs, p = np.zeros((k, k)), np.zeros((k, k)), np.full((k, k), np.nan)
    where = {post: i for i, post in enumerate(posts)}
    for r in result["records"]:
        if r["planner"] != planner or r["metric"] != metric:
            continue
        i, j = where[r["post"]], where[r["baseline"]]
        wins[i, j] += r["wins"]
        wins[j, i] += r["losses"]
        runs[i, j] += r["n"]
        runs[j, i] += r["n"]
    for r in result["pooled"]:
        if r["planner"] == planner and r["metric"] == metric and r["p_holm"] is not None:
            i, j = where[r["post"]], where[r["baseline"]]
            p[i, j] = p[j, i] = r["p_holm"]
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(runs > 0, wins / runs, np.nan)
    return posts, share, runs, p


def _matrix_metric(result: dict) -> str:
    names = [m["name"] for m in result["metrics"]]
    for name in ("length", "excess"):
        if name in names:
            return name
    return names[0]


def plot_win_matrix(result: dict, out_dir, metric: str | None = None) -> Path:
    """``compare-wins.png``: per planner, the share of paired runs in which the row post-processor beats
    the column one on ``metric`` (default ``length``), over all experiments; ``*`` marks a pooled
    Holm-corrected sign-test p below 0.05."""
    from ..plots import new_figure, save_figure

    metric = metric or _matrix_metric(result)
    planners = result["planners"]
    cols = min(2, len(planners))
    rows = math.ceil(len(planners) / cols)
    k = len(result["posts"])
    fig, axes = new_figure(rows, cols)
    fig.set_size_inches(max(5.0, 0.55 * k + 2.5) * cols, max(4.5, 0.5 * k + 2.0) * rows)
    image = None
    for n, ax in enumerate(axes.flat):
        if n >= len(planners):
            ax.set_visible(False)
            continue
        posts, share, runs, p = win_matrix(result, planners[n], metric)
        image = ax.imshow(np.ma.masked_invalid(share), cmap="RdBu", vmin=0.0, vmax=1.0)
        for i in range(k):
            for j in range(k):
                if not np.isnan(share[i, j]):
                    star = "*" if not np.isnan(p[i, j]) and p[i, j] < ALPHA else ""
                    ax.text(j, i, f"{100 * share[i, j]:.0f}{star}", ha="center", va="center", fontsize=7,
                            color="white" if abs(share[i, j] - 0.5) > 0.3 else "black")
        ax.set_xticks(range(k), posts, rotation=45, ha="right", fontsize=8)
        ax.set_yticks(range(k), posts, fontsize=8)
        ax.set_xlabel("column: against", fontsize=8)
        ax.set_ylabel("row: wins [% of paired runs]", fontsize=8)
        ax.set_title(planners[n], fontsize=10)
    if image is not None:
        fig.colorbar(image, ax=axes, shrink=0.6, label="share of paired runs the row wins")
    fig.suptitle(f"win matrix on {metric} (* pooled sign test, Holm-corrected p < {ALPHA:g})", fontsize=11)
    return save_figure(fig, Path(out_dir) / WINS_FILE)


# -- the page --------------------------------------------------------------------------------------
_num = fmt_number


def _cell(r: dict) -> str:
    text = f"{_num(r['median_difference'])} [{_num(r['ci_low'])}, {_num(r['ci_high'])}]"
    if r.get("median_ratio") is not None:
        text += f" x{_num(r['median_ratio'])}"
    p = r.get("p_holm")
    mark = "<b>" if p is not None and p < ALPHA else ""
    return (f"{mark}{html.escape(text)}{'</b>' if mark else ''}<br><small>p {_num(r['p_value'], 2)}, "
            f"holm {_num(p, 2)}, {r['wins']}/{r['ties']}/{r['losses']}</small>")


def _table(rows: list[dict], metrics: list[str]) -> str:
    """Rows: pairs; columns: metrics; a cell: median difference [95 % CI], ratio, p, Holm p, W/T/L."""
    pairs = list(dict.fromkeys((r["post"], r["baseline"]) for r in rows))
    by = {(r["post"], r["baseline"], r["metric"]): r for r in rows}
    parts = ["<table><tr><th>post</th><th>against</th>" + "".join(f"<th>{html.escape(m)}</th>" for m in metrics)
             + "</tr>"]
    for post, base in pairs:
        cells = [_cell(by[(post, base, m)]) if (post, base, m) in by else "-" for m in metrics]
        parts.append(f"<tr><td>{html.escape(post)}</td><td>{html.escape(base)}</td>"
                     + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    parts.append("</table>")
    return "".join(parts)


def write_html(result: dict, out_dir, pngs: list, source: str = "") -> Path:
    """``out_dir/comparison.html``: the notes, the pictures (embedded), the pooled tables per planner, the
    levels, every experiment's tables (folded) and the invalid outputs."""
    import base64

    from .._io import write_text_atomic

    metrics = [m["name"] for m in result["metrics"]]
    units = {m["name"]: m["unit"] for m in result["metrics"]}
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>kns-ompl compare: {html.escape(source)}"
             "</title><style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;font-size:12px;"
             "margin-bottom:1em}td,th{border:1px solid #ccc;padding:3px 6px;text-align:right;vertical-align:top}"
             "td:nth-child(-n+2),th{text-align:left}img{max-width:100%}small{color:#555}</style></head><body>",
             f"<h1>Post-processor comparison: {html.escape(source)}</h1>",
             "<p>Each cell: median paired difference (post - against) in the metric's unit with its bootstrap "
             f"95 % interval, the median ratio (x), the p-value and its Holm correction over the pairs, and "
             f"wins/ties/losses of <i>post</i>. Bold: Holm-corrected p &lt; {ALPHA:g}. Pooled tables: over "
             "experiments (per-experiment medians, sign test; W/T/L count experiments). Units: "
             + ", ".join(f"{html.escape(m)} [{html.escape(units[m])}]" for m in metrics) + ".</p>"]
    if result["notes"]:
        parts.append("<ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in result["notes"]) + "</ul>")
    for png in pngs:
        png = Path(png)
        if png.is_file():
            data = base64.b64encode(png.read_bytes()).decode()
            parts.append(f"<p><img alt='{html.escape(png.stem)}' src='data:image/png;base64,{data}'></p>")
    for planner in result["planners"]:
        parts.append(f"<h2>{html.escape(planner)}: pooled over experiments</h2>")
        parts.append(_table([r for r in result["pooled"] if r["planner"] == planner], metrics))
        levels = [lv for lv in result["levels"] if lv["planner"] == planner]
        parts.append("<table><tr><th>post</th><th>valid</th><th>time [s]</th><th>excess [%]</th>"
                     "<th>length / raw</th></tr>")
        for lv in levels:
            def level(key, scale=1.0):
                v = lv[key]
                if v["median"] is None:
                    return "-"
                return (f"{_num(v['median'] * scale)} [{_num(v['ci_low'] * scale)}, "
                        f"{_num(v['ci_high'] * scale)}] ({v['experiments']})")
            share = "-" if lv["valid_share"] is None else f"{100 * lv['valid_share']:.1f} %"
            parts.append(f"<tr><td>{html.escape(lv['post'])}</td><td>{share}</td><td>{level('time')}</td>"
                         f"<td>{level('excess', 100.0)}</td><td>{level('length_ratio')}</td></tr>")
        parts.append("</table>")
    parts.append("<h2>Per experiment</h2>")
    for exp in result["experiments"]:
        mine = [r for r in result["records"] if r["experiment_id"] == exp["experiment_id"]]
        shortest = "" if exp["shortest"] is None else f", shortest {exp['shortest']:.3f} m"
        parts.append(f"<details><summary>{html.escape(exp['experiment'])} (experiment {exp['experiment_id']}"
                     f"{shortest})</summary>")
        for planner in dict.fromkeys(r["planner"] for r in mine):
            parts.append(f"<h3>{html.escape(planner)}</h3>")
            parts.append(_table([r for r in mine if r["planner"] == planner], metrics))
        parts.append("</details>")
    invalid = result["invalid"]
    parts.append(f"<h2>Invalid outputs ({len(invalid)})</h2><p>They count as losses on every metric.</p>")
    if invalid:
        parts.append("<details><summary>list</summary><table><tr><th>experiment</th><th>planner</th><th>post</th>"
                     "<th>run</th><th>reason</th></tr>"
                     + "".join(f"<tr><td>{html.escape(i['experiment'])}</td><td>{html.escape(i['planner'])}</td>"
                               f"<td>{html.escape(i['post'])}</td><td>{i['run_index']}</td><td>{i['reason']}</td></tr>"
                               for i in invalid) + "</table></details>")
    parts.append("</body></html>\n")
    return write_text_atomic(Path(out_dir) / HTML_FILE, "\n".join(parts))

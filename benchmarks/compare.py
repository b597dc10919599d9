"""Run benchmarks/compare.toml and write docs/comparison.md: which post-processor is better, by how much, how sure.

    python benchmarks/compare.py                   # the full comparison (estimate: see docs/comparison.md)
    python benchmarks/compare.py --quick           # a smaller trial run, labelled as such, with a time estimate

Steps: writes the generated rigid problems if missing (``benchmarks/rigid/make_problems.py``); runs
each part of ``benchmarks/compare.toml`` with ``run_benchmark`` into one database (``--out``,
default ``out/compare``; running again into the same folder finishes an interrupted run, as
``kns-ompl bench --resume``); then what ``kns-ompl compare DB --config benchmarks/compare.toml
--html`` does: the statistics, the Pareto plots and the win matrix into ``docs/comparison/``,
``comparison.html`` and ``comparison.json`` into the output folder (too large to commit), and
``docs/comparison.md`` with the tables.

``--quick`` keeps every planner and post-processor but runs 3 of the planar scenarios, 3 of the
worlds and fewer runs; it prints the wall time of each part and the full run's estimate (each
part's time per run times its full run count).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from kns_ompl._validate import load_toml_or_yaml  # noqa: E402
from kns_ompl.errors import ConfigError  # noqa: E402
from kns_ompl.harness import config_from_dict, run_benchmark  # noqa: E402
from kns_ompl.harness._compare_plots import plot_pareto, plot_win_matrix, write_html  # noqa: E402
from kns_ompl.harness._compare_stats import fmt_number  # noqa: E402
from kns_ompl.harness.compare import compare_groups, load_groups, worlds_of  # noqa: E402

CONFIG = REPO / "benchmarks" / "compare.toml"
DOC = REPO / "docs" / "comparison.md"
PICTURES = REPO / "docs" / "comparison"
QUICK_SCENARIOS = ["SE01", "SE04-table7", "SE09"]  # --quick: planar scenarios
QUICK_WORLDS = 3                                      # --quick: generated worlds
QUICK_RUNS = {"planar": 3, "se2": 2, "se3": 2}        # --quick: runs per part
REFERENCE = "kns-taut"                                # the tables compare every post-processor with this one


def parts(quick: bool) -> list[tuple[str, dict, object]]:
    """[(part name, full config table, config to run)] of compare.toml."""
    data = load_toml_or_yaml(CONFIG, ConfigError)
    out = []
    for name, table in data.items():
        run = json.loads(json.dumps(table))  # a copy
        if quick:
            run["runs"] = QUICK_RUNS.get(name, 2)
            if "worlds" in run:
                run["worlds"]["count"] = QUICK_WORLDS
                run["scenarios"] = [s for s in run.get("scenarios", []) if s in QUICK_SCENARIOS]
        out.append((name, table, config_from_dict(run, source=f"{CONFIG.name}[{name}]", base_dir=CONFIG.parent,
                                                  default_name=name)))
    return out


def full_runs(table: dict) -> int:
    """Runs of a part's full config: (scenarios + worlds) x planners x runs."""
    experiments = len(table.get("scenarios", [])) + table.get("worlds", {}).get("count", 0)
    return experiments * len(table["planners"]) * table["runs"]


def _num(value, digits: int = 3, scale: float = 1.0) -> str:
    return fmt_number(None if value is None else value * scale, digits)


def _interval(level: dict, scale: float = 1.0, digits: int = 3) -> str:
    if level is None or level.get("median") is None:
        return "-"
    return (f"{_num(level['median'], digits, scale)} [{_num(level['ci_low'], digits, scale)}, "
            f"{_num(level['ci_high'], digits, scale)}]")


def _pooled(result: dict, planner: str, a: str, b: str, metric: str) -> dict | None:
    for r in result["pooled"]:
        if r["planner"] == planner and r["metric"] == metric and {r["post"], r["baseline"]} == {a, b}:
            return r
    return None


def _versus(r: dict | None, reference: str) -> str:
    """``reference`` against the row's post-processor on length: ratio [CI], W/T/L, Holm p (from its side)."""
    if r is None:
        return "-", "-", "-"
    ratio = f"{_num(r['median_ratio'])} [{_num(r['ratio_ci_low'])}, {_num(r['ratio_ci_high'])}]"
    wtl = f"{r['wins']}/{r['ties']}/{r['losses']}"
    if r["post"] != reference:  # the record is "this vs reference": turn it round
        ratio = f"1/({ratio})"
        wtl = f"{r['losses']}/{r['ties']}/{r['wins']}"
    return ratio, wtl, _num(r["p_holm"], 2)


def summary_lines(result: dict) -> list[str]:
    """Per planner: the post-processors with the lowest pooled median length ratio to the raw path, and how sure."""
    lines = []
    for planner in result["planners"]:
        levels = [lv for lv in result["levels"] if lv["planner"] == planner and lv["post"] != "none"
                  and lv["length_ratio"]["median"] is not None]
        levels.sort(key=lambda lv: lv["length_ratio"]["median"])
        if len(levels) < 2:
            continue
        best, second = levels[0], levels[1]
        r = _pooled(result, planner, best["post"], second["post"], "length")
        text = (f"- **{planner}**: shortest {best['post']} (median length / raw "
                f"{_interval(best['length_ratio'])}, {100 * best['valid_share']:.0f} % valid), then "
                f"{second['post']} ({_interval(second['length_ratio'])}, {100 * second['valid_share']:.0f} % valid)")
        if r is not None:
            wins = r["wins"] if r["post"] == best["post"] else r["losses"]
            text += (f"; {best['post']} has the shorter median in {wins} of {r['experiments']} experiments "
                     f"(sign test, Holm-corrected p = {_num(r['p_holm'], 2)})")
        lines.append(text + ".")
    return lines


def write_doc(result: dict, runs: list[dict], seconds_compare: float, quick: bool, pictures: list[Path],
              estimate: float | None) -> Path:
    rel = lambda p: os.path.relpath(p, DOC.parent)  # noqa: E731
    load = os.getloadavg()
    lines = ["# Post-processor comparison", ""]
    if quick:
        lines += ["> **A smaller trial run, not the comparison itself**: 3 planar scenarios, 3 generated worlds and "
                  f"{QUICK_RUNS['planar']} runs per planner ({QUICK_RUNS['se2']} on the rigid problems). The "
                  "intervals are wide and the pooled tests weak; the full run is "
                  "`python benchmarks/compare.py`.", ""]
    lines += [
        f"Generated by `python benchmarks/compare.py{' --quick' if quick else ''}` from "
        "[`benchmarks/compare.toml`](../benchmarks/compare.toml) on "
        f"{datetime.date.today().isoformat()} ({os.cpu_count()} cores, load average {load[0]:.1f} at the end). "
        "Every post-processor is applied to the same raw path of every run; `kns-ompl compare` pairs them "
        "([formulas](metrics.md#comparing-post-processors)).", "",
        "| part | experiments | planners | runs per planner | time limit [s] | runs | wall time [s] |",
        "| --- | --- | --- | --- | --- | --- | --- |"]
    for part in runs:
        lines.append(f"| {part['name']} | {part['experiments']} | {', '.join(part['planners'])} | {part['runs']} | "
                     f"{part['time_limit']:g} | {part['total']} | {part['seconds']:.0f} |")
    total = sum(p["seconds"] for p in runs) + seconds_compare
    lines += ["", f"The comparison itself took {seconds_compare:.0f} s; {total:.0f} s in all with `--jobs 2`."]
    if estimate is not None:
        lines += [f"Estimated full run (each part's time per run times its full run count, plus the "
                  f"comparison): about {estimate / 60:.0f} min on this machine."]
    lines += ["", "Post-processors: " + ", ".join(f"`{p}`" for p in result["posts"]) + " (`none` is the raw path).",
              "", "## Summary", "", *summary_lines(result), "", "## Notes", ""]
    lines += [f"- {note}" for note in result["notes"]] or ["- none"]
    invalid: dict = {}
    for item in result["invalid"]:
        invalid[(item["planner"], item["post"])] = invalid.get((item["planner"], item["post"]), 0) + 1
    if invalid:
        lines += ["- invalid outputs (they lose on every metric): "
                  + ", ".join(f"{p} {k} {n}" for (p, k), n in sorted(invalid.items()))]
    wins = next((p for p in pictures if p.name == "compare-wins.png"), None)
    for planner in result["planners"]:
        lines += ["", f"## {planner}", ""]
        pareto = next((p for p in pictures if p.name == f"compare-pareto-{planner}.png"), None)
        if pareto is not None:
            lines += [f"![{planner}: quality against post-processing time]({rel(pareto)})", ""]
        lines += ["Levels: medians over experiments of the per-experiment medians over valid outputs, bootstrap "
                  f"95 % intervals. Last columns: `{REFERENCE}` against the row on length, pooled over experiments "
                  f"(median of the per-experiment median ratios {REFERENCE} / row, wins/ties/losses of "
                  f"{REFERENCE} over experiments, Holm-corrected sign-test p); a ratio of 0 means most of the row's "
                  "outputs were invalid (an invalid output's length counts as infinite).", "",
                  f"| post | valid | excess [%] | length / raw | time [ms] | {REFERENCE} / row, length | "
                  f"{REFERENCE} W/T/L | Holm p |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for lv in (lv for lv in result["levels"] if lv["planner"] == planner):
            share = "-" if lv["valid_share"] is None else f"{100 * lv['valid_share']:.1f} %"
            versus = _versus(_pooled(result, planner, lv["post"], REFERENCE, "length"), REFERENCE) \
                if lv["post"] != REFERENCE else ("-", "-", "-")
            lines.append(f"| `{lv['post']}` | {share} | {_interval(lv['excess'], 100.0)} | "
                         f"{_interval(lv['length_ratio'])} | {_interval(lv['time'], 1e3)} | {' | '.join(versus)} |")
    if wins is not None:
        lines += ["", "## Win matrix", "",
                  "Share of paired runs in which the row beats the column on length, over all experiments "
                  "(`*`: pooled sign test, Holm-corrected p < 0.05).", "", f"![win matrix]({rel(wins)})"]
    lines += ["", "## Regenerate", "", "<!-- docs-test: long clone (the bench, then the comparison: minutes) -->",
              "```bash", f"python benchmarks/compare.py{' --quick' if quick else ''}"
              "                  # the bench, then the comparison", "kns-ompl compare out/compare/benchmark.db "
              "--config benchmarks/compare.toml --html --out out/compare   # the comparison alone", "```", "",
              "`out/compare/comparison.html` holds every experiment's tables and "
              "`out/compare/comparison.json` every record (`kns-ompl compare --json`).", ""]
    DOC.write_text("\n".join(lines))
    return DOC


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=str(REPO / "out" / "compare"), help="benchmark output folder")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="a smaller trial run (labelled), with a time estimate")
    args = parser.parse_args(argv)
    out = Path(args.out)
    if not (REPO / "benchmarks" / "rigid" / "generated" / "window_3d.cfg").is_file():
        subprocess.run([sys.executable, str(REPO / "benchmarks" / "rigid" / "make_problems.py")], check=True)
    runs, configs, estimate, groups_full = [], [], 0.0, 0
    for name, table, config in parts(args.quick):
        t0 = time.perf_counter()
        summary = run_benchmark(config, out, jobs=args.jobs, resume=True, progress=False)
        seconds = time.perf_counter() - t0
        total = config.run_count
        runs.append({"name": name, "experiments": len(config.scenarios), "planners": [p.label for p in config.planners],
                     "runs": config.runs, "time_limit": config.time_limit, "total": total, "seconds": seconds})
        estimate += seconds / max(total, 1) * full_runs(table)
        groups_full += full_runs(table) // table["runs"]
        configs.append(config)
        print(f"{name}: {summary.ran} runs ({summary.skipped} already done) in {seconds:.0f} s", flush=True)
    t0 = time.perf_counter()
    groups, notes = load_groups(out / "benchmark.db", worlds_of(configs))
    result = compare_groups(groups, notes=notes)
    PICTURES.mkdir(parents=True, exist_ok=True)
    pictures = plot_pareto(result, PICTURES) + [plot_win_matrix(result, PICTURES)]
    seconds_compare = time.perf_counter() - t0
    write_html(result, out, pictures, str(out / "benchmark.db"))
    from kns_ompl.cli._common import jsonable

    (out / "comparison.json").write_text(json.dumps(jsonable(result), allow_nan=False))
    # the comparison's time grows with the number of (experiment, planner) groups
    estimate = estimate + seconds_compare * groups_full / max(len(groups), 1) if args.quick else None
    doc = write_doc(result, runs, seconds_compare, args.quick, pictures, estimate)
    print(f"comparison in {seconds_compare:.0f} s; wrote {doc}, {PICTURES}/, {out / 'comparison.html'}")
    if estimate is not None:
        print(f"estimated full run: {estimate / 60:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())

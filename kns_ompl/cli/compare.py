"""``kns-ompl compare DB``: which post-processor is better, by how much, and how sure (paired statistics)."""

from __future__ import annotations

from pathlib import Path

from ._common import check_output_dir, print_result


def register(sub) -> None:
    from ..harness.compare import DEFAULT_METRICS, METRICS

    p = sub.add_parser("compare", help="compare post-processors pair by pair on the same raw paths (intervals, "
                                       "tests, win matrix)",
                       description="For each experiment and planner of a benchmark database, every pair of "
                                   "post-processors (or each against --baseline) on the same raw paths: median "
                                   "paired difference and ratio with bootstrap 95%% intervals, Wilcoxon "
                                   "signed-rank p (Holm-corrected over the pairs), wins/ties/losses; then pooled "
                                   "over experiments (sign test). Invalid outputs lose on every metric. Prints the "
                                   "pooled table and writes a Pareto plot per planner and a win matrix "
                                   "(docs/metrics.md#comparing-post-processors).")
    p.add_argument("db", help="benchmark database (kns-ompl bench, or ompl.tools.Benchmark logs of wrapped planners)")
    p.add_argument("--baseline", metavar="K", help="compare each post-processor with K only (default: every pair)")
    p.add_argument("--metric", metavar="M", nargs="+", action="extend",
                   help=f"metrics to compare (default: {' '.join(DEFAULT_METRICS)}); known: {', '.join(METRICS)}")
    p.add_argument("--config", metavar="CONFIG",
                   help="the benchmark config the database ran (or a file of configs, benchmarks/compare.toml): "
                        "the worlds for 'excess', checked against each experiment's config_hash")
    p.add_argument("--json", action="store_true", help="print the whole comparison as one JSON object")
    p.add_argument("--html", action="store_true", help="also write DIR/comparison.html (tables and pictures)")
    p.add_argument("--out", metavar="DIR", help="folder for the pictures (default: the database's folder)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..harness._compare_plots import plot_pareto, plot_win_matrix, write_html
    from ..harness.compare import compare, format_comparison

    result = compare(args.db, metrics=args.metric, baseline=args.baseline, config=args.config)
    out = check_output_dir(args.out) if args.out is not None else Path(args.db).resolve().parent
    pngs = plot_pareto(result, out) + [plot_win_matrix(result, out)]
    page = write_html(result, out, pngs, str(args.db)) if args.html else None
    print_result(result, format_comparison, pngs, page, args.json)
    return 0

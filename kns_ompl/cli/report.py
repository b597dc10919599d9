"""``kns-ompl report DB``: summary table per planner x post-processor, box plots as PNGs, optionally an HTML page."""

from __future__ import annotations

from pathlib import Path

from ._common import check_output_dir, print_result


def register(sub) -> None:
    p = sub.add_parser("report", help="summarise a benchmark database (table, box plots, HTML page)",
                       description="Print mean, median and IQR of path length and time (and the means of the "
                                   "other measures) per experiment, planner and post-processor, and write one "
                                   "PNG of box plots per experiment (one panel per attribute, each planner and "
                                   "each planner+post-processor as a category).")
    p.add_argument("db", help="benchmark database (benchmark.db)")
    p.add_argument("--out", metavar="DIR", help="folder for the PNGs (default: the database's folder)")
    p.add_argument("--json", action="store_true", help="print the summary as a JSON list instead of a table")
    p.add_argument("--html", action="store_true",
                   help="also write DIR/report.html: the tables and the figures in one page")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..harness import format_table, plot_report, summarize, write_html

    rows = summarize(args.db)
    out = check_output_dir(args.out) if args.out is not None else Path(args.db).resolve().parent
    pngs = plot_report(args.db, out)
    page = write_html(args.db, out, rows, pngs) if args.html else None
    print_result(rows, format_table, pngs, page, args.json)
    return 0

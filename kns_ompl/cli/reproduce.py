"""``kns-ompl reproduce``: rerun the paper's Tables 5 and 7 and Figures 6-9 into a folder, with the report."""

from __future__ import annotations

from ._common import check_output_dir, print_json

DEFAULT_OUT = "reproduction"


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="reproduce the paper's tables and figures with a report",
                       description="Run grid APF on SE01-SE12, apply RDP, KNS and the other post-processors, "
                                   "compare with the paper's Tables 5 and 7 and with the exact shortest path, and "
                                   "write the report (README.md), results.json and the figures into a folder. "
                                   "Progress goes to stderr.")
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR",
                   help=f"output folder (default {DEFAULT_OUT}/; created, files in it are replaced)")
    p.add_argument("--validate", action="store_true",
                   help="also check the shortest paths against a 10 s BIT* run per world and a brute-force grid "
                        "(adds about 2.5 minutes)")
    p.add_argument("--json", action="store_true", help="print a JSON summary (the full numbers are in results.json)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..reproduction import reproduce

    out = check_output_dir(args.out)
    results = reproduce(out, progress=True, validate=args.validate)
    rows = [r for r in results["table7"] if r["in_table7"]]
    claims = results["claims"]
    summary = {
        "out": str(out), "files": results["files"], "seconds": results["info"]["seconds"],
        "rdp": results["settings"]["rdp"], "kns": results["settings"]["kns"],
        "table7": {r["environment"]: {"paper": {k: r["paper"][k] for k in ("apf", "rdp", "kns")},
                                      "ours": {k: r["ours"][k] for k in ("apf", "rdp", "kns")},
                                      "shortest": r["shortest"]} for r in rows},
        "kns_shorter_than_apf_and_rdp": {"holds_in": claims["kns_shorter"]["holds_in"],
                                         "of": claims["kns_shorter"]["of"]},
        "collision_free": {m: v["collision_free_analytic"] for m, v in claims["obstacle_avoidance"].items()},
        "validated": results["validation"] is not None,
    }
    if args.json:
        print_json(summary)
    else:
        kns = summary["kns"]
        c = summary["kns_shorter_than_apf_and_rdp"]
        print(f"report     {results['files'][0]}")
        print(f"results    {results['files'][1]}")
        print(f"figures    {len(results['files']) - 2} PNG files in {out}")
        print(f"RDP        epsilon {summary['rdp']['epsilon']:g} m ({summary['rdp']['variant']})")
        print(f"KNS        rule {kns['rule']}, threshold {kns['threshold']:g} deg")
        print(f"claim      KNS shorter than APF and RDP in {c['holds_in']} of {c['of']} environments")
        print(f"time       {summary['seconds']:.1f} s")
    return 0

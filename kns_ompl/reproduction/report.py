"""The reproduction's markdown report and ``results.json``, rendered from the computed numbers only.

:func:`render_report` turns the ``results`` dict of
:func:`kns_ompl.reproduction.compute.compute` (plus the optional validation
and run information) into markdown; :func:`write_outputs` writes it and
``results.json`` atomically.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..cli._common import jsonable
from . import paper_data
from .compute import METHOD_LABELS, METHODS, NAMED_RULES, sweep_at

__all__ = ["render_report", "write_outputs", "write_text_atomic", "REPORT_NAME", "RESULTS_NAME"]

REPORT_NAME = "README.md"
RESULTS_NAME = "results.json"
OMPL_METHODS = tuple(m for m in METHODS if m.startswith("ompl-"))


# --------------------------------------------------------------------------
# formatting
# --------------------------------------------------------------------------


def _f(x, nd: int = 2, signed: bool = False) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x:+.{nd}f}" if signed else f"{x:.{nd}f}"


def _pct(x, nd: int = 1, signed: bool = False) -> str:
    return "—" if x is None else _f(100.0 * x, nd, signed)


def _table(header: list, rows: list, align: str | None = None) -> str:
    align = align or ("l" + "r" * (len(header) - 1))
    sep = ["---:" if a == "r" else "---" for a in align]
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(sep) + " |"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _interval(lo: float, hi: float) -> str:
    return f"{lo:g}" if lo == hi else f"{lo:g}-{hi:g}"


def _label(m: str) -> str:
    return METHOD_LABELS.get(m, m)


# --------------------------------------------------------------------------
# sections
# --------------------------------------------------------------------------


def _t7(results: dict) -> list:
    return [r for r in results["table7"] if r["in_table7"]]


def _diffs(results: dict, col: str) -> np.ndarray:
    return np.array([r["diff"][col] for r in _t7(results)])


def _summary(results: dict, validation: dict | None) -> str:
    t7 = _t7(results)
    n = len(t7)
    s = results["settings"]
    sweep = results["kns_sweep"]
    apf_d, rdp_d, kns_d = (_diffs(results, c) for c in ("apf", "rdp", "kns"))
    rdp_row = next(r for r in results["rdp_sweep"] if r["variant"] == s["rdp"]["variant"]
                   and r["epsilon"] == s["rdp"]["epsilon"])
    named = sweep["closest_named"]
    best_named = sweep["best"][named]
    any_r = sweep["closest_any"]
    best_any = sweep["best"][any_r]
    c1 = results["claims"]["kns_shorter"]
    av = results["claims"]["obstacle_avoidance"]
    gaps = {m: np.mean([r["gaps"][m] for r in t7]) for m in METHODS}
    fails = [e for e, v in c1["environments"].items() if not v["holds"]]
    worst = int(np.argmax(np.abs(rdp_d)))
    lines = [
        f"- **APF** (grid APF, the paper's settings): ours minus paper is at most "
        f"{np.abs(apf_d).max():.3f} m over the {n} environments.",
        f"- **RDP** (epsilon = {s['rdp']['epsilon']:g} m, distance to the infinite line): "
        f"{rdp_row['within_tolerance']} of {n} lengths are within {s['rdp_tolerance'] * 100:g} cm of the paper's; "
        f"the largest difference is {rdp_d[worst]:+.2f} m in {t7[worst]['environment']}"
        + (", where the paper's own percentage column implies our length (a misprint; see the RDP section)."
           if t7[worst]["environment"] == "SE09" else "."),
        f"- **KNS**: no reading of the rule and no threshold reproduces the paper's KNS column. The closest of "
        f"the two rules the library offers is `{named}` with any threshold in "
        f"{_best_interval(sweep, named)} deg (the report uses {s['kns']['threshold']:g} deg): mean "
        f"|ours - paper| {best_named['mean_abs_diff']:.2f} m, ours longer by {kns_d.mean():+.2f} m on average "
        f"and longer in {int((kns_d > 0).sum())} of {n}. Of all {len(sweep['best'])} readings explored, "
        f"`{any_r}` at {best_any['threshold']:g} deg comes closest ({best_any['mean_abs_diff']:.2f} m), "
        f"still with {best_any['matches']} of {n} within {sweep['tolerance']:g} m.",
        f"- **Claim \"KNS is shorter than APF and RDP in every environment\"**: holds in {c1['holds_in']} of "
        f"{c1['of']} with the report's KNS" + (f" (fails in {', '.join(fails)})" if fails else "") + "; "
        + _claim_sweep_sentence(c1) + ".",
        f"- **Claim \"KNS retains obstacle avoidance\"**: KNS paths are collision-free in "
        f"{av['kns']['collision_free_fcl']} of {n} (exact motion check) and {av['kns']['collision_free_analytic']}"
        f" of {n} (analytic), smallest clearance {av['kns']['min_clearance_analytic']:.3f} m; KNS-safe "
        f"{av['kns-safe']['collision_free_fcl']}/{n}, smallest clearance "
        f"{av['kns-safe']['min_clearance_analytic']:.3f} m. "
        f"This is a property of these paths, not of KNS: plain KNS never checks its shortcuts.",
        f"- **The limit**: on average the paths are {_pct(gaps['apf'])} % (APF), {_pct(gaps['rdp'])} % (RDP) and "
        f"{_pct(gaps['kns'])} % (KNS) longer than the exact shortest collision-free path (the optimality gap). "
        f"OMPL's `simplifyMax` gets to {_pct(gaps['ompl-max'])} %, but it pulls the path tight against the "
        f"obstacles: clearance {av['ompl-max']['min_clearance_analytic'] * 1000:+.1f} mm at worst, colliding in "
        f"{n - av['ompl-max']['collision_free_analytic']} of {n} by the analytic check. `kns-taut` (KNS, then "
        f"pulled taut with exact motion checks) gets to {_pct(gaps['kns-taut'])} % and is collision-free in "
        f"{av['kns-taut']['collision_free_analytic']} of {n}; the rest of its gap is the APF's route, which it "
        f"keeps (see docs/path-quality.md).",
    ]
    if validation:
        v = validation
        line = (f"- **Validation** of the shortest lengths: {v['planner_name']} ({v['time_limit']:g} s per world) "
                f"ends {_pct(v['planner_min_gap'], 2, True)} to {_pct(v['planner_max_gap'], 2, True)} % above them")
        if v.get("grid"):
            g = v["grid"]
            offs = ", ".join(f"{_pct(c['bias'], 2, True)} % (cell {c['cell']:g} m)" for c in g["cells"])
            verdict = "inside" if g["within_expected"] else "outside"
            line += f"; the brute-force grid on {g['environment']} is {offs} off, {verdict} the expected 0 to +2.7 %"
        lines.append(line + ".")
    else:
        lines.append("- **Validation** of the shortest lengths was not run (add `--validate`).")
    se = results.get("se04")
    if se:
        lines.append(f"- **SE04**: Table 6's seven-obstacle SE04 gives an APF length of {se['listed']['apf']:.2f} m, "
                     f"not Table 7's {se['paper_apf']:.2f} m; without its last obstacle (27, 25) it gives "
                     f"{se['as_run']['apf']:.2f} m. Table 7's row is reproduced on that six-obstacle world.")
    return "\n".join(lines)


def _best_interval(sweep: dict, reading: str) -> str:
    best = sweep["best"][reading]
    return f"[{best['lo']:g}, {best['hi']:g}]"


def _spans(spans: list) -> str:
    return ", ".join(_interval(lo, hi) for lo, hi in spans) or "none"


def _claim_sweep_sentence(c1: dict) -> str:
    parts = []
    for reading in NAMED_RULES:
        a = c1["across_sweep"].get(reading)
        if not a:
            continue
        if a["holds_everywhere_for"]:
            parts.append(f"with the `{reading}` rule it holds everywhere for thresholds "
                         f"{_spans(a['holds_everywhere_for'])}"
                         f" deg, but those paths cut through obstacles (collision-free in at most "
                         f"{a['collision_free_there']} of {c1['of']})")
        else:
            parts.append(f"with the `{reading}` rule no threshold makes it hold everywhere "
                         f"(at best in {a['max_holds_in']} of {c1['of']})")
    return "; ".join(parts) if parts else "the sweep was not run"


def _setup(results: dict, info: dict) -> str:
    s = results["settings"]
    m = s["methods"]
    ompl = ", ".join(f"`{k}`" for k in OMPL_METHODS)
    return "\n".join([
        "- **Worlds**: `scenarios/SE01.toml` ... `SE12.toml` copy Table 6; the paper's point obstacles are given "
        "a 1.0 m disc radius and the robot a 0.5 m radius. Table 7's SE04 row uses `SE04-table7` (see the SE04 "
        "section); Table 6's SE04 is reported separately as \"SE04 (Table 6)\".",
        "- **APF**: `grid-apf`, the paper's grid potential field (0.5 m cells, kp 5, eta 100, 5 m influence).",
        f"- **RDP**: registry entry `rdp`, epsilon = {s['rdp']['epsilon']:g} m, variant `{s['rdp']['variant']}` "
        "(the RDP epsilon section says why).",
        f"- **KNS**: registry entry `kns`, rule `{s['kns']['rule']}`, threshold {s['kns']['threshold']:g} deg: "
        f"{s['kns']['reason']} (the KNS sweep section).",
        f"- **KNS-safe**: registry entry `kns-safe` with the same rule and threshold, "
        f"{', '.join(f'{k} = {v:g}' for k, v in m['kns-safe']['params'].items() if k not in ('rule', 'threshold'))}"
        ": it drops a waypoint only where the shortcut is a valid motion, and (passes = 0) repeats passes on "
        "its own output until one drops nothing.",
        "- **KNS-taut**: registry entry `kns-taut` with its defaults: KNS, then a deterministic tightening "
        "(farthest valid shortcuts, corner cuts by multisection on exact motion validity) that pulls the path "
        "taut while passing every obstacle on the same side (docs/postprocessors.md, kns-taut).",
        f"- **OMPL**: {ompl}: OMPL's own `PathSimplifier` operations with OMPL's defaults, on the same FCL "
        f"world; the randomised ones run after seeding OMPL's RNG with {s['seed']}.",
        "- **Measures** (`docs/metrics.md`): the paper gives no formula for any Table 5 measure, so each has one "
        "documented definition. Clearance is measured two ways: the FCL signed distance from the robot's disc to "
        "the nearest obstacle disc (\"surface\"), and the distance from the path to the nearest obstacle *centre* "
        "(\"centre\", the paper's obstacles being points). Validity and the surface minimum clearance come "
        "from the exact motion check (the robot's disc swept along every segment), cross-checked analytically "
        f"every {s['analytic_spacing'] * 100:g} cm.",
        "- **Shortest path**: `kns_ompl.shortest_path` (tangent visibility graph + Dijkstra; exact for discs, "
        "`docs/shortest-path.md`), for the robot centre among discs of radius 1.5 m, within the scenario bounds.",
    ])


def _table7(results: dict) -> str:
    rows = []
    for r in results["table7"]:
        o = r["ours"]
        if r["in_table7"]:
            p, d = r["paper"], r["diff"]
            rows.append([r["environment"], _f(p["apf"]), _f(p["rdp"]), _f(p["kns"]), _f(o["apf"]), _f(o["rdp"]),
                         _f(o["kns"]), _f(d["apf"], 2, True), _f(d["rdp"], 2, True), _f(d["kns"], 2, True)])
        else:
            rows.append([r["environment"], "—", "—", "—", _f(o["apf"]), _f(o["rdp"]), _f(o["kns"])] + ["—"] * 3)
    lengths = _table(["env", "paper APF", "paper RDP", "paper KNS", "ours APF", "ours RDP", "ours KNS",
                      "Δ APF", "Δ RDP", "Δ KNS"], rows)
    rows = []
    for r in results["table7"]:
        o = r["ours"]
        p = r.get("paper")
        cells = [r["environment"]]
        for k in ("rdp_reduction", "kns_reduction"):
            cells += [_f(p[k]) if p else "—", _f(o[k])]
        for k in ("rdp_percent", "kns_percent"):
            cells += [_f(p[k]) if p else "—", _f(o[k])]
        rows.append(cells)
    reductions = _table(["env", "RDP [m] paper", "RDP [m] ours", "KNS [m] paper", "KNS [m] ours",
                         "RDP [%] paper", "RDP [%] ours", "KNS [%] paper", "KNS [%] ours"], rows)
    head = ["env", "shortest [m]"] + [_label(m) for m in METHODS] + ["paper APF", "paper RDP", "paper KNS"]
    rows = []
    for r in results["table7"]:
        pg = r.get("paper_gaps", {})
        rows.append([r["environment"], _f(r["shortest"], 3)] + [_pct(r["gaps"][m]) for m in METHODS]
                    + [_pct(pg.get(m)) for m in paper_data.TABLE5_METHODS])
    t7 = _t7(results)
    rows.append(["**mean**", ""] + [_pct(np.mean([r["gaps"][m] for r in t7])) for m in METHODS]
                + [_pct(np.mean([r["paper_gaps"][m] for r in t7])) for m in paper_data.TABLE5_METHODS])
    gaps = _table(head, rows)
    return "\n\n".join([
        "Path lengths [m]; Δ = ours - paper. Table 7's SE04 row is computed on `SE04-table7`.",
        lengths,
        "Reductions relative to APF, absolute [m] and in % of the APF length (paper and ours side by side). "
        "The paper heads these columns \"RDP - APF\" and \"KNS - APF\" but prints APF - RDP and APF - KNS.",
        reductions,
        "Optimality gap = length / shortest - 1 [%] for every method; the last three columns apply the gap to "
        f"the paper's own lengths. The mean is over the {len(t7)} Table 7 rows.",
        gaps,
    ])


def _se04(results: dict) -> str:
    se = results.get("se04")
    if not se:
        return "Not computed in this run (SE04 not included)."
    li, ar = se["listed"], se["as_run"]
    rows = [[f"`{li['world']}` (Table 6)", li["obstacles"], _f(li["apf"]), _f(li["rdp"]), _f(li["kns"]),
             _f(li["shortest"], 3)],
            [f"`{ar['world']}` (as run)", ar["obstacles"], _f(ar["apf"]), _f(ar["rdp"]), _f(ar["kns"]),
             _f(ar["shortest"], 3)],
            ["paper, Table 7", "", _f(paper_data.TABLE7["SE04"][0]), _f(paper_data.TABLE7["SE04"][1]),
             _f(paper_data.TABLE7["SE04"][2]), ""]]
    return "\n\n".join([
        "Table 6 lists seven obstacles for SE04, the last at (27, 25). On that world the paper's own grid APF "
        f"(which `grid-apf` reproduces to the centimetre everywhere else) gives {li['apf']:.2f} m, but Table 7 "
        f"reports {se['paper_apf']:.2f} m. Without the last obstacle it gives {ar['apf']:.2f} m, and RDP on that "
        f"path gives {ar['rdp']:.2f} m (Table 7: {paper_data.TABLE7['SE04'][1]:.2f} m). So Table 7 was evidently "
        "run on a six-obstacle SE04, with the same obstacles as SE03 and start and goal swapped. "
        "`scenarios/SE04.toml` keeps Table 6's world; "
        "`scenarios/SE04-table7.toml` is the world as run, and the Table 7 analogue uses it.",
        _table(["world", "obstacles", "APF [m]", "RDP [m]", "KNS [m]", "shortest [m]"], rows),
    ])


def _rdp(results: dict) -> str:
    s = results["settings"]["rdp"]
    t7 = _t7(results)
    envs = [r["environment"] for r in t7]
    variants = sorted({r["variant"] for r in results["rdp_sweep"]})
    same = len(variants) > 1 and all(
        r["lengths"] == next(q for q in results["rdp_sweep"] if q["variant"] == variants[0]
                             and q["epsilon"] == r["epsilon"])["lengths"] for r in results["rdp_sweep"])
    shown = [r for r in results["rdp_sweep"] if r["variant"] == s["variant"]] if same else results["rdp_sweep"]
    rows = [[r["variant"], f"{r['epsilon']:g}", _f(r["mean_abs_diff"], 3), _f(r["max_abs_diff"], 3),
             f"{r['within_tolerance']} / {len(r['lengths'])}"] for r in shown]
    diffs = [r for r in t7]
    per_env = _table(["env"] + envs, [["ours - paper [m]"] + [_f(r["diff"]["rdp"], 2, True) for r in diffs]])
    se09 = next((r for r in t7 if r["environment"] == "SE09"), None)
    note = ""
    if se09 is not None:
        implied = paper_data.TABLE7["SE09"][0] * (1 - paper_data.TABLE7["SE09"][5] / 100.0)
        note = (f"The one clear outlier is SE09: ours {se09['ours']['rdp']:.2f} m against the printed "
                f"{se09['paper']['rdp']:.2f} m. The paper's own percentage column says 2.66 %, which is "
                f"{implied:.2f} m (115.53 x (1 - 0.0266)), not 112.64 m (that would be 2.50 %). Our length gives "
                f"{se09['ours']['rdp_percent']:.2f} %. So the printed 112.64 is most likely 112.46 with two digits "
                "swapped, and then RDP matches in every environment.")
    return "\n\n".join([
        "The paper does not state RDP's epsilon. A sweep over epsilon (below; mean and max of |ours - paper| "
        f"over the {len(envs)} environments) has a sharp minimum at **{s['epsilon']:g} m**, where the lengths "
        "agree with Table 7 to the centimetre, so that is the value used."
        + (" The two distance variants (infinite line as in the PyPI `rdp` package, or segment as in "
           "shapely/GEOS) give identical paths here, so only one is shown." if same else ""),
        _table(["variant", "epsilon [m]", "mean abs Δ [m]", "max abs Δ [m]",
                f"within {results['settings']['rdp_tolerance'] * 100:g} cm"], rows),
        per_env,
        note,
    ])


def _kns(results: dict) -> str:
    sweep = results["kns_sweep"]
    n = len(_t7(results))
    tol = sweep["tolerance"]
    head = ["rule", "threshold [deg]", "mean abs Δ [m]", "max abs Δ [m]", "mean Δ [m]", f"within {tol:g} m",
            "mean turns", "collision-free", "KNS < APF and RDP"]
    rows = []
    for reading in NAMED_RULES:
        for iv in sweep["readings"][reading]["intervals"]:
            rows.append([f"`{reading}`", _interval(iv["lo"], iv["hi"]), _f(iv["mean_abs_diff"]), _f(iv["max_abs_diff"]),
                         _f(iv["mean_diff"], 2, True), f"{iv['matches']} / {n}", _f(iv["mean_turns"], 1),
                         f"{iv['collision_free']} / {n}", f"{iv['shorter_than_apf_and_rdp']} / {n}"])
    named = _table(head, rows)
    rows = []
    for reading, best in sweep["best"].items():
        rows.append([f"`{reading}`", sweep["readings"][reading]["description"], _interval(best["lo"], best["hi"]),
                     _f(best["mean_abs_diff"]),
            _f(best["max_abs_diff"]), f"{best['matches']} / {n}", _f(best["mean_turns"], 1),
            f"{best['collision_free']} / {n}", f"{best['shorter_than_apf_and_rdp']} / {n}"])
    readings = _table(["reading", "meaning", "best threshold [deg]", "mean abs Δ [m]", "max abs Δ [m]",
                       f"within {tol:g} m", "mean turns", "collision-free", "KNS < APF and RDP"], rows,
                      align="lllrrrrrr")
    s = results["settings"]["kns"]
    best = sweep["best"][sweep["closest_named"]]
    per_env = _table(["env"] + list(best["lengths"]),
                     [["paper KNS [m]"] + [_f(paper_data.TABLE7[e][2]) for e in best["lengths"]],
                      [f"ours, `{s['rule']}` {s['threshold']:g} deg [m]"] + [_f(v) for v in best["lengths"].values()],
                      ["Δ [m]"] + [_f(v - paper_data.TABLE7[e][2], 2, True) for e, v in best["lengths"].items()]])
    t5_turns = paper_data.TABLE5["turns"][2]
    kd = [v - paper_data.TABLE7[e][2] for e, v in best["lengths"].items()]
    tx = sweep_at(sweep, "text", 60.0)  # keeps only the 90 deg corners
    it = sweep["best"]["pseudocode-iterated"]
    it_lo = sweep_at(sweep, "pseudocode-iterated", 44.5) or it
    lk = sweep["best"]["pseudocode-last-kept"]
    tl = sweep["best"]["text-last-kept"]
    return "\n\n".join([
        "The paper contradicts itself on the rule. Section 3.1 says a point whose angle is less than or equal "
        "to the threshold \"is eliminated\"; Pseudocode 2 appends the point when `Angle_i <= t`. It gives no "
        "threshold. The library offers both readings (`rule = \"text\"` / `\"pseudocode\"`), with the angle "
        "of eq. 10 (0 deg = straight on). The grid APF moves between the 8 neighbours of a 0.5 m grid, so its "
        "turning angles are exactly 0, 45, 90 or 135 deg and the paths change only where the threshold "
        "crosses one of those. (They evaluate to exactly those values, and a threshold equal to one counts as a "
        "tie, so threshold 45 keeps the 45 deg turns under `pseudocode`; threshold 0 behaves like 0.5 here.) Each row below is a run of thresholds giving identical paths, with lengths compared to "
        f"Table 7's KNS column over {n} environments. \"Turns\" is our turn count (Table 5 reports "
        f"{t5_turns:g} for KNS). \"Collision-free\" means analytically collision-free.",
        named,
        f"**No threshold reproduces the paper's KNS column under either rule.** The closest is "
        f"`{sweep['closest_named']}` with any threshold in {_best_interval(sweep, sweep['closest_named'])} deg. "
        "That keeps the straight runs and drops exactly the waypoints where the path turns, which cuts every "
        f"staircase corner by one cell. Its lengths differ from the paper's by {best['mean_diff']:+.2f} m on "
        f"average ({_f(min(kd), 2, True)} to {_f(max(kd), 2, True)} m). The report uses {s['threshold']:g} deg, "
        f"the library default, which lies inside that range. The `text` rule at {_interval(tx['lo'], tx['hi'])} deg "
        f"keeps only the 90 deg corners. That cuts far more than the paper did ({tx['mean_diff']:+.2f} m on "
        f"average), and the resulting paths are collision-free in only {tx['collision_free']} of {n}.",
        "Other plausible readings, explored only here (best threshold of each):",
        readings,
        f"On length, against {best['mean_abs_diff']:.2f} m for `{sweep['closest_named']}`: "
        f"`pseudocode-iterated` is {it['mean_abs_diff']:.2f} m off at its best ({_interval(it['lo'], it['hi'])} "
        f"deg; {it_lo['mean_abs_diff']:.2f} m at {_interval(it_lo['lo'], it_lo['hi'])} deg), and "
        f"`pseudocode-last-kept` {lk['mean_abs_diff']:.2f} m at {_interval(lk['lo'], lk['hi'])} deg, "
        "with paths that "
        f"collide in {n - lk['collision_free']} of {n}. Neither has more than "
        f"{max(b['matches'] for b in sweep['best'].values())} of {n} lengths within {tol:g} m. `text-last-kept` "
        f"is the only reading whose turn count ({tl['mean_turns']:.1f}) is near Table 5's {t5_turns:g}. It is "
        f"{tl['mean_abs_diff']:.2f} m off on length, and its paths collide in {n - tl['collision_free']} of {n}. "
        "The `*-interior` readings mirror the two rules (threshold t becomes 180 - t) and add nothing new. "
        "The paper's KNS implementation cannot be recovered from its text. All readings are shown so that "
        "a reader can try another one.",
        "Report's KNS per environment:",
        per_env,
    ])


def _table5(results: dict) -> str:
    t5 = results["table5"]
    rows = []
    for measure, e in t5["measures"].items():
        cells = [measure.replace("_", " ")] + [_f(e["paper"][m], 4) for m in paper_data.TABLE5_METHODS]
        cells += [_f(e["ours"][m], 4) for m in paper_data.TABLE5_METHODS]
        cells += ([_f(e["ours_centre"][m], 4) for m in paper_data.TABLE5_METHODS] if "ours_centre" in e
                  else ["", "", ""])
        rows.append(cells)
    main = _table(["measure (average)", "paper APF", "paper RDP", "paper KNS", "ours APF", "ours RDP", "ours KNS",
                   "ours APF (centre)", "ours RDP (centre)", "ours KNS (centre)"], rows)
    keys = [("turns", "turns"), ("collision_risk", "collision risk"), ("min_clearance", "min clearance [m]"),
            ("centre_min_clearance", "min clearance to centres [m]"), ("jerk", "jerk [m/s^3]"),
            ("curvature", "curvature [1/m]"), ("safety_score", "safety score"), ("waypoints", "waypoints"),
            ("mean_clearance", "mean clearance [m]"), ("centre_mean_clearance", "mean clearance to centres [m]")]
    allm = []
    for key, label in keys:
        src = next((e["ours"] for e in t5["measures"].values() if e["key"] == key), None)
        src = src or next((e["ours_centre"] for e in t5["measures"].values() if e.get("centre_key") == key), None)
        src = src or t5["extra"].get(key)
        allm.append([label] + [_f(src[m], 3) for m in METHODS])
    every = _table(["measure (average)"] + [_label(m) for m in METHODS], allm)
    m = t5["measures"]
    return "\n\n".join([
        f"Averages over the {t5['environments']} Table 7 environments. \"ours\" uses the FCL surface clearance "
        "(robot disc to obstacle disc). \"centre\" uses the distance from the path to the obstacle centres, "
        "which are the paper's point obstacles.",
        main,
        "All methods, same definitions:",
        every,
        "How to read the differences:",
        "\n".join([
            f"- **Turns**: our APF has {m['turns']['ours']['apf']:.1f} turns (paper {m['turns']['paper']['apf']:g}) "
            f"and our RDP {m['turns']['ours']['rdp']:.2f} (paper {m['turns']['paper']['rdp']:g}), on the same paths "
            "(the lengths match). Ours counts the waypoints that turn by more than 1 deg; the paper does not say "
            f"what it counts. Our KNS keeps the straight runs and has {m['turns']['ours']['kns']:.1f} turns against "
            f"the paper's {m['turns']['paper']['kns']:g}. That is a second sign that the paper's KNS is not "
            "Pseudocode 2 as printed (see the KNS section). The paper's text also says KNS \"recorded the lowest "
            "average number of turns\", but its own Table 5 gives RDP fewer (6.42 against 7.08).",
            f"- **Clearance**: the paper's {m['clearance']['paper']['apf']:g} m (APF) cannot be the surface clearance "
            f"of these paths (ours {m['clearance']['ours']['apf']:.2f} m). It is nearer the distance to the obstacle "
            f"centres (ours {m['clearance']['ours_centre']['apf']:.2f} m as a minimum along the path, "
            f"{t5['extra']['centre_mean_clearance']['apf']:.2f} m as an arc-length mean), but neither definition "
            f"gives {m['clearance']['paper']['apf']:g} m. The paper orders the methods "
            f"{_order(m['clearance']['paper'])}; ours (centre distance) orders them "
            f"{_order(m['clearance']['ours_centre'])}. Dropping waypoints can only bring a path closer to an "
            "obstacle it bends around, and RDP's long shortcuts come closest.",
            "- **Collision risk, safety score**: both are defined here from clearance (`docs/metrics.md`). The "
            "paper's safety score of 1.0000 for all three methods matches ours for both clearances, except "
            f"RDP's surface clearance: RDP paths come as close as "
            f"{results['claims']['obstacle_avoidance']['rdp']['min_clearance_analytic']:.2f} m, below the 0.5 m at "
            f"which the score reaches 1. The paper's risks are about 0.05. Ours are "
            f"{min(m['collision_risk']['ours'][k] for k in paper_data.TABLE5_METHODS):.2f}-"
            f"{max(m['collision_risk']['ours'][k] for k in paper_data.TABLE5_METHODS):.2f} (surface) and about 0 "
            "(centre). The scales differ, so only the ordering can be compared.",
            "- **Jerk, curvature**: ours are computed from the waypoints of each path at 1 m/s (discrete Menger "
            "curvature, finite-difference jerk). A path with few waypoints (RDP) and one with many (APF) are "
            "therefore not on the same footing. Neither are ours and the paper's, whose formulas are unknown. "
            "Only orders of magnitude compare.",
        ]),
    ])


def _order(values: dict) -> str:
    ms = sorted(paper_data.TABLE5_METHODS, key=lambda k: -values[k])
    return " > ".join(_label(k) for k in ms)


def _claims(results: dict) -> str:
    c1 = results["claims"]["kns_shorter"]
    rows = [[e, _f(v["kns_lt_apf"]), _f(v["kns_lt_rdp"]), _f(v["kns_minus_rdp"], 2, True),
             "**yes**" if v["holds"] else "**no**"] for e, v in c1["environments"].items()]
    per_env = _table(["env", "KNS < APF", "KNS < RDP", "KNS - RDP [m]", "claim holds"], rows)
    rows = [[f"`{reading}`", f"{a['max_holds_in']} / {c1['of']}", _spans(a["holds_everywhere_for"]),
             "—" if a["collision_free_there"] is None else f"{a['collision_free_there']} / {c1['of']}"]
            for reading, a in c1["across_sweep"].items()]
    sweep = _table(["reading", "best: holds in", "thresholds [deg] where it holds in every environment",
                    "there, collision-free in at most"], rows, align="lrlr")
    av = results["claims"]["obstacle_avoidance"]
    n = c1["of"]
    rows = [[_label(m), f"{v['collision_free_fcl']} / {n}" if m != "shortest" else "—",
             f"{v['collision_free_analytic']} / {n}", _f(v["min_clearance_fcl"], 4),
             _f(v["min_clearance_analytic"], 4)] for m, v in av.items()]
    avoid = _table(["method", "collision-free (exact motion check)", "collision-free (analytic)",
                    "smallest min clearance, exact [m]", "smallest min clearance, analytic [m]"], rows)
    envs = list(av["kns"]["environments"])
    per = _table(["env"] + envs, [[f"{_label(m)} min clearance [m]"] + [
        _f(av[m]["environments"][e]["min_clearance_analytic"], 3) for e in envs]
        for m in ("apf", "rdp", "kns", "kns-safe")])
    return "\n\n".join([
        "### \"KNS is shorter than APF and RDP in every environment\"",
        f"The paper's own Table 7 satisfies it in {c1['paper_holds_in']} of {len(paper_data.TABLE7)}. "
        "With our paths (RDP at epsilon "
        f"1 m, the report's KNS):",
        per_env,
        "Across the KNS sweep (RDP fixed at epsilon 1 m), per reading: the most environments in which the claim "
        "holds at any threshold, and the thresholds at which it holds in all of them:",
        sweep,
        "### \"KNS retains obstacle avoidance\"",
        "For every path: is it collision-free? This is checked with the exact motion check (the robot's disc "
        "swept along every segment, the check OMPL's planners and simplifier use here; see docs/metrics.md) and "
        "analytically (every 1 cm, exact to 1e-5 m). And what is its "
        f"smallest clearance? \"Smallest\" below is over the {n} environments. The shortest path touches the "
        "grown obstacles by construction; its arcs are drawn as chords, which cut 0.2 mm deep.",
        avoid,
        per,
        f"Plain KNS never looks at the obstacles, so nothing guarantees that its shortcuts are free. On these "
        f"paths they are, in {av['kns']['collision_free_analytic']} of {n}. The report's KNS keeps every "
        "waypoint on a straight run and drops only turning ones, so its shortcuts stay close to the APF path: "
        f"its smallest clearance is {av['kns']['min_clearance_analytic']:.2f} m, the APF's "
        f"{av['apf']['min_clearance_analytic']:.2f} m. Readings "
        "that drop more do collide (see the \"collision-free\" columns of the KNS sweep). `kns-safe` checks "
        "every shortcut it makes, so a collision-free input gives a collision-free output by construction. "
        + _ompl_avoidance_sentence(av, n),
    ])


def _ompl_avoidance_sentence(av: dict, n: int) -> str:
    """What the OMPL shortcutters' paths do near the obstacles, from the exact check."""
    least = min(av[k]["min_clearance_fcl"] for k in OMPL_METHODS)
    colliding = [f"{n - av[k]['collision_free_fcl']} of {n} ({_label(k)})" for k in OMPL_METHODS
                 if av[k]["collision_free_fcl"] < n]
    if not colliding:
        return ("OMPL's shortcutters ask the same exact motion check, so their paths stay collision-free too, "
                f"although they are pulled tight against the obstacles: smallest clearance {least * 1000:.1f} mm.")
    return (f"OMPL's shortcutters ask the same motion check, yet {', '.join(colliding)} collide, by up to "
            f"{-least * 1000:.1f} mm.")


def _limit(results: dict, validation: dict | None) -> str:
    t7 = _t7(results)
    rows = []
    for r in results["table7"]:
        rows.append([r["environment"], r["world"], _f(r["shortest"], 4)])
    lengths = _table(["env", "world", "shortest collision-free length [m]"], rows, align="llr")
    parts = [
        "The exact shortest collision-free path of the robot centre is made of segments tangent to the grown "
        "discs (radius 1.0 + 0.5 m) and arcs along them. `kns_ompl.shortest_path` finds it exactly (tangent "
        "visibility graph + Dijkstra). The scenario bounds, 15 m around everything, never bind: the lengths are "
        "the same without them.",
        lengths,
    ]
    if validation:
        v = validation
        rows = [[e, _f(x["exact"], 4), _f(x["planner"], 4), _pct(x["gap"], 3, True), x["status"]]
                for e, x in v["planner"].items()]
        parts += [f"**Validation against OMPL**: `{v['planner_name']}`, {v['time_limit']:g} s per world, "
                  f"seed {v['seed']}, same FCL world and path-length objective. An asymptotically optimal "
                  "planner can only approach the exact length from above:",
                  _table(["env", "exact [m]", f"{v['planner_name']} [m]", "gap [%]", "status"], rows, align="lrrrl"),
                  f"Gap range {_pct(v['planner_min_gap'], 3, True)} to {_pct(v['planner_max_gap'], 3, True)} %; "
                  f"never shorter than the exact length: {_f(v['planner_never_shorter'])}."]
        if v.get("grid"):
            g = v["grid"]
            rows = [[f"{c['cell']:g}", _f(c["length"], 4), _pct(c["bias"], 2, True), _f(c["seconds"], 1)]
                    for c in g["cells"]]
            parts += [f"**Brute-force check** on {g['environment']}: Dijkstra on a 16-connected grid of the "
                      f"free space, which is expected 0 to +2.7 % above the exact {g['exact']:.4f} m because "
                      "the grid has only 16 directions:",
                      _table(["cell [m]", "grid length [m]", "vs exact [%]", "time [s]"], rows),
                      f"Within the expected range: {_f(g['within_expected'])}. The bias comes from the grid's 16 "
                      "directions, not from its resolution, so a finer cell does not remove it."]
    else:
        parts.append("The validation (a long OMPL BIT* run per world and a brute-force grid) was not part of "
                     "this run; `kns-ompl reproduce --validate` adds it.")
    gaps = {m: [r["gaps"][m] for r in t7] for m in METHODS}
    parts.append(_table(["method", "mean gap [%]", "min [%]", "max [%]"],
                        [[_label(m), _pct(np.mean(g)), _pct(np.min(g)), _pct(np.max(g))] for m, g in gaps.items()]))
    return "\n\n".join(parts)


def _tradeoff(results: dict) -> str:
    t7 = _t7(results)
    av = results["claims"]["obstacle_avoidance"]
    mean_gap = lambda m: float(np.mean([r["gaps"][m] for r in t7]))  # noqa: E731
    share = lambda m: 1.0 - mean_gap(m) / mean_gap("apf")  # noqa: E731
    apf_g = [r["gaps"]["apf"] for r in t7]
    apf_c = [av["apf"]["environments"][r["environment"]]["min_clearance_analytic"] for r in t7]
    rows = []
    for m in METHODS:
        gap = np.mean([r["gaps"][m] for r in t7])
        clr = np.mean([av[m]["environments"][r["environment"]]["min_clearance_analytic"] for r in t7])
        rows.append([_label(m), _pct(gap), _f(clr, 3)])
    return "\n\n".join([
        "![trade-off](tradeoff.png)",
        _table(["method", "mean optimality gap [%]", "mean min clearance [m]"], rows),
        "The paper notes that more clearance costs length; the figure shows how much. The APF's repulsion "
        f"keeps it {min(apf_c):.2f}-{max(apf_c):.2f} m from the obstacles, which costs {_pct(min(apf_g))}-"
        f"{_pct(max(apf_g))} % over the shortest path. Waypoint reduction recovers only part of that: "
        f"{_pct(share('rdp'), 0)} % of the APF's excess length for RDP, {_pct(share('kns'), 0)} % for KNS and "
        f"{_pct(share('kns-safe'), 0)} % for KNS-safe, which repeats its passes and checks every shortcut. "
        "All three can only drop waypoints of the APF path, so the path stays in the corridor the repulsion "
        "carved, away from the tangent lines a shortest path follows. The OMPL shortcutters come within a "
        f"few per cent ({_pct(mean_gap('ompl-rope'))}-{_pct(mean_gap('ompl-reduce'))} % on average) "
        "by pulling the path "
        "tight against the obstacles, leaving little or no clearance. A method that wants both would have to "
        "shortcut against obstacles grown by the wanted clearance (for example OMPL's simplifier on an "
        "inflated world, or `kns-safe` with a `margin`). Dropping waypoints by angle alone cannot trade one "
        "for the other.",
    ])


def _differences(results: dict) -> str:
    kd = _diffs(results, "kns")
    c1 = results["claims"]["kns_shorter"]
    return "\n".join([
        "- **APF**: none beyond rounding (the paper prints centimetres).",
        "- **RDP**: rounding, plus SE09, where the paper's own percentage points to a typo (see the RDP "
        "section).",
        "- **KNS**: the paper's implementation is unknown. Its rule is stated two contradictory ways, and no "
        "threshold is given. No reading we tried gives its column (see the KNS section). The report's KNS is "
        f"the closer of the two documented rules, and it is {min(kd):.2f}-{max(kd):.2f} m longer than the "
        "paper's.",
        "- **Table 7's own arithmetic**: "
        + "; ".join(f"{e} {col.replace('_', ' ')}: {why}"
                    for (e, col), why in paper_data.TABLE7_INCONSISTENCIES.items())
        + ". The other percentages agree with the lengths to about 0.02 points (the paper appears to have "
        "computed them from unrounded lengths, or to have truncated them).",
        "- **SE04**: Table 6's world is not the one Table 7 was run on (see the SE04 section).",
        "- **Table 5**: the paper defines none of the measures. Ours are documented standard definitions, so "
        "only orderings and orders of magnitude are comparable (see the Table 5 section). The turn counts "
        "and clearances are a further sign that the paper's KNS paths differ from ours.",
        f"- **Claims**: with our KNS, \"shorter than APF and RDP\" fails in {c1['of'] - c1['holds_in']} of "
        f"{c1['of']} environments. Obstacle avoidance holds on these paths, but the algorithm does not "
        "guarantee it.",
    ])


def _figures(files: list) -> str:
    names = [Path(f).name for f in files]
    fig6 = [n for n in names if n.startswith("fig6_") and n != "fig6_overview.png"]
    parts = []
    if "fig6_overview.png" in names:
        parts.append("![Figure 6 analogue](fig6_overview.png)")
    parts.append("Per environment (Figure 6 (a-l) analogues): " + ", ".join(f"[{n[5:-4]}]({n})" for n in fig6) + ".")
    if "fig7.png" in names:
        parts.append("Figures 7-9 analogues: the paper's Table 5 averages (hatched) beside ours (blue: surface "
                     "clearance from FCL where clearance enters; orange: from the distance to the obstacle centres).")
    for stem in ("fig7", "fig8", "fig9"):
        if f"{stem}.png" in names:
            parts.append(f"![{stem}]({stem}.png)")
    return "\n\n".join(parts)


def render_report(results: dict, validation: dict | None = None, info: dict | None = None,
                  files: list | None = None) -> str:
    """The markdown report for ``results`` (and the optional ``validation`` and run ``info``)."""
    info = info or {}
    took = f"{info.get('seconds', float('nan')):.0f} s"
    if validation and "seconds" in validation:
        took += f", {validation['seconds']:.0f} s of them for the validation"
    run_line = (f"Generated by `kns-ompl reproduce{' --validate' if validation else ''}` in {took} "
                f"(kns-ompl {info.get('version', '?')}, OMPL "
                f"{info.get('ompl', '?')}, Python {info.get('python', '?')}, {info.get('cpus', '?')} CPUs). "
                "Every number below is also in [`results.json`](results.json).")
    sections = [
        ("Reproduction of the KNS paper: Tables 5 and 7, Figures 6-9, and the shortest path", run_line),
        ("Summary", _summary(results, validation)),
        ("Setup", _setup(results, info)),
        ("Table 7 analogue: path lengths", _table7(results)),
        ("The SE04 discrepancy", _se04(results)),
        ("RDP: the value of epsilon", _rdp(results)),
        ("KNS: the rule and the threshold", _kns(results)),
        ("Table 5 analogue: average path measures", _table5(results)),
        ("The paper's claims, checked", _claims(results)),
        ("The limit: shortest collision-free paths and optimality gaps", _limit(results, validation)),
        ("Clearance against length", _tradeoff(results)),
        ("Every difference from the paper, explained", _differences(results)),
        ("Figures", _figures(files or [])),
    ]
    out = [f"# {sections[0][0]}\n\n{sections[0][1]}"]
    out += [f"## {title}\n\n{body}" for title, body in sections[1:]]
    return "\n\n".join(out).rstrip() + "\n"


# --------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------


def write_text_atomic(path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp{os.getpid()}")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out)
    return out


def write_outputs(out_dir, results: dict, validation: dict | None = None, info: dict | None = None,
                  files: list | None = None) -> tuple[Path, Path]:
    """Write the report and ``results.json`` (atomically) into ``out_dir``; returns both paths."""
    out = Path(out_dir)
    record = {"info": info or {}, "paper": {"source": paper_data.SOURCE, "table5": paper_data.TABLE5,
                                            "table7": paper_data.TABLE7, "table7_columns": paper_data.TABLE7_COLUMNS},
              **results, "validation": validation, "files": [Path(f).name for f in files or []]}
    text = json.dumps(jsonable(record), indent=1, allow_nan=False, sort_keys=False)
    results_file = write_text_atomic(out / RESULTS_NAME, text + "\n")
    report_file = write_text_atomic(out / REPORT_NAME, render_report(results, validation, info, files))
    return report_file, results_file

"""The numbers the reproduction compares against: the KNS paper's Tables 5 and 7, in one place.

Copied from the paper's text ("Artificial potential field path length
reduction using Kenneth-Nnanna-Saleh algorithm"), unchanged, typos included;
the known inconsistencies are listed in :data:`TABLE7_INCONSISTENCIES` and
explained in the report.
"""

from __future__ import annotations

__all__ = [
    "SOURCE", "ENVIRONMENTS", "TABLE7", "TABLE7_COLUMNS", "TABLE7_WORLD", "TABLE5", "TABLE5_METHODS",
    "TABLE7_INCONSISTENCIES", "table7_world",
]

SOURCE = ("Kenneth-Nnanna-Saleh paper, 'Artificial potential field path length reduction using "
          "Kenneth-Nnanna-Saleh algorithm', Tables 5 and 7")

#: The twelve simulation environments of Table 6, in table order.
ENVIRONMENTS = tuple(f"SE{i:02d}" for i in range(1, 13))

#: Table 7 columns, in order: lengths [m], reductions [m], reductions [%] relative to APF.
TABLE7_COLUMNS = ("apf", "rdp", "kns", "rdp_reduction", "kns_reduction", "rdp_percent", "kns_percent")

#: Table 7: path lengths [m] of APF, RDP and KNS; (APF - RDP), (APF - KNS) [m]; the same in % of APF.
#: (The paper heads the reduction columns "RDP - APF" but prints positive reductions.)
TABLE7 = {
    "SE01": (40.82, 39.94, 38.72, 0.88, 2.10, 2.16, 5.14),
    "SE02": (39.99, 39.32, 38.75, 0.67, 1.24, 1.67, 3.10),
    "SE03": (38.70, 36.78, 35.88, 1.92, 2.82, 4.96, 7.28),
    "SE04": (37.46, 37.04, 36.38, 0.42, 1.08, 1.12, 2.88),
    "SE05": (40.70, 38.08, 37.14, 2.62, 3.56, 6.43, 8.74),
    "SE06": (39.58, 38.64, 37.51, 0.94, 2.07, 2.37, 5.22),
    "SE07": (61.72, 58.90, 57.19, 2.82, 4.53, 4.56, 7.33),
    "SE08": (55.31, 53.78, 51.87, 1.53, 3.44, 2.75, 6.21),
    "SE09": (115.53, 112.64, 110.29, 2.89, 5.24, 2.66, 4.54),
    "SE10": (112.51, 110.60, 109.73, 1.91, 2.78, 1.70, 2.47),
    "SE11": (92.57, 87.90, 84.90, 4.67, 7.67, 5.04, 8.28),
    "SE12": (87.18, 83.50, 81.94, 3.68, 5.34, 4.23, 6.01),
}

#: The built-in scenario each Table 7 row was computed on, where it differs from the row's name:
#: Table 7's SE04 was run without Table 6's last SE04 obstacle (27, 25) (see scenarios/README.md).
TABLE7_WORLD = {"SE04": "SE04-table7"}

#: Table 5 methods, in column order.
TABLE5_METHODS = ("apf", "rdp", "kns")

#: Table 5: averages over the twelve environments, (APF, RDP, KNS). The paper defines none of these
#: measures by a formula; see docs/metrics.md for the definitions used here.
TABLE5 = {
    "turns": (26.9167, 6.4167, 7.0833),
    "collision_risk": (0.0581, 0.0505, 0.0525),
    "clearance": (3.3718, 3.2905, 3.4574),
    "jerk": (0.0614, 2.4638, 0.5116),
    "curvature": (0.2279, 0.0844, 0.3037),
    "safety_score": (1.0000, 1.0000, 1.0000),
}

#: Entries of Table 7 that do not follow from the table's own lengths (checked by the tests).
TABLE7_INCONSISTENCIES = {
    ("SE12", "kns_reduction"): "87.18 - 81.94 = 5.24, printed 5.34 (the % column, 6.01, uses 5.24)",
    ("SE09", "rdp_percent"): "2.89 / 115.53 = 2.50 %, printed 2.66 % (= 3.07 / 115.53, i.e. an RDP length "
                             "of 112.46 m: the printed 112.64 looks like transposed digits)",
}


def table7_world(environment: str) -> str:
    """Built-in scenario name behind Table 7's row ``environment`` (``"SE04"`` -> ``"SE04-table7"``)."""
    return TABLE7_WORLD.get(environment, environment)

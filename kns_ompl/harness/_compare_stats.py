"""The statistics of ``kns-ompl compare``: pure functions on arrays (``docs/metrics.md``, Comparing post-processors).

Paired values with invalid outputs as losses, the median, a percentile
bootstrap interval with a fixed seed, the Wilcoxon signed-rank test
(``scipy.stats.wilcoxon``, scipy's defaults), the two-sided sign test and
Holm's correction; :func:`paired_record` and :func:`pooled_record` put them
together for one pair of post-processors.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["BOOTSTRAP_SEED", "BOOTSTRAP_RESAMPLES", "CONFIDENCE", "median", "bootstrap_median_ci", "wilcoxon_p",
           "sign_test_p", "holm", "paired_values", "paired_records", "paired_record", "pooled_record"]

#: Seed of the bootstrap resamples; every interval uses a new generator with this seed [-].
BOOTSTRAP_SEED = 20250125
#: Bootstrap resamples per interval [-].
BOOTSTRAP_RESAMPLES = 2000
#: Coverage of the percentile intervals [-].
CONFIDENCE = 0.95



# -- statistics: pure functions on arrays ------------------------------------------------------------
def median(values, axis: int = -1):
    """Median along ``axis``; infinite values allowed, and the middle pair ``(-inf, +inf)`` gives 0.

    Parameters
    ----------
    values : (..., n) array_like
        ``n >= 1``.

    Returns
    -------
    float or ndarray
        ``np.median`` (the mean of the two middle values for even ``n``), except
        that its NaN from ``-inf + inf`` is replaced by 0.
    """
    with np.errstate(invalid="ignore"):
        out = np.median(np.asarray(values, dtype=float), axis=axis)
    return np.where(np.isnan(out), 0.0, out) if np.ndim(out) else (0.0 if math.isnan(out) else float(out))


def _resample_index(n: int, resamples: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, n, size=(resamples, n))


def _bootstrap_rows(values: np.ndarray, resamples: int, seed: int, confidence: float) -> np.ndarray:
    """:func:`bootstrap_median_ci` of every row of ``values`` (m, n), n >= 1: (m, 2) ``[low, high]``.

    Every row uses the same resample indices (a new generator with ``seed``), so a row's
    interval is the one :func:`bootstrap_median_ci` gives for it alone.
    """
    medians = median(values[:, _resample_index(values.shape[1], resamples, seed)], axis=-1)
    alpha = (1.0 - confidence) / 2.0
    return np.quantile(medians, [alpha, 1.0 - alpha], axis=1, method="inverted_cdf").T


def bootstrap_median_ci(values, resamples: int = BOOTSTRAP_RESAMPLES, seed: int = BOOTSTRAP_SEED,
                        confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Percentile bootstrap interval of the median of ``values``.

    ``idx = np.random.default_rng(seed).integers(0, n, size=(resamples, n))``; the
    medians (:func:`median`) of ``values[idx]`` row by row; the interval is their
    ``(1 - confidence) / 2`` and ``(1 + confidence) / 2`` quantiles with numpy's
    ``inverted_cdf`` method (order statistics, so infinite medians stay exact).

    Parameters
    ----------
    values : (n,) array_like
        May hold infinities; ``n = 0`` gives ``(nan, nan)``.

    Returns
    -------
    (float, float)
        ``(low, high)``.
    """
    v = np.asarray(values, dtype=float).reshape(1, -1)
    if v.size == 0:
        return math.nan, math.nan
    low, high = _bootstrap_rows(v, resamples, seed, confidence)[0]
    return float(low), float(high)


def _wilcoxon_rows(d: np.ndarray) -> np.ndarray:
    """:func:`wilcoxon_p` of every row of ``d`` (m, n), with one scipy call per kind of row.

    scipy's ``method="auto"`` picks the exact distribution, a permutation test or the normal
    approximation from the whole array it is given (zeros, ties, sample size). Rows are batched
    by everything that choice depends on (zeros, ties among the non-zero magnitudes, the number
    of non-zero differences), so every p-value is the one ``scipy.stats.wilcoxon(row)`` gives.
    """
    from scipy import stats

    out = np.ones(d.shape[0])
    nonzero = np.sum(d != 0, axis=1)
    zeros = np.any(d == 0, axis=1)
    magnitudes = np.sort(np.where(d == 0, np.nan, np.abs(d)), axis=1)  # NaN (the zeros) sort last
    ties = np.any(magnitudes[:, 1:] == magnitudes[:, :-1], axis=1)
    kinds = np.stack([nonzero, zeros, ties], axis=1)
    for kind in np.unique(kinds[nonzero > 0], axis=0):
        rows = np.all(kinds == kind, axis=1)
        out[rows] = stats.wilcoxon(d[rows], axis=1).pvalue
    return out


def wilcoxon_p(differences) -> float:
    """Two-sided Wilcoxon signed-rank p of paired differences: ``scipy.stats.wilcoxon(d).pvalue``.

    scipy's defaults (``zero_method="wilcox"``: zero differences dropped; ``method="auto"``).
    Infinite differences rank above every finite one. Without a non-zero difference the
    p-value is 1 (no evidence either way) and scipy is not called.
    """
    d = np.asarray(differences, dtype=float).reshape(1, -1)
    return float(_wilcoxon_rows(d)[0]) if d.size else 1.0


def sign_test_p(wins: int, losses: int) -> float:
    """Two-sided sign test: ``scipy.stats.binomtest(wins, wins + losses, 0.5).pvalue``; 1 without either."""
    if wins + losses == 0:
        return 1.0
    from scipy import stats

    return float(stats.binomtest(int(wins), int(wins + losses), 0.5).pvalue)


def holm(p_values) -> np.ndarray:
    """Holm's step-down adjusted p-values.

    With ``p_(1) <= ... <= p_(m)`` sorted, ``p_holm_(i) = max_{j <= i} min(1, (m - j + 1) p_(j))``;
    returned in the input's order (ties keep their input order).
    """
    p = np.asarray(p_values, dtype=float)
    m = p.size
    if m == 0:
        return p
    order = np.argsort(p, kind="stable")
    adjusted = np.minimum(1.0, np.maximum.accumulate((m - np.arange(m)) * p[order]))
    out = np.empty(m)
    out[order] = adjusted
    return out


def paired_values(x, valid, better: str, kind: str = "value") -> np.ndarray:
    """One output's values as compared: the worst possible value where the output is invalid.

    Parameters
    ----------
    x : (n,) array_like
        The metric per run (NaN: not recorded).
    valid : (n,) array_like of bool
        The output is valid (False also for a post-processor that raised).
    better : {"lower", "higher"}
    kind : {"value", "validity"}
        ``"validity"``: ``x`` is the 0/1 validity itself and is returned as it is.

    Returns
    -------
    (n,) ndarray
        ``x`` where valid; ``+inf`` (``better="lower"``) or ``-inf`` where invalid.
    """
    x = np.asarray(x, dtype=float)
    if kind == "validity":
        return x
    worst = math.inf if better == "lower" else -math.inf
    return np.where(np.asarray(valid, dtype=bool), x, worst)


_EMPTY = dict.fromkeys(("median_difference", "ci_low", "ci_high", "median_ratio", "ratio_ci_low", "ratio_ci_high",
                        "p_value"))


def paired_records(pairs: list, better: str, ratio: bool) -> list[dict]:
    """:func:`paired_record` of every ``(post_values, base_values)`` in ``pairs``, computed in batches."""
    sign = 1.0 if better == "lower" else -1.0
    out, diffs, ratios = [], [], []
    for post_values, base_values in pairs:
        a = np.asarray(post_values, dtype=float)
        b = np.asarray(base_values, dtype=float)
        keep = ~(np.isnan(a) | np.isnan(b))
        a, b = a[keep], b[keep]
        with np.errstate(invalid="ignore", divide="ignore"):
            d = np.where(a == b, 0.0, a - b)
            r = np.where(a == b, 1.0, a / b)
        diffs.append(d)
        ratios.append(np.where(np.isnan(r), 1.0, r))
        out.append({"n": int(d.size), "wins": int(np.sum(sign * d < 0)), "ties": int(np.sum(d == 0)),
                    "losses": int(np.sum(sign * d > 0))} | _EMPTY)
    for n in sorted({d.size for d in diffs} - {0}):
        rows = [i for i, d in enumerate(diffs) if d.size == n]
        d = np.stack([diffs[i] for i in rows])
        ci = _bootstrap_rows(d, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, CONFIDENCE)
        mid = median(d, axis=1)
        p = _wilcoxon_rows(d)
        if ratio:
            r = np.stack([ratios[i] for i in rows])
            rci = _bootstrap_rows(r, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, CONFIDENCE)
            rmid = median(r, axis=1)
        for k, i in enumerate(rows):
            out[i] |= {"median_difference": float(mid[k]), "ci_low": float(ci[k, 0]), "ci_high": float(ci[k, 1]),
                       "p_value": float(p[k])}
            if ratio:
                out[i] |= {"median_ratio": float(rmid[k]), "ratio_ci_low": float(rci[k, 0]),
                           "ratio_ci_high": float(rci[k, 1])}
    return out


def paired_record(post_values, base_values, better: str, ratio: bool) -> dict:
    """Statistics of one pair on one metric, from the compared values (:func:`paired_values`).

    Runs where either value is NaN (a valid output without this measure) are left out.

    Returns
    -------
    dict
        ``n``; ``wins``, ``ties``, ``losses`` of the post-processor (``d < 0``, ``= 0``,
        ``> 0`` for a lower-is-better metric); ``median_difference`` of
        ``d = post - base`` (``inf - inf`` and ``-inf + inf`` count as 0) with ``ci_low``,
        ``ci_high`` (:func:`bootstrap_median_ci`); ``median_ratio`` of ``post / base`` (NaN
        from ``0/0`` or ``inf/inf`` counts as 1) with ``ratio_ci_low``, ``ratio_ci_high``
        (None unless ``ratio``); ``p_value`` (:func:`wilcoxon_p`). None values without a run.
    """
    return paired_records([(post_values, base_values)], better, ratio)[0]


def pooled_record(medians, ratios, better: str) -> dict:
    """Pooled statistics of one pair on one metric over experiments.

    Parameters
    ----------
    medians : (E,) array_like
        Per-experiment ``median_difference`` (may be infinite).
    ratios : (E,) array_like or None
        Per-experiment ``median_ratio``; None for a metric without ratios.

    Returns
    -------
    dict
        ``experiments``; ``wins``, ``ties``, ``losses`` counted over experiments (the sign
        of each median); ``median_difference`` (:func:`median` of the medians) with
        ``ci_low``, ``ci_high`` (bootstrap over experiments); ``median_ratio`` likewise;
        ``p_value`` of the sign test (:func:`sign_test_p`).
    """
    m = np.asarray(medians, dtype=float)
    sign = 1.0 if better == "lower" else -1.0
    wins, losses = int(np.sum(sign * m < 0)), int(np.sum(sign * m > 0))
    out = {"experiments": int(m.size), "wins": wins, "ties": int(np.sum(m == 0)), "losses": losses}
    if m.size == 0:
        return out | dict.fromkeys(("median_difference", "ci_low", "ci_high", "median_ratio", "ratio_ci_low",
                                    "ratio_ci_high"), None) | {"p_value": None}
    low, high = bootstrap_median_ci(m)
    out |= {"median_difference": median(m), "ci_low": low, "ci_high": high}
    if ratios is not None and len(ratios):
        r = np.asarray(ratios, dtype=float)
        low, high = bootstrap_median_ci(r)
        out |= {"median_ratio": median(r), "ratio_ci_low": low, "ratio_ci_high": high}
    else:
        out |= {"median_ratio": None, "ratio_ci_low": None, "ratio_ci_high": None}
    out["p_value"] = sign_test_p(wins, losses)
    return out


# -- reading a database ------------------------------------------------------------------------------


def fmt_number(value, digits: int = 3) -> str:
    """``value`` to ``digits`` significant digits for tables; ``-`` for None, ``inf``/``-inf`` for infinities."""
    if value is None:
        return "-"
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:.{digits}g}"

"""Result tables: per-task rows of methods with bootstrap confidence intervals, as Markdown."""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np


def bootstrap_ci(values: Sequence[float], confidence: float = 0.95, n_resamples: int = 10_000,
                 seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean (``scipy.stats.bootstrap``); a constant sample
    gives its value twice."""
    from scipy.stats import bootstrap

    x = np.asarray(values, np.float64)
    if x.size == 0:
        raise ValueError("bootstrap_ci: no values")
    if np.all(x == x[0]):
        return float(x[0]), float(x[0])
    res = bootstrap((x,), np.mean, confidence_level=confidence, n_resamples=n_resamples, method="percentile",
                    random_state=np.random.default_rng(seed))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def cell(result: Mapping[str, Any]) -> str:
    """``"85% [70, 95] / +0.71"``: success with its 95% interval, then the mean normalized performance."""
    rows = result["per_seed"]
    success = [float(r["is_success"]) for r in rows]
    lo, hi = bootstrap_ci(success)
    return (f"{100 * np.mean(success):.0f}% [{100 * lo:.0f}, {100 * hi:.0f}] / "
            f"{np.mean([r['normalized_performance'] for r in rows]):+.2f}")


def markdown_table(results: Mapping[tuple[str, str], Mapping[str, Any]], tasks: Sequence[str],
                   methods: Sequence[str], labels: Mapping[str, str] | None = None) -> str:
    """Methods as rows, tasks as columns; a missing (task, method) shows ``n/a``."""
    labels = labels or {}
    lines = ["| method | " + " | ".join(tasks) + " |", "|---|" + "---|" * len(tasks)]
    for m in methods:
        cells = [cell(results[(t, m)]) if (t, m) in results else "n/a" for t in tasks]
        lines.append(f"| {labels.get(m, m)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)

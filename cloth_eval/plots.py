"""PNG plots of results: RL learning curves from the runs' ``eval.csv``, episode strips."""

from __future__ import annotations

import csv
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np


def read_curve(run: str | os.PathLike) -> dict[str, list[float]]:
    """``eval.csv`` of a run folder as columns of floats."""
    with open(Path(run) / "eval.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {k: [float(r[k]) for r in rows] for k in (rows[0] if rows else {})}


CURVE_METRICS = {"mean_normalized_performance": "validation normalized perf.",
                 "success_rate": "validation success rate"}
"""The columns of ``eval.csv`` that :func:`learning_curves` can draw, with their axis labels."""


def learning_curves(root: str | os.PathLike, tasks: Sequence[str], algos: Sequence[str], out: str | os.PathLike,
                    seed: int = 0, levels: Mapping[str, Mapping[str, float | Mapping[str, float]]] | None = None,
                    metrics: Sequence[str] = ("mean_normalized_performance", "success_rate")) -> Path:
    """One panel per task and metric (a block of rows per metric): the validation metric (over the
    evaluation seeds) against env steps for each algorithm's run ``<root>/<algo>/<task>/seed<seed>``;
    ``levels``: ``{task: {label: {metric: value}}}`` (a bare number: the normalized performance), each
    drawn in its task's panels as a dashed horizontal line with that label."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    unknown = [m for m in metrics if m not in CURVE_METRICS]
    if unknown or not metrics:
        raise ValueError(f"metrics must be some of {sorted(CURVE_METRICS)}, got {list(metrics)}")
    cols = min(3, len(tasks))
    block = (len(tasks) + cols - 1) // cols
    fig, axes = plt.subplots(block * len(metrics), cols, figsize=(4.2 * cols, 3.2 * block * len(metrics)),
                             squeeze=False)
    curves = {}
    for algo in algos:
        for task in tasks:
            run = Path(root) / algo / task / f"seed{seed}"
            if (run / "eval.csv").is_file():
                curves[algo, task] = read_curve(run)
    for m, metric in enumerate(metrics):
        panels = axes[m * block:(m + 1) * block].flat
        for ax, task in zip(panels, tasks):
            for algo in algos:
                c = curves.get((algo, task))
                if c and metric in c:  # a curve without the column is left out of its panel
                    ax.plot(c["timesteps"], c[metric], marker="o", ms=3, label=algo.upper())
            for k, (label, value) in enumerate(sorted((levels or {}).get(task, {}).items())):
                value = value.get(metric) if isinstance(value, Mapping) else \
                    (value if metric == "mean_normalized_performance" else None)
                if value is not None:
                    ax.axhline(value, color=f"C{len(algos) + k}", ls="--", lw=1.2, label=label)
            ax.set_title(task, fontsize=10)
            ax.set_xlabel("env steps")
            ax.grid(alpha=0.3)
            if metric == "success_rate":
                ax.set_ylim(-0.05, 1.05)
            else:
                ax.axhline(0.0, color="k", lw=0.6)
        for ax in axes[m * block:(m + 1) * block, 0]:
            ax.set_ylabel(CURVE_METRICS[metric])
        for ax in list(axes[m * block:(m + 1) * block].flat)[len(tasks):]:
            ax.axis("off")
    for ax in axes.flat:
        ax.xaxis.set_major_locator(MaxNLocator(4))
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.tight_layout()
    if handles:
        fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=min(len(labels), 2 * cols))
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return out


def _frame_image(frame: Any) -> np.ndarray:
    if not isinstance(frame, dict):
        return frame
    if "image" in frame:
        return frame["image"]
    views = [k for k in frame if k.endswith("/image")]
    if not views:
        raise ValueError(f"episode_strip: a dict observation needs an 'image' or '<camera>/image' entry, got "
                         f"{sorted(frame)}")
    return frame[views[0]]


def episode_strip(goals: Sequence[np.ndarray], frames: Sequence[Any], n: int = 8) -> np.ndarray:
    """The goal images, a black bar, then ``n`` evenly spaced frames of an episode, side by side
    with white gaps (frames may be dict observations: their ``"image"`` is used, or with several
    cameras the first camera's ``"<camera>/image"``)."""
    frames = [_frame_image(f) for f in frames]
    if not frames:
        raise ValueError("episode_strip: no frames (run the episode with keep_frames=True)")
    picks = [frames[i] for i in np.linspace(0, len(frames) - 1, n).round().astype(int)]
    height = frames[0].shape[0]
    gap, bar = np.full((height, 4, 3), 255, np.uint8), np.zeros((height, 8, 3), np.uint8)
    parts = [x for image in goals for x in (image, gap)][:-1] + [bar]
    parts += [x for image in picks for x in (image, gap)][:-1]
    return np.concatenate(parts, axis=1)

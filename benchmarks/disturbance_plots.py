"""Success against each axis of the person's disturbance, from a sweep's rows.

    python -m benchmarks.disturbance_plots outputs/sweeps/disturbance [more ...] [--out benchmarks/results/disturbance]

Reads ``<sweep>/rows.jsonl`` of ``benchmarks/configs/disturbance.yml`` (or of a profile with its
conditions), or the ``summary.json`` this command wrote before, of each input, and plots their
methods together (a task and method in two inputs: the later one's points). Conditions named
``<axis>-<level>`` (``amplitude``, ``tug``, ``pause``, ``switch``, ``hands``) and ``default``, placed on
each axis at the scripted person's default level (``human_amplitude``, ``human_tug`` and
``human_hand_size`` 1; the task's own chance of a pause and of a change of mind). Writes one PNG per
task (a panel per axis: success of each method against the level, 95% Wilson intervals) and
``summary.json`` (the rates per task, method, axis and level, and the number of rows read over
the inputs).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any, Sequence

from cloth_eval.cli import run_cli
from cloth_eval.reports import write_json
from cloth_eval.sweep import read_rows

AXES = {"amplitude": "human_amplitude", "tug": "human_tug", "pause": "human_pause", "switch": "human_switch",
        "hands": "human_hand_size"}
FORMAT = "cloth_servo_suite.disturbance/1"
# One colour and legend label per method in every plot (others: matplotlib's cycle, the method's name).
STYLE = {"expert": ("C0", "-", "expert (privileged)"), "best": ("C4", "--", "the task's best recipe"),
         "how": ("C1", "-", "HOW+HOG servo"), "interaction": ("C2", "-", "L+ servo"),
         "ppo": ("C3", "-", "PPO (pixels)"), "how-two-views": ("C5", "-", "HOW+HOG servo, main+top views")}


def default_levels(task: str) -> dict[str, float]:
    """Each axis's level when the condition leaves it alone (the scripted person's defaults)."""
    import gymnasium as gym

    import cloth_envs  # noqa: F401  (registers the tasks)

    env = gym.make(task, obs_mode="state")
    person = env.unwrapped.scripted_human
    levels = {"amplitude": person.amplitude_scale, "tug": person.tug, "pause": person.pause_probability,
              "switch": person.switch_probability, "hands": env.unwrapped.human_hand_size}
    env.close()
    return levels


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The 95% Wilson score interval of ``k`` successes in ``n`` episodes."""
    if n == 0:
        return (0.0, 0.0)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def rates(rows: Sequence[dict[str, Any]]) -> dict[str, dict[str, dict[str, list[dict[str, Any]]]]]:
    """task -> method -> axis -> points ``{level, success, episodes, low, high}`` sorted by level."""
    counts: dict[tuple[str, str, str], list[int]] = defaultdict(lambda: [0, 0])
    for r in rows:
        c = counts[r["task"], r["label"], r["condition"]]
        c[0] += int(bool(r["is_success"]))
        c[1] += 1
    out: dict[str, Any] = defaultdict(lambda: defaultdict(lambda: defaultdict(list)))
    levels = {task: default_levels(task) for task in {t for t, _, _ in counts}}
    for (task, method, condition), (k, n) in sorted(counts.items()):
        if condition == "default":
            placed = [(axis, levels[task][axis]) for axis in AXES]
        else:
            axis, _, level = condition.rpartition("-")
            if axis not in AXES:
                continue
            placed = [(axis, float(level))]
        low, high = wilson(k, n)
        for axis, level in placed:
            out[task][method][axis].append({"level": level, "success": k / n, "episodes": n, "low": low,
                                            "high": high})
    for task in out.values():
        for method in task.values():
            for axis, points in method.items():
                points.sort(key=lambda p: p["level"])
    return out


def plot(task: str, per_method: dict[str, dict[str, list[dict[str, Any]]]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(AXES), figsize=(4 * len(AXES), 3.2), sharey=True)
    order = sorted(per_method, key=lambda m: (list(STYLE).index(m) if m in STYLE else len(STYLE), m))
    for ax, (axis, key) in zip(axes, AXES.items()):
        for method in order:
            by_axis = per_method[method]
            points = by_axis.get(axis, [])
            if not points:
                continue
            x = [p["level"] for p in points]
            y = [100 * p["success"] for p in points]
            err = [[100 * (p["success"] - p["low"]) for p in points],
                   [100 * (p["high"] - p["success"]) for p in points]]
            colour, line, label = STYLE.get(method, (None, "-", method))
            ax.errorbar(x, y, yerr=err, marker="s" if line == "--" else "o", linestyle=line, capsize=3, label=label,
                        color=colour)
        ax.set_xlabel(key)
        ax.set_ylim(-5, 105)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("success (%)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=9)
    fig.suptitle(f"{task}: success against the person's disturbance")
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("inputs", nargs="+", help="sweep output folders (rows.jsonl) or summary.json files of this "
                                             "command")
    p.add_argument("--out", default="benchmarks/results/disturbance")
    a = p.parse_args(argv)
    summary: dict[str, dict[str, Any]] = defaultdict(dict)
    episodes = 0
    for source in map(Path, a.inputs):
        if source.suffix == ".json":
            data = json.loads(source.read_text())
            if data.get("format") != FORMAT:
                raise ValueError(f"{source}: format {data.get('format')!r}, expected {FORMAT!r} (a summary.json "
                                 "of benchmarks.disturbance_plots)")
            found, n = data["rates"], int(data["episodes"])
        else:
            rows = read_rows(source / "rows.jsonl")
            if not rows:
                raise ValueError(f"no rows in {source / 'rows.jsonl'}: run the sweep first")
            found, n = rates(rows), len(rows)
        for task, per_method in found.items():
            summary[task].update(per_method)
        episodes += n
    out = Path(a.out)
    for task, per_method in summary.items():
        print("wrote", plot(task, per_method, out / f"{task}.png"))
    write_json(out / "summary.json", {"format": FORMAT, "episodes": episodes, "rates": summary})
    print("wrote", out / "summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(run_cli(main))

"""How close, in the features' eyes, does the scripted expert end to the final goal image? Per task:
the expert's last frame's relative feature error (as the servos measure it) beside that of the goal
configuration shifted by 1-8 cm, and the shift that gives the expert's error (see
:mod:`cloth_eval.goal_resolution`).

    python -m benchmarks.goal_resolution [--tasks ClothFlatten-v0,ClothPlace-v0,ClothFold-v0]
                                         [--seeds 500-505] [--camera main|wide] [--feature how+hog]
                                         [--out STEM]

Writes ``STEM.json`` (format ``cloth_servo_suite.goal_resolution/1``: the settings and one row per
task) and ``STEM.png`` (the curves); default stem ``outputs/goal_resolution_<camera>``.
``python -m benchmarks.publish`` copies both to ``benchmarks/results/`` and the table to ``docs/results.md``.

Default seeds are validation seeds: the figures inform servo settings (``approach_error``, the
convergence rule), which are chosen on validation seeds only.
"""

from __future__ import annotations

import sys

import argparse
import math
import time
from pathlib import Path

from cloth_envs.registry import TASKS
from cloth_envs.simulator import CAMERAS
from cloth_eval.goal_resolution import DEFAULT_SHIFTS, GoalResolution, goal_resolution
from cloth_eval.reports import write_json
from cloth_eval.seeds import parse_seeds
from cloth_eval.cli import run_cli

ROBOT_TASKS = "ClothFlatten-v0,ClothPlace-v0,ClothFold-v0"
FORMAT = "cloth_servo_suite.goal_resolution/1"


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.goal_resolution", description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", default=ROBOT_TASKS, help=f"comma-separated task ids (default: {ROBOT_TASKS})")
    parser.add_argument("--seeds", default="500-505", help="seed list (default: validation seeds 500-505)")
    parser.add_argument("--camera", default="main", choices=CAMERAS, help="the env's camera (default: main)")
    parser.add_argument("--feature", default="how+hog", help="feature name (how_policy.features.make_feature)")
    parser.add_argument("--shifts", default=",".join(f"{s:g}" for s in DEFAULT_SHIFTS),
                        help="goal shifts in metres, increasing")
    parser.add_argument("--out", default=None, help="output stem (default: outputs/goal_resolution_<camera>)")
    args = parser.parse_args(argv)
    args.out = Path(args.out or f"outputs/goal_resolution_{args.camera}")
    args.tasks = [t for t in args.tasks.split(",") if t]
    unknown = [t for t in args.tasks if t not in TASKS]
    if unknown:
        parser.error(f"--tasks: unknown {unknown}; choose from {list(TASKS)}")
    try:
        args.shifts = [float(s) for s in args.shifts.split(",") if s]
    except ValueError:
        parser.error(f"--shifts must be comma-separated numbers (metres), got {args.shifts!r}")
    return args


def plot(results: list[GoalResolution], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(results), figsize=(4 * len(results), 3.2), squeeze=False)
    for ax, r in zip(axes[0], results):
        ax.plot([0, *[100 * s for s in r.shifts]], [0, *r.shift_errors], "o-", label="goal shifted")
        ax.axhline(r.expert_error, color="C1", ls="--", label="expert's last frame")
        ax.set_title(r.env_id)
        ax.set_xlabel("shift of the goal configuration (cm)")
        ax.set_ylabel("relative feature error")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> list[GoalResolution]:
    args = parse_args(argv)
    seeds = parse_seeds(args.seeds)
    print(f"camera {args.camera}, feature {args.feature}, seeds {args.seeds}: relative feature error to the final "
          f"goal image (the servos' rel. error)")
    print(f"{'task':18s} {'expert':>7s}  " + " ".join(f"{100 * s:>5g}cm" for s in args.shifts)
          + "  equiv. shift  expert's metric")
    results = []
    for env_id in args.tasks:
        t0 = time.perf_counter()
        r = goal_resolution(env_id, seeds, feature=args.feature, shifts=args.shifts, env_kwargs={"camera": args.camera})
        eq = "beyond" if math.isnan(r.equivalent_shift) else f"{100 * r.equivalent_shift:.1f} cm"
        print(f"{env_id:18s} {r.expert_error:7.3f}  " + " ".join(f"{e:7.3f}" for e in r.shift_errors)
              + f"  {eq:>12s}  {r.expert_metric_name} {r.expert_metric:.3f}  ({time.perf_counter() - t0:.0f} s)",
              flush=True)
        results.append(r)
    settings = {"camera": args.camera, "feature": args.feature, "seeds": args.seeds, "shifts": args.shifts}
    write_json(args.out.with_suffix(".json"), {"format": FORMAT, "settings": settings,
                                               "rows": [{**r.as_dict(), "camera": args.camera} for r in results]})
    plot(results, args.out.with_suffix(".png"))
    print(f"wrote {args.out.with_suffix('.json')} and {args.out.with_suffix('.png')}")
    return results


if __name__ == "__main__":
    sys.exit(run_cli(main))

"""How close, in the features' eyes, does the scripted expert end to the final goal image? Per task:
the expert's last frame's relative feature error (as the servos measure it) beside that of the goal
configuration shifted by 1-8 cm, and the shift that gives the expert's error.

    python -m benchmarks.goal_resolution [--tasks ClothFlatten-v0,ClothPlace-v0,ClothFold-v0]
                                         [--seeds 500-505] [--camera main|wide] [--feature how+hog]
                                         [--out STEM]

Writes ``STEM.json`` (format ``cloth_servo_suite.goal_resolution/1``: the settings and one row per
task) and ``STEM.png`` (the curves); default stem ``outputs/goal_resolution_<camera>``.
``python -m benchmarks.publish`` copies both to ``benchmarks/results/`` and the table to ``docs/results.md``.

Default seeds are validation seeds: the figures inform servo settings (``approach_error``, the
convergence rule), which are chosen on validation seeds only.

How precisely can a feature servo end on a task's final goal image? The scripted expert's own
last frame against the goal image, beside shifts of the goal configuration itself.

Per seed: the expert runs the episode; its last frame's feature error to the final goal image,
relative to the first frame's (the servos' relative error, :class:`how_policy.servo.ServoPolicyBase`),
is the *expert's error*; the goal configuration (particles and grippers) moved by ``d`` metres in
``directions`` horizontal directions and rendered as reset renders goal images
(:meth:`cloth_envs.env.ClothEnv.render_goal`) gives the *shift
error* at ``d``. The *equivalent shift* is the shift whose error equals the expert's (linear
interpolation in the mean curve). A servo that stops where its relative error is that of the expert
is as close to the goal, in the features' eyes, as a cloth moved by the equivalent shift.

``python -m benchmarks.goal_resolution`` prints the table.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from cloth_envs.registry import TASKS
from cloth_envs.scene import CAMERAS
from cloth_eval.cli import run_cli
from cloth_eval.envs import make_env, task_name
from cloth_eval.episodes import run_episode
from cloth_eval.policies import make_policy
from cloth_eval.reports import write_json
from cloth_eval.seeds import parse_seeds

__all__ = ["GoalResolution", "goal_resolution", "DEFAULT_SHIFTS"]

DEFAULT_SHIFTS = (0.01, 0.02, 0.035, 0.05, 0.08)  # metres


@dataclass(frozen=True)
class GoalResolution:
    """Relative feature errors of one task (means over seeds; ``*_per_seed`` per seed).

    ``shift_errors[k]`` belongs to ``shifts[k]``; ``expert_metric`` is the task's own success metric
    (e.g. ``placement_distance``) at the expert's last step; ``equivalent_shift`` is NaN where the
    expert's error is above that of the largest shift."""

    env_id: str
    feature: str
    seeds: tuple[int, ...]
    shifts: tuple[float, ...]
    shift_errors: tuple[float, ...]
    expert_error: float
    expert_errors_per_seed: tuple[float, ...]
    expert_metric_name: str
    expert_metric: float
    equivalent_shift: float

    def as_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


def _equivalent_shift(shifts: Sequence[float], errors: Sequence[float], target: float) -> float:
    """The shift at which the curve (0, 0), (shifts, errors) reaches ``target`` (first crossing)."""
    xs, ys = np.concatenate([[0.0], shifts]), np.concatenate([[0.0], errors])
    for k in range(1, len(xs)):
        if ys[k] >= target:
            span = ys[k] - ys[k - 1]
            return float(xs[k - 1] + (xs[k] - xs[k - 1]) * ((target - ys[k - 1]) / span if span > 0 else 1.0))
    return float("nan")


def goal_resolution(env_id: str, seeds: Sequence[int], *, feature: str = "how+hog",
                    shifts: Sequence[float] = DEFAULT_SHIFTS, directions: int = 4, metric: str | None = None,
                    env_kwargs: Mapping[str, Any] | None = None) -> GoalResolution:
    """Measure one task (see the module doc). ``feature`` is a :func:`how_policy.features.make_feature`
    name with its default parameters (background-subtraction foreground, as the servos' dictionaries);
    ``metric`` the info key reported (default: the task's first metric term, ``TASKS[id].metric_keys``)."""
    from how_policy.features import make_feature

    seeds = tuple(int(s) for s in seeds)
    shifts = tuple(float(s) for s in shifts)
    if not seeds:
        raise ValueError("seeds must name at least one seed, got none")
    if not shifts or min(shifts) <= 0 or list(shifts) != sorted(shifts):
        raise ValueError(f"shifts must be positive and increasing (metres), got {shifts}")
    if isinstance(directions, bool) or not isinstance(directions, int) or directions < 1:
        raise ValueError(f"directions must be an integer >= 1, got {directions!r}")
    if metric is None:
        metric = TASKS[task_name(env_id)].metric_keys[0]
    env = make_env(env_id, **{"obs_mode": "rgb", **dict(env_kwargs or {})})
    try:
        feat = make_feature(feature)
        u = env.unwrapped
        angles = np.linspace(0.0, 2 * np.pi, directions, endpoint=False)
        offsets = np.stack([np.cos(angles), np.sin(angles), np.zeros(directions)], axis=1)
        expert_errors, curves, metrics = [], [], []
        for seed in seeds:
            episode = run_episode(env, make_policy("expert", env), seed, keep_frames=True,  # frames[0]: the reset's
                                  on_reset=lambda obs, info: feat.set_background(info["background_image"]))
            goal = u.final_goal
            s_goal = feat(goal.image).astype(np.float64)
            start = float(np.linalg.norm(feat(episode.frames[0]) - s_goal))
            if start <= 0:
                raise RuntimeError(f"{env_id} seed {seed}: the first frame has the goal image's features")
            expert_errors.append(float(np.linalg.norm(feat(episode.frames[-1]) - s_goal)) / start)
            metrics.append(float(episode.row[metric]))
            curves.append([float(np.mean([np.linalg.norm(feat(u.render_goal(goal, d * o)) - s_goal) / start
                                          for o in offsets])) for d in shifts])
    finally:
        env.close()
    shift_errors = tuple(float(x) for x in np.mean(curves, axis=0))
    expert_error = float(np.mean(expert_errors))
    return GoalResolution(
        env_id=env_id, feature=feature, seeds=seeds, shifts=shifts, shift_errors=shift_errors,
        expert_error=expert_error, expert_errors_per_seed=tuple(expert_errors),
        expert_metric_name=metric, expert_metric=float(np.mean(metrics)),
        equivalent_shift=_equivalent_shift(shifts, shift_errors, expert_error),
    )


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

"""Does the task camera see the work? Border margins of the cloth and grippers in every frame of
every task's scripted expert (see :mod:`cloth_eval.coverage`).

    python -m benchmarks.camera_coverage [--seeds 2000-2049] [--sizes 128,64] [--jitter 0.01]
                                         [--human-speed 1.0] [--camera wide|main] [--tasks ClothFold-v0,...]
                                         [--json PATH]

Per task: the smallest pixel margin of the cloth (segmentation render) and of the robot grippers
(projected centres, and their geom pixels) and of the human hands (geom pixels) over all frames
(reset and every step), at the nominal camera and at the 8 corners of the ``--jitter`` cube
(default: ``VisualRandomization.camera_jitter``; 0 for the nominal camera only), the frames where
the cloth or a robot gripper touches the border, and the mean/min cloth pixel fraction (nominal
camera). A margin of 0 means it touches the border.
"""

from __future__ import annotations

import sys

import argparse
import time

import cloth_envs
from cloth_eval.coverage import expert_coverages
from cloth_envs.registry import TASKS, task_ids
from cloth_envs.simulator import CAMERAS, VisualRandomization
from cloth_eval.reports import write_json
from cloth_eval.seeds import parse_seeds
from cloth_eval.cli import run_cli


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.camera_coverage", description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", default="2000-2049", help="seed list, e.g. 500-549 (default: held-out 2000-2049)")
    parser.add_argument("--sizes", default="128", help="square image sizes in pixels, e.g. 128,64 (same episodes)")
    parser.add_argument("--jitter", type=float, default=VisualRandomization().camera_jitter,
                        help="camera position jitter half-range, metres (its 8 corners are tested)")
    parser.add_argument("--human-speed", type=float, default=1.0, help="human_speed of the human tasks")
    parser.add_argument("--camera", default="wide", choices=CAMERAS, help="the env's camera (default: wide)")
    parser.add_argument("--tasks", default=",".join(task_ids()), help="comma-separated task ids")
    parser.add_argument("--json", default=None, help="write the summaries to this JSON file")
    args = parser.parse_args(argv)
    args.sizes = [int(s) for s in args.sizes.split(",") if s]
    args.tasks = [t for t in args.tasks.split(",") if t]
    unknown = [t for t in args.tasks if t not in TASKS]
    if unknown:
        parser.error(f"unknown tasks {unknown}; choose from {list(cloth_envs.TASKS)}")
    if args.jitter < 0:
        parser.error(f"--jitter {args.jitter} must be >= 0")
    return args


def fmt(value: float) -> str:
    return "   -" if value == float("inf") else f"{value:5.1f}"


def main(argv: list[str] | None = None) -> list[dict]:
    args = parse_args(argv)
    seeds = parse_seeds(args.seeds)
    rows = []
    print(f"camera {args.camera}, seeds {args.seeds}, sizes {args.sizes}, camera jitter ±{args.jitter} m (8 corners), "
          f"human_speed {args.human_speed}")
    print(f"{'task':22s} {'size':>4s} {'frames':>6s} {'cloth':>5s} {'robot':>5s} {'r_pix':>5s} {'hands':>5s} "
          f"{'border':>6s} {'frac mean':>9s} {'frac min':>8s}  worst seed")
    for env_id in args.tasks:
        t0 = time.perf_counter()
        kwargs = {"camera": args.camera, **({"human_speed": args.human_speed} if TASKS[env_id].human else {})}
        for s in expert_coverages(env_id, seeds, args.sizes, args.jitter, env_kwargs=kwargs):
            print(f"{env_id:22s} {s.size[0]:4d} {s.frames:6d} {fmt(s.cloth_margin)} {fmt(s.robot_margin)} "
                  f"{fmt(s.robot_pixel_margin)} {fmt(s.hand_pixel_margin)} {s.border_frames:6d} "
                  f"{s.cloth_fraction_mean:9.3f} {s.cloth_fraction_min:8.3f}  {s.worst_seed}  "
                  f"({time.perf_counter() - t0:.0f} s)", flush=True)
            rows.append({**s.as_dict(), "camera": args.camera, "jitter": args.jitter, "human_speed": args.human_speed})
    if args.json:
        write_json(args.json, rows)
    return rows


if __name__ == "__main__":
    sys.exit(run_cli(main))

"""Does the task camera see the work? Border margins of the cloth and grippers in every frame of
every task's scripted expert.

    python -m benchmarks.camera_coverage [--seeds 2000-2049] [--sizes 128,64] [--jitter 0.01]
                                         [--human-speed 1.0] [--camera wide|main] [--tasks ClothFold-v0,...]
                                         [--json PATH]

Per task: the smallest pixel margin of the cloth (segmentation render) and of the robot grippers
(projected centres, and their geom pixels) and of the human hands (geom pixels) over all frames
(reset and every step), at the nominal camera and at the 8 corners of the ``--jitter`` cube
(default: ``VisualRandomization.camera_jitter``; 0 for the nominal camera only), the frames where
the cloth or a robot gripper touches the border, and the mean/min cloth pixel fraction (nominal
camera). A margin of 0 means it touches the border.

Camera coverage of the scripted experts: every frame of a task's expert, measured with
:mod:`cloth_envs.framing` (the cloth's and the robot grippers' pixel margins to the image border,
the cloth's share of the pixels) at the nominal camera and the corners of its jitter.
``python -m benchmarks.camera_coverage`` prints the table; a test in ``tests/test_envs.py`` runs it
over every task.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import numpy as np

import cloth_envs
from cloth_envs.framing import MARGIN_KEYS, gripper_geom_ids, jitter_offsets, view_over_offsets
from cloth_envs.registry import TASKS, task_ids
from cloth_envs.scene import CAMERAS
from cloth_envs.simulator import VisualRandomization
from cloth_eval.cli import run_cli
from cloth_eval.envs import make_env
from cloth_eval.episodes import run_episode
from cloth_eval.policies import make_policy
from cloth_eval.reports import write_json
from cloth_eval.seeds import parse_seeds


@dataclass(frozen=True)
class CoverageSummary:
    """Worst margins (pixels) and cloth fraction over every expert frame of a task and its seeds.

    ``border_frames`` counts frames where the cloth or a robot gripper touches the border (margin
    < 1 pixel) at some camera offset; ``worst_seed`` is the seed of the smallest cloth margin.
    """

    env_id: str
    size: tuple[int, int]
    seeds: tuple[int, ...]
    frames: int
    cloth_margin: float
    robot_margin: float
    robot_pixel_margin: float
    hand_pixel_margin: float
    cloth_fraction_mean: float
    cloth_fraction_min: float
    border_frames: int
    worst_seed: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: lists for tuples, None for an infinite margin (nothing of that kind seen)."""
        out = {k: (None if isinstance(v, float) and np.isinf(v) else v) for k, v in self.__dict__.items()}
        out["size"], out["seeds"] = list(self.size), list(self.seeds)
        return out


def expert_coverage(env_id: str, seeds: Iterable[int], size: int | tuple[int, int] = 128, jitter: float = 0.0,
                    env_kwargs: dict[str, Any] | None = None, max_steps: int | None = None) -> CoverageSummary:
    """Run ``env_id``'s scripted expert on each seed and measure every frame (reset and each
    step) with :func:`view_over_offsets`: the nominal camera and, for ``jitter`` > 0 (metres, e.g.
    :class:`~cloth_envs.simulator.VisualRandomization`'s ``camera_jitter``), its 8 jitter corners."""
    return expert_coverages(env_id, seeds, (size,), jitter, env_kwargs, max_steps)[0]


def expert_coverages(env_id: str, seeds: Iterable[int], sizes: Sequence[int | tuple[int, int]] = (128,),
                     jitter: float = 0.0, env_kwargs: dict[str, Any] | None = None,
                     max_steps: int | None = None) -> list[CoverageSummary]:
    """:func:`expert_coverage` at several image sizes from the same episodes (one summary per size)."""
    shapes = [(s, s) if isinstance(s, int) else (int(s[0]), int(s[1])) for s in sizes]
    seeds = tuple(int(s) for s in seeds)
    if not seeds or not shapes:
        raise ValueError(f"expert_coverages: give at least one seed and one size, got seeds={seeds}, sizes={sizes}")
    if jitter < 0:
        raise ValueError(f"jitter must be >= 0 metres, got {jitter!r}")
    offsets = jitter_offsets(jitter) if jitter > 0 else np.zeros((1, 3))
    env = make_env(env_id, max_steps=max_steps, obs_mode="state", **(env_kwargs or {}))
    views: list[list[dict[str, float]]] = [[] for _ in shapes]
    frame_seeds: list[int] = []
    try:
        sim = env.unwrapped.sim
        robot = list(env.unwrapped.robot_grippers)
        geom_ids = gripper_geom_ids(sim)

        def record(*_: Any) -> None:
            for shape, out in zip(shapes, views):
                out.append(view_over_offsets(sim, *shape, robot, offsets, geom_ids))
            frame_seeds.append(seed)

        policy = make_policy("expert", env)
        for seed in seeds:
            run_episode(env, policy, seed, on_reset=record, on_step=record)
    finally:
        env.close()
    return [_summary(env_id, shape, seeds, frames, frame_seeds) for shape, frames in zip(shapes, views)]


def _summary(env_id: str, shape: tuple[int, int], seeds: tuple[int, ...], views: list[dict[str, float]],
             frame_seeds: list[int]) -> CoverageSummary:
    col = {k: np.array([v[k] for v in views]) for k in (*MARGIN_KEYS, "cloth_fraction")}
    border = (col["cloth_margin"] < 1) | (col["robot_margin"] < 1) | (col["robot_pixel_margin"] < 1)
    return CoverageSummary(
        env_id=env_id, size=shape, seeds=seeds, frames=len(views),
        cloth_margin=float(col["cloth_margin"].min()), robot_margin=float(col["robot_margin"].min()),
        robot_pixel_margin=float(col["robot_pixel_margin"].min()),
        hand_pixel_margin=float(col["hand_pixel_margin"].min()),
        cloth_fraction_mean=float(col["cloth_fraction"].mean()),
        cloth_fraction_min=float(col["cloth_fraction"].min()),
        border_frames=int(border.sum()), worst_seed=frame_seeds[int(np.argmin(col["cloth_margin"]))],
    )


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

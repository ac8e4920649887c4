"""Camera coverage of the scripted experts: every frame of a task's expert, measured with
:mod:`cloth_envs.framing` (the cloth's and the robot grippers' pixel margins to the image border,
the cloth's share of the pixels) at the nominal camera and the corners of its jitter.
``python -m benchmarks.camera_coverage`` prints the table; a test in ``tests/test_envs.py`` runs it
over every task.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import numpy as np

from cloth_envs.framing import MARGIN_KEYS, gripper_geom_ids, jitter_offsets, view_over_offsets
from cloth_eval.envs import make_env
from cloth_eval.episodes import run_episode
from cloth_eval.policies import make_policy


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

"""Foreground segmentation against MuJoCo's segmentation render: background subtraction and colour GMM.

    python -m benchmarks.foreground_iou [--frames 100] [--seeds-from 2000] [--out outputs/foreground_iou.json]

Collects ``--frames`` frames with ``randomize_visuals=True`` along expert episodes of ClothFlatten-v0,
ClothPlace-v0 and ClothFold-v0 (4 evenly spaced steps per episode, seeds from ``--seeds-from``: the
held-out test range by default; tune on the validation range 500-1999), and scores, per frame, the IoU of
the HOW feature's foreground mask against ``sim.cloth_mask`` for ``segmentation="mog2"`` (given each
episode's ``background_image``) and ``"gmm"`` (fitted per task on 64 frames of default-visual expert
episodes, seeds 0-3, as a dictionary's feature is). Writes the summary (min, mean, median, share of frames
>= 0.95; all pixels and without the gripper pixels) and every frame's figures as JSON.

How well the features' foreground segmentation finds the cloth: IoU against MuJoCo's segmentation render.

:func:`collect_frames` runs the scripted expert on the robot-only tasks and keeps, at evenly spaced steps
of each episode, the observation image, the episode's ``background_image`` (reset info), the ground-truth
cloth mask (:meth:`cloth_envs.simulator.ClothSimulator.cloth_mask`, the flex pixels of the segmentation
render) and the pixels showing a gripper. :func:`foreground_iou` scores both segmentations on such frames:

* ``mog2`` (background subtraction, the default): the feature gets each frame's episode background;
* ``gmm`` (the colour mixture): fitted per task on ``fit_frames`` frames of expert episodes with the
  default visuals and training seeds, as :func:`cloth_eval.dictionaries.fit_feature` fits a dictionary's.

The robot grippers are hidden in the background image, so they are foreground to ``mog2`` (they are
not cloth: the segmentation render labels them as geoms). Each frame's IoU is given with every pixel
and, as ``iou_without_grippers``, with the pixels showing a gripper left out of both masks, which
measures what the grippers cost.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

import cloth_envs
from cloth_eval.cli import run_cli
from cloth_eval.reports import write_json

ROBOT_TASKS = tuple(cloth_envs.task_ids("robot"))
TARGET_IOU = 0.95


@dataclass(frozen=True)
class ForegroundFrame:
    """One observation with its episode's background and ground truth."""

    task: str
    seed: int
    step: int
    image: np.ndarray  # (H, W, 3) uint8
    background: np.ndarray  # (H, W, 3) uint8, the reset info's background_image
    cloth: np.ndarray  # (H, W) bool, cloth_mask
    grippers: np.ndarray  # (H, W) bool, pixels showing a gripper geom


def _gripper_mask(env: Any) -> np.ndarray:
    """The pixels showing any gripper (robot or hand) in the env's observation view."""
    from cloth_envs.framing import gripper_geom_ids, gripper_pixels

    sim = env.unwrapped.sim
    ids = np.concatenate(list(gripper_geom_ids(sim).values()))
    return gripper_pixels(sim.render_segmentation(*env.unwrapped.image_shape), ids)


def collect_frames(seeds: Sequence[int], tasks: Sequence[str] = ROBOT_TASKS, frames_per_episode: int = 4,
                   randomize_visuals: bool = True, image_size: int = 128) -> list[ForegroundFrame]:
    """Frames along expert episodes: for each seed and task (in that order), ``frames_per_episode``
    frames at evenly spaced steps from the reset to the last step."""
    from cloth_eval.envs import make_env
    from cloth_eval.episodes import run_episode
    from cloth_eval.policies import make_policy

    if frames_per_episode < 1:
        raise ValueError(f"frames_per_episode must be >= 1, got {frames_per_episode}")
    out: list[ForegroundFrame] = []
    envs = {t: make_env(t, obs_mode="rgb", randomize_visuals=randomize_visuals, image_size=image_size)
            for t in tasks}
    try:
        for seed in seeds:
            for task in tasks:
                env = envs[task]
                kept: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
                background: dict[str, np.ndarray] = {}

                def on_reset(obs, info, env=env, kept=kept, background=background):
                    background["image"] = info["background_image"]
                    kept.append((obs, env.unwrapped.sim.cloth_mask(*env.unwrapped.image_shape), _gripper_mask(env)))

                def on_step(obs, action, reward, terminated, truncated, info, env=env, kept=kept):
                    kept.append((obs, env.unwrapped.sim.cloth_mask(*env.unwrapped.image_shape), _gripper_mask(env)))

                run_episode(env, make_policy("expert", env), seed, on_reset=on_reset, on_step=on_step)
                picks = np.unique(np.linspace(0, len(kept) - 1, frames_per_episode).round().astype(int))
                for i in picks:
                    img, cloth, grip = kept[i]
                    out.append(ForegroundFrame(task, int(seed), int(i), img, background["image"], cloth, grip))
    finally:
        for env in envs.values():
            env.close()
    return out


def iou(a: np.ndarray, b: np.ndarray, ignore: np.ndarray | None = None) -> float:
    """Intersection over union of two boolean masks (pixels in ``ignore`` left out; 1 if both are empty)."""
    if ignore is not None:
        a, b = a & ~ignore, b & ~ignore
    union = np.count_nonzero(a | b)
    return 1.0 if union == 0 else np.count_nonzero(a & b) / union


def fit_gmm_features(tasks: Sequence[str], seeds: Sequence[int], fit_frames: int = 64, seed: int = 0,
                     **params: Any) -> dict[str, Any]:
    """Per task, a ``segmentation="gmm"`` HOW feature fitted as the dictionary builder fits one:
    ``fit_frames`` frames drawn (seeded) from expert episodes of ``seeds`` with the default visuals."""
    from how_policy.features import make_feature

    out = {}
    for task in tasks:
        frames = collect_frames(seeds, [task], frames_per_episode=16, randomize_visuals=False)
        rng = np.random.default_rng(seed)
        pick = rng.choice(len(frames), size=min(fit_frames, len(frames)), replace=False)
        out[task] = make_feature("how", segmentation="gmm", **params).fit([frames[j].image for j in sorted(pick)])
    return out


def _summary(values: Sequence[float]) -> dict[str, float]:
    v = np.asarray(values, dtype=np.float64)
    return {"min": float(v.min()), "mean": float(v.mean()), "median": float(np.median(v)),
            "share_at_least_target": float(np.mean(v >= TARGET_IOU))}


def score_frames(frames: Sequence[ForegroundFrame], segmenters: dict[str, Any]) -> dict[str, Any]:
    """Per-frame IoU of each method. ``segmenters``: method name -> callable(frame) -> bool mask."""
    rows = []
    for f in frames:
        row: dict[str, Any] = {"task": f.task, "seed": f.seed, "step": f.step,
                               "cloth_pixels": int(f.cloth.sum()), "gripper_pixels": int(f.grippers.sum())}
        for name, seg in segmenters.items():
            m = seg(f)
            row[f"{name}_iou"] = iou(m, f.cloth)
            row[f"{name}_iou_without_grippers"] = iou(m, f.cloth, f.grippers)
        rows.append(row)
    summary = {}
    for name in segmenters:
        summary[name] = {"iou": _summary([r[f"{name}_iou"] for r in rows]),
                         "iou_without_grippers": _summary([r[f"{name}_iou_without_grippers"] for r in rows])}
        summary[name]["by_task"] = {t: _summary([r[f"{name}_iou"] for r in rows if r["task"] == t])
                                    for t in sorted({r["task"] for r in rows})}
    return {"summary": summary, "frames": rows}


def foreground_iou(n_frames: int = 100, seeds_from: int = 2000, frames_per_episode: int = 4,
                   tasks: Sequence[str] = ROBOT_TASKS, fit_seeds: Sequence[int] = (0, 1, 2, 3),
                   fit_frames: int = 64, mog2_params: dict[str, Any] | None = None,
                   progress: bool = True) -> dict[str, Any]:
    """IoU against the segmentation render of ``mog2`` and ``gmm`` on ``n_frames`` frames with
    ``randomize_visuals=True`` (seeds from ``seeds_from``, tasks in turn; see :func:`collect_frames`)."""
    import sys

    from how_policy.features import make_feature

    t0 = time.perf_counter()
    per_seed = frames_per_episode * len(tasks)
    n_seeds = -(-n_frames // per_seed)
    frames = collect_frames(range(seeds_from, seeds_from + n_seeds), tasks, frames_per_episode)[:n_frames]
    if progress:
        print(f"collected {len(frames)} frames ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    gmm = fit_gmm_features(tasks, fit_seeds, fit_frames)
    mog2 = make_feature("how", **(mog2_params or {}))

    def seg_mog2(f: ForegroundFrame) -> np.ndarray:
        mog2.set_background(f.background)
        return mog2.foreground_mask(f.image)

    def seg_gmm(f: ForegroundFrame) -> np.ndarray:
        return gmm[f.task].foreground_mask(f.image)

    result = score_frames(frames, {"mog2": seg_mog2, "gmm": seg_gmm})
    result["settings"] = {
        "n_frames": len(frames), "seeds": [seeds_from, seeds_from + n_seeds - 1], "tasks": list(tasks),
        "frames_per_episode": frames_per_episode, "randomize_visuals": True, "image_size": 128,
        "policy": "expert", "target_iou": TARGET_IOU,
        "mog2_config": mog2.config()["params"],
        "gmm_fit": {"seeds": list(fit_seeds), "fit_frames": fit_frames, "randomize_visuals": False},
        "seconds": round(time.perf_counter() - t0, 1),
    }
    return result


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--frames", type=int, default=100)
    p.add_argument("--seeds-from", type=int, default=2000, help="first episode seed (default: the test range)")
    p.add_argument("--out", default="outputs/foreground_iou.json")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.frames < 1:
        p.error(f"--frames must be >= 1, got {a.frames}")
    result = foreground_iou(a.frames, a.seeds_from, progress=not a.quiet)
    write_json(a.out, result)
    if not a.quiet:
        for name, s in result["summary"].items():
            print(f"{name}: IoU {json.dumps({k: round(v, 4) for k, v in s['iou'].items()})}; without grippers "
                  f"{json.dumps({k: round(v, 4) for k, v in s['iou_without_grippers'].items()})}")
        print(f"wrote {a.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(run_cli(main))

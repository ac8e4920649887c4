"""Roll out a policy on every registered cloth task; write image strips, metrics and GIFs.

    python -m scripts.rollout --policy expert --seeds 0-2 --out outputs/demo [--gif]

Per task it writes ``<task>/strip.png`` (goal image, then frames of the first seed's episode),
``<task>/metrics.json`` (per seed and mean), and a ``summary.csv`` over tasks.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
import imageio.v3 as iio  # noqa: E402
import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

import cloth_envs  # noqa: E402
from cloth_envs.experts import ScriptedExpert  # noqa: E402
from scripts.common import parse_seeds  # noqa: E402

STRIP_FRAMES = 8


def episode(env: gym.Env, policy: str, seed: int, keep_frames: bool) -> tuple[dict[str, Any], list[np.ndarray]]:
    """One episode with the scripted expert or uniform random actions (seeded)."""
    obs, info = env.reset(seed=seed)
    expert = ScriptedExpert(env)
    expert.reset()
    rng = np.random.default_rng(seed)
    frames = [info["goal_image"], obs] if keep_frames else []
    done, steps, ret = False, 0, 0.0
    while not done:
        action = expert.act() if policy == "expert" else rng.uniform(-1, 1, 6).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        ret += reward
        steps += 1
        done = terminated or truncated
        if keep_frames:
            frames.append(obs)
    metrics = {k: float(v) for k, v in info.items() if np.isscalar(v)}
    return {"seed": seed, "steps": steps, "return": ret, **metrics}, frames


def strip(frames: list[np.ndarray], n: int = STRIP_FRAMES) -> np.ndarray:
    """The goal image, then ``n`` evenly spaced frames, side by side with a white gap."""
    goal, rest = frames[0], frames[1:]
    picks = [rest[i] for i in np.linspace(0, len(rest) - 1, n).round().astype(int)]
    gap = np.full((goal.shape[0], 4, 3), 255, np.uint8)
    return np.concatenate([x for image in [goal, *picks] for x in (image, gap)][:-1], axis=1)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", choices=["expert", "random"], default="expert")
    parser.add_argument("--tasks", nargs="*", default=list(cloth_envs.TASKS), choices=list(cloth_envs.TASKS))
    parser.add_argument("--seeds", type=parse_seeds, default=parse_seeds("0-2"))
    parser.add_argument("--out", type=Path, default=Path("outputs/rollouts"))
    parser.add_argument("--gif", action="store_true", help="also write the first episode as a GIF")
    args = parser.parse_args(argv)

    summary = []
    for env_id in args.tasks:
        env = gym.make(env_id)
        folder = args.out / env_id
        folder.mkdir(parents=True, exist_ok=True)
        results = []
        for i, seed in enumerate(tqdm(args.seeds, desc=f"{env_id} {args.policy}")):
            result, frames = episode(env, args.policy, seed, keep_frames=i == 0)
            results.append(result)
            if i == 0:
                iio.imwrite(folder / "strip.png", strip(frames))
                if args.gif:
                    iio.imwrite(folder / "episode.gif", np.stack(frames[1:]), duration=100, loop=0)
        env.close()
        mean = {k: float(np.mean([r[k] for r in results])) for k in results[0] if k != "seed"}
        (folder / "metrics.json").write_text(json.dumps(
            {"format_version": 1, "env_id": env_id, "policy": args.policy, "episodes": results, "mean": mean},
            indent=2))
        summary.append({"env_id": env_id, "policy": args.policy, "episodes": len(results),
                        "success_rate": mean["is_success"],
                        "normalized_performance": mean["normalized_performance"]})
        print(f"{env_id}: success {mean['is_success']:.2f}, normalized performance "
              f"{mean['normalized_performance']:.3f} -> {folder}")
    args.out.mkdir(parents=True, exist_ok=True)
    with open(args.out / "summary.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(summary[0]))
        writer.writeheader()
        writer.writerows(summary)


if __name__ == "__main__":
    main()

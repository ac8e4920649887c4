"""Roll out a policy on every registered cloth task; write image strips, metrics and GIFs.

    python -m scripts.rollout --policy expert --seeds 0-2 --out outputs/demo [--gif]

Per task it writes ``<task>/strip.png`` (the goal images, then frames of the first seed's episode),
``<task>/metrics.json`` (per seed and mean), and a ``summary.csv`` over tasks.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym
import imageio.v3 as iio
import numpy as np
from tqdm import tqdm

import cloth_envs
from cloth_eval.cli import run_cli
from cloth_eval.episodes import run_episode
from cloth_eval.plots import episode_strip
from cloth_eval.policies import make_policy
from cloth_eval.reports import write_csv, write_json
from cloth_eval.seeds import parse_seeds


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", choices=["expert", "random", "zero"], default="expert")
    parser.add_argument("--tasks", nargs="*", default=cloth_envs.task_ids(), choices=list(cloth_envs.TASKS))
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
        policy = make_policy(args.policy, env)
        for i, seed in enumerate(tqdm(args.seeds, desc=f"{env_id} {args.policy}")):
            ep = run_episode(env, policy, seed, keep_frames=i == 0)
            results.append(ep.row)
            if i == 0:
                iio.imwrite(folder / "strip.png", episode_strip(ep.goal_images, ep.frames))
                if args.gif:
                    iio.imwrite(folder / "episode.gif", np.stack(ep.frames), duration=100, loop=0)
        env.close()
        mean = {k: float(np.mean([r[k] for r in results])) for k in results[0] if k != "seed"}
        write_json(folder / "metrics.json",
                   {"format_version": 1, "env_id": env_id, "policy": args.policy, "episodes": results, "mean": mean})
        summary.append({"env_id": env_id, "policy": args.policy, "episodes": len(results),
                        "success_rate": mean["is_success"],
                        "normalized_performance": mean["normalized_performance"]})
        print(f"{env_id}: success {mean['is_success']:.2f}, normalized performance "
              f"{mean['normalized_performance']:.3f} -> {folder}")
    write_csv(args.out / "summary.csv", summary)


if __name__ == "__main__":
    sys.exit(run_cli(main))

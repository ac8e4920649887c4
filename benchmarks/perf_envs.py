"""Env speed: steps/s with 128x128 RGB observations on one core, reset time, peak memory, and how
step cost grows with cloth vertex count and image size.

    python -m benchmarks.perf envs [--steps 60] [--quick]

Each measurement runs in a fresh process (so peak memory is its own), one at a time. Targets:
at least 30 steps/s at 128x128 for every task at the default cloth resolution (40 for the human
tasks), reset under 1 s. Every figure also goes into a JSON record (``--json``, see
:mod:`benchmarks.records`).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import resource
import sys
import time
from typing import Any

from benchmarks import records
from cloth_eval.cli import run_cli

STEP_TARGET = 30.0  # steps/s
HUMAN_STEP_TARGET = 40.0  # steps/s, the human-in-the-loop tasks
RESET_TARGET = 1.0  # s


def measure(env_id: str, n_steps: int, n_resets: int, kwargs: dict[str, Any]) -> dict[str, float]:
    """Time resets and scripted-expert steps of one env configuration (runs in a worker)."""

    import gymnasium as gym
    from threadpoolctl import threadpool_limits

    import cloth_envs  # noqa: F401
    from cloth_eval.episodes import run_episode
    from cloth_eval.policies import make_policy

    with threadpool_limits(1):
        env = gym.make(env_id, max_episode_steps=n_steps, **kwargs)
        env.reset(seed=0)  # first reset builds the renderer
        resets = []
        for seed in range(1, n_resets + 1):
            start = time.perf_counter()
            env.reset(seed=seed)
            resets.append(time.perf_counter() - start)
        marks: list[float] = []
        ep = run_episode(env, make_policy("expert", env), 1, on_reset=lambda *a: marks.append(time.perf_counter()),
                         on_step=lambda *a: marks.append(time.perf_counter()))
        step_time = (marks[-1] - marks[0]) / ep.row["steps"]
        env.close()
    return {
        "steps_per_s": 1.0 / step_time,
        "ms_per_step": 1e3 * step_time,
        "reset_s": sum(resets) / len(resets),
        "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def run_fresh(env_id: str, n_steps: int, n_resets: int, **kwargs: Any) -> dict[str, float]:
    """:func:`measure` in a fresh process (its own peak memory), one at a time."""
    with mp.get_context("spawn").Pool(1) as pool:
        return pool.apply(measure, (env_id, n_steps, n_resets, kwargs))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=60, help="expert steps timed per configuration")
    parser.add_argument("--resets", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="skip the scaling sweeps")
    records.add_json_argument(parser)
    args = parser.parse_args(argv)

    import cloth_envs

    record = records.Record("envs")
    human = set(cloth_envs.task_ids("human"))

    print(f"{'task':18s} {'steps/s':>8s} {'ms/step':>8s} {'reset s':>8s} {'peak MiB':>9s} "
          f"{'steps/s / target':>17s} {'target / reset':>15s}")
    for env_id in cloth_envs.TASKS:
        r = run_fresh(env_id, args.steps, args.resets)
        target = HUMAN_STEP_TARGET if env_id in human else STEP_TARGET
        print(f"{env_id:18s} {r['steps_per_s']:8.1f} {r['ms_per_step']:8.2f} {r['reset_s']:8.3f} "
              f"{r['peak_mib']:9.0f} {r['steps_per_s'] / target:17.2f} {RESET_TARGET / r['reset_s']:15.2f}")
        record.add("steps_per_s", r["steps_per_s"], "steps/s", target, task=env_id, image="128x128")
        record.add("reset_s", r["reset_s"], "s", RESET_TARGET, higher_is_better=False, task=env_id)
        record.add("peak_memory", r["peak_mib"], "MiB", task=env_id)
    if args.quick:
        record.finish(args.json)
        return
    print("\nClothFold-v0, step cost against cloth vertex count (128x128 images)")
    base = None
    for count in (8, 12, 16):
        r = run_fresh("ClothFold-v0", args.steps, 2, cloth_count=count)
        base = base or r["ms_per_step"]
        print(f"  {count:2d}x{count:<2d} vertices: {r['ms_per_step']:7.2f} ms/step ({r['steps_per_s']:6.1f} steps/s, "
              f"x{r['ms_per_step'] / base:.2f} of 8x8), reset {r['reset_s']:.3f} s")
        record.add("ms_per_step", r["ms_per_step"], "ms", sweep="vertices", task="ClothFold-v0",
                   vertices=f"{count}x{count}", image="128x128")
    print("\nClothFold-v0, step cost against observation size (12x12 vertices)")
    base = None
    for size in ((64, 64), (128, 128), (480, 640)):
        r = run_fresh("ClothFold-v0", args.steps, 2, image_size=size)
        base = base or r["ms_per_step"]
        print(f"  {size[0]:3d}x{size[1]:<3d}: {r['ms_per_step']:7.2f} ms/step ({r['steps_per_s']:6.1f} steps/s, "
              f"x{r['ms_per_step'] / base:.2f} of 64x64), peak {r['peak_mib']:.0f} MiB")
        record.add("ms_per_step", r["ms_per_step"], "ms", sweep="image", task="ClothFold-v0",
                   vertices="12x12", image=f"{size[0]}x{size[1]}")
    record.finish(args.json)


if __name__ == "__main__":
    sys.exit(run_cli(main))

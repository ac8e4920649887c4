"""Env speed: steps/s with 128x128 RGB observations on one core, reset time, peak memory, and how
step cost grows with cloth vertex count and image size.

    python -m benchmarks.perf envs [--steps 60] [--quick]

Each measurement runs in a fresh process (so peak memory is its own), one at a time. Targets:
at least 30 steps/s at 128x128 for every task at the default cloth resolution, reset under 1 s.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import resource
import time
from typing import Any

STEP_TARGET = 30.0  # steps/s
RESET_TARGET = 1.0  # s


def measure(env_id: str, n_steps: int, n_resets: int, kwargs: dict[str, Any]) -> dict[str, float]:
    """Time resets and scripted-expert steps of one env configuration (runs in a worker)."""
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    import gymnasium as gym
    from threadpoolctl import threadpool_limits

    import cloth_envs  # noqa: F401
    from cloth_envs.experts import ScriptedExpert

    with threadpool_limits(1):
        env = gym.make(env_id, **kwargs)
        expert = ScriptedExpert(env)
        env.reset(seed=0)  # first reset builds the renderer
        resets = []
        for seed in range(1, n_resets + 1):
            start = time.perf_counter()
            env.reset(seed=seed)
            resets.append(time.perf_counter() - start)
        expert.reset()
        start = time.perf_counter()
        for _ in range(n_steps):
            env.step(expert.act())
        step_time = (time.perf_counter() - start) / n_steps
        env.close()
    return {
        "steps_per_s": 1.0 / step_time,
        "ms_per_step": 1e3 * step_time,
        "reset_s": sum(resets) / len(resets),
        "peak_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def _run(env_id: str, n_steps: int, n_resets: int, **kwargs: Any) -> dict[str, float]:
    with mp.get_context("spawn").Pool(1) as pool:
        return pool.apply(measure, (env_id, n_steps, n_resets, kwargs))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=60, help="expert steps timed per configuration")
    parser.add_argument("--resets", type=int, default=5)
    parser.add_argument("--quick", action="store_true", help="skip the scaling sweeps")
    args = parser.parse_args(argv)

    import cloth_envs

    print(f"{'task':18s} {'steps/s':>8s} {'ms/step':>8s} {'reset s':>8s} {'peak MiB':>9s} "
          f"{'steps/s / target':>17s} {'reset / target':>15s}")
    for env_id in cloth_envs.TASKS:
        r = _run(env_id, args.steps, args.resets)
        print(f"{env_id:18s} {r['steps_per_s']:8.1f} {r['ms_per_step']:8.2f} {r['reset_s']:8.3f} "
              f"{r['peak_mib']:9.0f} {r['steps_per_s'] / STEP_TARGET:17.2f} {r['reset_s'] / RESET_TARGET:15.2f}")
    if args.quick:
        return
    print("\nClothFold-v0, step cost against cloth vertex count (128x128 images)")
    base = None
    for count in (8, 12, 16):
        r = _run("ClothFold-v0", args.steps, 2, cloth_count=count)
        base = base or r["ms_per_step"]
        print(f"  {count:2d}x{count:<2d} vertices: {r['ms_per_step']:7.2f} ms/step ({r['steps_per_s']:6.1f} steps/s, "
              f"x{r['ms_per_step'] / base:.2f} of 8x8), reset {r['reset_s']:.3f} s")
    print("\nClothFold-v0, step cost against observation size (12x12 vertices)")
    base = None
    for size in ((64, 64), (128, 128), (480, 640)):
        r = _run("ClothFold-v0", args.steps, 2, image_size=size)
        base = base or r["ms_per_step"]
        print(f"  {size[0]:3d}x{size[1]:<3d}: {r['ms_per_step']:7.2f} ms/step ({r['steps_per_s']:6.1f} steps/s, "
              f"x{r['ms_per_step'] / base:.2f} of 64x64), peak {r['peak_mib']:.0f} MiB")


if __name__ == "__main__":
    main()

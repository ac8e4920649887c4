"""Vector env throughput: total env steps/s of N envs (128x128 RGB observations, seeded random
actions) for a loop over N single envs, cloth_envs.vector.ClothVectorEnv (threads = min(N, 2)),
Gymnasium's AsyncVectorEnv (forkserver) and SB3's SubprocVecEnv, N = 1, 2, 4, 8.

    python -m benchmarks.perf vector [--envs ClothFold-v0 ClothPlace-v0] [--sizes 1 2 4 8]
                                     [--steps 64] [--repeats 2] [--json PATH]

Each measurement runs in a fresh interpreter, one at a time; the best of ``--repeats`` is kept
(the machine may be shared: the load average is printed and recorded). Episodes are made long
(``max_episode_steps=10_000``) so that the timed steps hold no resets: this measures stepping.
Target: ClothVectorEnv with 2 threads at N = 2 at least 1.8x the single-env rate. That rate is
``single`` at the same N: the same envs (seeds 0..N-1) and actions, each env stepped alone, one after
the other (interleaving them in one thread is slower, two models' data alternating in the
caches; and env 0 alone, the N = 1 figure, has other contacts than env 1, so its rate is not
that of two envs). The ratio to the N = 1 rate is recorded beside it.

Beside it, what two threads give this machine in the same run on the physics part of two envs'
steps alone (``_step_targets`` and ``_physics_step``, what a lane runs before the goals, info and
image; most of a fold step): two threads against one after the other, the two timings
alternated ``--repeats`` x 4 times (the machine's speed drifts within a run; the median ratio is
recorded, and the best).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from typing import Any

from cloth_eval.cli import run_cli

METHODS = ("single", "cloth_vector", "async", "subproc")
TARGET_RATIO = 1.8  # ClothVectorEnv, N = 2, 2 threads, against the single env (N = 1)
LONG_EPISODES = 10_000  # max_episode_steps: no resets inside the timed window
WARMUP_STEPS = 2  # first renders build the renderers


def _make(method: str, env_id: str, n: int) -> Any:
    """The N-env object of ``method``: a list of envs (``single``) or a vector env."""
    import gymnasium as gym

    import cloth_envs  # noqa: F401

    if method == "single":
        return [gym.make(env_id, max_episode_steps=LONG_EPISODES) for _ in range(n)]
    if method == "cloth_vector":
        from cloth_envs.vector import ClothVectorEnv

        return ClothVectorEnv(env_id, n, num_threads=min(n, 2), max_episode_steps=LONG_EPISODES)
    if method == "async":
        return gym.make_vec(f"cloth_envs:{env_id}", n, vectorization_mode="async",
                            vector_kwargs={"context": "forkserver"}, max_episode_steps=LONG_EPISODES)
    if method == "subproc":
        from stable_baselines3.common.env_util import make_vec_env
        from stable_baselines3.common.vec_env import SubprocVecEnv

        return make_vec_env(f"cloth_envs:{env_id}", n_envs=n, vec_env_cls=SubprocVecEnv,
                            env_kwargs={"max_episode_steps": LONG_EPISODES})
    raise ValueError(f"method must be one of {METHODS}, got {method!r}")


def _timed(step: Any, actions: Any) -> float:
    """Seconds of ``step(a)`` over ``actions`` after the first ``WARMUP_STEPS`` (which build renderers)."""
    for a in actions[:WARMUP_STEPS]:
        step(a)
    start = time.perf_counter()
    for a in actions[WARMUP_STEPS:]:
        step(a)
    return time.perf_counter() - start


def measure(method: str, env_id: str, n: int, total_steps: int) -> dict[str, float]:
    """Time ``total_steps`` env steps (at least 8 per env) of ``method`` with N envs."""
    import numpy as np
    from threadpoolctl import threadpool_limits

    rng = np.random.default_rng(0)
    vector_steps = max(8, math.ceil(total_steps / n))
    actions = rng.uniform(-1, 1, (WARMUP_STEPS + vector_steps, n, 6)).astype(np.float32)
    with threadpool_limits(1):
        envs = _make(method, env_id, n)
        if method == "single":  # each env alone, one after the other: the single-env rate of these seeds
            elapsed = 0.0
            for i, env in enumerate(envs):
                env.reset(seed=i)
                elapsed += _timed(lambda a, env=env, i=i: env.step(a[i]), actions)
                env.close()
        else:
            if method == "subproc":
                envs.seed(0)
                envs.reset()
            else:
                envs.reset(seed=0)
            elapsed = _timed(envs.step, actions)
            envs.close()
    return {"steps_per_s": n * vector_steps / elapsed, "env_steps": n * vector_steps, "seconds": elapsed}


def physics_scaling(env_id: str, steps: int, repeats: int) -> dict[str, float]:
    """Two envs' physics only (seeds 0 and 1, seeded random actions), in two threads against one
    after the other, alternated ``repeats`` times: ratios of the sequential to the threaded time."""
    import threading

    import gymnasium as gym
    import numpy as np
    from threadpoolctl import threadpool_limits

    import cloth_envs  # noqa: F401

    envs = [gym.make(env_id, max_episode_steps=LONG_EPISODES).unwrapped for _ in range(2)]
    for i, env in enumerate(envs):
        env.reset(seed=i)
    starts = [env.sim.get_state() for env in envs]
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 2, 6)).astype(np.float32)

    def physics(i: int) -> None:
        env = envs[i]
        env.sim.set_state(starts[i])
        for a in actions[:, i]:
            env._physics_step(env._step_targets(a))

    ratios = []
    with threadpool_limits(1):
        for _ in range(repeats):
            start = time.perf_counter()
            physics(0)
            physics(1)
            sequential = time.perf_counter() - start
            threads = [threading.Thread(target=physics, args=(i,)) for i in range(2)]
            start = time.perf_counter()
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            ratios.append(sequential / (time.perf_counter() - start))
    for env in envs:
        env.close()
    return {"median": float(np.median(ratios)), "best": float(max(ratios)), "repeats": repeats}


def _run(method: str, env_id: str, n: int, total_steps: int) -> dict[str, float]:
    """``measure`` (``physics_scaling`` for ``method="physics"``, ``n`` its repeats) in a fresh
    interpreter (a Pool worker is daemonic and may not start the async envs' own worker processes)."""
    out = subprocess.run([sys.executable, "-m", "benchmarks.perf_vector", "--measure", method, env_id, str(n),
                          str(total_steps)], capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"{method} {env_id} N={n} failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> None:
    from benchmarks import records

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", nargs="+", default=["ClothFold-v0", "ClothPlace-v0"])
    parser.add_argument("--sizes", nargs="+", type=int, default=[1, 2, 4, 8], help="values of N")
    parser.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    parser.add_argument("--steps", type=int, default=64, help="env steps timed per measurement (total over N)")
    parser.add_argument("--repeats", type=int, default=2, help="runs per configuration; the best is kept")
    records.add_json_argument(parser)
    parser.add_argument("--measure", nargs=4, metavar=("METHOD", "ENV", "N", "STEPS"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.measure:
        method, env_id, n, steps = args.measure
        if method == "physics":
            print(json.dumps(physics_scaling(env_id, int(steps), int(n))))
        else:
            print(json.dumps(measure(method, env_id, int(n), int(steps))))
        return
    for name, value in (("--steps", args.steps), ("--repeats", args.repeats), *(("--sizes", n) for n in args.sizes)):
        if value < 1:
            raise SystemExit(f"{name} must be >= 1, got {value}")

    record = records.Record("vector", packages=("gymnasium", "stable-baselines3"))
    print(f"load average at start: {os.getloadavg()} on {os.cpu_count()} cores (best of {args.repeats})")
    for env_id in args.envs:
        print(f"\n{env_id}: total env steps/s (ratio to the single-env rate of the same N envs: 'single')")
        print(f"{'N':>3s} " + " ".join(f"{m:>18s}" for m in args.methods))
        rates: dict[tuple[str, int], float] = {}
        for n in args.sizes:
            row = []
            for method in args.methods:
                best = max(_run(method, env_id, n, args.steps)["steps_per_s"] for _ in range(args.repeats))
                rates[method, n] = best
                config = {"env_id": env_id, "method": method, "num_envs": n,
                          "threads": min(n, 2) if method == "cloth_vector" else None}
                record.add("steps_per_s", best, "steps/s", config=config)
                base = rates.get(("single", n))
                row.append(f"{best:8.1f}" + (f" (x{best / base:4.2f})" if base else " " * 8))
            print(f"{n:3d} " + " ".join(f"{cell:>18s}" for cell in row))
        vec2, single2, single1 = (rates.get(k) for k in (("cloth_vector", 2), ("single", 2), ("single", 1)))
        if vec2 and single2:  # the target: the same two envs (seeds, actions) each stepped alone
            record.add("speedup_n2_2_threads", vec2 / single2, "x single env", target=TARGET_RATIO,
                       config={"env_id": env_id})
        if vec2 and single1:
            record.add("speedup_n2_vs_first_env", vec2 / single1, "x env seed 0 alone", config={"env_id": env_id})
        if 2 in args.sizes and "cloth_vector" in args.methods:  # what the physics alone gets from 2 threads
            ceiling = _run("physics", env_id, 4 * args.repeats, max(8, args.steps // 2))
            print(f"  physics alone (no goals, info or image), 2 threads against one after the other: "
                  f"x{ceiling['median']:.2f} median, x{ceiling['best']:.2f} best of {ceiling['repeats']}")
            for stat in ("median", "best"):
                record.add(f"physics_n2_2_threads_{stat}", ceiling[stat], "x one after the other",
                           config={"env_id": env_id})
    print(f"\nload average at end: {os.getloadavg()}")
    record.finish(args.json)


if __name__ == "__main__":
    sys.exit(run_cli(main))

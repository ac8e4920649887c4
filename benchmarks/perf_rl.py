"""Env steps/s during SB3 ``learn()``: PPO and SAC with 1 and 2 envs, the 2-env scaling, and the
update's share of the time.

    python -m benchmarks.perf rl [--env ClothFold-v0] [--image-size 128] [--steps 1024] \
        [--vec-env cloth|subproc] [--update-threads 1|n]

Each configuration runs in a fresh interpreter: the model is built from the suite's YAML
(``cloth_eval/hyperparams/<algo>.yml``; ``--image-size`` overrides its ``env_kwargs``), warmed
up (one PPO rollout and update; SAC past ``learning_starts`` so that gradient steps run), then
``--steps`` (PPO) or ``--sac-steps`` env steps of ``learn()`` are timed, and the time spent in
the algorithm's ``train()`` (the update) is reported as its share. The envs are those of
:func:`cloth_eval.rl.make_train_env` (``--vec-env``; ``subproc``: one env ``DummyVecEnv``, two
``SubprocVecEnv``; ``cloth``, the default: ``ClothSB3VecEnv`` with one thread per env). Torch uses
one thread, and (``--update-threads n``, the default) in each update as many as there are envs
(:func:`cloth_eval.rl.update_threads_callback`), as :func:`cloth_eval.rl.train` does by default.
Targets: 2-env scaling >= 1.8x; PPO >= 40 env steps/s with 2 envs at 128x128.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from cloth_eval.cli import run_cli
from cloth_eval.rl import VEC_ENVS

SCALING_TARGET = 1.8
PPO_TARGET = 40.0


def measure(algo: str, env_id: str, n_envs: int, image_size: int, steps: int, vec_env: str = "cloth",
            update_threads: int = 1) -> dict[str, float]:
    import torch

    from cloth_eval import rl

    torch.set_num_threads(1)
    callback = rl.update_threads_callback(update_threads) if update_threads > 1 else None
    run, hp = rl.split_hyperparams(rl.load_hyperparams(algo, env_id))
    venv = rl.make_train_env(env_id, n_envs, 0, {**run["env_kwargs"], "image_size": image_size}, vec_env=vec_env)
    update_s = [0.0]
    try:
        model = rl.algo_class(algo)(run["policy"], venv, seed=0, device="cpu", verbose=0, **hp)
        update = model.train

        def timed_update(*args, **kwargs):
            t = time.perf_counter()
            update(*args, **kwargs)
            update_s[0] += time.perf_counter() - t

        model.train = timed_update
        from stable_baselines3.common.logger import Logger

        model.set_logger(Logger(None, []))
        warm = hp["n_steps"] * n_envs if algo == "ppo" else hp["learning_starts"] + 8 * n_envs
        model.learn(warm, callback=callback)
        update_s[0] = 0.0
        start = time.perf_counter()
        model.learn(steps, reset_num_timesteps=False, callback=callback)
        elapsed = time.perf_counter() - start
        done = model.num_timesteps - warm
    finally:
        venv.close()
    return {"steps_per_s": done / elapsed, "steps": done, "seconds": elapsed, "update_share": update_s[0] / elapsed}


def _run(algo: str, env_id: str, n_envs: int, image_size: int, steps: int, vec_env: str,
         update_threads: int) -> dict[str, float]:
    """``measure`` in a fresh interpreter (a pool worker is daemonic and may not start env workers)."""
    cmd = [sys.executable, "-m", "benchmarks.perf_rl", "--measure", algo, env_id, str(n_envs), str(image_size),
           str(steps), vec_env, str(update_threads)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> None:
    from benchmarks import records

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="ClothFold-v0")
    parser.add_argument("--algos", nargs="+", default=["ppo", "sac"], choices=["ppo", "sac"])
    parser.add_argument("--image-size", type=int, default=128)
    parser.add_argument("--steps", type=int, default=1024, help="env steps timed per PPO configuration")
    parser.add_argument("--sac-steps", type=int, default=256,
                        help="env steps timed per SAC configuration (~2 steps/s at 128x128)")
    parser.add_argument("--vec-env", choices=VEC_ENVS, default="cloth", help="the training envs")
    parser.add_argument("--update-threads", choices=("1", "n"), default="n",
                        help="torch threads in each update: one, or as many as envs (n)")
    records.add_json_argument(parser)
    parser.add_argument("--measure", nargs=7, metavar=("ALGO", "ENV", "N", "SIZE", "STEPS", "VEC", "THREADS"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.measure:
        algo, env_id, n, size, steps, vec_env, threads = args.measure
        print(json.dumps(measure(algo, env_id, int(n), int(size), int(steps), vec_env, int(threads))))
        return
    if min(args.steps, args.sac_steps) < 1 or args.image_size < 36:
        raise SystemExit("--steps and --sac-steps must be >= 1 and --image-size >= 36 (NatureCNN's smallest input)")
    record = records.Record("rl", packages=("stable-baselines3", "torch"))
    print(f"load average at start: {os.getloadavg()} on {os.cpu_count()} cores; {args.env}, "
          f"{args.image_size}x{args.image_size}, {args.vec_env} envs, update threads {args.update_threads}")
    for algo in args.algos:
        rates = {}
        for n in (1, 2):
            threads = n if args.update_threads == "n" else 1
            r = _run(algo, args.env, n, args.image_size, args.steps if algo == "ppo" else args.sac_steps,
                     args.vec_env, threads)
            rates[n] = r["steps_per_s"]
            target = PPO_TARGET if (algo == "ppo" and n == 2) else None
            where = dict(algo=algo, env_id=args.env, image=f"{args.image_size}x{args.image_size}",
                         vec_env=args.vec_env, update_threads=threads)
            fig = record.add("env_steps_per_s", r["steps_per_s"], "steps/s", target, n_envs=n, **where)
            record.add("update_share", 100 * r["update_share"], "% of the time", None, False, n_envs=n, **where)
            print(f"{algo} {n} env(s): {r['steps_per_s']:6.1f} env steps/s ({r['steps']} steps in "
                  f"{r['seconds']:.1f} s), update {100 * r['update_share']:.0f}% of the time"
                  f"{'' if target is None else f', ratio to target {fig.ratio:.2f}'}")
        where = dict(algo=algo, env_id=args.env, image=f"{args.image_size}x{args.image_size}", vec_env=args.vec_env,
                     update_threads=args.update_threads)
        fig = record.add("scaling_2_envs", rates[2] / rates[1], "x one env", SCALING_TARGET, **where)
        print(f"{algo} 2-env scaling: x{fig.value:.2f} (ratio to target {fig.ratio:.2f})")
    print(f"load average at end: {os.getloadavg()}")
    record.finish(args.json)


if __name__ == "__main__":
    sys.exit(run_cli(main))

"""Train an SB3 baseline (PPO or SAC) on a cloth task's pixels; resumable.

The ``cloth-train`` command (installed by ``pip install -e .``); ``python -m scripts.train_rl`` runs the
same from the repository.

    python -m scripts.train_rl --algo ppo --env ClothFold-v0 [--seed 0] [--timesteps N] [--resume] \
        [--out outputs/rl/ppo/ClothFold-v0/seed0] [--hyperparams cloth_eval/hyperparams/ppo.yml]
    python -m scripts.train_rl --algo ppo --env all        # every registered task, one after another
    python -m scripts.train_rl --plot docs/rl_learning_curves.png   # learning curves of outputs/rl

Hyperparameters: ``cloth_eval/hyperparams/<algo>.yml`` (rl-baselines3-zoo format, keyed by env id).
The run folder gets checkpoints (the newest ``--keep-checkpoints``), ``best_model.zip`` /
``final_model.zip``, ``eval.csv`` (validation return, normalized performance and success over
training, one row per policy update at most), TensorBoard events and ``config.json``; see
:mod:`cloth_eval.rl`. The last line names the steps and wall time of this process and the step
count reached. Score a run like every other method:
``python -m scripts.evaluate_servo --method ppo --model outputs/rl/ppo/ClothFold-v0/seed0``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Sequence

from cloth_eval.rl import KEEP_CHECKPOINTS, VEC_ENVS, run_line, train
from cloth_eval.rl_models import ALGOS


def main(argv: Sequence[str] | None = None) -> int:
    import cloth_envs

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--algo", choices=ALGOS, default=None)
    p.add_argument("--plot", default=None, help="write the learning curves of --root's runs to this PNG and exit")
    p.add_argument("--root", default="outputs/rl", help="runs root for the default --out and --plot")
    p.add_argument("--env", default="ClothFold-v0", help="an env id, or 'all'")
    p.add_argument("--seed", type=int, default=0, help="run seed (torch, SB3, the training envs' seeds)")
    p.add_argument("--timesteps", type=int, default=None, help="override the YAML's n_timesteps")
    p.add_argument("--n-envs", type=int, default=None, help="override the YAML's n_envs")
    p.add_argument("--hyperparams", default=None, help="YAML file (default: the suite's for --algo)")
    p.add_argument("--out", default=None, help="run folder (default outputs/rl/<algo>/<env>/seed<k>)")
    p.add_argument("--resume", action="store_true", help="continue from the run folder's newest checkpoint")
    p.add_argument("--keep-checkpoints", type=int, default=KEEP_CHECKPOINTS,
                   help="how many checkpoints the run folder keeps (the newest; >= 1)")
    p.add_argument("--torch-threads", type=int, default=1, help="torch threads while the envs step")
    p.add_argument("--update-threads", type=int, default=None, help="torch threads in each update (default: n_envs)")
    p.add_argument("--vec-env", choices=VEC_ENVS, default="cloth",
                   help="the training envs: threads of this process (cloth) or worker processes (subproc)")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.plot:
        from cloth_eval.plots import learning_curves

        print(f"wrote {learning_curves(a.root, cloth_envs.task_ids(), ALGOS, a.plot)}")
        return 0
    if a.algo is None:
        p.error("--algo is required (unless --plot)")
    envs = cloth_envs.task_ids() if a.env == "all" else [a.env]
    if a.out and len(envs) > 1:
        p.error("--out names one run folder; leave it out with --env all")
    for env_id in envs:
        out = Path(a.out) if a.out else Path(a.root) / a.algo / env_id / f"seed{a.seed}"
        cfg = train(a.algo, env_id, out, total_timesteps=a.timesteps, seed=a.seed, n_envs=a.n_envs,
                    hyperparams=a.hyperparams, resume=a.resume, torch_threads=a.torch_threads,
                    progress=not a.quiet, vec_env=a.vec_env,
                    update_threads=a.update_threads, keep_checkpoints=a.keep_checkpoints)
        print(f"{run_line(cfg)} -> {out}")
    return 0


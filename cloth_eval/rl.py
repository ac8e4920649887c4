"""Reinforcement-learning baselines: SB3 PPO / SAC on the cloth tasks' pixels.

    from cloth_eval.rl import train
    run = train("ppo", "ClothFold-v0", out="outputs/rl/ppo/ClothFold-v0/seed0")   # resumable

Hyperparameters come from one YAML file per algorithm (``cloth_eval/hyperparams/ppo.yml``,
``sac.yml``) in rl-baselines3-zoo's format: one key per env id (YAML anchors for the shared
defaults) with ``n_envs``, ``n_timesteps``, ``policy``, ``env_kwargs``, ``frame_stack`` and the
algorithm's own arguments. The same file drives the zoo:
``python -m rl_zoo3.train --algo ppo --env ClothFold-v0 --gym-packages cloth_envs -conf
cloth_eval/hyperparams/ppo.yml``.

A run folder holds ``config.json`` (the settings, versions, the model files' SHA-256, the steps
and wall time of the last process and of all), ``checkpoints/`` (the newest
:data:`KEEP_CHECKPOINTS`), ``best_model.zip`` (best validation normalized performance),
``final_model.zip``, ``eval.csv`` (the learning curve: return, normalized performance and
success on the validation seeds at each evaluation, at most one per policy update),
``progress-<step>.csv`` (SB3's training log) and TensorBoard events. ``train(..., resume=True)``
continues from the newest checkpoint.
SAC checkpoints leave out the replay buffer (about 0.5 GB of images at the default size), so a
resumed SAC run refills it.

Trained models load without unpickling through :mod:`cloth_eval.rl_models`.
"""

from __future__ import annotations

import copy
import json
import os
import time
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from cloth_envs.validation import check_int

from cloth_eval.envs import gym_id, task_name

from cloth_eval.episodes import evaluate
from cloth_eval.reports import file_sha256, write_json
from cloth_eval.rl_augment import resolve_policy_kwargs
from cloth_eval.rl_models import RUN_FORMAT, ModelPolicy, algo_class, eval_rows, load_model
from cloth_eval.seeds import RL_EVAL_SEEDS, rl_train_seed

HYPERPARAMS_DIR = Path(__file__).parent / "hyperparams"
ZOO_ONLY_KEYS = ("n_envs", "n_timesteps", "policy", "env_kwargs", "frame_stack", "normalize", "env_wrapper",
                 "vec_env_wrapper", "callback")


def hyperparams_path(algo: str) -> Path:
    algo_class(algo)
    return HYPERPARAMS_DIR / f"{algo}.yml"


def load_hyperparams(algo: str, env_id: str, path: str | os.PathLike | None = None) -> dict[str, Any]:
    """The zoo-format entry of ``env_id`` in ``path`` (default: the suite's file for ``algo``).

    A registered cloth task without an entry of its own (a new task, ``docs/add_task.md``) gets the
    file's ``default`` entry; rl-baselines3-zoo itself reads only the task's own key. A
    ``"module:Id"`` env id imports ``module`` first, as ``gym.make`` does (it registers the task).
    """
    import importlib

    import yaml

    import cloth_envs

    path = Path(path) if path is not None else hyperparams_path(algo)
    table = yaml.safe_load(path.read_text())
    key = task_name(env_id)
    if key not in table:
        known = sorted(k for k in table if "-v" in k)
        if ":" in env_id:
            importlib.import_module(env_id.split(":")[0])
        if key not in cloth_envs.TASKS:
            raise ValueError(f"{path} has no entry for {key!r}, which is not a registered cloth task (those get "
                             f"the 'default' entry); it has {known}")
        if "default" not in table:
            raise ValueError(f"{path} has no entry for {key!r} and no 'default' entry; it has {known}")
        key = "default"
    hp = copy.deepcopy(dict(table[key]))
    if hp.get("normalize"):
        raise ValueError(f"{path}: {key}: normalize must be false (the policies scale images themselves)")
    for k in ("env_wrapper", "vec_env_wrapper", "callback"):
        if k in hp:
            raise ValueError(f"{path}: {key}: {k} is not supported by cloth_eval.rl.train; use env_kwargs")
    if isinstance(hp.get("policy_kwargs"), str):
        raise ValueError(f"{path}: {key}: write policy_kwargs as a YAML mapping, not a Python string")
    return hp


def split_hyperparams(hp: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """A zoo entry split into the run's settings (``n_envs``, ``n_timesteps``, ``policy``,
    ``env_kwargs``, ``frame_stack``) and the algorithm's constructor arguments (the rest)."""
    algo_kwargs = dict(hp)
    run = {"n_envs": int(algo_kwargs.pop("n_envs", 1)), "n_timesteps": algo_kwargs.pop("n_timesteps", None),
           "policy": algo_kwargs.pop("policy"), "env_kwargs": dict(algo_kwargs.pop("env_kwargs", {}) or {}),
           "frame_stack": int(algo_kwargs.pop("frame_stack", 1) or 1)}
    algo_kwargs.pop("normalize", None)  # load_hyperparams refuses a true one
    return run, algo_kwargs


# --------------------------------------------------------------------------------------------
# training
# --------------------------------------------------------------------------------------------
def evaluate_model(model: Any, env_id: str, seeds: Sequence[int], env_kwargs: Mapping[str, Any],
                   frame_stack: int = 1) -> dict[str, Any]:
    """Score ``model`` on ``seeds`` with :func:`cloth_eval.episodes.evaluate` (one env, in process)."""
    # the training envs' observation: the env default ("rgb") unless env_kwargs say otherwise
    return evaluate(env_id, seeds=seeds, policy=ModelPolicy(model, frame_stack),
                    env_kwargs={"obs_mode": "rgb", **env_kwargs},
                    progress=False)


def update_threads_callback(threads: int, rollout_threads: int = 1):
    """An SB3 callback: torch runs ``threads`` threads in each update (``train()``) and
    ``rollout_threads`` while the envs step, so that the update has the cores to itself and the
    rollout leaves them to the envs."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    if int(threads) < 1 or int(rollout_threads) < 1:
        raise ValueError(f"torch threads must be >= 1, got {threads} (update) and {rollout_threads} (rollout)")

    class UpdateThreads(BaseCallback):
        def _on_training_start(self) -> None:
            torch.set_num_threads(int(rollout_threads))

        def _on_rollout_end(self) -> None:
            torch.set_num_threads(int(threads))

        def _on_rollout_start(self) -> None:
            torch.set_num_threads(int(rollout_threads))

        def _on_step(self) -> bool:
            return True

    return UpdateThreads()


KEEP_CHECKPOINTS = 2
"""How many checkpoints a run folder keeps (the newest; :func:`train`'s ``keep_checkpoints``, an
integer >= 1): a resume needs only the newest."""


def _chunk(model: Any) -> int:
    """The env steps between two policy updates of ``model`` (PPO: its rollout, ``n_steps * n_envs``)."""
    if hasattr(model, "n_steps"):
        return int(model.n_steps) * int(model.n_envs)
    freq = getattr(model, "train_freq", None)
    unit = getattr(getattr(freq, "unit", None), "value", "step")
    return int(model.n_envs) * (int(freq.frequency) if freq is not None and unit == "step" else 1)


def planned_steps(model: Any, remaining: int) -> int:
    """The env steps ``model.learn(remaining, reset_num_timesteps=False)`` takes: whole rollouts
    (PPO) or whole vector steps (SAC), so at least ``remaining``."""
    chunk = _chunk(model)
    return -(-max(int(remaining), 0) // chunk) * chunk


def _checkpoints(out: Path) -> list[tuple[int, Path]]:
    found = []
    for p in (out / "checkpoints").glob("model_*_steps.zip"):
        try:
            found.append((int(p.stem.split("_")[1]), p))
        except ValueError:
            continue
    return sorted(found)


def _run_callback(out: Path, env_id: str, env_kwargs: Mapping[str, Any], frame_stack: int,
                  eval_seeds: Sequence[int], eval_freq: int, checkpoint_freq: int, keep_checkpoints: int,
                  start: int, on_checkpoint: Any = None):
    from stable_baselines3.common.callbacks import BaseCallback

    class RunCallback(BaseCallback):
        """At each rollout's start (after the previous policy update) and at the end of training:
        every ``eval_freq`` env steps the validation return, normalized performance and success
        to the logger (TensorBoard + CSV) and ``eval.csv``, keeping ``best_model.zip``, but only
        where the policy changed since the last evaluation (one row per policy); every
        ``checkpoint_freq`` steps, and at the end, ``checkpoints/model_<step>_steps.zip``, keeping
        the newest ``keep_checkpoints``. A resume drops the rows after its checkpoint (an
        abandoned continuation's)."""

        def __init__(self) -> None:
            super().__init__()
            path = out / "eval.csv"
            rows = eval_rows(path)
            kept = [r for r in rows if int(r[0]) <= start]
            if len(kept) < len(rows):
                path.write_text("".join(line + "\n" for line in path.read_text().splitlines()[:1 + len(kept)]))
            self.best = max((float(r[2]) for r in kept), default=-np.inf)
            self.last_eval = int(kept[-1][0]) if kept else 0
            self.eval_updates: int | None = None  # the policy's update count at the last evaluation
            self.last_ckpt = start

        def _on_rollout_start(self) -> None:
            self.at_update(end=False)

        def _on_training_end(self) -> None:
            self.at_update(end=True)

        def _on_step(self) -> bool:
            return True

        def at_update(self, end: bool) -> None:
            step, updates = self.num_timesteps, int(getattr(self.model, "_n_updates", 0))
            if step // eval_freq > self.last_eval // eval_freq and updates != self.eval_updates:
                self.last_eval, self.eval_updates = step, updates
                self.run(step)
            if step > self.last_ckpt and (end or step // checkpoint_freq > self.last_ckpt // checkpoint_freq):
                self.last_ckpt = step
                (out / "checkpoints").mkdir(exist_ok=True)
                self.model.save(out / "checkpoints" / f"model_{step}_steps.zip")
                for _, old in _checkpoints(out)[:-keep_checkpoints]:
                    old.unlink()
                if on_checkpoint is not None:
                    on_checkpoint(step)

        def run(self, step: int) -> None:
            t0 = time.perf_counter()
            s = evaluate_model(self.model, env_id, eval_seeds, env_kwargs, frame_stack)
            self.logger.record("eval/mean_return", s["mean_return"])
            self.logger.record("eval/normalized_performance", s["mean_normalized_performance"])
            self.logger.record("eval/is_success", s["success_rate"])
            self.logger.dump(step)
            path = out / "eval.csv"
            new = not path.is_file()
            with open(path, "a") as fh:
                if new:
                    fh.write("timesteps,mean_return,mean_normalized_performance,success_rate,wall_s\n")
                fh.write(f"{step},{s['mean_return']:.6g},{s['mean_normalized_performance']:.6g},"
                         f"{s['success_rate']:.6g},{time.perf_counter() - t0:.2f}\n")
            if s["mean_normalized_performance"] > self.best:
                self.best = s["mean_normalized_performance"]
                self.model.save(out / "best_model.zip")

    return RunCallback()


def progress_callback(start: int, steps: int, label: str = ""):
    """An SB3 callback: a tqdm bar (stderr) over the ``steps`` env steps of this process, from
    ``start`` to ``start + steps``, with this process's time."""
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm import tqdm

    class Progress(BaseCallback):
        def _on_training_start(self) -> None:
            self.bar = tqdm(total=int(steps), unit="step",
                            desc=f"{label}steps {start:,} -> {start + steps:,}".strip())

        def _on_step(self) -> bool:
            self.bar.update(self.training_env.num_envs)
            return True

        def _on_training_end(self) -> None:
            self.bar.close()

    return Progress()


def _latest_checkpoint(out: Path) -> tuple[Path, int] | None:
    found = _checkpoints(out)
    if not found:
        return None
    steps, path = found[-1]
    return path, steps


def run_line(cfg: Mapping[str, Any]) -> str:
    """The line of a finished :func:`train`: the steps trained in this process, their wall time,
    and the step count reached (of the budget)."""
    last = cfg["last_run"]
    return (f"{cfg['algo']} {cfg['env_id']}: {last['steps']:,} steps in {last['wall_s']:.0f} s, "
            f"from step {last['from_timesteps']:,} to {last['to_timesteps']:,} "
            f"(budget {cfg['total_timesteps']:,})")


VEC_ENVS = ("subproc", "cloth")
"""Training vector envs of :func:`make_train_env`."""


def make_train_env(env_id: str, n_envs: int, seed: int, env_kwargs: Mapping[str, Any], frame_stack: int = 1,
                   vec_env: str = "cloth"):
    """The training VecEnv, env ``i`` seeded with ``rl_train_seed(seed, i)``.

    ``vec_env="cloth"``: the envs in this process, their physics and renders in one thread each
    (:class:`cloth_envs.sb3_vec.ClothSB3VecEnv`) under SB3's ``VecMonitor``; ``"subproc"``: SB3's
    ``make_vec_env`` over ``cloth_envs:<id>`` (resolvable in any worker), ``SubprocVecEnv`` with the
    forkserver start method for ``n_envs > 1`` (no fork of a process that has rendered)."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecFrameStack, VecMonitor

    if vec_env not in VEC_ENVS:
        raise ValueError(f"vec_env must be one of {VEC_ENVS}, got {vec_env!r}")
    if vec_env == "cloth":
        from cloth_envs.sb3_vec import ClothSB3VecEnv

        venv = VecMonitor(ClothSB3VecEnv(task_name(env_id), n_envs, num_threads=n_envs, **dict(env_kwargs)))
        venv.seed(rl_train_seed(seed))
        return VecFrameStack(venv, frame_stack) if frame_stack > 1 else venv
    kw: dict[str, Any] = {"vec_env_cls": DummyVecEnv}
    if n_envs > 1:
        kw = {"vec_env_cls": SubprocVecEnv, "vec_env_kwargs": {"start_method": "forkserver"}}
    venv = make_vec_env(gym_id(env_id), n_envs=n_envs, seed=rl_train_seed(seed), env_kwargs=dict(env_kwargs), **kw)
    if frame_stack > 1:
        venv = VecFrameStack(venv, frame_stack)
    return venv


def train(algo: str, env_id: str, out: str | os.PathLike, *, total_timesteps: int | None = None, seed: int = 0,
          n_envs: int | None = None, hyperparams: str | os.PathLike | None = None, resume: bool = False,
          eval_seeds: Sequence[int] = RL_EVAL_SEEDS, eval_freq: int | None = None,
          checkpoint_freq: int | None = None, torch_threads: int = 1, progress: bool = True,
          overrides: Mapping[str, Any] | None = None, vec_env: str = "cloth",
          update_threads: int | None = None, keep_checkpoints: int = KEEP_CHECKPOINTS) -> dict[str, Any]:
    """Train ``algo`` on ``env_id`` into the run folder ``out``; returns the run's config.

    ``total_timesteps`` / ``n_envs`` override the YAML's ``n_timesteps`` / ``n_envs``;
    ``overrides``: further algorithm arguments (e.g. ``{"n_steps": 64}`` for a smoke test).
    ``resume``: continue from the newest checkpoint in ``out`` (the same settings are required).
    ``vec_env``: the training envs' vector env (:data:`VEC_ENVS`, :func:`make_train_env`);
    ``torch_threads``: torch's threads while the envs step; ``update_threads``: in each update
    (:func:`update_threads_callback`; None: one per env). Neither changes the envs' transitions; a
    resume may change them (they are kept in ``config.json``'s ``speed``).

    Evaluations (every ``eval_freq`` env steps, default 1/10 of the budget) and checkpoints (every
    ``checkpoint_freq``, default ``eval_freq``, and at the end; the newest ``keep_checkpoints``
    kept, :data:`KEEP_CHECKPOINTS`) happen after a policy update, at most one evaluation per
    update. PPO trains whole rollouts (:func:`planned_steps`), so a run may end past the budget.
    The config's ``last_run`` holds this process's steps (``from_timesteps`` -> ``to_timesteps``)
    and wall time; ``num_timesteps`` the steps reached, ``train_wall_s`` and ``train_cpu_s`` the
    wall and CPU time (all threads of the process) of all of them (every process of the run, as of
    its newest checkpoint).
    """
    import stable_baselines3
    import torch
    from stable_baselines3.common.logger import CSVOutputFormat, Logger, TensorBoardOutputFormat

    import cloth_envs  # noqa: F401

    torch.set_num_threads(int(torch_threads))
    run, hp = split_hyperparams({**load_hyperparams(algo, env_id, hyperparams), **dict(overrides or {})})
    n_envs = int(n_envs or run["n_envs"])
    total = int(total_timesteps or run["n_timesteps"])
    policy, env_kwargs, frame_stack = run["policy"], run["env_kwargs"], run["frame_stack"]
    eval_freq = int(eval_freq or max(total // 10, 1))
    checkpoint_freq = int(checkpoint_freq or eval_freq)
    keep_checkpoints = check_int("keep_checkpoints", keep_checkpoints, minimum=1)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    settings = {"format": RUN_FORMAT, "algo": algo, "env_id": task_name(env_id), "policy": policy,
                "hyperparams": hp, "env_kwargs": env_kwargs, "frame_stack": frame_stack, "n_envs": n_envs,
                "total_timesteps": total, "seed": int(seed),
                "train_env_seeds": [rl_train_seed(seed, i) for i in range(n_envs)],
                "eval_seeds": [int(s) for s in eval_seeds], "eval_freq": eval_freq}
    cfg_path = out / "config.json"
    wall_before = cpu_before = 0.0
    if cfg_path.is_file():
        old = json.loads(cfg_path.read_text())
        fixed = [k for k in settings if k not in ("total_timesteps", "eval_freq")]  # a resume may extend the budget
        same = {k: old.get(k) for k in fixed} == {k: v for k, v in json.loads(json.dumps(settings)).items()
                                                   if k in fixed}
        if not resume:
            raise FileExistsError(f"{out} holds a run already; pass resume=True (--resume) or another folder")
        if not same:
            raise ValueError(f"{out}: the settings differ from the run there; resume needs the same settings "
                             "(or use another folder)")
        wall_before = float(old.get("train_wall_s", 0.0))
        cpu_before = float(old.get("train_cpu_s", 0.0))
    update_threads_n = int(update_threads or n_envs)
    settings["speed"] = {"vec_env": vec_env, "torch_threads": int(torch_threads), "update_threads": update_threads_n}
    venv = make_train_env(env_id, n_envs, seed, env_kwargs, frame_stack, vec_env)
    cls = algo_class(algo)
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        ckpt = _latest_checkpoint(out) if resume else None
        done = 0
        if ckpt is not None:
            model = load_model(ckpt[0], env=venv, check=False).model
            done = model.num_timesteps
        else:
            model = cls(policy, venv, seed=int(seed), verbose=0, device="cpu",
                        **{**hp, "policy_kwargs": resolve_policy_kwargs(hp.get("policy_kwargs"))})
        settings["model_observation_shape"] = list(model.observation_space.shape)
        settings["action_space"] = {"low": float(venv.action_space.low.min()),
                                    "high": float(venv.action_space.high.max()),
                                    "dim": int(venv.action_space.shape[0])}
        settings["versions"] = {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__}

        def record(step: int) -> None:  # at the start and at each checkpoint: a resume continues from it
            settings["num_timesteps"] = int(step)
            settings["train_wall_s"] = round(wall_before + time.perf_counter() - t0, 1)
            settings["train_cpu_s"] = round(cpu_before + time.process_time() - c0, 1)
            settings["last_run"] = {"from_timesteps": int(done), "to_timesteps": int(step), "steps": int(step - done),
                                    "wall_s": round(time.perf_counter() - t0, 1)}
            write_json(cfg_path, settings)

        record(done)
        formats = [CSVOutputFormat(str(out / f"progress-{done}.csv")), TensorBoardOutputFormat(str(out / "tb"))]
        model.set_logger(Logger(str(out), formats))
        steps = planned_steps(model, total - done)
        callbacks = [_run_callback(out, env_id, env_kwargs, frame_stack, eval_seeds, eval_freq, checkpoint_freq,
                                   keep_checkpoints, done, record),
                     update_threads_callback(update_threads_n, torch_threads)]
        if progress:
            callbacks.append(progress_callback(done, steps, f"{algo} {task_name(env_id)}: "))
        if steps > 0:
            model.learn(steps, callback=callbacks, reset_num_timesteps=done == 0)
        model.save(out / "final_model.zip")
        if not (out / "best_model.zip").is_file():
            model.save(out / "best_model.zip")
    finally:
        venv.close()
    record(model.num_timesteps)
    settings["sha256"] = {n: file_sha256(out / n) for n in ("best_model.zip", "final_model.zip")}
    write_json(cfg_path, settings)
    return settings

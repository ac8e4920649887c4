"""Trained SB3 models: run folders, loading without unpickling, and the registry's model policy.

Models are loaded without unpickling (:func:`load_model`): the entries SB3 stores with
cloudpickle (policy class, spaces, schedules, episode buffers) are rebuilt from ``config.json``,
and the weights go through ``torch.load(weights_only=True)``. Training lives in :mod:`cloth_eval.rl`.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections import deque
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from cloth_eval.envs import task_name
from cloth_eval.reports import file_sha256, write_json

RUN_FORMAT = "cloth_servo_suite.rl_run/1"
ALGOS = ("ppo", "sac")


def algo_class(algo: str):
    import stable_baselines3 as sb3

    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    return {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]


def _run_dir(path: str | os.PathLike) -> Path:
    p = Path(path)
    if p.suffix != ".zip":
        return p
    return p.parent.parent if p.parent.name == "checkpoints" else p.parent


def run_config(path: str | os.PathLike) -> dict[str, Any]:
    """``config.json`` of a run folder (or of the folder holding a model .zip)."""
    cfg_path = _run_dir(path) / "config.json"
    if not cfg_path.is_file():
        raise FileNotFoundError(f"no config.json in {cfg_path.parent}: not a run folder of cloth_eval.rl.train")
    cfg = json.loads(cfg_path.read_text())
    if cfg.get("format") != RUN_FORMAT:
        raise ValueError(f"{cfg_path}: format {cfg.get('format')!r}, expected {RUN_FORMAT!r}")
    return cfg


def _model_file(path: str | os.PathLike) -> Path:
    p = Path(path)
    if p.suffix == ".zip":
        return p
    for name in ("best_model.zip", "final_model.zip"):
        if (p / name).is_file():
            return p / name
    raise FileNotFoundError(f"no best_model.zip or final_model.zip in {p}")


def _constant(value: float):
    from stable_baselines3.common.utils import ConstantSchedule

    return ConstantSchedule(float(value))


def load_model(path: str | os.PathLike, env: Any = None, *, check: bool = True):
    """Load a trained model of a run folder (``best_model.zip``, else ``final_model.zip``) or a
    checkpoint .zip without unpickling anything; ``check``: the file's SHA-256 must match
    ``config.json`` (checkpoints are not listed and are not checked)."""
    import gymnasium as gym

    file = _model_file(path)
    cfg = run_config(file)
    if check and file.name in cfg.get("sha256", {}) and file_sha256(file) != cfg["sha256"][file.name]:
        raise ValueError(f"{file}: SHA-256 differs from config.json: the model file changed after training")
    cls = algo_class(cfg["algo"])
    with zipfile.ZipFile(file) as zf:
        stored = json.loads(zf.read("data").decode())
    hp = cfg["hyperparams"]
    obs_space = gym.spaces.Box(0, 255, tuple(cfg["model_observation_shape"]), np.uint8)
    act = cfg["action_space"]
    act_space = gym.spaces.Box(np.float32(act["low"]), np.float32(act["high"]), (act["dim"],), np.float32)
    known = {
        "policy_class": cls.policy_aliases[cfg["policy"]],
        "observation_space": obs_space,
        "action_space": act_space,
        "lr_schedule": _constant(hp.get("learning_rate", 3e-4)),
        "learning_rate": float(hp.get("learning_rate", 3e-4)),
        "clip_range": _constant(hp.get("clip_range", 0.2)),
        "clip_range_vf": None if hp.get("clip_range_vf") is None else _constant(hp["clip_range_vf"]),
        "train_freq": int(hp.get("train_freq", 1)),  # SAC: SB3 turns an int into TrainFreq(n, "step")
        "ep_info_buffer": deque(maxlen=100),
        "ep_success_buffer": deque(maxlen=100),
    }
    custom = {}  # every other pickled entry (last observations, buffer classes) is left to SB3's default
    for key, item in stored.items():
        if isinstance(item, dict) and ":serialized:" in item:
            custom[key] = known.get(key)
    return cls.load(file, env=env, device="cpu", custom_objects=custom)


def export_model(run: str | os.PathLike, dest: str | os.PathLike) -> Path:
    """Copy run folder ``run``'s model into ``dest`` for inference: ``best_model.zip`` (else
    ``final_model.zip``) saved again without the optimizers' state (a resumed training cannot
    start from it), beside the run's ``config.json`` with that file's
    SHA-256 (and the source file's, ``source_sha256``) and ``eval.csv``. ``dest`` then loads like a
    run folder. A ``dest`` already exported from the same source file is left as it is (saving
    again would give other bytes: the zip's timestamps). Returns the model's path."""
    import shutil

    run, dest = _run_dir(run), Path(dest)
    source = _model_file(run)
    out = dest / "best_model.zip"
    source_sha = file_sha256(source)
    if out.is_file() and (dest / "config.json").is_file():
        done = json.loads((dest / "config.json").read_text())
        if done.get("source_sha256") == source_sha and done.get("sha256", {}).get(out.name) == file_sha256(out):
            return out
    cfg = run_config(run)
    model = load_model(source)
    for name in model._get_torch_save_params()[0]:
        if name.split(".")[-1].endswith("optimizer"):
            owner = model
            for part in name.split("."):
                owner = getattr(owner, part)
            owner.state.clear()  # Adam's moments: training state only
    dest.mkdir(parents=True, exist_ok=True)
    model.save(out)
    cfg["sha256"] = {out.name: file_sha256(out)}
    cfg["exported_from"] = source.name
    cfg["source_sha256"] = source_sha
    write_json(dest / "config.json", cfg)
    if (run / "eval.csv").is_file():
        shutil.copy2(run / "eval.csv", dest / "eval.csv")
    return out


class ModelPolicy:
    """A trained SB3 model behind the registry's predict interface, with the run's frame stack."""

    def __init__(self, model: Any, frame_stack: int = 1, deterministic: bool = True) -> None:
        self.model = model
        self.frame_stack = int(frame_stack)
        self.deterministic = bool(deterministic)
        self._stack: np.ndarray | None = None

    @classmethod
    def load(cls, path: str | os.PathLike, env: Any = None, algo: str | None = None,
             deterministic: bool = True) -> "ModelPolicy":
        cfg = run_config(path)
        if algo is not None and cfg["algo"] != algo:
            raise ValueError(f"{path} is a {cfg['algo']} run, not {algo}")
        if env is not None and env.spec is not None and task_name(env.spec.id) != task_name(cfg["env_id"]):
            raise ValueError(f"{path} was trained on {cfg['env_id']}, not {env.spec.id}")
        return cls(load_model(path), cfg.get("frame_stack", 1), deterministic)

    def start_episode(self, env: Any, seed: int, info: Mapping[str, Any] | None = None) -> None:
        self._stack = None

    def _stacked(self, obs: np.ndarray) -> np.ndarray:
        if self.frame_stack == 1:
            return obs
        c = obs.shape[-1]
        if self._stack is None:  # as VecFrameStack after a reset: zeros, newest frame last
            self._stack = np.zeros(obs.shape[:-1] + (c * self.frame_stack,), obs.dtype)
        self._stack = np.roll(self._stack, -c, axis=-1)
        self._stack[..., -c:] = obs
        return self._stack

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if isinstance(observation, Mapping):
            observation = observation["image"]
        obs = np.asarray(observation)
        if obs.ndim == 3:
            obs = self._stacked(obs)
        action, state = self.model.predict(obs, state=state, episode_start=episode_start,
                                           deterministic=self.deterministic)
        return np.asarray(action, np.float32), state

"""Record demonstrations (images, gripper configurations r_t, actions, metrics) into a Minari dataset.

    python -m scripts.collect_demos --env ClothFold-v0 --source expert --seeds 0-19 \
        --out outputs/datasets [--dataset-id cloth/fold-expert-s0-19-v0] [--noise 0.02] [--max-steps N]

Sources (the paper's configurations "collected by human tele-operation or generated randomly"):

* ``expert``: the privileged scripted expert's path plus a smooth exploration offset (an AR(1) /
  Ornstein-Uhlenbeck process, std ``--noise`` metres per gripper coordinate, correlation time
  ``--noise-tau`` steps; ``--noise 0`` gives the clean expert; see :class:`CollectionPolicy`).
  This is the default for dictionary data: the expert path visits the configurations between the
  start and the goal, and the offset makes the recorded (Δs, Δr) cover directions around it
  instead of one line per episode.
* ``random``: smooth random motion only (the same AR(1) process, std ``--random-std``).
* ``both``: one episode of each per seed.

The noise is seeded from (seed, source), so a dataset is reproducible. The dataset goes to
``<out>/<dataset-id>`` (``MINARI_DATASETS_PATH`` is pointed at ``--out`` while writing; nothing
is written under the home directory). Format: see :mod:`scripts.common`.

Storage: Minari's HDF5 format (needs ``h5py``, i.e. ``minari[hdf5]``), images raw (the JPEG
encoding of image spaces is turned off where this Minari offers it). Episodes are recorded here
into Minari ``EpisodeBuffer`` objects through a ``StepDataCallback`` subclass and written with
``minari.create_dataset_from_buffers``, then appended one by one: ``minari.DataCollector`` would
do the same but needs jax (``minari[create]``) for one tree_map.
"""

from __future__ import annotations

import argparse
import inspect
import json
import shutil
import sys
import time
import warnings
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from scripts.common import (
    DATASET_FORMAT,
    DEFAULT_DATASETS,
    INFO_KEYS,
    SOURCES,
    SmoothNoise,
    control_rate_of,
    datasets_root,
    image_digest,
    make_env,
    parse_seeds,
    single_thread,
    task_name,
)


class _NominalView:
    """What :class:`cloth_envs.experts.ScriptedExpert` reads from an env, with the gripper position
    replaced by a nominal one: the expert then plans the clean path while the real grippers are
    perturbed around it."""

    def __init__(self, env) -> None:
        self.unwrapped = self
        self._env = env.unwrapped
        self.sim = self._env.sim
        self.max_step = self._env.max_step
        self.position = self._env.robot_gripper_positions().copy()

    def expert_waypoints(self) -> list[np.ndarray]:
        return self._env.expert_waypoints()

    def expert_targets(self) -> np.ndarray | None:
        return self._env.expert_targets()

    def robot_gripper_positions(self) -> np.ndarray:
        return self.position.copy()


class CollectionPolicy:
    """The action source of one episode: the expert's path plus a smooth offset, or smooth random motion.

    ``expert``: the scripted expert drives a nominal configuration ``r_nom`` along its clean path;
    the commanded configuration is ``r_nom + o_t`` with ``o_t`` a smooth AR(1) offset (metres,
    std ``noise``, per gripper coordinate), and the action is the step toward it, saturated to
    [-1, 1]. The offset perturbs the path without stalling the expert (noise added to the expert's
    *actions* instead would keep it from ever reaching a waypoint within its 2 mm tolerance, and
    would integrate into a random walk once it holds still). ``random``: the action itself is the
    AR(1) process (std ``random_std`` in action units).
    """

    def __init__(self, env, source: str, seed: int, noise: float = 0.02, noise_tau: float = 10.0,
                 random_std: float = 0.6) -> None:
        if source not in SOURCES:
            raise ValueError(f"source must be one of {sorted(SOURCES)}, got {source!r}")
        self.env = env.unwrapped
        self.source = source
        rng = np.random.default_rng([int(seed), SOURCES[source]])
        std = noise if source == "expert" else random_std
        self.noise = SmoothNoise(6, std, noise_tau, rng)
        self.nominal: _NominalView | None = None
        self.expert = None

    def reset(self) -> None:
        """Call after each ``env.reset``."""
        from cloth_envs.experts import ScriptedExpert

        self.noise.reset()
        if self.source == "expert":
            self.nominal = _NominalView(self.env)
            self.expert = ScriptedExpert(self.nominal)
            self.expert.reset()

    def act(self) -> np.ndarray:
        if self.source == "random":
            return np.clip(self.noise.sample(), -1.0, 1.0).astype(np.float32)
        env, nominal = self.env, self.nominal
        step = self.expert.act().astype(np.float64).reshape(2, 3) * env.max_step
        nominal.position = env.sim.workspace.clip(nominal.position + step)
        target = nominal.position + self.noise.sample().reshape(2, 3)
        action = (target - env.robot_gripper_positions()) / env.max_step
        return np.clip(action, -1.0, 1.0).ravel().astype(np.float32)


def _step_callback(state: dict[str, Any]):
    """A Minari StepDataCallback class keeping a fixed set of info keys (same at reset and step)."""
    from minari import StepDataCallback

    class RecordInfo(StepDataCallback):
        def __call__(self, env, obs, info, action=None, rew=None, terminated=None, truncated=None):
            data = super().__call__(env, obs=obs, info=info, action=action, rew=rew,
                                    terminated=terminated, truncated=truncated)
            u = env.unwrapped
            if "goal_image" in info:  # the reset: the goal is new
                state["goal_digest"] = image_digest(info["goal_image"])
            out = {
                "gripper_positions": np.asarray(info["gripper_positions"], np.float32).reshape(2, 3),
                "goal_gripper_positions": np.asarray(u.goal_gripper_positions, np.float32).reshape(2, 3),
                "normalized_performance": np.float64(info["normalized_performance"]),
                "performance": np.float64(info["performance"]),
                "is_success": np.bool_(info["is_success"]),
                "sim_unstable": np.bool_(info["sim_unstable"]),
                "episode_seed": np.int64(state["seed"]),
                "source": np.int64(SOURCES[state["source"]]),
                "goal_image_sha256": state["goal_digest"],
            }
            for k in state["metric_keys"]:
                out[k] = np.float64(info[k])
            data["info"] = out
            return data

    return RecordInfo


def _metric_keys(info: dict) -> list[str]:
    """The task's scalar float metric terms (coverage, fold_distance, ...)."""
    return sorted(k for k, v in info.items()
                  if k not in INFO_KEYS and isinstance(v, (float, np.floating)))


def _record_episode(env, policy: CollectionPolicy, callback, seed: int):
    """Run one episode and return it as a Minari ``EpisodeBuffer`` (what ``minari.DataCollector``
    records, built directly: the collector's buffer needs jax only for a tree_map)."""
    from minari.data_collector import EpisodeBuffer

    obs, info = env.reset(seed=seed)
    first = callback(env, obs=obs, info=info)
    policy.reset()
    observations, actions, rewards, terms, truncs = [first["observation"]], [], [], [], []
    infos = {k: [v] for k, v in first["info"].items()}
    done = False
    while not done:
        action = policy.act()
        obs, rew, terminated, truncated, info = env.step(action)
        step = callback(env, obs=obs, info=info, action=action, rew=rew, terminated=terminated,
                        truncated=truncated)
        observations.append(step["observation"])
        actions.append(np.asarray(step["action"], np.float32))
        rewards.append(float(rew))
        terms.append(bool(terminated))
        truncs.append(bool(truncated))
        if step["info"].keys() != infos.keys():
            raise RuntimeError(f"info keys changed within an episode: {sorted(step['info'])} vs {sorted(infos)}")
        for k, v in step["info"].items():
            infos[k].append(v)
        done = terminated or truncated
    return EpisodeBuffer(seed=seed, observations=observations, actions=actions, rewards=rewards,
                         terminations=terms, truncations=truncs, infos=infos)


def _create(dataset_id: str, env, buffer, description: dict):
    import minari

    kwargs: dict[str, Any] = {}
    if "jpeg_encoding" in inspect.signature(minari.create_dataset_from_buffers).parameters:
        kwargs["jpeg_encoding"] = False  # lossless images: features see exactly what the env rendered
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # author / permalink / eval_env not set
        return minari.create_dataset_from_buffers(
            dataset_id=dataset_id, buffer=[buffer], env=env,
            algorithm_name=f"cloth_servo_suite.collect_demos:{description['source']}",
            description=json.dumps(description), data_format="hdf5", **kwargs)


def default_dataset_id(env_id: str, source: str, seeds: Sequence[int]) -> str:
    short = task_name(env_id).replace("Cloth", "").split("-")[0].lower()
    return f"cloth/{short}-{source}-s{min(seeds)}-{max(seeds)}-v0"


def collect(env_id: str, seeds: Sequence[int], source: str = "expert", out: str | Path = DEFAULT_DATASETS,
            dataset_id: str | None = None, *, noise: float = 0.02, noise_tau: float = 10.0,
            random_std: float = 0.6, max_steps: int | None = None, overwrite: bool = False,
            progress: bool = True) -> Path:
    """Record one episode per (seed, source) and write a Minari dataset; returns its ``data`` path.

    ``source``: ``"expert"``, ``"random"`` or ``"both"`` (see the module docstring).
    """
    from tqdm import tqdm

    sources = ["expert", "random"] if source == "both" else [source]
    for s in sources:
        if s not in SOURCES:
            raise ValueError(f"source must be 'expert', 'random' or 'both', got {source!r}")
    seeds = [int(s) for s in seeds]
    dataset_id = dataset_id or default_dataset_id(env_id, source, seeds)
    out = Path(out)
    target = out / dataset_id
    if target.exists():
        if not overwrite:
            raise FileExistsError(f"dataset {target} exists (pass overwrite=True / --overwrite)")
        shutil.rmtree(target)
    state: dict[str, Any] = {"seed": None, "source": None, "goal_digest": None, "metric_keys": []}
    env = make_env(env_id, max_steps=max_steps, obs_mode="rgb")
    _, info0 = env.reset(seed=seeds[0])
    state["metric_keys"] = _metric_keys(info0)
    description = {
        "format": DATASET_FORMAT,
        "env_id": env_id,
        "env_kwargs": {"obs_mode": "rgb"},
        "max_steps": max_steps if max_steps is not None else env.spec.max_episode_steps,
        "control_rate": control_rate_of(env),
        "max_step": float(env.unwrapped.max_step),
        "source": source,
        "seeds": seeds,
        "noise": {"expert_offset_std_m": noise, "random_std": random_std, "tau_steps": noise_tau,
                  "process": "AR(1) x_t = a x_{t-1} + sqrt(1-a^2) std eps, a = exp(-1/tau)"},
        "metric_keys": state["metric_keys"],
        "goal_images": "not stored; regenerate with env.reset(seed=episode_seed), checked by goal_image_sha256",
        "info_keys": list(INFO_KEYS) + state["metric_keys"],
    }
    cb = _step_callback(state)()
    t0 = time.perf_counter()
    ds = None
    with datasets_root(out), single_thread():
        episodes = [(seed, s) for seed in seeds for s in sources]
        results = []
        try:
            for seed, src in tqdm(episodes, desc=f"collect {task_name(env_id)}", unit="ep", disable=not progress):
                policy = CollectionPolicy(env, src, seed, noise=noise, noise_tau=noise_tau, random_std=random_std)
                state.update(seed=seed, source=src)
                buffer = _record_episode(env, policy, cb, seed)
                results.append(float(buffer.infos["normalized_performance"][-1]))
                if ds is None:
                    ds = _create(dataset_id, env, buffer, description)
                else:
                    ds.storage.update_episodes([buffer])
            description["mean_final_normalized_performance"] = float(np.mean(results))
            description["collect_seconds"] = round(time.perf_counter() - t0, 2)
            ds.storage.update_metadata({"description": json.dumps(description)})
        except BaseException:
            shutil.rmtree(target, ignore_errors=True)  # no half-written dataset
            raise
        finally:
            env.close()
    return Path(ds.storage.data_path)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--env", default="ClothFold-v0", help="a registered cloth env id")
    p.add_argument("--source", choices=["expert", "random", "both"], default="expert")
    p.add_argument("--seeds", default="0-19", help="e.g. 0-19 or 1,5,9-11")
    p.add_argument("--out", default=str(DEFAULT_DATASETS), help="datasets root folder")
    p.add_argument("--dataset-id", default=None, help="Minari id, default cloth/<task>-<source>-s<a>-<b>-v0")
    p.add_argument("--noise", type=float, default=0.02, help="std of the expert's smooth offset, metres")
    p.add_argument("--noise-tau", type=float, default=10.0, help="noise correlation time, steps")
    p.add_argument("--random-std", type=float, default=0.6, help="std of the smooth random motion")
    p.add_argument("--max-steps", type=int, default=None, help="episode length (default: the env's)")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    path = collect(a.env, parse_seeds(a.seeds), a.source, a.out, a.dataset_id, noise=a.noise,
                   noise_tau=a.noise_tau, random_std=a.random_std, max_steps=a.max_steps,
                   overwrite=a.overwrite, progress=not a.quiet)
    from minari import MinariDataset

    meta = json.loads(MinariDataset(path).storage.metadata["description"])
    print(f"wrote {path.parent} ({meta['seeds'][0]}..{meta['seeds'][-1]}, source {a.source}, "
          f"mean final normalized performance {meta['mean_final_normalized_performance']:.3f}, "
          f"{meta['collect_seconds']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

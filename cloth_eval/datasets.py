"""Demonstration datasets: the recorded format, Minari I/O and the collection policy.

Format (written by :func:`collect`): a Minari dataset (HDF5 storage, images stored raw, not
JPEG) with

* observations: the env's ``obs_mode="rgb"`` image (H, W, 3) uint8, T+1 per episode; with
  ``env_kwargs`` ``cameras`` (several), every camera's view side by side in their order (H, K * W, 3)
  (:func:`how_policy.features.side_by_side`), the image a multi-camera dictionary reads;
* actions: the (6,) float32 actions sent to the env, T per episode;
* rewards: the env reward (``normalized_performance``);
* infos (T+1 entries, index 0 is the reset): the fixed keys of :data:`INFO_KEYS` plus every
  other metric of the task (:func:`metric_keys`: ``coverage``, ``fold_distance``, ...) as float64.

Goal images are not stored: the envs are deterministic, so ``env.reset(seed=episode_seed)``
regenerates them; each step records the SHA-256 of the goal image (``goal_image_sha256``,
32 uint8) and :func:`attach_goal_images` checks the regenerated image against it. This halves the
storage (the goal image would otherwise be repeated in every step, since Minari needs reset and
step infos of the same structure) and keeps one recorded image stream per episode, like a real
camera log; the goal configuration r* itself is stored in every step.

Dataset metadata (Minari's ``metadata.json``): ``author``, a readable ``description``,
``ref_min_score`` / ``ref_max_score`` (mean returns of the random and the expert policy on
validation seeds, so ``minari.get_normalized_score`` works), and this suite's own record under
``cloth_servo_suite``: ``format`` (:data:`DATASET_FORMAT`), ``env_id``, ``control_rate``,
``max_step``, the collection settings, the seeds and ``content_sha256``, a SHA-256 over that
record and every episode's arrays, checked on load.

Collection sources (the paper's configurations "collected by human tele-operation or generated randomly"):

* ``expert``: the privileged scripted expert's path plus a smooth exploration offset (an AR(1) /
  Ornstein-Uhlenbeck process, std ``noise`` metres per gripper coordinate, correlation time
  ``noise_tau`` steps; ``noise=0`` gives the clean expert; see :class:`CollectionPolicy`).
  This is the default for dictionary data: the expert path visits the configurations between the
  start and the goal, and the offset makes the recorded (Δs, Δr) cover directions around it
  instead of one line per episode.
* ``random``: smooth random motion only (the same AR(1) process, std ``random_std``).
* ``both``: one episode of each per seed.
"""

from __future__ import annotations

import contextlib
import hashlib
import inspect
import json
import os
import shutil
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Sequence

import gymnasium as gym
import numpy as np
from how_policy.features import side_by_side

from cloth_eval.envs import control_rate_of, make_env, task_name

from cloth_eval.episodes import episode_metrics, run_episode, single_thread
from cloth_eval.policies import SmoothNoise

DATASET_FORMAT = "cloth_servo_suite.demos/2"
DEFAULT_OUTPUTS = Path("outputs")
DEFAULT_DATASETS = DEFAULT_OUTPUTS / "datasets"
AUTHOR = "cloth-servo-suite"
REF_SEEDS = (1000, 1001, 1002)
"""Validation seeds of the reference scores (random and expert mean return)."""

SOURCES = {"expert": 0, "random": 1}
"""Codes of the ``source`` info key: the scripted expert (plus smooth noise) or smooth random motion."""

INFO_KEYS = (
    "gripper_positions",  # (2, 3) float32, the configuration r_t
    "goal_gripper_positions",  # (2, 3) float32, r*
    "normalized_performance",  # float64
    "performance",  # float64
    "is_success",  # bool
    "sim_unstable",  # bool
    "episode_seed",  # int64, the env.reset seed
    "source",  # int64, a code of SOURCES
    "goal_image_sha256",  # (32,) uint8
)


def image_digest(image: np.ndarray) -> np.ndarray:
    """SHA-256 of an image's bytes (with its shape) as (32,) uint8."""
    image = np.ascontiguousarray(image)
    h = hashlib.sha256(str(image.shape).encode() + image.tobytes())
    return np.frombuffer(h.digest(), dtype=np.uint8).copy()


def metric_keys(info: dict) -> list[str]:
    """The task's metric terms recorded per step: :func:`cloth_eval.episodes.episode_metrics` keys
    beyond :data:`INFO_KEYS`."""
    return sorted(k for k in episode_metrics(info) if k not in INFO_KEYS)


@contextlib.contextmanager
def datasets_root(root: str | os.PathLike) -> Iterator[Path]:
    """Temporarily point ``MINARI_DATASETS_PATH`` at ``root`` (created), so that nothing is written
    under the user's home."""
    root = Path(root).absolute()
    root.mkdir(parents=True, exist_ok=True)
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(root)
    try:
        yield root
    finally:
        if old is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def resolve_dataset(spec: str | os.PathLike, root: str | os.PathLike | None = None) -> Path:
    """The ``data`` directory of a dataset given as a path (the dataset folder or its ``data``
    folder) or as a dataset id under ``root`` (default: ``$MINARI_DATASETS_PATH`` or
    ``outputs/datasets``)."""
    p = Path(spec)
    candidates = [p, p / "data"]
    if not p.is_absolute():
        base = Path(root or os.environ.get("MINARI_DATASETS_PATH") or DEFAULT_DATASETS)
        candidates += [base / p, base / p / "data"]
    for c in candidates:
        if (c / "metadata.json").is_file() and c.name == "data":
            return c
    raise FileNotFoundError(f"no dataset at {spec!r} (tried {', '.join(str(c) for c in candidates)})")


@dataclass
class Trajectory:
    """One recorded episode: T+1 frames (index 0 = after reset) and T actions."""

    seed: int
    source: str
    images: np.ndarray  # (T+1, H, W, 3) uint8
    configs: np.ndarray  # (T+1, 6) float64, flattened gripper positions r_t
    actions: np.ndarray  # (T, 6) float32
    goal_config: np.ndarray  # (6,) r*
    normalized_performance: np.ndarray  # (T+1,)
    is_success: np.ndarray  # (T+1,) bool
    goal_digest: np.ndarray  # (32,) uint8
    metrics: dict[str, np.ndarray] = field(default_factory=dict)  # task metric terms, (T+1,)
    goal_image: np.ndarray | None = None
    background_image: np.ndarray | None = None  # the reset's scene without the cloth (attach_goal_images)

    def __len__(self) -> int:
        return int(self.images.shape[0])


def _content_digest(ds, record: dict) -> str:
    """SHA-256 over the suite's record (without the digest) and every episode's arrays, in order."""
    h = hashlib.sha256()
    rec = {k: v for k, v in record.items() if k not in ("content_sha256", "path")}
    h.update(json.dumps(rec, sort_keys=True, default=str).encode())
    for ep in ds.iterate_episodes():
        for name in ("observations", "actions", "rewards", "terminations", "truncations"):
            a = np.ascontiguousarray(getattr(ep, name))
            h.update(name.encode() + str(a.shape).encode() + str(a.dtype).encode() + a.tobytes())
        for k in sorted(ep.infos):
            a = np.ascontiguousarray(ep.infos[k])
            h.update(k.encode() + str(a.shape).encode() + str(a.dtype).encode() + a.tobytes())
    return h.hexdigest()


def load_dataset(spec: str | os.PathLike, root: str | os.PathLike | None = None, *, verify: bool = True):
    """``(MinariDataset, record)`` of a dataset written by :func:`collect`; the record's
    ``content_sha256`` is checked unless ``verify=False``."""
    from minari import MinariDataset

    path = resolve_dataset(spec, root)
    ds = MinariDataset(path)
    meta = ds.storage.metadata.get("cloth_servo_suite")
    if not isinstance(meta, dict) or meta.get("format") != DATASET_FORMAT:
        found = meta.get("format") if isinstance(meta, dict) else None
        raise ValueError(
            f"{path}: not a dataset of this suite's format {DATASET_FORMAT!r} (found {found!r}); "
            "re-record it with `python -m scripts.collect_demos`"
        )
    meta = dict(meta)
    if verify:
        digest = _content_digest(ds, meta)
        if digest != meta.get("content_sha256"):
            raise ValueError(f"{path}: content checksum mismatch (recorded {meta.get('content_sha256')}, "
                             f"computed {digest}): the dataset was modified or truncated; re-record it")
    meta["path"] = str(path)
    return ds, meta


def load_trajectories(spec: str | os.PathLike, root: str | os.PathLike | None = None, *,
                      with_goal_images: bool = False) -> tuple[list[Trajectory], dict]:
    """All episodes of a dataset as :class:`Trajectory` (goal and background images regenerated, the
    goal image checked, if ``with_goal_images``) and the dataset's record."""
    ds, meta = load_dataset(spec, root)
    names = {v: k for k, v in SOURCES.items()}
    trajs = []
    for ep in ds.iterate_episodes():
        info = ep.infos
        missing = [k for k in INFO_KEYS if k not in info]
        if missing:
            raise ValueError(f"{meta['path']}: episode {ep.id} lacks info keys {missing}")
        n = int(ep.observations.shape[0])
        configs = np.asarray(info["gripper_positions"], np.float64).reshape(n, -1)
        extra = {k: np.asarray(v, np.float64) for k, v in info.items()
                 if k in meta.get("metric_keys", []) and k not in INFO_KEYS}
        trajs.append(Trajectory(
            seed=int(info["episode_seed"][0]),
            source=names.get(int(info["source"][0]), "unknown"),
            images=np.asarray(ep.observations, np.uint8),
            configs=configs,
            actions=np.asarray(ep.actions, np.float32),
            goal_config=np.asarray(info["goal_gripper_positions"][0], np.float64).ravel(),
            normalized_performance=np.asarray(info["normalized_performance"], np.float64),
            is_success=np.asarray(info["is_success"], bool),
            goal_digest=np.asarray(info["goal_image_sha256"][0], np.uint8),
            metrics=extra,
        ))
    if with_goal_images:
        attach_goal_images(trajs, meta)
    return trajs, meta


def recorded_background(info: dict, env_kwargs: dict) -> np.ndarray:
    """The background image of a reset ``info`` as a dataset of ``env_kwargs`` records its frames: the
    scene camera's, or with ``cameras`` every camera's side by side."""
    cameras = env_kwargs.get("cameras")
    if not cameras:
        return info["background_image"]
    return side_by_side([info["cameras"][c]["background_image"] for c in cameras])


class SideBySide(gym.ObservationWrapper):
    """An env with ``cameras=`` seen as one image: the cameras' views side by side in their order
    (``obs_mode="rgb"``), the observation space a Box of that shape; everything else is the env's."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.cameras = tuple(env.unwrapped.observation_layout.cameras)
        h, w = env.unwrapped.image_shape
        self.observation_space = gym.spaces.Box(0, 255, (h, w * len(self.cameras), 3), np.uint8)

    def observation(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        return side_by_side([observation[f"{c}/image"] for c in self.cameras])


def attach_goal_images(trajs: Sequence[Trajectory], meta: dict) -> None:
    """Regenerate each trajectory's goal image and background image (``info["background_image"]``, the
    scene without the cloth that background-subtraction features learn from; with several cameras
    every camera's side by side, :func:`recorded_background`) by resetting the recorded env with its
    seed, and check the goal image against the recorded SHA-256.

    The background has no recorded checksum (datasets predate it); the goal image's checks that the
    reset regenerated the recorded episode (same env code, visuals and renderer), and the background
    comes from that same reset. Trajectories that already hold both are skipped.
    """
    todo = [t for t in trajs if t.goal_image is None or t.background_image is None]
    if not todo:
        return
    cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    env = make_env(meta["env_id"], **meta.get("env_kwargs", {}))
    try:
        for t in todo:
            if t.seed not in cache:
                _, info = env.reset(seed=t.seed)
                cache[t.seed] = info["goal_image"], recorded_background(info, meta.get("env_kwargs", {}))
            img, background = cache[t.seed]
            if not np.array_equal(image_digest(img), t.goal_digest):
                raise ValueError(
                    f"{meta.get('path', meta['env_id'])}: the regenerated goal image of seed {t.seed} differs from "
                    "the recorded one (different env code or renderer than at collection time?)"
                )
            t.goal_image = img
            t.background_image = background
    finally:
        env.close()


# --------------------------------------------------------------------------------------------
# collection
# --------------------------------------------------------------------------------------------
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
    AR(1) process (std ``random_std`` in action units). The noise is seeded from (seed, source).
    """

    def __init__(self, source: str, noise: float = 0.02, noise_tau: float = 10.0, random_std: float = 0.6) -> None:
        if source not in SOURCES:
            raise ValueError(f"source must be one of {sorted(SOURCES)}, got {source!r}")
        self.source = source
        self.std = noise if source == "expert" else random_std
        self.noise_tau = noise_tau
        self.env = None
        self.nominal: _NominalView | None = None
        self.expert = None

    def start_episode(self, env, seed: int, info: dict | None = None) -> None:
        from cloth_envs.experts import ScriptedExpert

        self.env = env.unwrapped
        self.noise = SmoothNoise(6, self.std, self.noise_tau, np.random.default_rng([int(seed), SOURCES[self.source]]))
        if self.source == "expert":
            self.nominal = _NominalView(self.env)
            self.expert = ScriptedExpert(self.nominal)
            self.expert.reset()

    def predict(self, observation: Any = None, state: Any = None, episode_start: Any = None,
                deterministic: bool = True):
        if self.env is None:
            raise RuntimeError("CollectionPolicy.predict before start_episode(env, seed)")
        if self.source == "random":
            return np.clip(self.noise.sample(), -1.0, 1.0).astype(np.float32), None
        env, nominal = self.env, self.nominal
        step = self.expert.act().astype(np.float64).reshape(2, 3) * env.max_step
        nominal.position = env.sim.workspace.clip(nominal.position + step)
        target = nominal.position + self.noise.sample().reshape(2, 3)
        action = (target - env.robot_gripper_positions()) / env.max_step
        return np.clip(action, -1.0, 1.0).ravel().astype(np.float32), None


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


def _record_episode(env, policy: CollectionPolicy, callback, seed: int):
    """Run one episode through :func:`cloth_eval.episodes.run_episode` and return it as a Minari
    ``EpisodeBuffer`` (what ``minari.DataCollector`` records, built directly: the collector's
    buffer needs jax only for a tree_map)."""
    from minari.data_collector import EpisodeBuffer

    observations, actions, rewards, terms, truncs = [], [], [], [], []
    infos: dict[str, list] = {}

    def add(data: dict) -> None:
        observations.append(data["observation"])
        if not infos:
            infos.update({k: [] for k in data["info"]})
        if data["info"].keys() != infos.keys():
            raise RuntimeError(f"info keys changed within an episode: {sorted(data['info'])} vs {sorted(infos)}")
        for k, v in data["info"].items():
            infos[k].append(v)

    def on_reset(obs, info):
        add(callback(env, obs=obs, info=info))

    def on_step(obs, action, rew, terminated, truncated, info):
        step = callback(env, obs=obs, info=info, action=action, rew=rew, terminated=terminated, truncated=truncated)
        add(step)
        actions.append(np.asarray(step["action"], np.float32))
        rewards.append(float(rew))
        terms.append(bool(terminated))
        truncs.append(bool(truncated))

    run_episode(env, policy, seed, on_reset=on_reset, on_step=on_step)
    return EpisodeBuffer(seed=seed, observations=observations, actions=actions, rewards=rewards,
                         terminations=terms, truncations=truncs, infos=infos)


def _create(dataset_id: str, env, buffer, record: dict):
    import minari

    kwargs: dict[str, Any] = {}
    if "jpeg_encoding" in inspect.signature(minari.create_dataset_from_buffers).parameters:
        kwargs["jpeg_encoding"] = False  # lossless images: features see exactly what the env rendered
    description = (f"{record['source']} demonstrations of {record['env_id']} (cloth-servo-suite): RGB "
                   f"{record['image_shape']} images, 6-D gripper displacement actions at "
                   f"{record['control_rate']:g} Hz, seeds {record['seeds'][0]}-{record['seeds'][-1]}; gripper "
                   "configurations, goal configuration and task metrics in the step infos.")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # permalink / eval_env not set
        return minari.create_dataset_from_buffers(
            dataset_id=dataset_id, buffer=[buffer], env=env, author=AUTHOR,
            algorithm_name=f"cloth_eval.datasets.CollectionPolicy:{record['source']}",
            description=description, data_format="hdf5", **kwargs)


def default_dataset_id(env_id: str, source: str, seeds: Sequence[int]) -> str:
    short = task_name(env_id).replace("Cloth", "").split("-")[0].lower()
    return f"cloth/{short}-{source}-s{min(seeds)}-{max(seeds)}-v0"


def reference_scores(env_id: str, max_steps: int | None = None, seeds: Sequence[int] = REF_SEEDS) -> dict[str, float]:
    """Minari's reference scores: the mean return of the random (min) and the expert (max) policy."""
    from cloth_eval.episodes import evaluate

    out = {}
    for key, method in (("ref_min_score", "random"), ("ref_max_score", "expert")):
        out[key] = evaluate(env_id, method, seeds, max_steps=max_steps, env_kwargs={"obs_mode": "rgb"},
                            progress=False)["mean_return"]
    return out


def collect(env_id: str, seeds: Sequence[int], source: str = "expert", out: str | Path = DEFAULT_DATASETS,
            dataset_id: str | None = None, *, noise: float = 0.02, noise_tau: float = 10.0,
            random_std: float = 0.6, max_steps: int | None = None, overwrite: bool = False,
            ref_seeds: Sequence[int] = REF_SEEDS, progress: bool = True,
            env_kwargs: dict[str, Any] | None = None) -> Path:
    """Record one episode per (seed, source) and write a Minari dataset; returns its ``data`` path.

    ``source``: ``"expert"``, ``"random"`` or ``"both"`` (one episode of each per seed).
    ``ref_seeds``: the seeds of the reference scores (empty: none recorded).
    ``env_kwargs``: more arguments of the env (e.g. ``{"position_noise": 0.06}`` for held-out starts
    wider than the training ones); recorded, and used again wherever the episodes are regenerated
    (goal and background images). The reference scores use the env's defaults.
    """
    from tqdm import tqdm

    sources = ["expert", "random"] if source == "both" else [source]
    for s in sources:
        if s not in SOURCES:
            raise ValueError(f"source must be 'expert', 'random' or 'both', got {source!r}")
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("seeds: empty; give at least one seed")
    env_kwargs = dict(env_kwargs or {})
    clash = sorted(set(env_kwargs) & {"obs_mode", "max_episode_steps"})
    if clash:
        raise ValueError(f"env_kwargs may not set {clash}: datasets record obs_mode='rgb' images "
                         "and take the episode length from max_steps")
    try:
        json.dumps(env_kwargs)
    except TypeError as err:
        raise ValueError(f"env_kwargs must hold JSON values (they are recorded in the dataset), "
                         f"got {env_kwargs!r}") from err
    overlap = sorted(set(seeds) & set(ref_seeds))
    if overlap:
        raise ValueError(f"seeds {overlap} are also reference-score seeds (ref_seeds); keep them disjoint")
    dataset_id = dataset_id or default_dataset_id(env_id, source, seeds)
    out = Path(out)
    target = out / dataset_id
    if target.exists():
        if not overwrite:
            raise FileExistsError(f"dataset {target} exists (pass overwrite=True / --overwrite)")
        shutil.rmtree(target)
    state: dict[str, Any] = {"seed": None, "source": None, "goal_digest": None, "metric_keys": []}
    env = make_env(env_id, max_steps=max_steps, obs_mode="rgb", **env_kwargs)
    if env_kwargs.get("cameras"):
        env = SideBySide(env)
    _, info0 = env.reset(seed=seeds[0])
    state["metric_keys"] = metric_keys(info0)
    record = {
        "format": DATASET_FORMAT,
        "env_id": env_id,
        "env_kwargs": {"obs_mode": "rgb", **env_kwargs},
        "image_shape": list(env.observation_space.shape),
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
                policy = CollectionPolicy(src, noise=noise, noise_tau=noise_tau, random_std=random_std)
                state.update(seed=seed, source=src)
                buffer = _record_episode(env, policy, cb, seed)
                results.append(float(buffer.infos["normalized_performance"][-1]))
                if ds is None:
                    ds = _create(dataset_id, env, buffer, record)
                else:
                    ds.storage.update_episodes([buffer])
            record["mean_final_normalized_performance"] = float(np.mean(results))
            record["collect_seconds"] = round(time.perf_counter() - t0, 2)
            extra: dict[str, Any] = reference_scores(env_id, max_steps, ref_seeds) if ref_seeds else {}
            record["ref_seeds"] = [int(s) for s in ref_seeds]
            from minari import MinariDataset

            # a fresh handle: a MinariDataset iterates the episodes it held when it was opened
            record["content_sha256"] = _content_digest(MinariDataset(ds.storage.data_path), record)
            ds.storage.update_metadata({"cloth_servo_suite": record, **extra})
        except BaseException:
            shutil.rmtree(target, ignore_errors=True)  # no half-written dataset
            raise
        finally:
            env.close()
    return Path(ds.storage.data_path)

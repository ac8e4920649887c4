"""Shared helpers of the data pipeline scripts (collect, build, evaluate, offline metric).

Dataset format (written by :mod:`scripts.collect_demos`): a Minari dataset (HDF5 storage, images
stored raw, not JPEG) with

* observations: the env's ``obs_mode="rgb"`` image (H, W, 3) uint8, T+1 per episode;
* actions: the (6,) float32 actions sent to the env, T per episode;
* rewards: the env reward (``normalized_performance``);
* infos (T+1 entries, index 0 is the reset): the fixed keys of :data:`INFO_KEYS` plus every
  scalar float metric of the task (``coverage``, ``placement_distance``, ``fold_distance`` ...);
* dataset ``description``: JSON with ``format`` (:data:`DATASET_FORMAT`), ``env_id``,
  ``control_rate``, ``max_step``, the collection settings and the seeds.

Goal images are not stored: the envs are deterministic, so ``env.reset(seed=episode_seed)``
regenerates them; each step records the SHA-256 of the goal image (``goal_image_sha256``,
32 uint8) and :func:`goal_images` checks the regenerated image against it. This halves the
storage (the goal image would otherwise be repeated in every step, since Minari needs reset and
step infos of the same structure) and keeps one recorded image stream per episode, like a real
camera log; the goal configuration r* itself is stored in every step.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator, Sequence

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

DATASET_FORMAT = "cloth_servo_suite.demos/1"
DEFAULT_OUTPUTS = Path("outputs")
DEFAULT_DATASETS = DEFAULT_OUTPUTS / "datasets"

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


# ---------------------------------------------------------------------------------------------
# small utilities
# ---------------------------------------------------------------------------------------------
def parse_seeds(text: str | Sequence[int]) -> list[int]:
    """``"0-19"`` -> [0..19]; ``"1,5,9-11"`` -> [1, 5, 9, 10, 11]; a sequence is returned as a list."""
    if not isinstance(text, str):
        return [int(s) for s in text]
    seeds: list[int] = []
    for part in text.replace(" ", "").split(","):
        if not part:
            continue
        low, sep, high = part.partition("-")
        if not low.isdigit() or (sep and not high.isdigit()):
            raise ValueError(f"bad seed range {part!r}; use e.g. '0-19' or '1,5,9-11'")
        a, b = int(low), int(high) if sep else int(low)
        if b < a:
            raise ValueError(f"empty seed range {part!r}")
        seeds.extend(range(a, b + 1))
    if not seeds:
        raise ValueError(f"no seeds in {text!r}")
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"repeated seeds in {text!r}")
    return seeds


def task_name(env_id: str) -> str:
    """``"cloth_envs:ClothFold-v0"`` -> ``"ClothFold-v0"``."""
    return env_id.split(":")[-1]


def make_env(env_id: str, max_steps: int | None = None, **kwargs: Any):
    """``gym.make`` of a cloth task (``"ClothFold-v0"`` or ``"cloth_envs:ClothFold-v0"``)."""
    import gymnasium as gym

    import cloth_envs  # noqa: F401  (registers the tasks)

    if max_steps is not None:
        kwargs["max_episode_steps"] = int(max_steps)
    return gym.make(env_id, **kwargs)


def control_rate_of(env) -> float:
    """Control steps per second of a (wrapped) env."""
    return float(env.unwrapped.metadata["render_fps"])


@contextlib.contextmanager
def single_thread() -> Iterator[None]:
    """One BLAS/OpenMP thread (per-frame work stalls with two threads on this VM; the 2 cores are
    shared)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        yield


def image_digest(image: np.ndarray) -> np.ndarray:
    """SHA-256 of an image's bytes (with its shape) as (32,) uint8."""
    image = np.ascontiguousarray(image)
    h = hashlib.sha256(str(image.shape).encode() + image.tobytes())
    return np.frombuffer(h.digest(), dtype=np.uint8).copy()


class SmoothNoise:
    """Seeded smooth random motion: a stationary AR(1) (discretised Ornstein-Uhlenbeck) process.

    ``x_t = a x_{t-1} + sqrt(1 - a²) σ ε_t`` with ``a = exp(-1/τ)``, ``ε_t ~ N(0, I)``, and
    ``x_0 ~ N(0, σ² I)``: every step has standard deviation ``σ`` and the correlation decays over
    ``τ`` steps, so the grippers drift smoothly instead of jittering.
    """

    def __init__(self, dim: int, std: float, tau: float, rng: np.random.Generator) -> None:
        if std < 0 or tau <= 0:
            raise ValueError(f"need std >= 0 and tau > 0, got std={std}, tau={tau}")
        self.dim, self.std, self.tau, self.rng = int(dim), float(std), float(tau), rng
        self.a = float(np.exp(-1.0 / self.tau))
        self.x: np.ndarray | None = None

    def reset(self) -> None:
        self.x = None

    def sample(self) -> np.ndarray:
        eps = self.rng.standard_normal(self.dim)
        if self.x is None:
            self.x = self.std * eps
        else:
            self.x = self.a * self.x + np.sqrt(1.0 - self.a**2) * self.std * eps
        return self.x.copy()


def write_json(path: str | os.PathLike, obj: Any) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=2, sort_keys=False, default=_json_default) + "\n")
    os.replace(tmp, path)


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON-serialisable: {type(obj).__name__}")


def write_csv(path: str | os.PathLike, rows: Sequence[dict[str, Any]]) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: _csv_value(r.get(k)) for k in keys})


def _csv_value(v: Any) -> Any:
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}"
    if isinstance(v, (list, tuple, dict, np.ndarray)):
        return json.dumps(v, default=_json_default)
    return v


# ---------------------------------------------------------------------------------------------
# datasets
# ---------------------------------------------------------------------------------------------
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

    def __len__(self) -> int:
        return int(self.images.shape[0])


def load_dataset(spec: str | os.PathLike, root: str | os.PathLike | None = None):
    """``(MinariDataset, description dict)`` of a dataset written by :mod:`scripts.collect_demos`."""
    from minari import MinariDataset

    path = resolve_dataset(spec, root)
    ds = MinariDataset(path)
    raw = ds.storage.metadata.get("description")
    try:
        meta = json.loads(raw) if raw else None
    except json.JSONDecodeError:
        meta = None
    if not isinstance(meta, dict) or meta.get("format") != DATASET_FORMAT:
        raise ValueError(
            f"{path}: not a dataset of scripts.collect_demos (format {DATASET_FORMAT!r}); "
            f"description starts {str(raw)[:60]!r}"
        )
    meta["path"] = str(path)
    return ds, meta


def load_trajectories(spec: str | os.PathLike, root: str | os.PathLike | None = None, *,
                      with_goal_images: bool = False) -> tuple[list[Trajectory], dict]:
    """All episodes of a dataset as :class:`Trajectory` (goal images regenerated and checked if
    ``with_goal_images``) and the dataset description."""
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


def attach_goal_images(trajs: Sequence[Trajectory], meta: dict) -> None:
    """Regenerate each trajectory's goal image by resetting the recorded env with its seed, and
    check it against the recorded SHA-256."""
    cache: dict[int, np.ndarray] = {}
    env = make_env(meta["env_id"], **meta.get("env_kwargs", {}))
    try:
        for t in trajs:
            if t.seed not in cache:
                _, info = env.reset(seed=t.seed)
                cache[t.seed] = info["goal_image"]
            img = cache[t.seed]
            if not np.array_equal(image_digest(img), t.goal_digest):
                raise ValueError(
                    f"{meta['path']}: the regenerated goal image of seed {t.seed} differs from the recorded one "
                    "(different env code or renderer than at collection time?)"
                )
            t.goal_image = img
    finally:
        env.close()


def split_seeds(trajs: Sequence[Trajectory]) -> set[int]:
    return {t.seed for t in trajs}


# ---------------------------------------------------------------------------------------------
# features
# ---------------------------------------------------------------------------------------------
def fit_feature(name: str, trajs: Sequence[Trajectory], n_frames: int = 64, seed: int = 0, **params: Any):
    """A feature ``name`` whose foreground colour mixture is fitted on ``n_frames`` training
    frames drawn (seeded) from all trajectories."""
    from how_policy.features import make_feature

    feat = make_feature(name, **params)
    rng = np.random.default_rng(seed)
    pool = [(k, i) for k, t in enumerate(trajs) for i in range(len(t))]
    pick = rng.choice(len(pool), size=min(n_frames, len(pool)), replace=False)
    feat.fit([trajs[pool[j][0]].images[pool[j][1]] for j in sorted(pick)])
    return feat


def trajectory_features(feature, trajs: Sequence[Trajectory], progress: bool = True,
                        desc: str = "features") -> list[np.ndarray]:
    """``feature(image)`` for every frame: one (T+1, D) float32 array per trajectory."""
    from tqdm import tqdm

    total = sum(len(t) for t in trajs)
    out = []
    with tqdm(total=total, desc=desc, unit="frame", disable=not progress, leave=False) as bar:
        for t in trajs:
            out.append(np.stack([np.asarray(feature(im), np.float32) for im in t.images]))
            bar.update(len(t))
    return out


class Stopwatch:
    """Accumulates durations (seconds) of ``with sw:`` blocks."""

    def __init__(self) -> None:
        self.times: list[float] = []

    def __enter__(self) -> "Stopwatch":
        self._t = time.perf_counter()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.times.append(time.perf_counter() - self._t)


def latency_summary(times_s: Iterable[float]) -> dict[str, float]:
    t = np.asarray(list(times_s), np.float64) * 1e3
    if t.size == 0:
        return {"n": 0}
    return {"n": int(t.size), "mean_ms": float(t.mean()), "median_ms": float(np.median(t)),
            "p95_ms": float(np.percentile(t, 95)), "max_ms": float(t.max())}

"""The work done by the workers (local processes or Ray tasks): demonstration datasets,
dictionaries and episodes, each a function of a plain payload."""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from cloth_eval.reports import blas_kernels, write_json
from cloth_eval.settings import DictionarySettings
from cloth_eval.sweep.keys import DICTIONARY_CACHE_FORMAT, package_versions
from cloth_eval.sweep.rows import Row


def dictionary_is_built(path: Path, key: str) -> bool:
    """Whether ``path`` holds the dictionary built for ``key`` (a file that loads and records the key)."""
    from how_policy.dictionary import VisualFeedbackDictionary

    if not path.is_file():
        return False
    try:
        return VisualFeedbackDictionary.load(path).meta.get("sweep_dictionary_key") == key
    except (ValueError, OSError):
        return False


def _settings(payload: Mapping[str, Any]) -> DictionarySettings:
    return DictionarySettings(**payload["settings"])


def demonstration_units(payload: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The demonstration datasets a :class:`DictionaryJob` (as its ``payload()``) reads: one per
    material (one in all without materials), each as the payload of :func:`collect_demonstrations`."""
    s = _settings(payload)
    return [{"task": payload["task"], "settings": payload["settings"], "dataset_root": payload["dataset_root"],
             "material": material,
             "dataset_id": (payload["dataset_id"] if material is None
                            else payload["dataset_id"][:-3] + f"-{material}-v0")}
            for material in s.materials or (None,)]


def collect_demonstrations(unit: Mapping[str, Any], with_goal_images: bool = False, progress: bool = False):
    """Load one demonstration dataset of :func:`demonstration_units`, recording it first if it is
    missing or was left half-written by a killed sweep; returns ``(trajectories, meta)``."""
    from cloth_eval.datasets import collect, load_trajectories, resolve_dataset

    s, root, material = _settings(unit), Path(unit["dataset_root"]), unit["material"]
    try:
        return load_trajectories(resolve_dataset(unit["dataset_id"], root), with_goal_images=with_goal_images)
    except (FileNotFoundError, ValueError, OSError, KeyError):
        data = collect(unit["task"], s.seeds, "expert", root, unit["dataset_id"], noise=s.noise, max_steps=s.max_steps,
                       overwrite=True, ref_seeds=(), progress=progress,
                       env_kwargs={**({} if material is None else {"material": material}),
                                   **s.demo_env_kwargs()} or None)
        return load_trajectories(data, with_goal_images=with_goal_images)


def record_demonstrations(unit: Mapping[str, Any]) -> str:
    """:func:`collect_demonstrations` as a backend task (the trajectories stay in the worker)."""
    collect_demonstrations(unit)
    return str(unit["dataset_id"])


def build_dictionary_file(payload: Mapping[str, Any], progress: bool = False) -> str:
    """Build (or reuse) one :class:`DictionaryJob` (as its ``payload()``); returns the file's path.
    ``progress``: tqdm bars of the demonstrations' recording and of the frames' features."""
    from cloth_eval.dictionaries import build_from_trajectories, combine_training_data
    from cloth_eval.episodes import single_thread

    path, key = Path(payload["path"]), payload["key"]
    if dictionary_is_built(path, key):
        return str(path)
    s = _settings(payload)
    mixed = bool(s.materials)
    # one dataset per material, the trajectories mixed
    loaded = [collect_demonstrations(unit, with_goal_images=mixed, progress=progress)
              for unit in demonstration_units(payload)]
    trajs, meta = combine_training_data(loaded, mixed_env_kwargs=mixed)
    with single_thread(), warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        vfd, _, _ = build_from_trajectories(trajs, meta, s, progress=progress)
    vfd.meta["sweep_dictionary_key"] = key
    path.parent.mkdir(parents=True, exist_ok=True)
    vfd.save(path)  # a temporary file, then a rename
    write_json(path.with_suffix(".json"), {"format": DICTIONARY_CACHE_FORMAT, "key": key, "task": payload["task"],
                                           "settings": payload["settings"], "dataset_id": payload["dataset_id"],
                                           "versions": package_versions()})
    return str(path)


_WORKER: dict[str, Any] = {}


def _worker_policy(cell: Mapping[str, Any]):
    """The env and policy of ``cell``, kept between the rows of one cell in this process."""
    from cloth_eval.envs import make_env
    from cloth_eval.policies import make_policy

    if _WORKER.get("hash") == cell["config_hash"]:
        return _WORKER["env"], _WORKER["policy"]
    if "env" in _WORKER:
        with contextlib.suppress(Exception):
            _WORKER["env"].close()
        _WORKER.clear()
    here = package_versions()
    diff = {k: (v, here.get(k)) for k, v in cell["versions"].items() if here.get(k) != v}
    if diff:
        raise RuntimeError(f"this worker's package versions differ from the sweep's (sweep, worker): {diff}; "
                           "its rows would not belong to the config hash")
    env = make_env(cell["task"], max_steps=cell["max_steps"], goal_mode=cell["goal_mode"], **cell["env_kwargs"])
    try:
        policy = make_policy(cell["method"], env, **cell["params"])
    except BaseException:
        env.close()
        raise
    _WORKER.update(hash=cell["config_hash"], env=env, policy=policy)
    return env, policy


def run_row(payload: Mapping[str, Any]) -> Row:
    """Run the episode ``payload = {"cell": cell.job, "seed": seed}``; returns its row (unsealed, without
    the bookkeeping of the sweep's process)."""
    from cloth_eval.episodes import run_episode, single_thread

    cell, seed = payload["cell"], int(payload["seed"])
    env, policy = _worker_policy(cell)
    strip = payload.get("strip")
    with single_thread():
        ep = run_episode(env, policy, seed, keep_frames=strip is not None)
    if strip is not None:  # the goal images, then frames of this episode
        import imageio.v3 as iio

        from cloth_eval.plots import episode_strip

        Path(strip).parent.mkdir(parents=True, exist_ok=True)
        iio.imwrite(strip, episode_strip(ep.goal_images, ep.frames))
    times = np.asarray(ep.predict_times, np.float64)
    steady = times[1:] if times.size > 1 else times
    r = ep.row
    common = ("seed", "steps", "return", "wall_s", "sim_unstable", "normalized_performance", "is_success")
    return Row(
        task=cell["task"], label=cell["label"], condition=cell["condition"], seed=seed,
        config_hash=cell["config_hash"], method=cell["method"],
        is_success=bool(r["is_success"]), return_=float(r["return"]),
        normalized_performance=float(r["normalized_performance"]), steps=int(r["steps"]),
        sim_unstable=bool(r["sim_unstable"]), params=cell["hashed_params"], env_kwargs=cell["env_kwargs"],
        goal_mode=env.unwrapped.goal_mode, metrics={k: v for k, v in r.items() if k not in common},
        versions=cell["versions"],
        blas=blas_kernels(),  # not in the config hash: a resume on another CPU mixes kernels (summary says so)
        wall_s=float(r["wall_s"]),
        latency_median_ms=round(float(np.median(steady)) * 1e3, 4) if steady.size else None,
        latency_first_ms=round(float(times[0]) * 1e3, 4) if times.size else None)

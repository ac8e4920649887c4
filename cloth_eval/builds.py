"""The demonstrations and dictionaries a servo is built from: their content keys, where they are
cached and their builds.

A dictionary build (:class:`cloth_eval.settings.DictionarySettings`) on a task is named by its content:
:func:`dataset_key` covers the expert's demonstrations (task, expert revision, seeds, recording settings,
package versions), :func:`dictionary_key` those and the construction. :func:`dictionary_job` says where a
build goes under a cache folder (or which shipped dictionary has its key, :mod:`cloth_eval.shipped`);
:func:`build_dictionary_file` records the demonstrations that are missing and builds the dictionary
that is. ``servo_for``, the sweep and the recipe search share these, so a cache holds each build once.
"""

from __future__ import annotations

import hashlib
import json
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

from cloth_eval.reports import json_default, write_json
from cloth_eval.reports import package_versions as _package_versions
from cloth_eval.settings import DictionarySettings
from cloth_eval.shipped import shipped_file

DICTIONARY_CACHE_FORMAT = "cloth_servo_suite.sweep_dictionary/1"
VERSION_PACKAGES = ("cloth-servo-suite", "mujoco", "numpy", "numba", "gymnasium", "opencv-python-headless",
                    "scikit-learn", "scipy", "minari", "stable-baselines3", "torch")
"""Distributions whose versions go into every config hash and dictionary key (with Python's)."""


def digest(obj: Any) -> str:
    """SHA-256 (hex) of ``obj`` as canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=json_default)
    return hashlib.sha256(text.encode()).hexdigest()


def package_versions(names: Iterable[str] = VERSION_PACKAGES) -> dict[str, str | None]:
    """The versions that enter the config hash (:data:`VERSION_PACKAGES`, plus Python's)."""
    return _package_versions(names)


def dataset_key(task: str, s: DictionarySettings, versions: Mapping[str, Any] | None = None) -> str:
    """The content hash of a demonstration dataset (what decides its episodes): the task and
    its expert's revision (only when above 0, so that earlier keys stay valid), the seeds and the
    recording settings, the dataset format and package versions."""
    import cloth_envs

    from cloth_eval.datasets import DATASET_FORMAT
    from cloth_eval.envs import task_name

    revision = cloth_envs.TASKS[task_name(task)].expert_revision
    return digest({"format": DICTIONARY_CACHE_FORMAT, "task": task_name(task), "source": "expert",
                   **({"expert_revision": revision} if revision else {}),
                   "seeds": list(s.seeds), "max_steps": s.max_steps, "noise": s.noise,
                   **({"materials": list(s.materials)} if s.materials else {}),
                   **s.demo_env_kwargs(),
                   "dataset_format": DATASET_FORMAT, "versions": dict(versions or package_versions())})


def dictionary_key(task: str, s: DictionarySettings, versions: Mapping[str, Any] | None = None) -> str:
    """The content hash that names a built dictionary: its demonstrations (:func:`dataset_key`),
    feature (name and every default parameter: a default's change, such as the segmentation becoming
    background subtraction, builds a new dictionary), n_pairs, n_words, seed, fit_frames, the pairing
    (only when not the default "random", so that earlier keys stay valid), the goal-local stride and
    ``kmeans_dims`` (only when set, likewise), the dictionary file format and package versions."""
    from how_policy.dictionary import FORMAT_VERSION
    from how_policy.features import make_feature

    versions = dict(versions or package_versions())
    return digest({"format": DICTIONARY_CACHE_FORMAT, "dataset": dataset_key(task, s, versions),
                   "feature": s.feature, "feature_params": make_feature(s.feature).config()["params"],
                   "n_pairs": s.n_pairs, "n_words": s.n_words, "seed": s.seed,
                   "fit_frames": s.fit_frames, **({"pairs": s.pairs} if s.pairs != "random" else {}),
                   **({"local_stride": s.local_stride} if s.local_stride is not None else {}),
                   **({"kmeans_dims": s.kmeans_dims} if s.kmeans_dims is not None else {}),
                   "dictionary_format": FORMAT_VERSION, "versions": versions})


@dataclass(frozen=True)
class DictionaryJob:
    """A dictionary to build: where it goes and what decides it."""

    task: str
    settings: DictionarySettings
    key: str
    path: str
    dataset_root: str
    dataset_id: str

    def payload(self) -> dict[str, Any]:
        """The job as plain data (what a worker process or Ray task is given)."""
        return {**asdict(self), "settings": asdict(self.settings)}


def dictionary_job(task: str, s: DictionarySettings, cache: Path, versions: Mapping[str, Any] | None = None) \
        -> DictionaryJob:
    """Where ``task``'s dictionary of build ``s`` and its demonstrations are cached under ``cache``; the
    dictionary is a shipped one (:mod:`cloth_eval.shipped`) where the cache has none of its key."""
    from cloth_eval.datasets import default_dataset_id

    versions = dict(versions or package_versions())
    key = dictionary_key(task, s, versions)
    short = default_dataset_id(task, "expert", s.seeds).split("/")[1].split("-")[0]
    path = Path(cache) / "dictionaries" / f"{task}-{s.feature}-{key[:16]}.npz"
    if not path.is_file():  # a dictionary that ships with the package under the same key
        path = shipped_file(path.name) or path
    return DictionaryJob(task=task, settings=s, key=key, path=str(path),
                         dataset_root=str(Path(cache) / "datasets"),
                         dataset_id=f"sweep/{short}-expert-{dataset_key(task, s, versions)[:16]}-v0")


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

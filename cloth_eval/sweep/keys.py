"""Content hashes of the sweep: canonical-JSON digests, the package versions that enter every
config hash, and the keys that name cached demonstration datasets and dictionaries."""

from __future__ import annotations

import hashlib
import json
from typing import Any, Iterable, Mapping

from cloth_eval.reports import json_default
from cloth_eval.reports import package_versions as _package_versions
from cloth_eval.sweep.config import DictionarySettings

ROW_FORMAT = "cloth_servo_suite.sweep_row/2"
"""The format of a row (:mod:`cloth_eval.sweep.rows`): ``label`` names the row's method entry, ``method``
its registry method."""
ROW_FORMAT_1 = "cloth_servo_suite.sweep_row/1"
"""The rows before format 2 (``method`` the label, ``registry_method`` the registry method); they still read."""
CELL_FORMAT = ROW_FORMAT_1
"""The format tag hashed into every config hash (what decides a cell's episodes), unchanged since rows of
format 1, so that their hashes stay valid."""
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
    """The content hash of a sweep's demonstration dataset (what decides its episodes): the task and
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

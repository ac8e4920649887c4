"""Resumable evaluation sweeps: tasks x methods x seeds x conditions, one JSON line per episode.

    from cloth_eval.sweep import load_config, run_sweep
    result = run_sweep(load_config("benchmarks/configs/quick.yml"), "outputs/sweeps/quick")

or from the command line (:mod:`benchmarks.sweep`)::

    python -m benchmarks.sweep CONFIG.yml [--backend local|ray] [--out DIR] [--workers N]
    python -m benchmarks.sweep --quick                # benchmarks/configs/quick.yml

Config (YAML; every key but ``tasks``, ``seeds`` and ``methods`` is optional)::

    name: quick                         # default: the file's stem; the default --out is outputs/sweeps/<name>
    tasks: [ClothFold-v0, ClothPlace-v0]  # task ids, "all", or {tag: robot}
    seeds: 2000-2004                    # evaluation seeds ("a-b,c" or a list), all in `seed_split`
    seed_split: test                    # "test" (default) or "validation" (e.g. to choose gains)
    max_steps: null                     # cap on every episode's length (null: each task's own limit)
    conditions:                         # default: one condition "default" (the task's own settings)
      - {name: default}
      - {name: stretchable, material: stretchable}       # a preset of cloth_envs.MATERIALS
      - {name: visuals, randomize_visuals: true}
      - {name: physics, randomize_physics: true}
      - {name: fast-human, human_speed: 1.5}             # human tasks only; other tasks skip it
    methods:
      - method: expert                  # a name of cloth_eval.policies.POLICIES (a bare "expert" works too)
      - method: how
        name: how                       # the label in rows and tables (default: the method); unique
        goal_mode: null                 # the env's goal mode (null: the task's own); may be per task
        params:                         # the method's parameters (make_policy); a mapping of task
          gain: {ClothFold-v0: 2.0, ClothPlace-v0: 0.5, default: 1.0}   # ids (+ "default") is per task
        dictionary: {n_words: 64}       # servos only: overrides of the `dictionary` section below; may
                                        # be per task: {ClothPlace-v0: {seeds: 0-59}, default: {}}
        camera: null                    # the camera of this method's envs and dictionary demos ("wide");
                                        # may be per task: {ClothPlace-v0: wide, default: null}
      - method: ppo
        params: {model: "outputs/rl/ppo/{task}/seed0"}  # "{task}" is replaced by the task id
    dictionary:                         # how the servos' dictionaries are built (unless params.dictionary
      seeds: 0-19                       # names a file): expert demonstrations of these seeds (demos split)
      feature: how+hog
      n_pairs: 5000
      n_words: 300
      seed: 0
      fit_frames: 64
      max_steps: null                   # demonstration length (null: the task's own)
      noise: 0.02                       # the collection's exploration offset (cloth_eval.datasets.collect)
      materials: []                     # demonstrations of these materials, mixed (empty: the task's own)
      randomize_visuals: false          # record the demonstrations with randomized visuals
    report:
      bootstrap_reps: 2000              # stratified-bootstrap resamples of the intervals
      seed: 0
      pools: {}                         # name: [label, ...], a row of those methods' rows together

Relative paths (``model``, ``dictionary``) are read from the current directory. A method needing a
run folder (``ppo``, ``sac``) that does not exist is skipped with a message; so is a condition
that does not apply to a task (``human_speed`` on a robot task).

Rows and resume. Every finished episode is appended to ``<out>/rows.jsonl`` as one JSON line
(written with one ``write``, then flush and fsync) by the sweep's one writing process (an
exclusive lock on ``<out>/.sweep.lock`` stops a second sweep on the same folder). A row is keyed
by ``(task, method, condition, seed, config_hash)`` and carries return, success, normalized
performance, steps, wall time, the controller's median ``predict`` latency (``latency_median_ms``,
the first step, which also computes the goal features, apart), the task metrics, the parameters
as hashed (a dictionary or model by its hash, not its path), the env kwargs, package versions,
numpy's BLAS kernel set (``blas``, :func:`cloth_eval.reports.blas_kernels`: not hashed, but
``summary.md`` flags rows of more than one), the git revision, a format version and its own
SHA-256. A restarted sweep reads the file, skips every key it holds and runs the rest, so a
killed sweep loses at most the episodes that were running. A half-written last line (the process
died inside ``write``) is cut off and its episode runs again; a damaged line elsewhere, or a row
whose checksum fails, stops the sweep with the line number. Episodes that raise are not written
(they run again on the next start); they are listed in ``<out>/failures.jsonl`` and make the
sweep exit non-zero.

Config hashing. ``config_hash`` is computed per cell (task, method entry, condition) from
everything that decides its episodes except the seed: the registry method, the resolved
parameters (a dictionary file or RL model by its SHA-256, a built dictionary by its cache key),
the goal mode, every env kwarg (the method's and the condition's), ``max_steps`` and the versions
of :data:`VERSION_PACKAGES`. Adding seeds, tasks, methods or conditions therefore keeps the rows
already run; changing a gain, a material or a package version gives that cell a new hash, and its
old rows are never read as current ones. Old rows stay in ``rows.jsonl`` (the file is an
append-only log); the summary uses only rows whose key belongs to the current plan and says how
many others it ignored. The git revision is recorded in each row but not hashed (each commit would
otherwise re-run everything). Labels (``name``) and condition names are part of the key, not of
the hash.

Dictionaries. Servo methods (``how``, ``interaction``, ``broyden``) without a ``dictionary``
parameter get one built by the sweep (:func:`build_dictionary`): expert demonstrations of the
``dictionary.seeds`` (demos split) are collected into ``<out>/cache/datasets`` and the dictionary
is written to ``<out>/cache/dictionaries/<task>-<feature>-<key>.npz``, where ``key`` is
:func:`dictionary_key`, a SHA-256 of the task, seeds, feature, n_pairs, n_words, seed,
fit_frames, demonstration length, noise, file formats and package versions. A file with the key
is reused (checked on load); the demonstrations are cached by their own, smaller key, so a new
``n_words`` does not re-collect them. Only dictionaries of cells with rows left are built: first
every demonstration dataset they read, each once (across the workers), then the dictionaries.

Backends. ``local`` (default): a ``concurrent.futures.ProcessPoolExecutor`` of ``workers``
processes started with the ``spawn`` context (a process that rendered must not fork); each worker
keeps the env and policy of its last cell, and exits on its own if the sweep process dies.
``workers=0`` runs everything in this process. ``ray``: the same rows as Ray tasks (one CPU
each) on a local Ray instance (``ray.init(num_cpus=workers)``) or an existing cluster
(``ray_address``; its workers need this package and, for servo methods, the output folder).
Both give the same rows up to the :data:`VOLATILE_FIELDS` (wall times and bookkeeping).

Report (:func:`write_summary`, after every run): ``<out>/summary.md`` with a table per task (mean,
IQM and success with 95% stratified-bootstrap intervals from ``rliable``), an all-tasks table,
``summary.json`` with the same numbers, and PNG plots: ``bars.png`` (per task, mean normalized
performance with its interval, IQM as a dot), ``performance_profile.png`` (rliable score
distributions, one panel per condition) and ``learning_curves.png`` (RL runs with an ``eval.csv``,
:func:`cloth_eval.plots.learning_curves`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import sys
import threading
import time
import traceback
import warnings
from collections import Counter
from dataclasses import dataclass, field, replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence

import numpy as np

from cloth_eval.reports import blas_kernels, file_sha256, git_revision, json_default, write_json
from cloth_eval.reports import package_versions as _package_versions
from cloth_eval.seeds import SPLITS, parse_seeds, split_of

CONFIG_FORMAT = "cloth_servo_suite.sweep_config/1"
ROW_FORMAT = "cloth_servo_suite.sweep_row/1"
DICTIONARY_CACHE_FORMAT = "cloth_servo_suite.sweep_dictionary/1"
VERSION_PACKAGES = ("cloth-servo-suite", "mujoco", "numpy", "numba", "gymnasium", "opencv-python-headless",
                    "scikit-learn", "scipy", "minari", "stable-baselines3", "torch")
"""Distributions whose versions go into every config hash and dictionary key (with Python's)."""
CONDITION_KEYS = ("material", "randomize_visuals", "randomize_physics", "human_speed")
KEY_FIELDS = ("task", "method", "condition", "seed", "config_hash")
VOLATILE_FIELDS = ("wall_s", "latency_median_ms", "latency_first_ms", "finished_at", "backend", "git_revision",
                   "row_sha256")
"""Row fields that legitimately differ between two runs of the same row (times and bookkeeping)."""
BACKENDS = ("local", "ray")
SEED_SPLITS = ("test", "validation")
ROWS_FILE = "rows.jsonl"

_TOP_KEYS = ("name", "tasks", "seeds", "seed_split", "max_steps", "conditions", "methods", "dictionary", "report")
_METHOD_KEYS = ("method", "name", "params", "goal_mode", "dictionary", "camera", "env")
_RECIPE_KEYS = ("recipe", "name")  # a method entry naming a recipe of cloth_eval.recipes
_DICT_KEYS = ("seeds", "feature", "n_pairs", "n_words", "seed", "fit_frames", "max_steps", "noise", "materials",
              "randomize_visuals", "pairs", "local_stride", "kmeans_dims")
_DICT_ENV_FIELDS = ("randomize_visuals", "camera")  # DictionarySettings fields that are env kwargs of the demos
_REPORT_KEYS = ("bootstrap_reps", "seed", "pools")


# --------------------------------------------------------------------------------------------
# the config
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Condition:
    """Env settings of one condition (None: the task's own). ``human_speed`` applies to human tasks only."""

    name: str = "default"
    material: str | None = None
    randomize_visuals: bool | None = None
    randomize_physics: bool | None = None
    human_speed: float | None = None

    def env_kwargs(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in CONDITION_KEYS if getattr(self, k) is not None}

    def applies_to(self, task: str) -> bool:
        import cloth_envs

        return self.human_speed is None or cloth_envs.TASKS[task].human


@dataclass(frozen=True)
class DictionarySettings:
    """How a servo's dictionary is built: expert demonstrations of ``seeds`` (demos split), then
    :func:`cloth_eval.dictionaries.build_from_trajectories`. ``materials``: the seeds are recorded
    once per material preset and the dictionary is built from all of them (empty: the task's own
    material). ``randomize_visuals``: the demonstrations are recorded with randomized visuals (cloth
    colour, light, camera jitter drawn per seed). ``camera``: the camera of the demonstrations
    (``None``: the env's default; set from the method's ``camera``). ``pairs``: which frames make a
    word sample (``how_policy.dictionary.PAIRINGS``: ``"random"``, the paper's Algorithm 2,
    ``"final"``, each frame with its demonstration's last frame, or ``"next"``, with the next frame
    where the demonstration passes a goal of the task's sequence). ``local_stride``: also store the
    goal-local words of every ``local_stride``-th frame (for a servo's ``local_demos``; None: none).
    ``kmeans_dims``: K-means on that many principal components of the words (None: the full features)."""

    seeds: tuple[int, ...] = tuple(range(20))
    feature: str = "how+hog"
    n_pairs: int = 5000
    n_words: int = 300
    seed: int = 0
    fit_frames: int = 64
    max_steps: int | None = None
    noise: float = 0.02
    materials: tuple[str, ...] = ()
    randomize_visuals: bool = False
    camera: str | None = None
    pairs: str = "random"
    local_stride: int | None = None
    kmeans_dims: int | None = None

    def demo_env_kwargs(self) -> dict[str, Any]:
        """The env kwargs of the demonstrations beyond the material (only those set)."""
        return {k: getattr(self, k) for k in _DICT_ENV_FIELDS if getattr(self, k) not in (None, False)}


@dataclass(frozen=True)
class ReportSettings:
    """``pools``: ``(name, (label, ...))`` pairs; a pool's rows are its methods' rows taken together
    (e.g. one servo with dictionaries of several random seeds), reported as one more row."""

    bootstrap_reps: int = 2000
    seed: int = 0
    pools: tuple[tuple[str, tuple[str, ...]], ...] = ()


@dataclass(frozen=True)
class MethodEntry:
    """One method of the sweep. ``params`` and ``goal_mode`` may hold per-task mappings
    (:func:`per_task`); ``dictionary`` (servos only) is the method's own dictionary settings, one
    for every task or a ``{task: settings}`` mapping (a task without an entry: the sweep's);
    ``camera`` is the camera of the method's envs and of its dictionary's demonstrations, one
    for every task or a ``{task: camera}`` mapping (None: the env's default). ``env``: further
    keyword arguments of the method's envs (not of its demonstrations), per task (the config's
    section is one mapping for every task or a ``{task: mapping}`` one, e.g. ClothPlace-v0's
    ``intermediate_goals``)."""

    label: str
    method: str
    params: Mapping[str, Any] = field(default_factory=dict)
    goal_mode: Any = None
    dictionary: DictionarySettings | Mapping[str, DictionarySettings] | None = None
    camera: str | Mapping[str, str | None] | None = None
    env: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def env_for(self, task: str) -> dict[str, Any]:
        return dict(self.env.get(task, {}))

    def camera_for(self, task: str) -> str | None:
        return self.camera.get(task) if isinstance(self.camera, Mapping) else self.camera

    def dictionary_for(self, task: str) -> DictionarySettings | None:
        return self.dictionary.get(task) if isinstance(self.dictionary, Mapping) else self.dictionary


@dataclass(frozen=True)
class SweepConfig:
    """A validated sweep config (:func:`parse_config`)."""

    name: str
    tasks: tuple[str, ...]
    seeds: tuple[int, ...]
    methods: tuple[MethodEntry, ...]
    conditions: tuple[Condition, ...] = (Condition(),)
    seed_split: str = "test"
    max_steps: int | None = None
    dictionary: DictionarySettings = field(default_factory=DictionarySettings)
    report: ReportSettings = field(default_factory=ReportSettings)
    source: str | None = None

    def as_dict(self) -> dict[str, Any]:
        """The resolved config as plain data (for ``plan.json``)."""
        from dataclasses import asdict

        return asdict(self)


def _fail(where: str, value: Any, allowed: str) -> ValueError:
    return ValueError(f"config {where}: got {value!r}; {allowed}")


def _check_keys(where: str, data: Any, allowed: Sequence[str]) -> Mapping[str, Any]:
    if not isinstance(data, Mapping):
        raise _fail(where, data, f"expected a mapping with keys {list(allowed)}")
    unknown = [k for k in data if k not in allowed]
    if unknown:
        raise ValueError(f"config {where}: unknown key(s) {unknown}; allowed: {list(allowed)}")
    return data


def _int(where: str, value: Any, low: int | None = None, none: bool = False) -> int | None:
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise _fail(where, value, "expected an integer" + (" or null" if none else ""))
    if low is not None and value < low:
        raise _fail(where, value, f"expected an integer >= {low}")
    return int(value)


def _bool(where: str, value: Any) -> bool | None:
    if value is None or isinstance(value, bool):
        return value
    raise _fail(where, value, "expected true, false or null")


def _float(where: str, value: Any, positive: bool = False, none: bool = False) -> float | None:
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise _fail(where, value, "expected a finite number")
    if positive and value <= 0:
        raise _fail(where, value, "expected a number > 0")
    return float(value)


def _name(where: str, value: Any) -> str:
    if not isinstance(value, str) or not value.strip() or any(c in value for c in "\n\r|"):
        raise _fail(where, value, "expected a non-empty one-line string without '|'")
    return value


def _seeds(where: str, value: Any, split: str) -> tuple[int, ...]:
    if isinstance(value, bool) or value is None:
        raise _fail(where, value, "expected seeds like '2000-2019', '2000,2005' or a list of integers")
    if isinstance(value, int):
        value = [value]
    try:
        seeds = parse_seeds(value if isinstance(value, str) else [_int(where, v) for v in value])
    except (ValueError, TypeError) as exc:
        raise ValueError(f"config {where}: {exc}") from None
    if len(set(seeds)) != len(seeds):
        raise _fail(where, value, "seeds must not repeat")
    r = SPLITS[split]
    for s in seeds:
        try:
            got = split_of(s)
        except ValueError:
            got = "no split"
        if got != split:
            raise ValueError(f"config {where}: seed {s} lies in {got!r}, not in the {split} split "
                             f"{r.start}-{r.stop - 1} (cloth_eval.seeds keeps training and evaluation seeds disjoint)")
    return tuple(seeds)


def _tasks(value: Any) -> tuple[str, ...]:
    import cloth_envs

    known = cloth_envs.task_ids()
    if value == "all":
        return tuple(known)
    if isinstance(value, Mapping):
        _check_keys("tasks", value, ("tag",))
        tags = sorted({t for s in cloth_envs.TASKS.values() for t in s.tags})
        if value.get("tag") not in tags:
            raise _fail("tasks.tag", value.get("tag"), f"choose one of {tags}")
        return tuple(cloth_envs.task_ids(value["tag"]))
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, Sequence) or not value:
        raise _fail("tasks", value, f"expected 'all', {{tag: ...}} or a non-empty list of {known}")
    for i, t in enumerate(value):
        if t not in known:
            raise _fail(f"tasks[{i}]", t, f"choose from {known}")
    if len(set(value)) != len(value):
        raise _fail("tasks", value, "tasks must not repeat")
    return tuple(value)


def _is_per_task(value: Any) -> bool:
    return isinstance(value, Mapping)


def per_task(value: Any, task: str) -> Any:
    """A config value for ``task``: a mapping's entry for the task (else its ``default``), a string
    with ``{task}`` replaced, anything else as it is."""
    if isinstance(value, Mapping):
        return value[task] if task in value else value["default"]
    if isinstance(value, str):
        return value.replace("{task}", task)
    return value


def _method_env(where: str, value: Any, tasks: Sequence[str]) -> dict[str, dict[str, Any]]:
    """A method's ``env`` section, resolved per task (:func:`per_task`; a mapping is per task when
    all its keys are task ids or ``default``) and checked: env kwargs the task's env class takes,
    none that the sweep sets elsewhere (``obs_mode``; ``camera``, ``goal_mode``, the conditions' keys)."""
    import inspect

    import cloth_envs
    from cloth_envs.env import ClothEnv

    if value is None:
        return {t: {} for t in tasks}
    if not isinstance(value, Mapping):
        raise _fail(where, value, "expected a mapping of env keyword arguments (or of task ids to such mappings)")
    per = bool(value) and all(k in cloth_envs.TASKS or k == "default" for k in value)
    if per:
        _check_per_task(where, value, tasks)
    out = {}
    for t in tasks:
        kw = per_task(value, t) if per else value
        if not isinstance(kw, Mapping):
            raise _fail(f"{where}.{t}" if per else where, kw, "expected a mapping of env keyword arguments")
        module, name = cloth_envs.TASKS[t].entry_point.split(":")
        cls = getattr(__import__(module, fromlist=[name]), name)
        takes = {p for c in (cls, ClothEnv) for p in inspect.signature(c.__init__).parameters} - {"self", "kwargs"}
        for k in kw:
            if k in ("obs_mode", "camera", "goal_mode") or k in CONDITION_KEYS:
                raise _fail(f"{where}.{k}", kw[k], f"{k!r} is set by the sweep (the method's obs mode, its "
                            "'camera' or 'goal_mode' key, or a condition), not by a method's env section")
            if k not in takes:
                raise _fail(f"{where}.{k}", kw[k], f"{t} takes no env argument {k!r}; it takes {sorted(takes)}")
        out[t] = dict(kw)
    return out


def _check_per_task(where: str, value: Any, tasks: Sequence[str]) -> None:
    if not _is_per_task(value):
        return
    import cloth_envs

    known = list(cloth_envs.TASKS) + ["default"]
    for k in value:
        if k not in known:
            raise _fail(f"{where}", dict(value), f"a per-task mapping has task ids or 'default' as keys, not {k!r}; "
                        f"the ids are {list(cloth_envs.TASKS)}")
    missing = [t for t in tasks if t not in value]
    if missing and "default" not in value:
        raise _fail(where, dict(value), f"no value for task(s) {missing}; add them or a 'default'")


def _dictionary(where: str, data: Any, base: DictionarySettings) -> DictionarySettings:
    d = _check_keys(where, data or {}, _DICT_KEYS)
    out = base
    if "seeds" in d:
        out = replace(out, seeds=_seeds(f"{where}.seeds", d["seeds"], "demos"))
    if "feature" in d:
        from how_policy.features import make_feature

        try:
            make_feature(d["feature"])
        except (ValueError, TypeError, KeyError) as exc:
            raise _fail(f"{where}.feature", d["feature"], f"expected a how_policy feature name such as "
                        f"'how+hog' ({exc})") from None
        out = replace(out, feature=d["feature"])
    for k, low in (("n_pairs", 1), ("n_words", 1), ("seed", 0), ("fit_frames", 1)):
        if k in d:
            out = replace(out, **{k: _int(f"{where}.{k}", d[k], low)})
    if "max_steps" in d:
        out = replace(out, max_steps=_int(f"{where}.max_steps", d["max_steps"], 1, none=True))
    if "noise" in d:
        noise = _float(f"{where}.noise", d["noise"])
        if noise < 0:
            raise _fail(f"{where}.noise", noise, "expected a number >= 0")
        out = replace(out, noise=noise)
    if "materials" in d:
        import cloth_envs

        mats = d["materials"]
        if not isinstance(mats, (list, tuple)) or len(set(map(str, mats))) != len(mats) or \
                any(m not in cloth_envs.MATERIALS for m in mats):
            raise _fail(f"{where}.materials", mats,
                        f"expected a list of distinct presets of {sorted(cloth_envs.MATERIALS)}")
        out = replace(out, materials=tuple(mats))
    if "randomize_visuals" in d:
        if not isinstance(d["randomize_visuals"], bool):
            raise _fail(f"{where}.randomize_visuals", d["randomize_visuals"], "expected true or false")
        out = replace(out, randomize_visuals=d["randomize_visuals"])
    if "pairs" in d:
        from how_policy.dictionary import PAIRINGS

        if d["pairs"] not in PAIRINGS:
            raise _fail(f"{where}.pairs", d["pairs"], f"choose one of {list(PAIRINGS)}")
        out = replace(out, pairs=d["pairs"])
    if "local_stride" in d:
        out = replace(out, local_stride=_int(f"{where}.local_stride", d["local_stride"], 1, none=True))
    if "kmeans_dims" in d:
        out = replace(out, kmeans_dims=_int(f"{where}.kmeans_dims", d["kmeans_dims"], 1, none=True))
    return out


def _condition(i: int, data: Any) -> Condition:
    import cloth_envs

    where = f"conditions[{i}]"
    d = _check_keys(where, data, ("name",) + CONDITION_KEYS)
    material = d.get("material")
    if material is not None and material not in cloth_envs.MATERIALS:
        raise _fail(f"{where}.material", material, f"choose one of {sorted(cloth_envs.MATERIALS)}")
    c = Condition(
        name="",
        material=material,
        randomize_visuals=_bool(f"{where}.randomize_visuals", d.get("randomize_visuals")),
        randomize_physics=_bool(f"{where}.randomize_physics", d.get("randomize_physics")),
        human_speed=_float(f"{where}.human_speed", d.get("human_speed"), positive=True, none=True),
    )
    default_name = ",".join(f"{k}={v}" for k, v in c.env_kwargs().items()) or "default"
    return replace(c, name=_name(f"{where}.name", d.get("name", default_name)))


def _method(i: int, data: Any, tasks: Sequence[str], dictionary: DictionarySettings) -> MethodEntry:
    import cloth_envs

    from cloth_eval.policies import POLICIES, RL_METHODS, SERVO_METHODS

    where = f"methods[{i}]"
    if isinstance(data, str):
        data = {"method": data}
    if isinstance(data, Mapping) and "recipe" in data:
        from cloth_eval.recipes import method_entry

        _check_keys(where, data, _RECIPE_KEYS)
        try:
            data = method_entry(data["recipe"], tasks, data.get("name"))
        except ValueError as exc:
            raise ValueError(f"config {where}.recipe: {exc}") from None
    d = _check_keys(where, data, _METHOD_KEYS)
    method = d.get("method")
    if method not in POLICIES:
        raise _fail(f"{where}.method", method, f"choose one of {sorted(POLICIES)}")
    spec = POLICIES[method]
    label = _name(f"{where}.name", d.get("name", method))
    params = d.get("params") or {}
    if not isinstance(params, Mapping):
        raise _fail(f"{where}.params", params, "expected a mapping of parameter names to values")
    unknown = [k for k in params if k not in spec.params]
    if unknown:
        raise ValueError(f"config {where}.params: method {method!r} takes no parameter(s) {unknown}; "
                         f"it takes {list(spec.params)}")
    for k, v in params.items():
        _check_per_task(f"{where}.params.{k}", v, tasks)
    required = [k for k in spec.required if k not in params and not (k == "dictionary" and method in SERVO_METHODS)]
    if required:
        raise ValueError(f"config {where}.params: method {method!r} needs {required}"
                         + (" (a run folder, e.g. outputs/rl/ppo/{task}/seed0)" if method in RL_METHODS else ""))
    goal_mode = d.get("goal_mode")
    _check_per_task(f"{where}.goal_mode", goal_mode, tasks)
    for t in tasks:
        gm = per_task(goal_mode, t)
        modes = cloth_envs.TASKS[t].goal_modes
        if gm is not None and gm not in modes:
            raise _fail(f"{where}.goal_mode", gm, f"{t} supports the goal modes {list(modes)}")
    own = d.get("dictionary")
    if "dictionary" in d:
        if method not in SERVO_METHODS:
            raise ValueError(f"config {where}.dictionary: only the servo methods {list(SERVO_METHODS)} use "
                             f"a dictionary, not {method!r}")
        if "dictionary" in params:
            raise ValueError(f"config {where}: give params.dictionary (a file) or a dictionary section "
                             "(build settings), not both")
    dict_per_task = _is_per_task(own) and bool(own) and not any(k in _DICT_KEYS for k in own)
    if dict_per_task:
        _check_per_task(f"{where}.dictionary", own, tasks)
    camera = d.get("camera")
    _check_per_task(f"{where}.camera", camera, tasks)
    from cloth_envs.simulator import CAMERAS

    task_cameras = {t: per_task(camera, t) for t in tasks}
    for cam in task_cameras.values():
        if cam is not None and cam not in CAMERAS:
            raise _fail(f"{where}.camera", cam, f"choose one of {list(CAMERAS)}")
    cameras = task_cameras if _is_per_task(camera) else camera
    own_dicts: dict[str, DictionarySettings | None] = {}
    for t in tasks:  # resolved per task: the dictionary sees what the servo sees
        section = per_task(own, t) if dict_per_task else own
        where_t = f"{where}.dictionary" + (f".{t if t in own else 'default'}" if dict_per_task else "")
        settings = _dictionary(where_t, section, dictionary) if "dictionary" in d else None
        cam = task_cameras[t]
        if cam is not None and method in SERVO_METHODS:
            settings = replace(settings or dictionary, camera=cam)
        own_dicts[t] = settings
    if not any(v is not None for v in own_dicts.values()):
        own_dict = None
    elif dict_per_task or _is_per_task(camera):
        own_dict = own_dicts
    else:
        own_dict = next(iter(own_dicts.values()))
    return MethodEntry(label=label, method=method, params=dict(params), goal_mode=goal_mode, dictionary=own_dict,
                       camera=cameras, env=_method_env(f"{where}.env", d.get("env"), tasks))


def _pools(data: Any, labels: Sequence[str]) -> tuple[tuple[str, tuple[str, ...]], ...]:
    if not isinstance(data, Mapping):
        raise _fail("report.pools", data, "expected a mapping of pool name -> list of method labels")
    out = []
    for name, members in data.items():
        where = f"report.pools.{name}"
        name = _name(where, name)
        if name in labels:
            raise _fail(where, name, "a pool's name must differ from every method label")
        if not isinstance(members, Sequence) or isinstance(members, str) or len(members) < 2 \
                or len(set(members)) != len(members):
            raise _fail(where, members, "expected a list of two or more different method labels")
        unknown = [m for m in members if m not in labels]
        if unknown:
            raise _fail(where, unknown, f"not method labels of this config; choose from {list(labels)}")
        out.append((name, tuple(members)))
    return tuple(out)


def parse_config(data: Any, name: str = "sweep", source: str | None = None) -> SweepConfig:
    """Validate a config mapping (the YAML's content); ValueError naming the key, the value and
    what is allowed."""
    d = _check_keys("(top level)", data, _TOP_KEYS)
    for k in ("tasks", "seeds", "methods"):
        if k not in d:
            raise ValueError(f"config: missing required key {k!r} (the keys are {list(_TOP_KEYS)})")
    name = _name("name", d.get("name", name))
    split = d.get("seed_split", "test")
    if split not in SEED_SPLITS:
        raise _fail("seed_split", split, f"choose one of {list(SEED_SPLITS)} (evaluation seeds)")
    tasks = _tasks(d["tasks"])
    seeds = _seeds("seeds", d["seeds"], split)
    max_steps = _int("max_steps", d.get("max_steps"), 1, none=True)
    dictionary = _dictionary("dictionary", d.get("dictionary"), DictionarySettings())
    rep = _check_keys("report", d.get("report") or {}, _REPORT_KEYS)
    raw_conditions = d.get("conditions") or [{"name": "default"}]
    if not isinstance(raw_conditions, Sequence) or isinstance(raw_conditions, str):
        raise _fail("conditions", raw_conditions, "expected a list of mappings")
    conditions = tuple(_condition(i, c) for i, c in enumerate(raw_conditions))
    names = [c.name for c in conditions]
    if len(set(names)) != len(names):
        raise _fail("conditions", names, "condition names must be unique")
    raw_methods = d["methods"]
    if not isinstance(raw_methods, Sequence) or isinstance(raw_methods, str) or not raw_methods:
        raise _fail("methods", raw_methods, "expected a non-empty list of method entries")
    methods = tuple(_method(i, m, tasks, dictionary) for i, m in enumerate(raw_methods))
    labels = [m.label for m in methods]
    if len(set(labels)) != len(labels):
        raise _fail("methods", labels, "method labels must be unique: give entries of the same method a `name`")
    report = ReportSettings(bootstrap_reps=_int("report.bootstrap_reps", rep.get("bootstrap_reps", 2000), 10),
                            seed=_int("report.seed", rep.get("seed", 0), 0),
                            pools=_pools(rep.get("pools") or {}, labels))
    return SweepConfig(name=name, tasks=tasks, seeds=seeds, methods=methods, conditions=conditions,
                       seed_split=split, max_steps=max_steps, dictionary=dictionary, report=report, source=source)


def load_config(path: str | os.PathLike) -> SweepConfig:
    """Read and validate a YAML config (``name`` defaults to the file's stem)."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no sweep config at {path}")
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({exc})") from None
    return parse_config(data, name=path.stem, source=str(path))


# --------------------------------------------------------------------------------------------
# hashing and provenance
# --------------------------------------------------------------------------------------------
def digest(obj: Any) -> str:
    """SHA-256 (hex) of ``obj`` as canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=json_default)
    return hashlib.sha256(text.encode()).hexdigest()


def package_versions(names: Iterable[str] = VERSION_PACKAGES) -> dict[str, str | None]:
    """The versions that enter the config hash (:data:`VERSION_PACKAGES`, plus Python's)."""
    return _package_versions(names)


def dataset_key(task: str, s: DictionarySettings, versions: Mapping[str, Any] | None = None) -> str:
    """The content hash of a sweep's demonstration dataset (what decides its episodes)."""
    from cloth_eval.datasets import DATASET_FORMAT
    from cloth_eval.envs import task_name

    return digest({"format": DICTIONARY_CACHE_FORMAT, "task": task_name(task), "source": "expert",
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


# --------------------------------------------------------------------------------------------
# the plan: cells (task x method x condition) with their hashes
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class DictionaryJob:
    """A dictionary the sweep builds: where it goes and what decides it."""

    task: str
    settings: DictionarySettings
    key: str
    path: str
    dataset_root: str
    dataset_id: str

    def payload(self) -> dict[str, Any]:
        from dataclasses import asdict

        return {**asdict(self), "settings": asdict(self.settings)}


@dataclass(frozen=True)
class Cell:
    """One (task, method entry, condition) of the plan; ``job`` is what a worker needs to run it."""

    task: str
    label: str
    method: str
    condition: str
    config_hash: str
    job: Mapping[str, Any]
    dictionary: DictionaryJob | None = None

    def key(self, seed: int) -> tuple:
        return (self.task, self.label, self.condition, int(seed), self.config_hash)


@dataclass(frozen=True)
class Plan:
    config: SweepConfig
    out: Path
    cells: tuple[Cell, ...]
    skipped: tuple[str, ...]
    versions: Mapping[str, Any]

    @property
    def seeds(self) -> tuple[int, ...]:
        return self.config.seeds

    @property
    def rows_expected(self) -> int:
        return len(self.cells) * len(self.seeds)

    def keys(self) -> set[tuple]:
        return {c.key(s) for c in self.cells for s in self.seeds}

    def describe(self) -> str:
        """A few lines: what runs, how many episodes, what is skipped."""
        cfg = self.config
        lines = [f"sweep {cfg.name!r}: {len(cfg.tasks)} task(s) x {len(cfg.methods)} method(s) x "
                 f"{len(cfg.conditions)} condition(s) x {len(cfg.seeds)} seed(s) -> {len(self.cells)} cells, "
                 f"{self.rows_expected} episodes"]
        builds = {c.dictionary.key for c in self.cells if c.dictionary is not None}
        if builds:
            s = next(c.dictionary.settings for c in self.cells if c.dictionary is not None)
            lines.append(f"  {len(builds)} dictionary(ies) built from expert demos (e.g. {len(s.seeds)} seeds, "
                         f"{s.n_pairs} pairs, {s.n_words} words)")
        lines += [f"  skipped: {m}" for m in self.skipped]
        return "\n".join(lines)


def _rl_model(params: Mapping[str, Any]) -> tuple[str | None, str]:
    """(SHA-256 of the run's model file, None) or (None, why it cannot be used)."""
    from cloth_eval.rl_models import _model_file, run_config

    try:
        run_config(params["model"])
        return file_sha256(_model_file(params["model"])), ""
    except (FileNotFoundError, ValueError, OSError) as exc:
        return None, str(exc)


def make_plan(config: SweepConfig, out: str | os.PathLike, versions: Mapping[str, Any] | None = None) -> Plan:
    """Resolve every cell's parameters, env kwargs and config hash (nothing is run or built)."""
    import cloth_envs

    from cloth_eval.datasets import default_dataset_id
    from cloth_eval.policies import RL_METHODS, SERVO_METHODS, get_spec

    out = Path(out)
    versions = dict(versions or package_versions())
    cells: list[Cell] = []
    skipped: list[str] = []
    for task in config.tasks:
        for entry in config.methods:
            spec = get_spec(entry.method)
            params = {k: per_task(v, task) for k, v in entry.params.items()}
            params = {k: v for k, v in params.items() if v is not None}
            hashed = dict(params)
            job_dict = None
            if entry.method in SERVO_METHODS:
                if "dictionary" in params:
                    p = Path(params["dictionary"])
                    if not p.is_file():
                        raise ValueError(f"config method {entry.label!r} on {task}: params.dictionary "
                                         f"{str(p)!r} is not a file")
                    hashed["dictionary"] = {"sha256": file_sha256(p)}
                else:
                    s = entry.dictionary_for(task) or config.dictionary
                    key = dictionary_key(task, s, versions)
                    short = default_dataset_id(task, "expert", s.seeds).split("/")[1].split("-")[0]
                    job_dict = DictionaryJob(
                        task=task, settings=s, key=key,
                        path=str(out / "cache" / "dictionaries" / f"{task}-{s.feature}-{key[:16]}.npz"),
                        dataset_root=str(out / "cache" / "datasets"),
                        dataset_id=f"sweep/{short}-expert-{dataset_key(task, s, versions)[:16]}-v0")
                    params["dictionary"] = job_dict.path
                    hashed["dictionary"] = {"built": key}
            if entry.method in RL_METHODS:
                sha, why = _rl_model(params)
                if sha is None:
                    skipped.append(f"{entry.label} on {task}: {why} (train it with python -m scripts.train_rl)")
                    continue
                hashed["model"] = {"sha256": sha}
            method_env = spec.env_kwargs(params)
            goal_mode = per_task(entry.goal_mode, task) or cloth_envs.TASKS[task].goal_mode
            for cond in config.conditions:
                if not cond.applies_to(task):
                    skipped.append(f"condition {cond.name!r} on {task}: human_speed applies to human tasks only")
                    continue
                camera = entry.camera_for(task)
                env_kwargs = {**method_env, **entry.env_for(task), **({"camera": camera} if camera else {}),
                              **cond.env_kwargs()}
                h = digest({"format": ROW_FORMAT, "task": task, "method": entry.method, "params": hashed,
                            "goal_mode": goal_mode, "env_kwargs": env_kwargs, "max_steps": config.max_steps,
                            "versions": versions})[:16]
                job = {"task": task, "label": entry.label, "method": entry.method, "condition": cond.name,
                       "params": params, "hashed_params": hashed, "goal_mode": goal_mode, "env_kwargs": env_kwargs,
                       "max_steps": config.max_steps, "versions": versions, "config_hash": h}
                cells.append(Cell(task, entry.label, entry.method, cond.name, h, job, job_dict))
    # a condition skipped on every task of a method is reported once per task, not per method
    skipped = list(dict.fromkeys(skipped))
    return Plan(config=config, out=out, cells=tuple(cells), skipped=tuple(skipped), versions=versions)


# --------------------------------------------------------------------------------------------
# rows.jsonl
# --------------------------------------------------------------------------------------------
def row_key(row: Mapping[str, Any]) -> tuple:
    return tuple(row[k] for k in KEY_FIELDS)


def seal_row(row: Mapping[str, Any]) -> dict[str, Any]:
    """The row with its format and SHA-256 (over every other field)."""
    body = {k: v for k, v in row.items() if k != "row_sha256"}
    body["format"] = ROW_FORMAT
    return {**body, "row_sha256": digest(body)}


class RowStore:
    """The append-only ``rows.jsonl`` of a sweep folder; :meth:`open` reads it and repairs a
    half-written last line; :meth:`append` writes one sealed row (flush + fsync)."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.rows: list[dict[str, Any]] = []
        self.keys: set[tuple] = set()
        self.repaired_bytes = 0
        self.duplicates = 0

    def open(self) -> "RowStore":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if not self.path.exists():
            self.path.touch()
            _fsync_dir(self.path.parent)
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1
        if end < len(data):  # the last write was cut short: drop it, its episode runs again
            self.repaired_bytes = len(data) - end
            with open(self.path, "r+b") as fh:
                fh.truncate(end)
                fh.flush()
                os.fsync(fh.fileno())
        for lineno, line in enumerate(data[:end].splitlines(), 1):
            if not line.strip():
                continue
            try:
                row = json.loads(line)
            except json.JSONDecodeError as exc:
                raise ValueError(f"{self.path}:{lineno}: not a JSON row ({exc}); the file is damaged: "
                                 "move it away or delete that line") from None
            if not isinstance(row, dict) or row.get("format") != ROW_FORMAT:
                raise ValueError(f"{self.path}:{lineno}: format {row.get('format') if isinstance(row, dict) else row!r}"
                                 f", expected {ROW_FORMAT!r}")
            if digest({k: v for k, v in row.items() if k != "row_sha256"}) != row.get("row_sha256"):
                raise ValueError(f"{self.path}:{lineno}: row_sha256 does not match the row; the file is damaged")
            k = row_key(row)
            if k in self.keys:
                self.duplicates += 1
                continue
            self.keys.add(k)
            self.rows.append(row)
        return self

    def __contains__(self, key: tuple) -> bool:
        return key in self.keys

    def append(self, row: Mapping[str, Any]) -> dict[str, Any]:
        row = seal_row(row)
        line = json.dumps(row, default=json_default) + "\n"
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
        self.keys.add(row_key(row))
        self.rows.append(row)
        return row


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def folder_lock(out: Path) -> Iterator[None]:
    """An exclusive ``flock`` on ``<out>/.sweep.lock`` (released by the kernel if the process dies)."""
    import fcntl

    out.mkdir(parents=True, exist_ok=True)
    fh = open(out / ".sweep.lock", "a+")
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RuntimeError(f"another sweep is writing to {out} (it holds {out / '.sweep.lock'}); "
                               "wait for it or use another --out") from None
        yield
    finally:
        fh.close()


def current_rows(plan: Plan, rows: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The rows whose key belongs to the plan (current config hashes and seeds), in plan order."""
    keys = plan.keys()
    by_key = {row_key(r): r for r in rows if row_key(r) in keys}
    return [by_key[c.key(s)] for c in plan.cells for s in plan.seeds if c.key(s) in by_key]


def read_rows(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Every valid row of a ``rows.jsonl`` (read only: a half-written last line is skipped, not cut)."""
    rows = []
    data = Path(path).read_bytes()
    for line in data[: data.rfind(b"\n") + 1].splitlines():
        if line.strip():
            rows.append(json.loads(line))
    return rows


# --------------------------------------------------------------------------------------------
# work done by the workers: dictionaries and episodes
# --------------------------------------------------------------------------------------------
def _dictionary_ok(path: Path, key: str) -> bool:
    from how_policy.dictionary import VisualFeedbackDictionary

    if not path.is_file():
        return False
    try:
        return VisualFeedbackDictionary.load(path).meta.get("sweep_dictionary_key") == key
    except (ValueError, OSError):
        return False


def _settings(payload: Mapping[str, Any]) -> DictionarySettings:
    return DictionarySettings(**{**payload["settings"], "seeds": tuple(payload["settings"]["seeds"]),
                                 "materials": tuple(payload["settings"].get("materials", ()))})


def demonstration_units(payload: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The demonstration datasets a :class:`DictionaryJob` (as its ``payload()``) reads: one per
    material (one in all without materials), each as the payload of :func:`collect_demonstrations`."""
    s = _settings(payload)
    return [{"task": payload["task"], "settings": payload["settings"], "dataset_root": payload["dataset_root"],
             "material": material,
             "dataset_id": (payload["dataset_id"] if material is None
                            else payload["dataset_id"][:-3] + f"-{material}-v0")}
            for material in s.materials or (None,)]


def collect_demonstrations(unit: Mapping[str, Any], with_goal_images: bool = False):
    """Load one demonstration dataset of :func:`demonstration_units`, recording it first if it is
    missing or was left half-written by a killed sweep; returns ``(trajectories, meta)``."""
    from cloth_eval.datasets import collect, load_trajectories, resolve_dataset

    s, root, material = _settings(unit), Path(unit["dataset_root"]), unit["material"]
    try:
        return load_trajectories(resolve_dataset(unit["dataset_id"], root), with_goal_images=with_goal_images)
    except (FileNotFoundError, ValueError, OSError, KeyError):
        data = collect(unit["task"], s.seeds, "expert", root, unit["dataset_id"], noise=s.noise, max_steps=s.max_steps,
                       overwrite=True, ref_seeds=(), progress=False,
                       env_kwargs={**({} if material is None else {"material": material}),
                                   **s.demo_env_kwargs()} or None)
        return load_trajectories(data, with_goal_images=with_goal_images)


def _record_demonstrations(unit: Mapping[str, Any]) -> str:
    """:func:`collect_demonstrations` as a backend task (the trajectories stay in the worker)."""
    collect_demonstrations(unit)
    return str(unit["dataset_id"])


def build_dictionary(payload: Mapping[str, Any]) -> str:
    """Build (or reuse) one :class:`DictionaryJob` (as its ``payload()``); returns the file's path."""
    from cloth_eval.dictionaries import build_from_trajectories, combine_training_data
    from cloth_eval.episodes import single_thread

    path, key = Path(payload["path"]), payload["key"]
    if _dictionary_ok(path, key):
        return str(path)
    s = _settings(payload)
    mixed = bool(s.materials)
    # one dataset per material, the trajectories mixed
    loaded = [collect_demonstrations(unit, with_goal_images=mixed) for unit in demonstration_units(payload)]
    trajs, meta = combine_training_data(loaded, mixed_env_kwargs=mixed)
    with single_thread(), warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        vfd, _, _ = build_from_trajectories(trajs, meta, s.feature, n_pairs=s.n_pairs, n_words=s.n_words,
                                            seed=s.seed, fit_frames=s.fit_frames, pairs=s.pairs,
                                            local_stride=s.local_stride, kmeans_dims=s.kmeans_dims,
                                            progress=False)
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


def run_row(payload: Mapping[str, Any]) -> dict[str, Any]:
    """Run the episode ``payload = {"cell": cell.job, "seed": seed}``; returns its row (unsealed)."""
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
    return {
        "task": cell["task"], "method": cell["label"], "condition": cell["condition"], "seed": seed,
        "config_hash": cell["config_hash"], "registry_method": cell["method"],
        "return": float(r["return"]), "normalized_performance": float(r["normalized_performance"]),
        "is_success": bool(r["is_success"]), "steps": int(r["steps"]), "sim_unstable": bool(r["sim_unstable"]),
        "params": cell["hashed_params"], "env_kwargs": cell["env_kwargs"], "goal_mode": env.unwrapped.goal_mode,
        "metrics": {k: v for k, v in r.items() if k not in common},
        "wall_s": float(r["wall_s"]),
        "latency_median_ms": round(float(np.median(steady)) * 1e3, 4) if steady.size else None,
        "latency_first_ms": round(float(times[0]) * 1e3, 4) if times.size else None,
        "versions": cell["versions"],
        "blas": blas_kernels(),  # not in the config hash: a resume on another CPU mixes kernels (summary says so)
    }


def _watch_parent(parent: int) -> None:
    """Worker initializer: exit when the sweep process is gone (a pool worker would otherwise
    wait forever on its queue after a SIGKILL of the sweep)."""
    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(3)

    threading.Thread(target=watch, daemon=True, name="sweep-parent-watch").start()


# --------------------------------------------------------------------------------------------
# backends
# --------------------------------------------------------------------------------------------
Outcome = tuple[int, Any, BaseException | None]


class LocalBackend:
    """Spawned worker processes (``workers`` >= 1) or this process (``workers`` = 0)."""

    name = "local"

    def __init__(self, workers: int = 2) -> None:
        self.workers = int(workers)
        self.pool = None

    def __enter__(self) -> "LocalBackend":
        if self.workers > 0:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            self.pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=mp.get_context("spawn"),
                                            initializer=_watch_parent, initargs=(os.getpid(),))
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
            self.pool = None

    def imap(self, fn: Callable[[Any], Any], payloads: Sequence[Any]) -> Iterator[Outcome]:
        """``(index, result, None)`` or ``(index, None, error)`` as each item finishes."""
        if self.pool is None:
            for i, p in enumerate(payloads):
                try:
                    yield i, fn(p), None
                except Exception as exc:  # noqa: BLE001 - reported per row
                    yield i, None, exc
            return
        from concurrent.futures import as_completed

        futures = {self.pool.submit(fn, p): i for i, p in enumerate(payloads)}
        try:
            for f in as_completed(futures):
                exc = f.exception()
                yield futures[f], (None if exc else f.result()), exc
        finally:
            for f in futures:
                f.cancel()


class RayBackend:
    """Ray tasks of one CPU each: a local instance with ``workers`` CPUs (default 2) or the cluster
    at ``address``; ``init_kwargs`` go to ``ray.init`` (e.g. ``_temp_dir``)."""

    name = "ray"

    def __init__(self, workers: int = 2, address: str | None = None,
                 init_kwargs: Mapping[str, Any] | None = None) -> None:
        self.workers = int(workers) or 2
        self.address = address
        self.init_kwargs = dict(init_kwargs or {})
        self.owned = False

    def __enter__(self) -> "RayBackend":
        try:
            import ray
        except ImportError:
            raise ImportError("backend 'ray' needs Ray: pip install 'cloth-servo-suite[ray]'") from None
        self.ray = ray
        if not ray.is_initialized():
            if self.address:
                ray.init(address=self.address, **self.init_kwargs)
            else:
                ray.init(num_cpus=self.workers, include_dashboard=False, **self.init_kwargs)
            self.owned = True
        self.remote = ray.remote(num_cpus=1, max_retries=0)(_call)
        if not self.address:
            here = str(Path(__file__).resolve().parent)
            there = ray.get(self.remote.remote(_package_dir, None))
            if there != here:
                raise RuntimeError(f"Ray workers import cloth_eval from {there}, this process from {here}: "
                                   "their rows would not come from this code (start Ray from this checkout)")
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.owned:
            self.ray.shutdown()
            self.owned = False

    def imap(self, fn: Callable[[Any], Any], payloads: Sequence[Any]) -> Iterator[Outcome]:
        ray = self.ray
        refs = {self.remote.remote(fn, p): i for i, p in enumerate(payloads)}
        pending = list(refs)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    try:
                        yield refs[ref], ray.get(ref), None
                    except Exception as exc:  # noqa: BLE001 - reported per row
                        yield refs[ref], None, exc
        finally:
            for ref in pending:
                with contextlib.suppress(Exception):
                    ray.cancel(ref, force=True)


def _call(fn: Callable[[Any], Any], payload: Any) -> Any:
    return fn(payload)


def _package_dir(_: Any) -> str:
    return str(Path(__file__).resolve().parent)


def make_backend(backend: str = "local", workers: int = 2, ray_address: str | None = None,
                 ray_init: Mapping[str, Any] | None = None):
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {list(BACKENDS)}, got {backend!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise ValueError(f"workers must be an integer >= 0 (0: in this process), got {workers!r}")
    if backend == "ray":
        return RayBackend(workers, ray_address, ray_init)
    if ray_address is not None:
        raise ValueError(f"ray_address={ray_address!r} needs backend='ray', not {backend!r}")
    return LocalBackend(workers)


# --------------------------------------------------------------------------------------------
# the sweep
# --------------------------------------------------------------------------------------------
@dataclass
class SweepResult:
    plan: Plan
    rows: list[dict[str, Any]]
    ran: int
    failures: list[dict[str, Any]]
    summary: Path | None
    repaired_bytes: int = 0

    @property
    def complete(self) -> bool:
        return not self.failures and len(self.rows) == self.plan.rows_expected


def _error_text(exc: BaseException) -> tuple[str, str]:
    short = f"{type(exc).__name__}: {exc}".splitlines()[0][:300]
    return short, "".join(traceback.format_exception(exc))


def run_sweep(config: SweepConfig, out: str | os.PathLike, *, backend: str = "local", workers: int = 2,
              ray_address: str | None = None, ray_init: Mapping[str, Any] | None = None,
              progress: bool = True, summary: bool = True, log: Callable[[str], None] | None = None) -> SweepResult:
    """Run every row of ``config`` that ``<out>/rows.jsonl`` does not hold yet, then write the summary."""
    from tqdm import tqdm

    log = log or (lambda m: print(m, file=sys.stderr, flush=True))
    out = Path(out)
    be = make_backend(backend, workers, ray_address, ray_init)
    with folder_lock(out):
        plan = make_plan(config, out)
        write_json(out / "plan.json", {"format": CONFIG_FORMAT, "config": config.as_dict(),
                                       "cells": [c.job for c in plan.cells], "skipped": list(plan.skipped)})
        store = RowStore(out / ROWS_FILE).open()
        if store.repaired_bytes:
            log(f"{store.path}: dropped a half-written last line ({store.repaired_bytes} bytes); "
                "its episode runs again")
        todo = [(c, s) for c in plan.cells for s in plan.seeds if c.key(s) not in store]
        log(plan.describe() + f"\n  {plan.rows_expected - len(todo)} episode(s) already in {store.path}, "
            f"{len(todo)} to run ({be.name} backend, {workers} worker(s))")
        failures: list[dict[str, Any]] = []
        git_rev = git_revision()
        ran = 0
        if todo:
            with be:
                # 1. the dictionaries of cells with rows left
                jobs = list({c.dictionary.key: c.dictionary for c, _ in todo if c.dictionary is not None}.values())
                jobs = [j for j in jobs if not _dictionary_ok(Path(j.path), j.key)]
                broken: dict[str, str] = {}
                if jobs:
                    # the demonstrations first, each dataset once: dictionaries that share one (other
                    # seeds or word counts of the same demonstrations) would otherwise record it in two
                    # workers at once, and both fail (Minari refuses the second id; the first loses its file)
                    units = list({u["dataset_id"]: u for j in jobs for u in demonstration_units(j.payload())}.values())
                    log(f"recording or checking {len(units)} demonstration dataset(s), then building {len(jobs)} "
                        f"dictionary(ies) under {out / 'cache'}")
                    for i, _, exc in tqdm(be.imap(_record_demonstrations, units), total=len(units),
                                          desc="demonstrations", disable=not progress):
                        if exc is not None:
                            short, tb = _error_text(exc)
                            failures.append({"task": units[i]["task"], "what": "demonstrations",
                                             "dataset_id": units[i]["dataset_id"], "error": short, "traceback": tb})
                            log(f"FAILED demonstrations {units[i]['dataset_id']}: {short}")
                    for i, _, exc in tqdm(be.imap(build_dictionary, [j.payload() for j in jobs]), total=len(jobs),
                                          desc="dictionaries", disable=not progress):
                        if exc is not None:
                            broken[jobs[i].key], tb = _error_text(exc)
                            failures.append({"task": jobs[i].task, "what": "dictionary", "error": broken[jobs[i].key],
                                             "traceback": tb})
                            log(f"FAILED dictionary for {jobs[i].task}: {broken[jobs[i].key]}")
                for c, s in todo:
                    if c.dictionary is not None and c.dictionary.key in broken:
                        failures.append({**dict(zip(KEY_FIELDS, c.key(s))), "what": "episode",
                                         "error": f"its dictionary failed: {broken[c.dictionary.key]}"})
                todo = [(c, s) for c, s in todo if c.dictionary is None or c.dictionary.key not in broken]
                # 2. the episodes, grouped by cell so that workers keep their env
                tasks = list(dict.fromkeys(c.task for c, _ in todo))
                bars = {t: tqdm(total=sum(c.task == t for c, _ in todo), desc=t, unit="ep", position=i,
                                disable=not progress, leave=True) for i, t in enumerate(tasks)}
                try:
                    payloads = [{"cell": dict(c.job), "seed": s} for c, s in todo]
                    first_condition = plan.cells[0].condition if plan.cells else None
                    for (c, s), pl in zip(todo, payloads):  # a strip of the first seed, first condition
                        if c.condition == first_condition and s == plan.seeds[0]:
                            pl["strip"] = str(strip_path(out, c.task, c.label))
                    for i, row, exc in be.imap(run_row, payloads):
                        c, s = todo[i]
                        bars[c.task].update(1)
                        if exc is not None:
                            short, tb = _error_text(exc)
                            failures.append({**dict(zip(KEY_FIELDS, c.key(s))), "what": "episode", "error": short,
                                             "traceback": tb})
                            if type(exc).__name__ == "BrokenProcessPool":  # every pending row would fail the same way
                                log(f"STOPPED: a worker process died ({short}); the finished rows are kept, "
                                    "start the sweep again to run the rest")
                                break
                            log(f"FAILED {c.task} {c.label} [{c.condition}] seed {s}: {short}")
                            continue
                        row.update(git_revision=git_rev, backend=be.name,
                                   finished_at=datetime.now(timezone.utc).isoformat(timespec="seconds"))
                        store.append(row)
                        ran += 1
                finally:
                    for b in bars.values():
                        b.close()
        if failures:
            with open(out / "failures.jsonl", "a") as fh:
                for f in failures:
                    fh.write(json.dumps({**f, "at": datetime.now(timezone.utc).isoformat(timespec="seconds")},
                                        default=json_default) + "\n")
        rows = current_rows(plan, store.rows)
        path = write_summary(plan, store.rows, out) if summary else None
    return SweepResult(plan=plan, rows=rows, ran=ran, failures=failures, summary=path,
                       repaired_bytes=store.repaired_bytes)


# --------------------------------------------------------------------------------------------
# the report
# --------------------------------------------------------------------------------------------
@contextlib.contextmanager
def _seeded_global_numpy(seed: int) -> Iterator[None]:
    """rliable's bootstrap draws from numpy's global generator: seed it, then restore it."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)  # arch: random_state is deprecated
            yield
    finally:
        np.random.set_state(state)


def _intervals(scores: Mapping[str, np.ndarray], reps: int, seed: int) -> dict[str, dict[str, Any]]:
    """Mean and IQM of the normalized performance and the success rate with 95% stratified-bootstrap
    intervals (rliable) of each ``(runs, tasks, 2)`` array (``[..., 0]`` performance, ``[..., 1]`` success)."""
    try:
        from rliable import library as rly
        from rliable import metrics
    except ImportError as exc:
        raise ImportError(f"the sweep summary needs rliable ({exc}): pip install 'cloth-servo-suite[sweep]'") from None

    def agg(x: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_mean(x[..., 0]), metrics.aggregate_iqm(x[..., 0]),
                         metrics.aggregate_mean(x[..., 1])])

    out = {}
    for k, x in scores.items():
        with _seeded_global_numpy(seed):
            point, ci = rly.get_interval_estimates({k: x}, agg, reps=reps, random_state=np.random.RandomState(seed))
        p, c = point[k], ci[k]
        out[k] = {"n": int(x.shape[0] * x.shape[1]), "tasks": int(x.shape[1]),
                  "mean": float(p[0]), "mean_ci": [float(c[0, 0]), float(c[1, 0])],
                  "iqm": float(p[1]), "iqm_ci": [float(c[0, 1]), float(c[1, 1])],
                  "success": float(p[2]), "success_ci": [float(c[0, 2]), float(c[1, 2])]}
    return out


def _group(plan: Plan, rows: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str, str], list[Mapping[str, Any]]]:
    groups: dict[tuple[str, str, str], list] = {(c.task, c.label, c.condition): [] for c in plan.cells}
    for r in rows:
        groups[(r["task"], r["method"], r["condition"])].append(r)
    return groups


def _fmt_ci(v: float, ci: Sequence[float], pct: bool = False) -> str:
    if pct:
        return f"{100 * v:.0f}% [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"
    return f"{v:+.3f} [{ci[0]:+.3f}, {ci[1]:+.3f}]"


def summary_numbers(plan: Plan, rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per (task, method, condition) and all-task statistics of the plan's current rows."""
    rep = plan.config.report
    groups = _group(plan, rows)
    per_cell_scores = {}
    extra = {}

    def add(key: str, rs: Sequence[Mapping[str, Any]]) -> None:
        per_cell_scores[key] = np.array([[r["normalized_performance"], float(r["is_success"])] for r in rs],
                                        np.float64)[:, None, :]
        lat = [r["latency_median_ms"] for r in rs if r.get("latency_median_ms") is not None]
        extra[key] = {"mean_return": float(np.mean([r["return"] for r in rs])),
                      "latency_median_ms": float(np.median(lat)) if lat else None,
                      "unstable": int(sum(bool(r["sim_unstable"]) for r in rs))}

    for (task, label, cond), rs in groups.items():
        if rs:
            add(f"{task}|{label}|{cond}", rs)
    n_seeds = len(plan.seeds)
    pooled = {}  # a pool's cell: its members' rows together, once every member has all its seeds
    for pool, members in rep.pools:
        for task, cond in dict.fromkeys((c.task, c.condition) for c in plan.cells if c.label in members):
            cols = [groups.get((task, m, cond)) for m in members]
            if all(rs is not None and len(rs) == n_seeds for rs in cols):
                add(f"{task}|{pool}|{cond}", [r for col in cols for r in col])
                extra[f"{task}|{pool}|{cond}"]["pool_of"] = list(members)
                pooled[(task, cond)] = pooled.get((task, cond), []) + [pool]
    per_cell = _intervals(per_cell_scores, rep.bootstrap_reps, rep.seed)
    for k in per_cell:
        per_cell[k].update(extra[k])
    # all tasks: a (seeds x tasks) matrix per (method, condition), over the tasks where it is complete
    agg_scores, notes = {}, {}
    for label in dict.fromkeys(c.label for c in plan.cells):
        for cond in dict.fromkeys(c.condition for c in plan.cells):
            cols = [groups[(c.task, label, cond)] for c in plan.cells if c.label == label and c.condition == cond]
            if not cols:
                continue
            full = [rs for rs in cols if len(rs) == n_seeds]
            if len(full) < len(cols):
                notes[f"{label}|{cond}"] = f"{len(cols) - len(full)} of {len(cols)} task(s) incomplete, left out"
            if full:
                agg_scores[f"{label}|{cond}"] = np.stack(
                    [np.array([[r["normalized_performance"], float(r["is_success"])] for r in rs]) for rs in full],
                    axis=1)
    return {"per_cell": per_cell, "all_tasks": _intervals(agg_scores, rep.bootstrap_reps, rep.seed),
            "all_tasks_notes": notes, "scores": {k: v[..., 0] for k, v in agg_scores.items()}, "pooled": pooled}


def blas_counts(rows: Iterable[Mapping[str, Any]]) -> dict[str, int]:
    """How many rows each BLAS kernel set (:func:`cloth_eval.reports.blas_kernels`) produced; rows
    written before rows recorded it count as ``"unrecorded"``."""
    return dict(sorted(Counter(str(r.get("blas") or "unrecorded") for r in rows).items()))


def write_summary(plan: Plan, rows: Sequence[Mapping[str, Any]], out: str | os.PathLike | None = None) -> Path:
    """``summary.md``, ``summary.json`` and the PNG plots of the plan's current rows (others ignored)."""
    out = Path(out or plan.out)
    cur = current_rows(plan, rows)
    ignored = sum(1 for r in rows) - len(cur)
    nums = summary_numbers(plan, cur)
    cfg = plan.config
    conds = list(dict.fromkeys(c.condition for c in plan.cells))
    lines = [f"# Sweep `{cfg.name}`", "",
             f"{len(cur)} of {plan.rows_expected} episodes ({len(cfg.tasks)} tasks, {len(cfg.methods)} methods, "
             f"{len(cfg.conditions)} conditions, seeds {_seed_text(cfg.seeds)}); "
             f"{ignored} row(s) of other configs or seeds in `{ROWS_FILE}` ignored.",
             f"Config: `{cfg.source or '(in memory)'}`; git revision `{git_revision()}`; "
             f"written {datetime.now(timezone.utc).isoformat(timespec='seconds')}.", "",
             "Normalized performance (1 = the goal reached) and success over the seeds, with 95% stratified-bootstrap "
             f"intervals (rliable, {cfg.report.bootstrap_reps} resamples); IQM: interquartile mean; episodes with a "
             "simulation instability are counted as unstable (and kept in the statistics).", ""]
    kernels = blas_counts(cur)
    lines += [f"BLAS of the rows: {', '.join(f'{k} ({n})' for k, n in kernels.items()) or 'no rows yet'}."
              + (" **The rows come from more than one BLAS kernel set: the servos' rows are not comparable "
                 "across them** (rounding differs, and a closed loop amplifies it)." if len(kernels) > 1 else ""), ""]
    if plan.skipped:
        lines += ["Skipped:", ""] + [f"* {m}" for m in plan.skipped] + [""]
    head = ("| method | condition | episodes | success | mean norm. perf. | IQM | mean return | latency (median ms) |\n"
            "|---|---|---|---|---|---|---|---|")
    pool_members = dict(cfg.report.pools)
    for task in cfg.tasks:
        lines += [f"## {task}", "", head]
        pooled = [(p, cond) for (t, cond), ps in nums["pooled"].items() if t == task for p in ps]
        for label, cond in [(c.label, c.condition) for c in plan.cells if c.task == task] + pooled:
            s = nums["per_cell"].get(f"{task}|{label}|{cond}")
            if s is None:
                lines.append(f"| {label} | {cond} | 0 | no rows yet | | | | |")
                continue
            if label in pool_members:
                label = f"{label} (pooled: {', '.join(pool_members[label])})"
            lat = f"{s['latency_median_ms']:.2f}" if s["latency_median_ms"] is not None else "n/a"
            n = f"{s['n']} ({s['unstable']} unstable)" if s["unstable"] else str(s["n"])
            lines.append(f"| {label} | {cond} | {n} | {_fmt_ci(s['success'], s['success_ci'], True)} | "
                         f"{_fmt_ci(s['mean'], s['mean_ci'])} | {_fmt_ci(s['iqm'], s['iqm_ci'])} | "
                         f"{s['mean_return']:+.2f} | {lat} |")
        lines.append("")
    lines += ["## All tasks", "", "Stratified bootstrap: seeds resampled within each task.", "",
              "| method | condition | tasks | episodes | success | mean norm. perf. | IQM |",
              "|---|---|---|---|---|---|---|"]
    for k, s in nums["all_tasks"].items():
        label, cond = k.split("|")
        lines.append(f"| {label} | {cond} | {s['tasks']} | {s['n']} | {_fmt_ci(s['success'], s['success_ci'], True)} | "
                     f"{_fmt_ci(s['mean'], s['mean_ci'])} | {_fmt_ci(s['iqm'], s['iqm_ci'])} |")
    lines += [f"* {k.replace('|', ' [')}]: {v}" for k, v in nums["all_tasks_notes"].items()]
    lines.append("")
    plots = []
    if cur:
        plots.append(_bar_plot(plan, nums, out / "bars.png"))
        if nums["scores"]:
            plots.append(_profile_plot(nums["scores"], conds, out / "performance_profile.png", cfg.report))
    curves = _learning_curves(plan, out / "learning_curves.png")
    plots += curves
    if plots:
        lines += ["## Plots", ""] + [f"![{p.stem}]({p.name})" for p in plots] + [""]
    strips = [(c.task, c.label) for c in plan.cells if strip_path(out, c.task, c.label).is_file()]
    if strips:
        lines += ["## Episodes", "", f"Goal images, then frames of seed {plan.seeds[0]} "
                  f"({plan.cells[0].condition} condition).", ""]
        lines += [f"{t} / {m}:\n\n![{t}-{m}](strips/{t}-{m}.png)\n" for t, m in dict.fromkeys(strips)]
    write_json(out / "summary.json", {"format": CONFIG_FORMAT, "config": cfg.name, "rows": len(cur),
                                      "rows_expected": plan.rows_expected, "ignored_rows": ignored,
                                      "per_cell": nums["per_cell"], "all_tasks": nums["all_tasks"],
                                      "blas": kernels, "skipped": list(plan.skipped)})
    path = out / "summary.md"
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, path)
    return path


def success_strips(plan: Any, rows: Sequence[Mapping[str, Any]], out: str | os.PathLike,
                   labels: Sequence[str]) -> list[Path]:
    """A strip of a successful episode for every task and each method label in ``labels``.

    For each (task, label) the first successful row of the plan's cells (the first condition
    first, then the others; seeds in order) is run again with its frames and written to
    ``strips/<task>-<label>-success.png`` (goal images, then frames). The envs are deterministic,
    so the rerun must give the row's return (to 1e-5) and success; otherwise a RuntimeError names
    the episode. Tasks
    where the method never succeeded get no strip.
    """
    cells = {(c.task, c.label, c.condition): c for c in plan.cells}
    order = {c: i for i, c in enumerate(dict.fromkeys(c.condition for c in plan.cells))}
    written = []
    for task in dict.fromkeys(c.task for c in plan.cells):
        for label in labels:
            hits = [r for r in rows if r["task"] == task and r["method"] == label and r["is_success"]
                    and (task, label, r["condition"]) in cells
                    and r["config_hash"] == cells[(task, label, r["condition"])].config_hash]
            if not hits:
                continue
            row = min(hits, key=lambda r: (order[r["condition"]], int(r["seed"])))
            cell = cells[(task, label, row["condition"])]
            path = Path(out) / "strips" / f"{task}-{label}-success.png"
            draft = path.with_name(path.stem + ".draft.png")
            again = run_row({"cell": dict(cell.job), "seed": int(row["seed"]), "strip": str(draft)})
            # Not bit for bit: the HOW feature's fast path varies by ~1e-9 between calls (measured:
            # returns 1e-8 apart relative), the actions with it.
            if not np.isclose(again["return"], row["return"], rtol=1e-5, atol=1e-6) or not again["is_success"]:
                draft.unlink()
                raise RuntimeError(f"{task} / {label} / {row['condition']} seed {row['seed']}: the rerun gave return "
                                   f"{again['return']} (success {again['is_success']}), the row {row['return']}")
            os.replace(draft, path)
            written.append(path)
    return written


def strip_path(out: str | os.PathLike, task: str, label: str) -> Path:
    """Where the sweep writes the strip of ``(task, method label)``: goal images, then frames of
    the first seed's episode under the first condition."""
    return Path(out) / "strips" / f"{task}-{label}.png"


def _seed_text(seeds: Sequence[int]) -> str:
    s = list(seeds)
    if s == list(range(s[0], s[-1] + 1)):
        return f"{s[0]}-{s[-1]}" if len(s) > 1 else str(s[0])
    return ",".join(map(str, s))


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _bar_plot(plan: Plan, nums: Mapping[str, Any], path: Path) -> Path:
    """One panel per task: mean normalized performance with its 95% interval per method and
    condition (bars), IQM as a black dot."""
    plt = _plt()
    tasks = list(plan.config.tasks)
    labels = list(dict.fromkeys(c.label for c in plan.cells))
    conds = list(dict.fromkeys(c.condition for c in plan.cells))
    cols = min(3, len(tasks))
    nrows = (len(tasks) + cols - 1) // cols
    # each panel its own y range: one task's scale (e.g. -8) would flatten the others' bars
    fig, axes = plt.subplots(nrows, cols, figsize=(max(4.2, 0.2 * len(labels) * len(conds) + 1.5) * cols,
                                                   3.4 * nrows), squeeze=False)
    width = 0.8 / len(conds)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, task in zip(axes.flat, tasks):
        for j, cond in enumerate(conds):
            xs, ys, lo, hi, iq = [], [], [], [], []
            for i, label in enumerate(labels):
                s = nums["per_cell"].get(f"{task}|{label}|{cond}")
                if s is None:
                    continue
                xs.append(i + (j - (len(conds) - 1) / 2) * width)
                ys.append(s["mean"])
                lo.append(s["mean"] - s["mean_ci"][0])
                hi.append(s["mean_ci"][1] - s["mean"])
                iq.append(s["iqm"])
            if xs:
                ax.bar(xs, ys, width, yerr=[lo, hi], capsize=3, color=colors[j % len(colors)], label=cond)
                ax.plot(xs, iq, "k.", ms=6)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, rotation=30, ha="right", fontsize=8)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(task, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel("normalized performance")
    for ax in list(axes.flat)[len(tasks):]:
        ax.axis("off")
    if len(conds) > 1:
        axes.flat[0].legend(fontsize=7)
    fig.suptitle("mean with 95% stratified-bootstrap interval (bars), IQM (dots)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _profile_plot(scores: Mapping[str, np.ndarray], conds: Sequence[str], path: Path,
                  report: ReportSettings) -> Path:
    """rliable performance profiles (fraction of episodes with normalized performance > tau), one
    panel per condition."""
    from rliable import library as rly
    from rliable import plot_utils

    plt = _plt()
    allv = np.concatenate([v.ravel() for v in scores.values()])
    tau = np.linspace(min(0.0, float(allv.min())), max(1.0, float(allv.max())), 41)
    conds = [c for c in conds if any(k.split("|")[1] == c for k in scores)]
    fig, axes = plt.subplots(1, len(conds), figsize=(5.5 * len(conds), 4), squeeze=False)
    for ax, cond in zip(axes.flat, conds):
        d = {k.split("|")[0]: v for k, v in scores.items() if k.split("|")[1] == cond}
        with _seeded_global_numpy(report.seed):
            prof, prof_ci = rly.create_performance_profile(d, tau, reps=report.bootstrap_reps)
        plot_utils.plot_performance_profiles(prof, tau, performance_profile_cis=prof_ci, ax=ax,
                                             xlabel=r"normalized performance ($\tau$)",
                                             ylabel=r"fraction of episodes $> \tau$")
        ax.set_title(cond, fontsize=10)
        ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _learning_curves(plan: Plan, path: Path) -> list[Path]:
    """:func:`cloth_eval.plots.learning_curves` of the RL cells whose run folder is
    ``<root>/<algo>/<task>/seed<k>`` with an ``eval.csv``."""
    from cloth_eval.plots import learning_curves
    from cloth_eval.policies import RL_METHODS

    groups: dict[tuple[str, int], set[str]] = {}
    for c in plan.cells:
        if c.method not in RL_METHODS:
            continue
        run = Path(c.job["params"]["model"])
        run = run if run.suffix != ".zip" else run.parent
        if run.name.startswith("seed") and run.name[4:].isdigit() and run.parent.name == c.task \
                and run.parent.parent.name == c.method and (run / "eval.csv").is_file():
            groups.setdefault((str(run.parent.parent.parent), int(run.name[4:])), set()).add(c.method)
    out = []
    for i, ((root, seed), algos) in enumerate(sorted(groups.items())):
        p = path if i == 0 else path.with_name(f"{path.stem}-{i}{path.suffix}")
        out.append(learning_curves(root, list(plan.config.tasks), sorted(algos), p, seed=seed))
    return out

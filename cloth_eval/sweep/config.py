"""The sweep config: its schema (:class:`SweepConfig` and its parts), the checks of its values
(``check_<what>(where, value, ...)``) and :func:`parse_config`, which checks a YAML mapping key by key
(ValueError naming the key, the value and what is allowed)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from cloth_eval.seeds import SPLITS, parse_seeds, split_of

CONFIG_FORMAT = "cloth_servo_suite.sweep_config/1"
CONDITION_KEYS = ("material", "randomize_visuals", "randomize_physics", "human_speed", "human_amplitude", "human_tug",
                  "human_pause", "human_switch", "human_hand_size")
HUMAN_KEYS = ("human_speed", "human_amplitude", "human_tug", "human_pause", "human_switch",
              "human_hand_size")  # human tasks only
SEED_SPLITS = ("test", "validation")

_TOP_KEYS = ("name", "tasks", "seeds", "seed_split", "max_steps", "conditions", "methods", "dictionary", "report")
_METHOD_KEYS = ("method", "name", "params", "goal_mode", "dictionary", "camera", "env")
_RECIPE_KEYS = ("recipe", "name", "dictionary", "params")  # a method entry naming a recipe of cloth_eval.recipes
_DICT_KEYS = ("seeds", "feature", "n_pairs", "n_words", "seed", "fit_frames", "max_steps", "noise", "materials",
              "randomize_visuals", "pairs", "local_stride", "kmeans_dims")
_DICT_ENV_FIELDS = ("randomize_visuals", "camera")  # DictionarySettings fields that are env kwargs of the demos
_REPORT_KEYS = ("bootstrap_reps", "seed", "pools")


@dataclass(frozen=True)
class Condition:
    """Env settings of one condition (None: the task's own). The person's settings (``human_*``) apply
    to the human-in-the-loop tasks only."""

    name: str = "default"
    material: str | None = None
    randomize_visuals: bool | None = None
    randomize_physics: bool | None = None
    human_speed: float | None = None
    human_amplitude: float | None = None
    human_tug: float | None = None
    human_pause: float | None = None
    human_switch: float | None = None
    human_hand_size: float | None = None

    def env_kwargs(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in CONDITION_KEYS if getattr(self, k) is not None}

    def applies_to(self, task: str) -> bool:
        import cloth_envs

        return all(getattr(self, k) is None for k in HUMAN_KEYS) or cloth_envs.TASKS[task].human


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
    ``intermediate_goals``). ``tasks``: the tasks it runs on (None: every task of the sweep; a
    recipe entry whose recipe uses other methods on some tasks becomes one entry per method, each on
    its tasks, under one label)."""

    label: str
    method: str
    params: Mapping[str, Any] = field(default_factory=dict)
    goal_mode: Any = None
    dictionary: DictionarySettings | Mapping[str, DictionarySettings] | None = None
    camera: str | Mapping[str, str | None] | None = None
    env: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    tasks: tuple[str, ...] | None = None

    def runs_on(self, task: str) -> bool:
        return self.tasks is None or task in self.tasks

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

    @property
    def method_labels(self) -> list[str]:
        """The method entries' labels in config order, once each (a recipe entry split per method
        keeps its one label)."""
        return list(dict.fromkeys(m.label for m in self.methods))

    def as_dict(self) -> dict[str, Any]:
        """The resolved config as plain data (for ``plan.json``)."""
        from dataclasses import asdict

        return asdict(self)


# The checks: each ``check_<what>(where, value, ...)`` returns the value (in its canonical type) or
# raises ValueError("config <where>: got <value>; <what is allowed>").
def _fail(where: str, value: Any, allowed: str) -> ValueError:
    return ValueError(f"config {where}: got {value!r}; {allowed}")


def check_keys(where: str, data: Any, allowed: Sequence[str]) -> Mapping[str, Any]:
    """A mapping whose keys are all in ``allowed``."""
    if not isinstance(data, Mapping):
        raise _fail(where, data, f"expected a mapping with keys {list(allowed)}")
    unknown = [k for k in data if k not in allowed]
    if unknown:
        raise ValueError(f"config {where}: unknown key(s) {unknown}; allowed: {list(allowed)}")
    return data


def check_int(where: str, value: Any, low: int | None = None, none: bool = False) -> int | None:
    """An integer (not bool, not a float), ``>= low`` where given; None where ``none``."""
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise _fail(where, value, "expected an integer" + (" or null" if none else ""))
    if low is not None and value < low:
        raise _fail(where, value, f"expected an integer >= {low}")
    return int(value)


def check_bool(where: str, value: Any, none: bool = False) -> bool | None:
    """True or False; None where ``none``."""
    if (value is None and none) or isinstance(value, bool):
        return value
    raise _fail(where, value, "expected true, false or null" if none else "expected true or false")


def check_real(where: str, value: Any, none: bool = False) -> float | None:
    """A finite number (int or float, not bool); None where ``none``."""
    if value is None and none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise _fail(where, value, "expected a finite number")
    return float(value)


def check_positive(where: str, value: Any, none: bool = False) -> float | None:
    """A finite number > 0; None where ``none``."""
    out = check_real(where, value, none)
    if out is not None and out <= 0:
        raise _fail(where, value, "expected a number > 0")
    return out


def check_share(where: str, value: Any) -> float | None:
    """A finite number in [0, 1] (a probability); None stays None."""
    out = check_real(where, value, True)
    if out is not None and not 0.0 <= out <= 1.0:
        raise _fail(where, value, "expected a number in [0, 1]")
    return out


def check_nonnegative(where: str, value: Any) -> float:
    """A finite number >= 0."""
    out = check_real(where, value)
    if out < 0:
        raise _fail(where, out, "expected a number >= 0")
    return out


def check_choice(where: str, value: Any, choices: Sequence[Any], note: str = "") -> Any:
    """One of ``choices`` (listed in the message in their order, then ``note``)."""
    choices = list(choices)
    if value not in choices:
        raise _fail(where, value, f"choose one of {choices}{note}")
    return value


def check_name(where: str, value: Any) -> str:
    """A label: a non-empty one-line string without ``|`` (the summary's key separator)."""
    if not isinstance(value, str) or not value.strip() or any(c in value for c in "\n\r|"):
        raise _fail(where, value, "expected a non-empty one-line string without '|'")
    return value


def check_seeds(where: str, value: Any, split: str) -> tuple[int, ...]:
    """Distinct seeds of the ``split`` (:mod:`cloth_eval.seeds`): ``"a-b,c"``, an integer or a list."""
    if isinstance(value, bool) or value is None or not isinstance(value, (int, str, Iterable)):
        raise _fail(where, value, "expected seeds like '2000-2019', '2000,2005' or a list of integers")
    if isinstance(value, int):
        value = [value]
    ints = value if isinstance(value, str) else [check_int(where, v) for v in value]
    try:
        seeds = parse_seeds(ints)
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


def check_tasks(where: str, value: Any) -> tuple[str, ...]:
    """Distinct task ids: ``"all"``, ``{tag: ...}`` (the tasks of a tag), one id or a list of them."""
    import cloth_envs

    known = cloth_envs.task_ids()
    if value == "all":
        return tuple(known)
    if isinstance(value, Mapping):
        check_keys(where, value, ("tag",))
        check_choice(f"{where}.tag", value.get("tag"), sorted({t for s in cloth_envs.TASKS.values() for t in s.tags}))
        return tuple(cloth_envs.task_ids(value["tag"]))
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, Sequence) or not value:
        raise _fail(where, value, f"expected 'all', {{tag: ...}} or a non-empty list of {known}")
    for i, t in enumerate(value):
        if t not in known:
            raise _fail(f"{where}[{i}]", t, f"choose from {known}")
    if len(set(value)) != len(value):
        raise _fail(where, value, "tasks must not repeat")
    return tuple(value)


def check_per_task(where: str, value: Any, tasks: Sequence[str]) -> Any:
    """A value that, when it is a mapping (per task: :func:`per_task`), has task ids or ``default``
    as keys and a value for every task of ``tasks``; anything else as it is."""
    if not _is_per_task(value):
        return value
    import cloth_envs

    known = list(cloth_envs.TASKS) + ["default"]
    for k in value:
        if k not in known:
            raise _fail(f"{where}", dict(value), f"a per-task mapping has task ids or 'default' as keys, not {k!r}; "
                        f"the ids are {list(cloth_envs.TASKS)}")
    missing = [t for t in tasks if t not in value]
    if missing and "default" not in value:
        raise _fail(where, dict(value), f"no value for task(s) {missing}; add them or a 'default'")
    return value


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


def check_method_env(where: str, value: Any, tasks: Sequence[str]) -> dict[str, dict[str, Any]]:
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
        check_per_task(where, value, tasks)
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


def _dictionary_settings(where: str, data: Any, base: DictionarySettings) -> DictionarySettings:
    d = check_keys(where, data or {}, _DICT_KEYS)
    out = base
    if "seeds" in d:
        out = replace(out, seeds=check_seeds(f"{where}.seeds", d["seeds"], "demos"))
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
            out = replace(out, **{k: check_int(f"{where}.{k}", d[k], low)})
    if "max_steps" in d:
        out = replace(out, max_steps=check_int(f"{where}.max_steps", d["max_steps"], 1, none=True))
    if "noise" in d:
        out = replace(out, noise=check_nonnegative(f"{where}.noise", d["noise"]))
    if "materials" in d:
        import cloth_envs

        mats = d["materials"]
        if not isinstance(mats, (list, tuple)) or len(set(map(str, mats))) != len(mats) or \
                any(m not in cloth_envs.MATERIALS for m in mats):
            raise _fail(f"{where}.materials", mats,
                        f"expected a list of distinct presets of {sorted(cloth_envs.MATERIALS)}")
        out = replace(out, materials=tuple(mats))
    if "randomize_visuals" in d:
        out = replace(out, randomize_visuals=check_bool(f"{where}.randomize_visuals", d["randomize_visuals"]))
    if "pairs" in d:
        from how_policy.dictionary import PAIRINGS

        out = replace(out, pairs=check_choice(f"{where}.pairs", d["pairs"], PAIRINGS))
    if "local_stride" in d:
        out = replace(out, local_stride=check_int(f"{where}.local_stride", d["local_stride"], 1, none=True))
    if "kmeans_dims" in d:
        out = replace(out, kmeans_dims=check_int(f"{where}.kmeans_dims", d["kmeans_dims"], 1, none=True))
    return out


def _condition(i: int, data: Any) -> Condition:
    import cloth_envs

    where = f"conditions[{i}]"
    d = check_keys(where, data, ("name",) + CONDITION_KEYS)
    material = d.get("material")
    if material is not None:
        check_choice(f"{where}.material", material, sorted(cloth_envs.MATERIALS))
    c = Condition(
        name="",
        material=material,
        randomize_visuals=check_bool(f"{where}.randomize_visuals", d.get("randomize_visuals"), none=True),
        randomize_physics=check_bool(f"{where}.randomize_physics", d.get("randomize_physics"), none=True),
        human_speed=check_positive(f"{where}.human_speed", d.get("human_speed"), none=True),
        human_amplitude=check_positive(f"{where}.human_amplitude", d.get("human_amplitude"), none=True),
        human_tug=check_positive(f"{where}.human_tug", d.get("human_tug"), none=True),
        human_pause=check_share(f"{where}.human_pause", d.get("human_pause")),
        human_switch=check_share(f"{where}.human_switch", d.get("human_switch")),
        human_hand_size=check_positive(f"{where}.human_hand_size", d.get("human_hand_size"), none=True),
    )
    default_name = ",".join(f"{k}={v}" for k, v in c.env_kwargs().items()) or "default"
    return replace(c, name=check_name(f"{where}.name", d.get("name", default_name)))


def _method_entries(i: int, data: Any, tasks: Sequence[str], dictionary: DictionarySettings) \
        -> tuple[MethodEntry, ...]:
    """The entries of ``methods[i]``: one, or for a recipe that uses several methods on ``tasks``
    one per method, on its tasks."""
    if not (isinstance(data, Mapping) and "recipe" in data):
        return (_method_entry(i, data, tasks, dictionary),)
    from cloth_eval.recipes import method_entry, recipe

    where = f"methods[{i}]"
    check_keys(where, data, _RECIPE_KEYS)
    groups: dict[str, list[str]] = {}
    try:
        for t in tasks:
            groups.setdefault(recipe(data["recipe"], t).method, []).append(t)
        entries = [(group, method_entry(data["recipe"], group, data.get("name"), data.get("dictionary"),
                                             data.get("params")))
                   for group in groups.values()]
    except ValueError as exc:
        raise ValueError(f"config {where}.recipe: {exc}") from None
    if len(entries) == 1:
        return (_method_entry(i, entries[0][1], tasks, dictionary),)
    return tuple(replace(_method_entry(i, entry, group, dictionary), tasks=tuple(group)) for group, entry in entries)


def _method_entry(i: int, data: Any, tasks: Sequence[str], dictionary: DictionarySettings) -> MethodEntry:
    import cloth_envs

    from cloth_eval.policies import POLICIES, RL_METHODS, SERVO_METHODS

    where = f"methods[{i}]"
    if isinstance(data, str):
        data = {"method": data}
    d = check_keys(where, data, _METHOD_KEYS)
    method = check_choice(f"{where}.method", d.get("method"), sorted(POLICIES))
    spec = POLICIES[method]
    label = check_name(f"{where}.name", d.get("name", method))
    params = d.get("params") or {}
    if not isinstance(params, Mapping):
        raise _fail(f"{where}.params", params, "expected a mapping of parameter names to values")
    unknown = [k for k in params if k not in spec.params]
    if unknown:
        raise ValueError(f"config {where}.params: method {method!r} takes no parameter(s) {unknown}; "
                         f"it takes {list(spec.params)}")
    for k, v in params.items():
        check_per_task(f"{where}.params.{k}", v, tasks)
    for task in tasks:  # each task's settings, checked by the method's settings dataclass
        try:
            spec.check_params({k: per_task(v, task) for k, v in params.items()})
        except ValueError as exc:
            raise ValueError(f"config {where}.params ({task}): {exc}") from None
    required = [k for k in spec.required if k not in params and not (k == "dictionary" and method in SERVO_METHODS)]
    if required:
        raise ValueError(f"config {where}.params: method {method!r} needs {required}"
                         + (" (a run folder, e.g. outputs/rl/ppo/{task}/seed0)" if method in RL_METHODS else ""))
    goal_mode = d.get("goal_mode")
    check_per_task(f"{where}.goal_mode", goal_mode, tasks)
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
        check_per_task(f"{where}.dictionary", own, tasks)
    camera = d.get("camera")
    check_per_task(f"{where}.camera", camera, tasks)
    from cloth_envs.simulator import CAMERAS

    task_cameras = {t: per_task(camera, t) for t in tasks}
    for cam in task_cameras.values():
        if cam is not None:
            check_choice(f"{where}.camera", cam, CAMERAS)
    cameras = task_cameras if _is_per_task(camera) else camera
    own_dicts: dict[str, DictionarySettings | None] = {}
    for t in tasks:  # resolved per task: the dictionary sees what the servo sees
        section = per_task(own, t) if dict_per_task else own
        where_t = f"{where}.dictionary" + (f".{t if t in own else 'default'}" if dict_per_task else "")
        settings = _dictionary_settings(where_t, section, dictionary) if "dictionary" in d else None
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
                       camera=cameras, env=check_method_env(f"{where}.env", d.get("env"), tasks))


def check_pools(where: str, data: Any, labels: Sequence[str]) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """The report's pools: ``{name: [label, ...]}`` with two or more distinct method labels each,
    named unlike every label; as ``(name, (label, ...))`` pairs."""
    if not isinstance(data, Mapping):
        raise _fail(where, data, "expected a mapping of pool name -> list of method labels")
    out = []
    for name, members in data.items():
        where_pool = f"{where}.{name}"
        name = check_name(where_pool, name)
        if name in labels:
            raise _fail(where_pool, name, "a pool's name must differ from every method label")
        if not isinstance(members, Sequence) or isinstance(members, str) or len(members) < 2 \
                or len(set(members)) != len(members):
            raise _fail(where_pool, members, "expected a list of two or more different method labels")
        unknown = [m for m in members if m not in labels]
        if unknown:
            raise _fail(where_pool, unknown, f"not method labels of this config; choose from {list(labels)}")
        out.append((name, tuple(members)))
    return tuple(out)


def parse_config(data: Any, name: str = "sweep", source: str | None = None) -> SweepConfig:
    """Validate a config mapping (the YAML's content); ValueError naming the key, the value and
    what is allowed."""
    d = check_keys("(top level)", data, _TOP_KEYS)
    for k in ("tasks", "seeds", "methods"):
        if k not in d:
            raise ValueError(f"config: missing required key {k!r} (the keys are {list(_TOP_KEYS)})")
    name = check_name("name", d.get("name", name))
    split = check_choice("seed_split", d.get("seed_split", "test"), SEED_SPLITS, " (evaluation seeds)")
    tasks = check_tasks("tasks", d["tasks"])
    seeds = check_seeds("seeds", d["seeds"], split)
    max_steps = check_int("max_steps", d.get("max_steps"), 1, none=True)
    dictionary = _dictionary_settings("dictionary", d.get("dictionary"), DictionarySettings())
    rep = check_keys("report", d.get("report") or {}, _REPORT_KEYS)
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
    methods = tuple(e for i, m in enumerate(raw_methods) for e in _method_entries(i, m, tasks, dictionary))
    labels = list(dict.fromkeys(m.label for m in methods))
    runs = [(m.label, t) for m in methods for t in tasks if m.runs_on(t)]
    if len(set(runs)) != len(runs):
        raise _fail("methods", [m.label for m in methods],
                    "method labels must be unique: give entries of the same method a `name`")
    report = ReportSettings(bootstrap_reps=check_int("report.bootstrap_reps", rep.get("bootstrap_reps", 2000), 10),
                            seed=check_int("report.seed", rep.get("seed", 0), 0),
                            pools=check_pools("report.pools", rep.get("pools") or {}, labels))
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

"""The sweep config: its schema (:class:`SweepConfig` and its parts) and :func:`parse_config`, which
checks a YAML mapping key by key and resolves every per-task value (ValueError naming the key, the value
and what is allowed). The dictionary builds and the conditions are the settings dataclasses of
:mod:`cloth_eval.settings`; the checks are :mod:`cloth_envs.validation`'s."""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

from cloth_envs.validation import check_choice, check_int, check_keys
from cloth_eval.recipes import check_env_section, recipe
from cloth_eval.seeds import check_split_seeds
from cloth_eval.settings import (CAMERA_RULE, Condition, DictionarySettings, check_per_task, declarations,
                                 from_mapping, is_per_task, per_task)

CONFIG_FORMAT = "cloth_servo_suite.sweep_config/1"
SEED_SPLITS = ("test", "validation")

_TOP_KEYS = ("name", "tasks", "seeds", "seed_split", "max_steps", "conditions", "methods", "dictionary", "report")
_METHOD_KEYS = ("method", "name", "params", "goal_mode", "dictionary", "camera", "env")
_RECIPE_KEYS = ("recipe", "name", "dictionary", "params", "task_env")  # an entry naming a recipe (cloth_eval.recipes)
_REPORT_KEYS = ("bootstrap_reps", "seed", "pools")


@dataclass(frozen=True)
class ReportSettings:
    """``pools``: ``(name, (label, ...))`` pairs; a pool's rows are its methods' rows taken together
    (e.g. one servo with dictionaries of several random seeds), reported as one more row."""

    bootstrap_reps: int = 2000
    seed: int = 0
    pools: tuple[tuple[str, tuple[str, ...]], ...] = ()


@dataclass(frozen=True)
class TaskEntry:
    """A method entry on one task, every value resolved: the method's parameters (None: its default),
    the goal mode, the camera of its envs and of its dictionary's demonstrations (None: the env's
    default), further keyword arguments of its envs (not of its demonstrations) and, for a method that
    builds a dictionary, how (None: it builds none, or ``params`` names a dictionary file)."""

    params: Mapping[str, Any]
    goal_mode: str
    camera: str | None = None
    env: Mapping[str, Any] = field(default_factory=dict)
    dictionary: DictionarySettings | None = None


@dataclass(frozen=True)
class MethodEntry:
    """One method of the sweep under its ``label``, resolved on each task it runs on (``on``; a recipe
    entry whose recipe uses other methods on some tasks becomes one entry per method, each on its
    tasks, under one label)."""

    label: str
    method: str
    on: Mapping[str, TaskEntry]

    def runs_on(self, task: str) -> bool:
        return task in self.on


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
        return asdict(self)


def check_name(where: str, value: Any) -> str:
    """A label: a non-empty one-line string without ``|`` (the summary's key separator)."""
    if not isinstance(value, str) or not value.strip() or any(c in value for c in "\n\r|"):
        raise ValueError(f"{where} must be a non-empty one-line string without '|', got {value!r}")
    return value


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
        raise ValueError(f"{where} must be 'all', {{tag: ...}} or a non-empty list of {known}, got {value!r}")
    value = [t.split(":")[-1] if isinstance(t, str) else t for t in value]  # "cloth_envs:ClothFold-v0" too
    for i, t in enumerate(value):
        check_choice(f"{where}[{i}]", t, known)
    if len(set(value)) != len(value):
        raise ValueError(f"{where} must not repeat tasks, got {value!r}")
    return tuple(value)


def _on_task(values: Mapping[str, Any], task: str) -> dict[str, Any]:
    """``task``'s entries of ``values`` (each a value, or per task: :func:`cloth_eval.settings.per_task`)."""
    return {k: per_task(v, task) for k, v in values.items() if not is_per_task(v) or task in v or "default" in v}


def _method_entries(where: str, data: Any, tasks: Sequence[str], dictionary: DictionarySettings) \
        -> tuple[MethodEntry, ...]:
    """The entries of one item of ``methods``: one, or for a recipe (:meth:`cloth_eval.recipes.Recipe.resolve`
    on each task) one per method the recipe uses on ``tasks``, each on its tasks."""
    if not (isinstance(data, Mapping) and "recipe" in data):
        return (_method_entry(where, data, tasks, dictionary),)
    d = check_keys(where, data, _RECIPE_KEYS)
    name = d["recipe"]
    label = check_name(f"{where}.name", d.get("name") or (Path(name).stem if str(name).endswith((".yml", ".yaml"))
                                                          else name))
    groups: dict[str, dict[str, TaskEntry]] = {}
    try:
        overrides = d.get("params") or {}
        if not isinstance(overrides, Mapping):
            raise ValueError(f"params must be a mapping of the method's settings, got {overrides!r}")
        task_env = d.get("task_env") or {}
        if not isinstance(task_env, Mapping):
            raise ValueError(f"task_env must be a mapping of env arguments, got {task_env!r}")
        conditions = sorted(set(task_env) & {f.name for f in declarations(Condition)})
        if conditions:
            raise ValueError(f"task_env may not set {conditions}: a sweep's conditions set them (conditions: "
                             f"[{{{conditions[0]}: ...}}])")
        for t in tasks:
            r = recipe(name, t).resolve(t, dictionary=d.get("dictionary"), base=dictionary, where=f"on {t}",
                                        params=_on_task(overrides, t), **_on_task(task_env, t))
            groups.setdefault(r.method, {})[t] = TaskEntry(params=r.params, goal_mode=r.goal_mode, camera=r.camera,
                                                           env=r.env, dictionary=r.dictionary)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}.recipe: {exc}") from None
    return tuple(MethodEntry(label=label, method=method, on=on) for method, on in groups.items())


def _method_entry(where: str, data: Any, tasks: Sequence[str], dictionary: DictionarySettings) -> MethodEntry:
    import cloth_envs

    from cloth_eval.policies import DICTIONARY_METHODS, POLICIES

    d = check_keys(where, {"method": data} if isinstance(data, str) else data, _METHOD_KEYS)
    method = check_choice(f"{where}.method", d.get("method"), sorted(POLICIES))
    spec = POLICIES[method]
    label = check_name(f"{where}.name", d.get("name", method))
    params = check_keys(f"{where}.params (method {method!r})", d.get("params") or {}, spec.params)
    if "dictionary" in d and method not in DICTIONARY_METHODS:
        raise ValueError(f"{where}.dictionary: only the methods {list(DICTIONARY_METHODS)} build a dictionary, "
                         f"not {method!r}")
    if "dictionary" in d and "dictionary" in params:
        raise ValueError(f"{where}: give params.dictionary (a file) or a dictionary section (build settings), "
                         "not both")
    sections = {f"params.{k}": v for k, v in params.items()}
    sections.update({k: d.get(k) for k in ("goal_mode", "camera", "env", "dictionary")})
    for key, value in sections.items():
        check_per_task(f"{where}.{key}", value, tasks)
    on = {}
    for t in tasks:
        at = {key: per_task(value, t) for key, value in sections.items()}
        own = {k: at[f"params.{k}"] for k in params}
        try:  # the task's settings, checked by the method's settings dataclass
            spec.check_params(own)
        except ValueError as exc:
            raise ValueError(f"{where}.params ({t}): {exc}") from None
        missing = [k for k in spec.required if own.get(k) is None and not (k == "dictionary" and
                                                                           method in DICTIONARY_METHODS)]
        if missing:
            raise ValueError(f"{where}.params: method {method!r} needs {missing}" +
                             (" (a run folder, e.g. outputs/rl/ppo/{task}/seed0)" if "model" in missing else ""))
        goal_mode = at["goal_mode"] or cloth_envs.TASKS[t].goal_mode
        check_choice(f"{where}.goal_mode ({t})", goal_mode, cloth_envs.TASKS[t].goal_modes)
        camera = CAMERA_RULE.check(f"{where}.camera", at["camera"])
        build = None
        if method in DICTIONARY_METHODS and own.get("dictionary") is None:
            name = f"{where}.dictionary" + (f".{t if t in d['dictionary'] else 'default'}"
                                            if is_per_task(d.get("dictionary")) else "")
            build = from_mapping(DictionarySettings, name, at["dictionary"], dictionary)
            build = build if camera is None else replace(build, camera=camera)
        on[t] = TaskEntry(params=own, goal_mode=goal_mode, camera=camera, dictionary=build,
                          env=check_env_section(f"{where}.env" + (f".{t}" if is_per_task(d.get("env")) else ""),
                                                at["env"], t))
    return MethodEntry(label=label, method=method, on=on)


def _condition(where: str, data: Any) -> Condition:
    c = from_mapping(Condition, where, {k: v for k, v in check_keys(where, data, ["name"] + [
        f.name for f in declarations(Condition)]).items() if k != "name"})
    default_name = ",".join(f"{k}={v}" for k, v in c.env_kwargs().items()) or "default"
    return replace(c, name=check_name(f"{where}.name", data.get("name", default_name)))


def check_pools(where: str, data: Any, labels: Sequence[str]) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """The report's pools: ``{name: [label, ...]}`` with two or more distinct method labels each,
    named unlike every label; as ``(name, (label, ...))`` pairs."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{where} must be a mapping of pool name -> list of method labels, got {data!r}")
    out = []
    for name, members in data.items():
        name = check_name(f"{where}.{name}", name)
        if name in labels:
            raise ValueError(f"{where}.{name}: a pool's name must differ from every method label")
        if not isinstance(members, Sequence) or isinstance(members, str) or len(members) < 2 \
                or len(set(members)) != len(members):
            raise ValueError(f"{where}.{name} must be a list of two or more different method labels, got {members!r}")
        for m in members:
            check_choice(f"{where}.{name} member", m, list(labels))
        out.append((name, tuple(members)))
    return tuple(out)


def parse_config(data: Any, name: str = "sweep", source: str | None = None) -> SweepConfig:
    """Validate a config mapping (the YAML's content) and resolve it per task; ValueError naming the
    key, the value and what is allowed."""
    try:
        return _parse(data, name, source)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"config {exc}") from None


def _parse(data: Any, name: str, source: str | None) -> SweepConfig:
    d = check_keys("(top level)", data, _TOP_KEYS)
    for k in ("tasks", "seeds", "methods"):
        if k not in d:
            raise ValueError(f"(top level): missing required key {k!r} (the keys are {list(_TOP_KEYS)})")
    split = check_choice("seed_split", d.get("seed_split", "test"), SEED_SPLITS)
    tasks = check_tasks("tasks", d["tasks"])
    raw_conditions = d.get("conditions") or [{"name": "default"}]
    raw_methods = d["methods"]
    for key, raw in (("conditions", raw_conditions), ("methods", raw_methods)):
        if not isinstance(raw, Sequence) or isinstance(raw, str) or not raw:
            raise ValueError(f"{key} must be a non-empty list of entries, got {raw!r}")
    conditions = tuple(_condition(f"conditions[{i}]", c) for i, c in enumerate(raw_conditions))
    if len({c.name for c in conditions}) != len(conditions):
        raise ValueError(f"conditions: names must be unique, got {[c.name for c in conditions]}")
    dictionary = from_mapping(DictionarySettings, "dictionary", d.get("dictionary"))
    methods = tuple(e for i, m in enumerate(raw_methods) for e in _method_entries(f"methods[{i}]", m, tasks,
                                                                                    dictionary))
    runs = [(m.label, t) for m in methods for t in m.on]
    if len(set(runs)) != len(runs):
        raise ValueError(f"methods: labels must be unique, got {[m.label for m in methods]}: give entries of the "
                         "same method a `name`")
    rep = check_keys("report", d.get("report") or {}, _REPORT_KEYS)
    labels = list(dict.fromkeys(m.label for m in methods))
    report = ReportSettings(bootstrap_reps=check_int("report.bootstrap_reps", rep.get("bootstrap_reps", 2000), 10),
                            seed=check_int("report.seed", rep.get("seed", 0), 0),
                            pools=check_pools("report.pools", rep.get("pools") or {}, labels))
    max_steps = d.get("max_steps")
    return SweepConfig(name=check_name("name", d.get("name", name)), tasks=tasks,
                       seeds=check_split_seeds("seeds", d["seeds"], split), methods=methods, conditions=conditions,
                       seed_split=split, max_steps=None if max_steps is None else check_int("max_steps", max_steps, 1),
                       dictionary=dictionary, report=report, source=source)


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

"""Named servo recipes: each task's working configuration of the dictionary servo, as data.

A :class:`Recipe` holds what a sweep's method entry holds for one task: the goal mode, the camera,
the env arguments, how the dictionary is built (the demonstrations and the construction) and the
servo's settings. The recipes are data: each is a recipe file (YAML, ``cloth_servo_suite.recipe/1``:
``tasks: {task id: recipe}``), checked on load against the registry, the settings dataclasses and
the task's keywords. :data:`RECIPES` holds the package's, ``cloth_eval/recipe_files/<name>.yml``:

* ``"best"``: on the robot-only tasks the lead configuration of the servo profile
  (``benchmarks/configs/servo.yml``, row ``how-sequence-chosen-dict0``), the goal sequence with each
  task's camera, word pairing and final-approach settings; on the shirt the full profile's servo
  (``benchmarks/configs/full.yml``: the goal sequence, gain 1); on the stretch the goal set that
  follows the person, its goal chosen by the image's top rows (the person's side); on the human
  fold the hand-meeting servo (``"meet"``, :class:`how_policy.meeting.HandMeetingServo`: the
  robot's corners to the person's hands, located in two calibrated views);
* ``"paper"``: the paper's construction, Algorithm 2's random pairs from 20 demonstrations (5,000
  pairs, 300 words) and one goal image, with the gains of the full profile;

and a recipe search (:mod:`cloth_eval.fit`) writes a recipe file of the same format, which
``servo_for`` and a sweep run by its path.

:func:`cloth_eval.preset.servo_for` turns a recipe into a policy; a sweep method entry
``{recipe: best}`` (:func:`method_entry`) runs the same configuration, and ``{recipe: best,
dictionary: {materials: [...]}}`` the same with those build settings replaced (``params``: the same with
those servo settings replaced).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from cloth_eval.policies import DICTIONARY_METHODS
from cloth_eval.settings import declarations, Condition


def condition_keys() -> tuple[str, ...]:
    """The env arguments a sweep's condition sets (:class:`cloth_eval.settings.Condition`)."""
    return tuple(s.name for s in declarations(Condition))


@dataclass(frozen=True)
class Recipe:
    """One task's servo configuration.

    :param method: the registry method (``"how"``: the dictionary servo; ``"meet"``: the hand-meeting
        servo, which has no dictionary).
    :param goal_mode: the env's and the servo's goal mode (``None``: the task's default).
    :param camera: the camera of the demonstrations and of the servo's env (``None``: the env's default).
    :param env: further arguments of the servo's env (the demonstrations are recorded with the task's
        own and the camera).
    :param dictionary: the dictionary's build settings (the fields of a sweep's dictionary section:
        ``seeds``, ``n_pairs``, ``n_words``, ``pairs``, ``local_stride``, ``kmeans_dims``, ...).
    :param params: the servo's settings (the method's registry parameters).
    """

    method: str = "how"
    goal_mode: str | None = None
    camera: str | None = None
    env: Mapping[str, Any] = field(default_factory=dict)
    dictionary: Mapping[str, Any] = field(default_factory=dict)
    params: Mapping[str, Any] = field(default_factory=dict)


RECIPE_FORMAT = "cloth_servo_suite.recipe/1"
_RECIPE_FIELDS = ("method", "goal_mode", "camera", "env", "dictionary", "params")


def recipe_to_data(rec: Recipe) -> dict[str, Any]:
    """A recipe as plain data (a recipe file's entry of one task)."""
    return {k: (dict(getattr(rec, k)) if isinstance(getattr(rec, k), Mapping) else getattr(rec, k))
            for k in _RECIPE_FIELDS}


def recipe_from_data(where: str, data: Any, task: str | None = None) -> Recipe:
    """The recipe of a recipe file's entry, checked: its method is a registry method, its ``params``
    that method's settings (:class:`cloth_eval.policies.PolicySpec`), its ``dictionary`` build settings
    (:class:`cloth_eval.settings.DictionarySettings`) and its ``env`` keywords ``task``'s; ValueError
    naming ``where`` and the field."""
    from cloth_envs.registry import env_keywords
    from cloth_envs.validation import check_keys

    from cloth_eval.policies import get_spec
    from cloth_eval.settings import DictionarySettings, from_mapping

    d = check_keys(where, data, _RECIPE_FIELDS)
    for k in ("env", "dictionary", "params"):
        if not isinstance(d.get(k, {}), Mapping):
            raise ValueError(f"{where}.{k} must be a mapping, got {d[k]!r}")
    rec = Recipe(**{k: (dict(v) if isinstance(v, Mapping) else v) for k, v in d.items()})
    try:
        get_spec(rec.method).check_params(rec.params)
    except ValueError as exc:
        raise ValueError(f"{where}.params: {exc}") from None
    from_mapping(DictionarySettings, f"{where}.dictionary", rec.dictionary)
    if task is not None:
        unknown = sorted(set(rec.env) - env_keywords(task))
        if unknown:
            raise ValueError(f"{where}.env: {task} takes no env argument {unknown}")
    return rec


def load_recipes(path: str | Path) -> dict[str, Recipe]:
    """The recipes of a recipe file (YAML: ``format``, ``tasks: {task id: entry}``, optional ``provenance``),
    e.g. the one :func:`cloth_eval.fit.fit_recipe` writes."""
    import yaml

    from cloth_envs.validation import check_keys

    path = Path(path)
    data = check_keys(str(path), yaml.safe_load(path.read_text()), ("format", "tasks", "provenance"))
    if data.get("format") != RECIPE_FORMAT:
        raise ValueError(f"{path}: format must be {RECIPE_FORMAT!r}, got {data.get('format')!r}")
    tasks = data.get("tasks")
    if not isinstance(tasks, Mapping) or not tasks:
        raise ValueError(f"{path}: tasks must map task ids to recipes, got {tasks!r}")
    return {t: recipe_from_data(f"{path}: tasks.{t}", entry, t) for t, entry in tasks.items()}


RECIPE_FILES = Path(__file__).resolve().parent / "recipe_files"
RECIPES: dict[str, dict[str, Recipe]] = {p.stem: load_recipes(p) for p in sorted(RECIPE_FILES.glob("*.yml"))}
"""The named recipes: ``cloth_eval/recipe_files/<name>.yml``, one recipe per task."""


def recipe(name: str, task: str) -> Recipe:
    """The recipe ``name`` of ``task`` (an id such as ``"ClothPlace-v0"``): a name of :data:`RECIPES` or
    the path of a recipe file (:func:`load_recipes`); ValueError naming what exists."""
    task = task.split(":")[-1]
    if isinstance(name, (str, Path)) and str(name).endswith((".yml", ".yaml")):
        chosen = load_recipes(name)
        if task not in chosen:
            raise ValueError(f"recipe file {name} has no recipe for {task}; it has {sorted(chosen)}")
        return chosen[task]
    if name not in RECIPES:
        raise ValueError(f"recipe must be one of {sorted(RECIPES)} or a recipe file (.yml), got {name!r}")
    if task not in RECIPES[name]:
        raise ValueError(f"recipe {name!r} has no configuration for {task}; it has {sorted(RECIPES[name])}")
    return RECIPES[name][task]


def _setting(own: Mapping[str, Any], override: Mapping[str, Any], key: str, task: str) -> Any:
    """Setting ``key`` on ``task``: the override's (one value, or per task with an optional ``default``),
    else the recipe's own (None: the method's default)."""
    if key not in override:
        return own.get(key)
    value = override[key]
    if not isinstance(value, Mapping):
        return value
    return value.get(task, value.get("default", own.get(key)))


def method_entry(name: str, tasks: Sequence[str], label: str | None = None,
                 dictionary: Mapping[str, Any] | None = None,
                 params: Mapping[str, Any] | None = None,
                 task_env: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A sweep method entry that runs recipe ``name`` on each of ``tasks`` (per-task values);
    ``dictionary``: build settings that replace the recipe's own on every task (e.g. ``materials``);
    ``params``: settings of the method that replace the recipe's own (a value, or one per task as in a
    sweep entry's params); ``task_env``: env arguments of a variant of the task (``cloth_size``,
    ``material``, ``camera``, ...), for the servo's env and its demonstrations alike (``camera``
    replaces the recipe's)."""
    if dictionary is not None and not isinstance(dictionary, Mapping):
        raise ValueError(f"dictionary must be a mapping of build settings, got {dictionary!r}")
    if params is not None and not isinstance(params, Mapping):
        raise ValueError(f"params must be a mapping of the method's settings, got {params!r}")
    if task_env is not None and not isinstance(task_env, Mapping):
        raise ValueError(f"task_env must be a mapping of env arguments, got {task_env!r}")
    variant = dict(task_env or {})
    conditions = sorted(set(variant) & set(condition_keys()))
    if conditions:
        raise ValueError(f"task_env may not set {conditions}: a sweep's conditions set them (conditions: "
                         f"[{{{conditions[0]}: ...}}])")
    camera = variant.pop("camera", None)
    chosen = {t: recipe(name, t) for t in tasks}
    methods = {r.method for r in chosen.values()}
    if len(methods) != 1:
        raise ValueError(f"recipe {name!r} uses different methods on {list(tasks)}: {sorted(methods)}")
    keys = sorted({k for r in chosen.values() for k in r.params} | set(params or {}))
    entry = {
        "method": methods.pop(),
        "name": label or (Path(name).stem if str(name).endswith((".yml", ".yaml")) else name),
        "goal_mode": {t: r.goal_mode for t, r in chosen.items()},
        "camera": {t: camera or r.camera for t, r in chosen.items()},
        "env": {t: {**r.env, **variant} for t, r in chosen.items()},
        "params": {k: {t: _setting(r.params, params or {}, k, t) for t, r in chosen.items()} for k in keys},
    }
    if entry["method"] in DICTIONARY_METHODS or dictionary is not None:  # the others build no dictionary
        demos = {"env": variant} if variant else {}
        entry["dictionary"] = {t: {**r.dictionary, **demos, **(dictionary or {})} for t, r in chosen.items()}
    return entry

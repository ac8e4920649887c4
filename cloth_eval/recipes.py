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

:meth:`Recipe.resolve` gives a recipe on one task with every value resolved and checked
(:class:`ResolvedRecipe`: the method, the goal mode, the env arguments, the servo's typed settings and
the dictionary's build). :func:`cloth_eval.preset.servo_for` turns that into a policy; a sweep method
entry ``{recipe: best}`` resolves the same on each of its tasks, ``{recipe: best, dictionary: {materials:
[...]}}`` the same with those build settings replaced (``params``: those servo settings replaced).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from cloth_eval.policies import DICTIONARY_METHODS
from cloth_eval.settings import CAMERA_RULE, Condition, DictionarySettings, camera_env, declarations, from_mapping


def condition_keys() -> tuple[str, ...]:
    """The env arguments a sweep's condition sets (:class:`cloth_eval.settings.Condition`)."""
    return tuple(s.name for s in declarations(Condition))


@dataclass(frozen=True)
class Recipe:
    """One task's servo configuration.

    :param method: the registry method (``"how"``: the dictionary servo; ``"meet"``: the hand-meeting
        servo, which has no dictionary).
    :param goal_mode: the env's and the servo's goal mode (``None``: the task's default).
    :param camera: the camera of the demonstrations and of the servo's env (``None``: the env's default),
        or several joined by ``"+"`` (``"main+top"``: the dictionary servo reads their views side by
        side; :func:`cloth_eval.settings.camera_views`).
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

    def resolve(self, task: str, *, dictionary: Mapping[str, Any] | None = None,
                params: Mapping[str, Any] | None = None, base: DictionarySettings | None = None,
                where: str = "recipe", **task_env: Any) -> "ResolvedRecipe":
        """The recipe on ``task`` with every value resolved and checked (ValueError naming ``where``).

        ``task_env``: env arguments of a variant of the task (``cloth_size=0.3``, ``camera="wide"``,
        ``material="towel"``, ...): they go into the servo's env and into the demonstrations of its
        dictionary (``camera`` replaces the recipe's; a condition's keys, such as ``material``, become
        :attr:`ResolvedRecipe.condition`). ``dictionary``: build settings over the recipe's own (a method
        that builds no dictionary takes none); ``params``: the method's settings over the recipe's own;
        ``base``: the build settings the recipe's own replace (default: the settings' defaults)."""
        return _resolve(self, task, dictionary, params, base, where, task_env)


@dataclass(frozen=True)
class ResolvedRecipe:
    """A recipe on one task, every value resolved: what ``servo_for`` runs and what a sweep cell of the
    recipe runs.

    :param task: the task id.
    :param method: the registry method.
    :param goal_mode: the env's and the servo's goal mode.
    :param camera: the camera of the servo's env and of the demonstrations (None: the env's default;
        several joined by ``"+"``).
    :param env: further env arguments of the servo's env (the recipe's and the variant's).
    :param condition: the variant's condition settings (material, randomized physics or visuals).
    :param params: the method's parameters (None: the method's default), without the dictionary file.
    :param dictionary: how the dictionary is built (None: the method builds none).
    """

    task: str
    method: str
    goal_mode: str
    camera: str | None = None
    env: Mapping[str, Any] = field(default_factory=dict)
    condition: Condition = field(default_factory=Condition)
    params: Mapping[str, Any] = field(default_factory=dict)
    dictionary: DictionarySettings | None = None

    def servo_settings(self) -> Any:
        """The servo's settings (an instance of the method's settings class of :mod:`how_policy.settings`:
        the recipe's values, the others at their defaults), or None for a method without one."""
        from cloth_eval.policies import get_spec

        spec = get_spec(self.method)
        if spec.settings is None:
            return None
        names = set(spec.settings.names())
        return spec.settings.from_values({k: v for k, v in self.params.items() if k in names and v is not None})

    def dictionary_job(self, cache: str | Path, versions: Mapping[str, Any] | None = None) -> Any:
        """Where the dictionary is cached under ``cache`` (:class:`cloth_eval.builds.DictionaryJob`; a shipped
        one where the cache lacks its key), or None without a dictionary."""
        from cloth_eval.builds import dictionary_job

        return None if self.dictionary is None else dictionary_job(self.task, self.dictionary, Path(cache), versions)

    def policy_params(self, dictionary_file: str | Path | None = None) -> dict[str, Any]:
        """The keyword arguments of ``make_policy(method, env, ...)``: the set parameters and the dictionary
        file (required when the recipe builds a dictionary)."""
        params = {k: v for k, v in self.params.items() if v is not None}
        if self.dictionary is not None:
            if dictionary_file is None:
                raise ValueError(f"the {self.method!r} servo on {self.task} needs its dictionary file: "
                                 "give dictionary_file=job.path (dictionary_job(cache))")
            params["dictionary"] = str(dictionary_file)
        return params

    def env_kwargs(self, params: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """The servo env's arguments without the goal mode: the method's (observation mode, episode
        context; ``params``: :meth:`policy_params`), the recipe's and the variant's, the camera and the
        condition's."""
        from cloth_eval.policies import get_spec

        if params is None:
            params = {k: v for k, v in self.params.items() if v is not None}
        return {**get_spec(self.method).env_kwargs(params),
                **self.env, **camera_env(self.camera), **self.condition.env_kwargs()}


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


SERVO_ENV_KEYS = ("obs_mode", "camera", "goal_mode")
"""Env arguments a recipe's ``env`` may not set: the method's observation mode, and the recipe's camera and
goal mode (their own fields)."""


def check_env_section(where: str, kw: Any, task: str) -> dict[str, Any]:
    """A servo env's further keyword arguments on ``task``: those the task's env class takes, none of
    :data:`SERVO_ENV_KEYS` and no condition's setting (ValueError naming ``where`` and the key)."""
    import difflib

    from cloth_envs.registry import env_keywords

    if kw is None:
        return {}
    if not isinstance(kw, Mapping):
        raise ValueError(f"{where} must be a mapping of env keyword arguments, got {kw!r}")
    takes = env_keywords(task)
    for k in kw:
        if k in SERVO_ENV_KEYS or k in condition_keys():
            raise ValueError(f"{where}.{k}: {k!r} is set by the sweep (the method's obs mode, its 'camera' or "
                             "'goal_mode' key, or a condition), not by a method's env section")
        if k not in takes:
            near = difflib.get_close_matches(str(k), sorted(takes), n=1)
            raise ValueError(f"{where}.{k}: {task} takes no env argument {k!r}"
                             + (f"; did you mean {near[0]!r}?" if near else "") + f" (it takes {sorted(takes)})")
    return dict(kw)


def _resolve(rec: Recipe, task: str, dictionary: Mapping[str, Any] | None, params: Mapping[str, Any] | None,
             base: DictionarySettings | None, where: str, task_env: Mapping[str, Any]) -> ResolvedRecipe:
    """:meth:`Recipe.resolve`."""
    from dataclasses import replace

    import cloth_envs
    from cloth_envs.validation import check_choice

    from cloth_eval.envs import task_name
    from cloth_eval.policies import get_spec
    from cloth_eval.settings import check_task_env

    task = task_name(task)
    for name, value in (("dictionary", dictionary), ("params", params)):
        if value is not None and not isinstance(value, Mapping):
            what = "build settings" if name == "dictionary" else "the method's settings"
            raise ValueError(f"{name} must be a mapping of {what}, got {value!r}")
    check_task_env(f"{where} task_env", {k: v for k, v in task_env.items() if k != "camera"})
    variant = dict(task_env)
    camera = CAMERA_RULE.check(f"{where} camera", variant.pop("camera", None) or rec.camera)
    own = {k: variant.pop(k) for k in list(variant) if k in condition_keys()}  # material, randomize_*
    condition = from_mapping(Condition, f"{where} task_env", own)
    env = check_env_section(f"{where} env", {**rec.env, **variant}, task)
    spec = get_spec(rec.method)
    merged = {**rec.params, **(params or {})}
    spec.check_params(merged)
    dictionary_method = rec.method in DICTIONARY_METHODS
    missing = [k for k in spec.required if merged.get(k) is None and not (k == "dictionary" and dictionary_method)]
    if missing:
        raise ValueError(f"{where} params: method {rec.method!r} needs {missing}")
    goal_mode = rec.goal_mode or cloth_envs.TASKS[task].goal_mode
    check_choice(f"{where} goal_mode ({task})", goal_mode, cloth_envs.TASKS[task].goal_modes)
    if dictionary is not None and not dictionary_method:
        raise ValueError(f"{where} dictionary: only the methods {list(DICTIONARY_METHODS)} build a dictionary, "
                         f"not {rec.method!r}")
    build = None
    if dictionary_method and merged.get("dictionary") is None:
        demos = {**variant, **condition.env_kwargs()}  # the demonstrations' variant of the task
        build = from_mapping(DictionarySettings, f"{where} dictionary",
                             {**rec.dictionary, **({"env": demos} if demos else {}), **(dictionary or {})}, base)
        build = build if camera is None else replace(build, camera=camera)
    return ResolvedRecipe(task=task, method=rec.method, goal_mode=goal_mode, camera=camera, env=env,
                          condition=condition, params=merged, dictionary=build)

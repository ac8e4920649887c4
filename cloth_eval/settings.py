"""The evaluation settings as data: how a servo's dictionary is built (:class:`DictionarySettings`) and
the env conditions an episode runs under (:class:`Condition`).

Each setting is one field of a frozen dataclass, declared once with its default, its one-line meaning
and the values it allows (a :class:`Rule`, whose checks are :mod:`cloth_envs.validation`'s). The sweep
config's sections (:func:`from_mapping`), ``scripts/build_dictionary.py``'s flags (:func:`add_arguments`),
the docs' reference (:func:`reference_table`) and the error messages derive from these fields.

One rule decides what a per-task value is (:func:`is_per_task`): a non-empty mapping whose keys are all
task ids or ``default``; :func:`per_task` takes a task's value out of it.
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Sequence

from cloth_envs.validation import (check_bool, check_choice, check_int, check_interval, check_keys, check_nonnegative,
                                  check_positive)

__all__ = ["BACKENDS", "BackendSettings", "Condition", "DictionarySettings", "Rule", "add_arguments", "check_per_task",
           "check_task_env", "declarations", "from_arguments", "from_mapping", "is_per_task", "per_task",
           "reference_table", "setting"]


@dataclass(frozen=True)
class Rule:
    """The values a setting allows.

    :param allowed: what it allows, in words (messages and the docs' reference).
    :param check: ``check(name, value) -> value`` in its canonical type, or TypeError / ValueError naming
        ``name``, the value and what is allowed.
    :param parse: a command-line value's text to the value (:func:`add_arguments`).
    """

    allowed: str
    check: Callable[[str, Any], Any]
    parse: Callable[[str], Any] = str


def _optional(rule: Rule) -> Rule:
    """``rule``, or None."""
    def check(name: str, value: Any) -> Any:
        return None if value is None else rule.check(name, value)

    def parse(text: str) -> Any:
        return None if text.lower() in ("none", "null") else rule.parse(text)

    return Rule(f"{rule.allowed} or null", check, parse)


def _integer(low: int) -> Rule:
    return Rule(f"an integer >= {low}", lambda name, v: check_int(name, v, minimum=low), int)


_POSITIVE = Rule("a number > 0", check_positive, float)
_NONNEGATIVE = Rule("a number >= 0", check_nonnegative, float)
_SHARE = Rule("a number in [0, 1]", lambda name, v: check_interval(name, v, 0.0, 1.0), float)
_FLAG = Rule("true or false", check_bool)


def _choice(choices: Callable[[], Sequence[str]]) -> Rule:
    """One of ``choices()`` (read when checked: registries that fill at import)."""
    def check(name: str, value: Any) -> str:
        return check_choice(name, value, tuple(choices()))

    return Rule("one of " + ", ".join(repr(c) for c in choices()), check)


def _materials() -> tuple[str, ...]:
    import cloth_envs

    return tuple(sorted(cloth_envs.MATERIALS))


def _pairings() -> tuple[str, ...]:
    from how_policy.dictionary import PAIRINGS

    return tuple(PAIRINGS)


def _cameras() -> tuple[str, ...]:
    from cloth_envs.scene import CAMERAS

    return tuple(CAMERAS)


def camera_views(name: str, value: Any) -> tuple[str, ...]:
    """The cameras of a camera setting: one camera name, or several joined by ``"+"`` (``"main+top"``:
    the views of ``main`` and ``top`` side by side, the first the env's scene camera)."""
    if not isinstance(value, str) or not value:
        raise ValueError(f"{name} must be a camera name of {_cameras()} or several joined by '+' "
                         f"(e.g. 'main+top'), got {value!r}")
    label = f"{name} {value!r}: each camera" if "+" in value else name
    views = tuple(check_choice(label, v, _cameras()) for v in value.split("+"))
    if len(set(views)) != len(views):
        raise ValueError(f"{name} must join distinct cameras, got {value!r}")
    return views


def camera_env(camera: str | None) -> dict[str, Any]:
    """The env arguments of a camera setting (:func:`camera_views`): ``camera``, and with several views
    ``cameras`` (the observation renders each of them)."""
    if not camera:
        return {}
    views = camera_views("camera", camera)
    return {"camera": views[0]} if len(views) == 1 else {"camera": views[0], "cameras": views}


CAMERA_RULE = _optional(Rule("a camera name, or several joined by '+' ('main+top': their views side by side)",
                             lambda name, v: "+".join(camera_views(name, v))))


def _check_material(name: str, value: Any) -> str | dict[str, float]:
    """A preset name, or a mapping of :class:`cloth_envs.Material`'s fields as the full Material's fields."""
    from collections.abc import Mapping

    from cloth_envs.materials import get_material

    if isinstance(value, Mapping):
        try:
            return get_material(value).as_dict()
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name}: {exc}") from None
    return check_choice(name, value, _materials())


def _check_presets(name: str, value: Any) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, Iterable):
        raise TypeError(f"{name} must be a list of material presets, got {value!r}")
    out = tuple(check_choice(f"{name}[{i}]", m, _materials()) for i, m in enumerate(value))
    if len(set(out)) != len(out):
        raise ValueError(f"{name} must list distinct presets, got {list(value)!r}")
    return out


RECIPE_ENV_KEYS = ("obs_mode", "episode_context", "goal_mode", "cameras", "camera", "render_mode", "render_size")
"""Env arguments a task variant (:attr:`DictionarySettings.env`) may not set: the recipe's (observation,
goal mode, cameras; ``camera`` has its own setting) or viewing only."""


def check_task_env(name: str, value: Any) -> dict[str, Any]:
    """A mapping of a task's env arguments (JSON values) outside :data:`RECIPE_ENV_KEYS`."""
    import json
    from collections.abc import Mapping

    if not isinstance(value, Mapping) or not all(isinstance(k, str) for k in value):
        raise TypeError(f"{name} must be a mapping of env arguments such as {{cloth_size: 0.3}}, got {value!r}")
    taken = sorted(set(value) & set(RECIPE_ENV_KEYS))
    if taken:
        raise ValueError(f"{name} may not set {taken}: the recipe chooses the observation, goal mode and cameras "
                         "(camera: its own setting), and render_mode / render_size only view the env (give them to "
                         "gym.make)")
    try:
        json.dumps(dict(value), sort_keys=True)
    except TypeError:
        raise TypeError(f"{name} values must be numbers, strings, booleans, lists or mappings, got {value!r}") \
            from None
    return dict(sorted(value.items()))


def _check_demo_seeds(name: str, value: Any) -> tuple[int, ...]:
    from cloth_eval.seeds import check_split_seeds

    return check_split_seeds(name, value, "demos")


def _check_feature(name: str, value: Any) -> str:
    from how_policy.features import make_feature

    if not isinstance(value, str):
        raise TypeError(f"{name} must be a how_policy feature name such as 'how+hog', got {value!r}")
    try:
        make_feature(value)
    except (ValueError, TypeError, KeyError) as exc:
        raise ValueError(f"{name} must be a how_policy feature name such as 'how+hog', got {value!r} ({exc})") \
            from None
    return value


def setting(default: Any, meaning: str, rule: Rule, **tags: Any) -> Any:
    """A settings field: its default, its one-line meaning, its :class:`Rule` and tags (``stage``:
    ``"demonstrations"`` or ``"build"``; ``human``: the person's settings; ``config``: False where the
    sweep sets it from another key)."""
    return field(default=default, metadata={"meaning": meaning, "rule": rule, **tags})


class _Checked:
    """Checks every field against its rule after construction (values in their canonical types)."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if "rule" in f.metadata:
                object.__setattr__(self, f.name, f.metadata["rule"].check(f.name, getattr(self, f.name)))


@dataclass(frozen=True)
class DictionarySettings(_Checked):
    """How a servo's dictionary is built: the expert's demonstrations (the ``demonstrations`` stage),
    then :func:`cloth_eval.dictionaries.build_from_trajectories` (the ``build`` stage)."""

    seeds: tuple[int, ...] = setting(tuple(range(20)), "the seeds of the expert's demonstrations (demos split): "
                                     "'0-19', '0,5' or a list", Rule("seeds of the demos split 0-499",
                                                                     _check_demo_seeds), stage="demonstrations")
    max_steps: int | None = setting(None, "the demonstrations' episode length (null: the task's)",
                                    _optional(_integer(1)), stage="demonstrations")
    noise: float = setting(0.02, "the std (metres per gripper coordinate) of the smooth offset on the expert's path "
                           "(cloth_eval.datasets.CollectionPolicy; 0: the clean expert)", _NONNEGATIVE,
                           stage="demonstrations")
    materials: tuple[str, ...] = setting((), "record the seeds once per material preset and build from all of "
                                         "them (empty: the task's own material)",
                                         Rule("a list of distinct material presets", _check_presets),
                                         stage="demonstrations")
    randomize_visuals: bool = setting(False, "record the demonstrations with randomized visuals (cloth colour, "
                                      "light, camera jitter drawn per seed)", _FLAG, stage="demonstrations")
    camera: str | None = setting(None, "the demonstrations' camera, or cameras joined by '+' whose views are "
                                 "recorded side by side (null: the env's default); set from the method's camera",
                                 CAMERA_RULE, stage="demonstrations", config=False)
    env: dict[str, Any] | None = setting(None, "further env arguments of the demonstrations, a variant of the task "
                                         "({cloth_size: 0.3, material: towel}; null: the task's own); servo_for's "
                                         "env arguments", _optional(Rule("a mapping of env arguments", check_task_env)),
                                         stage="demonstrations")
    feature: str = setting("how+hog", "the how_policy feature", Rule("a how_policy feature name", _check_feature),
                           stage="build")
    n_pairs: int = setting(5000, "frame pairs sampled from the demonstrations", _integer(1), stage="build")
    n_words: int = setting(300, "words of the dictionary (K-means centres)", _integer(1), stage="build")
    seed: int = setting(0, "the seed of the pairs' draw, the K-means and the foreground's frames", _integer(0),
                        stage="build")
    fit_frames: int = setting(64, "training frames that fit the foreground colour mixture", _integer(1),
                              stage="build")
    pairs: str = setting("random", "which frames make a word sample: 'random' (the paper's Algorithm 2), 'final' "
                         "(each frame with its demonstration's last) or 'next' (with the next frame where the "
                         "demonstration passes a goal of the task's sequence)", _choice(_pairings), stage="build")
    local_stride: int | None = setting(None, "also store the goal-local words of every this-many-th frame (for a "
                                       "servo's local_demos; null: none)", _optional(_integer(1)), stage="build")
    kmeans_dims: int | None = setting(None, "K-means on this many principal components of the words (null: the "
                                      "full features)", _optional(_integer(1)), stage="build")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.materials and self.env and "material" in self.env:
            raise ValueError(f"env sets material={self.env['material']!r} and materials={list(self.materials)} "
                             "records once per material: give one of them")

    def demo_env_kwargs(self) -> dict[str, Any]:
        """The env kwargs of the demonstrations beyond the ``materials`` (only those set)."""
        own = {"randomize_visuals": True} if self.randomize_visuals else {}
        return {**own, **camera_env(self.camera), **(self.env or {})}


@dataclass(frozen=True)
class Condition(_Checked):
    """The env settings of one condition (null: the task's own). The person's settings (``human_*``) apply
    to the human-in-the-loop tasks only."""

    name: str = field(default="default", metadata={"meaning": "the condition's name in the tables (default: its "
                                                              "settings, e.g. 'material=towel')"})
    material: str | dict[str, float] | None = setting(
        None, "the env's material: a preset of cloth_envs.MATERIALS or a mapping of cloth_envs.Material's fields "
        "({young: 3.0e4, thickness: 0.002}; the others at their defaults)",
        _optional(Rule("a preset (" + ", ".join(repr(m) for m in _materials()) + ") or a mapping of Material fields",
                       _check_material)))
    randomize_visuals: bool | None = setting(None, "the env's randomize_visuals: cloth colour, light direction and "
                                             "camera position drawn per episode", _optional(_FLAG))
    randomize_physics: bool | None = setting(None, "the env's randomize_physics: stiffness, damping, mass and "
                                             "friction drawn per episode", _optional(_FLAG))
    human_speed: float | None = setting(None, "the scripted person's pace, a multiplier (2: twice as fast)",
                                        _optional(_POSITIVE), human=True)
    human_amplitude: float | None = setting(None, "how far the scripted person moves, a multiplier of their drawn "
                                            "amplitude", _optional(_POSITIVE), human=True)
    human_tug: float | None = setting(None, "how hard the scripted person pulls, a multiplier of their hands' motion "
                                      "toward themselves", _optional(_POSITIVE), human=True)
    human_pause: float | None = setting(None, "the chance that the scripted person pauses before each move",
                                        _optional(_SHARE), human=True)
    human_switch: float | None = setting(None, "the chance that the scripted person changes their mind part-way",
                                         _optional(_SHARE), human=True)
    human_hand_size: float | None = setting(None, "the size of the person's hands, a multiple of the default hand's "
                                            "(visual only)", _optional(_POSITIVE), human=True)

    def env_kwargs(self) -> dict[str, Any]:
        """The env kwargs of the condition (only those set)."""
        return {s.name: getattr(self, s.name) for s in declarations(Condition) if getattr(self, s.name) is not None}

    def applies_to(self, task: str) -> bool:
        """Whether the condition applies to ``task`` (the person's settings: human tasks only)."""
        import cloth_envs

        human = [s.name for s in declarations(Condition) if s.metadata.get("human")]
        return all(getattr(self, k) is None for k in human) or cloth_envs.TASKS[task].human


def _split_seeds(split: str) -> Rule:
    """Seeds of the seed split ``split`` (:data:`cloth_eval.seeds.SPLITS`), given as ``"a-b,c"`` or a list."""
    from cloth_eval.seeds import SPLITS, check_split_seeds

    seeds = SPLITS[split]
    return Rule(f"seeds of the {split} split {seeds.start}-{seeds.stop - 1}",
                lambda name, v: check_split_seeds(name, v, split), str)


def _check_dictionary_seeds(name: str, value: Any) -> tuple[int, ...]:
    if isinstance(value, str):
        value = [v for v in value.replace(",", " ").split()]
    if isinstance(value, int) or not isinstance(value, Iterable):
        raise TypeError(f"{name} must list two or more dictionary seeds, got {value!r}")
    seeds = tuple(check_int(f"{name}[{i}]", int(v) if isinstance(v, str) and v.isdigit() else v, minimum=0)
                  for i, v in enumerate(value))
    if len(set(seeds)) < 2 or len(set(seeds)) != len(seeds):
        raise ValueError(f"{name} must name at least two distinct seeds (a score pooled over dictionaries), "
                         f"got {list(value)!r}")
    return seeds


BACKENDS = ("local", "ray")
"""Where the work runs (:mod:`cloth_eval.sweep.backends`: ``LocalBackend``, ``RayBackend``)."""


def _check_address(name: str, value: Any) -> str:
    if not isinstance(value, str) or not value.strip():
        raise TypeError(f"{name} must be a Ray address such as 'auto' or 'ray://head:10001', got {value!r}")
    return value


@dataclass(frozen=True)
class BackendSettings(_Checked):
    """Where a sweep's or a recipe search's work runs (:mod:`cloth_eval.sweep.backends`): the
    demonstrations, the dictionaries and the episodes."""

    backend: str = setting("local", "'local': spawned worker processes; 'ray': Ray tasks of one CPU each",
                           _choice(lambda: BACKENDS))
    workers: int = setting(2, "worker processes, or the CPUs of a local Ray instance (0: in this process)",
                           _integer(0))
    ray_address: str | None = setting(None, "the Ray cluster to run on (null: a local instance)",
                                      _optional(Rule("a Ray address such as 'auto'", _check_address)))

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.ray_address is not None and self.backend != "ray":
            raise ValueError(f"ray_address={self.ray_address!r} needs backend='ray', not {self.backend!r}")


@dataclass(frozen=True)
class FitSettings(_Checked):
    """The settings of a recipe search (:func:`cloth_eval.fit.fit_recipe`, ``cloth-fit``'s flags)."""

    trials: int = setting(40, "trials in the study (an earlier run's of the same folder count)", _integer(1))
    timeout_min: float | None = setting(None, "stop starting trials after this many minutes (null: none)",
                                        _optional(_POSITIVE))
    seed: int = setting(0, "the TPE sampler's seed (a seeded fit draws the same trials)", _integer(0))
    startup_trials: int = setting(5, "trials drawn at random before TPE models the others; the median pruner "
                                  "waits for as many finished trials", _integer(1))
    validation_seeds: tuple[int, ...] = setting(tuple(range(500, 520)), "the seeds every trial is scored on",
                                                _split_seeds("validation"))
    batch: int = setting(5, "seeds per batch; a trial reports its score after each and may be pruned", _integer(1))
    dictionary_seeds: tuple[int, ...] = setting((0, 1), "the dictionaries' seeds a trial's score is pooled over",
                                                Rule("two or more distinct integers >= 0", _check_dictionary_seeds,
                                                     str))
    held_out: tuple[int, ...] | None = setting(tuple(range(2000, 2020)), "held-out seeds the chosen recipe "
                                               "is run on (null: none)", _optional(_split_seeds("test")))
    max_steps: int | None = setting(None, "the episodes' length (null: the task's)", _optional(_integer(1)))


def declarations(cls: type) -> tuple[dataclasses.Field, ...]:
    """The fields of ``cls`` that are settings (those with a rule), in declaration order."""
    return tuple(f for f in dataclasses.fields(cls) if "rule" in f.metadata)


def from_mapping(cls: type, where: str, data: Any, base: Any = None) -> Any:
    """An instance of settings class ``cls``: ``base`` (else the defaults) with the settings of the
    mapping ``data`` (config keys only), each checked by its rule; ValueError naming ``where.key``."""
    rules = {f.name: f.metadata["rule"] for f in declarations(cls) if f.metadata.get("config", True)}
    data = check_keys(where, {} if data is None else data, list(rules))
    values = {}
    for k, v in data.items():
        try:
            values[k] = rules[k].check(f"{where}.{k}", v)
        except (TypeError, ValueError) as exc:
            raise ValueError(str(exc)) from None
    return dataclasses.replace(base if base is not None else cls(), **values)


def add_arguments(cls: type, parser: argparse.ArgumentParser, stage: str | None = None,
                  exclude: Sequence[str] = ()) -> None:
    """A ``--flag`` per setting of ``cls`` (of ``stage`` where given, less ``exclude``) on ``parser``, with
    its default and meaning; :func:`from_arguments` reads them back."""
    for f in declarations(cls):
        if (stage is not None and f.metadata.get("stage") != stage) or f.name in exclude:
            continue
        rule = f.metadata["rule"]
        parser.add_argument("--" + f.name.replace("_", "-"), dest=f.name, type=rule.parse, default=f.default,
                            help=f"{f.metadata['meaning']} ({rule.allowed}; default {f.default!r})")


def from_arguments(cls: type, args: argparse.Namespace, stage: str | None = None) -> Any:
    """An instance of ``cls`` from the parsed flags of :func:`add_arguments` (each checked, a message naming
    the flag)."""
    values = {f.name: f.metadata["rule"].check("--" + f.name.replace("_", "-"), getattr(args, f.name))
              for f in declarations(cls)
              if (stage is None or f.metadata.get("stage") == stage) and hasattr(args, f.name)}
    return cls(**values)


def reference_table(cls: type) -> str:
    """A markdown table of the settings of ``cls``: name, default, allowed values, meaning."""
    lines = ["| setting | default | allowed | meaning |", "|---|---|---|---|"]
    for f in declarations(cls):
        default = list(f.default) if isinstance(f.default, tuple) and len(f.default) < 5 else f.default
        if isinstance(f.default, tuple) and len(f.default) >= 5:
            default = f"{f.default[0]}-{f.default[-1]}"
        meaning = f.metadata["meaning"].replace("|", "\\|")
        lines.append(f"| `{f.name}` | `{default!r}` | {f.metadata['rule'].allowed} | {meaning} |")
    return "\n".join(lines) + "\n"


def is_per_task(value: Any) -> bool:
    """Whether ``value`` holds one value per task: a non-empty mapping whose keys are all task ids or
    ``default``."""
    import cloth_envs

    return isinstance(value, Mapping) and bool(value) and all(k in cloth_envs.TASKS or k == "default" for k in value)


def per_task(value: Any, task: str) -> Any:
    """``task``'s value: a per-task mapping's entry for the task (else its ``default``), a string with
    ``{task}`` replaced (an entry's too), anything else as it is."""
    if is_per_task(value):
        value = value[task] if task in value else value["default"]
    if isinstance(value, str):
        return value.replace("{task}", task)
    return value


def check_per_task(where: str, value: Any, tasks: Sequence[str]) -> None:
    """ValueError if ``value`` is per task (:func:`is_per_task`) and lacks a value for one of ``tasks``
    (and a ``default``)."""
    if is_per_task(value) and "default" not in value:
        missing = [t for t in tasks if t not in value]
        if missing:
            raise ValueError(f"{where}: per-task values lack {missing}; give each task or a 'default' "
                             f"(got keys {list(value)})")

"""Task metadata beside the registry: one place that tests, scripts and the README use.

A task is its class and its :class:`TaskSpec`, added by one call, :func:`register_task`, which puts the
spec into :data:`TASKS` and its id into Gymnasium's registry. Whatever lists or looks up tasks (the
sweep, the RL hyperparameters' defaults, the docs' task reference, the tests) reads :data:`TASKS`.
``import cloth_envs`` registers the six tasks below; ``docs/add_task.md`` adds a seventh.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from gymnasium.envs.registration import parse_env_id, register, registry

from cloth_envs.goals import GOAL_MODES
from cloth_envs.validation import check_choice, check_instance, check_int


@dataclass(frozen=True)
class TaskSpec:
    """What a user needs to know about a registered task.

    :param env_id: the Gymnasium id, ``Name-v<k>`` (see "Versioning" in ``docs/environments.md``).
    :param entry_point: ``module:Class``; Gymnasium imports ``module`` at the first ``gym.make``.
    :param max_episode_steps: the registered time limit (control steps at 10 Hz).
    :param benchmark: the task's place in :func:`task_ids`' order: the seed paper's benchmark number
        (1-6) for its six tasks, the next free number for a new one.
    :param metric_keys: the task's metric terms in ``info`` (besides the common keys).
    :param success: the success rule, in words.
    :param goal_mode: the default goal mode (``"single"``, ``"set"`` or ``"sequence"``).
    :param goal_modes: the goal modes the task supports.
    :param human: whether a scripted human moves part of the cloth.
    :param tags: free labels for selecting tasks (``"robot"``, ``"human"``, ``"table"``, ``"air"``).
    :param expert_revision: the scripted expert's revision, raised whenever its motions change
        (it enters the key of cached demonstrations, so that none recorded before is reused).
    :param goal_revision: the revision of the task's goals, raised whenever the goals of one of its
        goal modes change (it enters the config hash of the task's sweep cells, so that no row
        measured against other goals is kept).
    """

    env_id: str
    entry_point: str
    max_episode_steps: int
    benchmark: int
    metric_keys: tuple[str, ...]
    success: str
    goal_mode: str = "single"
    goal_modes: tuple[str, ...] = ("single", "sequence")
    human: bool = False
    tags: tuple[str, ...] = ()
    expert_revision: int = 0
    goal_revision: int = 0


TASKS: dict[str, TaskSpec] = {}
"""Every task by Gymnasium id, in the order registered (the six: the paper's benchmark order): a
:class:`TaskSpec` each. Add to it with :func:`register_task` only."""


def _strings(name: str, value: object, empty: bool = True) -> tuple[str, ...]:
    check_instance(name, value, tuple, "a tuple of strings")
    if not all(isinstance(v, str) and v for v in value) or (not empty and not value):
        raise ValueError(f"{name} must be a {'' if empty else 'non-empty '}tuple of non-empty strings, got {value!r}")
    return value


def _check_spec(spec: TaskSpec, cls: type | None) -> None:
    check_instance("spec", spec, TaskSpec, "a cloth_envs.TaskSpec")
    check_instance("TaskSpec.env_id", spec.env_id, str, "a string")
    _, name, version = parse_env_id(spec.env_id)
    if version is None or not name or ":" in spec.env_id:
        raise ValueError(f"TaskSpec.env_id must be 'Name-v<k>' (a version, no ':'), got {spec.env_id!r}")
    where = f"TaskSpec {spec.env_id!r}"
    check_instance(f"{where}.entry_point", spec.entry_point, str, "a 'module:Class' string")
    module, _, attr = spec.entry_point.partition(":")
    if not module or not attr:
        raise ValueError(f"{where}.entry_point must be 'module:Class', got {spec.entry_point!r}")
    check_int(f"{where}.max_episode_steps", spec.max_episode_steps, minimum=1)
    check_int(f"{where}.benchmark", spec.benchmark)
    _strings(f"{where}.metric_keys", spec.metric_keys, empty=False)
    check_instance(f"{where}.success", spec.success, str, "a string")
    for mode in _strings(f"{where}.goal_modes", spec.goal_modes, empty=False):
        check_choice(f"{where}.goal_modes[...]", mode, GOAL_MODES)
    check_choice(f"{where}.goal_mode", spec.goal_mode, spec.goal_modes)
    check_instance(f"{where}.human", spec.human, bool, "True or False")
    _strings(f"{where}.tags", spec.tags)
    check_int(f"{where}.expert_revision", spec.expert_revision, minimum=0)
    check_int(f"{where}.goal_revision", spec.goal_revision, minimum=0)
    if cls is None:
        return
    if f"{cls.__module__}:{cls.__qualname__}" != spec.entry_point:
        raise ValueError(f"{where}.entry_point is {spec.entry_point!r}, but the class given is "
                         f"'{cls.__module__}:{cls.__qualname__}'")
    offered = getattr(cls, "goal_modes", spec.goal_modes)
    if not set(spec.goal_modes) <= set(offered):
        raise ValueError(f"{where}.goal_modes {spec.goal_modes} are not all offered by {cls.__qualname__} "
                         f"(its goal_modes: {tuple(offered)})")
    if getattr(cls, "default_goal_mode", spec.goal_mode) != spec.goal_mode:
        raise ValueError(f"{where}.goal_mode is {spec.goal_mode!r}, but {cls.__qualname__}.default_goal_mode "
                         f"is {cls.default_goal_mode!r}")


def _gym_kwargs(spec: TaskSpec) -> dict:
    # A string (the spec stays serialisable, e.g. for Minari): cloth_envs.vector resolves
    # make_<id> to ClothVectorEnv for that id. make_vec's default mode then uses it.
    return {"entry_point": spec.entry_point, "max_episode_steps": spec.max_episode_steps,
            "vector_entry_point": f"cloth_envs.vector:make_{spec.env_id}"}


def _registered_as(spec: TaskSpec) -> bool:
    """Whether Gymnasium's registry holds ``spec``'s id as :func:`register_task` registers it."""
    there = registry.get(spec.env_id)
    return there is not None and all(getattr(there, k) == v for k, v in _gym_kwargs(spec).items())


def register_task(spec: TaskSpec, cls: type | None = None) -> TaskSpec:
    """Add a task: ``spec`` into :data:`TASKS` and its id into Gymnasium's registry (entry point, time
    limit and the vector entry point of :class:`cloth_envs.vector.ClothVectorEnv`); returns ``spec``.

    The same spec again is a no-op; another spec under a registered id (or an id that Gymnasium holds
    for another env) is a ``ValueError`` naming the id: a changed task takes a new version
    (``docs/environments.md``, "Versioning"), or :func:`unregister_task` first.

    :param spec: the task's :class:`TaskSpec` (checked field by field).
    :param cls: the task class, where the caller has it: ``spec.entry_point`` must name it and its
        ``goal_modes`` / ``default_goal_mode`` must agree with the spec's, so that a mistake shows
        here rather than at the first ``gym.make``. Gymnasium still imports it from the entry point.
    """
    _check_spec(spec, cls)
    old = TASKS.get(spec.env_id)
    if old is not None and old != spec:
        changed = ", ".join(f"{f.name} ({getattr(old, f.name)!r} registered, {getattr(spec, f.name)!r} given)"
                            for f in fields(TaskSpec) if getattr(old, f.name) != getattr(spec, f.name))
        raise ValueError(f"task {spec.env_id!r} is registered already with another TaskSpec: {changed}; give "
                         "the changed task a new id version, or unregister_task it first")
    if old is None and spec.env_id in registry and not _registered_as(spec):
        raise ValueError(f"task {spec.env_id!r}: Gymnasium's registry holds that id for another env "
                         f"({registry[spec.env_id].entry_point}); choose another id")
    TASKS[spec.env_id] = spec
    if not _registered_as(spec):
        register(id=spec.env_id, **_gym_kwargs(spec))
    return spec


def unregister_task(env_id: str) -> TaskSpec:
    """Remove a task that :func:`register_task` added, from :data:`TASKS` and Gymnasium's registry
    (e.g. a test's own task afterwards); returns its spec."""
    if env_id not in TASKS:
        raise ValueError(f"task {env_id!r} is not registered; registered: {list(TASKS)}")
    registry.pop(env_id, None)
    return TASKS.pop(env_id)


def task_ids(tag: str | None = None) -> list[str]:
    """Registered ids, in benchmark order, optionally only those with ``tag``."""
    specs = sorted(TASKS.values(), key=lambda s: s.benchmark)
    return [s.env_id for s in specs if tag is None or tag in s.tags]


def env_keywords(env_id: str) -> frozenset[str]:
    """The keyword arguments ``env_id``'s env class takes: its own and every base class's."""
    import importlib
    import inspect

    module, name = TASKS[env_id.split(":")[-1]].entry_point.split(":")
    cls = getattr(importlib.import_module(module), name)
    return frozenset(p for k in cls.__mro__ if "__init__" in vars(k)
                     for p, v in inspect.signature(vars(k)["__init__"]).parameters.items()
                     if p != "self" and v.kind in (v.POSITIONAL_OR_KEYWORD, v.KEYWORD_ONLY))


# The six tasks, in the paper's benchmark order.
register_task(TaskSpec("ClothHumanFold-v0", "cloth_envs.tasks.human_fold:ClothHumanFoldEnv", 80, 1,
                       ("pair_distance", "corner_gap"),
                       "pair_distance < 0.04 m (the towel hangs folded in half from the four joined corners)",
                       goal_mode="set", goal_modes=("set", "single"), human=True, tags=("human", "air")))
register_task(TaskSpec("ClothHumanShirt-v0", "cloth_envs.tasks.human_shirt:ClothHumanShirtEnv", 100, 2,
                       ("sequence_distance", "goal_distance", "goals_reached"),
                       "every goal of the fold sequence reached in order (goals_remaining == 0)",
                       goal_mode="sequence", goal_modes=("sequence",), human=True, tags=("human", "table")))
register_task(TaskSpec("ClothHumanStretch-v0", "cloth_envs.tasks.human_stretch:ClothHumanStretchEnv", 80, 3,
                       ("shape_deviation", "within_tolerance_fraction"),
                       "shape_deviation < 0.012 m on at least 80% of the steps after the first second",
                       goal_mode="single", goal_modes=("single", "set"), human=True, tags=("human", "air")))
register_task(TaskSpec("ClothFlatten-v0", "cloth_envs.tasks.flatten:ClothFlattenEnv", 100, 4, ("coverage",),
                       "coverage > 0.95", tags=("robot", "table"), expert_revision=1))
register_task(TaskSpec("ClothPlace-v0", "cloth_envs.tasks.place:ClothPlaceEnv", 100, 5, ("placement_distance",),
                       "placement_distance < 0.035 m", tags=("robot", "table")))
register_task(TaskSpec("ClothFold-v0", "cloth_envs.tasks.fold:ClothFoldEnv", 60, 6,
                       ("fold_distance", "pair_distance", "fixed_drift"), "fold_distance < 0.04 m",
                       tags=("robot", "table"), expert_revision=1))

"""Task metadata beside the registry: one place that tests, scripts and the README use.

``import cloth_envs`` registers every entry of :data:`TASKS` with Gymnasium.
"""

from __future__ import annotations

from dataclasses import dataclass

from gymnasium.envs.registration import register


@dataclass(frozen=True)
class TaskSpec:
    """What a user needs to know about a registered task.

    :param env_id: the Gymnasium id.
    :param entry_point: ``module:Class``.
    :param max_episode_steps: the registered time limit (control steps at 10 Hz).
    :param benchmark: the seed paper's benchmark number (1-6).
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


TASKS: dict[str, TaskSpec] = {
    spec.env_id: spec
    for spec in (
        TaskSpec("ClothHumanFold-v0", "cloth_envs.tasks.human_fold:ClothHumanFoldEnv", 80, 1,
                 ("pair_distance", "corner_gap"),
                 "pair_distance < 0.04 m (the towel hangs folded in half from the four joined corners)",
                 goal_mode="set", goal_modes=("set", "single"), human=True, tags=("human", "air")),
        TaskSpec("ClothHumanShirt-v0", "cloth_envs.tasks.human_shirt:ClothHumanShirtEnv", 100, 2,
                 ("sequence_distance", "goal_distance", "goals_reached"),
                 "every goal of the fold sequence reached in order (goals_remaining == 0)",
                 goal_mode="sequence", goal_modes=("sequence",), human=True, tags=("human", "table")),
        TaskSpec("ClothHumanStretch-v0", "cloth_envs.tasks.human_stretch:ClothHumanStretchEnv", 80, 3,
                 ("shape_deviation", "within_tolerance_fraction"),
                 "shape_deviation < 0.012 m on at least 80% of the steps after the first second",
                 goal_mode="single", goal_modes=("single", "set"), human=True, tags=("human", "air")),
        TaskSpec("ClothFlatten-v0", "cloth_envs.tasks.flatten:ClothFlattenEnv", 100, 4, ("coverage",),
                 "coverage > 0.95", tags=("robot", "table"), expert_revision=1),
        TaskSpec("ClothPlace-v0", "cloth_envs.tasks.place:ClothPlaceEnv", 100, 5, ("placement_distance",),
                 "placement_distance < 0.035 m", tags=("robot", "table")),
        TaskSpec("ClothFold-v0", "cloth_envs.tasks.fold:ClothFoldEnv", 60, 6,
                 ("fold_distance", "pair_distance", "fixed_drift"), "fold_distance < 0.04 m",
                 tags=("robot", "table"), expert_revision=1),
    )
}
"""Every task by Gymnasium id, in the paper's benchmark order: a :class:`TaskSpec` each."""


def register_all() -> None:
    """Register every task of :data:`TASKS` with Gymnasium (``import cloth_envs`` does)."""
    for spec in TASKS.values():
        register(id=spec.env_id, entry_point=spec.entry_point, max_episode_steps=spec.max_episode_steps,
                 # A string (the spec stays serialisable, e.g. for Minari): cloth_envs.vector resolves
                 # make_<id> to ClothVectorEnv for that id. make_vec's default mode then uses it.
                 vector_entry_point=f"cloth_envs.vector:make_{spec.env_id}")


def task_ids(tag: str | None = None) -> list[str]:
    """Registered ids, in benchmark order, optionally only those with ``tag``."""
    specs = sorted(TASKS.values(), key=lambda s: s.benchmark)
    return [s.env_id for s in specs if tag is None or tag in s.tags]

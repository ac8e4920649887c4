"""Gymnasium cloth-manipulation environments on MuJoCo flex cloth.

``import cloth_envs`` registers the tasks; then ``gymnasium.make("ClothFold-v0")``. A new task is its
class and one :func:`register_task` call (``docs/add_task.md``).
"""

import os

# Headless offscreen rendering by default (Mesa llvmpipe works without a GPU); set MUJOCO_GL to override.
os.environ.setdefault("MUJOCO_GL", "egl")
# Mesa llvmpipe without worker threads: a process that rendered can then fork workers (with the
# threads, a forked child deadlocks at its first render; see cloth_envs.simulator).
os.environ.setdefault("LP_NUM_THREADS", "0")

from cloth_envs.env import ClothEnv  # noqa: E402
from cloth_envs.human_env import HumanClothEnv  # noqa: E402
from cloth_envs.experts import ScriptedExpert  # noqa: E402
from cloth_envs.materials import MATERIALS, Material, Randomization  # noqa: E402
from cloth_envs.goals import GOAL_MODES, Goal  # noqa: E402
from cloth_envs.human import HumanState, Intention, ScriptedHuman  # noqa: E402
from cloth_envs.registry import TASKS, TaskSpec, register_task, task_ids, unregister_task  # noqa: E402
from cloth_envs.scene import SimConfig  # noqa: E402
from cloth_envs.simulator import ClothSimulator  # noqa: E402

__all__ = ["TASKS", "TaskSpec", "register_task", "unregister_task", "task_ids", "ClothEnv", "HumanClothEnv",
           "ClothSimulator", "SimConfig", "ScriptedExpert", "MATERIALS", "Material", "Randomization", "GOAL_MODES",
           "Goal", "HumanState", "Intention", "ScriptedHuman"]

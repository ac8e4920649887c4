"""Gymnasium cloth-manipulation environments on MuJoCo flex cloth.

``import cloth_envs`` registers the tasks; then ``gymnasium.make("ClothFold-v0")``.
"""

import os

# Headless offscreen rendering by default (Mesa llvmpipe works without a GPU); set MUJOCO_GL to override.
os.environ.setdefault("MUJOCO_GL", "egl")
# Mesa llvmpipe without worker threads: a process that rendered can then fork workers (with the
# threads, a forked child deadlocks at its first render). Measured reason in cloth_envs.simulator.
os.environ.setdefault("LP_NUM_THREADS", "0")

from gymnasium.envs.registration import register  # noqa: E402

from cloth_envs.common import ClothEnv  # noqa: E402
from cloth_envs.experts import ScriptedExpert  # noqa: E402
from cloth_envs.materials import MATERIALS, Material, Randomization  # noqa: E402
from cloth_envs.simulator import ClothSimulator, SimConfig  # noqa: E402

TASKS = {
    "ClothFlatten-v0": ("cloth_envs.tasks.flatten:ClothFlattenEnv", 100),
    "ClothPlace-v0": ("cloth_envs.tasks.place:ClothPlaceEnv", 100),
    "ClothFold-v0": ("cloth_envs.tasks.fold:ClothFoldEnv", 60),
}

for _env_id, (_entry_point, _steps) in TASKS.items():
    register(id=_env_id, entry_point=_entry_point, max_episode_steps=_steps)

__all__ = ["TASKS", "ClothEnv", "ClothSimulator", "SimConfig", "ScriptedExpert", "MATERIALS", "Material",
           "Randomization"]

"""The servo of a named recipe in three lines:

    from cloth_eval import evaluate, servo_for

    policy, env_kwargs = servo_for("ClothPlace-v0", recipe="best")   # demos and dictionary, cached
    evaluate("ClothPlace-v0", policy=policy, env_kwargs=env_kwargs, seeds="2000-2019")

:func:`servo_for` runs the recipe (:mod:`cloth_eval.recipes`) through the sweep's own plan. It records
the expert demonstrations or reuses them, builds the dictionary or loads it (both cached under
``cache``, keyed by their content like a sweep's; ``make demo`` shares the same cache), and makes the
policy the sweep would run, so ``evaluate`` with it gives the rows of a sweep entry ``{recipe: best}``
on the same seeds.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

DEFAULT_CACHE = Path("outputs") / "cache"
"""The demonstrations and dictionaries shared by ``servo_for``, ``make demo`` and sweeps run with
``--cache outputs/cache`` (named by their content keys)."""


def servo_for(env_id: str, recipe: str = "best", *, cache: str | os.PathLike = DEFAULT_CACHE) -> tuple[Any, dict]:
    """``(policy, env_kwargs)``: the servo of ``recipe`` for ``env_id`` and the env arguments it runs
    in (``gym.make(env_id, **env_kwargs)``; observation mode, camera, goal mode, task arguments).

    The first call records the expert's demonstrations and builds the dictionary (tqdm bars); later
    calls with the same recipe load them from ``cache``. The policy holds no env: it runs from the
    observations of ``gym.make(env_id, **env_kwargs)``, which carry the episode context
    (``episode_context=True``), under ``run_episode``, ``evaluate`` or SB3's ``evaluate_policy``."""
    from cloth_eval import sweep
    from cloth_eval.envs import make_env, task_name
    from cloth_eval.policies import make_policy

    task = task_name(env_id)
    config = sweep.parse_config({"name": f"recipe-{recipe}", "tasks": [task], "seeds": "2000",
                                 "conditions": [{"name": "default"}], "methods": [{"recipe": recipe}]})
    cell = sweep.make_plan(config, Path(cache), cache=cache).cells[0]
    job = cell.job
    if cell.dictionary is not None:
        sweep.build_dictionary_file(cell.dictionary.payload(), progress=True)
    env_kwargs = {**job["env_kwargs"], "goal_mode": job["goal_mode"]}
    env = make_env(task, **env_kwargs)
    try:
        policy = make_policy(job["method"], env, **job["params"])
    finally:
        env.close()
    return policy, env_kwargs

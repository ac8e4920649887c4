"""The servo of a named recipe in three lines:

    from cloth_eval import evaluate, servo_for

    policy, env_kwargs = servo_for("ClothPlace-v0", recipe="best")   # demos and dictionary, cached
    evaluate("ClothPlace-v0", policy=policy, env_kwargs=env_kwargs, seeds="2000-2019")

:func:`servo_for` resolves the recipe on the task (:meth:`cloth_eval.recipes.Recipe.resolve`, which a
sweep's ``{recipe: best}`` entry resolves too). It records the expert demonstrations or reuses them,
builds the dictionary or loads it (:mod:`cloth_eval.builds`: both cached under ``cache``, keyed by their
content; ``make demo`` and sweeps share the same cache; the robot-only tasks' ``best`` dictionaries ship
with the package, :mod:`cloth_eval.shipped`), and makes the policy a sweep cell of the recipe runs, so
``evaluate`` with it gives the rows of a sweep entry ``{recipe: best}`` on the same seeds.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from cloth_eval.shipped import SHIPPED_TASKS

DEFAULT_CACHE = Path("outputs") / "cache"
"""The demonstrations and dictionaries shared by ``servo_for``, ``make demo`` and sweeps run with
``--cache outputs/cache`` (named by their content keys)."""


def servo_for(env_id: str, recipe: str = "best", *, cache: str | os.PathLike = DEFAULT_CACHE,
              **task_env: Any) -> tuple[Any, dict]:
    """``(policy, env_kwargs)``: the servo of ``recipe`` for ``env_id`` and the env arguments it runs
    in (``gym.make(env_id, **env_kwargs)``; observation mode, camera, goal mode, task arguments).

    ``task_env``: env arguments of your variant of the task (``cloth_size=0.3``, ``material="towel"``,
    ``image_size=96``, ``camera="wide"``, ...): the expert's demonstrations are recorded and the
    dictionary built under them, and the servo's env has them (the recipe's settings otherwise).

    The first call records the expert's demonstrations and builds the dictionary (tqdm bars); later
    calls with the same recipe load them from ``cache``. The policy holds no env: it runs from the
    observations of ``gym.make(env_id, **env_kwargs)``, which carry the episode context
    (``episode_context=True``), under ``run_episode``, ``evaluate`` or SB3's ``evaluate_policy``."""
    from cloth_eval.builds import build_dictionary_file
    from cloth_eval.envs import make_env, task_name
    from cloth_eval.policies import make_policy
    from cloth_eval.recipes import recipe as recipe_of

    task = task_name(env_id)
    resolved = recipe_of(recipe, task).resolve(task, **task_env)
    job = resolved.dictionary_job(cache)
    if job is not None:
        build_dictionary_file(job.payload(), progress=True)
    params = resolved.policy_params(None if job is None else job.path)
    env_kwargs = {**resolved.env_kwargs(params), "goal_mode": resolved.goal_mode}
    env = make_env(task, **env_kwargs)
    try:
        policy = make_policy(resolved.method, env, **params)
    finally:
        env.close()
    return policy, env_kwargs


def ship_dictionaries(tasks: tuple[str, ...] = SHIPPED_TASKS, cache: str | os.PathLike | None = None,
                      progress: bool = True) -> list[Path]:
    """Build (in ``cache``, default ``outputs/cache``) each task's ``best`` dictionary and write it, deflated,
    with its record into :data:`cloth_eval.shipped.SHIPPED`, replacing that task's earlier files (one
    shipped under the same key stays); returns the paths."""
    import shutil

    from how_policy.dictionary import VisualFeedbackDictionary

    from cloth_eval.builds import build_dictionary_file
    from cloth_eval.recipes import recipe
    from cloth_eval.shipped import MAX_SHIPPED_BYTES, SHIPPED

    cache = Path(DEFAULT_CACHE if cache is None else cache)
    SHIPPED.mkdir(exist_ok=True)
    out = []
    for task in tasks:
        job = recipe("best", task).resolve(task).dictionary_job(cache)
        built = Path(job.path)
        if built.parent == SHIPPED:  # shipped already, for these versions
            out.append(built)
            continue
        build_dictionary_file(job.payload(), progress=progress)
        for old in SHIPPED.glob(f"{task}-*"):
            old.unlink()
        dest = SHIPPED / built.name
        VisualFeedbackDictionary.load(built).save(dest, compress=True)
        shutil.copyfile(built.with_suffix(".json"), dest.with_suffix(".json"))
        out.append(dest)
    total = sum(p.stat().st_size for p in SHIPPED.iterdir())
    if total > MAX_SHIPPED_BYTES:
        raise RuntimeError(f"the shipped dictionaries take {total / 1e6:.1f} MB, over {MAX_SHIPPED_BYTES / 1e6:.0f} MB")
    return out

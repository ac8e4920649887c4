"""The servo on the human-in-the-loop tasks acts from vision alone: with the person's state out of
everything it can reach (the reset info, the env object), it takes the same actions."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import cloth_envs
from cloth_eval import recipes, servo_for
from cloth_eval.envs import make_env

HUMAN_IDS = cloth_envs.task_ids("human")
# What a vision policy may read of the reset info: images, the cameras' geometry and the task's goals.
VISIBLE_INFO = ("goal_mode", "goal_images", "goal_costs", "background_image", "table_homography", "cameras")
# ... and of the env: the task's settings, the camera and image size, the robot's own grippers.
VISIBLE_ENV = ("goal_mode", "max_step", "metadata", "image_shape", "background_image", "robot_gripper_positions")


class _Only:
    """An object that shows ``names`` of ``target`` and raises AttributeError for anything else."""

    def __init__(self, target: Any, names: dict[str, Any]) -> None:
        object.__setattr__(self, "_target", target)
        object.__setattr__(self, "_names", names)

    def __getattr__(self, name: str) -> Any:
        names = object.__getattribute__(self, "_names")
        if name not in names:
            raise AttributeError(f"the policy reached {name!r}, which a vision policy may not read")
        value = names[name]
        return getattr(object.__getattribute__(self, "_target"), name) if value is None else value


def vision_only(env: Any) -> _Only:
    """``env`` as a vision policy may see it (its spaces and spec, and :data:`VISIBLE_ENV`)."""
    cloth = env.unwrapped
    sim = _Only(cloth.sim, {"config": _Only(cloth.sim.config, {"camera": None})})
    unwrapped = _Only(cloth, {**{k: None for k in VISIBLE_ENV}, "sim": sim})
    return _Only(env, {"spec": None, "action_space": None, "observation_space": None, "unwrapped": unwrapped})


def _actions(env_id: str, policy: Any, env_kwargs: dict, seed: int, hide: bool) -> tuple[np.ndarray, float]:
    env = make_env(env_id, max_steps=40, **env_kwargs)
    try:
        obs, info = env.reset(seed=seed)
        start = env.unwrapped.human_positions().copy()
        if hide:
            policy.start_episode(vision_only(env), seed, {k: info[k] for k in VISIBLE_INFO if k in info})
        else:
            policy.start_episode(env, seed, info)
        actions, first = [], np.array([True])
        done, moved = False, 0.0
        while not done:
            action, _ = policy.predict(obs, episode_start=first, deterministic=True)
            first = np.array([False])
            actions.append(action)
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
            moved = max(moved, float(np.abs(env.unwrapped.human_positions() - start).max()))
    finally:
        env.close()
    return np.array(actions), moved


@pytest.mark.parametrize("env_id", HUMAN_IDS)
def test_hiding_the_person_changes_no_action_of_the_servo(env_id: str, tmp_path, monkeypatch) -> None:
    best = recipes.RECIPES["best"].get(env_id, recipes.Recipe())  # its goal mode and goal choice
    tiny = recipes.Recipe(goal_mode=best.goal_mode,
                          dictionary={"seeds": "0-1", "max_steps": 8, "n_pairs": 40, "n_words": 8, "fit_frames": 6},
                          params={**best.params, "gain": 2.0, "keep_separation": True})
    monkeypatch.setitem(recipes.RECIPES, "tiny", {env_id: tiny})
    policy, env_kwargs = servo_for(env_id, recipe="tiny", cache=tmp_path)
    seen, moved = _actions(env_id, policy, env_kwargs, 2000, hide=False)
    hidden, _ = _actions(env_id, policy, env_kwargs, 2000, hide=True)
    assert moved > 0.01 and np.abs(seen).max() > 0  # the person moved and the servo acted
    np.testing.assert_array_equal(hidden, seen)


def test_hiding_the_person_changes_no_action_of_the_hand_meeting_servo() -> None:
    policy, env_kwargs = servo_for("ClothHumanFold-v0", recipe="best")  # no dictionary: nothing is built
    assert type(policy.servo).__name__ == "HandMeetingServo"
    seen, moved = _actions("ClothHumanFold-v0", policy, env_kwargs, 2001, hide=False)
    hidden, _ = _actions("ClothHumanFold-v0", policy, env_kwargs, 2001, hide=True)
    assert moved > 0.01 and np.abs(seen).max() > 0.5
    np.testing.assert_array_equal(hidden, seen)


def test_the_hidden_env_refuses_the_persons_state() -> None:
    env = make_env("ClothHumanShirt-v0")
    try:
        env.reset(seed=0)
        seen = vision_only(env)
        assert seen.unwrapped.image_shape == env.unwrapped.image_shape
        for name in ("human_positions", "scripted_human", "goals", "sim_state"):
            with pytest.raises(AttributeError, match=f"reached '{name}'"):
                getattr(seen.unwrapped, name)
        with pytest.raises(AttributeError, match="reached 'particle_positions'"):
            seen.unwrapped.sim.particle_positions()
    finally:
        env.close()

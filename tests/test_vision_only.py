"""The servo on the human-in-the-loop tasks acts from vision alone: it reads only the observation
(images, the episode context and the robot's own configuration), and built from an env that hides
the person's state it takes the same actions."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import cloth_envs
from cloth_envs.observations import CONTEXT_KEYS
from cloth_eval import recipes, servo_for
from cloth_eval.envs import make_env

HUMAN_IDS = cloth_envs.task_ids("human")
# What a vision policy observes: images, the episode context and the robot's own configuration.
OBSERVED = {"image", "goal_image", "main/image", "top/image", "main/goal_image", "top/goal_image", *CONTEXT_KEYS,
            *(f"context/{c}/{k}" for c in ("main", "wide", "top")
              for k in ("projection", "background_image", "goal_images"))}
# What its builder may read of the env: the task's settings and its grippers and hands (class facts), the
# camera, the observation's layout (its cameras) and the image size.
VISIBLE_ENV = ("goal_mode", "max_step", "metadata", "image_shape", "robot_grippers", "human_keypoints",
               "observation_layout")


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
    return _Only(env, {"spec": None, "action_space": None, "observation_space": None, "unwrapped": unwrapped,
                       "close": None})


def _actions(env_id: str, policy: Any, env_kwargs: dict, seed: int) -> tuple[np.ndarray, float]:
    """The policy's actions from the observations alone, and how far the person moved."""
    env = make_env(env_id, max_steps=40, **env_kwargs)
    try:
        obs, info = env.reset(seed=seed)
        assert set(obs) <= OBSERVED, sorted(obs)
        start = env.unwrapped.human_positions().copy()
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


def _hidden_servo_for(env_id: str, monkeypatch, **kwargs: Any) -> tuple[Any, dict]:
    """``servo_for`` with its policy built from :func:`vision_only` of the env."""
    import cloth_eval.envs

    real = cloth_eval.envs.make_env
    with monkeypatch.context() as m:
        m.setattr(cloth_eval.envs, "make_env", lambda *a, **k: vision_only(real(*a, **k)))
        return servo_for(env_id, **kwargs)


@pytest.mark.parametrize("env_id, camera", [*((t, None) for t in HUMAN_IDS), ("ClothHumanFold-v0", "main+top")])
def test_hiding_the_person_changes_no_action_of_the_servo(env_id: str, camera: str | None, tmp_path,
                                                          monkeypatch) -> None:
    best = recipes.RECIPES["best"].get(env_id, recipes.Recipe())  # its goal mode and goal choice
    tiny = recipes.Recipe(goal_mode=best.goal_mode, camera=camera,
                          dictionary={"seeds": "0-1", "max_steps": 8, "n_pairs": 40, "n_words": 8, "fit_frames": 6},
                          params={**best.params, "gain": 2.0, "keep_separation": True})
    monkeypatch.setitem(recipes.RECIPES, "tiny", {env_id: tiny})
    policy, env_kwargs = servo_for(env_id, recipe="tiny", cache=tmp_path)
    if camera is not None:  # the dictionary servo over several cameras: their views side by side
        assert policy.views == ("main", "top") and env_kwargs["cameras"] == ("main", "top")
    seen, moved = _actions(env_id, policy, env_kwargs, 2000)
    hidden, _ = _actions(env_id, _hidden_servo_for(env_id, monkeypatch, recipe="tiny", cache=tmp_path)[0],
                         env_kwargs, 2000)
    assert moved > 0.01 and np.abs(seen).max() > 0  # the person moved and the servo acted
    np.testing.assert_array_equal(hidden, seen)


def test_hiding_the_person_changes_no_action_of_the_hand_meeting_servo(monkeypatch) -> None:
    policy, env_kwargs = servo_for("ClothHumanFold-v0", recipe="best")  # no dictionary: nothing is built
    assert type(policy.servo).__name__ == "HandMeetingServo"
    seen, moved = _actions("ClothHumanFold-v0", policy, env_kwargs, 2001)
    hidden, _ = _actions("ClothHumanFold-v0", _hidden_servo_for("ClothHumanFold-v0", monkeypatch, recipe="best")[0],
                         env_kwargs, 2001)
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

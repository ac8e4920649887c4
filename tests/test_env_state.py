"""ClothEnv.get_state / set_state: a restored episode continues bit for bit."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import cloth_envs

ENV_IDS = list(cloth_envs.TASKS)
KWARGS = {"randomize_physics": True, "randomize_visuals": True, "obs_mode": "rgb_goal", "image_size": 48}


def _continue(env: gym.Env, actions: np.ndarray) -> list:
    out = []
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs, reward, terminated, truncated, info))
    return out


def _assert_same(a: list, b: list) -> None:
    assert len(a) == len(b)
    for (obs_a, *rest_a), (obs_b, *rest_b) in zip(a, b):
        for key in obs_a:
            assert np.array_equal(obs_a[key], obs_b[key]), key
        assert rest_a[:3] == rest_b[:3]
        info_a, info_b = rest_a[3], rest_b[3]
        assert info_a.keys() == info_b.keys()
        for key in info_a:
            assert np.array_equal(info_a[key], info_b[key]), key


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_restored_episode_continues_bit_for_bit(env_id: str) -> None:
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1.5, 1.5, (10, 6)).astype(np.float32)
    env = gym.make(env_id, **KWARGS).unwrapped
    env.reset(seed=3)
    _continue(env, actions[:4])
    state = env.get_state()
    reference = _continue(env, actions[4:])
    next_reset_ref = env.reset()  # no seed: continues the RNG of the episode

    # Another env built alike, in another episode, with other physics and visuals drawn.
    other = gym.make(env_id, **KWARGS).unwrapped
    other.reset(seed=77)
    _continue(other, actions[:2])
    other.set_state(state)
    _assert_same(reference, _continue(other, actions[4:]))
    next_reset = other.reset()
    assert np.array_equal(next_reset[0]["image"], next_reset_ref[0]["image"])  # the RNG was restored too
    assert other.sim.material == env.sim.material

    # The same state restores twice (it is not consumed or aliased).
    other.set_state(state)
    _assert_same(reference, _continue(other, actions[4:]))
    assert state["attrs"]["elapsed_steps"] == 4
    env.close()
    other.close()


def test_state_covers_material_and_visuals() -> None:
    env = gym.make("ClothFold-v0", **KWARGS).unwrapped
    env.reset(seed=0)
    state = env.get_state()
    rgba, material = env.sim.model.flex_rgba.copy(), env.sim.material
    env.reset(seed=1)
    assert env.sim.material != material and not np.array_equal(env.sim.model.flex_rgba, rgba)
    env.set_state(state)
    assert env.sim.material == material and np.array_equal(env.sim.model.flex_rgba, rgba)
    env.close()


def test_state_from_another_env_is_refused() -> None:
    fold = gym.make("ClothFold-v0").unwrapped
    fold.reset(seed=0)
    state = fold.get_state()
    place = gym.make("ClothPlace-v0").unwrapped
    with pytest.raises(ValueError, match="another env.*env: 'ClothFoldEnv'"):
        place.set_state(state)
    small = gym.make("ClothFold-v0", image_size=64).unwrapped
    with pytest.raises(ValueError, match="image_shape"):
        small.set_state(state)
    coarse = gym.make("ClothFold-v0", cloth_count=8).unwrapped
    with pytest.raises(ValueError, match="n_vertices"):
        coarse.set_state(state)
    with pytest.raises(ValueError, match="get_state"):
        fold.set_state(state["physics"])
    with pytest.raises(RuntimeError, match="reset"):
        place.get_state()
    for env in (fold, place, small, coarse):
        env.close()

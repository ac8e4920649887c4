"""cloth_envs.vector: the batched env gives exactly what N single envs give (every registered id),
and its SB3 adapter what SB3's DummyVecEnv gives."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import cloth_envs
from cloth_envs.vector import ClothVectorEnv

N = 2
LIMIT = 3  # max_episode_steps: 7 steps cover a truncation, a NEXT_STEP autoreset, then another truncation
STEPS = 7
COMMON_INFO = ("normalized_performance", "performance", "is_success", "sim_unstable", "goal_index",
               "goals_remaining", "goal_distance", "gripper_positions")


def _same(a, b) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    return np.array_equal(np.asarray(a), np.asarray(b))


def _check_info(infos: dict, i: int, info: dict, keys: tuple[str, ...], where: str) -> None:
    """Env i's entries of Gymnasium vector infos (``infos[key][i]``, mask ``infos["_" + key]``)."""
    for key in keys:
        assert infos[f"_{key}"][i], f"{where}: env {i} lacks info {key!r}"
        assert _same(infos[key][i], info[key]), f"{where}: info {key!r} of env {i} differs"


@pytest.mark.parametrize("env_id, kwargs", [(i, {}) for i in cloth_envs.TASKS]
                         + [("ClothFold-v0", {"obs_mode": "rgb_goal"}), ("ClothHumanFold-v0", {"obs_mode": "state"})])
def test_batched_equals_single_envs(env_id: str, kwargs: dict) -> None:
    keys = COMMON_INFO + cloth_envs.TASKS[env_id].metric_keys
    batched = ClothVectorEnv(env_id, N, num_threads=2, max_episode_steps=LIMIT, **kwargs)
    singles = [gym.make(env_id, max_episode_steps=LIMIT, **kwargs) for _ in range(N)]
    rng = np.random.default_rng(7)
    obs, infos = batched.reset(seed=10)
    ref = [env.reset(seed=10 + i) for i, env in enumerate(singles)]  # Gymnasium's convention: seed + i
    assert all(_same(obs_i, ref_i[0]) for obs_i, ref_i in zip(iterate_obs(obs), ref)), "reset observations differ"
    for i, (_, info) in enumerate(ref):
        _check_info(infos, i, info, keys + ("goal_image", "goal_images", "goal_mode"), "reset")
    done = np.zeros(N, dtype=bool)
    resets = 0
    for t in range(STEPS):
        actions = rng.uniform(-1, 1, (N, 6)).astype(np.float32)
        obs, rewards, terminated, truncated, infos = batched.step(actions)
        for i, env in enumerate(singles):
            if done[i]:  # NEXT_STEP autoreset: this step only resets
                ref_obs, info = env.reset()
                ref_r, ref_term, ref_trunc = 0.0, False, False
                resets += 1
            else:
                ref_obs, ref_r, ref_term, ref_trunc, info = env.step(actions[i])
            assert _same(list(iterate_obs(obs))[i], ref_obs), f"step {t}: observation of env {i} differs"
            assert (rewards[i], terminated[i], truncated[i]) == (ref_r, ref_term, ref_trunc), f"step {t}, env {i}"
            _check_info(infos, i, info, keys, f"step {t}")
            done[i] = ref_term or ref_trunc
    assert resets == N, "the run must cover one autoreset per env"
    assert truncated.all(), "the last step must be a truncation again"
    batched.close()
    for env in singles:
        env.close()


def iterate_obs(obs):
    """Per-env observations of a batch (arrays or dicts of arrays)."""
    if isinstance(obs, dict):
        n = len(next(iter(obs.values())))
        return [{k: v[i] for k, v in obs.items()} for i in range(n)]
    return list(obs)


def test_sb3_adapter_equals_dummy_vec_env() -> None:
    from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

    from cloth_envs.sb3_vec import ClothSB3VecEnv

    vec = ClothSB3VecEnv("ClothPlace-v0", N, max_episode_steps=LIMIT)
    ref = DummyVecEnv([lambda: gym.make("ClothPlace-v0", max_episode_steps=LIMIT) for _ in range(N)])
    assert isinstance(vec, VecEnv) and vec.num_envs == N
    assert vec.get_attr("render_mode") == [None] * N and vec.env_is_wrapped(gym.wrappers.TimeLimit) == [True] * N
    vec.seed(3)
    ref.seed(3)
    assert np.array_equal(vec.reset(), ref.reset())
    assert _same(vec.reset_infos[1]["goal_image"], ref.reset_infos[1]["goal_image"])
    rng = np.random.default_rng(1)
    finished = 0
    for t in range(LIMIT + 1):  # SB3 resets in the same step: the terminal observation is in the info
        actions = rng.uniform(-1, 1, (N, 6)).astype(np.float32)
        obs, rewards, dones, infos = vec.step(actions)
        ref_obs, ref_rewards, ref_dones, ref_infos = ref.step(actions)
        assert np.array_equal(obs, ref_obs) and np.array_equal(rewards, ref_rewards), f"step {t}"
        assert np.array_equal(dones, ref_dones), f"step {t}"
        for info, ref_info in zip(infos, ref_infos):
            assert info.keys() == ref_info.keys(), f"step {t}"
            assert _same(info["normalized_performance"], ref_info["normalized_performance"])
            assert info["TimeLimit.truncated"] == ref_info["TimeLimit.truncated"]
            if "terminal_observation" in info:
                assert np.array_equal(info["terminal_observation"], ref_info["terminal_observation"])
                finished += 1
    assert finished == N, "each env must finish once and reset in the same step"
    vec.close()
    ref.close()


def test_make_vec_entry_point() -> None:
    envs = gym.make_vec("ClothFold-v0", 2, vectorization_mode="vector_entry_point", num_threads=1, image_size=64)
    assert isinstance(envs, ClothVectorEnv) and envs.num_threads == 1 and envs.spec.id == "ClothFold-v0"
    assert envs.max_episode_steps == cloth_envs.TASKS["ClothFold-v0"].max_episode_steps
    assert envs.observation_space.shape == (2, 64, 64, 3) and envs.action_space.shape == (2, 6)
    envs.close()
    default = gym.make_vec("ClothPlace-v0", 1)  # a registered vector_entry_point is make_vec's default
    assert isinstance(default, ClothVectorEnv)
    default.close()


@pytest.mark.parametrize("args, kwargs, words", [
    (("ClothFold-v0", 0), {}, ("num_envs", "[1, inf]", "0")),
    (("ClothFold-v0", 2.5), {}, ("num_envs", "integer", "2.5")),
    (("ClothFold-v0", 2), {"num_threads": 0}, ("num_threads", "[1, 2]", "0")),
    (("ClothFold-v0", 2), {"num_threads": 3}, ("num_threads", "[1, 2]", "3")),
    (("CartPole-v1", 2), {}, ("env_id", "ClothFold-v0", "CartPole-v1")),
])
def test_bad_arguments(args: tuple, kwargs: dict, words: tuple[str, ...]) -> None:
    with pytest.raises((ValueError, TypeError)) as err:
        ClothVectorEnv(*args, **kwargs)
    assert all(w in str(err.value) for w in words), str(err.value)


def test_bad_calls_leave_envs_untouched() -> None:
    envs = ClothVectorEnv("cloth_envs:ClothPlace-v0", 2, image_size=64)
    with pytest.raises(RuntimeError, match="reset"):
        envs.step(np.zeros((2, 6), np.float32))
    with pytest.raises(ValueError, match="seed"):
        envs.reset(seed=[1, 2, 3])
    envs.reset(seed=0)
    actions = np.zeros((2, 6))
    actions[1, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        envs.step(actions)
    # Every action is checked before any physics runs: env 0 did not move either.
    assert [env.unwrapped.elapsed_steps for env in envs.envs] == [0, 0]
    envs.close()
    with pytest.raises(RuntimeError, match="close"):
        envs.reset(seed=0)


def test_spec_stays_serialisable() -> None:
    # Minari (and EnvSpec.pprint) serialise the spec: the vector entry point must be a string.
    spec = gym.spec("ClothFold-v0")
    assert spec.vector_entry_point == "cloth_envs.vector:make_ClothFold-v0"
    assert "make_ClothFold-v0" in spec.to_json()


def test_second_display_renders_the_same_pixels() -> None:
    """The second lane's EGL display (cloth_envs.egl) draws exactly what MuJoCo's display draws:
    the RGB image, the segmentation and the background, for one simulator moved between them."""
    from cloth_envs import egl

    env = gym.make("ClothHumanFold-v0")
    env.reset(seed=3)
    sim = env.unwrapped.sim
    first = (sim.render(), sim.render_segmentation(), sim.render_background())
    sim.set_render_display(egl.SECOND_DISPLAY)
    second = (sim.render(), sim.render_segmentation(), sim.render_background())
    kinds = {type(r._gl_context).__name__ for r in sim._renderers.values()}
    env.close()
    if egl.second_display_available():
        assert kinds == {"_OwnedDisplayGLContext"}, kinds
    for a, b in zip(first, second):
        assert a.shape == b.shape and np.array_equal(a, b)
    with pytest.raises(ValueError, match=r"display must be one of \[0, 1\], got 2"):
        sim.set_render_display(2)


_OPEN_AT_EXIT_SCRIPT = """
import numpy as np, cloth_envs
from cloth_envs import egl
from cloth_envs.vector import ClothVectorEnv
v = ClothVectorEnv("ClothFold-v0", 2, num_threads=2)
v.reset(seed=0)
v.step(np.zeros((2, 6), np.float32))
print("second display", egl.second_display_available())
"""


def test_exit_without_close_is_quiet() -> None:
    """A batched env left open at interpreter exit: the second display's renderers are collected
    after the interpreter's shutdown has cleared EGL's functions; they must free nothing then,
    not print "Exception ignored ... 'NoneType' object is not callable" (as before the fix)."""
    import os
    import subprocess
    import sys

    command = [sys.executable, "-c", _OPEN_AT_EXIT_SCRIPT]
    out = subprocess.run(command, capture_output=True, text=True, timeout=120, env={**os.environ, "MUJOCO_GL": "egl"})
    assert out.returncode == 0, out.stderr[-2000:]
    if "second display True" not in out.stdout:
        pytest.skip("no second EGL display here (cloth_envs.egl falls back to MuJoCo's)")
    assert "Exception ignored" not in out.stderr and "Traceback" not in out.stderr, out.stderr[-2000:]

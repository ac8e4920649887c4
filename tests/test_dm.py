"""The dm_control / dm_env layer (cloth_envs.dm), the viewer command and render_mode="human"."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
import unittest

import dm_env
import gymnasium as gym
import numpy as np
import pytest
from dm_env import test_utils

import cloth_envs
from cloth_envs import dm
from cloth_envs.view import parse_args, viewer_policy

ENV_IDS = list(cloth_envs.TASKS)
# Small images and short episodes keep each id to a few seconds; the time limit is the env's own.
FAST = {"image_size": 32, "max_episode_steps": 5}
NO_DISPLAY = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}


def _conformance_case(env_id: str) -> type:
    class Case(test_utils.EnvironmentTestMixin, unittest.TestCase):
        def make_object_under_test(self) -> dm.ClothEnvironment:
            return dm.load(env_id, seed=0, **FAST)

        def make_action_sequence(self):
            # 12 random actions cross two LAST -> FIRST boundaries of the 5-step episodes.
            rng = np.random.default_rng(0)
            for _ in range(12):
                yield rng.uniform(-1, 1, 6).astype(np.float32)

    Case.__name__ = Case.__qualname__ = f"TestEnvironmentMixin_{env_id.replace('-', '_')}"
    return Case


# dm_env's conformance suite for every registered id (pytest collects unittest classes).
for _env_id in ENV_IDS:
    _case = _conformance_case(_env_id)
    globals()[_case.__name__] = _case
del _case  # else pytest collects it a second time


@pytest.fixture(params=ENV_IDS)
def env_id(request: pytest.FixtureRequest) -> str:
    return request.param


def test_conformance_cases_cover_every_task() -> None:
    names = {name for name in globals() if name.startswith("TestEnvironmentMixin_")}
    assert len(names) == len(ENV_IDS) > 0


def test_seed_parity_with_gymnasium(env_id: str) -> None:
    kwargs = {**FAST, "obs_mode": "rgb_goal", "max_episode_steps": 3}
    env, reference = dm.load(env_id, seed=11, **kwargs), gym.make(env_id, **kwargs)
    actions = np.random.default_rng(3).uniform(-1, 1, (3, 6)).astype(np.float32)
    for episode in range(2):  # the first seeded, the second continuing the env's generator
        timestep = env.reset()
        obs, info = reference.reset(seed=11 if episode == 0 else None)
        assert np.array_equal(timestep.observation["pixels"], obs["image"])
        assert np.array_equal(timestep.observation["goal_pixels"], obs["goal_image"])
        assert np.array_equal(env.physics.info["goal_image"], info["goal_image"])
        for action in actions:
            timestep = env.step(action)
            obs, reward, terminated, truncated, info = reference.step(action)
            assert np.array_equal(timestep.observation["pixels"], obs["image"])
            assert timestep.reward == reward
            assert env.physics.info["normalized_performance"] == info["normalized_performance"]
            assert env.physics.info["is_success"] == info["is_success"]
        assert truncated and timestep.last() and timestep.discount == 1.0
    other = dm.load(env_id, seed=12, **kwargs)
    assert not np.array_equal(other.reset().observation["pixels"], env.reset().observation["pixels"])
    for e in (env, reference, other):
        e.close()


@pytest.mark.parametrize("obs_mode, keys", [("rgb", ["pixels"]), ("rgb_goal", ["pixels", "goal_pixels"]),
                                            ("state", ["state"])])
def test_specs_match_observations(env_id: str, obs_mode: str, keys: list[str]) -> None:
    env = dm.load(env_id, seed=0, obs_mode=obs_mode, image_size=(32, 48))
    spec, space = env.observation_spec(), env.physics.env.observation_space
    assert list(spec) == keys
    for timestep in (env.reset(), env.step(np.zeros(6, np.float32))):
        assert list(timestep.observation) == keys
        for key, value in timestep.observation.items():
            spec[key].validate(value)
            assert value.dtype == spec[key].dtype
    if obs_mode == "state":
        assert spec["state"].shape == space.shape and spec["state"].dtype == np.float32
    else:
        assert spec["pixels"].shape == (32, 48, 3) and spec["pixels"].dtype == np.uint8
        assert spec["pixels"].minimum == 0 and spec["pixels"].maximum == 255
    action = env.action_spec()
    assert action.shape == env.physics.env.action_space.shape and action.dtype == np.float32
    assert action.minimum == -1.0 and action.maximum == 1.0
    assert env.reward_spec().shape == () and env.discount_spec().shape == ()
    env.close()


def test_time_limit_and_control_rate(env_id: str) -> None:
    env = dm.load(env_id, seed=0, image_size=16)
    assert env.control_timestep() == pytest.approx(1.0 / env.physics.env.metadata["render_fps"])
    # The default episode length is the registered one (full episodes cost seconds per id: the
    # LAST step itself is checked on 3- and 5-step limits above and in the mixin).
    assert env.physics.env.spec.max_episode_steps == gym.spec(env_id).max_episode_steps > 0
    env.close()
    env = dm.load(env_id, seed=0, image_size=16, max_episode_steps=2)
    env.reset()
    steps = [env.step(np.zeros(6, np.float32)) for _ in range(3)]
    assert [t.step_type for t in steps] == [dm_env.StepType.MID, dm_env.StepType.LAST, dm_env.StepType.FIRST]
    assert steps[1].discount == 1.0 and not env.physics.info["sim_unstable"]
    env.close()


def test_physics_wraps_the_simulation_without_copy() -> None:
    env = dm.load(ENV_IDS[0], seed=0, image_size=32)
    sim = env.physics.env.unwrapped.sim
    assert env.physics.legacy_step is False
    assert env.physics.model.ptr is sim.model and env.physics.data.ptr is sim.data
    env.reset()
    env.step(np.ones(6, np.float32))
    named = env.physics.named.data.mocap_pos  # dm_control's named indexing over the flex model
    names = named.axes.row.names
    assert len(names) == sim.n_grippers
    assert all(np.array_equal(named[n], p) for n, p in zip(names, sim.data.mocap_pos))
    assert np.array_equal(sim.data.mocap_pos[sim.mocap_ids], sim.gripper_positions())
    assert env.physics.time() == pytest.approx(sim.data.time) and sim.data.time > 0
    env.close()


def test_render_uses_the_simulators_renderer() -> None:
    env = dm.load(ENV_IDS[0], seed=0, image_size=32)
    timestep = env.reset()
    sim = env.physics.env.unwrapped.sim
    assert np.array_equal(env.physics.render(32, 32), timestep.observation["pixels"])
    assert (32, 32, "rgb") in sim._renderers and len(sim._renderers) == 1  # one kept renderer, no dm_control context
    assert env.physics.render(48, 64).shape == (48, 64, 3)
    assert np.array_equal(env.physics.render(32, 32, depth=True), sim.render_depth(32, 32))
    assert np.array_equal(env.physics.render(32, 32, camera_id="top", segmentation=True),
                          sim.render_segmentation(32, 32, "top"))
    assert np.array_equal(env.physics.render(32, 32, camera_id=sim.camera_ids["wide"]), sim.render(32, 32, "wide"))
    with pytest.raises(ValueError, match="overlays"):
        env.physics.render(32, 32, overlays=("x",))
    with pytest.raises(ValueError, match="only one of depth and segmentation"):
        env.physics.render(32, 32, depth=True, segmentation=True)
    with pytest.raises(ValueError, match="camera_id=3"):
        env.physics.render(32, 32, camera_id=3)
    env.close()


def test_unstable_simulation_ends_with_a_last_step() -> None:
    env = dm.load(ENV_IDS[0], seed=0, obs_mode="state")
    env.reset()
    before = env.step(np.zeros(6, np.float32)).observation["state"]
    env.physics.data.qvel[:] = np.nan  # injected blow-up, as in test_envs
    timestep = env.step(np.zeros(6, np.float32))
    assert timestep.last() and timestep.discount == 1.0 and env.physics.info["sim_unstable"]
    assert np.array_equal(timestep.observation["state"], before)
    env.close()


def test_bad_arguments_raise() -> None:
    with pytest.raises(ValueError, match=r"env_id='Nope-v0'.*choose one of"):
        dm.load("Nope-v0")
    for seed in (-1, 1.5, "0", True):
        with pytest.raises(ValueError, match="seed="):
            dm.load(ENV_IDS[0], seed=seed)
    with pytest.raises(ValueError, match="obs_mode"):
        dm.load(ENV_IDS[0], obs_mode="infrared")
    env = dm.load(ENV_IDS[0], seed=0, image_size=32)
    env.reset()
    with pytest.raises(ValueError, match="action must have shape"):
        env.step(np.zeros(5, np.float32))
    with pytest.raises(ValueError, match="policy='greedy'"):
        viewer_policy("greedy", env)
    env.close()


def test_viewer_policies_follow_the_gymnasium_expert(env_id: str) -> None:
    env = dm.load(env_id, seed=5, **FAST)
    reference = gym.make(env_id, **FAST)
    expert, policy = cloth_envs.ScriptedExpert(reference), viewer_policy("expert", env)
    timestep = env.reset()
    reference.reset(seed=5)
    expert.reset()
    for _ in range(3):
        action = policy(timestep)
        assert np.array_equal(action, expert.act())
        timestep = env.step(action)
        assert np.array_equal(timestep.observation["pixels"], reference.step(action)[0])
    spec = env.action_spec()
    for kind in ("random", "zero"):
        spec.validate(viewer_policy(kind, env)(timestep))
    env.close()
    reference.close()


def test_viewer_arguments(capsys: pytest.CaptureFixture) -> None:
    args = parse_args([ENV_IDS[-1], "--policy", "random", "--seed", "4"])
    assert (args.env_id, args.policy, args.seed) == (ENV_IDS[-1], "random", 4)
    for argv, message in ((["Nope-v0"], "'Nope-v0' is not registered"), ([ENV_IDS[0], "--seed", "-1"], "--seed -1"),
                          ([ENV_IDS[0], "--policy", "greedy"], "invalid choice: 'greedy'")):
        with pytest.raises(SystemExit):
            parse_args(argv)
        assert message in capsys.readouterr().err


def test_viewer_without_display_fails_clearly() -> None:
    result = subprocess.run([sys.executable, "-m", "cloth_envs.view", ENV_IDS[0], "--policy", "random"],
                            capture_output=True, text=True, timeout=120, env=NO_DISPLAY)
    assert result.returncode != 0
    assert "xvfb-run -a python -m cloth_envs.view" in result.stderr and "MUJOCO_GL" in result.stderr
    assert "Traceback" not in result.stderr


def test_human_render_mode_without_display_fails_clearly(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match=r"render_mode='human'.*xvfb-run.*MUJOCO_GL"):
        gym.make(ENV_IDS[0], render_mode="human")


needs_xvfb = pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run is not installed")

_HUMAN_SCRIPT = """
import time, gymnasium as gym, numpy as np, cloth_envs
env = gym.make({env_id!r}, render_mode="human", image_size=32)
env.reset(seed=0)
start = time.perf_counter()
for _ in range(3):
    obs, *_ = env.step(np.zeros(6, np.float32))
elapsed = time.perf_counter() - start
env.close()
print("HUMAN-OK", elapsed)
"""


@needs_xvfb
def test_human_render_mode_under_xvfb() -> None:
    result = subprocess.run(["xvfb-run", "-a", sys.executable, "-c", _HUMAN_SCRIPT.format(env_id=ENV_IDS[0])],
                            capture_output=True, text=True, timeout=120, env=NO_DISPLAY)
    assert result.returncode == 0 and "HUMAN-OK" in result.stdout, result.stderr[-2000:]
    # Paced at the control rate: 3 steps take at least 3 frames at render_fps.
    fps = gym.make(ENV_IDS[0]).metadata["render_fps"]
    assert float(result.stdout.split("HUMAN-OK")[1]) >= 3 / fps * 0.9


@needs_xvfb
def test_viewer_opens_under_xvfb(tmp_path) -> None:
    out, err = tmp_path / "stdout.txt", tmp_path / "stderr.txt"
    with open(out, "w") as stdout, open(err, "w") as stderr:
        process = subprocess.Popen(["xvfb-run", "-a", sys.executable, "-m", "cloth_envs.view", ENV_IDS[0]],
                                   stdout=stdout, stderr=stderr, env=NO_DISPLAY, start_new_session=True)
        try:
            deadline = time.monotonic() + 90
            while "press space to run" not in out.read_text() and time.monotonic() < deadline:
                assert process.poll() is None, err.read_text()[-2000:]
                time.sleep(0.5)
            time.sleep(1)  # the window is up; its event loop must keep running
            assert process.poll() is None, err.read_text()[-2000:]
        finally:
            os.killpg(process.pid, 15)
            process.wait(timeout=30)
    assert "press space to run" in out.read_text()
    assert "Traceback" not in err.read_text()

"""Observation modes beyond RGB (depth, RGB-D, point clouds, masks) and several cameras at once."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import cloth_envs
from cloth_envs import dm
from cloth_envs.observations import OBS_MODES
from cloth_envs.scene import CAMERAS
from cloth_envs.vector import ClothVectorEnv

ENV_IDS = list(cloth_envs.TASKS)
NEW_MODES = [m for m in OBS_MODES if m.removesuffix("_goal") not in ("rgb", "state")]


def _grid_spacing(env: gym.Env) -> float:
    """The largest nearest-neighbour distance of the cloth's flat vertices (one grid spacing)."""
    v = env.unwrapped.sim.mesh.vertices
    d = np.linalg.norm(v[:, None] - v[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    return float(d.min(axis=1).max())


def _unproject(depth: np.ndarray, mask: np.ndarray, camera: dict) -> np.ndarray:
    """World points of the ``mask`` pixels of ``depth`` from the reset info's camera entry, as a user would."""
    rows, cols = np.nonzero(mask)
    rays = np.linalg.inv(camera["intrinsics"]) @ np.vstack([cols, rows, np.ones_like(cols)])
    local = rays * depth[rows, cols]
    return (camera["camera_to_world"] @ np.vstack([local, np.ones(len(rows))]))[:3].T


def test_mode_list() -> None:
    assert set(NEW_MODES) == {"depth", "depth_goal", "rgbd", "rgbd_goal", "point_cloud", "point_cloud_goal",
                              "mask", "mask_goal"}
    assert set(CAMERAS) >= {"main", "wide", "top"}


@pytest.mark.parametrize("obs_mode", NEW_MODES)
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_spaces_match_observations_and_checkers_pass(env_id: str, obs_mode: str) -> None:
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(env_id, obs_mode=obs_mode, image_size=(24, 32), n_points=64, max_episode_steps=3)
    space = env.observation_space
    obs, info = env.reset(seed=1)
    observations = [obs] + [env.step(env.action_space.sample())[0] for _ in range(2)]
    for o in observations:
        assert space.contains(o), obs_mode
    keys = env.unwrapped.observation_layout.keys
    if isinstance(space, gym.spaces.Dict):
        assert sorted(keys) == sorted(space.spaces)
        assert all(o[k].dtype == space[k].dtype for k in keys for o in observations)
        assert any(k.startswith("goal_") for k in keys) == obs_mode.endswith("_goal")
    else:
        assert not obs_mode.endswith("_goal") and obs_mode != "rgbd"
    shapes = {"image": (24, 32, 3), "depth": (24, 32, 1), "mask": (24, 32), "point_cloud": (64, 3)}
    for key in keys:
        assert (space[key] if isinstance(space, gym.spaces.Dict) else space).shape == shapes[key.removeprefix("goal_")]
    assert set(info["cameras"]) == {"main"}
    # The two checkers (their seeding checks reset the env five times) on every mode of one task
    # (test_envs runs them on every task's rgb); every pair's spaces and observations are checked above.
    if env_id == "ClothFold-v0":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # both checkers warn about float32 HxWx1 "images" and (N, 3) points
            gym_check_env(env.unwrapped, skip_render_check=True)
            sb3_check_env(env, warn=True)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_depth_of_the_table_plane_equals_the_camera_geometry(env_id: str) -> None:
    kwargs = {"obs_mode": "depth", "cameras": CAMERAS, "image_size": (60, 80)}
    env = gym.make(env_id, randomize_visuals=True, **kwargs)
    obs, info = env.reset(seed=4)
    nominal = gym.make(env_id, **kwargs).reset(seed=4)[1]
    sim = env.unwrapped.sim
    for camera in CAMERAS:
        depth = obs[f"{camera}/depth"][..., 0].astype(np.float64)
        seg = sim.render_segmentation(60, 80, camera)
        table = (seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (seg[..., 0] == sim.table_geom_id)
        assert table.mean() > 0.3, camera
        cam = info["cameras"][camera]
        rows, cols = np.nonzero(table)
        rays = cam["camera_to_world"][:3, :3] @ (np.linalg.inv(cam["intrinsics"])
                                                 @ np.vstack([cols, rows, np.ones_like(cols)]))
        origin = cam["camera_to_world"][:3, 3]
        expected = -origin[2] / rays[2]  # the ray's z-distance (its third camera coordinate is 1) to the plane z = 0
        np.testing.assert_array_less(np.abs(depth[rows, cols] - expected), 1e-3, err_msg=camera)
        # The jitter moved this camera from its nominal pose, and the info has the moved one.
        shift = np.abs(origin - nominal["cameras"][camera]["camera_to_world"][:3, 3]).max()
        assert 0 < shift <= 0.01, camera
        np.testing.assert_allclose(cam["world_to_camera"] @ cam["camera_to_world"], np.eye(4), atol=1e-9)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_point_clouds_lie_on_the_cloth_and_masks_equal_the_segmentation(env_id: str) -> None:
    cameras = ("main", "top")
    env = gym.make(env_id, obs_mode="point_cloud", cameras=cameras, image_size=64, n_points=256,
                   randomize_visuals=True)
    masks = gym.make(env_id, obs_mode="mask_goal", cameras=cameras, image_size=64, randomize_visuals=True)
    spacing = _grid_spacing(env)
    obs, info = env.reset(seed=2)
    mask_obs, _ = masks.reset(seed=2)
    for step in range(3):
        sim = env.unwrapped.sim
        particles = sim.particle_positions()
        for cam in cameras:
            mask = sim.cloth_mask(64, 64, cam)
            assert np.array_equal(mask_obs[f"{cam}/mask"], mask)
            points = obs[f"{cam}/point_cloud"]
            assert points.shape == (256, 3) and points.dtype == np.float32
            if mask.sum():
                nearest = np.linalg.norm(points[:, None] - particles[None], axis=-1).min(axis=1)
                assert nearest.max() < spacing, (cam, step, nearest.max(), spacing)
                # The same points come from the depth render and the reset info's camera, as a user would.
                user = _unproject(sim.render_depth(64, 64, cam).astype(np.float64), mask, info["cameras"][cam])
                assert np.linalg.norm(points[:, None] - user[None], axis=-1).min(axis=1).max() < 1e-5
        action = env.action_space.sample()
        obs, *_ = env.step(action)
        mask_obs, *_ = masks.step(action)
    env.close()
    masks.close()


def test_goal_mask_is_the_segmentation_of_the_goal_configuration() -> None:
    env = gym.make("ClothFold-v0", obs_mode="mask_goal", image_size=48)
    obs, _ = env.reset(seed=5)
    sim, goal = env.unwrapped.sim, env.unwrapped.goal
    assert goal.at_rest
    expected = sim.in_configuration(goal.particles, goal.robot_grippers, 0, lambda: sim.cloth_mask(48, 48))
    assert np.array_equal(obs["goal_mask"], expected)
    assert not np.array_equal(obs["goal_mask"], obs["mask"])


def test_point_cloud_sampling_without_and_with_repeats() -> None:
    few = gym.make("ClothFold-v0", obs_mode="point_cloud", image_size=32, n_points=4000)
    many = gym.make("ClothFold-v0", obs_mode="point_cloud", image_size=32, n_points=16)
    visible = int(few.unwrapped.reset(seed=0) is not None and few.unwrapped.sim.cloth_mask(32, 32).sum())
    points = few.reset(seed=0)[0]
    assert 16 < visible < 4000
    assert len(np.unique(points, axis=0)) == visible  # every visible pixel, then repeats
    sparse = many.reset(seed=0)[0]
    assert len(np.unique(sparse, axis=0)) == 16  # drawn without replacement
    assert np.array_equal(many.reset(seed=0)[0], sparse) and not np.array_equal(many.reset(seed=1)[0], sparse)


def test_the_scene_cameras_episode_is_the_same_with_other_cameras_jittered() -> None:
    kwargs = {"obs_mode": "rgbd", "image_size": 48, "randomize_visuals": True}
    alone = gym.make("ClothFlatten-v0", **kwargs).reset(seed=9)
    several = gym.make("ClothFlatten-v0", cameras=("main", "wide", "top"), **kwargs).reset(seed=9)
    assert np.array_equal(alone[0]["image"], several[0]["main/image"])
    assert np.array_equal(alone[0]["depth"], several[0]["main/depth"])
    assert np.array_equal(alone[1]["goal_image"], several[1]["goal_image"])
    nominal = gym.make("ClothFlatten-v0", cameras=("main", "wide", "top"), obs_mode="rgbd", image_size=48).reset(seed=9)
    for cam in ("wide", "top"):
        moved = several[1]["cameras"][cam]["camera_to_world"][:3, 3]
        assert 0 < np.abs(moved - nominal[1]["cameras"][cam]["camera_to_world"][:3, 3]).max() <= 0.01


def _point_cloud_digest(env_id: str, seed: int) -> str:
    import hashlib

    env = gym.make(env_id, obs_mode="point_cloud_goal", cameras=("wide", "top"), image_size=40, randomize_visuals=True)
    obs, _ = env.reset(seed=seed)
    observations = [obs] + [env.step(np.full(6, 0.3, np.float32))[0] for _ in range(3)]
    digest = hashlib.sha256()
    for o in observations:
        for key in sorted(o):
            digest.update(key.encode() + o[key].tobytes())
    return digest.hexdigest()


def test_point_clouds_are_the_same_across_processes() -> None:
    code = ("import sys; sys.path.insert(0, 'tests'); from test_observations import _point_cloud_digest; "
            "print(_point_cloud_digest('ClothHumanFold-v0', 3))")
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()[-1]
    assert other == _point_cloud_digest("ClothHumanFold-v0", 3)
    assert other != _point_cloud_digest("ClothHumanFold-v0", 4)


def test_restored_episode_continues_point_clouds_bit_for_bit() -> None:
    kwargs = {"obs_mode": "point_cloud_goal", "cameras": ("main", "top"), "image_size": 40, "randomize_visuals": True}
    actions = np.random.default_rng(0).uniform(-1, 1, (6, 6)).astype(np.float32)
    env = gym.make("ClothPlace-v0", **kwargs).unwrapped
    env.reset(seed=3)
    for a in actions[:3]:
        env.step(a)
    state = env.get_state()
    reference = [env.step(a)[0] for a in actions[3:]]
    other = gym.make("ClothPlace-v0", **kwargs).unwrapped
    other.reset(seed=50)
    other.set_state(state)
    for a, ref in zip(actions[3:], reference):
        obs = other.step(a)[0]
        assert all(np.array_equal(obs[k], ref[k]) for k in ref)
    plain = gym.make("ClothPlace-v0", obs_mode="point_cloud", image_size=40).unwrapped
    plain.reset(seed=3)
    with pytest.raises(ValueError, match="cameras"):
        plain.set_state(state)


@pytest.mark.parametrize("kwargs", [{"obs_mode": "point_cloud_goal", "cameras": ("main", "top")},
                                    {"obs_mode": "rgbd"}, {"obs_mode": "mask"}])
def test_vector_env_equals_single_envs(kwargs: dict) -> None:
    kwargs = {**kwargs, "image_size": 40, "n_points": 128, "max_episode_steps": 4}
    batched = ClothVectorEnv("ClothFold-v0", 2, num_threads=2, **kwargs)
    singles = [gym.make("ClothFold-v0", **kwargs) for _ in range(2)]
    obs, _ = batched.reset(seed=20)
    refs = [env.reset(seed=20 + i)[0] for i, env in enumerate(singles)]
    actions = np.random.default_rng(1).uniform(-1, 1, (3, 2, 6)).astype(np.float32)
    for t in range(4):
        for i, ref in enumerate(refs):
            if isinstance(ref, dict):
                assert all(np.array_equal(obs[k][i], ref[k]) for k in ref), (t, i)
            else:
                assert np.array_equal(obs[i], ref), (t, i)
        if t == 3:
            break
        obs = batched.step(actions[t])[0]
        refs = [env.step(a)[0] for env, a in zip(singles, actions[t])]
    batched.close()


@pytest.mark.parametrize("obs_mode, cameras, keys", [
    ("depth", None, ["depth"]), ("mask_goal", None, ["mask", "goal_mask"]),
    ("point_cloud", None, ["point_cloud"]),
    ("rgbd_goal", ("wide", "top"), ["wide/pixels", "wide/depth", "wide/goal_pixels", "wide/goal_depth",
                                    "top/pixels", "top/depth", "top/goal_pixels", "top/goal_depth"]),
])
def test_dm_control_offers_the_same_observations(obs_mode: str, cameras: tuple | None, keys: list[str]) -> None:
    env = dm.load("ClothHumanShirt-v0", seed=0, obs_mode=obs_mode, cameras=cameras, image_size=32, n_points=64)
    reference = gym.make("ClothHumanShirt-v0", obs_mode=obs_mode, cameras=cameras, image_size=32, n_points=64)
    spec = env.observation_spec()
    assert list(spec) == keys
    timestep, (obs, _) = env.reset(), reference.reset(seed=0)
    for _ in range(2):
        for name, value in timestep.observation.items():
            spec[name].validate(value)
            gym_key = name.replace("pixels", "image")
            assert np.array_equal(value, obs if not isinstance(obs, dict) else obs[gym_key])
        action = np.full(6, 0.5, np.float32)
        timestep, obs = env.step(action), reference.step(action)[0]
    env.close()


@pytest.mark.parametrize("kwargs, error, words", [
    ({"obs_mode": "rgbdd"}, ValueError, ("obs_mode", "rgbdd", "point_cloud_goal")),
    ({"obs_mode": "depth", "cameras": "wide"}, TypeError, ("cameras", "('wide',)")),
    ({"obs_mode": "depth", "cameras": ()}, ValueError, ("cameras", "at least one")),
    ({"obs_mode": "depth", "cameras": ("main", "main")}, ValueError, ("distinct",)),
    ({"obs_mode": "depth", "cameras": ("side",)}, ValueError, ("cameras entry", "side", "top")),
    ({"obs_mode": "state", "cameras": ("main",)}, ValueError, ("state", "renders nothing")),
    ({"obs_mode": "point_cloud", "n_points": 0}, ValueError, ("n_points",)),
    ({"obs_mode": "point_cloud", "n_points": 2.5}, ValueError, ("n_points", "integer")),
    ({"camera": "side"}, ValueError, ("camera", "top")),
])
def test_bad_arguments_are_refused_by_name(kwargs: dict, error: type, words: tuple[str, ...]) -> None:
    with pytest.raises(error) as raised:
        gym.make("ClothFold-v0", **kwargs)
    for word in words:
        assert word in str(raised.value), (word, str(raised.value))


@pytest.mark.parametrize("env_id", cloth_envs.task_ids())
def test_the_episode_context_is_the_reset_infos_at_every_step(env_id: str) -> None:
    from cloth_envs.observations import CONTEXT_KEYS

    env = gym.make(env_id, obs_mode="rgb_goal", episode_context=True, goal_mode=cloth_envs.TASKS[env_id].goal_modes[-1],
                   max_episode_steps=3)
    try:
        obs, info = env.reset(seed=5)
        assert set(CONTEXT_KEYS) <= set(obs) and env.observation_space.contains(obs)
        m = len(info["goal_images"])
        assert obs["context/goal_count"][0] == m and not obs["context/goal_images"][m:].any()
        np.testing.assert_array_equal(obs["context/goal_images"][:m], info["goal_images"])
        np.testing.assert_array_equal(obs["context/goal_costs"][:m], info["goal_costs"])
        np.testing.assert_array_equal(obs["context/background_image"], info["background_image"])
        np.testing.assert_array_equal(obs["context/table_homography"], info["table_homography"])
        cam = info["cameras"][env.unwrapped.sim.config.camera]
        np.testing.assert_array_equal(obs[f"context/{env.unwrapped.sim.config.camera}/projection"],
                                      cam["intrinsics"] @ cam["world_to_camera"][:3])
        first = obs
        obs, *_ = env.step(env.action_space.sample() * 0 + 0.5)
        np.testing.assert_array_equal(obs["configuration"], env.unwrapped.robot_gripper_positions().ravel())
        assert not np.array_equal(obs["configuration"], first["configuration"])
        for key in CONTEXT_KEYS[1:]:
            np.testing.assert_array_equal(obs[key], first[key])
    finally:
        env.close()


@pytest.mark.parametrize("env_id", ["ClothHumanFold-v0", "ClothPlace-v0"])
def test_every_camera_has_its_background_and_goals_in_the_context(env_id: str) -> None:
    cameras = ("top", "main") if env_id == "ClothPlace-v0" else ("main", "top")  # the scene camera second, too
    mode = cloth_envs.TASKS[env_id].goal_modes[-1]
    env = gym.make(env_id, obs_mode="rgb_goal", cameras=cameras, episode_context=True, goal_mode=mode,
                   image_size=48, max_episode_steps=3)
    try:
        obs, info = env.reset(seed=7)
        assert env.observation_space.contains(obs)
        m = int(obs["context/goal_count"][0])
        sim, scene = env.unwrapped.sim, env.unwrapped.sim.config.camera
        for cam in cameras:
            views = info["cameras"][cam]
            np.testing.assert_array_equal(obs[f"context/{cam}/goal_images"][:m], views["goal_images"])
            assert not obs[f"context/{cam}/goal_images"][m:].any()
            np.testing.assert_array_equal(obs[f"context/{cam}/background_image"], views["background_image"])
            np.testing.assert_array_equal(views["background_image"], sim.render_background(48, 48, cam))
            # the current goal in this camera's view, as the layout renders the observation's goal entries
            np.testing.assert_array_equal(views["goal_images"][env.unwrapped.goal_index], obs[f"{cam}/goal_image"])
        np.testing.assert_array_equal(info["cameras"][scene]["goal_images"], info["goal_images"])
        assert not np.array_equal(info["cameras"]["top"]["goal_images"], info["cameras"]["main"]["goal_images"])
        first = obs
        obs, *_ = env.step(env.action_space.sample() * 0 + 0.5)
        for cam in cameras:  # fixed for the episode
            for key in (f"context/{cam}/goal_images", f"context/{cam}/background_image"):
                np.testing.assert_array_equal(obs[key], first[key])
    finally:
        env.close()
    plain = gym.make(env_id, obs_mode="rgb_goal", episode_context=True)  # one camera: no per-camera images
    try:
        assert not any(k.endswith(("/goal_images", "/background_image")) and k.count("/") == 2
                       for k in plain.observation_space.spaces)
    finally:
        plain.close()

"""The Gymnasium contract of every registered cloth task (new ids are covered automatically)."""

from __future__ import annotations

import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from gymnasium.utils.passive_env_checker import env_render_passive_checker

import cloth_envs
from cloth_envs.display import display_available
from cloth_envs.metrics import covered_area, fold_distance

ENV_IDS = list(cloth_envs.TASKS)


@pytest.fixture(params=ENV_IDS)
def env_id(request: pytest.FixtureRequest) -> str:
    return request.param


def test_registered_with_time_limit(env_id: str) -> None:
    env = gym.make(env_id)
    assert env.spec.max_episode_steps == cloth_envs.TASKS[env_id].max_episode_steps
    assert env.action_space == gym.spaces.Box(-1, 1, (6,), np.float32)
    assert env.observation_space.shape == (128, 128, 3) and env.observation_space.dtype == np.uint8
    assert env.metadata["render_fps"] == 10
    env.close()


def test_gymnasium_checker(env_id: str) -> None:
    env = gym.make(env_id, render_mode="rgb_array", render_size=(64, 64))
    # The checker re-makes the env in every listed render mode, and "human" needs a display.
    gym_check_env(env.unwrapped, skip_render_check=not display_available())
    env_render_passive_checker(env.unwrapped)  # rgb_array is checked everywhere
    env.close()


def test_sb3_checker(env_id: str) -> None:
    from stable_baselines3.common.env_checker import check_env

    env = gym.make(env_id)
    check_env(env, warn=True)
    env.close()


def _run(env_id: str, seed: int, actions: np.ndarray) -> tuple[list[np.ndarray], list[float]]:
    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for action in actions:
        obs, reward, *_ = env.step(action)
        observations.append(obs)
        rewards.append(reward)
    env.close()
    return observations, rewards


def test_determinism(env_id: str) -> None:
    actions = np.random.default_rng(0).uniform(-1, 1, (20, 6)).astype(np.float32)
    obs_a, rew_a = _run(env_id, 7, actions)
    obs_b, rew_b = _run(env_id, 7, actions)
    assert all(np.array_equal(a, b) for a, b in zip(obs_a, obs_b))
    assert rew_a == rew_b
    obs_c, _ = _run(env_id, 8, actions[:0])
    assert not np.array_equal(obs_a[0], obs_c[0])


def test_different_seeds_give_different_states(env_id: str) -> None:
    env = gym.make(env_id, obs_mode="state")
    first = env.reset(seed=1)[0]
    second = env.reset(seed=2)[0]
    assert first.shape == env.observation_space.shape and first.dtype == np.float32
    assert np.abs(first - second).max() > 1e-3
    env.close()


@pytest.mark.parametrize("bad", [np.zeros(5), np.zeros((2, 3)), np.array([np.nan, 0, 0, 0, 0, 0]),
                                 np.array([0, 0, np.inf, 0, 0, 0]), "left"])
def test_bad_actions_raise(bad: object) -> None:
    env = gym.make("ClothFold-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(bad)
    env.close()


def test_out_of_range_actions_are_clipped() -> None:
    big = _run("ClothFold-v0", 3, np.full((2, 6), 5.0))
    unit = _run("ClothFold-v0", 3, np.ones((2, 6)))
    assert np.array_equal(big[0][-1], unit[0][-1])


def test_unknown_options_raise() -> None:
    with pytest.raises(ValueError, match="obs_mode"):
        gym.make("ClothFold-v0", obs_mode="infrared")
    with pytest.raises(TypeError, match="colour"):
        gym.make("ClothFold-v0", colour="red")
    with pytest.raises(ValueError, match="material"):
        gym.make("ClothPlace-v0", material="silk")
    with pytest.raises(ValueError, match="image_size"):
        gym.make("ClothFlatten-v0", image_size=(1000, 1000))
    env = gym.make("ClothFold-v0")
    with pytest.raises(ValueError, match="reset options"):
        env.reset(seed=0, options={"difficulty": 3})


def test_obs_modes_and_goal() -> None:
    env = gym.make("ClothPlace-v0", obs_mode="rgb_goal", image_size=(96, 64))
    obs, info = env.reset(seed=0)
    assert set(obs) == {"image", "goal_image"}
    assert obs["image"].shape == (96, 64, 3) and obs["goal_image"].shape == (96, 64, 3)
    assert env.observation_space.contains(obs)
    assert np.array_equal(obs["goal_image"], info["goal_image"])
    assert np.array_equal(env.unwrapped.goal_image, info["goal_image"])
    assert info["goal_gripper_positions"].shape == (2, 3)
    assert not np.array_equal(obs["image"], obs["goal_image"])  # the target pose is elsewhere
    env.close()


@pytest.mark.parametrize("camera, size", [("wide", (128, 128)), ("main", (96, 64))])
def test_table_homography_maps_the_table_onto_the_observations_pixels(camera: str, size: tuple) -> None:
    from cloth_envs.camera import Pinhole

    env = gym.make("ClothPlace-v0", camera=camera, image_size=size).unwrapped
    _, info = env.reset(seed=4)
    h, sim = info["table_homography"], env.sim
    flat = env.goals[-1].particles  # the cloth lying flat at its target
    q = h @ np.column_stack([flat[:, :2], np.ones(len(flat))]).T
    pixels = (q[:2] / q[2]).T
    np.testing.assert_allclose(pixels, Pinhole.of(sim.model, sim.data, sim.camera_id).project(flat, *size), atol=1e-6)
    yaw = env.target_pose[2]
    along = np.abs((flat[:, :2] - flat[:, :2].mean(axis=0)) @ [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    inner = along.max(axis=1) < along.max() - 0.03  # 3 cm inside the cloth's edges
    cols, rows = np.rint(pixels[inner]).astype(int).T
    cloth = np.abs(info["goal_image"].astype(int) - info["background_image"].astype(int)).max(axis=2) > 10
    assert inner.sum() > 50 and cloth[rows, cols].all()  # (column, row) of the goal image's cloth
    jittered = gym.make("ClothPlace-v0", camera=camera, image_size=size, randomize_visuals=True).unwrapped
    _, info = jittered.reset(seed=4)  # the nominal calibration: the camera jitter moves the image by about a pixel
    np.testing.assert_allclose(info["table_homography"], h)
    moved = Pinhole.of(jittered.sim.model, jittered.sim.data, jittered.sim.camera_id).project(flat, *size)
    assert 0 < np.abs(moved - pixels).max() < 3
    env.close()
    jittered.close()


def test_goal_images_of_held_goals_are_settled_and_resting_goals_are_not() -> None:
    """goal_settle lets physics act on the held (lifted, upright) goals before their image is taken;
    the goals lying on the table (at_rest: over, folded) are drawn as given, and every goal's
    particles, the info and the observation stay as without it."""
    images, particles, obs = {}, {}, {}
    for settle in (0.0, 0.25):
        env = gym.make("ClothFold-v0", goal_mode="sequence", goal_settle=settle)
        obs[settle], info = env.reset(seed=4)
        assert env.unwrapped.goal_settle == settle
        images[settle] = {g.name: g.image for g in info["goals"]}
        particles[settle] = {g.name: g.particles for g in info["goals"]}
        assert np.array_equal(info["goal_images"], np.stack(list(images[settle].values())))
        env.close()
    assert {g: images[0.0][g].shape for g in images[0.0]} == {g: images[0.25][g].shape for g in images[0.25]}
    for name in ("lifted", "upright"):  # a half turned about the crease droops under gravity
        assert np.mean(images[0.0][name] != images[0.25][name]) > 0.01, name
    for name in ("over", "folded"):
        assert np.array_equal(images[0.0][name], images[0.25][name]), name
    for name in particles[0.0]:
        assert np.array_equal(particles[0.0][name], particles[0.25][name]), name
    assert np.array_equal(obs[0.0], obs[0.25])
    assert gym.make("ClothFold-v0").unwrapped.goal_settle == 0.25  # the robot tasks' default
    assert gym.make("ClothHumanFold-v0").unwrapped.goal_settle == 0.0


@pytest.mark.parametrize("env_id,final,default", [("ClothPlace-v0", "placed", ("lifted", "carried")),
                                                   ("ClothFlatten-v0", "flat", ("carried",))])
def test_intermediate_goals_choose_the_stages_of_a_lay_down_sequence(env_id, final, default) -> None:
    names, finals = {}, {}
    for stages in (("lifted", "carried"), ("carried",), ()):
        env = gym.make(env_id, goal_mode="sequence", intermediate_goals=stages)
        _, info = env.reset(seed=3)
        names[stages] = [g.name for g in info["goals"]]
        finals[stages] = info["goals"][-1]
        env.close()
        assert names[stages] == [*stages, final]
    # the final goal is drawn the same whichever stages come before it
    assert np.array_equal(finals[("carried",)].particles, finals[("lifted", "carried")].particles)
    assert gym.make(env_id).unwrapped.intermediate_goals == default
    for bad in ("carried", ("carried", "lifted"), ("lifted", "lifted"), ("folded",)):
        with pytest.raises(ValueError, match="intermediate_goals must"):
            gym.make(env_id, intermediate_goals=bad)


def test_place_carried_overshoot_sets_how_far_beyond_the_target_the_carried_goal_holds_the_edge() -> None:
    beyond = {}
    for overshoot in (1.3, 1.1):
        env = gym.make("ClothPlace-v0", goal_mode="sequence", intermediate_goals=("carried",),
                       carried_overshoot=overshoot)
        _, info = env.reset(seed=3)
        carried, placed = info["goals"]
        length = float(np.linalg.norm(placed.robot_grippers[0] - placed.robot_grippers[1]))  # a square cloth
        beyond[overshoot] = float(np.linalg.norm((carried.robot_grippers - placed.robot_grippers)[:, :2],
                                                 axis=1).mean())
        assert beyond[overshoot] == pytest.approx(overshoot * length, rel=1e-6)
        assert carried.robot_grippers[0, 2] == pytest.approx(env.unwrapped.sim.workspace.high[2])
        env.close()
    assert beyond[1.1] < beyond[1.3]
    for bad in (0.2, 3.0):
        with pytest.raises(ValueError, match=r"carried_overshoot must lie in \[0.5, 2.0\]"):
            gym.make("ClothPlace-v0", carried_overshoot=bad)
    with pytest.raises(TypeError, match="carried_overshoot must be a real number"):
        gym.make("ClothPlace-v0", carried_overshoot="far")


def test_fold_over_height_sets_the_held_edge_of_the_over_goal() -> None:
    over = {}
    for height in (None, 0.015):
        env = gym.make("ClothFold-v0", goal_mode="sequence", **({} if height is None else {"over_height": height}))
        _, info = env.reset(seed=3)
        over[height] = next(g for g in info["goals"] if g.name == "over")
        env.close()
    assert np.allclose(over[None].robot_grippers[:, 2], 0.03) and np.allclose(over[0.015].robot_grippers[:, 2], 0.015)
    assert np.allclose(over[None].robot_grippers[:, :2], over[0.015].robot_grippers[:, :2])
    for bad in (0.0, 0.2):
        with pytest.raises(ValueError, match=r"over_height must lie in \[0.005, 0.05\]"):
            gym.make("ClothFold-v0", over_height=bad)


def test_human_fold_meet_gap_moves_the_goals_robot_corners_and_nothing_else() -> None:
    goals, first = {}, {}
    for gap in (None, -0.02):
        env = gym.make("ClothHumanFold-v0", image_size=48, **({} if gap is None else {"meet_gap": gap}))
        obs, info = env.reset(seed=3)
        goals[gap], first[gap] = info["goals"], obs
        env.close()
    for default, past in zip(goals[None], goals[-0.02]):
        np.testing.assert_allclose(past.robot_grippers - default.robot_grippers, [[0.0, 0.032, 0.0]] * 2, atol=1e-12)
        np.testing.assert_array_equal(past.other_grippers, default.other_grippers)
    np.testing.assert_array_equal(first[None], first[-0.02])  # the episode itself is the same
    with pytest.raises(ValueError, match=r"meet_gap must lie in \[-0.05, 0.05\]"):
        gym.make("ClothHumanFold-v0", meet_gap=0.1)


def test_info_contract(env_id: str) -> None:
    env = gym.make(env_id)
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(env.action_space.sample())
    spec = cloth_envs.TASKS[env_id]
    for key in ("performance", "normalized_performance", "is_success", "gripper_positions", "sim_unstable",
                "goal_index", "goals_remaining", "goal_distance", *spec.metric_keys):
        assert key in info, key
    assert reward == pytest.approx(info["normalized_performance"])
    assert info["gripper_positions"].shape == (2, 3)
    assert not terminated and not truncated and not info["sim_unstable"]
    env.close()


def test_instability_ends_episode_cleanly() -> None:
    env = gym.make("ClothFold-v0", obs_mode="state")
    env.reset(seed=0)
    before, *_ = env.step(np.zeros(6))
    env.unwrapped.sim.data.qvel[:] = np.nan  # injected blow-up
    obs, reward, terminated, truncated, info = env.step(np.zeros(6))
    assert truncated and info["sim_unstable"]
    assert np.isfinite(obs).all() and np.isfinite(reward)
    assert np.array_equal(obs, before)  # the last finite state is kept
    env.close()


def test_state_save_restore() -> None:
    env = gym.make("ClothFlatten-v0")
    env.reset(seed=4)
    sim = env.unwrapped.sim
    env.step(np.ones(6) * 0.5)
    state = sim.get_state()
    actions = np.random.default_rng(1).uniform(-1, 1, (3, 6))
    first = [env.step(a)[0] for a in actions]
    sim.set_state(state)
    second = [env.step(a)[0] for a in actions]
    assert all(np.array_equal(a, b) for a, b in zip(first, second))
    with pytest.raises(ValueError, match="state must have shape"):
        sim.set_state(state[:-1])
    env.close()


def test_flat_and_folded_metrics() -> None:
    env = gym.make("ClothFold-v0").unwrapped
    env.reset(seed=0)
    sim = env.sim
    flat = sim.flat_configuration()
    assert covered_area(flat, sim.mesh.faces) / sim.mesh.area() == pytest.approx(1.0, abs=0.02)
    moving, fixed = sim.mesh.mirror_pairs()
    folded = env.goal_particles
    assert covered_area(folded, sim.mesh.faces) / sim.mesh.area() == pytest.approx(0.5, abs=0.05)
    total, pair, drift = fold_distance(folded, moving, fixed, folded[fixed])
    assert total < 0.01 and drift == 0.0
    assert fold_distance(flat, moving, fixed, flat[fixed])[0] > 0.15
    env.close()


def test_physics_and_visual_randomization() -> None:
    env = gym.make("ClothFold-v0", randomize_physics=True, randomize_visuals=True).unwrapped
    env.reset(seed=1)
    material_1, goal_1 = env.sim.material, env.goal_image.copy()
    env.reset(seed=2)
    assert env.sim.material != material_1
    assert not np.array_equal(env.goal_image, goal_1)
    env.reset(seed=1)
    assert env.sim.material == material_1 and np.array_equal(env.goal_image, goal_1)
    ranges = env.physics_ranges
    ratio = env.sim.material.young / env.sim.base_material.young
    assert ranges.young_scale[0] <= ratio <= ranges.young_scale[1]
    env.close()


def test_render_rgb_array() -> None:
    env = gym.make("ClothFold-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8
    # The cloth contrasts with the table: two clearly separated colour populations.
    assert frame.reshape(-1, 3).std(axis=0).max() > 20
    env.close()


_ASYNC_SCRIPT = """
import gymnasium as gym, numpy as np, cloth_envs, sys
envs = gym.make_vec(sys.argv[1], 2, vectorization_mode="async")
obs, _ = envs.reset(seed=0)
obs, reward, *_ = envs.step(np.zeros((2, 6), np.float32))
assert obs.shape == (2, 128, 128, 3) and reward.shape == (2,), (obs.shape, reward.shape)
envs.close()
print("ASYNC-OK")
"""


@pytest.mark.parametrize("env_id", ["ClothFold-v0", "ClothHumanFold-v0"])
def test_async_vector_env_in_fresh_process(env_id: str) -> None:
    # A fresh interpreter, as a user's script: forked workers are fine while the parent has not rendered.
    result = subprocess.run([sys.executable, "-c", _ASYNC_SCRIPT, env_id], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0 and "ASYNC-OK" in result.stdout, result.stderr[-2000:]


_FORK_AFTER_RENDER_SCRIPT = """
import gymnasium as gym, numpy as np, cloth_envs
env = gym.make("ClothFold-v0")
env.reset(seed=0)  # this process has rendered: Mesa is initialised
envs = gym.make_vec("ClothFold-v0", 2, vectorization_mode="async")  # default start method: fork
try:
    obs, _ = envs.reset(seed=0)
    obs, reward, *_ = envs.step(np.zeros((2, 6), np.float32))
    assert obs.shape == (2, 128, 128, 3), obs.shape
    print("FORK-OK")
except RuntimeError as err:
    print("FORK-REFUSED", err)
envs.close()
"""


def _run_fork_after_render(extra_env: dict[str, str]) -> subprocess.CompletedProcess:
    import os

    env = {k: v for k, v in os.environ.items() if k != "LP_NUM_THREADS"} | extra_env
    # Before the fix this sequence hung forever: the timeout turns a hang into a failure.
    return subprocess.run([sys.executable, "-c", _FORK_AFTER_RENDER_SCRIPT], capture_output=True, text=True,
                          timeout=90, env=env)


def test_fork_after_render_works_by_default() -> None:
    result = _run_fork_after_render({})
    assert result.returncode == 0 and "FORK-OK" in result.stdout, (result.stdout, result.stderr[-2000:])


def test_fork_after_threaded_render_is_refused_clearly() -> None:
    # With llvmpipe worker threads (the user asked for them) the workers refuse at once, naming the fix.
    result = _run_fork_after_render({"LP_NUM_THREADS": "2"})
    assert result.returncode == 0 and "FORK-REFUSED" in result.stdout, (result.stdout, result.stderr[-2000:])
    assert "LP_NUM_THREADS=0" in result.stdout and "forkserver" in result.stdout


def test_vector_envs_after_parent_rendered() -> None:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    gym.make("ClothFold-v0").reset(seed=0)  # this process now holds an EGL context
    # Forking a process that holds an EGL context can deadlock Mesa: start workers by forkserver.
    envs = gym.make_vec("cloth_envs:ClothFold-v0", 2, vectorization_mode="async",
                        vector_kwargs={"context": "forkserver"})
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 128, 128, 3)
    envs.close()
    # Forkserver workers import nothing of ours: the "module:id" form imports cloth_envs there.
    vec = make_vec_env("cloth_envs:ClothPlace-v0", n_envs=2, vec_env_cls=SubprocVecEnv, seed=0)
    obs = vec.reset()
    assert obs.shape == (2, 128, 128, 3)
    vec.step(np.zeros((2, 6), np.float32))
    vec.close()


def test_sb3_subproc_workers_from_python_c() -> None:
    # Gymnasium 1.x discovers no entry-point plugins, so a bare id is unknown in a forkserver worker
    # of a `python -c` parent; the "cloth_envs:" prefix (what cloth_eval.rl uses) imports it there.
    code = ("from stable_baselines3.common.env_util import make_vec_env\n"
            "from stable_baselines3.common.vec_env import SubprocVecEnv\n"
            "v = make_vec_env('cloth_envs:ClothFold-v0', n_envs=2, vec_env_cls=SubprocVecEnv,\n"
            "                 vec_env_kwargs={'start_method': 'forkserver'}, env_kwargs={'image_size': 48})\n"
            "print('OBS', v.reset().shape); v.close()\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                            env={**os.environ, "MUJOCO_GL": "egl"})
    assert result.returncode == 0 and "OBS (2, 48, 48, 3)" in result.stdout, result.stderr[-2000:]


def test_record_video_writes_an_mp4(tmp_path) -> None:
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gym.make("ClothFold-v0", render_mode="rgb_array", max_episode_steps=3), str(tmp_path / "videos"),
                      episode_trigger=lambda episode: True, disable_logger=True)
    env.reset(seed=0)
    done = False
    while not done:
        *_, terminated, truncated, _ = env.step(np.zeros(6, np.float32))
        done = terminated or truncated
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_expert_beats_random(env_id: str) -> None:
    from cloth_eval.episodes import evaluate

    # One expert and one random episode on the state observation (both ignore the image; the
    # expert's rate over 50 seeds is benchmarks.expert_conditions').
    state = {"obs_mode": "state"}
    expert = evaluate(env_id, "expert", [1000], env_kwargs=state, progress=False)
    random = evaluate(env_id, "random", [1000], env_kwargs=state, progress=False)
    assert expert["success_rate"] == 1.0 and random["success_rate"] == 0.0
    assert expert["mean_normalized_performance"] > random["mean_normalized_performance"]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_camera_sees_the_whole_work(env_id: str) -> None:
    # camera="wide": every frame of the expert (reset and each step), at the nominal camera and at
    # the 8 corners of randomize_visuals' camera jitter: the cloth's pixels in the segmentation
    # render stay off the image border and the robot grippers project inside it (the default
    # "main" camera loses the lifted cloth off the top in flatten and place: checked below).
    from benchmarks.camera_coverage import expert_coverage
    from cloth_envs.simulator import VisualRandomization

    jitter = VisualRandomization().camera_jitter
    s = expert_coverage(env_id, [2], size=64, jitter=jitter, env_kwargs={"camera": "wide"})
    if env_id in ("ClothFlatten-v0", "ClothPlace-v0"):
        # at the nominal camera already, from the lift (step 31 in flatten, 35 in place)
        assert expert_coverage(env_id, [2], size=64, jitter=0.0, max_steps=40).border_frames > 0
    assert s.frames > 10
    assert s.cloth_margin >= 1, s
    assert s.robot_margin >= 1 and s.robot_pixel_margin >= 1, s
    assert s.border_frames == 0, s


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_render_goal_reproduces_the_goal_images_and_moves_the_goal(env_id: str) -> None:
    env = gym.make(env_id, image_size=64)
    try:
        u = env.unwrapped
        env.reset(seed=3, options={"goal_mode": "sequence"} if "sequence" in u.goal_modes else None)
        state = u.sim.get_state()
        for goal in u.goals:  # as reset rendered them (held goals settled)
            np.testing.assert_array_equal(u.render_goal(goal), goal.image)
        moved = u.render_goal(u.final_goal, [0.05, 0.0, 0.0])
        assert np.abs(moved.astype(int) - u.final_goal.image).sum() > 0
        np.testing.assert_array_equal(u.sim.get_state(), state)  # the episode is left as it was
        for bad in ([0.1, 0.0], [np.nan, 0.0, 0.0], "up"):
            with pytest.raises(ValueError, match="offset must be 3 finite numbers"):
                u.render_goal(u.final_goal, bad)
    finally:
        env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_randomized_conditions_keep_the_seeds_episode(env_id: str) -> None:
    # randomize_visuals and randomize_physics draw from their own generator: the same seed gives the
    # same start and goals under randomized visuals, and the task draws the same numbers under
    # randomized physics (its start then settles on another cloth), so default and randomized rows
    # of a sweep are paired. Unseeded resets continue both streams.
    plain = gym.make(env_id, image_size=32).unwrapped
    looks = gym.make(env_id, image_size=32, randomize_visuals=True).unwrapped
    physics = gym.make(env_id, image_size=32, randomize_physics=True).unwrapped
    try:
        colours = set()
        for seed in (5, None, 6):
            for env in (plain, looks, physics):
                env.reset(seed=seed)
            np.testing.assert_array_equal(looks.sim.particle_positions(), plain.sim.particle_positions())
            np.testing.assert_array_equal(looks.sim.gripper_positions(), plain.sim.gripper_positions())
            assert len(looks.goals) == len(plain.goals)
            for a, b in zip(looks.goals, plain.goals):
                np.testing.assert_array_equal(a.particles, b.particles)
            for env in (looks, physics):
                assert env.np_random.bit_generator.state == plain.np_random.bit_generator.state
            colours.add(tuple(looks.sim.model.flex_rgba[0]))
            assert physics.sim.material != plain.sim.material
        assert len(colours) == 3 and tuple(plain.sim.model.flex_rgba[0]) not in colours
    finally:
        for env in (plain, looks, physics):
            env.close()


def test_the_fold_expert_lays_a_stiff_cloth_lower_and_folds_it() -> None:
    from cloth_envs.experts import ScriptedExpert
    from cloth_envs.tasks.fold import OVER_HEIGHT, STIFF_OVER_HEIGHT

    heights = {}
    for material in ("stretchable", "unstretchable"):
        env = gym.make("ClothFold-v0", obs_mode="state", material=material)
        env.reset(seed=1000)
        heights[material] = float(env.unwrapped.expert_waypoints()[2][0, 2])
        expert = ScriptedExpert(env)
        expert.reset()
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(expert.act())
            done = terminated or truncated
        assert info["is_success"], (material, info["fold_distance"])
        env.close()
    assert heights == {"stretchable": OVER_HEIGHT, "unstretchable": STIFF_OVER_HEIGHT}

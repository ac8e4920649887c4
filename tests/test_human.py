"""Goals, the scripted human partner, the shirt mesh and the human-in-the-loop tasks."""

from __future__ import annotations

import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

from cloth_eval.episodes import run_episode
from cloth_eval.policies import make_policy

import cloth_envs
from cloth_envs.experts import ScriptedExpert
from cloth_envs.human import Intention, ScriptedHuman
from cloth_envs.mesh import shirt_outline

HUMAN_IDS = cloth_envs.task_ids("human")


def test_registry_metadata_matches_the_envs() -> None:
    assert sorted(s.benchmark for s in cloth_envs.TASKS.values()) == [1, 2, 3, 4, 5, 6]
    for env_id, spec in cloth_envs.TASKS.items():
        env = gym.make(env_id).unwrapped
        assert env.goal_mode == spec.goal_mode and set(env.goal_modes) == set(spec.goal_modes)
        assert gym.spec(env_id).max_episode_steps == spec.max_episode_steps
        assert spec.human == bool(env.sim.n_grippers > 2), env_id
        env.close()
    assert len(HUMAN_IDS) == 3


def _human(seed: int, speed: float = 1.0) -> tuple[ScriptedHuman, np.ndarray]:
    intentions = (Intention("a", ([[0.1, 0.0, 0.05]],)), Intention("b", ([[0.0, -0.1, 0.0]], [[0.0, -0.1, 0.1]])))
    human = ScriptedHuman(intentions, dt=0.1, speed=speed, clip=((-0.45, -0.45, 0.005), (0.45, 0.45, 0.45)))
    human.reset(np.random.default_rng(seed), np.array([[0.0, 0.2, 0.1]]))
    return human, np.stack([human.targets(t) for t in range(80)])


def test_human_trajectory_is_smooth_bounded_and_seeded() -> None:
    paths = []
    for seed in range(8):
        human, path = _human(seed)
        paths.append(path)
        step = np.linalg.norm(np.diff(path, axis=0), axis=-1)
        assert step.max() < 0.03  # no jumps: at most 30 cm/s
        accel = np.linalg.norm(np.diff(path, 2, axis=0), axis=-1)
        assert accel.max() < 0.01
        assert (path >= -0.45).all() and (path <= 0.45).all()
        final = human.start_positions + human.amplitude * human.intention.final_offset
        assert np.abs(human.nominal_targets(79) - final).max() < 1e-9  # it ends where it intended
    assert len({p.tobytes() for p in paths}) == 8
    assert not np.array_equal(_human(0)[1], _human(0, speed=2.0)[1])
    np.testing.assert_array_equal(_human(3)[1], _human(3)[1])


def test_human_arguments_are_checked() -> None:
    with pytest.raises(ValueError, match="human_speed"):
        gym.make("ClothHumanFold-v0", human_speed=0.0)
    with pytest.raises(ValueError, match="human_noise"):
        gym.make("ClothHumanFold-v0", human_noise=float("nan"))
    with pytest.raises(TypeError, match="human must be None or a callable"):
        gym.make("ClothHumanFold-v0", human="wave")


@pytest.mark.parametrize("bad, message", [
    (lambda t, s, rng: np.zeros(3), "shape"),
    (lambda t, s, rng: s.hand_positions * np.nan, "NaN"),
    (lambda t, s, rng: s.hand_positions + [0.0, 0.0, 1.0], "workspace"),
    (lambda t, s, rng: "left", "numeric"),
])
def test_bad_human_callables_get_a_clear_error(bad, message: str) -> None:
    env = gym.make("ClothHumanStretch-v0", human=bad)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(np.zeros(6, np.float32))
    env.close()


def test_user_human_callable_drives_the_hands() -> None:
    calls = []

    def human(t, state, rng):
        calls.append((t, state.step))
        return state.start_positions + [0.0, 0.0, 0.01 * (t + 1)]

    env = gym.make("ClothHumanStretch-v0", human=human, obs_mode="state")
    env.reset(seed=0)
    start = env.unwrapped.human_positions()
    for _ in range(3):
        env.step(np.zeros(6, np.float32))
    assert calls == [(0, 0), (1, 1), (2, 2)]
    np.testing.assert_allclose(env.unwrapped.human_positions(), start + [0.0, 0.0, 0.03], atol=1e-9)
    env.close()


def test_shirt_mesh_is_one_connected_t_shape() -> None:
    mesh = shirt_outline(0.4, 12)
    spacing = 0.4 / 11
    # One component: union-find over the triangles' edges.
    parent = list(range(mesh.n_vertices))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b, c in mesh.faces:
        for u, v in ((a, b), (b, c)):
            parent[find(u)] = find(v)
    assert len({find(i) for i in range(mesh.n_vertices)}) == 1
    assert len(np.unique(mesh.faces)) == mesh.n_vertices  # no loose vertex
    # Body 8 x 10 cells plus two sleeves of 3 x 4 cells.
    assert mesh.area() == pytest.approx((8 * 10 + 2 * 3 * 4) * spacing**2)
    v, k = mesh.vertices, mesh.keypoints
    assert (v[k["left_sleeve"], 0] == pytest.approx(-7 * spacing)
            and v[k["right_sleeve"], 0] == pytest.approx(7 * spacing))
    assert v[k["hem_center"]] == pytest.approx([0.0, 5 * spacing])
    assert v[k["collar"]] == pytest.approx([0.0, -5 * spacing])
    # The sleeves stand out only at the shoulders: no vertex beyond the body below the armpits.
    below = v[:, 1] > v[k["left_armpit"], 1] + 1e-9
    assert np.abs(v[below, 0]).max() == pytest.approx(4 * spacing)
    env = gym.make("ClothHumanShirt-v0").unwrapped
    assert env.sim.mesh.n_vertices == mesh.n_vertices and env.sim.model.nflex == 1
    finer = gym.make("ClothHumanShirt-v0", cloth_count=16).unwrapped.sim.mesh
    assert finer.n_vertices > 1.5 * mesh.n_vertices and finer.area() == pytest.approx(mesh.area(), rel=0.15)
    env.close()


def test_goal_sequence_advances_and_rgb_goal_follows() -> None:
    env = gym.make("ClothFold-v0", goal_mode="sequence", obs_mode="rgb_goal")
    obs, info = env.reset(seed=5)
    sequence_images = info["goal_images"]
    u = env.unwrapped
    assert [g.name for g in info["goals"]] == ["lifted", "upright", "over", "folded"]
    assert info["goal_images"].shape == (4, 128, 128, 3)
    np.testing.assert_array_equal(info["goal_costs"], [0.0, 1.0, 2.0, 3.0])
    np.testing.assert_array_equal(obs["goal_image"], info["goal_images"][0])
    expert = ScriptedExpert(env)
    expert.reset()
    seen = [0]
    for _ in range(60):
        obs, _, _, _, info = env.step(expert.act())
        np.testing.assert_array_equal(obs["goal_image"], u.goals[info["goal_index"]].image)
        assert info["goal_index"] >= seen[-1]
        seen.append(info["goal_index"])
    assert sorted(set(seen)) == [0, 1, 2, 3] and info["goals_remaining"] == 0 and info["is_success"]
    # The single mode of the same seed has only the final goal, and the same final image.
    _, single = env.reset(seed=5, options={"goal_mode": "single"})
    assert len(single["goals"]) == 1
    np.testing.assert_array_equal(single["goal_image"], sequence_images[-1])
    with pytest.raises(ValueError, match="goal_mode"):
        env.reset(seed=5, options={"goal_mode": "set"})
    env.close()


def test_set_goals_show_the_hands_where_each_intention_ends() -> None:
    env = gym.make("ClothHumanFold-v0")
    _, info = env.reset(seed=1)
    goals = info["goals"]
    assert info["goal_mode"] == "set" and len(goals) == 4
    assert len({g.image.tobytes() for g in goals}) == 4
    u = env.unwrapped
    for g in goals:  # the robot meets the person's hands
        assert np.linalg.norm(g.robot_grippers - g.other_grippers, axis=1).max() < 0.02
    distances = [g.distance(u.sim.particle_positions()) for g in goals]
    assert info["goal_index"] == int(np.argmin(distances))
    env.close()


def _rollout(env_id: str, seed: int, policy: str) -> dict:
    env = gym.make(env_id, obs_mode="state")  # neither policy reads the image
    moved, start = [0.0], []

    def track(*_):
        start.append(env.unwrapped.human_positions().copy())

    def step(*args):
        moved[0] = max(moved[0], float(np.abs(env.unwrapped.human_positions() - start[0]).max()))
        assert not args[-1]["sim_unstable"]

    row = run_episode(env, make_policy(policy, env), seed, on_reset=track, on_step=step).row
    assert row["steps"] == env.spec.max_episode_steps
    env.close()
    return {**row, "human_moved": moved[0]}


@pytest.mark.parametrize("env_id", HUMAN_IDS)
def test_expert_copes_with_the_human(env_id: str) -> None:
    r = _rollout(env_id, 3000, "expert")
    assert r["is_success"] and r["human_moved"] > 0.03


@pytest.mark.parametrize("env_id", ["ClothHumanFold-v0", "ClothHumanStretch-v0"])
def test_doing_nothing_fails_when_the_human_moves(env_id: str) -> None:
    for seed in (3000, 3001):
        r = _rollout(env_id, seed, "zero")
        assert r["human_moved"] > 0.03 and not r["is_success"]


_SCRIPT = """
import gymnasium as gym, numpy as np, hashlib, cloth_envs
env = gym.make("ClothHumanShirt-v0")
obs, _ = env.reset(seed=11)
h = hashlib.sha256(obs.tobytes())
rng = np.random.default_rng(0)
for _ in range(15):
    obs, *_ = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
    h.update(obs.tobytes()); h.update(env.unwrapped.human_positions().tobytes())
print(h.hexdigest())
"""


def test_same_seed_same_human_and_images_across_processes() -> None:
    digests = {subprocess.run([sys.executable, "-c", _SCRIPT], capture_output=True, text=True, timeout=120,
                              check=True).stdout.strip() for _ in range(2)}
    assert len(digests) == 1 and len(next(iter(digests))) == 64


def _person_path(env_id: str, seed: int, **kwargs) -> np.ndarray:
    env = gym.make(env_id, obs_mode="state", **kwargs)
    env.reset(seed=seed)
    path = [env.unwrapped.scripted_human.nominal_targets(t) for t in range(0, 80, 5)]
    env.close()
    return np.array(path)


@pytest.mark.parametrize("env_id, axis, value", [
    ("ClothHumanFold-v0", "human_amplitude", 1.5), ("ClothHumanStretch-v0", "human_amplitude", 0.5),
    ("ClothHumanShirt-v0", "human_tug", 2.0), ("ClothHumanShirt-v0", "human_pause", 1.0),
    ("ClothHumanFold-v0", "human_switch", 1.0)])
def test_each_disturbance_axis_changes_the_person_the_same_way_per_seed(env_id: str, axis: str, value: float) -> None:
    seeds = range(3)
    base = [_person_path(env_id, s) for s in seeds]
    neutral = {"human_amplitude": 1.0, "human_tug": 1.0}
    assert all(np.array_equal(b, _person_path(env_id, s, **neutral)) for s, b in zip(seeds, base))
    moved = [_person_path(env_id, s, **{axis: value}) for s in seeds]
    assert any(not np.array_equal(b, m) for b, m in zip(base, moved))
    assert all(np.array_equal(m, _person_path(env_id, s, **{axis: value})) for s, m in zip(seeds, moved))
    if axis == "human_amplitude":  # the hands go value times as far from where they start
        for b, m in zip(base, moved):
            np.testing.assert_allclose(m - m[0], value * (b - b[0]), atol=1e-9)


def test_bigger_hands_cover_more_of_the_image_and_change_nothing_else() -> None:
    from cloth_envs.framing import gripper_geom_ids, gripper_pixels

    def run(**kwargs):
        env = gym.make("ClothHumanStretch-v0", **kwargs)
        obs, _ = env.reset(seed=4)
        for _ in range(5):
            obs, *_ = env.step(np.full(6, 0.2, np.float32))
        sim = env.unwrapped.sim
        hands = [i for g, ids in gripper_geom_ids(sim).items() if g.startswith("human") for i in ids]
        seg = sim.render_segmentation(128, 128)
        pixels = int(gripper_pixels(seg, hands).sum())
        out = obs, pixels, sim.particle_positions(), env.unwrapped.human_positions()
        env.close()
        return out

    obs, pixels, particles, person = run()
    default = run(human_hand_size=1.0)
    assert np.array_equal(default[0], obs) and default[1] == pixels
    big_obs, big_pixels, big_particles, big_person = run(human_hand_size=2.0)
    assert big_pixels > 2 * pixels and not np.array_equal(big_obs, obs)
    np.testing.assert_array_equal(big_particles, particles)  # the hands are visual only
    np.testing.assert_array_equal(big_person, person)


def test_disturbance_axes_are_checked_by_name() -> None:
    for kwargs, message in (({"human_amplitude": 0.0}, "human_amplitude must be > 0"),
                            ({"human_hand_size": -1.0}, "human_hand_size must be > 0"),
                            ({"human_tug": -1.0}, "human_tug must be > 0"),
                            ({"human_pause": 1.5}, r"human_pause must lie in \[0.0, 1.0\], got 1.5"),
                            ({"human_switch": -0.1}, r"human_switch must lie in \[0.0, 1.0\]")):
        with pytest.raises(ValueError, match=message):
            gym.make("ClothHumanShirt-v0", **kwargs)


def test_disturbance_axes_are_sweep_conditions_of_the_human_tasks() -> None:
    from cloth_eval import sweep

    config = sweep.parse_config({"name": "t", "tasks": ["ClothFold-v0", "ClothHumanShirt-v0"], "seeds": "2000",
                                 "conditions": [{"human_tug": 2.0, "human_pause": 0.5}],
                                 "methods": [{"method": "zero"}]})
    condition = config.conditions[0]
    assert condition.env_kwargs() == {"human_tug": 2.0, "human_pause": 0.5}
    assert condition.applies_to("ClothHumanShirt-v0") and not condition.applies_to("ClothFold-v0")
    with pytest.raises(ValueError, match=r"conditions\[0\]\.human_switch must lie in \[0\.0, 1\.0\], got 2"):
        sweep.parse_config({**{"name": "t", "tasks": ["ClothHumanShirt-v0"], "seeds": "2000",
                               "methods": [{"method": "zero"}]}, "conditions": [{"human_switch": 2}]})


def test_disturbance_plots_place_each_condition_on_its_axis(tmp_path) -> None:
    import json

    from benchmarks import disturbance_plots

    rows = [{"task": "ClothHumanShirt-v0", "label": m, "condition": c, "seed": s, "is_success": ok}
            for m, c, ok in (("expert", "default", True), ("expert", "tug-2.0", True), ("how", "default", True),
                             ("how", "tug-2.0", False), ("how", "pause-1.0", False)) for s in range(4)]
    sweep_dir = tmp_path / "sweep"
    sweep_dir.mkdir()
    (sweep_dir / "rows.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert disturbance_plots.main([str(sweep_dir), "--out", str(tmp_path / "out")]) == 0
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())["rates"]["ClothHumanShirt-v0"]
    assert [(p["level"], p["success"]) for p in summary["how"]["tug"]] == [(1.0, 1.0), (2.0, 0.0)]
    assert [p["level"] for p in summary["how"]["pause"]] == [0.35, 1.0]  # the task's own chance of a pause
    assert summary["how"]["pause"][1]["high"] < 0.5 < summary["how"]["pause"][0]["low"]  # Wilson, 4 episodes
    assert (tmp_path / "out" / "ClothHumanShirt-v0.png").stat().st_size > 5000
    # a later sweep's methods join an earlier summary's
    more = tmp_path / "more"
    more.mkdir()
    (more / "rows.jsonl").write_text("".join(json.dumps({**r, "label": "ppo", "is_success": False}) + "\n"
                                             for r in rows if r["label"] == "how"))
    earlier = tmp_path / "earlier.json"
    (tmp_path / "out" / "summary.json").rename(earlier)
    assert disturbance_plots.main([str(earlier), str(more), "--out", str(tmp_path / "out")]) == 0
    merged = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert sorted(merged["rates"]["ClothHumanShirt-v0"]) == ["expert", "how", "ppo"]
    assert merged["rates"]["ClothHumanShirt-v0"]["how"] == summary["how"] and merged["episodes"] == len(rows) + 12
    with pytest.raises(ValueError, match="format"):
        (tmp_path / "bad.json").write_text("{}")
        disturbance_plots.main([str(tmp_path / "bad.json"), "--out", str(tmp_path / "o2")])


def test_stretch_goal_set_follows_the_person() -> None:
    from cloth_envs.metrics import aligned_distance
    from cloth_envs.tasks.human_stretch import person_offsets

    single = gym.make("ClothHumanStretch-v0").unwrapped
    single.reset(seed=3002)
    env = gym.make("ClothHumanStretch-v0", goal_mode="set").unwrapped
    _, info = env.reset(seed=3002)
    goals = env.goals
    assert len(goals) == len(person_offsets()) == len(info["goal_images"]) > 10
    np.testing.assert_array_equal(goals[0].particles, single.goals[0].particles)
    np.testing.assert_array_equal(single.goals[0].particles, single._reference)  # the reset's shape, exactly
    np.testing.assert_array_equal(goals[0].image, single.goals[0].image)
    start = env.human_positions()
    for goal, (name, offset) in zip(goals, person_offsets()):
        assert goal.name == name
        np.testing.assert_allclose(goal.other_grippers, start + offset)
        assert aligned_distance(goal.particles, goals[0].particles) < 1e-9  # the stretched shape, moved
        np.testing.assert_allclose(np.linalg.norm(np.diff(goal.robot_grippers, axis=0)),
                                   np.linalg.norm(np.diff(goals[0].robot_grippers, axis=0)))  # moved rigidly
    assert len({g.image.tobytes() for g in goals}) == len(goals)
    # The set is fine enough: moving the robot to the goal whose hands are nearest the person's keeps the shape.
    single.close()
    env = gym.make("ClothHumanStretch-v0", goal_mode="set", obs_mode="state")
    u = env.unwrapped
    for seed in (3000, 3001):
        env.reset(seed=seed)
        for _ in range(80):
            hands = u.human_positions()
            goal = min(u.goals, key=lambda g: float(np.abs(g.other_grippers - hands).sum()))
            action = (goal.robot_grippers - u.robot_gripper_positions()).ravel() / u.max_step
            *_, info = env.step(np.clip(action, -1, 1).astype(np.float32))
        assert info["is_success"], (seed, info["within_tolerance_fraction"])
    env.close()

"""The dictionary servo as an SB3-style policy: direction recovery, predict(), goal modes,
evaluate_policy on a tiny test env, and the offline direction metric."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from how_policy.dictionary import VisualFeedbackDictionary, build_dictionary
from how_policy.policy import DictionaryServoPolicy, direction_accuracy

NDOF = 6
H = W = 8
MAX_STEP = 0.015


class ProjFeature:
    """Stand-in feature: fixed random linear projection of the centred image."""

    name = "proj_test"

    def __init__(self, dim: int = 64, seed: int = 0) -> None:
        self.dim, self.seed = dim, seed
        self.P = np.random.default_rng(seed).standard_normal((dim, H * W * 3)).astype(np.float32) / np.sqrt(H * W * 3)

    def __call__(self, image: np.ndarray) -> np.ndarray:
        return self.P @ (image.reshape(-1).astype(np.float32) / 255.0 - 0.5)

    def config(self) -> dict:
        return {"name": self.name, "dim": self.dim, "seed": self.seed}

    def fit(self, images):
        return self


_M = np.random.default_rng(123).standard_normal((H * W * 3, NDOF)) / np.sqrt(NDOF)


def render(r: np.ndarray) -> np.ndarray:
    """An "image" whose pixels encode the configuration linearly (until they saturate)."""
    return np.clip(np.rint(128.0 + 400.0 * (_M @ r)), 0, 255).astype(np.uint8).reshape(H, W, 3)


class PointEnv(gym.Env):
    """r in R^6 moved by action * MAX_STEP; reward -|r - r*|; the image shows r."""

    metadata = {"render_modes": []}

    def __init__(self, obs_mode: str = "rgb_goal", horizon: int = 40) -> None:
        img = gym.spaces.Box(0, 255, (H, W, 3), np.uint8)
        self.obs_mode = obs_mode
        self.observation_space = gym.spaces.Dict({"image": img, "goal_image": img}) if obs_mode == "rgb_goal" else img
        self.action_space = gym.spaces.Box(-1.0, 1.0, (NDOF,), np.float32)
        self.horizon = horizon

    def _obs(self):
        if self.obs_mode == "rgb_goal":
            return {"image": render(self.r), "goal_image": render(self.goal)}
        return render(self.r)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.r = self.np_random.uniform(-0.08, 0.08, NDOF)
        self.goal = self.np_random.uniform(-0.08, 0.08, NDOF)
        self.t = 0
        return self._obs(), {}

    def step(self, action):
        self.r = self.r + MAX_STEP * np.clip(np.asarray(action, np.float64), -1, 1)
        self.t += 1
        dist = float(np.linalg.norm(self.r - self.goal))
        return self._obs(), -dist, False, self.t >= self.horizon, {"is_success": dist < 0.01}


def env_dictionary(feat: ProjFeature, seed: int = 0, n_words: int = 80):
    rng = np.random.default_rng(seed)
    feats, confs = [], []
    for _ in range(6):
        r = rng.uniform(-0.08, 0.08, NDOF) + np.cumsum(rng.uniform(-1, 1, (30, NDOF)) * MAX_STEP, axis=0)
        feats.append(np.stack([feat(render(x)) for x in r]))
        confs.append(r)
    return build_dictionary(feats, confs, 400, n_words, 10.0, rng, feat.config())


@pytest.fixture(scope="module")
def feat():
    return ProjFeature()


@pytest.fixture(scope="module")
def vfd(feat):
    return env_dictionary(feat)


def linear_problem(seed: int, D: int = 300, noise: float = 0.002):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((D, NDOF)) / np.sqrt(NDOF)
    feats, confs = [], []
    for _ in range(6):
        r = np.cumsum(rng.standard_normal((40, NDOF)) * 0.02, axis=0)
        feats.append((r @ A.T + noise * rng.standard_normal((40, D))).astype(np.float32))
        confs.append(r)
    return rng, A, build_dictionary(feats, confs, 600, 120, 10.0, rng)


# ----------------------------------------------------------------------------- control law


def test_recovers_the_velocity_direction_on_a_linear_map():
    rng, A, vfd = linear_problem(0)
    pol = DictionaryServoPolicy(vfd, None, gain=1.0)
    cos = []
    for _ in range(12):
        r, r_goal = rng.uniform(-0.1, 0.1, (2, NDOF))
        v = pol.velocity((A @ r).astype(np.float32), (A @ r_goal).astype(np.float32))
        want = -(r - r_goal)
        cos.append(v @ want / np.linalg.norm(v) / np.linalg.norm(want))
    assert np.mean(cos) >= 0.95 and np.min(cos) > 0.8
    # magnitude: v ≈ -λ (r - r*) up to the L1 shrinkage
    ratio = np.linalg.norm(v) / np.linalg.norm(want)
    assert 0.6 < ratio < 1.1


def test_action_units_and_saturation():
    rng, A, vfd = linear_problem(1)
    pol = DictionaryServoPolicy(vfd, None, gain=1.0, max_step=0.015, control_rate=10.0)
    r_goal = np.zeros(NDOF)
    small = np.full(NDOF, 0.01)
    a = pol.predict_features((A @ small).astype(np.float32), (A @ r_goal).astype(np.float32))
    v = pol.velocity((A @ small).astype(np.float32), np.zeros(A.shape[0], np.float32))
    np.testing.assert_allclose(a, v / 10.0 / 0.015, rtol=1e-5, atol=1e-6)  # unsaturated
    big = pol.predict_features((A @ (100 * small)).astype(np.float32), (A @ r_goal).astype(np.float32))
    assert big.dtype == np.float32 and big.shape == (NDOF,)
    assert np.all(np.abs(big) <= 1.0) and np.isclose(np.abs(big).max(), 1.0)
    cos = big @ v / np.linalg.norm(big) / np.linalg.norm(v)
    assert cos > 0.999  # "scale" saturation keeps the direction
    clip = DictionaryServoPolicy(vfd, None, gain=1.0, saturation="clip")
    c = clip.predict_features((A @ (100 * small)).astype(np.float32), (A @ r_goal).astype(np.float32))
    assert np.all(np.abs(c) <= 1.0) and np.sum(np.abs(c) == 1.0) >= 2


def test_saturation_clip_clips_each_component_where_scale_keeps_the_direction():
    rng, A, vfd = linear_problem(1)
    r = np.array([0.3, -0.2, 0.05, 0.01, -0.4, 0.0])  # far from the goal r* = 0: a saturated action
    s, goal = (A @ r).astype(np.float32), np.zeros(A.shape[0], np.float32)
    kw = dict(gain=1.0, max_step=0.015, control_rate=10.0)
    scale = DictionaryServoPolicy(vfd, None, **kw)
    clip = DictionaryServoPolicy(vfd, None, saturation="clip", **kw)
    raw = scale.velocity(s, goal) / 10.0 / 0.015  # the action before saturation
    assert np.sum(np.abs(raw) > 1.0) >= 2 and np.sum(np.abs(raw) < 1.0) >= 2
    a_scale, a_clip = scale.predict_features(s, goal), clip.predict_features(s, goal)
    np.testing.assert_allclose(a_scale, raw / np.abs(raw).max(), rtol=1e-5, atol=1e-6)  # shrunk as a whole
    np.testing.assert_allclose(a_clip, np.clip(raw, -1.0, 1.0), rtol=1e-5, atol=1e-6)  # each component alone
    big = np.abs(raw) > 1.0
    np.testing.assert_array_equal(np.abs(a_clip[big]), 1.0)
    assert np.all(np.abs(a_clip[~big]) > np.abs(a_scale[~big]))  # clip leaves the small components as they were
    cos = a_clip @ raw / np.linalg.norm(a_clip) / np.linalg.norm(raw)
    assert cos < 0.99 < a_scale @ raw / np.linalg.norm(a_scale) / np.linalg.norm(raw)


def test_every_servo_states_its_capabilities(feat, vfd):
    class BackgroundFeature(ProjFeature):
        needs_background = True  # as a background-subtraction feature says

    plain = DictionaryServoPolicy(vfd, feat)
    assert (plain.needs_background, plain.needs_scene, plain.needs_configuration, plain.needs_cameras) == \
        (False, False, False, False)
    assert DictionaryServoPolicy(vfd, None).needs_background is False  # no feature
    assert DictionaryServoPolicy(vfd, BackgroundFeature()).needs_background is True
    kept = DictionaryServoPolicy(vfd, feat, keep_separation=True)
    assert kept.needs_configuration and not kept.needs_scene
    posed = DictionaryServoPolicy(vfd, feat, goal_mode="sequence", approach_error=0.6, pose_words=10)
    assert posed.needs_configuration and posed.needs_scene and not posed.needs_background
    with pytest.raises(ValueError, match="pose_words needs the robot's configuration"):
        posed._configuration(None, 1)
    with pytest.raises(ValueError, match="keep_separation needs the robot's configuration"):
        kept._configuration(None, 1)


def test_bad_inputs_raise_clear_errors():
    rng, A, vfd = linear_problem(2)
    pol = DictionaryServoPolicy(vfd, None)
    good = np.zeros(A.shape[0], np.float32)
    with pytest.raises(ValueError, match="NaN"):
        pol.predict_features(np.full(A.shape[0], np.nan, np.float32), good)
    with pytest.raises(ValueError, match="dimension"):
        pol.predict_features(np.zeros(A.shape[0] + 1, np.float32), None)
    with pytest.raises(ValueError, match="no goal"):
        pol.predict_features(good)
    with pytest.raises(ValueError, match="no feature"):
        pol.predict(np.zeros((H, W, 3), np.uint8))
    with pytest.raises(ValueError, match="goal_mode"):
        DictionaryServoPolicy(vfd, None, goal_mode="nearest")
    with pytest.raises(ValueError, match="single"):
        pol.set_goal_features(np.zeros((2, A.shape[0]), np.float32))


# ----------------------------------------------------------------------------- predict()


def test_predict_shapes_layouts_and_dict_observations(feat, vfd):
    pol = DictionaryServoPolicy(vfd, feat)
    r, goal = np.full(NDOF, 0.05), np.zeros(NDOF)
    img, gimg = render(r), render(goal)
    with pytest.raises(ValueError, match="no goal"):
        pol.predict(img)
    a_dict, state = pol.predict({"image": img, "goal_image": gimg})
    assert state is None and a_dict.shape == (NDOF,) and a_dict.dtype == np.float32
    assert a_dict @ (goal - r) > 0  # towards the goal
    pol.set_goals([gimg])
    a_img, _ = pol.predict(img)
    np.testing.assert_allclose(a_img, a_dict, atol=1e-6)
    with pytest.raises(ValueError, match=r"channel-last .* got shape \(3, 8, 8\); it looks channel-first"):
        pol.predict(np.transpose(img, (2, 0, 1)))
    batch = np.stack([img, render(-r), img])
    a_b, _ = pol.predict(batch, episode_start=np.ones(3, bool))
    assert a_b.shape == (3, NDOF) and a_b.dtype == np.float32
    # a batch codes its errors through other BLAS kernels (matrix-matrix, not matrix-vector): on an
    # AMD EPYC its actions differed from the single image's by 1.2e-6 (3e-6 relative), over atol 1e-6 alone
    np.testing.assert_allclose(a_b[0], a_img, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(a_b[2], a_img, rtol=1e-5, atol=1e-6)
    with pytest.raises(ValueError, match="it looks channel-first: pass np.moveaxis"):
        pol.predict(np.transpose(batch, (0, 3, 1, 2)))
    a_bd, _ = pol.predict({"image": batch, "goal_image": np.stack([gimg] * 3)})
    np.testing.assert_allclose(a_bd, a_b, atol=1e-6)
    with pytest.raises(ValueError, match="channel"):
        pol.predict(np.zeros((H, W, 4), np.uint8))
    for dtype in (np.float32, np.int64):
        with pytest.raises(ValueError, match=f"expected uint8 images .*, got dtype {np.dtype(dtype)}"):
            pol.predict(img.astype(dtype))
    with pytest.raises(ValueError, match="goal_image batch"):
        pol.predict({"image": batch, "goal_image": np.stack([gimg] * 2)})


def test_set_mode_servos_to_the_nearest_goal():
    rng, A, vfd = linear_problem(3)
    goals_r = np.array([[0.1] * NDOF, [-0.1] * NDOF, [0.1, -0.1, 0.1, -0.1, 0.1, -0.1]])
    pol = DictionaryServoPolicy(vfd, None, goal_mode="set")
    pol.set_goal_features((goals_r @ A.T).astype(np.float32))
    for target in range(3):
        r = goals_r[target] + 0.02 * rng.standard_normal(NDOF)
        a = pol.predict_features((A @ r).astype(np.float32), episode_start=[True])
        assert pol.active_goal(0) == target
        assert a @ (goals_r[target] - r) > 0


def test_set_choice_rows_chooses_the_goal_whose_top_rows_match(feat, vfd):
    goals = [render(np.full(NDOF, 0.1)), render(np.full(NDOF, -0.1))]
    image = goals[0].copy()
    image[:2] = goals[1][:2]  # the top quarter of goal 1, the rest of goal 0
    chosen = {}
    for rows in (None, 0.25):
        pol = DictionaryServoPolicy(vfd, feat, goal_mode="set", goal_images=goals, set_choice_rows=rows)
        pol.predict(image, episode_start=[True])
        chosen[rows] = pol.active_goal(0)
    assert chosen == {None: 0, 0.25: 1}
    with pytest.raises(ValueError, match="set_choice_rows chooses the goal from images"):
        pol.predict_features(feat(image), episode_start=[True])
    with pytest.raises(ValueError, match="set_choice_rows chooses among the goals of a set: it needs goal_mode='set', "
                                         "got goal_mode='sequence'"):
        DictionaryServoPolicy(vfd, feat, goal_mode="sequence", set_choice_rows=0.25)
    with pytest.raises(ValueError, match="set_choice_rows"):
        DictionaryServoPolicy(vfd, feat, goal_mode="set", set_choice_rows=1.5)


def test_sequence_mode_removes_reached_goals_and_resets_per_episode():
    rng, A, vfd = linear_problem(4)
    goals_r = np.array([[0.1] * NDOF, [-0.1] * NDOF, [0.0] * NDOF])
    pol = DictionaryServoPolicy(vfd, None, gain=3.0, goal_mode="sequence", reach_tol=0.1)
    pol.set_goal_features((goals_r @ A.T).astype(np.float32))
    r = np.zeros(NDOF) + 0.05
    s = lambda x: (A @ x).astype(np.float32)  # noqa: E731
    pol.predict_features(s(r)[None], episode_start=[True])
    assert pol.active_goal(0) == 0 and list(pol.remaining_goals(0)) == [0, 1, 2]
    # close to goal 0 (error far below 10% of the initial one): it is removed, goal 1 is next
    near0 = goals_r[0] + 0.001
    a = pol.predict_features(s(near0)[None])
    assert pol.reached_goals(0) == [0] and pol.active_goal(0) == 1
    assert list(pol.remaining_goals(0)) == [1, 2]
    assert a[0] @ (goals_r[1] - near0) > 0
    # a second env in the batch starts fresh while env 0 keeps its progress
    pol2 = DictionaryServoPolicy(vfd, None, goal_mode="sequence")
    pol2.set_goal_features((goals_r @ A.T).astype(np.float32))
    pol2.predict_features(np.stack([s(r), s(r)]), episode_start=[True, True])
    pol2.predict_features(np.stack([s(near0), s(r)]), episode_start=[False, False])
    assert pol2.reached_goals(0) == [0] and pol2.reached_goals(1) == []
    pol2.predict_features(np.stack([s(r), s(r)]), episode_start=[True, False])
    assert pol2.reached_goals(0) == [] and list(pol2.remaining_goals(0)) == [0, 1, 2]
    # closed loop on the linear system: all goals are visited in order
    pol.reset()
    x = r.copy()
    visited = []
    for t in range(120):
        a = pol.predict_features(s(x)[None], episode_start=[t == 0])[0]
        visited.append(pol.active_goal(0))
        x = x + MAX_STEP * a
    assert pol.reached_goals(0)[:2] == [0, 1]
    assert visited.index(1) > visited.index(0) and visited[-1] == 2
    assert np.linalg.norm(x - goals_r[2]) < 0.02


def test_sequence_costs_follow_argmin_of_cost_plus_relative_error():
    rng, A, vfd = linear_problem(5)
    goals_r = np.array([[0.1] * NDOF, [-0.1] * NDOF])
    s = lambda x: (A @ x).astype(np.float32)  # noqa: E731
    start = np.full(NDOF, -0.08)  # much closer to goal 1
    cheap_far = DictionaryServoPolicy(vfd, None, goal_mode="sequence", goal_costs=None)
    cheap_far.set_goal_features(np.stack([s(g) for g in goals_r]), costs=[0.0, 5.0])
    cheap_far.predict_features(s(start), episode_start=[True])
    assert cheap_far.active_goal(0) == 0  # cost dominates
    cheap_far.predict_features(s(np.full(NDOF, -0.095)))
    assert cheap_far.active_goal(0) == 0
    even = DictionaryServoPolicy(vfd, None, goal_mode="sequence")
    even.set_goal_features(np.stack([s(g) for g in goals_r]), costs=[0.0, 0.0])
    even.predict_features(s(start), episode_start=[True])
    even.predict_features(s(np.full(NDOF, -0.095)))  # relative error of goal 1 drops: it wins
    assert even.active_goal(0) == 1


# ----------------------------------------------------------------------------- SB3


def test_evaluate_policy_beats_zero_and_random_actions(feat, vfd):
    pol = DictionaryServoPolicy(vfd, feat, gain=3.0)
    venv = make_vec_env(lambda: PointEnv("rgb_goal"), n_envs=2, seed=0)
    mean_pol, _ = evaluate_policy(pol, venv, n_eval_episodes=4, deterministic=True)

    class Zero:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.zeros((obs["image"].shape[0], NDOF), np.float32), None

    class Random:
        rng = np.random.default_rng(0)

        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return self.rng.uniform(-1, 1, (obs["image"].shape[0], NDOF)).astype(np.float32), None

    venv.seed(0)
    mean_zero, _ = evaluate_policy(Zero(), venv, n_eval_episodes=4)
    venv.seed(0)
    mean_rand, _ = evaluate_policy(Random(), venv, n_eval_episodes=4)
    assert mean_pol > 0.5 * mean_zero and mean_pol > 0.5 * mean_rand  # rewards are negative
    # plain-image observations with goals given up front
    env = PointEnv("image")
    obs, _ = env.reset(seed=3)
    pol.set_goals(render(env.goal)[None])
    start = np.linalg.norm(env.r - env.goal)
    for t in range(40):
        a, _ = pol.predict(obs, episode_start=np.array([t == 0]))
        obs, *_ = env.step(a)
    assert np.linalg.norm(env.r - env.goal) < 0.2 * start


def test_direction_accuracy_metric(feat, vfd):
    pol = DictionaryServoPolicy(vfd, feat)
    rng = np.random.default_rng(7)
    feats, confs = [], []
    for _ in range(3):
        r = rng.uniform(-0.08, 0.08, NDOF) + np.cumsum(rng.uniform(-1, 1, (15, NDOF)) * MAX_STEP, axis=0)
        feats.append(np.stack([feat(render(x)) for x in r]))
        confs.append(r)
    acc = direction_accuracy(pol, feats, confs)
    assert acc > 0.9

    class Backwards:
        def velocity(self, f, g):
            return -pol.velocity(f, g)

    assert direction_accuracy(Backwards(), feats, confs) < 0.1
    with pytest.raises(ValueError, match="both"):
        direction_accuracy(pol, feats, confs, goal_features=[f[0] for f in feats])


def test_sequence_leaves_a_goal_it_has_converged_on_without_reaching_it():
    # Goal 0's feature has a part outside the span of the words (a goal image no configuration
    # reproduces exactly, like a rendered goal against the real cloth): its relative error stops
    # falling above reach_tol. Without the stall rule the servo stays on it for good; with it the
    # servo moves on to goal 1 and gets there.
    rng, A, vfd = linear_problem(6)
    s = lambda x: (A @ x).astype(np.float32)  # noqa: E731
    goals_r = np.array([[0.1] * NDOF, [-0.1] * NDOF])
    off = rng.standard_normal(A.shape[0])
    off -= A @ np.linalg.lstsq(A, off, rcond=None)[0]  # orthogonal to every A r
    g0 = s(goals_r[0]) + (0.5 * np.linalg.norm(s(goals_r[0])) / np.linalg.norm(off) * off).astype(np.float32)
    goals = np.stack([g0, s(goals_r[1])])

    def run(**kw):
        pol = DictionaryServoPolicy(vfd, None, gain=3.0, goal_mode="sequence", reach_tol=0.1, **kw)
        pol.set_goal_features(goals)
        x = np.zeros(NDOF)
        for t in range(100):
            x = x + MAX_STEP * pol.predict_features(s(x)[None], episode_start=[t == 0])[0]
        return pol, x

    stuck, x_stuck = run(stall_window=0)
    assert stuck.reached_goals(0) == [] and stuck.active_goal(0) == 0
    assert np.linalg.norm(x_stuck - goals_r[0]) < 0.05  # it did converge on goal 0's reachable part
    moved, x_moved = run(stall_window=5, stall_progress=0.05)
    assert moved.reached_goals(0)[0] == 0 and moved.active_goal(0) == 1
    assert np.linalg.norm(x_moved - goals_r[1]) < 0.02
    with pytest.raises(ValueError, match="stall_window"):
        DictionaryServoPolicy(vfd, None, stall_window=-1)
    with pytest.raises(ValueError, match="stall_progress"):
        DictionaryServoPolicy(vfd, None, stall_progress=1.5)


def test_hold_converged_stops_on_the_last_goal_once_converged_and_not_before():
    # One goal with a part outside the span of the words: the servo converges on its reachable part
    # without matching it. hold_converged then commands exactly zero for the rest of the episode,
    # only after the stall rule fired (it moved first), and a new episode moves again.
    rng, A, vfd = linear_problem(8)
    s = lambda x: (A @ x).astype(np.float32)  # noqa: E731
    off = rng.standard_normal(A.shape[0])
    off -= A @ np.linalg.lstsq(A, off, rcond=None)[0]
    target = np.full(NDOF, 0.1)
    goal = s(target) + (0.5 * np.linalg.norm(s(target)) / np.linalg.norm(off) * off).astype(np.float32)

    def run(hold: bool):
        pol = DictionaryServoPolicy(vfd, None, gain=3.0, goal_mode="sequence", hold_converged=hold)
        pol.set_goal_features(goal[None])
        x, actions = np.zeros(NDOF), []
        for t in range(60):
            a = pol.predict_features(s(x)[None], episode_start=[t == 0])[0]
            actions.append(a)
            x = x + MAX_STEP * a
        return pol, np.array(actions), x

    pol, held, x_held = run(True)
    _, free, _ = run(False)
    still = np.flatnonzero(np.all(held == 0, axis=1))
    # moved, then stopped for good
    assert still.size and still[0] > 5 and np.array_equal(still, np.arange(still[0], 60))
    assert np.linalg.norm(x_held - target) < 0.05  # it had converged
    assert np.array_equal(held[: still[0]], free[: still[0]]) and np.abs(free[still[0]:]).max() > 0
    again = pol.predict_features(s(np.zeros(NDOF))[None], episode_start=[True])[0]
    assert np.abs(again).max() > 0
    with pytest.raises(ValueError, match="hold_converged must be True or False, got 1"):
        DictionaryServoPolicy(vfd, None, hold_converged=1)


def test_final_approach_slows_down_below_approach_error_and_holds_once_the_error_rises():
    # One goal; the features are those of a path chosen by the test: toward the goal (the relative
    # error falls below approach_error), then away from it (the error rises). Before the approach
    # the action saturates; on it no component exceeds approach_speed; once the error has risen 3%
    # above its minimum the servo holds still for good; a new episode moves again at full speed.
    rng, A, vfd = linear_problem(9)
    s = lambda x: (A @ x).astype(np.float32)  # noqa: E731
    target = np.full(NDOF, 0.2)
    goal = s(target)
    path = [target * (1 - k / 10) for k in range(10, 1, -1)]  # rel 1.0 -> 0.2
    path += [target * (1 - 0.2 - 0.02 * k) for k in range(1, 6)]  # moving away again

    def run(**kw):
        pol = DictionaryServoPolicy(vfd, None, gain=20.0, goal_mode="sequence", **kw)
        pol.set_goal_features(goal[None])
        acts = np.array([pol.predict_features(s(x)[None], episode_start=[t == 0])[0] for t, x in enumerate(path)])
        return pol, acts

    free = run()[1]
    pol, acts = run(approach_error=0.45, approach_speed=0.25, approach_rise=0.03)
    rel = np.array([np.linalg.norm(s(x) - goal) for x in path]) / np.linalg.norm(s(path[0]) - goal)
    on = np.minimum.accumulate(rel) < 0.45  # on the approach from the first step below 0.45
    assert np.abs(free).max(axis=1).min() == pytest.approx(1.0)  # unslowed, every action saturates
    assert np.array_equal(acts[~on], free[~on])
    moving = on & (rel <= 1.03 * np.minimum.accumulate(rel))
    assert moving.sum() >= 3 and np.all(np.abs(acts[moving]).max(axis=1) == pytest.approx(0.25, rel=1e-6))
    rose = np.flatnonzero(on & (rel > 1.03 * np.minimum.accumulate(rel)))
    assert rose.size and np.all(acts[rose[0]:] == 0) and rose[0] < len(path) - 1
    again = pol.predict_features(s(path[0])[None], episode_start=[True])[0]
    assert np.array_equal(again, free[0])
    _, no_rise = run(approach_error=0.45, approach_speed=0.25, approach_rise=None)  # slowed, never holds
    assert np.all(np.abs(no_rise[on]).max(axis=1) == pytest.approx(0.25, rel=1e-6))
    with pytest.raises(ValueError, match="approach_error .* needs goal_mode='sequence', got goal_mode='single'"):
        DictionaryServoPolicy(vfd, None, approach_error=0.5)
    with pytest.raises(ValueError, match=r"approach_speed must be a number in \(0, 1\], got 0"):
        DictionaryServoPolicy(vfd, None, goal_mode="sequence", approach_error=0.5, approach_speed=0)
    with pytest.raises(ValueError, match=r"approach_rise must be a number in \[0, inf\) or None \(off\), got -0.1"):
        DictionaryServoPolicy(vfd, None, goal_mode="sequence", approach_error=0.5, approach_rise=-0.1)
    with pytest.raises(ValueError, match=r"approach_error must be a number in \(0, inf\) or None \(off\), got 'x'"):
        DictionaryServoPolicy(vfd, None, goal_mode="sequence", approach_error="x")


def test_a_goal_counts_as_converged_only_once_the_servo_has_slowed_down():
    from how_policy.goal_schedule import stalled
    from how_policy.settings import GoalSchedule

    _, _, vfd = linear_problem(7)
    plateau = [1.0, 0.9, 0.8, 0.8, 0.8, 0.8, 0.8, 0.8]  # no progress over the last 5 steps
    for stall_speed, speeds, expected in ((1.0, [1.0, 1.0], True), (0.5, [1.0, 0.9], False),
                                          (0.5, [1.0, 0.4], True)):
        assert stalled(GoalSchedule(stall_window=5, stall_speed=stall_speed), plateau, speeds) is expected
    schedule = GoalSchedule(stall_window=5)
    assert not stalled(schedule, [1.0, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4], [1.0, 0.1])  # progress
    assert not stalled(schedule, plateau[:5], [1.0, 0.1])  # fewer steps than the window
    assert not stalled(GoalSchedule(stall_window=0), plateau, [1.0, 0.1])  # the rule off
    with pytest.raises(ValueError, match="stall_speed"):
        DictionaryServoPolicy(vfd, None, stall_speed=0.0)


def test_a_flat_error_far_from_the_goal_is_not_convergence_with_stall_drop():
    from how_policy.goal_schedule import stalled
    from how_policy.settings import GoalSchedule

    _, _, vfd = linear_problem(7)
    flat = [1.0, 0.97, 0.95, 0.95, 0.95, 0.95, 0.95, 0.95]  # stopped falling, but hardly fell at all
    near = [1.0, 0.7, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]  # stopped falling after a fall of one half
    slowed = [1.0, 0.1]
    off = GoalSchedule(stall_window=5)
    assert stalled(off, flat, slowed) and stalled(off, near, slowed)
    on = GoalSchedule(stall_window=5, stall_drop=0.2)
    assert not stalled(on, flat, slowed)
    assert stalled(on, near, slowed)
    for bad in (-0.1, 1.0, "x"):
        with pytest.raises(ValueError, match=r"stall_drop must be a number in \[0, 1\)"):
            DictionaryServoPolicy(vfd, None, stall_drop=bad)


def test_keep_separation_holds_the_grippers_distance_and_keeps_their_mean_motion():
    # Two 3-D grippers 0.4 apart; the dictionary servo commands whatever the words give (here the
    # differential motion of a point servo in R^6, which changes the distance freely). With
    # keep_separation every step ends at the first step's distance (to the share lost when a
    # saturated action is scaled down, made up at the next step), the mean displacement of the two
    # grippers is the uncorrected one on an unsaturated step, and the configuration must come with
    # the observation.
    feat = ProjFeature()
    vfd = env_dictionary(feat)
    start = np.array([0.2, 0.0, 0.1, -0.2, 0.0, 0.1])
    goal = np.array([0.05, 0.1, 0.0, -0.1, -0.15, 0.05])  # 0.27 apart: the free servo closes up

    def run(keep: bool):
        pol = DictionaryServoPolicy(vfd, feat, gain=3.0, max_step=MAX_STEP, keep_separation=keep)
        r, acts, seps = start.copy(), [], []
        for t in range(30):
            obs = {"image": render(r), "goal_image": render(goal), "configuration": r.copy()}
            a, _ = pol.predict(obs, episode_start=[t == 0])
            acts.append(a)
            r = r + MAX_STEP * a.astype(np.float64)
            seps.append(np.linalg.norm(r[:3] - r[3:]))
        return np.array(acts), np.array(seps)

    free, free_seps = run(False)
    kept, kept_seps = run(True)
    assert np.abs(kept_seps - 0.4).max() < 1e-3 < 0.03 < np.ptp(free_seps)
    assert np.abs(kept).max() <= 1.0 and np.abs(kept).max() > 0.5
    from how_policy.shaping import keep_distance

    act = np.array([[0.3, -0.2, 0.1, -0.1, 0.2, 0.0]], np.float32)  # closes the grippers up
    out = keep_distance(act, start[None], np.array([0.4]), MAX_STEP, np.array([False]))[0].astype(np.float64)
    assert np.abs(out).max() < 1.0  # not rescaled: exact distance, the same mean motion
    moved = start + MAX_STEP * out
    assert np.linalg.norm(moved[:3] - moved[3:]) == pytest.approx(0.4, abs=1e-6)
    assert np.allclose(out[:3] + out[3:], act[0, :3] + act[0, 3:], atol=1e-6)
    held = keep_distance(act, start[None], np.array([0.4]), MAX_STEP, np.array([True]))  # holding: unchanged
    np.testing.assert_array_equal(held, act)
    pol = DictionaryServoPolicy(vfd, feat, max_step=MAX_STEP, keep_separation=True)
    with pytest.raises(ValueError, match="keep_separation needs the robot's configuration"):
        pol.predict({"image": render(start), "goal_image": render(goal)})
    with pytest.raises(ValueError, match=r"configuration: expected shape \(6,\) or \(1, 6\), got \(3,\)"):
        pol.predict({"image": render(start), "goal_image": render(goal), "configuration": start[:3]})
    with pytest.raises(ValueError, match="keep_separation must be True or False"):
        DictionaryServoPolicy(vfd, feat, keep_separation="yes")


def test_local_demos_code_the_final_goal_over_the_words_of_the_nearest_demonstrations():
    rng = np.random.default_rng(11)
    A = rng.standard_normal((300, NDOF)) / np.sqrt(NDOF)
    feats, confs = [], []
    for _ in range(6):
        r = np.cumsum(rng.standard_normal((40, NDOF)) * 0.02, axis=0)
        feats.append((r @ A.T).astype(np.float32))
        confs.append(r)
    vfd = build_dictionary(feats, confs, 600, 120, 10.0, rng, local_stride=2)
    s = lambda x: (A @ x).astype(np.float32)  # noqa: E731
    goals_r = np.stack([np.full(NDOF, 0.1), confs[3][-1] + 0.01])
    goals = np.stack([s(g) for g in goals_r])
    pol = DictionaryServoPolicy(vfd, None, gain=1.0, goal_mode="sequence", reach_tol=0.1, local_demos=2)
    plain = DictionaryServoPolicy(vfd, None, gain=1.0, goal_mode="sequence", reach_tol=0.1)
    ds, dr = vfd.local_words(goals[1], 2)
    assert ds.shape[0] < vfd.local_delta_s.shape[0]
    only_local = DictionaryServoPolicy(VisualFeedbackDictionary(ds, dr), None, gain=1.0)
    for p in (pol, plain):
        p.set_goal_features(goals)
    only_local.set_goal_features(goals[1:])
    # on the first goal (not the last of the sequence) the N words code the error
    r = np.zeros(NDOF)
    a, b = (p.predict_features(s(r)[None], episode_start=[True])[0] for p in (pol, plain))
    assert pol.active_goal(0) == 0
    np.testing.assert_array_equal(a, b)
    # on the last goal the goal-local words of the two demonstrations that end nearest it do
    near0 = goals_r[0] + 0.001
    for p in (pol, plain):
        p.predict_features(s(near0)[None])
    assert pol.active_goal(0) == 1 and plain.active_goal(0) == 1
    x = goals_r[1] + 0.04 * rng.standard_normal(NDOF)
    a, b = (p.predict_features(s(x)[None])[0] for p in (pol, plain))
    c = only_local.predict_features(s(x)[None], episode_start=[True])[0]
    np.testing.assert_allclose(a, c, atol=1e-6)
    assert np.abs(a - b).max() > 1e-3
    # velocity() takes each goal as final
    np.testing.assert_allclose(pol.velocity(s(x), goals[1]), only_local.velocity(s(x), goals[1]), atol=1e-6)
    # closed loop: the sequence is followed and the last goal reached
    pol.reset()
    x = np.zeros(NDOF)
    for t in range(150):
        x = x + MAX_STEP * pol.predict_features(s(x)[None], episode_start=[t == 0])[0]
    assert pol.reached_goals(0)[:1] == [0] and np.linalg.norm(x - goals_r[1]) < 0.02
    with pytest.raises(ValueError, match="needs a dictionary with goal-local words; build it with local_stride"):
        DictionaryServoPolicy(build_dictionary(feats, confs, 100, 20, 10.0, rng), None, local_demos=2)
    with pytest.raises(ValueError, match=r"local_demos must be None or an integer in \[1, 6\]"):
        DictionaryServoPolicy(vfd, None, local_demos=7)  # more than the dictionary's demonstrations
    for bad in (0, 2.5, True):
        with pytest.raises(ValueError, match=r"local_demos must be None or an integer >= 1, got"):
            DictionaryServoPolicy(vfd, None, local_demos=bad)


def test_predict_names_the_image_size_the_dictionary_was_built_from():
    feat = ProjFeature()
    vfd = env_dictionary(feat)
    sized = VisualFeedbackDictionary(vfd.delta_s, vfd.delta_r, vfd.feature_config,
                                     meta={"observation": {"camera": "main", "image_size": [H, W]}})
    pol = DictionaryServoPolicy(sized, feat)
    img = render(np.zeros(NDOF))
    pol.predict({"image": img, "goal_image": img})  # the size it was built from
    small = np.ascontiguousarray(img[: H // 2, : W // 2])
    with pytest.raises(ValueError, match=rf"built from {H}x{W} images \(height x width\), got {H // 2}x{W // 2}; "
                                         rf"make the env with image_size=\({H}, {W}\)"):
        pol.predict({"image": small, "goal_image": small})

"""Classical baselines: interaction-matrix servo and Broyden (model-free) servo."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from how_policy.baselines import (
    BroydenServo,
    InteractionMatrixServo,
    broyden_update,
    fit_interaction_matrix,
    word_projection,
)
from how_policy.dictionary import build_dictionary

NDOF = 6
MAX_STEP = 0.015


def linear_words(seed: int, D: int = 200, n: int = 150, noise: float = 0.01):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((D, NDOF)) / np.sqrt(NDOF)
    dr = rng.standard_normal((n, NDOF)) * 0.1
    ds = dr @ A.T + noise * rng.standard_normal((n, D))
    return rng, A, ds, dr


def cosines(ctrl, A, rng, n=12):
    out = []
    for _ in range(n):
        r, r_goal = rng.uniform(-0.1, 0.1, (2, NDOF))
        v = ctrl.velocity((A @ r).astype(np.float32), (A @ r_goal).astype(np.float32))
        want = r_goal - r
        out.append(v @ want / np.linalg.norm(v) / np.linalg.norm(want))
    return np.array(out)


def test_interaction_matrix_servo_recovers_direction():
    rng, A, ds, dr = linear_words(0)
    L = fit_interaction_matrix(ds, dr)
    assert np.linalg.norm(L - A) < 0.05 * np.linalg.norm(A)
    full = InteractionMatrixServo((ds, dr), None, gain=1.0)
    assert np.mean(cosines(full, A, rng)) >= 0.95
    proj = InteractionMatrixServo((ds, dr), None, gain=1.0, n_components=12)
    c = cosines(proj, A, rng)
    assert np.mean(c) >= 0.95 and proj.interaction_matrix.shape == (12, NDOF)
    # magnitude: v ≈ -λ (r - r*) for an exact model
    r = np.full(NDOF, 0.05)
    v = full.velocity((A @ r).astype(np.float32), np.zeros(A.shape[0], np.float32))
    np.testing.assert_allclose(v, -r, rtol=0.05, atol=2e-3)


def test_interaction_matrix_servo_from_a_dictionary_and_bad_input():
    rng = np.random.default_rng(1)
    A = rng.standard_normal((80, NDOF))
    feats, confs = [], []
    for _ in range(4):
        r = np.cumsum(rng.standard_normal((25, NDOF)) * 0.02, axis=0)
        feats.append((r @ A.T).astype(np.float32))
        confs.append(r)
    vfd = build_dictionary(feats, confs, 200, 50, 10.0, rng, {"name": "lin"})
    servo = InteractionMatrixServo(vfd, None)
    np.testing.assert_allclose(servo.interaction_matrix, A, rtol=1e-3, atol=1e-3)

    class Other:
        name = "other"

        def config(self):
            return {"name": "other"}

    with pytest.raises(ValueError, match="does not match"):
        InteractionMatrixServo(vfd, Other())
    with pytest.raises(ValueError, match="excite"):
        InteractionMatrixServo((np.ones((10, 5)), np.c_[np.ones((10, 1)), np.zeros((10, 5))]))
    with pytest.raises(ValueError, match="dimension"):
        servo.predict_features(np.zeros(81, np.float32), np.zeros(81, np.float32))
    with pytest.raises(ValueError, match="InteractionMatrixServo takes no argument 'ridge'"):
        InteractionMatrixServo(vfd, None, ridge=0.1)  # the fit is plain least squares
    with pytest.raises(ValueError, match="BroydenServo takes no argument 'min_step'"):
        BroydenServo(vfd, None, min_step=1e-6)  # a constant, MIN_CORRECTION_STEP


def test_the_classical_servos_state_their_capabilities():
    rng, A, ds, dr = linear_words(5)
    for cls in (InteractionMatrixServo, BroydenServo):
        plain = cls((ds, dr), None)
        assert (plain.needs_background, plain.needs_scene, plain.needs_configuration, plain.needs_cameras) == \
            (False, False, False, False)
        assert cls((ds, dr), None, keep_separation=True).needs_configuration


def test_broyden_update_reduces_jacobian_error():
    rng = np.random.default_rng(2)
    A = rng.standard_normal((20, NDOF))
    J = A + 0.5 * rng.standard_normal(A.shape)
    errors = [np.linalg.norm(J - A)]
    for _ in range(60):
        dr = rng.standard_normal(NDOF) * 0.01
        J = broyden_update(J, A @ dr, dr, gamma=0.5)
        errors.append(np.linalg.norm(J - A))
    assert np.all(np.diff(errors) <= 1e-12)  # never worse on a linear system
    assert errors[-1] < 0.05 * errors[0]
    np.testing.assert_array_equal(broyden_update(J, np.ones(20), np.zeros(NDOF), 0.5), J)


def test_broyden_servo_adapts_online_and_resets_per_episode():
    rng, A, ds, dr = linear_words(3, noise=0.0)
    B = A.copy()
    B[:, 0] *= -0.3  # the plant differs from the recorded model in one direction
    J_wrong = A + 0.3 * rng.standard_normal(A.shape)
    servo = BroydenServo(None, None, jacobian=J_wrong, gain=3.0, gamma=0.5)
    assert servo.projection is None
    goal = np.zeros(NDOF)
    x = rng.uniform(-0.1, 0.1, NDOF)
    err0 = np.linalg.norm(J_wrong - B)
    for t in range(80):
        a = servo.predict_features((B @ x).astype(np.float32), (B @ goal).astype(np.float32), episode_start=[t == 0])
        x = x + MAX_STEP * a
    assert np.linalg.norm(x - goal) < 0.01
    assert np.linalg.norm(servo.jacobian(0) - B) < err0  # learnt from the executed steps
    servo.predict_features((B @ x).astype(np.float32)[None], (B @ goal).astype(np.float32)[None], episode_start=[True])
    np.testing.assert_array_equal(servo.jacobian(0), servo.jacobian0)
    # without adaptation the wrong model only reaches the goal slowly, or not at all
    fixed = InteractionMatrixServo(None, None, jacobian=J_wrong, gain=3.0)
    y = x0 = rng.uniform(-0.1, 0.1, NDOF)
    for _ in range(80):
        y = y + MAX_STEP * fixed.predict_features((B @ y).astype(np.float32), (B @ goal).astype(np.float32))
    assert np.linalg.norm(y - goal) > 0.01 * np.linalg.norm(x0 - goal)


def test_broyden_servo_with_projection_and_goal_set():
    rng, A, ds, dr = linear_words(4, D=300)
    servo = BroydenServo((ds, dr), None, n_components=16, goal_mode="set")
    assert servo.projection.shape == (16, 300)
    P = word_projection(ds, 16)
    np.testing.assert_allclose(np.abs(P @ servo.projection.T), np.eye(16), atol=1e-8)
    assert np.mean(cosines(servo, A, rng)) >= 0.95
    goals = np.array([[0.1] * NDOF, [-0.1] * NDOF])
    servo.set_goal_features((goals @ A.T).astype(np.float32))
    x = np.full(NDOF, -0.07)
    for t in range(60):
        a = servo.predict_features((A @ x).astype(np.float32), episode_start=[t == 0])
        x = x + MAX_STEP * a
    assert servo.active_goal(0) == 1 and np.linalg.norm(x - goals[1]) < 0.01


_M = np.random.default_rng(9).standard_normal((8 * 8 * 3, NDOF)) / np.sqrt(NDOF)


def render(r: np.ndarray) -> np.ndarray:
    return np.clip(np.rint(128.0 + 400.0 * (_M @ r)), 0, 255).astype(np.uint8).reshape(8, 8, 3)


class PixelFeature:
    """Stand-in feature: the centred pixels."""

    name = "pixels_test"

    def __call__(self, image):
        return image.reshape(-1).astype(np.float32) / 255.0 - 0.5

    def config(self):
        return {"name": self.name}

    def fit(self, images):
        return self


class PointEnv(gym.Env):
    """r in R^6 moved by action * MAX_STEP; reward -|r - r*|; dict obs with the goal image."""

    def __init__(self):
        img = gym.spaces.Box(0, 255, (8, 8, 3), np.uint8)
        self.observation_space = gym.spaces.Dict({"image": img, "goal_image": img})
        self.action_space = gym.spaces.Box(-1.0, 1.0, (NDOF,), np.float32)

    def _obs(self):
        return {"image": render(self.r), "goal_image": render(self.goal)}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.r, self.goal = self.np_random.uniform(-0.08, 0.08, (2, NDOF))
        self.t = 0
        return self._obs(), {}

    def step(self, action):
        self.r = self.r + MAX_STEP * np.clip(action, -1, 1)
        self.t += 1
        return self._obs(), -float(np.linalg.norm(self.r - self.goal)), False, self.t >= 40, {}


def test_baselines_run_under_evaluate_policy():
    feat = PixelFeature()
    rng = np.random.default_rng(1)
    feats, confs = [], []
    for _ in range(6):
        r = rng.uniform(-0.08, 0.08, NDOF) + np.cumsum(rng.uniform(-1, 1, (30, NDOF)) * MAX_STEP, axis=0)
        feats.append(np.stack([feat(render(x)) for x in r]))
        confs.append(r)
    vfd = build_dictionary(feats, confs, 300, 60, 10.0, rng, feat.config())
    venv = make_vec_env(PointEnv, n_envs=2, seed=1)
    im = InteractionMatrixServo(vfd, feat, gain=3.0)
    br = BroydenServo(vfd, feat, gain=3.0, n_components=8)
    venv.seed(1)
    m_im, _ = evaluate_policy(im, venv, n_eval_episodes=4)
    venv.seed(1)
    m_br, _ = evaluate_policy(br, venv, n_eval_episodes=4)

    class Zero:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.zeros((obs["image"].shape[0], NDOF), np.float32), None

    venv.seed(1)
    m_zero, _ = evaluate_policy(Zero(), venv, n_eval_episodes=4)
    assert m_im > 0.5 * m_zero and m_br > 0.5 * m_zero

"""The hand-meeting servo: skin pixels, fingertips, two-view triangulation and the step toward the hands."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from how_policy.meeting import HandMeetingServo, hand_tips, skin_mask, triangulate
from how_policy.settings import MeetingSettings

TABLE, SKIN, CLOTH, RED_CLOTH = (229, 211, 186), (255, 205, 164), (44, 104, 222), (220, 70, 50)


def _scene() -> np.ndarray:
    image = np.full((64, 64, 3), TABLE, np.uint8)
    image[30:50, 10:32] = CLOTH
    image[30:50, 32:54] = RED_CLOTH  # red above green above blue, but far more saturated than skin
    image[5:20, 12:18] = SKIN   # the left hand: its lowest rows 17-19
    image[8:25, 44:50] = SKIN   # the right hand: its lowest rows 22-24
    return image


def test_skin_mask_keeps_the_hands_and_drops_the_table_and_the_cloths() -> None:
    image = _scene()
    expected = np.zeros(image.shape[:2], bool)
    expected[5:20, 12:18] = expected[8:25, 44:50] = True
    np.testing.assert_array_equal(skin_mask(image), expected)


def test_hand_tips_are_each_hands_lowest_rows_left_to_right() -> None:
    tips = hand_tips(_scene(), n_hands=2, band=2)
    np.testing.assert_allclose(tips, [[14.5, 18.0], [46.5, 23.0]])
    assert hand_tips(np.full((64, 64, 3), TABLE, np.uint8)) is None  # no hands in view


def _camera(position, target) -> np.ndarray:
    z = np.asarray(target, float) - position
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    rotation = np.stack([x, np.cross(z, x), z])  # rows: the camera's axes in the world (OpenCV: z forward)
    k = np.array([[150.0, 0, 64], [0, 150.0, 64], [0, 0, 1]])
    return k @ np.column_stack([rotation, -rotation @ position])


def test_triangulate_recovers_points_seen_by_two_cameras() -> None:
    cams = [_camera(np.array([0.0, -0.7, 0.9]), [0, 0, 0.2]), _camera(np.array([0.3, 0.0, 1.4]), [0, 0, 0.2])]
    points = np.array([[-0.2, 0.1, 0.3], [0.2, 0.05, 0.35]])
    pixels = []
    for p in cams:
        h = p @ np.column_stack([points, np.ones(2)]).T
        pixels.append((h[:2] / h[2]).T)
    np.testing.assert_allclose(triangulate(cams, pixels), points, atol=1e-6)
    with pytest.raises(ValueError, match="two views"):
        triangulate(cams[:1], pixels[:1])


def test_the_servo_steps_toward_the_hands_past_them_by_reach(monkeypatch) -> None:
    servo = HandMeetingServo(views=("a", "b"), max_step=0.02, control_rate=10.0, gain=10.0, reach=0.02, drop=0.0)
    servo.set_cameras([np.eye(3, 4), np.eye(3, 4)])
    hands = np.array([[-0.2, 0.1, 0.3], [0.2, 0.1, 0.3]])
    monkeypatch.setattr(servo, "locate_hands", lambda obs: hands)
    obs = {"a": None, "b": None, "configuration": np.array([-0.2, 0.0, 0.3, 0.2, 0.095, 0.3])}
    action, _ = servo.predict(obs, episode_start=np.array([True]))
    # gripper 0 is 0.12 m short along +y (saturated to 1), gripper 1 0.025 m: scaled by the larger step
    np.testing.assert_allclose(action, [0, 1, 0, 0, 0.025 / 0.12, 0], atol=1e-6)
    assert action.dtype == np.float32


def test_the_servo_states_its_capabilities_and_has_no_smoothing_setting() -> None:
    servo = HandMeetingServo(views=("a", "b"), max_step=0.02, control_rate=10.0)
    assert (servo.needs_background, servo.needs_scene, servo.needs_configuration, servo.needs_cameras) == \
        (False, False, True, True)
    assert HandMeetingServo.needs_cameras is True  # class attributes: known before a servo is built
    with pytest.raises(ValueError, match="has no setting 'smoothing'"):
        HandMeetingServo(views=("a", "b"), max_step=0.02, control_rate=10.0, smoothing=0.3)


def test_a_lead_follows_the_hands_smoothed_velocity(monkeypatch) -> None:
    from how_policy.meeting import VELOCITY_SMOOTHING

    servo = HandMeetingServo(views=("a", "b"), max_step=0.02, control_rate=10.0, gain=1.0, reach=0.0, drop=0.0,
                             lead=0.5)
    servo.set_cameras([np.eye(3, 4), np.eye(3, 4)])
    hands = [np.array([[-0.2, 0.1, 0.3], [0.2, 0.1, 0.3]])]
    monkeypatch.setattr(servo, "locate_hands", lambda obs: hands[0])
    r = np.array([-0.2, 0.0, 0.3, 0.2, 0.0, 0.3])
    servo.predict({"a": None, "b": None, "configuration": r}, episode_start=np.array([True]))
    hands[0] = hands[0] + [0.0, 0.001, 0.0]  # 1 mm a step: 0.01 m/s
    action, _ = servo.predict({"a": None, "b": None, "configuration": r})
    np.testing.assert_allclose(servo.velocity, [[0, VELOCITY_SMOOTHING * 0.01, 0]] * 2, atol=1e-12)
    # v = gain (hands + lead * velocity - r): 0.101 + 0.5 * 0.005 = 0.1035 m/s along y, 0.5175 of a step
    np.testing.assert_allclose(action.reshape(2, 3)[:, 1], [0.5175, 0.5175], rtol=1e-6)


def test_the_servo_holds_still_without_hands_and_names_bad_input() -> None:
    servo = HandMeetingServo(views=("a", "b"), max_step=0.02, control_rate=10.0)
    with pytest.raises(ValueError, match="set_cameras"):
        servo.predict({"a": _scene(), "b": _scene(), "configuration": np.zeros(6)})
    servo.set_cameras([np.eye(3, 4), np.eye(3, 4)])
    empty = np.full((64, 64, 3), TABLE, np.uint8)
    action, _ = servo.predict({"a": empty, "b": empty, "configuration": np.zeros(6)})
    np.testing.assert_array_equal(action, np.zeros(6, np.float32))
    with pytest.raises(ValueError, match="configuration"):
        servo.predict({"a": empty, "b": empty})
    with pytest.raises(ValueError, match="configuration"):
        servo.predict({"a": empty, "b": empty, "configuration": np.zeros(5)})
    with pytest.raises(ValueError, match="reach"):
        MeetingSettings.from_values(reach="far")
    with pytest.raises(ValueError, match="has no setting 'gian'"):
        HandMeetingServo(views=("a", "b"), max_step=0.02, control_rate=10.0, gian=3)
    for views in (("a", "a"), "ab"):
        with pytest.raises(ValueError, match="two distinct"):
            HandMeetingServo(views=views, max_step=0.02, control_rate=10.0)


def test_the_located_hands_lie_at_the_persons_fingertips_in_the_env() -> None:
    from cloth_eval.envs import make_env
    from cloth_eval.policies import make_policy

    env = make_env("ClothHumanFold-v0", obs_mode="rgb", cameras=("main", "top"), episode_context=True)
    try:
        policy = make_policy("meet", env)
        obs, info = env.reset(seed=2002)
        policy.predict(obs, episode_start=np.array([True]))  # the cameras' calibration, from the context
        for _ in range(15):
            obs, *_ = env.step(np.zeros(6, np.float32))
        found = policy.servo.locate_hands(obs)
        hands = env.unwrapped.human_positions()
        # the fingertips: about 1.4 cm toward the robot and 0.7 cm above each hand's grasp point
        np.testing.assert_allclose(found - hands, [[0, -0.014, 0.007]] * 2, atol=0.006)
    finally:
        env.close()


def test_cv2_is_seeded_so_the_hand_split_repeats() -> None:
    rng = np.random.default_rng(0)
    image = _scene()
    image[rng.integers(0, 64, 40), rng.integers(0, 64, 40)] = SKIN  # scattered skin-coloured noise
    first = hand_tips(image)
    cv2.setRNGSeed(123)
    np.testing.assert_array_equal(hand_tips(image), first)

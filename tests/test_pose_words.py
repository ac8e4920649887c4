"""Pose words (how_policy.pose_words): goal images moved on the table plane, the pose error coded over
them, and the servo's final approach that uses it."""

from __future__ import annotations

import numpy as np
import pytest

from how_policy.dictionary import build_dictionary
from how_policy.features import make_feature
from how_policy.policy import DictionaryServoPolicy
from how_policy.pose_words import gripper_error, make_pose_words, table_points, warp_on_table

SIZE = 128
# a camera looking straight down: 1 cm of table is 1 pixel, the table origin at the image centre
HOMOGRAPHY = np.array([[100.0, 0.0, 63.5], [0.0, -100.0, 63.5], [0.0, 0.0, 1.0]])
BACKGROUND = np.full((SIZE, SIZE, 3), (90, 110, 90), np.uint8)


def scene(x: float, y: float, half: tuple[float, float] = (0.25, 0.15)) -> tuple[np.ndarray, np.ndarray]:
    """An image of a striped rectangular cloth centred at table point (x, y) (metres), and its mask."""
    cols, rows = np.meshgrid(np.arange(SIZE), np.arange(SIZE))
    tx, ty = table_points(HOMOGRAPHY, np.column_stack([cols.ravel(), rows.ravel()])).T
    tx, ty = tx.reshape(SIZE, SIZE), ty.reshape(SIZE, SIZE)
    mask = (np.abs(tx - x) <= half[0]) & (np.abs(ty - y) <= half[1])
    stripes = (np.floor((tx - x) / 0.04) % 2).astype(bool)  # stripes move with the cloth
    image = BACKGROUND.copy()
    image[mask & stripes] = (220, 60, 40)
    image[mask & ~stripes] = (170, 40, 30)
    return image, mask


def test_warp_on_table_moves_the_foreground_by_the_motion_and_uncovers_the_background():
    image, mask = scene(0.0, 0.0)
    moved = warp_on_table(image, mask, BACKGROUND, HOMOGRAPHY, (0.05, 0.0), 0.0, (0.0, 0.0))
    np.testing.assert_array_equal(moved, scene(0.05, 0.0)[0])  # 5 cm right = 5 pixels right
    up = warp_on_table(image, mask, BACKGROUND, HOMOGRAPHY, (0.0, 0.03), 0.0, (0.0, 0.0))
    rows = np.flatnonzero((up != BACKGROUND).any(axis=2).any(axis=1))
    rows0 = np.flatnonzero(mask.any(axis=1))
    assert rows[0] == rows0[0] - 3 and rows[-1] == rows0[-1] - 3  # +y on the table is up in this image
    turned = warp_on_table(image, mask, BACKGROUND, HOMOGRAPHY, (0.0, 0.0), np.pi / 2, (0.0, 0.0))
    fg = (turned != BACKGROUND).any(axis=2)
    assert np.ptp(np.flatnonzero(fg.any(axis=0))) == np.ptp(np.flatnonzero(mask.any(axis=1)))  # width <-> height
    assert np.ptp(np.flatnonzero(fg.any(axis=1))) == np.ptp(np.flatnonzero(mask.any(axis=0)))
    with pytest.raises(ValueError, match="mask .* must have the image's height and width"):
        warp_on_table(image, mask[:10], BACKGROUND, HOMOGRAPHY, (0, 0), 0.0, (0, 0))
    with pytest.raises(ValueError, match="table_homography is singular"):
        warp_on_table(image, mask, BACKGROUND, np.zeros((3, 3)), (0, 0), 0.0, (0, 0))
    with pytest.raises(ValueError, match="background .* and image .* differ in size"):
        warp_on_table(image, mask, BACKGROUND[:64], HOMOGRAPHY, (0, 0), 0.0, (0, 0))


def test_gripper_error_is_the_grippers_share_of_the_rigid_motion():
    r = np.array([[0.1, 0.3, 0.05], [-0.2, 0.1, 0.05]])
    center = np.array([0.02, -0.01])
    np.testing.assert_allclose(gripper_error((0.01, -0.02, 0.0), center, r), [[0.01, -0.02, 0], [0.01, -0.02, 0]])
    turn = 0.1
    rot = np.array([[np.cos(turn), -np.sin(turn)], [np.sin(turn), np.cos(turn)]])
    expected = (r[:, :2] - center) @ rot.T + center - r[:, :2]
    np.testing.assert_allclose(gripper_error((0.0, 0.0, turn), center, r.ravel())[:, :2], expected, atol=1e-12)
    assert np.all(gripper_error((0.03, 0.01, 0.2), center, r)[:, 2] == 0)


@pytest.fixture(scope="module")
def feature():
    feat = make_feature("how+hog")
    feat.set_background(BACKGROUND)
    return feat


@pytest.fixture(scope="module")
def words(feature):
    return make_pose_words(feature, scene(0.0, 0.0)[0], BACKGROUND, HOMOGRAPHY, n_words=60, max_shift=0.06,
                           max_turn=0.15, seed=0)


def test_pose_words_estimate_the_shift_of_a_cloth_drawn_elsewhere(feature, words):
    from how_policy.sparse import SparseCoder

    assert words.delta_s.shape == (60, feature.dim((SIZE, SIZE, 3))) and words.poses.shape == (60, 3)
    assert np.abs(words.poses[:, :2]).max() <= 0.06 and np.abs(words.poses[:, 2]).max() <= 0.15
    np.testing.assert_allclose(words.center, [0.0, 0.0], atol=0.006)  # the mask's centre on the table
    coder = SparseCoder(words.delta_s, words.poses, rho=0.1, max_atoms=32)
    goal = feature(scene(0.0, 0.0)[0])
    for true in ((0.03, 0.0), (0.0, -0.03), (-0.02, 0.02)):
        # the cloth drawn at the shifted place (not warped): the estimate points the right way
        est = coder.decode((feature(scene(*true)[0]) - goal)[None].astype(np.float64))[0]
        cos = est[:2] @ np.array(true) / (np.linalg.norm(est[:2]) * np.linalg.norm(true))
        assert cos > 0.9, (true, est)
        assert 0.4 < np.linalg.norm(est[:2]) / np.linalg.norm(true) < 1.6, (true, est)
    again = make_pose_words(feature, scene(0.0, 0.0)[0], BACKGROUND, HOMOGRAPHY, n_words=60, seed=0)
    np.testing.assert_array_equal(again.delta_s, words.delta_s)  # seeded


def test_pose_words_refuse_bad_settings(feature):
    image = scene(0.0, 0.0)[0]
    for bad in (1, 2.5, True):
        with pytest.raises(ValueError, match="n_words must be an integer >= 2"):
            make_pose_words(feature, image, BACKGROUND, HOMOGRAPHY, n_words=bad)
    with pytest.raises(ValueError, match=r"max_shift must be a number in \(0, 0.5\]"):
        make_pose_words(feature, image, BACKGROUND, HOMOGRAPHY, max_shift=0)
    with pytest.raises(ValueError, match="has no foreground pixels"):
        make_pose_words(feature, BACKGROUND, BACKGROUND, HOMOGRAPHY)
    with pytest.raises(ValueError, match=r"goal_image must have dtype uint8 \(RGB, 0-255\), got float32"):
        make_pose_words(feature, image.astype(np.float32), BACKGROUND, HOMOGRAPHY)


def _servo_dictionary(feature):
    """A small dictionary of rectangles dragged about (the grippers' r: two points of the cloth's edge)."""
    rng = np.random.default_rng(3)
    feats, confs = [], []
    for _ in range(4):
        xy = rng.uniform(-0.05, 0.05, 2) + np.cumsum(rng.uniform(-0.01, 0.01, (12, 2)), axis=0)
        feats.append(np.stack([feature(scene(*p)[0]) for p in xy]))
        confs.append(np.column_stack([xy[:, 0] - 0.2, xy[:, 1] + 0.15, np.zeros(12),
                                      xy[:, 0] + 0.2, xy[:, 1] + 0.15, np.zeros(12)]))
    return build_dictionary(feats, confs, 100, 20, 10.0, rng, feature.config())


def test_the_final_approach_moves_the_grippers_by_the_pose_words_estimate(feature):
    vfd = _servo_dictionary(feature)
    kw = dict(gain=4.0, goal_mode="sequence", approach_error=0.9, approach_speed=1.0, approach_rise=None)
    pol = DictionaryServoPolicy(vfd, feature, pose_words=60, **kw)
    pol.set_goals([scene(0.0, 0.0)[0]])
    pol.set_scene(BACKGROUND, HOMOGRAPHY)
    at = np.array([[0.0 - 0.2 + 0.03, 0.15, 0.02], [0.2 + 0.03, 0.15, 0.02]])  # the cloth 3 cm right, edge 2 cm up
    image = scene(0.03, 0.0)[0]
    pol.predict({"image": scene(0.08, 0.0)[0], "configuration": at.ravel()}, episode_start=np.array([True]))
    assert pol.episode_state(0).progress.approach_min == 1.0
    act = pol.predict({"image": image, "configuration": at.ravel()})[0].reshape(2, 3)
    assert pol.episode_state(0).progress.approach_min < 0.9  # on the final approach
    assert np.all(act[:, 0] < 0) and np.abs(act[:, 1]).max() < 0.5 * np.abs(act[:, 0]).min()  # back to the left
    assert np.all(act[:, 2] <= 0)  # never up on the final approach
    # without the scene, the configuration or approach_error: named errors
    bare = DictionaryServoPolicy(vfd, feature, pose_words=60, **kw)
    bare.set_goals([scene(0.0, 0.0)[0]])
    with pytest.raises(ValueError, match="pose_words needs the robot's configuration"):
        bare.predict(image)
    with pytest.raises(ValueError, match=r"pose_words needs the scene: call set_scene"):
        for t, im in enumerate((scene(0.08, 0.0)[0], image)):
            bare.predict({"image": im, "configuration": at.ravel()}, episode_start=np.array([t == 0]))
    with pytest.raises(ValueError, match="pose_words codes the final approach: set approach_error"):
        DictionaryServoPolicy(vfd, feature, pose_words=60, goal_mode="sequence")
    for bad in (1, 2.5, True):
        with pytest.raises(ValueError, match="pose_words must be None or an integer >= 2"):
            DictionaryServoPolicy(vfd, feature, pose_words=bad, **kw)
    with pytest.raises(ValueError, match=r"pose_turn must be a number in \[0, 1.57"):
        DictionaryServoPolicy(vfd, feature, pose_words=60, pose_turn=2.0, **kw)
    with pytest.raises(ValueError, match="table_homography is singular"):
        pol.set_scene(BACKGROUND, np.zeros((3, 3)))


def test_pose_shift_bounds_the_shifts_the_pose_words_estimate(feature):
    """The pose words span shifts within ±pose_shift: a 3 cm shift is estimated near 3 cm by the default
    words (±6 cm) and as no more than about their span by words within ±5 mm."""
    vfd = _servo_dictionary(feature)
    kw = dict(gain=4.0, goal_mode="sequence", approach_error=0.9, approach_speed=1.0, approach_rise=None,
              max_step=0.02, control_rate=10.0)
    at = np.array([[0.0 - 0.2 + 0.03, 0.15, 0.02], [0.2 + 0.03, 0.15, 0.02]]).ravel()  # the cloth 3 cm right
    shift_x = {}
    for pose_shift in (0.06, 0.005):
        pol = DictionaryServoPolicy(vfd, feature, pose_words=60, pose_shift=pose_shift, **kw)
        pol.set_goals([scene(0.0, 0.0)[0]])
        pol.set_scene(BACKGROUND, HOMOGRAPHY)
        pol.predict({"image": scene(0.08, 0.0)[0], "configuration": at}, episode_start=np.array([True]))
        act = pol.predict({"image": scene(0.03, 0.0)[0], "configuration": at})[0].reshape(2, 3)
        shift_x[pose_shift] = -act[:, 0] * 0.02 * 10.0 / 4.0  # the estimated shift: action * max_step * rate / gain
    assert np.all((0.02 < shift_x[0.06]) & (shift_x[0.06] < 0.04)), shift_x
    assert np.all((0.0 < shift_x[0.005]) & (shift_x[0.005] < 0.01)), shift_x

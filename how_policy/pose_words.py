"""Pose words: a goal-local dictionary made from the goal image itself, for the final approach.

Near a goal the words of the demonstrations lose the direction: the features are laid out on image
grids and each demonstration ends at another pose, so a difference ``s_t - s_T`` of one
demonstration says little about a small move of the cloth at the goal's place (measured in
``docs/settings.md``, ``local_demos``). Pose words are made where that breaks down: the goal image's
foreground (the cloth lying flat, and the grippers) is moved on the table plane by small known rigid motions,
a shift ``(dx, dy)`` and a turn ``dθ`` about the goal cloth's centre, and laid over the empty scene.
Each warped image gives a word ``(s(warped) - s*, (dx, dy, dθ))`` around ``s*`` itself; sparse
coding an error ``s - s*`` over them (the controller's own Lasso) estimates how far the cloth lies
from its goal pose, and :func:`gripper_error` turns that estimate into a displacement of the
grippers from the robot's own configuration.

What it needs of the set-up: the scene without the cloth (the background image that background
subtraction learns from) and the camera's calibration as a homography from the table plane
(metres) to the image's pixels. Nothing of the simulator: ``cloth_envs`` gives both in its reset
info (``background_image``, ``table_homography``); a real robot has them from its camera
calibration and a photograph of the empty table.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from .features.base import check_image
from .validation import check_float_array, check_number

__all__ = ["PoseWords", "warp_on_table", "make_pose_words", "gripper_error", "table_points", "check_homography"]


def check_homography(homography: Any) -> np.ndarray:
    """``homography`` as a (3, 3) float64 table-plane-to-pixels map, else a ValueError naming the fix."""
    h = check_float_array(homography, "table_homography", shape=(3, 3))
    if abs(np.linalg.det(h)) < 1e-12:
        raise ValueError("table_homography is singular: it must map the table plane (x, y in metres) onto the "
                         "image's pixels (column, row), e.g. the reset info's 'table_homography'")
    return h


def table_points(homography: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """(n, 2) table-plane points (metres) seen at ``pixels`` (n, 2: column, row)."""
    inv = np.linalg.inv(check_homography(homography))
    q = inv @ np.column_stack([np.asarray(pixels, np.float64), np.ones(len(pixels))]).T
    return (q[:2] / q[2]).T


def _motion(shift: np.ndarray, turn: float, center: np.ndarray) -> np.ndarray:
    """(3, 3) rigid motion of the table plane: a turn ``turn`` about ``center``, then a shift."""
    c, s = np.cos(turn), np.sin(turn)
    m = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    m[:2, 2] = np.asarray(center) + np.asarray(shift) - m[:2, :2] @ np.asarray(center)
    return m


def warp_on_table(image: np.ndarray, mask: np.ndarray, background: np.ndarray, homography: np.ndarray,
                  shift: Any, turn: float, center: Any) -> np.ndarray:
    """The foreground of ``image`` (``mask`` True) moved on the table plane by a turn ``turn`` (radians,
    counter-clockwise seen from above) about ``center`` (x, y metres), then by ``shift`` (dx, dy metres),
    laid over ``background`` (the scene without it). Returns an RGB uint8 image of ``image``'s size."""
    image, background = check_image(image, "image"), check_image(background, "background")
    if background.shape != image.shape:
        raise ValueError(f"background {background.shape} and image {image.shape} differ in size")
    mask = np.asarray(mask)
    if mask.shape != image.shape[:2]:
        raise ValueError(f"mask {mask.shape} must have the image's height and width {image.shape[:2]}")
    h = check_homography(homography)
    w = h @ _motion(check_float_array(shift, "shift", shape=(2,)), float(turn),
                    check_float_array(center, "center", shape=(2,))) @ np.linalg.inv(h)
    size = (image.shape[1], image.shape[0])
    moved = cv2.warpPerspective(image, w, size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    moved_mask = cv2.warpPerspective(mask.astype(np.uint8), w, size, flags=cv2.INTER_NEAREST)
    return np.where(moved_mask[..., None] > 0, moved, background).astype(np.uint8)


@dataclass(frozen=True)
class PoseWords:
    """Words around one goal: ``delta_s`` (K, D) float32 ``s(warped) - s*``, ``poses`` (K, 3) the
    motions ``(dx, dy, dθ)`` (metres, radians) that made them, ``center`` (2,) the goal cloth's centre
    on the table (the turns' pivot, metres)."""

    delta_s: np.ndarray
    poses: np.ndarray
    center: np.ndarray


def make_pose_words(feature: Any, goal_image: np.ndarray, background: np.ndarray, homography: np.ndarray, *,
                    n_words: int = 80, max_shift: float = 0.06, max_turn: float = 0.15, seed: int = 0) -> PoseWords:
    """Pose words of one goal image: ``n_words`` motions drawn uniformly (seeded) with shifts within
    ``±max_shift`` metres on each table axis and turns within ``±max_turn`` radians.

    ``feature``: the controller's feature (a how_policy feature with ``foreground_mask``; a
    background-subtraction feature must already have this scene's background). The goal's
    foreground is the feature's own segmentation of ``goal_image``.
    """
    if isinstance(n_words, (bool, np.bool_)) or not isinstance(n_words, (int, np.integer)) or n_words < 2:
        raise ValueError(f"n_words must be an integer >= 2, got {n_words!r}")
    max_shift = check_number("max_shift", max_shift, low=0.0, low_open=True, high=0.5, none=False)
    max_turn = check_number("max_turn", max_turn, low=0.0, high=np.pi / 2, none=False)
    goal_image, background = check_image(goal_image, "goal_image"), check_image(background, "background")
    h = check_homography(homography)
    mask = np.asarray(feature.foreground_mask(goal_image), bool)
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        raise ValueError("the goal image has no foreground pixels: pose words need the cloth in the goal image "
                         "(is the feature's background the scene of this goal?)")
    center = table_points(h, np.column_stack([cols, rows])).mean(axis=0)
    goal = np.asarray(feature(goal_image), np.float32)
    rng = np.random.default_rng(seed)
    poses = np.column_stack([rng.uniform(-max_shift, max_shift, (n_words, 2)),
                             rng.uniform(-max_turn, max_turn, n_words)])
    delta_s = np.stack([np.asarray(feature(warp_on_table(goal_image, mask, background, h, p[:2], p[2], center)),
                                   np.float32) - goal for p in poses])
    return PoseWords(delta_s, poses, center)


def gripper_error(pose: Any, center: Any, configuration: Any) -> np.ndarray:
    """(n, 3) estimate of ``r - r*`` for ``n`` grippers at ``configuration`` ((n, 3) or (3n,)) when the
    cloth they hold lies ``pose`` = (dx, dy, dθ) from its goal pose (turned about ``center``): the
    grippers' share of that rigid motion, ``(R(dθ) - I)(r - c) + (dx, dy)`` in the table plane (first
    order in the motion; ``r - c`` stands for ``r* - c``) and 0 in height."""
    p = check_float_array(pose, "pose", shape=(3,))
    r = check_float_array(configuration, "configuration", ndim=(1, 2)).reshape(-1, 3)
    c, s = np.cos(p[2]), np.sin(p[2])
    rot = np.array([[c - 1.0, -s], [s, c - 1.0]])
    out = np.zeros_like(r)
    out[:, :2] = (r[:, :2] - check_float_array(center, "center", shape=(2,))) @ rot.T + p[:2]
    return out

"""A position-based servo that brings the robot's grippers to a person's hands, located from two views.

Each step the person's hands are found in two calibrated RGB images (:func:`skin_mask`: the skin's
chromaticity, red above green above blue, which neither the table's beige nor a cloth's dye has;
:func:`hand_tips`: each hand's lowest skin pixels, where its fingers hold the cloth, the image's
bottom being the robot's side), triangulated (:func:`triangulate`) and followed:
``v = λ (target - r)`` with the target ``reach`` metres past the fingertips along the line from
each gripper to its hand when both were first seen, ``drop`` metres below them and ``lead``
seconds ahead along the hands' estimated velocity (a running average of their step-to-step velocity,
each new estimate weighted :data:`VELOCITY_SMOOTHING`); the action by
:func:`how_policy.shaping.shape_actions` (``"scale"`` saturation: the whole action shrunk until its
largest component is 1).
``r`` is the robot's own configuration (proprioception). Nothing of the person's state is read:
where the hands are and how fast they move come from the images alone.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import cv2
import numpy as np

from .features.base import check_image
from .settings import MeetingSettings
from .shaping import shape_actions
from .validation import check_float_array, check_integer, check_number

__all__ = ["HandMeetingServo", "VELOCITY_SMOOTHING", "hand_tips", "skin_mask", "triangulate"]

# The weight of each new step-to-step estimate of the hands' velocity in its running average.
VELOCITY_SMOOTHING = 0.5

# The skin's chromaticity: the ranges of (red - blue) and (red - green) over the pixel's sum, and the
# darkest sum. The upper ends leave out saturated reds (a red cloth, the grippers).
SKIN_RED_BLUE = (0.11, 0.3)
SKIN_RED_GREEN = (0.05, 0.2)
SKIN_MIN_SUM = 150


def skin_mask(image: np.ndarray) -> np.ndarray:
    """(H, W) bool: the pixels of ``image`` (HxWx3 uint8 RGB) with the skin's chromaticity."""
    f = check_image(image, "image").astype(np.float32)
    r, g, b = f[..., 0], f[..., 1], f[..., 2]
    total = r + g + b + 1e-6
    red_blue, red_green = (r - b) / total, (r - g) / total
    return (r > g) & (g > b) & (red_blue > SKIN_RED_BLUE[0]) & (red_blue < SKIN_RED_BLUE[1]) \
        & (red_green > SKIN_RED_GREEN[0]) & (red_green < SKIN_RED_GREEN[1]) & (total > SKIN_MIN_SUM)


def hand_tips(image: np.ndarray, n_hands: int = 2, band: int = 3, min_pixels: int = 4) -> np.ndarray | None:
    """(n_hands, 2) pixel (column, row) of each hand's fingertips in ``image``, hands ordered left to
    right; None when fewer than ``min_pixels`` skin pixels show per hand.

    The skin pixels are split into ``n_hands`` groups by their columns (k-means, seeded); a hand's
    fingertips are the mean of its skin pixels within ``band`` rows of its lowest one."""
    n_hands = check_integer("n_hands", n_hands, low=1)
    rows, cols = np.nonzero(skin_mask(image))
    if len(rows) < n_hands * min_pixels:
        return None
    if n_hands == 1:
        labels, order = np.zeros(len(rows), int), [0]
    else:
        cv2.setRNGSeed(0)
        criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.1)
        _, labels, centres = cv2.kmeans(cols.astype(np.float32).reshape(-1, 1), n_hands, None, criteria, 3,
                                        cv2.KMEANS_PP_CENTERS)
        labels, order = labels.ravel(), np.argsort(centres.ravel())
    out = np.empty((n_hands, 2))
    for i, k in enumerate(order):
        r, c = rows[labels == k], cols[labels == k]
        if len(r) < min_pixels:
            return None
        low = r >= r.max() - band
        out[i] = c[low].mean(), r[low].mean()
    return out


def triangulate(projections: Sequence[np.ndarray], pixels: Sequence[np.ndarray]) -> np.ndarray:
    """(n, 3) world points seen at ``pixels[v]`` (n, 2: column, row) in two views with (3, 4)
    projection matrices ``projections[v]`` (``K [R | t]``, world to pixels)."""
    if len(projections) != 2 or len(pixels) != 2:
        raise ValueError(f"triangulate needs two views, got {len(projections)} projection(s) and {len(pixels)} "
                         "pixel set(s)")
    p = [check_float_array(m, f"projections[{v}]", shape=(3, 4)) for v, m in enumerate(projections)]
    x = [check_float_array(q, f"pixels[{v}]", ndim=2) for v, q in enumerate(pixels)]
    if x[0].shape != x[1].shape or x[0].shape[1] != 2:
        raise ValueError(f"pixels must be two (n, 2) arrays of one shape, got {x[0].shape} and {x[1].shape}")
    h = cv2.triangulatePoints(p[0], p[1], x[0].T.copy(), x[1].T.copy())
    return (h[:3] / h[3]).T


class HandMeetingServo:
    """Move each robot gripper to the person's hand it pairs with (gripper k with the k-th hand from
    the left), the hands located in two calibrated views (see the module docstring).

    :param settings: a :class:`~how_policy.settings.MeetingSettings` (None: the defaults); flat
        setting names as keywords change it (``gain=8``).
    :param views: the observation's keys of the two images (e.g. ``("main/image", "top/image")``).
    :param max_step: metres a gripper moves at action 1.
    :param control_rate: control steps per second.
    :param n_hands: the person's hands, one per robot gripper.

    :meth:`set_cameras` gives the two views' projection matrices before an episode;
    :meth:`predict` takes the observation with ``"configuration"``, the robot's gripper positions.
    While the hands are not found in both views it holds still.

    Capabilities (the contract of :mod:`how_policy.servo`'s module doc): ``needs_cameras`` and
    ``needs_configuration`` are True, ``needs_background`` and ``needs_scene`` False.
    """

    needs_background: bool = False  # no feature, no background to subtract
    needs_scene: bool = False  # no set_scene
    needs_configuration: bool = True  # reads observation["configuration"], the robot's gripper positions
    needs_cameras: bool = True  # set_cameras(projections) before each episode

    def __init__(self, settings: MeetingSettings | None = None, *, views: Sequence[str], max_step: float,
                 control_rate: float, n_hands: int = 2, **values: Any) -> None:
        base = settings if settings is not None else MeetingSettings()
        if not isinstance(base, MeetingSettings):
            raise ValueError(f"settings must be a MeetingSettings, got {type(base).__name__}")
        self.settings = base.replace(**values) if values else base
        if isinstance(views, str) or len(views) != 2 or len(set(views)) != 2:
            raise ValueError(f"views must name two distinct observation keys, got {views!r}")
        self.views = tuple(views)
        self.max_step = check_number("max_step", max_step, low=0.0, low_open=True, none=False)
        self.control_rate = check_number("control_rate", control_rate, low=0.0, low_open=True, none=False)
        self.n_hands = check_integer("n_hands", n_hands, low=1)
        self._projections: list[np.ndarray] | None = None
        self.reset()

    def set_cameras(self, projections: Sequence[np.ndarray]) -> None:
        """The (3, 4) projection matrices of the two views, in the order of ``views``."""
        if len(projections) != 2:
            raise ValueError(f"set_cameras needs the two views' projection matrices, got {len(projections)}")
        self._projections = [check_float_array(p, f"projections[{v}]", shape=(3, 4)) for v, p in
                             enumerate(projections)]
        self.reset()

    def reset(self) -> None:
        """Forget the hands' last position and velocity (a new episode)."""
        self.hands: np.ndarray | None = None
        self.direction: np.ndarray | None = None
        self.velocity = np.zeros((self.n_hands, 3))

    def locate_hands(self, observation: Mapping[str, Any]) -> np.ndarray | None:
        """(n_hands, 3) the hands' fingertips in the world, or None where a view does not show them."""
        if self._projections is None:
            raise ValueError("HandMeetingServo needs the cameras: call set_cameras(projections) first")
        tips = [hand_tips(observation[v], self.n_hands) for v in self.views]
        if any(t is None for t in tips):
            return None
        return triangulate(self._projections, tips)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        """``(action, None)``: the (3 n_hands,) action in [-1, 1] toward the hands (SB3's signature)."""
        if not isinstance(observation, Mapping) or any(v not in observation for v in (*self.views, "configuration")):
            raise ValueError(f"the observation must be a mapping with {list(self.views) + ['configuration']}, "
                             f"got {sorted(observation) if isinstance(observation, Mapping) else type(observation)}")
        if episode_start is not None and np.any(episode_start):
            self.reset()
        r = check_float_array(observation["configuration"], "configuration",
                              shape=(3 * self.n_hands,)).reshape(self.n_hands, 3)
        hands = self.locate_hands(observation)
        m = self.settings.meeting
        if hands is None:
            return np.zeros(3 * self.n_hands, np.float32), None
        if self.hands is not None:
            step_velocity = (hands - self.hands) * self.control_rate
            self.velocity = (1 - VELOCITY_SMOOTHING) * self.velocity + VELOCITY_SMOOTHING * step_velocity
        self.hands = hands
        if self.direction is None:
            toward = hands - r
            self.direction = toward / np.maximum(np.linalg.norm(toward, axis=1, keepdims=True), 1e-9)
        target = hands + m.reach * self.direction + m.lead * self.velocity
        target[:, 2] -= m.drop
        velocity = m.gain * (target - r)
        return shape_actions(velocity.ravel(), self.control_rate, self.max_step, "scale"), None

"""Foreground (cloth) segmentation by background subtraction: OpenCV's adaptive Gaussian mixture per pixel.

The scene without the cloth (the empty table a robot photographs before the cloth is laid down; the cloth
envs give it as ``info["background_image"]`` at every reset) teaches a ``cv2.createBackgroundSubtractorMOG2``
what the table looks like at every pixel; a frame's foreground is then every pixel that fits none of the
pixel's background Gaussians. Unlike the colour mixture of :mod:`how_policy.features.foreground`, nothing
is learned about the cloth, so a cloth of any colour is segmented as long as it differs from the table.

Training (:meth:`ForegroundMOG2.set_background`): each background image is reduced like the frames (smaller
side ``size``, ``cv2.INTER_AREA``) and fed ``frames`` times with seeded Gaussian noise of standard deviation
``noise`` grey levels (a rendered background is noise-free, and copies without noise would shrink the
per-pixel variance to OpenCV's floor ``varMin`` = 4; the noise stands for sensor noise and sets a variance
the threshold can be read against), at OpenCV's automatic learning rate ``1 / min(n, history)``.

Per frame (:meth:`ForegroundMOG2.mask_small`): ``apply(frame, learningRate=0)``; pixels labelled 255 are
foreground, shadow pixels (127: a darker copy of the background's colour, ``detectShadows=True``) are
background, then an optional morphological opening with an ``open_px`` square removes specks. With
``learningRate=0`` the Gaussians that existed after training keep their weights, means and variances
exactly (OpenCV multiplies the weights by ``1 - 0`` and moves means by ``0 / weight``); a frame pixel that
fits none of them adds a mode of weight 0, which is never counted as background (the background modes'
weights already sum past ``backgroundRatio``). A frame's mask therefore depends only on the frame and the
background images, whatever was segmented before (tested bit for bit).
"""

from __future__ import annotations

import hashlib
from typing import Any, Sequence

import cv2
import numpy as np

from how_policy.features.foreground import reduce_image

__all__ = ["ForegroundMOG2", "NO_BACKGROUND_MESSAGE"]

NO_BACKGROUND_MESSAGE = (
    "this feature segments the cloth by background subtraction (segmentation='mog2') and has no background: "
    "call feature.set_background(image) first with the scene without the cloth (the cloth envs give it as "
    "info['background_image'] at every reset), or build the feature with segmentation='gmm' (colour mixture)"
)


class ForegroundMOG2:
    """Background-subtraction foreground segmenter (``cv2.createBackgroundSubtractorMOG2``).

    :param size: smaller side, in pixels, of the reduced image that is segmented.
    :param history: MOG2 ``history`` (frames over which the automatic learning rate averages).
    :param var_threshold: MOG2 ``varThreshold``: squared Mahalanobis distance beyond which a pixel does
        not fit a background Gaussian.
    :param frames: noisy copies of each background image fed during training.
    :param noise: standard deviation, grey levels, of the training noise.
    :param open_px: side of the square structuring element of the opening (0 or 1: none).
    :param seed: seed of the training noise.
    """

    needs_background = True

    def __init__(self, size: int = 128, history: int = 20, var_threshold: float = 16.0, frames: int = 20,
                 noise: float = 2.0, open_px: int = 0, seed: int = 0) -> None:
        if int(size) < 8:
            raise ValueError(f"fg_size must be >= 8, got {size}")
        if int(history) < 1:
            raise ValueError(f"bg_history must be >= 1, got {history}")
        if not float(var_threshold) > 0:
            raise ValueError(f"bg_var_threshold must be > 0, got {var_threshold}")
        if int(frames) < 1:
            raise ValueError(f"bg_frames must be >= 1, got {frames}")
        if not float(noise) >= 0:
            raise ValueError(f"bg_noise must be >= 0 grey levels, got {noise}")
        if int(open_px) < 0:
            raise ValueError(f"bg_open must be >= 0 pixels (0: no opening), got {open_px}")
        self.size = int(size)
        self.history = int(history)
        self.var_threshold = float(var_threshold)
        self.frames = int(frames)
        self.noise = float(noise)
        self.open_px = int(open_px)
        self.seed = int(seed)
        self._subtractor: Any = None
        self._shape: tuple[int, int] | None = None
        self.background_digest: str | None = None

    @property
    def fitted(self) -> bool:
        """Always True: there is nothing to fit on frames (the background is set per episode)."""
        return True

    @property
    def has_background(self) -> bool:
        return self._subtractor is not None

    def reduce(self, image: np.ndarray) -> np.ndarray:
        """The image reduced to the segmentation resolution (uint8 RGB)."""
        return reduce_image(image, self.size)

    def fit(self, images: Sequence[np.ndarray]) -> "ForegroundMOG2":
        """No-op: frames with the cloth teach background subtraction nothing (see :meth:`set_background`)."""
        return self

    def set_background(self, images: Sequence[np.ndarray]) -> None:
        """Learn the background from validated RGB uint8 images of the scene without the cloth."""
        smalls = [self.reduce(im) for im in images]
        if not smalls:
            raise ValueError("set_background needs at least one background image")
        shapes = sorted({s.shape[:2] for s in smalls})
        if len(shapes) != 1:
            raise ValueError(f"background images must share one size, got reduced sizes {shapes}")
        digest = hashlib.sha256()
        for s in smalls:
            digest.update(str(s.shape).encode() + np.ascontiguousarray(s).tobytes())
        if digest.hexdigest() == self.background_digest:
            return  # the same background: the same model
        sub = cv2.createBackgroundSubtractorMOG2(history=self.history, varThreshold=self.var_threshold,
                                                 detectShadows=True)
        rng = np.random.default_rng(self.seed)
        for _ in range(self.frames):
            for s in smalls:
                if self.noise > 0:
                    s = np.clip(s + rng.normal(0.0, self.noise, s.shape), 0, 255).astype(np.uint8)
                sub.apply(s, learningRate=-1)
        self._subtractor = sub
        self._shape = shapes[0]
        self.background_digest = digest.hexdigest()

    def mask_small(self, small: np.ndarray) -> np.ndarray:
        """Float32 0/1 foreground mask of an image already at segmentation resolution."""
        if self._subtractor is None:
            raise ValueError(NO_BACKGROUND_MESSAGE)
        if small.shape[:2] != self._shape:
            raise ValueError(f"image at segmentation resolution is {small.shape[:2]} but the background is "
                             f"{self._shape}: give a background image of the frames' size")
        fg = self._subtractor.apply(small, learningRate=0)
        mask = (fg == 255).astype(np.uint8)  # 127 = shadow: background
        if self.open_px > 1:
            mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((self.open_px, self.open_px), np.uint8))
        return mask.astype(np.float32)

    def state(self) -> None:
        """No fitted state: the background is an input of the episode, not part of the feature."""
        return None

    def load_state(self, state: Any) -> None:
        if state is not None:
            raise ValueError(f"a 'mog2' foreground has no stored state, got {type(state).__name__}; "
                             "the config was written by a 'gmm' feature (set params.segmentation='gmm')")

"""HOG block: OpenCV ``cv2.HOGDescriptor`` on a grayscale resize to a fixed square size.

Defaults: 128x128 window, 16-px cells, 2x2-cell blocks, 16-px block stride, 9 bins -> 7 * 7 * 36 = 1764
values whatever the input size. The whole (unmasked) grayscale image is used.
"""

from __future__ import annotations

from typing import Any, ClassVar

import cv2
import numpy as np

from how_policy.features.base import FeatureBlock, Frame

__all__ = ["HOGBlock"]


class HOGBlock(FeatureBlock):
    """Histogram of oriented gradients on a ``hog_size`` x ``hog_size`` grayscale resize.

    Keywords (``**params``; the defaults are ``PARAMS``):

    - ``hog_size``: side of the square resize (and of the HOG window), in pixels.
    - ``hog_cell``: cell side in pixels.
    - ``hog_block_cells``: block side in cells.
    - ``hog_stride_cells``: block stride in cells.
    - ``hog_bins``: orientation bins.
    """

    name: ClassVar[str] = "hog"
    PARAMS: ClassVar[dict[str, Any]] = {
        "hog_size": 128,
        "hog_cell": 16,
        "hog_block_cells": 2,
        "hog_stride_cells": 1,
        "hog_bins": 9,
    }

    def __init__(self, **params: Any) -> None:
        p = {**self.PARAMS, **params}
        self.size = int(p["hog_size"])
        cell, block = int(p["hog_cell"]), int(p["hog_cell"]) * int(p["hog_block_cells"])
        stride = int(p["hog_cell"]) * int(p["hog_stride_cells"])
        bins = int(p["hog_bins"])
        if min(cell, block, stride, bins) < 1 or block > self.size or (self.size - block) % stride:
            raise ValueError(
                f"inconsistent HOG parameters: size {self.size}, cell {cell}, block {block}, stride {stride}"
            )
        self._hog = cv2.HOGDescriptor((self.size, self.size), (block, block), (stride, stride), (cell, cell), bins)
        per_side = (self.size - block) // stride + 1
        self._dim = per_side * per_side * (block // cell) ** 2 * bins

    @property
    def dim(self) -> int:
        return self._dim

    def compute(self, frame: Frame) -> np.ndarray:
        gray = frame.gray
        if gray.shape != (self.size, self.size):
            gray = cv2.resize(gray, (self.size, self.size), interpolation=cv2.INTER_AREA)
        return self._hog.compute(gray).ravel()

"""Colour block: hue-saturation histogram of the foreground pixels.

The image at segmentation resolution is converted to HSV (OpenCV: hue 0-179, saturation 0-255) and the
foreground pixels are counted in a ``color_bins = (hue, saturation)`` 2-D histogram (default 16 x 8 = 128
values), divided by the number of foreground pixels (then L2-normalised as every block). Hue and
saturation do not change under a uniform brightness scaling. An empty foreground gives zeros.
"""

from __future__ import annotations

from typing import Any, ClassVar

import cv2
import numpy as np

from how_policy.features.base import FeatureBlock, Frame

__all__ = ["ColorBlock"]


class ColorBlock(FeatureBlock):
    """Hue-saturation histogram of the cloth pixels.

    Keywords (``**params``; the defaults are ``PARAMS``):

    - ``color_bins``: (hue bins, saturation bins).
    """

    name: ClassVar[str] = "color"
    uses_foreground: ClassVar[bool] = True
    PARAMS: ClassVar[dict[str, Any]] = {"color_bins": (16, 8)}

    def __init__(self, **params: Any) -> None:
        p = {**self.PARAMS, **params}
        bins = tuple(int(b) for b in p["color_bins"])
        if len(bins) != 2 or min(bins) < 1:
            raise ValueError(f"color_bins must be (hue_bins, saturation_bins), got {p['color_bins']}")
        self.bins = bins

    @property
    def dim(self) -> int:
        return self.bins[0] * self.bins[1]

    def compute(self, frame: Frame) -> np.ndarray:
        hsv = cv2.cvtColor(frame.small, cv2.COLOR_RGB2HSV)
        mask = (frame.mask_small > 0).astype(np.uint8)
        hist = cv2.calcHist([hsv], [0, 1], mask, list(self.bins), [0, 180, 0, 256]).ravel()
        total = float(hist.sum())
        return hist / total if total > 0 else hist

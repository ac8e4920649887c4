"""HOW block: histogram of oriented wrinkles (Algorithm 1 of Jia et al. 2018).

Grayscale image -> multiplied by the soft foreground mask (background = 0) -> Gabor bank energies
(``len(wavelengths) * orientations`` filters) -> grids of histograms (mean energy per cell at each grid
size, divided by the grid size) -> stacked as filter, grid level, row-major cell. With the defaults
(3 wavelengths x 4 orientations, grids 1, 2, 4, 8) the block has 12 * 85 = 1020 values at any image size.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np

from how_policy.features.base import FeatureBlock, Frame
from how_policy.features.gabor import GaborBank

__all__ = ["HOWBlock"]


class HOWBlock(FeatureBlock):
    """Histogram-of-oriented-wrinkles block.

    Keywords (``**params``; the defaults are ``PARAMS``):

    - ``wavelengths``: Gabor wavelengths in pixels of a 128-px image (scaled with ``min(H, W) / 128``).
    - ``orientations``: number of orientations over 180 degrees, or angles in degrees.
    - ``sigma``: Gaussian standard deviation as a multiple of the wavelength.
    - ``gamma``: spatial aspect ratio of the Gabor envelope.
    - ``kernel_radius``: reference kernel half-size in envelope standard deviations.
    - ``window_sigmas``: fast path spectral box half-width in frequency standard deviations.
    - ``samples_per_cell``: fast path minimum samples per finest-grid cell and axis.
    - ``grids``: grid sizes of the histograms.
    - ``method``: ``"fast"`` (spectral windows) or ``"reference"`` (``cv2.filter2D`` at full resolution).
    """

    name: ClassVar[str] = "how"
    uses_foreground: ClassVar[bool] = True
    PARAMS: ClassVar[dict[str, Any]] = {
        "wavelengths": (4.0, 8.0, 16.0),
        "orientations": 4,
        "sigma": 0.56,
        "gamma": 0.5,
        "kernel_radius": 3.0,
        "window_sigmas": 3.0,
        "samples_per_cell": 4,
        "grids": (1, 2, 4, 8),
        "method": "fast",
    }

    def __init__(self, **params: Any) -> None:
        p = {**self.PARAMS, **params}
        if p["method"] not in ("fast", "reference"):
            raise ValueError(f"unknown method {p['method']!r}; use 'fast' or 'reference'")
        self.method = str(p["method"])
        self.bank = GaborBank(
            wavelengths=p["wavelengths"],
            orientations=p["orientations"],
            sigma=p["sigma"],
            gamma=p["gamma"],
            kernel_radius=p["kernel_radius"],
            window_sigmas=p["window_sigmas"],
            samples_per_cell=p["samples_per_cell"],
            grids=p["grids"],
        )

    @property
    def dim(self) -> int:
        return self.bank.dim

    def compute(self, frame: Frame) -> np.ndarray:
        masked = frame.gray.astype(np.float32)
        masked *= frame.mask
        return self.bank.pooled(masked, self.method).ravel()

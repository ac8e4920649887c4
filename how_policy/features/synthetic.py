"""Synthetic cloth-like test images: a shaded, crumpled-looking patch on a plain background.

Used by the tests and the speed benchmark; everything is drawn from an explicit numpy ``Generator``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["cloth_image", "table_image"]


def _table(height: int, width: int, background: tuple[int, int, int]) -> np.ndarray:
    yy = np.mgrid[0:height, 0:width][0].astype(np.float64)
    return np.asarray(background, dtype=np.float64) * (1.0 - 0.05 * (yy / height))[..., None]


def table_image(rng: np.random.Generator, height: int = 128, width: int = 128, *,
                background: tuple[int, int, int] = (176, 164, 148), noise: float = 2.0) -> np.ndarray:
    """The plain, slightly shaded table of :func:`cloth_image` without the cloth: the background scene of
    background-subtraction segmentation (``feature.set_background``)."""
    img = _table(height, width, background) + rng.normal(0.0, noise, size=(height, width, 3))
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def cloth_image(
    rng: np.random.Generator,
    height: int = 128,
    width: int = 128,
    *,
    wrinkles: int = 8,
    wrinkle_amplitude: float = 0.3,
    background: tuple[int, int, int] = (176, 164, 148),
    cloth: tuple[int, int, int] = (46, 84, 170),
    radius: float = 0.3,
    center: tuple[float, float] = (0.0, 0.0),
    noise: float = 2.0,
    return_mask: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Render an RGB uint8 image of a cloth patch with wrinkles on a plain, slightly shaded table.

    Lengths are relative to the smaller image side, so the same draw looks alike at every size.

    :param rng: random generator (shape of the patch, wrinkle directions/phases, noise).
    :param height: image height in pixels.
    :param width: image width in pixels.
    :param wrinkles: number of wrinkles (elongated sinusoidal folds); 0 gives a flat, smoothly lit patch.
    :param wrinkle_amplitude: relative shading amplitude of a wrinkle.
    :param background: table colour (RGB).
    :param cloth: cloth colour (RGB) under unit shading.
    :param radius: mean patch radius, as a fraction of the smaller side.
    :param center: patch centre offset from the image centre (y, x), as a fraction of the smaller side.
    :param noise: standard deviation of the additive pixel noise, in grey levels.
    :param return_mask: also return the boolean ground-truth cloth mask.
    :return: the ``(height, width, 3)`` uint8 image, and the ``(height, width)`` mask if requested.
    """
    side = float(min(height, width))
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float64)
    y = (yy + 0.5 - height / 2.0) / side - center[0]
    x = (xx + 0.5 - width / 2.0) / side - center[1]
    rho = np.hypot(x, y)
    phi = np.arctan2(y, x)
    edge = np.ones_like(rho)
    for k in range(2, 6):
        edge += 0.07 * rng.normal() * np.cos(k * phi + rng.uniform(0, 2 * math.pi))
    inside_soft = np.clip((radius * edge - rho) * side + 0.5, 0.0, 1.0)

    light_dir = rng.uniform(0, 2 * math.pi)
    shading = 0.9 + 0.25 * (x * math.cos(light_dir) + y * math.sin(light_dir))
    for _ in range(wrinkles):
        ang = rng.uniform(0, math.pi)
        period = rng.uniform(0.05, 0.16)  # 6-20 px at 128 px
        cy, cx = rng.uniform(-0.6, 0.6, size=2) * radius
        along = (x - cx) * -math.sin(ang) + (y - cy) * math.cos(ang)
        across = (x - cx) * math.cos(ang) + (y - cy) * math.sin(ang)
        length = rng.uniform(0.15, 0.4)
        env = np.exp(-(along / length) ** 2 - (across / (1.5 * period)) ** 2)
        shading += wrinkle_amplitude * env * np.sin(2 * math.pi * across / period + rng.uniform(0, 2 * math.pi))

    bg = _table(height, width, background)
    fg = np.asarray(cloth, dtype=np.float64) * np.clip(shading, 0.2, 1.6)[..., None]
    img = fg * inside_soft[..., None] + bg * (1.0 - inside_soft[..., None])
    img += rng.normal(0.0, noise, size=img.shape)
    out = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    if return_mask:
        return out, inside_soft >= 0.5
    return out

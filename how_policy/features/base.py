"""Feature base class, input validation, the per-frame cache shared by blocks, and block concatenation."""

from __future__ import annotations

import json
from abc import ABC, abstractmethod
from typing import Any, ClassVar, Sequence

import cv2
import numpy as np

from how_policy.features.background import ForegroundMOG2
from how_policy.features.foreground import ForegroundGMM

__all__ = ["Feature", "FeatureBlock", "CompositeFeature", "Frame", "check_image", "MIN_SIZE"]

MIN_SIZE = 32
"""Smallest accepted image height and width, in pixels."""

SEGMENTATIONS = ("mog2", "gmm")
"""Foreground segmentations: background subtraction (the default) or the colour mixture."""
LEGACY_SEGMENTATION = "gmm"
"""The segmentation of configs written before ``segmentation`` existed (they all used the colour mixture)."""

#: Parameters of the shared foreground segmenter with their defaults: ``segmentation``, the resolution
#: ``fg_size``, the colour mixture's ``fg_*``, background subtraction's ``bg_*`` and ``seed``.
FOREGROUND_PARAMS: dict[str, Any] = {
    "segmentation": "mog2",
    "fg_components": 3,
    "fg_size": 128,
    "fg_bits": 5,
    "fg_max_pixels": 5000,
    "fg_border": 0.05,
    "fg_reg_covar": 16.0,
    "bg_history": 20,
    "bg_var_threshold": 16.0,
    "bg_frames": 20,
    "bg_noise": 2.0,
    "bg_open": 0,
    "seed": 0,
}


def check_image(image: Any, what: str = "image") -> np.ndarray:
    """Check that ``image`` is an RGB uint8 array of shape (H, W, 3) with H, W >= ``MIN_SIZE``.

    :return: the image as a C-contiguous uint8 array.
    :raises ValueError: naming the problem (type, dtype, NaN, shape or size).
    """
    if not isinstance(image, np.ndarray):
        try:
            image = np.asarray(image)
        except Exception as exc:  # pragma: no cover - exotic inputs
            raise ValueError(f"{what} must be a numpy array, got {type(image).__name__}") from exc
    if image.dtype != np.uint8:
        if np.issubdtype(image.dtype, np.floating) and np.isnan(image).any():
            raise ValueError(f"{what} contains NaN values; expected an RGB uint8 image")
        raise ValueError(
            f"{what} must have dtype uint8 (RGB, 0-255), got {image.dtype}; "
            "convert with np.clip(x, 0, 255).astype(np.uint8)"
        )
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"{what} must have shape (H, W, 3) (RGB), got shape {image.shape}")
    h, w = image.shape[:2]
    if h < MIN_SIZE or w < MIN_SIZE:
        raise ValueError(f"{what} is too small: {h}x{w}, need at least {MIN_SIZE}x{MIN_SIZE} pixels")
    return np.ascontiguousarray(image)


def _check_shape(image_shape: Sequence[int]) -> tuple[int, int]:
    shape = tuple(int(s) for s in image_shape)
    if len(shape) != 3 or shape[2] != 3:
        raise ValueError(f"image_shape must be (H, W, 3), got {tuple(image_shape)}")
    if shape[0] < MIN_SIZE or shape[1] < MIN_SIZE:
        raise ValueError(f"image_shape {shape} is too small, need at least {MIN_SIZE}x{MIN_SIZE}")
    return shape[0], shape[1]


class Frame:
    """Lazily computed intermediate images of one input frame, shared by the feature blocks.

    :param image: validated RGB uint8 image.
    :param foreground: the shared segmenter (fitted), or ``None`` for features that do not need it.
    """

    def __init__(self, image: np.ndarray, foreground: ForegroundGMM | ForegroundMOG2 | None) -> None:
        self.image = image
        self.foreground = foreground
        self._cache: dict[str, np.ndarray] = {}

    @property
    def gray(self) -> np.ndarray:
        """Grayscale uint8 image (H, W)."""
        if "gray" not in self._cache:
            self._cache["gray"] = cv2.cvtColor(self.image, cv2.COLOR_RGB2GRAY)
        return self._cache["gray"]

    @property
    def small(self) -> np.ndarray:
        """RGB image at the segmentation resolution."""
        if "small" not in self._cache:
            assert self.foreground is not None
            self._cache["small"] = self.foreground.reduce(self.image)
        return self._cache["small"]

    @property
    def mask_small(self) -> np.ndarray:
        """Float32 0/1 foreground mask at the segmentation resolution."""
        if "mask_small" not in self._cache:
            assert self.foreground is not None
            self._cache["mask_small"] = self.foreground.mask_small(self.small)
        return self._cache["mask_small"]

    @property
    def mask(self) -> np.ndarray:
        """Soft float32 foreground mask in [0, 1] at full resolution (bilinear upsampling)."""
        if "mask" not in self._cache:
            m = self.mask_small
            h, w = self.image.shape[:2]
            if m.shape != (h, w):
                m = cv2.resize(m, (w, h), interpolation=cv2.INTER_LINEAR)
            self._cache["mask"] = m
        return self._cache["mask"]


class FeatureBlock(ABC):
    """One feature block (HOW, HOG, colour); blocks are concatenated by :class:`CompositeFeature`.

    Subclasses declare ``name``, ``PARAMS`` (parameter names with defaults) and ``uses_foreground``.
    """

    name: ClassVar[str]
    PARAMS: ClassVar[dict[str, Any]]
    uses_foreground: ClassVar[bool] = False

    @property
    @abstractmethod
    def dim(self) -> int:
        """Block length (independent of the image size)."""

    @abstractmethod
    def compute(self, frame: Frame) -> np.ndarray:
        """Raw (not normalised) 1-D float32 block for a frame."""


class Feature(ABC):
    """Image feature: RGB uint8 image (H, W, 3) -> 1-D float32 vector.

    Public interface used by the controller: ``name``, ``__call__``, ``dim``, ``fit``, ``config``, and
    ``set_background`` / ``needs_background`` for features that subtract a background scene.
    """

    name: str

    @property
    def needs_background(self) -> bool:
        """Whether the feature must be given the scene without the cloth (:meth:`set_background`)."""
        return False

    def set_background(self, images: Sequence[np.ndarray] | np.ndarray) -> None:
        """Give the scene without the cloth (one RGB uint8 image or several); a no-op by default."""

    @abstractmethod
    def __call__(self, image: np.ndarray) -> np.ndarray:
        """Feature vector (1-D float32) of an RGB uint8 image; raises ``ValueError`` for a bad image."""

    @abstractmethod
    def dim(self, image_shape: Sequence[int]) -> int:
        """Vector length for images of shape (H, W, 3)."""

    @abstractmethod
    def fit(self, images: Sequence[np.ndarray] | np.ndarray) -> "Feature":
        """Calibrate on RGB uint8 images (N, H, W, 3) or a list of them; returns ``self``."""

    @abstractmethod
    def config(self) -> dict[str, Any]:
        """JSON-serialisable description, inverse of :func:`how_policy.features.feature_from_config`."""


def _jsonable(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


class CompositeFeature(Feature):
    """Concatenation of feature blocks, each L2-normalised, sharing one foreground segmenter.

    Each block is divided by its L2 norm (an all-zero block, e.g. an empty foreground, stays zero), so a
    uniform brightness scaling barely changes the vector and blocks weigh alike whatever their length.

    :param name: canonical name, e.g. ``"how+hog"``.
    :param blocks: the blocks, in output order.
    :param params: all parameters, defaults included (stored by :meth:`config`).
    """

    def __init__(self, name: str, blocks: list[FeatureBlock], params: dict[str, Any]) -> None:
        self.name = name
        self.blocks = blocks
        self.params = params
        self.foreground: ForegroundGMM | ForegroundMOG2 | None
        segmentation = params.get("segmentation")
        if not any(b.uses_foreground for b in blocks):
            self.foreground = None
        elif segmentation == "mog2":
            self.foreground = ForegroundMOG2(
                size=params["fg_size"],
                history=params["bg_history"],
                var_threshold=params["bg_var_threshold"],
                frames=params["bg_frames"],
                noise=params["bg_noise"],
                open_px=params["bg_open"],
                seed=params["seed"],
            )
        elif segmentation == "gmm":
            self.foreground = ForegroundGMM(
                components=params["fg_components"],
                size=params["fg_size"],
                bits=params["fg_bits"],
                max_pixels=params["fg_max_pixels"],
                border=params["fg_border"],
                reg_covar=params["fg_reg_covar"],
                seed=params["seed"],
            )
        else:
            raise ValueError(f"feature parameter segmentation must be one of {SEGMENTATIONS}, got {segmentation!r}")

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"

    @property
    def needs_background(self) -> bool:
        return isinstance(self.foreground, ForegroundMOG2)

    def set_background(self, images: Sequence[np.ndarray] | np.ndarray) -> None:
        """Learn the background of background subtraction from the scene without the cloth: one RGB
        uint8 image (H, W, 3) or several. A no-op for features without it (``segmentation="gmm"``, or
        no ``how``/``color`` block), so callers can always give it."""
        if isinstance(images, np.ndarray) and images.ndim == 3:
            images = [images]
        imgs = [check_image(im, f"background images[{i}]") for i, im in enumerate(images)]
        if not imgs:
            raise ValueError("set_background needs at least one background image")
        if isinstance(self.foreground, ForegroundMOG2):
            self.foreground.set_background(imgs)

    def fit(self, images: Sequence[np.ndarray] | np.ndarray) -> "CompositeFeature":
        """Fit the foreground colour mixture on RGB uint8 images (no-op for features without one, and for
        background subtraction, which learns from :meth:`set_background` instead).

        If ``fit`` is never called, the mixture is fitted on the first image the feature is applied to.
        """
        if isinstance(images, np.ndarray) and images.ndim == 3:
            images = [images]
        imgs = [check_image(im, f"images[{i}]") for i, im in enumerate(images)]
        if not imgs:
            raise ValueError("fit needs at least one image")
        if self.foreground is not None:
            self.foreground.fit(imgs)
        return self

    def _frame(self, image: np.ndarray) -> Frame:
        image = check_image(image)
        if self.foreground is not None and not self.foreground.fitted:
            self.foreground.fit([image])
        return Frame(image, self.foreground)

    def __call__(self, image: np.ndarray) -> np.ndarray:
        frame = self._frame(image)
        parts = []
        for block in self.blocks:
            v = np.asarray(block.compute(frame), dtype=np.float32).ravel()
            norm = float(np.sqrt(np.dot(v, v)))
            parts.append(v / norm if norm > 0 else v)
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    def dim(self, image_shape: Sequence[int]) -> int:
        _check_shape(image_shape)
        return sum(b.dim for b in self.blocks)

    def block_slices(self) -> dict[str, slice]:
        """Where each block lies in the output vector."""
        out, start = {}, 0
        for b in self.blocks:
            out[b.name] = slice(start, start + b.dim)
            start += b.dim
        return out

    def foreground_mask(self, image: np.ndarray) -> np.ndarray:
        """Boolean (H, W) foreground mask used by the feature (fits the mixture first if needed)."""
        if self.foreground is None:
            raise ValueError(f"feature {self.name!r} has no foreground segmentation (it has no 'how'/'color')")
        return self._frame(image).mask >= 0.5

    def config(self) -> dict[str, Any]:
        cfg = {
            "name": self.name,
            "params": {k: _jsonable(v) for k, v in self.params.items()},
            "state": {"foreground": self.foreground.state() if self.foreground is not None else None},
        }
        json.dumps(cfg)  # fail early if something is not serialisable
        return cfg

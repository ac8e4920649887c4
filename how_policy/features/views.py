"""Several cameras' views side by side: one feature per view, joined.

An image of ``views`` cameras is their renders side by side, left to right in the cameras' order
((H, views * W, 3); :func:`side_by_side`). :class:`MultiViewFeature` splits it into the views and
concatenates one feature of each: view ``k``'s feature has its own foreground segmenter, so background
subtraction learns each camera's own background from a side-by-side background image. The joined
vector holds every camera's blocks, each L2-normalised, so each camera weighs alike.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

from how_policy.features.base import CompositeFeature, Feature, check_image

__all__ = ["MultiViewFeature", "side_by_side", "split_views"]


def side_by_side(views: Sequence[np.ndarray]) -> np.ndarray:
    """One image of the views (each (H, W, 3), the same shape) side by side, left to right."""
    views = [np.asarray(v) for v in views]
    if not views or any(v.shape != views[0].shape for v in views):
        raise ValueError(f"side_by_side needs one or more views of one shape, got shapes {[v.shape for v in views]}")
    return views[0].copy() if len(views) == 1 else np.concatenate(views, axis=1)


def split_views(image: np.ndarray, views: int, what: str = "image") -> list[np.ndarray]:
    """The ``views`` equal-width views of a side-by-side ``image``."""
    image = check_image(image, what)
    if image.shape[1] % views:
        raise ValueError(f"{what}: width {image.shape[1]} is not {views} views side by side (a multiple of {views})")
    return np.split(image, views, axis=1)


class MultiViewFeature(Feature):
    """The features of ``views`` views side by side, joined (module doc).

    :param make: builds one view's feature (called ``views`` times: each view has its own state).
    :param views: the number of views (cameras), 2 or more.
    """

    def __init__(self, make: Callable[[], CompositeFeature], views: int) -> None:
        if isinstance(views, bool) or not isinstance(views, (int, np.integer)) or views < 2:
            raise ValueError(f"views must be an integer >= 2 (one view is the plain feature), got {views!r}")
        self.views = int(views)
        self.features = [make() for _ in range(self.views)]
        self.name = self.features[0].name

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, views={self.views})"

    @property
    def needs_background(self) -> bool:
        return self.features[0].needs_background

    def _split_all(self, images: Sequence[np.ndarray] | np.ndarray, what: str) -> list[list[np.ndarray]]:
        if isinstance(images, np.ndarray) and images.ndim == 3:
            images = [images]
        per_image = [split_views(im, self.views, f"{what}[{i}]") for i, im in enumerate(images)]
        if not per_image:
            raise ValueError(f"{what}: no image given")
        return [[views[k] for views in per_image] for k in range(self.views)]

    def set_background(self, images: Sequence[np.ndarray] | np.ndarray) -> None:
        """Each view's feature learns its part of the side-by-side background image(s)."""
        for feat, views in zip(self.features, self._split_all(images, "background images")):
            feat.set_background(views)

    def fit(self, images: Sequence[np.ndarray] | np.ndarray) -> "MultiViewFeature":
        for feat, views in zip(self.features, self._split_all(images, "images")):
            feat.fit(views)
        return self

    def __call__(self, image: np.ndarray) -> np.ndarray:
        return np.concatenate([feat(view) for feat, view in zip(self.features, split_views(image, self.views))])

    def dim(self, image_shape: Sequence[int]) -> int:
        return self.views * self.features[0].dim(image_shape)

    def foreground_mask(self, image: np.ndarray) -> np.ndarray:
        """Boolean (H, views * W) foreground masks of the views, side by side."""
        return np.concatenate([feat.foreground_mask(view)
                               for feat, view in zip(self.features, split_views(image, self.views))], axis=1)

    def config(self) -> dict[str, Any]:
        one = self.features[0].config()
        return {"name": one["name"], "params": one["params"], "views": self.views,
                "state": {"views": [feat.config()["state"] for feat in self.features]}}

"""Image features of the HOW visual-feedback-dictionary controller.

Blocks (each L2-normalised, concatenated in the order named):

* ``"how"``: histogram of oriented wrinkles (Jia et al. 2018, Algorithm 1): foreground mask (background
  subtraction, or the colour GMM), Gabor bank energies (3 wavelengths x 4 orientations),
  grids 1, 2, 4, 8 -> 1020 values.
* ``"hog"``: ``cv2.HOGDescriptor`` on a 128x128 grayscale resize -> 1764 values.
* ``"color"``: hue-saturation histogram (16 x 8) of the foreground pixels -> 128 values.

Any ``"+"``-combination is accepted, e.g. ``"how+hog"`` (2784 values) or ``"how+hog+color"`` (2912).
Dimensions do not depend on the image size. ``views=k`` (k >= 2) reads ``k`` cameras' views side by
side and joins one such feature per view (:mod:`how_policy.features.views`; k times the values).

Example:

    feat = make_feature("how+hog", method="fast")
    feat.set_background(empty_table)   # the scene without the cloth (segmentation="mog2", the default)
    feat.fit(calibration_images)       # optional: fits the colour mixture of segmentation="gmm"
    s = feat(image)                    # (H, W, 3) uint8 RGB -> float32 vector of length feat.dim(image.shape)
    same = feature_from_config(json.loads(json.dumps(feat.config())))

Parameters (keyword arguments of :func:`make_feature`; each applies to the blocks that use it):

* HOW: ``wavelengths=(4.0, 8.0, 16.0)`` (pixels of a 128-px image), ``orientations=4``, ``sigma=0.56``
  (x wavelength), ``gamma=0.5``, ``kernel_radius=3.0``, ``window_sigmas=3.0``, ``samples_per_cell=4``,
  ``grids=(1, 2, 4, 8)``, ``method="fast"`` or ``"reference"``.
* HOG: ``hog_size=128``, ``hog_cell=16``, ``hog_block_cells=2``, ``hog_stride_cells=1``, ``hog_bins=9``.
* colour: ``color_bins=(16, 8)``.
* foreground (HOW and colour): ``segmentation="mog2"`` (background subtraction, see
  :mod:`how_policy.features.background`; the feature then needs ``feature.set_background(image)`` with the
  scene without the cloth before it is applied) or ``"gmm"`` (the colour mixture fitted by ``fit``, see
  :mod:`how_policy.features.foreground`); ``fg_size=128`` (segmentation resolution, both); colour mixture:
  ``fg_components=3``, ``fg_bits=5``, ``fg_max_pixels=5000``, ``fg_border=0.05``, ``fg_reg_covar=16.0``;
  background subtraction: ``bg_history=20``, ``bg_var_threshold=16.0``, ``bg_frames=20``, ``bg_noise=2.0``,
  ``bg_open=0``; ``seed=0``. A config without ``segmentation`` (written before it existed) loads as
  ``"gmm"`` (:func:`upgrade_config`).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

from how_policy.features.background import ForegroundMOG2
from how_policy.features.base import (
    FOREGROUND_PARAMS,
    LEGACY_SEGMENTATION,
    SEGMENTATIONS,
    MIN_SIZE,
    CompositeFeature,
    Feature,
    FeatureBlock,
    check_image,
)
from how_policy.features.color import ColorBlock
from how_policy.features.foreground import ForegroundGMM
from how_policy.features.gabor import GaborBank
from how_policy.features.hog import HOGBlock
from how_policy.features.how import HOWBlock
from how_policy.features.views import MultiViewFeature, side_by_side, split_views

__all__ = [
    "Feature",
    "CompositeFeature",
    "FeatureBlock",
    "ForegroundGMM",
    "ForegroundMOG2",
    "SEGMENTATIONS",
    "upgrade_config",
    "GaborBank",
    "HOWBlock",
    "HOGBlock",
    "ColorBlock",
    "MIN_SIZE",
    "MultiViewFeature",
    "side_by_side",
    "split_views",
    "make_feature",
    "available_features",
    "feature_from_config",
    "check_image",
]

_BLOCKS: dict[str, type[FeatureBlock]] = {"how": HOWBlock, "hog": HOGBlock, "color": ColorBlock}
_PAPER_COMBINATIONS = ["how+hog", "how+hog+color"]


def available_features() -> list[str]:
    """Base block names plus the combinations used in the paper; any ``"+"``-combination of the base
    names (each at most once) is accepted by :func:`make_feature`."""
    return list(_BLOCKS) + _PAPER_COMBINATIONS


def _parse_name(name: str) -> list[str]:
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"feature name must be a non-empty string such as 'how+hog', got {name!r}")
    parts = [p.strip().lower() for p in name.split("+")]
    for p in parts:
        if p not in _BLOCKS:
            raise ValueError(
                f"unknown feature {p!r} in {name!r}; available blocks: {sorted(_BLOCKS)} "
                "(combine with '+', e.g. 'how+hog')"
            )
    if len(set(parts)) != len(parts):
        raise ValueError(f"feature name {name!r} repeats a block")
    return parts


def _check_param(name: str, value: Any, default: Any) -> None:
    """A parameter has the kind of its default: int, finite real, str, or a sequence of those."""
    if isinstance(default, (tuple, list)):
        if isinstance(value, (str, bytes)) or not isinstance(value, (tuple, list)) or not value:
            raise ValueError(f"feature parameter {name} must be a non-empty sequence like {default!r}, got {value!r}")
        for i, v in enumerate(value):
            _check_param(f"{name}[{i}]", v, default[0])
        return
    if isinstance(default, str):
        ok = isinstance(value, str)
        kind = "a string"
    elif isinstance(default, bool):
        ok, kind = isinstance(value, bool), "True or False"
    elif isinstance(default, numbers.Integral):
        ok, kind = isinstance(value, numbers.Integral) and not isinstance(value, bool), "an integer"
    else:
        ok = (isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value))
        kind = "a finite real number"
    if not ok:
        raise ValueError(f"feature parameter {name} must be {kind} (default {default!r}), got {value!r}")


def make_feature(name: str, views: int = 1, **params: Any) -> CompositeFeature | MultiViewFeature:
    """Build a feature from its name (``"how"``, ``"hog"``, ``"color"`` or a ``"+"``-combination).

    :param name: block names joined by ``"+"``; the output concatenates them in this order.
    :param views: how many cameras' views lie side by side in each image (1: one camera; more: a
        :class:`MultiViewFeature` of one such feature per view).
    :param params: parameters of the blocks (see the module docstring); unknown names raise ``ValueError``.
    :return: the feature (unfitted: its foreground mixture is fitted by ``fit`` or on the first image).
    """
    if isinstance(views, bool) or not isinstance(views, numbers.Integral) or views < 1:
        raise ValueError(f"views must be an integer >= 1 (cameras side by side), got {views!r}")
    if views > 1:
        return MultiViewFeature(lambda: make_feature(name, **params), int(views))
    parts = _parse_name(name)
    classes = [_BLOCKS[p] for p in parts]
    accepted: dict[str, Any] = {}
    for cls in classes:
        accepted.update(cls.PARAMS)
    if any(cls.uses_foreground for cls in classes):
        accepted.update(FOREGROUND_PARAMS)
    unknown = sorted(set(params) - set(accepted))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for feature {name!r}; accepted: {sorted(accepted)}")
    for key, value in params.items():
        _check_param(key, value, accepted[key])
    if "segmentation" in params and params["segmentation"] not in SEGMENTATIONS:
        raise ValueError(f"feature parameter segmentation must be one of {SEGMENTATIONS}, "
                         f"got {params['segmentation']!r}")
    full = {**accepted, **params}
    blocks = [cls(**{k: full[k] for k in cls.PARAMS}) for cls in classes]
    return CompositeFeature("+".join(parts), blocks, full)


def _legacy_params(cfg: dict[str, Any]) -> dict[str, Any]:
    """The config's params, with ``segmentation="gmm"`` where a foreground feature's config lacks it."""
    params = dict(cfg.get("params", {}))
    if "segmentation" not in params and any(_BLOCKS[p].uses_foreground for p in _parse_name(cfg["name"])):
        params["segmentation"] = LEGACY_SEGMENTATION
    return params


def upgrade_config(cfg: dict[str, Any]) -> dict[str, Any]:
    """A config in today's form: every parameter present (defaults filled in), and ``segmentation="gmm"``
    where a config of a foreground feature (``how``/``color``) lacks it, as configs written before
    background subtraction existed do; their behaviour is unchanged."""
    if not isinstance(cfg, dict) or "name" not in cfg:
        raise ValueError("config must be a dict with a 'name' (as produced by Feature.config())")
    params = make_feature(cfg["name"], **_legacy_params(cfg)).config()["params"]  # views share their params
    return {**cfg, "params": params}


def feature_from_config(cfg: dict[str, Any]) -> CompositeFeature | MultiViewFeature:
    """Rebuild a feature from :meth:`Feature.config` (also after a JSON round trip); outputs are identical.
    A config without ``segmentation`` (from before background subtraction) gives the colour mixture;
    one without ``views`` one camera's feature."""
    if not isinstance(cfg, dict) or "name" not in cfg:
        raise ValueError("config must be a dict with a 'name' (as produced by Feature.config())")
    views = cfg.get("views", 1)
    feat = make_feature(cfg["name"], views=views, **_legacy_params(cfg))
    if isinstance(feat, MultiViewFeature):
        states = (cfg.get("state") or {}).get("views") or [None] * feat.views
        if len(states) != feat.views:
            raise ValueError(f"config: {feat.views} views but {len(states)} view states")
        for one, state in zip(feat.features, states):
            if one.foreground is not None:
                one.foreground.load_state((state or {}).get("foreground"))
        return feat
    state = (cfg.get("state") or {}).get("foreground")
    if feat.foreground is not None:
        feat.foreground.load_state(state)
    return feat

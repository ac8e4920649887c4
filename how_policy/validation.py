"""Input checks shared by the controllers and the dictionary: arrays, image batches, configs."""

from __future__ import annotations

import json
from typing import Any, Mapping, Sequence

import numpy as np

__all__ = ["canonical_json", "check_bool", "check_choice", "check_float_array", "check_image_batch", "check_integer",
           "check_number", "feature_config_of"]

# --------------------------------------------------------------------------------------------
# Input checks
# --------------------------------------------------------------------------------------------


def check_float_array(
    x: Any,
    name: str,
    *,
    ndim: int | tuple[int, ...] | None = None,
    shape: tuple[int | None, ...] | None = None,
    dtype: Any = np.float64,
    finite: bool = True,
) -> np.ndarray:
    """Convert ``x`` to a float array and check dimensions, shape and finiteness.

    ``shape`` may contain ``None`` for free axes. Raises ``ValueError`` with ``name`` in the
    message on any violation.
    """
    try:
        arr = np.asarray(x)
    except Exception as exc:  # pragma: no cover - exotic inputs
        raise ValueError(f"{name}: cannot convert to an array ({exc})") from exc
    if arr.dtype == object or not (
        np.issubdtype(arr.dtype, np.number) or arr.dtype == np.bool_
    ):
        raise ValueError(f"{name}: expected a numeric array, got dtype {arr.dtype}")
    if np.iscomplexobj(arr):
        raise ValueError(f"{name}: complex values are not supported")
    arr = arr.astype(dtype, copy=False)
    if ndim is not None:
        allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
        if arr.ndim not in allowed:
            raise ValueError(f"{name}: expected {' or '.join(map(str, allowed))}-D, got shape {arr.shape}")
    if shape is not None:
        if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
            want = "(" + ", ".join("?" if s is None else str(s) for s in shape) + ")"
            raise ValueError(f"{name}: expected shape {want}, got {arr.shape}")
    if finite and arr.size and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or infinite values")
    return arr


def check_number(name: str, value: Any, *, low: float, low_open: bool = False, high: float | None = None,
              high_open: bool = False, none: bool = True) -> float | None:
    """``value`` as a float in its bounds (``low_open`` / ``high_open``: that bound itself excluded;
    ``high`` None: no upper bound), or None where ``none`` allows it; else a ValueError naming
    ``name``, the value and what is allowed."""
    if value is None and none:
        return None
    upper = "inf)" if high is None else f"{high:g}{')' if high_open else ']'}"
    allowed = f"a number in {'(' if low_open else '['}{low:g}, {upper}" + (" or None (off)" if none else "")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not np.isfinite(value) or value < low or (low_open and value == low) \
            or (high is not None and (value > high or (high_open and value == high))):
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    return float(value)


def check_bool(name: str, value: Any) -> bool:
    """``value`` as a bool if it is one (Python or numpy), else a ValueError naming ``name``."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_image_batch(obs: Any, name: str = "observation") -> tuple[np.ndarray, bool]:
    """``(images (B, H, W, 3) uint8, was_single)`` from an image ``(H, W, 3)`` or a batch
    ``(B, H, W, 3)`` of uint8 RGB. Channel-first images and other dtypes are refused with a ValueError
    naming ``name``."""
    arr = np.asarray(obs)
    if arr.ndim not in (3, 4):
        raise ValueError(f"{name}: expected an image (H, W, 3) or a batch (B, H, W, 3), got shape {arr.shape}")
    if arr.shape[-1] != 3:
        hint = (f"; it looks channel-first: pass np.moveaxis({name}, {arr.ndim - 3}, -1)"
                if arr.shape[arr.ndim - 3] == 3 else "")
        raise ValueError(f"{name}: expected channel-last RGB images (H, W, 3), got shape {arr.shape}{hint}")
    if arr.dtype != np.uint8:
        raise ValueError(f"{name}: expected uint8 images (RGB, 0-255), got dtype {arr.dtype}")
    single = arr.ndim == 3
    if single:
        arr = arr[None]
    if arr.shape[0] == 0:
        raise ValueError(f"{name}: empty batch")
    return np.ascontiguousarray(arr), single


def check_integer(name: str, value: Any, *, low: float | None = None, high: float | None = None,
                  none: bool = False) -> int | None:
    """``value`` as an int in ``[low, high]`` (None: no bound), or None where ``none`` allows it; else a
    ValueError naming ``name``, the value and what is allowed."""
    if value is None and none:
        return None
    if low is not None and high is not None:
        allowed = f"an integer in [{low:g}, {high:g}]"
    elif low is not None:
        allowed = f"an integer >= {low:g}"
    else:
        allowed = "an integer" if high is None else f"an integer <= {high:g}"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{name} must be {'None or ' if none else ''}{allowed}, got {value!r}")
    return int(value)


def check_choice(name: str, value: Any, choices: Sequence[Any]) -> Any:
    """``value`` if it is one of ``choices``, else a ValueError naming ``name`` and the choices."""
    if isinstance(value, (list, dict, set)) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(repr(c) for c in choices)}, got {value!r}")
    return value


def canonical_json(obj: Any) -> str:
    """JSON text with sorted keys after a JSON round trip (tuples become lists)."""
    try:
        return json.dumps(json.loads(json.dumps(obj)), sort_keys=True, separators=(",", ":"))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"not JSON-serialisable: {exc}") from exc


def feature_config_of(feature_or_config: Any) -> dict:
    """``feature.config()`` for a feature object, or the dict itself."""
    if isinstance(feature_or_config, Mapping):
        return dict(feature_or_config)
    cfg = getattr(feature_or_config, "config", None)
    if not callable(cfg):
        raise ValueError("expected a feature object with .config() or a feature config dict")
    out = cfg()
    if not isinstance(out, Mapping):
        raise ValueError("feature.config() must return a dict")
    return dict(out)

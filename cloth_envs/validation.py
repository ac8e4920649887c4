"""Argument checks shared by the envs, the simulator and the materials.

Each check returns the value in its canonical type, or raises ``TypeError`` (wrong kind of value)
or ``ValueError`` (right kind, outside the allowed range) with a message that names the argument,
the value given and what is allowed. ``bool`` is never accepted as a number: ``True`` as a
stiffness or a size is a mistake, not a 1.
"""

from __future__ import annotations

import difflib
import inspect
import math
import numbers
from typing import Any, Sequence

import numpy as np

__all__ = ["check_real", "check_positive", "check_nonnegative", "check_interval", "check_range", "check_int",
           "check_bool", "check_choice", "check_image_size_arg", "check_instance", "check_keys", "check_keywords"]


def check_real(name: str, value: Any) -> float:
    """A finite real number (int or float, numpy scalars included; not bool, complex or str)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    out = float(value)
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return out


def check_positive(name: str, value: Any) -> float:
    """A finite real number > 0."""
    out = check_real(name, value)
    if not out > 0:
        raise ValueError(f"{name} must be > 0 (finite), got {value!r}")
    return out


def check_nonnegative(name: str, value: Any) -> float:
    """A finite real number >= 0."""
    out = check_real(name, value)
    if not out >= 0:
        raise ValueError(f"{name} must be >= 0 (finite), got {value!r}")
    return out


def check_interval(name: str, value: Any, low: float, high: float, *, low_open: bool = False,
                   high_open: bool = False) -> float:
    """A finite real number in [low, high] (either end open on request)."""
    out = check_real(name, value)
    above = out > low if low_open else out >= low
    below = out < high if high_open else out <= high
    if not (above and below):
        allowed = f"{'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
        raise ValueError(f"{name} must lie in {allowed}, got {value!r}")
    return out


def check_range(name: str, value: Any, *, minimum: float = 0.0, strict: bool = True) -> tuple[float, float]:
    """A (low, high) pair of finite reals with ``minimum < low <= high`` (``<=`` minimum unless strict)."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) and not isinstance(value, np.ndarray):
        raise TypeError(f"{name} must be a (low, high) pair, got {value!r} ({type(value).__name__})")
    if len(value) != 2:
        raise ValueError(f"{name} must be a (low, high) pair, got {len(value)} values: {value!r}")
    low, high = (check_real(f"{name}[{i}]", v) for i, v in enumerate(value))
    bound = f"> {minimum}" if strict else f">= {minimum}"
    if not (low > minimum if strict else low >= minimum):
        raise ValueError(f"{name} must be a (low, high) pair with low {bound} and low <= high, got {value!r}")
    if low > high:
        raise ValueError(f"{name} must be ordered (low <= high), got {value!r}")
    return low, high


def check_int(name: str, value: Any, minimum: int | None = None, maximum: int | None = None) -> int:
    """An integer (an integral float such as 10.0 is accepted; 2.5, bool and str are not)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    if not isinstance(value, numbers.Integral):
        if not (math.isfinite(float(value)) and float(value).is_integer()):
            raise ValueError(f"{name} must be an integer, got {value!r} (it would be truncated)")
    out = int(value)
    if (minimum is not None and out < minimum) or (maximum is not None and out > maximum):
        lo = "-inf" if minimum is None else minimum
        hi = "inf" if maximum is None else maximum
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    return out


def check_bool(name: str, value: Any) -> bool:
    """True or False (numpy bools too); 0, 1, "yes" are refused."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r} ({type(value).__name__})")
    return bool(value)


def check_choice(name: str, value: Any, choices: Sequence[Any]) -> Any:
    """One of ``choices`` (compared by equality; unhashable values are refused cleanly)."""
    try:
        ok = any(isinstance(value, type(c)) and value == c for c in choices)
    except Exception:  # an array compared to a str, say
        ok = False
    if not ok:
        raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")
    return value


def check_instance(name: str, value: Any, types: type | tuple[type, ...], allowed: str) -> Any:
    """``value`` if it is an instance of ``types``; ``allowed`` describes them for the message."""
    if not isinstance(value, types):
        raise TypeError(f"{name} must be {allowed}, got {value!r} ({type(value).__name__})")
    return value


def check_image_size_arg(name: str, value: Any, max_size: tuple[int, int], min_size: int = 16) -> tuple[int, int]:
    """An image size: an int (square) or a (height, width) pair of ints, within the given limits."""
    scalar = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    if scalar:
        pair: Sequence[Any] = (value, value)
    elif isinstance(value, (tuple, list, np.ndarray)) and not isinstance(value, (str, bytes)):
        pair = list(value)
        if len(pair) != 2:
            raise ValueError(f"{name} must be an int or a (height, width) pair, got {value!r}")
    else:
        raise TypeError(f"{name} must be an int or a (height, width) pair of ints, got {value!r} "
                        f"({type(value).__name__})")
    height, width = (check_int(name if scalar else f"{name}[{i}]", v) for i, v in enumerate(pair))
    if not (min_size <= height <= max_size[0] and min_size <= width <= max_size[1]):
        raise ValueError(f"{name} (height, width)={(height, width)} must lie within {min_size}x{min_size} and "
                         f"{max_size[0]}x{max_size[1]}, got {value!r}")
    return height, width


def check_keys(name: str, value: Any, allowed: Sequence[str]) -> Any:
    """A mapping whose keys are all in ``allowed``; else ValueError (TypeError for a non-mapping) naming
    ``name``, the unknown key, the closest allowed one and every allowed key."""
    from collections.abc import Mapping

    if not isinstance(value, Mapping):
        raise TypeError(f"{name} must be a mapping with keys {list(allowed)}, got {value!r}")
    for k in value:
        if k not in allowed:
            near = difflib.get_close_matches(str(k), [str(a) for a in allowed], n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise ValueError(f"{name}: unknown key {k!r}{hint} (allowed: {list(allowed)})")
    return value


def check_keywords(cls: type, unknown: dict[str, Any]) -> None:
    """Raise ``TypeError`` for keyword arguments that no ``__init__`` of ``cls``'s classes takes,
    naming the closest accepted keyword and every one that ``cls`` accepts."""
    if not unknown:
        return
    accepted = sorted({name for klass in cls.__mro__ if "__init__" in vars(klass)
                       for name, p in inspect.signature(vars(klass)["__init__"]).parameters.items()
                       if name != "self" and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)})
    parts = []
    for name in sorted(unknown):
        close = difflib.get_close_matches(name, accepted, n=1)
        parts.append(f"{name!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
    raise TypeError(f"{cls.__name__} got unknown keyword argument{'s' if len(parts) > 1 else ''} {', '.join(parts)}; "
                    f"it accepts {', '.join(accepted)}")

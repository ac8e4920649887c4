"""From velocities to env actions: conversion, saturation, the held edge's length, a speed cap.

The env action is a displacement per control step in units of ``max_step``:
``action = (v / control_rate) / max_step``, saturated to ``[-1, 1]`` and returned as float32.
:func:`shape_actions` is the one step every servo of this package turns its velocities into actions
with (the feature servos of :mod:`how_policy.servo` and :class:`how_policy.meeting.HandMeetingServo`);
the other functions are its parts.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cap_actions", "keep_distance", "shape_actions", "velocity_to_action"]


def velocity_to_action(
    velocity: np.ndarray,
    control_rate: float,
    max_step: float | np.ndarray,
    saturation: str,
) -> np.ndarray:
    """Convert velocities ``(..., n_dof)`` (units/s) into env actions in ``[-1, 1]`` (float32).

    ``displacement = v / control_rate``; ``action = displacement / max_step``. ``saturation``:
    ``"scale"`` shrinks each action vector uniformly until its largest component is 1 (keeps
    the direction), ``"clip"`` clips components independently.
    """
    v = np.asarray(velocity, dtype=np.float64)
    act = v / float(control_rate) / np.asarray(max_step, dtype=np.float64)
    if saturation == "scale":
        peak = np.max(np.abs(act), axis=-1, keepdims=True)
        act = act / np.maximum(peak, 1.0)
    elif saturation != "clip":
        raise ValueError(f"saturation must be 'scale' or 'clip', got {saturation!r}")
    return np.clip(act, -1.0, 1.0).astype(np.float32)


def keep_distance(actions: np.ndarray, positions: np.ndarray, separations: np.ndarray, max_step: float | np.ndarray,
                  skip: np.ndarray) -> np.ndarray:
    """Actions ``(B, 6)`` of two 3-D grippers corrected so that each env's grippers end the step at the
    distance ``separations[b]``; the mean displacement is kept and only the difference changes, then the
    action is saturated again. ``positions`` ``(B, 6)``: the grippers now; envs where ``skip`` is true,
    or whose separation or corrected difference is zero, are left alone."""
    out = actions.astype(np.float64)
    ms = np.broadcast_to(np.asarray(max_step, np.float64), (6,)).reshape(2, 3)
    for b in range(actions.shape[0]):
        if skip[b] or separations[b] == 0.0:
            continue
        p = positions[b].reshape(2, 3)
        w = p[0] - p[1]
        d = out[b].reshape(2, 3) * ms
        mean, diff = d.mean(axis=0), d[0] - d[1]
        after = w + diff
        length = float(np.linalg.norm(after))
        if length == 0.0:
            continue
        diff = after * (separations[b] / length) - w
        d = np.stack([mean + diff / 2, mean - diff / 2]) / ms
        out[b] = (d / max(1.0, float(np.abs(d).max()))).ravel()
    return out.astype(np.float32)


def cap_actions(actions: np.ndarray, cap: np.ndarray) -> np.ndarray:
    """Each action ``(B, n)`` scaled down so that its largest component is at most ``cap[b]``."""
    if not np.any(cap < 1.0):
        return actions
    peak = np.max(np.abs(actions), axis=1)
    return (actions * np.minimum(1.0, cap / np.maximum(peak, 1e-30))[:, None]).astype(np.float32)


def shape_actions(
    velocity: np.ndarray,
    control_rate: float,
    max_step: float | np.ndarray,
    saturation: str,
    *,
    held_edge: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
    cap: np.ndarray | None = None,
) -> np.ndarray:
    """The env actions (float32, ``[-1, 1]``) for velocities ``(..., n_dof)`` in units/s, in three steps:
    :func:`velocity_to_action` (conversion and ``saturation``); with ``held_edge`` = ``(positions,
    separations, skip)``, :func:`keep_distance` (two 3-D grippers kept at ``separations``, batches
    ``(B, 6)`` only); with ``cap`` ``(B,)``, :func:`cap_actions` (each action's largest component at
    most ``cap[b]``)."""
    actions = velocity_to_action(velocity, control_rate, max_step, saturation)
    if held_edge is not None:
        positions, separations, skip = held_edge
        actions = keep_distance(actions, positions, separations, max_step, skip)
    if cap is not None:
        actions = cap_actions(actions, cap)
    return actions

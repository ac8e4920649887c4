"""One env's progress along a goal list: which goal the servo aims at, when a goal counts as reached,
and the final approach on the last goal of a sequence; :class:`StepTargets`, the targets of one step.

The goal of a ``"sequence"`` (the paper's f_h2, ``i* = argmin_i (c(m_i) - λ F(s - s_i))``) is read as
``i* = argmin_{i remaining} (c_i + |s - s_i| / |s_0 - s_i|)``: the goal's current feature error made
dimensionless by its error at the episode's first step. Without costs the goals are visited in their
order. A goal is removed once its relative error falls below ``reach_tol`` or the servo has converged
on it (:func:`stalled`), and the choice is redone in the same step; the last goal is never left by the
stall rule, and once it is reached it stays the target. A goal of a ``"set"`` is chosen by feature error,
or with ``set_choice_rows`` by the grey levels of the images' top rows (:func:`top_rows_grey`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .settings import FinalApproach, GoalSchedule

__all__ = ["GoalProgress", "StepTargets", "stalled", "top_rows_grey"]


def stalled(schedule: GoalSchedule, history: Sequence[float], speeds: Sequence[float]) -> bool:
    """Whether the servo has converged on a goal, from the goal's relative errors ``history`` and the
    speeds ``speeds`` commanded since it became the target.

    Converged: more than ``stall_window`` steps on the goal; the smallest error of the last
    ``stall_window`` steps is not below ``(1 - stall_progress)`` times the smallest one before them;
    the last commanded speed is at most ``stall_speed`` times the first; and (``stall_drop`` > 0) the
    error has fallen to at most ``(1 - stall_drop)`` times its first value."""
    w = schedule.stall_window
    if w == 0 or len(history) <= w:
        return False
    if speeds and speeds[-1] > schedule.stall_speed * speeds[0]:
        return False
    if schedule.stall_drop > 0 and min(history) > (1.0 - schedule.stall_drop) * history[0]:
        return False
    return min(history[-w:]) >= (1.0 - schedule.stall_progress) * min(history[:-w])


@dataclass
class GoalProgress:
    """One env's progress along its goals in an episode.

    :param remaining: bool ``(M,)``, the goals of a sequence not yet reached (None: not started).
    :param initial_error: ``(M,)``, each goal's feature error at the first step.
    :param history: the relative errors of the target since it became the target.
    :param speeds: the speeds commanded since the target became the target.
    :param active: the target at the last step (None: not stepped yet).
    :param reached: the goals removed as reached, in order.
    :param rel: the target's relative error at the last step (sequence mode).
    :param approach_min: the smallest relative error on the last goal left (final approach).
    """

    remaining: np.ndarray | None = None
    initial_error: np.ndarray | None = None
    history: list[float] = field(default_factory=list)
    speeds: list[float] = field(default_factory=list)
    active: int | None = None
    reached: list[int] = field(default_factory=list)
    rel: float = float("nan")
    approach_min: float = float("inf")

    def choose(self, errors: np.ndarray, costs: np.ndarray | None, schedule: GoalSchedule) -> int:
        """The target of a sequence for this step, from every goal's feature error ``errors`` ``(M,)``;
        removes the goals reached on the way (see the module doc)."""
        if self.remaining is None:
            self.remaining = np.ones(errors.shape[0], dtype=bool)
            self.initial_error = errors.copy()
        rel = errors / np.maximum(self.initial_error, 1e-30)
        while True:
            live = np.flatnonzero(self.remaining)
            if live.size == 0:
                target = self.reached[-1]
                break
            target = int(live[0]) if costs is None else int(live[np.argmin(costs[live] + rel[live])])
            if self.active != target:
                self.history, self.speeds = [], []
            self.active = target
            self.history.append(float(rel[target]))
            reached = rel[target] < schedule.reach_tol
            if live.size > 1 and (reached or stalled(schedule, self.history, self.speeds)):
                self.remaining[target] = False
                self.reached.append(target)
                continue
            if reached:  # the last goal is reached: it stays the target
                self.remaining[target] = False
                self.reached.append(target)
            break
        self.rel = float(rel[target])
        self.active = target
        return target

    def on_last_goal(self) -> bool:
        """Whether at most one goal of the sequence is left."""
        return self.remaining is not None and int(self.remaining.sum()) <= 1

    def converged(self, schedule: GoalSchedule) -> bool:
        """:func:`stalled` on the target's errors and speeds so far."""
        return stalled(schedule, self.history, self.speeds)

    def approaching(self, approach: FinalApproach) -> bool:
        """Whether the servo is on the final approach of the last goal left (its smallest relative error
        so far below ``approach_error``); call once a step while on the last goal."""
        if approach.approach_error is None:
            return False
        self.approach_min = min(self.approach_min, self.rel)
        return self.approach_min < approach.approach_error

    def rose(self, approach: FinalApproach) -> bool:
        """Whether, on the final approach, the relative error rose ``approach_rise`` above its smallest."""
        return approach.approach_rise is not None and self.rel > (1.0 + approach.approach_rise) * self.approach_min


def top_rows_grey(images: np.ndarray, share: float | None) -> np.ndarray | None:
    """``(B, K)`` float32: the grey levels (channel means) of the top ``share`` of the rows of each
    image of a uint8 batch ``(B, H, W, 3)``, flattened (None when ``share`` is None)."""
    if share is None:
        return None
    rows = max(1, int(round(images.shape[1] * share)))
    return images[:, :rows].astype(np.float32).mean(axis=-1).reshape(images.shape[0], -1)


@dataclass
class StepTargets:
    """The goal targets of one servo step and where each env stands on its goals (stage 1 of the servo's
    step, :meth:`how_policy.servo.ServoPolicyBase._goal_stage`).

    :param goals: ``(B, D)``, the target features ``s*``.
    :param from_list: the targets come from the goal list (False: the observations' own goal images).
    :param final: ``(B,)`` bool, the target is a final goal (the last of a sequence; any goal of a single or set).
    :param last_left: ``(B,)`` bool, the target is the last goal left of a sequence.
    :param approach: ``(B,)`` bool, on the final approach of the last goal left.
    """

    goals: np.ndarray
    from_list: bool
    final: np.ndarray
    last_left: np.ndarray
    approach: np.ndarray

"""ClothHumanStretch-v0: keep a sheet stretched while a person moves their side (paper benchmark 3)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import EzPickle

from cloth_envs.human_env import HumanClothEnv
from cloth_envs.goals import Goal, rotate_about_line
from cloth_envs.human import Intention
from cloth_envs.validation import check_int, check_nonnegative, check_positive
from cloth_envs.metrics import aligned_distance

ROBOT_HELD = ("corner_mm", "corner_pm")
HUMAN_HELD = ("corner_mp", "corner_pp")
HOLD_HEIGHT = 0.25
SPREAD = 0.97  # the held corners sit at 97% of the flat side: stretched, not strained
DEVIATION_SCALE = 0.05  # shape deviation (m) that normalises to performance 0
# What the person does with their edge (offsets of the two hands, m). Each moves the edge far
# enough that a robot holding still distorts the sheet by more than the tolerance.
INTENTIONS = (
    Intention("shift_left", ([[-0.09, 0.0, 0.02], [-0.09, 0.0, 0.02]],)),
    Intention("shift_right", ([[0.09, 0.0, 0.0], [0.09, 0.0, 0.0]],)),
    Intention("raise_and_shift", ([[0.05, 0.0, 0.1], [0.05, 0.0, 0.1]],)),
    Intention("tilt", ([[0.0, 0.0, 0.07], [0.0, 0.0, -0.07]],)),
    Intention("turn", ([[0.04, 0.06, 0.0], [0.04, -0.06, 0.0]],)),
    Intention("toward_robot", ([[0.0, -0.1, 0.03], [0.0, -0.1, 0.03]],)),
    Intention("shift_and_back", ([[-0.08, 0.0, 0.0]] * 2, [[0.06, 0.0, 0.04]] * 2)),
)


SET_FRACTIONS = (0.5, 1.0, 1.5, 2.0)  # goal-set poses along each of the person's moves, and beyond


def person_offsets() -> list[tuple[str, np.ndarray]]:
    """The person's hand offsets of the goal set: none, then each intention's moves at
    :data:`SET_FRACTIONS` of the way from one keyframe to the next."""
    out = [("stretched", np.zeros((len(HUMAN_HELD), 3)))]
    for intention in INTENTIONS:
        previous = np.zeros((len(HUMAN_HELD), 3))
        for k, frame in enumerate(intention.keyframes):
            for fraction in SET_FRACTIONS:
                out.append((f"{intention.name}{k}@{fraction:g}", previous + fraction * (frame - previous)))
            previous = frame
    return out


def follow_edge(points: np.ndarray, start: np.ndarray, now: np.ndarray) -> np.ndarray:
    """``points`` moved rigidly with an edge that went from ``start`` (2, 3) to ``now``: the
    translation of its midpoint and the smallest rotation that turns its direction."""
    a, b = start[1] - start[0], now[1] - now[0]
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    axis = np.cross(a, b)
    angle = float(np.arctan2(np.linalg.norm(axis), a @ b))
    c0, c1 = start.mean(axis=0), now.mean(axis=0)
    if angle < 1e-12:
        return points + (c1 - c0)
    return c1 + rotate_about_line(points - c0, np.zeros(3), axis, angle)


class ClothHumanStretchEnv(HumanClothEnv):
    """Keep an unstretchable sheet stretched in the air while a person moves their side of it.

    At reset the sheet is held by four hands 0.25 m above the table, its corners at 97% of its flat
    side: the robot holds the near corners, the person the far ones. The person translates, raises,
    tilts or turns their edge (one of seven intentions, at their own pace, with pauses and tremor);
    the robot must follow so that the sheet keeps its stretched shape.

    - Action: ``Box(-1, 1, (6,), float32)``, the displacement of both robot grippers in units of
      ``max_step`` (0.02 m) per step at 10 Hz.
    - Observation: a 128x128x3 uint8 image by default (see ``obs_mode``).
    - Reward: ``normalized_performance`` = 1 - shape_deviation / 0.05 m at every step.
    - Metric: ``info["shape_deviation"]``, the mean particle distance (m) to the stretched shape of
      the reset after the best rigid alignment (sag and distortion, not where the sheet is);
      ``info["within_tolerance_fraction"]``, the share of the steps after the first second so far
      with deviation below ``tolerance``.
    - Success: ``within_tolerance_fraction >= 0.8`` (evaluated over the whole episode at its end).
    - Termination: none; the registered time limit is 80 steps; an unstable simulation truncates
      with ``info["sim_unstable"]``.
    - Goal: ``goal_mode="single"``, the stretched sheet at its reset pose (the person's hands where
      they started); ``goal_mode="set"``, goals that follow the person: that pose and the stretched
      sheet moved rigidly with the person's edge (:func:`follow_edge`) to each pose of the goal set
      (:func:`person_offsets`: 0.5, 1, 1.5 and 2 times each move of every intention, since a person
      may move farther than the intention's nominal offsets), the person's hands drawn where that
      goal has them; the controller picks the current one from the image.

    Version history (changes made under ``v0``; the rule for new ids: "Versioning" in
    ``docs/environments.md``):

    - v0 (0.1.0): first release; no expert or goal revision since.
    - 0.3.0: ``goal_mode="set"``, the goals that follow the person; the single goal, success and
      metrics are unchanged.
    - 0.3.0: the person's axes ``human_amplitude``, ``human_tug``, ``human_pause``, ``human_switch`` and
      ``human_hand_size`` (:class:`~cloth_envs.human_env.HumanClothEnv`); their defaults keep v0's episodes.

    Its own keywords (the others: :class:`~cloth_envs.human_env.HumanClothEnv` and :class:`~cloth_envs.env.ClothEnv`):

    :param tolerance: shape deviation counted as keeping the shape, metres.
    :param grace_steps: steps at the start not counted (the first second).
    :param position_noise: half-range of the random offset of the held sheet, metres.
    """

    default_material = "unstretchable"
    _episode_state_attrs = HumanClothEnv._episode_state_attrs + ("_reference", "_robot_start", "_within", "_counted")
    goal_modes = ("single", "set")
    max_goals = len(person_offsets())  # the goal set
    human_keypoints = HUMAN_HELD
    human_side = (0.0, 1.0)
    intentions = INTENTIONS

    def __init__(self, tolerance: float = 0.012, grace_steps: int = 10, position_noise: float = 0.03,
                 **kwargs: Any) -> None:
        tolerance = check_positive("tolerance", tolerance)
        grace_steps = check_int("grace_steps", grace_steps, minimum=0)
        position_noise = check_nonnegative("position_noise", position_noise)
        super().__init__(**kwargs)
        EzPickle.__init__(self, tolerance=tolerance, grace_steps=grace_steps, position_noise=position_noise,
                          **kwargs)
        self.tolerance = tolerance
        self.grace_steps = grace_steps
        self.position_noise = position_noise
        self._within = 0
        self._counted = 0

    def _setup_episode(self) -> None:
        # The sheet takes its stretched, slightly sagging shape: the reference.
        self._hold_in_air(ROBOT_HELD, HOLD_HEIGHT, spread=SPREAD, settle_time=0.4)
        self._reference = self.sim.particle_positions()
        self._robot_start = self.robot_gripper_positions()
        self._within = self._counted = 0

    def _make_goals(self, mode: str) -> list[Goal]:
        offsets = person_offsets() if mode == "set" else person_offsets()[:1]
        goals = []
        for name, offset in offsets:
            hands = self._human_start + offset
            particles = follow_edge(self._reference, self._human_start, hands)
            robot = follow_edge(self._robot_start, self._human_start, hands)
            goals.append(Goal(name, particles, robot, hands, tolerance=self.tolerance))
        return goals

    def _performance_start(self) -> float:
        return -DEVIATION_SCALE

    def _deviation(self) -> float:
        return aligned_distance(self.sim.particle_positions(), self._reference)

    def _after_control_step(self) -> None:
        if self.elapsed_steps > self.grace_steps:
            self._counted += 1
            self._within += self._deviation() < self.tolerance

    def _performance(self) -> tuple[float, dict[str, float]]:
        deviation = self._deviation()
        fraction = self._within / self._counted if self._counted else 0.0
        return -deviation, {"shape_deviation": deviation, "within_tolerance_fraction": fraction}

    def _is_success(self, terms: dict[str, float]) -> bool:
        return self._counted > 0 and terms["within_tolerance_fraction"] >= 0.8

    def expert_targets(self) -> np.ndarray:
        """Privileged: the robot corners moved rigidly with the person's edge."""
        return follow_edge(self._robot_start, self._human_start, self.next_human_positions())

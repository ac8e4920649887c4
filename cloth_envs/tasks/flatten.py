"""ClothFlatten-v0: spread a crumpled cloth flat (the seed paper's benchmark 4)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import EzPickle

from cloth_envs.env import ClothEnv
from cloth_envs.experts import LAY_DOWN_OVERSHOOT, check_lay_down_stages, lay_down_goals, lay_down_to_goal
from cloth_envs.goals import Goal
from cloth_envs.metrics import covered_area
from cloth_envs.validation import check_interval, check_nonnegative, check_range

HELD = ("corner_mm", "corner_pm")  # the edge nearest the camera
FAR = ("corner_mp", "corner_pp")
# Mean particle distance (m) at which a goal counts as reached: above what the expert's flattened
# cloth keeps from the flat goal and a hanging cloth from the straight-down geometry, far below a
# cloth on the table's distance to it (figures in docs/environments.md).
GOAL_TOLERANCE = 0.035
LIFT_TOLERANCE = 0.06
# Cloth lengths beyond the goal where the expert's lay-down starts: further out than the carried
# goal's (LAY_DOWN_OVERSHOOT) pulls the laid cloth taut under every physics draw.
EXPERT_OVERSHOOT = 1.6


class ClothFlattenEnv(ClothEnv):
    """Flatten a crumpled stretchable cloth held at two adjacent corners.

    At reset the cloth lies flat, the robot grasps two adjacent corners and a seeded random
    motion (lift, bring the corners together, move, lower) crumples it on the table. The goal is the
    flat cloth with the held corners where they were before crumpling.

    - Action: ``Box(-1, 1, (6,), float32)``, the displacement of both grippers (x, y, z each) in units
      of ``max_step`` (0.02 m) per step at 10 Hz; values outside [-1, 1] are clipped, NaN/inf or a
      wrong shape raise ``ValueError``.
    - Observation: a 128x128x3 uint8 image by default (see ``obs_mode``).
    - Reward: ``normalized_performance`` of the coverage at every step.
    - Metric: ``info["coverage"]``, the table area covered by the cloth seen from above relative to
      the flat cloth (overlaps count once). Performance p = coverage, p_max = 1.
    - Success: ``coverage > success_threshold``.
    - Termination: none; episodes end by the registered time limit (100 steps) or, with
      ``truncated=True`` and ``info["sim_unstable"]``, when the simulation goes unstable.
    - Goal: ``goal_image``, ``goal_particles`` (the flat cloth) and ``goal_gripper_positions`` r*;
      ``goal_mode="sequence"`` adds ``carried`` (hanging from the held corners above the start of
      the lay-down, beyond the goal) and, with ``intermediate_goals=("lifted", "carried")``, first
      ``lifted`` (hanging straight down from where it is held, the corners as far apart as when flat):
      the expert's lift, carry and lay-down as goals.

    Version history (changes made under ``v0``; the rule for new ids: "Versioning" in
    ``docs/environments.md``):

    - v0 (0.1.0): first release.
    - v0, expert revision 1 (0.3.0): the scripted expert starts its lay-down 1.6 cloth lengths beyond the
      goal (was 1.3, where the ``carried`` goal stays); the task's own episodes are unchanged, the
      expert's and its demonstrations differ.
    - 0.4.0: the keywords ``intermediate_goals`` and ``carried_overshoot`` (as ClothPlace-v0's); their
      defaults keep v0's episodes.

    Its own keywords (the others: :class:`~cloth_envs.env.ClothEnv`):

    :param success_threshold: coverage counted as success.
    :param crumple_height: (low, high) height range the corners are lifted to while crumpling, m.
    :param yaw_noise: half-range of the random rotation of the cloth before the crumple, radians.
    :param intermediate_goals: the goals of ``goal_mode="sequence"`` before the flat one, from
        ``("lifted", "carried")`` in that order (default ``("carried",)``).
    :param carried_overshoot: how far beyond the goal the ``carried`` goal holds the edge, in cloth
        lengths, from 0.5 to 2 (the scripted expert's own waypoints keep 1.6 whatever it is).
    """

    default_material = "stretchable"
    _episode_state_attrs = ClothEnv._episode_state_attrs + ("_flat",)

    def __init__(self, success_threshold: float = 0.95,
                 crumple_height: tuple[float, float] = (0.08, 0.25), yaw_noise: float = 0.15,
                 intermediate_goals: tuple[str, ...] = ("carried",), carried_overshoot: float = LAY_DOWN_OVERSHOOT,
                 **kwargs: Any) -> None:
        success_threshold = check_interval("success_threshold", success_threshold, 0.0, 1.0, low_open=True)
        crumple_height = check_range("crumple_height", crumple_height)
        yaw_noise = check_nonnegative("yaw_noise", yaw_noise)
        intermediate_goals = check_lay_down_stages("intermediate_goals", intermediate_goals)
        carried_overshoot = check_interval("carried_overshoot", carried_overshoot, 0.5, 2.0)
        super().__init__(**kwargs)
        EzPickle.__init__(self, success_threshold=success_threshold, crumple_height=crumple_height,
                          yaw_noise=yaw_noise, intermediate_goals=intermediate_goals,
                          carried_overshoot=carried_overshoot, **kwargs)
        self.intermediate_goals = intermediate_goals
        self.carried_overshoot = carried_overshoot
        self.success_threshold = success_threshold
        self.crumple_height = crumple_height
        self.yaw_noise = yaw_noise
        self._flat_area = covered_area(self.sim.flat_configuration(), self.sim.mesh.faces)

    def _setup_episode(self) -> None:
        rng, sim = self.np_random, self.sim
        flat = sim.flat_configuration((0.0, 0.0), rng.uniform(-self.yaw_noise, self.yaw_noise))
        sim.set_particle_positions(flat)
        self._hold(HELD)
        self._flat = flat
        # Crumple: lift, draw the corners together over a random spot, lower, let it settle.
        start = sim.gripper_positions()
        middle = start.mean(axis=0)
        spot = middle + np.append(rng.uniform(-0.1, 0.1, 2), 0.0)
        gap = rng.uniform(0.03, 0.15)
        direction = (start[1] - start[0]) / np.linalg.norm(start[1] - start[0])
        together = spot + np.outer([-0.5, 0.5], direction * gap)
        lifted = together.copy()
        lifted[:, 2] = rng.uniform(*self.crumple_height)
        lowered = together.copy()
        lowered[:, 2] = sim.cloth_height + rng.uniform(0.0, 0.03)
        for targets in (lifted, lowered):
            sim.step(targets, sim.substeps(0.4))
        sim.settle(sim.substeps(0.4))

    def _make_goals(self, mode: str) -> list[Goal]:
        final = Goal("flat", self._flat, self._flat[[self.sim.mesh.keypoints[k] for k in HELD]],
                     tolerance=GOAL_TOLERANCE, at_rest=True)
        return [final] if mode == "single" else lay_down_goals(self, HELD, FAR, final, LIFT_TOLERANCE,
                                                                        stages=self.intermediate_goals,
                                                                        overshoot=self.carried_overshoot)

    def _performance(self) -> tuple[float, dict[str, float]]:
        coverage = covered_area(self.sim.particle_positions(), self.sim.mesh.faces) / self._flat_area
        return coverage, {"coverage": coverage}

    def _performance_max(self) -> float:
        return 1.0

    def _is_success(self, terms: dict[str, float]) -> bool:
        return terms["coverage"] > self.success_threshold

    def expert_waypoints(self) -> list[np.ndarray]:
        return lay_down_to_goal(self, HELD, FAR, overshoot=EXPERT_OVERSHOOT)


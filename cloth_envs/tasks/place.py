"""ClothPlace-v0: lay a held cloth flat at a target pose (the seed paper's benchmark 5)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import EzPickle

from cloth_envs.env import ClothEnv
from cloth_envs.experts import LAY_DOWN_OVERSHOOT, check_lay_down_stages, lay_down_goals, lay_down_to_goal
from cloth_envs.goals import Goal
from cloth_envs.metrics import mean_distance
from cloth_envs.tasks.flatten import FAR, HELD, LIFT_TOLERANCE
from cloth_envs.validation import check_interval, check_nonnegative, check_positive


class ClothPlaceEnv(ClothEnv):
    """Place a cloth held in the air flat at a randomly drawn position and orientation.

    At reset the cloth lies flat at a random pose, the robot grasps two adjacent corners and lifts
    them to a random height, so the cloth hangs from the grippers. The goal is the flat cloth at
    another random pose on the table.

    - Action: ``Box(-1, 1, (6,), float32)``, the displacement of both grippers (x, y, z each) in units
      of ``max_step`` (0.02 m) per step at 10 Hz; values outside [-1, 1] are clipped, NaN/inf or a
      wrong shape raise ``ValueError``.
    - Observation: a 128x128x3 uint8 image by default (see ``obs_mode``).
    - Reward: ``normalized_performance`` of the placement distance at every step.
    - Metric: ``info["placement_distance"]``, the mean distance (m) of the particles to their target
      positions. Performance p = -placement_distance, p_max = 0.
    - Success: ``placement_distance < success_threshold``.
    - Termination: none; episodes end by the registered time limit (100 steps) or, with
      ``truncated=True`` and ``info["sim_unstable"]``, when the simulation goes unstable.
    - Goal: ``goal_image``, ``goal_particles`` (the flat cloth at the target pose),
      ``goal_gripper_positions`` r*, and ``target_pose`` (x, y, yaw); ``goal_mode="sequence"``
      adds ``lifted`` (hanging above where it is held) and ``carried`` (hanging above the start of
      the lay-down beyond the target).

    Version history (changes made under ``v0``; the rule for new ids: "Versioning" in
    ``docs/environments.md``):

    - v0 (0.1.0): first release; no expert or goal revision since.
    - 0.3.0: the keywords ``intermediate_goals`` and ``carried_overshoot``; their defaults keep v0's
      episodes.

    Its own keywords (the others: :class:`~cloth_envs.env.ClothEnv`):

    :param success_threshold: placement distance counted as success, metres.
    :param target_range: half-range of the target centre on the table, metres.
    :param yaw_range: half-range of start and target rotation, radians.
    :param intermediate_goals: the goals of ``goal_mode="sequence"`` before ``placed``, from
        ``("lifted", "carried")`` in that order. ``("carried",)`` (as ClothFlatten-v0's sequence)
        leaves out the lift straight up (the cloth already hangs at reset).
    :param carried_overshoot: how far beyond the target the ``carried`` goal holds the edge, in cloth
        lengths, from 0.5 to 2 (the start of the lay-down; the scripted expert's own waypoints keep
        1.3 whatever it is).
    """

    default_material = "stretchable"
    _episode_state_attrs = ClothEnv._episode_state_attrs + ("target_pose", "_target")

    def __init__(self, success_threshold: float = 0.035, target_range: float = 0.12,
                 yaw_range: float = 0.6, intermediate_goals: tuple[str, ...] = ("lifted", "carried"),
                 carried_overshoot: float = LAY_DOWN_OVERSHOOT, **kwargs: Any) -> None:
        success_threshold = check_positive("success_threshold", success_threshold)
        # The target is redrawn until it lies > 8 cm from the start: below a half-range of
        # 0.08 / (2 sqrt 2) = 0.028 m no draw is accepted, and near it few are (0.05 is the floor).
        # 0.3 keeps the cloth on the 0.9 m workspace.
        target_range = check_interval("target_range", target_range, 0.05, 0.3)
        yaw_range = check_nonnegative("yaw_range", yaw_range)
        intermediate_goals = check_lay_down_stages("intermediate_goals", intermediate_goals)
        carried_overshoot = check_interval("carried_overshoot", carried_overshoot, 0.5, 2.0)
        super().__init__(**kwargs)
        EzPickle.__init__(self, success_threshold=success_threshold, target_range=target_range,
                          yaw_range=yaw_range, intermediate_goals=intermediate_goals,
                          carried_overshoot=carried_overshoot, **kwargs)
        self.success_threshold = success_threshold
        self.target_range = target_range
        self.yaw_range = yaw_range
        self.intermediate_goals = intermediate_goals
        self.carried_overshoot = carried_overshoot
        self.target_pose = np.zeros(3)

    def _setup_episode(self) -> None:
        rng, sim = self.np_random, self.sim
        start_center = rng.uniform(-self.target_range, self.target_range, 2)
        sim.set_particle_positions(sim.flat_configuration(start_center, rng.uniform(-self.yaw_range, self.yaw_range)))
        self._hold(HELD)
        lifted = sim.gripper_positions()
        lifted[:, 2] = rng.uniform(0.08, 0.2)
        sim.step(lifted, sim.substeps(0.4))
        sim.settle(sim.substeps(0.3))
        while True:  # the target differs from the start by at least 8 cm
            center = rng.uniform(-self.target_range, self.target_range, 2)
            if np.linalg.norm(center - start_center) > 0.08:
                break
        yaw = rng.uniform(-self.yaw_range, self.yaw_range)
        self.target_pose = np.array([*center, yaw])
        self._target = sim.flat_configuration(center, yaw)

    def _make_goals(self, mode: str) -> list[Goal]:
        final = Goal("placed", self._target, self._target[[self.sim.mesh.keypoints[k] for k in HELD]],
                     tolerance=self.success_threshold, at_rest=True)
        return [final] if mode == "single" else lay_down_goals(self, HELD, FAR, final, LIFT_TOLERANCE,
                                                                        stages=self.intermediate_goals,
                                                                        overshoot=self.carried_overshoot)

    def _performance(self) -> tuple[float, dict[str, float]]:
        distance = mean_distance(self.sim.particle_positions(), self._target)
        return -distance, {"placement_distance": distance}

    def _is_success(self, terms: dict[str, float]) -> bool:
        return terms["placement_distance"] < self.success_threshold

    def expert_waypoints(self) -> list[np.ndarray]:
        return lay_down_to_goal(self, HELD, FAR)

"""ClothHumanFold-v0: fold a towel in half in the air together with a person (paper benchmark 1)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import EzPickle

from cloth_envs.human_env import HumanClothEnv
from cloth_envs.goals import Goal, folded_in_air
from cloth_envs.human import Intention
from cloth_envs.validation import check_interval, check_nonnegative, check_positive
from cloth_envs.metrics import mean_distance

ROBOT_HELD = ("corner_mm", "corner_pm")  # the near edge (-y)
HUMAN_HELD = ("corner_mp", "corner_pp")  # the far edge: partners of the robot's corners
HOLD_HEIGHT = 0.3
# The robot's corners stop this far (m, toward the robot) from the person's: two grasped vertices
# forced onto one point fight their own self-contact.
MEET_GAP = 0.012
# Where the person takes their edge (offsets of both hands, m): the robot must come to meet it.
INTENTIONS = (
    Intention("meet_middle", ([[0.0, -0.2, 0.0]] * 2,)),
    Intention("meet_near_person", ([[0.0, -0.1, 0.03]] * 2,)),
    Intention("meet_high", ([[0.0, -0.08, 0.08]] * 2, [[0.0, -0.16, 0.08]] * 2)),
    Intention("meet_left", ([[-0.06, -0.15, 0.0]] * 2,)),
)


class ClothHumanFoldEnv(HumanClothEnv):
    """Fold a towel held in the air in half, with a person holding the other edge.

    At reset a towel (``material="towel"``) is held spread out 0.3 m above the table: the robot
    holds the two near corners, the person's two hands the far ones. The person carries their edge
    toward a meeting place at their own pace (:class:`~cloth_envs.human.ScriptedHuman`: one of
    four intentions, pauses, tremor, sometimes a change of mind); the robot, from the image alone,
    must bring its corners to meet the person's so that the towel hangs folded in half from the four
    joined corners.

    - Action: ``Box(-1, 1, (6,), float32)``, the displacement of both robot grippers in units of
      ``max_step`` (0.02 m) per step at 10 Hz.
    - Observation: a 128x128x3 uint8 image by default (the hands show in it; see ``obs_mode``).
    - Reward: ``normalized_performance`` of the pair distance at every step.
    - Metric: ``info["pair_distance"]``, the mean distance (m) between mirrored particles of the two
      halves (0 when folded exactly), and ``info["corner_gap"]``, the mean distance between each
      robot corner and its partner in the person's hand. Performance p = -pair_distance, p_max = 0.
    - Success: ``pair_distance < success_threshold``.
    - Termination: none; the registered time limit is 80 steps; an unstable simulation truncates
      with ``info["sim_unstable"]``.
    - Goal: hidden (``goal_mode="set"``): one goal per intention of the person, the towel folded
      at that intention's meeting place with the hands there; the current goal is the nearest.

    Version history (changes made under ``v0``; the rule for new ids: "Versioning" in
    ``docs/environments.md``):

    - v0 (0.1.0): first release; no expert or goal revision since.
    - 0.3.0: the person's axes ``human_amplitude``, ``human_tug``, ``human_pause``, ``human_switch`` and
      ``human_hand_size`` (:class:`~cloth_envs.human_env.HumanClothEnv`); their defaults keep v0's episodes.
    - 0.4.0: the keyword ``meet_gap`` (where the goals put the robot's corners); its default keeps v0's
      episodes.

    Its own keywords (the others: :class:`~cloth_envs.human_env.HumanClothEnv` and :class:`~cloth_envs.env.ClothEnv`):

    :param success_threshold: pair distance counted as success, metres.
    :param position_noise: half-range of the random offset of the held towel, metres.
    :param meet_gap: how far (metres, -0.05 to 0.05) the goals' robot corners stop short of the person's
        hands, toward the robot; negative: past them (the success criterion does not change).
    """

    default_material = "towel"
    _episode_state_attrs = HumanClothEnv._episode_state_attrs + ("_flat",)
    default_goal_mode = "set"
    goal_modes = ("set", "single")
    human_keypoints = HUMAN_HELD
    human_side = (0.0, 1.0)
    intentions = INTENTIONS

    def __init__(self, success_threshold: float = 0.04, position_noise: float = 0.03, meet_gap: float = MEET_GAP,
                 **kwargs: Any) -> None:
        success_threshold = check_positive("success_threshold", success_threshold)
        position_noise = check_nonnegative("position_noise", position_noise)
        meet_gap = check_interval("meet_gap", meet_gap, -0.05, 0.05)
        super().__init__(**kwargs)
        EzPickle.__init__(self, success_threshold=success_threshold, position_noise=position_noise,
                          meet_gap=meet_gap, **kwargs)
        self.success_threshold = success_threshold
        self.position_noise = position_noise
        self.meet_gap = meet_gap
        self._moving, self._fixed = self.sim.mesh.mirror_pairs(axis=1)

    def _setup_episode(self) -> None:
        # The towel sags into its hanging shape before the person moves.
        self._flat = self._hold_in_air(ROBOT_HELD, HOLD_HEIGHT, settle_time=0.3)

    def _make_goals(self, mode: str) -> list[Goal]:
        keys = self.sim.mesh.keypoints
        fixed_edge = self._flat[[keys[k] for k in ROBOT_HELD]]
        intentions = INTENTIONS if mode == "set" else INTENTIONS[:1]
        goals = []
        for intention in intentions:
            hands = self._human_start + intention.final_offset
            robot = hands + [0.0, -self.meet_gap, 0.0]
            particles = folded_in_air(self._flat, self._moving, fixed_edge, robot, axis_of_fold=1,
                                      layer=2 * self.sim.config.vertex_radius)
            goals.append(Goal(intention.name, particles, robot, hands, tolerance=self.success_threshold))
        return goals

    def _performance(self) -> tuple[float, dict[str, float]]:
        p = self.sim.particle_positions()
        pair = mean_distance(p[self._moving], p[self._fixed])
        gap = mean_distance(self.robot_gripper_positions(), self.human_positions())
        return -pair, {"pair_distance": pair, "corner_gap": gap}

    def _is_success(self, terms: dict[str, float]) -> bool:
        return terms["pair_distance"] < self.success_threshold

    def expert_targets(self) -> np.ndarray:
        """Privileged: each robot corner to where its partner in the person's hand goes next."""
        return self.next_human_positions() + [0.0, -MEET_GAP, 0.0]

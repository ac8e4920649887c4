"""ClothHumanShirt-v0: fold a T-shirt's sleeves in, in order, while a person tugs it (paper benchmark 2)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import EzPickle

from cloth_envs.human_env import HumanClothEnv
from cloth_envs.goals import Goal, fold_part
from cloth_envs.human import Intention
from cloth_envs.mesh import ClothMesh, shirt_outline
from cloth_envs.validation import check_nonnegative

ROBOT_HELD = ("left_sleeve", "right_sleeve")
HUMAN_HELD = ("hem_center",)
# Mean particle distance (m) at which a goal of the sequence counts as reached: above what the
# scripted expert passes each goal by with the person tugging, below the distance to the next goal
# (figures in docs/environments.md).
GOAL_TOLERANCE = 0.025
# The person tugs the hem (offsets of the hand, m) and puts it back, at their own pace.
INTENTIONS = (
    Intention("tug_back", ([[0.0, 0.05, 0.02]], [[0.0, 0.005, 0.0]])),
    Intention("tug_left", ([[-0.045, 0.02, 0.02]], [[-0.01, 0.0, 0.0]])),
    Intention("tug_right", ([[0.045, 0.02, 0.02]], [[0.01, 0.0, 0.0]])),
    Intention("lift_and_set_down", ([[0.0, 0.0, 0.06]], [[0.0, 0.01, 0.0]])),
)


class ClothHumanShirtEnv(HumanClothEnv):
    """Fold a T-shirt's sleeves in, one after the other, while a person holds and tugs its hem.

    The T-shirt outline (:func:`~cloth_envs.mesh.shirt_outline`: body and two sleeves, one flex)
    lies flat on the table with a small random offset and turn, collar toward the camera. The
    robot holds the end of each sleeve; the person holds the middle of the hem and tugs it (one of
    four intentions, with pauses, tremor and sometimes a change of mind). The robot must take the
    shirt through the goal sequence ``left_upright``, ``left_in``, ``right_upright``, ``right_in``
    (each sleeve turned about its armpit-shoulder line to 90 degrees, then laid on the body).

    - Action: ``Box(-1, 1, (6,), float32)``, the displacement of both robot grippers in units of
      ``max_step`` (0.02 m) per step at 10 Hz.
    - Observation: a 128x128x3 uint8 image by default; ``rgb_goal`` shows the current goal.
    - Reward: ``normalized_performance`` of the sequence distance at every step.
    - Metric: ``info["sequence_distance"]``: the mean particle distance (m) to the current goal
      plus the distances between the goals still ahead (what is left of the path through the
      sequence); ``info["goal_distance"]``; ``info["goals_reached"]``. Performance
      p = -sequence_distance, p_max = 0.
    - Success: every goal reached in order (``goals_remaining == 0``); a goal counts as reached
      within 2.5 cm mean particle distance, then the next becomes current.
    - Termination: none; the registered time limit is 100 steps; an unstable simulation truncates
      with ``info["sim_unstable"]``.
    - Goal: ``goal_mode="sequence"`` with costs 0, 1, 2, 3.

    ``cloth_size`` and ``cloth_count`` set the grid spacing, ``cloth_size / (cloth_count - 1)``.

    Version history (changes made under ``v0``; the rule for new ids: "Versioning" in
    ``docs/environments.md``):

    - v0 (0.1.0): first release; no expert or goal revision since.
    - 0.3.0: the person's axes ``human_amplitude``, ``human_tug``, ``human_pause``, ``human_switch`` and
      ``human_hand_size`` (:class:`~cloth_envs.human_env.HumanClothEnv`); their defaults keep v0's episodes.

    Its own keywords (the others: :class:`~cloth_envs.human_env.HumanClothEnv` and :class:`~cloth_envs.env.ClothEnv`):

    :param position_noise: half-range of the random start offset, metres.
    :param yaw_noise: half-range of the random start turn, radians.
    """

    default_material = "stretchable"
    _episode_state_attrs = HumanClothEnv._episode_state_attrs + ("_flat", "_segments")
    default_goal_mode = "sequence"
    goal_modes = ("sequence",)
    human_keypoints = HUMAN_HELD
    human_side = (0.0, 1.0)
    intentions = INTENTIONS

    def __init__(self, position_noise: float = 0.02, yaw_noise: float = 0.1, **kwargs: Any) -> None:
        position_noise = check_nonnegative("position_noise", position_noise)
        yaw_noise = check_nonnegative("yaw_noise", yaw_noise)
        super().__init__(**kwargs)
        EzPickle.__init__(self, position_noise=position_noise, yaw_noise=yaw_noise, **kwargs)
        self.position_noise = position_noise
        self.yaw_noise = yaw_noise
        mesh = self.sim.mesh
        xs = mesh.vertices[:, 0]
        left_root, right_root = (mesh.vertices[mesh.keypoints["left_armpit"], 0],
                                 mesh.vertices[mesh.keypoints["right_armpit"], 0])
        self._sleeves = {"left": np.flatnonzero(xs < left_root - 1e-9), "right": np.flatnonzero(xs > right_root + 1e-9)}
        self._segments = np.zeros(0)

    def _make_mesh(self, size: float, count: int) -> ClothMesh:
        return shirt_outline(size, count)

    def _human_options(self) -> dict[str, Any]:
        return {"segment_time": (0.8, 1.6), "start_delay": (0.5, 2.5)}

    def _setup_episode(self) -> None:
        rng, sim = self.np_random, self.sim
        center = rng.uniform(-self.position_noise, self.position_noise, 2)
        flat = sim.flat_configuration(center, rng.uniform(-self.yaw_noise, self.yaw_noise))
        sim.set_particle_positions(flat)
        self._flat = flat
        self._hold(ROBOT_HELD)
        self._grasp_human()

    def _make_goals(self, mode: str) -> list[Goal]:
        sim, keys = self.sim, self.sim.mesh.keypoints
        layer = 2 * sim.config.vertex_radius
        particles, goals = self._flat, []
        for side in ("left", "right"):
            crease_point = self._flat[keys[f"{side}_armpit"]]
            crease_dir = self._flat[keys[f"{side}_shoulder"]] - crease_point
            for stage, fraction in (("upright", 0.5), ("in", 1.0)):
                folded = fold_part(particles, self._sleeves[side], crease_point, crease_dir, fraction, layer)
                goals.append(Goal(f"{side}_{stage}", folded, folded[[keys[k] for k in ROBOT_HELD]],
                                  self._human_start.copy(), tolerance=GOAL_TOLERANCE))
            particles = folded
        # What is left of the path after goal k: the distances between the goals still ahead.
        steps = [a.distance(b.particles) for a, b in zip(goals[:-1], goals[1:])]
        self._segments = np.append(np.cumsum(steps[::-1])[::-1], 0.0)
        return goals

    def _performance(self) -> tuple[float, dict[str, float]]:
        d = self.goal.distance(self.sim.particle_positions())
        remaining = 0.0 if not self.goals_remaining else d + self._segments[self.goal_index]
        return -remaining, {"sequence_distance": remaining, "goals_reached": float(len(self._reached))}

    def _is_success(self, terms: dict[str, float]) -> bool:
        return self.goals_remaining == 0

    def expert_waypoints(self) -> list[np.ndarray]:
        """Each sleeve end in turn through its goals' r*, lowered onto the body at the end."""
        waypoints = []
        for goal in self.goals:
            target = goal.robot_grippers.copy()
            if goal.name.endswith("_in"):
                target[:, 2] += 0.004
            waypoints.append(target)
        return waypoints

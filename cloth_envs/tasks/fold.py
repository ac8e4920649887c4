"""ClothFold-v0: fold a flat cloth in half (the seed paper's benchmark 6)."""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import EzPickle

from cloth_envs.env import ClothEnv
from cloth_envs.goals import Goal, fold_part
from cloth_envs.metrics import fold_distance
from cloth_envs.validation import check_interval, check_nonnegative, check_positive

HELD = ("corner_mp", "corner_pp")  # the far edge (+y in the cloth frame) folds onto the near one
INTERMEDIATE_TOLERANCE = 0.025  # mean particle distance (m) at which lifted/upright count as reached
OVERSHOOT = 0.04  # m: the "over" goal slides the folded half this far past the fold (as the expert does)
OVER_HEIGHT = 0.03  # m: height of the held edge at the "over" goal
STIFF_YOUNG = 4e4  # Pa: from this Young's modulus on, the expert lays the folded edge lower
STIFF_OVER_HEIGHT = 0.015  # m: the expert's height of the held edge over the fold, for a stiff cloth


class ClothFoldEnv(ClothEnv):
    """Fold a cloth lying flat on the table in half onto itself.

    The robot holds two adjacent corners of a flat stretchable cloth placed with a small random
    offset and rotation; the goal is that half of the cloth lying on the other half.

    - Action: ``Box(-1, 1, (6,), float32)``, the displacement of both grippers (x, y, z each) in units
      of ``max_step`` (0.02 m) per step at 10 Hz; values outside [-1, 1] are clipped, NaN/inf or a
      wrong shape raise ``ValueError``.
    - Observation: a 128x128x3 uint8 image by default (see ``obs_mode``).
    - Reward: ``normalized_performance`` of the fold metric at every step.
    - Metric: SoftGym's fold distance (m): mean distance between mirrored particle pairs plus 1.2 x
      the mean drift of the half that should stay (``info["fold_distance"]``, ``"pair_distance"``,
      ``"fixed_drift"``). Performance p = -fold_distance, p_max = 0.
    - Success: ``fold_distance < success_threshold``.
    - Termination: none; episodes end by the registered time limit (60 steps) or, with
      ``truncated=True`` and ``info["sim_unstable"]``, when the simulation goes unstable.
    - Goal: ``goal_image``, ``goal_particles`` (moving half on its mirror partners, one layer up) and
      ``goal_gripper_positions`` r*; also in the reset info. ``goal_mode="sequence"`` adds the half
      ``lifted`` (turned 45 degrees about the crease), ``upright`` (90 degrees) and ``over`` (laid
      over but slid 4 cm past the fold, its held edge ``over_height``, 3 cm, up).

    Version history (changes made under ``v0``; the rule for new ids: "Versioning" in
    ``docs/environments.md``):

    - v0 (0.1.0): first release.
    - v0, expert revision 1 (0.3.0): the scripted expert lays the folded edge from 1.5 cm over the fold
      (was 3 cm) on a cloth with a Young's modulus of 4e4 Pa or more, so that it folds the
      unstretchable cloth; the task's own episodes and the expert's on the default cloth are
      unchanged.
    - 0.4.0: the keyword ``over_height`` (the ``over`` goal's height of the held edge); its default
      keeps v0's episodes.

    Its own keywords (the others: :class:`~cloth_envs.env.ClothEnv`):

    :param success_threshold: fold distance counted as success, metres.
    :param position_noise: half-range of the random start offset, metres.
    :param yaw_noise: half-range of the random start rotation, radians.
    :param over_height: the height (metres, 0.005 to 0.05) of the held edge at the ``over`` goal of
        ``goal_mode="sequence"``: a stiff cloth laid from lower springs back less (the scripted expert
        keeps its own heights whatever it is).
    """

    default_material = "stretchable"
    held: ClassVar[tuple[str, str]] = HELD  # the keypoints the robot holds, gripper i the i-th
    _episode_state_attrs = ClothEnv._episode_state_attrs + ("_fixed_initial", "_flat")

    def __init__(self, success_threshold: float = 0.04, position_noise: float = 0.03,
                 yaw_noise: float = 0.2, over_height: float = OVER_HEIGHT, **kwargs: Any) -> None:
        success_threshold = check_positive("success_threshold", success_threshold)
        over_height = check_interval("over_height", over_height, 0.005, 0.05)
        position_noise = check_nonnegative("position_noise", position_noise)
        yaw_noise = check_nonnegative("yaw_noise", yaw_noise)
        super().__init__(**kwargs)
        EzPickle.__init__(self, success_threshold=success_threshold, position_noise=position_noise,
                          yaw_noise=yaw_noise, over_height=over_height, **kwargs)
        self.over_height = over_height
        self.success_threshold = success_threshold
        self.position_noise = position_noise
        self.yaw_noise = yaw_noise
        self._moving, self._fixed = self.sim.mesh.mirror_pairs(axis=1)

    def _setup_episode(self) -> None:
        rng, sim = self.np_random, self.sim
        center = rng.uniform(-self.position_noise, self.position_noise, 2)
        flat = sim.flat_configuration(center, rng.uniform(-self.yaw_noise, self.yaw_noise))
        sim.set_particle_positions(flat)
        self._hold(self.held)
        self._fixed_initial = flat[self._fixed]
        self._flat = flat

    def _make_goals(self, mode: str) -> list[Goal]:
        """Folded: the moving half turned about the crease onto its mirror partners, one layer up;
        ``sequence`` first has it ``lifted`` (turned 45 degrees), ``upright`` (90) and ``over``."""
        final = self._folded(1.0, "folded", self.success_threshold)
        if mode == "single":
            return [final]
        return [self._folded(0.25, "lifted", INTERMEDIATE_TOLERANCE),
                self._folded(0.5, "upright", INTERMEDIATE_TOLERANCE), self._over(final), final]

    def _over(self, final: Goal) -> Goal:
        """``over``: the moving half laid on the other but slid ``OVERSHOOT`` beyond it (along the
        held corners' path), its held edge ``over_height`` above the table; laying the half down
        from there and pulling it back leaves it flat."""
        start = self._flat[[self.sim.mesh.keypoints[k] for k in self.held]]
        path = (final.robot_grippers - start)[:, :2].mean(axis=0)
        shift = np.append(OVERSHOOT * path / np.linalg.norm(path), 0.0)
        particles = np.array(final.particles)
        particles[self._moving] += shift
        grippers = final.robot_grippers + shift
        grippers[:, 2] = self.over_height
        return Goal("over", particles, grippers, tolerance=INTERMEDIATE_TOLERANCE, at_rest=True)

    def _folded(self, fraction: float, name: str, tolerance: float) -> Goal:
        """The goal with the moving half turned ``fraction`` of the way (1: laid over) about the crease."""
        sim, flat = self.sim, self._flat
        keys = sim.mesh.keypoints
        crease_dir = flat[keys["corner_pm"]] - flat[keys["corner_mm"]]
        particles = fold_part(flat, self._moving, flat.mean(axis=0), crease_dir, fraction,
                              layer=2 * sim.config.vertex_radius)
        return Goal(name, particles, particles[[keys[k] for k in self.held]], tolerance=tolerance,
                    at_rest=fraction >= 1.0)

    def _performance(self) -> tuple[float, dict[str, float]]:
        total, pair, drift = fold_distance(self.sim.particle_positions(), self._moving, self._fixed,
                                           self._fixed_initial)
        return -total, {"fold_distance": total, "pair_distance": pair, "fixed_drift": drift}

    def _is_success(self, terms: dict[str, float]) -> bool:
        return terms["fold_distance"] < self.success_threshold

    def expert_waypoints(self) -> list[np.ndarray]:
        """Through the ``lifted`` and ``upright`` goals' r*, then just past and onto the fold; over the
        fold the held edge is ``OVER_HEIGHT`` above the table, ``STIFF_OVER_HEIGHT`` for a cloth with a
        Young's modulus of ``STIFF_YOUNG`` or more (a stiff half laid from higher springs back open)."""
        start, goal = self.robot_gripper_positions(), self.final_goal.robot_grippers
        lifted, upright = (self._folded(f, "", 0.0).robot_grippers for f in (0.25, 0.5))
        over = goal + OVERSHOOT * (goal - start) / np.linalg.norm(goal - start, axis=1, keepdims=True)
        over[:, 2] = STIFF_OVER_HEIGHT if self.sim.material.young >= STIFF_YOUNG else OVER_HEIGHT
        return [lifted, upright, over, goal + [0.0, 0.0, 0.004]]

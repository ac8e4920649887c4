"""Privileged scripted experts: waypoint followers driven by each task's ``expert_waypoints``."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from cloth_envs.goals import Goal, hanging_from_edge


LAY_DOWN_OVERSHOOT = 1.3
"""Cloth lengths beyond the goal where a lay-down starts (the expert's; :func:`lay_down_waypoints`)."""


def lay_down_waypoints(current: np.ndarray, goal: np.ndarray, toward_far_edge: np.ndarray,
                       cloth_length: float, lift: float, overshoot: float = LAY_DOWN_OVERSHOOT) -> list[np.ndarray]:
    """Lift the held edge, carry it past the goal and lay the cloth down flat while pulling back.

    The hanging cloth touches the table first at the far side; moving the held edge back to its goal
    while lowering it lays the cloth down behind it. Starting ``overshoot`` cloth lengths beyond
    the goal drags the laid part taut.

    :param current: (2, 3) gripper positions now.
    :param goal: (2, 3) goal positions of the held corners.
    :param toward_far_edge: (2,) unit vector on the table from the held edge to the opposite edge.
    :param cloth_length: distance between the held edge and the far edge, metres.
    :param lift: height to carry the cloth at, metres.
    :param overshoot: how far beyond the goal the lay-down starts, in cloth lengths.
    """
    offset = np.append(np.asarray(toward_far_edge) * cloth_length * overshoot, 0.0)
    up = current.copy()
    up[:, 2] = lift
    above_far = goal + offset
    above_far[:, 2] = lift
    return [up, above_far, goal.copy()]


def lay_down_to_goal(env: Any, held: tuple[str, ...], far: tuple[str, ...],
                     final: Goal | None = None, overshoot: float = LAY_DOWN_OVERSHOOT) -> list[np.ndarray]:
    """:func:`lay_down_waypoints` from where the robot grippers are toward ``final`` (default
    ``env.final_goal``) for an env holding the ``held`` edge."""
    keys = env.sim.mesh.keypoints
    final = env.final_goal if final is None else final
    goal = final.particles
    toward = (goal[[keys[k] for k in far]].mean(axis=0) - goal[[keys[k] for k in held]].mean(axis=0))[:2]
    length = float(np.linalg.norm(toward))
    return lay_down_waypoints(env.robot_gripper_positions(), final.robot_grippers, toward / length, length,
                              lift=env.sim.workspace.high[2], overshoot=overshoot)


LAY_DOWN_STAGES = ("lifted", "carried")
"""The intermediate goals :func:`lay_down_goals` can put before the final one, in this order."""


def check_lay_down_stages(name: str, value: Any) -> tuple[str, ...]:
    """``value`` as a tuple of :data:`LAY_DOWN_STAGES` names in their order (none repeated), else a
    ``ValueError`` naming ``name``."""
    if isinstance(value, str) or not isinstance(value, (tuple, list)):
        raise ValueError(f"{name} must be a list of stage names from {list(LAY_DOWN_STAGES)}, got {value!r}")
    stages = tuple(value)
    if any(s not in LAY_DOWN_STAGES for s in stages) or list(stages) != [s for s in LAY_DOWN_STAGES if s in stages]:
        raise ValueError(f"{name} must name stages from {list(LAY_DOWN_STAGES)}, each at most once and in that "
                         f"order, got {value!r}")
    return stages


def lay_down_goals(env: Any, held: tuple[str, ...], far: tuple[str, ...], final: Goal,
                   tolerance: float, stages: tuple[str, ...] = LAY_DOWN_STAGES,
                   overshoot: float = LAY_DOWN_OVERSHOOT) -> list[Goal]:
    """Intermediate goals of a lay-down, from the geometry of a cloth hanging from its held edge:
    ``lifted`` (above where it is held now, the held corners as far apart as when flat),
    ``carried`` (above the start of the lay-down, ``overshoot`` cloth lengths beyond the goal), then
    ``final``."""
    sim, keys = env.sim, env.sim.mesh.keypoints
    held_idx = [keys[k] for k in held]
    flat = final.particles
    up, above_far, _ = lay_down_to_goal(env, held, far, final, overshoot)
    goals = []
    for name, edge in (("lifted", up), ("carried", above_far)):
        if name not in stages:
            continue
        particles = hanging_from_edge(flat, flat[held_idx], edge, sim.cloth_height)
        goals.append(Goal(name, particles, edge.copy(), tolerance=tolerance))
    return goals + [final]


class ScriptedExpert:
    """Follows the waypoints of ``env.unwrapped.expert_waypoints()`` at full speed.

    Both grippers move in straight lines and arrive at each waypoint together; after the last
    waypoint the expert holds still. Call :meth:`reset` after every ``env.reset``.
    """

    def __init__(self, env: gym.Env, tolerance: float = 2e-3) -> None:
        self.env = env.unwrapped
        self.tolerance = tolerance
        self._waypoints: list[np.ndarray] = []

    def reset(self) -> None:
        self._waypoints = [np.asarray(w, dtype=np.float64) for w in self.env.expert_waypoints()]

    def act(self) -> np.ndarray:
        env = self.env
        position = env.robot_gripper_positions()
        targets = env.expert_targets()
        if targets is not None:  # a reactive expert (human tasks): straight to this step's targets
            return self._toward(env.sim.workspace.clip(targets) - position)
        while self._waypoints:
            delta = env.sim.workspace.clip(self._waypoints[0]) - position
            if np.abs(delta).max() > self.tolerance:
                break
            self._waypoints.pop(0)
        else:
            return np.zeros(6, np.float32)
        return self._toward(delta)

    def _toward(self, delta: np.ndarray) -> np.ndarray:
        # The same scale for both grippers keeps them in step, so the held edge stays straight.
        max_step = self.env.max_step
        scale = max(float(np.linalg.norm(delta, axis=1).max()) / max_step, 1.0)
        return (delta / (scale * max_step)).ravel().astype(np.float32)

    def predict(self, observation: Any = None, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, None]:
        """SB3-style call for a single (not vectorised) env; the observation is not used."""
        return self.act(), None

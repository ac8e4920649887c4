"""The task-side base class shared by every cloth environment.

A task subclass defines its initial state and goal (:meth:`ClothEnv._setup_episode`), its metric
(:meth:`ClothEnv._performance`) and success test, and the waypoints of its scripted expert. This
class handles the rest of the Gymnasium contract: spaces, action checks, observations, goal
images, normalised performance, instability handling and rendering.
"""

from __future__ import annotations

import copy
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from cloth_envs.materials import Material, Randomization, get_material
from cloth_envs.mesh import square_grid
from cloth_envs.simulator import MAX_IMAGE_SIZE, ROBOT_GRIPPERS, ClothSimulator, SimConfig, VisualRandomization
from cloth_envs.validation import (check_bool, check_choice, check_image_size_arg, check_instance, check_int,
                                   check_positive)

OBS_MODES = ("rgb", "rgb_goal", "state")
STATE_FORMAT = "cloth_envs.ClothEnv.state/1"


class ClothEnv(gym.Env, EzPickle):
    """Base of the cloth tasks. See each task's docstring for its goal, metric and success.

    ``info`` at every step carries the task's metric terms, ``performance`` p,
    ``normalized_performance`` = (p - p0) / (p_max - p0) clipped to [-10, 1] (p0 at reset; the
    reward), ``is_success``, ``gripper_positions`` (2, 3) and ``sim_unstable``.

    Common arguments:

    :param obs_mode: ``"rgb"`` (HxWx3 uint8 image), ``"rgb_goal"`` (Dict ``image``, ``goal_image``)
        or ``"state"`` (float32 gripper, keypoint and particle positions).
    :param image_size: observation image size, an int or (height, width), up to 480x640.
    :param render_mode: ``None`` or ``"rgb_array"``.
    :param render_size: (height, width) of :meth:`render` frames.
    :param cloth_count: vertices per side of the square cloth (default 12: 144 vertices).
    :param cloth_size: side of the square cloth, metres.
    :param material: a preset name (``"stretchable"``, ``"unstretchable"``, ``"towel"``) or a Material.
    :param randomize_physics: draw stiffness, damping, mass and friction per episode.
    :param physics_ranges: the ranges for ``randomize_physics`` (default :class:`Randomization`).
    :param randomize_visuals: vary cloth colour, light direction and camera position per episode.
    :param max_step: metres a gripper moves per step at action 1.
    :param frame_skip: physics steps per control step.
    :param timestep: physics timestep, seconds (control rate = 1 / (timestep * frame_skip)).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 10}
    default_material: ClassVar[str] = "unstretchable"
    robot_grippers: ClassVar[tuple[str, ...]] = tuple(g.name for g in ROBOT_GRIPPERS)
    #: Names of the per-episode attributes that :meth:`get_state` copies and :meth:`set_state` puts
    #: back; a task adds its own (``_episode_state_attrs = ClothEnv._episode_state_attrs + (...)``).
    _episode_state_attrs: ClassVar[tuple[str, ...]] = (
        "_p0", "goal_image", "goal_particles", "goal_gripper_positions", "_last_good_state", "_elapsed_steps",
        "_np_random_seed",
    )

    def __init__(
        self,
        obs_mode: str = "rgb",
        image_size: int | tuple[int, int] = 128,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 640),
        cloth_count: int = 12,
        cloth_size: float = 0.4,
        material: str | Material | None = None,
        randomize_physics: bool = False,
        physics_ranges: Randomization | None = None,
        randomize_visuals: bool = False,
        max_step: float = 0.02,
        frame_skip: int = 10,
        timestep: float = 0.01,
    ) -> None:
        EzPickle.__init__(
            self, obs_mode=obs_mode, image_size=image_size, render_mode=render_mode,
            render_size=render_size, cloth_count=cloth_count, cloth_size=cloth_size, material=material,
            randomize_physics=randomize_physics, physics_ranges=physics_ranges,
            randomize_visuals=randomize_visuals, max_step=max_step, frame_skip=frame_skip,
            timestep=timestep,
        )
        # Every argument is checked here, before anything is built (cloth_envs.validation).
        check_choice("obs_mode", obs_mode, OBS_MODES)
        if render_mode is not None:
            check_choice("render_mode", render_mode, self.metadata["render_modes"])
        max_step = check_positive("max_step", max_step)
        frame_skip = check_int("frame_skip", frame_skip, minimum=1)
        timestep = check_positive("timestep", timestep)
        cloth_size = check_positive("cloth_size", cloth_size)
        cloth_count = check_int("cloth_count", cloth_count, minimum=3)
        material = get_material(self.default_material if material is None else material)
        check_instance("physics_ranges", physics_ranges, (Randomization, type(None)), "a Randomization or None")
        self._closed = False
        self.obs_mode = obs_mode
        self.image_shape = check_image_size_arg("image_size", image_size, MAX_IMAGE_SIZE)
        self.render_mode = render_mode
        self.render_size = check_image_size_arg("render_size", render_size, MAX_IMAGE_SIZE)
        self.max_step = max_step
        self.frame_skip = frame_skip
        self.randomize_physics = check_bool("randomize_physics", randomize_physics)
        self.physics_ranges = physics_ranges or Randomization()
        self.visual_ranges = VisualRandomization() if check_bool("randomize_visuals", randomize_visuals) else None
        self.metadata = {**self.metadata, "render_fps": round(1.0 / (timestep * frame_skip))}
        self.sim = ClothSimulator(self._sim_config(SimConfig(
            mesh=square_grid(cloth_size, cloth_count),
            material=material,
            timestep=timestep,
        )))
        self._robot_idx = [self.sim.gripper_names.index(g) for g in self.robot_grippers]
        self.action_space = spaces.Box(-1.0, 1.0, (3 * len(self.robot_grippers),), np.float32)
        self.observation_space = self._make_observation_space()
        self.goal_image: np.ndarray | None = None
        self.goal_particles: np.ndarray | None = None
        self.goal_gripper_positions: np.ndarray | None = None
        self._last_good_state: np.ndarray | None = None
        self._p0 = 0.0
        self._elapsed_steps = 0

    # ----------------------------------------------------------------- task hooks
    def _sim_config(self, config: SimConfig) -> SimConfig:
        """Edit the scene for this task (e.g. add a human gripper). Default: unchanged."""
        return config

    def _setup_episode(self) -> None:
        """Place cloth and grippers, and set ``goal_particles`` and ``goal_gripper_positions``."""
        raise NotImplementedError

    def _performance(self) -> tuple[float, dict[str, float]]:
        """(performance p, higher is better; named metric terms for ``info``)."""
        raise NotImplementedError

    def _performance_max(self) -> float:
        return 0.0

    def _is_success(self, terms: dict[str, float]) -> bool:
        raise NotImplementedError

    def expert_waypoints(self) -> list[np.ndarray]:
        """Privileged waypoints (each (2, 3): the robot grippers) for the scripted expert."""
        raise NotImplementedError

    def _other_gripper_targets(self) -> np.ndarray | None:
        """Targets (k, 3) of non-robot grippers for the coming step (the scripted human)."""
        return None

    # ----------------------------------------------------------------- spaces and observations
    def _make_observation_space(self) -> spaces.Space:
        image = spaces.Box(0, 255, (*self.image_shape, 3), np.uint8)
        if self.obs_mode == "rgb":
            return image
        if self.obs_mode == "rgb_goal":
            return spaces.Dict({"image": image, "goal_image": image})
        n = 3 * (self.sim.n_grippers + len(self.sim.mesh.keypoints) + self.sim.mesh.n_vertices)
        return spaces.Box(-np.inf, np.inf, (n,), np.float32)

    def _observation(self) -> np.ndarray | dict[str, np.ndarray]:
        if self.obs_mode == "state":
            sim = self.sim
            parts = [sim.gripper_positions(), sim.keypoint_positions(), sim.particle_positions()]
            return np.concatenate([p.ravel() for p in parts]).astype(np.float32)
        image = self.sim.render(*self.image_shape)
        if self.obs_mode == "rgb_goal":
            return {"image": image, "goal_image": self.goal_image.copy()}
        return image

    def robot_gripper_positions(self) -> np.ndarray:
        """(2, 3) positions of the robot's end-effectors: the configuration r."""
        return self.sim.gripper_positions()[self._robot_idx]

    # ----------------------------------------------------------------- Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        self._check_open("reset")
        super().reset(seed=seed)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}; this env takes none")
        sim = self.sim
        sim.reset()
        if self.randomize_physics:
            sim.set_material(self.physics_ranges.sample(sim.base_material, self.np_random))
        sim.set_visuals(self.np_random, self.visual_ranges)
        self._setup_episode()
        self.goal_image = sim.render_configuration(self.goal_particles, self._all_goal_grippers(),
                                                   *self.image_shape)
        self._last_good_state = sim.get_state()
        self._elapsed_steps = 0
        self._p0, _ = self._performance()
        info = self._info(unstable=False)
        info["goal_image"] = self.goal_image.copy()
        info["goal_gripper_positions"] = self.goal_gripper_positions.copy()
        return self._observation(), info

    def _all_goal_grippers(self) -> np.ndarray:
        grippers = self.sim.gripper_positions()
        grippers[self._robot_idx] = self.goal_gripper_positions
        return grippers

    def step(self, action: np.ndarray):
        self._check_open("step")
        if self._last_good_state is None:
            raise RuntimeError("call reset() before step()")
        action = self._check_action(action)
        sim = self.sim
        targets = sim.gripper_positions()
        targets[self._robot_idx] += action.reshape(-1, 3) * self.max_step
        others = self._other_gripper_targets()
        if others is not None:
            other_idx = [i for i in range(sim.n_grippers) if i not in self._robot_idx]
            targets[other_idx] = others
        stable = sim.step(targets, self.frame_skip)
        self._elapsed_steps += 1
        if stable:
            self._last_good_state = sim.get_state()
        else:  # end cleanly from the last finite state rather than hand NaN to the caller
            sim.set_state(self._last_good_state)
        info = self._info(unstable=not stable)
        reward = float(info["normalized_performance"])
        return self._observation(), reward, False, not stable, info

    # ----------------------------------------------------------------- episode state
    def _state_signature(self) -> dict[str, Any]:
        return {
            "env": type(self).__name__,
            "id": None if self.spec is None else self.spec.id,
            "obs_mode": self.obs_mode,
            "image_shape": list(self.image_shape),
            "physics_size": int(self.sim.get_state().size),
            "n_vertices": int(self.sim.mesh.n_vertices),
            "grippers": list(self.sim.gripper_names),
            "attrs": list(self._episode_state_attrs),
        }

    def get_state(self) -> dict[str, Any]:
        """A snapshot of the whole episode, for :meth:`set_state` on this env or one made alike.

        It holds the physics (``mj_getState``: positions, velocities, mocap poses, grasps), the
        episode's material and visuals (model edits of ``randomize_physics``/``randomize_visuals``),
        the RNG state and deep copies of the task's bookkeeping (``_episode_state_attrs``: start
        performance, goals, step count, ...). Wrappers keep their own state (e.g. ``TimeLimit``'s
        step count): call this on ``env.unwrapped``.
        """
        self._check_open("get_state")
        if self._last_good_state is None:
            raise RuntimeError("call reset() before get_state()")
        return {
            "format": STATE_FORMAT,
            "signature": self._state_signature(),
            "physics": self.sim.get_state(),
            "material": self.sim.material,
            "visuals": self.sim.get_visuals(),
            "np_random": copy.deepcopy(self.np_random.bit_generator.state),
            "attrs": {name: copy.deepcopy(getattr(self, name)) for name in self._episode_state_attrs},
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Continue the episode saved by :meth:`get_state`: the following steps, observations and
        infos are identical to those of the uninterrupted episode. The state can be restored many
        times. Raises ``ValueError`` for a state of another env, id, obs mode or shape."""
        self._check_open("set_state")
        if not isinstance(state, dict) or state.get("format") != STATE_FORMAT:
            raise ValueError(f"state must be a dict from {type(self).__name__}.get_state() (format {STATE_FORMAT!r}), "
                             f"got {type(state).__name__}")
        missing = {"signature", "physics", "material", "visuals", "np_random", "attrs"} - set(state)
        if missing:
            raise ValueError(f"state is missing {sorted(missing)}")
        mine, theirs = self._state_signature(), state["signature"]
        differ = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
        if differ:
            shown = ", ".join(f"{k}: {theirs.get(k)!r} (this env: {mine.get(k)!r})" for k in differ)
            raise ValueError(f"state comes from another env: {shown}")
        sim = self.sim
        sim.set_material(state["material"])  # before the physics: mj_setConst may touch data
        sim.restore_visuals(state["visuals"])
        sim.set_state(state["physics"])
        self.np_random.bit_generator.state = copy.deepcopy(state["np_random"])
        for name, value in state["attrs"].items():
            setattr(self, name, copy.deepcopy(value))

    def _check_action(self, action: np.ndarray) -> np.ndarray:
        given = action
        try:
            action = np.asarray(action)
        except (TypeError, ValueError) as err:
            raise ValueError(f"action must be a real array of shape {self.action_space.shape}, "
                             f"got {type(given).__name__}") from err
        # Only integers and floats: bool is a mistake, complex lost its imaginary part, a str parsed.
        if action.dtype.kind not in "iuf":
            raise ValueError(f"action must be a real (int or float) array of shape {self.action_space.shape}, "
                             f"got dtype {action.dtype}: {given!r}")
        action = action.astype(np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        if not np.isfinite(action).all():
            raise ValueError(f"action contains NaN or inf: {action}")
        return np.clip(action, -1.0, 1.0)

    def _info(self, unstable: bool) -> dict[str, Any]:
        p, terms = self._performance()
        span = self._performance_max() - self._p0
        normalized = (p - self._p0) / span if abs(span) > 1e-9 else 1.0
        return {
            **terms,
            "performance": p,
            "normalized_performance": float(np.clip(normalized, -10.0, 1.0)),
            "is_success": bool(self._is_success(terms)),
            "gripper_positions": self.robot_gripper_positions().astype(np.float32),
            "sim_unstable": unstable,
        }

    def render(self) -> np.ndarray | None:
        self._check_open("render")
        if self.render_mode == "rgb_array":
            return self.sim.render(*self.render_size)
        return None

    def close(self) -> None:
        """Free the renderers; afterwards step, reset and render raise RuntimeError (close is idempotent)."""
        self.sim.close()
        self._closed = True

    def _check_open(self, method: str) -> None:
        if self._closed:
            raise RuntimeError(f"{method}() called after close(): this {type(self).__name__} is closed; make a new env")

    # ----------------------------------------------------------------- helpers for tasks
    def _hold(self, keypoints: tuple[str, ...]) -> None:
        """The robot grippers grasp ``keypoints`` (one each, in order)."""
        for gripper, key in zip(self.robot_grippers, keypoints):
            self.sim.grasp(gripper, key)

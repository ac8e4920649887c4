"""The task-side base class shared by every cloth environment.

A task subclass defines its initial state and goal (:meth:`ClothEnv._setup_episode`), its metric
(:meth:`ClothEnv._performance`) and success test, and the waypoints of its scripted expert. This
class handles the rest of the Gymnasium contract: spaces, action checks, observations, goal
images, normalised performance, instability handling and rendering.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from typing import Any, ClassVar, Mapping

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from cloth_envs.display import PassiveViewer
from cloth_envs.goals import GOAL_MODES, Goal
from cloth_envs.materials import Material, Randomization, get_material
from cloth_envs.mesh import ClothMesh, square_grid
from cloth_envs.observations import MAX_POINTS, OBS_MODES, make_layout
from cloth_envs.scene import CAMERAS, ROBOT_GRIPPERS, SimConfig, check_sim_options
from cloth_envs.simulator import MAX_IMAGE_SIZE, ClothSimulator, VisualRandomization
from cloth_envs.validation import (check_bool, check_choice, check_image_size_arg, check_instance, check_int,
                                   check_keywords, check_nonnegative, check_positive)

CONDITION_STREAM = 0x636F6E64  # spawn key of the episode-condition generator ("cond")
POINTS_STREAM = 0x706F696E  # spawn key of the point-cloud sampling generator ("poin")
STATE_FORMAT = "cloth_envs.ClothEnv.state/1"


class ClothEnv(gym.Env, EzPickle):
    """Base of the cloth tasks. See each task's docstring for its goal, metric and success.

    ``info`` at every step carries the task's metric terms, ``performance`` p,
    ``normalized_performance`` = (p - p0) / (p_max - p0) clipped to [-10, 1] (p0 at reset; the
    reward), ``is_success``, ``gripper_positions`` (2, 3), ``sim_unstable``, ``goal_index`` (the
    current goal), ``goals_remaining`` and ``goal_distance`` (mean particle distance to the current
    goal, m). The reset info adds ``goal_image`` and ``goal_gripper_positions`` (of the current
    goal), ``goals`` (every :class:`~cloth_envs.goals.Goal`, images included), ``goal_images``
    (M, H, W, 3), ``goal_costs`` and ``goal_mode``; the same list is ``env.unwrapped.goals``. It
    also has ``background_image`` (H, W, 3) uint8, the size of the observation image: the
    episode's scene from the camera without the cloth and without the grippers (robot spheres,
    human hands), rendered after the episode's visual randomization (same light and camera
    jitter), like a photograph of the empty table taken before the cloth is laid down; the
    background-subtraction foreground of ``how_policy`` learns the table from it. The same image is
    ``env.unwrapped.background_image`` until the next reset. ``table_homography`` (3, 3) maps the table
    plane at the flat cloth's height (world x, y in metres, homogeneous) to the observation's pixels
    (column, row): the calibration of the camera at its nominal pose (without ``randomize_visuals``'
    jitter), as a robot knows its camera (``how_policy``'s pose words warp goal images with it).
    ``cameras`` gives, per observation camera, its ``intrinsics`` (3x3), ``camera_to_world`` and
    ``world_to_camera`` (4x4, OpenCV axes) at the pose it renders from, jitter included, so that a
    depth image unprojects to world points (:mod:`cloth_envs.observations`), and the episode's
    ``background_image`` and ``goal_images`` in that camera's view (a controller that joins several
    views learns each one's background and goals).

    Goals (:mod:`cloth_envs.goals`): ``goal_mode="single"`` is the task's final configuration;
    ``"sequence"`` prepends intermediate goals built from the task's geometry and advances when the
    cloth comes within a goal's tolerance; ``"set"`` is a hidden goal, one of several, the current
    one being the nearest. The ``rgb_goal`` observation shows the current goal's image; the
    robot-only tasks' metrics always measure the final goal.

    Common arguments:

    :param obs_mode: one of :data:`~cloth_envs.observations.OBS_MODES`: ``"rgb"`` (HxWx3 uint8 image),
        ``"depth"`` (HxWx1 float32 metres), ``"rgbd"`` (Dict ``image``, ``depth``), ``"point_cloud"``
        (Nx3 float32 world points on the visible cloth), ``"mask"`` (HxW bool cloth pixels), each
        with a ``_goal`` variant that adds the current goal's view (``"rgb_goal"``: Dict ``image``,
        ``goal_image``), or ``"state"`` (float32 gripper, keypoint and particle positions).
    :param cameras: ``None`` (the observation is ``camera``'s view) or a tuple of camera names
        (``"main"``, ``"wide"``, ``"top"``): a Dict keyed ``"<camera>/<component>"``
        (``"wide/depth"``); under ``randomize_visuals`` each camera is jittered.
    :param n_points: points per point cloud (``obs_mode="point_cloud"``).
    :param episode_context: add the episode's context to every observation (a Dict): the robot's
        configuration, the background, every goal image and cost, the table homography and each
        camera's projection (:mod:`cloth_envs.observations`), for policies run without the reset info.
    :param image_size: observation image size, an int or (height, width), up to 480x640.
    :param render_mode: ``None``, ``"rgb_array"`` or ``"human"`` (MuJoCo's passive viewer through the
        task camera, updated at every reset and step at ``render_fps``; needs a display, else a
        RuntimeError naming ``xvfb-run`` and ``MUJOCO_GL``).
    :param render_size: (height, width) of :meth:`render` frames.
    :param cloth_count: vertices per side of the square cloth (default 12: 144 vertices).
    :param cloth_size: side of the square cloth, metres.
    :param material: a preset name (``"stretchable"``, ``"unstretchable"``, ``"towel"``), a Material, or a
        mapping of a Material's fields (``{"young": 3e4, "thickness": 2e-3}``, the others at their defaults).
    :param randomize_physics: draw stiffness, damping, mass and friction per episode.
    :param physics_ranges: the ranges for ``randomize_physics`` (default :class:`Randomization`).
    :param randomize_visuals: vary cloth colour, light direction and camera position per episode.
        Both draw from a generator of their own (spawned from the reset seed), so that a seed's
        start and goal are the same with or without them: a default and a randomized condition
        run the same episodes (paired comparisons).
    :param max_step: metres a gripper moves per step at action 1.
    :param frame_skip: physics steps per control step.
    :param timestep: physics timestep, seconds (control rate = 1 / (timestep * frame_skip)).
    :param goal_mode: ``None`` (the task's default) or one of the task's ``goal_modes``.
    :param sim_options: physics settings of :class:`~cloth_envs.scene.SimConfig` to change
        (``vertex_radius``, ``self_collision``, ``self_collision_mode``, ``contact_margin``,
        ``solver_tolerance``, ``solver_iterations``).
    :param camera: ``"main"`` (default) or ``"wide"``: a camera that shows the whole cloth and both
        robot grippers in every frame of every task's expert (also under the camera jitter of
        ``randomize_visuals``), at the cost of a smaller cloth in the image.
    :param goal_settle: seconds of physics (gravity, contact, the grippers held at the goal's
        positions) applied to each goal configuration before its image is rendered, so that the
        goal image shows a shape the cloth can take rather than the rigid geometry; goals marked
        ``at_rest`` (lying on the table) are rendered as given. The goal's ``particles``, the
        metrics and the goal tracking stay geometric. ``None``: the task's ``default_goal_settle``
        (0.25 for the robot-only tasks; 0 for the human-in-the-loop tasks).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array", "human"], "render_fps": 10}
    default_material: ClassVar[str] = "unstretchable"
    robot_grippers: ClassVar[tuple[str, ...]] = tuple(g.name for g in ROBOT_GRIPPERS)
    default_goal_mode: ClassVar[str] = "single"
    #: Seconds of physics before a goal image is taken (``goal_settle=None``); see ``goal_settle``.
    default_goal_settle: ClassVar[float] = 0.25
    goal_modes: ClassVar[tuple[str, ...]] = ("single", "sequence")
    #: The most goals an episode has in any goal mode: the goal slots of ``episode_context``.
    max_goals: ClassVar[int] = 8
    #: Names of the per-episode attributes that :meth:`get_state` copies and :meth:`set_state` puts
    #: back; a task adds its own (``_episode_state_attrs = ClothEnv._episode_state_attrs + (...)``).
    _episode_state_attrs: ClassVar[tuple[str, ...]] = (
        "_p0", "goals", "goal_index", "_reached", "goal_mode", "_last_good_state", "elapsed_steps",
        "_np_random_seed", "background_image", "_condition_rng", "_points_rng", "_goal_renders",
        "_camera_views",
    )

    def __init__(
        self,
        obs_mode: str = "rgb",
        image_size: int | tuple[int, int] = 128,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 640),
        cloth_count: int = 12,
        cloth_size: float = 0.4,
        material: str | Material | Mapping[str, float] | None = None,
        randomize_physics: bool = False,
        physics_ranges: Randomization | None = None,
        randomize_visuals: bool = False,
        max_step: float = 0.02,
        frame_skip: int = 4,
        timestep: float = 0.025,
        goal_mode: str | None = None,
        sim_options: dict[str, Any] | None = None,
        camera: str = "main",
        goal_settle: float | None = None,
        cameras: tuple[str, ...] | None = None,
        n_points: int = 1024,
        episode_context: bool = False,
        **unknown: Any,
    ) -> None:
        check_keywords(type(self), unknown)
        EzPickle.__init__(
            self, obs_mode=obs_mode, image_size=image_size, render_mode=render_mode,
            render_size=render_size, cloth_count=cloth_count, cloth_size=cloth_size, material=material,
            randomize_physics=randomize_physics, physics_ranges=physics_ranges,
            randomize_visuals=randomize_visuals, max_step=max_step, frame_skip=frame_skip,
            timestep=timestep, goal_mode=goal_mode, sim_options=sim_options, camera=camera,
            goal_settle=goal_settle, cameras=cameras, n_points=n_points, episode_context=episode_context,
        )
        self.goal_mode = self._check_goal_mode(goal_mode)
        # Every argument is checked here, before anything is built (cloth_envs.validation).
        check_choice("obs_mode", obs_mode, OBS_MODES)
        check_choice("camera", camera, CAMERAS)
        n_points = check_int("n_points", n_points, minimum=1, maximum=MAX_POINTS)
        self.goal_settle = check_nonnegative("goal_settle",
                                             self.default_goal_settle if goal_settle is None else goal_settle)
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
        self.dt = float(timestep * frame_skip)
        self.sim = ClothSimulator(self._sim_config(SimConfig(
            mesh=self._make_mesh(cloth_size, cloth_count),
            material=material,
            timestep=timestep,
            camera=camera,
            **check_sim_options(sim_options),
        )))
        self._viewer = PassiveViewer(self.sim, self.metadata["render_fps"]) if render_mode == "human" else None
        self._robot_idx = [self.sim.gripper_names.index(g) for g in self.robot_grippers]
        self._other_idx = [i for i in range(self.sim.n_grippers) if i not in self._robot_idx]
        self.action_space = spaces.Box(-1.0, 1.0, (3 * len(self.robot_grippers),), np.float32)
        #: What each step observes (:mod:`cloth_envs.observations`).
        self.observation_layout = make_layout(obs_mode, cameras, self.sim, self.image_shape, n_points,
                                              check_bool("episode_context", episode_context), 3 * len(self._robot_idx),
                                              self.max_goals)
        n_state = 3 * (self.sim.n_grippers + len(self.sim.mesh.keypoints) + self.sim.mesh.n_vertices)
        self.observation_space = self.observation_layout.space(n_state)
        self.goals: list[Goal] = []
        self.goal_index = 0
        self._reached: list[int] = []
        self.elapsed_steps = 0
        self._last_good_state: np.ndarray | None = None
        self._p0 = 0.0
        self._condition_rng: np.random.Generator | None = None  # material and visuals draws (reset)
        self._points_rng: np.random.Generator | None = None  # point-cloud sampling (reset)
        self._goal_renders: list[dict[str, np.ndarray]] = []  # per goal, the layout's goal entries
        #: Per observation camera, the episode's ``background_image`` and ``goal_images`` in its view.
        self._camera_views: dict[str, dict[str, np.ndarray]] = {}
        #: The episode's scene without the cloth and grippers (as the reset info's ``background_image``).
        self.background_image: np.ndarray | None = None

    def _check_goal_mode(self, goal_mode: str | None) -> str:
        mode = self.default_goal_mode if goal_mode is None else goal_mode
        if mode not in self.goal_modes:
            raise ValueError(f"goal_mode {goal_mode!r} is not offered by {type(self).__name__}; choose one of "
                             f"{self.goal_modes} (all modes: {GOAL_MODES})")
        return mode

    # ----------------------------------------------------------------- task hooks
    def _make_mesh(self, size: float, count: int) -> ClothMesh:
        """The cloth mesh from the ``cloth_size`` and ``cloth_count`` arguments. Default: a square."""
        return square_grid(size, count)

    def _sim_config(self, config: SimConfig) -> SimConfig:
        """Edit the scene for this task (e.g. add a human gripper). Default: unchanged."""
        return config

    def _setup_episode(self) -> None:
        """Place cloth and grippers (grasps included) for a new episode, from ``self.np_random``."""
        raise NotImplementedError

    def _make_goals(self, mode: str) -> list[Goal]:
        """The ordered goals of this episode for goal mode ``mode`` (images are added by the env)."""
        raise NotImplementedError

    def _performance_start(self) -> float:
        """p0, the performance that normalises to 0. Default: the performance at reset."""
        return self._performance()[0]

    def _after_control_step(self) -> None:
        """Per-step bookkeeping of the task after the physics step (e.g. running statistics)."""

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

    def expert_targets(self) -> np.ndarray | None:
        """Privileged robot gripper targets (2, 3) for this step, for tasks whose expert reacts
        (to the human); ``None``: the expert follows :meth:`expert_waypoints`."""
        return None

    def _other_gripper_targets(self) -> np.ndarray | None:
        """Targets (k, 3) of non-robot grippers for the coming step (the scripted human)."""
        return None

    # ----------------------------------------------------------------- observations
    def _observation(self) -> np.ndarray | dict[str, np.ndarray]:
        layout = self.observation_layout
        goal_image = self.goal_image if layout.with_goal else None
        renders = self._goal_renders[self.goal_index] if self._goal_renders else {}
        context = None if not layout.context else layout.context_entries(
            self.sim, [g.image for g in self.goals], [g.cost for g in self.goals], self.background_image,
            self.robot_gripper_positions(), self._camera_views)
        return layout.observe(self.sim, self._points_rng, goal_image, renders, context)

    def robot_gripper_positions(self) -> np.ndarray:
        """(2, 3) positions of the robot's end-effectors: the configuration r."""
        return self.sim.gripper_positions()[self._robot_idx]

    # ----------------------------------------------------------------- goals
    @property
    def goal(self) -> Goal:
        """The current goal."""
        if not self.goals:
            raise RuntimeError("call reset() first: the goals are drawn per episode")
        return self.goals[self.goal_index]

    @property
    def final_goal(self) -> Goal:
        """The task's final goal (``"set"`` mode: the current, nearest one)."""
        return self.goal if self.goal_mode == "set" else self.goals[-1]

    @property
    def goal_image(self) -> np.ndarray:
        return self.goal.image

    @property
    def goal_particles(self) -> np.ndarray:
        return self.goal.particles

    @property
    def goal_gripper_positions(self) -> np.ndarray:
        """r* of the current goal, (2, 3)."""
        return self.goal.robot_grippers

    @property
    def goals_remaining(self) -> int:
        """Goals still to be reached: sequence/single, those not yet reached; set, 1 until one is."""
        if self.goal_mode == "set":
            return 0 if self._reached else 1
        return len(self.goals) - len(self._reached)

    def _goal_grippers(self, goal: Goal) -> np.ndarray:
        """Every gripper where ``goal`` expects it (others stay where they are if it says nothing)."""
        grippers = self.sim.gripper_positions()
        grippers[self._robot_idx] = goal.robot_grippers
        if len(goal.other_grippers):
            grippers[self._other_idx] = goal.other_grippers
        return grippers

    def _spawn_stream(self, stream: int) -> np.random.Generator:
        """A generator of its own for ``stream`` (:data:`CONDITION_STREAM`: ``randomize_physics`` and
        ``randomize_visuals``; :data:`POINTS_STREAM`: point-cloud sampling): a child of
        ``np_random``'s seed sequence, so the task's own draws (start, goal, person) are those of
        the seed whatever the conditions and the observation mode. Unseeded resets continue it, as
        they continue ``np_random``."""
        seq = getattr(self.np_random.bit_generator, "seed_seq", None)
        if not isinstance(seq, np.random.SeedSequence):  # a generator set by hand without one
            seq = np.random.SeedSequence(int(self.np_random.integers(2**63)))
        return np.random.default_rng(np.random.SeedSequence(seq.entropy, spawn_key=(*seq.spawn_key, stream)))

    def render_goal(self, goal: Goal, offset: np.ndarray | None = None) -> np.ndarray:
        """``goal``'s image as reset renders it (a held goal settled for ``goal_settle`` seconds),
        its whole configuration (particles and grippers) moved by ``offset`` (3,) metres if given;
        the current state is kept."""
        sim = self.sim
        try:
            shift = np.zeros(3) if offset is None else np.asarray(offset, dtype=np.float64)
        except (TypeError, ValueError):
            shift = np.full(1, np.nan)
        if shift.shape != (3,) or not np.all(np.isfinite(shift)):
            raise ValueError(f"offset must be 3 finite numbers (x, y, z metres), got {offset!r}")
        return sim.render_configuration(goal.particles + shift, self._goal_grippers(goal) + shift, *self.image_shape,
                                        settle_substeps=self._goal_settle_substeps(goal))

    def _goal_settle_substeps(self, goal: Goal) -> int:
        return 0 if goal.at_rest or self.goal_settle <= 0 else self.sim.substeps(self.goal_settle)

    def _render_goal_views(self, goal: Goal) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]:
        """``goal``'s image (as :meth:`render_goal`), the layout's other goal entries, and its image from
        each other observation camera, rendered in one placement of its configuration."""
        sim, layout = self.sim, self.observation_layout

        def views() -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]:
            image = sim.render(*self.image_shape)
            renders = layout.goal_renders(sim, self._points_rng) if layout.needs_goal_renders else {}
            return image, renders, {cam: sim.render(*self.image_shape, cam) for cam in layout.other_cameras}

        return sim.in_configuration(goal.particles, self._goal_grippers(goal), self._goal_settle_substeps(goal), views)

    def _update_goal(self) -> None:
        """Choose the current goal (set: the nearest) and record reached goals (sequence: advance)."""
        particles = self.sim.particle_positions()
        if self.goal_mode == "set":
            distances = [g.distance(particles) for g in self.goals]
            self.goal_index = int(np.argmin(distances))
            if distances[self.goal_index] < self.goal.tolerance and not self._reached:
                self._reached.append(self.goal_index)
            return
        while len(self._reached) < len(self.goals) and self.goal.distance(particles) < self.goal.tolerance:
            self._reached.append(self.goal_index)
            self.goal_index = min(self.goal_index + 1, len(self.goals) - 1)

    def _start_goals(self, mode: str) -> list[tuple[np.ndarray, dict[str, np.ndarray]]]:
        """Make and render the episode's goals; returns each goal's image and its other cameras' images."""
        goals = self._make_goals(mode)
        if mode == "single" and len(goals) != 1:
            raise RuntimeError(f"{type(self).__name__}._make_goals('single') gave {len(goals)} goals")
        views = [self._render_goal_views(g) for g in goals]
        self.goals = [replace(g, cost=float(k) if g.cost is None else float(g.cost), image=image)
                      for k, (g, (image, _, _)) in enumerate(zip(goals, views))]
        self._goal_renders = [renders for _, renders, _ in views] if self.observation_layout.needs_goal_renders else []
        self.goal_index = 0
        self._reached = []
        self._update_goal()
        return [(image, others) for image, _, others in views]

    # ----------------------------------------------------------------- Gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode. ``options={"goal_mode": m}`` changes the goal mode from this episode on."""
        self._check_open("reset")
        super().reset(seed=seed)
        options = dict(options or {})
        if "goal_mode" in options:
            self.goal_mode = self._check_goal_mode(options.pop("goal_mode"))
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}; this env takes only 'goal_mode'")
        sim = self.sim
        sim.reset()
        if seed is not None or self._condition_rng is None:
            self._condition_rng = self._spawn_stream(CONDITION_STREAM)
            self._points_rng = self._spawn_stream(POINTS_STREAM)
        if self.randomize_physics:
            sim.set_material(self.physics_ranges.sample(sim.base_material, self._condition_rng))
        layout = self.observation_layout
        sim.set_visuals(self._condition_rng, self.visual_ranges, layout.other_cameras)
        self.elapsed_steps = 0
        self._setup_episode()
        goal_views = self._start_goals(self.goal_mode)
        self._last_good_state = sim.get_state()
        self._p0 = self._performance_start()
        self.background_image = sim.render_background(*self.image_shape)
        self._camera_views = layout.camera_views(sim, goal_views, self.background_image)
        info = self._info(unstable=False)
        info.update(
            goal_image=self.goal_image.copy(),
            goal_gripper_positions=self.goal_gripper_positions.copy(),
            goals=tuple(self.goals),
            goal_images=np.stack([g.image for g in self.goals]),
            goal_costs=np.array([g.cost for g in self.goals]),
            goal_mode=self.goal_mode,
            background_image=self.background_image.copy(),
            table_homography=sim.table_homography(*self.image_shape),
            cameras={cam: {**calibration, **{k: v.copy() for k, v in self._camera_views[cam].items()}}
                     for cam, calibration in layout.camera_info(sim).items()},
        )
        self.render()  # a no-op unless render_mode="human"
        return self._observation(), info

    def step(self, action: np.ndarray):
        # Three parts so that cloth_envs.vector.ClothVectorEnv can run the physics of many envs in
        # parallel threads (the middle part touches only this env's MjData) and the rest in order.
        return self._finish_step(self._physics_step(self._step_targets(action)))

    def _step_targets(self, action: np.ndarray) -> np.ndarray:
        """Step part 1: check the env and the action; every gripper's target for the coming step."""
        self._check_open("step")
        if self._last_good_state is None:
            raise RuntimeError("call reset() before step()")
        action = self._check_action(action)
        targets = self.sim.gripper_positions()
        targets[self._robot_idx] += action.reshape(-1, 3) * self.max_step
        others = self._other_gripper_targets()
        if others is not None:
            targets[self._other_idx] = others
        return targets

    def _physics_step(self, targets: np.ndarray) -> bool:
        """Step part 2: the physics substeps towards ``targets``; False if the simulation went
        unstable (the state is then back at the last finite one). Touches only this env's
        simulator, so different envs may run it in different threads."""
        sim = self.sim
        stable = sim.step(targets, self.frame_skip)
        if stable:
            self._last_good_state = sim.get_state()
        else:  # end cleanly from the last finite state rather than hand NaN to the caller
            sim.set_state(self._last_good_state)
        return stable

    def _finish_step(self, stable: bool):
        """Step part 3: bookkeeping, goals, info, reward, viewer sync and the observation."""
        self.elapsed_steps += 1
        self._update_goal()
        self._after_control_step()
        info = self._info(unstable=not stable)
        reward = float(info["normalized_performance"])
        self.render()  # a no-op unless render_mode="human"
        return self._observation(), reward, False, not stable, info

    # ----------------------------------------------------------------- episode state
    def _state_signature(self) -> dict[str, Any]:
        return {
            "env": type(self).__name__,
            "id": None if self.spec is None else self.spec.id,
            "obs_mode": self.obs_mode,
            "cameras": list(self.observation_layout.cameras) if self.observation_layout.keyed else None,
            "n_points": self.observation_layout.n_points,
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
            "goal_index": self.goal_index,
            "goals_remaining": self.goals_remaining,
            "goal_distance": self.goal.distance(self.sim.particle_positions()),
        }

    def render(self) -> np.ndarray | None:
        self._check_open("render")
        if self.render_mode == "rgb_array":
            return self.sim.render(*self.render_size)
        if self._viewer is not None:
            self._viewer.sync()
        return None

    def close(self) -> None:
        """Free the renderers and the viewer; afterwards step, reset and render raise RuntimeError
        (close is idempotent)."""
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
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

"""Observation modes: what a cloth env returns at each step, its space, and the cameras' geometry.

An env's ``obs_mode`` picks the *components* of every camera's view, and ``cameras`` the cameras:

==================  ==================================================================================
``obs_mode``        components (per camera)
==================  ==================================================================================
``rgb``             ``image``: (H, W, 3) uint8
``depth``           ``depth``: (H, W, 1) float32, metres along the camera's view axis
``rgbd``            ``image`` and ``depth``
``point_cloud``     ``point_cloud``: (N, 3) float32 world points on the visible cloth
``mask``            ``mask``: (H, W) bool, the pixels that show the cloth
``state``           (no camera) float32 gripper, keypoint and particle positions
==================  ==================================================================================

A ``_goal`` variant (``rgb_goal``, ``depth_goal``, ...) adds ``goal_<component>``: the same view of
the current goal's configuration. With one camera and one component the observation is that array;
otherwise a Dict keyed by component (``image``, ``goal_image``, ...), or with ``cameras=`` by
``"<camera>/<component>"`` (flat, since Stable-Baselines3 refuses nested Dict spaces).

The point cloud is the cloth's visible pixels (the flex in MuJoCo's segmentation render)
unprojected through the depth render with the camera's pose as rendered (camera jitter included),
N of them drawn by the env's own seeded generator: without replacement, or all of them and repeats
when fewer are visible; N zeros when none is.

``episode_context=True`` makes the observation a Dict that also carries, at every step, what a
controller may know of the episode besides its view (a real robot's proprioception, calibration and
task), so that a policy run by Stable-Baselines3's ``evaluate_policy`` or on a vector env needs
nothing from the reset info (:data:`CONTEXT_KEYS`):

===================================  ===========================================================
key                                  value
===================================  ===========================================================
``configuration``                    (3 * robot grippers,) float64: the robot's gripper positions
``context/background_image``         (H, W, 3) uint8: the scene camera's view without the cloth
``context/goal_images``              (G, H, W, 3) uint8: every goal's image, then zeros
``context/goal_costs``               (G,) float64: every goal's cost, then zeros
``context/goal_count``               (1,) int64: how many goals the episode has (the rest are zeros)
``context/table_homography``         (3, 3) float64: table plane (m) to the scene camera's pixels
``context/<camera>/projection``      (3, 4) float64 per observation camera: intrinsics @ world_to_camera
``context/<camera>/background_image`` with ``cameras=``, per camera: its view without the cloth
``context/<camera>/goal_images``     with ``cameras=``, per camera: (G, H, W, 3) every goal in its view
===================================  ===========================================================

``G`` is the task's ``max_goals`` (the most goals an episode has in any goal mode). The entries are
the reset info's ``background_image``, ``goal_images``, ``goal_costs``, ``table_homography`` and
``cameras`` (``intrinsics @ world_to_camera[:3]``, and each camera's ``background_image`` and
``goal_images``), bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any, Sequence

import numpy as np
from gymnasium import spaces

from cloth_envs.camera import Pinhole
from cloth_envs.scene import CAMERAS
from cloth_envs.simulator import ClothSimulator
from cloth_envs.validation import check_choice

COMPONENTS: dict[str, tuple[str, ...]] = {
    "rgb": ("image",),
    "depth": ("depth",),
    "rgbd": ("image", "depth"),
    "point_cloud": ("point_cloud",),
    "mask": ("mask",),
}
"""The camera components of each base mode (``state`` has none)."""
OBS_MODES = ("rgb", "rgb_goal", "state", *(f"{m}{s}" for m in COMPONENTS if m != "rgb" for s in ("", "_goal")))
MAX_POINTS = 100_000
GOAL_PREFIX = "goal_"
CONTEXT_PREFIX = "context/"
CONTEXT_KEYS = ("configuration", *(CONTEXT_PREFIX + k for k in (
    "background_image", "goal_images", "goal_costs", "goal_count", "table_homography")))
"""The episode-context keys besides each camera's ``context/<camera>/projection``."""


def check_cameras(cameras: Any) -> tuple[str, ...] | None:
    """``None``, or a non-empty sequence of distinct names of :data:`~cloth_envs.scene.CAMERAS`."""
    if cameras is None:
        return None
    if isinstance(cameras, str):
        raise TypeError(f"cameras must be None or a tuple of camera names from {CAMERAS}, got {cameras!r} "
                        f"(one camera: cameras=({cameras!r},))")
    if not isinstance(cameras, (tuple, list)):
        raise TypeError(f"cameras must be None or a tuple of camera names from {CAMERAS}, "
                        f"got {type(cameras).__name__}")
    if not cameras:
        raise ValueError(f"cameras must name at least one camera of {CAMERAS}, got ()")
    for name in cameras:
        check_choice("cameras entry", name, CAMERAS)
    if len(set(cameras)) != len(cameras):
        raise ValueError(f"cameras must be distinct, got {tuple(cameras)}")
    return tuple(cameras)


def state_vector(sim: ClothSimulator) -> np.ndarray:
    """The ``state`` observation: every gripper, keypoint and particle position, float32."""
    parts = [sim.gripper_positions(), sim.keypoint_positions(), sim.particle_positions()]
    return np.concatenate([p.ravel() for p in parts]).astype(np.float32)


def cloth_points(depth: np.ndarray, mask: np.ndarray, pose: Pinhole, n_points: int,
                 rng: np.random.Generator) -> np.ndarray:
    """(n_points, 3) float32 world points of the ``mask`` pixels of a ``depth`` render seen by
    ``pose``, drawn by ``rng`` (see the module docstring)."""
    rows, cols = np.nonzero(mask)
    if len(rows) == 0:
        return np.zeros((n_points, 3), np.float32)
    pick = rng.choice(len(rows), n_points, replace=False) if len(rows) >= n_points else \
        np.concatenate([np.arange(len(rows)), rng.choice(len(rows), n_points - len(rows))])
    rows, cols = rows[pick], cols[pick]
    return pose.unproject(depth[rows, cols], cols, rows, *mask.shape).astype(np.float32)


@dataclass(frozen=True)
class ObservationLayout:
    """What an env observes: ``obs_mode`` (:data:`OBS_MODES`) through ``cameras``.

    :param obs_mode: the mode.
    :param cameras: the cameras rendered (the env's scene camera alone unless ``cameras=`` is given).
    :param scene_camera: the env's scene camera, whose goal image the env renders for every goal.
    :param keyed: whether the observation is a Dict keyed ``"<camera>/<component>"`` (``cameras=``).
    :param image_shape: (height, width) of every render.
    :param n_points: points per point cloud.
    :param depth_far: metres to the far clipping plane, the largest depth a render reads.
    :param context: whether the observation carries the episode context (``episode_context``).
    :param robot_dof: the robot's configuration size (its ``configuration`` entry).
    :param goal_slots: the context's goal slots (the task's ``max_goals``).
    """

    obs_mode: str
    cameras: tuple[str, ...]
    scene_camera: str
    keyed: bool
    image_shape: tuple[int, int]
    n_points: int
    depth_far: float
    context: bool = False
    robot_dof: int = 6
    goal_slots: int = 8

    @property
    def base(self) -> str:
        """The mode without its ``_goal`` suffix."""
        return self.obs_mode.removesuffix("_goal")

    @property
    def with_goal(self) -> bool:
        return self.obs_mode.endswith("_goal")

    @cached_property
    def entries(self) -> list[tuple[str, str, str]]:
        """(observation key, camera, component) of each entry, goal components after the current ones."""
        names = list(COMPONENTS.get(self.base, ()))
        names += [GOAL_PREFIX + n for n in names] if self.with_goal else []
        return [(f"{cam}/{n}" if self.keyed else n, cam, n) for cam in self.cameras for n in names]

    @cached_property
    def bare_key(self) -> str | None:
        """The component name of an observation that is one bare array (``"state"`` for state), else None."""
        if self.base == "state":
            return "state"
        entries = self.entries
        return entries[0][2] if len(entries) == 1 and not self.keyed and not self.context else None

    @cached_property
    def keys(self) -> list[str]:
        """The observation's keys, current entries first (a bare observation: its component name)."""
        return [self.bare_key] if self.bare_key is not None else [key for key, _, _ in self.entries]

    def component_space(self, component: str) -> spaces.Box:
        h, w = self.image_shape
        name = component.removeprefix(GOAL_PREFIX)
        if name == "image":
            return spaces.Box(0, 255, (h, w, 3), np.uint8)
        if name == "depth":
            return spaces.Box(0.0, self.depth_far, (h, w, 1), np.float32)
        if name == "mask":
            return spaces.Box(0, 1, (h, w), np.bool_)
        return spaces.Box(-np.inf, np.inf, (self.n_points, 3), np.float32)

    def space(self, state_size: int) -> spaces.Space:
        """The observation space (``state_size``: the length of :func:`state_vector`)."""
        if self.base == "state":
            return spaces.Box(-np.inf, np.inf, (state_size,), np.float32)
        if self.bare_key is not None:
            return self.component_space(self.bare_key)
        return spaces.Dict({**{key: self.component_space(name) for key, _, name in self.entries},
                            **(self.context_spaces() if self.context else {})})

    def context_spaces(self) -> dict[str, spaces.Box]:
        """The episode-context entries' spaces (see the module doc)."""
        h, w, m = *self.image_shape, self.goal_slots
        out = {
            "configuration": spaces.Box(-np.inf, np.inf, (self.robot_dof,), np.float64),
            CONTEXT_PREFIX + "background_image": spaces.Box(0, 255, (h, w, 3), np.uint8),
            CONTEXT_PREFIX + "goal_images": spaces.Box(0, 255, (m, h, w, 3), np.uint8),
            CONTEXT_PREFIX + "goal_costs": spaces.Box(-np.inf, np.inf, (m,), np.float64),
            CONTEXT_PREFIX + "goal_count": spaces.Box(1, m, (1,), np.int64),
            CONTEXT_PREFIX + "table_homography": spaces.Box(-np.inf, np.inf, (3, 3), np.float64),
        }
        for cam in self.cameras:
            out[f"{CONTEXT_PREFIX}{cam}/projection"] = spaces.Box(-np.inf, np.inf, (3, 4), np.float64)
            if self.keyed:
                out[f"{CONTEXT_PREFIX}{cam}/background_image"] = spaces.Box(0, 255, (h, w, 3), np.uint8)
                out[f"{CONTEXT_PREFIX}{cam}/goal_images"] = spaces.Box(0, 255, (m, h, w, 3), np.uint8)
        return out

    def context_entries(self, sim: ClothSimulator, goal_images: Sequence[np.ndarray], goal_costs: Sequence[float],
                        background: np.ndarray, configuration: np.ndarray,
                        camera_views: dict[str, dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
        """The episode-context entries now: the episode's goal images and costs, its ``background``
        image, the robot's ``configuration`` and (with ``cameras=``) each camera's
        ``camera_views`` (its ``background_image`` and ``goal_images``): the reset info's arrays, in
        the module doc's layout."""
        m = len(goal_images)
        if m > self.goal_slots:
            raise RuntimeError(f"episode_context holds {self.goal_slots} goals (the task's max_goals), this episode "
                               f"has {m}: raise the task class's max_goals")

        def slots(stack: Sequence[np.ndarray]) -> np.ndarray:
            out = np.zeros((self.goal_slots, *self.image_shape, 3), np.uint8)
            out[:m] = stack
            return out

        images = slots(goal_images)
        costs = np.zeros(self.goal_slots)
        costs[:m] = goal_costs
        out = {"configuration": np.asarray(configuration, np.float64).ravel().copy(),
               CONTEXT_PREFIX + "background_image": background.copy(), CONTEXT_PREFIX + "goal_images": images,
               CONTEXT_PREFIX + "goal_costs": costs, CONTEXT_PREFIX + "goal_count": np.array([m], np.int64),
               CONTEXT_PREFIX + "table_homography": sim.table_homography(*self.image_shape)}
        for cam, calibration in self.camera_info(sim).items():
            out[f"{CONTEXT_PREFIX}{cam}/projection"] = calibration["intrinsics"] @ calibration["world_to_camera"][:3]
            if self.keyed:
                out[f"{CONTEXT_PREFIX}{cam}/background_image"] = camera_views[cam]["background_image"].copy()
                out[f"{CONTEXT_PREFIX}{cam}/goal_images"] = slots(camera_views[cam]["goal_images"])
        return out

    def camera_views(self, sim: ClothSimulator, goal_views: Sequence[tuple[np.ndarray, dict[str, np.ndarray]]],
                     background: np.ndarray) -> dict[str, dict[str, np.ndarray]]:
        """Per observation camera, the episode's ``goal_images`` (G, H, W, 3) and ``background_image``
        in its view: ``goal_views`` holds each goal's scene-camera image and its images from the
        :attr:`other_cameras`, ``background`` the scene camera's background (the others are rendered)."""
        h, w = self.image_shape
        return {cam: {"goal_images": np.stack([image if cam == self.scene_camera else others[cam]
                                               for image, others in goal_views]),
                      "background_image": background if cam == self.scene_camera else
                      sim.render_background(h, w, cam)} for cam in self.cameras}

    @property
    def other_cameras(self) -> tuple[str, ...]:
        """The observation cameras besides the scene camera."""
        return tuple(c for c in self.cameras if c != self.scene_camera)

    def _rendered_goal(self, camera: str, name: str) -> bool:
        """Whether entry ``name`` of ``camera`` is a goal view rendered from the goal's configuration
        (every goal entry but the scene camera's goal image, which the env has as ``goal.image``)."""
        return name.startswith(GOAL_PREFIX) and (camera, name) != (self.scene_camera, "goal_image")

    @cached_property
    def needs_goal_renders(self) -> bool:
        """Whether any goal entry is rendered from the goal's configuration (:meth:`goal_renders`)."""
        return any(self._rendered_goal(cam, n) for _, cam, n in self.entries)

    def render(self, sim: ClothSimulator, camera: str, component: str, rng: np.random.Generator) -> np.ndarray:
        """One component of ``camera``'s view of the simulator as it is now."""
        h, w = self.image_shape
        if component == "image":
            return sim.render(h, w, camera)
        if component == "depth":
            return sim.render_depth(h, w, camera)[..., None]
        if component == "mask":
            return sim.cloth_mask(h, w, camera)
        check_choice("component", component, ("image", "depth", "mask", "point_cloud"))
        return cloth_points(sim.render_depth(h, w, camera), sim.cloth_mask(h, w, camera), sim.camera_pose(camera),
                            self.n_points, rng)

    def goal_renders(self, sim: ClothSimulator, rng: np.random.Generator) -> dict[str, np.ndarray]:
        """The goal entries (by key) rendered from the simulator's configuration now (a goal's,
        placed by the env)."""
        return {key: self.render(sim, cam, n.removeprefix(GOAL_PREFIX), rng) for key, cam, n in self.entries
                if self._rendered_goal(cam, n)}

    def observe(self, sim: ClothSimulator, rng: np.random.Generator, goal_image: np.ndarray | None,
                goal_renders: dict[str, np.ndarray], context: dict[str, np.ndarray] | None = None) -> Any:
        """The observation now: renders of the current entries, the current goal's entries from
        ``goal_image`` (the scene camera's) and ``goal_renders`` (:meth:`goal_renders`), and the
        ``context`` entries (:meth:`context_entries`) with ``episode_context``."""
        if self.base == "state":
            return state_vector(sim)
        if self.bare_key is not None:
            return self.render(sim, self.cameras[0], self.bare_key, rng)
        out: dict[str, np.ndarray] = {}
        for key, cam, name in self.entries:
            if not name.startswith(GOAL_PREFIX):
                out[key] = self.render(sim, cam, name, rng)
            elif self._rendered_goal(cam, name):
                out[key] = goal_renders[key].copy()
            else:
                out[key] = goal_image.copy()
        if self.context:
            out.update(context)
        return out

    def camera_info(self, sim: ClothSimulator) -> dict[str, dict[str, np.ndarray]]:
        """Per observation camera, its ``intrinsics`` (3x3 OpenCV K for the observation's image size),
        ``camera_to_world`` and ``world_to_camera`` (4x4, OpenCV axes: x right, y down, z forward),
        at the pose it renders from (``randomize_visuals``' jitter included)."""
        out = {}
        for cam in self.cameras:
            pose = sim.camera_pose(cam)
            to_world = pose.camera_to_world()
            out[cam] = {"intrinsics": pose.intrinsics(*self.image_shape), "camera_to_world": to_world,
                        "world_to_camera": np.linalg.inv(to_world)}
        return out


def make_layout(obs_mode: str, cameras: Sequence[str] | None, sim: ClothSimulator, image_shape: tuple[int, int],
                n_points: int, context: bool = False, robot_dof: int = 6, goal_slots: int = 8) -> ObservationLayout:
    """The checked layout of an env's ``obs_mode``, ``cameras``, ``n_points`` and ``episode_context``
    (``context``) arguments, the scene camera of ``sim`` when ``cameras`` is ``None``."""
    check_choice("obs_mode", obs_mode, OBS_MODES)
    chosen = check_cameras(cameras)
    for what, given in (("cameras", chosen is not None), ("episode_context", context)):
        if given and obs_mode == "state":
            raise ValueError(f"{what}={chosen if what == 'cameras' else context} needs a camera obs_mode; "
                             f"obs_mode='state' renders nothing (choose one of "
                             f"{[m for m in OBS_MODES if m != 'state']})")
    far = float(sim.model.vis.map.zfar * sim.model.stat.extent) * 1.001  # the float32 depth may round above it
    return ObservationLayout(obs_mode, chosen or (sim.config.camera,), sim.config.camera, chosen is not None,
                             tuple(image_shape), n_points, far, context, robot_dof, goal_slots)

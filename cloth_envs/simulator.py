"""The physics side: compiles the cloth scene and gives named access to it.

Tasks (initial state, reward, success) live in :mod:`cloth_envs.tasks`; nothing here knows about
them. The scene (cloth, grippers, grasp equalities, cameras) is defined and composed by
:mod:`cloth_envs.scene`; :class:`ClothSimulator` compiles it, steps it, grasps, edits the material
and the visuals in place, and renders it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import mujoco
import numpy as np

from cloth_envs import egl
from cloth_envs.camera import Pinhole
from cloth_envs.materials import Material, get_material
from cloth_envs.scene import CAMERAS, GRIPPER_GEOM_GROUP, SimConfig, build_spec, gripper_body, vertex_body
from cloth_envs.validation import check_choice

# mj_getState with full physics plus mocap poses and equality switches (the grasps).
STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION
MAX_IMAGE_SIZE = (480, 640)  # (height, width) of the offscreen buffer in scene.xml
# A vertex moving faster than this (m/s) means the solver has blown up.
UNSTABLE_SPEED = 50.0
# MuJoCo resets the data itself on these, so the state can look finite after a blow-up.
_DIVERGENCE_WARNINGS = [int(w) for w in (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
                                         mujoco.mjtWarning.mjWARN_BADQACC)]


# Fork after rendering. Mesa's software rasteriser (llvmpipe) starts worker threads ("llvmpipe-N")
# with the first GL context; a child forked while they exist inherits their locks but not the
# threads, and its first render waits forever on a futex in swrast_dri.so. Closing the renderers
# before the fork does not help (the thread pool outlives them). LP_NUM_THREADS=0 (rasterise in the
# calling thread; cloth_envs sets it by default) removes the threads, and forked workers then work
# (render times with and without it: docs/environments.md). For a process that still forks while
# such threads exist (LP_NUM_THREADS set by the user, or mujoco rendered before cloth_envs was
# imported) the child's render raises at once instead of hanging.
_LLVMPIPE_THREADS_AT_FORK = 0


def _llvmpipe_thread_count() -> int:
    try:
        tasks = os.listdir("/proc/self/task")
    except OSError:  # not Linux: nothing to detect
        return 0
    count = 0
    for tid in tasks:
        try:
            with open(f"/proc/self/task/{tid}/comm") as fh:
                count += fh.read().startswith("llvmpipe")
        except OSError:  # the thread ended meanwhile
            pass
    return count


def _before_fork() -> None:
    global _LLVMPIPE_THREADS_AT_FORK
    _LLVMPIPE_THREADS_AT_FORK = _llvmpipe_thread_count()


def _after_fork_in_parent() -> None:
    global _LLVMPIPE_THREADS_AT_FORK
    _LLVMPIPE_THREADS_AT_FORK = 0


if hasattr(os, "register_at_fork"):
    os.register_at_fork(before=_before_fork, after_in_parent=_after_fork_in_parent)

FORK_AFTER_RENDER_MESSAGE = (
    "this process was forked from one that had rendered with Mesa llvmpipe worker threads running; "
    "rendering here would deadlock. Fix: set LP_NUM_THREADS=0 before the first render (import "
    "cloth_envs before mujoco does this), or start workers without fork: gym.make_vec(..., "
    "vectorization_mode='async', vector_kwargs={'context': 'forkserver'}) with the id "
    "'cloth_envs:<EnvId>'."
)


def check_image_size(height: int, width: int) -> None:
    """Raise ValueError unless the offscreen buffer can hold a (height, width) image."""
    if not (16 <= height <= MAX_IMAGE_SIZE[0] and 16 <= width <= MAX_IMAGE_SIZE[1]):
        raise ValueError(f"image size (height, width)={(height, width)} must lie within 16x16 and "
                         f"{MAX_IMAGE_SIZE[0]}x{MAX_IMAGE_SIZE[1]}")


@dataclass(frozen=True)
class VisualRandomization:
    """Per-episode visual variation: cloth colour, key-light direction and camera jitter."""

    hue_shift: float = 0.08
    brightness: tuple[float, float] = (0.8, 1.15)
    light_jitter: float = 0.25
    camera_jitter: float = 0.01  # metres


RENDER_KINDS = ("rgb", "depth", "segmentation")


class ClothSimulator:
    """A cloth on a table, grippers that grasp its keypoints, and an offscreen camera.

    :param config: the scene definition.
    """

    def __init__(self, config: SimConfig | None = None) -> None:
        self.config = config or SimConfig()
        self.mesh = self.config.mesh
        self.base_material = get_material(self.config.material)
        self.workspace = self.config.workspace
        names = [g.name for g in self.config.grippers]
        if len(set(names)) != len(names):
            raise ValueError(f"gripper names must be unique, got {names}")
        self.spec = build_spec(self.config, self.base_material)
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        self._index_model()
        self._nominal = {
            "stiffness": self.model.flex_stiffness.copy(),
            "bending": self.model.flex_bending.copy(),
            "body_mass": self.model.body_mass.copy(),
            "body_inertia": self.model.body_inertia.copy(),
            "light_dir": self.model.light_dir.copy(),
            "cam_pos": self.model.cam_pos.copy(),
        }
        self.material = self.base_material
        self._renderers: dict[tuple[int, int, str], mujoco.Renderer] = {}  # (height, width, RENDER_KINDS)
        self._render_display = 0  # cloth_envs.egl display slot of new renderers
        mujoco.mj_forward(self.model, self.data)

    # ----------------------------------------------------------------- model indexing
    def _index_model(self) -> None:
        m = self.model
        self.vertex_body_ids = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, vertex_body(i)) for i in range(self.mesh.n_vertices)]
        )
        adr = m.body_jntadr[self.vertex_body_ids]
        self.vertex_qpos_idx = m.jnt_qposadr[adr][:, None] + np.arange(3)
        self.vertex_dof_idx = m.jnt_dofadr[adr][:, None] + np.arange(3)
        self.vertex_rest = m.body_pos[self.vertex_body_ids].copy()
        self.gripper_names = [g.name for g in self.config.grippers]
        self.mocap_ids = np.array(
            [m.body_mocapid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, gripper_body(n))]
             for n in self.gripper_names]
        )
        self._grasp_eq: dict[tuple[str, str], int] = {}
        for g in self.gripper_names:
            for key in self.mesh.keypoints:
                self._grasp_eq[(g, key)] = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, f"grasp_{g}_{key}")
        self._grasp_eq_ids = np.array(list(self._grasp_eq.values()), dtype=np.intp)
        self._centre_grasp_anchors()
        self.camera_ids = {name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, name) for name in CAMERAS}
        self.camera_id = self.camera_ids[self.config.camera]
        self.table_geom_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table")
        self.cloth_height = float(self.vertex_rest[0, 2])

    def _centre_grasp_anchors(self) -> None:
        # The compiler (and mj_setConst) puts the body2 anchor where the gripper was at qpos0;
        # grasps must hold the vertex centre instead.
        self.model.eq_data[self._grasp_eq_ids, 3:6] = 0.0

    # ----------------------------------------------------------------- named accessors
    @property
    def n_grippers(self) -> int:
        return len(self.gripper_names)

    def particle_positions(self) -> np.ndarray:
        """(n_vertices, 3) world positions of the cloth vertices."""
        return self.data.qpos[self.vertex_qpos_idx] + self.vertex_rest

    def particle_velocities(self) -> np.ndarray:
        return self.data.qvel[self.vertex_dof_idx].copy()

    def set_particle_positions(self, positions: np.ndarray) -> None:
        """Place the cloth vertices (n_vertices, 3) at rest."""
        positions = np.asarray(positions, dtype=np.float64)
        if positions.shape != (self.mesh.n_vertices, 3):
            raise ValueError(f"positions must have shape {(self.mesh.n_vertices, 3)}, got {positions.shape}")
        self.data.qpos[self.vertex_qpos_idx] = positions - self.vertex_rest
        self.data.qvel[self.vertex_dof_idx] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def keypoint_positions(self, names: Sequence[str] | None = None) -> np.ndarray:
        """(k, 3) positions of the named keypoints (all, in mesh order, by default)."""
        names = list(self.mesh.keypoints) if names is None else names
        return self.particle_positions()[[self.mesh.keypoints[n] for n in names]]

    def gripper_positions(self) -> np.ndarray:
        """(n_grippers, 3) gripper positions."""
        return self.data.mocap_pos[self.mocap_ids].copy()

    def set_gripper_positions(self, positions: np.ndarray) -> None:
        self.data.mocap_pos[self.mocap_ids] = self.workspace.clip(np.asarray(positions, dtype=np.float64))
        mujoco.mj_forward(self.model, self.data)

    def flat_configuration(self, center: Sequence[float] = (0.0, 0.0), yaw: float = 0.0,
                           height: float | None = None) -> np.ndarray:
        """Vertex positions of the mesh lying flat, rotated by ``yaw`` and centred at ``center``."""
        c, s = np.cos(yaw), np.sin(yaw)
        xy = self.mesh.vertices @ np.array([[c, s], [-s, c]]) + np.asarray(center, dtype=np.float64)
        z = np.full(self.mesh.n_vertices, self.cloth_height if height is None else height)
        return np.column_stack([xy, z])

    # ----------------------------------------------------------------- grasping
    def grasp(self, gripper: str, keypoint: str, snap: bool = True) -> None:
        """Attach ``keypoint`` to ``gripper``; with ``snap`` the gripper first moves onto the point."""
        if (gripper, keypoint) not in self._grasp_eq:
            raise ValueError(f"cannot grasp {keypoint!r} with {gripper!r}: grippers {self.gripper_names}, "
                             f"keypoints {list(self.mesh.keypoints)}")
        if snap:
            g = self.gripper_names.index(gripper)
            self.data.mocap_pos[self.mocap_ids[g]] = self.particle_positions()[self.mesh.keypoints[keypoint]]
        self.data.eq_active[self._grasp_eq[(gripper, keypoint)]] = 1
        mujoco.mj_forward(self.model, self.data)

    def release(self, gripper: str) -> None:
        """Let go of everything ``gripper`` holds."""
        for (g, _), eq in self._grasp_eq.items():
            if g == gripper:
                self.data.eq_active[eq] = 0

    def grasped(self, gripper: str) -> list[str]:
        """Keypoints ``gripper`` holds now."""
        return [k for (g, k), eq in self._grasp_eq.items() if g == gripper and self.data.eq_active[eq]]

    # ----------------------------------------------------------------- dynamics
    def reset(self) -> None:
        """Cloth flat at the origin, grippers holding nothing, material back to the preset."""
        mujoco.mj_resetData(self.model, self.data)
        self.set_material(self.base_material)
        mujoco.mj_forward(self.model, self.data)

    def step(self, gripper_targets: np.ndarray, n_substeps: int) -> bool:
        """Move grippers linearly to ``gripper_targets`` over ``n_substeps`` physics steps.

        Returns False (and stops early) if the simulation became unstable.
        """
        model, data = self.model, self.data
        start = self.gripper_positions()
        target = self.workspace.clip(np.asarray(gripper_targets, dtype=np.float64))
        # The whole path at once (the same floats as start + (target - start) * (k / n) per substep)
        # and the arrays looked up once: the Python between two mj_step calls holds the GIL, and
        # cloth_envs.vector steps several envs in parallel threads.
        path = start + (target - start) * (np.arange(1, n_substeps + 1) / n_substeps)[:, None, None]
        mocap, ids = data.mocap_pos, self.mocap_ids
        for k in range(n_substeps):
            mocap[ids] = path[k]
            mujoco.mj_step(model, data)
            if not self.is_stable():
                return False
        return True

    def settle(self, n_substeps: int) -> bool:
        """Let the cloth rest with the grippers where they are."""
        return self.step(self.gripper_positions(), n_substeps)

    def substeps(self, seconds: float) -> int:
        """Physics steps in ``seconds`` (at least 1): set-up motions are given in seconds, so that
        they mean the same at any timestep."""
        return max(1, round(seconds / self.model.opt.timestep))

    def is_stable(self) -> bool:
        """False if the state is non-finite, a vertex flies off, or MuJoCo flagged a divergence."""
        d = self.data
        qvel = d.qvel
        if d.warning.number[_DIVERGENCE_WARNINGS].any() or not np.isfinite(d.qpos).all():
            return False
        # Both bounds without |qvel|'s temporary; a NaN fails either comparison.
        return bool(qvel.max(initial=0.0) < UNSTABLE_SPEED and qvel.min(initial=0.0) > -UNSTABLE_SPEED)

    def get_state(self) -> np.ndarray:
        """Full physics state, mocap poses and grasp switches (``mj_getState``)."""
        state = np.empty(mujoco.mj_stateSize(self.model, STATE_SPEC))
        mujoco.mj_getState(self.model, self.data, state, STATE_SPEC)
        return state

    def set_state(self, state: np.ndarray) -> None:
        state = np.asarray(state, dtype=np.float64)
        expected = mujoco.mj_stateSize(self.model, STATE_SPEC)
        if state.shape != (expected,):
            raise ValueError(f"state must have shape ({expected},), got {state.shape}")
        mujoco.mj_setState(self.model, self.data, state, STATE_SPEC)
        self.data.warning.number[:] = 0
        mujoco.mj_forward(self.model, self.data)

    # ----------------------------------------------------------------- material
    def set_material(self, material: Material) -> None:
        """Change the cloth's physics in place (no recompile).

        Elastic and bending stiffness are linear in Young's modulus (checked against a recompile),
        so they are rescaled from the compiled preset. Poisson ratio and thickness stay the preset's.
        """
        m, base = self.model, self.base_material
        m.flex_stiffness[:] = self._nominal["stiffness"] * (material.young / base.young)
        m.flex_bending[:] = self._nominal["bending"] * (material.young / base.young)
        m.flex_damping[:] = material.damping
        mass_scale = material.mass / base.mass
        bodies = self.vertex_body_ids
        m.body_mass[bodies] = self._nominal["body_mass"][bodies] * mass_scale
        m.body_inertia[bodies] = self._nominal["body_inertia"][bodies] * mass_scale
        m.flex_friction[:, 0] = material.friction
        m.geom_friction[self.table_geom_id, 0] = material.friction
        mujoco.mj_setConst(m, self.data)
        self._centre_grasp_anchors()
        self.material = material

    # ----------------------------------------------------------------- rendering
    def set_visuals(self, rng: np.random.Generator | None, randomization: VisualRandomization | None,
                    other_cameras: Sequence[str] = ()) -> None:
        """Nominal look, or a random variation of it when both arguments are given: the cloth colour,
        the key light and the scene camera's position, then each of ``other_cameras``' positions (drawn
        after the rest, so the scene camera's episode is the same with or without them)."""
        m = self.model
        m.light_dir[:] = self._nominal["light_dir"]
        m.cam_pos[:] = self._nominal["cam_pos"]
        rgba = np.array(self.config.cloth_rgba)
        if rng is not None and randomization is not None:
            r = randomization
            rgb = np.roll(rgba[:3], int(rng.integers(0, 3))) if rng.random() < 0.3 else rgba[:3]
            rgb = np.clip(rgb * rng.uniform(*r.brightness) + rng.uniform(-r.hue_shift, r.hue_shift, 3), 0, 1)
            rgba = np.append(rgb, 1.0)
            light = m.light_dir[0] + rng.uniform(-r.light_jitter, r.light_jitter, 3) * [1, 1, 0]
            m.light_dir[0] = light / np.linalg.norm(light)
            m.cam_pos[self.camera_id] += rng.uniform(-r.camera_jitter, r.camera_jitter, 3)
            for name in other_cameras:
                m.cam_pos[self._camera_id(name)] += rng.uniform(-r.camera_jitter, r.camera_jitter, 3)
        m.flex_rgba[0] = rgba

    # Model fields that set_visuals edits: with set_material's material, the episode's model edits.
    VISUAL_FIELDS = ("flex_rgba", "light_dir", "cam_pos")

    def get_visuals(self) -> dict[str, np.ndarray]:
        """Copies of the model fields :meth:`set_visuals` changes."""
        return {name: getattr(self.model, name).copy() for name in self.VISUAL_FIELDS}

    def restore_visuals(self, visuals: dict[str, np.ndarray]) -> None:
        """Put back fields from :meth:`get_visuals` (same model layout required)."""
        for name in self.VISUAL_FIELDS:
            target = getattr(self.model, name)
            value = np.asarray(visuals[name])
            if value.shape != target.shape:
                raise ValueError(f"visuals[{name!r}] must have shape {target.shape}, got {value.shape}")
            target[:] = value

    def render(self, height: int = 128, width: int = 128, camera: str | None = None) -> np.ndarray:
        """RGB uint8 image (height, width, 3) from ``camera`` (``None``: the scene camera)."""
        return self._renderer(height, width, "rgb", camera).render()

    def render_depth(self, height: int = 128, width: int = 128, camera: str | None = None) -> np.ndarray:
        """float32 (height, width) depth from ``camera`` (``None``: the scene camera): metres along
        the view axis to the first surface (MuJoCo's depth render; the far plane where nothing is hit)."""
        return self._renderer(height, width, "depth", camera).render()

    def render_segmentation(self, height: int = 128, width: int = 128, camera: str | None = None) -> np.ndarray:
        """MuJoCo's segmentation render from ``camera`` (``None``: the scene camera): int32 (height,
        width, 2), per pixel the object id and the ``mjtObj`` type (-1, -1 where nothing is hit)."""
        return self._renderer(height, width, "segmentation", camera).render()

    def camera_pose(self, camera: str | None = None) -> Pinhole:
        """The :class:`~cloth_envs.camera.Pinhole` of ``camera`` (``None``: the scene camera) as it
        renders now, ``randomize_visuals``' jitter included."""
        mujoco.mj_camlight(self.model, self.data)  # cam_xpos after an edit of cam_pos
        return Pinhole.of(self.model, self.data, self._camera_id(camera))

    def _camera_id(self, camera: str | None) -> int:
        """The MuJoCo id of ``camera`` (``None``: the scene camera); ValueError naming :data:`CAMERAS`."""
        return self.camera_id if camera is None else self.camera_ids[check_choice("camera", camera, CAMERAS)]

    def table_homography(self, height: int = 128, width: int = 128) -> np.ndarray:
        """(3, 3) homography from the table plane at the flat cloth's height (world x, y in metres) to
        the pixels (column, row) of a ``height`` x ``width`` render, for the camera at its nominal
        pose: a robot's camera calibration, which knows nothing of ``randomize_visuals``' camera
        jitter."""
        check_image_size(height, width)
        m, cam = self.model, self.camera_id
        if m.cam_bodyid[cam] != 0 or m.cam_mode[cam] != mujoco.mjtCamLight.mjCAMLIGHT_FIXED:
            raise ValueError(f"table_homography needs a fixed camera of the world body, camera "
                             f"{self.config.camera!r} is not")
        rotation = np.zeros(9)
        mujoco.mju_quat2Mat(rotation, m.cam_quat[cam])
        nominal = Pinhole(self._nominal["cam_pos"][cam].copy(), rotation.reshape(3, 3), float(m.cam_fovy[cam]))
        return nominal.table_homography(height, width, self.cloth_height)

    def render_background(self, height: int = 128, width: int = 128, camera: str | None = None) -> np.ndarray:
        """RGB uint8 image (height, width, 3) from ``camera`` (``None``: the scene camera) of the scene
        without the cloth and the grippers (robot spheres and human hands): the empty table a camera
        sees before the cloth is laid down, with the current visuals (light, camera jitter). Hidden
        through MuJoCo's scene options only (flex group 0 and geom group :data:`GRIPPER_GEOM_GROUP`
        off for this one update), so :meth:`render` is unchanged."""
        return self._renderer(height, width, "rgb", camera, scene_option=self._background_option()).render()

    def _background_option(self) -> mujoco.MjvOption:
        option = mujoco.MjvOption()
        option.flexgroup[:] = 1
        option.flexgroup[0] = 0  # the cloth flex (flexcomp's default group)
        option.geomgroup[GRIPPER_GEOM_GROUP] = 0
        return option

    def cloth_mask(self, height: int = 128, width: int = 128, camera: str | None = None) -> np.ndarray:
        """Boolean (height, width) mask of the pixels showing the cloth (the flex), from
        :meth:`render_segmentation`: the ground truth for foreground segmentation."""
        return self.render_segmentation(height, width, camera)[..., 1] == int(mujoco.mjtObj.mjOBJ_FLEX)

    def _renderer(self, height: int, width: int, kind: str, camera: str | None = None,
                  scene_option: mujoco.MjvOption | None = None) -> mujoco.Renderer:
        """The kept renderer of this size and kind (:data:`RENDER_KINDS`), with the scene of the
        current state seen from ``camera`` (``None``: the scene camera), drawn with ``scene_option``
        for this update only (``None``: the default options)."""
        check_image_size(height, width)
        cam = self._camera_id(camera)
        key = (height, width, kind)
        renderer = self._renderers.get(key)
        if renderer is None:  # created lazily: EGL contexts do not survive pickling into subprocesses
            if _LLVMPIPE_THREADS_AT_FORK:
                raise RuntimeError(FORK_AFTER_RENDER_MESSAGE)
            try:
                renderer = egl.renderer(self.model, height, width, self._render_display)
            except mujoco.FatalError as err:
                raise RuntimeError(
                    "MuJoCo could not create an OpenGL context. Without a display, set MUJOCO_GL=egl "
                    "(or osmesa) before mujoco is first imported, e.g. import cloth_envs first."
                ) from err
            if kind == "segmentation":
                renderer.enable_segmentation_rendering()
            elif kind == "depth":
                renderer.enable_depth_rendering()
            self._renderers[key] = renderer
        renderer.update_scene(self.data, camera=cam, scene_option=scene_option)
        return renderer

    def render_configuration(self, particles: np.ndarray, grippers: np.ndarray,
                             height: int = 128, width: int = 128, settle_substeps: int = 0) -> np.ndarray:
        """Image of the cloth and grippers placed at given positions, after ``settle_substeps``
        physics steps from rest with the grippers held there (the grasps as they are now; an
        unstable settle falls back to the placed configuration); the current state is kept."""
        return self.in_configuration(particles, grippers, settle_substeps, lambda: self.render(height, width))

    def in_configuration(self, particles: np.ndarray, grippers: np.ndarray, settle_substeps: int,
                         fn: Callable[[], Any]) -> Any:
        """``fn()`` called with the cloth and grippers placed as :meth:`render_configuration` places
        them (settled likewise); the current state is kept."""
        state = self.get_state()
        self.data.qpos[self.vertex_qpos_idx] = np.asarray(particles) - self.vertex_rest
        self.data.mocap_pos[self.mocap_ids] = grippers
        if settle_substeps > 0:
            self.data.qvel[:] = 0.0
            placed = self.get_state()
            if not self.step(grippers, settle_substeps):  # mj_step does the forward pass itself
                self.set_state(placed)
        mujoco.mj_forward(self.model, self.data)
        try:
            return fn()
        finally:
            self.set_state(state)

    def set_render_display(self, display: int) -> None:
        """Put this simulator's renderers on EGL display slot ``display`` (:func:`cloth_envs.egl.renderer`:
        0 is MuJoCo's, 1 a second display with its own software rasteriser, used by
        :class:`cloth_envs.vector.ClothVectorEnv`'s second thread). Renderers made before are closed
        (call it in the thread that rendered with them); the images are the same on either."""
        self._render_display = check_choice("display", display, (0, egl.SECOND_DISPLAY))
        self.close()

    def close(self) -> None:
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()

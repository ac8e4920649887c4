"""The peer: the same lift-and-fold in PyBullet's soft-body cloth, with DEDO's simulation settings.

DEDO (Antonova et al., 2021, github.com/contactrika/dedo) runs PyBullet at ``sim_freq=500`` with
``sim_steps_per_action=8``: every action is 8 calls of ``stepSimulation`` of 1/500 s each (16 ms,
62.5 actions/s), and the camera image (DEDO's ``get_obs``) is taken once per action. That is what
"500 Hz, 8 substeps per action" means here (not ``numSubSteps=8``, which would split each 2 ms step
into eight of 0.25 ms). The cloth is the same 0.4 m square grid as ours
(:func:`cloth_envs.mesh.square_grid`, written as an OBJ file, same vertex order: PyBullet keeps it,
checked on load), laid in the same start pose; two kinematic anchor bodies at the same two
adjacent corners follow the ClothFold expert's waypoints at the same speed (0.2 m/s). Fold success
uses the same metric: :func:`cloth_envs.metrics.fold_distance` over mirrored vertex pairs.

Needs the optional extra: ``pip install -e ".[peer]"`` (pybullet 3.2.7).
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from cloth_envs.mesh import ClothMesh
from cloth_envs.metrics import fold_distance

PHYSICS_HZ = 500  # DEDO's sim_freq
STEPS_PER_ACTION = 8  # DEDO's sim_steps_per_action
FLEW_OFF = 1.0  # m from the origin: a vertex out there means the solver blew up (the workspace is < 0.5 m)


@dataclass(frozen=True)
class PeerSettings:
    """``loadSoftBody`` arguments of the peer cloth.

    DEDO's ``load_deform_object`` uses mass-spring with bending springs, self-collision and face
    contact, springs 30 (elastic), 30 (bending), 1 (damping) by default, ``collisionMargin=0.05``,
    ``repulsionStiffness=1000`` and a 10 kg mass for its 1 m-scale meshes. Scaled to this 0.4 m,
    50 g cloth (ours' ``stretchable`` mass): a 5 cm margin would hold the two folded layers apart by
    more than a grid spacing (2.7-3.6 cm), so the margin is 4 mm (our vertex radius);
    ``springDampingAllDirections=0`` as the issue asks (DEDO has 1); friction 1 like our table.
    Bending stiffness 0.3 instead of DEDO's 30, which leaves the folded half standing in an arch over
    the crease (the values tried: ``docs/benchmarks.md``).
    """

    mass: float = 0.05
    elastic_stiffness: float = 30.0
    bending_stiffness: float = 0.3
    damping_stiffness: float = 1.0
    friction: float = 1.0
    collision_margin: float = 0.004
    repulsion_stiffness: float = 1000.0  # DEDO's value

    def load_kwargs(self) -> dict[str, Any]:
        return dict(mass=self.mass, useNeoHookean=0, useMassSpring=1, useBendingSprings=1,
                    springElasticStiffness=self.elastic_stiffness, springBendingStiffness=self.bending_stiffness,
                    springDampingStiffness=self.damping_stiffness, springDampingAllDirections=0,
                    useSelfCollision=1, useFaceContact=1, frictionCoeff=self.friction,
                    collisionMargin=self.collision_margin, repulsionStiffness=self.repulsion_stiffness)


def write_obj(positions: np.ndarray, faces: np.ndarray, path: str) -> None:
    """Vertices (in order) and triangles as a Wavefront OBJ file."""
    lines = [f"v {x:.7f} {y:.7f} {z:.7f}" for x, y, z in positions]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: position, forward and up directions (world), vertical field of view."""

    position: np.ndarray
    forward: np.ndarray
    up: np.ndarray
    fovy: float

    @classmethod
    def from_mujoco(cls, model: Any, data: Any, name: str) -> "Camera":
        """The MuJoCo camera ``name`` (MuJoCo cameras look along their -z axis, y up)."""
        import mujoco

        cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        if cam < 0:
            raise ValueError(f"camera name={name!r} is not in the model")
        xmat = np.asarray(data.cam_xmat[cam]).reshape(3, 3)
        return cls(np.array(data.cam_xpos[cam]), -xmat[:, 2], xmat[:, 1].copy(), float(model.cam_fovy[cam]))


class PyBulletCloth:
    """A PyBullet deformable world: plane, the cloth, two kinematic anchors holding ``held`` vertices.

    :param mesh: the flat cloth mesh.
    :param positions: (n, 3) start positions of its vertices (world).
    :param held: indices of the two held vertices.
    :param camera: the camera to render from, or None (no rendering).
    :param image_size: (height, width) of rendered images.
    """

    def __init__(self, mesh: ClothMesh, positions: np.ndarray, held: tuple[int, int],
                 settings: PeerSettings = PeerSettings(), camera: Camera | None = None,
                 image_size: tuple[int, int] = (128, 128)) -> None:
        import pybullet as p
        import pybullet_data

        positions = np.asarray(positions, dtype=np.float64)
        if positions.shape != (mesh.n_vertices, 3):
            raise ValueError(f"positions must have shape ({mesh.n_vertices}, 3), got {positions.shape}")
        self._p = p
        self.client = p.connect(p.DIRECT)
        self.mesh, self.held, self.camera, self.image_size = mesh, tuple(held), camera, image_size
        self.physics_dt = 1.0 / PHYSICS_HZ
        self.action_dt = STEPS_PER_ACTION * self.physics_dt
        self.sim_time = 0.0
        c = self.client
        p.resetSimulation(p.RESET_USE_DEFORMABLE_WORLD, physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(self.physics_dt, physicsClientId=c)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        self.plane = p.loadURDF("plane.urdf", physicsClientId=c)
        # The OBJ holds the cloth in its start pose: a rigid placement of the flat grid, so the
        # springs' rest lengths are the flat ones.
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "cloth.obj")
            write_obj(positions, mesh.faces, path)
            self.body = p.loadSoftBody(path, basePosition=[0, 0, 0], scale=1.0, physicsClientId=c,
                                       **settings.load_kwargs())
        loaded = self.positions()
        if loaded.shape != positions.shape or np.abs(loaded - positions).max() > 1e-5:
            raise RuntimeError(f"PyBullet loaded the cloth as {loaded.shape[0]} vertices in another order than "
                               f"the {mesh.n_vertices} of the mesh; mirrored pairs would not match")
        self.anchors = []
        for v in self.held:
            shape = p.createVisualShape(p.GEOM_SPHERE, radius=0.012, rgbaColor=[0.85, 0.2, 0.2, 1], physicsClientId=c)
            anchor = p.createMultiBody(baseMass=0, baseVisualShapeIndex=shape, basePosition=positions[v].tolist(),
                                       physicsClientId=c)
            p.createSoftBodyAnchor(self.body, v, anchor, -1, physicsClientId=c)
            self.anchors.append(anchor)
        self._anchor_pos = positions[list(self.held)].copy()
        if camera is not None:
            self._view = p.computeViewMatrix(camera.position.tolist(), (camera.position + camera.forward).tolist(),
                                             camera.up.tolist(), physicsClientId=c)
            self._proj = p.computeProjectionMatrixFOV(camera.fovy, image_size[1] / image_size[0], 0.01, 5.0,
                                                      physicsClientId=c)

    def positions(self) -> np.ndarray:
        """(n, 3) cloth vertex positions."""
        p = self._p
        _, pos = p.getMeshData(self.body, -1, flags=p.MESH_DATA_SIMULATION_MESH, physicsClientId=self.client)
        return np.asarray(pos, dtype=np.float64)

    def anchor_positions(self) -> np.ndarray:
        """(2, 3) positions of the two anchors (the held corners)."""
        return self._anchor_pos.copy()

    def step(self, targets: np.ndarray) -> None:
        """One action: move the anchors linearly to ``targets`` over 8 physics steps of 2 ms."""
        p, c = self._p, self.client
        start, targets = self._anchor_pos, np.asarray(targets, dtype=np.float64)
        for k in range(1, STEPS_PER_ACTION + 1):
            now = start + (targets - start) * (k / STEPS_PER_ACTION)
            for anchor, x in zip(self.anchors, now):
                p.resetBasePositionAndOrientation(anchor, x.tolist(), [0, 0, 0, 1], physicsClientId=c)
            p.stepSimulation(physicsClientId=c)
        self._anchor_pos = targets.copy()
        self.sim_time += self.action_dt

    def render(self) -> np.ndarray:
        """(height, width, 3) uint8 image from the camera with the TinyRenderer (CPU)."""
        if self.camera is None:
            raise RuntimeError("this PyBulletCloth was made with camera=None; pass a Camera to render")
        p = self._p
        h, w = self.image_size
        _, _, rgba, _, _ = p.getCameraImage(w, h, self._view, self._proj, renderer=p.ER_TINY_RENDERER,
                                            physicsClientId=self.client)
        return np.asarray(rgba, dtype=np.uint8).reshape(h, w, 4)[:, :, :3]

    def close(self) -> None:
        if self.client is not None:
            self._p.disconnect(physicsClientId=self.client)
            self.client = None


class _AnchorExpertView:
    """What :class:`cloth_envs.experts.ScriptedExpert` reads from an env, over the PyBullet anchors:
    the same waypoint follower then drives both simulators."""

    def __init__(self, cloth: PyBulletCloth, waypoints: list[np.ndarray], workspace: Any, max_step: float) -> None:
        self.unwrapped = self
        self.cloth = cloth
        self.sim = SimpleNamespace(workspace=workspace)
        self.max_step = max_step
        self._waypoints = waypoints

    def robot_gripper_positions(self) -> np.ndarray:
        return self.cloth.anchor_positions()

    def expert_targets(self) -> None:
        return None

    def expert_waypoints(self) -> list[np.ndarray]:
        return self._waypoints


@dataclass(frozen=True)
class FoldTask:
    """One ClothFold-v0 episode's start, waypoints and metric, taken from the env itself."""

    mesh: ClothMesh
    start: np.ndarray  # (n, 3) vertex positions at reset
    held: tuple[int, int]
    waypoints: list[np.ndarray]
    workspace: Any
    speed: float  # gripper speed, m/s
    moving: np.ndarray
    fixed: np.ndarray
    success_threshold: float
    duration: float  # simulated seconds of a whole episode
    camera: Camera

    @classmethod
    def from_env(cls, cloth_count: int, seed: int) -> "FoldTask":
        import gymnasium as gym

        import cloth_envs  # noqa: F401  (registers the ids)
        from cloth_envs.tasks.fold import HELD

        env = gym.make("ClothFold-v0", cloth_count=cloth_count, obs_mode="state")
        try:
            env.reset(seed=seed)
            u = env.unwrapped
            sim, keys = u.sim, u.sim.mesh.keypoints
            moving, fixed = sim.mesh.mirror_pairs(axis=1)  # as ClothFoldEnv
            return cls(sim.mesh, sim.particle_positions().copy(), tuple(keys[k] for k in HELD),
                       [np.array(w) for w in u.expert_waypoints()], sim.workspace, u.max_step / u.dt,
                       moving, fixed, u.success_threshold, env.spec.max_episode_steps * u.dt,
                       Camera.from_mujoco(sim.model, sim.data, "main"))
        finally:
            env.close()


def fold_episode(task: FoldTask, render_hz: float | None, settings: PeerSettings = PeerSettings(),
                 image_size: tuple[int, int] = (128, 128)) -> dict[str, float]:
    """One whole lift-and-fold episode in PyBullet, timed from building the world to the end.

    :param render_hz: None: no images; ``0``: one image per action (DEDO's ``get_obs``, 62.5 Hz);
        otherwise images at this rate of simulated time (10: as many as our env renders).
    :return: simulated and wall seconds, real-time factor, frames rendered, final fold distance and
        success.
    """
    import time

    from cloth_envs.experts import ScriptedExpert

    if render_hz is not None and render_hz < 0:
        raise ValueError(f"render_hz must be None, 0 (every action) or > 0, got {render_hz}")
    started = time.perf_counter()
    cloth = PyBulletCloth(task.mesh, task.start, task.held, settings,
                          None if render_hz is None else task.camera, image_size)
    try:
        view = _AnchorExpertView(cloth, task.waypoints, task.workspace, task.speed * cloth.action_dt)
        expert = ScriptedExpert(view)
        expert.reset()
        n_actions = int(round(task.duration / cloth.action_dt))
        frames, next_frame = 0, 0.0
        for _ in range(n_actions):
            if render_hz is not None and (render_hz == 0 or cloth.sim_time >= next_frame - 1e-9):
                cloth.render()
                frames += 1
                next_frame += 1.0 / render_hz if render_hz else 0.0
            action = expert.act().reshape(2, 3)
            cloth.step(task.workspace.clip(cloth.anchor_positions() + action * view.max_step))
        final = cloth.positions()
        wall = time.perf_counter() - started
        sim_time = cloth.sim_time
    finally:
        cloth.close()
    total, pair, drift = fold_distance(final, task.moving, task.fixed, task.start[task.fixed])
    # PyBullet's self-collision is not deterministic run to run: an episode whose vertices flew off
    # is unstable, and no success.
    stable = bool(np.isfinite(final).all() and np.abs(final).max() < FLEW_OFF)
    return {"sim_s": sim_time, "wall_s": wall, "rtf": sim_time / wall, "frames": frames,
            "fold_distance": total, "pair_distance": pair, "fixed_drift": drift,
            "success": bool(stable and total < task.success_threshold), "stable": stable}

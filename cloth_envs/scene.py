"""The cloth scene: what defines it (:class:`SimConfig`, the grippers, the cameras) and its MuJoCo model.

The model is the one asset ``assets/scene.xml`` (table, light, cameras) edited with MjSpec
(:func:`build_spec`): the cloth flex from a :class:`~cloth_envs.mesh.ClothMesh`, one mocap body per
gripper (robot or human), and one switchable ``connect`` equality per (gripper, keypoint) pair, so that
grasps are part of ``mj_getState`` and any number of grippers fits.
:class:`~cloth_envs.simulator.ClothSimulator` compiles it and runs it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from typing import Any

import mujoco
import numpy as np

from cloth_envs.materials import Material
from cloth_envs.mesh import ClothMesh, square_grid
from cloth_envs.validation import check_positive

SELF_COLLISION_MODES = ("auto", "narrow", "bvh", "sap")
CAMERAS = ("main", "wide", "top")  # the cameras of assets/scene.xml
CLOTH_PREFIX = "cloth/"
_FLEX_NAME = "cloth"


def vertex_body(index: int) -> str:
    """Name of the MuJoCo body of cloth vertex ``index``."""
    return f"{CLOTH_PREFIX}{_FLEX_NAME}_{index}"


def gripper_body(name: str) -> str:
    """Name of the mocap body of gripper ``name``."""
    return f"{name}/grip"


@dataclass(frozen=True)
class GripperSpec:
    """A point gripper: a mocap body that holds cloth keypoints through equality constraints.

    :param name: unique name; the MuJoCo body is ``"<name>/grip"``.
    :param rgba: colour of a robot gripper's sphere.
    :param radius: radius of a robot gripper's sphere, metres.
    :param kind: ``"robot"`` (a coloured sphere) or ``"hand"`` (a human hand: palm, fingers, thumb
        and forearm in skin colour, so that it shows in the image).
    :param arm_direction: for a hand, the direction on the table (x, y) its forearm points to: where
        the person stands.
    :param scale: for a hand, its size as a multiple of the default hand's (every geom scaled about
        the grasp point); the geoms are visual only, so it changes what the camera sees, not the physics.
    """

    name: str
    rgba: tuple[float, float, float, float] = (0.85, 0.2, 0.2, 1.0)
    radius: float = 0.012
    kind: str = "robot"
    arm_direction: tuple[float, float] = (0.0, 1.0)
    scale: float = 1.0

    def __post_init__(self) -> None:
        if self.kind not in GRIPPER_KINDS:
            raise ValueError(f"gripper kind {self.kind!r} of {self.name!r} unknown; choose one of {GRIPPER_KINDS}")
        object.__setattr__(self, "scale", check_positive(f"gripper {self.name!r} scale", self.scale))


GRIPPER_KINDS = ("robot", "hand")
GRIPPER_GEOM_GROUP = 1
"""MuJoCo geom group of every gripper geom (robot spheres, human hands); the table is in group 0."""
SKIN_RGBA = (0.87, 0.66, 0.53, 1.0)


def human_hand(name: str, arm_direction: tuple[float, float] = (0.0, 1.0), scale: float = 1.0) -> GripperSpec:
    """A human hand gripper whose forearm points along ``arm_direction`` (toward the person), ``scale``
    times the default hand's size."""
    return GripperSpec(name, SKIN_RGBA, kind="hand", arm_direction=arm_direction, scale=scale)


ROBOT_GRIPPERS = (
    GripperSpec("robot0", (0.85, 0.2, 0.2, 1.0)),
    GripperSpec("robot1", (0.2, 0.75, 0.25, 1.0)),
)


def _gripper_spec(grip: GripperSpec, height: float) -> mujoco.MjSpec:
    """A sub-model with one mocap body ``grip`` (origin at the grasp point) and its visual geoms.

    Gripper geoms never collide (contype 0): a grasp is the equality constraint, not contact.
    """
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="grip", mocap=True, pos=[0.0, 0.0, height])
    visual = dict(contype=0, conaffinity=0, group=GRIPPER_GEOM_GROUP)
    if grip.kind == "robot":
        body.add_geom(name="geom", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[grip.radius, 0, 0],
                      rgba=list(grip.rgba), **visual)
        return spec
    d = np.asarray(grip.arm_direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    z = float(grip.scale)  # every length below is the default hand's times z
    fwd = z * np.array([-d[0], -d[1], 0.0])  # from the person toward the grasp point
    side = np.array([-fwd[1], fwd[0], 0.0])
    up = z * np.array([0.0, 0.0, 1.0])
    yaw = np.arctan2(fwd[1], fwd[0])
    skin = dict(rgba=list(grip.rgba), **visual)
    capsule = mujoco.mjtGeom.mjGEOM_CAPSULE
    palm_centre = -0.04 * fwd + 0.022 * up
    body.add_geom(name="palm", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.04 * z, 0.038 * z, 0.011 * z], pos=palm_centre,
                  quat=[np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)], **skin)
    for k, offset in enumerate((-0.027, -0.009, 0.009, 0.027)):
        root = 0.0 * fwd + offset * side + 0.022 * up
        tip = 0.02 * fwd + 0.8 * offset * side + 0.006 * up
        body.add_geom(name=f"finger{k}", type=capsule, size=[0.0085 * z, 0, 0], fromto=[*root, *tip], **skin)
    thumb_root = -0.03 * fwd + 0.04 * side + 0.012 * up
    body.add_geom(name="thumb", type=capsule, size=[0.009 * z, 0, 0],
                  fromto=[*thumb_root, *(0.005 * fwd + 0.012 * side - 0.002 * up)], **skin)
    wrist = -0.085 * fwd + 0.03 * up
    body.add_geom(name="forearm", type=capsule, size=[0.024 * z, 0, 0],
                  fromto=[*wrist, *(wrist - 0.26 * fwd + 0.16 * up)], **skin)
    return spec


@dataclass(frozen=True)
class Workspace:
    """Axis-aligned box the grippers are kept in, metres."""

    low: tuple[float, float, float] = (-0.45, -0.45, 0.005)
    high: tuple[float, float, float] = (0.45, 0.45, 0.45)

    def clip(self, points: np.ndarray) -> np.ndarray:
        return np.clip(points, self.low, self.high)


@dataclass(frozen=True)
class SimConfig:
    """Everything that defines a cloth scene. Variants are made by ``dataclasses.replace``.

    :param timestep: physics timestep, s.
    :param vertex_radius: collision radius of each cloth vertex, m.
    :param self_collision: whether the cloth collides with itself (needed for real folds).
    :param self_collision_mode: MuJoCo's flex ``selfcollide`` mode when ``self_collision``:
        ``"auto"``, ``"narrow"``, ``"bvh"`` or ``"sap"``.
    :param contact_margin: flex contact margin, m (contacts start this far before touching).
    :param solver_tolerance: CG solver tolerance.
    :param solver_iterations: CG solver iteration cap.
    :param camera: the scene camera of observations, goal images and the background
        (:data:`CAMERAS`): ``"main"`` (the default), ``"wide"`` (sees every expert frame whole) or
        ``"top"`` (straight down onto the table); see ``assets/scene.xml``.
    """

    mesh: ClothMesh = field(default_factory=square_grid)
    material: Material | str = "unstretchable"
    grippers: tuple[GripperSpec, ...] = ROBOT_GRIPPERS
    # The default physics (0.025 s x 4 substeps per 10 Hz control step, CG tolerance 1e-4), chosen by
    # benchmarks/physics_study.py (benchmarks/results/physics_study.md; figures in docs/environments.md).
    timestep: float = 0.025
    vertex_radius: float = 0.004
    self_collision: bool = True
    self_collision_mode: str = "auto"
    contact_margin: float = 0.0
    solver_tolerance: float = 1e-4
    solver_iterations: int = 100
    cloth_rgba: tuple[float, float, float, float] = (0.15, 0.35, 0.75, 1.0)
    workspace: Workspace = field(default_factory=Workspace)
    camera: str = "main"

    def __post_init__(self) -> None:
        if self.camera not in CAMERAS:
            raise ValueError(f"camera must be one of {CAMERAS}, got {self.camera!r}")
        if self.self_collision_mode not in SELF_COLLISION_MODES:
            raise ValueError(f"self_collision_mode must be one of {SELF_COLLISION_MODES}, "
                             f"got {self.self_collision_mode!r}")
        for name in ("timestep", "vertex_radius", "solver_tolerance"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        if not (isinstance(self.contact_margin, (int, float)) and 0 <= self.contact_margin < 0.05):
            raise ValueError(f"contact_margin must be in [0, 0.05) m, got {self.contact_margin!r}")
        if not (isinstance(self.solver_iterations, int) and 1 <= self.solver_iterations <= 10_000):
            raise ValueError(f"solver_iterations must be an int in [1, 10000], got {self.solver_iterations!r}")


def build_spec(config: SimConfig, material: Material) -> mujoco.MjSpec:
    """Compose the scene of ``config`` with MjSpec, its cloth of ``material`` (the config's material,
    resolved): the asset, then the cloth and each gripper attached as sub-models under their own name
    prefix (``cloth/``, ``robot0/``, ``human0/``), then the grasp equalities."""
    cfg = config
    scene = mujoco.MjSpec.from_string(resources.files("cloth_envs").joinpath("assets/scene.xml").read_text())
    scene.option.timestep = cfg.timestep
    scene.option.tolerance = cfg.solver_tolerance
    scene.option.iterations = cfg.solver_iterations
    friction = [material.friction, 0.005, 0.0001]
    table = scene.geom("table")
    table.friction = friction
    height = cfg.vertex_radius + 5e-4
    scene.attach(_cloth_spec(cfg, material, height), frame=scene.worldbody.add_frame(), prefix=CLOTH_PREFIX)
    for grip in cfg.grippers:
        scene.attach(_gripper_spec(grip, height), frame=scene.worldbody.add_frame(), prefix=f"{grip.name}/")
    for grip in cfg.grippers:
        for key, vertex in cfg.mesh.keypoints.items():
            eq = scene.add_equality(name=f"grasp_{grip.name}_{key}", type=mujoco.mjtEq.mjEQ_CONNECT,
                                    objtype=mujoco.mjtObj.mjOBJ_BODY, name1=gripper_body(grip.name),
                                    name2=vertex_body(vertex))
            eq.active = False
            eq.data[:3] = 0.0  # anchor at the gripper's origin (MjSpec's default is (0, 1, 0))
            # A stiff impedance: the default one lets a hanging cloth sag out of the grasp.
            eq.solimp[:3] = [0.99, 0.999, 0.001]
    return scene


def _cloth_spec(config: SimConfig, material: Material, height: float) -> mujoco.MjSpec:
    """The cloth flex of ``config``'s mesh lying flat at ``height``, as a sub-model."""
    # MjSpec has no flexcomp object, so the cloth is a flexcomp snippet parsed into its own spec.
    cfg, mesh, mat = config, config.mesh, material
    points = np.column_stack([mesh.vertices, np.full(mesh.n_vertices, height)])
    friction = f"{mat.friction!r} 0.005 0.0001"
    selfcollide = cfg.self_collision_mode if cfg.self_collision else "none"
    return mujoco.MjSpec.from_string(f"""<mujoco><worldbody>
  <flexcomp name="{_FLEX_NAME}" type="direct" dim="2" radius="{cfg.vertex_radius!r}" mass="{mat.mass!r}"
            rgba="{' '.join(map(repr, cfg.cloth_rgba))}"
            point="{' '.join(f'{v:.6f}' for v in points.ravel())}" element="{' '.join(map(str, mesh.faces.ravel()))}">
    <elasticity young="{mat.young!r}" poisson="{mat.poisson!r}" thickness="{mat.thickness!r}"
                damping="{mat.damping!r}" elastic2d="both"/>
    <contact condim="3" friction="{friction}" selfcollide="{selfcollide}" margin="{cfg.contact_margin!r}"/>
  </flexcomp>
</worldbody></mujoco>""")


SIM_OPTIONS = ("vertex_radius", "self_collision", "self_collision_mode", "contact_margin", "solver_tolerance",
               "solver_iterations")


def check_sim_options(options: dict[str, Any] | None) -> dict[str, Any]:
    """The checked ``sim_options`` of an env (None: none), a dict of :data:`SIM_OPTIONS`."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise TypeError(f"sim_options must be a dict or None, got {type(options).__name__}")
    unknown = sorted(set(options) - set(SIM_OPTIONS))
    if unknown:
        raise ValueError(f"sim_options has unknown keys {unknown}; allowed: {SIM_OPTIONS}")
    return dict(options)

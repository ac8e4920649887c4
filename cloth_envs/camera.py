"""What the task camera sees: pinhole projection and border margins of the cloth and grippers.

The check behind the camera pose in ``assets/scene.xml``: every frame of every task's scripted
expert must show the whole cloth and both robot grippers, also under ``randomize_visuals``' camera
jitter. :func:`frame_view` measures one frame from MuJoCo's segmentation render (the cloth is the
flex, each gripper its geoms) and by projecting the robot grippers' positions;
:func:`expert_coverage` runs a task's expert over seeds and sums the frames up.
``python -m benchmarks.camera_coverage`` prints the table.

A *margin* is in pixels: how many pixel rows/columns lie between an object and the nearest image
border (0: it touches the border, possibly cut off). Projected margins may be negative (outside).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import mujoco
import numpy as np


@dataclass(frozen=True)
class Pinhole:
    """A camera as MuJoCo renders it: position, rotation (columns: camera x, y, z in world; it
    looks along -z) and vertical field of view in degrees."""

    position: np.ndarray
    rotation: np.ndarray
    fovy: float

    @classmethod
    def of(cls, model: mujoco.MjModel, data: mujoco.MjData, camera_id: int) -> "Pinhole":
        """The camera ``camera_id`` as placed in ``data`` (call ``mj_forward`` after editing it)."""
        return cls(data.cam_xpos[camera_id].copy(), data.cam_xmat[camera_id].reshape(3, 3).copy(),
                   float(model.cam_fovy[camera_id]))

    def project(self, points: np.ndarray, height: int, width: int) -> np.ndarray:
        """(n, 2) pixel coordinates (column, row; pixel centres at integers, row 0 at the top) of
        world ``points`` (n, 3). Points behind the camera come out as NaN."""
        local = (np.asarray(points, dtype=np.float64) - self.position) @ self.rotation
        depth = -local[:, 2]
        f = 0.5 * height / np.tan(np.radians(self.fovy) / 2)  # MuJoCo: square pixels, fovy vertical
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.where(depth > 0, width / 2 + f * local[:, 0] / depth - 0.5, np.nan)
            v = np.where(depth > 0, height / 2 - f * local[:, 1] / depth - 0.5, np.nan)
        return np.column_stack([u, v])


def pixel_margin(pixels: np.ndarray, height: int, width: int) -> float:
    """Smallest distance (pixels) from ``pixels`` (n, 2: column, row) to the image border; 0 on
    the border row/column, negative outside; ``inf`` for no pixels, ``-inf`` if any is NaN."""
    pixels = np.asarray(pixels, dtype=np.float64).reshape(-1, 2)
    if len(pixels) == 0:
        return float("inf")
    if np.isnan(pixels).any():
        return float("-inf")
    u, v = pixels[:, 0], pixels[:, 1]
    return float(min(u.min(), v.min(), width - 1 - u.max(), height - 1 - v.max()))


def mask_margin(mask: np.ndarray) -> float:
    """:func:`pixel_margin` of the True pixels of a (height, width) mask (0: touches the border)."""
    rows, cols = np.nonzero(mask)
    return pixel_margin(np.column_stack([cols, rows]), *mask.shape)


def gripper_geom_ids(sim: Any) -> dict[str, np.ndarray]:
    """Per gripper name, the ids of the geoms of its mocap body (robot: one sphere; hand: palm,
    fingers, thumb and forearm): how it appears (``mjOBJ_GEOM``) in the segmentation render."""
    from cloth_envs.simulator import gripper_body

    m = sim.model
    out = {}
    for name in sim.gripper_names:
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, gripper_body(name))
        out[name] = np.flatnonzero(m.geom_bodyid == body)
    return out


def frame_view(sim: Any, height: int, width: int, robot: Sequence[str],
               geom_ids: dict[str, np.ndarray] | None = None) -> dict[str, float]:
    """Margins of one frame from the simulator's camera as it is now.

    Returns ``cloth_margin`` and ``cloth_fraction`` (the flex pixels of the segmentation render),
    ``robot_margin`` (the robot grippers' centres projected; negative outside the image),
    ``robot_pixel_margin`` and ``hand_pixel_margin`` (the geom pixels of the robot grippers and of
    any human hands; ``inf`` if none is visible).
    """
    geom_ids = gripper_geom_ids(sim) if geom_ids is None else geom_ids
    seg = sim.render_segmentation(height, width)
    cloth = seg[..., 1] == int(mujoco.mjtObj.mjOBJ_FLEX)
    is_geom = seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)
    robot_ids = np.concatenate([geom_ids[g] for g in robot]) if robot else np.zeros(0, int)
    hand_ids = [i for g, ids in geom_ids.items() if g not in robot for i in ids]
    robot_idx = [sim.gripper_names.index(g) for g in robot]
    camera = Pinhole.of(sim.model, sim.data, sim.camera_id)
    return {
        "cloth_margin": mask_margin(cloth),
        "cloth_fraction": float(cloth.mean()),
        "robot_margin": pixel_margin(camera.project(sim.gripper_positions()[robot_idx], height, width),
                                     height, width),
        "robot_pixel_margin": mask_margin(is_geom & np.isin(seg[..., 0], robot_ids)),
        "hand_pixel_margin": mask_margin(is_geom & np.isin(seg[..., 0], hand_ids)),
    }


def jitter_offsets(jitter: float) -> np.ndarray:
    """(9, 3) camera position offsets: none, then the 8 corners of the ``±jitter`` cube that
    ``randomize_visuals`` draws from (the margins are worst at a corner)."""
    corners = np.array(list(itertools.product((-1.0, 1.0), repeat=3))) * float(jitter)
    return np.vstack([np.zeros((1, 3)), corners])


MARGIN_KEYS = ("cloth_margin", "robot_margin", "robot_pixel_margin", "hand_pixel_margin")


def view_over_offsets(sim: Any, height: int, width: int, robot: Sequence[str], offsets: np.ndarray,
                      geom_ids: dict[str, np.ndarray] | None = None) -> dict[str, float]:
    """:func:`frame_view` worst over the camera shifted by each of ``offsets`` (the first offset
    gives the cloth fraction); the camera is put back afterwards."""
    m, cam = sim.model, sim.camera_id
    base = m.cam_pos[cam].copy()
    worst: dict[str, float] = {}
    try:
        for k, offset in enumerate(offsets):
            m.cam_pos[cam] = base + offset
            mujoco.mj_camlight(m, sim.data)
            view = frame_view(sim, height, width, robot, geom_ids)
            if k == 0:
                worst = dict(view)
            else:
                for key in MARGIN_KEYS:
                    worst[key] = min(worst[key], view[key])
    finally:
        m.cam_pos[cam] = base
        mujoco.mj_camlight(m, sim.data)
    return worst


@dataclass(frozen=True)
class CoverageSummary:
    """Worst margins (pixels) and cloth fraction over every expert frame of a task and its seeds.

    ``border_frames`` counts frames where the cloth or a robot gripper touches the border (margin
    < 1 pixel) at some camera offset; ``worst_seed`` is the seed of the smallest cloth margin.
    """

    env_id: str
    size: tuple[int, int]
    seeds: tuple[int, ...]
    frames: int
    cloth_margin: float
    robot_margin: float
    robot_pixel_margin: float
    hand_pixel_margin: float
    cloth_fraction_mean: float
    cloth_fraction_min: float
    border_frames: int
    worst_seed: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: lists for tuples, None for an infinite margin (nothing of that kind seen)."""
        out = {k: (None if isinstance(v, float) and np.isinf(v) else v) for k, v in self.__dict__.items()}
        out["size"], out["seeds"] = list(self.size), list(self.seeds)
        return out


def expert_coverage(env_id: str, seeds: Iterable[int], size: int | tuple[int, int] = 128, jitter: float = 0.0,
                    env_kwargs: dict[str, Any] | None = None, max_steps: int | None = None) -> CoverageSummary:
    """Run ``env_id``'s scripted expert on each seed and measure every frame (reset and each
    step) with :func:`view_over_offsets`: the nominal camera and, for ``jitter`` > 0 (metres, e.g.
    :class:`~cloth_envs.simulator.VisualRandomization`'s ``camera_jitter``), its 8 jitter corners."""
    return expert_coverages(env_id, seeds, (size,), jitter, env_kwargs, max_steps)[0]


def expert_coverages(env_id: str, seeds: Iterable[int], sizes: Sequence[int | tuple[int, int]] = (128,),
                     jitter: float = 0.0, env_kwargs: dict[str, Any] | None = None,
                     max_steps: int | None = None) -> list[CoverageSummary]:
    """:func:`expert_coverage` at several image sizes from the same episodes (one summary per size)."""
    from cloth_eval.episodes import make_env, run_episode
    from cloth_eval.policies import make_policy

    shapes = [(s, s) if isinstance(s, int) else (int(s[0]), int(s[1])) for s in sizes]
    seeds = tuple(int(s) for s in seeds)
    if not seeds or not shapes:
        raise ValueError(f"expert_coverages: give at least one seed and one size, got seeds={seeds}, sizes={sizes}")
    if jitter < 0:
        raise ValueError(f"jitter must be >= 0 metres, got {jitter!r}")
    offsets = jitter_offsets(jitter) if jitter > 0 else np.zeros((1, 3))
    env = make_env(env_id, max_steps=max_steps, obs_mode="state", **(env_kwargs or {}))
    views: list[list[dict[str, float]]] = [[] for _ in shapes]
    frame_seeds: list[int] = []
    try:
        sim = env.unwrapped.sim
        robot = list(env.unwrapped.robot_grippers)
        geom_ids = gripper_geom_ids(sim)

        def record(*_: Any) -> None:
            for shape, out in zip(shapes, views):
                out.append(view_over_offsets(sim, *shape, robot, offsets, geom_ids))
            frame_seeds.append(seed)

        policy = make_policy("expert", env)
        for seed in seeds:
            run_episode(env, policy, seed, on_reset=record, on_step=record)
    finally:
        env.close()
    return [_summary(env_id, shape, seeds, frames, frame_seeds) for shape, frames in zip(shapes, views)]


def _summary(env_id: str, shape: tuple[int, int], seeds: tuple[int, ...], views: list[dict[str, float]],
             frame_seeds: list[int]) -> CoverageSummary:
    col = {k: np.array([v[k] for v in views]) for k in (*MARGIN_KEYS, "cloth_fraction")}
    border = (col["cloth_margin"] < 1) | (col["robot_margin"] < 1) | (col["robot_pixel_margin"] < 1)
    return CoverageSummary(
        env_id=env_id, size=shape, seeds=seeds, frames=len(views),
        cloth_margin=float(col["cloth_margin"].min()), robot_margin=float(col["robot_margin"].min()),
        robot_pixel_margin=float(col["robot_pixel_margin"].min()),
        hand_pixel_margin=float(col["hand_pixel_margin"].min()),
        cloth_fraction_mean=float(col["cloth_fraction"].mean()),
        cloth_fraction_min=float(col["cloth_fraction"].min()),
        border_frames=int(border.sum()), worst_seed=frame_seeds[int(np.argmin(col["cloth_margin"]))],
    )

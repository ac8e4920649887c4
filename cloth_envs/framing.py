"""What the task camera sees: the border margins of the cloth and grippers in its frames.

The check behind the camera pose in ``assets/scene.xml``: every frame of every task's scripted
expert must show the whole cloth and both robot grippers, also under ``randomize_visuals``' camera
jitter. :func:`frame_view` measures one frame from MuJoCo's segmentation render (the cloth is the
flex, each gripper its geoms) and by projecting the robot grippers' positions;
``benchmarks.camera_coverage.expert_coverage`` runs a task's expert over seeds and sums the frames
up; ``python -m benchmarks.camera_coverage`` prints the table.

A *margin* is in pixels: how many pixel rows/columns lie between an object and the nearest image
border (0: it touches the border, possibly cut off). Projected margins may be negative (outside).
"""

from __future__ import annotations

import itertools
from typing import Any, Sequence

import mujoco
import numpy as np

from cloth_envs.camera import Pinhole
from cloth_envs.scene import gripper_body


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
    m = sim.model
    out = {}
    for name in sim.gripper_names:
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, gripper_body(name))
        out[name] = np.flatnonzero(m.geom_bodyid == body)
    return out


def gripper_pixels(segmentation: np.ndarray, geom_ids: np.ndarray) -> np.ndarray:
    """Boolean (height, width) mask of the pixels showing the geoms ``geom_ids`` (e.g. a gripper's,
    :func:`gripper_geom_ids`) in a segmentation render (:meth:`ClothSimulator.render_segmentation`)."""
    return (segmentation[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & np.isin(segmentation[..., 0], geom_ids)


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
    robot_ids = np.concatenate([geom_ids[g] for g in robot]) if robot else np.zeros(0, int)
    hand_ids = [i for g, ids in geom_ids.items() if g not in robot for i in ids]
    robot_idx = [sim.gripper_names.index(g) for g in robot]
    camera = Pinhole.of(sim.model, sim.data, sim.camera_id)
    return {
        "cloth_margin": mask_margin(cloth),
        "cloth_fraction": float(cloth.mean()),
        "robot_margin": pixel_margin(camera.project(sim.gripper_positions()[robot_idx], height, width),
                                     height, width),
        "robot_pixel_margin": mask_margin(gripper_pixels(seg, robot_ids)),
        "hand_pixel_margin": mask_margin(gripper_pixels(seg, hand_ids)),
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

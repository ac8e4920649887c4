"""The pinhole model of MuJoCo's fixed cameras: projection, unprojection, intrinsics and pose."""

from __future__ import annotations

from dataclasses import dataclass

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

    def focal(self, height: int) -> float:
        """Focal length in pixels of a ``height``-row image (MuJoCo: square pixels, fovy vertical)."""
        return 0.5 * height / np.tan(np.radians(self.fovy) / 2)

    def intrinsics(self, height: int, width: int) -> np.ndarray:
        """(3, 3) OpenCV camera matrix K of a ``height`` x ``width`` image: ``K @ [x, y, z]`` of a
        point in the camera frame of :meth:`camera_to_world` (x right, y down, z forward), divided
        by z, gives the pixel (column, row) of :meth:`project`."""
        f = self.focal(height)
        return np.array([[f, 0.0, width / 2 - 0.5], [0.0, f, height / 2 - 0.5], [0.0, 0.0, 1.0]])

    def camera_to_world(self) -> np.ndarray:
        """(4, 4) pose of the camera in the world, OpenCV axes (x right, y down, z along the view):
        maps homogeneous camera-frame points to world points."""
        pose = np.eye(4)
        pose[:3, :3] = self.rotation @ np.diag([1.0, -1.0, -1.0])  # MuJoCo's camera looks along -z, y up
        pose[:3, 3] = self.position
        return pose

    def unproject(self, depth: np.ndarray, columns: np.ndarray, rows: np.ndarray, height: int,
                  width: int) -> np.ndarray:
        """(n, 3) world points seen at pixels (``columns``, ``rows``) of a ``height`` x ``width``
        image at ``depth`` (n,) metres along the view axis (MuJoCo's depth render): the inverse of
        :meth:`project`."""
        f = self.focal(height)
        z = np.asarray(depth, dtype=np.float64)
        local = np.column_stack([(np.asarray(columns) - (width / 2 - 0.5)) * z / f,
                                 (np.asarray(rows) - (height / 2 - 0.5)) * z / f, z])
        pose = self.camera_to_world()
        return local @ pose[:3, :3].T + pose[:3, 3]

    def project(self, points: np.ndarray, height: int, width: int) -> np.ndarray:
        """(n, 2) pixel coordinates (column, row; pixel centres at integers, row 0 at the top) of
        world ``points`` (n, 3). Points behind the camera come out as NaN."""
        local = (np.asarray(points, dtype=np.float64) - self.position) @ self.rotation
        depth = -local[:, 2]
        f = self.focal(height)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.where(depth > 0, width / 2 + f * local[:, 0] / depth - 0.5, np.nan)
            v = np.where(depth > 0, height / 2 - f * local[:, 1] / depth - 0.5, np.nan)
        return np.column_stack([u, v])

    def table_homography(self, height: int, width: int, z: float) -> np.ndarray:
        """(3, 3) homography from the plane ``z`` (world x, y in metres, homogeneous) to the pixel
        coordinates of :meth:`project` (column, row, homogeneous): ``H @ [x, y, 1] ~ [u, v, 1]``.
        Exact for this pinhole (points of one plane map projectively)."""
        a = self.rotation.T  # world -> camera axes
        plane = np.column_stack([a[:, 0], a[:, 1], a[:, 2] * float(z) - a @ self.position])  # [x, y, 1] -> camera
        h = self.intrinsics(height, width) @ np.diag([1.0, -1.0, -1.0]) @ plane  # MuJoCo's camera axes to OpenCV's
        return h / h[2, 2]

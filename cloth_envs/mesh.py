"""Cloth meshes: flat 2-D triangle meshes that the simulator turns into a MuJoCo flex.

A mesh is given in its own flat frame (metres, centred on the origin, z = 0). Any outline works:
the square grid of the robot-only tasks is one instance; a shirt is another.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class ClothMesh:
    """A flat triangle mesh with named keypoints.

    :param vertices: (n, 2) vertex positions in the cloth's flat frame, metres.
    :param faces: (m, 3) vertex indices of each triangle.
    :param keypoints: name -> vertex index; grippers can only grasp keypoints.
    :param name: a short label for logs.
    """

    vertices: np.ndarray
    faces: np.ndarray
    keypoints: dict[str, int] = field(default_factory=dict)
    name: str = "cloth"

    def __post_init__(self) -> None:
        vertices = np.asarray(self.vertices, dtype=np.float64)
        faces = np.asarray(self.faces, dtype=np.int64)
        if vertices.ndim != 2 or vertices.shape[1] != 2:
            raise ValueError(f"mesh vertices must have shape (n, 2), got {vertices.shape}")
        if faces.ndim != 2 or faces.shape[1] != 3:
            raise ValueError(f"mesh faces must have shape (m, 3), got {faces.shape}")
        if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
            raise ValueError("mesh faces index vertices that do not exist")
        for key, index in self.keypoints.items():
            if not 0 <= index < len(vertices):
                raise ValueError(f"keypoint {key!r} indexes vertex {index}, mesh has {len(vertices)}")
        object.__setattr__(self, "vertices", vertices)
        object.__setattr__(self, "faces", faces)

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    def area(self) -> float:
        """Total area of the flat mesh, m^2."""
        a, b, c = (self.vertices[self.faces[:, k]] for k in range(3))
        cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
        return float(0.5 * np.abs(cross).sum())

    def mirror_pairs(self, axis: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Pairs (moving, fixed) of vertices mirrored across the line ``flat[axis] = 0``.

        The moving half is the side with positive coordinate. Vertices on the line are left out.
        """
        coord = self.vertices[:, axis]
        mirrored = self.vertices.copy()
        mirrored[:, axis] *= -1
        moving = np.flatnonzero(coord > 1e-9)
        dist = np.linalg.norm(mirrored[moving, None, :] - self.vertices[None, :, :], axis=-1)
        fixed = dist.argmin(axis=1)
        return moving, fixed


def square_grid(size: float = 0.4, count: int = 12) -> ClothMesh:
    """A ``size`` x ``size`` square of ``count`` x ``count`` vertices.

    Vertex i = ix * count + iy (y varies fastest). Corners are named by their flat-frame signs:
    ``corner_mm`` is (-x, -y), ``corner_pm`` (+x, -y), ``corner_pp`` (+x, +y), ``corner_mp`` (-x, +y).
    """
    if count < 3:
        raise ValueError(f"cloth vertex count per side must be >= 3, got {count}")
    if not size > 0:
        raise ValueError(f"cloth size must be positive, got {size}")
    axis = np.linspace(-size / 2, size / 2, count)
    xs, ys = np.meshgrid(axis, axis, indexing="ij")
    vertices = np.stack([xs.ravel(), ys.ravel()], axis=1)
    ix, iy = np.meshgrid(np.arange(count - 1), np.arange(count - 1), indexing="ij")
    a = (ix * count + iy).ravel()
    b, c, d = a + count, a + count + 1, a + 1
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    last = count - 1
    keypoints = {
        "corner_mm": 0,
        "corner_pm": last * count,
        "corner_pp": last * count + last,
        "corner_mp": last,
    }
    return ClothMesh(vertices, faces, keypoints, name=f"square{count}")


def shirt_outline(size: float = 0.4, count: int = 12) -> ClothMesh:
    """A T-shirt outline (body and two short sleeves) as one connected triangle mesh.

    ``size`` sets the scale (the body is ``8/11 * size`` wide, 0.29 m at 0.4: a child's shirt),
    ``count`` the resolution: at the default 12 the grid spacing is the square cloth's,
    ``size / 11``, the body 8 x 10 cells and each sleeve 3 cells long and 4 high at the shoulders;
    other counts scale the cell numbers by ``(count - 1) / 11``. The collar edge faces -y
    (toward the camera), the hem +y. Keypoints: ``left_sleeve``/``right_sleeve`` (middle of each
    sleeve's outer edge), ``left_shoulder``/``right_shoulder``, ``collar``, ``left_armpit``/
    ``right_armpit``, ``hem_left``/``hem_center``/``hem_right``.
    """
    if count < 3:
        raise ValueError(f"cloth vertex count per side must be >= 3, got {count}")
    if not size > 0:
        raise ValueError(f"cloth size must be positive, got {size}")
    r = (count - 1) / 11
    body_half, body_cells_y, sleeve_len, sleeve_cells_y = (max(1, round(n * r)) for n in (4, 10, 3, 4))
    spacing = size * 8 / 11 / (2 * body_half)
    cells = [(i, j) for i in range(-body_half - sleeve_len, body_half + sleeve_len)
             for j in range(body_cells_y)
             if -body_half <= i < body_half or j < sleeve_cells_y]
    corners = sorted({(i + di, j + dj) for i, j in cells for di in (0, 1) for dj in (0, 1)})
    index = {c: k for k, c in enumerate(corners)}
    faces = []
    for i, j in cells:
        a, b, c, d = index[(i, j)], index[(i + 1, j)], index[(i + 1, j + 1)], index[(i, j + 1)]
        faces += [(a, b, c), (a, c, d)]
    grid = np.array(corners, dtype=np.float64)
    vertices = np.column_stack([grid[:, 0], grid[:, 1] - body_cells_y / 2]) * spacing
    outer = body_half + sleeve_len
    keypoints = {
        "left_sleeve": index[(-outer, sleeve_cells_y // 2)],
        "right_sleeve": index[(outer, sleeve_cells_y // 2)],
        "left_shoulder": index[(-body_half, 0)],
        "right_shoulder": index[(body_half, 0)],
        "collar": index[(0, 0)],
        "left_armpit": index[(-body_half, sleeve_cells_y)],
        "right_armpit": index[(body_half, sleeve_cells_y)],
        "hem_left": index[(-body_half, body_cells_y)],
        "hem_center": index[(0, body_cells_y)],
        "hem_right": index[(body_half, body_cells_y)],
    }
    return ClothMesh(vertices, np.array(faces), keypoints, name=f"shirt{count}")

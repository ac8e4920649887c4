"""Task metrics computed from particle positions (pure numpy/OpenCV, no simulator needed)."""

from __future__ import annotations

import cv2
import numpy as np

# Coverage is rasterised on this grid over the table: 1000 x 1000 cells of 1 mm.
_COVERAGE_EXTENT = 0.5
_COVERAGE_CELLS = 1000


def covered_area(positions: np.ndarray, faces: np.ndarray) -> float:
    """Area of the table (m^2) covered by the cloth's triangles projected from above.

    Overlapping layers count once, as in SoftGym's flatten metric.
    """
    scale = _COVERAGE_CELLS / (2 * _COVERAGE_EXTENT)
    xy = (np.asarray(positions)[:, :2] + _COVERAGE_EXTENT) * scale
    triangles = np.round(xy[faces] * 16).astype(np.int32)  # 4 fractional bits for cv2 subpixel
    canvas = np.zeros((_COVERAGE_CELLS, _COVERAGE_CELLS), np.uint8)
    for triangle in triangles:  # one call per triangle: fillPoly over many would XOR the overlaps
        cv2.fillConvexPoly(canvas, triangle, 1, lineType=cv2.LINE_8, shift=4)
    return float(canvas.sum()) / scale**2


def mean_distance(positions: np.ndarray, target: np.ndarray) -> float:
    """Mean Euclidean distance between corresponding particles, metres."""
    return float(np.linalg.norm(np.asarray(positions) - np.asarray(target), axis=1).mean())


def fold_distance(positions: np.ndarray, moving: np.ndarray, fixed: np.ndarray,
                  fixed_initial: np.ndarray, drift_weight: float = 1.2) -> tuple[float, float, float]:
    """SoftGym's fold metric: mirrored-pair distance plus ``drift_weight`` x drift of the fixed half.

    :param positions: (n, 3) particle positions now.
    :param moving: indices of the half that is folded over.
    :param fixed: indices of their mirror partners in the half that stays.
    :param fixed_initial: (len(fixed), 3) positions of the fixed partners at the start.
    :return: (total, pair distance, fixed-half drift), metres.
    """
    positions = np.asarray(positions)
    pair = mean_distance(positions[moving], positions[fixed])
    drift = mean_distance(positions[fixed], fixed_initial)
    return pair + drift_weight * drift, pair, drift


def aligned_distance(positions: np.ndarray, reference: np.ndarray) -> float:
    """Mean particle distance (m) to ``reference`` after the best rigid motion (Kabsch): the shape
    difference, whatever the pose."""
    p = np.asarray(positions, dtype=np.float64)
    q = np.asarray(reference, dtype=np.float64)
    pc, qc = p - p.mean(axis=0), q - q.mean(axis=0)
    u, _, vt = np.linalg.svd(pc.T @ qc)
    d = np.sign(np.linalg.det(u @ vt))
    rotation = u @ np.diag([1.0, 1.0, d]) @ vt
    return mean_distance(pc @ rotation, qc)

"""Goals of a cloth task: target configurations, goal modes and the geometry that builds them.

Every task has an ordered list of :class:`Goal` objects and a goal mode that matches the
controller's goal modes (``how_policy``'s ``goal_mode``):

- ``"single"``: one goal, the task's final configuration.
- ``"set"``: several goals of which any one will do (a hidden goal, e.g. one per human
  intention); the current goal is the one nearest the present cloth (mean particle distance).
- ``"sequence"``: goals to be reached in order; when the cloth comes within a goal's
  ``tolerance`` (mean particle distance) the next goal becomes current. ``cost`` is the goal's
  sequential cost c(m_i) of the paper (its index by default).

Intermediate goals are built from the task's geometry (rigid rotations of a cloth part about a
crease, a cloth hanging from its held edge), never from an expert rollout.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cloth_envs.metrics import mean_distance

GOAL_MODES = ("single", "set", "sequence")


@dataclass(frozen=True)
class Goal:
    """One goal configuration.

    :param name: a short label (``"half_upright"``, ``"left_sleeve_in"``, ...).
    :param particles: (n_vertices, 3) target cloth vertex positions.
    :param robot_grippers: (n_robot, 3) robot gripper positions r* at the goal.
    :param other_grippers: (n_other, 3) positions of the other (human) grippers that the goal
        expects, or an empty array when there are none.
    :param cost: sequential cost c(m_i) (``"sequence"`` mode); ``None``: the goal's index.
    :param tolerance: mean particle distance (m) within which the goal counts as reached.
    :param image: the goal image, rendered by the env at reset.
    :param at_rest: the configuration already lies still on the table (flat, or folded flat): the
        env renders it as given instead of first letting physics act on it (``goal_settle``).
    """

    name: str
    particles: np.ndarray
    robot_grippers: np.ndarray
    other_grippers: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    cost: float | None = None
    tolerance: float = 0.03
    image: np.ndarray | None = None
    at_rest: bool = False

    def __post_init__(self) -> None:
        # Read-only arrays: the same goal objects are handed out in every reset info.
        for name in ("particles", "robot_grippers", "other_grippers", "image"):
            value = getattr(self, name)
            if value is None:
                continue
            array = np.array(value, dtype=np.uint8 if name == "image" else np.float64)
            if name != "image" and (array.ndim != 2 or array.shape[-1] != 3):
                raise ValueError(f"goal {self.name!r}: {name} must have shape (k, 3), got {array.shape}")
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    def distance(self, particles: np.ndarray) -> float:
        """Mean distance (m) of ``particles`` to this goal's particles."""
        return mean_distance(particles, self.particles)


def rotate_about_line(points: np.ndarray, point_on_line: np.ndarray, direction: np.ndarray,
                      angle: float) -> np.ndarray:
    """Rotate ``points`` (k, 3) by ``angle`` (rad, right-handed about ``direction``) about a line."""
    axis = np.asarray(direction, dtype=np.float64)
    axis = axis / np.linalg.norm(axis)
    rel = np.asarray(points, dtype=np.float64) - point_on_line
    c, s = np.cos(angle), np.sin(angle)
    # Rodrigues' rotation formula.
    rotated = rel * c + np.cross(axis, rel) * s + np.outer(rel @ axis, axis) * (1 - c)
    return rotated + point_on_line


def fold_part(particles: np.ndarray, part: np.ndarray, crease_point: np.ndarray, crease_direction: np.ndarray,
              fraction: float, layer: float) -> np.ndarray:
    """The cloth with the vertices ``part`` folded a ``fraction`` of the way (0: flat, 1: laid over)
    about a crease line on the table.

    The part turns upward (toward +z) about the crease; at ``fraction=1`` it lies on the other side,
    raised by ``layer`` metres (one cloth layer) so the layers do not interpenetrate.
    """
    out = np.array(particles, dtype=np.float64)
    direction = np.asarray(crease_direction, dtype=np.float64)
    # Turn so that the part's side goes up: the sign is chosen from a part vertex.
    probe = out[part].mean(axis=0) - crease_point
    sign = 1.0 if np.cross(direction, probe)[2] > 0 else -1.0  # small turns move the part by angle * (d x p)
    folded = rotate_about_line(out[part], crease_point, direction, sign * np.pi * fraction)
    if fraction >= 1.0:
        folded[:, 2] = crease_point[2] + layer
    out[part] = folded
    return out


def hanging_from_edge(flat: np.ndarray, edge_points: np.ndarray, edge_targets: np.ndarray,
                      table_height: float) -> np.ndarray:
    """Vertex positions of a cloth held at two points of one edge and hanging straight down, the
    rest lying on the table beyond the drop, away from the edge.

    :param flat: (n, 3) the cloth lying flat (its layout on the table).
    :param edge_points: (2, 3) positions in ``flat`` of the two held points.
    :param edge_targets: (2, 3) where the held points are now (same height).
    :param table_height: z of a vertex lying on the table.
    """
    flat = np.asarray(flat, dtype=np.float64)
    a, b = np.asarray(edge_points, dtype=np.float64)
    along = (b - a)[:2] / np.linalg.norm((b - a)[:2])
    inward = np.array([-along[1], along[0]])
    if (flat[:, :2] - a[:2]).mean(axis=0) @ inward < 0:
        inward = -inward
    u = (flat[:, :2] - a[:2]) @ along  # position along the edge
    w = np.maximum((flat[:, :2] - a[:2]) @ inward, 0.0)  # distance from the edge across the cloth
    ta, tb = np.asarray(edge_targets, dtype=np.float64)
    t_along = (tb - ta)[:2] / np.linalg.norm((tb - ta)[:2])
    t_inward = np.array([-t_along[1], t_along[0]])
    if t_inward @ inward < 0:
        t_inward = -t_inward
    drop = max(float(ta[2] - table_height), 0.0)
    hang = np.minimum(w, drop)
    lie = w - hang
    xy = ta[:2] + np.outer(u, t_along) + np.outer(lie, t_inward)
    z = ta[2] - hang
    return np.column_stack([xy, z])


def folded_in_air(flat: np.ndarray, moving: np.ndarray, edge_points: np.ndarray,
                  edge_targets: np.ndarray, axis_of_fold: int, layer: float) -> np.ndarray:
    """A cloth folded in half and hanging from its four corners brought together at ``edge_targets``.

    Both halves hang straight down from the joined edge, the crease at the bottom; the moving half
    is offset by ``layer`` so the layers do not interpenetrate.

    :param flat: (n, 3) flat layout; the fold line is ``flat[:, axis_of_fold] = 0``.
    :param moving: the half offset by a layer (:meth:`ClothMesh.mirror_pairs`).
    :param edge_points: (2, 3) flat positions of the two fixed-half corners of the joined edge.
    :param edge_targets: (2, 3) where the joined corners are.
    """
    flat = np.asarray(flat, dtype=np.float64)
    a, b = np.asarray(edge_points, dtype=np.float64)
    along = (b - a) / np.linalg.norm(b - a)
    ta, tb = np.asarray(edge_targets, dtype=np.float64)
    t_along = (tb - ta) / np.linalg.norm(tb - ta)
    half = np.abs(flat[:, axis_of_fold] - flat[:, axis_of_fold].mean())
    depth = half.max() - half  # distance below the joined edge
    u = (flat - a) @ along
    out = ta + np.outer(u, t_along)
    out[:, 2] = ta[2] - depth
    side = np.cross(t_along, [0.0, 0.0, 1.0])
    out[moving] += layer * side
    return out

"""The servo controllers' base: action conversion, goal handling (single / set / sequence) and an
SB3-style ``predict``.

Conventions used by every controller in this package:

* ``r`` is the end-effector configuration (``n_dof`` values, 6 in the cloth envs); a velocity
  ``v`` is in configuration units per second.
* The env action is a displacement per control step in units of ``max_step``:
  ``action = (v / control_rate) / max_step``, saturated to ``[-1, 1]`` and returned as float32.
* Features ``s(I)`` come from a feature object (``feat(image) -> 1-D float32``, ``feat.config()``);
  controllers work on ``e = s - s*``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from .validation import as_bool, as_float_array, as_image_batch, as_number

__all__ = ["GOAL_MODES", "velocity_to_action", "ServoPolicyBase"]

GOAL_MODES = ("single", "set", "sequence")


# --------------------------------------------------------------------------------------------
# Action conversion
# --------------------------------------------------------------------------------------------


def velocity_to_action(
    velocity: np.ndarray,
    control_rate: float,
    max_step: float | np.ndarray,
    saturation: str = "scale",
) -> np.ndarray:
    """Convert velocities ``(..., n_dof)`` (units/s) into env actions in ``[-1, 1]`` (float32).

    ``displacement = v / control_rate``; ``action = displacement / max_step``. ``saturation``:
    ``"scale"`` shrinks each action vector uniformly until its largest component is 1 (keeps
    the direction), ``"clip"`` clips components independently.
    """
    v = np.asarray(velocity, dtype=np.float64)
    act = v / float(control_rate) / np.asarray(max_step, dtype=np.float64)
    if saturation == "scale":
        peak = np.max(np.abs(act), axis=-1, keepdims=True)
        act = act / np.maximum(peak, 1.0)
    elif saturation != "clip":
        raise ValueError(f"saturation must be 'scale' or 'clip', got {saturation!r}")
    return np.clip(act, -1.0, 1.0).astype(np.float32)


# --------------------------------------------------------------------------------------------
# SB3-style policy base with goal handling
# --------------------------------------------------------------------------------------------


@dataclass
class _EnvState:
    """Per-environment episode state."""

    remaining: np.ndarray | None = None  # bool (M,), goals not yet reached (sequence mode)
    initial_error: np.ndarray | None = None  # (M,), |s - s*_i| at the first step
    history: list[float] = field(default_factory=list)  # relative errors of the active goal since it became active
    speeds: list[float] = field(default_factory=list)  # |v| commanded for the active goal since it became active
    active: int | None = None  # goal index used at the last step
    reached: list[int] = field(default_factory=list)  # goals removed, in order
    goal_key: bytes | None = None  # cache for a per-observation goal image
    goal_feature: np.ndarray | None = None
    steps: int = 0
    holding: bool = False  # hold_converged / approach_rise: holds still from now on
    rel: float = float("nan")  # relative error of the active goal at the last step (sequence mode)
    approach_min: float = float("inf")  # smallest relative error on the last goal left (approach_error)
    separation: float | None = None  # keep_separation: the grippers' distance at the first step
    extra: dict = field(default_factory=dict)  # controller-specific state


class ServoPolicyBase:
    """Feature-space servo controller with SB3's ``predict`` interface.

    Subclasses implement :meth:`_velocity_batch` (error ``e = s - s*`` -> velocity) and may use
    the hooks :meth:`_reset_env`, :meth:`_before_step` and :meth:`_after_step`.

    Goal modes (paper, section "Goal Configuration and Mapping"):

    * ``"single"``: ``s* = s(I*)`` for the one goal image.
    * ``"set"`` (eq. f_h1, ``v = -λ min_i F(s - s_i)``): read as "servo towards the goal with the
      smallest feature error ``|s - s_i|``", re-chosen every step.
    * ``"sequence"`` (eq. f_h2, ``i* = argmin_i (c(m_i) - λ F(s - s_i))``): a cost plus a vector
      cannot be minimised literally; we read the second term as the goal's current error, made
      dimensionless by its error at the first step of the episode:
      ``i* = argmin_{i remaining} (c_i + |s - s_i| / |s_0 - s_i|)``. Without costs the goals
      are visited strictly in the given order (``c_i = i * ∞``). When the chosen goal's relative
      error falls below ``reach_tol`` it is removed and the choice is redone in the same step;
      when every goal is removed the last one stays the target (the controller holds there).
      A goal also counts as reached when the servo has converged on it without getting below
      ``reach_tol`` (the feature error stops falling): after at least ``stall_window`` steps on
      it, the smallest relative error of the last ``stall_window`` steps is not below
      ``(1 - stall_progress)`` times the smallest one before them. The last goal is never left
      this way. With ``stall_speed`` < 1 the goal must also have slowed the servo down: the speed
      it commands is at most ``stall_speed`` times the speed at its first step on the goal (a far
      goal whose feature error does not fall yet is not left). ``stall_window=0`` switches on
      ``reach_tol`` only. The defaults (5 steps, 5%) were
      chosen on validation seeds 500-509 of ClothFold-v0's sequence: normalized performance +0.69
      against +0.06 on ``reach_tol`` alone, where the servo stalled on the first goal for good
      (a rendered goal image is never matched exactly: the feature error of the expert's own final
      frame to the goal image is 0.28 of the start error). ``stall_speed`` is off (1) by default;
      0.5 raised ClothPlace-v0's sequence (gain 4) from 10% to 40% success on those seeds and
      lowered ClothFlatten-v0's from 80% to 40%, so it is set per task (``benchmarks/configs``).
      With ``hold_converged`` the servo stops (commands zero velocity for the rest of the episode)
      once it has converged, by the same rule, on the last goal left: near a goal the feature
      error no longer points the way and further motion drifts (ClothFold-v0, best fold distance
      2.7 cm on a seed that ended at 4.7 cm). On validation seeds 500-519 it raised ClothFold-v0's
      sequence from 45% to 60% success and lowered ClothPlace-v0's from 30% to 25% (+0.50 to
      +0.21: its lay-down stalls before it is over), so it is off by default and set per task.
      With ``approach_error`` the servo makes a final approach on the last goal left: once that
      goal's relative error has fallen below ``approach_error``, every action is scaled down so
      that its largest component is at most ``approach_speed``, and (``approach_rise`` not None)
      once the relative error then rises above ``(1 + approach_rise)`` times its smallest value
      the servo holds still for the rest of the episode. Why: near a goal the feature error no
      longer points the way but still saturates the action (ClothPlace-v0, wide camera: on 14 of
      20 validation episodes the placement was within the success threshold at some step, on 10
      at the end; once the laid cloth's held edge is on the table, the servo drags it at full
      speed, 1.3 -> 3.6 cm in 3 steps). Chosen on validation seeds 500-539 of ClothPlace-v0's
      sequence (wide camera, gain 4, ``stall_speed=0.5``), among ``approach_error`` 0.5-0.8,
      ``approach_speed`` 0.1-0.3 and ``approach_rise`` 0.03, 0.05 and None: 0.6 / 0.2 / 0.03
      raised success from 42.5% to 55% (main camera: 22.5% to 30%); on ClothFold-v0 (55% -> 50%)
      and ClothFlatten-v0 (65%, unchanged) it did not help, so it is off by default and set per
      task (``benchmarks/configs``).
      With ``stall_drop`` > 0 the stall rule also needs the goal's relative error to have fallen to at
      most ``(1 - stall_drop)`` times its value at the goal's first step: features laid out on image
      grids give a flat error while the cloth and the goal image do not overlap yet, which is not
      convergence (ClothPlace-v0, carried goal, the loop fed the true r - r*: the relative error stayed
      at 0.93-1.00 while the grippers closed half of the way, and all 4 of its failures on validation
      seeds 500-559 left that goal 21-38 cm off at steps 12-20; ``stall_drop=0.2``: 60 of 60). With
      the coded r - r* and ``keep_separation`` it raised ClothPlace-v0's success on those seeds from
      70.0% to 73.8% (pooled over four dictionaries; on dictionaries 0 / 1: 75.0 / 71.7% against
      0.1's 70.0 / 71.7% and 0.3's 70.0 / 66.7%). It can
      also keep the servo on a goal it never gets near (the carried goal of seed 512, where the coded
      direction turned away 25 cm out). ClothFlatten-v0's sequence lost with it (18-30% success against
      68-82%, validation seeds 500-559, four dictionaries), so it is off (0) by default and set per task
      (``benchmarks/configs``).

    Action settings:

    * ``keep_separation`` (two grippers, ``n_dof=6``): every action is corrected so that the distance
      between the two grippers stays what it was at the first step of the episode (the length of the
      held edge); the mean displacement is kept and only the difference is changed, then the action is
      saturated again. It needs the robot's own configuration (``"configuration"`` in a dict
      observation, or ``predict_features(..., configuration=...)``), never the cloth's state. Why: a
      sum of words from demonstrations held at other edge orientations commands differential motions
      that are not rotations of the held edge (ClothPlace-v0, validation seeds 500-559, dictionary 0:
      the separation of 14 of the 19 failures ended 0.27-0.56 m against 0.40). Only for a grasp
      that starts with the held edge at its length: ClothFlatten-v0's grippers start at the corners
      of a crumpled cloth, and keeping that distance kept it from being pulled flat (0% success on
      validation seeds 500-559 against 68-77%); ClothFold-v0 was unchanged (90% against 88%,
      dictionaries 0 and 1 pooled). Off by default and set per task.

    A dict observation with a ``"goal_image"`` entry gives each batch element its own single goal
    and overrides the goals set with :meth:`set_goals`.
    """

    def __init__(
        self,
        feature: Any | None,
        *,
        n_dof: int,
        gain: float,
        max_step: float | np.ndarray = 0.02,
        control_rate: float = 10.0,
        goal_mode: str = "single",
        goal_images: Sequence[np.ndarray] | np.ndarray | None = None,
        goal_costs: Sequence[float] | np.ndarray | None = None,
        reach_tol: float = 0.1,
        saturation: str = "scale",
        stall_window: int = 5,
        stall_progress: float = 0.05,
        stall_speed: float = 1.0,
        hold_converged: bool = False,
        approach_error: float | None = None,
        approach_speed: float = 0.2,
        approach_rise: float | None = 0.03,
        stall_drop: float = 0.0,
        keep_separation: bool = False,
    ) -> None:
        if goal_mode not in GOAL_MODES:
            raise ValueError(f"goal_mode must be one of {GOAL_MODES}, got {goal_mode!r}")
        for nm, val in (("gain", gain), ("control_rate", control_rate), ("reach_tol", reach_tol)):
            if isinstance(val, (bool, np.bool_)) or not isinstance(val, (int, float, np.integer, np.floating)):
                raise ValueError(f"{nm} must be a real number, got {val!r} ({type(val).__name__})")
        for nm, val in (("gain", gain), ("control_rate", control_rate)):
            if not np.isfinite(val) or val <= 0:
                raise ValueError(f"{nm} must be a positive finite number, got {val}")
        if not np.isfinite(reach_tol) or reach_tol < 0:
            raise ValueError(f"reach_tol must be >= 0, got {reach_tol}")
        if isinstance(stall_window, (bool, np.bool_)) or not isinstance(stall_window, (int, np.integer)) \
                or stall_window < 0:
            raise ValueError(f"stall_window must be an integer >= 0 (steps; 0: off), got {stall_window!r}")
        stall_progress = as_number("stall_progress", stall_progress, low=0.0, high=1.0, high_open=True, none=False)
        stall_speed = as_number("stall_speed", stall_speed, low=0.0, low_open=True, high=1.0, none=False)
        stall_drop = as_number("stall_drop", stall_drop, low=0.0, high=1.0, high_open=True, none=False)
        keep_separation = as_bool("keep_separation", keep_separation)
        if keep_separation and n_dof != 6:
            raise ValueError(f"keep_separation keeps the distance of two 3-D grippers (n_dof=6), got n_dof={n_dof}")
        if saturation not in ("scale", "clip"):
            raise ValueError(f"saturation must be 'scale' or 'clip', got {saturation!r}")
        hold_converged = as_bool("hold_converged", hold_converged)
        approach_error = as_number("approach_error", approach_error, low=0.0, low_open=True)
        approach_speed = as_number("approach_speed", approach_speed, low=0.0, low_open=True, high=1.0, none=False)
        approach_rise = as_number("approach_rise", approach_rise, low=0.0)
        if approach_error is not None and goal_mode != "sequence":
            raise ValueError(f"approach_error (the final approach on the last goal of a sequence) needs "
                             f"goal_mode='sequence', got goal_mode={goal_mode!r}")
        ms = as_float_array(max_step, "max_step", ndim=(0, 1))
        if ms.ndim == 1 and ms.shape != (n_dof,):
            raise ValueError(f"max_step: expected a scalar or shape ({n_dof},), got {ms.shape}")
        if np.any(ms <= 0):
            raise ValueError("max_step must be positive")
        self.feature = feature
        self.n_dof = int(n_dof)
        self.gain = float(gain)
        self.max_step = ms if ms.ndim else float(ms)
        self.control_rate = float(control_rate)
        self.goal_mode = goal_mode
        self.reach_tol = float(reach_tol)
        self.stall_window = int(stall_window)
        self.stall_progress = float(stall_progress)
        self.stall_speed = float(stall_speed)
        self.stall_drop = float(stall_drop)
        self.keep_separation = bool(keep_separation)
        self.hold_converged = bool(hold_converged)
        self.approach_error = approach_error
        self.approach_speed = approach_speed
        self.approach_rise = approach_rise
        self.saturation = saturation
        self.goal_features: np.ndarray | None = None
        self.goal_images: np.ndarray | None = None  # (M, H, W, 3) uint8, given to set_goals
        self.goal_costs: np.ndarray | None = None
        self._envs: list[_EnvState] = []
        if goal_images is not None:
            self.set_goals(goal_images, goal_costs)
        elif goal_costs is not None:
            raise ValueError("goal_costs given without goal_images")

    # ---------------------------------------------------------------- abstract / hooks
    @property
    def feature_dim(self) -> int | None:
        """Feature dimension expected by the controller (None: any)."""
        return None

    def _velocity_batch(self, errors: np.ndarray, env_ids: np.ndarray | None, goals: np.ndarray | None = None,
                        final: np.ndarray | None = None) -> np.ndarray:
        """Velocities ``(B, n_dof)`` for errors ``(B, D)``; ``env_ids`` None: stateless. ``goals``
        ``(B, D)``: the goal features the errors are taken to; ``final`` ``(B,)`` bool: the goal is a
        final one (the last of a sequence, any goal of a single or set; None: all final)."""
        raise NotImplementedError

    def _reset_env(self, i: int, st: _EnvState) -> None:
        """Reset controller-specific state of env ``i``."""

    def _approach_estimate(self, estimate: np.ndarray, errors: np.ndarray, goals: np.ndarray, approach: np.ndarray,
                           config: np.ndarray | None) -> np.ndarray:
        """Hook: the ``r - r*`` estimates (B, n_dof) of the envs on the final approach (``approach``
        True), given their errors, goal features and configurations. Default: unchanged."""
        return estimate

    @property
    def needs_configuration(self) -> bool:
        """Whether every step needs the robot's configuration (``"configuration"`` in a dict
        observation, or ``predict_features(..., configuration=...)``)."""
        return self.keep_separation

    def _before_step(self, features: np.ndarray, env_ids: np.ndarray, fresh: np.ndarray) -> None:
        """Called with the current features before the velocity is computed."""

    def _after_step(self, features: np.ndarray, actions: np.ndarray, env_ids: np.ndarray) -> None:
        """Called with the returned actions (float32, ``[-1, 1]``)."""

    # ---------------------------------------------------------------- features and goals
    def _require_feature(self) -> Any:
        if self.feature is None:
            raise ValueError("this controller has no feature: pass feature=... or use predict_features()")
        return self.feature

    def extract_features(self, images: np.ndarray) -> np.ndarray:
        """Features ``(B, D)`` float32 of a uint8 image batch ``(B, H, W, 3)``."""
        feat = self._require_feature()
        out = [np.asarray(feat(img), dtype=np.float32).ravel() for img in images]
        dims = {o.shape[0] for o in out}
        if len(dims) != 1:
            raise ValueError(f"feature returned vectors of different lengths {sorted(dims)}")
        arr = np.stack(out)
        self._check_feature_array(arr, "feature output")
        return arr

    def _check_feature_array(self, arr: np.ndarray, name: str) -> None:
        d = self.feature_dim
        if d is not None and arr.shape[-1] != d:
            raise ValueError(f"{name}: dimension {arr.shape[-1]} does not match the controller's {d}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name}: contains NaN or infinite values")

    def set_goals(
        self,
        images: Sequence[np.ndarray] | np.ndarray,
        costs: Sequence[float] | np.ndarray | None = None,
    ) -> None:
        """Set goal images (one for ``"single"``; several for ``"set"``/``"sequence"``)."""
        if isinstance(images, np.ndarray):
            batch, _ = as_image_batch(images, "goal_images")
        else:
            imgs = list(images)
            if not imgs:
                raise ValueError("goal_images: no goal given")
            batch = np.concatenate([as_image_batch(im, f"goal_images[{i}]")[0] for i, im in enumerate(imgs)])
        self.set_goal_features(self.extract_features(batch), costs)
        self.goal_images = batch.copy()

    def set_goal_features(
        self,
        features: np.ndarray,
        costs: Sequence[float] | np.ndarray | None = None,
    ) -> None:
        """Set goals directly as feature vectors ``(M, D)`` (or ``(D,)`` for one goal)."""
        g = as_float_array(features, "goal features", ndim=(1, 2), dtype=np.float32)
        if g.ndim == 1:
            g = g[None]
        if g.shape[0] == 0:
            raise ValueError("goal features: no goal given")
        self._check_feature_array(g, "goal features")
        if self.goal_mode == "single" and g.shape[0] != 1:
            raise ValueError(f"goal_mode='single' takes one goal, got {g.shape[0]}; use 'set' or 'sequence'")
        c = None
        if costs is not None:
            if self.goal_mode != "sequence":
                raise ValueError("goal costs are only used with goal_mode='sequence'")
            c = as_float_array(costs, "goal costs", shape=(g.shape[0],))
        self.goal_features = np.ascontiguousarray(g)
        self.goal_images = None  # set_goals keeps the images
        self.goal_costs = c
        self.reset()

    # ---------------------------------------------------------------- episode state
    def reset(self, env_ids: Sequence[int] | None = None) -> None:
        """Reset the episode state of the given envs (all if None)."""
        if env_ids is None:
            self._envs = []
            return
        for i in env_ids:
            if 0 <= i < len(self._envs):
                self._envs[i] = _EnvState()
                self._reset_env(int(i), self._envs[i])

    def _ensure_envs(self, n: int, episode_start: Any) -> np.ndarray:
        """Create/reset per-env states; return a bool mask of envs starting an episode."""
        fresh = np.zeros(n, dtype=bool)
        if episode_start is not None:
            es = np.asarray(episode_start).reshape(-1)
            if es.shape[0] != n:
                raise ValueError(f"episode_start: expected {n} entries, got {es.shape[0]}")
            fresh |= es.astype(bool)
        if len(self._envs) != n:
            self._envs = [_EnvState() for _ in range(n)]
            fresh[:] = True
        for i in np.flatnonzero(fresh):
            self._envs[i] = _EnvState()
            self._reset_env(int(i), self._envs[i])
        return fresh

    def remaining_goals(self, env_id: int = 0) -> np.ndarray:
        """Indices of the goals not yet reached by env ``env_id`` (sequence mode)."""
        st = self._state(env_id)
        if st.remaining is None:
            n = 0 if self.goal_features is None else self.goal_features.shape[0]
            return np.arange(n)
        return np.flatnonzero(st.remaining)

    def active_goal(self, env_id: int = 0) -> int | None:
        """Index of the goal used at the last step of env ``env_id`` (None: not stepped yet)."""
        return self._state(env_id).active

    def reached_goals(self, env_id: int = 0) -> list[int]:
        """Goals removed as reached by env ``env_id``, in order."""
        return list(self._state(env_id).reached)

    def _state(self, env_id: int) -> _EnvState:
        if not 0 <= env_id < len(self._envs):
            raise ValueError(f"no episode state for env {env_id} (call predict first)")
        return self._envs[env_id]

    # ---------------------------------------------------------------- goal selection
    def _goal_targets(self, features: np.ndarray, fresh: np.ndarray) -> np.ndarray:
        """Target features ``(B, D)`` from the goal set and mode, updating episode state."""
        G = self.goal_features
        if G is None:
            raise ValueError(
                "no goal: pass a dict observation with 'goal_image', or call set_goals() / "
                "set_goal_features(), or give goal_images to the constructor"
            )
        B, M = features.shape[0], G.shape[0]
        if M == 1 and self.goal_mode != "sequence":
            for st in self._envs[:B]:
                st.active = 0
            return np.broadcast_to(G[0], features.shape)
        diff = features[:, None, :].astype(np.float64) - G[None, :, :]
        err = np.sqrt(np.einsum("bmd,bmd->bm", diff, diff))  # (B, M)
        idx = np.empty(B, dtype=np.intp)
        for b in range(B):
            st = self._envs[b]
            if self.goal_mode == "set":
                idx[b] = int(np.argmin(err[b]))
            else:  # sequence
                if st.remaining is None or fresh[b]:
                    st.remaining = np.ones(M, dtype=bool)
                    st.initial_error = err[b].copy()
                rel = err[b] / np.maximum(st.initial_error, 1e-30)
                while True:
                    live = np.flatnonzero(st.remaining)
                    if live.size == 0:
                        i_star = st.reached[-1]
                        break
                    if self.goal_costs is None:
                        i_star = int(live[0])
                    else:
                        i_star = int(live[np.argmin(self.goal_costs[live] + rel[live])])
                    if st.active != i_star:
                        st.history, st.speeds = [], []
                    st.active = i_star
                    st.history.append(float(rel[i_star]))
                    if live.size > 1 and (rel[i_star] < self.reach_tol or self._stalled(st)):
                        st.remaining[i_star] = False
                        st.reached.append(i_star)
                        continue
                    if rel[i_star] < self.reach_tol:  # the last goal is reached: hold on it
                        st.remaining[i_star] = False
                        st.reached.append(i_star)
                    break
                idx[b] = i_star
                st.rel = float(rel[i_star])
            st.active = int(idx[b])
        return G[idx]

    def _stalled(self, st: _EnvState) -> bool:
        """Whether the servo has converged on the active goal: its relative error stopped falling
        and its commanded speed fell to ``stall_speed`` of the speed it had when the goal became
        active (see the class doc)."""
        w, history = self.stall_window, st.history
        if w == 0 or len(history) <= w:
            return False
        if st.speeds and st.speeds[-1] > self.stall_speed * st.speeds[0]:
            return False
        if self.stall_drop > 0 and min(history) > (1.0 - self.stall_drop) * history[0]:
            return False
        return min(history[-w:]) >= (1.0 - self.stall_progress) * min(history[:-w])

    def _obs_goal_features(self, goal_images: np.ndarray) -> np.ndarray:
        """Features of per-observation goal images, cached per env by the image bytes."""
        out = []
        for b, img in enumerate(goal_images):
            st = self._envs[b]
            key = img.tobytes()
            if st.goal_key != key:
                st.goal_feature = self.extract_features(img[None])[0]
                st.goal_key = key
            out.append(st.goal_feature)
        return np.stack(out)

    # ---------------------------------------------------------------- public API
    def velocity(self, features: np.ndarray, goal_features: np.ndarray) -> np.ndarray:
        """Stateless velocity ``v`` (units/s) for features and goal features (``(D,)`` or ``(B, D)``)."""
        s = as_float_array(features, "features", ndim=(1, 2), dtype=np.float32)
        g = as_float_array(goal_features, "goal_features", ndim=(1, 2), dtype=np.float32)
        single = s.ndim == 1
        s2, g2 = np.atleast_2d(s), np.atleast_2d(g)
        if g2.shape[0] == 1 and s2.shape[0] > 1:
            g2 = np.broadcast_to(g2, s2.shape)
        if s2.shape != g2.shape:
            raise ValueError(f"features {s.shape} and goal_features {g.shape} do not match")
        self._check_feature_array(s2, "features")
        v = self.gain * -self._velocity_batch(s2 - g2, None, np.ascontiguousarray(g2))
        return v[0] if single else v

    def predict_features(
        self,
        features: np.ndarray,
        goal_features: np.ndarray | None = None,
        episode_start: Any = None,
        configuration: np.ndarray | None = None,
    ) -> np.ndarray:
        """Actions for feature vectors ``(D,)``/``(B, D)``; per-element goals optional;
        ``configuration`` ``(n_dof,)``/``(B, n_dof)``: the robot's r (needed by ``keep_separation``)."""
        s = as_float_array(features, "features", ndim=(1, 2), dtype=np.float32)
        single = s.ndim == 1
        s2 = np.ascontiguousarray(np.atleast_2d(s))
        self._check_feature_array(s2, "features")
        g2 = None
        if goal_features is not None:
            g = as_float_array(goal_features, "goal_features", ndim=(1, 2), dtype=np.float32)
            g2 = np.atleast_2d(g)
            if g2.shape != s2.shape:
                raise ValueError(f"goal_features {g.shape} do not match features {s.shape}")
        config = self._configuration(configuration, s2.shape[0])
        fresh = self._ensure_envs(s2.shape[0], episode_start)
        act = self._step(s2, g2, fresh, config)
        return act[0] if single else act

    def predict(
        self,
        observation: Any,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """SB3-style ``predict``: actions ``(n_dof,)`` or ``(B, n_dof)`` float32 and ``None``.

        ``observation``: an image (HWC/CHW uint8), a batch (BHWC/BCHW), or a dict with
        ``"image"`` and optionally ``"goal_image"`` (single or batched) and ``"configuration"`` (the
        robot's r, ``(n_dof,)`` or ``(B, n_dof)``; needed by ``keep_separation``). ``state`` is ignored
        (episode state is kept per batch index and reset where ``episode_start`` is true);
        the controller is deterministic.
        """
        as_bool("deterministic", deterministic)
        goal_imgs = configuration = None
        if isinstance(observation, Mapping):
            if "image" not in observation:
                raise ValueError(f"dict observation needs an 'image' key, got keys {sorted(observation)}")
            images, single = as_image_batch(observation["image"], "observation['image']")
            if observation.get("goal_image") is not None:
                goal_imgs, gsingle = as_image_batch(observation["goal_image"], "observation['goal_image']")
                if goal_imgs.shape[0] != images.shape[0]:
                    raise ValueError(
                        f"goal_image batch {goal_imgs.shape[0]} does not match image batch {images.shape[0]}"
                    )
            configuration = observation.get("configuration")
        else:
            images, single = as_image_batch(observation)
        config = self._configuration(configuration, images.shape[0])
        feats = self.extract_features(images)
        fresh = self._ensure_envs(images.shape[0], episode_start)
        goals = self._obs_goal_features(goal_imgs) if goal_imgs is not None else None
        act = self._step(feats, goals, fresh, config)
        return (act[0] if single else act), None

    def _configuration(self, configuration: Any, batch: int) -> np.ndarray | None:
        """The robot configurations ``(B, n_dof)`` given with an observation, checked (None if not
        given and not needed)."""
        if configuration is None:
            if self.needs_configuration:
                what = "keep_separation" if self.keep_separation else "pose_words"
                raise ValueError(f"{what} needs the robot's configuration: pass a dict observation with "
                                 f"'configuration' (the grippers' positions, {self.n_dof} values per env) or "
                                 "predict_features(..., configuration=...)")
            return None
        r = as_float_array(configuration, "configuration", ndim=(1, 2))
        r = np.atleast_2d(r)
        if r.shape != (batch, self.n_dof):
            raise ValueError(f"configuration: expected shape ({self.n_dof},) or ({batch}, {self.n_dof}), "
                             f"got {np.shape(configuration)}")
        return r

    def _keep_separation(self, act: np.ndarray, config: np.ndarray) -> np.ndarray:
        """Actions corrected so that each env's grippers end the step at the distance they had at its
        first step (``keep_separation``); envs holding still are left alone."""
        out = act.astype(np.float64)
        ms = np.broadcast_to(np.asarray(self.max_step, np.float64), (self.n_dof,)).reshape(2, 3)
        for b, st in enumerate(self._envs[:act.shape[0]]):
            p = config[b].reshape(2, 3)
            w = p[0] - p[1]
            if st.separation is None:
                st.separation = float(np.linalg.norm(w))
            if st.holding or st.separation == 0.0:
                continue
            d = out[b].reshape(2, 3) * ms
            mean, diff = d.mean(axis=0), d[0] - d[1]
            after = w + diff
            length = float(np.linalg.norm(after))
            if length == 0.0:
                continue
            diff = after * (st.separation / length) - w
            d = np.stack([mean + diff / 2, mean - diff / 2]) / ms
            out[b] = (d / max(1.0, float(np.abs(d).max()))).ravel()
        return out.astype(np.float32)

    def _step(self, feats: np.ndarray, goals: np.ndarray | None, fresh: np.ndarray,
              config: np.ndarray | None = None) -> np.ndarray:
        B = feats.shape[0]
        env_ids = np.arange(B)
        goals_from_list = goals is None
        if goals is None:
            goals = self._goal_targets(feats, fresh)
        else:
            for st in self._envs[:B]:
                st.active = 0
        self._before_step(feats, env_ids, fresh)
        final = np.ones(B, bool)
        if goals_from_list and self.goal_mode == "sequence":
            last = self.goal_features.shape[0] - 1
            final = np.array([st.active == last for st in self._envs[:B]])
        last_left = np.array([goals_from_list and self.goal_mode == "sequence" and int(st.remaining.sum()) <= 1
                              for st in self._envs[:B]], bool)  # on the last goal left of a sequence
        approach = np.zeros(B, bool)  # on the final approach (approach_error)
        if self.approach_error is not None:
            for b in np.flatnonzero(last_left):
                st = self._envs[b]
                st.approach_min = min(st.approach_min, st.rel)
                approach[b] = st.approach_min < self.approach_error
        errors = feats - goals
        estimate = self._velocity_batch(errors, env_ids, goals, final)
        if approach.any():
            estimate = self._approach_estimate(estimate, errors, goals, approach, config)
        v = -self.gain * estimate
        cap = np.ones(B)  # the largest action component allowed (approach_speed on the final approach)
        if goals_from_list:
            for b, st in enumerate(self._envs[:B]):
                if last_left[b]:
                    if self.hold_converged and not st.holding:
                        st.holding = self._stalled(st)
                    if approach[b]:
                        cap[b] = self.approach_speed
                        if self.approach_rise is not None and st.rel > (1.0 + self.approach_rise) * st.approach_min:
                            st.holding = True
                if st.holding:
                    v[b] = 0.0
                st.speeds.append(float(np.linalg.norm(v[b])))
        act = velocity_to_action(v, self.control_rate, self.max_step, self.saturation)
        if self.keep_separation:
            act = self._keep_separation(act, config)
        if np.any(cap < 1.0):
            peak = np.max(np.abs(act), axis=1)
            act = (act * np.minimum(1.0, cap / np.maximum(peak, 1e-30))[:, None]).astype(np.float32)
        self._after_step(feats, act, env_ids)
        for st in self._envs[:B]:
            st.steps += 1
        return act

    def displacement(self, actions: np.ndarray) -> np.ndarray:
        """The displacement (configuration units) an env executes for ``actions``."""
        return np.asarray(actions, dtype=np.float64) * np.asarray(self.max_step, dtype=np.float64)

"""The visual-feedback-dictionary servo (Jia et al. 2018) as an SB3-style policy.

Per step: ``e = s(I) - s*``; sparse-code ``e`` over the dictionary words Δs (Lasso, see
:mod:`how_policy.sparse`); ``v = -λ Σ_i β_i Δr_i``; env action
``clip((v / control_rate) / max_step, -1, 1)`` as float32. Goal handling (single / set /
sequence) and the SB3 ``predict`` interface live in :class:`how_policy.servo.ServoPolicyBase`.
"""

from __future__ import annotations

import functools
from typing import Any, Sequence

import numpy as np

from .servo import ServoPolicyBase
from .validation import as_float_array, as_number
from .dictionary import VisualFeedbackDictionary
from .sparse import SparseCoder

__all__ = ["DictionaryServoPolicy", "direction_accuracy"]


class DictionaryServoPolicy(ServoPolicyBase):
    """Visual servo driven by sparse coding over a :class:`VisualFeedbackDictionary`.

    Parameters
    ----------
    dictionary: the words ``{Δs_i, Δr_i}``; its feature config is checked against ``feature``.
    feature: callable ``image (H,W,3) uint8 -> 1-D float32`` with ``config()``; may be None when
        only :meth:`predict_features` / :meth:`velocity` are used.
    gain: λ in 1/s. ``v = -λ Σ β_i Δr_i`` estimates ``-λ (r - r*)``; with ``rho`` > 0 the L1
        shrinkage lowers the effective gain a little (about 10-15% at ``rho=0.1``).
    rho: relative L1 penalty, ``α_t = rho * |Dᵀe_t|_∞`` (scale-free, no dead zone).
    alpha: fixed L1 penalty instead of ``rho`` (unit-norm atoms, objective
        ``½|e - Dβ|² + α|β|₁``; scikit-learn's ``Lasso`` alpha is ``α / n_features``). Gives
        exactly zero velocity once ``|Dᵀe|_∞ <= α`` (a dead zone near the goal).
    max_step: metres (env units) per step for action 1.0; scalar or per-DOF array.
    control_rate: control steps per second.
    goal_mode, goal_images, goal_costs, reach_tol: see :class:`ServoPolicyBase`.
    servo_settings: the keyword-only goal-handling and action settings of :class:`ServoPolicyBase`
        (``saturation``, ``stall_window``, ``stall_progress``, ``stall_speed``, ``hold_converged``,
        ``approach_error``, ``approach_speed``, ``approach_rise``), passed on unchanged.
    max_atoms: at most this many words per solve (the penalty is raised to the path knot where one
        more would enter); bounds the per-step latency. None: the exact Lasso at ``α_t``.
    warm_start: reuse each env's previous Lasso solution as the start of the next solve (only
        speed changes; the solution is exact either way).
    local_demos: on a final goal (the last of a sequence; every goal of a single or set), code the
        error over the goal-local words of the ``local_demos`` demonstrations whose last frame is
        nearest the goal in feature space (:meth:`VisualFeedbackDictionary.local_words`; the
        dictionary must store them, ``local_stride``) instead of over the N words; the coder is built
        once per goal. Why: near a goal the words drawn from all demonstrations lose the direction
        (ClothPlace-v0, wide camera, 60 demonstrations, final pairs: the cosine between the coded
        r - r* and the true one was 0.94-0.99 at 20 cm and more but 0.13-0.26 within 10 cm, median
        over validation seeds 500-529), because the features are laid out on image grids and each
        demonstration ends at another pose. None: the N words everywhere.
    pose_words: on the final approach (``approach_error``), code the error also over this many pose
        words of the goal (:mod:`how_policy.pose_words`: the goal image's foreground moved on the table
        plane by known shifts within ``±pose_shift`` metres and turns within ``±pose_turn`` radians),
        and take the grippers' motion in the table plane from that estimate of the cloth's pose
        error (:func:`how_policy.pose_words.gripper_error`, from the robot's configuration); the
        height still comes from the dictionary's words, but never upward (the goal lies on the table;
        the pose words say nothing about height). Needs the scene, :meth:`set_scene` (the background
        image and the camera's table-plane homography), and the configuration with every
        observation. The words are made once per goal (80 feature evaluations: 0.15 s at 128x128,
        ``python -m benchmarks.perf controller``). Why, ClothPlace-v0 (wide camera, validation
        seeds): on the final approach the pose words' estimate of the cloth's shift stayed within
        about 1 cm of the true one from 4 cm in (seeds 500-502), where the dictionary's words had lost
        the direction; and the dictionary's words raised the grippers on the final approach (2.6 to
        8.6 cm above the table on seed 502), so that the cloth slid back while held in the air
        (placement 1.6 -> 3.6 cm). Success on seeds 500-559 (four dictionaries pooled) rose from 75.0%
        to 84.2% with ``pose_words=80``. None (default): off.
    """

    def __init__(
        self,
        dictionary: VisualFeedbackDictionary,
        feature: Any | None = None,
        gain: float = 2.0,
        rho: float = 0.1,
        max_step: float | np.ndarray = 0.02,
        control_rate: float = 10.0,
        goal_mode: str = "single",
        goal_images: Sequence[np.ndarray] | np.ndarray | None = None,
        goal_costs: Sequence[float] | np.ndarray | None = None,
        reach_tol: float = 0.1,
        *,
        alpha: float | None = None,
        solver: str = "homotopy",
        max_atoms: int | None = 32,
        warm_start: bool = True,
        local_demos: int | None = None,
        pose_words: int | None = None,
        pose_shift: float = 0.06,
        pose_turn: float = 0.15,
        **servo_settings: Any,
    ) -> None:
        if not isinstance(dictionary, VisualFeedbackDictionary):
            raise ValueError(f"dictionary must be a VisualFeedbackDictionary, got {type(dictionary).__name__}")
        if local_demos is not None:
            if dictionary.n_groups == 0:
                raise ValueError(f"local_demos={local_demos!r} needs a dictionary with goal-local words; build it "
                                 "with local_stride (scripts.build_dictionary --local-stride 3) or pass "
                                 "local_demos=None")
            if isinstance(local_demos, (bool, np.bool_)) or not isinstance(local_demos, (int, np.integer)) \
                    or not 1 <= local_demos <= dictionary.n_groups:
                raise ValueError(f"local_demos must be None or an integer in [1, {dictionary.n_groups}] (the "
                                 f"dictionary's demonstrations), got {local_demos!r}")
        if pose_words is not None:
            if isinstance(pose_words, (bool, np.bool_)) or not isinstance(pose_words, (int, np.integer)) \
                    or pose_words < 2:
                raise ValueError(f"pose_words must be None or an integer >= 2 (words per goal), got {pose_words!r}")
            if servo_settings.get("approach_error") is None:
                raise ValueError("pose_words codes the final approach: set approach_error (e.g. 0.6) with "
                                 "goal_mode='sequence', or pass pose_words=None")
            if dictionary.n_dof % 3:
                raise ValueError(f"pose_words moves 3-D grippers (n_dof a multiple of 3), got n_dof={dictionary.n_dof}")
        pose_shift = as_number("pose_shift", pose_shift, low=0.0, low_open=True, high=0.5, none=False)
        pose_turn = as_number("pose_turn", pose_turn, low=0.0, high=np.pi / 2, none=False)
        if feature is not None:
            dictionary.check_feature(feature)
        self.dictionary = dictionary
        # the coder over the N words, and over the goal-local words of each goal (with the same settings)
        self._new_coder = functools.partial(SparseCoder, rho=rho, alpha=alpha, solver=solver, max_atoms=max_atoms)
        self.coder = self._new_coder(dictionary.delta_s, dictionary.delta_r)
        self.rho = float(rho)
        self.alpha = alpha
        self.warm_start = bool(warm_start)
        self.local_demos = None if local_demos is None else int(local_demos)
        self._local_coders: dict[bytes, SparseCoder] = {}  # per goal feature, the last few
        self.pose_words = None if pose_words is None else int(pose_words)
        self.pose_shift = pose_shift
        self.pose_turn = pose_turn
        self._scene: tuple[np.ndarray, np.ndarray] | None = None  # (background image, table homography)
        self._pose_coders: dict[bytes, tuple[SparseCoder, np.ndarray]] = {}  # per goal feature: coder, pivot
        super().__init__(
            feature,
            n_dof=dictionary.n_dof,
            gain=gain,
            max_step=max_step,
            control_rate=control_rate,
            goal_mode=goal_mode,
            goal_images=goal_images,
            goal_costs=goal_costs,
            reach_tol=reach_tol,
            **servo_settings,
        )

    @property
    def feature_dim(self) -> int:
        return self.dictionary.feature_dim

    def _velocity_batch(self, errors: np.ndarray, env_ids: np.ndarray | None, goals: np.ndarray | None = None,
                        final: np.ndarray | None = None) -> np.ndarray:
        local = np.zeros(errors.shape[0], bool)
        if self.local_demos is not None and goals is not None:
            local = np.ones(errors.shape[0], bool) if final is None else np.asarray(final, bool)
        if not local.any():
            return self._decode(self.coder, errors, env_ids, "lasso")
        out = np.empty((errors.shape[0], self.n_dof))
        if not local.all():
            out[~local] = self._decode(self.coder, errors[~local], None if env_ids is None else env_ids[~local],
                                       "lasso")
        for b in np.flatnonzero(local):
            ids = None if env_ids is None else env_ids[b:b + 1]
            out[b] = self._decode(self._local_coder(goals[b]), errors[b:b + 1], ids, "lasso_local")[0]
        return out

    def _decode(self, coder: SparseCoder, errors: np.ndarray, env_ids: np.ndarray | None, slot: str) -> np.ndarray:
        if env_ids is None or not self.warm_start:
            return coder.decode(errors)
        warm = [self._envs[i].extra.get(slot) if self._envs[i].extra.get(slot + "_coder") is coder else None
                for i in env_ids]
        out = coder.decode(errors, warm)
        for i, st in zip(env_ids, warm):
            self._envs[i].extra[slot] = st
            self._envs[i].extra[slot + "_coder"] = coder
        return out

    def _local_coder(self, goal: np.ndarray) -> SparseCoder:
        """The coder over the goal-local words for one goal feature (cached; 8 goals kept)."""
        key = np.ascontiguousarray(goal, np.float32).tobytes()
        coder = self._local_coders.get(key)
        if coder is None:
            coder = self._new_coder(*self.dictionary.local_words(goal, self.local_demos))
            if len(self._local_coders) >= 8:
                self._local_coders.pop(next(iter(self._local_coders)))
            self._local_coders[key] = coder
        return coder

    @property
    def needs_configuration(self) -> bool:
        return self.keep_separation or self.pose_words is not None

    def set_scene(self, background_image: np.ndarray, table_homography: np.ndarray) -> None:
        """The scene of the episode for ``pose_words``: the image without the cloth (RGB uint8, the
        observation's size) and the camera's homography from the table plane (x, y metres) to pixels
        (column, row). Call it at every reset whose scene may differ (``cloth_eval``'s servo wrapper
        does, from the reset info); the pose words made under the previous scene are dropped."""
        from .features.base import validate_image
        from .pose_words import check_homography

        self._scene = (validate_image(background_image, "background_image").copy(), check_homography(table_homography))
        self._pose_coders.clear()

    def _pose_coder(self, goal: np.ndarray) -> tuple[SparseCoder, np.ndarray]:
        """The coder over one goal's pose words and their pivot (made at first use, 8 goals kept)."""
        from .pose_words import make_pose_words

        key = np.ascontiguousarray(goal, np.float32).tobytes()
        if key not in self._pose_coders:
            if self._scene is None:
                raise ValueError("pose_words needs the scene: call set_scene(background_image, table_homography) "
                                 "after each reset (cloth_eval.policies.GoalListServo does it from the reset info)")
            found = [] if self.goal_images is None else np.flatnonzero((self.goal_features == goal).all(axis=1))
            if len(found) == 0 or self.feature is None:
                raise ValueError("pose_words needs the goal's image and the feature: give the goals as images "
                                 "(set_goals) to a servo built with its feature")
            image = self.goal_images[found[0]]
            words = make_pose_words(self.feature, image, *self._scene, n_words=self.pose_words,
                                    max_shift=self.pose_shift, max_turn=self.pose_turn)
            if len(self._pose_coders) >= 8:
                self._pose_coders.pop(next(iter(self._pose_coders)))
            self._pose_coders[key] = (self._new_coder(words.delta_s, words.poses), words.center)
        return self._pose_coders[key]

    def _approach_estimate(self, estimate: np.ndarray, errors: np.ndarray, goals: np.ndarray, approach: np.ndarray,
                           config: np.ndarray | None) -> np.ndarray:
        if self.pose_words is None:
            return estimate
        from .pose_words import gripper_error

        out = np.array(estimate, np.float64)
        for b in np.flatnonzero(approach):
            coder, center = self._pose_coder(goals[b])
            pose = coder.decode(errors[b:b + 1])[0]
            r = out[b].reshape(-1, 3)
            r[:, :2] = gripper_error(pose, center, config[b])[:, :2]
            r[:, 2] = np.maximum(r[:, 2], 0.0)  # r above r*: down, never up
        return out

    def coefficients(self, features: np.ndarray, goal_features: np.ndarray) -> np.ndarray:
        """Sparse coefficients β on the original words for ``e = s - s*`` (``(N,)`` or ``(B, N)``)."""
        s = as_float_array(features, "features", ndim=(1, 2), dtype=np.float32)
        g = as_float_array(goal_features, "goal_features", ndim=(1, 2), dtype=np.float32)
        return self.coder.coefficients(s - g)


def direction_accuracy(
    controller: Any,
    features: Sequence[np.ndarray],
    configs: Sequence[np.ndarray],
    goal_features: Sequence[np.ndarray] | None = None,
    goal_configs: Sequence[np.ndarray] | None = None,
    min_distance: float = 1e-9,
) -> float:
    """Fraction of held-out frames whose predicted velocity points towards the goal.

    For each trajectory ``k`` with frames ``(s_t, r_t)`` and a goal ``(s*, r*)`` (default: its
    last frame), counts frames where ``cos(v(s_t, s*), r* - r_t) > 0``; frames with
    ``|r* - r_t| <= min_distance`` are skipped. ``controller`` is any object with
    ``velocity(features (B, D), goal_features (B, D)) -> (B, n_dof)`` (the policies here).
    """
    if len(features) != len(configs) or len(features) == 0:
        raise ValueError("need the same nonzero number of feature and config trajectories")
    if (goal_features is None) != (goal_configs is None):
        raise ValueError("give both goal_features and goal_configs, or neither")
    hits = total = 0
    for k, (f, c) in enumerate(zip(features, configs)):
        s = as_float_array(f, f"features[{k}]", ndim=2, dtype=np.float32)
        r = as_float_array(c, f"configs[{k}]", ndim=2)
        if s.shape[0] != r.shape[0]:
            raise ValueError(f"trajectory {k}: {s.shape[0]} feature frames but {r.shape[0]} configurations")
        if goal_features is None:
            gs, gr = s[-1], r[-1]
        else:
            gs = as_float_array(goal_features[k], f"goal_features[{k}]", shape=(s.shape[1],), dtype=np.float32)
            gr = as_float_array(goal_configs[k], f"goal_configs[{k}]", shape=(r.shape[1],))
        to_goal = gr[None] - r
        keep = np.linalg.norm(to_goal, axis=1) > min_distance
        if not keep.any():
            continue
        v = np.asarray(controller.velocity(s[keep], np.broadcast_to(gs, s[keep].shape)), dtype=np.float64)
        hits += int(np.sum(np.einsum("bi,bi->b", v, to_goal[keep]) > 0))
        total += int(keep.sum())
    if total == 0:
        raise ValueError("no frame away from its goal configuration")
    return hits / total

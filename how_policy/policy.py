"""The visual-feedback-dictionary servo (Jia et al. 2018) as an SB3-style policy.

Per step: ``e = s(I) - s*``; sparse-code ``e`` over the dictionary words Δs (Lasso, see
:mod:`how_policy.sparse`): ``Σ_i β_i Δr_i`` estimates ``r - r*`` (:meth:`DictionaryServoPolicy._config_error_estimate`);
``v = -λ Σ_i β_i Δr_i``; env action ``(v / control_rate) / max_step`` saturated to ``[-1, 1]`` as float32
(:func:`how_policy.shaping.shape_actions`; ``saturation``: by default ``"scale"``, the action shrunk until its
largest component is 1, keeping its direction; ``"clip"`` clips each component). Goal handling (single / set /
sequence), the step's stages and the SB3 ``predict`` interface live in :class:`how_policy.servo.ServoPolicyBase`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from .dictionary import VisualFeedbackDictionary
from .servo import EpisodeState, ServoPolicyBase
from .settings import HowSettings
from .sparse import SparseCoder
from .validation import check_float_array

__all__ = ["DictionaryServoPolicy", "HowEpisodeState", "direction_accuracy"]


@dataclass
class HowEpisodeState(EpisodeState):
    """The dictionary servo's episode state: each coder's last Lasso solution (the warm start), by slot."""

    warm: dict[str, tuple[SparseCoder, Any]] = field(default_factory=dict)


class DictionaryServoPolicy(ServoPolicyBase):
    """Visual servo driven by sparse coding over a :class:`VisualFeedbackDictionary`.

    ``dictionary``: the words ``{Δs_i, Δr_i}``; its feature config is checked against ``feature``
    (callable ``image (H,W,3) uint8 -> 1-D float32`` with ``config()``; None when only
    :meth:`predict_features` / :meth:`velocity` are used), and the images it reads must have the size
    recorded in the dictionary (``meta["observation"]["image_size"]``, where recorded).
    ``settings``: a :class:`how_policy.settings.HowSettings` (or the same settings by name, e.g.
    ``gain=4, rho=0.1``); the robot and goal arguments are :class:`ServoPolicyBase`'s.

    * ``v = -λ Σ β_i Δr_i`` estimates ``-λ (r - r*)``; with ``rho`` > 0 the L1 shrinkage lowers the
      effective gain a little. A fixed ``alpha`` instead of ``rho`` (unit-norm atoms, objective
      ``½|e - Dβ|² + α|β|₁``) gives exactly zero velocity once ``|Dᵀe|_∞ <= α``.
    * ``local_demos``: on a final goal (the last of a sequence; every goal of a single or set), the
      error is coded over the goal-local words of the ``local_demos`` demonstrations whose last frame
      is nearest the goal in feature space (:meth:`VisualFeedbackDictionary.local_words`; the
      dictionary must store them, ``local_stride``); the coder is built once per goal.
    * ``pose_words``: on the final approach (``approach_error``), the error is also coded over this many
      pose words of the goal (:mod:`how_policy.pose_words`: the goal image's foreground moved on the
      table plane within ``±pose_shift`` metres and turned within ``±pose_turn`` radians), and the
      grippers' motion in the table plane comes from that estimate of the cloth's pose error
      (:func:`how_policy.pose_words.gripper_error`, from the robot's configuration); the height still
      comes from the dictionary's words, but never upward. Needs :meth:`set_scene` and the
      configuration with every observation; the words are made once per goal.
    """

    settings_type = HowSettings
    state_type = HowEpisodeState

    def __init__(self, dictionary: VisualFeedbackDictionary, feature: Any | None = None,
                 settings: HowSettings | None = None, **values: Any) -> None:
        if not isinstance(dictionary, VisualFeedbackDictionary):
            raise ValueError(f"dictionary must be a VisualFeedbackDictionary, got {type(dictionary).__name__}")
        chosen, robot = self.split_arguments(settings, values)
        local_demos = chosen.coding.local_demos
        if local_demos is not None:
            if dictionary.n_groups == 0:
                raise ValueError(f"local_demos={local_demos!r} needs a dictionary with goal-local words; build it "
                                 "with local_stride (scripts.build_dictionary --local-stride 3) or pass "
                                 "local_demos=None")
            if local_demos > dictionary.n_groups:
                raise ValueError(f"local_demos must be None or an integer in [1, {dictionary.n_groups}] (the "
                                 f"dictionary's demonstrations), got {local_demos!r}")
        if feature is not None:
            dictionary.check_feature(feature)
        self.dictionary = dictionary
        coding = chosen.coding
        # the coder over the N words, and over the goal-local words of each goal (with the same settings)
        self._new_coder = functools.partial(SparseCoder, rho=coding.rho, alpha=coding.alpha, solver=coding.solver,
                                            max_atoms=coding.max_atoms)
        self.coder = self._new_coder(dictionary.delta_s, dictionary.delta_r)
        self._local_coders: dict[bytes, SparseCoder] = {}  # per goal feature, the last few
        self._scene: tuple[np.ndarray, np.ndarray] | None = None  # (background image, table homography)
        self._pose_coders: dict[bytes, tuple[SparseCoder, np.ndarray]] = {}  # per goal feature: coder, pivot
        robot.setdefault("image_size", dictionary.image_size)
        super().__init__(feature, n_dof=dictionary.n_dof, settings=chosen, **robot)

    @property
    def feature_dim(self) -> int:
        return self.dictionary.feature_dim

    def _config_error_estimate(self, errors: np.ndarray, env_ids: np.ndarray | None, goals: np.ndarray | None = None,
                               final: np.ndarray | None = None) -> np.ndarray:
        """The paper's sparse code: ``Σ_i β_i Δr_i``, the estimate of ``r - r*``, with ``β`` the Lasso code of
        each error over the dictionary's words (over the goal-local words on a final goal, ``local_demos``)."""
        local = np.zeros(errors.shape[0], bool)
        if self.settings.coding.local_demos is not None and goals is not None:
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
        if env_ids is None or not self.settings.coding.warm_start:
            return coder.decode(errors)
        kept = [self._envs[i].warm.get(slot) for i in env_ids]
        warm = [k[1] if k is not None and k[0] is coder else None for k in kept]
        out = coder.decode(errors, warm)
        for i, solution in zip(env_ids, warm):
            self._envs[i].warm[slot] = (coder, solution)
        return out

    def last_solution(self, env_id: int = 0, slot: str = "lasso") -> Any:
        """The last Lasso solution of env ``env_id`` (``slot``: ``"lasso"`` over the N words,
        ``"lasso_local"`` over goal-local words), the warm start of its next solve; None if none kept."""
        kept = self.episode_state(env_id).warm.get(slot)
        return None if kept is None else kept[1]

    def _local_coder(self, goal: np.ndarray) -> SparseCoder:
        """The coder over the goal-local words for one goal feature (cached; 8 goals kept)."""
        key = np.ascontiguousarray(goal, np.float32).tobytes()
        coder = self._local_coders.get(key)
        if coder is None:
            coder = self._new_coder(*self.dictionary.local_words(goal, self.settings.coding.local_demos))
            if len(self._local_coders) >= 8:
                self._local_coders.pop(next(iter(self._local_coders)))
            self._local_coders[key] = coder
        return coder

    def _configuration_reader(self) -> str | None:
        """``keep_separation`` where it is on, else ``pose_words`` where it is on (the grippers' planar motion
        comes from the pose error through their configuration), else None."""
        return super()._configuration_reader() or ("pose_words" if self.settings.pose.pose_words is not None
                                                    else None)

    @property
    def needs_scene(self) -> bool:
        """Whether each episode needs :meth:`set_scene`: ``pose_words`` is on."""
        return self.settings.pose.pose_words is not None

    def set_scene(self, background_image: np.ndarray, table_homography: np.ndarray) -> None:
        """The scene of the episode for ``pose_words``: the image without the cloth (RGB uint8, the
        observation's size) and the camera's homography from the table plane (x, y metres) to pixels
        (column, row). Call it at every reset whose scene may differ (``cloth_eval``'s servo wrapper
        does, from the reset info); the pose words made under the previous scene are dropped."""
        from .features.base import check_image
        from .pose_words import check_homography

        self._scene = (check_image(background_image, "background_image").copy(), check_homography(table_homography))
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
            pose = self.settings.pose
            words = make_pose_words(self.feature, image, *self._scene, n_words=pose.pose_words,
                                    max_shift=pose.pose_shift, max_turn=pose.pose_turn)
            if len(self._pose_coders) >= 8:
                self._pose_coders.pop(next(iter(self._pose_coders)))
            self._pose_coders[key] = (self._new_coder(words.delta_s, words.poses), words.center)
        return self._pose_coders[key]

    def _approach_estimate(self, estimate: np.ndarray, errors: np.ndarray, goals: np.ndarray, approach: np.ndarray,
                           config: np.ndarray | None) -> np.ndarray:
        if self.settings.pose.pose_words is None:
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
        s = check_float_array(features, "features", ndim=(1, 2), dtype=np.float32)
        g = check_float_array(goal_features, "goal_features", ndim=(1, 2), dtype=np.float32)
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
        s = check_float_array(f, f"features[{k}]", ndim=2, dtype=np.float32)
        r = check_float_array(c, f"configs[{k}]", ndim=2)
        if s.shape[0] != r.shape[0]:
            raise ValueError(f"trajectory {k}: {s.shape[0]} feature frames but {r.shape[0]} configurations")
        if goal_features is None:
            gs, gr = s[-1], r[-1]
        else:
            gs = check_float_array(goal_features[k], f"goal_features[{k}]", shape=(s.shape[1],), dtype=np.float32)
            gr = check_float_array(goal_configs[k], f"goal_configs[{k}]", shape=(r.shape[1],))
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

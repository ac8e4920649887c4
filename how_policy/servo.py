"""The servo controllers' base: goals (single / set / sequence), the per-step loop and SB3's ``predict``.

Conventions used by every controller in this package:

* ``r`` is the end-effector configuration (``n_dof`` values, 6 in the cloth envs); a velocity
  ``v`` is in configuration units per second.
* The env action is a displacement per control step in units of ``max_step``
  (:func:`how_policy.shaping.shape_actions`).
* Features ``s(I)`` come from a feature object (``feat(image) -> 1-D float32``, ``feat.config()``);
  controllers work on ``e = s - s*``.
* Settings are data: each servo class takes its :class:`how_policy.settings.ServoSettings` subclass,
  or the same settings by their flat names.
* Capabilities: every servo class of this package (:class:`ServoPolicyBase` and its subclasses,
  :class:`how_policy.meeting.HandMeetingServo`) says what its caller must give it, by four bool
  attributes that are always defined (False where not used), so a caller reads them directly:
  ``needs_background`` (its feature subtracts a background: call ``servo.feature.set_background(image)``
  with the scene without the cloth before setting goals, and at every reset whose scene differs),
  ``needs_scene`` (call ``set_scene(background_image, table_homography)`` at every reset),
  ``needs_configuration`` (every observation must carry ``"configuration"``, the robot's r) and
  ``needs_cameras`` (call ``set_cameras(projections)`` before each episode).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from .goal_schedule import GoalProgress, StepTargets, top_rows_grey
from .settings import ServoSettings
from .shaping import shape_actions
from .validation import check_bool, check_choice, check_float_array, check_image_batch, check_number

__all__ = ["SERVO_GOAL_MODES", "EpisodeState", "ServoPolicyBase"]

SERVO_GOAL_MODES = ("single", "set", "sequence")  # the goal modes a servo follows (ServoPolicyBase.goal_mode)


@dataclass
class EpisodeState:
    """One env's episode state.

    :param progress: the progress along the goal list.
    :param goal_key: the bytes of the last per-observation goal image, and ``goal_feature`` its feature.
    :param steps: steps taken.
    :param holding: the servo holds still from now on (``hold_converged``, ``approach_rise``).
    :param separation: the grippers' distance at the first step (``keep_separation``).
    """

    progress: GoalProgress = field(default_factory=GoalProgress)
    goal_key: bytes | None = None
    goal_feature: np.ndarray | None = None
    steps: int = 0
    holding: bool = False
    separation: float | None = None


class ServoPolicyBase:
    """Feature-space servo controller with SB3's ``predict`` interface.

    A subclass implements :meth:`_config_error_estimate` (errors ``e = s - s*`` -> estimates of ``r - r*``)
    and may override :meth:`_before_step`, :meth:`_after_step`, :meth:`_approach_estimate`,
    :meth:`_configuration_reader` and use its own :class:`EpisodeState` subclass (``state_type``). Each
    step (:meth:`_step`) runs four stages:

    1. goal targets (:meth:`_goal_stage`): the target ``s*`` of each env, the observation's own goal
       image, else the goal list by the goal mode (``"single"``: its one goal; ``"set"``, the paper's
       f_h1: the goal with the smallest feature error, or with ``set_choice_rows`` the smallest
       grey-level difference of the image's top rows, chosen anew every step; ``"sequence"``, f_h2:
       :class:`how_policy.goal_schedule.GoalProgress`), and whether it is the final goal, the last goal
       left and on its final approach;
    2. estimate (:meth:`_estimate_stage`): the estimate of ``r - r*`` from ``s - s*``, replaced on the
       final approach by :meth:`_approach_estimate`;
    3. hold (:meth:`_hold_stage`): ``v = -gain * estimate``, zero once the servo holds still (converged,
       ``hold_converged``, or the error rose on the final approach, ``approach_rise``); each env's speed
       is recorded for the stall rule;
    4. shape (:meth:`_shape_stage`): the action by :func:`how_policy.shaping.shape_actions`: conversion
       and saturation, the held edge's length (``keep_separation``, from the robot's own
       configuration), the final approach's speed cap.

    Capabilities (see the module doc): ``needs_background``, ``needs_scene``, ``needs_configuration``,
    ``needs_cameras``.

    ``n_dof``, ``max_step`` (configuration units per step for action 1.0; scalar or per DOF) and
    ``control_rate`` (steps per second) describe the robot; ``goal_mode``, ``goal_images`` and
    ``goal_costs`` the goals (:meth:`set_goals`). ``settings``: a :class:`ServoSettings` of the class's
    ``settings_type``; the same settings may be given by name (``gain=4``), over ``settings``.
    ``image_size``: the ``(height, width)`` of the images the controller reads (None: any).
    """

    settings_type: type[ServoSettings] = ServoSettings
    state_type: type[EpisodeState] = EpisodeState

    def __init__(
        self,
        feature: Any | None,
        *,
        n_dof: int,
        max_step: float | np.ndarray = 0.02,
        control_rate: float = 10.0,
        goal_mode: str = "single",
        goal_images: Sequence[np.ndarray] | np.ndarray | None = None,
        goal_costs: Sequence[float] | np.ndarray | None = None,
        settings: ServoSettings | None = None,
        image_size: tuple[int, int] | None = None,
        **values: Any,
    ) -> None:
        check_choice("goal_mode", goal_mode, SERVO_GOAL_MODES)
        self.check_arguments(values)
        self.settings = self.make_settings(settings, values)
        self.settings.check_for(goal_mode, int(n_dof))
        control_rate = check_number("control_rate", control_rate, low=0.0, low_open=True, none=False)
        ms = check_float_array(max_step, "max_step", ndim=(0, 1))
        if ms.ndim == 1 and ms.shape != (n_dof,):
            raise ValueError(f"max_step: expected a scalar or shape ({n_dof},), got {ms.shape}")
        if np.any(ms <= 0):
            raise ValueError("max_step must be positive")
        self.feature = feature
        self.n_dof = int(n_dof)
        self.max_step = ms if ms.ndim else float(ms)
        self.control_rate = float(control_rate)
        self.goal_mode = goal_mode
        self.image_size = None if image_size is None else (int(image_size[0]), int(image_size[1]))
        self.goal_features: np.ndarray | None = None
        self.goal_images: np.ndarray | None = None  # (M, H, W, 3) uint8, given to set_goals
        self.goal_costs: np.ndarray | None = None
        self._goal_choice: np.ndarray | None = None  # (M, K) goal-choice descriptors (set_choice_rows)
        self._envs: list[EpisodeState] = []
        if goal_images is not None:
            self.set_goals(goal_images, goal_costs)
        elif goal_costs is not None:
            raise ValueError("goal_costs given without goal_images")

    ROBOT_ARGUMENTS = ("max_step", "control_rate", "goal_mode", "goal_images", "goal_costs", "image_size")

    @classmethod
    def check_arguments(cls, values: Mapping[str, Any]) -> None:
        """ValueError for a keyword that is neither a setting of the class nor a robot or goal argument."""
        names = cls.settings_type.names()
        unknown = [k for k in values if k not in names and k not in cls.ROBOT_ARGUMENTS]
        if unknown:
            hints = {k: difflib.get_close_matches(k, names + cls.ROBOT_ARGUMENTS, n=1) for k in unknown}
            said = ", ".join(f"{k!r}" + (f" (did you mean {h[0]!r}?)" if h else "") for k, h in hints.items())
            raise ValueError(f"{cls.__name__} takes no argument {said}; its settings are {list(names)} "
                             f"({cls.settings_type.__name__}), its robot and goal arguments "
                             f"{list(cls.ROBOT_ARGUMENTS)}")

    @classmethod
    def split_arguments(cls, settings: ServoSettings | None, values: Mapping[str, Any]) \
            -> tuple[ServoSettings, dict[str, Any]]:
        """A subclass's keywords checked and split: the settings (``settings`` with the named ones on top)
        and the robot and goal arguments left for :class:`ServoPolicyBase`."""
        cls.check_arguments(values)
        names = set(cls.settings_type.names())
        chosen = cls.make_settings(settings, {k: v for k, v in values.items() if k in names})
        return chosen, {k: v for k, v in values.items() if k not in names}

    @classmethod
    def make_settings(cls, settings: ServoSettings | None, values: Mapping[str, Any]) -> ServoSettings:
        """``settings`` (default: the class's defaults) with ``values`` by flat name on top, checked."""
        if settings is None:
            settings = cls.settings_type()
        elif type(settings) is not cls.settings_type:
            raise ValueError(f"settings must be a {cls.settings_type.__name__} for {cls.__name__}, got "
                             f"{type(settings).__name__}")
        return settings.replace(**values) if values else settings

    # ---------------------------------------------------------------- settings and capabilities
    @property
    def gain(self) -> float:
        """λ in 1/s (``settings.action.gain``)."""
        return self.settings.action.gain

    needs_cameras: bool = False  # a feature servo takes no camera calibration (no set_cameras)

    @property
    def needs_background(self) -> bool:
        """Whether the feature subtracts a background (its ``needs_background``): the caller gives it the
        scene without the cloth, ``servo.feature.set_background(image)``, before setting goals and at
        every reset whose scene differs. False without a feature."""
        return bool(getattr(self.feature, "needs_background", False))

    @property
    def needs_configuration(self) -> bool:
        """Whether every step needs the robot's configuration (``"configuration"`` in a dict
        observation, or ``predict_features(..., configuration=...)``): some setting reads it
        (:meth:`_configuration_reader`)."""
        return self._configuration_reader() is not None

    @property
    def needs_scene(self) -> bool:
        """Whether each episode needs ``set_scene(background_image, table_homography)``; False here."""
        return False

    def _configuration_reader(self) -> str | None:
        """The name of the setting that reads the robot's configuration (None: none does); here
        ``keep_separation`` where it is on."""
        return "keep_separation" if self.settings.action.keep_separation else None

    # ---------------------------------------------------------------- abstract / hooks
    @property
    def feature_dim(self) -> int | None:
        """Feature dimension expected by the controller (None: any)."""
        return None

    def _config_error_estimate(self, errors: np.ndarray, env_ids: np.ndarray | None, goals: np.ndarray | None = None,
                               final: np.ndarray | None = None) -> np.ndarray:
        """Estimates of the configuration error ``r - r*`` ``(B, n_dof)`` for feature errors ``s - s*``
        ``(B, D)`` (not velocities: the servo commands ``-gain`` times them); ``env_ids`` None: stateless.
        ``goals`` ``(B, D)``: the goal features the errors are taken to; ``final`` ``(B,)`` bool: the goal
        is a final one (the last of a sequence, any goal of a single or set; None: all final)."""
        raise NotImplementedError

    def _approach_estimate(self, estimate: np.ndarray, errors: np.ndarray, goals: np.ndarray, approach: np.ndarray,
                           config: np.ndarray | None) -> np.ndarray:
        """The ``r - r*`` estimates (B, n_dof) of the envs on the final approach (``approach`` True),
        given their errors, goal features and configurations. Default: unchanged."""
        return estimate

    def _before_step(self, features: np.ndarray, env_ids: np.ndarray, fresh: np.ndarray) -> None:
        """Called with the current features after the goal targets and before the estimate."""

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

    def check_images(self, images: Any, name: str = "observation") -> tuple[np.ndarray, bool]:
        """``(images (B, H, W, 3) uint8, was_single)``, refused unless uint8 channel-last RGB of the
        controller's ``image_size``."""
        batch, single = check_image_batch(images, name)
        if self.image_size is not None and tuple(batch.shape[1:3]) != self.image_size:
            h, w = self.image_size
            raise ValueError(f"{name}: this servo's dictionary was built from {h}x{w} images (height x width), "
                             f"got {batch.shape[1]}x{batch.shape[2]}; make the env with image_size=({h}, {w})")
        return batch, single

    def set_goals(
        self,
        images: Sequence[np.ndarray] | np.ndarray,
        costs: Sequence[float] | np.ndarray | None = None,
    ) -> None:
        """Set goal images (one for ``"single"``; several for ``"set"``/``"sequence"``)."""
        if isinstance(images, np.ndarray):
            batch, _ = self.check_images(images, "goal_images")
        else:
            imgs = list(images)
            if not imgs:
                raise ValueError("goal_images: no goal given")
            batch = np.concatenate([self.check_images(im, f"goal_images[{i}]")[0] for i, im in enumerate(imgs)])
        self.set_goal_features(self.extract_features(batch), costs)
        self.goal_images = batch.copy()
        self._goal_choice = top_rows_grey(batch, self.settings.schedule.set_choice_rows)

    def set_goal_features(
        self,
        features: np.ndarray,
        costs: Sequence[float] | np.ndarray | None = None,
    ) -> None:
        """Set goals directly as feature vectors ``(M, D)`` (or ``(D,)`` for one goal)."""
        g = check_float_array(features, "goal features", ndim=(1, 2), dtype=np.float32)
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
            c = check_float_array(costs, "goal costs", shape=(g.shape[0],))
        self.goal_features = np.ascontiguousarray(g)
        self.goal_images = None  # set_goals keeps the images
        self._goal_choice = None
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
                self._envs[i] = self.state_type()

    def _ensure_envs(self, n: int, episode_start: Any) -> np.ndarray:
        """Create/reset per-env states; return a bool mask of envs starting an episode."""
        fresh = np.zeros(n, dtype=bool)
        if episode_start is not None:
            es = np.asarray(episode_start).reshape(-1)
            if es.shape[0] != n:
                raise ValueError(f"episode_start: expected {n} entries, got {es.shape[0]}")
            fresh |= es.astype(bool)
        if len(self._envs) != n:
            self._envs = [self.state_type() for _ in range(n)]
            fresh[:] = True
        for i in np.flatnonzero(fresh):
            self._envs[i] = self.state_type()
        return fresh

    def episode_state(self, env_id: int = 0) -> EpisodeState:
        """The episode state of env ``env_id`` (ValueError before its first step)."""
        if not 0 <= env_id < len(self._envs):
            raise ValueError(f"no episode state for env {env_id} (call predict first)")
        return self._envs[env_id]

    def remaining_goals(self, env_id: int = 0) -> np.ndarray:
        """Indices of the goals not yet reached by env ``env_id`` (sequence mode)."""
        progress = self.episode_state(env_id).progress
        if progress.remaining is None:
            n = 0 if self.goal_features is None else self.goal_features.shape[0]
            return np.arange(n)
        return np.flatnonzero(progress.remaining)

    def active_goal(self, env_id: int = 0) -> int | None:
        """Index of the goal used at the last step of env ``env_id`` (None: not stepped yet)."""
        return self.episode_state(env_id).progress.active

    def reached_goals(self, env_id: int = 0) -> list[int]:
        """Goals removed as reached by env ``env_id``, in order."""
        return list(self.episode_state(env_id).progress.reached)

    # ---------------------------------------------------------------- goal selection
    def _goal_targets(self, features: np.ndarray, images: np.ndarray | None = None) -> np.ndarray:
        """Target features ``(B, D)`` from the goal list and mode, updating each env's progress;
        ``images``: the observations, which choose the goal of a set with ``set_choice_rows``."""
        G = self.goal_features
        if G is None:
            raise ValueError(
                "no goal: pass a dict observation with 'goal_image', or call set_goals() / "
                "set_goal_features(), or give goal_images to the constructor"
            )
        B, M = features.shape[0], G.shape[0]
        states = self._envs[:B]
        if M == 1 and self.goal_mode != "sequence":
            for st in states:
                st.progress.active = 0
            return np.broadcast_to(G[0], features.shape)
        rows = self.settings.schedule.set_choice_rows
        if self.goal_mode == "set" and rows is not None:
            if images is None or self._goal_choice is None:
                raise ValueError("set_choice_rows chooses the goal from images: give the goals with set_goals() "
                                 "and the observations to predict(), not features")
            now = top_rows_grey(images, rows)
            err = np.linalg.norm(now[:, None, :] - self._goal_choice[None, :, :], axis=-1)
        else:
            diff = features[:, None, :].astype(np.float64) - G[None, :, :]
            err = np.sqrt(np.einsum("bmd,bmd->bm", diff, diff))  # (B, M)
        idx = np.empty(B, dtype=np.intp)
        for b, st in enumerate(states):
            if self.goal_mode == "set":
                idx[b] = st.progress.active = int(np.argmin(err[b]))
            else:
                idx[b] = st.progress.choose(err[b], self.goal_costs, self.settings.schedule)
        return G[idx]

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
        s = check_float_array(features, "features", ndim=(1, 2), dtype=np.float32)
        g = check_float_array(goal_features, "goal_features", ndim=(1, 2), dtype=np.float32)
        single = s.ndim == 1
        s2, g2 = np.atleast_2d(s), np.atleast_2d(g)
        if g2.shape[0] == 1 and s2.shape[0] > 1:
            g2 = np.broadcast_to(g2, s2.shape)
        if s2.shape != g2.shape:
            raise ValueError(f"features {s.shape} and goal_features {g.shape} do not match")
        self._check_feature_array(s2, "features")
        v = self.gain * -self._config_error_estimate(s2 - g2, None, np.ascontiguousarray(g2))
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
        s = check_float_array(features, "features", ndim=(1, 2), dtype=np.float32)
        single = s.ndim == 1
        s2 = np.ascontiguousarray(np.atleast_2d(s))
        self._check_feature_array(s2, "features")
        g2 = None
        if goal_features is not None:
            g = check_float_array(goal_features, "goal_features", ndim=(1, 2), dtype=np.float32)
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

        ``observation``: a uint8 RGB image ``(H, W, 3)``, a batch ``(B, H, W, 3)``, or a dict with
        ``"image"`` and optionally ``"goal_image"`` (single or batched) and ``"configuration"`` (the
        robot's r, ``(n_dof,)`` or ``(B, n_dof)``; needed by ``keep_separation``). ``state`` is ignored
        (episode state is kept per batch index and reset where ``episode_start`` is true);
        the controller is deterministic.
        """
        check_bool("deterministic", deterministic)
        goal_imgs = configuration = None
        if isinstance(observation, Mapping):
            if "image" not in observation:
                raise ValueError(f"dict observation needs an 'image' key, got keys {sorted(observation)}")
            images, single = self.check_images(observation["image"], "observation['image']")
            if observation.get("goal_image") is not None:
                goal_imgs, _ = self.check_images(observation["goal_image"], "observation['goal_image']")
                if goal_imgs.shape[0] != images.shape[0]:
                    raise ValueError(
                        f"goal_image batch {goal_imgs.shape[0]} does not match image batch {images.shape[0]}"
                    )
            configuration = observation.get("configuration")
        else:
            images, single = self.check_images(observation)
        config = self._configuration(configuration, images.shape[0])
        feats = self.extract_features(images)
        fresh = self._ensure_envs(images.shape[0], episode_start)
        goals = self._obs_goal_features(goal_imgs) if goal_imgs is not None else None
        act = self._step(feats, goals, fresh, config, images)
        return (act[0] if single else act), None

    def _configuration(self, configuration: Any, batch: int) -> np.ndarray | None:
        """The robot configurations ``(B, n_dof)`` given with an observation, checked (None if not
        given and not needed)."""
        if configuration is None:
            what = self._configuration_reader()
            if what is not None:
                raise ValueError(f"{what} needs the robot's configuration: pass a dict observation with "
                                 f"'configuration' (the grippers' positions, {self.n_dof} values per env) or "
                                 "predict_features(..., configuration=...)")
            return None
        r = check_float_array(configuration, "configuration", ndim=(1, 2))
        r = np.atleast_2d(r)
        if r.shape != (batch, self.n_dof):
            raise ValueError(f"configuration: expected shape ({self.n_dof},) or ({batch}, {self.n_dof}), "
                             f"got {np.shape(configuration)}")
        return r

    # ---------------------------------------------------------------- the step
    def _step(self, feats: np.ndarray, goals: np.ndarray | None, fresh: np.ndarray,
              config: np.ndarray | None = None, images: np.ndarray | None = None) -> np.ndarray:
        """One control step of every env, the four stages of the class doc; ``goals``: the observations' own
        goal features (None: the goal list), ``fresh``: the envs starting an episode, ``config``: the robots'
        configurations, ``images``: the observations the features come from (None: features only)."""
        env_ids = np.arange(feats.shape[0])
        targets = self._goal_stage(feats, goals, images)
        self._before_step(feats, env_ids, fresh)
        estimate = self._estimate_stage(feats - targets.goals, targets, env_ids, config)
        velocity = self._hold_stage(estimate, targets)
        act = self._shape_stage(velocity, targets, config)
        self._after_step(feats, act, env_ids)
        for st in self._envs[:feats.shape[0]]:
            st.steps += 1
        return act

    def _goal_stage(self, feats: np.ndarray, goals: np.ndarray | None, images: np.ndarray | None) -> StepTargets:
        """Stage 1, goal targets: each env's target ``s*`` (the observations' own goal features
        ``goals``, else :meth:`_goal_targets` from the goal list, which updates each env's progress) and,
        on a sequence, whether the target is its last goal, the last goal left and on its final approach
        (:meth:`how_policy.goal_schedule.GoalProgress.approaching`, once a step on the last goal left)."""
        B = feats.shape[0]
        states = self._envs[:B]
        from_list = goals is None
        if from_list:
            goals = self._goal_targets(feats, images)
        else:
            for st in states:
                st.progress.active = 0
        targets = StepTargets(goals, from_list, np.ones(B, bool), np.zeros(B, bool), np.zeros(B, bool))
        if from_list and self.goal_mode == "sequence":
            last = self.goal_features.shape[0] - 1
            targets.final = np.array([st.progress.active == last for st in states])
            targets.last_left = np.array([st.progress.on_last_goal() for st in states], bool)
            targets.approach = np.array([targets.last_left[b] and st.progress.approaching(self.settings.approach)
                                         for b, st in enumerate(states)], bool)
        return targets

    def _estimate_stage(self, errors: np.ndarray, targets: StepTargets, env_ids: np.ndarray,
                        config: np.ndarray | None) -> np.ndarray:
        """Stage 2, estimate: the estimates of ``r - r*`` ``(B, n_dof)`` from the feature errors
        ``s - s*`` (:meth:`_config_error_estimate`), those of the envs on the final approach replaced by
        :meth:`_approach_estimate`."""
        estimate = self._config_error_estimate(errors, env_ids, targets.goals, targets.final)
        if targets.approach.any():
            estimate = self._approach_estimate(estimate, errors, targets.goals, targets.approach, config)
        return estimate

    def _hold_stage(self, estimate: np.ndarray, targets: StepTargets) -> np.ndarray:
        """Stage 3, hold: the velocities ``v = -gain * estimate``; with targets from the goal list, an env
        starts holding still where :meth:`_holds` says so and then commands zero for the rest of the
        episode, and each env's speed ``|v|`` is recorded for the stall rule."""
        velocity = -self.gain * estimate
        if targets.from_list:
            for b, st in enumerate(self._envs[:velocity.shape[0]]):
                st.holding = st.holding or self._holds(st, targets.last_left[b], targets.approach[b])
                if st.holding:
                    velocity[b] = 0.0
                st.progress.speeds.append(float(np.linalg.norm(velocity[b])))
        return velocity

    def _holds(self, st: EpisodeState, last_left: bool, approach: bool) -> bool:
        """Whether an env starts holding still: converged on the last goal left (``hold_converged``) or
        its error rose on the final approach (``approach_rise``)."""
        if not last_left:
            return False
        converged = self.settings.schedule.hold_converged and st.progress.converged(self.settings.schedule)
        return converged or (approach and st.progress.rose(self.settings.approach))

    def _shape_stage(self, velocity: np.ndarray, targets: StepTargets, config: np.ndarray | None) -> np.ndarray:
        """Stage 4, shape: the actions for the velocities by :func:`how_policy.shaping.shape_actions`, with
        ``saturation``, the held edge (``keep_separation``: each env's grippers kept at their first-step
        distance, :meth:`_held_edge`) and the speed cap (``approach_speed`` on the final approach)."""
        held_edge = self._held_edge(config) if self.settings.action.keep_separation else None
        cap = np.where(targets.approach, self.settings.approach.approach_speed, 1.0)
        return shape_actions(velocity, self.control_rate, self.max_step, self.settings.action.saturation,
                             held_edge=held_edge, cap=cap)

    def _held_edge(self, config: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(positions, separations, skip)`` for :func:`how_policy.shaping.keep_distance`: the grippers now,
        each env's distance at its first step (recorded then) and the envs holding still (left alone)."""
        states = self._envs[:config.shape[0]]
        for b, st in enumerate(states):
            if st.separation is None:
                p = config[b].reshape(2, 3)
                st.separation = float(np.linalg.norm(p[0] - p[1]))
        return config, np.array([st.separation for st in states]), np.array([st.holding for st in states])

    def displacement(self, actions: np.ndarray) -> np.ndarray:
        """The displacement (configuration units) an env executes for ``actions``."""
        return np.asarray(actions, dtype=np.float64) * np.asarray(self.max_step, dtype=np.float64)

"""The adapters: ``how_policy`` servos run from the observations of a cloth_envs env.

The servos know images, goals and the robot's configuration, not the env. An adapter reads
everything a servo needs from the observation of an env made with ``episode_context=True``
(:mod:`cloth_envs.observations`: the robot's configuration, the episode's background, goal images
and costs, table homography and camera projections), so that SB3's ``evaluate_policy`` on a plain
env, a ``DummyVecEnv`` or :class:`cloth_envs.sb3_vec.ClothSB3VecEnv` runs the same controller as
:func:`cloth_eval.episodes.evaluate`, and no adapter holds an env.

An adapter has SB3's ``predict(observation, state, episode_start, deterministic)``: a single
observation or a batch of N envs' observations, one servo per env index (built by the adapter's
``make_servo``; ``adapter.servos``, ``adapter.servo`` is env 0's). Env i's servo starts an episode
where ``episode_start[i]`` is true, at its first observation, and where the episode context
differs from the one it started with (a new episode without ``episode_start``). At the start it
gets what it declares it needs (its four capabilities, always-defined booleans):
``needs_background`` (``feature.set_background(context background)``, before the goals),
``needs_scene`` (``set_scene(background, table_homography)``) and ``needs_cameras``
(``set_cameras(projections)``); with ``needs_configuration`` every step's observation carries the
robot's ``configuration``.

:class:`GoalListServo` adapts the servos that follow the env's goal list (``how``, ``interaction``,
``broyden``); :class:`HandMeetingAdapter` adapts :class:`how_policy.meeting.HandMeetingServo`
(``meet``).
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

import numpy as np

from cloth_envs.observations import CONTEXT_KEYS, CONTEXT_PREFIX

__all__ = ["MEETING_CAMERAS", "ContextServo", "GoalListServo", "HandMeetingAdapter", "check_env_fits",
           "require_context"]

MEETING_CAMERAS = ("main", "top")  # the two views the hand-meeting servo triangulates from
_EPISODE_KEYS = tuple(k for k in CONTEXT_KEYS if k.startswith(CONTEXT_PREFIX))  # fixed for an episode


def env_camera(env: Any) -> tuple[str, list[int]]:
    """What a dictionary servo reads in ``env``: its camera (the observation's cameras joined by ``"+"``
    where the env was made with several, whose views the servo reads side by side) and that image's
    (height, width)."""
    cloth = env.unwrapped
    layout = cloth.observation_layout
    h, w = cloth.image_shape
    if layout.keyed and len(layout.cameras) > 1:
        return "+".join(layout.cameras), [h, w * len(layout.cameras)]
    return (layout.cameras[0] if layout.keyed else cloth.sim.config.camera), [h, w]


def check_env_fits(built_for: Mapping[str, Any] | None, env: Any) -> None:
    """ValueError unless ``env`` renders with the camera(s) and image size a dictionary was built from
    (``built_for``: its meta's ``observation``; None: not recorded, nothing to check). Visuals and
    material may differ: they are the conditions a servo is evaluated under."""
    if built_for is None or env is None:
        return
    camera, size = env_camera(env)
    here = {"camera": camera, "image_size": size}
    there = {k: built_for.get(k) for k in here}
    if here != there:
        raise ValueError(f"the dictionary was built from demonstrations with camera={there['camera']!r} and "
                         f"image_size={tuple(there['image_size'])}, this env has camera={here['camera']!r} and "
                         f"image_size={tuple(here['image_size'])}; make the env with the dictionary's settings "
                         "(a camera joined by '+': gym.make(..., camera=first, cameras=(each camera)))")


def require_context(method: str, keys: Any) -> None:
    """ValueError unless ``keys`` (an observation's or an observation space's) hold the episode context."""
    missing = [k for k in CONTEXT_KEYS if k not in (keys or ())]
    if missing:
        raise ValueError(f"method {method!r} reads the episode context from the observation (missing {missing}): "
                         "make the env with episode_context=True (the env_kwargs of servo_for and of "
                         "cloth_eval.policies.get_spec(method).env_kwargs() have it)")


class ContextServo:
    """One servo per env index, each started from its own observation's episode context (module doc).

    :param make_servo: builds one env's servo (a :class:`how_policy.servo.ServoPolicyBase` or
        :class:`how_policy.meeting.HandMeetingServo`).
    :param method: the registry method, for error messages.
    :param views: the cameras whose views the servo reads side by side (None: the observation's one
        camera).
    """

    def __init__(self, make_servo: Callable[[], Any], method: str, views: tuple[str, ...] | None = None) -> None:
        self._make_servo = make_servo
        self.method = method
        self.views = views
        self.servos: list[Any] = [make_servo()]
        self._started: list[dict[str, np.ndarray] | None] = [None]

    @property
    def servo(self) -> Any:
        """Env 0's servo (its settings, goals and episode state)."""
        return self.servos[0]

    def _begin(self, servo: Any, observation: Mapping[str, np.ndarray]) -> None:
        """Give ``servo`` the episode's context from its first ``observation``."""
        raise NotImplementedError

    def _view(self, servo: Any, observation: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """What ``servo`` reads of one env's ``observation`` at each step."""
        raise NotImplementedError

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        """SB3's ``predict``: actions ``(n_dof,)`` for one observation or ``(N, n_dof)`` for N envs, and None."""
        if not isinstance(observation, Mapping):
            raise ValueError(f"method {self.method!r} reads a Dict observation with the episode context, got "
                             f"{type(observation).__name__}: make the env with episode_context=True")
        require_context(self.method, observation)
        config = np.asarray(observation["configuration"])
        single = config.ndim == 1
        batch = {k: np.asarray(v)[None] if single else np.asarray(v) for k, v in observation.items()}
        n = batch["configuration"].shape[0]
        starts = np.zeros(n, bool)
        if episode_start is not None:
            starts = np.asarray(episode_start, bool).reshape(-1)
            if starts.shape[0] != n:
                raise ValueError(f"episode_start: expected {n} entries (one per env), got {starts.shape[0]}")
        while len(self.servos) < n:
            self.servos.append(self._make_servo())
            self._started.append(None)
        actions = []
        for i in range(n):
            one = {k: v[i] for k, v in batch.items()}
            servo, started = self.servos[i], self._started[i]
            start = bool(starts[i]) or started is None or not all(np.array_equal(started[k], one[k])
                                                                  for k in _EPISODE_KEYS)
            if start:
                self._begin(servo, one)
                self._started[i] = {k: one[k].copy() for k in _EPISODE_KEYS}
            action, _ = servo.predict(self._view(servo, one), None, np.array([start]), deterministic)
            actions.append(action)
        act = np.stack(actions)
        return (act[0] if single else act), None


class GoalListServo(ContextServo):
    """A ``how_policy`` servo that follows the env's goal list.

    In ``set`` and ``sequence`` mode the servo gets every goal image of the episode (and the goal
    costs, for a sequence) from the context and chooses the goal from the image itself; the
    observation's ``goal_image`` (the env's current goal, which would reveal the hidden choice) is
    not read. In ``single`` mode the observation's ``goal_image`` is the goal (``obs_mode="rgb_goal"``).
    With ``views`` (a dictionary of several cameras) every image the servo gets (the observation, the
    goals, the background) is those cameras' views side by side, from the observation's and the
    context's per-camera entries.
    A servo with ``needs_background`` (``segmentation="mog2"``) gets the context's background before any
    goal image is seen; with ``needs_scene`` (``pose_words``) the background and table homography; with
    ``needs_configuration`` (``keep_separation``, ``pose_words``) the robot's configuration at every
    step (the proprioception a real robot reports, not the cloth's state).
    """

    def _joined(self, observation: Mapping[str, np.ndarray], name: str, context: bool = False) -> np.ndarray:
        """Entry ``name`` of the observation (``context``: of the episode context), with ``views`` the
        cameras' entries side by side (their last two image axes: width, channels)."""
        if self.views is None:
            return observation[(CONTEXT_PREFIX if context else "") + name]
        keys = [f"{CONTEXT_PREFIX if context else ''}{c}/{name}" for c in self.views]
        missing = [k for k in keys if k not in observation]
        if missing:
            raise ValueError(f"method {self.method!r} reads the views of cameras {list(self.views)} (its "
                             f"dictionary's), the observation lacks {missing}: make the env with cameras={self.views}")
        return np.concatenate([observation[k] for k in keys], axis=-2)

    def _begin(self, servo: Any, observation: Mapping[str, np.ndarray]) -> None:
        background = self._joined(observation, "background_image", context=True)
        if servo.needs_background:
            servo.feature.set_background(background)
            servo.reset()  # goal features cached under the previous background are stale
        if servo.needs_scene:
            servo.set_scene(background, observation[CONTEXT_PREFIX + "table_homography"])
        if servo.goal_mode != "single":
            m = int(observation[CONTEXT_PREFIX + "goal_count"][0])
            costs = observation[CONTEXT_PREFIX + "goal_costs"][:m] if servo.goal_mode == "sequence" else None
            servo.set_goals(list(self._joined(observation, "goal_images", context=True)[:m]), costs)

    def _view(self, servo: Any, observation: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        view = {"image": self._joined(observation, "image")}
        if servo.goal_mode == "single":
            if ("goal_image" if self.views is None else f"{self.views[0]}/goal_image") not in observation:
                raise ValueError(f"method {self.method!r} with goal_mode='single' reads the observation's "
                                 "'goal_image': make the env with obs_mode='rgb_goal'")
            view["goal_image"] = self._joined(observation, "goal_image")
        if servo.needs_configuration:
            view["configuration"] = observation["configuration"]
        return view


class HandMeetingAdapter(ContextServo):
    """A :class:`how_policy.meeting.HandMeetingServo`: with ``needs_cameras``, at each episode's start it
    gets the projection matrices of cameras :data:`MEETING_CAMERAS` from the context (jitter
    included), and with ``needs_configuration`` the robot's configuration at every step
    (proprioception, not the cloth's or the person's state)."""

    def _begin(self, servo: Any, observation: Mapping[str, np.ndarray]) -> None:
        if servo.needs_cameras:
            keys = [f"{CONTEXT_PREFIX}{c}/projection" for c in MEETING_CAMERAS]
            missing = [c for c, k in zip(MEETING_CAMERAS, keys) if k not in observation]
            if missing:
                raise ValueError(f"method 'meet' needs the calibration of cameras {list(MEETING_CAMERAS)}, missing "
                                 f"{missing}: make the env with cameras={MEETING_CAMERAS}")
            servo.set_cameras([observation[k] for k in keys])

    def _view(self, servo: Any, observation: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        view = {k: v for k, v in observation.items() if not k.startswith(CONTEXT_PREFIX) and k != "configuration"}
        if servo.needs_configuration:
            view["configuration"] = observation["configuration"]
        return view

"""The adapters: a ``how_policy`` servo bound to a cloth_envs env.

The servos know images, goals and the robot's configuration, not the env; an adapter gives a servo
what it declares it needs, from the reset info and the env of the episode. Every servo declares
four capabilities (always-defined booleans): ``needs_background`` (its feature subtracts a
background scene: ``feature.set_background(image)`` before the goals), ``needs_scene``
(``set_scene(background, homography)`` at each reset), ``needs_configuration`` (``"configuration"``
in every observation) and ``needs_cameras`` (``set_cameras(projections)`` at each reset).

:class:`GoalListServo` adapts the servos that follow the env's goal list (``how``, ``interaction``,
``broyden``); :class:`HandMeetingAdapter` adapts :class:`how_policy.meeting.HandMeetingServo`
(``meet``). The adapters forward nothing else: the servo's own attributes (``gain``,
``settings``, ``remaining_goals``, ...) are read from ``adapter.servo``.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

__all__ = ["MEETING_CAMERAS", "GoalListServo", "HandMeetingAdapter", "check_env_fits", "robot_configuration"]

MEETING_CAMERAS = ("main", "top")  # the two views the hand-meeting servo triangulates from


def robot_configuration(env: Any) -> np.ndarray:
    """The robot's own gripper positions r, flat float64: the proprioception a real robot reports."""
    return np.asarray(env.unwrapped.robot_gripper_positions(), np.float64).ravel()


def check_env_fits(built_for: Mapping[str, Any] | None, env: Any) -> None:
    """ValueError unless ``env`` renders with the camera and image size a dictionary was built from
    (``built_for``: its meta's ``observation``; None: not recorded, nothing to check). Visuals and
    material may differ: they are the conditions a servo is evaluated under."""
    if built_for is None or env is None:
        return
    cloth = env.unwrapped
    here = {"camera": cloth.sim.config.camera, "image_size": list(cloth.image_shape)}
    there = {k: built_for.get(k) for k in here}
    if here != there:
        raise ValueError(f"the dictionary was built from demonstrations with camera={there['camera']!r} and "
                         f"image_size={tuple(there['image_size'])}, this env has camera={here['camera']!r} and "
                         f"image_size={tuple(here['image_size'])}; make the env with the dictionary's settings")


class GoalListServo:
    """A ``how_policy`` servo that follows the env's goal list.

    At each reset (``start_episode``), in ``set`` and ``sequence`` mode, the servo gets every goal
    image of the episode (and the goal costs, for a sequence) and chooses the goal from the image
    itself; the observation's ``goal_image`` (the env's current goal, which would reveal the
    hidden choice) is then dropped. In ``single`` mode, or without ``start_episode`` (SB3's
    ``evaluate_policy`` on a VecEnv), the observation's goal image is the goal.

    A servo with ``needs_background`` (a background-subtraction feature, ``segmentation="mog2"``)
    first gets the reset info's ``background_image`` (the episode's scene without the cloth) into
    its feature, before any goal image is seen. Without ``start_episode`` (SB3's
    ``evaluate_policy``), at every ``episode_start`` the feature takes
    ``env.unwrapped.background_image`` of the env the servo was built for, which is right when that
    env is the one stepped (a one-env ``DummyVecEnv``) or the visuals are not randomized (the
    background then is the same in every episode).

    A servo with ``needs_scene`` (``pose_words``) gets the episode's scene at each reset (the reset
    info's ``background_image`` and ``table_homography``,
    :meth:`how_policy.policy.DictionaryServoPolicy.set_scene`).

    A servo with ``needs_configuration`` (``keep_separation`` or ``pose_words``) gets the robot's own
    configuration r with every observation (``"configuration"``, from
    ``env.unwrapped.robot_gripper_positions()`` of the env of the episode, or of the env it was
    built for without ``start_episode``: the proprioception a real robot reports, not the cloth's
    state).

    :param servo: a :class:`how_policy.servo.ServoPolicyBase` (its attributes: ``adapter.servo``).
    :param env: the env it was built for (None: the configuration and background come only from
        ``start_episode``'s env).
    :param built_for: the dictionary's observation settings (None: not recorded).
    """

    def __init__(self, servo: Any, env: Any = None, built_for: Mapping[str, Any] | None = None) -> None:
        self.servo = servo
        self.built_for = built_for
        self.own_goals = False
        self.env = env
        self._background_from_env = True

    def start_episode(self, env: Any, seed: int, info: Mapping[str, Any]) -> None:
        check_env_fits(self.built_for, env)
        self.env = env  # the configuration and background come from the env this episode runs in
        mode = info.get("goal_mode", "single")
        self.own_goals = mode != "single"
        self._background_from_env = False
        if self.servo.needs_background:
            if "background_image" not in info:
                raise ValueError("the servo's feature subtracts a background (segmentation='mog2') but the reset "
                                 "info has no 'background_image'; use a cloth_envs env or a 'gmm' dictionary")
            self.servo.feature.set_background(info["background_image"])
            self.servo.reset()  # goal features cached under the previous background are stale
        if self.servo.needs_scene:
            if "background_image" not in info or "table_homography" not in info:
                raise ValueError("pose_words needs the reset info's 'background_image' and 'table_homography' "
                                 "(a cloth_envs env); pass pose_words=None")
            self.servo.set_scene(info["background_image"], info["table_homography"])
        if self.own_goals:
            self.servo.set_goals(list(info["goal_images"]), info["goal_costs"] if mode == "sequence" else None)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if (self._background_from_env and self.servo.needs_background and self.env is not None
                and episode_start is not None and np.any(episode_start)):
            background = getattr(self.env.unwrapped, "background_image", None)
            if background is not None:
                self.servo.feature.set_background(background)
        if self.own_goals and isinstance(observation, Mapping):
            observation = {"image": observation["image"]}
        if self.servo.needs_configuration:
            if self.env is None:
                raise ValueError("keep_separation and pose_words need the robot's configuration: build the servo "
                                 "with its env (make_policy(method, env, ...))")
            if not isinstance(observation, Mapping):
                observation = {"image": observation}
            observation = {**observation, "configuration": robot_configuration(self.env)}
        return self.servo.predict(observation, state, episode_start, deterministic)


class HandMeetingAdapter:
    """A :class:`how_policy.meeting.HandMeetingServo` bound to a cloth_envs env: with
    ``needs_cameras``, at each reset it gets the two cameras' projection matrices from the reset
    info's ``cameras`` (intrinsics and ``world_to_camera``, jitter included), and with
    ``needs_configuration``, with every observation the robot's own configuration
    (``env.unwrapped.robot_gripper_positions()``: proprioception, not the cloth's or the person's state).

    :param servo: the servo (its attributes: ``adapter.servo``).
    :param env: the env it was built for (the configuration's source until ``start_episode``).
    """

    def __init__(self, servo: Any, env: Any) -> None:
        self.servo = servo
        self.env = env

    def start_episode(self, env: Any, seed: int, info: Mapping[str, Any]) -> None:
        self.env = env
        if self.servo.needs_cameras:
            cameras = info.get("cameras", {})
            missing = [c for c in MEETING_CAMERAS if c not in cameras]
            if missing:
                raise ValueError(f"method 'meet' needs the reset info's calibration of cameras "
                                 f"{list(MEETING_CAMERAS)}, missing {missing}: make the env with "
                                 f"cameras={MEETING_CAMERAS}")
            self.servo.set_cameras([np.asarray(cameras[c]["intrinsics"])
                                    @ np.asarray(cameras[c]["world_to_camera"])[:3] for c in MEETING_CAMERAS])

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if not isinstance(observation, Mapping):
            raise ValueError(f"method 'meet' reads the observation of cameras={MEETING_CAMERAS} (a dict), got "
                             f"{type(observation).__name__}")
        if self.servo.needs_configuration:
            observation = {**observation, "configuration": robot_configuration(self.env)}
        return self.servo.predict(observation, state, episode_start, deterministic)

"""The base of the human-in-the-loop tasks: a scripted person holds part of the cloth and moves it."""

from __future__ import annotations

from dataclasses import replace
from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import EzPickle

from cloth_envs.env import ClothEnv
from cloth_envs.human import HumanPolicy, HumanState, Intention, ScriptedHuman
from cloth_envs.scene import SimConfig, human_hand
from cloth_envs.validation import check_interval, check_positive


class HumanClothEnv(ClothEnv):
    """Base of the human-in-the-loop tasks: a person holds part of the cloth and moves it.

    The task names the keypoints the person holds (``human_keypoints``, one hand each) and the side
    the person stands on (``human_side``: the direction, on the table, the forearms point to), and
    gives the person's possible intentions (:meth:`_intentions`). The hands are mocap grippers with
    a visible palm, fingers and forearm (:func:`cloth_envs.scene.human_hand`); ``rgb``
    observations show them, and only ``obs_mode="state"`` contains their positions (the first
    entries of the state vector are every gripper: the robot's, then the hands). Goal images are
    not settled by default here (``default_goal_settle = 0``; ``goal_settle`` sets it).

    Its own keywords (the others: :class:`~cloth_envs.env.ClothEnv`):

    :param human: ``None`` for the task's :class:`~cloth_envs.human.ScriptedHuman`, or a callable
        ``human(t, state, rng) -> (n_hands, 3)`` hand targets (see :mod:`cloth_envs.human`); its
        output must be finite, of that shape and inside the workspace, or ``step`` raises.
    :param human_speed: pace multiplier of the scripted human (2: twice as fast).
    :param human_noise: tremor multiplier of the scripted human (0: none).
    :param human_amplitude: how far the scripted human moves, a multiplier of their drawn amplitude.
    :param human_tug: how hard the scripted human pulls: a multiplier of their hands' motion toward
        themselves.
    :param human_pause: the chance that the scripted human pauses before each move (None: the task's own).
    :param human_switch: the chance that the scripted human changes their mind part-way (None: the
        task's own; tasks with one intention never do).
    :param human_hand_size: the size of the person's hands, a multiple of the default hand's: how much
        of the cloth they cover in the image (their geoms are visual only; the motion and the physics
        stay those of the seed).
    """

    human_keypoints: ClassVar[tuple[str, ...]] = ()
    human_side: ClassVar[tuple[float, float]] = (0.0, 1.0)
    intentions: ClassVar[tuple[Intention, ...]] = ()  # what the person may do (hand offsets)
    _episode_state_attrs = ClothEnv._episode_state_attrs + ("_human_rng", "_human_start", "_human_episode")
    default_goal_settle: ClassVar[float] = 0.0  # unsettled, as in the human tasks' published figures

    def __init__(self, human: HumanPolicy | None = None, human_speed: float = 1.0, human_noise: float = 1.0,
                 human_amplitude: float = 1.0, human_tug: float = 1.0, human_pause: float | None = None,
                 human_switch: float | None = None, human_hand_size: float = 1.0, **kwargs: Any) -> None:
        self.human_hand_size = check_positive("human_hand_size", human_hand_size)  # read by _sim_config
        if human is not None and not callable(human):
            raise TypeError(f"human must be None or a callable (t, state, rng) -> targets, got {type(human).__name__}")
        options = dict(self._human_options())
        for name, value, key in (("human_pause", human_pause, "pause_probability"),
                                 ("human_switch", human_switch, "switch_probability")):
            if value is not None:
                options[key] = check_interval(name, value, 0.0, 1.0)
        super().__init__(**kwargs)
        EzPickle.__init__(self, human=human, human_speed=human_speed, human_noise=human_noise,
                          human_amplitude=human_amplitude, human_tug=human_tug, human_pause=human_pause,
                          human_switch=human_switch, human_hand_size=human_hand_size, **kwargs)
        ws = self.sim.workspace
        self.scripted_human = ScriptedHuman(self.intentions, self.dt, human_speed, human_noise,
                                            clip=(ws.low, ws.high), amplitude_scale=human_amplitude, tug=human_tug,
                                            pull_direction=self.human_side, **options)
        self.human: HumanPolicy = human if human is not None else self.scripted_human
        self._human_rng = np.random.default_rng(0)
        self._human_start = np.zeros((len(self.human_keypoints), 3))

    @property
    def _human_episode(self) -> dict:
        """The scripted human's draws of this episode (part of :meth:`get_state`)."""
        return self.scripted_human.episode_state()

    @_human_episode.setter
    def _human_episode(self, state: dict) -> None:
        self.scripted_human.restore(state)

    @property
    def human_names(self) -> list[str]:
        return [f"human{k}" for k in range(len(self.human_keypoints))]

    def _sim_config(self, config: SimConfig) -> SimConfig:
        hands = tuple(human_hand(name, self.human_side, self.human_hand_size) for name in self.human_names)
        return replace(config, grippers=tuple(config.grippers) + hands)

    def _human_options(self) -> dict[str, Any]:
        """Extra :class:`ScriptedHuman` settings of the task (pace, pauses, ...)."""
        return {}

    def human_positions(self) -> np.ndarray:
        """(n_hands, 3) positions of the person's hands (privileged)."""
        return self.sim.gripper_positions()[self._other_idx]

    def next_human_positions(self) -> np.ndarray:
        """(n_hands, 3) where the hands will be after the coming step (privileged): the scripted
        human's next targets, or where a user's human callable holds them now."""
        if self.human is self.scripted_human:
            return self.scripted_human.targets(self.elapsed_steps)
        return self.human_positions()

    def expert_waypoints(self) -> list[np.ndarray]:
        return []

    def _hold_in_air(self, robot_keypoints: tuple[str, ...], height: float, spread: float = 1.0,
                     settle_time: float = 0.3) -> np.ndarray:
        """Hold the cloth flat at ``height`` (randomly offset by ``position_noise``), its size scaled
        by ``spread``: the robot takes ``robot_keypoints``, the person ``human_keypoints``; then the
        cloth settles into its hanging shape. Returns the flat layout it started from."""
        sim = self.sim
        center = self.np_random.uniform(-self.position_noise, self.position_noise, 2)
        flat = sim.flat_configuration(center, 0.0, height=height)
        flat[:, :2] = center + (flat[:, :2] - center) * spread
        sim.set_particle_positions(flat)
        self._hold(robot_keypoints)
        self._grasp_human()
        sim.settle(sim.substeps(settle_time))
        return flat

    def _grasp_human(self) -> None:
        """The hands take hold of ``human_keypoints`` and the person's behaviour is drawn."""
        for name, key in zip(self.human_names, self.human_keypoints):
            self.sim.grasp(name, key)
        self._human_start = self.human_positions()
        self._human_rng = np.random.default_rng(self.np_random.integers(2**63))
        self.scripted_human.reset(self._human_rng, self._human_start)

    def _other_gripper_targets(self) -> np.ndarray:
        state = HumanState(step=self.elapsed_steps, time=self.elapsed_steps * self.dt, dt=self.dt,
                           hand_positions=self.human_positions(), start_positions=self._human_start.copy())
        targets = self.human(self.elapsed_steps, state, self._human_rng)
        return self._check_human_targets(targets)

    def _check_human_targets(self, targets: Any) -> np.ndarray:
        shape = (len(self.human_keypoints), 3)
        where = f"the human callable's targets at step {self.elapsed_steps}"
        try:
            arr = np.asarray(targets, dtype=np.float64)
        except (TypeError, ValueError) as err:
            raise ValueError(f"{where} must be a numeric array of shape {shape}, got {type(targets).__name__}") from err
        if arr.shape != shape:
            raise ValueError(f"{where} must have shape {shape} (hands x xyz), got {arr.shape}")
        if not np.isfinite(arr).all():
            raise ValueError(f"{where} contain NaN or inf: {arr.tolist()}")
        ws = self.sim.workspace
        if (arr < np.asarray(ws.low) - 1e-9).any() or (arr > np.asarray(ws.high) + 1e-9).any():
            raise ValueError(f"{where} {np.round(arr, 4).tolist()} leave the workspace box "
                             f"low={ws.low} high={ws.high} (metres)")
        return arr

"""Every method by name: the policy registry.

    from cloth_eval.policies import make_policy, POLICIES
    policy = make_policy("how", env, dictionary="fold.npz", gain=2)
    policy = make_policy("ppo", env, model="outputs/rl/ppo/ClothFold-v0/seed0")

Each :class:`PolicySpec` says what the method reads (``obs_mode``: ``"rgb_goal"`` for the
servos, ``"rgb"`` (or the trained model's own settings) for the RL baselines, ``None`` for the
privileged or blind references, which accept any observation), which parameters it takes and
whether it is vision-only. :func:`cloth_eval.episodes.evaluate` makes the env each method needs.

Every policy has SB3's ``predict``; the servos and RL models also work with SB3's
``evaluate_policy`` on a VecEnv (the servo then uses the observation's goal image, i.e. the
``single`` goal mode).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from how_policy.settings import BroydenSettings, HowSettings, InteractionSettings, MeetingSettings, SettingGroups


# --------------------------------------------------------------------------------------------
# reference policies
# --------------------------------------------------------------------------------------------
class SmoothNoise:
    """Seeded smooth random motion: a stationary AR(1) (discretised Ornstein-Uhlenbeck) process.

    ``x_t = a x_{t-1} + sqrt(1 - a²) σ ε_t`` with ``a = exp(-1/τ)``, ``ε_t ~ N(0, I)``, and
    ``x_0 ~ N(0, σ² I)``: every step has standard deviation ``σ`` and the correlation decays over
    ``τ`` steps, so the grippers drift smoothly instead of jittering.
    """

    def __init__(self, dim: int, std: float, tau: float, rng: np.random.Generator) -> None:
        if std < 0 or tau <= 0:
            raise ValueError(f"need std >= 0 and tau > 0, got std={std}, tau={tau}")
        self.dim, self.std, self.tau, self.rng = int(dim), float(std), float(tau), rng
        self.a = float(np.exp(-1.0 / self.tau))
        self.x: np.ndarray | None = None

    def reset(self) -> None:
        self.x = None

    def sample(self) -> np.ndarray:
        eps = self.rng.standard_normal(self.dim)
        if self.x is None:
            self.x = self.std * eps
        else:
            self.x = self.a * self.x + np.sqrt(1.0 - self.a**2) * self.std * eps
        return self.x.copy()


class RandomPolicy:
    """I.i.d. uniform actions in [-1, 1]^6 (or, ``smooth``, the AR(1) motion of the data
    collection), seeded per episode from the episode seed."""

    def __init__(self, smooth: bool = False, std: float = 0.6, tau: float = 10.0) -> None:
        self.smooth, self.std, self.tau = smooth, std, tau
        self.rng = np.random.default_rng(0)
        self.noise: SmoothNoise | None = None

    def start_episode(self, env: Any, seed: int, info: Mapping[str, Any] | None = None) -> None:
        self.rng = np.random.default_rng([int(seed), 7])
        self.noise = SmoothNoise(6, self.std, self.tau, self.rng) if self.smooth else None

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if self.noise is not None:
            return np.clip(self.noise.sample(), -1, 1).astype(np.float32), None
        return self.rng.uniform(-1.0, 1.0, 6).astype(np.float32), None


class ZeroPolicy:
    """Holds still."""

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        return np.zeros(6, np.float32), None


class ExpertPolicy:
    """The privileged scripted expert of :mod:`cloth_envs.experts` behind the predict interface."""

    def start_episode(self, env: Any, seed: int, info: Mapping[str, Any] | None = None) -> None:
        from cloth_envs.experts import ScriptedExpert

        self.expert = ScriptedExpert(env)
        self.expert.reset()

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if not hasattr(self, "expert"):
            raise RuntimeError("ExpertPolicy.predict before start_episode(env, seed, info): the expert reads the env")
        return self.expert.act(), None


# --------------------------------------------------------------------------------------------
# servos
# --------------------------------------------------------------------------------------------
def robot_configuration(env: Any) -> np.ndarray:
    """The robot's own gripper positions r, flat float64: the proprioception a real robot reports."""
    return np.asarray(env.unwrapped.robot_gripper_positions(), np.float64).ravel()


class GoalListServo:
    """A ``how_policy`` servo that follows the env's goal list.

    At each reset (``start_episode``), in ``set`` and ``sequence`` mode, the servo gets every goal
    image of the episode (and the goal costs, for a sequence) and chooses the goal from the image
    itself; the observation's ``goal_image`` (the env's current goal, which would reveal the
    hidden choice) is then dropped. In ``single`` mode, or without ``start_episode`` (SB3's
    ``evaluate_policy`` on a VecEnv), the observation's goal image is the goal.

    A background-subtraction feature (``segmentation="mog2"``) first gets the reset info's
    ``background_image`` (the episode's scene without the cloth), before any goal image is seen.
    Without ``start_episode`` (SB3's ``evaluate_policy``), at every ``episode_start`` the feature
    takes ``env.unwrapped.background_image`` of the env the servo was built for, which is right when
    that env is the one stepped (a one-env ``DummyVecEnv``) or the visuals are not randomized (the
    background then is the same in every episode).

    A servo with ``pose_words`` gets the episode's scene at each reset (the reset info's
    ``background_image`` and ``table_homography``, :meth:`DictionaryServoPolicy.set_scene`).

    A servo with ``keep_separation`` or ``pose_words`` gets the robot's own configuration r with every observation
    (``"configuration"``, from ``env.unwrapped.robot_gripper_positions()`` of the env of the episode,
    or of the env it was built for without ``start_episode``: the proprioception a real robot
    reports, not the cloth's state).
    """

    def __init__(self, servo: Any, env: Any = None, built_for: Mapping[str, Any] | None = None) -> None:
        self.servo = servo
        self.built_for = built_for  # the dictionary's observation settings (None: not recorded)
        self.own_goals = False
        self.env = env
        self._background_from_env = True

    def start_episode(self, env: Any, seed: int, info: Mapping[str, Any]) -> None:
        check_env_fits(self.built_for, env)
        self.env = env  # the configuration and background come from the env this episode runs in
        mode = info.get("goal_mode", "single")
        self.own_goals = mode != "single"
        feature = getattr(self.servo, "feature", None)
        self._background_from_env = False
        if getattr(feature, "needs_background", False):
            if "background_image" not in info:
                raise ValueError("the servo's feature subtracts a background (segmentation='mog2') but the reset "
                                 "info has no 'background_image'; use a cloth_envs env or a 'gmm' dictionary")
            feature.set_background(info["background_image"])
            self.servo.reset()  # goal features cached under the previous background are stale
        if getattr(self.servo, "needs_scene", False):
            if "background_image" not in info or "table_homography" not in info:
                raise ValueError("pose_words needs the reset info's 'background_image' and 'table_homography' "
                                 "(a cloth_envs env); pass pose_words=None")
            self.servo.set_scene(info["background_image"], info["table_homography"])
        if self.own_goals:
            self.servo.set_goals(list(info["goal_images"]), info["goal_costs"] if mode == "sequence" else None)

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        feature = getattr(self.servo, "feature", None)
        if (self._background_from_env and getattr(feature, "needs_background", False) and self.env is not None
                and episode_start is not None and np.any(episode_start)):
            background = getattr(self.env.unwrapped, "background_image", None)
            if background is not None:
                feature.set_background(background)
        if self.own_goals and isinstance(observation, Mapping):
            observation = {"image": observation["image"]}
        if getattr(self.servo, "needs_configuration", False):
            if self.env is None:
                raise ValueError("keep_separation and pose_words need the robot's configuration: build the servo "
                                 "with its env (make_policy(method, env, ...))")
            if not isinstance(observation, Mapping):
                observation = {"image": observation}
            observation = {**observation, "configuration": robot_configuration(self.env)}
        return self.servo.predict(observation, state, episode_start, deterministic)

    def __getattr__(self, name: str) -> Any:  # the servo's own attributes (gain, remaining_goals, ...)
        if name == "servo":
            raise AttributeError(name)
        return getattr(self.servo, name)


MEETING_CAMERAS = ("main", "top")  # the two views the hand-meeting servo triangulates from


class HandMeetingAdapter:
    """A :class:`how_policy.meeting.HandMeetingServo` bound to a cloth_envs env: at each reset it gets
    the two cameras' projection matrices from the reset info's ``cameras`` (intrinsics and
    ``world_to_camera``, jitter included), and with every observation the robot's own configuration
    (``env.unwrapped.robot_gripper_positions()``: proprioception, not the cloth's or the person's state)."""

    def __init__(self, servo: Any, env: Any) -> None:
        self.servo = servo
        self.env = env

    def start_episode(self, env: Any, seed: int, info: Mapping[str, Any]) -> None:
        self.env = env
        cameras = info.get("cameras", {})
        missing = [c for c in MEETING_CAMERAS if c not in cameras]
        if missing:
            raise ValueError(f"method 'meet' needs the reset info's calibration of cameras {list(MEETING_CAMERAS)}, "
                             f"missing {missing}: make the env with cameras={MEETING_CAMERAS}")
        self.servo.set_cameras([np.asarray(cameras[c]["intrinsics"]) @ np.asarray(cameras[c]["world_to_camera"])[:3]
                                for c in MEETING_CAMERAS])

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if not isinstance(observation, Mapping):
            raise ValueError(f"method 'meet' reads the observation of cameras={MEETING_CAMERAS} (a dict), got "
                             f"{type(observation).__name__}")
        return self.servo.predict({**observation, "configuration": robot_configuration(self.env)}, state,
                                  episode_start, deterministic)


def _meeting(env: Any, **params: Any) -> HandMeetingAdapter:
    from how_policy.meeting import HandMeetingServo

    from cloth_eval.envs import control_rate_of

    cloth = env.unwrapped
    n_hands = len(getattr(cloth, "human_keypoints", ()))
    if n_hands != len(cloth.robot_grippers):
        name = env.spec.id if env.spec is not None else type(cloth).__name__
        raise ValueError(f"method 'meet' pairs each robot gripper with a hand of the person: {name} has "
                         f"{len(cloth.robot_grippers)} gripper(s) and {n_hands} hand(s)")
    servo = HandMeetingServo(views=[f"{c}/image" for c in MEETING_CAMERAS], max_step=float(cloth.max_step),
                             control_rate=control_rate_of(env), n_hands=n_hands, **params)
    return HandMeetingAdapter(servo, env)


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


def _servo(kind: str) -> Callable[..., Any]:
    def build(env: Any, dictionary: Any = None, **params: Any) -> GoalListServo:
        from how_policy.baselines import BroydenServo, InteractionMatrixServo
        from how_policy.dictionary import VisualFeedbackDictionary
        from how_policy.features import feature_from_config
        from how_policy.policy import DictionaryServoPolicy

        from cloth_eval.envs import control_rate_of, task_name

        if dictionary is None:
            raise ValueError(f"method {kind!r} needs dictionary=<a .npz path or a VisualFeedbackDictionary>")
        if not isinstance(dictionary, VisualFeedbackDictionary):
            dictionary = VisualFeedbackDictionary.load(dictionary)
        built_on = dictionary.meta.get("env_id")
        if built_on is not None and env.spec is not None and task_name(built_on) != task_name(env.spec.id):
            raise ValueError(f"the dictionary was built on {built_on}, not {env.spec.id}")
        built_for = dictionary.meta.get("observation")
        check_env_fits(built_for, env)
        feature = feature_from_config(dictionary.feature_config)
        params.setdefault("goal_mode", env.unwrapped.goal_mode)
        params.setdefault("max_step", float(env.unwrapped.max_step))
        params.setdefault("control_rate", control_rate_of(env))
        cls = {"how": DictionaryServoPolicy, "interaction": InteractionMatrixServo, "broyden": BroydenServo}[kind]
        return GoalListServo(cls(dictionary, feature, **params), env, built_for)

    return build


# --------------------------------------------------------------------------------------------
# the registry
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PolicySpec:
    """A method of the registry.

    :param name: the registry key.
    :param build: ``build(env, **params) -> policy``.
    :param description: one line.
    :param obs_mode: the observation mode the method reads (``None``: any).
    :param vision: whether it acts from images only (False: privileged or blind).
    :param params: the parameters it accepts (others raise ValueError); ``required`` must be given.
    :param required: parameters without a default.
    :param env_settings: ``env_settings(params) -> env kwargs`` the method needs beyond
        ``obs_mode`` (a trained model's image size).
    :param settings: the servo's settings class (:mod:`how_policy.settings`); its settings are
        parameters of the method after ``params``.
    """

    name: str
    build: Callable[..., Any]
    description: str
    obs_mode: str | None
    vision: bool
    params: tuple[str, ...] = ()
    required: tuple[str, ...] = ()
    env_settings: Callable[[Mapping[str, Any]], dict] | None = field(default=None, compare=False)
    settings: type[SettingGroups] | None = None

    def __post_init__(self) -> None:
        if self.settings is not None:
            object.__setattr__(self, "params", tuple(self.params) + self.settings.names())

    def check_params(self, params: Mapping[str, Any]) -> None:
        """ValueError for an unknown parameter or a setting outside what it allows (None: the default)."""
        unknown = sorted(set(params) - set(self.params))
        if unknown:
            raise ValueError(f"method {self.name!r} takes no parameter(s) {unknown}; it takes {list(self.params)}")
        if self.settings is not None:
            names = set(self.settings.names())
            self.settings.from_values({k: v for k, v in params.items() if k in names and v is not None})

    def env_kwargs(self, params: Mapping[str, Any]) -> dict:
        """The env kwargs this method needs (``obs_mode`` and the method's own settings)."""
        out: dict[str, Any] = {"obs_mode": self.obs_mode or "rgb_goal"}
        if self.env_settings is not None:
            out.update(self.env_settings(params))
        return out


# the servos' parameters besides their settings: the dictionary, the goal mode and the robot's step
_SERVO_PARAMS = ("dictionary", "goal_mode", "max_step", "control_rate")


def _rl_build(algo: str) -> Callable[..., Any]:
    def build(env: Any, model: Any = None, deterministic: bool = True) -> Any:
        from cloth_eval.rl_models import ModelPolicy

        if model is None:
            raise ValueError(f"method {algo!r} needs model=<a training run folder or its .zip>")
        return ModelPolicy.load(model, env, algo=algo, deterministic=deterministic)

    return build


def _rl_env_settings(params: Mapping[str, Any]) -> dict:
    from cloth_eval.rl_models import run_config

    if params.get("model") is None:
        return {}
    return dict(run_config(params["model"])["env_kwargs"])


POLICIES: dict[str, PolicySpec] = {s.name: s for s in (
    PolicySpec("how", _servo("how"), "the visual feedback dictionary servo (the paper's controller)",
               "rgb_goal", True, _SERVO_PARAMS, ("dictionary",), settings=HowSettings),
    PolicySpec("interaction", _servo("interaction"), "classical servo: least-squares interaction matrix L+",
               "rgb_goal", True, _SERVO_PARAMS, ("dictionary",), settings=InteractionSettings),
    PolicySpec("broyden", _servo("broyden"), "classical servo: Broyden-updated Jacobian",
               "rgb_goal", True, _SERVO_PARAMS, ("dictionary",), settings=BroydenSettings),
    PolicySpec("meet", _meeting, "classical servo: the grippers to the person's hands, triangulated from two views",
               "rgb", True, env_settings=lambda params: {"cameras": MEETING_CAMERAS}, settings=MeetingSettings),
    PolicySpec("ppo", _rl_build("ppo"), "a trained SB3 PPO model", "rgb", True, ("model", "deterministic"),
               ("model",), _rl_env_settings),
    PolicySpec("sac", _rl_build("sac"), "a trained SB3 SAC model", "rgb", True, ("model", "deterministic"),
               ("model",), _rl_env_settings),
    PolicySpec("expert", lambda env: ExpertPolicy(), "the privileged scripted expert (reads the state)", None, False),
    PolicySpec("random", lambda env: RandomPolicy(), "i.i.d. uniform actions, seeded per episode", None, False),
    PolicySpec("smooth-random", lambda env, std=0.6, tau=10.0: RandomPolicy(True, std, tau),
               "the AR(1) smooth random motion of the data collection", None, False, ("std", "tau")),
    PolicySpec("zero", lambda env: ZeroPolicy(), "holds still", None, False),
)}
SERVO_METHODS = ("how", "interaction", "broyden")
RL_METHODS = ("ppo", "sac")


def get_spec(method: str) -> PolicySpec:
    """The :class:`PolicySpec` of ``method`` (ValueError naming the known methods)."""
    try:
        return POLICIES[method]
    except (KeyError, TypeError):
        raise ValueError(f"unknown method {method!r}; choose one of {sorted(POLICIES)}") from None


def make_policy(method: str, env: Any, **params: Any) -> Any:
    """Build ``method`` for ``env`` with ``params`` (None values mean the default)."""
    spec = get_spec(method)
    params = {k: v for k, v in params.items() if v is not None}
    spec.check_params(params)
    missing = [k for k in spec.required if k not in params]
    if missing:
        raise ValueError(f"method {method!r} needs {missing}")
    return spec.build(env, **params)

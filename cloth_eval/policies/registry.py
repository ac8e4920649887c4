"""The registry: every method by name, what it reads and takes, and how it is built.

:data:`POLICIES` maps a method's name to its :class:`PolicySpec`; :func:`make_policy` checks the
parameters and builds it for an env. The servos come wrapped in their adapters
(:mod:`cloth_eval.policies.adapters`), the reference methods are :mod:`cloth_eval.policies.reference`'s
and the RL baselines :class:`cloth_eval.rl_models.ModelPolicy`. :data:`DICTIONARY_METHODS` names the
methods that build a visual feedback dictionary, :data:`RL_METHODS` the trained models.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from how_policy.settings import BroydenSettings, HowSettings, InteractionSettings, MeetingSettings, SettingGroups

from .adapters import MEETING_CAMERAS, GoalListServo, HandMeetingAdapter, check_env_fits, require_context
from .reference import ExpertPolicy, RandomPolicy, ZeroPolicy

__all__ = ["DICTIONARY_METHODS", "POLICIES", "RL_METHODS", "PolicySpec", "get_spec", "make_policy"]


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


# the builders: build(env, **params) -> policy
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
        require_context(kind, getattr(env.observation_space, "spaces", None))
        params.setdefault("goal_mode", env.unwrapped.goal_mode)
        params.setdefault("max_step", float(env.unwrapped.max_step))
        params.setdefault("control_rate", control_rate_of(env))
        cls = {"how": DictionaryServoPolicy, "interaction": InteractionMatrixServo, "broyden": BroydenServo}[kind]
        layout = env.unwrapped.observation_layout  # cameras=: the servo reads their views side by side
        views = tuple(layout.cameras) if layout.keyed else None
        adapter = GoalListServo(lambda: cls(dictionary, feature_from_config(dictionary.feature_config), **params),
                                kind, views)
        if views is not None and len(views) > 1 and adapter.servo.needs_scene:
            raise ValueError(f"method {kind!r}: pose_words reads one camera's view and its table homography; this "
                             f"dictionary joins the views of {list(views)} (build it with one camera for pose_words)")
        return adapter

    return build


def _meeting(env: Any, **params: Any) -> HandMeetingAdapter:
    from how_policy.meeting import HandMeetingServo

    from cloth_eval.envs import control_rate_of

    cloth = env.unwrapped
    n_hands = len(getattr(cloth, "human_keypoints", ()))
    if n_hands != len(cloth.robot_grippers):
        name = env.spec.id if env.spec is not None else type(cloth).__name__
        raise ValueError(f"method 'meet' pairs each robot gripper with a hand of the person: {name} has "
                         f"{len(cloth.robot_grippers)} gripper(s) and {n_hands} hand(s)")
    require_context("meet", getattr(env.observation_space, "spaces", None))
    robot = {"max_step": float(cloth.max_step), "control_rate": control_rate_of(env), "n_hands": n_hands}
    return HandMeetingAdapter(lambda: HandMeetingServo(views=[f"{c}/image" for c in MEETING_CAMERAS], **robot,
                                                       **params), "meet")


# the servos' parameters besides their settings: the dictionary, the goal mode and the robot's step
_SERVO_PARAMS = ("dictionary", "goal_mode", "max_step", "control_rate")


def _context_env(params: Mapping[str, Any]) -> dict:
    """The servos' env setting: the episode context in every observation (the adapters read it)."""
    return {"episode_context": True}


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
               "rgb_goal", True, _SERVO_PARAMS, ("dictionary",), _context_env, HowSettings),
    PolicySpec("interaction", _servo("interaction"), "classical servo: least-squares interaction matrix L+",
               "rgb_goal", True, _SERVO_PARAMS, ("dictionary",), _context_env, InteractionSettings),
    PolicySpec("broyden", _servo("broyden"), "classical servo: Broyden-updated Jacobian",
               "rgb_goal", True, _SERVO_PARAMS, ("dictionary",), _context_env, BroydenSettings),
    PolicySpec("meet", _meeting, "classical servo: the grippers to the person's hands, triangulated from two views",
               "rgb", True, env_settings=lambda params: {"cameras": MEETING_CAMERAS, **_context_env(params)},
               settings=MeetingSettings),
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
DICTIONARY_METHODS = ("how", "interaction", "broyden")  # the methods that need a dictionary (recipes build it)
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

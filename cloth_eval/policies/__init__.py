"""Every method by name: the policy registry.

    from cloth_eval.policies import make_policy, POLICIES
    policy = make_policy("how", env, dictionary="fold.npz", gain=2)
    policy = make_policy("ppo", env, model="outputs/rl/ppo/ClothFold-v0/seed0")

Each :class:`PolicySpec` says what the method reads (``obs_mode``: ``"rgb_goal"`` for the
servos, ``"rgb"`` (or the trained model's own settings) for the RL baselines, ``None`` for the
privileged or blind references, which accept any observation), which parameters it takes and
whether it is vision-only. :func:`cloth_eval.episodes.evaluate` makes the env each method needs.
:data:`DICTIONARY_METHODS` are the methods that need a visual feedback dictionary (``how``,
``interaction``, ``broyden``), :data:`RL_METHODS` the trained models (``ppo``, ``sac``).

Every policy has SB3's ``predict``; the servos and RL models also work with SB3's
``evaluate_policy`` on a plain env or a VecEnv, with the same actions as :func:`cloth_eval.episodes.evaluate`.
A servo comes in its adapter, which reads from the observation (an env made with
``episode_context=True``, which the servos' ``env_kwargs`` have) what its capabilities
(``needs_background``, ``needs_scene``, ``needs_configuration``, ``needs_cameras``) ask for, one
servo per env index; env 0's servo, with its ``gain``, ``settings`` and goals, is ``policy.servo``.

The modules:

* :mod:`cloth_eval.policies.registry`: :class:`PolicySpec`, :data:`POLICIES`,
  :func:`get_spec`, :func:`make_policy` and the builders.
* :mod:`cloth_eval.policies.adapters`: :class:`ContextServo` and its :class:`GoalListServo` and
  :class:`HandMeetingAdapter` (servos run from the observation's episode context),
  :func:`check_env_fits`, :func:`require_context`.
* :mod:`cloth_eval.policies.reference`: :class:`RandomPolicy` (and its :class:`SmoothNoise`),
  :class:`ZeroPolicy`, :class:`ExpertPolicy`.
"""

from cloth_eval.policies.adapters import (
    MEETING_CAMERAS,
    ContextServo,
    GoalListServo,
    HandMeetingAdapter,
    check_env_fits,
    require_context,
)
from cloth_eval.policies.reference import ExpertPolicy, RandomPolicy, SmoothNoise, ZeroPolicy
from cloth_eval.policies.registry import DICTIONARY_METHODS, POLICIES, RL_METHODS, PolicySpec, get_spec, make_policy

__all__ = ["DICTIONARY_METHODS", "MEETING_CAMERAS", "POLICIES", "RL_METHODS", "ContextServo", "ExpertPolicy",
           "GoalListServo", "HandMeetingAdapter", "PolicySpec", "RandomPolicy", "SmoothNoise", "ZeroPolicy",
           "check_env_fits", "get_spec", "make_policy", "require_context"]

"""The evaluation layer: every method by name, one episode loop, datasets, dictionaries and RL runs.

* :mod:`cloth_eval.policies`: the policy registry (``make_policy(name, env, **params)``).
* :mod:`cloth_eval.recipes` and :mod:`cloth_eval.preset`: each task's named servo configurations, and
  ``servo_for(env_id, recipe="best")``, the servo of one in a call.
* :mod:`cloth_eval.episodes`: ``run_episode`` / ``evaluate`` and the metric rule.
* :mod:`cloth_eval.datasets`: the demonstration format, Minari I/O and collection.
* :mod:`cloth_eval.dictionaries`: dictionaries built from datasets.
* :mod:`cloth_eval.rl`: SB3 PPO / SAC training, zoo-format hyperparams; :mod:`cloth_eval.rl_models`:
  trained models (run folders, loading without pickle, the registry's model policy).
* :mod:`cloth_eval.seeds`: the disjoint seed splits.
* :mod:`cloth_eval.reports`: result files.
* :mod:`cloth_eval.sweep`: resumable sweeps of tasks x methods x seeds x conditions (``python -m benchmarks.sweep``).

It depends on ``cloth_envs`` and ``how_policy``; neither depends on it.
"""

from cloth_eval.episodes import Episode, evaluate, run_episode
from cloth_eval.policies import POLICIES, make_policy
from cloth_eval.preset import servo_for

__all__ = ["Episode", "POLICIES", "evaluate", "make_policy", "run_episode", "servo_for"]

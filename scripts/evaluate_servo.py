"""Closed-loop evaluation of the HOW dictionary servo, the baselines and reference policies.

    python -m scripts.evaluate_servo --env ClothFold-v0 --dictionary dict.npz --seeds 1000-1019 \
        [--method how|interaction|broyden|random|smooth-random|zero|expert] [--gain 2 --rho 0.1] \
        [--goal-mode single|set|sequence] [--out outputs/eval/fold-how]

The env runs with ``obs_mode="rgb_goal"``: the servo gets the camera image and the goal image
``I*`` the env renders (``s* = s(I*)``), never the state. ``--goal-mode`` (default: the task's own,
``cloth_envs.TASKS[id].goal_mode``) selects the env's goal list; in ``set`` and ``sequence`` mode
the servo is given every goal image of the episode (and the costs, for a sequence) at reset and
chooses the goal itself from the image (``how_policy``'s goal modes), so the observation's
``goal_image`` is not used. Servo methods read the feature from the
dictionary (``feature_from_config`` of its stored, fitted config) and get ``max_step`` and the
control rate from the env. ``interaction`` / ``broyden`` fit their Jacobian to the same
dictionary's words. ``random`` samples i.i.d. uniform actions (seeded per episode), ``smooth-random``
the AR(1) motion used for data collection, ``zero`` holds still and ``expert`` is the privileged
scripted expert (references, not vision-based).

Writes ``<out>.json`` (settings, per-seed results and means) and ``<out>.csv`` (per seed). Per
step latency is the wall time of ``policy.predict`` (feature of the image + sparse coding +
action), one thread; the first step of each episode also computes the goal feature and is
reported apart.

From Python: ``evaluate(env_id, policy, seeds) -> dict`` and ``make_policy(method, env, dictionary)``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from scripts.common import (
    DEFAULT_OUTPUTS,
    SmoothNoise,
    control_rate_of,
    latency_summary,
    make_env,
    parse_seeds,
    single_thread,
    task_name,
    write_csv,
    write_json,
)

SERVO_METHODS = ("how", "interaction", "broyden")
METHODS = SERVO_METHODS + ("random", "smooth-random", "zero", "expert")


class RandomPolicy:
    """I.i.d. uniform actions in [-1, 1]^6 (or, ``smooth``, the AR(1) motion of the data
    collection), seeded per episode."""

    def __init__(self, smooth: bool = False, std: float = 0.6, tau: float = 10.0) -> None:
        self.smooth, self.std, self.tau = smooth, std, tau
        self.rng = np.random.default_rng(0)
        self.noise: SmoothNoise | None = None

    def start_episode(self, env, seed: int) -> None:
        self.rng = np.random.default_rng([int(seed), 7])
        self.noise = SmoothNoise(6, self.std, self.tau, self.rng) if self.smooth else None

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if self.noise is not None:
            return np.clip(self.noise.sample(), -1, 1).astype(np.float32), None
        return self.rng.uniform(-1.0, 1.0, 6).astype(np.float32), None


class ZeroPolicy:
    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        return np.zeros(6, np.float32), None


class ExpertPolicy:
    """The privileged scripted expert behind the predict interface."""

    def start_episode(self, env, seed: int) -> None:
        from cloth_envs.experts import ScriptedExpert

        self.expert = ScriptedExpert(env)
        self.expert.reset()

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        return self.expert.act(), None


def make_policy(method: str, env, dictionary: Any = None, **params: Any):
    """A policy for ``method`` (see :data:`METHODS`) on ``env``.

    ``dictionary``: a ``VisualFeedbackDictionary`` or a path (servo methods). ``params``: keyword
    arguments of the servo class (``gain``, ``rho``, ``max_atoms``, ``n_components``, ``gamma``,
    ``damping`` ...); ``max_step`` and ``control_rate`` default to the env's.
    """
    if method in ("random", "smooth-random"):
        return RandomPolicy(smooth=method == "smooth-random")
    if method == "zero":
        return ZeroPolicy()
    if method == "expert":
        return ExpertPolicy()
    if method not in SERVO_METHODS:
        raise ValueError(f"unknown method {method!r}; choose one of {METHODS}")
    from how_policy.baselines import BroydenServo, InteractionMatrixServo
    from how_policy.dictionary import VisualFeedbackDictionary
    from how_policy.features import feature_from_config
    from how_policy.policy import DictionaryServoPolicy

    if dictionary is None:
        raise ValueError(f"method {method!r} needs a dictionary")
    if not isinstance(dictionary, VisualFeedbackDictionary):
        dictionary = VisualFeedbackDictionary.load(dictionary)
    env_id = dictionary.meta.get("env_id")
    if env_id is not None and env.spec is not None and task_name(env_id) != task_name(env.spec.id):
        raise ValueError(f"the dictionary was built on {env_id}, not {env.spec.id}")
    feature = feature_from_config(dictionary.feature_config)
    params = {k: v for k, v in params.items() if v is not None}
    params.setdefault("goal_mode", env.unwrapped.goal_mode)
    params.setdefault("max_step", float(env.unwrapped.max_step))
    params.setdefault("control_rate", control_rate_of(env))
    cls = {"how": DictionaryServoPolicy, "interaction": InteractionMatrixServo, "broyden": BroydenServo}[method]
    return cls(dictionary, feature, **params)


def run_episode(env, policy, seed: int) -> tuple[dict[str, Any], list[float]]:
    """One closed-loop episode; returns the per-episode row and the predict times (s)."""
    obs, info = env.reset(seed=seed)
    if hasattr(policy, "start_episode"):
        policy.start_episode(env, seed)
    own_goals = hasattr(policy, "set_goals") and info["goal_mode"] != "single"
    if own_goals:  # the servo follows the env's goal list and picks the goal from the image itself
        costs = info["goal_costs"] if info["goal_mode"] == "sequence" else None
        policy.set_goals(list(info["goal_images"]), costs)
    times: list[float] = []
    total, steps, done, unstable = 0.0, 0, False, False
    start = np.array([True])
    while not done:
        t = time.perf_counter()
        seen = {"image": obs["image"]} if own_goals else obs
        action, _ = policy.predict(seen, episode_start=start, deterministic=True)
        times.append(time.perf_counter() - t)
        start = np.array([False])
        action = np.asarray(action)
        if action.shape != (6,) or action.dtype != np.float32 or not np.all(np.isfinite(action)) \
                or np.abs(action).max() > 1.0:
            raise RuntimeError(f"policy returned an invalid action {action!r}")
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        steps += 1
        unstable |= bool(info.get("sim_unstable", False))
        done = terminated or truncated
    row = {"seed": int(seed), "normalized_performance": float(info["normalized_performance"]),
           "is_success": bool(info["is_success"]), "steps": steps, "return": total,
           "sim_unstable": unstable, "goals_remaining": int(info["goals_remaining"]),
           "final_distance_to_goal_config": float(np.linalg.norm(
               np.asarray(info["gripper_positions"]).ravel() - env.unwrapped.goal_gripper_positions.ravel()))}
    for k, v in info.items():
        if isinstance(v, (float, np.floating)) and k not in row and k != "performance":
            row[k] = float(v)
    return row, times


def evaluate(env_id: str, policy: Any = None, seeds: Sequence[int] | str = "1000-1019", *,
             method: str | None = None, dictionary: Any = None, policy_params: dict[str, Any] | None = None,
             max_steps: int | None = None, progress: bool = True, env_kwargs: dict[str, Any] | None = None,
             goal_mode: str | None = None) -> dict:
    """Run ``policy`` (or ``make_policy(method, env, dictionary, **policy_params)``) on each seed.

    Returns ``{"env_id", "method", "seeds", "per_seed": [...], "mean_normalized_performance",
    "std_normalized_performance", "success_rate", "latency": {...}, "latency_first_step": {...},
    "wall_s"}``.
    """
    from tqdm import tqdm

    seeds = parse_seeds(seeds)
    env = make_env(env_id, max_steps=max_steps, obs_mode="rgb_goal", goal_mode=goal_mode, **(env_kwargs or {}))
    t0 = time.perf_counter()
    try:
        if policy is None:
            if method is None:
                raise ValueError("give a policy or a method")
            policy = make_policy(method, env, dictionary, **(policy_params or {}))
        rows, steady, first = [], [], []
        with single_thread():
            for seed in tqdm(seeds, desc=f"{method or type(policy).__name__} {task_name(env_id)}",
                             unit="ep", disable=not progress, leave=False):
                row, times = run_episode(env, policy, seed)
                rows.append(row)
                first.append(times[0])
                steady += times[1:]
    finally:
        env.close()
    perf = np.array([r["normalized_performance"] for r in rows])
    return {
        "env_id": env_id,
        "method": method or type(policy).__name__,
        "goal_mode": goal_mode,
        "policy_params": {k: v for k, v in (policy_params or {}).items() if v is not None},
        "seeds": seeds,
        "mean_normalized_performance": float(perf.mean()),
        "std_normalized_performance": float(perf.std()),
        "median_normalized_performance": float(np.median(perf)),
        "success_rate": float(np.mean([r["is_success"] for r in rows])),
        "unstable_episodes": int(sum(r["sim_unstable"] for r in rows)),
        "latency": latency_summary(steady),
        "latency_first_step": latency_summary(first),
        "wall_s": round(time.perf_counter() - t0, 2),
        "per_seed": rows,
    }


def format_result(res: dict) -> str:
    lat = res["latency"]
    lat_s = f"{lat['median_ms']:.2f} ms median / {lat['p95_ms']:.2f} p95" if lat.get("n") else "n/a"
    return (f"{task_name(res['env_id']):16s} {res['method']:14s} normalized performance "
            f"{res['mean_normalized_performance']:+.3f} ± {res['std_normalized_performance']:.3f}, "
            f"success {100 * res['success_rate']:.0f}% ({len(res['seeds'])} seeds), latency {lat_s}, "
            f"{res['wall_s']:.0f} s")


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--env", default="ClothFold-v0")
    p.add_argument("--dictionary", default=None, help="dictionary .npz (servo methods)")
    p.add_argument("--seeds", default="1000-1019")
    p.add_argument("--method", choices=METHODS, default="how")
    p.add_argument("--gain", type=float, default=None, help="λ, 1/s (default: the class default, 2)")
    p.add_argument("--rho", type=float, default=None, help="relative L1 penalty (how)")
    p.add_argument("--max-atoms", type=int, default=None, help="words per solve (how)")
    p.add_argument("--n-components", type=int, default=None, help="PCA size (interaction/broyden)")
    p.add_argument("--damping", type=float, default=None, help="relative damping (interaction/broyden)")
    p.add_argument("--gamma", type=float, default=None, help="Broyden rate")
    p.add_argument("--max-steps", type=int, default=None)
    p.add_argument("--goal-mode", choices=("single", "set", "sequence"), default=None,
                   help="the env's goal list (default: the task's own goal mode)")
    p.add_argument("--reach-tol", type=float, default=None,
                   help="relative feature error at which a sequence goal counts as reached (servos)")
    p.add_argument("--out", default=None, help="output stem (default outputs/eval/<task>-<method>)")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    params: dict[str, Any] = {"gain": a.gain, "reach_tol": a.reach_tol}
    if a.method == "how":
        params.update(rho=a.rho, max_atoms=a.max_atoms)
    elif a.method in ("interaction", "broyden"):
        params.update(n_components=a.n_components, damping=a.damping)
        if a.method == "broyden":
            params["gamma"] = a.gamma
    if a.method not in SERVO_METHODS:
        params = {}
    res = evaluate(a.env, seeds=a.seeds, method=a.method, dictionary=a.dictionary, policy_params=params,
                   max_steps=a.max_steps, progress=not a.quiet, goal_mode=a.goal_mode)
    res["dictionary"] = a.dictionary
    stem = Path(a.out) if a.out else DEFAULT_OUTPUTS / "eval" / f"{task_name(a.env)}-{a.method}"
    write_json(stem.with_suffix(".json"), res)
    write_csv(stem.with_suffix(".csv"), res["per_seed"])
    if not a.quiet:
        for r in res["per_seed"]:
            print(f"  seed {r['seed']:5d}: normalized performance {r['normalized_performance']:+.3f}"
                  f"{'  success' if r['is_success'] else ''}")
    print(format_result(res))
    print(f"wrote {stem.with_suffix('.json')} and {stem.with_suffix('.csv')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The one episode loop: every script, test and benchmark runs policies through :func:`run_episode`
and scores them with :func:`evaluate`.

A policy is anything with SB3's ``predict(observation, state=None, episode_start=None,
deterministic=True) -> (action, state)``; if it also has ``start_episode(env, seed, info)`` it is
called after each reset (the privileged and seeded reference methods have it; the vision methods
read everything from the observation, so SB3's ``evaluate_policy`` runs them alike). Policies are
built by name in :mod:`cloth_eval.policies`.

Which ``info`` entries are metrics has one rule, :func:`episode_metrics`: every real scalar
(float, int or bool, Python or numpy). Arrays (gripper positions) and strings are not metrics.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Mapping, Sequence

import numpy as np

from cloth_eval.envs import make_env, task_name
from cloth_eval.reports import latency_summary
from cloth_eval.seeds import TEST_SEEDS, parse_seeds


@contextlib.contextmanager
def single_thread() -> Iterator[None]:
    """One BLAS/OpenMP thread (on a 2-core machine, per-frame work stalls with two)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        yield


def episode_metrics(info: Mapping[str, Any]) -> dict[str, float | int | bool]:
    """The metric entries of a step ``info``: every real scalar, as a Python scalar."""
    out: dict[str, float | int | bool] = {}
    for k, v in info.items():
        if isinstance(v, (bool, np.bool_)):
            out[k] = bool(v)
        elif isinstance(v, (int, np.integer)):
            out[k] = int(v)
        elif isinstance(v, (float, np.floating)):
            out[k] = float(v)
    return out


@dataclass
class Episode:
    """One closed-loop episode: its row of results, the policy's predict times and (if kept) frames."""

    row: dict[str, Any]
    predict_times: list[float]
    goal_images: list[np.ndarray] = field(default_factory=list)
    frames: list[Any] = field(default_factory=list)


def check_action(action: Any, shape: tuple[int, ...]) -> np.ndarray:
    """The policy's action as float32, or a RuntimeError naming what is wrong with it."""
    a = np.asarray(action)
    if a.shape != shape or not np.issubdtype(a.dtype, np.floating) or not np.all(np.isfinite(a)) \
            or np.abs(a).max() > 1.0:
        raise RuntimeError(f"policy returned an invalid action {a!r}; expected finite floats in [-1, 1] "
                           f"of shape {shape}")
    return a.astype(np.float32, copy=False)


def run_episode(env, policy, seed: int | None, *, keep_frames: bool = False,
                on_reset: Callable[[Any, dict], None] | None = None,
                on_step: Callable[..., None] | None = None) -> Episode:
    """Reset ``env`` with ``seed`` (None: unseeded, the env's generator goes on) and run ``policy``
    until the episode ends.

    ``on_reset(obs, info)`` and ``on_step(obs, action, reward, terminated, truncated, info)`` see
    every transition (data collection records through them). The row holds ``seed``, ``steps``,
    ``return``, ``sim_unstable`` (on any step), ``wall_s`` and :func:`episode_metrics` of the
    last step.
    """
    t0 = time.perf_counter()
    seed = None if seed is None else int(seed)
    obs, info = env.reset(seed=seed)
    if on_reset is not None:
        on_reset(obs, info)
    if hasattr(policy, "start_episode"):
        policy.start_episode(env, seed, info)
    goal_images = list(info.get("goal_images", []))
    frames = [obs] if keep_frames else []
    times: list[float] = []
    total, steps, done, unstable = 0.0, 0, False, False
    start = np.array([True])
    shape = env.action_space.shape
    while not done:
        t = time.perf_counter()
        action, _ = policy.predict(obs, episode_start=start, deterministic=True)
        times.append(time.perf_counter() - t)
        start = np.array([False])
        action = check_action(action, shape)
        obs, reward, terminated, truncated, info = env.step(action)
        if on_step is not None:
            on_step(obs, action, reward, terminated, truncated, info)
        if keep_frames:
            frames.append(obs)
        total += float(reward)
        steps += 1
        unstable |= bool(info.get("sim_unstable", False))
        done = terminated or truncated
    row = {"seed": seed, "steps": steps, "return": total}
    row.update(episode_metrics(info))
    row["sim_unstable"] = unstable
    row["wall_s"] = round(time.perf_counter() - t0, 3)
    return Episode(row=row, predict_times=times, goal_images=goal_images, frames=frames)


def summarize(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Means over episodes: normalized performance (mean, std, median), success rate, unstable count."""
    perf = np.array([r["normalized_performance"] for r in rows], np.float64)
    return {
        "episodes": len(rows),
        "mean_normalized_performance": float(perf.mean()),
        "std_normalized_performance": float(perf.std()),
        "median_normalized_performance": float(np.median(perf)),
        "success_rate": float(np.mean([bool(r["is_success"]) for r in rows])),
        "mean_return": float(np.mean([r["return"] for r in rows])),
        "unstable_episodes": int(sum(bool(r["sim_unstable"]) for r in rows)),
    }


def evaluate(env_id: str, method: str | None = None, seeds: Sequence[int] | str = TEST_SEEDS, *,
             policy: Any = None, params: Mapping[str, Any] | None = None, max_steps: int | None = None,
             env_kwargs: Mapping[str, Any] | None = None, goal_mode: str | None = None,
             progress: bool = True) -> dict:
    """Score a registered method (``method`` + ``params``, see :func:`cloth_eval.policies.make_policy`)
    or a ready ``policy`` on each seed of ``env_id``, one thread.

    The env is made with the observation mode the method declares (a ready policy gets
    ``obs_mode="rgb_goal"`` unless ``env_kwargs`` says otherwise). Returns ``{"env_id", "method",
    "params", "goal_mode", "env_kwargs", "seeds", <summarize()>, "latency", "latency_first_step", "wall_s",
    "per_seed"}``; latencies are the wall time of ``policy.predict``, the first step of each
    episode (which also computes the goal features) apart.
    """
    from tqdm import tqdm

    from cloth_eval.policies import get_spec, make_policy

    seeds = parse_seeds(seeds)
    params = {k: v for k, v in (params or {}).items() if v is not None}
    kwargs: dict[str, Any] = {"obs_mode": "rgb_goal"}
    if policy is None:
        if method is None:
            raise ValueError("evaluate: give a method name or a policy")
        kwargs.update(get_spec(method).env_kwargs(params))
    kwargs.update(env_kwargs or {})
    if "goal_mode" in kwargs:  # env_kwargs may carry the goal mode (servo_for's do)
        given = kwargs.pop("goal_mode")
        if goal_mode is not None and given is not None and given != goal_mode:
            raise ValueError(f"evaluate: goal_mode={goal_mode!r} and env_kwargs['goal_mode']={given!r} differ")
        goal_mode = goal_mode or given
    env = make_env(env_id, max_steps=max_steps, goal_mode=goal_mode, **kwargs)
    t0 = time.perf_counter()
    try:
        if policy is None:
            policy = make_policy(method, env, **params)
        rows, steady, first = [], [], []
        label = method or type(policy).__name__
        with single_thread():
            for seed in tqdm(seeds, desc=f"{label} {task_name(env_id)}", unit="ep", disable=not progress,
                             leave=False):
                ep = run_episode(env, policy, seed)
                rows.append(ep.row)
                first.append(ep.predict_times[0])
                steady += ep.predict_times[1:]
        used_mode = env.unwrapped.goal_mode
    finally:
        env.close()
    return {
        "env_id": env_id,
        "method": method or type(policy).__name__,
        "params": {k: (str(v) if not isinstance(v, (int, float, str, bool)) else v) for k, v in params.items()},
        "goal_mode": used_mode,
        "env_kwargs": {k: (v if isinstance(v, (int, float, str, bool, list, tuple, type(None))) else str(v))
                       for k, v in kwargs.items()},
        "seeds": seeds,
        **summarize(rows),
        "latency": latency_summary(steady),
        "latency_first_step": latency_summary(first),
        "wall_s": round(time.perf_counter() - t0, 2),
        "per_seed": rows,
    }


def format_result(res: Mapping[str, Any]) -> str:
    """One line: task, method, normalized performance, success, latency, wall time."""
    lat = res["latency"]
    lat_s = f"{lat['median_ms']:.2f} ms median / {lat['p95_ms']:.2f} p95" if lat.get("n") else "n/a"
    return (f"{task_name(res['env_id']):20s} {res['method']:14s} normalized performance "
            f"{res['mean_normalized_performance']:+.3f} ± {res['std_normalized_performance']:.3f}, "
            f"success {100 * res['success_rate']:.0f}% ({len(res['seeds'])} seeds), latency {lat_s}, "
            f"{res['wall_s']:.0f} s")

"""The work done by the workers (local processes or Ray tasks): demonstration datasets and
dictionaries (:mod:`cloth_eval.builds`'s) and episodes, each a function of a plain payload."""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from cloth_eval.builds import (build_dictionary_file, collect_demonstrations, demonstration_units,
                               dictionary_is_built, package_versions, record_demonstrations)
from cloth_eval.reports import blas_kernels
from cloth_eval.sweep.rows import Row

__all__ = ["build_dictionary_file", "collect_demonstrations", "demonstration_units", "dictionary_is_built",
           "record_demonstrations", "run_row"]


_WORKER: dict[str, Any] = {}


def _worker_policy(cell: Mapping[str, Any]):
    """The env and policy of ``cell``, kept between the rows of one cell in this process."""
    from cloth_eval.envs import make_env
    from cloth_eval.policies import make_policy

    if _WORKER.get("hash") == cell["config_hash"]:
        return _WORKER["env"], _WORKER["policy"]
    if "env" in _WORKER:
        with contextlib.suppress(Exception):
            _WORKER["env"].close()
        _WORKER.clear()
    here = package_versions()
    diff = {k: (v, here.get(k)) for k, v in cell["versions"].items() if here.get(k) != v}
    if diff:
        raise RuntimeError(f"this worker's package versions differ from the sweep's (sweep, worker): {diff}; "
                           "its rows would not belong to the config hash")
    env = make_env(cell["task"], max_steps=cell["max_steps"], goal_mode=cell["goal_mode"], **cell["env_kwargs"])
    try:
        policy = make_policy(cell["method"], env, **cell["params"])
    except BaseException:
        env.close()
        raise
    _WORKER.update(hash=cell["config_hash"], env=env, policy=policy)
    return env, policy


def run_row(payload: Mapping[str, Any]) -> Row:
    """Run the episode ``payload = {"cell": cell.job, "seed": seed}``; returns its row (unsealed, without
    the bookkeeping of the sweep's process)."""
    from cloth_eval.episodes import run_episode, single_thread

    cell, seed = payload["cell"], int(payload["seed"])
    env, policy = _worker_policy(cell)
    strip = payload.get("strip")
    with single_thread():
        ep = run_episode(env, policy, seed, keep_frames=strip is not None)
    if strip is not None:  # the goal images, then frames of this episode
        import imageio.v3 as iio

        from cloth_eval.plots import episode_strip

        Path(strip).parent.mkdir(parents=True, exist_ok=True)
        iio.imwrite(strip, episode_strip(ep.goal_images, ep.frames))
    times = np.asarray(ep.predict_times, np.float64)
    steady = times[1:] if times.size > 1 else times
    r = ep.row
    common = ("seed", "steps", "return", "wall_s", "sim_unstable", "normalized_performance", "is_success")
    return Row(
        task=cell["task"], label=cell["label"], condition=cell["condition"], seed=seed,
        config_hash=cell["config_hash"], method=cell["method"],
        is_success=bool(r["is_success"]), return_=float(r["return"]),
        normalized_performance=float(r["normalized_performance"]), steps=int(r["steps"]),
        sim_unstable=bool(r["sim_unstable"]), params=cell["hashed_params"], env_kwargs=cell["env_kwargs"],
        goal_mode=env.unwrapped.goal_mode, metrics={k: v for k, v in r.items() if k not in common},
        versions=cell["versions"],
        blas=blas_kernels(),  # not in the config hash: a resume on another CPU mixes kernels (summary says so)
        wall_s=float(r["wall_s"]),
        latency_median_ms=round(float(np.median(steady)) * 1e3, 4) if steady.size else None,
        latency_first_ms=round(float(times[0]) * 1e3, 4) if times.size else None)

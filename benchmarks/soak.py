"""Soak test: many random and extreme-action steps on every registered env, each id in a subprocess.

    python -m benchmarks.soak --steps 10000            # per id; JSON to outputs/soak.json

Each id runs in its own interpreter (so a segfault is seen as an exit by signal, and RSS is the
id's own) with randomized physics and visuals, every material preset (one env per preset, each
with another ``obs_mode``) and a mix of actions: uniform in [-1, 1], saturated corners, huge
out-of-range values (clipped), integer arrays, zeros, and sign flips every step. Reported per id:
steps, episodes, exceptions (with the first messages), non-finite observations, rewards and info
values, unstable episodes (``info["sim_unstable"]``, ended cleanly by the env), segfaults (exit by
signal), and the resident set size after a warm-up episode per env and at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import traceback
from typing import Any

import numpy as np

from cloth_eval.cli import run_cli

ACTION_KINDS = ("uniform", "corners", "huge", "integer", "zeros", "flip")
# (material, obs_mode) of the envs each worker cycles through, one episode each.
VARIANTS = (("stretchable", "rgb"), ("unstretchable", "state"), ("towel", "rgb_goal"))


def rss_mib() -> float:
    """Resident set size of this process now, MiB (Linux /proc; else peak RSS from getrusage)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    except OSError:  # pragma: no cover - not Linux
        import resource

        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _action(kind: str, rng: np.random.Generator, step: int) -> np.ndarray:
    if kind == "uniform":
        return rng.uniform(-1.0, 1.0, 6).astype(np.float32)
    if kind == "corners":
        return rng.choice([-1.0, 1.0], 6)
    if kind == "huge":
        return rng.choice([-1e6, 1e6, -3.0, 3.0], 6)
    if kind == "integer":
        return rng.integers(-2, 3, 6)
    if kind == "zeros":
        return np.zeros(6)
    return np.full(6, 1.0 if step % 2 else -1.0)  # flip


def _non_finite(obs: Any, reward: float, info: dict[str, Any]) -> int:
    values = list(obs.values()) if isinstance(obs, dict) else [obs]
    values += [reward] + [v for v in info.values() if isinstance(v, (float, np.floating, np.ndarray))]
    return sum(int(not np.isfinite(np.asarray(v, dtype=np.float64)).all()) for v in values)


def run_worker(env_id: str, steps: int, seed: int, progress: bool = True) -> dict[str, Any]:
    """Soak one id in this process; returns the figures (see the module docstring)."""
    import gymnasium as gym
    from tqdm import tqdm

    import cloth_envs  # noqa: F401  (registers the ids)

    rng = np.random.default_rng(seed)
    envs = [gym.make(env_id, material=m, obs_mode=o, randomize_physics=True, randomize_visuals=True)
            for m, o in VARIANTS]
    out: dict[str, Any] = {"id": env_id, "steps": 0, "episodes": 0, "exceptions": 0, "exception_messages": [],
                           "non_finite": 0, "unstable_episodes": 0, "action_kinds": list(ACTION_KINDS)}

    def record(err: BaseException) -> None:
        out["exceptions"] += 1
        if len(out["exception_messages"]) < 5:
            out["exception_messages"].append("".join(traceback.format_exception_only(err)).strip())

    def episode(env: gym.Env, budget: int) -> int:
        kind = ACTION_KINDS[int(rng.integers(len(ACTION_KINDS)))]
        try:
            obs, info = env.reset(seed=int(rng.integers(2**31)))
            out["non_finite"] += _non_finite(obs, 0.0, info)
        except Exception as err:  # noqa: BLE001 - counting is the point
            record(err)
            return 0
        done = n = 0
        while not done and n < budget:
            try:
                obs, reward, terminated, truncated, info = env.step(_action(kind, rng, n))
            except Exception as err:  # noqa: BLE001
                record(err)
                break
            n += 1
            out["non_finite"] += _non_finite(obs, reward, info)
            out["unstable_episodes"] += int(bool(info.get("sim_unstable")))
            done = terminated or truncated
        out["episodes"] += 1
        return n

    # Warm-up: one short episode per env, so that renderers and caches exist before RSS is taken.
    for env in envs:
        episode(env, 5)
    out["warmup_steps"], out["steps"] = out["steps"], 0
    out["rss_start_mib"] = rss_mib()
    t0 = time.perf_counter()
    with tqdm(total=steps, desc=env_id, disable=not progress, mininterval=2.0, file=sys.stderr) as bar:
        done_steps, k = 0, 0
        while done_steps < steps:
            n = episode(envs[k % len(envs)], steps - done_steps)
            done_steps += max(n, 1)  # an episode failing at reset still counts, so the loop ends
            k += 1
            bar.update(max(n, 1))
    out["steps"] = done_steps
    out["seconds"] = time.perf_counter() - t0
    out["steps_per_second"] = done_steps / max(out["seconds"], 1e-9)
    out["rss_end_mib"] = rss_mib()
    out["rss_growth_mib"] = out["rss_end_mib"] - out["rss_start_mib"]
    for env in envs:
        env.close()
    return out


def run_soak(env_ids: list[str], steps: int, seed: int = 0, timeout: float | None = None,
             progress: bool = True) -> list[dict[str, Any]]:
    """Run each id in its own subprocess; a worker killed by a signal counts as a segfault."""
    results = []
    for i, env_id in enumerate(env_ids):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "result.json")
            cmd = [sys.executable, "-m", "benchmarks.soak", "--worker", env_id, "--steps", str(steps),
                   "--seed", str(seed + i), "--result", path] + ([] if progress else ["--no-progress"])
            try:
                proc = subprocess.run(cmd, timeout=timeout, stdout=subprocess.PIPE, text=True)
                rc, timed_out = proc.returncode, False
            except subprocess.TimeoutExpired:
                rc, timed_out = None, True
            result: dict[str, Any] = {"id": env_id, "steps": 0, "exceptions": 0, "non_finite": 0,
                                      "unstable_episodes": 0}
            if os.path.exists(path):
                with open(path) as fh:
                    result = json.load(fh)
        result["returncode"] = rc
        result["timed_out"] = timed_out
        result["segfaults"] = int(rc is not None and rc < 0)
        if rc is not None and rc < 0:
            result["signal"] = signal.Signals(-rc).name
        elif rc not in (0, None):
            result["exceptions"] = result.get("exceptions", 0) + 1  # the worker itself failed
        results.append(result)
    return results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=10000, help="steps per registered id")
    parser.add_argument("--ids", nargs="*", help="env ids (default: every registered one)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timeout", type=float, default=None, help="seconds per id before it counts as hung")
    parser.add_argument("--out", default="outputs/soak.json", help="JSON report path")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--result", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.steps < 1:
        parser.error(f"--steps must be >= 1, got {args.steps}")
    if args.worker:
        result = run_worker(args.worker, args.steps, args.seed, progress=not args.no_progress)
        with open(args.result, "w") as fh:
            json.dump(result, fh)
        return 0
    import cloth_envs

    ids = args.ids or list(cloth_envs.TASKS)
    unknown = sorted(set(ids) - set(cloth_envs.TASKS))
    if unknown:
        parser.error(f"unknown ids {unknown}; registered: {list(cloth_envs.TASKS)}")
    results = run_soak(ids, args.steps, args.seed, args.timeout, progress=not args.no_progress)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"steps_per_id": args.steps, "seed": args.seed, "results": results}, fh, indent=2)
    print(f"{'id':<18} {'steps':>7} {'episodes':>8} {'exceptions':>10} {'non-finite':>10} {'unstable':>8} "
          f"{'segfaults':>9} {'RSS start':>9} {'RSS end':>8} {'growth':>7}")
    for r in results:
        print(f"{r['id']:<18} {r['steps']:>7} {r.get('episodes', 0):>8} {r['exceptions']:>10} {r['non_finite']:>10} "
              f"{r['unstable_episodes']:>8} {r['segfaults']:>9} {r.get('rss_start_mib', float('nan')):>9.1f} "
              f"{r.get('rss_end_mib', float('nan')):>8.1f} {r.get('rss_growth_mib', float('nan')):>7.2f}")
    print(f"report: {args.out}")
    bad = any(r["exceptions"] or r["non_finite"] or r["segfaults"] or r["timed_out"] for r in results)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(run_cli(main))

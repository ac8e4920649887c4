"""The peer side by side: our ClothFold-v0 against the same lift-and-fold in PyBullet, one run.

    python -m benchmarks.perf peer [--counts 12 16] [--repeats 2] [--json PATH]

Needs the optional extra ``pip install -e ".[peer]"`` (pybullet 3.2.7). For each vertex count,
whole episodes (reset or world building included) of the same simulated length (6 s, the fold's 60
steps at 10 Hz) on one core, timed in the same process and interleaved repeat by repeat (the best
of the repeats is kept, as load from other jobs only slows a run down):

- ours: ``gym.make("ClothFold-v0", cloth_count=N)`` with its ScriptedExpert; without rendering
  ``obs_mode="state"``, with rendering ``obs_mode="rgb"`` at 128x128 (one image per 10 Hz step);
- PyBullet (:mod:`benchmarks.peer_pybullet`): DEDO's settings (500 Hz, 8 steps per action,
  mass-spring with bending springs, self-collision), the same start pose and expert waypoints;
  with rendering once per action (DEDO's, 62.5 images/s) and, for equal frame counts, at 10 Hz;
  TinyRenderer 128x128.

Real-time factor (RTF) = simulated seconds / wall seconds. Target: ours/PyBullet >= 3 at 12x12
with rendering. Fold success on both: the fold metric below the task's 0.04 m.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

import numpy as np

from benchmarks import records
from cloth_eval.cli import run_cli

RATIO_TARGET = 3.0  # ours / PyBullet real-time factor, 12x12 with rendering
RATIO_TARGET_COUNT = 12
# Rendering modes: ours renders each 10 Hz step or not at all; PyBullet each action (DEDO) or 10 Hz.
OURS_MODES = {"none": False, "10hz": True}
PEER_MODES = {"none": None, "per_action": 0.0, "10hz": 10.0}


def ours_fold_episode(count: int, seed: int, render: bool, sim_seconds: float | None = None,
                      image_size: tuple[int, int] = (128, 128)) -> dict[str, Any]:
    """One whole ClothFold-v0 episode (reset included) with the scripted expert, on one thread.

    The env is made and reset once before the clock starts (the first reset builds the renderer).
    """
    import gymnasium as gym
    from threadpoolctl import threadpool_limits

    import cloth_envs  # noqa: F401  (registers the ids, sets MUJOCO_GL=egl)
    from cloth_envs.experts import ScriptedExpert

    with threadpool_limits(1):
        env = gym.make("ClothFold-v0", cloth_count=count, obs_mode="rgb" if render else "state",
                       image_size=image_size)
        try:
            expert = ScriptedExpert(env)
            env.reset(seed=seed)
            dt = env.unwrapped.dt
            steps = env.spec.max_episode_steps if sim_seconds is None else max(1, round(sim_seconds / dt))
            started = time.perf_counter()
            env.reset(seed=seed)
            expert.reset()
            info: dict[str, Any] = {}
            for _ in range(steps):
                _, _, terminated, truncated, info = env.step(expert.act())
                if terminated or (truncated and info.get("sim_unstable")):
                    break
            wall = time.perf_counter() - started
            sim_time = env.unwrapped.elapsed_steps * dt
        finally:
            env.close()
    return {"sim_s": sim_time, "wall_s": wall, "rtf": sim_time / wall, "frames": steps + 1 if render else 0,
            "fold_distance": float(info["fold_distance"]), "success": bool(info["is_success"]),
            "stable": not info.get("sim_unstable", False)}


def run(counts: tuple[int, ...], repeats: int, seed: int, sim_seconds: float | None,
        record: records.Record) -> dict[int, dict[str, dict[str, Any]]]:
    """Measure every (count, simulator, rendering) ``repeats`` times, interleaved; best RTF kept."""
    from benchmarks import peer_pybullet as peer

    best: dict[int, dict[str, dict[str, Any]]] = {n: {} for n in counts}
    folds: dict[int, dict[str, list[dict[str, Any]]]] = {n: {} for n in counts}
    tasks = {n: peer.FoldTask.from_env(n, seed) for n in counts}
    if sim_seconds is not None:
        tasks = {n: _shortened(t, sim_seconds) for n, t in tasks.items()}
    for rep in range(repeats):
        for n in counts:
            runs = {f"mujoco/{m}": (lambda r=r: ours_fold_episode(n, seed, r, sim_seconds))
                    for m, r in OURS_MODES.items()}
            runs.update({f"pybullet/{m}": (lambda h=h: peer.fold_episode(tasks[n], h)) for m, h in PEER_MODES.items()})
            for key, episode in runs.items():
                r = episode()
                print(f"  repeat {rep + 1}/{repeats} {n}x{n} {key:20s} RTF {r['rtf']:6.2f} "
                      f"({r['sim_s']:.2f} s in {r['wall_s']:.2f} s, {r['frames']} frames), "
                      f"fold distance {r['fold_distance']:.4f} m{'' if r['stable'] else ' (blew up)'}", flush=True)
                folds[n].setdefault(key, []).append(r)
                if key not in best[n] or r["rtf"] > best[n][key]["rtf"]:
                    best[n][key] = r
    threshold = next(iter(tasks.values())).success_threshold
    for n in counts:
        b = best[n]
        for key, r in b.items():
            simulator, mode = key.split("/")
            config = dict(simulator=simulator, vertices=f"{n}x{n}", render=mode)
            record.add("real_time_factor", r["rtf"], "x real time", **config)
            # Fold outcome of every repeat (PyBullet's differ run to run); the median distance.
            episodes = folds[n][key]
            record.add("fold_distance", float(np.median([e["fold_distance"] for e in episodes])), "m", threshold,
                       higher_is_better=False, **config)
            record.add("fold_success_rate", np.mean([e["success"] for e in episodes]), "episodes", **config)
            r["successes"] = f"{sum(e['success'] for e in episodes)}/{len(episodes)}"
            r["median_fold_distance"] = float(np.median([e["fold_distance"] for e in episodes]))
        ratios = {"none": ("mujoco/none", "pybullet/none"),
                  "dedo_per_action": ("mujoco/10hz", "pybullet/per_action"),
                  "equal_frames_10hz": ("mujoco/10hz", "pybullet/10hz")}
        for name, (ours, theirs) in ratios.items():
            target = RATIO_TARGET if n == RATIO_TARGET_COUNT and name != "none" else None
            record.add("rtf_ours_over_pybullet", b[ours]["rtf"] / b[theirs]["rtf"], "x", target,
                       vertices=f"{n}x{n}", render=name)
    return best


def _shortened(task: Any, sim_seconds: float) -> Any:
    from dataclasses import replace

    return replace(task, duration=sim_seconds)


def table(best: dict[int, dict[str, dict[str, Any]]]) -> str:
    """The table of the benchmarks page (docs/benchmarks.md): one row per simulator and vertex count."""
    lines = ["| vertices | simulator | RTF, no rendering | RTF, 128x128 rendering | folds succeeded (distance) |",
             "|---|---|---|---|---|"]
    for n, b in best.items():
        ours, theirs = b["mujoco/10hz"], b["pybullet/per_action"]
        lines.append(f"| {n}x{n} | MuJoCo (ours) | {b['mujoco/none']['rtf']:.2f} | {ours['rtf']:.2f} (10 Hz) | "
                     f"{_fold(ours)} |")
        lines.append(f"| {n}x{n} | PyBullet (DEDO settings) | {b['pybullet/none']['rtf']:.2f} | "
                     f"{theirs['rtf']:.2f} (62.5 Hz, per action); {b['pybullet/10hz']['rtf']:.2f} (10 Hz) | "
                     f"{_fold(theirs)} |")
        lines.append(f"| {n}x{n} | ours / PyBullet | {b['mujoco/none']['rtf'] / b['pybullet/none']['rtf']:.1f}x | "
                     f"{ours['rtf'] / theirs['rtf']:.1f}x (per action); "
                     f"{ours['rtf'] / b['pybullet/10hz']['rtf']:.1f}x (10 Hz) | |")
    return "\n".join(lines)


def _fold(r: dict[str, Any]) -> str:
    return (f"{r.get('successes', 'yes' if r['success'] else 'no')} "
            f"(median {100 * r.get('median_fold_distance', r['fold_distance']):.1f} cm)")


def main(argv: list[str] | None = None) -> dict[int, dict[str, dict[str, Any]]]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--counts", type=int, nargs="+", default=[12, 16], help="cloth vertices per side")
    parser.add_argument("--repeats", type=int, default=2, help="interleaved repeats (the best RTF is kept)")
    parser.add_argument("--seed", type=int, default=0, help="episode seed (start pose) on both sides")
    parser.add_argument("--sim-seconds", type=float, default=None,
                        help="simulated seconds per episode (default: the whole 6 s episode); for quick checks")
    records.add_json_argument(parser)
    args = parser.parse_args(argv)
    for name, value, low in (("--repeats", args.repeats, 1), *(("--counts", c, 3) for c in args.counts)):
        if value < low:
            raise SystemExit(f"{name} must be >= {low}, got {value}")
    if args.sim_seconds is not None and not args.sim_seconds > 0:
        raise SystemExit(f"--sim-seconds must be > 0, got {args.sim_seconds}")
    try:
        import pybullet  # noqa: F401
    except ImportError as exc:
        raise SystemExit(f"the peer suite needs pybullet: pip install -e \".[peer]\" ({exc})") from None

    record = records.Record("peer", packages=("pybullet", "gymnasium"))
    record.notes.update(seed=args.seed, repeats=args.repeats, sim_seconds=args.sim_seconds,
                        pybullet_settings=_settings_note())
    print(f"peer: {args.counts} vertices per side, {args.repeats} interleaved repeats, one core; "
          f"load average {record.machine['loadavg']}")
    best = run(tuple(args.counts), args.repeats, args.seed, args.sim_seconds, record)
    print("\n" + table(best))
    record.notes["table"] = table(best)
    record.finish(args.json)
    return best


def _settings_note() -> dict[str, Any]:
    from dataclasses import asdict

    from benchmarks.peer_pybullet import PHYSICS_HZ, STEPS_PER_ACTION, PeerSettings

    return {"physics_hz": PHYSICS_HZ, "steps_per_action": STEPS_PER_ACTION, **asdict(PeerSettings())}


if __name__ == "__main__":
    sys.exit(run_cli(main))

"""Physics settings study: speed against fidelity, to choose the default timestep and solver.

    python -m benchmarks.physics_study [--seeds 20] [--deviation-seeds 3] [--soak-steps 300] \
        [--settings ref,dt0.02x5,...] [--out benchmarks/results/physics_study]

Every setting keeps the 10 Hz control rate (timestep x substeps = 0.1 s) and is compared with the
reference (timestep 0.01 s x 10 substeps, CG tolerance 1e-5, self-collision "auto"; the default
physics is the setting ``dt0.025x4-tol1e-4``, 0.025 s x 4 at tolerance 1e-4) on every
registered task:

- ``cpu ms/step``: process CPU time per control step of the scripted expert with 128x128 images
  (CPU time, not wall time, so that other jobs on the machine do not distort the comparison);
- ``success``: scripted-expert success on held-out seeds 2000, 2001, ...;
- ``deviation``: mean and largest particle distance (m) to the reference trajectory, per control
  step, over the expert episodes of the first ``--deviation-seeds`` seeds (the expert reacts to the
  state, so this is the end-to-end difference a user sees);
- ``unstable``: episodes that ended with ``sim_unstable`` in a random-action soak with
  ``randomize_physics=True`` (materials drawn per episode).

Writes ``<out>.json`` (every figure) and ``<out>.md`` (the table).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cloth_eval.cli import run_cli


@dataclass(frozen=True)
class Setting:
    name: str
    timestep: float
    frame_skip: int
    sim_options: dict[str, Any] = field(default_factory=dict)

    def env_kwargs(self) -> dict[str, Any]:
        return {"timestep": self.timestep, "frame_skip": self.frame_skip, "sim_options": dict(self.sim_options)}


SETTINGS = {s.name: s for s in (
    Setting("ref", 0.01, 10, {"solver_tolerance": 1e-5}),
    Setting("dt0.0125x8", 0.0125, 8, {"solver_tolerance": 1e-5}),
    Setting("dt0.02x5", 0.02, 5, {"solver_tolerance": 1e-5}),
    Setting("dt0.025x4", 0.025, 4, {"solver_tolerance": 1e-5}),
    Setting("dt0.05x2", 0.05, 2, {"solver_tolerance": 1e-5}),
    Setting("dt0.02x5-tol1e-4", 0.02, 5, {"solver_tolerance": 1e-4}),
    Setting("dt0.025x4-tol1e-4", 0.025, 4, {"solver_tolerance": 1e-4}),
    Setting("dt0.02x5-bvh", 0.02, 5, {"self_collision_mode": "bvh", "solver_tolerance": 1e-5}),
    Setting("dt0.02x5-iter20", 0.02, 5, {"solver_iterations": 20, "solver_tolerance": 1e-5}),
)}


def _expert_episode(env_id: str, setting: Setting, seed: int, record: bool) -> dict[str, Any]:
    import gymnasium as gym

    from cloth_eval.episodes import run_episode
    from cloth_eval.policies import make_policy

    env = gym.make(env_id, **setting.env_kwargs())
    particles, marks = [], []

    def mark(*args) -> None:  # process time between transitions: the step plus the expert's act()
        marks.append(time.process_time())
        if record and len(args) > 2:
            particles.append(env.unwrapped.sim.particle_positions().copy())

    row = run_episode(env, make_policy("expert", env), seed, on_reset=mark, on_step=mark).row
    env.close()
    return {"success": bool(row["is_success"]), "unstable": bool(row["sim_unstable"]),
            "cpu_s": marks[-1] - marks[0], "steps": row["steps"],
            "particles": np.array(particles) if record else None}


def _soak(env_id: str, setting: Setting, n_steps: int, seed: int = 0) -> dict[str, int]:
    import gymnasium as gym

    env = gym.make(env_id, obs_mode="state", randomize_physics=True, **setting.env_kwargs())
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    episodes = unstable = 0
    for _ in range(n_steps):
        # Random actions, one step in five at the extremes of the action box.
        action = rng.uniform(-1, 1, 6) if rng.random() > 0.2 else rng.choice([-1.0, 1.0], 6)
        *_, terminated, truncated, info = env.step(action.astype(np.float32))
        if terminated or truncated:
            episodes += 1
            unstable += bool(info["sim_unstable"])
            env.reset()
    env.close()
    return {"episodes": episodes, "unstable": unstable}


def study(settings: list[Setting], env_ids: list[str], n_seeds: int, n_deviation: int, soak_steps: int,
          progress: bool = True) -> dict[str, Any]:
    from threadpoolctl import threadpool_limits
    from tqdm import tqdm

    reference: dict[tuple[str, int], np.ndarray] = {}
    results: dict[str, Any] = {}
    jobs = [(s, e) for s in settings for e in env_ids]
    with threadpool_limits(1):
        for setting, env_id in tqdm(jobs, desc="physics study", disable=not progress):
            episodes = [_expert_episode(env_id, setting, 2000 + k, record=k < n_deviation) for k in range(n_seeds)]
            deviations = []
            for k, ep in enumerate(episodes[:n_deviation]):
                key = (env_id, k)
                if setting.name == "ref":
                    reference[key] = ep["particles"]
                elif key in reference:
                    ref = reference[key]
                    n = min(len(ref), len(ep["particles"]))
                    deviations.append(np.linalg.norm(ep["particles"][:n] - ref[:n], axis=-1).mean(axis=-1))
            dev = np.concatenate(deviations) if deviations else np.zeros(1)
            row = {
                "cpu_ms_per_step": 1e3 * sum(e["cpu_s"] for e in episodes) / sum(e["steps"] for e in episodes),
                "success": float(np.mean([e["success"] for e in episodes])),
                "expert_unstable": int(sum(e["unstable"] for e in episodes)),
                "deviation_mean_m": float(dev.mean()),
                "deviation_max_m": float(dev.max()),
                **{f"soak_{k}": v for k, v in _soak(env_id, setting, soak_steps).items()},
            }
            results.setdefault(setting.name, {"setting": {**setting.env_kwargs(), "name": setting.name}})[env_id] = row
    return results


def to_markdown(results: dict[str, Any], env_ids: list[str], n_seeds: int) -> str:
    ref = results.get("ref", {})
    lines = [f"Scripted expert on held-out seeds 2000-{2000 + n_seeds - 1}; cpu ms per control step at 128x128 "
             f"(speed-up against ref); success; particle deviation from ref (mean / max, cm); unstable soak "
             f"episodes (random actions, randomized physics).", "",
             "| setting | " + " | ".join(env_ids) + " |", "|---|" + "---|" * len(env_ids)]
    for name, per_task in results.items():
        cells = []
        for env_id in env_ids:
            r = per_task[env_id]
            speedup = ref[env_id]["cpu_ms_per_step"] / r["cpu_ms_per_step"] if env_id in ref else float("nan")
            cells.append(f"{r['cpu_ms_per_step']:.1f} ms (x{speedup:.2f}), {100 * r['success']:.0f}%, "
                         f"{100 * r['deviation_mean_m']:.2f}/{100 * r['deviation_max_m']:.1f} cm, "
                         f"{r['soak_unstable']}/{r['soak_episodes']}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    import cloth_envs

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=20, help="held-out expert episodes per task and setting")
    parser.add_argument("--deviation-seeds", type=int, default=3)
    parser.add_argument("--soak-steps", type=int, default=300)
    parser.add_argument("--settings", default=",".join(SETTINGS),
                        help=f"comma-separated names among {list(SETTINGS)} ('ref' is always run first)")
    parser.add_argument("--tasks", nargs="*", default=cloth_envs.task_ids(), choices=list(cloth_envs.TASKS))
    parser.add_argument("--out", type=Path, default=Path("benchmarks/results/physics_study"))
    args = parser.parse_args(argv)
    names = ["ref"] + [n for n in args.settings.split(",") if n and n != "ref"]
    unknown = [n for n in names if n not in SETTINGS]
    if unknown:
        parser.error(f"--settings: unknown {unknown}; choose among {list(SETTINGS)}")
    if args.seeds < args.deviation_seeds:
        parser.error(f"--seeds ({args.seeds}) must be at least --deviation-seeds ({args.deviation_seeds})")
    results = study([SETTINGS[n] for n in names], args.tasks, args.seeds, args.deviation_seeds, args.soak_steps)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".json").write_text(json.dumps(
        {"format_version": 1, "seeds": args.seeds, "deviation_seeds": args.deviation_seeds,
         "soak_steps": args.soak_steps, "results": results}, indent=1))
    table = to_markdown(results, args.tasks, args.seeds)
    args.out.with_suffix(".md").write_text(table)
    print(table)


if __name__ == "__main__":
    sys.exit(run_cli(main))

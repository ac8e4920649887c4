"""The scripted experts on every material preset and under randomized physics.

    python -m benchmarks.expert_conditions [--tasks ClothFlatten-v0,ClothPlace-v0,ClothFold-v0]
                                           [--seeds 2000-2049] [--workers 2] [--out STEM]

Per task and condition (each task's default material, every preset of ``cloth_envs.MATERIALS``, and
``randomize_physics=True`` and ``randomize_visuals=True`` on the default material): the expert's success
rate and mean normalized performance over the seeds, and each failed seed with its metric. Writes ``STEM.json`` (format
``cloth_servo_suite.expert_conditions/1``) and prints the markdown table; default stem
``outputs/expert_conditions``. The experts must reach 95% in every cell for the tasks to be reachable
under the conditions the servos are evaluated in.
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Sequence

import cloth_envs
from cloth_envs.materials import MATERIALS
from cloth_eval.cli import run_cli
from cloth_eval.episodes import evaluate
from cloth_eval.reports import write_json
from cloth_eval.seeds import parse_seeds

FORMAT = "cloth_servo_suite.expert_conditions/1"
TASKS = tuple(cloth_envs.task_ids("robot"))
CONDITIONS: dict[str, dict[str, Any]] = {"default": {}, **{name: {"material": name} for name in MATERIALS},
                                         "randomize_physics": {"randomize_physics": True},
                                         "randomize_visuals": {"randomize_visuals": True}}
TARGET = 0.95
METRIC_KEYS = ("coverage", "placement_distance", "fold_distance", "pair_distance", "fixed_drift")


def expert_cell(task: str, condition: str, seeds: Sequence[int]) -> dict[str, Any]:
    """The expert's row for one task and condition (state observations: the expert reads the state)."""
    kwargs = {"obs_mode": "state", **CONDITIONS[condition]}
    res = evaluate(task, "expert", list(seeds), progress=False, env_kwargs=kwargs)
    failed = [{k: v for k, v in r.items() if k in ("seed", "normalized_performance") or k in METRIC_KEYS}
              for r in res["per_seed"] if not r["is_success"]]
    return {"task": task, "condition": condition, "episodes": len(seeds), "success_rate": res["success_rate"],
            "mean_normalized_performance": res["mean_normalized_performance"], "failed": failed}


def table(rows: Sequence[dict[str, Any]]) -> str:
    """Success (mean normalized performance) per condition and task, markdown."""
    tasks = list(dict.fromkeys(r["task"] for r in rows))
    conds = list(dict.fromkeys(r["condition"] for r in rows))
    cell = {(r["task"], r["condition"]): r for r in rows}
    lines = ["| condition | " + " | ".join(tasks) + " |", "|---|" + "---|" * len(tasks)]
    for c in conds:
        lines.append(f"| {c} | " + " | ".join(
            f"{100 * cell[t, c]['success_rate']:.0f}% / {cell[t, c]['mean_normalized_performance']:+.2f}"
            if (t, c) in cell else "-" for t in tasks) + " |")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--tasks", default=",".join(TASKS))
    p.add_argument("--seeds", default="2000-2049")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default="outputs/expert_conditions")
    a = p.parse_args(argv)
    tasks = [t for t in a.tasks.split(",") if t]
    seeds = parse_seeds(a.seeds)
    t0 = time.perf_counter()
    jobs = [(t, c) for t in tasks for c in CONDITIONS]
    with ProcessPoolExecutor(max_workers=max(1, a.workers)) as pool:
        rows = list(pool.map(expert_cell, [t for t, _ in jobs], [c for _, c in jobs], [seeds] * len(jobs)))
    write_json(f"{a.out}.json", {"format": FORMAT, "seeds": a.seeds, "target": TARGET, "rows": rows,
                                 "wall_s": round(time.perf_counter() - t0, 1)})
    print(table(rows))
    short = [f"{r['task']} {r['condition']} {100 * r['success_rate']:.0f}%" for r in rows if r["success_rate"] < TARGET]
    print("below 95%: " + (", ".join(short) if short else "none"))
    print(f"wrote {a.out}.json ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(run_cli(main))

"""The RL baselines: each run of :data:`RUNS` trained one after another, each resumed from its newest
checkpoint, the finished ones exported for inference with their model cards, and their learning curves.

    python -m benchmarks.rl_baselines                    # train what is left, export what is finished
    python -m benchmarks.rl_baselines --status           # where each run stands; trains nothing
    python -m benchmarks.rl_baselines --only ppo-state   # one group of runs

Runs live in ``outputs/rl/<label>/<task>/seed0`` (outside git; the checkpoints are there), exports in
``benchmarks/results/rl-baselines/<label>/<task>`` (the best validation model without optimizer state,
``config.json``, ``eval.csv``, the model card), the curves in
``benchmarks/results/rl-baselines/learning_curves.png``. A killed run continues where its newest
checkpoint left it at the next call. ``benchmarks/configs/rl_baselines.yml`` scores the exports on the
held-out seeds.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import cloth_envs
from cloth_eval.cli import run_cli

REPO = Path(__file__).resolve().parents[1]
ROOT = Path("outputs/rl")
EXPORTS = REPO / "benchmarks" / "results" / "rl-baselines"
ROBOT = tuple(cloth_envs.task_ids("robot"))


@dataclass(frozen=True)
class BaselineRun:
    """A group of training runs: one per task, the same algorithm and hyperparameter file."""

    label: str
    """The runs' folder group (``outputs/rl/<label>``) and the profile's method name."""
    algo: str
    """``ppo`` or ``sac`` (:data:`cloth_eval.rl_models.ALGOS`)."""
    hyperparams: str | None
    """A file of ``cloth_eval/hyperparams`` (None: the algorithm's own, ``<algo>.yml``); it holds the budget."""
    tasks: tuple[str, ...]


RUNS = (
    BaselineRun("ppo-state", "ppo", "ppo_state.yml", ROBOT),
    BaselineRun("sac", "sac", None, ROBOT),
    BaselineRun("ppo", "ppo", None, tuple(t for t in cloth_envs.task_ids() if t != "ClothFold-v0")),
)
"""The baselines, cheapest first. PPO on ClothFold-v0's pixels at the same budget is the committed
``benchmarks/results/rl-budget/ppo/ClothFold-v0``."""


def run_folder(run: BaselineRun, task: str, root: Path = ROOT) -> Path:
    return root / run.label / task / "seed0"


def standing(folder: Path) -> dict:
    """Where a run folder stands: ``steps``, ``budget`` (None before it starts), ``finished``,
    ``wall_h`` and ``cpu_h``."""
    from cloth_eval.rl_models import run_config

    if not (folder / "config.json").is_file():
        return {"steps": 0, "budget": None, "finished": False, "wall_h": 0.0, "cpu_h": 0.0}
    cfg = run_config(folder)
    steps = int(cfg.get("num_timesteps", 0))
    return {"steps": steps, "budget": int(cfg["total_timesteps"]), "wall_h": cfg.get("train_wall_s", 0.0) / 3600,
            "cpu_h": cfg.get("train_cpu_s", 0.0) / 3600,
            "finished": "sha256" in cfg and steps >= int(cfg["total_timesteps"])}


def main(argv: Sequence[str] | None = None) -> int:
    from cloth_eval import rl
    from cloth_eval.plots import learning_curves
    from cloth_eval.rl_models import export_model

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    labels = [r.label for r in RUNS]
    p.add_argument("--only", choices=labels, action="append", help="train this group only (repeatable)")
    p.add_argument("--status", action="store_true", help="print where each run stands and exit")
    p.add_argument("--root", type=Path, default=ROOT, help="the runs' root folder")
    a = p.parse_args(argv)
    runs = [r for r in RUNS if not a.only or r.label in a.only]
    for run in runs:
        for task in run.tasks:
            folder = run_folder(run, task, a.root)
            if not a.status and not standing(folder)["finished"]:
                hp = None if run.hyperparams is None else rl.HYPERPARAMS_DIR / run.hyperparams
                print(rl.run_line(rl.train(run.algo, task, folder, hyperparams=hp, resume=True)), flush=True)
            s = standing(folder)
            budget = "not started" if s["budget"] is None else f"{s['steps']:,} / {s['budget']:,} steps"
            print(f"{run.label:10s} {task:22s} {budget:24s} {s['wall_h']:5.2f} h wall {s['cpu_h']:5.2f} h CPU"
                  + ("  finished" if s["finished"] else ""), flush=True)
            if s["finished"] and not a.status:
                export_model(folder, EXPORTS / run.label / task)
    if not a.status:
        tasks = [t for t in cloth_envs.task_ids() if any(t in r.tasks for r in RUNS)]
        print(f"wrote {learning_curves(a.root, tasks, labels, EXPORTS / 'learning_curves.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(run_cli(main))

"""Every method on every task, same held-out seeds, one table (success with 95% bootstrap
intervals / mean normalized performance).

    python -m scripts.compare_methods [--tasks all] [--seeds 2000-2019] [--methods expert how ppo ...] \
        [--out outputs/compare] [--rl outputs/rl] [--dicts outputs/dicts]

Methods (:mod:`cloth_eval.policies`): the servos read ``<dicts>/<task>-how+hog.npz`` (built when
missing: expert demonstrations of training seeds 0-19, 5000 pairs, 300 words, as in the README),
with the gains chosen on validation seeds 500-509 (:data:`GAINS`) and the task's own goal mode;
``ppo`` / ``sac`` read ``<rl>/<algo>/<task>/seed0`` (``python -m scripts.train_rl``) and are left
out where no run exists. Each (task, method) result is written to ``<out>/<task>/<method>.json``
and reused on the next call (delete it to re-run); the table goes to ``<out>/table.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Sequence

from cloth_eval.episodes import evaluate, format_result
from cloth_eval.reports import write_json
from cloth_eval.seeds import TEST_SEEDS, parse_seeds
from cloth_eval.tables import markdown_table

METHODS = ("how", "interaction", "broyden", "ppo", "sac", "random", "zero", "expert")
LABELS = {"how": "HOW+HOG dictionary servo", "interaction": "interaction-matrix servo (L+)",
          "broyden": "Broyden servo", "ppo": "PPO (SB3, pixels)", "sac": "SAC (SB3, pixels)",
          "random": "random (uniform)", "zero": "do nothing", "expert": "scripted expert (privileged)"}
GAINS = {"ClothFlatten-v0": 4.0, "ClothPlace-v0": 0.5, "ClothFold-v0": 2.0,
         "ClothHumanFold-v0": 1.0, "ClothHumanShirt-v0": 1.0, "ClothHumanStretch-v0": 1.0}
"""Servo gains chosen on validation seeds 500-509 (by mean normalized performance among 0.5-4)."""


def dictionary_for(task: str, dicts: Path, datasets: Path) -> Path:
    """The task's HOW+HOG dictionary, built from expert demonstrations of seeds 0-19 if missing."""
    from cloth_eval.datasets import collect, default_dataset_id, resolve_dataset
    from cloth_eval.dictionaries import build_from_trajectories, load_training_data
    from cloth_eval.episodes import single_thread

    path = dicts / f"{task}-how+hog.npz"
    if path.is_file():
        return path
    seeds = list(range(20))
    ds_id = default_dataset_id(task, "expert", seeds)
    try:
        resolve_dataset(ds_id, datasets)
    except FileNotFoundError:
        collect(task, seeds, "expert", datasets, ds_id)
    with single_thread():
        trajs, meta = load_training_data([str(resolve_dataset(ds_id, datasets))])
        vfd, _, _ = build_from_trajectories(trajs, meta, "how+hog", n_pairs=5000, n_words=300, seed=0)
    path.parent.mkdir(parents=True, exist_ok=True)
    vfd.save(path)
    return path


def params_for(method: str, task: str, args: argparse.Namespace) -> dict[str, Any] | None:
    """The method's parameters on ``task``, or None where its inputs do not exist."""
    if method in ("how", "interaction", "broyden"):
        return {"dictionary": str(dictionary_for(task, args.dicts, args.datasets)), "gain": GAINS.get(task)}
    if method in ("ppo", "sac"):
        run = args.rl / method / task / "seed0"
        return {"model": str(run)} if (run / "config.json").is_file() and (run / "best_model.zip").is_file() else None
    return {}


def main(argv: Sequence[str] | None = None) -> int:
    import cloth_envs

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--tasks", nargs="+", default=["all"])
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    p.add_argument("--seeds", default=f"{TEST_SEEDS[0]}-{TEST_SEEDS[-1]}")
    p.add_argument("--out", type=Path, default=Path("outputs/compare"))
    p.add_argument("--rl", type=Path, default=Path("outputs/rl"))
    p.add_argument("--dicts", type=Path, default=Path("outputs/dicts"))
    p.add_argument("--datasets", type=Path, default=Path("outputs/datasets"))
    a = p.parse_args(argv)
    tasks = cloth_envs.task_ids() if a.tasks == ["all"] else a.tasks
    seeds = parse_seeds(a.seeds)
    results = {}
    for task in tasks:
        for method in a.methods:
            path = a.out / task / f"{method}.json"
            if path.is_file():
                res = json.loads(path.read_text())
                if res["seeds"] == seeds:
                    results[(task, method)] = res
                    continue
            params = params_for(method, task, a)
            if params is None:
                print(f"{task} {method}: no trained run, left out")
                continue
            res = evaluate(task, method, seeds, params=params)
            write_json(path, res)
            results[(task, method)] = res
            print(format_result(res))
    table = markdown_table(results, tasks, [m for m in a.methods if any(k[1] == m for k in results)], LABELS)
    (a.out / "table.md").parent.mkdir(parents=True, exist_ok=True)
    (a.out / "table.md").write_text(table + "\n")
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The paper's offline metric: how often the dictionary velocity points toward the goal configuration.

    python -m scripts.offline_direction --train-dataset cloth/fold-expert-s0-19-v0 \
        --dataset cloth/fold-expert-s2000-2009-v0 [--train-dataset ... --dataset ... (other tasks)] \
        [--features hog,color,how,how+hog] [--dictionary dict.npz] [--goal env|last] [--out stem]

For each task (datasets are grouped by their env id) and each feature, one dictionary is built from
the same training data (same frames, same pair sampling seed, same size); then, on held-out
trajectories (seeds disjoint from the training seeds: checked), each frame counts as a hit when the
predicted velocity ``v(s_t, s*)`` has a positive cosine with ``r* - r_t`` (``how_policy.policy.
direction_accuracy``). Goal ``env`` (default): ``s* = s(I*)`` of the goal image the env renders
for that seed and ``r*`` its goal gripper configuration, as in closed loop; ``last``: the
trajectory's last frame and configuration. ``--dictionary`` adds an already built dictionary
(its own feature) to its task's rows.

Prints a table beside the paper's (Table "Comparison between Deformable Features", benchmarks
4/5/6 = flatten/place/fold) and writes ``<out>.json`` / ``<out>.csv``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from cloth_eval.datasets import DEFAULT_OUTPUTS, Trajectory, attach_goal_images, load_dataset, load_trajectories
from cloth_eval.dictionaries import build_from_trajectories, load_training_data, trajectory_features
from cloth_eval.episodes import single_thread, task_name
from cloth_eval.reports import write_csv, write_json

PAPER = {  # percent, Jia et al. 2018, Table "Comparison between Deformable Features"
    "hog": {"ClothFlatten-v0": 71.44, "ClothPlace-v0": 67.31, "ClothFold-v0": 82.62},
    "color": {"ClothFlatten-v0": 62.87, "ClothPlace-v0": 53.67, "ClothFold-v0": 97.04},
    "how": {"ClothFlatten-v0": 92.21, "ClothPlace-v0": 71.97, "ClothFold-v0": 85.57},
    "how+hog": {"ClothFlatten-v0": 94.53, "ClothPlace-v0": 84.08, "ClothFold-v0": 95.08},
}
BENCHMARK = {"ClothFlatten-v0": 4, "ClothPlace-v0": 5, "ClothFold-v0": 6}
DEFAULT_FEATURES = ("hog", "color", "how", "how+hog")


def held_out_accuracy(dictionary, feature, trajs: Sequence[Trajectory], goal: str = "env", rho: float = 0.1,
                      max_atoms: int | None = 32, progress: bool = False,
                      features: Sequence[np.ndarray] | None = None) -> dict[str, Any]:
    """Direction accuracy of ``dictionary`` (with its fitted ``feature``) on ``trajs``."""
    from how_policy.policy import DictionaryServoPolicy, direction_accuracy

    if goal not in ("env", "last"):
        raise ValueError(f"goal must be 'env' or 'last', got {goal!r}")
    n_frames, n_traj = int(sum(len(t) for t in trajs)), len(trajs)
    if not np.any(np.linalg.norm(dictionary.delta_s, axis=1) > 0):
        # the feature did not change on any training frame (e.g. the colour histogram of a uniformly
        # coloured cloth): the servo output is always zero, which never points toward the goal
        return {"accuracy": 0.0, "n_frames": n_frames, "n_trajectories": n_traj,
                "note": "constant feature on the training data: all word feature changes are zero"}
    controller = DictionaryServoPolicy(dictionary, None, rho=rho, max_atoms=max_atoms)
    if features is None:
        features = trajectory_features(feature, trajs, progress=progress, desc="held-out features")
    configs = [t.configs for t in trajs]
    if goal == "env":
        if any(t.goal_image is None for t in trajs):
            raise ValueError("goal='env' needs the goal images (load_trajectories(..., with_goal_images=True))")
        gs = [np.asarray(feature(t.goal_image), np.float32) for t in trajs]
        gr = [t.goal_config for t in trajs]
        acc = direction_accuracy(controller, features, configs, gs, gr)
    else:
        acc = direction_accuracy(controller, features, configs)
    return {"accuracy": float(acc), "n_frames": n_frames, "n_trajectories": n_traj}


def run(train: Sequence[str], held_out: Sequence[str], features: Sequence[str] = DEFAULT_FEATURES, *,
        dictionaries: Sequence[str] = (), root: str | None = None, n_pairs: int = 5000, n_words: int = 300,
        seed: int = 0, fit_frames: int = 64, goal: str = "env", rho: float = 0.1, max_atoms: int | None = 32,
        progress: bool = True, save_dir: str | Path | None = None) -> list[dict[str, Any]]:
    """Rows ``{env_id, feature, accuracy, paper, ...}`` for every task with training and held-out data."""
    from how_policy.dictionary import VisualFeedbackDictionary
    from how_policy.features import feature_from_config

    def by_env(specs: Sequence[str]) -> dict[str, list[str]]:
        out: dict[str, list[str]] = defaultdict(list)
        for s in specs:
            out[task_name(load_dataset(s, root)[1]["env_id"])].append(s)
        return out

    train_by, test_by = by_env(train), by_env(held_out)
    extra_by: dict[str, list[str]] = defaultdict(list)
    for path in dictionaries:
        env_id = VisualFeedbackDictionary.load(path).meta.get("env_id")
        if env_id is None:
            raise ValueError(f"{path}: the dictionary's meta has no env_id")
        extra_by[task_name(env_id)].append(path)
    rows = []
    for env in sorted(set(train_by) & set(test_by), key=lambda e: BENCHMARK.get(e, 99)):
        trajs, meta = load_training_data(train_by[env], root)
        test: list[Trajectory] = []
        for s in test_by[env]:
            t, m = load_trajectories(s, root)
            if goal == "env":
                attach_goal_images(t, m)
            test += t
        overlap = sorted(set(meta["train_seeds"]) & {t.seed for t in test})
        if overlap:
            raise ValueError(f"{env}: held-out seeds overlap the training seeds: {overlap[:10]}")
        for name in features:
            t0 = time.perf_counter()
            vfd, feat, _ = build_from_trajectories(trajs, meta, name, n_pairs=n_pairs, n_words=n_words, seed=seed,
                                                   fit_frames=fit_frames, progress=progress)
            if save_dir is not None:
                Path(save_dir).mkdir(parents=True, exist_ok=True)
                vfd.save(Path(save_dir) / f"{env}-{name}.npz")
            res = held_out_accuracy(vfd, feat, test, goal, rho, max_atoms, progress)
            rows.append({"env_id": env, "benchmark": BENCHMARK.get(env), "feature": name, **res,
                         "paper": PAPER.get(name, {}).get(env), "n_words": vfd.n_words,
                         "train_seeds": f"{meta['train_seeds'][0]}-{meta['train_seeds'][-1]}",
                         "test_seeds": f"{min(t.seed for t in test)}-{max(t.seed for t in test)}",
                         "dictionary": "built", "seconds": round(time.perf_counter() - t0, 1)})
            if progress:
                print(f"  {env} {name}: {100 * res['accuracy']:.2f}%", file=sys.stderr)
        for path in extra_by.get(env, []):
            vfd = VisualFeedbackDictionary.load(path)
            overlap = sorted(set(vfd.meta.get("train_seeds", [])) & {t.seed for t in test})
            if overlap:
                raise ValueError(f"{path}: held-out seeds overlap its training seeds: {overlap[:10]}")
            feat = feature_from_config(vfd.feature_config)
            res = held_out_accuracy(vfd, feat, test, goal, rho, max_atoms, progress)
            name = vfd.meta.get("feature", feat.name)
            rows.append({"env_id": env, "benchmark": BENCHMARK.get(env), "feature": name, **res,
                         "paper": PAPER.get(name, {}).get(env), "n_words": vfd.n_words,
                         "test_seeds": f"{min(t.seed for t in test)}-{max(t.seed for t in test)}",
                         "dictionary": str(path)})
    if not rows:
        raise ValueError("no task has both training and held-out datasets")
    return rows


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    envs = sorted({r["env_id"] for r in rows}, key=lambda e: BENCHMARK.get(e, 99))
    feats = list(dict.fromkeys(r["feature"] + ("" if r["dictionary"] == "built" else " (given)") for r in rows))
    cell = {(r["env_id"], r["feature"] + ("" if r["dictionary"] == "built" else " (given)")): r for r in rows}
    head = "| feature | " + " | ".join(f"{task_name(e)} (bench. {BENCHMARK.get(e, '?')}): ours / paper" for e in envs) + " |"
    lines = [head, "|" + "---|" * (len(envs) + 1)]
    for f in feats:
        cells = []
        for e in envs:
            r = cell.get((e, f))
            if r is None:
                cells.append("-")
                continue
            paper = f"{r['paper']:.2f}%" if r.get("paper") is not None else "-"
            cells.append(f"{100 * r['accuracy']:.2f}% / {paper}")
        lines.append(f"| {f} | " + " | ".join(cells) + " |")
    n = {e: next(r for r in rows if r["env_id"] == e) for e in envs}
    lines.append("| held-out frames | " + " | ".join(f"{n[e]['n_frames']} ({n[e]['n_trajectories']} traj.)" for e in envs) + " |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--train-dataset", action="append", required=True, help="training dataset (repeatable)")
    p.add_argument("--dataset", action="append", required=True, help="held-out dataset (repeatable)")
    p.add_argument("--dictionary", action="append", default=[], help="also evaluate this dictionary")
    p.add_argument("--datasets-root", default=None)
    p.add_argument("--features", default=",".join(DEFAULT_FEATURES))
    p.add_argument("--n-pairs", type=int, default=5000)
    p.add_argument("--n-words", type=int, default=300)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fit-frames", type=int, default=64)
    p.add_argument("--goal", choices=["env", "last"], default="env")
    p.add_argument("--rho", type=float, default=0.1)
    p.add_argument("--max-atoms", type=int, default=32)
    p.add_argument("--save-dictionaries", default=None, help="folder to keep the built dictionaries")
    p.add_argument("--out", default=str(DEFAULT_OUTPUTS / "offline_direction"), help="output stem")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    feats = [f.strip() for f in a.features.split(",") if f.strip()]
    t0 = time.perf_counter()
    with single_thread():
        rows = run(a.train_dataset, a.dataset, feats, dictionaries=a.dictionary, root=a.datasets_root,
                   n_pairs=a.n_pairs, n_words=a.n_words, seed=a.seed, fit_frames=a.fit_frames, goal=a.goal,
                   rho=a.rho, max_atoms=a.max_atoms, progress=not a.quiet, save_dir=a.save_dictionaries)
    stem = Path(a.out)
    settings = {k: v for k, v in vars(a).items() if k != "quiet"}
    write_json(stem.with_suffix(".json"), {"settings": settings, "rows": rows,
                                           "wall_s": round(time.perf_counter() - t0, 1)})
    write_csv(stem.with_suffix(".csv"), rows)
    print(f"Direction accuracy on held-out frames (goal: {a.goal}; {a.n_words} words from {a.n_pairs} pairs)")
    print(format_table(rows))
    print(f"wrote {stem.with_suffix('.json')} and {stem.with_suffix('.csv')} ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

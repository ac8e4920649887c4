"""The paper's offline metric (direction accuracy) under three goal protocols, beside a
nearest-neighbour and a constant-direction baseline.

    python -m benchmarks.offline_direction --train-dataset cloth/fold-expert-s0-19-v0 \
        --dataset cloth/fold-expert-s2000-2009-v0 [--train-dataset ... --dataset ... (other tasks)] \
        [--features hog,color,how,how+hog] [--protocols pairs,next,final] [--out stem]
    python -m benchmarks.offline_direction --study --train-dataset cloth/flatten-expert-s0-19-v0 \
        --dataset cloth/flatten-expert-s2000-2009-v0     # velocity error vs dictionary size and α

For each task (datasets are grouped by their env id) and each feature, one dictionary is built from
the training datasets (same frames, same pair-sampling seed, same size); the held-out datasets'
seeds must be disjoint from the training seeds (checked). Prints one table per protocol, the
paper's figures (Table "Comparison between Deformable Features", benchmarks 4/5/6 =
flatten/place/fold) beside the dictionary rows, and writes ``<out>.json`` / ``<out>.csv``.

The paper's offline metric, under three goal protocols and beside two baselines.

A *query* is a current feature ``s``, a goal feature ``s*`` and the configuration change toward
the goal ``d = r* - r``; a predictor gives a velocity ``v(s, s*)`` and scores a hit when
``cos(v, d) > 0`` (the paper's direction accuracy). Queries come from held-out trajectories
(seeds disjoint from the training seeds: checked) under one of three protocols:

* ``final``: every frame, toward the episode's goal (the goal image the env renders for the seed
  and its goal configuration r*), as in closed loop. The goal is nearly the same for every
  episode of a task, so a constant direction already scores high here: this protocol barely
  measures the features.
* ``next``: every frame toward the next frame of the same trajectory (one control step ahead).
* ``pairs``: random pairs (i, j), i != j, of frames of the same trajectory (as many as it has
  frames, seeded): frame i toward frame j. The direction changes from query to query, so only a
  predictor that reads the images scores well: the discriminative protocol.

Predictors, all on the same queries: ``dictionary`` (the visual feedback dictionary servo's
velocity, one dictionary per feature built from the same training data), ``nearest`` (the ``d``
of the training query whose feature error ``s - s*`` is nearest, in the same feature space;
training queries are built from the training trajectories by the same protocol) and
``constant`` (the mean unit ``d`` of the training queries; it reads no image).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

import cloth_envs
from cloth_eval.cli import run_cli
from cloth_eval.datasets import DEFAULT_OUTPUTS, Trajectory, load_dataset, load_trajectories
from cloth_eval.dictionaries import (
    build_from_trajectories,
    load_training_data,
    needs_background,
    set_trajectory_background,
    trajectory_features,
)
from cloth_eval.envs import task_name
from cloth_eval.episodes import single_thread
from cloth_eval.reports import write_csv, write_json
from cloth_eval.settings import DictionarySettings, add_arguments, from_arguments
from how_policy.settings import Coding, HowSettings

PROTOCOLS = ("pairs", "next", "final")
PREDICTORS = ("dictionary", "nearest", "constant")
PAPER = {  # percent, Jia et al. 2018, Table "Comparison between Deformable Features"
    "hog": {"ClothFlatten-v0": 71.44, "ClothPlace-v0": 67.31, "ClothFold-v0": 82.62},
    "color": {"ClothFlatten-v0": 62.87, "ClothPlace-v0": 53.67, "ClothFold-v0": 97.04},
    "how": {"ClothFlatten-v0": 92.21, "ClothPlace-v0": 71.97, "ClothFold-v0": 85.57},
    "how+hog": {"ClothFlatten-v0": 94.53, "ClothPlace-v0": 84.08, "ClothFold-v0": 95.08},
}
BENCHMARK = {t: cloth_envs.TASKS[t].benchmark for t in cloth_envs.task_ids("robot")}  # the paper's numbering
DEFAULT_FEATURES = ("hog", "color", "how", "how+hog")
MIN_DISTANCE = 1e-6
"""Queries with ``|d|`` at or below this (metres) are skipped: no direction to point at."""


@dataclass
class Queries:
    s: np.ndarray  # (Q, D) current features
    g: np.ndarray  # (Q, D) goal features
    d: np.ndarray  # (Q, 6) r* - r


def make_queries(features: Sequence[np.ndarray], trajs: Sequence[Trajectory], protocol: str, *,
                 goal_features: Sequence[np.ndarray] | None = None, seed: int = 0) -> Queries:
    """The queries of ``trajs`` (with per-frame ``features``) under ``protocol``."""
    if protocol not in PROTOCOLS:
        raise ValueError(f"protocol must be one of {PROTOCOLS}, got {protocol!r}")
    if protocol == "final" and goal_features is None:
        raise ValueError("protocol 'final' needs goal_features (the trajectories' goal images' features)")
    rng = np.random.default_rng(seed)
    s, g, d = [], [], []
    for k, (f, t) in enumerate(zip(features, trajs)):
        n = len(t)
        if protocol == "final":
            i = np.arange(n)
            s.append(f[i])
            g.append(np.broadcast_to(goal_features[k], f[i].shape))
            d.append(t.goal_config[None] - t.configs[i])
            continue
        if protocol == "next":
            i, j = np.arange(n - 1), np.arange(1, n)
        else:
            i = rng.integers(0, n, n)
            j = (i + rng.integers(1, n, n)) % n  # j != i
        s.append(f[i])
        g.append(f[j])
        d.append(t.configs[j] - t.configs[i])
    q = Queries(np.concatenate(s).astype(np.float32), np.concatenate(g).astype(np.float32), np.concatenate(d))
    keep = np.linalg.norm(q.d, axis=1) > MIN_DISTANCE
    return Queries(q.s[keep], q.g[keep], q.d[keep])


def hit_rate(v: np.ndarray, d: np.ndarray) -> float:
    """Share of queries with ``cos(v, d) > 0``."""
    return float(np.mean(np.einsum("bi,bi->b", np.asarray(v, np.float64), d) > 0))


def nearest_directions(train: Queries, test: Queries, chunk: int = 512) -> np.ndarray:
    """For each test query, ``d`` of the training query with the nearest feature error."""
    a = (train.s - train.g).astype(np.float32)
    a2 = np.einsum("ij,ij->i", a, a)
    out = np.empty_like(test.d)
    for lo in range(0, len(test.d), chunk):
        b = (test.s[lo:lo + chunk] - test.g[lo:lo + chunk]).astype(np.float32)
        dist = a2[None] - 2.0 * b @ a.T  # + |b|^2, the same for every candidate
        out[lo:lo + chunk] = train.d[np.argmin(dist, axis=1)]
    return out


def constant_direction(train: Queries) -> np.ndarray:
    """The mean unit ``d`` of the training queries."""
    return (train.d / np.linalg.norm(train.d, axis=1, keepdims=True)).mean(axis=0)


def dictionary_directions(dictionary: Any, test: Queries, coding: Coding | None = None,
                          chunk: int = 256) -> np.ndarray | None:
    """The dictionary servo's velocities with its ``coding`` settings (None: the defaults); None when every
    word has ``Δs = 0`` (a constant feature)."""
    from how_policy.policy import DictionaryServoPolicy

    if not np.any(np.linalg.norm(dictionary.delta_s, axis=1) > 0):
        return None
    controller = DictionaryServoPolicy(dictionary, None, settings=HowSettings(coding=coding or Coding()))
    return np.concatenate([controller.velocity(test.s[lo:lo + chunk], test.g[lo:lo + chunk])
                           for lo in range(0, len(test.d), chunk)])


def _goal_features(feature: Any, trajs: Sequence[Trajectory]) -> list[np.ndarray]:
    if any(t.goal_image is None for t in trajs):
        raise ValueError("protocol 'final' needs the goal images (load_trajectories(..., with_goal_images=True))")
    out = []
    for t in trajs:
        set_trajectory_background(feature, t)  # the goal is seen in its own episode's scene
        out.append(np.asarray(feature(t.goal_image), np.float32))
    return out


def run(train: Sequence[str], held_out: Sequence[str], features: Sequence[str] = DEFAULT_FEATURES, *,
        protocols: Sequence[str] = PROTOCOLS, root: str | None = None, build: DictionarySettings | None = None,
        coding: Coding | None = None, progress: bool = True) -> list[dict[str, Any]]:
    """Rows ``{env_id, protocol, predictor, feature, accuracy, n_queries, paper, ...}`` for every task
    with training and held-out datasets; baselines and dictionaries are scored on the same queries.
    ``build``: the dictionaries' build settings, each feature of ``features`` in turn (None: the defaults);
    ``coding``: the dictionary servo's coding settings (None: the defaults)."""
    build = build or DictionarySettings()
    seed = build.seed
    for p in protocols:
        if p not in PROTOCOLS:
            raise ValueError(f"protocols: {p!r} is not one of {PROTOCOLS}")

    def by_env(specs: Sequence[str]) -> dict[str, list[str]]:
        out: dict[str, list[str]] = defaultdict(list)
        for s in specs:
            out[task_name(load_dataset(s, root)[1]["env_id"])].append(s)
        return out

    train_by, test_by = by_env(train), by_env(held_out)
    rows: list[dict[str, Any]] = []
    for env in sorted(set(train_by) & set(test_by), key=lambda e: BENCHMARK.get(e, 99)):
        images = "final" in protocols or any(needs_background(name) for name in features)
        trajs, meta = load_training_data(train_by[env], root, with_goal_images=images)
        test: list[Trajectory] = []
        for s in test_by[env]:  # each held-out dataset regenerated with its own env arguments
            test += load_trajectories(s, root, with_goal_images=images)[0]
        overlap = sorted(set(meta["train_seeds"]) & {t.seed for t in test})
        if overlap:
            raise ValueError(f"{env}: held-out seeds overlap the training seeds: {overlap[:10]}")
        seeds = f"{min(t.seed for t in test)}-{max(t.seed for t in test)}"
        constant_done: set[str] = set()
        for name in features:
            t0 = time.perf_counter()
            vfd, feat, train_f = build_from_trajectories(trajs, meta, dataclasses.replace(build, feature=name),
                                                         progress=progress)
            test_f = trajectory_features(feat, test, progress=progress, desc=f"held-out {name}")
            for protocol in protocols:
                kw: dict[str, Any] = {"seed": seed}
                tr_kw: dict[str, Any] = {"seed": seed + 1}  # other pairs than the held-out draw
                if protocol == "final":
                    kw["goal_features"] = _goal_features(feat, test)
                    tr_kw["goal_features"] = _goal_features(feat, trajs)
                q_test = make_queries(test_f, test, protocol, **kw)
                q_train = make_queries(train_f, trajs, protocol, **tr_kw)
                base = {"env_id": env, "benchmark": BENCHMARK.get(env), "protocol": protocol,
                        "n_queries": int(len(q_test.d)), "n_trajectories": len(test), "test_seeds": seeds,
                        "train_seeds": f"{meta['train_seeds'][0]}-{meta['train_seeds'][-1]}"}
                v = dictionary_directions(vfd, q_test, coding)
                rows.append({**base, "predictor": "dictionary", "feature": name,
                             "accuracy": 0.0 if v is None else hit_rate(v, q_test.d),
                             "note": "constant feature: every word has zero feature change" if v is None else "",
                             "paper": PAPER.get(name, {}).get(env), "n_words": vfd.n_words})
                rows.append({**base, "predictor": "nearest", "feature": name,
                             "accuracy": hit_rate(nearest_directions(q_train, q_test), q_test.d)})
                if protocol not in constant_done:  # reads no image: once per protocol (same queries)
                    constant_done.add(protocol)
                    c = constant_direction(q_train)
                    rows.append({**base, "predictor": "constant", "feature": "-",
                                 "accuracy": hit_rate(np.broadcast_to(c, q_test.d.shape), q_test.d)})
            if progress:
                acc = ", ".join(f"{r['protocol']} {100 * r['accuracy']:.1f}%" for r in rows
                                if r["env_id"] == env and r["feature"] == name and r["predictor"] == "dictionary")
                print(f"  {env} {name}: {acc} ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    if not rows:
        raise ValueError("no task has both training and held-out datasets")
    return rows


def format_tables(rows: Sequence[dict[str, Any]]) -> str:
    """One Markdown table per protocol (``pairs`` first): predictor x feature rows, task columns,
    the paper's figure beside each dictionary row."""
    envs = sorted({r["env_id"] for r in rows}, key=lambda e: BENCHMARK.get(e, 99))
    out = []
    for protocol in [p for p in PROTOCOLS if any(r["protocol"] == p for r in rows)]:
        sub = [r for r in rows if r["protocol"] == protocol]
        keys = list(dict.fromkeys((r["predictor"], r["feature"]) for r in sub))
        keys.sort(key=lambda k: (PREDICTORS.index(k[0]), k[1]))
        cell = {(r["env_id"], r["predictor"], r["feature"]): r for r in sub}
        head = "| predictor | feature | " + " | ".join(
            f"{task_name(e)}" + (f" (bench. {BENCHMARK[e]})" if e in BENCHMARK else "") for e in envs) + " |"
        lines = [f"Protocol `{protocol}`:", "", head, "|---|---|" + "---|" * len(envs)]
        for pred, feat in keys:
            cells = []
            for e in envs:
                r = cell.get((e, pred, feat))
                if r is None:
                    cells.append("-")
                    continue
                paper = f" / paper {r['paper']:.1f}%" if pred == "dictionary" and r.get("paper") is not None else ""
                cells.append(f"{100 * r['accuracy']:.1f}%{paper}")
            lines.append(f"| {pred} | {feat} | " + " | ".join(cells) + " |")
        n = {e: next(r for r in sub if r["env_id"] == e) for e in envs if any(r["env_id"] == e for r in sub)}
        lines.append("| queries | | " + " | ".join(
            f"{n[e]['n_queries']} ({n[e]['n_trajectories']} traj.)" if e in n else "-" for e in envs) + " |")
        out.append("\n".join(lines))
    return "\n\n".join(out)


# --------------------------------------------------------------------------------------------
# the parameter study: velocity error against dictionary size and sparsity
# --------------------------------------------------------------------------------------------
STUDY_SIZES = (25, 50, 100, 200, 400)
STUDY_RHOS = (0.01, 0.05, 0.1, 0.3)


def velocity_error_study(train: Sequence[str], held_out: Sequence[str], build: DictionarySettings | None = None, *,
                         sizes: Sequence[int] = STUDY_SIZES, rhos: Sequence[float] = STUDY_RHOS,
                         root: str | None = None, coding: Coding | None = None,
                         progress: bool = True) -> list[dict[str, Any]]:
    """The paper's parameter study: the velocity error ``|v - v*|`` on held-out one-step pairs
    (``v* = (r_{t+1} - r_t) C_fr``, ``v`` the dictionary's decoding of ``(s_{t+1} - s_t) C_fr``,
    the same rates the words hold) for dictionaries of each size in ``sizes`` (K-means over the
    same ``n_pairs`` sampled pairs) and each relative penalty ``rho`` (``α_t = rho |Dᵀe|_∞``; the
    paper's α; ``coding``'s other settings, None: the defaults). Also the error of the zero velocity (the
    scale) per row."""
    from how_policy.sparse import SparseCoder

    coding, build = coding or Coding(), build or DictionarySettings()
    feature = build.feature
    trajs, meta = load_training_data(list(train), root, with_goal_images=needs_background(feature))
    test: list[Trajectory] = []
    for s in held_out:  # each held-out dataset regenerated with its own env arguments
        test += load_trajectories(s, root, with_goal_images=needs_background(feature))[0]
    overlap = sorted(set(meta["train_seeds"]) & {t.seed for t in test})
    if overlap:
        raise ValueError(f"held-out seeds overlap the training seeds: {overlap[:10]}")
    rate = float(meta["control_rate"])
    rows = []
    train_f = test_f = None
    for n in sizes:
        vfd, feat, train_f = build_from_trajectories(trajs, meta, dataclasses.replace(build, n_words=int(n)),
                                                     progress=progress, features=train_f)
        if test_f is None:
            test_f = trajectory_features(feat, test, progress=progress, desc="held-out")
            q = make_queries(test_f, test, "next")
            s_dot, v_star = (q.g - q.s) * rate, q.d * rate
        for rho in rhos:
            coder = SparseCoder(vfd.delta_s, vfd.delta_r, rho=float(rho), alpha=coding.alpha, solver=coding.solver,
                                max_atoms=coding.max_atoms)
            v = np.concatenate([coder.decode(s_dot[lo:lo + 256]) for lo in range(0, len(s_dot), 256)])
            err = np.linalg.norm(v - v_star, axis=1)
            rows.append({"env_id": meta["env_id"], "feature": feature, "n_words": int(vfd.n_words),
                         "rho": float(rho), "velocity_error": float(err.mean()),
                         "velocity_error_median": float(np.median(err)),
                         "zero_velocity_error": float(np.linalg.norm(v_star, axis=1).mean()),
                         "n_queries": int(len(err)), "n_pairs": build.n_pairs})
        if progress:
            best = min(r["velocity_error"] for r in rows if r["n_words"] == vfd.n_words)
            print(f"  {vfd.n_words} words: best velocity error {best:.4f} m/s", file=sys.stderr)
    return rows


def plot_velocity_error(rows: Sequence[dict[str, Any]], out: str) -> str:
    """Velocity error against dictionary size, one line per ``rho`` (the paper's figure)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    for rho in sorted({r["rho"] for r in rows}):
        pts = sorted((r["n_words"], r["velocity_error"]) for r in rows if r["rho"] == rho)
        ax.plot(*zip(*pts), marker="o", label=f"α = {rho:g} |Dᵀe|∞")
    ax.axhline(rows[0]["zero_velocity_error"], color="k", ls="--", lw=0.8, label="zero velocity")
    ax.set_xscale("log")
    sizes = sorted({r["n_words"] for r in rows})
    ax.minorticks_off()
    ax.set_xticks(sizes, [str(n) for n in sizes])
    ax.set_xlabel("dictionary size N (words)")
    ax.set_ylabel("mean |v - v*| (m/s)")
    ax.set_title(f"{task_name(rows[0]['env_id'])}, {rows[0]['feature']}, held-out one-step pairs", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--train-dataset", action="append", required=True, help="training dataset (repeatable)")
    p.add_argument("--dataset", action="append", required=True, help="held-out dataset (repeatable)")
    p.add_argument("--datasets-root", default=None)
    p.add_argument("--features", default=",".join(DEFAULT_FEATURES))
    p.add_argument("--protocols", default=",".join(PROTOCOLS))
    add_arguments(DictionarySettings, p, stage="build", exclude=("feature",))
    for setting in HowSettings.settings():
        if setting.group == "Coding":
            setting.add_argument(p)
    p.add_argument("--out", default=str(DEFAULT_OUTPUTS / "offline_direction"), help="output stem")
    p.add_argument("--study", action="store_true",
                   help="the parameter study instead: velocity error against --sizes and --rhos (one feature)")
    p.add_argument("--sizes", default=",".join(map(str, STUDY_SIZES)))
    p.add_argument("--rhos", default=",".join(map(str, STUDY_RHOS)))
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    a.build = from_arguments(DictionarySettings, a, stage="build")
    a.coding = Coding(**{s.name: getattr(a, s.name) for s in HowSettings.settings()
                         if s.group == "Coding" and getattr(a, s.name) is not None})
    if a.study:
        return _study(a)
    feats = [f.strip() for f in a.features.split(",") if f.strip()]
    protocols = [x.strip() for x in a.protocols.split(",") if x.strip()]
    t0 = time.perf_counter()
    with single_thread():
        rows = run(a.train_dataset, a.dataset, feats, protocols=protocols, root=a.datasets_root, build=a.build,
                   coding=a.coding, progress=not a.quiet)
    stem = Path(a.out)
    settings = {**{k: v for k, v in vars(a).items() if k not in ("quiet", "coding", "build")},
                "coding": dataclasses.asdict(a.coding)}
    write_json(stem.with_suffix(".json"), {"settings": settings, "rows": rows,
                                           "wall_s": round(time.perf_counter() - t0, 1)})
    write_csv(stem.with_suffix(".csv"), rows)
    print(f"Direction accuracy on held-out queries ({a.n_words} words from {a.n_pairs} pairs)\n")
    print(format_tables(rows))
    print(f"\nwrote {stem.with_suffix('.json')} and {stem.with_suffix('.csv')} ({time.perf_counter() - t0:.0f} s)")
    return 0


def _study(a: argparse.Namespace) -> int:
    feats = [f.strip() for f in a.features.split(",") if f.strip()]
    if len(feats) != 1:
        raise SystemExit(f"--study takes one feature (--features how+hog), got {feats}")
    t0 = time.perf_counter()
    with single_thread():
        rows = velocity_error_study(a.train_dataset, a.dataset, dataclasses.replace(a.build, feature=feats[0]),
                                    sizes=[int(x) for x in a.sizes.split(",")],
                                    rhos=[float(x) for x in a.rhos.split(",")], root=a.datasets_root,
                                    coding=a.coding, progress=not a.quiet)
    stem = Path(a.out)
    write_json(stem.with_suffix(".json"), {"settings": {**{k: v for k, v in vars(a).items()
                                                           if k not in ("coding", "build")},
                                                        "coding": dataclasses.asdict(a.coding)},
                                           "rows": rows,
                                           "wall_s": round(time.perf_counter() - t0, 1)})
    write_csv(stem.with_suffix(".csv"), rows)
    plot_velocity_error(rows, str(stem.with_suffix(".png")))
    print("| words | " + " | ".join(f"α = {r:g}" for r in sorted({r['rho'] for r in rows})) + " |")
    for n in sorted({r["n_words"] for r in rows}):
        print(f"| {n} | " + " | ".join(f"{r['velocity_error']:.4f}" for r in sorted(rows, key=lambda r: r["rho"])
                                       if r["n_words"] == n) + " |")
    print(f"zero velocity: {rows[0]['zero_velocity_error']:.4f} m/s; wrote {stem.with_suffix('.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(run_cli(main))

"""The paper's offline metric (direction accuracy) under three goal protocols, beside a
nearest-neighbour and a constant-direction baseline; see :mod:`cloth_eval.offline`.

    python -m scripts.offline_direction --train-dataset cloth/fold-expert-s0-19-v0 \
        --dataset cloth/fold-expert-s2000-2009-v0 [--train-dataset ... --dataset ... (other tasks)] \
        [--features hog,color,how,how+hog] [--protocols pairs,next,final] [--out stem]
    python -m scripts.offline_direction --study --train-dataset cloth/flatten-expert-s0-19-v0 \
        --dataset cloth/flatten-expert-s2000-2009-v0     # velocity error vs dictionary size and α

For each task (datasets are grouped by their env id) and each feature, one dictionary is built from
the training datasets (same frames, same pair-sampling seed, same size); the held-out datasets'
seeds must be disjoint from the training seeds (checked). Prints one table per protocol, the
paper's figures (Table "Comparison between Deformable Features", benchmarks 4/5/6 =
flatten/place/fold) beside the dictionary rows, and writes ``<out>.json`` / ``<out>.csv``.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path
from typing import Sequence

from cloth_eval.datasets import DEFAULT_OUTPUTS
from cloth_eval.episodes import single_thread
from cloth_eval.offline import (
    DEFAULT_FEATURES,
    PROTOCOLS,
    STUDY_RHOS,
    STUDY_SIZES,
    format_tables,
    plot_velocity_error,
    run,
    velocity_error_study,
)
from cloth_eval.reports import write_csv, write_json
from how_policy.settings import Coding, HowSettings
from cloth_eval.cli import run_cli


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--train-dataset", action="append", required=True, help="training dataset (repeatable)")
    p.add_argument("--dataset", action="append", required=True, help="held-out dataset (repeatable)")
    p.add_argument("--datasets-root", default=None)
    p.add_argument("--features", default=",".join(DEFAULT_FEATURES))
    p.add_argument("--protocols", default=",".join(PROTOCOLS))
    p.add_argument("--n-pairs", type=int, default=5000)
    p.add_argument("--n-words", type=int, default=300)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fit-frames", type=int, default=64)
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
    a.coding = Coding(**{s.name: getattr(a, s.name) for s in HowSettings.settings()
                         if s.group == "Coding" and getattr(a, s.name) is not None})
    if a.study:
        return _study(a)
    feats = [f.strip() for f in a.features.split(",") if f.strip()]
    protocols = [x.strip() for x in a.protocols.split(",") if x.strip()]
    t0 = time.perf_counter()
    with single_thread():
        rows = run(a.train_dataset, a.dataset, feats, protocols=protocols, root=a.datasets_root,
                   n_pairs=a.n_pairs, n_words=a.n_words, seed=a.seed, fit_frames=a.fit_frames, coding=a.coding,
                   progress=not a.quiet)
    stem = Path(a.out)
    settings = {**{k: v for k, v in vars(a).items() if k not in ("quiet", "coding")},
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
        rows = velocity_error_study(a.train_dataset, a.dataset, feats[0],
                                    sizes=[int(x) for x in a.sizes.split(",")],
                                    rhos=[float(x) for x in a.rhos.split(",")], root=a.datasets_root,
                                    n_pairs=a.n_pairs, seed=a.seed, fit_frames=a.fit_frames, coding=a.coding,
                                    progress=not a.quiet)
    stem = Path(a.out)
    write_json(stem.with_suffix(".json"), {"settings": {**{k: v for k, v in vars(a).items() if k != "coding"},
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

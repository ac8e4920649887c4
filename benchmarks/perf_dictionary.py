"""Dictionary build time: the lead place dictionary (60 expert demonstrations through the wide
camera, 15,000 final pairs, 500 words, goal-local words every 3rd frame) on one core, with K-means
on the full features and on their first ``--kmeans-dims`` principal components, side by side.

    python -m benchmarks.perf dictionary [--kmeans-dims 128] [--out outputs/perf/dictionary]

The demonstrations are recorded once under ``--out`` (the sweep's dataset cache) and reused; each
build runs in this process with one BLAS thread and is timed whole (feature fitting, every frame's
feature, pairs, clustering). Target: under 20 s a build.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
import warnings
from pathlib import Path

from benchmarks import records
from cloth_eval.cli import run_cli

TARGET_S = 20.0
LEAD_PLACE = {"seeds": "0-59", "n_pairs": 15000, "n_words": 500, "pairs": "final", "local_stride": 3, "seed": 0}


def lead_place_demonstrations(out: Path):
    """The lead place row's demonstrations (recorded under ``out`` if missing) and its dictionary settings."""
    from cloth_eval import sweep
    from cloth_eval.dictionaries import combine_training_data

    config = sweep.parse_config({
        "name": "perf-dictionary", "tasks": ["ClothPlace-v0"], "seeds": "2000", "conditions": [{"name": "default"}],
        "methods": [{"method": "how", "goal_mode": "sequence", "camera": "wide", "dictionary": LEAD_PLACE}],
    })
    job = next(c.dictionary for c in sweep.make_plan(config, out).cells if c.dictionary is not None)
    payload = job.payload()
    loaded = [sweep.collect_demonstrations(unit) for unit in sweep.demonstration_units(payload)]
    return combine_training_data(loaded), job.settings


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kmeans-dims", type=int, default=128)
    parser.add_argument("--out", type=Path, default=Path("outputs/perf/dictionary"))
    records.add_json_argument(parser)
    args = parser.parse_args(argv)

    from cloth_eval.dictionaries import build_from_trajectories
    from cloth_eval.episodes import single_thread

    (trajs, meta), s = lead_place_demonstrations(args.out)
    record = records.Record("dictionary")
    print(f"ClothPlace-v0 lead dictionary: {len(trajs)} demonstrations, {s.n_pairs} pairs, {s.n_words} words, one core")
    print(f"{'clustering':38s} {'build s':>8s} {'features s':>11s} {'k-means s':>10s} {'target / s':>11s}")
    for dims in (None, args.kmeans_dims):
        with single_thread(), warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            start = time.perf_counter()
            vfd, _, _ = build_from_trajectories(trajs, meta, dataclasses.replace(s, kmeans_dims=dims), progress=False)
            total = time.perf_counter() - start
        label = "K-means, full features" if dims is None else f"K-means, {dims} principal components"
        print(f"{label:38s} {total:8.1f} {vfd.meta['seconds_features']:11.1f} {vfd.meta['seconds_kmeans']:10.1f} "
              f"{TARGET_S / total:11.2f}")
        record.add("build_s", total, "s", TARGET_S, higher_is_better=False, task="ClothPlace-v0",
                   clustering="full" if dims is None else f"pca{dims}")
    record.finish(args.json)


if __name__ == "__main__":
    sys.exit(run_cli(main))

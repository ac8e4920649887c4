"""Speed benchmarks, printed as measured figures and ratios to the targets (not timed tests).

    python -m benchmarks.perf envs        # env steps/s, reset time, memory, scaling
    python -m benchmarks.perf features    # HOW/HOG/colour frames/s, fast path vs reference
    python -m benchmarks.perf controller  # sparse coding latency per step
    python -m benchmarks.perf peer        # ours vs PyBullet cloth side by side (extra: .[peer])
    python -m benchmarks.perf vector      # N envs: ClothVectorEnv vs AsyncVectorEnv, SubprocVecEnv
    python -m benchmarks.perf rl          # env steps/s during PPO / SAC learn(), 1 and 2 envs
    python -m benchmarks.perf observations  # env steps/s per obs_mode and with three cameras, against rgb
    python -m benchmarks.perf dictionary  # the lead place dictionary's build time, full and PCA K-means

Every suite prints each figure against its target (ratio >= 1 meets it) and writes a JSON record
(``--json PATH``, default ``outputs/perf/<suite>-<UTC timestamp>.json``) through
:mod:`benchmarks.records`; a new suite adds its module here and uses ``records.Record``.
"""

from __future__ import annotations

import importlib
import sys

from cloth_eval.cli import run_cli

SUITES = {"envs": "benchmarks.perf_envs", "features": "benchmarks.perf_features",
          "controller": "benchmarks.perf_controller", "peer": "benchmarks.perf_peer",
          "vector": "benchmarks.perf_vector", "rl": "benchmarks.perf_rl",
          "observations": "benchmarks.perf_observations", "dictionary": "benchmarks.perf_dictionary"}


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] not in SUITES:
        raise SystemExit(f"usage: python -m benchmarks.perf {{{'|'.join(SUITES)}}} [options]")
    importlib.import_module(SUITES[argv[0]]).main(argv[1:])


if __name__ == "__main__":
    sys.exit(run_cli(main))

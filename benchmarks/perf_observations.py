"""Env speed per observation mode: steps/s and reset time of ClothFold-v0's scripted expert at
128x128 on one core, every mode of :data:`cloth_envs.observations.OBS_MODES` and three cameras at
once, each beside ``rgb`` in the same run (ratios to it).

    python -m benchmarks.perf observations [--steps 60] [--task ClothFold-v0]

Each configuration runs in a fresh process, one at a time (:func:`benchmarks.perf_envs.run_fresh`);
figures go into a JSON record (``--json``, see :mod:`benchmarks.records`).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from benchmarks import records
from benchmarks.perf_envs import run_fresh
from cloth_eval.cli import run_cli

THREE_CAMERAS = ("main", "wide", "top")


def configurations() -> list[tuple[str, dict[str, Any]]]:
    """(label, env kwargs) of every measured configuration, ``rgb`` first."""
    from cloth_envs.observations import OBS_MODES

    out = [(mode, {"obs_mode": mode}) for mode in OBS_MODES]
    out += [(f"{mode}, cameras {'+'.join(THREE_CAMERAS)}", {"obs_mode": mode, "cameras": THREE_CAMERAS})
            for mode in ("rgb", "rgbd", "point_cloud")]
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="ClothFold-v0")
    parser.add_argument("--steps", type=int, default=60, help="expert steps timed per configuration")
    parser.add_argument("--resets", type=int, default=5)
    records.add_json_argument(parser)
    args = parser.parse_args(argv)

    record = records.Record("observations")
    print(f"{args.task}, 128x128, one core")
    print(f"{'obs_mode':40s} {'steps/s':>8s} {'ms/step':>8s} {'x rgb':>6s} {'reset s':>8s} {'x rgb':>6s}")
    base: dict[str, float] | None = None
    for label, kwargs in configurations():
        r = run_fresh(args.task, args.steps, args.resets, image_size=128, **kwargs)
        base = base or r
        speed, reset = r["steps_per_s"] / base["steps_per_s"], r["reset_s"] / base["reset_s"]
        print(f"{label:40s} {r['steps_per_s']:8.1f} {r['ms_per_step']:8.2f} {speed:6.2f} "
              f"{r['reset_s']:8.3f} {reset:6.2f}")
        config = {"task": args.task, "image": "128x128", "mode": label}
        record.add("steps_per_s", r["steps_per_s"], "steps/s", **config)
        record.add("steps_per_s_over_rgb", speed, "x", **config)
        record.add("reset_s", r["reset_s"], "s", higher_is_better=False, **config)
    record.finish(args.json)


if __name__ == "__main__":
    sys.exit(run_cli(main))

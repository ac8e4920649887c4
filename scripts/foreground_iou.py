"""Foreground segmentation against MuJoCo's segmentation render: background subtraction and colour GMM.

    python -m scripts.foreground_iou [--frames 100] [--seeds-from 2000] [--out outputs/foreground_iou.json]

Collects ``--frames`` frames with ``randomize_visuals=True`` along expert episodes of ClothFlatten-v0,
ClothPlace-v0 and ClothFold-v0 (4 evenly spaced steps per episode, seeds from ``--seeds-from``: the
held-out test range by default; tune on the validation range 500-1999), and scores, per frame, the IoU of
the HOW feature's foreground mask against ``sim.cloth_mask`` for ``segmentation="mog2"`` (given each
episode's ``background_image``) and ``"gmm"`` (fitted per task on 64 frames of default-visual expert
episodes, seeds 0-3, as a dictionary's feature is). Writes the summary (min, mean, median, share of frames
>= 0.95; all pixels and without the gripper pixels) and every frame's figures as JSON
(see :mod:`cloth_eval.foreground`).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Sequence

from cloth_eval.foreground import foreground_iou
from cloth_eval.reports import write_json
from cloth_eval.cli import run_cli


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--frames", type=int, default=100)
    p.add_argument("--seeds-from", type=int, default=2000, help="first episode seed (default: the test range)")
    p.add_argument("--out", default="outputs/foreground_iou.json")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.frames < 1:
        p.error(f"--frames must be >= 1, got {a.frames}")
    result = foreground_iou(a.frames, a.seeds_from, progress=not a.quiet)
    write_json(a.out, result)
    if not a.quiet:
        for name, s in result["summary"].items():
            print(f"{name}: IoU {json.dumps({k: round(v, 4) for k, v in s['iou'].items()})}; without grippers "
                  f"{json.dumps({k: round(v, 4) for k, v in s['iou_without_grippers'].items()})}")
        print(f"wrote {a.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(run_cli(main))

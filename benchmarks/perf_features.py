"""Speed benchmark of the image features on one core, plus the fast-vs-reference HOW agreement.

Targets: ``how+hog`` at >= 1000 frames/s at 128x128 and >= 60 frames/s at 480x640 on one core.

Usage::

    python -m benchmarks.perf_features [--repeats 5] [--frames 200] [--no-reference]
"""

from __future__ import annotations

import argparse
import sys
import time

import cv2
import numpy as np
from threadpoolctl import threadpool_limits

from benchmarks import records
from cloth_eval.cli import run_cli
from how_policy.features import make_feature
from how_policy.features.synthetic import cloth_image, table_image

FEATURES = ["how", "hog", "color", "how+hog", "how+hog+color"]
SIZES = [(128, 128), (480, 640)]
TARGET_FPS = {(128, 128): 1000.0, (480, 640): 60.0}
TARGET_FEATURE = "how+hog"
AGREEMENT_COSINE = 0.999  # fast vs reference HOW vector, at least
AGREEMENT_REL_L2 = 0.03  # at most


def _images(h: int, w: int, n: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [cloth_image(rng, h, w, wrinkles=int(rng.integers(3, 12))) for _ in range(n)]


def _time_feature(name: str, images: list[np.ndarray], frames: int, repeats: int) -> float:
    """Best (over ``repeats``) mean seconds per frame of ``frames`` calls, after a warm-up."""
    feat = make_feature(name)
    feat.set_background(table_image(np.random.default_rng(0), *images[0].shape[:2]))  # the default: mog2
    feat.fit(images[:2])
    for img in images:  # warm-up: plans, caches
        feat(img)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(frames):
            feat(images[i % len(images)])
        best = min(best, (time.perf_counter() - t0) / frames)
    return best


def _agreement(h: int, w: int, seed: int) -> tuple[float, float]:
    """(cosine, relative L2 error) between the fast and reference HOW vectors."""
    img = _images(h, w, 1, seed)[0]
    a, b = make_feature("how", method="fast"), make_feature("how", method="reference")
    for f in (a, b):
        f.set_background(table_image(np.random.default_rng(0), h, w))
    a, b = a(img), b(img)
    cos = float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))
    return cos, float(np.linalg.norm(a - b) / np.linalg.norm(b))


def main(argv: list[str] | None = None) -> None:
    """Run the benchmark and print a table."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5, help="timing repeats (best is kept)")
    parser.add_argument("--frames", type=int, default=200, help="frames per repeat at 128x128 (fewer at 480x640)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-reference", action="store_true", help="skip the fast-vs-reference check")
    records.add_json_argument(parser)
    args = parser.parse_args(argv)
    record = records.Record("features", packages=("opencv-python-headless",))

    cv2.setNumThreads(1)
    with threadpool_limits(1):
        print(f"one thread; best of {args.repeats} repeats; OpenCV {cv2.__version__}, numpy {np.__version__}")
        print(f"{'feature':<15}{'size':>9}{'dim':>7}{'ms/frame':>10}{'frames/s':>10}{'target':>8}{'ratio':>7}")
        for h, w in SIZES:
            images = _images(h, w, 8, args.seed)
            frames = max(20, args.frames * 128 * 128 // (h * w))
            for name in FEATURES:
                sec = _time_feature(name, images, frames, args.repeats)
                fps = 1.0 / sec
                target = TARGET_FPS[(h, w)]
                mark = f"{fps / target:7.2f}" if name == TARGET_FEATURE else f"{'':>7}"
                dim = make_feature(name).dim((h, w, 3))
                tgt = f"{target:8.0f}" if name == TARGET_FEATURE else f"{'':>8}"
                print(f"{name:<15}{f'{h}x{w}':>9}{dim:>7}{sec * 1e3:10.3f}{fps:10.0f}{tgt}{mark}")
                record.add("frames_per_s", fps, "frames/s", target if name == TARGET_FEATURE else None,
                           feature=name, image=f"{h}x{w}", dim=dim)
        if not args.no_reference:
            print(f"fast vs reference HOW vector (target: cosine >= {AGREEMENT_COSINE}, "
                  f"relative L2 <= {100 * AGREEMENT_REL_L2:.0f} %):")
            for h, w in SIZES + [(96, 160)]:
                cos, rel = _agreement(h, w, args.seed + 1)
                print(f"  {h}x{w}: cosine {cos:.5f}, relative L2 error {100 * rel:.2f} %")
                record.add("how_fast_vs_reference_cosine", cos, "cosine", AGREEMENT_COSINE, image=f"{h}x{w}")
                record.add("how_fast_vs_reference_rel_l2", 100 * rel, "%", 100 * AGREEMENT_REL_L2,
                           higher_is_better=False, image=f"{h}x{w}")
    record.finish(args.json)


if __name__ == "__main__":
    sys.exit(run_cli(main))

"""Build a visual feedback dictionary (paper Algorithm 2) from recorded demonstrations.

    python -m scripts.build_dictionary --dataset cloth/fold-expert-s0-19-v0 [--dataset ...] \
        --feature how+hog --n-pairs 5000 --n-words 300 --seed 0 --out dict.npz

Steps: load the trajectories (``--dataset`` is a dataset folder or an id under ``--datasets-root``,
default ``$MINARI_DATASETS_PATH`` or ``outputs/datasets``; several datasets of one env may be
combined), fit the feature's foreground colour mixture on ``--fit-frames`` training frames drawn
with the seed, compute the feature of every frame, then ``how_policy.dictionary.build_dictionary``
with the env's control rate as the frame rate ``C_fr`` and a generator seeded with ``--seed``. The
fitted feature config is stored in the dictionary (so ``feature_from_config`` rebuilds the exact
feature and ``VisualFeedbackDictionary.load(path, feature)`` checks it), along with the env id,
dataset paths and training seeds in ``meta``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

from cloth_eval.dictionaries import build_from_trajectories, load_training_data
from cloth_eval.episodes import single_thread


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--dataset", action="append", required=True, help="dataset folder or id (repeatable)")
    p.add_argument("--datasets-root", default=None)
    p.add_argument("--feature", default="how+hog", help="hog, color, how, how+hog, how+hog+color, ...")
    p.add_argument("--n-pairs", type=int, default=5000)
    p.add_argument("--n-words", type=int, default=300)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fit-frames", type=int, default=64, help="frames used to fit the foreground mixture")
    p.add_argument("--out", required=True, help="output .npz")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    from how_policy.dictionary import VisualFeedbackDictionary
    from how_policy.features import feature_from_config

    t0 = time.perf_counter()
    with single_thread():
        trajs, meta = load_training_data(a.dataset, a.datasets_root)
        vfd, feat, _ = build_from_trajectories(trajs, meta, a.feature, n_pairs=a.n_pairs, n_words=a.n_words,
                                               seed=a.seed, fit_frames=a.fit_frames, progress=not a.quiet)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    vfd.save(out)
    VisualFeedbackDictionary.load(out, feature_from_config(vfd.feature_config))  # round trip + feature check
    print(f"wrote {out}: {vfd.n_words} words x {vfd.feature_dim} dims ({a.feature}), {meta['env_id']}, "
          f"{len(trajs)} trajectories / {sum(len(t) for t in trajs)} frames, seeds "
          f"{meta['train_seeds'][0]}..{meta['train_seeds'][-1]}, {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

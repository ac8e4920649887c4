"""Record demonstrations (images, gripper configurations r_t, actions, metrics) into a Minari dataset.

    cloth-demos --env ClothFold-v0 --source expert --seeds 0-19 \
        --out outputs/datasets [--dataset-id cloth/fold-expert-s0-19-v0] [--noise 0.02] [--max-steps N]
    cloth-demos ... --format lerobot [--vcodec h264|libsvtav1]   # and the LeRobotDataset v3.0 layout

The ``cloth-demos`` command (installed by ``pip install -e .``); ``python -m scripts.collect_demos``
runs the same from the repository. The sources (``expert``: the scripted expert's path plus a
smooth AR(1) offset, ``random``: smooth random motion, ``both``), the format and the recorded
metadata (author, description, Minari reference scores from the random and expert policies on
validation seeds, a content checksum) are described in :mod:`cloth_eval.datasets`.
``--format lerobot`` also writes the dataset in the LeRobotDataset v3.0 layout, in ``lerobot/``
beside the Minari dataset's ``data/`` folder (:mod:`cloth_eval.lerobot_export`: parquet frames, an
mp4 video per camera, ``meta/`` info, stats, tasks and episodes).
"""

from __future__ import annotations

import argparse
from typing import Sequence

from cloth_eval.datasets import DEFAULT_DATASETS, collect, load_dataset
from cloth_eval.envs import parse_env_kwargs
from cloth_eval.seeds import parse_seeds

FORMATS = ("minari", "lerobot")


def main(argv: Sequence[str] | None = None) -> int:
    from cloth_eval.lerobot_export import VCODECS

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--env", default="ClothFold-v0", help="a registered cloth env id")
    p.add_argument("--source", choices=["expert", "random", "both"], default="expert")
    p.add_argument("--seeds", default="0-19", help="e.g. 0-19 or 1,5,9-11")
    p.add_argument("--out", default=str(DEFAULT_DATASETS), help="datasets root folder")
    p.add_argument("--dataset-id", default=None, help="Minari id, default cloth/<task>-<source>-s<a>-<b>-v0")
    p.add_argument("--noise", type=float, default=0.02, help="std of the expert's smooth offset, metres")
    p.add_argument("--noise-tau", type=float, default=10.0, help="noise correlation time, steps")
    p.add_argument("--random-std", type=float, default=0.6, help="std of the smooth random motion")
    p.add_argument("--max-steps", type=int, default=None, help="episode length (default: the env's)")
    p.add_argument("--env-kwargs", default=None,
                   help='JSON object of env arguments, e.g. \'{"position_noise": 0.06, "yaw_noise": 0.4}\' (recorded)')
    p.add_argument("--format", choices=FORMATS, default="minari",
                   help="minari: the Minari dataset; lerobot: that and the LeRobotDataset v3.0 layout in its "
                        "lerobot/ folder")
    p.add_argument("--vcodec", choices=VCODECS, default="h264", help="the LeRobot videos' codec (--format lerobot)")
    p.add_argument("--overwrite", action="store_true")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    try:
        env_kwargs = parse_env_kwargs(a.env_kwargs)
    except ValueError as exc:
        p.error(str(exc))
    try:
        path = collect(a.env, parse_seeds(a.seeds), a.source, a.out, a.dataset_id, noise=a.noise,
                       noise_tau=a.noise_tau, random_std=a.random_std, max_steps=a.max_steps,
                       overwrite=a.overwrite, progress=not a.quiet, env_kwargs=env_kwargs)
    except FileExistsError as exc:  # a user's mistake: one line (cloth_eval.cli.run_cli)
        raise ValueError(str(exc)) from exc
    _, meta = load_dataset(path)
    print(f"wrote {path.parent} ({meta['seeds'][0]}..{meta['seeds'][-1]}, source {a.source}, "
          f"mean final normalized performance {meta['mean_final_normalized_performance']:.3f}, "
          f"{meta['collect_seconds']:.1f} s)")
    if a.format == "lerobot":
        from cloth_eval.lerobot_export import export_lerobot

        out = export_lerobot(path, vcodec=a.vcodec, overwrite=a.overwrite)
        print(f"wrote {out} (LeRobotDataset v3.0)")
    return 0

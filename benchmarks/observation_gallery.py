"""The picture of the observation modes in the docs: one task's frame seen by every camera as RGB,
depth (colour-mapped), cloth mask and point cloud (a scatter in world coordinates).

    python -m benchmarks.observation_gallery [--task ClothFold-v0] [--seed 2000] [--step 25]
                                             [--out docs/observations/modes.png]

The scripted expert runs ``--step`` steps from the seed's reset in one env per mode, all stepped
alike, so every panel shows the same frame.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from cloth_eval.cli import run_cli

CAMERAS = ("main", "wide", "top")


def frame(task: str, seed: int, steps: int, image_size: int) -> dict[str, dict[str, np.ndarray]]:
    """Per mode (``rgbd``, ``mask``, ``point_cloud``), the observation of every camera after ``steps``
    expert steps (one env per mode, stepped alike)."""
    import gymnasium as gym

    import cloth_envs  # noqa: F401
    from cloth_envs.experts import ScriptedExpert

    kwargs = {"cameras": CAMERAS, "image_size": image_size, "n_points": 2048}
    envs = {mode: gym.make(task, obs_mode=mode, **kwargs) for mode in ("rgbd", "mask", "point_cloud")}
    out = {mode: env.reset(seed=seed)[0] for mode, env in envs.items()}
    expert = ScriptedExpert(envs["rgbd"].unwrapped)
    expert.reset()
    for _ in range(steps):
        action = expert.act()
        out = {mode: env.step(action)[0] for mode, env in envs.items()}
    for env in envs.values():
        env.close()
    return out


def _depth_range(depth: np.ndarray, mask: np.ndarray, margin: float = 0.02) -> dict[str, float]:
    """Colour limits: the cloth's depths and ``margin`` metres around them (the whole image without cloth)."""
    seen = depth[mask] if mask.any() else depth
    return {"vmin": float(seen.min()) - margin, "vmax": float(seen.max()) + margin}


def plot(views: dict[str, dict[str, np.ndarray]], title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(13, 3.3 * len(CAMERAS)))
    for row, cam in enumerate(CAMERAS):
        depth = views["rgbd"][f"{cam}/depth"][..., 0]
        mask = views["mask"][f"{cam}/mask"]
        points = views["point_cloud"][f"{cam}/point_cloud"]
        panels = [("RGB", views["rgbd"][f"{cam}/image"], {}),
                  ("depth (m)", depth, {"cmap": "viridis", **_depth_range(depth, mask)}),
                  ("cloth mask", mask, {"cmap": "gray"})]
        for col, (name, image, style) in enumerate(panels):
            ax = fig.add_subplot(len(CAMERAS), 4, 4 * row + col + 1)
            shown = ax.imshow(image, **style)
            if name.startswith("depth"):
                fig.colorbar(shown, ax=ax, fraction=0.046)
            ax.set_title(f"{cam}: {name}", fontsize=10)
            ax.axis("off")
        ax = fig.add_subplot(len(CAMERAS), 4, 4 * row + 4, projection="3d")
        ax.scatter(points[:, 0], points[:, 1], points[:, 2], c=points[:, 2], s=2, cmap="viridis")
        ax.set_title(f"{cam}: point cloud (world, m)", fontsize=10)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
        ax.view_init(elev=25, azim=-60)
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="ClothFold-v0")
    parser.add_argument("--seed", type=int, default=2000)
    parser.add_argument("--step", type=int, default=25, help="expert steps before the frame")
    parser.add_argument("--image-size", type=int, default=128)
    parser.add_argument("--out", type=Path, default=Path("docs/observations/modes.png"))
    args = parser.parse_args(argv)
    views = frame(args.task, args.seed, args.step, args.image_size)
    size = f"{args.image_size}x{args.image_size}"
    plot(views, f"{args.task}, seed {args.seed}, expert step {args.step}, {size}", args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    sys.exit(run_cli(main))

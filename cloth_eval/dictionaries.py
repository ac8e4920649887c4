"""Dictionary building from recorded demonstrations (the paper's Algorithm 2 on a dataset).

:func:`load_training_data` (or :func:`combine_training_data`) combines datasets of one env;
:func:`build_from_trajectories` fits the feature's foreground model on training frames (the colour
mixture; background subtraction instead learns each trajectory's ``background_image``, regenerated
from the env's reset), computes every frame's feature and calls
``how_policy.dictionary.build_dictionary`` with the env's control rate as the frame rate
``C_fr``. The fitted feature config, env id, dataset paths and training seeds go into the
dictionary's ``meta``.
"""

from __future__ import annotations

import time
import warnings
from typing import Any, Sequence

import numpy as np

from cloth_eval.datasets import Trajectory, attach_goal_images, load_trajectories
from cloth_eval.settings import DictionarySettings


def fit_feature(name: str, trajs: Sequence[Trajectory], n_frames: int = 64, seed: int = 0, **params: Any):
    """A feature ``name`` whose foreground colour mixture is fitted on ``n_frames`` training
    frames drawn (seeded) from all trajectories (``params``: :func:`how_policy.features.make_feature`'s,
    ``views`` included)."""
    from how_policy.features import make_feature

    feat = make_feature(name, **params)
    rng = np.random.default_rng(seed)
    pool = [(k, i) for k, t in enumerate(trajs) for i in range(len(t))]
    pick = rng.choice(len(pool), size=min(n_frames, len(pool)), replace=False)
    feat.fit([trajs[pool[j][0]].images[pool[j][1]] for j in sorted(pick)])
    return feat


def needs_background(feature: Any) -> bool:
    """Whether ``feature`` (a how_policy feature, or a name with default parameters) subtracts a
    background scene, so that each trajectory's ``background_image`` must be set before its frames."""
    if isinstance(feature, str):
        from how_policy.features import make_feature

        feature = make_feature(feature)
    return bool(getattr(feature, "needs_background", False))


def set_trajectory_background(feature: Any, traj: Trajectory) -> None:
    """Give ``feature`` the trajectory's background scene (no-op for features that need none)."""
    if not needs_background(feature):
        return
    if traj.background_image is None:
        raise ValueError(f"trajectory of seed {traj.seed} has no background_image, which feature "
                         f"{getattr(feature, 'name', feature)!r} (segmentation='mog2') needs: regenerate it with "
                         "cloth_eval.datasets.attach_goal_images(trajs, meta) or load_trajectories(..., "
                         "with_goal_images=True)")
    feature.set_background(traj.background_image)


def attach_backgrounds(feature: Any, trajs: Sequence[Trajectory], meta: dict) -> None:
    """Regenerate the goal and background images of trajectories that lack them, if ``feature`` needs a
    background (``meta``: ``env_id`` and the dataset's ``env_kwargs``)."""
    if needs_background(feature) and any(t.background_image is None for t in trajs):
        attach_goal_images(trajs, meta)


def trajectory_features(feature, trajs: Sequence[Trajectory], progress: bool = True,
                        desc: str = "features") -> list[np.ndarray]:
    """``feature(image)`` for every frame: one (T+1, D) float32 array per trajectory (a
    background-subtraction feature first gets each trajectory's ``background_image``)."""
    from tqdm import tqdm

    total = sum(len(t) for t in trajs)
    out = []
    with tqdm(total=total, desc=desc, unit="frame", disable=not progress, leave=False) as bar:
        for t in trajs:
            set_trajectory_background(feature, t)
            out.append(np.stack([np.asarray(feature(im), np.float32) for im in t.images]))
            bar.update(len(t))
    return out


def load_training_data(datasets: Sequence[str], root: str | None = None, *, with_goal_images: bool = False,
                       mixed_env_kwargs: bool = False) -> tuple[list[Trajectory], dict]:
    """Trajectories of one or more datasets of the same env, and a combined description
    (:func:`combine_training_data`).

    ``with_goal_images``: each dataset's trajectories get their goal and background images,
    regenerated with that dataset's own env arguments (implied by ``mixed_env_kwargs``).
    ``mixed_env_kwargs``: the datasets may differ in their env arguments (e.g. one material each).
    """
    images = with_goal_images or mixed_env_kwargs
    return combine_training_data([load_trajectories(spec, root, with_goal_images=images) for spec in datasets],
                                 mixed_env_kwargs)


def combine_training_data(loaded: Sequence[tuple[list[Trajectory], dict]],
                          mixed_env_kwargs: bool = False) -> tuple[list[Trajectory], dict]:
    """Trajectories and one description of datasets already loaded (:func:`load_trajectories`'
    ``(trajectories, record)`` pairs), which must agree on env, control rate and step size, and on the
    env arguments unless ``mixed_env_kwargs`` (the description's ``env_kwargs`` are then the first
    dataset's, so each trajectory must already hold its goal and background images)."""
    if not loaded:
        raise ValueError("no dataset given")
    trajs = [t for ts, _ in loaded for t in ts]
    metas = [m for _, m in loaded]
    for key in ("env_id", "control_rate", "max_step") + (() if mixed_env_kwargs else ("env_kwargs",)):
        values = {str(m.get(key, {})) for m in metas}
        if len(values) != 1:
            raise ValueError(f"datasets disagree on {key}: {sorted(values)}")
    if mixed_env_kwargs and any(t.goal_image is None or t.background_image is None for t in trajs):
        raise ValueError("datasets with mixed env arguments need every trajectory's goal and background images "
                         "(load_trajectories(..., with_goal_images=True))")
    meta = {
        "env_id": metas[0]["env_id"],
        "control_rate": float(metas[0]["control_rate"]),
        "max_step": float(metas[0]["max_step"]),
        "env_kwargs": dict(metas[0].get("env_kwargs", {})),
        "datasets": [m["path"] for m in metas],
        "sources": sorted({m["source"] for m in metas}),
        "train_seeds": sorted({t.seed for t in trajs}),
    }
    return trajs, meta


def goal_frames(trajs: Sequence[Trajectory], meta: dict) -> list[np.ndarray]:
    """Per trajectory, the frames where its demonstration passes the task's goal sequence: for each
    goal but the last, in order, the frame after the previous one whose configuration is nearest the
    goal's r* (the env reset with the trajectory's seed, the dataset's env arguments and
    ``goal_mode="sequence"``; of datasets combined with mixed env arguments, the first one's, as in
    ``meta``), then the last frame for the final goal. A task without a goal sequence has the last
    frame only. These are ``pairs="next"``'s anchors (``how_policy.dictionary``)."""
    import cloth_envs
    from cloth_eval.envs import make_env, task_name

    if "sequence" not in cloth_envs.TASKS[task_name(meta["env_id"])].goal_modes:
        return [np.array([len(t) - 1]) for t in trajs]
    env = make_env(meta["env_id"], **{**meta.get("env_kwargs", {}), "goal_mode": "sequence"})
    out = []
    try:
        for t in trajs:
            env.reset(seed=t.seed)
            frames, start = [], 1
            for goal in env.unwrapped.goals[:-1]:
                r_star = np.asarray(goal.robot_grippers, np.float64).ravel()
                if start >= len(t) - 1:
                    break
                i = start + int(np.argmin(np.linalg.norm(t.configs[start:len(t) - 1] - r_star, axis=1)))
                frames.append(i)
                start = i + 1
            out.append(np.array(frames + [len(t) - 1]))
    finally:
        env.close()
    return out


def observation_settings(meta: dict, trajs: Sequence[Trajectory]) -> dict[str, Any]:
    """The env settings the demonstrations were seen under (recorded in a dictionary's meta): the
    camera (several joined by ``"+"``: their views side by side), the image size (height, width; of
    the side-by-side image), randomized visuals and the material (None: the task's)."""
    kw = meta.get("env_kwargs", {})
    cameras = kw.get("cameras")
    return {"camera": "+".join(cameras) if cameras else kw.get("camera", "main"),
            "image_size": [int(n) for n in trajs[0].images.shape[1:3]],
            "randomize_visuals": bool(kw.get("randomize_visuals", False)), "material": kw.get("material")}


def build_from_trajectories(trajs: Sequence[Trajectory], meta: dict, build: DictionarySettings | None = None, *,
                            feature_params: dict[str, Any] | None = None, progress: bool = True,
                            features: Sequence[np.ndarray] | None = None):
    """Fit the feature, compute frame features (unless given) and build the dictionary with the
    ``build`` stage of ``build`` (:class:`cloth_eval.settings.DictionarySettings`; None: its defaults).
    A background-subtraction feature (``segmentation="mog2"``, the default) gets each trajectory's
    background scene, regenerated by ``env.reset(seed)`` (:func:`attach_backgrounds`) where missing;
    ``pairs="next"`` pairs each frame with the trajectory's next goal frame (:func:`goal_frames`).

    Returns ``(dictionary, fitted feature, per-trajectory features)``.
    """
    from how_policy.dictionary import build_dictionary

    build = build or DictionarySettings()
    feature, seed, pairs = build.feature, build.seed, build.pairs
    t0 = time.perf_counter()
    views = len(meta.get("env_kwargs", {}).get("cameras") or ()) or 1  # the cameras side by side in each frame
    feat = fit_feature(feature, trajs, n_frames=build.fit_frames, seed=seed, views=views, **(feature_params or {}))
    if features is None:
        attach_backgrounds(feat, trajs, {"path": ", ".join(meta.get("datasets", [])), **meta})
        features = trajectory_features(feat, trajs, progress=progress, desc=f"features {feature}")
    t_feat = time.perf_counter() - t0
    configs = [t.configs for t in trajs]
    t1 = time.perf_counter()
    vfd = build_dictionary(features, configs, n_pairs=build.n_pairs, n_words=build.n_words,
                           frame_rate=meta["control_rate"], rng=np.random.default_rng(seed),
                           feature_config=feat.config(), pairs=pairs,
                           anchors=goal_frames(trajs, meta) if pairs == "next" else None,
                           local_stride=build.local_stride, kmeans_dims=build.kmeans_dims)
    if not np.any(np.linalg.norm(vfd.delta_s, axis=1) > 0):
        warnings.warn(f"feature {feature!r} is constant on the training frames: every word has Δs = 0, "
                      "so a servo on this dictionary cannot move", RuntimeWarning, stacklevel=2)
    vfd.meta.update({
        "env_id": meta["env_id"],
        "control_rate": meta["control_rate"],
        "max_step": meta["max_step"],
        "datasets": list(meta.get("datasets", [])),
        "sources": list(meta.get("sources", [])),
        "train_seeds": list(meta.get("train_seeds", [])),
        "feature": feature,
        "seed": int(seed),
        "fit_frames": int(build.fit_frames),
        "observation": observation_settings(meta, trajs),
        "seconds_features": round(t_feat, 2),
        "seconds_kmeans": round(time.perf_counter() - t1, 2),
    })
    return vfd, feat, list(features)

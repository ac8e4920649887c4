"""A recorded demonstration dataset (:mod:`cloth_eval.datasets`, Minari) in the LeRobotDataset v3.0 layout.

Written with pyarrow and PyAV only: the ``lerobot`` package is not needed (its 0.4.4 release pins
torch < 2.11 and opencv < 4.13, which this suite's environment does not meet); ``tests/test_lerobot.py``
loads the result with ``lerobot.datasets.lerobot_dataset.LeRobotDataset`` in a virtual environment of
its own. The layout (``codebase_version`` ``"v3.0"``), under ``out`` (default: ``lerobot/`` beside the
Minari dataset's ``data/`` folder)::

    meta/info.json                         fps, features, totals, path templates
    meta/stats.json                        min, max, mean, std, count, q01..q99 of every feature
    meta/tasks.parquet                     the task string (the index) -> task_index
    meta/episodes/chunk-000/file-000.parquet   per episode: length, tasks, frame range, video span, stats
    data/chunk-000/file-000.parquet        one row per frame
    videos/observation.images.<camera>/chunk-000/file-000.mp4   every episode's frames, one after another

Frames: an episode of T steps (T actions, T+1 images in Minari) gives T frames; frame t holds the
image and gripper configuration before action t (``observation.images.<camera>``,
``observation.state``, the goal configuration ``observation.goal_state``), ``action`` (the (6,)
action sent), ``next.reward`` (the env reward after it), ``next.done`` (the episode's last frame) and
``next.success``; ``timestamp`` is ``frame_index / fps`` and ``fps`` the env's control rate. The
final image (after the last action) has no action and is not exported (it stays in Minari).
Videos: H.264 (``libx264``) or AV1 (``libsvtav1``, LeRobot's own default), ``yuv420p`` (even image
sizes), GOP 2 as LeRobot records; frame ``i`` of a video has the presentation time ``i / fps``, so
episode ``e`` spans ``[from_timestamp, to_timestamp)`` of its file. Image statistics are per channel,
in [0, 1], of the recorded images (not the decoded ones).
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
from fractions import Fraction
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from cloth_eval.datasets import SOURCES, load_dataset

CODEBASE_VERSION = "v3.0"
CHUNKS_SIZE = 1000  # LeRobot's defaults, recorded in info.json
DATA_FILES_SIZE_IN_MB = 100
VIDEO_FILES_SIZE_IN_MB = 200
CHUNK_FILE = "chunk-{chunk_index:03d}/file-{file_index:03d}"
DATA_PATH = "data/" + CHUNK_FILE + ".parquet"
VIDEO_PATH = "videos/{video_key}/" + CHUNK_FILE + ".mp4"
EPISODES_PATH = "meta/episodes/" + CHUNK_FILE + ".parquet"
TASKS_PATH = "meta/tasks.parquet"
VCODECS = ("h264", "libsvtav1")
QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)
GOP = 2
ROBOT_TYPE = "cloth_servo_suite.two_grippers"
_AXES = [f"gripper{g}_{a}" for g in (0, 1) for a in "xyz"]
INDEX_FEATURES = {
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}
FRAME_FEATURES = {
    "observation.state": {"dtype": "float32", "shape": [6], "names": _AXES},
    "observation.goal_state": {"dtype": "float32", "shape": [6], "names": _AXES},
    "action": {"dtype": "float32", "shape": [6], "names": [f"{n}_step" for n in _AXES]},
    "next.reward": {"dtype": "float32", "shape": [1], "names": None},
    "next.done": {"dtype": "bool", "shape": [1], "names": None},
    "next.success": {"dtype": "bool", "shape": [1], "names": None},
}


def task_string(env_id: str) -> str:
    """The LeRobot task of an env's demonstrations: the env id and its success rule."""
    import cloth_envs

    spec = cloth_envs.TASKS.get(env_id)
    rule = f" (success: {spec.success})" if spec is not None else ""
    return f"{env_id}: move the cloth to the goal image{rule}"


def _cameras(observations: Any, camera: str) -> dict[str, np.ndarray]:
    """Video key -> (N, H, W, 3) uint8 images of one episode's observations."""
    items = observations.items() if isinstance(observations, dict) else [(camera, observations)]
    out = {}
    for name, images in items:
        images = np.asarray(images)
        if images.dtype != np.uint8 or images.ndim != 4 or images.shape[-1] != 3:
            raise ValueError(f"observation {name!r}: expected (N, H, W, 3) uint8 images, got "
                             f"{images.dtype} {images.shape}; only image observations are exported")
        if images.shape[1] % 2 or images.shape[2] % 2:
            raise ValueError(f"observation {name!r}: yuv420p video needs an even image size, got "
                             f"{images.shape[1]}x{images.shape[2]}; record with an even image_size")
        out[f"observation.images.{str(name).replace('/', '.')}"] = images
    return out


def _stats(values: np.ndarray) -> dict[str, np.ndarray]:
    """LeRobot's statistics of a (N,) or (N, d) feature: per dimension, (1,) for a scalar."""
    flat = np.asarray(values, np.float64).reshape(len(values), -1)
    out = {"min": flat.min(0), "max": flat.max(0), "mean": flat.mean(0), "std": flat.std(0),
           "count": np.array([len(flat)])}
    out.update({f"q{round(q * 100):02d}": np.quantile(flat, q, axis=0) for q in QUANTILES})
    return out


def _image_histogram(images: np.ndarray) -> np.ndarray:
    """(3, 256) counts of each channel's values."""
    return np.stack([np.bincount(images[..., c].ravel(), minlength=256) for c in range(3)])


def _image_stats(hist: np.ndarray) -> dict[str, np.ndarray]:
    """Per-channel statistics in [0, 1], each (3, 1, 1), of (3, 256) value counts (quantiles exact)."""
    levels = np.arange(256) / 255.0
    n = hist.sum(1)
    mean = hist @ levels / n
    std = np.sqrt(np.maximum(hist @ levels**2 / n - mean**2, 0.0))
    cum = np.cumsum(hist, 1)
    lo, hi = levels[np.argmax(hist > 0, 1)], levels[255 - np.argmax(hist[:, ::-1] > 0, 1)]
    out = {"min": lo, "max": hi, "mean": mean, "std": std}
    for q in QUANTILES:
        out[f"q{round(q * 100):02d}"] = np.array([levels[np.searchsorted(cum[c], q * n[c])] for c in range(3)])
    out = {k: v.reshape(3, 1, 1) for k, v in out.items()}
    out["count"] = np.array([int(n[0])])
    return out


def _jsonable(stats: dict[str, dict[str, np.ndarray]]) -> dict[str, dict[str, list]]:
    return {key: {k: np.asarray(v).tolist() for k, v in s.items()} for key, s in stats.items()}


class _VideoWriter:
    """One mp4 file of frames at presentation times ``i / fps`` (i = 0, 1, ...)."""

    def __init__(self, path: Path, fps: int, height: int, width: int, vcodec: str, crf: int) -> None:
        import av

        path.parent.mkdir(parents=True, exist_ok=True)
        self.container = av.open(str(path), "w", format="mp4", options={"movflags": "faststart"})
        options = {"g": str(GOP), "crf": str(crf)}
        if vcodec == "libsvtav1":
            options["preset"] = "12"
        self.stream = self.container.add_stream(vcodec, rate=fps, options=options)
        self.stream.pix_fmt = "yuv420p"
        self.stream.width, self.stream.height = width, height
        self.stream.time_base = Fraction(1, fps)
        self.fps = fps
        self.frames = 0

    def write(self, images: Iterable[np.ndarray]) -> None:
        import av

        for image in images:
            frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(image), format="rgb24")
            frame.pts = self.frames
            frame.time_base = Fraction(1, self.fps)
            self.container.mux(self.stream.encode(frame))
            self.frames += 1

    def close(self) -> dict[str, Any]:
        self.container.mux(self.stream.encode())
        codec = self.stream.codec_context.codec.canonical_name
        self.container.close()
        return {"video.height": self.stream.height, "video.width": self.stream.width, "video.codec": codec,
                "video.pix_fmt": "yuv420p", "video.is_depth_map": False, "video.fps": self.fps,
                "video.channels": 3, "has_audio": False}


def _fixed_lists(values: np.ndarray, dtype):
    """(N, d) values as an Arrow fixed-size list column (what ``datasets.Sequence(length=d)`` reads)."""
    import pyarrow as pa

    values = np.ascontiguousarray(values, dtype=dtype)
    return pa.FixedSizeListArray.from_arrays(pa.array(values.ravel()), values.shape[1])


def _write_parquet(path: Path, table) -> None:
    import pyarrow.parquet as pq

    path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(table, path, compression="snappy")


def _tasks_table(tasks: list[str]):
    """meta/tasks.parquet as pandas writes ``DataFrame({"task_index": ...}, index=tasks)`` (LeRobot reads
    it with pandas and takes a task's string from the index)."""
    import pyarrow as pa

    pandas_meta = {
        "index_columns": ["__index_level_0__"],
        "column_indexes": [{"name": None, "field_name": None, "pandas_type": "unicode", "numpy_type": "object",
                            "metadata": {"encoding": "UTF-8"}}],
        "columns": [{"name": "task_index", "field_name": "task_index", "pandas_type": "int64",
                     "numpy_type": "int64", "metadata": None},
                    {"name": None, "field_name": "__index_level_0__", "pandas_type": "unicode",
                     "numpy_type": "object", "metadata": None}],
        "attributes": {}, "creator": {"library": "pyarrow", "version": pa.__version__},
    }
    table = pa.table({"task_index": pa.array(range(len(tasks)), pa.int64()),
                      "__index_level_0__": pa.array(tasks, pa.string())})
    return table.replace_schema_metadata({"pandas": json.dumps(pandas_meta)})


def _episode_frames(ep, episode_index: int, start: int, fps: int) -> dict[str, np.ndarray]:
    """The frame columns of one Minari episode (T frames for T actions)."""
    actions = np.asarray(ep.actions, np.float32)
    n = len(actions)
    info = ep.infos
    done = np.zeros(n, bool)
    done[-1] = True
    return {
        "observation.state": np.asarray(info["gripper_positions"], np.float32).reshape(n + 1, -1)[:n],
        "observation.goal_state": np.asarray(info["goal_gripper_positions"], np.float32).reshape(n + 1, -1)[:n],
        "action": actions,
        "next.reward": np.asarray(ep.rewards, np.float32),
        "next.done": done,
        "next.success": np.asarray(info["is_success"], bool)[1:],
        "timestamp": (np.arange(n) / fps).astype(np.float32),
        "frame_index": np.arange(n, dtype=np.int64),
        "episode_index": np.full(n, episode_index, np.int64),
        "index": np.arange(start, start + n, dtype=np.int64),
        "task_index": np.zeros(n, np.int64),
    }


def export_lerobot(dataset: str | os.PathLike, out: str | os.PathLike | None = None, *,
                   root: str | os.PathLike | None = None, vcodec: str = "h264", crf: int = 18,
                   overwrite: bool = False) -> Path:
    """Write a dataset recorded by :func:`cloth_eval.datasets.collect` (a path or an id under
    ``root``) in the LeRobotDataset v3.0 layout (see the module docstring); returns ``out``.

    ``vcodec``: ``"h264"`` (default; every FFmpeg decodes it) or ``"libsvtav1"``; ``crf``: the
    encoder's constant rate factor (lower is closer to the recorded images; at 18 a decoded frame's
    mean absolute error is about 2 of 255 on 128x128 fold images, 2.6 on 48x48 ones, either codec).
    """
    import pyarrow as pa

    if vcodec not in VCODECS:
        raise ValueError(f"vcodec must be one of {list(VCODECS)}, got {vcodec!r}")
    if isinstance(crf, bool) or not isinstance(crf, int) or not 0 <= crf <= 63:
        raise ValueError(f"crf must be an integer in [0, 63], got {crf!r}")
    ds, meta = load_dataset(dataset, root)
    fps = float(meta["control_rate"])
    if fps != round(fps) or fps <= 0:
        raise ValueError(f"{meta['path']}: LeRobot needs an integer fps, the dataset's control rate is {fps}")
    fps = int(round(fps))
    out = Path(out) if out is not None else Path(meta["path"]).parent / "lerobot"
    if out.exists():
        if not overwrite:
            raise FileExistsError(f"{out} exists (pass overwrite=True / --overwrite)")
        shutil.rmtree(out)
    camera = str(meta.get("env_kwargs", {}).get("camera", "main"))
    task = task_string(meta["env_id"])
    names = {v: k for k, v in SOURCES.items()}
    location = {"chunk_index": 0, "file_index": 0}
    writers: dict[str, _VideoWriter] = {}
    frames: dict[str, list[np.ndarray]] = {}
    hists: dict[str, np.ndarray] = {}
    episodes: list[dict[str, Any]] = []
    start = 0
    try:
        for e, ep in enumerate(ds.iterate_episodes()):
            cols = _episode_frames(ep, e, start, fps)
            n = len(cols["action"])
            cams = {k: v[:n] for k, v in _cameras(ep.observations, camera).items()}
            row: dict[str, Any] = {"episode_index": e, "tasks": [task], "length": n,
                                   "data/chunk_index": 0, "data/file_index": 0,
                                   "dataset_from_index": start, "dataset_to_index": start + n}
            for key, images in cams.items():
                if key not in writers:
                    writers[key] = _VideoWriter(out / VIDEO_PATH.format(video_key=key, **location), fps,
                                                images.shape[1], images.shape[2], vcodec, crf)
                    hists[key] = np.zeros((3, 256), np.int64)
                w = writers[key]
                row.update({f"videos/{key}/chunk_index": 0, f"videos/{key}/file_index": 0,
                            f"videos/{key}/from_timestamp": w.frames / fps,
                            f"videos/{key}/to_timestamp": (w.frames + n) / fps})
                w.write(images)
                hist = _image_histogram(images)
                hists[key] += hist
                row.update({f"stats/{key}/{k}": v.tolist() for k, v in _image_stats(hist).items()})
            for key, values in cols.items():
                frames.setdefault(key, []).append(values)
                row.update({f"stats/{key}/{k}": v.tolist() for k, v in _stats(values).items()})
            row.update({"meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0,
                        "seed": int(np.asarray(ep.infos["episode_seed"])[0]),
                        "source": names.get(int(np.asarray(ep.infos["source"])[0]), "unknown")})
            episodes.append(row)
            start += n
        video_info = {key: w.close() for key, w in writers.items()}
        writers.clear()
    except BaseException:
        for w in writers.values():
            with contextlib.suppress(Exception):
                w.container.close()
        shutil.rmtree(out, ignore_errors=True)  # no half-written export
        raise
    columns = {key: np.concatenate(parts) for key, parts in frames.items()}
    arrow = {}
    for key, values in columns.items():
        ft = {**FRAME_FEATURES, **INDEX_FEATURES}[key]
        arrow[key] = _fixed_lists(values, ft["dtype"]) if ft["shape"] != [1] else pa.array(values)
    _write_parquet(out / DATA_PATH.format(**location), pa.table(arrow))
    _write_parquet(out / EPISODES_PATH.format(**location), pa.Table.from_pylist(episodes))
    _write_parquet(out / TASKS_PATH, _tasks_table([task]))
    features: dict[str, Any] = {}
    for key, info in video_info.items():
        features[key] = {"dtype": "video", "shape": [info["video.height"], info["video.width"], 3],
                         "names": ["height", "width", "channels"], "info": info}
    features.update(FRAME_FEATURES)
    features.update(INDEX_FEATURES)
    stats = {key: _stats(values) for key, values in columns.items()}
    stats.update({key: _image_stats(hist) for key, hist in hists.items()})
    info_json = {
        "codebase_version": CODEBASE_VERSION, "robot_type": ROBOT_TYPE, "total_episodes": len(episodes),
        "total_frames": start, "total_tasks": 1, "chunks_size": CHUNKS_SIZE,
        "data_files_size_in_mb": DATA_FILES_SIZE_IN_MB, "video_files_size_in_mb": VIDEO_FILES_SIZE_IN_MB,
        "fps": fps, "splits": {"train": f"0:{len(episodes)}"}, "data_path": DATA_PATH,
        "video_path": VIDEO_PATH if video_info else None, "features": features,
        "cloth_servo_suite": {"minari_dataset": meta["path"], "env_id": meta["env_id"],
                              "content_sha256": meta.get("content_sha256"), "vcodec": vcodec, "crf": crf},
    }
    (out / "meta").mkdir(parents=True, exist_ok=True)
    (out / "meta" / "info.json").write_text(json.dumps(info_json, indent=4))
    (out / "meta" / "stats.json").write_text(json.dumps(_jsonable(stats), indent=4))
    return out

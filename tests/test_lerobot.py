"""The LeRobotDataset v3.0 export (cloth_eval.lerobot_export, ``cloth-demos --format lerobot``).

The ordinary run reads every file of an export of a tiny recorded dataset with pyarrow and PyAV and
checks it against the Minari dataset it came from. ``test_lerobot_dataset_loads_the_export`` loads
the export with ``LeRobotDataset`` itself, in a virtual environment of its own (``lerobot==0.4.4``
pins torch < 2.11 and opencv < 4.13, which the suite's environment does not meet): it installs
lerobot from PyPI (several GB with its CUDA build of torch, a few minutes), so it runs only with
``CLOTH_LEROBOT_TEST=1``, and skips when pip cannot reach PyPI. ``CLOTH_LEROBOT_VENV=DIR`` reuses
(or creates) that environment in DIR instead of a temporary folder.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from cloth_eval.datasets import collect, load_dataset
from cloth_eval.lerobot_export import CODEBASE_VERSION, DATA_PATH, VIDEO_PATH, export_lerobot

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")
av = pytest.importorskip("av")

ENV = "ClothFold-v0"
STEPS = 5
SIZE = 48
KEY = "observation.images.main"
LEROBOT = "lerobot==0.4.4"


@pytest.fixture(scope="module")
def export(tmp_path_factory):
    root = tmp_path_factory.mktemp("lerobot")
    path = collect(ENV, [0, 1], "expert", root, "cloth/lr-v0", max_steps=STEPS, ref_seeds=(), progress=False,
                   env_kwargs={"image_size": SIZE})
    out = export_lerobot(path)
    ds, meta = load_dataset(path)
    episodes = list(ds.iterate_episodes())
    return {"path": path, "out": out, "meta": meta, "episodes": episodes}


def _decode(video: Path) -> tuple[np.ndarray, np.ndarray]:
    """Every frame of an mp4 (N, H, W, 3) uint8 and its presentation time in seconds."""
    with av.open(str(video)) as container:
        frames = [(float(f.pts * f.time_base), f.to_ndarray(format="rgb24")) for f in container.decode(video=0)]
    return np.stack([f for _, f in frames]), np.array([t for t, _ in frames])


def test_every_file_of_the_layout_reads_and_matches_the_minari_dataset(export) -> None:
    out, meta, eps = export["out"], export["meta"], export["episodes"]
    assert out == export["path"].parent / "lerobot"
    lengths = [len(ep.actions) for ep in eps]
    assert lengths == [STEPS, STEPS]
    tables = {f.relative_to(out).as_posix(): pq.read_table(f) for f in sorted(out.rglob("*.parquet"))}
    assert set(tables) == {"data/chunk-000/file-000.parquet", "meta/episodes/chunk-000/file-000.parquet",
                           "meta/tasks.parquet"}
    info = json.loads((out / "meta" / "info.json").read_text())
    assert info["codebase_version"] == CODEBASE_VERSION == "v3.0"
    assert info["fps"] == int(meta["control_rate"]) and isinstance(info["fps"], int)
    assert (info["total_episodes"], info["total_frames"], info["total_tasks"]) == (2, sum(lengths), 1)
    assert info["splits"] == {"train": "0:2"} and info["data_path"] == DATA_PATH and info["video_path"] == VIDEO_PATH
    assert (out / DATA_PATH.format(chunk_index=0, file_index=0)).is_file()

    # The frames: one row per action, the columns the features name, actions and states as recorded.
    data = tables["data/chunk-000/file-000.parquet"]
    features = info["features"]
    assert set(data.column_names) == {k for k, f in features.items() if f["dtype"] != "video"}
    for key in data.column_names:
        ft = features[key]
        arrow = data.schema.field(key).type
        if ft["shape"] == [1]:
            assert str(arrow) == {"float32": "float", "int64": "int64", "bool": "bool"}[ft["dtype"]], key
        else:
            assert pa.types.is_fixed_size_list(arrow) and arrow.list_size == ft["shape"][0], key
    col = {k: np.asarray(data.column(k).to_pylist()) for k in data.column_names}
    assert data.num_rows == sum(lengths)
    np.testing.assert_array_equal(col["index"], np.arange(sum(lengths)))
    np.testing.assert_array_equal(col["episode_index"], np.repeat([0, 1], lengths))
    np.testing.assert_array_equal(col["frame_index"], np.concatenate([np.arange(n) for n in lengths]))
    np.testing.assert_allclose(col["timestamp"], col["frame_index"] / info["fps"], atol=1e-6)
    np.testing.assert_array_equal(col["action"], np.concatenate([ep.actions for ep in eps]).astype(np.float32))
    states = np.concatenate([np.asarray(ep.infos["gripper_positions"], np.float32).reshape(n + 1, 6)[:n]
                             for ep, n in zip(eps, lengths)])
    np.testing.assert_array_equal(col["observation.state"], states)
    np.testing.assert_array_equal(col["next.reward"], np.concatenate([ep.rewards for ep in eps]).astype(np.float32))
    assert col["next.done"].sum() == 2 and col["next.done"][[STEPS - 1, 2 * STEPS - 1]].all()
    assert set(col["task_index"]) == {0}

    # Episodes: their frame ranges and video spans, one after another.
    rows = tables["meta/episodes/chunk-000/file-000.parquet"].to_pylist()
    assert [r["episode_index"] for r in rows] == [0, 1] and [r["length"] for r in rows] == lengths
    assert [(r["dataset_from_index"], r["dataset_to_index"]) for r in rows] == [(0, STEPS), (STEPS, 2 * STEPS)]
    assert [r["seed"] for r in rows] == [0, 1] and {r["source"] for r in rows} == {"expert"}
    fps = info["fps"]
    spans = [(r[f"videos/{KEY}/from_timestamp"], r[f"videos/{KEY}/to_timestamp"]) for r in rows]
    assert spans == [(0.0, STEPS / fps), (STEPS / fps, 2 * STEPS / fps)]
    task = rows[0]["tasks"][0]
    assert task.startswith(ENV) and "fold_distance" in task
    tasks = tables["meta/tasks.parquet"]
    assert tasks.column("__index_level_0__").to_pylist() == [task] and tasks.column("task_index").to_pylist() == [0]

    # The video: one frame per row at i / fps, close to the recorded images (H.264 is lossy).
    assert features[KEY]["shape"] == [SIZE, SIZE, 3] and features[KEY]["info"]["video.codec"] == "h264"
    assert features[KEY]["info"]["video.pix_fmt"] == "yuv420p" and features[KEY]["info"]["video.fps"] == fps
    videos = sorted(out.rglob("*.mp4"))
    assert [v.relative_to(out).as_posix() for v in videos] == [VIDEO_PATH.format(video_key=KEY, chunk_index=0,
                                                                                  file_index=0)]
    frames, times = _decode(videos[0])
    assert frames.shape == (sum(lengths), SIZE, SIZE, 3)
    np.testing.assert_allclose(times, np.arange(sum(lengths)) / fps, atol=1e-6)
    recorded = np.concatenate([np.asarray(ep.observations)[:n] for ep, n in zip(eps, lengths)])
    error = np.abs(frames.astype(np.int16) - recorded).mean(axis=(1, 2, 3))
    assert error.max() < 8, error

    # Statistics of every feature, over all frames.
    stats = json.loads((out / "meta" / "stats.json").read_text())
    assert set(stats) == set(features)
    assert stats["action"]["count"] == [sum(lengths)]
    np.testing.assert_allclose(stats["action"]["mean"], col["action"].mean(0), rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(stats["action"]["q50"], np.median(col["action"], 0), atol=1e-6)
    np.testing.assert_allclose(np.asarray(stats[KEY]["mean"]).ravel(), recorded.reshape(-1, 3).mean(0) / 255)
    assert np.asarray(stats[KEY]["min"]).shape == (3, 1, 1)
    pd = pytest.importorskip("pandas")
    assert pd.read_parquet(out / "meta" / "tasks.parquet").loc[task, "task_index"] == 0  # as LeRobot reads it


def test_av1_videos_decode_as_well(export, tmp_path) -> None:
    # libsvtav1, LeRobot's own default codec; the frames decode with PyAV's AV1 decoder.
    out = export_lerobot(export["path"], tmp_path / "av1", vcodec="libsvtav1")
    info = json.loads((out / "meta" / "info.json").read_text())
    assert info["features"][KEY]["info"]["video.codec"] == "av1"
    frames, _ = _decode(next(out.rglob("*.mp4")))
    recorded = np.concatenate([np.asarray(ep.observations)[:-1] for ep in export["episodes"]])
    assert frames.shape == recorded.shape and np.abs(frames.astype(np.int16) - recorded).mean() < 8


def test_export_refuses_what_it_cannot_write(export, tmp_path) -> None:
    with pytest.raises(FileExistsError, match="overwrite"):
        export_lerobot(export["path"])
    with pytest.raises(ValueError, match="vcodec must be one of"):
        export_lerobot(export["path"], tmp_path / "x", vcodec="mjpeg")
    with pytest.raises(ValueError, match="crf must be an integer"):
        export_lerobot(export["path"], tmp_path / "x", crf=80)
    assert not (tmp_path / "x").exists()


def test_collect_demos_format_lerobot_writes_the_layout_beside_minari(tmp_path, capsys) -> None:
    from scripts import collect_demos

    argv = ["--seeds", "0", "--max-steps", "2", "--out", str(tmp_path), "--dataset-id", "cloth/cli-v0",
            "--env-kwargs", json.dumps({"image_size": 32}), "--format", "lerobot", "--quiet"]
    assert collect_demos.main(argv) == 0
    out = tmp_path / "cloth" / "cli-v0" / "lerobot"
    assert f"wrote {out} (LeRobotDataset v3.0)" in capsys.readouterr().out
    assert (tmp_path / "cloth" / "cli-v0" / "data" / "metadata.json").is_file()
    info = json.loads((out / "meta" / "info.json").read_text())
    assert info["total_frames"] == 2 and info["features"][KEY]["shape"] == [32, 32, 3]
    assert pq.read_table(out / "data" / "chunk-000" / "file-000.parquet").num_rows == 2


# Run in lerobot's own environment: load the export and write what LeRobotDataset returns as .npy files.
_LOADER = textwrap.dedent("""
    import importlib.util, json, sys
    from pathlib import Path
    import numpy as np
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root, dump = Path(sys.argv[1]), Path(sys.argv[2])
    backends = ["pyav"]
    try:  # torchcodec, LeRobot's default decoder, needs the system's FFmpeg libraries
        import torchcodec.decoders  # noqa: F401
        backends.append("torchcodec")
    except Exception as exc:
        print(f"torchcodec unavailable: {type(exc).__name__}", file=sys.stderr)
    report = {}
    for backend in backends:
        ds = LeRobotDataset("cloth/lr-v0", root=root, video_backend=backend)
        items = [ds[i] for i in range(len(ds))]
        for key in ("action", "observation.state", "episode_index", "frame_index"):
            np.save(dump / f"{backend}-{key}.npy", np.stack([item[key].numpy() for item in items]))
        images = np.stack([item["observation.images.main"].numpy() for item in items])  # (N, 3, H, W) in [0, 1]
        np.save(dump / f"{backend}-images.npy", np.round(images * 255).astype(np.uint8).transpose(0, 2, 3, 1))
        report[backend] = {"len": len(ds), "num_episodes": ds.num_episodes, "fps": ds.fps,
                           "task": items[0]["task"], "video_keys": ds.meta.video_keys}
    (dump / "report.json").write_text(json.dumps(report))
""")


def _pip_reaches_pypi(python: Path, tmp_path: Path) -> bool:
    probe = subprocess.run([str(python), "-m", "pip", "download", "--no-deps", "-q", "-d", str(tmp_path / "probe"),
                            "jsonlines==4.0.0"], capture_output=True, text=True, timeout=300)
    return probe.returncode == 0


@pytest.mark.skipif(os.environ.get("CLOTH_LEROBOT_TEST") != "1",
                    reason="installs lerobot from PyPI (several GB); set CLOTH_LEROBOT_TEST=1 to run it")
def test_lerobot_dataset_loads_the_export(export, tmp_path) -> None:
    venv = Path(os.environ.get("CLOTH_LEROBOT_VENV") or tmp_path / "lerobot-venv")
    python = venv / "bin" / "python"
    if not python.is_file():
        base = getattr(sys, "_base_executable", sys.executable)
        subprocess.run([base, "-m", "venv", str(venv)], check=True, timeout=300)
    if not _pip_reaches_pypi(python, tmp_path):
        pytest.skip("pip cannot reach PyPI")
    install = subprocess.run([str(python), "-m", "pip", "install", "-q", LEROBOT], capture_output=True, text=True,
                             timeout=3600)
    assert install.returncode == 0, f"pip install {LEROBOT} failed:\n{install.stdout[-3000:]}\n{install.stderr[-3000:]}"
    dump = tmp_path / "dump"
    dump.mkdir()
    loader = tmp_path / "load_export.py"
    loader.write_text(_LOADER)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env["HF_HUB_OFFLINE"] = "1"  # the export is local: nothing is fetched from the Hub
    done = subprocess.run([str(python), str(loader), str(export["out"]), str(dump)], capture_output=True, text=True,
                          timeout=900, env=env, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-4000:]
    report = json.loads((dump / "report.json").read_text())
    eps = export["episodes"]
    lengths = [len(ep.actions) for ep in eps]
    recorded = np.concatenate([np.asarray(ep.observations)[:n] for ep, n in zip(eps, lengths)])
    actions = np.concatenate([ep.actions for ep in eps]).astype(np.float32)
    states = np.concatenate([np.asarray(ep.infos["gripper_positions"], np.float32).reshape(n + 1, 6)[:n]
                             for ep, n in zip(eps, lengths)])
    ours, _ = _decode(sorted(export["out"].rglob("*.mp4"))[0])
    for backend, rep in report.items():
        assert rep["len"] == sum(lengths) and rep["num_episodes"] == 2 and rep["video_keys"] == [KEY], rep
        assert rep["fps"] == int(export["meta"]["control_rate"]) and rep["task"].startswith(ENV)
        np.testing.assert_array_equal(np.load(dump / f"{backend}-action.npy"), actions)
        np.testing.assert_array_equal(np.load(dump / f"{backend}-observation.state.npy"), states)
        np.testing.assert_array_equal(np.load(dump / f"{backend}-episode_index.npy"), np.repeat([0, 1], lengths))
        np.testing.assert_array_equal(np.load(dump / f"{backend}-frame_index.npy"),
                                      np.concatenate([np.arange(n) for n in lengths]))
        images = np.load(dump / f"{backend}-images.npy")
        assert images.shape == recorded.shape
        assert np.abs(images.astype(np.int16) - recorded).mean(axis=(1, 2, 3)).max() < 8
        # The same frames as this suite's PyAV decode (a decoder's colour conversion may differ by a level).
        assert np.abs(images.astype(np.int16) - ours).max() <= 2, backend

"""Benchmark records (benchmarks.records) and the PyBullet peer harness (skipped without pybullet)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from benchmarks import records


def test_figure_ratio_is_at_least_one_when_the_target_is_met():
    rate = records.Figure("steps_per_s", 45.0, "steps/s", target=30.0)
    time = records.Figure("reset_s", 0.25, "s", target=1.0, higher_is_better=False)
    slow = records.Figure("reset_s", 2.0, "s", target=1.0, higher_is_better=False)
    assert rate.ratio == pytest.approx(1.5) and time.ratio == pytest.approx(4.0) and slow.ratio == pytest.approx(0.5)
    assert "ratio 1.50, met" in rate.line() and "NOT met" in slow.line()
    assert records.Figure("peak_memory", 180.0, "MiB").ratio is None


def test_record_json_has_run_context_and_every_figure(tmp_path):
    record = records.Record("envs")
    record.add("steps_per_s", 45.0, "steps/s", 30.0, task="ClothFold-v0")
    record.add("peak_memory", 180.0, "MiB", task="ClothFold-v0")
    path = record.write(tmp_path / "sub" / "r.json")
    data = json.loads(path.read_text())
    assert data["suite"] == "envs" and data["timestamp"].endswith("+00:00")
    assert {"python", "mujoco", "numpy"} <= set(data["packages"]) and data["packages"]["mujoco"] == "4.0.1"
    assert data["machine"]["nproc"] >= 1 and len(data["machine"]["loadavg"]) == 3
    assert "git_revision" in data
    first, second = data["figures"]
    assert first == {"name": "steps_per_s", "value": 45.0, "unit": "steps/s", "target": 30.0,
                     "higher_is_better": True, "config": {"task": "ClothFold-v0"}, "ratio": 1.5}
    assert second["target"] is None and second["ratio"] is None


def test_record_refuses_duplicates_and_bad_values():
    record = records.Record("envs")
    record.add("steps_per_s", 45.0, "steps/s", task="a")
    with pytest.raises(ValueError, match="already recorded"):
        record.add("steps_per_s", 46.0, "steps/s", task="a")
    with pytest.raises(ValueError, match="must be finite"):
        record.add("x", float("nan"), "s")
    with pytest.raises(ValueError, match="target must be a positive"):
        record.add("x", 1.0, "s", target=0.0)
    with pytest.raises(ValueError, match="suite must be"):
        records.Record("no such/suite")


def test_default_path_is_under_outputs_perf():
    record = records.Record("peer")
    path = record.default_path()
    assert path.parent == records.DEFAULT_DIR and path.name.startswith("peer-") and path.suffix == ".json"


def test_pybullet_cloth_builds_with_every_vertex_and_steps():
    pytest.importorskip("pybullet")
    from benchmarks import peer_pybullet as peer
    from cloth_envs.mesh import square_grid

    mesh = square_grid(0.4, 6)
    start = np.column_stack([mesh.vertices, np.full(mesh.n_vertices, 0.005)])
    held = (mesh.keypoints["corner_mp"], mesh.keypoints["corner_pp"])
    camera = peer.Camera(np.array([0.0, -0.7, 0.9]), np.array([0.0, 0.6, -0.8]), np.array([0.0, 0.8, 0.6]), 45.0)
    cloth = peer.PyBulletCloth(mesh, start, held, camera=camera, image_size=(32, 32))
    try:
        assert cloth.positions().shape == (36, 3)
        target = cloth.anchor_positions() + [0.0, 0.0, 0.05]
        for _ in range(5):
            cloth.step(target)
        x = cloth.positions()
        assert np.isfinite(x).all() and cloth.sim_time == pytest.approx(5 * 8 / 500)
        assert np.allclose(x[list(held), 2], target[:, 2], atol=2e-3)  # the anchors lifted the corners
        assert x[:, 2].min() < 0.02  # the rest still lies near the floor
        image = cloth.render()
        assert image.shape == (32, 32, 3) and image.dtype == np.uint8 and image.std() > 0
    finally:
        cloth.close()


def test_peer_suite_writes_a_record_with_ratios(tmp_path):
    pytest.importorskip("pybullet")
    from benchmarks import perf

    path = tmp_path / "peer.json"
    perf.main(["peer", "--counts", "4", "--repeats", "1", "--sim-seconds", "0.2", "--json", str(path)])
    data = json.loads(path.read_text())
    assert data["suite"] == "peer" and data["packages"]["pybullet"] == "3.2.7"
    by_key = {(f["name"], tuple(sorted(f["config"].items()))): f for f in data["figures"]}
    rtf = [f for f in data["figures"] if f["name"] == "real_time_factor"]
    assert {f["config"]["simulator"] for f in rtf} == {"mujoco", "pybullet"} and len(rtf) == 5
    assert all(f["value"] > 0 and f["unit"] == "x real time" for f in rtf)
    ratios = [f for f in data["figures"] if f["name"] == "rtf_ours_over_pybullet"]
    assert {f["config"]["render"] for f in ratios} == {"none", "dedo_per_action", "equal_frames_10hz"}
    fold = by_key[("fold_distance", (("render", "none"), ("simulator", "pybullet"), ("vertices", "4x4")))]
    assert fold["target"] == 0.04 and fold["ratio"] == pytest.approx(0.04 / fold["value"])

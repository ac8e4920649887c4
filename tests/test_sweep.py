"""The resumable sweep (cloth_eval.sweep, benchmarks.sweep): config validation, rows and summary of
a tiny sweep, a SIGKILLed CLI sweep resumed without lost or duplicated rows, the Ray backend's rows
equal to the local ones, changed configs kept apart, and the dictionary cache."""

from __future__ import annotations

import copy
import dataclasses
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from cloth_eval import plots, sweep
from cloth_eval.reports import blas_kernels

REPO = Path(__file__).resolve().parents[1]
TASKS = ["ClothFold-v0", "ClothPlace-v0"]
TINY = {"name": "tiny", "tasks": TASKS, "seeds": "2000-2001", "max_steps": 3,
        "methods": [{"method": "expert"}, {"method": "zero"}], "report": {"bootstrap_reps": 100}}


def strip(rows):
    """Rows without the fields that differ between two runs of the same episode."""
    return sorted((({k: v for k, v in r.items() if k not in sweep.VOLATILE_FIELDS}) for r in rows),
                  key=lambda r: json.dumps(sweep.row_key(r)))


def lines_of(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("tiny")
    res = sweep.run_sweep(sweep.parse_config(TINY), out, workers=0, progress=False, log=lambda m: None)
    return out, res


# ------------------------------------------------------------------------------------ config
@pytest.mark.parametrize("change, message", [
    ({"tasks": ["ClothFold-v0", "ClothFoo-v0"]}, r"config tasks\[1\] must be one of \[.*\], got 'ClothFoo-v0'"),
    ({"methods": [{"method": "magic"}]}, r"config methods\[0\]\.method must be one of \['broyden', .*got 'magic'"),
    ({"conditions": [{"name": "wet", "wetness": 1}]}, r"conditions\[0\]: unknown key 'wetness' \(allowed: \["),
    ({"conditions": [{"material": "rubber"}]}, r"conditions\[0\]\.material must be one of \[.*\], got 'rubber'"),
    ({"conditions": [{"randomize_visuals": "yes"}]}, r"conditions\[0\]\.randomize_visuals must be True or False, "
                                                     r"got 'yes'"),
    ({"seeds": "10-11"}, r"seeds: seed 10 lies in 'demos', not in the test split 2000-2999"),
    ({"seeds": [2000, 500], "seed_split": "test"}, r"seed 500 lies in 'validation'"),
    ({"methods": [{"method": "how", "params": {"gian": 2}}]},
     r"methods\[0\]\.params \(method 'how'\): unknown key 'gian'; did you mean 'gain'\?"),
    ({"methods": [{"method": "how", "params": {"gain": {"ClothFold-v0": 2.0}}}]},
     r"methods\[0\]\.params\.gain: per-task values lack \['ClothPlace-v0'\]; give each task or a 'default'"),
    ({"methods": [{"method": "ppo"}]}, r"method 'ppo' needs \['model'\]"),
    ({"methods": [{"method": "zero"}, {"method": "zero"}]}, r"methods: labels must be unique"),
    ({"methods": [{"method": "expert", "goal_mode": "sequence"}], "tasks": ["ClothHumanStretch-v0"]},
     r"goal_mode \(ClothHumanStretch-v0\) must be one of \['single', 'set'\], got 'sequence'"),
    ({"dictionary": {"seeds": "2000-2001"}}, r"dictionary\.seeds: seed 2000 lies in 'test', not in the demos split"),
    ({"max_steps": 0}, r"config max_steps must be an integer in \[1, inf\], got 0"),
    ({"dictionary": {"materials": ["towel", "rubber"]}},
     r"dictionary\.materials\[1\] must be one of \['stretchable', 'towel', 'unstretchable'\], got 'rubber'"),
    ({"dictionary": {"randomize_visuals": "yes"}}, r"dictionary\.randomize_visuals must be True or False, got 'yes'"),
    ({"dictionary": {"pairs": "last"}}, r"dictionary\.pairs must be one of \['random', 'final', 'next'\], got 'last'"),
    ({"dictionary": {"n_word": 64}}, r"dictionary: unknown key 'n_word'; did you mean 'n_words'\?"),
    ({"methods": [{"method": "how", "dictionary": {"n_word": 64}}]},
     r"methods\[0\]\.dictionary: unknown key 'n_word'; did you mean 'n_words'\?"),
    ({"methods": [{"method": "how", "camera": "side"}]},
     r"methods\[0\]\.camera must be one of \['main', 'wide', 'top'\], got 'side'"),
    ({"dictionary": {"local_stride": 0}}, r"dictionary\.local_stride must be an integer in \[1, inf\], got 0"),
    ({"dictionary": {"kmeans_dims": 0}}, r"dictionary\.kmeans_dims must be an integer in \[1, inf\], got 0"),
    ({"dictionary": {"camera": "wide"}}, r"dictionary: unknown key 'camera'"),
    ({"methods": [{"method": "expert", "env": {"intermediate_goal": ["carried"]}}]},
     r"methods\[0\]\.env\.intermediate_goal: .*ClothFold-v0 takes no env argument 'intermediate_goal'"),
    ({"methods": [{"method": "expert", "env": {"frame_skp": 3}}]},
     r"methods\[0\]\.env\.frame_skp: ClothFold-v0 takes no env argument 'frame_skp'; did you mean 'frame_skip'\?"),
    ({"methods": [{"method": "expert", "env": {"camera": "wide"}}]},
     r"methods\[0\]\.env\.camera: .*'camera' is set by the sweep"),
    ({"methods": [{"method": "expert", "env": {"ClothPlace-v0": ["carried"], "default": {}}}]},
     r"methods\[0\]\.env\.ClothPlace-v0 must be a mapping of env keyword arguments, got \['carried'\]"),
    ({"bogus": 1}, r"\(top level\): unknown key 'bogus' \(allowed: \["),
    ({"report": {"pools": {"both": ["expert", "magic"]}}},
     r"report\.pools\.both member must be one of \['expert', 'zero'\], got 'magic'"),
    ({"report": {"pools": {"zero": ["expert", "zero"]}}},
     r"report\.pools\.zero: a pool's name must differ"),
    ({"report": {"pools": {"one": ["expert"]}}},
     r"report\.pools\.one must be a list of two or more different method labels, got \['expert'\]"),
])
def test_config_errors_name_the_key_and_value(change, message):
    with pytest.raises(ValueError, match=message):
        sweep.parse_config({**TINY, **change})


def test_profiles_are_valid(tmp_path):
    quick = sweep.make_plan(sweep.load_config(REPO / "benchmarks/configs/quick.yml"), tmp_path)
    assert quick.rows_expected == 80 and len({c.dictionary.key for c in quick.cells if c.dictionary}) == 2
    full = sweep.make_plan(sweep.load_config(REPO / "benchmarks/configs/full.yml"), tmp_path)
    assert set(full.config.tasks) == set(__import__("cloth_envs").task_ids())
    # fast-human is skipped on the robot tasks, and nothing is built or written by planning
    assert any("fast-human" in m and "ClothFold-v0" in m for m in full.skipped)
    assert not any(tmp_path.iterdir())


# ------------------------------------------------------------------------------------ a tiny sweep
def test_tiny_sweep_rows_and_summary(tiny):
    out, res = tiny
    assert res.complete and res.ran == 8 and not res.failures
    rows = lines_of(out / sweep.ROWS_FILE)
    assert len(rows) == 8 and len({sweep.row_key(r) for r in rows}) == 8
    assert {(r["task"], r["label"], r["seed"]) for r in rows} == \
        {(t, m, s) for t in TASKS for m in ("expert", "zero") for s in (2000, 2001)}
    for r in rows:
        assert r["steps"] == 3 and r["condition"] == "default" and r["format"] == sweep.ROW_FORMAT
        assert r["versions"]["mujoco"] == "4.0.1" and "git_revision" in r and r["latency_median_ms"] >= 0
        assert r["row_sha256"] == sweep.digest({k: v for k, v in r.items() if k != "row_sha256"})
        assert isinstance(r["is_success"], bool) and "normalized_performance" in r
        assert r["blas"] == blas_kernels() and r["blas"] != "unknown"
    # one hash per (task, method); the two tasks' cells differ
    assert len({(r["task"], r["label"], r["config_hash"]) for r in rows}) == 4
    assert len({r["config_hash"] for r in rows}) == 4
    md = (out / "summary.md").read_text()
    for t in TASKS:
        assert f"## {t}" in md
    for m in ("expert", "zero"):  # one line per task: episodes, then success with its interval
        assert len(re.findall(rf"^\| {m} \| default \| 2 \| \d+% \[\d+, \d+\] \| [-+]", md, re.M)) == 2
    assert "## All tasks" in md and "| expert | default | 2 | 4 |" in md
    assert (out / "bars.png").stat().st_size > 1000 and (out / "performance_profile.png").stat().st_size > 1000
    # one strip per (task, method): the goal images, then frames of the first seed's episode
    strips = sorted(p.name for p in (out / "strips").iterdir())
    assert strips == sorted(f"{t}-{m}.png" for t in TASKS for m in ("expert", "zero"))
    assert "![ClothFold-v0-zero](strips/ClothFold-v0-zero.png)" in md
    numbers = json.loads((out / "summary.json").read_text())
    cell = numbers["per_cell"]["ClothFold-v0|zero|default"]
    assert cell["n"] == 2 and cell["mean_ci"][0] <= cell["mean"] <= cell["mean_ci"][1]
    assert numbers["blas"] == {blas_kernels(): 8} and f"BLAS of the rows: {blas_kernels()} (8)." in md
    assert "more than one BLAS kernel set" not in md
    # rows of another kernel set (a resume on another CPU) are counted apart and flagged
    mixed = sweep.blas_counts([*rows[:2], {**rows[2], "blas": "openblas 0.3.31 SkylakeX"}, {"seed": 1}])
    assert mixed == {blas_kernels(): 2, "openblas 0.3.31 SkylakeX": 1, "unrecorded": 1}
    plan = sweep.make_plan(sweep.parse_config(TINY), out)
    (out / "mixed").mkdir()
    sweep.write_summary(plan, [*rows[:-1], {**rows[-1], "blas": "openblas 0.3.31 SkylakeX"}], out / "mixed")
    assert "more than one BLAS kernel set" in (out / "mixed" / "summary.md").read_text()
    # a second run finds every row and runs nothing
    again = sweep.run_sweep(sweep.parse_config(TINY), out, workers=0, progress=False, log=lambda m: None)
    assert again.ran == 0 and len(lines_of(out / sweep.ROWS_FILE)) == 8


def _session_pids(sid: int) -> list[int]:
    pids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[3]) == sid and fields[0] != "Z":
                pids.append(int(d.name))
    return pids


def test_a_pool_reports_its_methods_rows_together(tiny, tmp_path):
    out, res = tiny
    plan = sweep.make_plan(sweep.parse_config({**TINY, "report": {**TINY["report"],
                                                                  "pools": {"both": ["expert", "zero"]}}}), out)
    rows = lines_of(out / sweep.ROWS_FILE)
    nums = sweep.summary_numbers(plan, sweep.current_rows(plan, rows))
    for t in TASKS:
        pooled, parts = nums["per_cell"][f"{t}|both|default"], [[r for r in rows if r["task"] == t and r["label"] == m]
                                                                 for m in ("expert", "zero")]
        assert pooled["n"] == 4 and pooled["pool_of"] == ["expert", "zero"]
        assert pooled["success"] == pytest.approx(np.mean([r["is_success"] for p in parts for r in p]))
        assert pooled["mean"] == pytest.approx(np.mean([r["normalized_performance"] for p in parts for r in p]))
    md = sweep.write_summary(plan, rows, tmp_path).read_text()
    assert len(re.findall(r"^\| both \(pooled: expert, zero\) \| default \| 4 \| \d+% ", md, re.M)) == 2


def test_killed_cli_sweep_resumes_without_lost_or_repeated_rows(tmp_path):
    cfg = {**TINY, "name": "kill", "max_steps": 20}
    path = tmp_path / "kill.yml"
    path.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "out"
    rows_file = out / sweep.ROWS_FILE
    cmd = [sys.executable, "-m", "benchmarks.sweep", str(path), "--out", str(out), "--workers", "1", "--no-progress"]
    env = {**os.environ, "MUJOCO_GL": "egl"}
    proc = subprocess.Popen(cmd, cwd=REPO, env=env, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while not (rows_file.is_file() and b"\n" in rows_file.read_bytes()):
            assert proc.poll() is None, proc.stderr.read().decode()[-2000:]
            assert time.monotonic() < deadline, "no row within 120 s"
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        # the spawned worker notices that the sweep is gone and exits by itself
        deadline = time.monotonic() + 20
        while _session_pids(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert _session_pids(proc.pid) == []
    finally:
        for pid in _session_pids(proc.pid):
            os.kill(pid, signal.SIGKILL)
        if proc.stderr:
            proc.stderr.close()
    before = lines_of(rows_file)
    assert 1 <= len(before) < 8, "the sweep must be killed part way"
    # as if the kill had come in the middle of a write: half a row, no newline
    half = json.dumps({**before[0], "seed": 2999})[:60]
    with open(rows_file, "a") as fh:
        fh.write(half)
    done = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "dropped a half-written last line (60 bytes)" in done.stderr
    after = lines_of(rows_file)  # every line parses: the half row is gone
    keys = [sweep.row_key(r) for r in after]
    assert len(after) == 8 and len(set(keys)) == 8
    assert {(r["task"], r["label"], r["seed"]) for r in after} == \
        {(t, m, s) for t in TASKS for m in ("expert", "zero") for s in (2000, 2001)}
    assert after[:len(before)] == before  # the rows finished before the kill were kept, not run again
    assert all(r["steps"] == 20 for r in after)


def test_ray_backend_gives_the_local_rows(tiny, tmp_path, tmp_path_factory):
    pytest.importorskip("ray", reason="the Ray backend needs ray (pip install 'cloth-servo-suite[ray]')")
    out, _ = tiny
    ray_out = tmp_path / "ray"
    res = sweep.run_sweep(sweep.parse_config(TINY), ray_out, backend="ray", workers=2, progress=False,
                          ray_init={"_temp_dir": str(tmp_path_factory.mktemp("r")), "log_to_driver": False},
                          log=lambda m: None)
    assert res.complete and res.ran == 8
    ray_rows = lines_of(ray_out / sweep.ROWS_FILE)
    assert {r["backend"] for r in ray_rows} == {"ray"}
    assert strip(ray_rows) == strip(lines_of(out / sweep.ROWS_FILE))


def test_changed_config_does_not_mix_with_old_rows(tiny, tmp_path):
    out, res = tiny
    shutil.copytree(out, tmp_path / "out")
    out = tmp_path / "out"
    changed = {**TINY, "tasks": ["ClothFold-v0"], "seeds": [2000], "max_steps": 4, "methods": [{"method": "zero"}]}
    new = sweep.run_sweep(sweep.parse_config(changed), out, workers=0, progress=False, log=lambda m: None)
    assert new.ran == 1 and len(new.rows) == 1 and new.rows[0]["steps"] == 4
    old_hash = next(r["config_hash"] for r in res.rows if r["task"] == "ClothFold-v0" and r["label"] == "zero")
    assert new.rows[0]["config_hash"] != old_hash
    assert len(lines_of(out / sweep.ROWS_FILE)) == 9  # the old rows stay in the log
    md = (out / "summary.md").read_text()
    assert "1 of 1 episodes" in md and "8 row(s) of other configs or seeds" in md
    assert "| zero | default | 1 |" in md
    # back to the first config: its 8 rows are still current, nothing runs, the new row is ignored
    back = sweep.run_sweep(sweep.parse_config(TINY), out, workers=0, progress=False, log=lambda m: None)
    assert back.ran == 0 and len(back.rows) == 8 and all(r["steps"] == 3 for r in back.rows)
    # adding a seed keeps the old rows and runs only the new seed
    more = sweep.run_sweep(sweep.parse_config({**TINY, "seeds": "2000-2002"}), out, workers=0, progress=False,
                           log=lambda m: None)
    assert more.ran == 4 and len(more.rows) == 12


def test_row_store_rejects_a_damaged_line(tmp_path):
    store = sweep.RowStore(tmp_path / "rows.jsonl").open()
    row = {"task": "ClothFold-v0", "label": "zero", "condition": "default", "seed": 2000, "config_hash": "ab"}
    store.append(row)
    store.append({**row, "seed": 2001})
    text = (tmp_path / "rows.jsonl").read_text().replace('"seed": 2000', '"seed": 2002')
    (tmp_path / "rows.jsonl").write_text(text)
    with pytest.raises(ValueError, match=r"rows\.jsonl:1: row_sha256 does not match"):
        sweep.RowStore(tmp_path / "rows.jsonl").open()


# ------------------------------------------------------------------------------------ dictionaries
def test_dictionary_key_is_a_content_hash():
    s = sweep.DictionarySettings(seeds=(0, 1), n_pairs=40, n_words=8)
    v = sweep.package_versions()
    k = sweep.dictionary_key("ClothFold-v0", s, v)
    assert k == sweep.dictionary_key("cloth_envs:ClothFold-v0", copy.deepcopy(s), dict(v))
    changed = [sweep.dictionary_key("ClothPlace-v0", s, v),
               sweep.dictionary_key("ClothFold-v0", sweep.DictionarySettings(seeds=(0, 2), n_pairs=40, n_words=8), v),
               sweep.dictionary_key("ClothFold-v0", sweep.DictionarySettings(seeds=(0, 1), n_pairs=40, n_words=9), v),
               sweep.dictionary_key("ClothFold-v0", s, {**v, "numpy": "0.0"}),
               sweep.dictionary_key("ClothFold-v0", dataclasses.replace(s, materials=("towel", "stretchable")), v),
               sweep.dictionary_key("ClothFold-v0", dataclasses.replace(s, randomize_visuals=True), v),
               sweep.dictionary_key("ClothFold-v0", dataclasses.replace(s, pairs="final"), v),
               sweep.dictionary_key("ClothFold-v0", dataclasses.replace(s, local_stride=3), v),
               sweep.dictionary_key("ClothFold-v0", dataclasses.replace(s, kmeans_dims=128), v)]
    assert len({k, *changed}) == 10
    assert sweep.parse_config({**TINY, "dictionary": {"local_stride": 3}}).dictionary.local_stride == 3
    assert sweep.parse_config({**TINY, "dictionary": {"kmeans_dims": 128}}).dictionary.kmeans_dims == 128
    assert sweep.parse_config({**TINY, "dictionary": {"pairs": "final"}}).dictionary.pairs == "final"
    # the demonstrations do not depend on the dictionary's own settings
    assert sweep.dataset_key("ClothFold-v0", s, v) == \
        sweep.dataset_key("ClothFold-v0", sweep.DictionarySettings(seeds=(0, 1), n_pairs=99, n_words=3), v)


def test_a_new_expert_revision_records_new_demonstrations(monkeypatch):
    import cloth_envs

    s = sweep.DictionarySettings(seeds=(0, 1), n_pairs=40, n_words=8)
    v = sweep.package_versions()
    before = sweep.dataset_key("ClothPlace-v0", s, v), sweep.dictionary_key("ClothPlace-v0", s, v)
    spec = cloth_envs.TASKS["ClothPlace-v0"]
    assert spec.expert_revision == 0
    monkeypatch.setitem(cloth_envs.TASKS, "ClothPlace-v0", dataclasses.replace(spec, expert_revision=1))
    after = sweep.dataset_key("ClothPlace-v0", s, v), sweep.dictionary_key("ClothPlace-v0", s, v)
    assert after[0] != before[0] and after[1] != before[1]


def test_a_new_expert_or_goal_revision_is_a_new_cell(tmp_path, monkeypatch):
    import cloth_envs

    def hashes():
        plan = sweep.make_plan(sweep.parse_config(TINY), tmp_path / "out")
        return {(c.task, c.method): c.config_hash for c in plan.cells}

    spec = cloth_envs.TASKS["ClothPlace-v0"]
    before = hashes()
    revised = dataclasses.replace(spec, expert_revision=spec.expert_revision + 1)
    monkeypatch.setitem(cloth_envs.TASKS, "ClothPlace-v0", revised)
    after = hashes()
    assert after[("ClothPlace-v0", "expert")] != before[("ClothPlace-v0", "expert")]
    assert {k: v for k, v in after.items() if k != ("ClothPlace-v0", "expert")} == \
        {k: v for k, v in before.items() if k != ("ClothPlace-v0", "expert")}
    # new goals: every cell of the task is new, the other task's stay
    monkeypatch.setitem(cloth_envs.TASKS, "ClothPlace-v0", dataclasses.replace(revised, goal_revision=1))
    regoaled = hashes()
    assert all(regoaled[k] != after[k] for k in after if k[0] == "ClothPlace-v0")
    assert {k: v for k, v in regoaled.items() if k[0] != "ClothPlace-v0"} == \
        {k: v for k, v in after.items() if k[0] != "ClothPlace-v0"}


def test_dictionary_is_built_once_and_reused(tmp_path, monkeypatch):
    cfg = {**TINY, "tasks": ["ClothFold-v0"], "seeds": [2000],
           "methods": [{"method": "how", "params": {"gain": 2.0}}],
           "dictionary": {"seeds": [0, 1], "max_steps": 6, "n_pairs": 40, "n_words": 8, "fit_frames": 6}}
    res = sweep.run_sweep(sweep.parse_config(cfg), tmp_path, workers=0, progress=False, log=lambda m: None)
    assert res.complete and res.rows[0]["method"] == "how"
    built = list((tmp_path / "cache" / "dictionaries").glob("*.npz"))
    key = sweep.dictionary_key("ClothFold-v0", sweep.parse_config(cfg).dictionary)
    assert [p.name for p in built] == [f"ClothFold-v0-how+hog-{key[:16]}.npz"]
    # another gain: a new cell hash, the same dictionary key: nothing is collected or built again
    import cloth_eval.datasets
    import cloth_eval.dictionaries

    def fail(*a, **k):
        raise AssertionError("the cached dictionary should have been reused")

    monkeypatch.setattr(cloth_eval.datasets, "collect", fail)
    monkeypatch.setattr(cloth_eval.dictionaries, "build_from_trajectories", fail)
    mtime = built[0].stat().st_mtime_ns
    cfg2 = {**cfg, "methods": [{"method": "how", "params": {"gain": 1.0}}]}
    res2 = sweep.run_sweep(sweep.parse_config(cfg2), tmp_path, workers=0, progress=False, log=lambda m: None)
    assert res2.complete and res2.ran == 1 and res2.rows[0]["config_hash"] != res.rows[0]["config_hash"]
    assert built[0].stat().st_mtime_ns == mtime


def test_dictionaries_sharing_demonstrations_build_in_two_workers(tmp_path):
    # two dictionary seeds read the same demonstrations; built in parallel, both workers used to
    # record that dataset at once and both dictionaries failed (Minari: "already exists")
    cfg = {**TINY, "tasks": ["ClothFold-v0"], "seeds": [2000],
           "methods": [{"method": "how", "name": f"d{k}", "params": {"gain": 2.0}, "dictionary": {"seed": k}}
                       for k in (0, 1)],
           "dictionary": {"seeds": [0], "max_steps": 4, "n_pairs": 30, "n_words": 6, "fit_frames": 4}}
    plan = sweep.make_plan(sweep.parse_config(cfg), tmp_path)
    jobs = [c.dictionary.payload() for c in plan.cells]
    assert jobs[0]["key"] != jobs[1]["key"]
    assert [u["dataset_id"] for u in sweep.demonstration_units(jobs[0])] == \
        [u["dataset_id"] for u in sweep.demonstration_units(jobs[1])]
    res = sweep.run_sweep(sweep.parse_config(cfg), tmp_path, workers=2, progress=False, log=lambda m: None)
    assert res.complete and not res.failures and len(res.rows) == 2
    assert len(list((tmp_path / "cache" / "dictionaries").glob("*.npz"))) == 2
    assert len([d for d in (tmp_path / "cache" / "datasets" / "sweep").iterdir() if d.is_dir()]) == 1


def test_mixed_material_dictionary_is_built_from_one_dataset_per_material_and_visuals(tmp_path):
    from how_policy.dictionary import VisualFeedbackDictionary

    from cloth_eval.datasets import load_dataset

    cfg = {**TINY, "tasks": ["ClothFold-v0"], "seeds": [2000],
           "methods": [{"method": "how", "params": {"gain": 2.0},
                        "dictionary": {"materials": ["towel", "unstretchable"], "randomize_visuals": True}}],
           "dictionary": {"seeds": [0], "max_steps": 4, "n_pairs": 30, "n_words": 6, "fit_frames": 4}}
    res = sweep.run_sweep(sweep.parse_config(cfg), tmp_path, workers=0, progress=False, log=lambda m: None)
    assert res.complete and not res.failures
    datasets = sorted(d for d in (tmp_path / "cache" / "datasets" / "sweep").iterdir() if d.is_dir())
    assert [d.name.rsplit("-", 2)[1] for d in datasets] == ["towel", "unstretchable"]
    recorded = [load_dataset(d / "data")[1]["env_kwargs"] for d in datasets]
    assert [(k["material"], k["randomize_visuals"]) for k in recorded] == [("towel", True), ("unstretchable", True)]
    (path,) = (tmp_path / "cache" / "dictionaries").glob("*.npz")
    assert len(VisualFeedbackDictionary.load(path).meta["datasets"]) == 2


def test_a_method_camera_reaches_its_envs_and_its_dictionary_demonstrations(tmp_path):
    cfg = {**TINY, "tasks": ["ClothPlace-v0"],
           "methods": [{"method": "how", "name": "wide", "camera": "wide", "dictionary": {"n_words": 7}},
                       {"method": "how", "name": "main"}, {"method": "expert", "camera": "wide"}]}
    plan = sweep.make_plan(sweep.parse_config(cfg), tmp_path)
    cells = {c.label: c for c in plan.cells}
    assert cells["wide"].job["env_kwargs"]["camera"] == "wide" and "camera" not in cells["main"].job["env_kwargs"]
    assert cells["expert"].job["env_kwargs"]["camera"] == "wide" and cells["expert"].dictionary is None
    wide, main = cells["wide"].dictionary, cells["main"].dictionary
    assert wide.settings.camera == "wide" and wide.settings.n_words == 7 and main.settings.camera is None
    assert wide.settings.demo_env_kwargs() == {"camera": "wide"} and main.settings.demo_env_kwargs() == {}
    assert wide.dataset_id != main.dataset_id and wide.key != main.key


def test_a_method_camera_and_dictionary_may_be_per_task(tmp_path):
    cfg = {**TINY, "tasks": ["ClothPlace-v0", "ClothFold-v0"],
           "methods": [{"method": "how", "name": "mixed", "camera": {"ClothPlace-v0": "wide", "default": None},
                        "dictionary": {"ClothPlace-v0": {"n_words": 9}, "default": {}}},
                       {"method": "how", "name": "plain"},
                       {"method": "expert", "camera": {"ClothPlace-v0": "wide", "default": None}}]}
    plan = sweep.make_plan(sweep.parse_config(cfg), tmp_path)
    cells = {(c.task, c.label): c for c in plan.cells}
    place, fold = cells[("ClothPlace-v0", "mixed")], cells[("ClothFold-v0", "mixed")]
    assert place.job["env_kwargs"]["camera"] == "wide" and "camera" not in fold.job["env_kwargs"]
    assert place.dictionary.settings.camera == "wide" and place.dictionary.settings.n_words == 9
    assert fold.dictionary.settings.camera is None
    assert fold.dictionary.key == cells[("ClothFold-v0", "plain")].dictionary.key  # the sweep's own settings
    assert place.dictionary.key != cells[("ClothPlace-v0", "plain")].dictionary.key
    assert cells[("ClothPlace-v0", "expert")].job["env_kwargs"]["camera"] == "wide"
    assert cells[("ClothPlace-v0", "expert")].dictionary is None
    bad = {**cfg, "methods": [{"method": "how", "camera": {"ClothPlace-v0": "side", "default": None}}]}
    with pytest.raises(ValueError, match=r"methods\[0\]\.camera must be one of \['main', 'wide', 'top'\], got 'side'"):
        sweep.parse_config(bad)
    missing = {**cfg, "methods": [{"method": "how", "dictionary": {"ClothPlace-v0": {"n_words": 9}}}]}
    with pytest.raises(ValueError, match=r"methods\[0\]\.dictionary: per-task values lack \['ClothFold-v0'\]"):
        sweep.parse_config(missing)
    wrong = {**cfg, "methods": [{"method": "how", "dictionary": {"ClothPlace-v0": {"n_word": 9}, "default": {}}}]}
    with pytest.raises(ValueError, match=r"methods\[0\]\.dictionary\.ClothPlace-v0: unknown key 'n_word'; did you mean "
                                         r"'n_words'\?"):
        sweep.parse_config(wrong)


def test_a_method_env_section_reaches_its_envs_only(tmp_path):
    cfg = {**TINY, "tasks": ["ClothPlace-v0", "ClothFold-v0"],
           "methods": [{"method": "how", "name": "carried",
                        "env": {"ClothPlace-v0": {"intermediate_goals": ["carried"]}, "default": {}}},
                       {"method": "how", "name": "plain"}, {"method": "expert", "env": {"frame_skip": 3}}]}
    plan = sweep.make_plan(sweep.parse_config(cfg), tmp_path)
    cells = {(c.task, c.label): c for c in plan.cells}
    assert cells[("ClothPlace-v0", "carried")].job["env_kwargs"]["intermediate_goals"] == ["carried"]
    assert "intermediate_goals" not in cells[("ClothFold-v0", "carried")].job["env_kwargs"]
    assert all(cells[(t, "expert")].job["env_kwargs"]["frame_skip"] == 3 for t in cfg["tasks"])
    # the env section changes the rows, not the dictionary (its demonstrations are the same)
    carried, plain = cells[("ClothPlace-v0", "carried")], cells[("ClothPlace-v0", "plain")]
    assert carried.dictionary.key == plain.dictionary.key and carried.config_hash != plain.config_hash
    bad = {**cfg, "methods": [{"method": "how", "env": {"ClothPlace-v0": {"intermediate_goals": ["carried"]}}}]}
    with pytest.raises(ValueError, match=r"methods\[0\]\.env: per-task values lack \['ClothFold-v0'\]"):
        sweep.parse_config(bad)


def test_rl_methods_need_a_run_folder_and_get_learning_curves(tmp_path):
    run = tmp_path / "rl" / "ppo" / "ClothFold-v0" / "seed0"
    run.mkdir(parents=True)
    (run / "config.json").write_text(json.dumps({"format": "cloth_servo_suite.rl_run/1", "algo": "ppo",
                                                 "env_id": "ClothFold-v0", "env_kwargs": {"obs_mode": "rgb",
                                                                                          "image_size": 64}}))
    (run / "best_model.zip").write_bytes(b"not really a model")
    (run / "eval.csv").write_text("timesteps,mean_normalized_performance\n1000,0.1\n2000,0.3\n")
    cfg = {**TINY, "methods": [{"method": "ppo", "params": {"model": str(tmp_path / "rl/ppo/{task}/seed0")}}]}
    plan = sweep.make_plan(sweep.parse_config(cfg), tmp_path / "out")
    assert [c.task for c in plan.cells] == ["ClothFold-v0"]
    assert plan.cells[0].job["env_kwargs"]["image_size"] == 64  # the run's own env settings
    assert len(plan.skipped) == 1 and plan.skipped[0].startswith("ppo on ClothPlace-v0: no config.json in")
    (run / "best_model.zip").write_bytes(b"another model")  # a retrained model is a new cell
    assert sweep.make_plan(sweep.parse_config(cfg), tmp_path / "out").cells[0].config_hash != plan.cells[0].config_hash
    (tmp_path / "out").mkdir()
    md = sweep.write_summary(plan, [], tmp_path / "out").read_text()
    assert "| ppo | default | 0 | no rows yet |" in md and "![learning_curves](learning_curves.png)" in md
    assert (tmp_path / "out" / "learning_curves.png").stat().st_size > 1000
    (run / "eval.csv").write_text("timesteps,mean_normalized_performance,success_rate\n1000,0.1,0.0\n2000,0.3,0.4\n")
    levels = {"ClothFold-v0": {"expert": {"mean_normalized_performance": 0.9, "success_rate": 1.0}, "old": 0.5}}
    one = plots.learning_curves(tmp_path / "rl", ["ClothFold-v0"], ["ppo"], tmp_path / "one.png",
                                levels=levels, metrics=["success_rate"])
    both = plots.learning_curves(tmp_path / "rl", ["ClothFold-v0"], ["ppo"], tmp_path / "both.png", levels=levels)
    assert cv2.imread(str(both)).shape[0] > 1.8 * cv2.imread(str(one)).shape[0]  # a row of panels per metric
    with pytest.raises(ValueError, match=r"metrics must be some of \['mean_normalized_performance', "
                                         r"'success_rate'\], got \['return'\]"):
        plots.learning_curves(tmp_path / "rl", ["ClothFold-v0"], ["ppo"], tmp_path / "x.png", metrics=["return"])


def test_publish_generates_the_readme_tables(tiny, tmp_path):
    from benchmarks import publish

    out, _ = tiny
    readme = tmp_path / "README.md"
    readme.write_text("intro\n<!-- results:closed-loop -->\nold, typed\n<!-- /results:closed-loop -->\nend\n")
    page = tmp_path / "results.md"  # a block of the results page is replaced there
    page.write_text("# Results\n<!-- results:visuals -->\nold page table\n<!-- /results:visuals -->\n")
    rc = publish.main(["--sweep", str(out), "--results", str(tmp_path / "results"), "--readme", str(readme),
                       "--page", str(page),
                       "--offline", str(tmp_path / "none"), "--study", str(tmp_path / "none"),
                       "--rl", str(tmp_path / "no-rl"), "--conditions", str(tmp_path / "none"),
                       "--servo", str(tmp_path / "none"), "--materials", str(tmp_path / "none"),
                       "--materials-best", str(tmp_path / "none"),
                       "--dictionary-seeds", str(tmp_path / "none"), "--human-goals", str(tmp_path / "none"),
                       "--goal-resolution", str(tmp_path / "none")])
    text = readme.read_text()
    assert rc == 0 and "old, typed" not in text and text.startswith("intro\n") and text.endswith("end\n")
    assert "old page table" not in page.read_text() and page.read_text().startswith("# Results\n")
    summary = json.loads((out / "summary.json").read_text())
    zero = summary["per_cell"]["ClothFold-v0|zero|default"]
    assert f"| do nothing | {100 * zero['success']:.0f}% [" in text and f"/ {zero['mean']:+.2f} |" in text
    assert (tmp_path / "results" / out.name / "summary.md").is_file()
    assert sorted(p.name for p in (tmp_path / "results" / out.name / "strips").iterdir()) == \
        sorted(f"{t}-expert.png" for t in TASKS)  # only the listed methods' strips are copied
    with pytest.raises(ValueError, match="no block"):
        publish.replace_block("no markers", "closed-loop", "x")
    # the rows go in gzip-compressed, and a sweep started from them runs only the changed cells
    archive = tmp_path / "results" / out.name / "rows.jsonl.gz"
    assert sweep.load_archived_rows(archive) == lines_of(out / sweep.ROWS_FILE)
    changed = {**TINY, "methods": [{"method": "expert"}, {"method": "zero"}, {"method": "random"}]}
    res = sweep.run_sweep(sweep.parse_config(changed), tmp_path / "again", workers=0, progress=False,
                          log=lambda m: None, rows_from=archive)
    assert res.complete and res.ran == 4 and {r["label"] for r in lines_of(tmp_path / "again" / sweep.ROWS_FILE)[8:]} \
        == {"random"}
    assert lines_of(tmp_path / "again" / sweep.ROWS_FILE)[:8] == lines_of(out / sweep.ROWS_FILE)


def test_rows_from_a_damaged_archive_name_the_file_and_line(tiny, tmp_path):
    out, _ = tiny
    rows = lines_of(out / sweep.ROWS_FILE)
    damaged = tmp_path / "rows.jsonl"
    damaged.write_text("".join(json.dumps({**r, "return": 0.0} if i == 2 else r) + "\n" for i, r in enumerate(rows)))
    with pytest.raises(ValueError, match=r"rows\.jsonl:3: row_sha256 does not match"):
        sweep.run_sweep(sweep.parse_config(TINY), tmp_path / "out", workers=0, progress=False, log=lambda m: None,
                        rows_from=damaged)
    with pytest.raises(ValueError, match=r"rows_from '.*missing.jsonl.gz' is not a file"):
        sweep.run_sweep(sweep.parse_config(TINY), tmp_path / "out", workers=0, progress=False, log=lambda m: None,
                        rows_from=tmp_path / "missing.jsonl.gz")


def test_success_strips_rerun_a_successful_row_and_check_it(tiny, tmp_path):
    out, _ = tiny
    plan = sweep.make_plan(sweep.parse_config(TINY), out)
    rows = lines_of(out / sweep.ROWS_FILE)
    assert not any(r["is_success"] for r in rows)  # 3 steps: nothing succeeds, so no strip
    assert sweep.success_strips(plan, rows, tmp_path, ["expert"]) == []
    # a row that claims a success its episode does not reproduce is refused
    claimed = [dict(r, is_success=True) if (r["task"], r["label"], r["seed"]) == ("ClothFold-v0", "expert", 2001)
               else r for r in rows]
    with pytest.raises(RuntimeError, match="ClothFold-v0 / expert / default seed 2001: the rerun gave"):
        sweep.success_strips(plan, claimed, tmp_path, ["expert"])
    assert list((tmp_path / "strips").iterdir()) == []  # no strip of an episode that did not succeed


def test_publish_drops_table_gives_each_conditions_change_from_the_default():
    from benchmarks import publish

    cell = {"success_ci": [0, 1], "mean": 0.5}
    summary = {"per_cell": {"ClothFold-v0|best|default": {**cell, "success": 0.95},
                            "ClothFold-v0|best|towel": {**cell, "success": 0.65},
                            "ClothFold-v0|best|physics": {**cell, "success": 1.0},
                            "ClothPlace-v0|best|default": {**cell, "success": 0.9}}}
    table = publish.drops_table(summary, ["ClothFold-v0", "ClothPlace-v0"], ["best"], {"best": "servo"})
    assert table.splitlines()[2:] == ["| servo | towel | -30 (95% -> 65%) | n/a |",
                                      "| servo | physics | +5 (95% -> 100%) | n/a |"]


def test_publish_goal_resolution_table():
    from benchmarks import publish

    row = {"camera": "wide", "env_id": "ClothPlace-v0", "expert_error": 0.35, "shift_errors": [0.2, 0.4],
           "equivalent_shift": 0.0175, "expert_metric_name": "placement_distance", "expert_metric": 0.021}
    rec = {"format": "cloth_servo_suite.goal_resolution/1",
           "settings": {"camera": "wide", "seeds": "500-519", "shifts": [0.01, 0.02]}, "rows": [row]}
    beyond = {**rec, "rows": [{**row, "camera": "main", "equivalent_shift": float("nan")}]}
    text = publish.goal_resolution_table([rec, beyond])
    assert "| wide | ClothPlace-v0 | 0.350 | 0.200 | 0.400 | 1.8 cm | placement_distance 0.021 |" in text
    assert "| main | ClothPlace-v0 | 0.350 | 0.200 | 0.400 | beyond |" in text and "seeds 500-519" in text
    with pytest.raises(ValueError, match="different shifts"):
        publish.goal_resolution_table([rec, {**rec, "settings": {**rec["settings"], "shifts": [0.01]}}])


def test_cli_methods_runs_only_the_named_entries_with_the_whole_configs_hashes(tmp_path, capsys):
    from benchmarks import sweep as cli

    cfg = {**TINY, "name": "only", "tasks": TASKS[:1]}
    path = tmp_path / "only.yml"
    path.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "out"
    assert cli.main([str(path), "--out", str(out), "--workers", "0", "--no-progress", "--methods", "zero"]) == 0
    rows = lines_of(out / sweep.ROWS_FILE)
    whole = {c.label: c.config_hash for c in sweep.make_plan(sweep.parse_config(cfg), out).cells}
    assert {r["label"] for r in rows} == {"zero"} and len(rows) == 2
    assert {r["config_hash"] for r in rows} == {whole["zero"]}
    assert cli.main([str(path), "--out", str(out), "--methods", "ppo"]) == 2
    assert "--methods ['ppo']: the config's method entries are ['expert', 'zero']" in capsys.readouterr().err


def test_publish_held_out_levels_are_the_servo_and_expert_defaults(tmp_path):
    from benchmarks import publish

    cells = {"ClothFold-v0|how|default": {"mean": 0.3, "success": 0.25},
             "ClothFold-v0|how|visuals": {"mean": 0.1, "success": 0.0},
             "ClothFold-v0|expert|default": {"mean": 0.9, "success": 1.0},
             "ClothFold-v0|ppo|default": {"mean": 0.5, "success": 0.5}}
    path = tmp_path / "summary.json"
    path.write_text(json.dumps({"per_cell": cells}))
    assert publish.held_out_levels(path) == {"ClothFold-v0": {
        "HOW+HOG servo, held out": {"mean_normalized_performance": 0.3, "success_rate": 0.25},
        "expert, held out": {"mean_normalized_performance": 0.9, "success_rate": 1.0}}}

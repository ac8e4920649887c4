"""The dictionaries that ship with the package: each robot-only task's ``best`` recipe, checksummed,
within the size budget, and taken by the sweep's plan (``servo_for``, ``make demo``) where the cache
has none of the same key."""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path

from how_policy.dictionary import VisualFeedbackDictionary

from cloth_eval import sweep
from cloth_eval.shipped import MAX_SHIPPED_BYTES, SHIPPED, SHIPPED_TASKS, shipped_records


def test_every_robot_only_task_ships_its_best_dictionary_within_the_budget():
    records = shipped_records()
    assert sorted(r["task"] for r in records) == sorted(SHIPPED_TASKS)
    assert sum(p.stat().st_size for p in SHIPPED.iterdir()) <= MAX_SHIPPED_BYTES
    for record in records:
        path = Path(record["path"])
        assert record["format"] == sweep.DICTIONARY_CACHE_FORMAT and record["key"][:16] in path.name
        vfd = VisualFeedbackDictionary.load(path)  # no pickle; the SHA-256 over its arrays is checked
        assert vfd.meta["sweep_dictionary_key"] == record["key"] and vfd.meta["env_id"] == record["task"]
        # built from the recipe's settings as they are now: the same key under the record's versions
        config = sweep.parse_config({"name": "shipped", "tasks": [record["task"]], "seeds": "2000",
                                     "methods": [{"recipe": "best"}]})
        job = sweep.make_plan(config, path.parent, versions=record["versions"], cache=path.parent).cells[0].dictionary
        assert job.key == record["key"]
        assert {k: v for k, v in json.loads(json.dumps(asdict(job.settings))).items() if v is not None} == \
            {k: v for k, v in record["settings"].items() if v is not None}


def test_the_plan_takes_a_shipped_dictionary_only_under_its_key(tmp_path):
    record = next(r for r in shipped_records() if r["task"] == "ClothPlace-v0")
    config = sweep.parse_config({"name": "shipped", "tasks": ["ClothPlace-v0"], "seeds": "2000",
                                 "methods": [{"recipe": "best"}]})
    same = sweep.make_plan(config, tmp_path, versions=record["versions"], cache=tmp_path).cells[0].dictionary
    assert same.key == record["key"] and Path(same.path) == Path(record["path"])
    assert sweep.jobs.dictionary_is_built(Path(same.path), same.key)  # nothing to build
    other = sweep.make_plan(config, tmp_path, versions={**record["versions"], "numpy": "0.0"},
                            cache=tmp_path).cells[0].dictionary
    assert other.key != record["key"] and Path(other.path).parent == tmp_path / "dictionaries"
    # a dictionary in the cache under the same key is taken before the shipped one
    (tmp_path / "dictionaries").mkdir()
    cached = tmp_path / "dictionaries" / Path(record["path"]).name
    cached.write_bytes(b"")
    again = sweep.make_plan(config, tmp_path, versions=record["versions"], cache=tmp_path).cells[0].dictionary
    assert Path(again.path) == cached


def test_each_shipped_record_names_the_versions_it_was_built_with():
    for record in shipped_records():
        assert {"python", "numpy", "mujoco", "cloth-servo-suite"} <= set(record["versions"])
        assert json.loads(Path(record["path"]).with_suffix(".json").read_text())["key"] == record["key"]

"""The committed result folders (benchmarks/results/<profile>/): their profiles still plan the cells they hold
(the same config hashes), their rows (format 1) read as format 2, and the summary numbers computed again from
them are the committed ones, so benchmarks.publish gives the same tables."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cloth_eval import sweep

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = sorted(p.parent for p in (ROOT / "benchmarks" / "results").glob("*/rows.jsonl.gz"))


def _plan(folder: Path) -> tuple[sweep.Plan, dict]:
    committed = json.loads((folder / "plan.json").read_text())
    config = sweep.load_config(ROOT / committed["config"]["source"])
    return sweep.make_plan(config, folder, versions=committed["cells"][0]["versions"]), committed


def test_the_folders_are_there() -> None:
    assert len(FOLDERS) >= 6 and ROOT / "benchmarks" / "results" / "human-fold" in FOLDERS


@pytest.mark.parametrize("folder", FOLDERS, ids=[f.name for f in FOLDERS])
def test_a_committed_folder_plans_reads_and_summarises_as_committed(folder: Path) -> None:
    plan, committed = _plan(folder)
    assert {(c.task, c.label, c.condition): c.config_hash for c in plan.cells} == \
        {(c["task"], c["label"], c["condition"]): c["config_hash"] for c in committed["cells"]}
    rows = sweep.load_archived_rows(folder / "rows.jsonl.gz")
    assert rows and all(r["format"] == sweep.ROW_FORMAT and "registry_method" not in r for r in rows)
    assert {(r["label"], r["method"]) for r in rows} == {(c.label, c.method) for c in plan.cells}
    current = sweep.current_rows(plan, rows)
    assert len(current) == plan.rows_expected
    summary = json.loads((folder / "summary.json").read_text())
    if "rates" in summary:  # benchmarks.disturbance_plots' summary of the rows
        from benchmarks.disturbance_plots import rates

        assert json.loads(json.dumps(rates(current))) == summary["rates"]
        return
    pools = dict(plan.config.report.pools)
    for key, cell in summary["per_cell"].items():  # the point figures; the intervals are drawn from them
        task, label, condition = key.split("|")
        labels = pools.get(label, (label,))
        mine = [r for r in current if (r["task"], r["condition"]) == (task, condition) and r["label"] in labels]
        assert len(mine) == cell["n"], key
        assert np.mean([r["is_success"] for r in mine]) == pytest.approx(cell["success"], abs=1e-12)
        assert np.mean([r["normalized_performance"] for r in mine]) == pytest.approx(cell["mean"], abs=1e-12)
        assert np.mean([r["return"] for r in mine]) == pytest.approx(cell["mean_return"], abs=1e-9)


def test_a_format_1_row_reads_as_format_2_and_a_damaged_one_is_refused(tmp_path: Path) -> None:
    old = {"task": "ClothFold-v0", "method": "best", "registry_method": "how", "condition": "default", "seed": 2000,
           "config_hash": "ab", "format": sweep.ROW_FORMAT_1}
    old["row_sha256"] = sweep.digest(old)
    (tmp_path / "rows.jsonl").write_text(json.dumps(old) + "\n")
    (row,) = sweep.load_archived_rows(tmp_path / "rows.jsonl")
    assert row["label"] == "best" and row["method"] == "how" and row["format"] == sweep.ROW_FORMAT
    assert sweep.read_rows(tmp_path / "rows.jsonl") == [row]
    (tmp_path / "rows.jsonl").write_text(json.dumps({**old, "seed": 2001}) + "\n")
    with pytest.raises(ValueError, match="row_sha256 does not match"):
        sweep.load_archived_rows(tmp_path / "rows.jsonl")

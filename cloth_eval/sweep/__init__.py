"""Resumable evaluation sweeps: tasks x methods x seeds x conditions, one JSON line per episode.

    from cloth_eval.sweep import load_config, run_sweep

    config = load_config("benchmarks/configs/quick.yml")
    result = run_sweep(config, "outputs/sweeps/quick", workers=2)   # resumes what the folder lacks
    print(result.summary, result.ran, len(result.failures))

From the command line: ``python -m benchmarks.sweep CONFIG.yml`` (:mod:`benchmarks.sweep`). The config
schema, the row format and resume, config hashing, the dictionary cache, the backends and the report
are described in ``docs/evaluation.md`` ("Sweep configuration reference").

Modules: :mod:`~cloth_eval.sweep.config` (the schema and its parser; the dictionary builds and the conditions
are the settings dataclasses of :mod:`cloth_eval.settings`), :mod:`~cloth_eval.sweep.keys`
(content hashes), :mod:`~cloth_eval.sweep.plan` (cells and their config hashes),
:mod:`~cloth_eval.sweep.rows` (``rows.jsonl``), :mod:`~cloth_eval.sweep.jobs` (the workers' work),
:mod:`~cloth_eval.sweep.backends` (local processes, Ray), :mod:`~cloth_eval.sweep.run`
(:func:`run_sweep`) and :mod:`~cloth_eval.sweep.report` (``summary.md``, plots, strips).
"""

from cloth_eval.sweep.backends import LocalBackend, Outcome, RayBackend, make_backend
from cloth_eval.settings import BACKENDS, Condition, DictionarySettings, per_task
from cloth_eval.sweep.config import (CONFIG_FORMAT, SEED_SPLITS, MethodEntry, ReportSettings, SweepConfig, TaskEntry,
                                     load_config, parse_config)
from cloth_eval.sweep.jobs import build_dictionary_file, collect_demonstrations, demonstration_units, run_row
from cloth_eval.sweep.keys import (CELL_FORMAT, DICTIONARY_CACHE_FORMAT, ROW_FORMAT, ROW_FORMAT_1, VERSION_PACKAGES,
                                   dataset_key, dictionary_key, digest, package_versions)
from cloth_eval.sweep.plan import Cell, DictionaryJob, Plan, make_plan
from cloth_eval.sweep.report import blas_counts, strip_path, success_strips, summary_numbers, write_summary
from cloth_eval.sweep.rows import (KEY_FIELDS, ROWS_FILE, VOLATILE_FIELDS, Failure, Row, RowStore, archive_rows,
                                   current_rows, folder_lock, load_archived_rows, read_rows, row_key, seal_row,
                                   upgrade_row)
from cloth_eval.sweep.run import SweepResult, run_sweep

__all__ = [
    "BACKENDS", "CELL_FORMAT", "CONFIG_FORMAT", "DICTIONARY_CACHE_FORMAT", "KEY_FIELDS", "ROWS_FILE", "ROW_FORMAT",
    "ROW_FORMAT_1", "SEED_SPLITS", "VERSION_PACKAGES", "VOLATILE_FIELDS",
    "Cell", "Condition", "DictionaryJob", "DictionarySettings", "Failure", "LocalBackend", "MethodEntry", "Outcome",
    "Plan", "RayBackend", "ReportSettings", "Row", "RowStore", "SweepConfig", "SweepResult", "TaskEntry",
    "archive_rows", "blas_counts", "build_dictionary_file", "collect_demonstrations", "current_rows", "dataset_key",
    "demonstration_units", "dictionary_key", "digest", "folder_lock", "load_archived_rows", "load_config",
    "make_backend", "make_plan",
    "package_versions", "parse_config", "per_task", "read_rows", "row_key", "run_row",
    "run_sweep", "seal_row", "strip_path", "success_strips", "summary_numbers", "upgrade_row", "write_summary",
]

"""The sweep itself: :func:`run_sweep` runs every row of a config that the output folder lacks."""

from __future__ import annotations

import json
import os
import sys
import traceback
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Mapping

from cloth_eval.reports import git_revision, json_default, write_json
from cloth_eval.sweep.backends import make_backend
from cloth_eval.sweep.config import CONFIG_FORMAT, SweepConfig
from cloth_eval.sweep.jobs import (build_dictionary, demonstration_units, dictionary_is_built, record_demonstrations,
                                   run_row)
from cloth_eval.sweep.plan import Plan, make_plan
from cloth_eval.sweep.report import strip_path, write_summary
from cloth_eval.sweep.rows import KEY_FIELDS, ROWS_FILE, RowStore, current_rows, folder_lock, load_archived_rows


@dataclass
class SweepResult:
    plan: Plan
    rows: list[dict[str, Any]]
    ran: int
    failures: list[dict[str, Any]]
    summary: Path | None
    repaired_bytes: int = 0

    @property
    def complete(self) -> bool:
        return not self.failures and len(self.rows) == self.plan.rows_expected


def _error_text(exc: BaseException) -> tuple[str, str]:
    short = f"{type(exc).__name__}: {exc}".splitlines()[0][:300]
    return short, "".join(traceback.format_exception(exc))


def run_sweep(config: SweepConfig, out: str | os.PathLike, *, backend: str = "local", workers: int = 2,
              ray_address: str | None = None, ray_init: Mapping[str, Any] | None = None,
              progress: bool = True, summary: bool = True, log: Callable[[str], None] | None = None,
              rows_from: str | os.PathLike | None = None) -> SweepResult:
    """Run every row of ``config`` that ``<out>/rows.jsonl`` does not hold yet, then write the summary.

    ``rows_from``: a ``rows.jsonl`` or ``rows.jsonl.gz`` (a published profile's rows) whose rows of this
    plan (the same task, method, condition, seed and config hash) go into ``<out>/rows.jsonl`` first,
    so that only the cells whose config changed run."""
    from tqdm import tqdm

    log = log or (lambda m: print(m, file=sys.stderr, flush=True))
    out = Path(out)
    be = make_backend(backend, workers, ray_address, ray_init)
    archived = load_archived_rows(rows_from) if rows_from is not None else []
    with folder_lock(out):
        plan = make_plan(config, out)
        write_json(out / "plan.json", {"format": CONFIG_FORMAT, "config": config.as_dict(),
                                       "cells": [c.job for c in plan.cells], "skipped": list(plan.skipped)})
        store = RowStore(out / ROWS_FILE).open()
        if store.repaired_bytes:
            log(f"{store.path}: dropped a half-written last line ({store.repaired_bytes} bytes); "
                "its episode runs again")
        if rows_from is not None:
            log(f"took {store.take(archived, plan.keys())} of the {len(archived)} row(s) of {rows_from}")
        todo = [(c, s) for c in plan.cells for s in plan.seeds if c.key(s) not in store]
        log(plan.describe() + f"\n  {plan.rows_expected - len(todo)} episode(s) already in {store.path}, "
            f"{len(todo)} to run ({be.name} backend, {workers} worker(s))")
        failures: list[dict[str, Any]] = []
        git_rev = git_revision()
        ran = 0
        if todo:
            with be:
                # 1. the dictionaries of cells with rows left
                jobs = list({c.dictionary.key: c.dictionary for c, _ in todo if c.dictionary is not None}.values())
                jobs = [j for j in jobs if not dictionary_is_built(Path(j.path), j.key)]
                broken: dict[str, str] = {}
                if jobs:
                    # the demonstrations first, each dataset once: dictionaries that share one (other
                    # seeds or word counts of the same demonstrations) would otherwise record it in two
                    # workers at once, and both fail (Minari refuses the second id; the first loses its file)
                    units = list({u["dataset_id"]: u for j in jobs for u in demonstration_units(j.payload())}.values())
                    log(f"recording or checking {len(units)} demonstration dataset(s), then building {len(jobs)} "
                        f"dictionary(ies) under {out / 'cache'}")
                    for i, _, exc in tqdm(be.imap(record_demonstrations, units), total=len(units),
                                          desc="demonstrations", disable=not progress):
                        if exc is not None:
                            short, tb = _error_text(exc)
                            failures.append({"task": units[i]["task"], "what": "demonstrations",
                                             "dataset_id": units[i]["dataset_id"], "error": short, "traceback": tb})
                            log(f"FAILED demonstrations {units[i]['dataset_id']}: {short}")
                    for i, _, exc in tqdm(be.imap(build_dictionary, [j.payload() for j in jobs]), total=len(jobs),
                                          desc="dictionaries", disable=not progress):
                        if exc is not None:
                            broken[jobs[i].key], tb = _error_text(exc)
                            failures.append({"task": jobs[i].task, "what": "dictionary", "error": broken[jobs[i].key],
                                             "traceback": tb})
                            log(f"FAILED dictionary for {jobs[i].task}: {broken[jobs[i].key]}")
                for c, s in todo:
                    if c.dictionary is not None and c.dictionary.key in broken:
                        failures.append({**dict(zip(KEY_FIELDS, c.key(s))), "what": "episode",
                                         "error": f"its dictionary failed: {broken[c.dictionary.key]}"})
                todo = [(c, s) for c, s in todo if c.dictionary is None or c.dictionary.key not in broken]
                # 2. the episodes, grouped by cell so that workers keep their env
                tasks = list(dict.fromkeys(c.task for c, _ in todo))
                bars = {t: tqdm(total=sum(c.task == t for c, _ in todo), desc=t, unit="ep", position=i,
                                disable=not progress, leave=True) for i, t in enumerate(tasks)}
                try:
                    payloads = [{"cell": dict(c.job), "seed": s} for c, s in todo]
                    first_condition = plan.cells[0].condition if plan.cells else None
                    for (c, s), pl in zip(todo, payloads):  # a strip of the first seed, first condition
                        if c.condition == first_condition and s == plan.seeds[0]:
                            pl["strip"] = str(strip_path(out, c.task, c.label))
                    for i, row, exc in be.imap(run_row, payloads):
                        c, s = todo[i]
                        bars[c.task].update(1)
                        if exc is not None:
                            short, tb = _error_text(exc)
                            failures.append({**dict(zip(KEY_FIELDS, c.key(s))), "what": "episode", "error": short,
                                             "traceback": tb})
                            if type(exc).__name__ == "BrokenProcessPool":  # every pending row would fail the same way
                                log(f"STOPPED: a worker process died ({short}); the finished rows are kept, "
                                    "start the sweep again to run the rest")
                                break
                            log(f"FAILED {c.task} {c.label} [{c.condition}] seed {s}: {short}")
                            continue
                        row.update(git_revision=git_rev, backend=be.name,
                                   finished_at=datetime.now(timezone.utc).isoformat(timespec="seconds"))
                        store.append(row)
                        ran += 1
                finally:
                    for b in bars.values():
                        b.close()
        if failures:
            with open(out / "failures.jsonl", "a") as fh:
                for f in failures:
                    fh.write(json.dumps({**f, "at": datetime.now(timezone.utc).isoformat(timespec="seconds")},
                                        default=json_default) + "\n")
        rows = current_rows(plan, store.rows)
        path = write_summary(plan, store.rows, out) if summary else None
    return SweepResult(plan=plan, rows=rows, ran=ran, failures=failures, summary=path,
                       repaired_bytes=store.repaired_bytes)

"""The sweep itself: :func:`run_sweep` runs every row of a config that the output folder lacks, in three
phases (:class:`Phases`): the demonstrations, the dictionaries, the episodes."""

from __future__ import annotations

import json
import os
import sys
import traceback
from dataclasses import dataclass, field, replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Mapping

from cloth_eval.reports import git_revision, json_default, write_json
from cloth_eval.sweep.backends import make_backend
from cloth_eval.sweep.config import CONFIG_FORMAT, SweepConfig
from cloth_eval.sweep.jobs import (build_dictionary_file, demonstration_units, dictionary_is_built,
                                   record_demonstrations, run_row)
from cloth_eval.sweep.plan import Cell, DictionaryJob, Plan, make_plan
from cloth_eval.sweep.report import strip_path, write_summary
from cloth_eval.sweep.rows import ROWS_FILE, Failure, RowStore, current_rows, folder_lock, load_archived_rows


@dataclass
class SweepResult:
    plan: Plan
    rows: list[dict[str, Any]]
    ran: int
    failures: list[Failure]
    summary: Path | None
    repaired_bytes: int = 0

    @property
    def complete(self) -> bool:
        return not self.failures and len(self.rows) == self.plan.rows_expected


def _error_text(exc: BaseException) -> tuple[str, str]:
    short = f"{type(exc).__name__}: {exc}".splitlines()[0][:300]
    return short, "".join(traceback.format_exception(exc))


def _episode_failure(cell: Cell, seed: int, error: str, tb: str | None = None) -> Failure:
    return Failure(what="episode", task=cell.task, error=error, traceback=tb, label=cell.label,
                   condition=cell.condition, seed=int(seed), config_hash=cell.config_hash)


@dataclass
class Phases:
    """The three phases of a sweep on one backend; each records what failed in ``failures``."""

    backend: Any
    out: Path
    log: Callable[[str], None]
    progress: bool
    failures: list[Failure] = field(default_factory=list)

    def demonstrations(self, jobs: list[DictionaryJob]) -> None:
        """Record (or check) each demonstration dataset of ``jobs`` once: dictionaries that share one
        would otherwise record it in two workers at once, and both fail."""
        from tqdm import tqdm

        units = list({u["dataset_id"]: u for j in jobs for u in demonstration_units(j.payload())}.values())
        self.log(f"recording or checking {len(units)} demonstration dataset(s), then building {len(jobs)} "
                 f"dictionary(ies) under {Path(jobs[0].path).parent.parent}")
        for i, _, exc in tqdm(self.backend.imap(record_demonstrations, units), total=len(units),
                              desc="demonstrations", disable=not self.progress):
            if exc is not None:
                short, tb = _error_text(exc)
                self.failures.append(Failure(what="demonstrations", task=units[i]["task"], error=short, traceback=tb,
                                             dataset_id=units[i]["dataset_id"]))
                self.log(f"FAILED demonstrations {units[i]['dataset_id']}: {short}")

    def dictionaries(self, jobs: list[DictionaryJob]) -> dict[str, str]:
        """Build each dictionary of ``jobs``; returns the error of each that failed, by its key."""
        from tqdm import tqdm

        broken: dict[str, str] = {}
        for i, _, exc in tqdm(self.backend.imap(build_dictionary_file, [j.payload() for j in jobs]), total=len(jobs),
                              desc="dictionaries", disable=not self.progress):
            if exc is not None:
                broken[jobs[i].key], tb = _error_text(exc)
                self.failures.append(Failure(what="dictionary", task=jobs[i].task, error=broken[jobs[i].key],
                                             traceback=tb))
                self.log(f"FAILED dictionary for {jobs[i].task}: {broken[jobs[i].key]}")
        return broken

    def episodes(self, plan: Plan, todo: list[tuple[Cell, int]], store: RowStore) -> int:
        """Run the episodes of ``todo``, grouped by cell so that workers keep their env, each row appended
        to ``store`` as it comes (a strip of the first seed in the first condition); returns how many ran."""
        from tqdm import tqdm

        git_rev, ran = git_revision(), 0
        tasks = list(dict.fromkeys(c.task for c, _ in todo))
        bars = {t: tqdm(total=sum(c.task == t for c, _ in todo), desc=t, unit="ep", position=i,
                        disable=not self.progress, leave=True) for i, t in enumerate(tasks)}
        first_condition = plan.cells[0].condition if plan.cells else None
        payloads = [{"cell": dict(c.job), "seed": s,
                     **({"strip": str(strip_path(self.out, c.task, c.label))}
                        if c.condition == first_condition and s == plan.seeds[0] else {})} for c, s in todo]
        try:
            for i, row, exc in self.backend.imap(run_row, payloads):
                c, s = todo[i]
                bars[c.task].update(1)
                if exc is not None:
                    short, tb = _error_text(exc)
                    self.failures.append(_episode_failure(c, s, short, tb))
                    if type(exc).__name__ == "BrokenProcessPool":  # every pending row would fail the same way
                        self.log(f"STOPPED: a worker process died ({short}); the finished rows are kept, "
                                 "start the sweep again to run the rest")
                        break
                    self.log(f"FAILED {c.task} {c.label} [{c.condition}] seed {s}: {short}")
                    continue
                store.append(replace(row, git_revision=git_rev, backend=self.backend.name,
                                     finished_at=datetime.now(timezone.utc).isoformat(timespec="seconds")))
                ran += 1
        finally:
            for b in bars.values():
                b.close()
        return ran

    def run(self, plan: Plan, todo: list[tuple[Cell, int]], store: RowStore) -> int:
        """The dictionaries that ``todo`` lacks (their demonstrations first), then the episodes whose
        dictionary was built; returns how many episodes ran."""
        jobs = list({c.dictionary.key: c.dictionary for c, _ in todo if c.dictionary is not None}.values())
        jobs = [j for j in jobs if not dictionary_is_built(Path(j.path), j.key)]
        broken: dict[str, str] = {}
        if jobs:
            self.demonstrations(jobs)
            broken = self.dictionaries(jobs)
        blocked = [(c, s) for c, s in todo if c.dictionary is not None and c.dictionary.key in broken]
        self.failures += [_episode_failure(c, s, f"its dictionary failed: {broken[c.dictionary.key]}")
                          for c, s in blocked]
        return self.episodes(plan, [t for t in todo if t not in blocked], store)


def _write_failures(out: Path, failures: list[Failure]) -> None:
    if failures:
        with open(out / "failures.jsonl", "a") as fh:
            for f in failures:
                fh.write(json.dumps({**f.as_dict(), "at": datetime.now(timezone.utc).isoformat(timespec="seconds")},
                                    default=json_default) + "\n")


def run_sweep(config: SweepConfig, out: str | os.PathLike, *, backend: str = "local", workers: int = 2,
              ray_address: str | None = None, ray_init: Mapping[str, Any] | None = None,
              progress: bool = True, summary: bool = True, log: Callable[[str], None] | None = None,
              rows_from: str | os.PathLike | None = None, cache: str | os.PathLike | None = None) -> SweepResult:
    """Run every row of ``config`` that ``<out>/rows.jsonl`` does not hold yet, then write the summary.

    ``rows_from``: a ``rows.jsonl`` or ``rows.jsonl.gz`` (a published profile's rows) whose rows of this
    plan (the same task, label, condition, seed and config hash) go into ``<out>/rows.jsonl`` first,
    so that only the cells whose config changed run. ``cache``: the demonstrations' and dictionaries'
    folder (None: ``<out>/cache``; :func:`cloth_eval.sweep.make_plan`)."""
    log = log or (lambda m: print(m, file=sys.stderr, flush=True))
    out = Path(out)
    be = make_backend(backend, workers, ray_address, ray_init)
    archived = load_archived_rows(rows_from) if rows_from is not None else []
    with folder_lock(out):
        plan = make_plan(config, out, cache=cache)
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
        phases = Phases(be, out, log, progress)
        ran = 0
        if todo:
            with be:
                ran = phases.run(plan, todo, store)
        _write_failures(out, phases.failures)
        path = write_summary(plan, store.rows, out) if summary else None
    return SweepResult(plan=plan, rows=current_rows(plan, store.rows), ran=ran, failures=phases.failures,
                       summary=path, repaired_bytes=store.repaired_bytes)

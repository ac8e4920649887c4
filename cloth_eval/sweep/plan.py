"""The plan of a sweep: its cells (task x method entry x condition), each with its resolved
parameters, env kwargs and config hash, and the dictionaries the servos need."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from cloth_eval.builds import DictionaryJob, dictionary_job
from cloth_eval.reports import file_sha256
from cloth_eval.settings import camera_env
from cloth_eval.sweep.config import SweepConfig
from cloth_eval.sweep.keys import CELL_FORMAT, digest, package_versions


@dataclass(frozen=True)
class Cell:
    """One (task, method entry, condition) of the plan; ``job`` is what a worker needs to run it."""

    task: str
    label: str
    method: str
    condition: str
    config_hash: str
    job: Mapping[str, Any]
    dictionary: DictionaryJob | None = None

    def key(self, seed: int) -> tuple:
        return (self.task, self.label, self.condition, int(seed), self.config_hash)


@dataclass(frozen=True)
class Plan:
    config: SweepConfig
    out: Path
    cells: tuple[Cell, ...]
    skipped: tuple[str, ...]
    versions: Mapping[str, Any]
    cache: Path | None = None

    @property
    def seeds(self) -> tuple[int, ...]:
        return self.config.seeds

    @property
    def rows_expected(self) -> int:
        return len(self.cells) * len(self.seeds)

    def keys(self) -> set[tuple]:
        return {c.key(s) for c in self.cells for s in self.seeds}

    def describe(self) -> str:
        """A few lines: what runs, how many episodes, what is skipped."""
        cfg = self.config
        lines = [f"sweep {cfg.name!r}: {len(cfg.tasks)} task(s) x {len(cfg.method_labels)} method(s) x "
                 f"{len(cfg.conditions)} condition(s) x {len(cfg.seeds)} seed(s) -> {len(self.cells)} cells, "
                 f"{self.rows_expected} episodes"]
        builds = {c.dictionary.key for c in self.cells if c.dictionary is not None}
        if builds:
            s = next(c.dictionary.settings for c in self.cells if c.dictionary is not None)
            lines.append(f"  {len(builds)} dictionary(ies) built from expert demos (e.g. {len(s.seeds)} seeds, "
                         f"{s.n_pairs} pairs, {s.n_words} words)")
        lines += [f"  skipped: {m}" for m in self.skipped]
        return "\n".join(lines)


def _episode_kwargs(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The env arguments that shape a cell's episodes: all but ``episode_context``, which adds the
    episode's context to the observation and changes nothing else (the cell hash covers these)."""
    return {k: v for k, v in env_kwargs.items() if k != "episode_context"}


def _rl_model(params: Mapping[str, Any]) -> tuple[str | None, str]:
    """(SHA-256 of the run's model file, None) or (None, why it cannot be used)."""
    from cloth_eval.rl_models import _model_file, run_config

    try:
        run_config(params["model"])
        return file_sha256(_model_file(params["model"])), ""
    except (FileNotFoundError, ValueError, OSError) as exc:
        return None, str(exc)


def make_plan(config: SweepConfig, out: str | os.PathLike, versions: Mapping[str, Any] | None = None,
              cache: str | os.PathLike | None = None) -> Plan:
    """Resolve every cell's parameters, env kwargs and config hash (nothing is run or built). ``cache``:
    where the demonstrations and dictionaries go (None: ``<out>/cache``); their names are their content
    keys, so sweeps, ``servo_for`` and ``make demo`` may share one."""
    import cloth_envs

    from cloth_eval.policies import DICTIONARY_METHODS, RL_METHODS, get_spec

    out = Path(out)
    cache = out / "cache" if cache is None else Path(cache)
    versions = dict(versions or package_versions())
    cells: list[Cell] = []
    skipped: list[str] = []
    for task in config.tasks:
        for entry in config.methods:
            if not entry.runs_on(task):
                continue
            on = entry.on[task]
            params = {k: v for k, v in on.params.items() if v is not None}
            hashed = dict(params)
            job_dict = None
            if entry.method in DICTIONARY_METHODS:
                if "dictionary" in params:
                    p = Path(params["dictionary"])
                    if not p.is_file():
                        raise ValueError(f"config method {entry.label!r} on {task}: params.dictionary "
                                         f"{str(p)!r} is not a file")
                    hashed["dictionary"] = {"sha256": file_sha256(p)}
                else:
                    job_dict = dictionary_job(task, on.dictionary, cache, versions)
                    params["dictionary"] = job_dict.path
                    hashed["dictionary"] = {"built": job_dict.key}
            if entry.method in RL_METHODS:
                sha, why = _rl_model(params)
                if sha is None:
                    skipped.append(f"{entry.label} on {task}: {why} (train it with python -m scripts.train_rl)")
                    continue
                hashed["model"] = {"sha256": sha}
            facts = cloth_envs.TASKS[task]
            if entry.method == "expert" and facts.expert_revision:  # a changed expert is a new cell
                hashed["expert_revision"] = facts.expert_revision
            if facts.goal_revision:  # changed goals make new cells
                hashed["goal_revision"] = facts.goal_revision
            method_env = get_spec(entry.method).env_kwargs(params)
            goal_mode = on.goal_mode
            for cond in config.conditions:
                if not cond.applies_to(task):
                    skipped.append(f"condition {cond.name!r} on {task}: human_speed applies to human tasks only")
                    continue
                camera = on.camera
                env_kwargs = {**method_env, **on.env, **camera_env(camera), **cond.env_kwargs()}
                h = digest({"format": CELL_FORMAT, "task": task, "method": entry.method, "params": hashed,
                            "goal_mode": goal_mode, "env_kwargs": _episode_kwargs(env_kwargs),
                            "max_steps": config.max_steps,
                            "versions": versions})[:16]
                job = {"task": task, "label": entry.label, "method": entry.method, "condition": cond.name,
                       "params": params, "hashed_params": hashed, "goal_mode": goal_mode, "env_kwargs": env_kwargs,
                       "max_steps": config.max_steps, "versions": versions, "config_hash": h}
                cells.append(Cell(task, entry.label, entry.method, cond.name, h, job, job_dict))
    # a condition skipped on every task of a method is reported once per task, not per method
    skipped = list(dict.fromkeys(skipped))
    return Plan(config=config, out=out, cells=tuple(cells), skipped=tuple(skipped), versions=versions,
                cache=cache)

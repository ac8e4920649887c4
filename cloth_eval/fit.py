"""The recipe search: a task's servo recipe fitted by Optuna instead of by hand.

    from cloth_eval.fit import fit_recipe
    result = fit_recipe("ClothFlatten-v0", trials=40, out="outputs/fits/flatten")
    policy, env_kwargs = servo_for("ClothFlatten-v0", recipe=result.recipe_file)

Each trial is a recipe of the dictionary servo (``how``) drawn from :data:`SEARCH_SPACE` (the goal
mode, the camera, the dictionary's construction and the servo's settings) by Optuna's TPE sampler.
It is scored on validation seeds, pooled over ``dictionary_seeds`` (one dictionary per seed of the
pairs' draw and the K-means) and over ``conditions`` (the task's own cloth unless given): the
objective is the pooled success rate plus a hundredth of the pooled normalized performance (ties
go to the closer cloth). The seeds run in batches; after each batch the trial reports its success
rate so far and Optuna's median pruner stops trials that trail. Dictionaries and demonstrations go to the
sweep's cache (keyed by content), episodes to ``<out>/episodes.jsonl`` (keyed by the sweep's
config hash and seed), so a repeated trial runs nothing twice. A trial's demonstrations, dictionaries
and episodes run on the sweep's backends (:class:`cloth_eval.settings.BackendSettings`: two local
worker processes by default, or Ray tasks).

The study lives in Optuna's SQLite storage (``<out>/study.db``) with a heartbeat: a fit that is
killed continues where it stopped when run again (its running trial is retried from its
parameters, :class:`optuna.storages.RetryHeartbeatStaleTrialCallback`), and a seeded fit draws the same
trials. The result (:class:`FitResult`): the recipe file ``<out>/recipe.yml`` (the chosen recipe
with its provenance: the search space, every trial, the seeds, the package version), a plot of the
search (``<out>/search.png``) and, with ``held_out``, the chosen recipe's success on held-out seeds.
"""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from cloth_eval.recipes import Recipe, recipe_to_data
from cloth_eval.settings import BackendSettings, Condition, FitSettings, from_mapping

__all__ = ["SEARCH_SPACE", "Dimension", "FitResult", "fit_recipe", "search_space_table", "trial_recipe"]

KMEANS_DIMS = 64  # every trial's K-means runs on this many principal components (seconds per build)
HEARTBEAT_S, GRACE_S = 30, 90  # a running trial's heartbeat; one silent this long was killed and is retried


@dataclass(frozen=True)
class Dimension:
    """One dimension of the search: ``name`` (a recipe field's key), ``where`` (``"recipe"``: the goal
    mode or camera; ``"dictionary"``: a build setting; ``"params"``: a servo setting; ``"env"``: a task
    keyword, searched on the tasks that take it), the choices or the ``low``/``high`` range (``log``:
    sampled on a log scale), and ``when`` (the goal modes it applies to; empty: all)."""

    name: str
    where: str
    choices: tuple[Any, ...] = ()
    low: float | None = None
    high: float | None = None
    log: bool = False
    when: tuple[str, ...] = ()
    meaning: str = ""


SEARCH_SPACE: tuple[Dimension, ...] = (
    Dimension("goal_mode", "recipe", ("single", "sequence", "set"), meaning="the goal mode (the task's modes only)"),
    Dimension("camera", "recipe", ("main", "wide", "main+top", "wide+top"),
              meaning="the camera of the demonstrations and the servo ('+': the views side by side)"),
    Dimension("demos", "dictionary", (20, 60), meaning="expert demonstrations (seeds 0..demos-1)"),
    Dimension("pairs", "dictionary", ("random", "final", "next"), meaning="which frames make a word sample"),
    Dimension("n_pairs", "dictionary", (5000, 15000), meaning="frame pairs sampled"),
    Dimension("n_words", "dictionary", (100, 300, 500), meaning="words of the dictionary"),
    Dimension("gain", "params", low=0.5, high=8.0, log=True, meaning="the servo's gain (1/s)"),
    Dimension("stall_speed", "params", low=0.25, high=1.0, log=True, when=("sequence",),
              meaning="the share of a goal's first-step speed below which a sequence may move on (1: off)"),
    Dimension("hold_converged", "params", (False, True), meaning="hold still once converged on the last goal"),
    Dimension("intermediate_goals", "env", ("carried", "lifted+carried"), when=("sequence",),
              meaning="the lay-down's goals before the final one ('+' joins the stages)"),
    Dimension("carried_overshoot", "env", low=0.8, high=1.6, when=("sequence",),
              meaning="how far beyond the goal the carried goal holds the edge (cloth lengths)"),
    Dimension("over_height", "env", low=0.01, high=0.04, when=("sequence",),
              meaning="the fold's held edge above the table at its 'over' goal (metres)"),
    Dimension("final_approach", "params", ("off", "approach", "approach+pose"), when=("sequence",),
              meaning="on the last goal: 'approach' caps the speed near it (approach_error 0.6, approach_speed "
                      "0.4); '+pose' also codes 80 pose words (one camera only: dropped with views joined)"),
    Dimension("local_words", "params", (False, True),
              meaning="code the last goal over the goal-local words of the 10 demonstrations ending nearest it "
                      "(the dictionary keeps every 3rd frame's)"),
)
APPROACH = {"approach_error": 0.6, "approach_speed": 0.4}
"""The servo settings of ``final_approach="approach"`` (the place recipe's)."""
POSE = {"pose_words": 80}
LOCAL = ({"local_stride": 3}, {"local_demos": 10})
"""``local_words``' build setting and servo setting."""


def search_space_table() -> str:
    """:data:`SEARCH_SPACE` as a Markdown table (the docs' settings reference shows it)."""
    rows = ["| dimension | where | values | goal modes | meaning |", "| --- | --- | --- | --- | --- |"]
    for d in SEARCH_SPACE:
        values = ", ".join(f"`{c}`" for c in d.choices) if d.choices else \
            f"{d.low:g} to {d.high:g}" + (" (log scale)" if d.log else "")
        rows.append(f"| `{d.name}` | {d.where} | {values} | {', '.join(d.when) or 'all'} | {d.meaning} |")
    return "\n".join(rows) + "\n"


@dataclass(frozen=True)
class FitResult:
    """A fit's outcome: the chosen ``recipe``, its file, its validation ``score``, the trials run,
    the plot and (``held_out``) its success rate and normalized performance on held-out seeds."""

    recipe: Recipe
    recipe_file: Path
    score: float
    trials: int
    plot: Path | None
    held_out: dict[str, float] | None = None
    seconds: float = 0.0
    provenance: dict[str, Any] = field(default_factory=dict, repr=False)


def trial_recipe(values: Mapping[str, Any]) -> Recipe:
    """The recipe of a trial's parameter values (the :data:`SEARCH_SPACE` names)."""
    dictionary = {"kmeans_dims": KMEANS_DIMS}
    params: dict[str, Any] = {}
    env: dict[str, Any] = {}
    goal_mode = values.get("goal_mode")
    for dim in SEARCH_SPACE:
        if dim.name not in values or dim.where == "recipe":
            continue
        if dim.name == "demos":
            dictionary["seeds"] = f"0-{int(values['demos']) - 1}"
        elif dim.name == "intermediate_goals":
            env[dim.name] = values[dim.name].split("+")
        elif dim.name == "final_approach":
            stages = values[dim.name].split("+")
            params.update({**(APPROACH if "approach" in stages else {}),
                           **(POSE if "pose" in stages and "+" not in (values.get("camera") or "") else {})})
        elif dim.name == "local_words":
            if values[dim.name]:
                dictionary.update(LOCAL[0])
                params.update(LOCAL[1])
        else:
            {"dictionary": dictionary, "params": params, "env": env}[dim.where][dim.name] = values[dim.name]
    if goal_mode == "single" and dictionary.get("pairs") == "next":
        dictionary["pairs"] = "final"  # one goal: its frame is the last
    return Recipe(goal_mode=goal_mode, camera=values.get("camera"), env=env, dictionary=dictionary, params=params)


def _suggest(trial: Any, task: str, modes: Sequence[str]) -> dict[str, Any]:
    from cloth_envs.registry import env_keywords

    values: dict[str, Any] = {}
    for dim in SEARCH_SPACE:
        choices = dim.choices
        if dim.name == "goal_mode":
            choices = tuple(m for m in choices if m in modes)
        off_mode = dim.when and values.get("goal_mode") not in dim.when
        if off_mode or (dim.where == "env" and dim.name not in env_keywords(task)):
            continue
        if choices:
            values[dim.name] = trial.suggest_categorical(dim.name, list(choices))
        else:
            values[dim.name] = trial.suggest_float(dim.name, dim.low, dim.high, log=dim.log)
    return values


class _Episodes:
    """Episode outcomes by (config hash, seed), kept in a JSON-lines file."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.done: dict[tuple[str, int], dict[str, float]] = {}
        if path.is_file():
            for line in path.read_text().splitlines():
                if line.strip():
                    r = json.loads(line)
                    self.done[(r["config_hash"], r["seed"])] = r

    def record(self, cell: Any, seed: int, row: Any) -> dict[str, Any]:
        """Keep the outcome of ``cell``'s episode on ``seed`` (a sweep row), in memory and in the file."""
        r = {"config_hash": cell.config_hash, "seed": int(seed), "is_success": bool(row.is_success),
             "normalized_performance": float(row.normalized_performance),
             "latency_median_ms": row.latency_median_ms}
        with self.path.open("a") as fh:
            fh.write(json.dumps(r) + "\n")
        self.done[(cell.config_hash, int(seed))] = r
        return r

    def run(self, episodes: Sequence[tuple[Any, int]], backend: Any) -> list[dict[str, Any]]:
        """The outcomes of ``(cell, seed)`` episodes, those not kept yet run on ``backend`` (grouped by
        cell, so that a worker keeps its env and servo)."""
        from cloth_eval.sweep import run_row

        todo = list({(c.config_hash, int(s)): (c, int(s)) for c, s in episodes
                     if (c.config_hash, int(s)) not in self.done}.values())
        for i, row, exc in backend.imap(run_row, [{"cell": c.job, "seed": s} for c, s in todo]):
            if exc is not None:
                raise RuntimeError(f"{todo[i][0].label} on seed {todo[i][1]} failed: {exc!r}") from exc
            self.record(*todo[i], row)
        return [self.done[(c.config_hash, int(s))] for c, s in episodes]


def _cells(task: str, rec: Recipe, dictionary_seeds: Sequence[int], conditions: Sequence[Mapping[str, Any]],
           seeds: Sequence[int], cache: Path, task_env: Mapping[str, Any], max_steps: int | None,
           backend: Any) -> list[Any]:
    """The sweep cells of one recipe on ``task``: one per dictionary seed and condition, their
    demonstrations recorded and dictionaries built on ``backend``."""
    from cloth_eval import builds, sweep
    from cloth_eval.recipes import condition_keys

    demos = {k: v for k, v in task_env.items() if k != "camera"}  # the demonstrations' variant
    own = {k: v for k, v in demos.items() if k in condition_keys()}  # a condition's keys (material, ...)
    env = {k: v for k, v in demos.items() if k not in own}
    entries = [{"method": rec.method, "name": f"dict{k}", "goal_mode": rec.goal_mode,
                "camera": task_env.get("camera", rec.camera), "env": {**rec.env, **env},
                "params": dict(rec.params),
                "dictionary": {**rec.dictionary, "seed": int(k), **({"env": demos} if demos else {})}}
               for k in dictionary_seeds]
    config = sweep.parse_config({"name": f"fit-{task}", "tasks": [task], "seeds": list(seeds),
                                 "seed_split": "validation" if min(seeds) >= 500 and max(seeds) < 2000 else "test",
                                 "conditions": [{**own, **c} for c in conditions], "methods": entries,
                                 "max_steps": max_steps})
    plan = sweep.make_plan(config, cache, cache=cache)
    jobs = list({c.dictionary.key: c.dictionary for c in plan.cells if c.dictionary is not None}.values())
    jobs = [j for j in jobs if not builds.dictionary_is_built(Path(j.path), j.key)]
    units = list({u["dataset_id"]: u for j in jobs for u in builds.demonstration_units(j.payload())}.values())
    for fn, payloads in ((builds.record_demonstrations, units),  # each dataset once, then the builds
                         (builds.build_dictionary_file, [j.payload() for j in jobs])):
        for _, _, exc in backend.imap(fn, payloads):
            if exc is not None:
                raise RuntimeError(f"a dictionary of {task} could not be built: {exc!r}") from exc
    return list(plan.cells)


def _rates(outcomes: Sequence[Mapping[str, Any]]) -> tuple[float, float]:
    """The success rate and the mean normalized performance of episode outcomes."""
    n = len(outcomes)
    return sum(o["is_success"] for o in outcomes) / n, sum(o["normalized_performance"] for o in outcomes) / n


def _score(outcomes: Sequence[Mapping[str, Any]]) -> float:
    success, performance = _rates(outcomes)
    return success + 0.01 * performance


def fit_recipe(env_id: str, task_env: Mapping[str, Any] | None = None, *, settings: FitSettings | None = None,
               out: str | os.PathLike = "outputs/fits/fit", cache: str | os.PathLike | None = None,
               conditions: Sequence[Mapping[str, Any]] = ({"name": "default"},),
               starting_trials: Sequence[Mapping[str, Any]] = (), progress: bool = True,
               backend: BackendSettings | None = None, ray_init: Mapping[str, Any] | None = None,
               **values: Any) -> FitResult:
    """Fit a recipe of the dictionary servo to ``env_id`` (a variant with ``task_env``, as
    :func:`cloth_eval.servo_for` takes), see the module doc. ``settings``: a
    :class:`cloth_eval.settings.FitSettings` (the trials, seeds, batches, dictionary seeds, held-out
    seeds, episode length), or the same settings by name (``trials=20``) over it; ``out``: the fit's
    folder; ``cache``: the demonstrations and dictionaries (default ``outputs/cache``); ``conditions``: the
    sweep conditions a trial's score is pooled over; ``starting_trials``: parameter values
    (:data:`SEARCH_SPACE` names) enqueued first; ``backend``: where a trial's demonstrations, dictionaries
    and episodes run (:class:`cloth_eval.settings.BackendSettings`, default two local worker processes;
    ``ray_init``: ``ray.init``'s arguments). The outcomes do not depend on it."""
    import time

    import optuna
    from optuna.storages import RDBStorage, RetryHeartbeatStaleTrialCallback

    import cloth_envs
    from cloth_eval.envs import task_name
    from cloth_eval.preset import DEFAULT_CACHE
    from cloth_eval.sweep import make_backend

    s = from_mapping(FitSettings, "fit_recipe", values, settings)
    if isinstance(conditions, (str, Mapping)) or not conditions:
        raise ValueError(f"conditions must be a non-empty list of sweep conditions, got {conditions!r}")
    for i, c in enumerate(conditions):  # checked before any trial: a bad one would fail every trial
        if not isinstance(c, Mapping):
            raise ValueError(f"conditions[{i}] must be a mapping of condition settings, got {c!r}")
        from_mapping(Condition, f"conditions[{i}]", {k: v for k, v in c.items() if k != "name"})
    task, task_env = task_name(env_id), dict(task_env or {})
    out, cache = Path(out), Path(DEFAULT_CACHE if cache is None else cache)
    seeds, dictionary_seeds, batch, max_steps = list(s.validation_seeds), s.dictionary_seeds, s.batch, s.max_steps
    out.mkdir(parents=True, exist_ok=True)
    modes = cloth_envs.TASKS[task].goal_modes
    storage = RDBStorage(f"sqlite:///{out / 'study.db'}", heartbeat_interval=HEARTBEAT_S, grace_period=GRACE_S,
                         heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(max_retry=2))
    study = optuna.create_study(study_name=f"fit-{task}", storage=storage, direction="maximize", load_if_exists=True,
                                sampler=optuna.samplers.TPESampler(n_startup_trials=s.startup_trials, seed=s.seed),
                                pruner=optuna.pruners.MedianPruner(n_startup_trials=s.startup_trials,
                                                                   n_warmup_steps=0))
    space = json.loads(json.dumps([d.__dict__ for d in SEARCH_SPACE]))
    if not study.trials:
        study.set_user_attr("search_space", space)
        for values in starting_trials:
            study.enqueue_trial(dict(values))
    elif study.user_attrs.get("search_space", space) != space:
        raise ValueError(f"{out}: its study searched another search space than today's SEARCH_SPACE (a dimension "
                         "was added or changed), so its trials cannot continue: fit into another out folder")
    else:  # resumed: a sampler seeded anew, so that it does not draw the study's first trials again
        study.sampler = optuna.samplers.TPESampler(n_startup_trials=s.startup_trials, seed=s.seed + len(study.trials))
    episodes = _Episodes(out / "episodes.jsonl")
    on = backend or BackendSettings()
    t0 = time.perf_counter()

    def objective(trial: optuna.Trial) -> float:
        rec = trial_recipe(_suggest(trial, task, modes))
        cells = _cells(task, rec, dictionary_seeds, conditions, seeds, cache, task_env, max_steps, runner)
        outcomes: list[Mapping[str, Any]] = []
        for step, start in enumerate(range(0, len(seeds), batch)):
            outcomes += episodes.run([(c, s) for c in cells for s in seeds[start:start + batch]], runner)
            trial.report(_rates(outcomes)[0], step)  # the success rate: ties are not pruned
            if trial.should_prune():
                raise optuna.TrialPruned()
        trial.set_user_attr("latency_median_ms", _median([o["latency_median_ms"] for o in outcomes]))
        return _score(outcomes)

    finished = [t for t in study.trials if t.state in (optuna.trial.TrialState.COMPLETE,
                                                         optuna.trial.TrialState.PRUNED)]
    left = max(0, s.trials - len(finished))
    with make_backend(on.backend, on.workers, on.ray_address, ray_init) as runner:
        if left:
            optuna.logging.set_verbosity(optuna.logging.WARNING)
            study.optimize(objective, n_trials=left, timeout=None if s.timeout_min is None else 60 * s.timeout_min,
                           show_progress_bar=progress, catch=(RuntimeError, ValueError))
        best = study.best_trial
        chosen = trial_recipe(best.params)
        result_held = None if s.held_out is None else _held_out(task, chosen, task_env, s.held_out, cache,
                                                                 max_steps, episodes, runner)
    provenance = {"task": task, "task_env": task_env, "search_space": space,
                  "kmeans_dims": KMEANS_DIMS, "validation_seeds": list(seeds),
                  "dictionary_seeds": list(dictionary_seeds),
                  "conditions": [dict(c) for c in conditions], "settings": dataclasses.asdict(s),
                  "backend": dataclasses.asdict(on),
                  "trials": [{"number": t.number, "state": t.state.name, "params": t.params, "value": t.value}
                             for t in study.trials],
                  "chosen": {"number": best.number, "value": best.value, "params": best.params,
                             "latency_median_ms": best.user_attrs.get("latency_median_ms")},
                  "held_out": result_held, "package_version": _version()}
    recipe_file = out / "recipe.yml"
    _write_recipe(recipe_file, task, chosen, provenance)
    plot = _plot(study, out / "search.png")
    return FitResult(chosen, recipe_file, float(best.value), len(study.trials), plot, result_held,
                     round(time.perf_counter() - t0, 1), provenance)


def _median(values: Sequence[float | None]) -> float | None:
    import numpy as np

    kept = [v for v in values if v is not None]
    return float(np.median(kept)) if kept else None


def _held_out(task: str, rec: Recipe, task_env: Mapping[str, Any], held: Sequence[int], cache: Path,
              max_steps: int | None, episodes: _Episodes, backend: Any) -> dict[str, Any]:
    """The chosen recipe's success and normalized performance on the seeds ``held`` (dictionary seed 0)."""
    cell = _cells(task, rec, (0,), ({"name": "default"},), held, cache, task_env, max_steps, backend)[0]
    success, performance = _rates(episodes.run([(cell, s) for s in held], backend))
    return {"seeds": f"{held[0]}-{held[-1]}" if list(held) == list(range(held[0], held[-1] + 1)) else list(held),
            "success_rate": success, "normalized_performance": performance}


def _version() -> str:
    from importlib.metadata import version

    return version("cloth-servo-suite")


def _write_recipe(path: Path, task: str, rec: Recipe, provenance: Mapping[str, Any]) -> None:
    import yaml

    data = {"format": "cloth_servo_suite.recipe/1", "tasks": {task: recipe_to_data(rec)}, "provenance": provenance}
    tmp = path.with_suffix(".tmp")
    tmp.write_text(yaml.safe_dump(json.loads(json.dumps(data)), sort_keys=False))
    os.replace(tmp, path)


def _plot(study: Any, path: Path) -> Path | None:
    """The search's history as a PNG: each finished trial's score, the best so far, and each pruned
    trial at the success rate it had when it was stopped."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    done = [t for t in study.trials if t.state.name == "COMPLETE"]
    if not done:
        return None
    fig, ax = plt.subplots(figsize=(6, 3.5))
    xs = [t.number for t in done]
    ys = [t.value for t in done]
    best = [max(ys[: i + 1]) for i in range(len(ys))]
    ax.scatter(xs, ys, s=14, label="trial (validation score)")
    ax.step(xs, best, where="post", color="C1", label="best so far")
    pruned = [t for t in study.trials if t.state.name == "PRUNED" and t.intermediate_values]
    if pruned:
        ax.scatter([t.number for t in pruned], [t.intermediate_values[max(t.intermediate_values)] for t in pruned],
                   marker="x", color="grey", s=14, label="pruned (its success so far)")
    ax.set_xlabel("trial")
    ax.set_ylabel("success + 0.01 x normalized performance")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path

"""The sweep's report: bootstrap intervals, ``summary.md`` / ``summary.json``, plots and episode strips."""

from __future__ import annotations

import contextlib
import os
import warnings
from collections import Counter
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping, Sequence

import numpy as np

from cloth_eval.reports import git_revision, write_json
from cloth_eval.sweep.config import CONFIG_FORMAT, ReportSettings
from cloth_eval.sweep.jobs import run_row
from cloth_eval.sweep.plan import Plan
from cloth_eval.sweep.rows import ROWS_FILE, current_rows


@contextlib.contextmanager
def _seeded_global_numpy(seed: int) -> Iterator[None]:
    """rliable's bootstrap draws from numpy's global generator: seed it, then restore it."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)  # arch: random_state is deprecated
            yield
    finally:
        np.random.set_state(state)


def _intervals(scores: Mapping[str, np.ndarray], reps: int, seed: int) -> dict[str, dict[str, Any]]:
    """Mean and IQM of the normalized performance and the success rate with 95% stratified-bootstrap
    intervals (rliable) of each ``(runs, tasks, 2)`` array (``[..., 0]`` performance, ``[..., 1]`` success)."""
    try:
        from rliable import library as rly
        from rliable import metrics
    except ImportError as exc:
        raise ImportError(f"the sweep summary needs rliable ({exc}): pip install 'cloth-servo-suite[sweep]'") from None

    def agg(x: np.ndarray) -> np.ndarray:
        return np.array([metrics.aggregate_mean(x[..., 0]), metrics.aggregate_iqm(x[..., 0]),
                         metrics.aggregate_mean(x[..., 1])])

    out = {}
    for k, x in scores.items():
        with _seeded_global_numpy(seed):
            point, ci = rly.get_interval_estimates({k: x}, agg, reps=reps, random_state=np.random.RandomState(seed))
        p, c = point[k], ci[k]
        out[k] = {"n": int(x.shape[0] * x.shape[1]), "tasks": int(x.shape[1]),
                  "mean": float(p[0]), "mean_ci": [float(c[0, 0]), float(c[1, 0])],
                  "iqm": float(p[1]), "iqm_ci": [float(c[0, 1]), float(c[1, 1])],
                  "success": float(p[2]), "success_ci": [float(c[0, 2]), float(c[1, 2])]}
    return out


def _group(plan: Plan, rows: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str, str], list[Mapping[str, Any]]]:
    groups: dict[tuple[str, str, str], list] = {(c.task, c.label, c.condition): [] for c in plan.cells}
    for r in rows:
        groups[(r["task"], r["label"], r["condition"])].append(r)
    return groups


def _fmt_ci(v: float, ci: Sequence[float], pct: bool = False) -> str:
    if pct:
        return f"{100 * v:.0f}% [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"
    return f"{v:+.3f} [{ci[0]:+.3f}, {ci[1]:+.3f}]"


def summary_numbers(plan: Plan, rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Per (task, method, condition) and all-task statistics of the plan's current rows."""
    rep = plan.config.report
    groups = _group(plan, rows)
    per_cell_scores = {}
    extra = {}

    def add(key: str, rs: Sequence[Mapping[str, Any]]) -> None:
        per_cell_scores[key] = np.array([[r["normalized_performance"], float(r["is_success"])] for r in rs],
                                        np.float64)[:, None, :]
        lat = [r["latency_median_ms"] for r in rs if r.get("latency_median_ms") is not None]
        extra[key] = {"mean_return": float(np.mean([r["return"] for r in rs])),
                      "latency_median_ms": float(np.median(lat)) if lat else None,
                      "unstable": int(sum(bool(r["sim_unstable"]) for r in rs))}

    for (task, label, cond), rs in groups.items():
        if rs:
            add(f"{task}|{label}|{cond}", rs)
    n_seeds = len(plan.seeds)
    pooled = {}  # a pool's cell: its members' rows together, once every member has all its seeds
    for pool, members in rep.pools:
        for task, cond in dict.fromkeys((c.task, c.condition) for c in plan.cells if c.label in members):
            cols = [groups.get((task, m, cond)) for m in members]
            if all(rs is not None and len(rs) == n_seeds for rs in cols):
                add(f"{task}|{pool}|{cond}", [r for col in cols for r in col])
                extra[f"{task}|{pool}|{cond}"]["pool_of"] = list(members)
                pooled[(task, cond)] = pooled.get((task, cond), []) + [pool]
    per_cell = _intervals(per_cell_scores, rep.bootstrap_reps, rep.seed)
    for k in per_cell:
        per_cell[k].update(extra[k])
    # all tasks: a (seeds x tasks) matrix per (method, condition), over the tasks where it is complete
    agg_scores, notes = {}, {}
    for label in dict.fromkeys(c.label for c in plan.cells):
        for cond in dict.fromkeys(c.condition for c in plan.cells):
            cols = [groups[(c.task, label, cond)] for c in plan.cells if c.label == label and c.condition == cond]
            if not cols:
                continue
            full = [rs for rs in cols if len(rs) == n_seeds]
            if len(full) < len(cols):
                notes[f"{label}|{cond}"] = f"{len(cols) - len(full)} of {len(cols)} task(s) incomplete, left out"
            if full:
                agg_scores[f"{label}|{cond}"] = np.stack(
                    [np.array([[r["normalized_performance"], float(r["is_success"])] for r in rs]) for rs in full],
                    axis=1)
    return {"per_cell": per_cell, "all_tasks": _intervals(agg_scores, rep.bootstrap_reps, rep.seed),
            "all_tasks_notes": notes, "scores": {k: v[..., 0] for k, v in agg_scores.items()}, "pooled": pooled}


def blas_counts(rows: Iterable[Mapping[str, Any]]) -> dict[str, int]:
    """How many rows each BLAS kernel set (:func:`cloth_eval.reports.blas_kernels`) produced; rows
    written before rows recorded it count as ``"unrecorded"``."""
    return dict(sorted(Counter(str(r.get("blas") or "unrecorded") for r in rows).items()))


def write_summary(plan: Plan, rows: Sequence[Mapping[str, Any]], out: str | os.PathLike | None = None) -> Path:
    """``summary.md``, ``summary.json`` and the PNG plots of the plan's current rows (others ignored)."""
    out = Path(out or plan.out)
    cur = current_rows(plan, rows)
    ignored = sum(1 for r in rows) - len(cur)
    nums = summary_numbers(plan, cur)
    cfg = plan.config
    conds = list(dict.fromkeys(c.condition for c in plan.cells))
    lines = [f"# Sweep `{cfg.name}`", "",
             f"{len(cur)} of {plan.rows_expected} episodes ({len(cfg.tasks)} tasks, {len(cfg.method_labels)} methods, "
             f"{len(cfg.conditions)} conditions, seeds {_seed_text(cfg.seeds)}); "
             f"{ignored} row(s) of other configs or seeds in `{ROWS_FILE}` ignored.",
             f"Config: `{cfg.source or '(in memory)'}`; git revision `{git_revision()}`; "
             f"written {datetime.now(timezone.utc).isoformat(timespec='seconds')}.", "",
             "Normalized performance (1 = the goal reached) and success over the seeds, with 95% stratified-bootstrap "
             f"intervals (rliable, {cfg.report.bootstrap_reps} resamples); IQM: interquartile mean; episodes with a "
             "simulation instability are counted as unstable (and kept in the statistics).", ""]
    kernels = blas_counts(cur)
    lines += [f"BLAS of the rows: {', '.join(f'{k} ({n})' for k, n in kernels.items()) or 'no rows yet'}."
              + (" **The rows come from more than one BLAS kernel set: the servos' rows are not comparable "
                 "across them** (rounding differs, and a closed loop amplifies it)." if len(kernels) > 1 else ""), ""]
    if plan.skipped:
        lines += ["Skipped:", ""] + [f"* {m}" for m in plan.skipped] + [""]
    head = ("| method | condition | episodes | success | mean norm. perf. | IQM | mean return | latency (median ms) |\n"
            "|---|---|---|---|---|---|---|---|")
    pool_members = dict(cfg.report.pools)
    for task in cfg.tasks:
        lines += [f"## {task}", "", head]
        pooled = [(p, cond) for (t, cond), ps in nums["pooled"].items() if t == task for p in ps]
        for label, cond in [(c.label, c.condition) for c in plan.cells if c.task == task] + pooled:
            s = nums["per_cell"].get(f"{task}|{label}|{cond}")
            if s is None:
                lines.append(f"| {label} | {cond} | 0 | no rows yet | | | | |")
                continue
            if label in pool_members:
                label = f"{label} (pooled: {', '.join(pool_members[label])})"
            lat = f"{s['latency_median_ms']:.2f}" if s["latency_median_ms"] is not None else "n/a"
            n = f"{s['n']} ({s['unstable']} unstable)" if s["unstable"] else str(s["n"])
            lines.append(f"| {label} | {cond} | {n} | {_fmt_ci(s['success'], s['success_ci'], True)} | "
                         f"{_fmt_ci(s['mean'], s['mean_ci'])} | {_fmt_ci(s['iqm'], s['iqm_ci'])} | "
                         f"{s['mean_return']:+.2f} | {lat} |")
        lines.append("")
    lines += ["## All tasks", "", "Stratified bootstrap: seeds resampled within each task.", "",
              "| method | condition | tasks | episodes | success | mean norm. perf. | IQM |",
              "|---|---|---|---|---|---|---|"]
    for k, s in nums["all_tasks"].items():
        label, cond = k.split("|")
        lines.append(f"| {label} | {cond} | {s['tasks']} | {s['n']} | {_fmt_ci(s['success'], s['success_ci'], True)} | "
                     f"{_fmt_ci(s['mean'], s['mean_ci'])} | {_fmt_ci(s['iqm'], s['iqm_ci'])} |")
    lines += [f"* {k.replace('|', ' [')}]: {v}" for k, v in nums["all_tasks_notes"].items()]
    lines.append("")
    plots = []
    if cur:
        plots.append(_bar_plot(plan, nums, out / "bars.png"))
        if nums["scores"]:
            plots.append(_profile_plot(nums["scores"], conds, out / "performance_profile.png", cfg.report))
    curves = _learning_curves(plan, out / "learning_curves.png")
    plots += curves
    if plots:
        lines += ["## Plots", ""] + [f"![{p.stem}]({p.name})" for p in plots] + [""]
    strips = [(c.task, c.label) for c in plan.cells if strip_path(out, c.task, c.label).is_file()]
    if strips:
        lines += ["## Episodes", "", f"Goal images, then frames of seed {plan.seeds[0]} "
                  f"({plan.cells[0].condition} condition).", ""]
        lines += [f"{t} / {m}:\n\n![{t}-{m}](strips/{t}-{m}.png)\n" for t, m in dict.fromkeys(strips)]
    write_json(out / "summary.json", {"format": CONFIG_FORMAT, "config": cfg.name, "rows": len(cur),
                                      "rows_expected": plan.rows_expected, "ignored_rows": ignored,
                                      "per_cell": nums["per_cell"], "all_tasks": nums["all_tasks"],
                                      "blas": kernels, "skipped": list(plan.skipped)})
    path = out / "summary.md"
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    os.replace(tmp, path)
    return path


def success_strips(plan: Any, rows: Sequence[Mapping[str, Any]], out: str | os.PathLike,
                   labels: Sequence[str]) -> list[Path]:
    """A strip of a successful episode for every task and each method label in ``labels``.

    For each (task, label) the first successful row of the plan's cells (the first condition
    first, then the others; seeds in order) is run again with its frames and written to
    ``strips/<task>-<label>-success.png`` (goal images, then frames). The envs are deterministic,
    so the rerun must give the row's return (to 1e-5) and success; otherwise a RuntimeError names
    the episode. Tasks
    where the method never succeeded get no strip.
    """
    cells = {(c.task, c.label, c.condition): c for c in plan.cells}
    order = {c: i for i, c in enumerate(dict.fromkeys(c.condition for c in plan.cells))}
    written = []
    for task in dict.fromkeys(c.task for c in plan.cells):
        for label in labels:
            hits = [r for r in rows if r["task"] == task and r["label"] == label and r["is_success"]
                    and (task, label, r["condition"]) in cells
                    and r["config_hash"] == cells[(task, label, r["condition"])].config_hash]
            if not hits:
                continue
            row = min(hits, key=lambda r: (order[r["condition"]], int(r["seed"])))
            cell = cells[(task, label, row["condition"])]
            path = Path(out) / "strips" / f"{task}-{label}-success.png"
            draft = path.with_name(path.stem + ".draft.png")
            again = run_row({"cell": dict(cell.job), "seed": int(row["seed"]), "strip": str(draft)})
            # Not bit for bit: the HOW feature's fast path varies slightly between calls, and the
            # actions with it.
            if not np.isclose(again.return_, row["return"], rtol=1e-5, atol=1e-6) or not again.is_success:
                draft.unlink()
                raise RuntimeError(f"{task} / {label} / {row['condition']} seed {row['seed']}: the rerun gave return "
                                   f"{again.return_} (success {again.is_success}), the row {row['return']}")
            os.replace(draft, path)
            written.append(path)
    return written


def strip_path(out: str | os.PathLike, task: str, label: str) -> Path:
    """Where the sweep writes the strip of ``(task, method label)``: goal images, then frames of
    the first seed's episode under the first condition."""
    return Path(out) / "strips" / f"{task}-{label}.png"


def _seed_text(seeds: Sequence[int]) -> str:
    s = list(seeds)
    if s == list(range(s[0], s[-1] + 1)):
        return f"{s[0]}-{s[-1]}" if len(s) > 1 else str(s[0])
    return ",".join(map(str, s))


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _bar_plot(plan: Plan, nums: Mapping[str, Any], path: Path) -> Path:
    """One panel per task: mean normalized performance with its 95% interval per method and
    condition (bars), IQM as a black dot."""
    plt = _plt()
    tasks = list(plan.config.tasks)
    labels = list(dict.fromkeys(c.label for c in plan.cells))
    conds = list(dict.fromkeys(c.condition for c in plan.cells))
    cols = min(3, len(tasks))
    nrows = (len(tasks) + cols - 1) // cols
    # each panel its own y range: one task's scale (e.g. -8) would flatten the others' bars
    fig, axes = plt.subplots(nrows, cols, figsize=(max(4.2, 0.2 * len(labels) * len(conds) + 1.5) * cols,
                                                   3.4 * nrows), squeeze=False)
    width = 0.8 / len(conds)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, task in zip(axes.flat, tasks):
        for j, cond in enumerate(conds):
            xs, ys, lo, hi, iq = [], [], [], [], []
            for i, label in enumerate(labels):
                s = nums["per_cell"].get(f"{task}|{label}|{cond}")
                if s is None:
                    continue
                xs.append(i + (j - (len(conds) - 1) / 2) * width)
                ys.append(s["mean"])
                lo.append(s["mean"] - s["mean_ci"][0])
                hi.append(s["mean_ci"][1] - s["mean"])
                iq.append(s["iqm"])
            if xs:
                ax.bar(xs, ys, width, yerr=[lo, hi], capsize=3, color=colors[j % len(colors)], label=cond)
                ax.plot(xs, iq, "k.", ms=6)
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels(labels, rotation=30, ha="right", fontsize=8)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(task, fontsize=10)
        ax.grid(axis="y", alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel("normalized performance")
    for ax in list(axes.flat)[len(tasks):]:
        ax.axis("off")
    if len(conds) > 1:
        axes.flat[0].legend(fontsize=7)
    fig.suptitle("mean with 95% stratified-bootstrap interval (bars), IQM (dots)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _profile_plot(scores: Mapping[str, np.ndarray], conds: Sequence[str], path: Path,
                  report: ReportSettings) -> Path:
    """rliable performance profiles (fraction of episodes with normalized performance > tau), one
    panel per condition."""
    from rliable import library as rly
    from rliable import plot_utils

    plt = _plt()
    allv = np.concatenate([v.ravel() for v in scores.values()])
    tau = np.linspace(min(0.0, float(allv.min())), max(1.0, float(allv.max())), 41)
    conds = [c for c in conds if any(k.split("|")[1] == c for k in scores)]
    fig, axes = plt.subplots(1, len(conds), figsize=(5.5 * len(conds), 4), squeeze=False)
    for ax, cond in zip(axes.flat, conds):
        d = {k.split("|")[0]: v for k, v in scores.items() if k.split("|")[1] == cond}
        with _seeded_global_numpy(report.seed):
            prof, prof_ci = rly.create_performance_profile(d, tau, reps=report.bootstrap_reps)
        plot_utils.plot_performance_profiles(prof, tau, performance_profile_cis=prof_ci, ax=ax,
                                             xlabel=r"normalized performance ($\tau$)",
                                             ylabel=r"fraction of episodes $> \tau$")
        ax.set_title(cond, fontsize=10)
        ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _learning_curves(plan: Plan, path: Path) -> list[Path]:
    """:func:`cloth_eval.plots.learning_curves` of the RL cells whose run folder is
    ``<root>/<algo>/<task>/seed<k>`` with an ``eval.csv``."""
    from cloth_eval.plots import learning_curves
    from cloth_eval.policies import RL_METHODS

    groups: dict[tuple[str, int], set[str]] = {}
    for c in plan.cells:
        if c.method not in RL_METHODS:
            continue
        run = Path(c.job["params"]["model"])
        run = run if run.suffix != ".zip" else run.parent
        if run.name.startswith("seed") and run.name[4:].isdigit() and run.parent.name == c.task \
                and run.parent.parent.name == c.method and (run / "eval.csv").is_file():
            groups.setdefault((str(run.parent.parent.parent), int(run.name[4:])), set()).add(c.method)
    out = []
    for i, ((root, seed), algos) in enumerate(sorted(groups.items())):
        p = path if i == 0 else path.with_name(f"{path.stem}-{i}{path.suffix}")
        out.append(learning_curves(root, list(plan.config.tasks), sorted(algos), p, seed=seed))
    return out

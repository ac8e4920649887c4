"""Copy the small results of a sweep, the offline metric and the RL runs into ``benchmarks/results``
and regenerate the result tables of the README and of the results page ``docs/results.md`` from them
(the tables are never typed by hand).

    python -m benchmarks.publish [--sweep outputs/sweeps/full] [--servo outputs/sweeps/servo] \
        [--materials outputs/sweeps/materials] [--materials-best outputs/sweeps/materials-best] \
        [--dictionary-seeds outputs/sweeps/dictionary_seeds] [--human-goals outputs/sweeps/human-goals] \
        [--human-fold outputs/sweeps/human-fold] [--fitted outputs/sweeps/fitted] \
        [--camera-views outputs/sweeps/camera-views] \
        [--offline outputs/offline_direction] [--study outputs/velocity_study] [--rl outputs/rl] \
        [--goal-resolution outputs/goal_resolution_main outputs/goal_resolution_wide] \
        [--readme README.md] [--page docs/results.md]

Blocks between ``<!-- results:NAME -->`` and ``<!-- /results:NAME -->`` are replaced wherever they
are, in the README or the results page: ``headline`` and ``headline-human`` (the README's short
tables: the servo profile's lead row, and the full profile's human tasks),
``closed-loop`` (every method on every task, default condition), ``visuals`` (the same with
randomized visuals), ``human-speed`` (the human tasks with a faster person), ``conditions``
(materials and randomized physics, from the conditions profile's folder), ``servo`` (the servo
profile: single goal against the task's goal sequence, default and randomized visuals),
``materials`` (the materials profile: default against mixed-material dictionaries),
``materials-best`` and ``materials-best-drops`` (the best recipe across materials and randomized
physics, and each condition's paired change from the default cloth),
``dictionary-seeds`` (one servo with dictionaries of four random seeds), ``fitted`` (the recipes the
recipe search fitted beside the ``best`` recipe and the expert, across conditions), ``human-goals`` (the
stretch's one goal against its goal set that follows the person), ``human-fold`` (the human fold's
hand-meeting servo against the dictionary servos), ``camera-views`` (each robot task's ``best`` recipe
with one camera and with two), ``offline`` (the
three-protocol feature table), ``study`` (the parameter study) and ``rl`` (the RL runs' budgets
and training times; each run's model goes in as ``best_model.zip`` without its optimizer state,
:func:`cloth_eval.rl_models.export_model`). A block whose
source is missing is left as it is.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import sys
from pathlib import Path
from typing import Any, Mapping, Sequence

from cloth_eval.cli import run_cli

RESULTS = Path("benchmarks/results")
STRIP_METHODS = ("how", "expert", "ppo")
"""Methods whose episode strips are copied (the others stay in the sweep's folder)."""


POOLED_SEEDS_LABEL = "HOW+HOG servo, goal sequence, dictionary seeds 0-3 pooled"  # the profiles' report.pools
HEADLINE_SERVO_LABEL = "HOW+HOG servo, the `best` recipe's configuration, dictionary seeds 0-3 pooled"


def _ci(v: float, ci: Sequence[float], pct: bool = False) -> str:
    if pct:
        return f"{100 * v:.0f}% [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"
    return f"{v:+.2f} [{ci[0]:+.2f}, {ci[1]:+.2f}]"


def results_table(summary: Mapping[str, Any], tasks: Sequence[str], methods: Sequence[str],
                  labels: Mapping[str, str], conditions: Sequence[str] | None = None) -> str:
    """Method rows (one per method and condition when ``conditions`` has several) x task columns:
    success with its 95% interval, then the mean normalized performance; ``conditions`` default to
    every condition in the summary. Rows and columns without any result are left out."""
    cells = summary["per_cell"]
    conds = list(conditions or dict.fromkeys(k.split("|")[2] for k in cells))
    tasks = [t for t in tasks if any(k.startswith(f"{t}|") and k.split("|")[2] in conds for k in cells)]
    by_cond = len(conds) > 1
    lines = ["| method | " + ("condition | " if by_cond else "") + " | ".join(tasks) + " |",
             "|---|" + ("---|" if by_cond else "") + "---|" * len(tasks)]
    for m in methods:
        for c in conds:
            row = []
            for t in tasks:
                s = cells.get(f"{t}|{m}|{c}")
                row.append("n/a" if s is None else f"{_ci(s['success'], s['success_ci'], True)} / {s['mean']:+.2f}")
            if any(x != "n/a" for x in row):
                lines.append(f"| {labels.get(m, m)} | " + (f"{c} | " if by_cond else "") + " | ".join(row) + " |")
    return "\n".join(lines)


def drops_table(summary: Mapping[str, Any], tasks: Sequence[str], methods: Sequence[str],
                labels: Mapping[str, str], base: str = "default") -> str:
    """Method rows x condition: each task's success under the condition minus its success under
    ``base`` on the same seeds, in points, then the two rates (``-25 (65% -> 40%)``)."""
    cells = summary["per_cell"]
    conds = [c for c in dict.fromkeys(k.split("|")[2] for k in cells) if c != base]
    lines = ["| method | condition | " + " | ".join(tasks) + " |", "|---|---|" + "---|" * len(tasks)]
    for m in methods:
        for c in conds:
            row = []
            for t in tasks:
                here, there = cells.get(f"{t}|{m}|{c}"), cells.get(f"{t}|{m}|{base}")
                if here is None or there is None:
                    row.append("n/a")
                    continue
                a, b = 100 * there["success"], 100 * here["success"]
                row.append(f"{b - a:+.0f} ({a:.0f}% -> {b:.0f}%)")
            if any(x != "n/a" for x in row):
                lines.append(f"| {labels.get(m, m)} | {c} | " + " | ".join(row) + " |")
    return "\n".join(lines)


def offline_table(rows: Sequence[Mapping[str, Any]]) -> str:
    from benchmarks.offline_direction import format_tables

    return format_tables(rows)


def study_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Mean velocity error (m/s) per dictionary size (rows) and penalty (columns)."""
    rhos = sorted({r["rho"] for r in rows})
    lines = ["| words | " + " | ".join(f"alpha = {x:g}" for x in rhos) + " |",
             "|---|" + "---|" * len(rhos)]
    for n in sorted({r["n_words"] for r in rows}):
        cells = {r["rho"]: r["velocity_error"] for r in rows if r["n_words"] == n}
        lines.append(f"| {n} | " + " | ".join(f"{cells[x]:.3f}" for x in rhos) + " |")
    lines.append(f"\nMean velocity error in m/s; the penalty is alpha times max |D^T e| of each query. Zero "
                 f"velocity: {rows[0]['zero_velocity_error']:.3f} m/s ({rows[0]['n_queries']} held-out pairs).")
    return "\n".join(lines)


def goal_resolution_table(records: Sequence[Mapping[str, Any]]) -> str:
    """One row per camera and task: the expert's relative error, the shifted goals', the equivalent shift."""
    shifts = records[0]["settings"]["shifts"]
    lines = ["| camera | task | expert's last frame | " + " | ".join(f"goal shifted {100 * x:g} cm" for x in shifts)
             + " | equivalent shift | expert's metric |", "|---|---|---|" + "---|" * len(shifts) + "---|---|"]
    for rec in records:
        if rec["settings"]["shifts"] != shifts:
            raise ValueError(f"goal-resolution records with different shifts: {shifts} and {rec['settings']['shifts']}")
        for r in rec["rows"]:
            eq = r["equivalent_shift"]
            eq = "beyond" if eq != eq else f"{100 * eq:.1f} cm"  # NaN: beyond the largest shift
            lines.append(f"| {r['camera']} | {r['env_id']} | {r['expert_error']:.3f} | "
                         + " | ".join(f"{e:.3f}" for e in r["shift_errors"])
                         + f" | {eq} | {r['expert_metric_name']} {r['expert_metric']:.3f} |")
    seeds = {rec["settings"]["seeds"] for rec in records}
    lines.append(f"\nRelative feature error (HOW+HOG) to the final goal image, as the servos measure it; means "
                 f"over seeds {', '.join(sorted(seeds))} (validation) and 4 directions of shift.")
    return "\n".join(lines)


def held_out_levels(summary_path: Path) -> dict[str, dict[str, dict[str, float]]]:
    """``{task: {label: {"mean_normalized_performance": ..., "success_rate": ...}}}`` of the HOW+HOG
    servo and the expert in a sweep's summary (the default condition; the full profile's held-out
    seeds), for the learning curves."""
    cells = json.loads(summary_path.read_text())["per_cell"]
    out: dict[str, dict[str, dict[str, float]]] = {}
    for key, cell in cells.items():
        task, method, condition = key.split("|")
        if condition == "default" and method in ("how", "expert"):
            label = {"how": "HOW+HOG servo, held out", "expert": "expert, held out"}[method]
            out.setdefault(task, {})[label] = {"mean_normalized_performance": float(cell["mean"]),
                                               "success_rate": float(cell["success"])}
    return out


def _copy_present(src: Path, names: Sequence[str], dest: Path) -> None:
    """Copy those of the files ``names`` in ``src`` that exist into ``dest`` (made if missing); a
    sweep's ``rows.jsonl`` goes in as ``rows.jsonl.gz``."""
    from cloth_eval.sweep import ROWS_FILE, archive_rows

    dest.mkdir(parents=True, exist_ok=True)
    for name in names:
        if (src / name).is_file():
            shutil.copy2(src / name, dest / name)
    if "summary.json" in names and (src / ROWS_FILE).is_file():
        archive_rows(src / ROWS_FILE, dest / f"{ROWS_FILE}.gz")


def replace_block(text: str, name: str, body: str) -> str:
    pattern = re.compile(rf"(<!-- results:{re.escape(name)} -->\n)(.*?)(<!-- /results:{re.escape(name)} -->)", re.S)
    if not pattern.search(text):
        raise ValueError(f"README has no block <!-- results:{name} --> ... <!-- /results:{name} -->")
    return pattern.sub(lambda m: m.group(1) + body.rstrip() + "\n" + m.group(3), text)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--sweep", type=Path, default=Path("outputs/sweeps/full"))
    p.add_argument("--conditions", type=Path, default=Path("outputs/sweeps/conditions"),
                   help="the conditions profile's sweep folder (materials, randomized physics)")
    p.add_argument("--servo", type=Path, default=Path("outputs/sweeps/servo"),
                   help="the servo profile's sweep folder (single goal against the goal sequence)")
    p.add_argument("--materials", type=Path, default=Path("outputs/sweeps/materials"),
                   help="the materials profile's sweep folder (default against mixed-material dictionaries)")
    p.add_argument("--materials-best", type=Path, default=Path("outputs/sweeps/materials-best"),
                   help="the materials-best profile's sweep folder (the best recipe across materials)")
    p.add_argument("--fitted", type=Path, default=Path("outputs/sweeps/fitted"),
                   help="the fitted profile's sweep folder (the recipes the recipe search wrote)")
    p.add_argument("--dictionary-seeds", type=Path, default=Path("outputs/sweeps/dictionary_seeds"),
                   help="the dictionary-seeds profile's sweep folder (one servo, dictionaries of 4 seeds)")
    p.add_argument("--human-goals", type=Path, default=Path("outputs/sweeps/human-goals"),
                   help="the human-goals profile's sweep folder (the stretch's one goal against its goal set)")
    p.add_argument("--human-fold", type=Path, default=Path("outputs/sweeps/human-fold"),
                   help="the human-fold profile's sweep folder (the hand-meeting servo against the dictionary servos)")
    p.add_argument("--camera-views", type=Path, default=Path("outputs/sweeps/camera-views"),
                   help="the camera-views profile's sweep folder (the best recipes with one camera and with two)")
    p.add_argument("--offline", type=Path, default=Path("outputs/offline_direction"), help="output stem")
    p.add_argument("--study", type=Path, default=Path("outputs/velocity_study"), help="output stem")
    p.add_argument("--rl", type=Path, default=Path("outputs/rl"))
    p.add_argument("--goal-resolution", type=Path, nargs="+",
                   default=[Path("outputs/goal_resolution_main"), Path("outputs/goal_resolution_wide")],
                   help="output stems of python -m benchmarks.goal_resolution")
    p.add_argument("--results", type=Path, default=RESULTS)
    p.add_argument("--readme", type=Path, default=Path("README.md"))
    p.add_argument("--page", type=Path, default=Path("docs/results.md"), help="the results page (skipped if missing)")
    a = p.parse_args(argv)
    import cloth_envs

    labels = {"how": "HOW+HOG dictionary servo", "interaction": "interaction-matrix servo (L+)",
              "broyden": "Broyden servo", "ppo": "PPO (SB3, pixels)", "sac": "SAC (SB3, pixels)",
              "random": "random (uniform)", "zero": "do nothing", "expert": "scripted expert (privileged)"}
    order = ("how", "interaction", "broyden", "ppo", "sac", "random", "zero", "expert")
    tasks = cloth_envs.task_ids()
    blocks: dict[str, str] = {}
    summary_path = a.sweep / "summary.json"
    if summary_path.is_file():
        dest = a.results / a.sweep.name
        (dest / "strips").mkdir(parents=True, exist_ok=True)
        _copy_present(a.sweep, ("summary.md", "summary.json", "plan.json", "bars.png", "performance_profile.png",
                                "learning_curves.png"), dest)
        for strip in sorted((a.sweep / "strips").glob("*.png")):
            if strip.stem.rsplit("-", 1)[-1] in STRIP_METHODS:
                shutil.copy2(strip, dest / "strips" / strip.name)
        summary = json.loads(summary_path.read_text())
        blocks["closed-loop"] = results_table(summary, tasks, order, labels, ["default"])
        blocks["visuals"] = results_table(summary, tasks, order, labels, ["visuals"])
        blocks["human-speed"] = results_table(summary, cloth_envs.task_ids("human"), order, labels, ["fast-human"])
        blocks["headline-human"] = results_table(summary, cloth_envs.task_ids("human"),
                                                 ("how", "ppo", "random", "expert"), labels, ["default"])
    if (a.conditions / "summary.json").is_file():
        _copy_present(a.conditions, ("summary.md", "summary.json", "plan.json", "bars.png", "performance_profile.png"),
                      a.results / a.conditions.name)
        blocks["conditions"] = results_table(json.loads((a.conditions / "summary.json").read_text()), tasks,
                                             order, labels)
    if (a.servo / "summary.json").is_file():
        dest = a.results / a.servo.name
        (dest / "strips").mkdir(parents=True, exist_ok=True)
        _copy_present(a.servo, ("summary.md", "summary.json", "plan.json", "bars.png", "performance_profile.png"), dest)
        for strip in sorted((a.servo / "strips").glob("*-how-sequence*.png")):  # first seed, and a success
            shutil.copy2(strip, dest / "strips" / strip.name)
        servo_labels = {**labels, "how-single": "HOW+HOG servo, single goal",
                        "how-sequence": "HOW+HOG servo, goal sequence",
                        **{f"how-sequence-dict{k}": f"HOW+HOG servo, goal sequence, dictionary seed {k}"
                           for k in (1, 2, 3)},
                        "how-sequence-dicts0-3": POOLED_SEEDS_LABEL,
                        "how-sequence-pairs-dicts0-3": "HOW+HOG servo, goal sequence, each task's camera, dictionary "
                                                       "and word pairing (flatten, place: wide camera, 60 demos, final "
                                                       "pairs; fold: main camera, next pairs; 500 words), dictionary "
                                                       "seeds 0-3 pooled",
                        "how-sequence-chosen-dicts0-3": "HOW+HOG servo, as the row below, fold's 100 demos under "
                                                        "randomized visuals, place without the lift stage and with "
                                                        "its carried goal 1.1 cloth lengths beyond the target, "
                                                        "goal-local words on its last goal, a final approach at 0.4, "
                                                        "the held edge kept at its length, the stall rule only "
                                                        "after a fall of the error and pose words on the final "
                                                        "approach, dictionary seeds 0-3 pooled",
                        "interaction-sequence": "L+ servo, goal sequence",
                        "broyden-sequence": "Broyden servo, goal sequence"}
        servo_summary = json.loads((a.servo / "summary.json").read_text())
        blocks["headline"] = results_table(servo_summary, tasks, ("how-sequence-chosen-dicts0-3", "random", "expert"),
                                           {**labels, "how-sequence-chosen-dicts0-3": HEADLINE_SERVO_LABEL})
        blocks["servo"] = results_table(servo_summary, tasks,
                                        ("how-sequence-chosen-dicts0-3", "how-sequence-pairs-dicts0-3",
                                         "how-sequence-dicts0-3", "how-sequence", "how-sequence-dict1",
                                         "how-sequence-dict2", "how-sequence-dict3", "how-single",
                                         "interaction-sequence", "broyden-sequence", "random", "expert"),
                                        servo_labels)
    if (a.materials / "summary.json").is_file():
        _copy_present(a.materials, ("summary.md", "summary.json", "plan.json", "bars.png"),
                      a.results / a.materials.name)
        material_labels = {**labels, "how-sequence": "HOW+HOG servo, goal sequence, default dictionary",
                           "how-sequence-mixed": "HOW+HOG servo, goal sequence, mixed-material dictionary"}
        blocks["materials"] = results_table(json.loads((a.materials / "summary.json").read_text()), tasks,
                                            ("how-sequence", "how-sequence-mixed", "expert"), material_labels)
    if (a.materials_best / "summary.json").is_file():
        _copy_present(a.materials_best, ("summary.md", "summary.json", "plan.json", "bars.png"),
                      a.results / a.materials_best.name)
        best_labels = {**labels, "best": "HOW+HOG servo, the `best` recipe",
                       "best-mixed": "HOW+HOG servo, the `best` recipe, mixed-material dictionary"}
        summary = json.loads((a.materials_best / "summary.json").read_text())
        robot = cloth_envs.task_ids("robot")
        blocks["materials-best"] = results_table(summary, robot, ("best", "best-mixed", "expert"), best_labels)
        blocks["materials-best-drops"] = drops_table(summary, robot, ("best", "best-mixed", "expert"), best_labels)
    if (a.fitted / "summary.json").is_file():
        _copy_present(a.fitted, ("summary.md", "summary.json", "plan.json", "bars.png"), a.results / a.fitted.name)
        summary = json.loads((a.fitted / "summary.json").read_text())
        fits = [m for m in dict.fromkeys(k.split("|")[1] for k in summary["per_cell"]) if m.startswith("fitted-")]
        fit_labels = {**labels, "best": "HOW+HOG servo, the `best` recipe",
                      **{m: f"HOW+HOG servo, the recipe fitted on the {m[len('fitted-'):].replace('-', ' ')}"
                         for m in fits}}
        blocks["fitted"] = results_table(summary, cloth_envs.task_ids("robot"), (*fits, "best", "expert"), fit_labels)
    if (a.dictionary_seeds / "summary.json").is_file():
        _copy_present(a.dictionary_seeds, ("summary.md", "summary.json", "plan.json"),
                      a.results / a.dictionary_seeds.name)
        summary = json.loads((a.dictionary_seeds / "summary.json").read_text())
        methods = sorted({k.split("|")[1] for k in summary["per_cell"]})
        seed_labels = {m: f"HOW+HOG servo, goal sequence, dictionary seed {m.rsplit('dict', 1)[-1]}" for m in methods}
        blocks["dictionary-seeds"] = results_table(summary, tasks, methods,
                                                   {**seed_labels, "how-sequence-dicts0-3": POOLED_SEEDS_LABEL})
    if (a.human_goals / "summary.json").is_file():
        _copy_present(a.human_goals, ("summary.md", "summary.json", "plan.json"), a.results / a.human_goals.name)
        goal_labels = {**labels, "best": "HOW+HOG servo, the `best` recipe (goal set, chosen by the image's top rows)",
                       "how-single": "HOW+HOG servo, one goal", "how-set": "HOW+HOG servo, goal set",
                       "interaction-single": "L+ servo, one goal", "interaction-set": "L+ servo, goal set"}
        blocks["human-goals"] = results_table(json.loads((a.human_goals / "summary.json").read_text()),
                                              ["ClothHumanStretch-v0"], ("best", "how-single", "how-set",
                                                                         "interaction-single", "interaction-set",
                                                                         "zero", "expert"), goal_labels)
    if (a.human_fold / "summary.json").is_file():
        _copy_present(a.human_fold, ("summary.md", "summary.json", "plan.json"), a.results / a.human_fold.name)
        fold_labels = {**labels, "best": "hand-meeting servo, the `best` recipe (hands triangulated from two views)",
                       "how": "HOW+HOG servo, goal set", "interaction": "L+ servo, goal set"}
        fold_labels["how-two-views"] = "HOW+HOG servo, goal set, main and top views side by side"
        blocks["human-fold"] = results_table(json.loads((a.human_fold / "summary.json").read_text()),
                                             ["ClothHumanFold-v0"], ("best", "how-two-views", "how", "interaction",
                                                                     "zero", "expert"), fold_labels)
    if (a.camera_views / "summary.json").is_file():
        _copy_present(a.camera_views, ("summary.md", "summary.json", "plan.json", "bars.png"),
                      a.results / a.camera_views.name)
        view_labels = {"best": "HOW+HOG servo, the `best` recipe (one camera)",
                       "best-no-pose-words": "the same without pose words",
                       "best-and-top": "the same without pose words, its camera and the top camera side by side"}
        blocks["camera-views"] = results_table(json.loads((a.camera_views / "summary.json").read_text()),
                                               cloth_envs.task_ids("robot"), tuple(view_labels), view_labels)
    for stem, name in ((a.offline, "offline"), (a.study, "study")):
        if stem.with_suffix(".json").is_file():
            _copy_present(stem.parent, [stem.name + ext for ext in (".json", ".csv", ".png")], a.results)
            rows = json.loads(stem.with_suffix(".json").read_text())["rows"]
            blocks[name] = offline_table(rows) if name == "offline" else study_table(rows)
    records = []
    for stem in a.goal_resolution:
        if stem.with_suffix(".json").is_file():
            _copy_present(stem.parent, [stem.name + ext for ext in (".json", ".png")], a.results)
            records.append(json.loads(stem.with_suffix(".json").read_text()))
    if records:
        blocks["goal-resolution"] = goal_resolution_table(records)
    runs = sorted(a.rl.glob("*/*/seed*/config.json"))
    if runs:
        from cloth_eval.rl_models import export_model

        lines = ["| algo | task | env steps | train wall (s) | best validation norm. perf. |", "|---|---|---|---|---|"]
        for cfg_path in runs:
            run = cfg_path.parent
            cfg = json.loads(cfg_path.read_text())
            dest = a.results / "rl" / run.parent.parent.name / cfg["env_id"]  # <root>/<label>/<task>/seed<k>
            if any((run / name).is_file() for name in ("best_model.zip", "final_model.zip")):
                export_model(run, dest)  # the weights with config.json and eval.csv, for RL rows from a fresh clone
            else:
                _copy_present(run, ("config.json", "eval.csv"), dest)
            best = "n/a"
            if (run / "eval.csv").is_file():
                vals = [float(line.split(",")[2]) for line in (run / "eval.csv").read_text().splitlines()[1:]]
                best = f"{max(vals):+.2f}" if vals else "n/a"
            lines.append(f"| {cfg['algo'].upper()} | {cfg['env_id']} | {cfg['total_timesteps']} | "
                         f"{cfg.get('train_wall_s', 'n/a')} | {best} |")
        blocks["rl"] = "\n".join(lines)
        from cloth_eval.plots import learning_curves

        full = a.sweep / "summary.json" if (a.sweep / "summary.json").is_file() else a.results / "full" / "summary.json"
        learning_curves(a.rl, tasks, ("ppo", "sac"), a.results / "rl" / "learning_curves.png",
                        levels=held_out_levels(full) if full.is_file() else None)
    pages = {path: path.read_text() for path in (a.readme, a.page) if path.is_file()}
    for name, body in blocks.items():
        hosts = [path for path, text in pages.items() if f"<!-- results:{name} -->" in text]
        if not hosts:
            print(f"skipped: no block <!-- results:{name} --> in {', '.join(map(str, pages))}", file=sys.stderr)
        for path in hosts:
            pages[path] = replace_block(pages[path], name, body)
    for path, text in pages.items():
        path.write_text(text)
    print(f"updated {', '.join(map(str, pages))} blocks {sorted(blocks)}; results in {a.results}")
    return 0


if __name__ == "__main__":
    sys.exit(run_cli(main))

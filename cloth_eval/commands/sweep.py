"""Resumable evaluation sweep: tasks x methods x seeds x conditions (core: :mod:`cloth_eval.sweep`).

The ``cloth-sweep`` command (installed by ``pip install -e .``); ``python -m benchmarks.sweep`` runs the
same from the repository. The profiles (``--quick``, ``benchmarks/configs/``) are the repository's.

    python -m benchmarks.sweep CONFIG.yml [--backend local|ray] [--out DIR] [--workers N]
    python -m benchmarks.sweep --quick [--backend ...]   # the profile benchmarks/configs/quick.yml
    python -m benchmarks.sweep benchmarks/configs/full.yml   # every task, method and condition
    python -m benchmarks.sweep CONFIG.yml --dry-run      # validate the config, print its size
    python -m benchmarks.sweep CONFIG.yml --summary-only # rewrite summary.md from rows.jsonl
    python -m benchmarks.sweep CONFIG.yml --success-strips how-sequence   # a successful episode's strip
    python -m benchmarks.sweep benchmarks/configs/servo.yml \
        --rows-from benchmarks/results/servo/rows.jsonl.gz   # rerun only the cells whose config changed
    python -m benchmarks.sweep benchmarks/configs/disturbance.yml --methods ppo   # one method entry's rows

Give a CONFIG or ``--quick``, not both (``--quick`` is shorthand for the quick profile's file).
Results go to ``--out`` (default ``outputs/sweeps/<config name>``): ``rows.jsonl`` (one line per
episode, appended and fsync'ed), ``summary.md`` / ``summary.json`` and PNG plots, ``plan.json``
(the resolved cells and their config hashes), ``failures.jsonl`` (episodes that raised; they run
again next time) and ``cache/`` (demonstrations and dictionaries, named by content hash).

Kill it at any point and start it again with the same arguments: finished episodes are kept and
skipped, the rest run. A changed config gives the changed cells new hashes; their old rows stay
in ``rows.jsonl`` and are ignored. The config schema, row format and hashing rules are in
``docs/evaluation.md`` ("Sweep configuration reference"); the code is the package :mod:`cloth_eval.sweep`.
``--rows-from`` puts the rows of another ``rows.jsonl`` or of a published ``rows.jsonl.gz`` that
belong to this plan (the same config hashes) into ``--out`` first. ``--methods`` plans only the named
method entries (their cells' config hashes are those of the whole config).

``--backend local`` (default) runs ``--workers`` spawned processes (0: in this process);
``--backend ray`` runs the same rows as Ray tasks on a local instance with ``--workers`` CPUs, or
on the cluster at ``--ray-address``. Exit status: 0 when every episode of the plan is in
``rows.jsonl``, 1 when some failed, 2 for a bad config or arguments.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path
from typing import Sequence

# The repository's profiles (an editable install keeps this module in the repository).
CONFIGS = Path(__file__).resolve().parents[2] / "benchmarks" / "configs"
QUICK = CONFIGS / "quick.yml"
FULL = CONFIGS / "full.yml"


def main(argv: Sequence[str] | None = None, prog: str | None = None) -> int:
    """The command line (``prog``: the name its usage shows, default the program's)."""
    from cloth_eval import sweep
    from cloth_eval.settings import BackendSettings, add_arguments, from_arguments

    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("config", nargs="?", type=Path, help="the sweep's YAML config")
    p.add_argument("--quick", action="store_true",
                   help=f"run the quick profile ({QUICK.relative_to(CONFIGS.parent.parent)})")
    p.add_argument("--out", type=Path, default=None, help="output folder (default outputs/sweeps/<config name>)")
    p.add_argument("--cache", type=Path, default=None,
                   help="the demonstrations' and dictionaries' folder, shareable between sweeps, servo_for and "
                        "make demo (outputs/cache; default <out>/cache)")
    add_arguments(BackendSettings, p)  # --backend, --workers, --ray-address
    p.add_argument("--dry-run", action="store_true", help="validate the config and print the plan; run nothing")
    p.add_argument("--summary-only", action="store_true", help="write the summary from rows.jsonl; run nothing")
    p.add_argument("--no-progress", action="store_true", help="no tqdm bars")
    p.add_argument("--success-strips", nargs="+", metavar="LABEL", default=None,
                   help="rerun the first successful episode of these methods on every task and write "
                        "strips/<task>-<label>-success.png; run nothing else")
    p.add_argument("--rows-from", type=Path, default=None, metavar="ROWS",
                   help="a rows.jsonl or rows.jsonl.gz whose rows of this plan are kept instead of run again")
    p.add_argument("--methods", nargs="+", metavar="LABEL", default=None,
                   help="plan only these method entries of the config (their rows are rows of the whole config)")
    a = p.parse_args(argv)
    if a.quick and a.config is not None:
        p.error(f"give a CONFIG ({a.config}) or --quick ({QUICK}), not both")
    if not a.quick and a.config is None:
        p.error(f"give a CONFIG.yml, or --quick for {QUICK} (the full profile is {FULL})")
    try:
        on = from_arguments(BackendSettings, a)
    except (TypeError, ValueError) as exc:
        p.error(str(exc))
    path = QUICK if a.quick else a.config
    # A bad config, plan or row file raises ValueError / FileNotFoundError: one line through
    # cloth_eval.cli.run_cli (exit status 2), the traceback with --debug.
    config = sweep.load_config(path)
    if a.methods:
        labels = config.method_labels
        unknown = [m for m in a.methods if m not in labels]
        if unknown:
            print(f"error: --methods {unknown}: the config's method entries are {labels}", file=sys.stderr)
            return 2
        config = dataclasses.replace(config, methods=tuple(m for m in config.methods if m.label in a.methods))
    out = a.out or Path("outputs") / "sweeps" / config.name
    if a.dry_run or a.summary_only or a.success_strips:
        plan = sweep.make_plan(config, out, cache=a.cache)
        print(plan.describe())
        rows_file = out / sweep.ROWS_FILE
        rows = sweep.read_rows(rows_file) if rows_file.is_file() and (a.success_strips or a.summary_only) else []
        if a.success_strips:
            for strip in sweep.success_strips(plan, rows, out, a.success_strips):
                print(f"wrote {strip}")
        if a.summary_only:
            print(f"wrote {sweep.write_summary(plan, rows, out)}")
        return 0
    res = sweep.run_sweep(config, out, backend=on.backend, workers=on.workers, ray_address=on.ray_address,
                          progress=not a.no_progress, rows_from=a.rows_from, cache=a.cache)
    print(f"{len(res.rows)} of {res.plan.rows_expected} episodes in {out / sweep.ROWS_FILE} "
          f"({res.ran} run now, {len(res.failures)} failed); summary: {res.summary}")
    return 0 if res.complete else 1


"""Fit a servo recipe to a task (or your variant of it) with Optuna: the ``cloth-fit`` command.

    cloth-fit --env ClothFlatten-v0 --trials 40 --timeout-min 45 --out outputs/fits/flatten   # --help: every setting
    cloth-fit --env ClothPlace-v0 --task-env '{"cloth_size": 0.3, "material": "towel"}' --out outputs/fits/mine

``python -m scripts.fit_recipe`` runs the same from the repository. Run it again with the same
``--out`` and it continues the study where it stopped (:mod:`cloth_eval.fit`). It prints the chosen
recipe's validation score and held-out success and writes ``<out>/recipe.yml`` (run it with
``servo_for(env_id, recipe="<out>/recipe.yml", **task_env)``) and ``<out>/search.png``.
"""

from __future__ import annotations

import argparse
from typing import Sequence

from cloth_eval.envs import parse_env_kwargs, parse_json


def main(argv: Sequence[str] | None = None) -> int:
    from cloth_eval.fit import fit_recipe
    from cloth_eval.settings import BackendSettings, FitSettings, add_arguments, from_arguments

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--env", required=True, help="a registered cloth env id")
    p.add_argument("--task-env", default=None, help="JSON object of your variant's env arguments")
    p.add_argument("--out", required=True, help="the fit's folder (study, episodes, recipe, plot)")
    p.add_argument("--cache", default=None, help="demonstrations and dictionaries (default outputs/cache)")
    p.add_argument("--conditions", default=None,
                   help="JSON list of the sweep conditions a trial's score is pooled over, e.g. "
                        "'[{\"name\": \"default\"}, {\"material\": \"towel\"}, {\"randomize_physics\": true}]' "
                        "(default: the task's own cloth)")
    add_arguments(FitSettings, p)
    add_arguments(BackendSettings, p)  # --backend, --workers, --ray-address
    a = p.parse_args(argv)
    conditions = parse_json(a.conditions, "--conditions", list, "a JSON list of condition objects")
    conditions = ({"name": "default"},) if conditions is None else conditions
    res = fit_recipe(a.env, parse_env_kwargs(a.task_env, "--task-env"), settings=from_arguments(FitSettings, a),
                     backend=from_arguments(BackendSettings, a), out=a.out, cache=a.cache, conditions=conditions)
    held = "" if res.held_out is None else (f", held out {res.held_out['seeds']}: success "
                                            f"{100 * res.held_out['success_rate']:.0f}%")
    print(f"{a.env}: {res.trials} trials, chosen score {res.score:.3f}{held} -> {res.recipe_file}")
    return 0


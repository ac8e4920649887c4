"""Fit a servo recipe to a task (or your variant of it) with Optuna: the ``cloth-fit`` command.

    cloth-fit --env ClothFlatten-v0 --trials 40 --timeout-min 45 --out outputs/fits/flatten
    cloth-fit --env ClothPlace-v0 --task-env '{"cloth_size": 0.3, "material": "towel"}' --out outputs/fits/mine

``python -m scripts.fit_recipe`` runs the same from the repository. Run it again with the same
``--out`` and it continues the study where it stopped (:mod:`cloth_eval.fit`). It prints the chosen
recipe's validation score and held-out success and writes ``<out>/recipe.yml`` (run it with
``servo_for(env_id, recipe="<out>/recipe.yml", **task_env)``) and ``<out>/search.png``.
"""

from __future__ import annotations

import argparse
from typing import Sequence

from cloth_eval.envs import parse_env_kwargs


def main(argv: Sequence[str] | None = None) -> int:
    from cloth_eval.fit import fit_recipe

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--env", required=True, help="a registered cloth env id")
    p.add_argument("--task-env", default=None, help="JSON object of your variant's env arguments")
    p.add_argument("--trials", type=int, default=40, help="trials in the study (those of earlier runs count)")
    p.add_argument("--timeout-min", type=float, default=None, help="stop starting trials after this many minutes")
    p.add_argument("--out", required=True, help="the fit's folder (study, episodes, recipe, plot)")
    p.add_argument("--cache", default=None, help="demonstrations and dictionaries (default outputs/cache)")
    p.add_argument("--seed", type=int, default=0, help="the sampler's seed")
    p.add_argument("--validation-seeds", default="500-519")
    p.add_argument("--dictionary-seeds", type=int, nargs="+", default=[0, 1])
    p.add_argument("--held-out", default="2000-2019", help="held-out seeds of the chosen recipe ('none': skip)")
    a = p.parse_args(argv)
    if a.trials < 1:
        p.error(f"--trials must be at least 1, got {a.trials}")
    res = fit_recipe(a.env, parse_env_kwargs(a.task_env, "--task-env"), trials=a.trials,
                     timeout_s=None if a.timeout_min is None else 60 * a.timeout_min, out=a.out, cache=a.cache,
                     seed=a.seed, validation_seeds=a.validation_seeds, dictionary_seeds=tuple(a.dictionary_seeds),
                     held_out=None if a.held_out.lower() == "none" else a.held_out)
    held = "" if res.held_out is None else (f", held out {res.held_out['seeds']}: success "
                                            f"{100 * res.held_out['success_rate']:.0f}%")
    print(f"{a.env}: {res.trials} trials, chosen score {res.score:.3f}{held} -> {res.recipe_file}")
    return 0

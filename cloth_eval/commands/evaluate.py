"""Closed-loop evaluation of any registered method: the dictionary servo, the classical servos,
the RL baselines and the reference policies.

The ``cloth-eval`` command (installed by ``pip install -e .``); ``python -m scripts.evaluate_servo``
runs the same from the repository.

    python -m scripts.evaluate_servo --env ClothFold-v0 --method how --dictionary dict.npz \
        --seeds 2000-2019 [--gain 2 --rho 0.1] [--goal-mode single|set|sequence] [--out stem] \
        [--env-kwargs '{"camera": "wide"}']
    python -m scripts.evaluate_servo --env ClothFold-v0 --method ppo --model outputs/rl/ppo/ClothFold-v0/seed0
    python -m scripts.evaluate_servo --env ClothFold-v0 --method expert     # or random, smooth-random, zero

Methods come from the registry (:mod:`cloth_eval.policies`; ``--list`` prints it) and run through
the one episode loop (:func:`cloth_eval.episodes.evaluate`). Servos see the camera image and the
goal image ``I*`` the env renders (``obs_mode="rgb_goal"``), never the state; ``--goal-mode``
(default: the task's own, ``cloth_envs.TASKS[id].goal_mode``) selects the env's goal list, and in
``set`` and ``sequence`` mode the servo gets every goal image at reset and picks the goal from the
image itself. Servo methods read the feature from the dictionary; ``interaction`` / ``broyden`` fit
their Jacobian to the same dictionary's words. RL models are loaded from their run folder with
the observation settings they were trained with.

Writes ``<out>.json`` (settings, per-seed rows and means) and ``<out>.csv`` (per seed). Latency is
the wall time of ``policy.predict``, one thread; the first step of each episode (which also
computes the goal features) is reported apart.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Sequence

from cloth_envs import GOAL_MODES
from cloth_eval.datasets import DEFAULT_OUTPUTS
from cloth_eval.envs import parse_env_kwargs, task_name
from cloth_eval.episodes import evaluate, format_result
from cloth_eval.policies import POLICIES, get_spec
from cloth_eval.reports import write_csv, write_json
from cloth_eval.seeds import TEST_SEEDS

PARAMETERS = {"dictionary", "model"}  # the flags that are registry parameters besides the settings


def setting_flags() -> dict[str, tuple[Any, dict[str, Any]]]:
    """Every servo setting of the registry: name -> (its :class:`how_policy.settings.Setting`, the default of
    each method that has it)."""
    out: dict[str, tuple[Any, dict[str, Any]]] = {}
    for method, spec in POLICIES.items():
        for s in spec.settings.settings() if spec.settings is not None else ():
            out.setdefault(s.name, (s, {}))[1][method] = s.default
    return out


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--env", default="ClothFold-v0")
    p.add_argument("--method", choices=sorted(POLICIES), default="how")
    p.add_argument("--list", action="store_true", help="print the registered methods and exit")
    p.add_argument("--dictionary", default=None, help="dictionary .npz (servo methods)")
    p.add_argument("--model", default=None, help="run folder or model .zip (ppo, sac)")
    p.add_argument("--seeds", default=f"{TEST_SEEDS[0]}-{TEST_SEEDS[-1]}")
    settings = p.add_argument_group("servo settings", "the servo methods' settings (how_policy.settings); a flag "
                                                       "the chosen method has not is refused")
    flags = setting_flags()
    for s, defaults in flags.values():
        s.add_argument(settings, "default " + ", ".join(f"{m} {d!r}" for m, d in defaults.items()))
    p.add_argument("--env-kwargs", default=None, metavar="JSON",
                   help='further env arguments as a JSON object, e.g. \'{"camera": "wide", "intermediate_goals": '
                        '["carried"]}\'')
    p.add_argument("--max-steps", type=int, default=None)
    p.add_argument("--goal-mode", choices=GOAL_MODES, default=None,
                   help="the env's goal list (default: the task's own goal mode)")
    p.add_argument("--out", default=None, help="output stem (default outputs/eval/<task>-<method>)")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.list:
        for name, spec in POLICIES.items():
            print(f"{name:14s} {spec.description}; reads {spec.obs_mode or 'anything (not vision-based)'}; "
                  f"parameters {list(spec.params)}")
        return 0
    accepted = set(get_spec(a.method).params)
    params: dict[str, Any] = {k: v for k, v in vars(a).items() if k in flags.keys() | PARAMETERS and v is not None}
    ignored = sorted(k for k in params if k not in accepted)
    if ignored:
        p.error(f"--method {a.method} takes no {', '.join('--' + k.replace('_', '-') for k in ignored)}")
    try:
        env_kwargs = parse_env_kwargs(a.env_kwargs)
    except ValueError as exc:
        p.error(str(exc))
    res = evaluate(a.env, a.method, a.seeds, params=params, max_steps=a.max_steps, progress=not a.quiet,
                   goal_mode=a.goal_mode, env_kwargs=env_kwargs)
    stem = Path(a.out) if a.out else DEFAULT_OUTPUTS / "eval" / f"{task_name(a.env)}-{a.method}"
    write_json(stem.with_suffix(".json"), res)
    write_csv(stem.with_suffix(".csv"), res["per_seed"])
    if not a.quiet:
        for r in res["per_seed"]:
            print(f"  seed {r['seed']:5d}: normalized performance {r['normalized_performance']:+.3f}"
                  f"{'  success' if r['is_success'] else ''}")
    print(format_result(res))
    print(f"wrote {stem.with_suffix('.json')} and {stem.with_suffix('.csv')}")
    return 0


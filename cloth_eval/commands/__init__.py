"""The suite's command lines, installed as console commands by ``pip install -e .`` (pyproject's
``[project.scripts]``); each also runs from the repository as ``python -m <its script>``:

=================  ===================================  =====================================
command            module (the command line)            from the repository
=================  ===================================  =====================================
``cloth-sweep``    :mod:`cloth_eval.commands.sweep`     ``python -m benchmarks.sweep``
``cloth-train``    :mod:`cloth_eval.commands.train`     ``python -m scripts.train_rl``
``cloth-eval``     :mod:`cloth_eval.commands.evaluate`  ``python -m scripts.evaluate_servo``
``cloth-demos``    :mod:`cloth_eval.commands.demos`     ``python -m scripts.collect_demos``
``cloth-fit``      :mod:`cloth_eval.commands.fit`       ``python -m scripts.fit_recipe``
=================  ===================================  =====================================

Each entry point runs its ``main`` through :func:`cloth_eval.cli.run_cli`: a user's mistake is one
line on stderr and exit status 2, ``--debug`` shows the traceback. The modules import their
dependencies when called, so ``--help`` starts quickly.
"""

from __future__ import annotations

from cloth_eval.cli import run_cli

COMMANDS = {"cloth-sweep": "sweep", "cloth-train": "train", "cloth-eval": "evaluate", "cloth-demos": "demos",
            "cloth-fit": "fit"}
"""Console command -> its module under ``cloth_eval.commands``; the entry point is ``<module>_main`` here."""


def sweep_main() -> int:
    """``cloth-sweep``: :func:`cloth_eval.commands.sweep.main`."""
    from cloth_eval.commands import sweep as command

    return run_cli(command.main)


def train_main() -> int:
    """``cloth-train``: :func:`cloth_eval.commands.train.main`."""
    from cloth_eval.commands import train as command

    return run_cli(command.main)


def evaluate_main() -> int:
    """``cloth-eval``: :func:`cloth_eval.commands.evaluate.main`."""
    from cloth_eval.commands import evaluate as command

    return run_cli(command.main)


def demos_main() -> int:
    """``cloth-demos``: :func:`cloth_eval.commands.demos.main`."""
    from cloth_eval.commands import demos as command

    return run_cli(command.main)


def fit_main() -> int:
    """``cloth-fit``: :func:`cloth_eval.commands.fit.main`."""
    from cloth_eval.commands import fit as command

    return run_cli(command.main)

"""``python -m scripts.fit_recipe``: fit a servo recipe with Optuna, the ``cloth-fit`` command; the
command line is :mod:`cloth_eval.commands.fit` (its docstring and ``--help`` give the usage).
"""

from __future__ import annotations

import sys

from cloth_eval.cli import run_cli
from cloth_eval.commands.fit import main  # noqa: F401  (the command line)

if __name__ == "__main__":
    sys.exit(run_cli(main))

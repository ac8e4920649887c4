"""``python -m scripts.train_rl``: train an SB3 baseline (PPO or SAC) on a cloth task's pixels, the
``cloth-train`` command; the command line is :mod:`cloth_eval.commands.train` (its docstring and
``--help`` give the usage).
"""

from __future__ import annotations

import sys

from cloth_eval.cli import run_cli
from cloth_eval.commands.train import main  # noqa: F401  (the command line, as before)

if __name__ == "__main__":
    sys.exit(run_cli(main))

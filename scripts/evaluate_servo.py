"""``python -m scripts.evaluate_servo``: closed-loop evaluation of any registered method, the ``cloth-eval``
command; the command line is :mod:`cloth_eval.commands.evaluate` (its docstring and ``--help`` give the
usage).
"""

from __future__ import annotations

import sys

from cloth_eval.cli import run_cli
from cloth_eval.commands.evaluate import PARAMETERS, main, setting_flags  # noqa: F401  (as before)

if __name__ == "__main__":
    sys.exit(run_cli(main))

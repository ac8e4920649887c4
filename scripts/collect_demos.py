"""``python -m scripts.collect_demos``: record demonstrations into a Minari dataset (and, with
``--format lerobot``, the LeRobotDataset v3.0 layout), the ``cloth-demos`` command; the command line is
:mod:`cloth_eval.commands.demos` (its docstring and ``--help`` give the usage).
"""

from __future__ import annotations

import sys

from cloth_eval.cli import run_cli
from cloth_eval.commands.demos import main  # noqa: F401  (the command line, as before)

if __name__ == "__main__":
    sys.exit(run_cli(main))

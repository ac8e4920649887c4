"""``python -m benchmarks.sweep``: the resumable evaluation sweep, the ``cloth-sweep`` command.

The command line is :mod:`cloth_eval.commands.sweep` (its docstring and ``--help`` give the usage);
the sweep itself is the package :mod:`cloth_eval.sweep`.
"""

from __future__ import annotations

import sys
from typing import Sequence

from cloth_eval.cli import run_cli
from cloth_eval.commands import sweep as _command
from cloth_eval.commands.sweep import CONFIGS, FULL, QUICK  # noqa: F401  (the profiles, as before)


def main(argv: Sequence[str] | None = None) -> int:
    """:func:`cloth_eval.commands.sweep.main` with the usage line ``python -m benchmarks.sweep``."""
    return _command.main(argv, prog="python -m benchmarks.sweep")


if __name__ == "__main__":
    sys.exit(run_cli(main))

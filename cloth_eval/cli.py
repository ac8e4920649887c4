"""The command lines' error handling: a user's mistake is one line on stderr, a traceback only with
``--debug``."""

from __future__ import annotations

import sys
from typing import Any, Callable, Sequence

# The errors the project raises for bad input (a ValueError or TypeError naming the argument, the value
# and what is allowed; a missing file).
USER_ERRORS = (ValueError, TypeError, FileNotFoundError)


def run_cli(main: Callable[[list[str]], Any], argv: Sequence[str] | None = None) -> int:
    """``main(argv)`` with ``--debug`` taken out of ``argv``: its exit status (0 for a non-integer
    result), or 2 after ``error: <message>`` on stderr for a :data:`USER_ERRORS` error (re-raised with
    ``--debug``)."""
    args = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in args
    args = [a for a in args if a != "--debug"]
    try:
        result = main(args)
    except USER_ERRORS as exc:
        if debug:
            raise
        print(f"error: {exc} (--debug shows the traceback)", file=sys.stderr)
        return 2
    return result if isinstance(result, int) and not isinstance(result, bool) else 0

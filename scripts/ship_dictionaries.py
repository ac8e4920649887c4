"""Rebuild the dictionaries that ship with the package (:mod:`cloth_eval.shipped`) for the installed
package versions: each robot-only task's ``best`` recipe, built in the cache and written deflated to
``cloth_eval/shipped_dictionaries/``.

    python -m scripts.ship_dictionaries [--tasks ClothPlace-v0 ...] [--cache outputs/cache]
"""

from __future__ import annotations

import argparse
from typing import Sequence

from cloth_eval.preset import DEFAULT_CACHE, ship_dictionaries
from cloth_eval.shipped import SHIPPED_TASKS


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", default=list(SHIPPED_TASKS), choices=SHIPPED_TASKS,
                        help="the tasks whose best dictionary to ship (default: all three)")
    parser.add_argument("--cache", default=str(DEFAULT_CACHE), help="where the dictionaries are built")
    args = parser.parse_args(argv)
    for path in ship_dictionaries(tuple(args.tasks), args.cache):
        print(f"{path} ({path.stat().st_size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

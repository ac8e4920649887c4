"""The dictionaries that ship with the package: the robot-only tasks' ``best`` recipes, built once.

``cloth_eval/shipped_dictionaries/`` (:data:`SHIPPED`) holds each as the sweep's cache would: the
file ``<task>-<feature>-<key16>.npz`` (deflated; loaded without pickle and checked against its
SHA-256 like any dictionary) and its ``.json`` record (the key, build settings, dataset id and
package versions). :func:`cloth_eval.builds.dictionary_job`, and so ``servo_for``, the sweep's plan
and ``make demo``, takes a shipped file where the cache has none of the same name: the same key means
the same build settings, demonstrations and package versions, so the servo is the one a build here
would give. Under other package versions the key differs and the dictionary is built as usual.
:func:`cloth_eval.preset.ship_dictionaries` (``python -m scripts.ship_dictionaries``) rebuilds them
for the installed versions.
"""

from __future__ import annotations

import json
from pathlib import Path

SHIPPED = Path(__file__).resolve().parent / "shipped_dictionaries"
SHIPPED_TASKS = ("ClothFlatten-v0", "ClothPlace-v0", "ClothFold-v0")
MAX_SHIPPED_BYTES = 25_000_000  # all shipped files together


def shipped_file(name: str) -> Path | None:
    """The shipped dictionary named ``name`` (a cache file name), or None."""
    path = SHIPPED / name
    return path if path.is_file() and path.with_suffix(".json").is_file() else None


def shipped_records() -> list[dict]:
    """The ``.json`` record of every shipped dictionary, with its file's ``path``."""
    return [{**json.loads(p.read_text()), "path": str(p.with_suffix(".npz"))} for p in sorted(SHIPPED.glob("*.json"))]

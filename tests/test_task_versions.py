"""Every task's class docstring has a version history that names its id version and every revision
that its :data:`cloth_envs.TASKS` entry counts (docs/environments.md, "Versioning")."""

from __future__ import annotations

import importlib
import inspect
import re

import pytest

import cloth_envs


def _version_history(env_id: str) -> str:
    """The "Version history" section of the docstring of ``env_id``'s task class: from its heading to
    the next paragraph that is not part of it (a ``:param`` field or the keywords' introduction)."""
    module, _, name = cloth_envs.TASKS[env_id].entry_point.partition(":")
    doc = inspect.cleandoc(vars(getattr(importlib.import_module(module), name)).get("__doc__") or "")
    start = doc.find("Version history")
    assert start >= 0, f"{env_id}: the task class's docstring has no 'Version history' section"
    end = re.search(r"^(:param |Its own keywords)", doc[start:], re.MULTILINE)
    return doc[start:start + end.start()] if end else doc[start:]


@pytest.mark.parametrize("env_id", list(cloth_envs.TASKS))
def test_the_version_history_names_the_id_version_and_every_revision(env_id: str) -> None:
    spec = cloth_envs.TASKS[env_id]
    history = _version_history(env_id)
    version = env_id.rpartition("-")[2]
    assert re.fullmatch(r"v\d+", version), env_id
    assert re.search(rf"\b{version}\b", history), f"{env_id}: the version history does not mention {version}"
    for counter in ("expert_revision", "goal_revision"):
        words = counter.replace("_", " ")
        for n in range(1, getattr(spec, counter) + 1):
            assert re.search(rf"\b{words} {n}\b", history), (
                f"{env_id}: TaskSpec.{counter} is {getattr(spec, counter)}, but the version history does "
                f"not describe '{words} {n}'")

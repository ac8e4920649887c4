"""The documentation site's parts that can fail without building it: the generated task keyword
reference (docs/hooks/env_reference.py) against the envs, mkdocs.yml's nav, the API pages'
``:::`` blocks and the pages' relative links."""

from __future__ import annotations

import importlib
import importlib.util
import re
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import cloth_envs

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _load_hook(name: str):
    spec = importlib.util.spec_from_file_location(f"docs_hook_{name}", DOCS / "hooks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # as MkDocs loads a hook (dataclasses look the module up)
    spec.loader.exec_module(module)
    return module


env_reference = _load_hook("env_reference")
repo_links = _load_hook("repo_links")
settings_reference = _load_hook("settings_reference")
GENERATED = {env_reference.GENERATED_PAGE, settings_reference.GENERATED_PAGE}


def _accepted_keywords(env_class: type) -> set[str]:
    """What the env itself accepts: the list in check_keywords' TypeError for an unknown keyword."""
    with pytest.raises(TypeError, match="it accepts") as err:
        env_class(no_such_keyword=1)
    return set(str(err.value).rpartition("it accepts ")[2].split(", "))


@pytest.fixture(scope="module")
def page() -> str:
    return env_reference.task_reference_markdown()


def _section(page: str, env_id: str) -> str:
    match = re.search(rf"^## {re.escape(env_id)}\n(.*?)(?=^## |\Z)", page, re.MULTILINE | re.DOTALL)
    assert match is not None, f"no section for {env_id}"
    return match.group(1)


@pytest.mark.parametrize("env_id", cloth_envs.task_ids())
def test_the_keyword_reference_lists_every_constructor_keyword(env_id: str, page: str) -> None:
    env_class = env_reference._env_classes()[env_id]
    keywords, problems = env_reference.task_keywords(env_class)
    assert problems == []
    names = [k.name for k in keywords]
    assert len(names) == len(set(names))
    assert set(names) == _accepted_keywords(env_class)
    rows = re.findall(r"^\| `(\w+)` \| (.*?) \| (.*?) \| `(\w+)` \|$", _section(page, env_id), re.MULTILINE)
    assert [r[0] for r in rows] == names
    assert all(description.strip() for _, _, description, _ in rows)
    assert all(f"| `{key}`" in page for key in env_reference.STEP_INFO)


def test_every_task_is_on_the_page(page: str) -> None:
    assert re.findall(r"^## (\S+-v\d+)$", page, re.MULTILINE) == cloth_envs.task_ids()


def test_an_undocumented_or_stale_keyword_fails_the_page(monkeypatch: pytest.MonkeyPatch) -> None:
    from cloth_envs.tasks.fold import ClothFoldEnv

    class Undocumented(ClothFoldEnv):
        """A fold with two new keywords, one of them described.

        :param documented: described.
        :param gone: a keyword that __init__ does not take.
        """

        def __init__(self, documented: int = 1, undocumented: float = 0.5, **kwargs) -> None:
            super().__init__(**kwargs)

    keywords, problems = env_reference.task_keywords(Undocumented)
    assert [k.name for k in keywords[:2]] == ["documented", "undocumented"]
    assert len(problems) == 2
    assert "'undocumented' has no ':param undocumented:'" in problems[0]
    assert "describes 'gone'" in problems[1]
    monkeypatch.setattr(env_reference, "_env_classes", lambda: {"ClothFold-v0": Undocumented})
    with pytest.raises(env_reference.MissingDescriptions, match="undocumented"):
        env_reference.task_reference_markdown()


@pytest.mark.parametrize("env_id", cloth_envs.task_ids())
def test_the_info_keys_on_the_page_are_the_envs(env_id: str) -> None:
    spec = cloth_envs.TASKS[env_id]
    step_keys = set(spec.metric_keys) | set(env_reference.STEP_INFO)
    env = gym.make(env_id, image_size=32)
    try:
        _, reset_info = env.reset(seed=0)
        *_, step_info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    finally:
        env.close()
    assert set(step_info) == step_keys
    assert set(reset_info) == step_keys | set(env_reference.RESET_INFO)


def _nav_pages(entries) -> list[str]:
    out = []
    for entry in entries:
        value = next(iter(entry.values())) if isinstance(entry, dict) else entry
        out += _nav_pages(value) if isinstance(value, list) else [value]
    return out


def test_every_nav_page_exists() -> None:
    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    pages = _nav_pages(config["nav"])
    assert GENERATED <= set(pages)
    missing = [p for p in pages if p not in GENERATED and not (DOCS / p).is_file()]
    assert missing == []
    # Every page is in the nav (MkDocs only reports the others at INFO level).
    written = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    assert written - set(pages) == set()
    hooks = [Path(h) for h in config["hooks"]]
    assert all((ROOT / h).is_file() for h in hooks)


def _importable(path: str) -> bool:
    parts = path.split(".")
    for n in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:n]))
        except ModuleNotFoundError:
            continue
        for attr in parts[n:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


def test_every_api_block_names_an_object() -> None:
    blocks = {page.name: re.findall(r"^::: (\S+)$", page.read_text(), re.MULTILINE)
              for page in (DOCS / "reference").glob("*.md")}
    assert all(blocks[name] for name in ("environments.md", "controller.md", "evaluation.md", "sweeps.md"))
    missing = [path for paths in blocks.values() for path in paths if not _importable(path)]
    assert missing == []


def test_the_pages_relative_links_point_at_files() -> None:
    # On GitHub as in the site (docs/hooks/repo_links.py maps those outside docs/ into it).
    broken = []
    for page in [*DOCS.rglob("*.md"), ROOT / "README.md"]:
        for target in repo_links.LINK.findall(page.read_text()):
            target = target[1].split("#", 1)[0]
            if not target or repo_links.SCHEME.match(target):
                continue
            path = (page.parent / target).resolve()
            if not path.is_file() and path not in {DOCS / g for g in GENERATED}:
                broken.append(f"{page.relative_to(ROOT)}: {target}")
    assert broken == []


def test_the_home_page_takes_existing_readme_sections() -> None:
    readme = (ROOT / "README.md").read_text()
    titles = repo_links.README_SECTION.findall((DOCS / "index.md").read_text())
    assert titles == ["Quick start", "Tasks"]
    assert all(repo_links.readme_section(readme, title) for title in titles)


def test_the_settings_reference_lists_every_servo_setting() -> None:
    from how_policy.settings import BroydenSettings, HowSettings, InteractionSettings

    page = settings_reference.settings_reference_markdown()
    for cls in (HowSettings, InteractionSettings, BroydenSettings):
        for s in cls.settings():
            assert f"| `{s.name}` | {s.group} |" in page and s.rule.allowed() in page

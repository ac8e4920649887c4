"""MkDocs hook: the task keyword reference, ``reference/tasks.md``, generated from the code.

For each task of :data:`cloth_envs.TASKS` (benchmark order) the page lists every keyword its env
class's constructor accepts: the keywords of each ``__init__`` along the class's bases, from the
task class down to :class:`cloth_envs.env.ClothEnv` (the same set that ``check_keywords`` accepts),
with the default from the signature and the meaning from the ``:param name:`` field of the
docstring of the class whose ``__init__`` declares it. The build fails (:class:`MissingDescriptions`)
when a keyword has no such description, or when a docstring describes a keyword that its class's
``__init__`` does not take, so that the page cannot drift from the code. The page also lists the
keys of the task's ``info``: its metric keys (``TaskSpec.metric_keys``) and the keys every task
returns (:data:`STEP_INFO`, :data:`RESET_INFO`; ``tests/test_docs.py`` checks them against a
real episode).

``python docs/hooks/env_reference.py`` prints the page.
"""

from __future__ import annotations

import html
import inspect
import re
import sys
from dataclasses import dataclass

import griffe

GENERATED_PAGE = "reference/tasks.md"

# Keywords whose ``None`` default means a class attribute that each task sets.
CLASS_DEFAULTS = {"material": "default_material", "goal_mode": "default_goal_mode",
                  "goal_settle": "default_goal_settle"}

# The keys of every task's info besides its metric keys: at every step (and reset) ...
STEP_INFO = {
    "performance": "p, the task's performance (higher is better).",
    "normalized_performance": "(p - p0) / (p_max - p0) clipped to [-10, 1], p0 at reset: the reward.",
    "is_success": "the task's success rule (bool).",
    "gripper_positions": "(2, 3) float32 positions of the robot grippers, m.",
    "sim_unstable": "the simulation went unstable in this step (the step is truncated, the state is "
                    "back at the last finite one).",
    "goal_index": "index of the current goal in ``goals``.",
    "goals_remaining": "goals not reached yet (``set``: 0 once one is reached).",
    "goal_distance": "mean particle distance to the current goal, m.",
}
# ... and at reset only.
RESET_INFO = {
    "goal_image": "(H, W, 3) uint8 image of the current goal.",
    "goal_gripper_positions": "(2, 3) robot gripper positions of the current goal (r*).",
    "goals": "every goal of the episode (``cloth_envs.goals.Goal``, images included).",
    "goal_images": "(M, H, W, 3) uint8, every goal's image.",
    "goal_costs": "(M,) the goals' costs.",
    "goal_mode": "the episode's goal mode.",
    "background_image": "(H, W, 3) uint8: the scene without cloth and grippers.",
    "table_homography": "(3, 3) table plane (world x, y, m) to observation pixels (column, row).",
    "cameras": "per observation camera: ``intrinsics`` (3, 3), ``camera_to_world`` and "
               "``world_to_camera`` (4, 4).",
}

ROLE = re.compile(r":[a-z]+:`(~?)([^`<>]+)`")


class MissingDescriptions(Exception):
    """Keywords without a ``:param:`` description in their class's docstring, or stale ones."""


@dataclass(frozen=True)
class Keyword:
    """One constructor keyword of a task's env class."""

    name: str
    default: object
    description: str
    owner: type  # the class whose __init__ declares it


def _env_classes() -> dict[str, type]:
    """Env id -> env class, for every task of ``cloth_envs.TASKS`` in benchmark order."""
    import importlib

    import cloth_envs

    out = {}
    for env_id in cloth_envs.task_ids():
        module, _, name = cloth_envs.TASKS[env_id].entry_point.partition(":")
        out[env_id] = getattr(importlib.import_module(module), name)
    return out


def declared_keywords(klass: type) -> dict[str, inspect.Parameter]:
    """The keywords that ``klass``'s own ``__init__`` declares (not ``self``, ``*args``, ``**kwargs``)."""
    init = vars(klass).get("__init__")
    if init is None:
        return {}
    return {name: p for name, p in inspect.signature(init).parameters.items()
            if name != "self" and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}


def param_descriptions(klass: type) -> dict[str, str]:
    """``:param name:`` descriptions of ``klass``'s own docstring (griffe's Sphinx parser, as the
    API pages read it)."""
    text = vars(klass).get("__doc__") or ""
    sections = griffe.Docstring(inspect.cleandoc(text)).parse("sphinx", warnings=False)
    return {p.name: p.description for s in sections if s.kind is griffe.DocstringSectionKind.parameters
            for p in s.value}


def env_bases(env_class: type) -> list[type]:
    """``env_class`` and its bases down to ClothEnv whose ``__init__`` declares keywords."""
    from cloth_envs.env import ClothEnv

    return [k for k in env_class.__mro__ if isinstance(k, type) and issubclass(k, ClothEnv) and declared_keywords(k)]


def task_keywords(env_class: type) -> tuple[list[Keyword], list[str]]:
    """Every constructor keyword of ``env_class`` (its own first, then each base's), and the
    problems: keywords without a description, descriptions of keywords that are not declared."""
    keywords: list[Keyword] = []
    problems: list[str] = []
    seen: set[str] = set()
    for klass in env_bases(env_class):
        described = param_descriptions(klass)
        where = f"{klass.__module__}.{klass.__qualname__}"
        declared = declared_keywords(klass)
        for name, param in declared.items():
            if name in seen:
                continue
            seen.add(name)
            text = " ".join(described.get(name, "").split())
            if not text:
                problems.append(f"{where}: keyword '{name}' has no ':param {name}:' in the class docstring")
            keywords.append(Keyword(name, param.default, text, klass))
        problems += [f"{where}: the docstring describes '{name}', which {klass.__name__}.__init__ does not take"
                     for name in described if name not in declared]
    return keywords, problems


def _resolve(target: str, scope: type | None) -> str:
    """The full path of a Sphinx role's ``target`` written in ``scope``'s docstring (its class's
    members, then its module's names); as written if unknown."""
    first, _, rest = target.partition(".")
    if scope is None:
        return target
    if any(first in vars(klass) for klass in scope.__mro__):
        return f"{scope.__module__}.{scope.__qualname__}.{target}"
    obj = vars(sys.modules[scope.__module__]).get(first)
    if inspect.ismodule(obj):
        base = obj.__name__
    elif inspect.isclass(obj) or inspect.isfunction(obj):
        base = f"{obj.__module__}.{obj.__qualname__}"
    else:
        return target
    return f"{base}.{rest}" if rest else base


def _cell(text: str, scope: type | None = None) -> str:
    """Docstring text for a Markdown table cell: no newlines, no bare pipes, Sphinx roles as code
    linked to the API pages where they have the object (an optional cross-reference)."""
    def role(match: re.Match) -> str:
        short, target = match.group(1), match.group(2)
        title = target.rpartition(".")[2] if short else target
        return (f'<autoref identifier="{html.escape(_resolve(target, scope), quote=True)}" optional>'
                f"<code>{html.escape(title)}</code></autoref>")

    return ROLE.sub(role, " ".join(text.split())).replace("|", "\\|")


def _default(env_class: type, keyword: Keyword) -> str:
    shown = f"``{keyword.default!r}``"
    attribute = CLASS_DEFAULTS.get(keyword.name)
    if keyword.default is None and attribute is not None:
        shown += f": ``{getattr(env_class, attribute)!r}`` (the class's ``{attribute}``)"
    return shown


def _docstring_bullet(env_class: type, label: str) -> str | None:
    """The ``- label: ...`` bullet of the env class's docstring, or None."""
    text = inspect.cleandoc(vars(env_class).get("__doc__") or "")
    match = re.search(rf"^- {label}: (.*?)(?=^- |^\s*$|^:|\Z)", text, re.MULTILINE | re.DOTALL)
    return None if match is None else _cell(match.group(1), env_class)


def task_reference_markdown() -> str:
    """The page's Markdown; raises :class:`MissingDescriptions` listing every problem."""
    import cloth_envs

    parts = [
        "# Task keywords",
        "",
        "Generated from the code when the site is built (`docs/hooks/env_reference.py`): for each task of "
        "`cloth_envs.TASKS`, every keyword that `gymnasium.make(env_id, **keywords)` passes to its env "
        "class, with the default of the constructor's signature and the meaning from the docstring of "
        "the class that declares it, and the keys of the task's `info`. An unknown keyword raises "
        "`TypeError` naming the closest accepted one.",
        "",
    ]
    problems: list[str] = []
    for env_id, env_class in _env_classes().items():
        spec = cloth_envs.TASKS[env_id]
        keywords, found = task_keywords(env_class)
        problems += found
        summary = inspect.cleandoc(env_class.__doc__ or "").split("\n\n", 1)[0]
        modes = ", ".join(f"`{m}`" + (" (default)" if m == env_class.default_goal_mode else "")
                          for m in env_class.goal_modes)
        parts += [
            f"## {env_id}",
            "",
            _cell(summary, env_class),
            "",
            f"- Class: [`{env_class.__name__}`][{env_class.__module__}.{env_class.__qualname__}] "
            f"(`{spec.entry_point}`), benchmark {spec.benchmark} of the paper.",
            f"- Time limit: {spec.max_episode_steps} steps; goal modes: {modes}; tags: "
            + ", ".join(f"`{t}`" for t in spec.tags) + ".",
            f"- Success: {_cell(spec.success)}.",
            "",
            "| keyword | default | meaning | declared by |",
            "|---|---|---|---|",
        ]
        parts += [f"| `{k.name}` | {_default(env_class, k)} | {_cell(k.description, k.owner)} | `{k.owner.__name__}` |"
                  for k in keywords]
        metric = _docstring_bullet(env_class, "Metric")
        parts += [
            "",
            "`info` keys:",
            "",
            "- the task's metric keys, at every step and at reset: "
            + ", ".join(f"`{key}`" for key in spec.metric_keys) + "."
            + (f" Metric: {metric}" if metric else ""),
            "- at every step and at reset ([below](#info-keys-of-every-task)): "
            + ", ".join(f"`{key}`" for key in STEP_INFO if key not in spec.metric_keys) + ".",
            "- at reset also: " + ", ".join(f"`{key}`" for key in RESET_INFO) + ".",
            "",
        ]
    if problems:
        raise MissingDescriptions("the task keyword reference is incomplete; document these in the env "
                                  "docstrings (cloth_envs/):\n  " + "\n  ".join(problems))
    parts += ["## Info keys of every task", "", "| key | when | meaning |", "|---|---|---|"]
    parts += [f"| `{key}` | every step and reset | {_cell(text)} |" for key, text in STEP_INFO.items()]
    parts += [f"| `{key}` | reset | {_cell(text)} |" for key, text in RESET_INFO.items()]
    return "\n".join(parts) + "\n"


def on_files(files, config):
    """Add the generated page (before the nav is built, so the nav may list it)."""
    from mkdocs.exceptions import PluginError
    from mkdocs.structure.files import File

    try:
        content = task_reference_markdown()
    except MissingDescriptions as err:
        raise PluginError(f"env_reference: {err}") from err
    files.append(File.generated(config, GENERATED_PAGE, content=content))
    return files


if __name__ == "__main__":
    print(task_reference_markdown(), end="")

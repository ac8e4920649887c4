"""The layout rules: no import circles (lazy imports included), dependencies one way, small modules,
headless rendering set up in one place."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LIBRARIES = ("cloth_envs", "how_policy", "cloth_eval")
TOOLS = ("benchmarks", "scripts")
MAX_LINES = 600
# Modules still over MAX_LINES; the test fails when one of them shrinks under it or another grows over.
OVERSIZE: set[str] = set()


def _modules(packages: tuple[str, ...]) -> dict[str, Path]:
    """Dotted module name -> file, for every .py file of ``packages`` (``pkg`` for ``pkg/__init__.py``)."""
    out = {}
    for package in packages:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = path.relative_to(ROOT).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


MODULES = _modules(LIBRARIES + TOOLS)


def _imports(name: str, path: Path) -> set[str]:
    """The project modules that ``name`` imports anywhere in its file (function-level imports too)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            targets = [f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base for alias in node.names]
        else:
            continue
        for target in targets:
            while target and target not in MODULES:
                target = target.rpartition(".")[0]
            # A module's own package __init__ is where it is imported from, not a dependency.
            if target and target != name and not name.startswith(f"{target}."):
                found.add(target)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _cycles() -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in GRAPH:
        if v not in index:
            visit(v)
    return out


def test_the_import_graph_is_read() -> None:
    assert "cloth_envs.simulator" in GRAPH["cloth_envs.env"]
    assert "how_policy.validation" in GRAPH["how_policy.servo"]  # a relative import
    assert "cloth_eval.policies" in GRAPH["cloth_eval.episodes"]  # a function-level import


def test_no_import_circles() -> None:
    assert _cycles() == []


def test_dependencies_point_one_way() -> None:
    allowed = {"cloth_envs": {"cloth_envs"}, "how_policy": {"how_policy"}, "cloth_eval": set(LIBRARIES)}
    for name, targets in GRAPH.items():
        top = name.split(".")[0]
        if top in allowed:
            wrong = sorted(t for t in targets if t.split(".")[0] not in allowed[top])
            assert not wrong, f"{name} imports {wrong}"


def test_modules_stay_small() -> None:
    sizes = {str(p.relative_to(ROOT)): len(p.read_text().splitlines()) for p in MODULES.values()}
    assert {f for f, n in sizes.items() if n > MAX_LINES} == OVERSIZE, {f: n for f, n in sizes.items() if n > MAX_LINES}


def test_headless_rendering_is_set_up_in_one_place() -> None:
    setters = [str(p.relative_to(ROOT)) for p in [*MODULES.values(), *(ROOT / "tests").glob("*.py")]
               if 'environ.setdefault("MUJOCO_GL"' in p.read_text() and p != Path(__file__).resolve()]
    assert setters == ["cloth_envs/__init__.py"]


def test_one_checker_vocabulary() -> None:
    # Input checks are named check_<what>; the older as_*, validate_* and _int/_float/_bool names are gone.
    import re

    old = re.compile(r"^_?validate_|^as_(number|bool|int|float|float_array|image|image_batch|choice)$"
                     r"|^_(int|float|bool|name|seeds)$")
    found = [f"{path.relative_to(ROOT)}:{node.lineno} {node.name}" for name, path in MODULES.items()
             for node in ast.walk(ast.parse(path.read_text()))
             if isinstance(node, ast.FunctionDef) and old.match(node.name)]
    assert not found, found


def _reached(start: str) -> set[str]:
    """The project modules ``start`` imports, directly or through others (function-level imports too)."""
    seen, todo = set(), [start]
    while todo:
        for target in GRAPH[todo.pop()] - seen:
            seen.add(target)
            todo.append(target)
    return seen


def test_the_recipe_path_imports_no_sweep() -> None:
    # servo_for resolves a recipe itself (cloth_eval.recipes, cloth_eval.builds): not through the sweep's
    # config parser and planner, which consume the same resolution.
    assert {"cloth_eval.recipes", "cloth_eval.builds"} <= _reached("cloth_eval.preset")
    for start in ("cloth_eval.preset", "cloth_eval.recipes", "cloth_eval.builds"):
        wrong = sorted(m for m in _reached(start) if m.startswith("cloth_eval.sweep"))
        assert not wrong, f"{start} reaches {wrong}"
    assert "cloth_eval.recipes" in GRAPH["cloth_eval.sweep.config"]

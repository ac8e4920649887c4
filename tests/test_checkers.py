"""The argument checkers: one module per layer (cloth_envs.validation, how_policy.validation; cloth_eval uses
cloth_envs'), and one signature per checker name across the whole code base."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ("cloth_envs", "how_policy", "cloth_eval", "scripts", "benchmarks")


def checkers(paths) -> dict[str, dict[str, str]]:
    """checker name -> {module path: its signature}, for every module-level ``def check_*`` of ``paths``."""
    out: dict[str, dict[str, str]] = defaultdict(dict)
    for path in paths:
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef) and node.name.startswith("check_"):
                out[node.name][str(path.relative_to(ROOT))] = ast.unparse(node.args)
    return out


def test_a_checker_name_has_one_signature() -> None:
    found = checkers(p for layer in LAYERS for p in (ROOT / layer).rglob("*.py"))
    assert {"check_int", "check_bool", "check_choice", "check_keys", "check_integer"} <= set(found)
    differ = {name: sites for name, sites in found.items() if len(set(sites.values())) > 1}
    assert not differ, "checkers of one name with different signatures:\n" + "\n".join(
        f"{name}: " + "; ".join(f"{p}({sig})" for p, sig in sites.items()) for name, sites in differ.items())


def test_the_scan_finds_a_second_signature(tmp_path: Path) -> None:
    (tmp_path / "a.py").write_text("def check_int(name, value, minimum=None):\n    pass\n")
    (tmp_path / "b.py").write_text("def check_int(where, value, low=None, none=False):\n    pass\n")
    global ROOT
    root, ROOT = ROOT, tmp_path
    try:
        found = checkers(sorted(tmp_path.glob("*.py")))
    finally:
        ROOT = root
    assert len(set(found["check_int"].values())) == 2


@pytest.mark.parametrize("name", ["check_real", "check_positive", "check_int", "check_bool", "check_choice",
                                  "check_keys", "check_interval"])
def test_cloth_eval_defines_none_of_cloth_envs_checkers(name: str) -> None:
    found = checkers((ROOT / "cloth_eval").rglob("*.py"))
    assert name not in found, f"{name} is cloth_envs.validation's; cloth_eval defines it again in {found[name]}"

"""The servo settings (how_policy.settings): declared once, checked, and the registry, the CLI and the
docs derived from them."""

from __future__ import annotations

import argparse
import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from how_policy.settings import (BroydenSettings, Coding, GoalSchedule, HowSettings, InteractionSettings, Rule,
                                 ServoSettings, settings_table)

ROOT = Path(__file__).resolve().parents[1]
CLASSES = (HowSettings, InteractionSettings, BroydenSettings)
NAMES = sorted({n for cls in CLASSES for n in cls.names()})
# Where a setting could be declared a second time: the servos, the registry, the recipes and the sweep,
# the CLIs and the benchmarks. how_policy.sparse's SparseCoder (the Lasso solver under `rho`, `alpha`,
# `solver`, `max_atoms`) is a library of its own with its own arguments; the servo passes them on.
SCANNED = sorted(p for pattern in ("how_policy/*.py", "cloth_eval/**/*.py", "scripts/*.py", "benchmarks/*.py")
                 for p in ROOT.glob(pattern) if p.name not in ("settings.py", "sparse.py"))


def _declarations(path: Path) -> list[str]:
    """The places in ``path`` that declare a setting: a parameter with a default, a class field, a name in a
    tuple/list/set literal (a hand-kept list of parameters), or a ``--flag`` string."""
    found = []
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        where = f"{path.relative_to(ROOT)}:{getattr(node, 'lineno', '?')}"
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            args = node.args
            with_default = args.args[len(args.args) - len(args.defaults):] + [
                a for a, d in zip(args.kwonlyargs, args.kw_defaults) if d is not None]
            found += [f"{where} parameter {a.arg}" for a in with_default if a.arg in NAMES]
        elif isinstance(node, ast.ClassDef):
            found += [f"{where} field {s.target.id}" for s in node.body
                      if isinstance(s, ast.AnnAssign) and isinstance(s.target, ast.Name) and s.target.id in NAMES]
        elif isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            found += [f"{where} listed {e.value!r}" for e in node.elts
                      if isinstance(e, ast.Constant) and e.value in NAMES]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value.startswith("--"):
            if node.value[2:].replace("-", "_") in NAMES:
                found.append(f"{where} flag {node.value}")
    return found


def test_a_setting_is_declared_only_in_its_dataclass() -> None:
    assert len(SCANNED) > 30 and ROOT / "how_policy" / "servo.py" in SCANNED
    found = [d for path in SCANNED for d in _declarations(path)]
    assert not found, "servo settings declared outside how_policy/settings.py:\n" + "\n".join(found)


def test_the_declaration_scan_finds_each_kind_of_second_declaration(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text('PARAMS = ("dictionary", "gain")\n'
                   "def servo(words, reach_tol=0.1):\n    pass\n"
                   "class Servo:\n    stall_window: int = 5\n"
                   'FLAG = "--approach-speed"\n')
    global ROOT
    root, ROOT = ROOT, tmp_path
    try:
        found = _declarations(bad)
    finally:
        ROOT = root
    assert sorted(f.split(" ", 1)[1] for f in found) == ["field stall_window", "flag --approach-speed",
                                                         "listed 'gain'", "parameter reach_tol"]


def test_the_registry_parameters_are_the_settings_and_the_servo_arguments() -> None:
    from cloth_eval.policies import DICTIONARY_METHODS, POLICIES

    for method, cls in zip(DICTIONARY_METHODS, CLASSES):
        spec = POLICIES[method]
        assert spec.settings is cls
        assert set(cls.names()) <= set(spec.params)
        assert set(spec.params) - set(cls.names()) == {"dictionary", "goal_mode", "max_step", "control_rate"}
    with pytest.raises(ValueError, match=r"stall_speed must be a number in \(0, 1\], got 2"):
        POLICIES["how"].check_params({"stall_speed": 2.0})
    with pytest.raises(ValueError, match=r"method 'interaction' takes no parameter\(s\) \['rho'\]"):
        POLICIES["interaction"].check_params({"rho": 0.1})


def test_the_cli_has_a_flag_for_every_setting_with_its_meaning(capsys) -> None:
    from scripts import evaluate_servo

    with pytest.raises(SystemExit):
        evaluate_servo.main(["--help"])
    text = " ".join(capsys.readouterr().out.split())
    for cls in CLASSES:
        for s in cls.settings():
            assert "--" + s.name.replace("_", "-") in text
            assert " ".join(s.meaning.split())[:40] in text
    assert "broyden 32" in text and "interaction None" in text  # each method's own default of n_components


def test_settings_table_lists_every_setting_with_each_class_default() -> None:
    table = settings_table()
    rows = {line.split("|")[1].strip(" `"): line for line in table.splitlines()[2:]}
    assert sorted(rows) == NAMES
    assert "`32`" in rows["n_components"] and "`None`" in rows["n_components"]
    assert [c.strip() for c in rows["gamma"].split("|")][3:6] == ["-", "-", "`0.5`"]  # the Broyden servo's only


def test_every_default_passes_its_rule_and_every_field_has_a_meaning() -> None:
    for cls in CLASSES:
        for s in cls.settings():
            assert s.meaning and not s.meaning.endswith(".")
            assert s.rule.check(s.name, s.default) == s.default


def test_settings_are_frozen_checked_and_built_by_name() -> None:
    how = HowSettings.from_values({"gain": 4}, stall_speed=0.5)
    assert how.action.gain == 4.0 and isinstance(how.action.gain, float) and how.schedule.stall_speed == 0.5
    assert how.values()["gain"] == 4.0 and set(how.values()) == set(HowSettings.names())
    assert how.replace(gain=2.0).action.gain == 2.0 and how.action.gain == 4.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        how.action.gain = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError, match=r"HowSettings has no setting 'stal_speed' \(did you mean 'stall_speed'\?\)"):
        HowSettings.from_values(stal_speed=0.5)
    with pytest.raises(ValueError, match=r"InteractionSettings has no setting 'gamma'"):
        InteractionSettings.from_values(gamma=0.5)
    with pytest.raises(ValueError, match=r"stall_window must be an integer >= 0, got 2.5"):
        GoalSchedule(stall_window=2.5)
    with pytest.raises(ValueError, match="max_atoms=32 needs solver='homotopy'"):
        Coding(solver="lars")
    with pytest.raises(ValueError, match="schedule must be a GoalSchedule"):
        ServoSettings(schedule=Coding())
    assert BroydenSettings().jacobian.n_components == 32 and InteractionSettings().jacobian.n_components is None


def test_a_servo_takes_its_own_settings_class_or_names() -> None:
    from how_policy.baselines import InteractionMatrixServo
    from how_policy.policy import DictionaryServoPolicy
    from how_policy.dictionary import VisualFeedbackDictionary

    rng = np.random.default_rng(0)
    vfd = VisualFeedbackDictionary(rng.standard_normal((20, 8)).astype(np.float32),
                                   rng.standard_normal((20, 6)).astype(np.float32), {"name": "test"})
    by_object = DictionaryServoPolicy(vfd, settings=HowSettings.from_values(gain=3.0, rho=0.2))
    by_name = DictionaryServoPolicy(vfd, gain=3.0, rho=0.2)
    assert by_object.settings == by_name.settings
    assert DictionaryServoPolicy(vfd, settings=by_name.settings, gain=1.0).settings.coding.rho == 0.2
    e = rng.standard_normal((3, 8)).astype(np.float32)
    np.testing.assert_array_equal(by_object.velocity(e, np.zeros_like(e)), by_name.velocity(e, np.zeros_like(e)))
    with pytest.raises(ValueError, match="settings must be a HowSettings for DictionaryServoPolicy, got "
                                         "InteractionSettings"):
        DictionaryServoPolicy(vfd, settings=InteractionSettings())
    with pytest.raises(ValueError, match=r"InteractionMatrixServo takes no argument 'rho'"):
        InteractionMatrixServo(vfd, rho=0.1)


@pytest.mark.parametrize("rule, text, value", [
    (Rule("number", 0.0, 1.0, low_open=True), "0.5", 0.5),
    (Rule("number", 0.0, optional=True), "none", None),
    (Rule("integer", 1, optional=True), "7", 7),
    (Rule("choice", choices=("scale", "clip")), "clip", "clip"),
])
def test_a_rule_parses_command_line_values(rule: Rule, text: str, value) -> None:
    assert rule.parse(text) == value


def test_a_rule_refuses_what_it_does_not_allow() -> None:
    with pytest.raises(argparse.ArgumentTypeError, match=r"expected a number in \(0, 1\], got 'x'"):
        Rule("number", 0.0, 1.0, low_open=True).parse("x")
    assert Rule("integer", 2, optional=True).allowed() == "None or an integer >= 2"
    assert Rule("number", 0.0, 0.5, low_open=True).allowed() == "a number in (0, 0.5]"


def test_a_sweep_config_checks_each_tasks_settings_when_it_is_read() -> None:
    from cloth_eval import sweep

    config = {"name": "t", "tasks": ["ClothFold-v0", "ClothPlace-v0"], "seeds": "2000", "conditions": [{}],
              "methods": [{"method": "how", "params": {"stall_speed": {"ClothFold-v0": 1.0, "ClothPlace-v0": 0.0}}}]}
    with pytest.raises(ValueError, match=r"config methods\[0\].params \(ClothPlace-v0\): stall_speed must be a "
                                         r"number in \(0, 1\], got 0"):
        sweep.parse_config(config)
    config["methods"][0]["params"] = {"stall_speed": {"ClothFold-v0": 1.0, "ClothPlace-v0": 0.5}}
    assert sweep.parse_config(config).methods[0].on["ClothPlace-v0"].params["stall_speed"] == 0.5

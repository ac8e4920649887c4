"""The sweep's settings (cloth_eval.settings): the dictionary builds and the conditions declared once, checked
by their rules, and the config parser, scripts.build_dictionary's flags and the docs' reference derived from
them; one rule for per-task values."""

from __future__ import annotations

import argparse
import ast
import dataclasses
from pathlib import Path

import pytest

from cloth_eval import settings
from cloth_eval.settings import Condition, DictionarySettings

ROOT = Path(__file__).resolve().parents[1]
# The settings' names that nothing else in the code base uses for another meaning; the generic ones
# (seed, seeds, feature, noise, camera, material, max_steps, randomize_visuals) are also env and recorder
# arguments of cloth_envs and cloth_eval.datasets, the layers these settings drive.
DISTINCT = {"n_pairs", "n_words", "fit_frames", "local_stride", "kmeans_dims", "materials", "randomize_physics",
            "human_speed", "human_amplitude", "human_tug", "human_pause", "human_switch", "human_hand_size"}
SCANNED = sorted(p for pattern in ("cloth_eval/**/*.py", "scripts/*.py", "benchmarks/*.py")
                 for p in ROOT.glob(pattern) if p != ROOT / "cloth_eval" / "settings.py")
# benchmarks' own studies with other meanings of a name: publish's --materials (the materials tables),
# perf_dictionary's --kmeans-dims (the one value it times against the full features), camera_coverage's
# --human-speed (the person's speed of its one coverage run), foreground_iou's fit_frames (the frames of its
# colour mixture, which no dictionary uses).
ALLOWED = {("benchmarks/publish.py", "flag --materials"), ("benchmarks/perf_dictionary.py", "flag --kmeans-dims"),
           ("benchmarks/camera_coverage.py", "flag --human-speed"),
           ("benchmarks/foreground_iou.py", "parameter fit_frames")}


def _declarations(path: Path) -> list[tuple[str, str]]:
    """(path, what) for each place in ``path`` that declares one of the settings: a parameter with a default, a
    class field, a name in a tuple/list/set literal, or a ``--flag`` string."""
    found = []
    rel = str(path.relative_to(ROOT))
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            args = node.args
            with_default = args.args[len(args.args) - len(args.defaults):] + [
                a for a, d in zip(args.kwonlyargs, args.kw_defaults) if d is not None]
            found += [(rel, f"parameter {a.arg}") for a in with_default if a.arg in DISTINCT]
        elif isinstance(node, ast.ClassDef):
            found += [(rel, f"field {s.target.id}") for s in node.body
                      if isinstance(s, ast.AnnAssign) and isinstance(s.target, ast.Name) and s.target.id in DISTINCT]
        elif isinstance(node, (ast.Tuple, ast.List, ast.Set)):
            found += [(rel, f"listed {e.value!r}") for e in node.elts
                      if isinstance(e, ast.Constant) and e.value in DISTINCT]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value.startswith("--"):
            if node.value[2:].replace("-", "_") in DISTINCT:
                found.append((rel, f"flag {node.value}"))
    return found


def test_a_sweep_setting_is_declared_only_in_cloth_eval_settings() -> None:
    assert {ROOT / "cloth_eval" / "sweep" / "config.py", ROOT / "scripts" / "build_dictionary.py"} <= set(SCANNED)
    names = {f.name for cls in (DictionarySettings, Condition) for f in settings.declarations(cls)}
    assert DISTINCT <= names
    found = [d for path in SCANNED for d in _declarations(path) if d not in ALLOWED]
    assert not found, "sweep settings declared outside cloth_eval/settings.py:\n" + "\n".join(map(str, found))


def test_the_scan_finds_each_kind_of_second_declaration(tmp_path: Path) -> None:
    global ROOT
    bad = tmp_path / "bad.py"
    bad.write_text('KEYS = ("seeds", "n_words")\n'
                   "def build(trajs, n_pairs=5000):\n    pass\n"
                   "class Cond:\n    human_speed: float = 1.0\n"
                   "FLAG = '--kmeans-dims'\n")
    root, ROOT = ROOT, tmp_path
    try:
        kinds = {what.split()[0] for _, what in _declarations(bad)}
    finally:
        ROOT = root
    assert kinds == {"listed", "parameter", "field", "flag"}


def test_every_setting_has_a_meaning_and_a_rule_that_refuses_a_bad_value() -> None:
    bad = {"seeds": "2000-2001", "max_steps": 0, "noise": -1.0, "materials": ["rubber"], "randomize_visuals": "yes",
           "camera": "side", "env": {"goal_mode": "set"},
           "feature": "nonsense", "n_pairs": 0, "n_words": 2.5, "seed": -1, "fit_frames": 0,
           "pairs": "last", "local_stride": 0, "kmeans_dims": 0, "material": "rubber", "randomize_physics": 1,
           "human_speed": 0.0, "human_amplitude": -1.0, "human_tug": "x", "human_pause": 1.5, "human_switch": -0.1,
           "human_hand_size": 0.0}
    fit = {"trials": 0, "timeout_min": -1.0, "seed": -1, "validation_seeds": "2000", "batch": 0,
           "dictionary_seeds": [0], "held_out": "500", "max_steps": 0, "startup_trials": 0}
    backend = {"backend": "slurm", "workers": -1, "ray_address": ""}
    for cls, values in ((settings.FitSettings, fit), (settings.BackendSettings, backend)):
        for f in settings.declarations(cls):
            assert f.metadata["meaning"] and f.metadata["rule"].allowed
            with pytest.raises((TypeError, ValueError), match=f.name):
                cls(**{f.name: values[f.name]})
        assert set(values) == {f.name for f in settings.declarations(cls)}
    for cls in (DictionarySettings, Condition):
        for f in settings.declarations(cls):
            assert f.metadata["meaning"] and f.metadata["rule"].allowed
            with pytest.raises((TypeError, ValueError), match=f.name):
                cls(**{f.name: bad[f.name]})
    assert set(bad) == {f.name for cls in (DictionarySettings, Condition) for f in settings.declarations(cls)}


def test_the_rules_give_the_canonical_types() -> None:
    s = DictionarySettings(seeds="0-3", materials=["towel"], n_words=64.0)
    assert s.seeds == (0, 1, 2, 3) and s.materials == ("towel",) and s.n_words == 64 and type(s.n_words) is int
    assert DictionarySettings(**dataclasses.asdict(s)) == s  # a worker's payload rebuilds the same settings
    c = Condition(human_speed=2, randomize_visuals=True)
    assert c.human_speed == 2.0 and c.env_kwargs() == {"randomize_visuals": True, "human_speed": 2.0}
    assert not c.applies_to("ClothFold-v0") and c.applies_to("ClothHumanFold-v0")


def test_build_dictionary_flags_are_the_build_settings() -> None:
    from scripts import build_dictionary

    parser = argparse.ArgumentParser()
    settings.add_arguments(DictionarySettings, parser, stage="build")
    flags = {a.dest for a in parser._actions if a.dest != "help"}
    assert flags == {f.name for f in settings.declarations(DictionarySettings) if f.metadata["stage"] == "build"}
    args = parser.parse_args(["--n-words", "64", "--kmeans-dims", "none", "--pairs", "next"])
    assert settings.from_arguments(DictionarySettings, args, stage="build") == DictionarySettings(n_words=64,
                                                                                                  pairs="next")
    with pytest.raises(ValueError, match="pairs must be one of"):
        settings.from_arguments(DictionarySettings, parser.parse_args(["--pairs", "last"]), stage="build")
    text = build_dictionary.__doc__ + "".join(a.help or "" for a in parser._actions)
    assert "DictionarySettings" in text and "words of the dictionary" in text


def test_the_reference_lists_every_setting_and_the_docs_hold_it() -> None:
    for cls in (DictionarySettings, Condition):
        table = settings.reference_table(cls)
        assert all(f"`{f.name}`" in table for f in settings.declarations(cls))
    import importlib.util

    spec = importlib.util.spec_from_file_location("settings_reference", ROOT / "docs/hooks/settings_reference.py")
    hook = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hook)
    page = hook.settings_reference_markdown()
    assert settings.reference_table(DictionarySettings) in page and settings.reference_table(Condition) in page


@pytest.mark.parametrize("value, per", [({"ClothFold-v0": 1, "default": 2}, True), ({"default": 1}, True),
                                        ({"n_word": 64}, False), ({}, False), (3, False),
                                        ({"ClothFold-v0": 1, "n_words": 2}, False)])
def test_one_rule_decides_a_per_task_value(value, per) -> None:
    assert settings.is_per_task(value) is per
    if per:
        assert settings.per_task(value, "ClothPlace-v0") == value["default"] if "default" in value else True
    else:
        assert settings.per_task(value, "ClothFold-v0") == value


def test_a_condition_takes_a_custom_material_as_gym_make_does() -> None:
    import gymnasium as gym

    from cloth_eval import sweep
    from cloth_envs import Material

    config = sweep.parse_config({"tasks": ["ClothFold-v0"], "seeds": "2000", "methods": ["zero"],
                                 "conditions": [{"name": "soft", "material": {"young": 3e4, "thickness": 0.002}}]})
    material = config.conditions[0].env_kwargs()["material"]
    assert material == Material(young=3e4, thickness=0.002).as_dict()
    env = gym.make("ClothFold-v0", material=material)
    try:
        env.reset(seed=0)
        assert env.unwrapped.sim.material == Material(young=3e4, thickness=0.002)
    finally:
        env.close()
    for bad, message in (({"yung": 3e4}, "did you mean 'young'"), ({"young": -1.0}, "Material.young must be > 0"),
                         ({"thickness": 0.002}, "needs 'young'")):
        with pytest.raises(ValueError, match=message):
            sweep.parse_config({"tasks": ["ClothFold-v0"], "seeds": "2000", "methods": ["zero"],
                                "conditions": [{"material": bad}]})

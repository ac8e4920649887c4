"""Adding a task, as docs/add_task.md does: a diagonal fold defined here, registered with the one
call (the page's own block) under a test-only id and removed again afterwards, then the page's
blocks run on it: both env checkers, the scripted expert, a sweep of the expert and the dictionary
servo, a recipe entry, the RL hyperparameters' default, a smoke training and the training command;
and in other processes the page's task module of one's own, made by "module:Id" and swept by
spawned workers."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import yaml

import cloth_envs
from cloth_envs.goals import Goal, fold_part
from cloth_envs.tasks.fold import INTERMEDIATE_TOLERANCE, OVER_HEIGHT, OVERSHOOT, ClothFoldEnv

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "add_task.md"
PAGE_ID = "ClothDiagonalFold-v0"
TEST_ID = "ClothDiagonalFoldTest-v0"
PAGE_ENTRY_POINT = "cloth_envs.tasks.diagonal_fold:ClothDiagonalFoldEnv"


# The page's cloth_envs/tasks/diagonal_fold.py from its constants on (test_the_page_shows_this_task).
LIFT = 0.05  # m: the expert carries the corner this much higher than the upright goal


def diagonal_pairs(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(moving, fixed): the flat mesh's vertices with x + y > 0 and their mirror partners across
    the diagonal x + y = 0, which maps (x, y) to (-y, -x)."""
    moving = np.flatnonzero(vertices[:, 0] + vertices[:, 1] > 1e-9)
    mirrored = -vertices[moving, ::-1]
    fixed = np.linalg.norm(mirrored[:, None] - vertices[None], axis=-1).argmin(axis=1)
    return moving, fixed


class ClothDiagonalFoldEnv(ClothFoldEnv):
    """Fold a cloth lying flat on the table corner to corner, into a triangle.

    As :class:`~cloth_envs.tasks.fold.ClothFoldEnv` (action, observation, reward, keywords), but one
    robot gripper holds the corner ``corner_pp`` and the other the opposite corner ``corner_mm``;
    the goal is the held corner's half laid across the diagonal onto the other half. Metric: the
    fold distance of the pairs mirrored across that diagonal (``info["fold_distance"]``,
    ``"pair_distance"``, ``"fixed_drift"``); success: ``fold_distance < success_threshold``.
    ``goal_mode="sequence"`` puts the half ``lifted`` (turned 45 degrees about the diagonal) and
    ``upright`` (90 degrees) before the fold.

    Version history:

    - v0: first release.
    """

    held = ("corner_pp", "corner_mm")  # gripper 0 carries corner_pp onto corner_mm, which gripper 1 holds down

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._moving, self._fixed = diagonal_pairs(self.sim.mesh.vertices)

    def _make_goals(self, mode: str) -> list[Goal]:
        final = self._folded(1.0, "folded", self.success_threshold)
        if mode == "single":
            return [final]
        return [self._folded(0.25, "lifted", INTERMEDIATE_TOLERANCE),
                self._folded(0.5, "upright", INTERMEDIATE_TOLERANCE), final]

    def _folded(self, fraction: float, name: str, tolerance: float) -> Goal:
        """The moving half turned ``fraction`` of the way (1: laid over) about the diagonal."""
        flat, keys = self._flat, self.sim.mesh.keypoints
        crease = flat[keys["corner_mp"]] - flat[keys["corner_pm"]]
        particles = fold_part(flat, self._moving, flat.mean(axis=0), crease, fraction,
                              layer=2 * self.sim.config.vertex_radius)
        return Goal(name, particles, particles[[keys[k] for k in self.held]], tolerance=tolerance,
                    at_rest=fraction >= 1.0)

    def expert_waypoints(self) -> list[np.ndarray]:
        """The carried corner through the ``lifted`` and (``LIFT`` higher) ``upright`` goals' r*,
        ``OVERSHOOT`` past the far corner at ``OVER_HEIGHT``, then onto it; the other gripper stays."""
        start = self.robot_gripper_positions()
        lifted, upright, folded = (self._folded(f, "", 0.0).robot_grippers.copy() for f in (0.25, 0.5, 1.0))
        upright[0, 2] += LIFT
        over = folded.copy()
        over[0] += OVERSHOOT * (folded[0] - start[0]) / np.linalg.norm(folded[0] - start[0])
        over[0, 2] = OVER_HEIGHT
        folded[0, 2] += 0.004
        return [lifted, upright, over, folded]


# ----------------------------------------------------------------------------- the page's blocks
def block(lang: str, first_line: str) -> str:
    """The one ``lang`` code block of the page (indented ones too) whose first line starts with
    ``first_line`` (each block's first line is a comment that names it)."""
    found = []
    for indent, code in re.findall(rf"^( *)```{lang}\n(.*?)^\1```", PAGE.read_text(), re.MULTILINE | re.DOTALL):
        code = "".join(line[len(indent):] + "\n" for line in code.splitlines())
        if code.startswith(first_line):
            found.append(code)
    assert len(found) == 1, f"{PAGE.name}: {len(found)} {lang} blocks start with {first_line!r}"
    return found[0]


def for_test(code: str) -> str:
    """The page's code on this module's class under the test-only id."""
    return code.replace(PAGE_ENTRY_POINT, f"{__name__}:ClothDiagonalFoldEnv").replace(PAGE_ID, TEST_ID)


def commands(prefix: str) -> list[list[str]]:
    """The arguments after ``prefix`` of the page's bash lines that start with it (comments cut)."""
    import shlex

    lines = [line.split("#", 1)[0] for code in re.findall(r"^```bash\n(.*?)^```", PAGE.read_text(),
                                                        re.MULTILINE | re.DOTALL) for line in code.splitlines()]
    return [shlex.split(for_test(line))[len(prefix.split()):] for line in lines if line.startswith(prefix)]


def run(code: str) -> dict[str, Any]:
    namespace: dict[str, Any] = {"__name__": "add_task_page"}
    exec(compile(code, str(PAGE), "exec"), namespace)
    return namespace


@pytest.fixture(scope="module")
def task() -> cloth_envs.TaskSpec:
    """The page's registration call, on this module's class under the test-only id; afterwards the
    task is gone from TASKS and Gymnasium's registry (other test modules loop over every task)."""
    before = dict(cloth_envs.TASKS)
    try:
        run("from cloth_envs import TaskSpec, register_task\n" + for_test(block("python", "# cloth_envs/registry.py")))
        yield cloth_envs.TASKS[TEST_ID]
    finally:
        if TEST_ID in cloth_envs.TASKS:
            cloth_envs.unregister_task(TEST_ID)
        gym.registry.pop(TEST_ID, None)
    assert cloth_envs.TASKS == before and TEST_ID not in gym.registry


# ----------------------------------------------------------------------------- the task and its registration
def test_the_page_shows_this_task() -> None:
    module = block("python", "# cloth_envs/tasks/diagonal_fold.py")
    source = Path(__file__).read_text()
    assert module[module.index("\nLIFT = ") + 1:] in source
    assert all(line in source.splitlines() for line in module.splitlines() if line.startswith(("import ", "from ")))


def test_one_call_registers_the_task(task: cloth_envs.TaskSpec) -> None:
    assert task.entry_point == f"{__name__}:ClothDiagonalFoldEnv"
    assert cloth_envs.task_ids()[-1] == TEST_ID and TEST_ID in cloth_envs.task_ids("robot")
    spec = gym.spec(TEST_ID)
    assert spec.max_episode_steps == 60 and spec.vector_entry_point == f"cloth_envs.vector:make_{TEST_ID}"
    assert cloth_envs.register_task(task, ClothDiagonalFoldEnv) is task  # the same spec again: nothing happens
    assert list(cloth_envs.TASKS).count(TEST_ID) == 1
    with pytest.raises(ValueError, match=rf"'{TEST_ID}'.*max_episode_steps \(60 registered, 61 given\)"):
        cloth_envs.register_task(dataclasses.replace(task, max_episode_steps=61))
    assert cloth_envs.TASKS[TEST_ID] is task and gym.spec(TEST_ID).max_episode_steps == 60
    with pytest.raises(ValueError, match="class given is .*ClothFoldEnv"):
        cloth_envs.register_task(task, ClothFoldEnv)
    other = dataclasses.replace(task, env_id="ClothDiagonalFoldTest-v1")
    for bad, match, cls in [
        (dataclasses.replace(other, goal_mode="set"), "goal_mode must be one of", None),
        (dataclasses.replace(other, goal_modes=("single", "cut")), "goal_modes", None),
        (dataclasses.replace(other, goal_modes=("single", "set")), "not all offered by ClothDiagonalFoldEnv",
         ClothDiagonalFoldEnv),
        (dataclasses.replace(other, env_id="ClothDiagonalFoldTest"), "Name-v<k>", None),
        (dataclasses.replace(other, entry_point="ClothDiagonalFoldEnv"), "module:Class", None),
        (dataclasses.replace(other, max_episode_steps=0), "max_episode_steps", None),
        (dataclasses.replace(other, env_id="CartPole-v1"), "Gymnasium's registry holds that id", None),
    ]:
        with pytest.raises(ValueError, match=match):
            cloth_envs.register_task(bad, cls)
    with pytest.raises(TypeError, match="tuple of strings"):
        cloth_envs.register_task(dataclasses.replace(other, metric_keys="fold_distance"))
    assert "ClothDiagonalFoldTest-v1" not in cloth_envs.TASKS and "ClothDiagonalFoldTest-v1" not in gym.registry
    with pytest.raises(ValueError, match="ClothNoSuchTask-v0' is not registered"):
        cloth_envs.unregister_task("ClothNoSuchTask-v0")


def test_the_six_tasks_are_registered_by_the_same_call_and_agree_with_their_classes() -> None:
    import importlib

    for spec in list(cloth_envs.TASKS.values()):
        module, _, name = spec.entry_point.partition(":")
        assert cloth_envs.register_task(spec, getattr(importlib.import_module(module), name)) is spec
        assert gym.spec(spec.env_id).entry_point == spec.entry_point


def test_the_docs_task_reference_takes_it(task: cloth_envs.TaskSpec) -> None:
    import importlib.util

    hook = importlib.util.spec_from_file_location("add_task_env_reference", ROOT / "docs/hooks/env_reference.py")
    env_reference = importlib.util.module_from_spec(hook)
    sys.modules[hook.name] = env_reference
    try:
        hook.loader.exec_module(env_reference)
        keywords, problems = env_reference.task_keywords(ClothDiagonalFoldEnv)
        assert problems == [] and "success_threshold" in {k.name for k in keywords}
        assert f"## {TEST_ID}" in env_reference.task_reference_markdown()
    finally:
        del sys.modules[hook.name]
    history = ClothDiagonalFoldEnv.__doc__[ClothDiagonalFoldEnv.__doc__.index("Version history"):]
    assert re.search(r"\bv0\b", history)  # tests/test_task_versions.py's rule, were it in registry.py


# ----------------------------------------------------------------------------- checkers and the expert
def test_the_env_checkers_pass(task: cloth_envs.TaskSpec) -> None:
    run(for_test(block("python", "# the Gymnasium and SB3 env checkers")))


def test_the_scripted_expert_folds_it(task: cloth_envs.TaskSpec, capsys: pytest.CaptureFixture) -> None:
    page = run(for_test(block("python", "# one episode of the scripted expert")))
    info = page["info"]
    assert info["is_success"] and 0.03 < info["fold_distance"] < 0.04 and info["goals_remaining"] == 0
    assert capsys.readouterr().out == f"fold distance {info['fold_distance']:.3f} m, success True\n"


# ----------------------------------------------------------------------------- a sweep and a recipe entry
def _config() -> dict[str, Any]:
    return yaml.safe_load(for_test(block("yaml", "# diagonal_fold.yml")))


def test_a_sweep_plans_and_runs_the_expert_and_the_servo(task: cloth_envs.TaskSpec, tmp_path: Path) -> None:
    from cloth_eval import sweep

    config = sweep.parse_config(_config())
    plan = sweep.make_plan(config, tmp_path / "plan")
    assert config.tasks == (TEST_ID,) and config.method_labels == ["expert", "zero", "how"]
    assert [c.label for c in plan.cells] == ["expert", "zero", "how"] and plan.rows_expected == 60
    assert plan.cells[2].dictionary is not None  # how: a dictionary built from the task's expert
    # Run the same entries small: one seed of 3 steps, a tiny dictionary; in this process (workers=0),
    # since spawned workers would not have the task that this test registers.
    tiny = {**_config(), "seeds": [2000], "max_steps": 3, "report": {"bootstrap_reps": 100},
            "dictionary": {"seeds": [0, 1], "max_steps": 6, "n_pairs": 40, "n_words": 8, "fit_frames": 6}}
    res = sweep.run_sweep(sweep.parse_config(tiny), tmp_path / "run", workers=0, progress=False,
                          log=lambda m: None)
    assert res.complete and not res.failures
    assert sorted((r["method"], r["task"], r["steps"]) for r in res.rows) == [
        ("expert", TEST_ID, 3), ("how", TEST_ID, 3), ("zero", TEST_ID, 3)]
    assert len(list((tmp_path / "run" / "cache" / "dictionaries").glob(f"{TEST_ID}-*.npz"))) == 1


def test_the_sweep_command_validates_the_config(task: cloth_envs.TaskSpec, tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture) -> None:
    # The page's run line would start spawned workers, which do not have this test's task: only the
    # dry run runs here (test_a_task_module_of_ones_own_in_other_processes runs spawned workers).
    from benchmarks import sweep as command

    monkeypatch.chdir(tmp_path)
    Path("diagonal_fold.yml").write_text(for_test(block("yaml", "# diagonal_fold.yml")))
    argv = [a for a in commands("python -m benchmarks.sweep") if "--dry-run" in a]
    assert argv == [["diagonal_fold.yml", "--dry-run"]]
    assert command.main(argv[0]) == 0
    assert "60 episodes" in capsys.readouterr().out
    assert commands("python -m benchmarks.sweep")[1] == ["diagonal_fold.yml"]


def test_a_recipe_entry_names_the_servo(task: cloth_envs.TaskSpec, monkeypatch: pytest.MonkeyPatch) -> None:
    from cloth_eval import recipes, sweep

    data = _config()
    with pytest.raises(ValueError, match=f"recipe 'best' has no configuration for {TEST_ID}"):
        sweep.parse_config({**data, "methods": [{"recipe": "best"}]})
    code = block("python", "# an entry of RECIPES")
    entry = eval("{" + for_test(code.split("\n", 1)[1]) + "}", {"Recipe": recipes.Recipe})
    monkeypatch.setitem(recipes.RECIPES["paper"], TEST_ID, entry[TEST_ID])
    how = next(m for m in data["methods"] if m["method"] == "how")
    by_recipe = sweep.parse_config({**data, "methods": [{"recipe": "paper", "name": "how"}]})
    assert by_recipe.methods == sweep.parse_config({**data, "methods": [how]}).methods


# ----------------------------------------------------------------------------- RL
def test_the_rl_hyperparameters_default(task: cloth_envs.TaskSpec, tmp_path: Path) -> None:
    from cloth_eval import rl

    for algo in ("ppo", "sac"):
        table = yaml.safe_load(rl.hyperparams_path(algo).read_text())
        assert TEST_ID not in table and rl.load_hyperparams(algo, TEST_ID) == table["default"]
        six = [t for t in cloth_envs.task_ids() if t != TEST_ID]
        assert all(rl.load_hyperparams(algo, t) == table[t] for t in six)  # their own keys, as rl_zoo3 reads them
    without = tmp_path / "ppo.yml"
    without.write_text(yaml.safe_dump({"ClothFold-v0": table["ClothFold-v0"]}))
    with pytest.raises(ValueError, match=f"no entry for '{TEST_ID}' and no 'default' entry"):
        rl.load_hyperparams("ppo", TEST_ID, without)


def test_the_smoke_training_runs(task: cloth_envs.TaskSpec, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                 capsys: pytest.CaptureFixture) -> None:
    monkeypatch.chdir(tmp_path)
    run(for_test(block("python", "# the RL hyperparameters and a short smoke run")))
    assert capsys.readouterr().out.startswith("300000 {'obs_mode': 'rgb', 'image_size': 64}")
    folder = tmp_path / "outputs" / "rl" / "ppo" / TEST_ID / "smoke"
    assert (folder / "final_model.zip").is_file() and (folder / "eval.csv").is_file()


def test_the_training_commands(task: cloth_envs.TaskSpec, monkeypatch: pytest.MonkeyPatch) -> None:
    from scripts import train_rl

    class Started(Exception):
        pass

    calls = []

    def train(algo: str, env_id: str, out: Any, **kwargs: Any) -> None:
        calls.append((algo, env_id, Path(out), kwargs["seed"]))
        raise Started

    monkeypatch.setattr(sys.modules[train_rl.main.__module__], "train", train)  # where the command line is
    argvs = commands("python -m scripts.train_rl")
    assert len(argvs) == 2
    for argv in argvs:
        with pytest.raises(Started):
            train_rl.main(argv)
    assert calls == [(algo, TEST_ID, Path("outputs/rl") / algo / TEST_ID / "seed0", 0) for algo in ("ppo", "sac")]


# ----------------------------------------------------------------------------- a task module of one's own
def test_a_task_module_of_ones_own_in_other_processes(tmp_path: Path) -> None:
    # Fresh interpreters, the page's ids as they are: my_tasks.py (the task module and its
    # registration), its "module:Id" trained and made where my_tasks was not imported, and
    # run_sweep.py, whose spawned workers run the expert on the task.
    (tmp_path / "my_tasks.py").write_text(block("python", "# cloth_envs/tasks/diagonal_fold.py") + "\n\n"
                                          + block("python", "# my_tasks.py"))
    (tmp_path / "run_sweep.py").write_text(block("python", "# run_sweep.py"))
    (tmp_path / "tiny.yml").write_text(yaml.safe_dump({
        "name": "tiny", "tasks": [PAGE_ID], "seeds": [2000, 2001], "max_steps": 3, "methods": ["expert"],
        "report": {"bootstrap_reps": 100}}))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    # cloth_eval.rl.train on the "module:Id" first (its hyperparameters' lookup imports my_tasks), then
    # the page's block in the same process.
    smoke = ("from cloth_eval.rl import train\n"
             f"cfg = train('ppo', 'my_tasks:{PAGE_ID}', 'run', total_timesteps=64, n_envs=1, eval_seeds=[1500], "
             "eval_freq=64, overrides={'n_steps': 64, 'batch_size': 32, 'n_epochs': 1}, progress=False)\n")
    probe = ("import yaml\nfrom cloth_eval.rl import hyperparams_path\n"
             "default = yaml.safe_load(hyperparams_path('ppo').read_text())['default']\n"
             "print(cfg['env_id'], env.spec.id, hp == default)\n")
    code = block("python", "# in a process that has not imported my_tasks")
    made = subprocess.run([sys.executable, "-c", smoke + code + probe], cwd=tmp_path, env=env, capture_output=True,
                          text=True, timeout=300)
    assert made.returncode == 0, made.stderr[-3000:]
    assert made.stdout.splitlines()[-1] == f"{PAGE_ID} {PAGE_ID} True"
    assert (tmp_path / "run" / "final_model.zip").is_file()
    swept = subprocess.run([sys.executable, "run_sweep.py", "tiny.yml", "out"], cwd=tmp_path, env=env,
                           capture_output=True, text=True, timeout=300)
    assert swept.returncode == 0, swept.stderr[-3000:]
    rows = [json.loads(line) for line in (tmp_path / "out" / "rows.jsonl").read_text().splitlines()]
    assert sorted((r["task"], r["method"], r["seed"], r["steps"]) for r in rows) == [
        (PAGE_ID, "expert", 2000, 3), (PAGE_ID, "expert", 2001, 3)]

"""The recipe search (cloth_eval.fit) on a tiny space: it writes a recipe file that servo_for runs,
repeats under its seed, and a fit killed mid-trial resumes with no trial lost."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import optuna
import pytest
import yaml

from cloth_eval import fit, recipes, servo_for
from cloth_eval.fit import Dimension
from cloth_eval.settings import BackendSettings

TINY = (
    Dimension("goal_mode", "recipe", ("sequence",)),
    Dimension("demos", "dictionary", (2,)),
    Dimension("n_pairs", "dictionary", (40,)),
    Dimension("n_words", "dictionary", (8,)),
    Dimension("gain", "params", low=1.0, high=4.0, log=True),
)
SETTINGS = {"validation_seeds": "500-501", "batch": 1, "dictionary_seeds": (0, 1), "held_out": None,
            "max_steps": 4, "progress": False}


def make_tiny(module) -> None:
    """``module`` (cloth_eval.fit) searching :data:`TINY` with demonstrations of a few steps."""
    make = module.trial_recipe

    def short(values):
        r = make(values)
        return recipes.Recipe(goal_mode=r.goal_mode, camera=r.camera, params=r.params,
                              dictionary={**r.dictionary, "max_steps": 6, "fit_frames": 6})

    module.SEARCH_SPACE, module.KMEANS_DIMS, module.trial_recipe = TINY, 4, short
    module.HEARTBEAT_S, module.GRACE_S = 1, 2


@pytest.fixture
def tiny(monkeypatch):
    for name in ("SEARCH_SPACE", "KMEANS_DIMS", "trial_recipe", "HEARTBEAT_S", "GRACE_S"):
        monkeypatch.setattr(fit, name, getattr(fit, name))
    make_tiny(fit)


def test_a_fit_writes_a_recipe_that_servo_for_runs_and_repeats_under_its_seed(tiny, tmp_path):
    res = fit.fit_recipe("ClothFold-v0", trials=3, out=tmp_path / "a", cache=tmp_path / "cache",
                         backend=BackendSettings(workers=0), **SETTINGS)
    assert res.trials == 3 and res.plot.is_file()
    data = yaml.safe_load(res.recipe_file.read_text())
    assert data["format"] == recipes.RECIPE_FORMAT and len(data["provenance"]["trials"]) == 3
    assert data["tasks"]["ClothFold-v0"]["params"]["gain"] == res.recipe.params["gain"]
    assert res.score == max(t["value"] for t in data["provenance"]["trials"])
    policy, _ = servo_for("ClothFold-v0", recipe=str(res.recipe_file), cache=tmp_path / "cache")
    assert policy.servo.gain == pytest.approx(res.recipe.params["gain"])
    # the same draws under the same seed, and the same scores from two worker processes
    again = fit.fit_recipe("ClothFold-v0", trials=3, out=tmp_path / "b", cache=tmp_path / "cache",
                           backend=BackendSettings(workers=2), **SETTINGS)
    assert again.provenance["backend"]["workers"] == 2
    assert [(t["params"], t["value"]) for t in data["provenance"]["trials"]] == \
        [(t["params"], t["value"]) for t in again.provenance["trials"]]
    # a fit run on draws new trials, not its first ones again
    more = fit.fit_recipe("ClothFold-v0", trials=5, out=tmp_path / "a", cache=tmp_path / "cache",
                          backend=BackendSettings(workers=0), **SETTINGS)
    gains = [t["params"]["gain"] for t in more.provenance["trials"]]
    assert len(gains) == 5 and len(set(gains)) == 5


def test_a_fit_on_ray_scores_its_trials_as_a_local_one(tiny, tmp_path, tmp_path_factory):
    pytest.importorskip("ray", reason="the Ray backend needs ray (pip install 'cloth-servo-suite[ray]')")
    settings = {**SETTINGS, "validation_seeds": "500", "trials": 2}
    local = fit.fit_recipe("ClothFold-v0", out=tmp_path / "local", cache=tmp_path / "cache",
                           backend=BackendSettings(workers=0), **settings)
    ray = fit.fit_recipe("ClothFold-v0", out=tmp_path / "ray", cache=tmp_path / "cache",
                         backend=BackendSettings(backend="ray", workers=2),
                         ray_init={"_temp_dir": str(tmp_path_factory.mktemp("r")), "log_to_driver": False}, **settings)
    assert [(t["params"], t["value"]) for t in local.provenance["trials"]] == \
        [(t["params"], t["value"]) for t in ray.provenance["trials"]]
    with pytest.raises(ValueError, match=r"ray_address='auto' needs backend='ray'"):
        BackendSettings(ray_address="auto")


def test_every_value_of_the_search_space_is_one_its_setting_allows():
    import cloth_envs
    from cloth_envs.registry import env_keywords
    from cloth_eval.envs import make_env

    checked = 0
    for task in cloth_envs.task_ids("robot"):
        modes = cloth_envs.TASKS[task].goal_modes
        for dim in fit.SEARCH_SPACE:
            if (dim.where == "env" and dim.name not in env_keywords(task)) or (dim.when and dim.when[0] not in modes):
                continue
            for value in dim.choices or (dim.low, dim.high):
                if dim.name == "goal_mode" and value not in modes:
                    continue
                values = {"goal_mode": dim.when[0] if dim.when else modes[0], dim.name: value}
                resolved = fit.trial_recipe(values).resolve(task)  # checks the settings and build settings
                if dim.where == "env":
                    make_env(task, **resolved.env_kwargs()).close()  # the task checks its own keywords
                checked += 1
    assert checked > 3 * len(fit.SEARCH_SPACE)


def test_a_killed_fit_resumes_with_no_trial_lost(tmp_path):
    script = textwrap.dedent(f"""
        import os, sys
        sys.path.insert(0, {str(Path(__file__).parent)!r})
        from cloth_eval import fit
        from cloth_eval.settings import BackendSettings
        from test_fit import SETTINGS, make_tiny
        make_tiny(fit)
        calls, real = [0], fit._Episodes.record
        def record(self, cell, seed, row):
            calls[0] += 1
            if calls[0] == int(os.environ.get("KILL_AT", 0)):
                os._exit(9)  # killed in the middle of a trial
            return real(self, cell, seed, row)
        fit._Episodes.record = record
        fit.fit_recipe("ClothFold-v0", trials=2, out={str(tmp_path / 'fit')!r}, cache={str(tmp_path / 'cache')!r},
                       backend=BackendSettings(workers=0), **SETTINGS)
    """)
    first = subprocess.run([sys.executable, "-c", script], env={**os.environ, "KILL_AT": "6"}, capture_output=True)
    assert first.returncode == 9, first.stderr.decode()[-2000:]
    storage = f"sqlite:///{tmp_path / 'fit' / 'study.db'}"
    states = [t.state for t in optuna.load_study(study_name="fit-ClothFold-v0", storage=storage).trials]
    assert states == [optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.RUNNING]
    time.sleep(3)  # past the heartbeat's grace period: the running trial was killed
    second = subprocess.run([sys.executable, "-c", script], env=dict(os.environ), capture_output=True)
    assert second.returncode == 0, second.stderr.decode()[-2000:]
    trials = optuna.load_study(study_name="fit-ClothFold-v0", storage=storage).trials
    done = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(done) == 2 and trials[1].state == optuna.trial.TrialState.FAIL
    assert done[1].params == trials[1].params  # the killed trial ran again with its parameters


def test_a_fit_refuses_bad_conditions_before_any_trial(tmp_path):
    for conditions, message in [(({"material": "towl"},), r"conditions\[0\]\.material must be one of"),
                                ({"material": "towel"}, r"conditions must be a non-empty list"),
                                ((), r"conditions must be a non-empty list"),
                                (("towel",), r"conditions\[0\] must be a mapping")]:
        with pytest.raises(ValueError, match=message):
            fit.fit_recipe("ClothFold-v0", out=tmp_path / "fit", conditions=conditions)
    assert not (tmp_path / "fit").exists()


def test_a_fit_refuses_to_resume_a_study_of_another_search_space(tiny, tmp_path, monkeypatch):
    kw = {"out": tmp_path / "fit", "cache": tmp_path / "cache", "backend": BackendSettings(workers=0), **SETTINGS}
    fit.fit_recipe("ClothFold-v0", trials=1, **kw)
    wider = (*TINY, Dimension("camera", "recipe", ("main", "main+top")))
    monkeypatch.setattr(fit, "SEARCH_SPACE", wider)
    with pytest.raises(ValueError, match="searched another search space than today's SEARCH_SPACE"):
        fit.fit_recipe("ClothFold-v0", trials=2, **kw)


def test_the_final_approach_and_local_words_dimensions_set_the_place_recipes_settings():
    rec = fit.trial_recipe({"goal_mode": "sequence", "camera": "wide", "final_approach": "approach+pose",
                            "local_words": True})
    assert rec.params == {**fit.APPROACH, **fit.POSE, **fit.LOCAL[1]} and rec.dictionary["local_stride"] == 3
    rec.resolve("ClothPlace-v0")  # the settings' rules and the pose words' need of an approach hold
    joined = fit.trial_recipe({"goal_mode": "sequence", "camera": "wide+top", "final_approach": "approach+pose",
                               "local_words": False})
    assert joined.params == fit.APPROACH and "local_stride" not in joined.dictionary  # pose words: one camera only
    assert fit.trial_recipe({"goal_mode": "sequence", "final_approach": "off"}).params == {}

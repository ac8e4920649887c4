"""Named servo recipes (cloth_eval.recipes), the sweep's {recipe: ...} entries and servo_for."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml

import cloth_envs
from cloth_eval import evaluate, recipes, servo_for, sweep
from cloth_eval.envs import make_env
from cloth_eval.policies import POLICIES, make_policy

ROOT = Path(__file__).resolve().parents[1]
LEAD_ROW = "how-sequence-chosen-dict0"  # benchmarks/configs/servo.yml's lead row, dictionary seed 0


def _cells(config: dict, out: Path) -> dict[tuple[str, str], sweep.Cell]:
    plan = sweep.make_plan(sweep.parse_config(config), out)
    return {(c.task, c.label): c for c in plan.cells if c.condition == "default"}


def test_every_recipe_names_registered_tasks_and_methods_and_known_settings():
    for name, by_task in recipes.RECIPES.items():
        for task, r in by_task.items():
            assert task in cloth_envs.TASKS, (name, task)
            assert r.method in POLICIES and set(r.params) <= set(POLICIES[r.method].params), (name, task)
            assert r.goal_mode is None or r.goal_mode in cloth_envs.TASKS[task].goal_modes


def test_the_best_recipe_is_the_lead_row_of_the_servo_profile(tmp_path):
    profile = yaml.safe_load((ROOT / "benchmarks" / "configs" / "servo.yml").read_text())
    tasks = sorted(set(recipes.RECIPES["best"]) & set(profile["tasks"]))
    assert tasks == sorted(cloth_envs.task_ids("robot"))
    lead = _cells({**profile, "tasks": tasks}, tmp_path)
    best = _cells({**profile, "tasks": tasks, "methods": [{"recipe": "best"}], "report": {}}, tmp_path)
    for task in tasks:
        a, b = lead[(task, LEAD_ROW)], best[(task, "best")]
        assert b.dictionary.key == a.dictionary.key, task  # the same demonstrations and dictionary
        assert b.job["env_kwargs"] == a.job["env_kwargs"] and b.job["goal_mode"] == a.job["goal_mode"], task
        # the same settings, where the lead row spells out a default the recipe leaves out
        defaults = {"hold_converged": False}
        lead_params = {k: v for k, v in a.job["params"].items() if defaults.get(k, object()) != v}
        assert b.job["params"] == lead_params, task


def test_the_shirt_recipe_is_the_full_profiles_servo(tmp_path):
    profile = yaml.safe_load((ROOT / "benchmarks" / "configs" / "full.yml").read_text())
    task = "ClothHumanShirt-v0"
    full = _cells({**profile, "tasks": [task]}, tmp_path)[(task, "how")]
    best = _cells({**profile, "tasks": [task], "methods": [{"recipe": "best"}]}, tmp_path)[(task, "best")]
    assert best.dictionary.key == full.dictionary.key
    assert best.job["params"] == full.job["params"] and best.job["goal_mode"] == full.job["goal_mode"] == "sequence"


def test_a_recipe_entry_expands_per_task_and_refuses_what_it_does_not_have(tmp_path):
    cells = _cells({"tasks": ["ClothFold-v0", "ClothPlace-v0"], "seeds": "2000",
                    "methods": [{"recipe": "paper", "name": "paper-servo"}]}, tmp_path)
    fold, place = cells[("ClothFold-v0", "paper-servo")], cells[("ClothPlace-v0", "paper-servo")]
    assert fold.job["params"]["gain"] == 2.0 and place.job["params"]["gain"] == 0.5
    assert fold.job["goal_mode"] == place.job["goal_mode"] == "single"
    assert fold.dictionary.settings.n_words == 300 and fold.dictionary.settings.pairs == "random"
    with pytest.raises(ValueError, match=r"methods\[0\]\.recipe: recipe 'paper' has no configuration for "
                                         r"ClothHumanFold-v0"):
        sweep.parse_config({"tasks": ["ClothHumanFold-v0"], "seeds": "2000", "methods": [{"recipe": "paper"}]})
    with pytest.raises(ValueError,
                       match=r"recipe must be one of \['best', 'paper'\] or a recipe file \(\.yml\), got 'fastest'"):
        sweep.parse_config({"tasks": ["ClothFold-v0"], "seeds": "2000", "methods": [{"recipe": "fastest"}]})
    with pytest.raises(ValueError, match=r"methods\[0\]: unknown key 'env' \(allowed: \['recipe'"):
        sweep.parse_config({"tasks": ["ClothFold-v0"], "seeds": "2000",
                            "methods": [{"recipe": "best", "env": {"camera": "top"}}]})


def test_a_recipe_resolves_on_a_task_to_what_servo_for_and_a_sweep_cell_run(tmp_path):
    from how_policy.settings import HowSettings

    from cloth_eval.settings import DictionarySettings

    own = recipes.recipe("best", "ClothPlace-v0")
    r = own.resolve("cloth_envs:ClothPlace-v0")
    assert (r.task, r.method, r.goal_mode, r.camera) == ("ClothPlace-v0", "how", own.goal_mode, own.camera)
    assert isinstance(r.dictionary, DictionarySettings) and r.dictionary.camera == own.camera
    typed = r.servo_settings()
    assert isinstance(typed, HowSettings) and typed.values()["gain"] == own.params["gain"]
    job = r.dictionary_job(tmp_path)
    params = r.policy_params(job.path)
    cell = _cells({"tasks": ["ClothPlace-v0"], "seeds": "2000", "methods": [{"recipe": "best"}]},
                  tmp_path)[("ClothPlace-v0", "best")]
    assert cell.dictionary.key == job.key and cell.job["params"] == params
    assert cell.job["env_kwargs"] == r.env_kwargs(params) and cell.job["goal_mode"] == r.goal_mode
    # a variant: its env arguments in the servo's env and its demonstrations, a condition's keys apart
    towel = own.resolve("ClothPlace-v0", cloth_size=0.3, material="towel", camera="wide", params={"gain": 2.0})
    assert towel.env == {**own.env, "cloth_size": 0.3} and towel.condition.material == "towel"
    assert towel.dictionary.env == {"cloth_size": 0.3, "material": "towel"} and towel.dictionary.camera == "wide"
    assert towel.params["gain"] == 2.0 and towel.dictionary_job(tmp_path).key != job.key
    assert towel.env_kwargs()["material"] == "towel" and towel.env_kwargs()["camera"] == "wide"
    meet = recipes.recipe("best", "ClothHumanFold-v0").resolve("ClothHumanFold-v0")
    assert meet.dictionary is None and meet.dictionary_job(tmp_path) is None and meet.policy_params() == {}
    assert type(meet.servo_settings()).__name__ == "MeetingSettings"
    for call, message in [(lambda: r.policy_params(), r"needs its dictionary file"),
                          (lambda: own.resolve("ClothPlace-v0", camera="side"), r"camera.*'side'"),
                          (lambda: own.resolve("ClothPlace-v0", params={"gian": 1.0}), r"gian"),
                          (lambda: own.resolve("ClothPlace-v0", dictionary={"n_word": 8}), r"did you mean 'n_words'"),
                          (lambda: recipes.recipe("best", "ClothHumanFold-v0").resolve(
                              "ClothHumanFold-v0", dictionary={"n_words": 8}), r"only the methods"),
                          (lambda: own.resolve("ClothPlace-v0", obs_mode="rgb"), r"may not set \['obs_mode'\]")]:
        with pytest.raises(ValueError, match=message):
            call()


def test_a_recipe_entry_over_tasks_of_different_methods_runs_each_tasks_own(tmp_path):
    data = {"tasks": ["ClothHumanFold-v0", "ClothFold-v0", "ClothHumanStretch-v0"], "seeds": "2000",
            "methods": [{"recipe": "best"}, {"method": "expert"}]}
    config = sweep.parse_config(data)
    parts = [m for m in config.methods if m.label == "best"]
    assert sorted((m.method, tuple(m.on)) for m in parts) == [("how", ("ClothFold-v0", "ClothHumanStretch-v0")),
                                                         ("meet", ("ClothHumanFold-v0",))]
    cells = _cells(data, tmp_path)
    assert {(t, c.method) for (t, label), c in cells.items() if label == "best"} == {
        ("ClothHumanFold-v0", "meet"), ("ClothFold-v0", "how"), ("ClothHumanStretch-v0", "how")}
    alone = _cells({**data, "tasks": ["ClothFold-v0"]}, tmp_path)  # the same cell as in a one-task sweep
    assert alone[("ClothFold-v0", "best")].config_hash == cells[("ClothFold-v0", "best")].config_hash
    assert "x 2 method(s) x" in sweep.make_plan(config, tmp_path).describe()
    with pytest.raises(ValueError, match="labels must be unique"):
        sweep.parse_config({**data, "methods": [{"recipe": "best"}, {"method": "expert", "name": "best"}]})


def test_the_human_fold_recipe_is_the_hand_meeting_servo_without_a_dictionary(tmp_path):
    cell = _cells({"tasks": ["ClothHumanFold-v0"], "seeds": "2000", "methods": [{"recipe": "best"}]},
                  tmp_path)[("ClothHumanFold-v0", "best")]
    assert cell.job["method"] == "meet" and cell.dictionary is None
    assert cell.job["env_kwargs"]["cameras"] == ("main", "top") and cell.job["env_kwargs"]["obs_mode"] == "rgb"
    with pytest.raises(ValueError, match=r"only the methods \['how', 'interaction', 'broyden'\] build a "
                                         r"dictionary, not 'meet'"):
        sweep.parse_config({"tasks": ["ClothHumanFold-v0"], "seeds": "2000",
                            "methods": [{"recipe": "best", "dictionary": {"n_words": 50}}]})


def test_a_recipe_entry_replaces_build_settings_of_its_dictionaries(tmp_path):
    materials = ["stretchable", "towel"]
    cells = _cells({"tasks": ["ClothFold-v0", "ClothPlace-v0"], "seeds": "2000",
                    "methods": [{"recipe": "best"},
                                {"recipe": "best", "name": "mixed", "dictionary": {"materials": materials}}]}, tmp_path)
    for task in ("ClothFold-v0", "ClothPlace-v0"):
        best, mixed = cells[(task, "best")], cells[(task, "mixed")]
        assert best.dictionary.settings.materials == () and mixed.dictionary.settings.materials == tuple(materials)
        # everything else of the recipe's construction, and the servo, stay the recipe's
        assert replace(mixed.dictionary.settings, materials=()) == best.dictionary.settings
        assert mixed.dictionary.key != best.dictionary.key
        assert mixed.job["params"] == {**best.job["params"], "dictionary": mixed.job["params"]["dictionary"]}
    with pytest.raises(ValueError, match=r"methods\[0\]\.recipe: dictionary must be a mapping of build settings"):
        sweep.parse_config({"tasks": ["ClothFold-v0"], "seeds": "2000",
                            "methods": [{"recipe": "best", "dictionary": ["towel"]}]})
    with pytest.raises(ValueError, match=r"materia"):
        sweep.parse_config({"tasks": ["ClothFold-v0"], "seeds": "2000",
                            "methods": [{"recipe": "best", "dictionary": {"materia": ["towel"]}}]})


def test_a_recipe_entry_replaces_servo_settings_and_keeps_the_others(tmp_path):
    cells = _cells({"tasks": ["ClothFlatten-v0", "ClothPlace-v0"], "seeds": "2000",
                    "methods": [{"recipe": "best"},
                                {"recipe": "best", "name": "drop", "params": {"stall_drop": 0.3,
                                                                             "gain": {"ClothPlace-v0": 2.0}}}]},
                   tmp_path)
    for task in ("ClothFlatten-v0", "ClothPlace-v0"):
        best, drop = cells[(task, "best")], cells[(task, "drop")]
        assert drop.job["params"]["stall_drop"] == 0.3
        assert drop.dictionary.key == best.dictionary.key  # the same dictionary
        assert drop.config_hash != best.config_hash
    assert cells[("ClothPlace-v0", "drop")].job["params"]["gain"] == 2.0
    assert cells[("ClothFlatten-v0", "drop")].job["params"]["gain"] == cells[("ClothFlatten-v0", "best")].job[
        "params"]["gain"] == recipes.recipe("best", "ClothFlatten-v0").params["gain"]
    place = cells[("ClothPlace-v0", "drop")].job["params"]
    assert place["approach_error"] == recipes.recipe("best", "ClothPlace-v0").params["approach_error"]
    with pytest.raises(ValueError, match=r"methods\[0\]\.recipe: params must be a mapping"):
        sweep.parse_config({"tasks": ["ClothFold-v0"], "seeds": "2000",
                            "methods": [{"recipe": "best", "params": [0.3]}]})
    with pytest.raises(ValueError, match=r"stall_dorp"):
        sweep.parse_config({"tasks": ["ClothFold-v0"], "seeds": "2000",
                            "methods": [{"recipe": "best", "params": {"stall_dorp": 0.3}}]})


def test_servo_for_gives_the_rows_of_the_sweep_entry(tmp_path, monkeypatch):
    tiny = recipes.Recipe(goal_mode="sequence", dictionary={"seeds": "0-1", "max_steps": 6, "n_pairs": 40,
                                                           "n_words": 8, "fit_frames": 6},
                          params={"gain": 3.0, "hold_converged": True})
    monkeypatch.setitem(recipes.RECIPES, "tiny", {"ClothFold-v0": tiny})
    config = {"name": "tiny", "tasks": ["ClothFold-v0"], "seeds": "2000-2001", "max_steps": 4,
              "methods": [{"recipe": "tiny"}], "report": {"bootstrap_reps": 100}}
    cache = tmp_path / "shared"  # one cache for the sweep (make demo's --cache) and servo_for
    res = sweep.run_sweep(sweep.parse_config(config), tmp_path / "sweep", workers=0, progress=False,
                          log=lambda m: None, cache=cache)
    import cloth_eval.datasets
    import cloth_eval.dictionaries

    def fail(*a, **k):
        raise AssertionError("servo_for should have reused the sweep's demonstrations and dictionary")

    with monkeypatch.context() as m:
        m.setattr(cloth_eval.datasets, "collect", fail)
        m.setattr(cloth_eval.dictionaries, "build_from_trajectories", fail)
        policy, env_kwargs = servo_for("ClothFold-v0", recipe="tiny", cache=cache)
    assert env_kwargs == {"obs_mode": "rgb_goal", "episode_context": True, "goal_mode": "sequence"}
    assert policy.servo.gain == 3.0 and policy.servo.settings.schedule.hold_converged
    mine = evaluate("ClothFold-v0", policy=policy, env_kwargs=env_kwargs, seeds="2000-2001", max_steps=4,
                    progress=False)["per_seed"]
    theirs = sorted(res.rows, key=lambda r: r["seed"])
    assert [(r["seed"], r["normalized_performance"]) for r in mine] == \
        [(r["seed"], r["normalized_performance"]) for r in theirs]
    built = list((cache / "dictionaries").glob("*.npz"))
    assert len(built) == 1 and not (tmp_path / "sweep" / "cache").exists()  # built once, then reused
    # the dictionary records what its demonstrations saw; a servo refuses an env that renders otherwise
    from how_policy.dictionary import VisualFeedbackDictionary

    seen = VisualFeedbackDictionary.load(built[0]).meta["observation"]
    assert seen == {"camera": "main", "image_size": [128, 128], "randomize_visuals": False, "material": None}
    wide = make_env("ClothFold-v0", obs_mode="rgb_goal", camera="wide", episode_context=True)
    with pytest.raises(ValueError, match=r"camera='main' and image_size=\(128, 128\), this env has "
                                         r"camera='wide' and image_size=\(128, 128\)"):
        make_policy("how", wide, dictionary=str(built[0]))
    small = make_env("ClothFold-v0", obs_mode="rgb_goal", image_size=64, episode_context=True)
    obs, info = small.reset(seed=0)
    with pytest.raises(ValueError, match=r"built from 128x128 images \(height x width\), got 64x64; make the env "
                                         r"with image_size=\(128, 128\)"):
        policy.predict(obs)
    towel = make_env("ClothFold-v0", obs_mode="rgb_goal", material="towel", randomize_visuals=True,
                     episode_context=True)
    make_policy("how", towel, dictionary=str(built[0]))  # visuals and material are conditions: allowed


def test_servo_for_a_variant_of_the_task_records_and_runs_under_its_env_arguments(tmp_path, monkeypatch):
    tiny = recipes.Recipe(goal_mode="sequence", dictionary={"seeds": "0-1", "max_steps": 6, "n_pairs": 40,
                                                           "n_words": 8, "fit_frames": 6}, params={"gain": 3.0})
    monkeypatch.setitem(recipes.RECIPES, "tiny", {"ClothFold-v0": tiny})
    policy, env_kwargs = servo_for("ClothFold-v0", recipe="tiny", cache=tmp_path, cloth_size=0.3, camera="wide",
                                   material="towel")
    assert env_kwargs == {"obs_mode": "rgb_goal", "episode_context": True, "cloth_size": 0.3, "material": "towel",
                          "camera": "wide", "goal_mode": "sequence"}
    from how_policy.dictionary import VisualFeedbackDictionary

    built = list((tmp_path / "dictionaries").glob("*.npz"))
    assert len(built) == 1
    seen = VisualFeedbackDictionary.load(built[0]).meta["observation"]
    assert seen["camera"] == "wide" and seen["material"] == "towel"
    record = json.loads(built[0].with_suffix(".json").read_text())
    assert record["settings"]["env"] == {"cloth_size": 0.3, "material": "towel"}
    res = evaluate("ClothFold-v0", policy=policy, env_kwargs=env_kwargs, seeds="2000", max_steps=3, progress=False)
    assert res["per_seed"][0]["steps"] == 3
    # the default cloth is another dictionary; the same variant again builds nothing
    servo_for("ClothFold-v0", recipe="tiny", cache=tmp_path, cloth_size=0.3, camera="wide", material="towel")
    assert len(list((tmp_path / "dictionaries").glob("*.npz"))) == 1
    with pytest.raises(ValueError, match=r"may not set \['obs_mode'\]"):
        servo_for("ClothFold-v0", recipe="tiny", cache=tmp_path, obs_mode="rgb")
    with pytest.raises(ValueError, match=r"cloth_sise.*did you mean 'cloth_size'"):
        servo_for("ClothFold-v0", recipe="tiny", cache=tmp_path, cloth_sise=0.3)


def test_the_recipes_are_files_checked_on_load(tmp_path):
    assert sorted(recipes.RECIPES) == sorted(p.stem for p in recipes.RECIPE_FILES.glob("*.yml"))
    good = {"format": recipes.RECIPE_FORMAT, "tasks": {"ClothFold-v0": {"goal_mode": "sequence",
                                                                         "params": {"gain": 2.0}}}}
    path = tmp_path / "mine.yml"
    path.write_text(yaml.safe_dump(good))
    assert recipes.recipe(str(path), "ClothFold-v0").params == {"gain": 2.0}
    bad = [({"params": {"gian": 2.0}}, r"tasks\.ClothFold-v0\.params: .*gian"),
           ({"dictionary": {"n_word": 8}}, r"tasks\.ClothFold-v0\.dictionary.*did you mean 'n_words'"),
           ({"env": {"intermediate_goals": ["carried"]}},
            r"ClothFold-v0 takes no env argument \['intermediate_goals'\]"),
           ({"method": "nope"}, r"unknown method 'nope'"),
           ({"gaol_mode": "set"}, r"did you mean 'goal_mode'")]
    for entry, message in bad:
        path.write_text(yaml.safe_dump({**good, "tasks": {"ClothFold-v0": entry}}))
        with pytest.raises(ValueError, match=message):
            recipes.recipe(str(path), "ClothFold-v0")
    with pytest.raises(ValueError, match="has no recipe for ClothPlace-v0"):
        path.write_text(yaml.safe_dump(good))
        recipes.recipe(str(path), "ClothPlace-v0")


def test_a_recipe_over_several_cameras_records_builds_and_runs_their_views_side_by_side(tmp_path, monkeypatch):
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv

    from how_policy.dictionary import VisualFeedbackDictionary
    from how_policy.features import MultiViewFeature
    from cloth_eval.datasets import load_trajectories

    tiny = recipes.Recipe(goal_mode="sequence", camera="main+top",
                          dictionary={"seeds": "0-1", "max_steps": 6, "n_pairs": 40, "n_words": 8, "fit_frames": 6},
                          params={"gain": 3.0})
    monkeypatch.setitem(recipes.RECIPES, "tiny", {"ClothFold-v0": tiny})
    policy, env_kwargs = servo_for("ClothFold-v0", recipe="tiny", cache=tmp_path, image_size=48)
    assert env_kwargs["camera"] == "main" and env_kwargs["cameras"] == ("main", "top")
    assert policy.views == ("main", "top") and isinstance(policy.servo.feature, MultiViewFeature)
    built = list((tmp_path / "dictionaries").glob("*.npz"))
    seen = VisualFeedbackDictionary.load(built[0]).meta["observation"]
    assert seen["camera"] == "main+top" and seen["image_size"] == [48, 96]
    trajs, meta = load_trajectories(next((tmp_path / "datasets").rglob("data")), with_goal_images=True)
    assert trajs[0].images.shape[1:] == (48, 96, 3) and trajs[0].background_image.shape == (48, 96, 3)
    env = make_env("ClothFold-v0", **meta["env_kwargs"])  # the demonstrations' env: the recorded first frame
    obs, _ = env.reset(seed=trajs[0].seed)
    env.close()
    np.testing.assert_array_equal(trajs[0].images[0], np.concatenate([obs["main/image"], obs["top/image"]], axis=1))
    # the same actions from the episode loop and from SB3's evaluate_policy on a DummyVecEnv
    mine = evaluate("ClothFold-v0", policy=policy, env_kwargs=env_kwargs, seeds="2000", max_steps=4, progress=False)
    venv = DummyVecEnv([lambda: make_env("ClothFold-v0", max_steps=4, **env_kwargs)])
    venv.seed(2000)
    mean, _ = evaluate_policy(policy, venv, n_eval_episodes=1, warn=False)
    venv.close()
    assert mean == pytest.approx(mine["mean_return"], abs=1e-5)
    single = {**env_kwargs, "goal_mode": "single"}  # one goal: the observation's goal views side by side
    res = evaluate("ClothFold-v0", "how", seeds="2000", params={"dictionary": str(built[0]), "goal_mode": "single"},
                   env_kwargs=single, max_steps=3, progress=False)
    assert res["per_seed"][0]["steps"] == 3
    # refused by name: an env without the dictionary's cameras, and pose words (one camera's homography)
    main = make_env("ClothFold-v0", obs_mode="rgb_goal", image_size=48, episode_context=True)
    with pytest.raises(ValueError, match=r"camera='main\+top' and image_size=\(48, 96\), this env has "
                                         r"camera='main' and image_size=\(48, 48\)"):
        make_policy("how", main, dictionary=str(built[0]))
    other = make_env("ClothFold-v0", obs_mode="rgb_goal", image_size=48, episode_context=True,
                     cameras=("main", "wide"))
    with pytest.raises(ValueError, match=r"camera='main\+top'.*this env has camera='main\+wide'"):
        make_policy("how", other, dictionary=str(built[0]))
    both = make_env("ClothFold-v0", **{**env_kwargs, "goal_mode": "sequence"})
    with pytest.raises(ValueError, match="pose_words reads one camera's view"):
        make_policy("how", both, dictionary=str(built[0]), pose_words=4, approach_error=0.6)
    with pytest.raises(ValueError, match=r"recipe camera 'main\+side': each camera must be one of "
                                         r"\['main', 'wide', 'top'\], got 'side'"):
        servo_for("ClothFold-v0", recipe="tiny", cache=tmp_path, camera="main+side")
    with pytest.raises(ValueError, match="must join distinct cameras"):
        servo_for("ClothFold-v0", recipe="tiny", cache=tmp_path, camera="main+main")

"""The RL path: zoo-format hyperparams for every task, one PPO smoke run (train, resume, load
without pickle, score through the registry and SB3's evaluate_policy), a resume's report, its
checkpoints and evaluations, and the committed models' cards (their lines run as written)."""

from __future__ import annotations

import ast
import io
import json
import os
import pickle
import tempfile
import zipfile
from pathlib import Path

import cloudpickle
import gymnasium as gym
import numpy as np
import pytest
import torch

import cloth_envs
from cloth_eval import rl, rl_models
from cloth_eval.episodes import evaluate
from cloth_eval.policies import make_policy
from cloth_eval.seeds import RL_EVAL_SEEDS, SPLITS, TEST_SEEDS

ENV = "ClothFold-v0"
REPO = Path(__file__).resolve().parents[1]
REPO_RESULTS = REPO / "benchmarks" / "results" / "rl"
COMMITTED = sorted((REPO / "benchmarks" / "results").glob("**/best_model.zip"))
SMOKE = {"n_steps": 64, "batch_size": 32, "n_epochs": 1, "env_kwargs": {"obs_mode": "rgb", "image_size": 64}}


@pytest.mark.parametrize("algo", rl_models.ALGOS)
def test_hyperparams_cover_every_task(algo: str) -> None:
    for env_id in cloth_envs.task_ids():
        hp = rl.load_hyperparams(algo, env_id)
        assert hp["policy"] == "CnnPolicy" and hp["n_timesteps"] > 0 and hp["n_envs"] >= 1
        assert hp["env_kwargs"]["obs_mode"] == "rgb" and "<<" not in hp  # anchors resolved
        assert set(hp) - set(rl.ZOO_ONLY_KEYS) <= set(rl_models.algo_class(algo).__init__.__code__.co_varnames)
    with pytest.raises(ValueError, match="no entry"):
        rl.load_hyperparams(algo, "Pendulum-v1")


def test_seed_splits_are_disjoint() -> None:
    ranges = list(SPLITS.values())
    assert all(set(a).isdisjoint(b) for i, a in enumerate(ranges) for b in ranges[i + 1:])
    assert set(RL_EVAL_SEEDS) <= set(SPLITS["validation"]) and set(TEST_SEEDS) <= set(SPLITS["test"])
    assert rl.rl_train_seed(3, 1) in SPLITS["rl_train"]


def test_ppo_trains_resumes_loads_without_pickle_and_scores(tmp_path, monkeypatch) -> None:
    sb3_dirs = {p for p in os.listdir(tempfile.gettempdir()) if p.startswith("SB3-")}
    out = tmp_path / "ppo"
    cfg = rl.train("ppo", ENV, out, total_timesteps=128, n_envs=1, eval_seeds=[1500], eval_freq=64,
                   overrides=SMOKE, progress=False)
    assert cfg["total_timesteps"] == 128 and cfg["train_env_seeds"] == [rl.rl_train_seed(0, 0)]
    curve = (out / "eval.csv").read_text().splitlines()
    assert curve[0].startswith("timesteps,mean_return,mean_normalized_performance,success_rate")
    assert len(curve) == 1 + 2 and all(np.isfinite([float(x) for x in row.split(",")]).all() for row in curve[1:])
    assert (out / "progress-0.csv").stat().st_size > 0 and any((out / "tb").iterdir())
    assert {p for p in os.listdir(tempfile.gettempdir()) if p.startswith("SB3-")} == sb3_dirs  # no stray log dir
    with pytest.raises(FileExistsError, match="resume"):
        rl.train("ppo", ENV, out, total_timesteps=128, n_envs=1, overrides=SMOKE, progress=False)

    # resume from the newest checkpoint: the step count continues, the curve grows
    cfg = rl.train("ppo", ENV, out, total_timesteps=192, n_envs=1, eval_seeds=[1500], eval_freq=64,
                   overrides=SMOKE, progress=False, resume=True)
    assert len((out / "eval.csv").read_text().splitlines()) == 1 + 3 and (out / "progress-128.csv").is_file()
    loaded = rl_models.load_model(out / "final_model.zip")
    assert loaded.model.num_timesteps == 192 and loaded.env_id == ENV
    assert dict(loaded.env_kwargs) == SMOKE["env_kwargs"] and loaded.frame_stack == 1

    # the registry loads the run (no unpickling) and scores it like every other method
    def refuse(*args, **kwargs):
        raise AssertionError("something was unpickled")

    monkeypatch.setattr(cloudpickle, "loads", refuse)
    monkeypatch.setattr(pickle, "loads", refuse)
    res = evaluate(ENV, "ppo", [TEST_SEEDS[0]], params={"model": str(out)}, max_steps=5, progress=False)
    assert res["per_seed"][0]["steps"] == 5 and np.isfinite(res["mean_normalized_performance"])

    # SB3's own evaluate_policy takes the model (and the registry's policy object)
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: Monitor(gym.make(ENV, max_episode_steps=5, obs_mode="rgb", image_size=64))])
    policy = make_policy("ppo", venv.envs[0], model=str(out))
    venv.seed(TEST_SEEDS[0])
    mean, _ = evaluate_policy(policy.model, venv, n_eval_episodes=1)
    venv.seed(TEST_SEEDS[0])
    mean2, _ = evaluate_policy(policy, venv, n_eval_episodes=1)
    assert np.isfinite(mean) and mean == pytest.approx(mean2)
    # (Monitor rounds) the same episode as the registry's evaluate
    assert mean == pytest.approx(res["mean_return"], abs=1e-5)
    action, _ = policy.predict(venv.reset()[0])
    assert action.shape == (6,) and np.abs(action).max() <= 1
    venv.close()

    # SAC runs load the same way (its pickled train_freq is rebuilt from the YAML)
    monkeypatch.undo()
    sac = rl.train("sac", ENV, tmp_path / "sac", total_timesteps=4, n_envs=1, eval_seeds=[1500], eval_freq=10**6,
                   overrides={"learning_starts": 2, "buffer_size": 16, "batch_size": 2,
                              "env_kwargs": SMOKE["env_kwargs"]}, progress=False)
    assert sac["algo"] == "sac"
    monkeypatch.setattr(cloudpickle, "loads", refuse)
    monkeypatch.setattr(pickle, "loads", refuse)
    res = evaluate(ENV, "sac", [TEST_SEEDS[0]], params={"model": str(tmp_path / "sac")}, max_steps=3, progress=False)
    assert res["per_seed"][0]["steps"] == 3

    # exported for inference (no optimizer state): smaller, loads without unpickling, acts the same
    monkeypatch.undo()
    for run in (out, tmp_path / "sac"):
        exported = rl_models.export_model(run, tmp_path / "export" / run.name)
        first = exported.read_bytes()
        assert rl_models.export_model(run, exported.parent).read_bytes() == first  # the same source: kept
        run_card(exported.parent / "README.md")  # the card's SB3 lines run as written (SAC's too)
        with zipfile.ZipFile(exported) as zf:
            optimizers = [n for n in zf.namelist() if n.endswith("optimizer.pth")]
            assert optimizers and all(not torch.load(io.BytesIO(zf.read(n)), weights_only=True)["state"]
                                      for n in optimizers)
        monkeypatch.setattr(cloudpickle, "loads", refuse)
        monkeypatch.setattr(pickle, "loads", refuse)
        there = evaluate(ENV, run.name, [TEST_SEEDS[0]], params={"model": str(exported.parent)}, max_steps=3,
                         progress=False)
        here = evaluate(ENV, run.name, [TEST_SEEDS[0]], params={"model": str(run)}, max_steps=3, progress=False)
        assert there["per_seed"][0]["return"] == here["per_seed"][0]["return"]
        monkeypatch.undo()

    # a changed model file is refused
    monkeypatch.undo()
    data = bytearray((out / "best_model.zip").read_bytes())
    data[-100] ^= 0xFF
    (out / "best_model.zip").write_bytes(bytes(data))
    with pytest.raises(ValueError, match="SHA-256"):
        rl_models.load_model(out)
    assert json.loads((out / "config.json").read_text())["format"] == rl_models.RUN_FORMAT


def card_calls(text: str) -> dict[str, tuple[list, dict]]:
    """The literal arguments of the calls in a model card's Python block, by callee."""
    def literal(node):
        try:
            return ast.literal_eval(node)
        except ValueError:
            return None

    code = text.split("```python\n", 1)[1].split("```", 1)[0]
    return {ast.unparse(n.func): ([literal(a) for a in n.args], {k.arg: literal(k.value) for k in n.keywords})
            for n in ast.walk(ast.parse(code)) if isinstance(n, ast.Call)}


def run_card(readme: Path) -> dict[str, tuple[list, dict]]:
    """Load the card's model with plain SB3 as its lines do (from the repository's root) and run
    ``evaluate_policy`` on its ``gym.make`` env for one short episode."""
    import stable_baselines3
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack

    calls = card_calls(readme.read_text())
    (env_id,), kwargs = calls["gym.make"]
    load = next(k for k in calls if k.endswith(".load"))
    model = getattr(stable_baselines3, load.split(".")[0]).load(REPO / calls[load][0][0])
    env = gym.make(env_id, max_episode_steps=5, **kwargs)
    if "VecFrameStack" in calls:
        env = VecFrameStack(DummyVecEnv([lambda: env]), calls["VecFrameStack"][1]["n_stack"])
    try:
        mean, _ = evaluate_policy(model, env, n_eval_episodes=1, warn=False)
    finally:
        env.close()
    assert np.isfinite(mean)
    return calls


@pytest.mark.parametrize("model", COMMITTED, ids=lambda p: "/".join(p.parts[-4:-1]))
def test_committed_models_have_cards_whose_lines_load_and_evaluate(model: Path) -> None:
    cfg = rl_models.run_config(model.parent)
    readme = model.parent / "README.md"
    assert readme.is_file(), f"{model.parent} has no model card: cloth_eval.rl_models.write_model_card"
    text = readme.read_text()
    assert f"`{cfg['sha256'][model.name]}`" in text and "## Held-out result" in text
    calls = run_card(readme)
    (env_id,), kwargs = calls["gym.make"]
    shape = cfg["model_observation_shape"]
    assert env_id == cfg["env_id"] and kwargs == rl_models.env_arguments(cfg)
    assert kwargs.items() >= cfg["env_kwargs"].items()
    assert kwargs.get("obs_mode") == "state" or kwargs["image_size"] == shape[1] == shape[2]
    assert calls[f"{cfg['algo'].upper()}.load"][0] == [model.relative_to(REPO).as_posix()]


def test_a_resume_reports_its_own_steps_keeps_checkpoints_and_evaluates_once_per_update(tmp_path, capsys) -> None:
    # 2 envs x 64 steps: a policy update every 128 env steps; evaluations and checkpoints asked every 50
    out, rollout = tmp_path / "run", 128
    kw = {"n_envs": 2, "eval_seeds": [1500], "eval_freq": 50, "checkpoint_freq": 50,
          "overrides": {"n_steps": 64, "batch_size": 64, "n_epochs": 1,
                        "env_kwargs": {"obs_mode": "rgb", "image_size": 36}}}  # NatureCNN's smallest input
    with pytest.raises(ValueError, match="keep_checkpoints"):
        rl.train("ppo", ENV, out, total_timesteps=200, keep_checkpoints=0, progress=False, **kw)
    first = rl.train("ppo", ENV, out, total_timesteps=200, progress=False, **kw)  # 2 whole rollouts: 256 steps
    assert first["last_run"] | {"wall_s": 0} == {"from_timesteps": 0, "to_timesteps": 256, "steps": 256, "wall_s": 0}
    assert first["num_timesteps"] == 256 and rl.run_line(first).endswith("from step 0 to 256 (budget 200)")
    ckpts = lambda: sorted(p.name for p in (out / "checkpoints").iterdir())  # noqa: E731
    assert ckpts() == ["model_128_steps.zip", "model_256_steps.zip"]  # KEEP_CHECKPOINTS = 2
    capsys.readouterr()

    cfg = rl.train("ppo", ENV, out, total_timesteps=450, resume=True, keep_checkpoints=3, **kw)
    bar = capsys.readouterr().err
    last = cfg["last_run"]
    assert last | {"wall_s": 0} == {"from_timesteps": 256, "to_timesteps": 512, "steps": 256, "wall_s": 0}
    assert cfg["num_timesteps"] == 512 and cfg["total_timesteps"] == 450
    assert cfg["train_wall_s"] == pytest.approx(first["train_wall_s"] + last["wall_s"], abs=0.15)
    assert rl.run_line(cfg) == (f"ppo {ENV}: 256 steps in {last['wall_s']:.0f} s, from step 256 to 512 "
                                f"(budget 450)")
    # the bar: this process's 256 steps (not the 194 left of the budget), from 256 to 512
    assert "256/256" in bar and "steps 256 -> 512" in bar and "/194" not in bar
    assert json.loads((out / "config.json").read_text())["last_run"] == last
    assert ckpts() == ["model_256_steps.zip", "model_384_steps.zip", "model_512_steps.zip"]

    # one row per policy: distinct steps, each at an update (the policy after update step // rollout)
    steps = [int(line.split(",")[0]) for line in (out / "eval.csv").read_text().splitlines()[1:]]
    assert steps == [128, 256, 384, 512] and all(s % rollout == 0 for s in steps)
    assert rl_models.load_model(out / "final_model.zip").model._n_updates == 512 // rollout  # n_epochs=1


@pytest.mark.parametrize("run", sorted(Path(REPO_RESULTS).glob("*/*/best_model.zip")), ids=lambda p: p.parent.name)
def test_committed_models_load_without_pickle_and_act(run: Path, monkeypatch) -> None:
    def refuse(*args, **kwargs):
        raise AssertionError("something was unpickled")

    monkeypatch.setattr(cloudpickle, "loads", refuse)
    monkeypatch.setattr(pickle, "loads", refuse)
    cfg = rl_models.run_config(run.parent)
    env = gym.make(cfg["env_id"], **cfg["env_kwargs"])
    try:
        policy = make_policy(cfg["algo"], env, model=str(run.parent))  # the SHA-256 of config.json is checked
        obs, _ = env.reset(seed=TEST_SEEDS[0])
        action, _ = policy.predict(obs)
        assert action.shape == env.action_space.shape and np.abs(action).max() <= 1
    finally:
        env.close()


def test_the_threaded_training_env_gives_the_worker_processes_transitions() -> None:
    # the threaded envs train by default; SubprocVecEnv is the reference of SB3
    kwargs = {"obs_mode": "rgb", "image_size": 48}
    procs = rl.make_train_env(ENV, 2, 0, kwargs, vec_env="subproc")
    threads = rl.make_train_env(ENV, 2, 0, kwargs)
    try:
        assert np.array_equal(procs.reset(), threads.reset())
        actions = np.random.default_rng(0).uniform(-1, 1, (3, 2) + procs.action_space.shape).astype(np.float32)
        for a in actions:
            (o1, r1, d1, i1), (o2, r2, d2, i2) = procs.step(a), threads.step(a)
            assert np.array_equal(o1, o2) and np.array_equal(d1, d2)
            assert np.array_equal(np.float32(r1), r2)  # SubprocVecEnv stacks the float64 rewards
            assert [i["normalized_performance"] for i in i1] == [i["normalized_performance"] for i in i2]
    finally:
        procs.close()
        threads.close()
    with pytest.raises(ValueError, match=r"vec_env must be one of \('subproc', 'cloth'\), got 'ray'"):
        rl.make_train_env(ENV, 2, 0, kwargs, vec_env="ray")


def test_random_shift_moves_whole_pixels_in_training_only() -> None:
    from gymnasium import spaces

    from cloth_eval.rl_augment import ShiftedNatureCNN, random_shift, resolve_policy_kwargs

    torch.manual_seed(0)
    images = torch.rand(64, 3, 36, 36)
    shifted = random_shift(images, 4)
    assert shifted.shape == images.shape and not torch.equal(shifted, images)
    padded = torch.nn.functional.pad(images, (4, 4, 4, 4), mode="replicate")
    for k in range(len(images)):  # each image is a crop of its padded self at a whole-pixel offset
        crops = [(dy, dx) for dy in range(9) for dx in range(9)
                 if torch.equal(shifted[k], padded[k, :, dy:dy + 36, dx:dx + 36])]
        assert crops, f"image {k} is not a whole-pixel shift"
    offsets = {(dy, dx) for k in range(len(images)) for dy in range(9) for dx in range(9)
               if torch.equal(shifted[k], padded[k, :, dy:dy + 36, dx:dx + 36])}
    assert len(offsets) > 20  # drawn per image, not one shift for the batch

    cnn = ShiftedNatureCNN(spaces.Box(0, 255, (3, 36, 36), np.uint8), features_dim=8, pad=2)
    cnn.eval()
    assert torch.equal(cnn(images), cnn(images))  # evaluation (rollouts, predict): the image as rendered
    cnn.train()
    assert not torch.equal(cnn(images), cnn(images))
    with pytest.raises(ValueError, match="pad must be an integer >= 1"):
        ShiftedNatureCNN(spaces.Box(0, 255, (3, 36, 36), np.uint8), pad=0)
    assert resolve_policy_kwargs({"features_extractor_class": "cloth_eval.rl_augment.ShiftedNatureCNN"}) == \
        {"features_extractor_class": ShiftedNatureCNN}
    with pytest.raises(ValueError, match="features_extractor_class: 'cloth_eval.nowhere.Net' is not an importable"):
        resolve_policy_kwargs({"features_extractor_class": "cloth_eval.nowhere.Net"})


def test_sac_trains_with_the_shifted_cnn_and_state_ppo_loads_scores_and_exports(tmp_path, monkeypatch) -> None:
    from cloth_eval.rl_augment import ShiftedNatureCNN

    sac = rl.train("sac", ENV, tmp_path / "sac", total_timesteps=6, n_envs=1, eval_seeds=[1500], eval_freq=10**6,
                   overrides={"learning_starts": 2, "buffer_size": 16, "batch_size": 2,
                              "env_kwargs": {"obs_mode": "rgb", "image_size": 36}}, progress=False)
    assert sac["hyperparams"]["policy_kwargs"]["features_extractor_class"] == \
        "cloth_eval.rl_augment.ShiftedNatureCNN"  # config.json names the class
    assert isinstance(rl_models.load_model(tmp_path / "sac").model.actor.features_extractor, ShiftedNatureCNN)

    hp = rl.HYPERPARAMS_DIR / "ppo_state.yml"
    assert rl.load_hyperparams("ppo", ENV, hp)["env_kwargs"] == {"obs_mode": "state"}
    out = tmp_path / "ppo-state"
    cfg = rl.train("ppo", ENV, out, total_timesteps=64, n_envs=1, hyperparams=hp, eval_seeds=[1500], eval_freq=64,
                   overrides={"n_steps": 64, "batch_size": 32, "n_epochs": 1}, progress=False)
    assert cfg["policy"] == "MlpPolicy" and cfg["train_cpu_s"] > 0
    assert rl_models.env_arguments(cfg) == {"obs_mode": "state"}

    def refuse(*args, **kwargs):
        raise AssertionError("something was unpickled")

    monkeypatch.setattr(cloudpickle, "loads", refuse)
    monkeypatch.setattr(pickle, "loads", refuse)
    res = evaluate(ENV, "ppo", [TEST_SEEDS[0]], params={"model": str(out)}, max_steps=4, progress=False)
    assert res["per_seed"][0]["steps"] == 4
    monkeypatch.undo()
    exported = rl_models.export_model(out, tmp_path / "export")
    card = (exported.parent / "README.md").read_text()
    assert "(state)" in card and "float32" in card and "CPU time" in card
    assert run_card(exported.parent / "README.md")["gym.make"] == ([ENV], {"obs_mode": "state"})

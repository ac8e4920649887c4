"""The data pipeline end to end on a tiny dataset: collect -> reload -> dictionary -> policy on the
env -> offline direction accuracy; plus the helpers it relies on."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from cloth_eval.datasets import attach_goal_images, collect, load_trajectories, resolve_dataset
from cloth_eval.envs import make_env
from cloth_eval.episodes import evaluate
from cloth_eval.policies import SmoothNoise, make_policy
from cloth_eval.seeds import parse_seeds
from scripts import build_dictionary

ENV = "ClothFold-v0"
STEPS = 8


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    root = tmp_path_factory.mktemp("datasets")
    before = os.environ.get("MINARI_DATASETS_PATH")
    train = collect(ENV, [0], "both", root, "cloth/t-train-v0", max_steps=STEPS, ref_seeds=[1000], progress=False)
    test = collect(ENV, [7], "expert", root, "cloth/t-test-v0", max_steps=STEPS, ref_seeds=(), progress=False)
    assert os.environ.get("MINARI_DATASETS_PATH") == before  # restored, nothing under ~/.minari
    dict_path = root / "dict.npz"
    rc = build_dictionary.main(["--dataset", str(train), "--feature", "how+hog", "--n-pairs", "120",
                                "--n-words", "16", "--fit-frames", "8", "--out", str(dict_path), "--quiet"])
    assert rc == 0
    return {"root": root, "train": train, "test": test, "dict": dict_path}


def test_parse_seeds():
    assert parse_seeds("0-3,7,10-11") == [0, 1, 2, 3, 7, 10, 11]
    assert parse_seeds([5, 6]) == [5, 6]
    for bad in ("3-1", "a", "1,1", ""):
        with pytest.raises(ValueError):
            parse_seeds(bad)


def test_smooth_noise_is_stationary_and_correlated():
    x = SmoothNoise(6, 0.5, 10.0, np.random.default_rng(0))
    xs = np.array([x.sample() for _ in range(4000)])
    assert abs(xs.std() - 0.5) < 0.05
    lag1 = np.mean([np.corrcoef(xs[:-1, i], xs[1:, i])[0, 1] for i in range(6)])
    assert abs(lag1 - np.exp(-0.1)) < 0.05  # smooth: i.i.d. noise would give 0
    y = SmoothNoise(6, 0.5, 10.0, np.random.default_rng(0))
    assert np.array_equal(np.array([y.sample() for _ in range(5)]), xs[:5])  # seeded


def test_collected_dataset_reloads(data):
    trajs, meta = load_trajectories(data["train"], with_goal_images=True)
    assert meta["env_id"] == ENV and meta["control_rate"] == 10.0 and meta["max_step"] == 0.02
    assert sorted(t.source for t in trajs) == ["expert", "random"]
    env = make_env(ENV)
    _, info = env.reset(seed=0)
    for t in trajs:
        assert t.seed == 0 and len(t) == STEPS + 1
        assert t.images.shape == (STEPS + 1, 128, 128, 3) and t.images.dtype == np.uint8
        assert t.configs.shape == (STEPS + 1, 6) and t.actions.shape == (STEPS, 6)
        assert np.all(np.abs(t.actions) <= 1.0)
        # lossless: frame 0 is exactly the env's reset image; r_0 and r* are the env's
        np.testing.assert_array_equal(t.images[0], env.reset(seed=0)[0])
        np.testing.assert_allclose(t.configs[0], info["gripper_positions"].ravel(), atol=1e-6)
        np.testing.assert_allclose(t.goal_config, info["goal_gripper_positions"].ravel(), atol=1e-6)
        np.testing.assert_array_equal(t.goal_image, info["goal_image"])
        assert np.all(np.isfinite(t.normalized_performance)) and set(t.metrics) >= {"fold_distance"}
    env.close()
    # the two sources really differ, and the grippers move
    assert not np.allclose(trajs[0].actions, trajs[1].actions)
    assert all(np.linalg.norm(t.configs[-1] - t.configs[0]) > 0.01 for t in trajs)


def test_dataset_resolution_and_refusals(data):
    assert resolve_dataset("cloth/t-train-v0", data["root"]) == data["train"]
    assert resolve_dataset(data["train"].parent) == data["train"]
    with pytest.raises(FileNotFoundError):
        resolve_dataset("cloth/missing-v0", data["root"])
    with pytest.raises(FileExistsError):
        collect(ENV, [0], "expert", data["root"], "cloth/t-train-v0", max_steps=2, progress=False)
    trajs, meta = load_trajectories(data["test"])
    trajs[0].goal_digest = trajs[0].goal_digest[::-1].copy()
    with pytest.raises(ValueError, match="differs"):
        attach_goal_images(trajs, meta)


def test_dictionary_stores_fitted_feature(data):
    from how_policy.dictionary import VisualFeedbackDictionary
    from how_policy.features import feature_from_config, make_feature

    vfd = VisualFeedbackDictionary.load(data["dict"])
    assert vfd.n_words == 16 and vfd.n_dof == 6 and vfd.feature_dim == 2784
    assert vfd.meta["env_id"] == ENV and vfd.meta["train_seeds"] == [0] and vfd.meta["frame_rate"] == 10.0
    feat = feature_from_config(vfd.feature_config)
    VisualFeedbackDictionary.load(data["dict"], feat)  # the stored, fitted feature passes the check
    assert vfd.feature_config["params"]["segmentation"] == "mog2"  # the default: background subtraction
    other = make_feature("how+hog", segmentation="gmm").fit(
        np.random.default_rng(0).integers(0, 255, (64, 64, 3), dtype=np.uint8))
    with pytest.raises(ValueError, match="feature config"):
        VisualFeedbackDictionary.load(data["dict"], other)
    assert np.all(np.isfinite(vfd.delta_s)) and np.abs(vfd.delta_r).max() > 0


@pytest.mark.parametrize("method", ["how", "interaction", "broyden", "random"])
def test_policies_act_on_the_env(data, method):
    params = {"dictionary": str(data["dict"])} if method != "random" else {}
    res = evaluate(ENV, method, [1000], params=params, max_steps=4, progress=False)
    row = res["per_seed"][0]
    assert row["steps"] == 4 and np.isfinite(row["normalized_performance"])
    assert 0.0 <= res["success_rate"] <= 1.0 and res["latency"]["n"] == 3


def test_how_policy_actions(data):
    env = make_env(ENV, obs_mode="rgb_goal", episode_context=True)
    pol = make_policy("how", env, dictionary=str(data["dict"]))
    assert pol.servo.max_step == env.unwrapped.max_step == 0.02 and pol.servo.control_rate == 10.0
    obs, _ = env.reset(seed=3)
    moved = 0.0
    for i in range(3):
        a, _ = pol.predict(obs, episode_start=np.array([i == 0]))
        assert a.shape == (6,) and a.dtype == np.float32 and np.all(np.isfinite(a)) and np.abs(a).max() <= 1
        moved += float(np.abs(a).sum())
        obs, *_ = env.step(a)
    assert moved > 0  # away from the goal the servo moves
    env.close()
    with pytest.raises(ValueError, match="built on"):
        make_policy("how", make_env("ClothPlace-v0", episode_context=True), dictionary=str(data["dict"]))


def test_offline_direction_protocols_and_baselines(data):
    from benchmarks import offline_direction as offline

    from cloth_eval.settings import DictionarySettings

    rows = offline.run([str(data["train"])], [str(data["test"])], ["hog", "how+hog"],
                       build=DictionarySettings(n_pairs=120, n_words=16, fit_frames=8), progress=False)
    by = {(r["protocol"], r["predictor"], r["feature"]): r for r in rows}
    for protocol in offline.PROTOCOLS:
        # the dictionary rows and both baselines are scored on the same queries
        ns = {r["n_queries"] for r in rows if r["protocol"] == protocol}
        assert len(ns) == 1 and ns.pop() > 0
        assert {(p, f) for (q, p, f) in by if q == protocol} == {
            ("dictionary", "hog"), ("dictionary", "how+hog"), ("nearest", "hog"), ("nearest", "how+hog"),
            ("constant", "-")}
    assert all(0.0 <= r["accuracy"] <= 1.0 and r["env_id"] == ENV for r in rows)
    assert by[("final", "dictionary", "how+hog")]["n_queries"] == STEPS + 1  # every held-out frame
    assert by[("next", "dictionary", "how+hog")]["n_queries"] <= STEPS
    text = offline.format_tables(rows)
    assert text.index("Protocol `pairs`") < text.index("Protocol `final`") and "paper" in text
    with pytest.raises(ValueError, match="overlap"):
        offline.run([str(data["train"])], [str(data["train"])], ["hog"],
                    build=DictionarySettings(n_pairs=50, n_words=5), progress=False)


def test_offline_baselines_on_synthetic_queries():
    from benchmarks.offline_direction import Queries, constant_direction, hit_rate, nearest_directions

    rng = np.random.default_rng(0)
    A = rng.normal(size=(6, 20))  # a linear image model: s = r A
    def queries(n):
        r0, r1 = rng.normal(size=(n, 6)), rng.normal(size=(n, 6))
        return Queries((r0 @ A).astype(np.float32), (r1 @ A).astype(np.float32), r1 - r0)
    train, test = queries(2000), queries(300)
    assert hit_rate(nearest_directions(train, test), test.d) > 0.8  # reads the features
    c = constant_direction(train)
    assert 0.3 < hit_rate(np.broadcast_to(c, test.d.shape), test.d) < 0.7  # random directions: a coin flip
    assert hit_rate(test.d, test.d) == 1.0 and hit_rate(-test.d, test.d) == 0.0


def test_dataset_metadata_reference_scores_and_checksum(data):
    import minari
    from minari import MinariDataset

    from cloth_eval.datasets import AUTHOR, load_dataset

    ds = MinariDataset(data["train"])
    meta = ds.storage.metadata
    assert meta["author"] == {AUTHOR} and not meta["description"].lstrip().startswith("{")
    assert meta["ref_max_score"] > meta["ref_min_score"]  # expert above random on the validation seed
    scores = minari.get_normalized_score(ds, np.array([meta["ref_min_score"], meta["ref_max_score"]]))
    np.testing.assert_allclose(scores, [0.0, 1.0])
    assert "ref_min_score" not in MinariDataset(data["test"]).storage.metadata  # ref_seeds=() records none
    # a changed record (here the step size a dictionary would be built with) fails the checksum
    _, record = load_dataset(data["test"])
    record.pop("path")
    ds_test = MinariDataset(data["test"])
    ds_test.storage.update_metadata({"cloth_servo_suite": {**record, "max_step": 0.03}})
    with pytest.raises(ValueError, match="checksum"):
        load_dataset(data["test"])
    ds_test.storage.update_metadata({"cloth_servo_suite": record})
    load_dataset(data["test"])


def test_servo_through_the_registry_under_evaluate_policy(data):
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: Monitor(make_env(ENV, max_steps=4, obs_mode="rgb_goal", episode_context=True))])
    policy = make_policy("how", venv.envs[0], dictionary=str(data["dict"]))
    venv.seed(1000)
    mean, _ = evaluate_policy(policy, venv, n_eval_episodes=1)
    res = evaluate(ENV, "how", [1000], params={"dictionary": str(data["dict"])}, max_steps=4,
                   goal_mode="single", progress=False)
    assert mean == pytest.approx(res["mean_return"], abs=1e-5)  # the same episode both ways
    venv.close()


def test_evaluate_cli_lists_methods_and_refuses_flags_a_method_does_not_take(capsys):
    from scripts import evaluate_servo

    assert evaluate_servo.main(["--list"]) == 0
    listed = capsys.readouterr().out
    assert all(name in listed for name in ("how", "interaction", "broyden", "ppo", "sac", "expert", "random"))
    with pytest.raises(SystemExit):
        evaluate_servo.main(["--method", "random", "--dictionary", "d.npz"])
    assert "takes no --dictionary" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        evaluate_servo.main(["--method", "random", "--local-demos", "5"])
    assert "takes no --local-demos" in capsys.readouterr().err
    for bad, message in (("{camera: wide}", "--env-kwargs must be a JSON object of env arguments, got "
                                            "'{camera: wide}'"),
                         ('["wide"]', "--env-kwargs must be a JSON object of env arguments")):
        with pytest.raises(SystemExit):
            evaluate_servo.main(["--method", "random", "--env-kwargs", bad])
        assert message in capsys.readouterr().err


def test_evaluate_cli_env_kwargs_reach_the_env(tmp_path):
    from scripts import evaluate_servo

    out = tmp_path / "place"
    args = ["--env", "ClothPlace-v0", "--method", "expert", "--seeds", "1000", "--max-steps", "2", "--goal-mode",
            "sequence", "--quiet", "--out", str(out)]
    assert evaluate_servo.main(args + ["--env-kwargs", '{"intermediate_goals": ["carried"]}']) == 0
    assert json.loads(out.with_suffix(".json").read_text())["env_kwargs"]["intermediate_goals"] == ["carried"]
    with pytest.raises(ValueError, match="intermediate_goals must name stages"):
        evaluate_servo.main(args + ["--env-kwargs", '{"intermediate_goals": ["placed"]}'])


def test_velocity_error_study(data, tmp_path):
    from benchmarks.offline_direction import plot_velocity_error, velocity_error_study

    from cloth_eval.settings import DictionarySettings

    build = DictionarySettings(feature="hog", n_pairs=60, fit_frames=8)
    rows = velocity_error_study([str(data["train"])], [str(data["test"])], build, sizes=(4, 16), rhos=(0.05, 0.3),
                                progress=False)
    assert [(r["n_words"], r["rho"]) for r in rows] == [(4, 0.05), (4, 0.3), (16, 0.05), (16, 0.3)]
    assert all(np.isfinite(r["velocity_error"]) and r["velocity_error"] >= 0 for r in rows)
    assert len({r["zero_velocity_error"] for r in rows}) == 1 and rows[0]["zero_velocity_error"] > 0
    assert plot_velocity_error(rows, str(tmp_path / "study.png")) and (tmp_path / "study.png").stat().st_size > 1000


def test_collect_records_env_kwargs_and_regenerates_goals_with_them(tmp_path):
    # Held-out starts wider than the training ones: the env arguments are recorded and the goal
    # images are regenerated with them (with the defaults the recorded goal digest would differ).
    wide = {"position_noise": 0.09, "yaw_noise": 0.6}
    path = collect(ENV, [3], "expert", tmp_path, "cloth/t-wide-v0", max_steps=2, ref_seeds=(), progress=False,
                   env_kwargs=wide)
    trajs, meta = load_trajectories(path, with_goal_images=True)
    assert meta["env_kwargs"] == {"obs_mode": "rgb", **wide}
    assert trajs[0].goal_image is not None
    meta_default = {**meta, "env_kwargs": {"obs_mode": "rgb"}}
    with pytest.raises(ValueError, match="differs"):
        attach_goal_images(load_trajectories(path)[0], meta_default)
    with pytest.raises(ValueError, match="obs_mode"):
        collect(ENV, [3], "expert", tmp_path, "cloth/t-bad-v0", env_kwargs={"obs_mode": "state"}, progress=False)


def test_goal_resolution_curve_and_expert_error():
    from benchmarks.goal_resolution import goal_resolution

    r = goal_resolution("ClothPlace-v0", [500], shifts=(0.01, 0.03, 0.08), env_kwargs={"camera": "wide"})
    errors = np.array(r.shift_errors)
    assert r.expert_metric_name == "placement_distance" and r.expert_metric < 0.035  # the expert succeeds
    assert np.all(errors > 0) and np.all(np.diff(errors) > 0)  # a farther goal, a larger error
    assert 0 < r.expert_error < 1  # the expert ends nearer the goal than it started
    assert 0 < r.equivalent_shift < 0.08
    lo = int(np.searchsorted(errors, r.expert_error))  # the equivalent shift lies between its neighbours
    assert ([0.0, *r.shifts][lo] <= r.equivalent_shift <= r.shifts[lo])
    with pytest.raises(ValueError, match="shifts must be positive and increasing"):
        goal_resolution("ClothPlace-v0", [500], shifts=(0.03, 0.01))
    with pytest.raises(ValueError, match="seeds must name at least one seed"):
        goal_resolution("ClothPlace-v0", [])


def test_goal_resolution_equivalent_shift_interpolates():
    from benchmarks.goal_resolution import _equivalent_shift

    assert _equivalent_shift([0.01, 0.02], [0.2, 0.4], 0.3) == pytest.approx(0.015)
    assert _equivalent_shift([0.01, 0.02], [0.2, 0.4], 0.1) == pytest.approx(0.005)
    assert np.isnan(_equivalent_shift([0.01, 0.02], [0.2, 0.4], 0.5))


def test_next_goal_pairs_anchor_words_at_the_demonstrations_goal_frames(tmp_path):
    # a whole expert demonstration of the fold (lifted, upright, over, folded): each goal's frame is
    # where the recorded grippers pass nearest that goal's r*, in order, then the last frame
    from cloth_eval.dictionaries import goal_frames
    from how_policy.dictionary import VisualFeedbackDictionary

    path = collect(ENV, [0], "expert", tmp_path, "cloth/t-next-v0", ref_seeds=(), progress=False)
    trajs, meta = load_trajectories(path)
    (frames,) = goal_frames(trajs, meta)
    T = len(trajs[0])
    env = make_env(ENV, goal_mode="sequence")
    env.reset(seed=0)
    goals = env.unwrapped.goals
    env.close()
    assert frames.tolist() == sorted(set(frames.tolist())) and len(frames) == len(goals) and frames[-1] == T - 1
    start = 1
    for i, goal in zip(frames[:-1], goals[:-1]):  # nearest r* among the frames after the previous goal's
        d = np.linalg.norm(trajs[0].configs - goal.robot_grippers.ravel(), axis=1)
        assert start <= i < T - 1 and d[i] == d[start:T - 1].min() and d[i] < 0.1  # the noisy expert passes by
        start = i + 1
    out = tmp_path / "next.npz"
    assert build_dictionary.main(["--dataset", str(path), "--n-pairs", "60", "--n-words", "60", "--fit-frames", "4",
                                  "--pairs", "next", "--out", str(out), "--quiet"]) == 0
    vfd = VisualFeedbackDictionary.load(out)
    assert vfd.meta["pairs"] == "next" and vfd.meta["anchors"] == [frames.tolist()]
    # every word pairs a frame p with the first goal frame q after it: Δr = (r_p - r_q) / ((p - q) / C_fr)
    r, prev, candidates = trajs[0].configs, 0, []
    for q in frames:
        candidates += [(r[p] - r[q]) / ((p - q) / 10.0) for p in range(prev, q)]
        prev = q
    candidates = np.array(candidates)
    assert all(np.abs(candidates - w).max(axis=1).min() < 1e-5 for w in vfd.delta_r.astype(np.float64))

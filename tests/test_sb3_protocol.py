"""Every recipe's policy is a plain SB3 policy: ``evaluate_policy`` on a plain env, a 2-env
``DummyVecEnv`` and a 2-env :class:`cloth_envs.sb3_vec.ClothSB3VecEnv` takes, bit for bit, the
actions of :mod:`cloth_eval.episodes`' loop, with the policy built from an env that is then closed.

Each task runs its ``best`` recipe (goal mode, camera, env arguments, servo settings) with a small
dictionary (the protocol is under test here, not the dictionary's quality)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import DummyVecEnv

from cloth_envs.sb3_vec import ClothSB3VecEnv
from cloth_eval import recipes, sweep
from cloth_eval.envs import make_env
from cloth_eval.episodes import run_episode
from cloth_eval.policies import DICTIONARY_METHODS, make_policy

TASKS = sorted(recipes.RECIPES["best"])
STEPS = 10
SMALL = {"seeds": "0-9", "max_steps": 8, "n_pairs": 60, "n_words": 10, "fit_frames": 6}


@pytest.fixture(scope="module")
def jobs(tmp_path_factory) -> dict[str, dict[str, Any]]:
    """Each task's sweep job of the ``best`` recipe with :data:`SMALL` dictionaries, built."""
    cache = tmp_path_factory.mktemp("cache")
    out = {}
    for task in TASKS:
        entry = {"recipe": "best"}
        if recipes.recipe("best", task).method in DICTIONARY_METHODS:
            entry["dictionary"] = SMALL
        config = sweep.parse_config({"name": "protocol", "tasks": [task], "seeds": "2000", "methods": [entry],
                                     "conditions": [{"name": "default"}]})
        cell = sweep.make_plan(config, cache, cache=cache).cells[0]
        if cell.dictionary is not None:
            sweep.build_dictionary_file(cell.dictionary.payload(), progress=False)
        out[task] = cell.job
    return out


def _env_kwargs(job: dict[str, Any]) -> dict[str, Any]:
    return {**job["env_kwargs"], **({"goal_mode": job["goal_mode"]} if job["goal_mode"] else {})}


def _policy(job: dict[str, Any]) -> Any:
    """The job's policy, built from an env that is closed before the policy runs."""
    env = make_env(job["task"], **_env_kwargs(job))
    try:
        return make_policy(job["method"], env, **job["params"])
    finally:
        env.close()


def _loop_actions(job: dict[str, Any], seed: int | None, prime: int | None = None) -> np.ndarray:
    """The actions of cloth_eval's episode loop (after a reset with ``prime``, if given)."""
    env = make_env(job["task"], max_steps=STEPS, **_env_kwargs(job))
    try:
        if prime is not None:
            env.reset(seed=prime)
        actions: list[np.ndarray] = []
        run_episode(env, _policy(job), seed, on_step=lambda obs, action, *rest: actions.append(action.copy()))
    finally:
        env.close()
    return np.stack(actions)


def _sb3_actions(env: Any, policy: Any, n_envs: int) -> list[np.ndarray]:
    """Each env's actions in its first episode under ``evaluate_policy`` (one episode per env)."""
    taken: list[list[np.ndarray]] = [[] for _ in range(n_envs)]

    def record(local: dict[str, Any], _: dict[str, Any]) -> None:
        taken[local["i"]].append(np.array(local["actions"][local["i"]]))

    _, lengths = evaluate_policy(policy, env, n_eval_episodes=n_envs, callback=record, return_episode_rewards=True)
    assert sorted(lengths) == sorted(len(t) for t in taken)
    return [np.stack(t) for t in taken]


@pytest.mark.parametrize("task", TASKS)
def test_evaluate_policy_takes_the_episode_loops_actions(task, jobs):
    job = jobs[task]
    loop = {seed: _loop_actions(job, seed) for seed in (2000, 2001)}
    assert all(len(a) == STEPS for a in loop.values()) and not np.array_equal(loop[2000], loop[2001])
    kwargs = _env_kwargs(job)
    dummy = DummyVecEnv([lambda: make_env(task, max_steps=STEPS, **kwargs) for _ in range(2)])
    vector = ClothSB3VecEnv(task, 2, max_episode_steps=STEPS, **kwargs)
    for vec in (dummy, vector):
        vec.seed(2000)  # env i: seed 2000 + i
        try:
            got = _sb3_actions(vec, _policy(job), 2)
        finally:
            vec.close()
        assert np.array_equal(got[0], loop[2000]) and np.array_equal(got[1], loop[2001]), type(vec).__name__
    # a plain env: SB3 wraps it in a DummyVecEnv and resets it unseeded, so its generator goes on from
    # the reset before; cloth_eval's loop runs the same episode with seed=None after the same reset
    plain = make_env(task, max_steps=STEPS, **kwargs)
    plain.reset(seed=2002)
    try:
        got = _sb3_actions(plain, _policy(job), 1)[0]
    finally:
        plain.close()
    assert np.array_equal(got, _loop_actions(job, None, prime=2002))


def test_a_batched_predict_keeps_each_envs_episode(jobs):
    """One predict over two envs' observations gives each env the action it gets alone, and an
    episode start resets only the env that starts."""
    job = jobs["ClothPlace-v0"]  # keep_separation and pose_words read the configuration and the scene
    envs = [make_env(job["task"], **_env_kwargs(job)) for _ in range(2)]
    try:
        obs = [env.reset(seed=s)[0] for env, s in zip(envs, (2000, 2001))]
        alone = [_policy(job) for _ in envs]
        batched = _policy(job)
        for step in range(3):
            start = np.array([step == 0, step == 0])
            single = [p.predict(o, episode_start=start[:1])[0] for p, o in zip(alone, obs)]
            both, _ = batched.predict({k: np.stack([o[k] for o in obs]) for k in obs[0]}, episode_start=start)
            assert both.shape == (2, 6) and np.array_equal(both, np.stack(single))
            obs = [env.step(a)[0] for env, a in zip(envs, single)]
        assert len(batched.servos) == 2 and batched.servo is batched.servos[0]
        with pytest.raises(ValueError, match=r"episode_start: expected 2 entries"):
            batched.predict({k: np.stack([o[k] for o in obs]) for k in obs[0]}, episode_start=np.array([True]))
    finally:
        for env in envs:
            env.close()


def test_a_servo_refuses_an_env_without_the_episode_context(jobs):
    job = jobs["ClothFold-v0"]
    kwargs = {k: v for k, v in _env_kwargs(job).items() if k != "episode_context"}
    env = make_env(job["task"], **kwargs)
    try:
        with pytest.raises(ValueError, match=r"make the env with episode_context=True"):
            make_policy(job["method"], env, **job["params"])
        policy = _policy(job)
        obs, _ = env.reset(seed=0)
        with pytest.raises(ValueError, match=r"missing \['configuration'.*episode_context=True"):
            policy.predict(obs)
    finally:
        env.close()

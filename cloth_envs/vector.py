"""N cloth envs in one process, their physics stepped in parallel threads.

    envs = cloth_envs.vector.ClothVectorEnv("ClothFold-v0", 4, num_threads=2)
    envs = gym.make_vec("ClothFold-v0", 4, vectorization_mode="vector_entry_point")  # the same
    obs, infos = envs.reset(seed=0)          # env i gets seed 0 + i
    obs, rewards, terminated, truncated, infos = envs.step(envs.action_space.sample())

A :class:`gymnasium.vector.VectorEnv` with the behaviour of Gymnasium 1.x's ``SyncVectorEnv``
(autoreset ``NEXT_STEP``, vector infos with ``_key`` masks, ``reset(seed=int)`` seeding env i with
seed + i); its observations, rewards, flags and infos are bit for bit those of N ``gym.make`` envs.
:class:`cloth_envs.sb3_vec.ClothSB3VecEnv` adapts it to Stable-Baselines3's ``VecEnv`` (a module
of its own, since it imports SB3 and cloth_envs does not need SB3).

How: each env's step is split in three (:meth:`ClothEnv._step_targets`, ``_physics_step``,
``_finish_step``). Targets are computed in order in the calling thread (every action is checked
before any physics runs); then each env's physics, goal update, info and image run in its own
*lane*, a single-thread executor: env i lives in lane ``i % num_threads`` and is built, reset,
stepped, rendered and closed there only. An EGL context belongs to the thread that made it
current (MuJoCo's renderer makes it current on every render and never releases it), so pinning
each env to one thread lets the renders run in parallel too: ``mj_step`` releases the GIL, and
so does the render; odd lanes render on a second EGL display (:mod:`cloth_envs.egl`), since
llvmpipe rasterises one display's frames one at a time. Each env has its own MjModel and MjData
and runs exactly the code of a single env (hence identical results). What remains serial is the
Python of each step (targets, goals, infos, batching), which holds the GIL. The speed-ups, and why
``mujoco.rollout`` is not used, are in ``docs/environments.md`` ("Batched vector env").
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from copy import deepcopy
from functools import partial
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space, concatenate, create_empty_array, iterate

from cloth_envs import egl
from cloth_envs.env import ClothEnv
from cloth_envs.registry import TASKS
from cloth_envs.validation import check_choice, check_int

__all__ = ["ClothVectorEnv", "available_cores"]


def _physics_and_finish(env: ClothEnv, targets: Any) -> tuple[Any, float, bool, bool, dict]:
    return env._finish_step(env._physics_step(targets))


def available_cores() -> int:
    """CPU cores this process may run on (the affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _task_id(env_id: Any) -> str:
    """A registered cloth id; ``"cloth_envs:ClothFold-v0"`` is accepted like ``gym.make`` does."""
    name = env_id.split(":", 1)[1] if isinstance(env_id, str) and env_id.startswith("cloth_envs:") else env_id
    return check_choice("env_id", name, tuple(TASKS))


class ClothVectorEnv(VectorEnv):
    """``num_envs`` envs of ``env_id`` (made with ``gym.make(env_id, **env_kwargs)``), physics in
    ``num_threads`` threads (default: one per available core, at most ``num_envs``).

    ``env_kwargs`` go to every env (``max_episode_steps`` too: the time limit is kept here, with
    the same rule as Gymnasium's ``TimeLimit``). Observations are copies (``SyncVectorEnv``'s
    ``copy=True``). ``render()`` returns a tuple of every env's frame.
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, env_id: str, num_envs: int, num_threads: int | None = None, **env_kwargs: Any) -> None:
        env_id = _task_id(env_id)
        num_envs = check_int("num_envs", num_envs, minimum=1)
        if num_threads is None:
            num_threads = min(num_envs, available_cores())
        num_threads = check_int("num_threads", num_threads, minimum=1, maximum=num_envs)
        self.env_id = env_id
        self.num_envs = num_envs
        self.num_threads = num_threads
        self.envs: list[gym.Env] = []
        # One single-thread executor ("lane") per thread; env i lives in lane i % num_threads: it is
        # built, reset, stepped, rendered and closed there only, so its EGL context (made current
        # on every render and never released) is only ever current in that one thread.
        self._lanes: list[ThreadPoolExecutor] = []
        if num_threads > 1:
            self._lanes = [ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"cloth-lane{j}")
                           for j in range(num_threads)]
        try:
            self.envs = [self._in_lane(i, gym.make, env_id, **env_kwargs) for i in range(num_envs)]
        except BaseException:
            self.close()
            raise
        self._cloth: list[ClothEnv] = [env.unwrapped for env in self.envs]
        # Lanes alternate between two EGL displays: llvmpipe rasterises one display's frames one at a
        # time (cloth_envs.egl), so two lanes on one display would take turns at every render.
        for i, env in enumerate(self._cloth):
            if self._lanes and (i % num_threads) % 2:
                self._in_lane(i, env.sim.set_render_display, egl.SECOND_DISPLAY)
        first = self.envs[0]
        self.max_episode_steps: int | None = first.spec.max_episode_steps if first.spec is not None else None
        self.metadata = {**first.metadata, "autoreset_mode": AutoresetMode.NEXT_STEP}
        self.render_mode = first.render_mode
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._observations = create_empty_array(self.single_observation_space, num_envs)
        self._env_obs: list[Any] = [None] * num_envs
        self._elapsed = np.zeros(num_envs, dtype=np.int64)
        self._autoreset = np.zeros(num_envs, dtype=np.bool_)
        self._needs_reset = True

    def _in_lane(self, index: int, fn: Any, *args: Any, **kwargs: Any) -> Any:
        """``fn(*args, **kwargs)`` in env ``index``'s lane (here, with one thread)."""
        if not self._lanes:
            return fn(*args, **kwargs)
        return self._lanes[index % len(self._lanes)].submit(fn, *args, **kwargs).result()

    # ----------------------------------------------------------------- per-env parts (also for SB3)
    def reset_env(self, index: int, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset env ``index`` only: (observation, info), as its ``gym.make`` env would give."""
        obs, info = self._in_lane(index, self._cloth[index].reset, seed=seed, options=options)
        self._elapsed[index] = 0
        self._env_obs[index] = obs
        return obs, info

    def step_envs(self, actions: Any, indices: list[int]) -> list[tuple[Any, float, bool, bool, dict]]:
        """Step the envs ``indices`` with ``actions`` (one per index; nothing resets here): each
        one's (observation, reward, terminated, truncated, info), as its ``gym.make`` env gives."""
        cloth = [self._cloth[i] for i in indices]
        targets = [env._step_targets(a) for env, a in zip(cloth, actions)]  # all checks before any physics
        if not self._lanes or len(cloth) < 2:
            return [self._finish(i, _physics_and_finish(env, t)) for i, env, t in zip(indices, cloth, targets)]
        # Each env's physics, goal update, info and image run in its lane: mj_step and the render
        # release the GIL.
        futures = [self._lanes[i % len(self._lanes)].submit(_physics_and_finish, env, t)
                   for i, env, t in zip(indices, cloth, targets)]
        return [self._finish(i, f.result()) for i, f in zip(indices, futures)]

    def _finish(self, index: int, result: tuple[Any, float, bool, bool, dict]) -> tuple[Any, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = result
        self._elapsed[index] += 1
        if self.max_episode_steps is not None and self._elapsed[index] >= self.max_episode_steps:
            truncated = True  # gymnasium.wrappers.TimeLimit's rule
        self._env_obs[index] = obs
        return obs, reward, terminated, truncated, info

    def batched_observations(self) -> Any:
        """A copy of the current observations of every env, batched."""
        self._observations = concatenate(self.single_observation_space, self._env_obs, self._observations)
        return deepcopy(self._observations)

    # ----------------------------------------------------------------- VectorEnv API
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        elif isinstance(seed, (list, tuple)) and len(seed) == self.num_envs:
            seeds = list(seed)
        else:
            raise ValueError(f"seed must be None, an int (env i gets seed + i) or a list of {self.num_envs} "
                             f"seeds (num_envs), got {seed!r}")
        infos: dict[str, Any] = {}
        for i, s in enumerate(seeds):
            _, info = self.reset_env(i, seed=s, options=options)
            infos = self._add_info(infos, info, i)
        self._autoreset[:] = False
        self._needs_reset = False
        return self.batched_observations(), infos

    def step(self, actions: Any):
        if self._needs_reset:
            raise RuntimeError("call reset() before step()")
        actions = list(iterate(self.action_space, actions))
        if len(actions) != self.num_envs:
            raise ValueError(f"actions must hold one action per env ({self.num_envs}), got {len(actions)}")
        rewards = np.zeros(self.num_envs, dtype=np.float64)
        terminated = np.zeros(self.num_envs, dtype=np.bool_)
        truncated = np.zeros(self.num_envs, dtype=np.bool_)
        env_infos: list[dict[str, Any]] = [{}] * self.num_envs
        stepping = [i for i in range(self.num_envs) if not self._autoreset[i]]
        for i in np.flatnonzero(self._autoreset):  # NEXT_STEP: this step resets, reward 0, flags False
            _, env_infos[i] = self.reset_env(int(i))
        for i, (_, reward, term, trunc, info) in zip(stepping,
                                                     self.step_envs([actions[i] for i in stepping], stepping)):
            rewards[i], terminated[i], truncated[i], env_infos[i] = reward, term, trunc, info
        infos: dict[str, Any] = {}
        for i, info in enumerate(env_infos):
            infos = self._add_info(infos, info, i)
        self._autoreset = terminated | truncated
        return self.batched_observations(), rewards, terminated, truncated, infos

    def render(self) -> tuple[Any, ...]:
        return tuple(self._in_lane(i, env.render) for i, env in enumerate(self._cloth))

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """Call (or read) ``name`` on every env, like ``SyncVectorEnv.call`` (in the env's lane)."""
        results = []
        for i, env in enumerate(self.envs):
            attr = env.get_wrapper_attr(name)
            results.append(self._in_lane(i, attr, *args, **kwargs) if callable(attr) else attr)
        return tuple(results)

    def get_attr(self, name: str) -> tuple[Any, ...]:
        return self.call(name)

    def set_attr(self, name: str, values: Any) -> None:
        if not isinstance(values, (list, tuple)):
            values = [values] * self.num_envs
        if len(values) != self.num_envs:
            raise ValueError(f"values must hold one value per env ({self.num_envs}), got {len(values)}")
        for env, value in zip(self.envs, values):
            env.set_wrapper_attr(name, value)

    def close_extras(self, **kwargs: Any) -> None:
        for i, env in enumerate(self.envs):
            self._in_lane(i, env.close)  # the EGL context is freed in the thread that used it
        for lane in self._lanes:
            lane.shutdown(wait=True)
        self._lanes = []


def __getattr__(name: str) -> Any:
    # The registered vector_entry_point "cloth_envs.vector:make_<id>": gym.make_vec calls it with
    # num_envs and the env kwargs (num_threads included).
    if name.startswith("make_") and name[len("make_"):] in TASKS:
        return partial(ClothVectorEnv, name[len("make_"):])
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

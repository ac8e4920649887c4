"""Stable-Baselines3 ``VecEnv`` over :class:`cloth_envs.vector.ClothVectorEnv` (imports SB3).

    from cloth_envs.sb3_vec import ClothSB3VecEnv
    vec = ClothSB3VecEnv("ClothFold-v0", 4, num_threads=2)
    PPO("CnnPolicy", vec).learn(10_000)

SB3's semantics, as ``DummyVecEnv``: ``reset()`` returns the observations only (seeds from
``vec.seed(s)``: env i gets s + i, used once; options from ``set_options``); a finished env resets
in the same step, its last observation in ``infos[i]["terminal_observation"]``, and
``infos[i]["TimeLimit.truncated"]`` is ``truncated and not terminated``.
"""

from __future__ import annotations

from copy import deepcopy
from typing import Any, Sequence

import numpy as np
from stable_baselines3.common.vec_env import VecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn
from stable_baselines3.common.env_util import is_wrapped

from cloth_envs.vector import ClothVectorEnv


class ClothSB3VecEnv(VecEnv):
    """``ClothSB3VecEnv(env_id, num_envs, num_threads=None, **env_kwargs)``: the arguments of
    :class:`~cloth_envs.vector.ClothVectorEnv`, which is ``vec.venv``."""

    def __init__(self, env_id: str, num_envs: int, num_threads: int | None = None, **env_kwargs: Any) -> None:
        self.venv = ClothVectorEnv(env_id, num_envs, num_threads=num_threads, **env_kwargs)
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions: np.ndarray | None = None

    def reset(self) -> VecEnvObs:
        for i in range(self.num_envs):
            options = self._options[i] or None
            _, self.reset_infos[i] = self.venv.reset_env(i, seed=self._seeds[i], options=options)
        self.venv._needs_reset = False
        self._reset_seeds()
        self._reset_options()
        return self.venv.batched_observations()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("call step_async(actions) before step_wait()")
        if len(self._actions) != self.num_envs:
            raise ValueError(f"actions must hold one action per env ({self.num_envs}), got {len(self._actions)}")
        indices = list(range(self.num_envs))
        rewards = np.zeros(self.num_envs, dtype=np.float32)
        dones = np.zeros(self.num_envs, dtype=np.bool_)
        infos: list[dict[str, Any]] = []
        for i, (obs, reward, terminated, truncated, info) in enumerate(self.venv.step_envs(self._actions, indices)):
            rewards[i], dones[i] = reward, terminated or truncated
            info["TimeLimit.truncated"] = truncated and not terminated
            if dones[i]:
                info["terminal_observation"] = obs
                _, self.reset_infos[i] = self.venv.reset_env(i)
            infos.append(info)
        self._actions = None
        return self.venv.batched_observations(), rewards, dones, deepcopy(infos)

    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        return list(self.venv.render())

    def _envs(self, indices: Any) -> list:
        return [self.venv.envs[i] for i in self._get_indices(indices)]

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [env.get_wrapper_attr(attr_name) for env in self._envs(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        for env in self._envs(indices):
            setattr(env.unwrapped, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        """Each env's method, run in the env's thread (its renderer's EGL context lives there)."""
        idx = range(self.num_envs) if indices is None else ([indices] if isinstance(indices, int) else list(indices))
        return [self.venv._in_lane(i, self.venv.envs[i].get_wrapper_attr(method_name), *method_args, **method_kwargs)
                for i in idx]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [is_wrapped(env, wrapper_class) for env in self._envs(indices)]

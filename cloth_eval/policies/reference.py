"""The reference policies: blind or privileged methods to compare the servos with.

:class:`RandomPolicy` (i.i.d. uniform, or :class:`SmoothNoise`'s smooth random motion of the data
collection), :class:`ZeroPolicy` (holds still) and :class:`ExpertPolicy` (the scripted expert, which
reads the env's state). Each has SB3's ``predict``; :class:`RandomPolicy` takes the episode's seed
and :class:`ExpertPolicy` the episode's env at ``start_episode``.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

__all__ = ["ExpertPolicy", "RandomPolicy", "SmoothNoise", "ZeroPolicy"]


class SmoothNoise:
    """Seeded smooth random motion: a stationary AR(1) (discretised Ornstein-Uhlenbeck) process.

    ``x_t = a x_{t-1} + sqrt(1 - a²) σ ε_t`` with ``a = exp(-1/τ)``, ``ε_t ~ N(0, I)``, and
    ``x_0 ~ N(0, σ² I)``: every step has standard deviation ``σ`` and the correlation decays over
    ``τ`` steps, so the grippers drift smoothly instead of jittering.
    """

    def __init__(self, dim: int, std: float, tau: float, rng: np.random.Generator) -> None:
        if std < 0 or tau <= 0:
            raise ValueError(f"need std >= 0 and tau > 0, got std={std}, tau={tau}")
        self.dim, self.std, self.tau, self.rng = int(dim), float(std), float(tau), rng
        self.a = float(np.exp(-1.0 / self.tau))
        self.x: np.ndarray | None = None

    def reset(self) -> None:
        self.x = None

    def sample(self) -> np.ndarray:
        eps = self.rng.standard_normal(self.dim)
        if self.x is None:
            self.x = self.std * eps
        else:
            self.x = self.a * self.x + np.sqrt(1.0 - self.a**2) * self.std * eps
        return self.x.copy()


class RandomPolicy:
    """I.i.d. uniform actions in [-1, 1]^6 (or, ``smooth``, the AR(1) motion of the data
    collection), seeded per episode from the episode seed."""

    def __init__(self, smooth: bool = False, std: float = 0.6, tau: float = 10.0) -> None:
        self.smooth, self.std, self.tau = smooth, std, tau
        self.rng = np.random.default_rng(0)
        self.noise: SmoothNoise | None = None

    def start_episode(self, env: Any, seed: int | None, info: Mapping[str, Any] | None = None) -> None:
        if seed is None:
            raise ValueError("RandomPolicy draws its actions from the episode seed: run it with an integer seed")
        self.rng = np.random.default_rng([int(seed), 7])
        self.noise = SmoothNoise(6, self.std, self.tau, self.rng) if self.smooth else None

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if self.noise is not None:
            return np.clip(self.noise.sample(), -1, 1).astype(np.float32), None
        return self.rng.uniform(-1.0, 1.0, 6).astype(np.float32), None


class ZeroPolicy:
    """Holds still."""

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        return np.zeros(6, np.float32), None


class ExpertPolicy:
    """The privileged scripted expert of :mod:`cloth_envs.experts` behind the predict interface."""

    def start_episode(self, env: Any, seed: int, info: Mapping[str, Any] | None = None) -> None:
        from cloth_envs.experts import ScriptedExpert

        self.expert = ScriptedExpert(env)
        self.expert.reset()

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        if not hasattr(self, "expert"):
            raise RuntimeError("ExpertPolicy.predict before start_episode(env, seed, info): the expert reads the env")
        return self.expert.act(), None

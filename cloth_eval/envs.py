"""Env helpers of the evaluation layer: task ids, ``make_env`` and the control rate (a leaf module)."""

from __future__ import annotations

import json
from typing import Any


def task_name(env_id: str) -> str:
    """``"cloth_envs:ClothFold-v0"`` -> ``"ClothFold-v0"``."""
    return env_id.split(":")[-1]


def gym_id(env_id: str) -> str:
    """``"ClothFold-v0"`` -> ``"cloth_envs:ClothFold-v0"``: the form that ``gym.make`` resolves in any
    process (Gymnasium imports ``cloth_envs`` first), e.g. in forkserver workers that never
    imported it. Gymnasium 1.x has no entry-point plugin discovery, so a bare id needs
    ``import cloth_envs`` in the same process."""
    return env_id if ":" in env_id else f"cloth_envs:{env_id}"


def parse_env_kwargs(text: str | None, flag: str = "--env-kwargs") -> dict[str, Any] | None:
    """A CLI's JSON object of env arguments (None stays None); ``ValueError`` naming ``flag`` otherwise."""
    return parse_json(text, flag, dict, "a JSON object of env arguments")


def parse_json(text: str | None, flag: str, kind: type, what: str) -> Any:
    """A CLI flag's JSON value of type ``kind`` (None stays None); ``ValueError`` naming ``flag`` and ``what``
    it must be otherwise."""
    if text is None:
        return None
    try:
        out = json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"{flag} must be {what}, got {text!r} ({err})") from None
    if not isinstance(out, kind):
        raise ValueError(f"{flag} must be {what}, got {text!r}")
    return out


def make_env(env_id: str, max_steps: int | None = None, **kwargs: Any):
    """``gym.make`` of a cloth task (``"ClothFold-v0"`` or ``"cloth_envs:ClothFold-v0"``)."""
    import gymnasium as gym

    if max_steps is not None:
        kwargs["max_episode_steps"] = int(max_steps)
    if kwargs.get("goal_mode", "") is None:  # None: the task's own goal mode
        kwargs.pop("goal_mode")
    return gym.make(gym_id(env_id), **kwargs)


def control_rate_of(env) -> float:
    """Control steps per second of a (wrapped) env."""
    return float(env.unwrapped.metadata["render_fps"])

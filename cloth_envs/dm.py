"""Every registered cloth task as a dm_control environment (the ``dm_env`` interface).

Gymnasium stays the primary interface; this layer is built on its public API only, so it covers
whatever :data:`cloth_envs.TASKS` holds:

    from cloth_envs import dm
    env = dm.load("ClothFold-v0", seed=0)          # a dm_control.rl.control.Environment
    timestep = env.reset()                           # timestep.observation["pixels"]: 128x128x3 uint8
    timestep = env.step(env.action_spec().generate_value())
    env.physics.info["normalized_performance"], env.physics.info["is_success"]

Design: :class:`ClothPhysics` owns a ``gym.make(env_id)`` env and is a real
``dm_control.mujoco.Physics`` over that env's ``MjModel``/``MjData`` (wrapped, not copied), so named
indexing and the dm_control viewer see the live simulation. One physics step is one control step
of the Gymnasium env (``env.step(action)``: ``frame_skip`` MuJoCo steps), hence trajectories equal
Gymnasium's by construction and ``control_timestep()`` is the env's 1 / ``render_fps``.
:class:`ClothTask` only maps between the two interfaces.

- Action: ``BoundedArray`` from the Gymnasium action space (``(6,)`` float32 in [-1, 1]: the two
  robot grippers); the Gymnasium env clips and validates it.
- Observation: an ``OrderedDict`` per ``obs_mode``: ``"rgb"`` -> ``pixels`` (HxWx3 uint8);
  ``"rgb_goal"`` -> ``pixels``, ``goal_pixels``; ``"state"`` -> ``state`` (float32); the other modes
  keep the Gymnasium keys (``depth``, ``goal_depth``, ``point_cloud``, ``mask``; with ``cameras=``
  ``wide/pixels``, ``wide/depth``, ...), the current entries before the goal's. Metrics are not
  in the observation (an agent would read privileged state from them): they are in the side
  channel ``env.physics.info``, the Gymnasium ``info`` of the latest reset or step
  (``normalized_performance``, ``is_success``, the task's metric terms, ``sim_unstable``; at reset
  also ``goal_image``, ``goal_gripper_positions`` and the goal list).
- Reward: the Gymnasium reward, the task's ``normalized_performance``.
- Termination: a Gymnasium ``terminated`` gives a LAST step with discount 0; a truncation (the
  registered time limit, or an unstable simulation: ``env.physics.info["sim_unstable"]``) a LAST
  step with discount 1.
- Seeding: the first episode after :func:`load` is ``env.reset(seed=seed)``, each later one
  ``env.reset()`` (seed=None), which continues the env's own generator. So episode k equals the
  k-th ``reset`` of ``gym.make(env_id)`` after ``reset(seed=seed)``; ``seed=None`` draws fresh
  entropy as Gymnasium does. ``env.task.random`` is ``RandomState(seed)`` (the viewer's random
  policy draws from it).
- Rendering: ``physics.render`` (RGB, ``depth=True`` or ``segmentation=True``, from any scene
  camera) is the simulator's kept ``mujoco.Renderer`` (dm_control's own builds a new scene per call,
  and mixing the two renderers corrupted frames after one was closed).
"""

from __future__ import annotations

import collections
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

try:
    from dm_control.mujoco import Physics, wrapper
    from dm_control.rl import control
    from dm_control.suite import base
    from dm_env import specs
except ImportError as _err:  # pragma: no cover - exercised only without the extra
    raise ImportError("cloth_envs.dm needs dm_control: pip install 'cloth-servo-suite[dm]' "
                      "(dm-control==1.0.52; 1.0.50 fails on mujoco 4.0.1 models)") from _err

import cloth_envs

# Gymnasium observation keys renamed to the dm_control convention; a bare image Box is "pixels",
# any other bare Box "state".
_KEY_NAMES = {"image": "pixels", "goal_image": "goal_pixels"}


def _bound(values: np.ndarray) -> np.ndarray:
    """A scalar bound where all entries agree (a readable spec), else the array."""
    return values.flat[0] if (values == values.flat[0]).all() else values


def _array_spec(space: spaces.Space, name: str) -> specs.Array:
    if not isinstance(space, spaces.Box):
        raise TypeError(f"observation entry {name!r}: only Box spaces map to dm_env specs, got {space}")
    if np.isfinite(space.low).all() and np.isfinite(space.high).all():
        return specs.BoundedArray(space.shape, space.dtype, _bound(space.low), _bound(space.high), name=name)
    return specs.Array(space.shape, space.dtype, name=name)


def _is_image(space: spaces.Space) -> bool:
    return isinstance(space, spaces.Box) and space.dtype == np.uint8 and len(space.shape) == 3


def _dm_name(key: str) -> str:
    """The dm name of a Gymnasium key (``image`` -> ``pixels``, ``wide/goal_image`` -> ``wide/goal_pixels``)."""
    head, _, last = key.rpartition("/")
    return f"{head}/{_KEY_NAMES.get(last, last)}" if head else _KEY_NAMES.get(last, last)


def _entries(space: spaces.Space, keys: list[str] | None) -> list[tuple[str | None, str, spaces.Space]]:
    """(Gymnasium key or None for a bare space, dm name, sub-space) in the order of ``keys`` (the
    env's ``observation_layout.keys``; ``None``: the current image first, a bare space named by its kind)."""
    if isinstance(space, spaces.Dict):  # gymnasium sorts Dict keys: goal_image would come first
        keys = keys or sorted(space.spaces, key=lambda k: k != "image")
        return [(k, _dm_name(k), space.spaces[k]) for k in keys]
    name = keys[0] if keys else ("image" if _is_image(space) else "state")
    return [(None, _dm_name(name), space)]


def observation_spec_of(space: spaces.Space,
                        keys: list[str] | None = None) -> collections.OrderedDict[str, specs.Array]:
    """The dm_env observation spec for a Gymnasium observation space (see the module docstring)."""
    return collections.OrderedDict((name, _array_spec(sub, name)) for _, name, sub in _entries(space, keys))


def to_dm_observation(obs: Any, space: spaces.Space,
                      keys: list[str] | None = None) -> collections.OrderedDict[str, np.ndarray]:
    """A Gymnasium observation as the ordered dict of :func:`observation_spec_of`."""
    return collections.OrderedDict((name, np.asarray(obs if key is None else obs[key]))
                                   for key, name, _ in _entries(space, keys))


class ClothPhysics(Physics):
    """A ``dm_control.mujoco.Physics`` whose step is one control step of a Gymnasium cloth env.

    It wraps ``env.unwrapped.sim.model``/``.data`` without copying. ``set_control(action)`` stores
    the action, ``step()`` applies it with ``env.step``; ``observation``, ``reward``,
    ``terminated``, ``truncated`` and ``info`` hold what the latest reset or step returned.

    :param env: an env made by ``gym.make`` of a registered cloth task.
    """

    def __init__(self, env: gym.Env) -> None:
        self.env = env
        self.observation: Any = None
        self.reward = 0.0
        self.terminated = False
        self.truncated = False
        self.info: dict[str, Any] = {}
        self._action: np.ndarray | None = None
        super().__init__(wrapper.MjData(env.unwrapped.sim.data))

    def reset_episode(self, seed: int | None) -> None:
        """``env.reset(seed=seed)``; the result lands in :attr:`observation` and :attr:`info`."""
        self.observation, self.info = self.env.reset(seed=seed)
        self.reward, self.terminated, self.truncated = 0.0, False, False
        self._action = None

    def set_control(self, control: np.ndarray) -> None:
        self._action = np.array(control, copy=True)

    def step(self, nstep: int = 1) -> None:
        """``nstep`` control steps of the Gymnasium env with the action of :meth:`set_control`."""
        if self._action is None:
            raise RuntimeError("ClothPhysics.step: set_control(action) must come first (dm_control's "
                               "Task.before_step does it)")
        for _ in range(nstep):
            (self.observation, self.reward, self.terminated, self.truncated,
             self.info) = self.env.step(self._action)
            if self.terminated or self.truncated:
                break

    def timestep(self) -> float:
        """Seconds per physics step here, i.e. per Gymnasium control step (1 / ``render_fps``)."""
        return 1.0 / self.env.metadata["render_fps"]

    def render(self, height: int = 240, width: int = 320, camera_id: int | str = -1, overlays: tuple = (),
               depth: bool = False, segmentation: bool = False, scene_option: Any = None,
               render_flag_overrides: Any = None, scene_callback: Any = None) -> np.ndarray:
        """RGB uint8 (height, width, 3), or with ``depth`` float32 (height, width) metres, or with
        ``segmentation`` int32 (height, width, 2), through the simulator's kept renderers.

        ``camera_id``: -1 (dm_control's default) for the task camera, a camera name of
        :data:`cloth_envs.scene.CAMERAS` or its MuJoCo id. The rest of dm_control's options
        (overlays, scene options and callbacks) raise ValueError.
        """
        sim = self.env.unwrapped.sim
        names = {i: n for n, i in sim.camera_ids.items()}
        if camera_id != -1 and camera_id not in names and camera_id not in sim.camera_ids:
            raise ValueError(f"camera_id={camera_id!r}: choose -1 (the task camera), a name of {tuple(sim.camera_ids)} "
                             f"or an id of {tuple(names)}")
        camera = None if camera_id == -1 else names.get(camera_id, camera_id)
        extras = {"overlays": overlays, "scene_option": scene_option, "render_flag_overrides": render_flag_overrides,
                  "scene_callback": scene_callback}
        used = [k for k, v in extras.items() if v not in (None, False, ())]
        if used:
            raise ValueError("ClothPhysics.render supports RGB, depth and segmentation from a scene camera only; "
                             f"got {used}")
        if depth and segmentation:
            raise ValueError("only one of depth and segmentation can be True")
        if depth:
            return sim.render_depth(height, width, camera)
        if segmentation:
            return sim.render_segmentation(height, width, camera)
        return sim.render(height, width, camera)

    def close(self) -> None:
        self.env.close()


class ClothTask(base.Task):
    """Maps a Gymnasium cloth env (held by :class:`ClothPhysics`) onto dm_control's ``Task``.

    :param seed: the first episode's ``reset`` seed; later episodes continue the env's generator.
    """

    def __init__(self, seed: int | None = None) -> None:
        super().__init__(random=seed)
        self._next_seed = seed

    def initialize_episode(self, physics: ClothPhysics) -> None:
        physics.reset_episode(self._next_seed)
        self._next_seed = None
        super().initialize_episode(physics)

    def action_spec(self, physics: ClothPhysics) -> specs.BoundedArray:
        space = physics.env.action_space
        return _array_spec(space, "action")

    def observation_spec(self, physics: ClothPhysics) -> collections.OrderedDict[str, specs.Array]:
        return observation_spec_of(physics.env.observation_space, physics.env.unwrapped.observation_layout.keys)

    def get_observation(self, physics: ClothPhysics) -> collections.OrderedDict[str, np.ndarray]:
        return to_dm_observation(physics.observation, physics.env.observation_space,
                                 physics.env.unwrapped.observation_layout.keys)

    def get_reward(self, physics: ClothPhysics) -> float:
        return float(physics.reward)

    def get_termination(self, physics: ClothPhysics) -> float | None:
        if physics.terminated:
            return 0.0
        if physics.truncated:  # time limit or unstable simulation: bootstrap from the last state
            return 1.0
        return None


class ClothEnvironment(control.Environment):
    """``control.Environment`` that closes the Gymnasium env (its renderers) on :meth:`close`."""

    def close(self) -> None:
        self.physics.close()


def load(env_id: str, seed: int | None = None, **env_kwargs: Any) -> ClothEnvironment:
    """A registered cloth task as a dm_control environment (see the module docstring).

    :param env_id: a key of :data:`cloth_envs.TASKS`, e.g. ``"ClothFold-v0"``.
    :param seed: the first episode's seed: it equals ``gym.make(env_id).reset(seed=seed)``.
    :param env_kwargs: passed to ``gym.make`` (``obs_mode``, ``image_size``, ``material``, ...).
    """
    if env_id not in cloth_envs.TASKS:
        raise ValueError(f"env_id={env_id!r} is not a registered cloth task; choose one of {list(cloth_envs.TASKS)}")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ValueError(f"seed={seed!r} must be None or a non-negative int")
    physics = ClothPhysics(gym.make(env_id, **env_kwargs))
    # The time limit is the Gymnasium TimeLimit's (a truncation); legacy_step=False because
    # dm_control's legacy step applies mocap targets one substep late.
    return ClothEnvironment(physics, ClothTask(seed=seed), n_sub_steps=1, legacy_step=False)


__all__ = ["ClothEnvironment", "ClothPhysics", "ClothTask", "load", "observation_spec_of",
           "to_dm_observation"]

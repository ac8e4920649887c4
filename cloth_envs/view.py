"""Watch a cloth task in dm_control's interactive viewer.

    python -m cloth_envs.view ClothFold-v0 [--policy expert|random|zero] [--seed 0]

The viewer starts paused: press space to run, backspace to restart the episode, F1 for help. It
needs a display; without one this fails with a message naming ``xvfb-run`` and ``MUJOCO_GL``. The
viewer only works with GLFW rendering, so when ``MUJOCO_GL`` is anything else (``import cloth_envs``
sets ``egl`` by default, and mujoco fixes its backend at import) the command restarts itself once
with ``MUJOCO_GL=glfw``.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any, Callable

import numpy as np

import cloth_envs
from cloth_envs.display import require_display

VIEWER_POLICIES = ("expert", "random", "zero")  # the viewer's policies (--policy)


def viewer_policy(kind: str, env: Any) -> Callable[[Any], np.ndarray]:
    """A viewer policy (TimeStep -> action) for a :func:`cloth_envs.dm.load` environment.

    ``expert``: the task's :class:`~cloth_envs.experts.ScriptedExpert`; ``random``: uniform actions
    from ``env.task.random``; ``zero``: grippers hold still.
    """
    if kind not in VIEWER_POLICIES:
        raise ValueError(f"policy={kind!r}: choose one of {VIEWER_POLICIES}")
    spec = env.action_spec()
    if kind == "zero":
        return lambda timestep: np.zeros(spec.shape, spec.dtype)
    if kind == "random":
        return lambda timestep: env.task.random.uniform(spec.minimum, spec.maximum, spec.shape).astype(spec.dtype)
    expert = cloth_envs.ScriptedExpert(env.physics.env)

    def act(timestep: Any) -> np.ndarray:
        if timestep.first():  # new episode: new waypoints
            expert.reset()
        return expert.act()

    return act


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m cloth_envs.view", description=__doc__.split("\n\n")[0])
    parser.add_argument("env_id", help=f"a registered task: {', '.join(cloth_envs.TASKS)}")
    parser.add_argument("--policy", choices=VIEWER_POLICIES, default="expert")
    parser.add_argument("--seed", type=int, default=0, help="seed of the first episode")
    parser.add_argument("--width", type=int, default=1024)
    parser.add_argument("--height", type=int, default=768)
    args = parser.parse_args(argv)
    if args.env_id not in cloth_envs.TASKS:
        parser.error(f"env_id {args.env_id!r} is not registered; choose one of {list(cloth_envs.TASKS)}")
    if args.seed < 0:
        parser.error(f"--seed {args.seed} must be a non-negative int")
    return args


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    try:
        require_display("The dm_control viewer", "python -m cloth_envs.view " + " ".join(argv))
    except RuntimeError as err:  # the message says what to do; a traceback would bury it
        sys.exit(f"cloth_envs.view: {err}")
    if os.environ.get("MUJOCO_GL") != "glfw":
        print(f"cloth_envs.view: MUJOCO_GL={os.environ.get('MUJOCO_GL')!r}; the viewer needs glfw, "
              "restarting with MUJOCO_GL=glfw", file=sys.stderr, flush=True)
        env = {**os.environ, "MUJOCO_GL": "glfw"}
        # mujoco's egl/osmesa modules set PYOPENGL_PLATFORM on import; inherited, it makes the
        # viewer's PyOpenGL calls fail under GLX ("Attempt to retrieve context when no valid context").
        if env.get("PYOPENGL_PLATFORM", "").lower() in ("egl", "osmesa"):
            del env["PYOPENGL_PLATFORM"]
        os.execve(sys.executable, [sys.executable, "-m", "cloth_envs.view", *argv], env)
    from dm_control import viewer

    from cloth_envs import dm

    env = dm.load(args.env_id, seed=args.seed)
    policy = viewer_policy(args.policy, env)
    print(f"cloth_envs.view: {args.env_id} with the {args.policy} policy; press space to run", flush=True)
    viewer.launch(env, policy=policy, title=f"{args.env_id} ({args.policy})", width=args.width,
                  height=args.height)
    env.close()


if __name__ == "__main__":
    main()

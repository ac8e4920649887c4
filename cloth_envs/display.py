"""On-screen viewing: the display check shared by ``render_mode="human"`` and ``cloth_envs.view``.

Both need a window system. Without one, MuJoCo's GLFW fails deep inside with "Failed to create
window"; :func:`require_display` fails first with a message that says what to do instead.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from typing import Any


def display_available() -> bool:
    """Whether a window can be opened: always on macOS and Windows, on Linux if X11 or Wayland is set."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def require_display(feature: str, command: str) -> None:
    """Raise RuntimeError, naming Xvfb and MUJOCO_GL, unless :func:`display_available`.

    :param feature: what needs the display, for the message (e.g. ``"render_mode='human'"``).
    :param command: the user's command, shown prefixed with ``xvfb-run -a``.
    """
    if display_available():
        return
    raise RuntimeError(
        f"{feature} needs a display, and none is set (DISPLAY and WAYLAND_DISPLAY are empty). Run on a "
        f"desktop, or under a virtual X server: `xvfb-run -a {command}` (apt-get install xvfb). "
        f"Headless, use render_mode='rgb_array' with MUJOCO_GL=egl (or osmesa) instead; on-screen "
        f"viewing uses GLFW (MUJOCO_GL=glfw)."
    )


class PassiveViewer:
    """MuJoCo's passive viewer on a simulator's model and data, looking through its camera.

    :meth:`sync` shows the current state and then waits out the rest of the frame at ``fps``, so an
    episode plays at its control rate. Closing the window stops the updates, not the episode.

    :param sim: a :class:`~cloth_envs.simulator.ClothSimulator` (anything with ``model``, ``data``
        and ``camera_id``).
    :param fps: frames per second to play at.
    """

    def __init__(self, sim: Any, fps: float) -> None:
        require_display("render_mode='human'", "python your_script.py")
        self.sim = sim
        self.period = 1.0 / fps
        self._handle: Any = None
        self._threads: list[threading.Thread] = []
        self._last_sync = 0.0

    def sync(self) -> None:
        if self._handle is None:
            import mujoco
            import mujoco.viewer

            before = set(threading.enumerate())
            self._handle = mujoco.viewer.launch_passive(self.sim.model, self.sim.data,
                                                        show_left_ui=False, show_right_ui=False)
            self._threads = [t for t in threading.enumerate() if t not in before]
            with self._handle.lock():
                self._handle.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
                self._handle.cam.fixedcamid = self.sim.camera_id
        if not self._handle.is_running():
            return
        self._handle.sync()
        wait = self._last_sync + self.period - time.perf_counter()
        if wait > 0:
            time.sleep(wait)
        self._last_sync = time.perf_counter()

    def close(self) -> None:
        if self._handle is not None:
            self._handle.close()
            # Wait for the viewer's thread to tear its window down: exiting while it still runs
            # races GLFW's atexit terminate and can abort in libGLdispatch.
            for thread in self._threads:
                thread.join(timeout=5.0)
            self._handle = None

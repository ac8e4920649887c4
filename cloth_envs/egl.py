"""A second EGL display, so that renders in two threads do not queue for one software rasteriser.

Mesa's llvmpipe keeps one rasteriser per *screen*, i.e. per EGL display, behind one mutex: two
threads rendering with two contexts of MuJoCo's display take turns. A context on a second display
of the same driver (Mesa's surfaceless platform beside MuJoCo's device platform) has its own
rasteriser, and gives the same pixels (both are llvmpipe; ``tests/test_vector.py`` compares the
observations with single envs bit for bit). The speed-ups are in ``docs/environments.md``.

:class:`cloth_envs.vector.ClothVectorEnv` gives its second lane this display
(:meth:`ClothSimulator.set_render_display`); a single env never uses it. Where there is no such
display (not EGL, not Mesa, or the platform is missing), :func:`renderer` falls back to MuJoCo's
own context, which is correct and only slower in parallel.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import os
import threading
from typing import Any

import mujoco

__all__ = ["SECOND_DISPLAY", "renderer", "second_display_available"]

SECOND_DISPLAY = 1
"""The display slot of :func:`renderer` served by Mesa's surfaceless platform (0: MuJoCo's own)."""
_EGL_PLATFORM_SURFACELESS_MESA = 0x31DD

_lock = threading.Lock()
_second: Any = None  # the display, False once found missing
_second_alive = False  # initialized and not yet terminated (at exit, as MuJoCo's own display)
_second_context: type | None = None  # MuJoCo's GLContext bound to it, made on first use


def _egl() -> Any:
    if os.environ.get("MUJOCO_GL", "").lower() != "egl":
        return None
    try:
        import mujoco.egl as megl
    except ImportError:
        return None
    return megl


def _second_display() -> Any:
    """Mesa's surfaceless display, initialized once; ``None`` where it is missing or another driver
    than MuJoCo's display (the pixels could then differ)."""
    global _second
    with _lock:
        if _second is None:
            _second = False
            megl = _egl()
            if megl is not None:
                EGL = megl.EGL
                try:
                    if megl.EGL_DISPLAY is None:  # MuJoCo's display first: its driver is the reference
                        megl.GLContext(1, 1).free()
                    display = EGL.eglGetPlatformDisplayEXT(_EGL_PLATFORM_SURFACELESS_MESA,
                                                           EGL.EGL_DEFAULT_DISPLAY, None)
                    if display != EGL.EGL_NO_DISPLAY and EGL.eglInitialize(display, None, None) == EGL.EGL_TRUE:
                        vendor = EGL.eglQueryString(display, EGL.EGL_VENDOR)
                        if vendor and vendor == EGL.eglQueryString(megl.EGL_DISPLAY, EGL.EGL_VENDOR):
                            _second = display
                            _mark_alive()
                except Exception:  # noqa: BLE001  (no such platform: PyOpenGL raises GLError or others)
                    _second = False
        return _second or None


def _mark_alive() -> None:
    global _second_alive
    _second_alive = True
    atexit.register(_terminate_second)


def _terminate_second() -> None:
    """At exit, as ``mujoco.egl`` does for its display: renderers that are garbage-collected later
    (an env never closed) then free nothing instead of calling EGL functions that the interpreter's
    shutdown has already cleared ("TypeError: 'NoneType' object is not callable" on stderr)."""
    global _second_alive
    if _second_alive:
        _second_alive = False
        with contextlib.suppress(Exception):
            _egl().EGL.eglTerminate(_second)


def second_display_available() -> bool:
    """Whether :func:`renderer` can put a renderer on the second display."""
    return _second_display() is not None


def _context_class(display: Any) -> type:
    """MuJoCo's EGL ``GLContext`` bound to ``display`` (MuJoCo's uses its one module display)."""
    megl = _egl()
    EGL = megl.EGL

    class DisplayGLContext(megl.GLContext):
        def __init__(self, max_width: int, max_height: int) -> None:  # as MuJoCo's, on `display`
            self._context = None
            num_configs = ctypes.c_long()
            configs = (EGL.EGLConfig * 1)()
            EGL.eglReleaseThread()
            EGL.eglChooseConfig(display, megl.EGL_ATTRIBUTES, configs, 1, num_configs)
            if num_configs.value < 1:
                raise RuntimeError("EGL found no framebuffer configuration on the second display")
            EGL.eglBindAPI(EGL.EGL_OPENGL_API)
            self._context = EGL.eglCreateContext(display, configs[0], EGL.EGL_NO_CONTEXT, None)
            if not self._context:
                raise RuntimeError("cannot create an EGL context on the second display")

        def make_current(self) -> None:
            if not EGL.eglMakeCurrent(display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, self._context):
                raise RuntimeError("failed to make the EGL context current")

        @contextlib.contextmanager
        def as_current(self):  # used by Renderer.close only, in the thread that renders
            if self._context and _second_alive:
                self.make_current()
            yield

        def free(self) -> None:
            if self._context and _second_alive:
                current = EGL.eglGetCurrentContext()
                if current and self._context.address == current.address:
                    EGL.eglMakeCurrent(display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, EGL.EGL_NO_CONTEXT)
                    EGL.eglReleaseThread()
                EGL.eglDestroyContext(display, self._context)
            self._context = None

        def __del__(self) -> None:  # mujoco.Renderer frees it (its own subclass does the same)
            pass

    return DisplayGLContext


def renderer(model: mujoco.MjModel, height: int, width: int, display: int = 0) -> mujoco.Renderer:
    """``mujoco.Renderer(model, height, width)``, its GL context on display slot ``display``
    (0: MuJoCo's own; :data:`SECOND_DISPLAY`: the second display, or MuJoCo's where there is none)."""
    if display != SECOND_DISPLAY or _second_display() is None:
        return mujoco.Renderer(model, height, width)
    from mujoco.rendering.classic import gl_context

    global _second_context
    with _lock:  # mujoco.Renderer takes its context class from this module attribute
        if _second_context is None:
            _second_context = _context_class(_second)
        original = gl_context.GLContext
        gl_context.GLContext = _second_context
        try:
            return mujoco.Renderer(model, height, width)
        finally:
            gl_context.GLContext = original

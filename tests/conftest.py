"""Test-session set-up: headless rendering (``import cloth_envs``) and numba's compiled-code cache
under pytest's temporary folder."""

from __future__ import annotations

import os

import pytest

import cloth_envs  # noqa: F401  (sets MUJOCO_GL=egl and LP_NUM_THREADS=0 before a test module imports mujoco)


@pytest.hookimpl(trylast=True)  # after pytest's tmp_path plugin has set up its factory
def pytest_configure(config: pytest.Config) -> None:
    # how_policy.sparse compiles its Lasso path with numba (cache=True), whose cache would go next
    # to the module (how_policy/__pycache__); tests write only under pytest's temporary folder.
    # Set before any test module imports numba (collection comes after configure); xdist workers
    # inherit it and share one cache, so the kernel compiles once per run (about 6.5 s).
    if "NUMBA_CACHE_DIR" not in os.environ:
        os.environ["NUMBA_CACHE_DIR"] = str(config._tmp_path_factory.getbasetemp() / "numba-cache")

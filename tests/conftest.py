"""Test-session set-up: headless rendering (``import cloth_envs``) and numba's compiled-code cache
under pytest's temporary folder, filled once in the background while xdist's workers start."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

import cloth_envs  # noqa: F401  (sets MUJOCO_GL=egl and LP_NUM_THREADS=0 before a test module imports mujoco)

# One Lasso solve: compiles how_policy.sparse's numba kernel into NUMBA_CACHE_DIR.
_COMPILE = "import numpy as np; from how_policy.sparse import lasso_gram_homotopy as f; f(np.eye(2), np.ones(2), 0.1)"


@pytest.hookimpl(trylast=True)  # after pytest's tmp_path plugin has set up its factory
def pytest_configure(config: pytest.Config) -> None:
    # how_policy.sparse compiles its Lasso path with numba (cache=True), whose cache would go next
    # to the module (how_policy/__pycache__); tests write only under pytest's temporary folder.
    # Set before any test module imports numba (collection comes after configure); xdist workers
    # inherit it and share one cache.
    if "NUMBA_CACHE_DIR" not in os.environ:
        os.environ["NUMBA_CACHE_DIR"] = str(config._tmp_path_factory.getbasetemp() / "numba-cache")
    if getattr(config.option, "numprocesses", None) and not hasattr(config, "workerinput"):
        # xdist runs a worker per core: each worker's BLAS, OpenMP and torch use one thread (the
        # workers and their subprocesses inherit this), instead of one per core in every worker.
        for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")
        # The controller compiles the kernel (about 6.5 s) while the workers collect, so that each
        # worker loads it from the cache instead of compiling it again.
        config._numba_warmup = subprocess.Popen([sys.executable, "-c", _COMPILE], stdout=subprocess.DEVNULL)


def pytest_unconfigure(config: pytest.Config) -> None:
    warmup = getattr(config, "_numba_warmup", None)
    if warmup is not None:
        warmup.wait()

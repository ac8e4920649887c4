"""Where the work runs: :class:`LocalBackend` (spawned processes or this one) and
:class:`RayBackend` (Ray tasks), both with the same ``imap``."""

from __future__ import annotations

import contextlib
import os
import threading
import time
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

from cloth_eval.settings import BackendSettings


def _watch_parent(parent: int) -> None:
    """Worker initializer: exit when the sweep process is gone (a pool worker would otherwise
    wait forever on its queue after a SIGKILL of the sweep)."""
    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(3)

    threading.Thread(target=watch, daemon=True, name="sweep-parent-watch").start()


Outcome = tuple[int, Any, BaseException | None]


class LocalBackend:
    """Spawned worker processes (``workers`` >= 1) or this process (``workers`` = 0)."""

    name = "local"

    def __init__(self, workers: int = 2) -> None:
        self.workers = int(workers)
        self.pool = None

    def __enter__(self) -> "LocalBackend":
        if self.workers > 0:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            self.pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=mp.get_context("spawn"),
                                            initializer=_watch_parent, initargs=(os.getpid(),))
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
            self.pool = None

    def imap(self, fn: Callable[[Any], Any], payloads: Sequence[Any]) -> Iterator[Outcome]:
        """``(index, result, None)`` or ``(index, None, error)`` as each item finishes."""
        if self.pool is None:
            for i, p in enumerate(payloads):
                try:
                    yield i, fn(p), None
                except Exception as exc:  # noqa: BLE001 - reported per row
                    yield i, None, exc
            return
        from concurrent.futures import as_completed

        futures = {self.pool.submit(fn, p): i for i, p in enumerate(payloads)}
        try:
            for f in as_completed(futures):
                exc = f.exception()
                yield futures[f], (None if exc else f.result()), exc
        finally:
            for f in futures:
                f.cancel()


class RayBackend:
    """Ray tasks of one CPU each: a local instance with ``workers`` CPUs (default 2) or the cluster
    at ``address``; ``init_kwargs`` go to ``ray.init`` (e.g. ``_temp_dir``)."""

    name = "ray"

    def __init__(self, workers: int = 2, address: str | None = None,
                 init_kwargs: Mapping[str, Any] | None = None) -> None:
        self.workers = int(workers) or 2
        self.address = address
        self.init_kwargs = dict(init_kwargs or {})
        self.owned = False

    def __enter__(self) -> "RayBackend":
        try:
            import ray
        except ImportError:
            raise ImportError("backend 'ray' needs Ray: pip install 'cloth-servo-suite[ray]'") from None
        self.ray = ray
        if not ray.is_initialized():
            if self.address:
                ray.init(address=self.address, **self.init_kwargs)
            else:
                ray.init(num_cpus=self.workers, include_dashboard=False, **self.init_kwargs)
            self.owned = True
        self.remote = ray.remote(num_cpus=1, max_retries=0)(_call)
        if not self.address:
            here = _package_dir(None)
            there = ray.get(self.remote.remote(_package_dir, None))
            if there != here:
                raise RuntimeError(f"Ray workers import cloth_eval from {there}, this process from {here}: "
                                   "their rows would not come from this code (start Ray from this checkout)")
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.owned:
            self.ray.shutdown()
            self.owned = False

    def imap(self, fn: Callable[[Any], Any], payloads: Sequence[Any]) -> Iterator[Outcome]:
        ray = self.ray
        refs = {self.remote.remote(fn, p): i for i, p in enumerate(payloads)}
        pending = list(refs)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    try:
                        yield refs[ref], ray.get(ref), None
                    except Exception as exc:  # noqa: BLE001 - reported per row
                        yield refs[ref], None, exc
        finally:
            for ref in pending:
                with contextlib.suppress(Exception):
                    ray.cancel(ref, force=True)


def _call(fn: Callable[[Any], Any], payload: Any) -> Any:
    return fn(payload)


def _package_dir(_: Any) -> str:
    """The ``cloth_eval`` folder this process imports (a Ray task, so that workers can be compared)."""
    return str(Path(__file__).resolve().parents[1])


def make_backend(backend: str = "local", workers: int = 2, ray_address: str | None = None,
                 ray_init: Mapping[str, Any] | None = None):
    """The backend of these settings, checked by :class:`cloth_eval.settings.BackendSettings`'s rules."""
    on = BackendSettings(backend=backend, workers=workers, ray_address=ray_address)
    if on.backend == "ray":
        return RayBackend(on.workers, on.ray_address, ray_init)
    return LocalBackend(on.workers)

"""Result files and their provenance: JSON/CSV writers, file hashes, package versions, the git
revision, latency statistics, a stopwatch."""

from __future__ import annotations

import csv
import functools
import hashlib
import json
import os
import platform
import subprocess
import time
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np


def write_json(path: str | os.PathLike, obj: Any) -> None:
    """Write ``obj`` as indented JSON, atomically (a temporary file, then a rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(obj, indent=2, sort_keys=False, default=json_default) + "\n")
    os.replace(tmp, path)


def json_default(obj: Any) -> Any:
    """``json.dumps(default=...)`` for numpy scalars and arrays and paths."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON-serialisable: {type(obj).__name__}")


def write_csv(path: str | os.PathLike, rows: Sequence[dict[str, Any]]) -> None:
    """Rows as CSV; the columns are the union of the rows' keys in first-seen order."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: _csv_value(r.get(k)) for k in keys})


def _csv_value(v: Any) -> Any:
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}"
    if isinstance(v, (list, tuple, dict, np.ndarray)):
        return json.dumps(v, default=json_default)
    return v


class Stopwatch:
    """Accumulates durations (seconds) of ``with sw:`` blocks."""

    def __init__(self) -> None:
        self.times: list[float] = []

    def __enter__(self) -> "Stopwatch":
        self._t = time.perf_counter()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.times.append(time.perf_counter() - self._t)


def latency_summary(times_s: Iterable[float]) -> dict[str, float]:
    """``{"n", "mean_ms", "median_ms", "p95_ms", "max_ms"}`` of durations in seconds."""
    t = np.asarray(list(times_s), np.float64) * 1e3
    if t.size == 0:
        return {"n": 0}
    return {"n": int(t.size), "mean_ms": float(t.mean()), "median_ms": float(np.median(t)),
            "p95_ms": float(np.percentile(t, 95)), "max_ms": float(t.max())}


def file_sha256(path: str | os.PathLike) -> str:
    """SHA-256 (hex) of a file's bytes, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def package_versions(names: Iterable[str]) -> dict[str, str | None]:
    """Installed distribution versions (None when not installed), plus Python's."""
    from importlib import metadata

    versions: dict[str, str | None] = {"python": platform.python_version()}
    for name in names:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return versions


@functools.cache
def blas_kernels() -> str:
    """numpy's BLAS as loaded: library, version and the kernel set chosen for this CPU (threadpoolctl),
    e.g. ``"openblas 0.3.31.188.0 Haswell"``: one of the CPU-dependent parts of a servo's arithmetic
    (OpenCV's and numba's code paths depend on the CPU as well), whose rounding a closed loop amplifies.
    Read once per process (every sweep row records it)."""
    from threadpoolctl import threadpool_info

    libs = [i for i in threadpool_info() if i.get("user_api") == "blas"]
    own = [i for i in libs if "numpy" in str(i.get("filepath", ""))]  # numpy.libs/, not scipy.libs/
    info = (own or libs or [{}])[0]
    return " ".join(str(info[k]) for k in ("internal_api", "version", "architecture") if info.get(k)) or "unknown"


def git_revision(cwd: str | os.PathLike | None = None) -> str | None:
    """``git describe --always --dirty`` of the checkout (default: this package's), or None outside git."""
    cwd = cwd or Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty", "--abbrev=40"], cwd=cwd,
                             capture_output=True, text=True, timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None

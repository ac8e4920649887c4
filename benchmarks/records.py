"""Benchmark records: every figure with its unit, target and ratio, printed and written as JSON.

Each ``python -m benchmarks.perf <suite>`` builds one :class:`Record`, adds its figures with
:meth:`Record.add` while it measures, then calls :meth:`Record.finish`, which prints the figures
against their targets and writes the JSON record (``--json PATH``; default
``outputs/perf/<suite>-<UTC timestamp>.json``), so that runs can be compared over time. A new suite
(e.g. a ``vector`` suite) needs only::

    parser = argparse.ArgumentParser(...)
    records.add_json_argument(parser)
    args = parser.parse_args(argv)
    record = records.Record("vector")
    record.add("steps_per_s", 123.0, "steps/s", target=100.0, config={"n_envs": 4})
    record.finish(args.json)

and an entry in ``benchmarks.perf.SUITES``.

Ratio: value / target for a figure where higher is better (rates), target / value where lower is
better (times, memory), so that a ratio >= 1 always means the target is met. A figure without a
target has ``target`` and ``ratio`` null and prints "no target".
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterable

from cloth_eval.reports import git_revision, package_versions

DEFAULT_DIR = Path("outputs") / "perf"
BASE_PACKAGES = ("mujoco", "numpy")
FORMAT_VERSION = 1


@dataclass(frozen=True)
class Figure:
    """One measured figure.

    :param name: what was measured (unique within a record together with ``config``).
    :param value: the measured value.
    :param unit: its unit, e.g. ``"steps/s"``, ``"ms"``, ``"x real time"``.
    :param target: the value to meet, in the same unit, or None.
    :param higher_is_better: True for rates, False for times and memory.
    :param config: the configuration it was measured in (task, vertex count, image size, ...).
    """

    name: str
    value: float
    unit: str
    target: float | None = None
    higher_is_better: bool = True
    config: dict[str, Any] = field(default_factory=dict)

    @property
    def ratio(self) -> float | None:
        """>= 1 when the target is met; None without a target."""
        if self.target is None:
            return None
        if self.higher_is_better:
            return self.value / self.target
        return self.target / self.value if self.value else math.inf

    @property
    def label(self) -> str:
        cfg = " ".join(f"{k}={v}" for k, v in self.config.items())
        return f"{self.name} [{cfg}]" if cfg else self.name

    def line(self) -> str:
        """``label: value unit  (target T, ratio R)`` or ``(no target)``."""
        head = f"{self.label}: {self.value:.5g} {self.unit}"
        if self.target is None:
            return f"{head}  (no target)"
        sense = ">=" if self.higher_is_better else "<="
        met = "met" if self.ratio >= 1 else "NOT met"
        return f"{head}  (target {sense} {self.target:.4g}, ratio {self.ratio:.2f}, {met})"

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["ratio"] = self.ratio
        return d


def add_json_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--json PATH`` (where the record goes; default under outputs/perf/)."""
    parser.add_argument("--json", type=Path, default=None, metavar="PATH",
                        help=f"where to write the JSON record (default {DEFAULT_DIR}/<suite>-<UTC timestamp>.json)")


def machine() -> dict[str, Any]:
    """CPU count, load averages (1, 5, 15 min) now, platform."""
    try:
        load = list(os.getloadavg())
    except OSError:  # not available on this platform
        load = None
    return {"nproc": os.cpu_count(), "loadavg": load, "platform": platform.platform(),
            "processor": platform.machine()}


class Record:
    """The figures of one benchmark run and where it ran.

    :param suite: suite name (``envs``, ``features``, ``controller``, ``peer``, ...).
    :param packages: distributions to record beyond mujoco and numpy (e.g. ``("pybullet",)``).
    """

    def __init__(self, suite: str, packages: Iterable[str] = ()) -> None:
        if not suite or not suite.replace("_", "").isalnum():
            raise ValueError(f"suite must be a non-empty alphanumeric name, got {suite!r}")
        self.suite = suite
        self.started = datetime.now(timezone.utc)
        self.packages = package_versions(dict.fromkeys((*BASE_PACKAGES, *packages)))
        self.machine = machine()  # load average at the start
        self.revision = git_revision()
        self.figures: list[Figure] = []
        self.notes: dict[str, Any] = {}

    def add(self, name: str, value: float, unit: str, target: float | None = None,
            higher_is_better: bool = True, **config: Any) -> Figure:
        """Record one figure (``config``: the keyword arguments naming its configuration)."""
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"figure {name!r} value must be finite, got {value}")
        if target is not None and not (math.isfinite(target) and target > 0):
            raise ValueError(f"figure {name!r} target must be a positive finite number or None, got {target}")
        figure = Figure(name, value, unit, None if target is None else float(target), higher_is_better, config)
        if any(f.name == name and f.config == figure.config for f in self.figures):
            raise ValueError(f"figure {figure.label!r} was already recorded in this {self.suite!r} record")
        self.figures.append(figure)
        return figure

    def as_dict(self) -> dict[str, Any]:
        return {
            "format_version": FORMAT_VERSION,
            "suite": self.suite,
            "timestamp": self.started.isoformat(timespec="seconds"),
            "git_revision": self.revision,
            "packages": self.packages,
            "machine": self.machine,
            "loadavg_end": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
            "notes": self.notes,
            "figures": [f.as_dict() for f in self.figures],
        }

    def default_path(self) -> Path:
        return DEFAULT_DIR / f"{self.suite}-{self.started.strftime('%Y%m%dT%H%M%SZ')}.json"

    def write(self, path: Path | str | None = None) -> Path:
        """Write the JSON record (parents created); returns the path."""
        path = Path(path) if path is not None else self.default_path()
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.as_dict(), indent=2) + "\n")
        return path

    def summary(self) -> str:
        """Every figure against its target, one a line."""
        return "\n".join(f.line() for f in self.figures)

    def finish(self, path: Path | str | None = None) -> Path:
        """Print :meth:`summary`, write the record, print where it went."""
        print(f"\n{self.suite}: figures against their targets (ratio >= 1: met)")
        print(self.summary())
        out = self.write(path)
        print(f"record: {out}")
        return out

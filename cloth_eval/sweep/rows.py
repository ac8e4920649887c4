"""``rows.jsonl``: the typed :class:`Row` and :class:`Failure`, row keys, sealed rows, the append-only
store, the folder lock, reading rows back (and from their gzip archive; rows of format 1 read as format 2)."""

from __future__ import annotations

import contextlib
import dataclasses
import gzip
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping

from cloth_eval.reports import json_default
from cloth_eval.sweep.keys import ROW_FORMAT, ROW_FORMAT_1, digest
from cloth_eval.sweep.plan import Plan


@dataclass(frozen=True)
class Row:
    """One episode of a sweep: its key (task, ``label`` of the method entry, condition, seed, config hash),
    the registry ``method`` it ran, the outcome, what it ran with, and bookkeeping (times, versions,
    backend, git revision) that :data:`VOLATILE_FIELDS` names where it differs between runs."""

    task: str
    label: str
    condition: str
    seed: int
    config_hash: str
    method: str
    is_success: bool
    return_: float
    normalized_performance: float
    steps: int
    sim_unstable: bool
    params: Mapping[str, Any]
    env_kwargs: Mapping[str, Any]
    goal_mode: str
    metrics: Mapping[str, Any]
    versions: Mapping[str, Any]
    blas: Any
    wall_s: float
    latency_median_ms: float | None
    latency_first_ms: float | None
    git_revision: str | None = None
    backend: str | None = None
    finished_at: str | None = None

    def as_dict(self) -> dict[str, Any]:
        """The row as ``rows.jsonl`` holds it (before sealing: no format, no checksum)."""
        out = dataclasses.asdict(self)
        return {"return": out.pop("return_"), **out}


@dataclass(frozen=True)
class Failure:
    """What failed in a sweep: ``what`` (``"demonstrations"``, ``"dictionary"`` or ``"episode"``), on
    which task, and for an episode its key; ``error`` one line, ``traceback`` the whole."""

    what: str
    task: str
    error: str
    traceback: str | None = None
    label: str | None = None
    condition: str | None = None
    seed: int | None = None
    config_hash: str | None = None
    dataset_id: str | None = None

    def as_dict(self) -> dict[str, Any]:
        """The fields that are set (a line of ``failures.jsonl``)."""
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}


KEY_FIELDS = ("task", "label", "condition", "seed", "config_hash")
VOLATILE_FIELDS = ("wall_s", "latency_median_ms", "latency_first_ms", "finished_at", "backend", "git_revision",
                   "row_sha256")
"""Row fields that legitimately differ between two runs of the same row (times and bookkeeping)."""
ROWS_FILE = "rows.jsonl"


def row_key(row: Mapping[str, Any]) -> tuple:
    return tuple(row[k] for k in KEY_FIELDS)


def seal_row(row: Mapping[str, Any]) -> dict[str, Any]:
    """The row with its format and SHA-256 (over every other field)."""
    body = {k: v for k, v in row.items() if k != "row_sha256"}
    body["format"] = ROW_FORMAT
    return {**body, "row_sha256": digest(body)}


class RowStore:
    """The append-only ``rows.jsonl`` of a sweep folder; :meth:`open` reads it and repairs a
    half-written last line; :meth:`append` writes one sealed row (flush + fsync)."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.rows: list[dict[str, Any]] = []
        self.keys: set[tuple] = set()
        self.repaired_bytes = 0
        self.duplicates = 0

    def open(self) -> "RowStore":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if not self.path.exists():
            self.path.touch()
            _fsync_dir(self.path.parent)
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1
        if end < len(data):  # the last write was cut short: drop it, its episode runs again
            self.repaired_bytes = len(data) - end
            with open(self.path, "r+b") as fh:
                fh.truncate(end)
                fh.flush()
                os.fsync(fh.fileno())
        for row in _checked_rows(data[:end], self.path):
            k = row_key(row)
            if k in self.keys:
                self.duplicates += 1
                continue
            self.keys.add(k)
            self.rows.append(row)
        return self

    def __contains__(self, key: tuple) -> bool:
        return key in self.keys

    def append(self, row: Row | Mapping[str, Any]) -> dict[str, Any]:
        row = seal_row(row.as_dict() if isinstance(row, Row) else row)
        line = json.dumps(row, default=json_default) + "\n"
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
        self.keys.add(row_key(row))
        self.rows.append(row)
        return row

    def take(self, rows: Iterable[Mapping[str, Any]], keys: set[tuple]) -> int:
        """Append those of ``rows`` whose key is in ``keys`` and not yet in the store, as they are;
        returns how many."""
        taken = 0
        for row in rows:
            k = row_key(row)
            if k in keys and k not in self.keys:
                self.append(row)
                taken += 1
        return taken


def upgrade_row(row: Mapping[str, Any]) -> dict[str, Any]:
    """A row of format 1 (``method`` the label, ``registry_method`` the registry method) as format 2,
    sealed again; a row of format 2 as it is."""
    if row.get("format") != ROW_FORMAT_1:
        return dict(row)
    out = {("label" if k == "method" else "method" if k == "registry_method" else k): v for k, v in row.items()}
    return seal_row(out)


def _checked_rows(data: bytes, where: Path) -> Iterator[dict[str, Any]]:
    """The rows of ``rows.jsonl`` bytes, each checked for its format and ``row_sha256`` (format 1 rows
    upgraded to format 2, :func:`upgrade_row`)."""
    for lineno, line in enumerate(data.splitlines(), 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{where}:{lineno}: not a JSON row ({exc}); the file is damaged: "
                             "move it away or delete that line") from None
        if not isinstance(row, dict) or row.get("format") not in (ROW_FORMAT, ROW_FORMAT_1):
            raise ValueError(f"{where}:{lineno}: format {row.get('format') if isinstance(row, dict) else row!r}"
                             f", expected {ROW_FORMAT!r} (or {ROW_FORMAT_1!r})")
        if digest({k: v for k, v in row.items() if k != "row_sha256"}) != row.get("row_sha256"):
            raise ValueError(f"{where}:{lineno}: row_sha256 does not match the row; the file is damaged")
        yield upgrade_row(row)


def load_archived_rows(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Every row of a ``rows.jsonl`` or of its gzip copy ``rows.jsonl.gz`` (what
    ``benchmarks.publish`` commits), each checked for its format and ``row_sha256``."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"rows_from {str(path)!r} is not a file (a rows.jsonl or rows.jsonl.gz)")
    data = path.read_bytes()
    if path.suffix == ".gz":
        data = gzip.decompress(data)
    return list(_checked_rows(data, path))


def archive_rows(src: str | os.PathLike, dest: str | os.PathLike) -> None:
    """Write ``rows.jsonl`` ``src`` gzip-compressed to ``dest``, byte for byte the same for the same rows."""
    with open(dest, "wb") as raw, gzip.GzipFile(filename="", mode="wb", fileobj=raw, mtime=0) as fh:
        fh.write(Path(src).read_bytes())


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


@contextlib.contextmanager
def folder_lock(out: Path) -> Iterator[None]:
    """An exclusive ``flock`` on ``<out>/.sweep.lock`` (released by the kernel if the process dies)."""
    import fcntl

    out.mkdir(parents=True, exist_ok=True)
    fh = open(out / ".sweep.lock", "a+")
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RuntimeError(f"another sweep is writing to {out} (it holds {out / '.sweep.lock'}); "
                               "wait for it or use another --out") from None
        yield
    finally:
        fh.close()


def current_rows(plan: Plan, rows: Iterable[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The rows whose key belongs to the plan (current config hashes and seeds), in plan order."""
    keys = plan.keys()
    by_key = {row_key(r): r for r in rows if row_key(r) in keys}
    return [by_key[c.key(s)] for c in plan.cells for s in plan.seeds if c.key(s) in by_key]


def read_rows(path: str | os.PathLike) -> list[dict[str, Any]]:
    """Every valid row of a ``rows.jsonl`` (read only: a half-written last line is skipped, not cut)."""
    rows = []
    data = Path(path).read_bytes()
    for line in data[: data.rfind(b"\n") + 1].splitlines():
        if line.strip():
            rows.append(upgrade_row(json.loads(line)))
    return rows

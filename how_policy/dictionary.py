"""The visual feedback dictionary (Jia et al. 2018, Algorithm 2) and its file format.

A word is a pair ``(Δs, Δr)`` of a feature velocity and the end-effector velocity that caused
it, sampled from recorded trajectories::

    Δs = (s(I_p) - s(I_q)) / ((p - q) / C_fr),   Δr = (r_p - r_q) / ((p - q) / C_fr)

for random frame pairs ``p != q`` of one trajectory (``C_fr`` the frame rate, so both are per
second). K-means on the Δs of ``n_pairs`` samples gives ``n_words`` centres; the dictionary keeps,
for each cluster, the sampled word nearest its centre (members of different clusters are
distinct samples, so no word is repeated).

File format (``save``/``load``): one ``.npz`` with arrays ``delta_s`` (N, D) float32,
``delta_r`` (N, n_dof) float32 and ``header``, a 0-d unicode array holding JSON with
``format_version``, ``feature_config``, ``meta``, shapes and a SHA-256 of the arrays. It is read
with ``allow_pickle=False``.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from .common import as_float_array, canonical_json, feature_config_of

__all__ = ["FORMAT_VERSION", "VisualFeedbackDictionary", "build_dictionary", "sample_word_pairs"]

FORMAT_VERSION = 1
_KIND = "how_policy.VisualFeedbackDictionary"


def _digest(delta_s: np.ndarray, delta_r: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in (delta_s, delta_r):
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


@dataclass
class VisualFeedbackDictionary:
    """Words ``delta_s (N, D)`` / ``delta_r (N, n_dof)`` (float32, per second), the config of the
    feature that produced them and build metadata."""

    delta_s: np.ndarray
    delta_r: np.ndarray
    feature_config: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.delta_s = np.ascontiguousarray(as_float_array(self.delta_s, "delta_s", ndim=2, dtype=np.float32))
        self.delta_r = np.ascontiguousarray(as_float_array(self.delta_r, "delta_r", ndim=2, dtype=np.float32))
        if self.delta_s.shape[0] != self.delta_r.shape[0]:
            raise ValueError(
                f"delta_s has {self.delta_s.shape[0]} words but delta_r has {self.delta_r.shape[0]}"
            )
        if self.delta_s.shape[0] == 0 or self.delta_s.shape[1] == 0 or self.delta_r.shape[1] == 0:
            raise ValueError(f"empty dictionary: delta_s {self.delta_s.shape}, delta_r {self.delta_r.shape}")
        if self.feature_config is None:
            self.feature_config = {}
        if not isinstance(self.feature_config, dict) or not isinstance(self.meta, dict):
            raise ValueError("feature_config and meta must be dicts")
        canonical_json(self.feature_config)  # JSON-serialisable, or ValueError
        canonical_json(self.meta)

    # ------------------------------------------------------------------ properties
    @property
    def n_words(self) -> int:
        return int(self.delta_s.shape[0])

    @property
    def feature_dim(self) -> int:
        return int(self.delta_s.shape[1])

    @property
    def n_dof(self) -> int:
        return int(self.delta_r.shape[1])

    # ------------------------------------------------------------------ checks
    def check_feature(self, feature_or_config: Any) -> None:
        """Raise ``ValueError`` if a feature (object with ``config()``, or a config dict) differs
        from the one the dictionary was built with. A dictionary without a stored config
        accepts any feature."""
        if not self.feature_config:
            return
        other = feature_config_of(feature_or_config)
        a = json.loads(canonical_json(self.feature_config))
        b = json.loads(canonical_json(other))
        if a != b:
            keys = sorted(set(a) | set(b))
            diff = [k for k in keys if a.get(k, "<missing>") != b.get(k, "<missing>")]
            shown = ", ".join(f"{k}: {a.get(k, '<missing>')!r} != {b.get(k, '<missing>')!r}" for k in diff[:5])
            raise ValueError(f"feature config does not match the dictionary's (dictionary != given): {shown}")

    # ------------------------------------------------------------------ I/O
    def header(self) -> dict:
        """The JSON header written by :meth:`save`."""
        return {
            "kind": _KIND,
            "format_version": FORMAT_VERSION,
            "n_words": self.n_words,
            "feature_dim": self.feature_dim,
            "n_dof": self.n_dof,
            "feature_config": self.feature_config,
            "meta": self.meta,
            "sha256": _digest(self.delta_s, self.delta_r),
        }

    def save(self, path: str | os.PathLike) -> None:
        """Write the dictionary to ``path`` (an ``.npz`` file; the name is used as given)."""
        header = json.dumps(self.header(), sort_keys=True)
        path = os.fspath(path)
        tmp = path + ".tmp"
        with open(tmp, "wb") as fh:
            np.savez(fh, delta_s=self.delta_s, delta_r=self.delta_r, header=np.array(header))
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: str | os.PathLike, feature: Any = None) -> "VisualFeedbackDictionary":
        """Read a dictionary written by :meth:`save` and validate it.

        ``feature``: optional feature object (or config dict) that will be used with the
        dictionary; a mismatch with the stored feature config raises ``ValueError``.
        Raises ``ValueError`` for a corrupt or truncated file, a missing key, another format
        version, inconsistent shapes, non-finite values or a checksum mismatch.
        """
        path = os.fspath(path)
        if not os.path.exists(path):
            raise FileNotFoundError(f"no dictionary file at {path!r}")
        try:
            z = np.load(path, allow_pickle=False)
            if not isinstance(z, np.lib.npyio.NpzFile):
                raise ValueError(f"{path}: not a visual feedback dictionary (an .npy array, missing key(s))")
            with z:
                keys = set(z.files)
                missing = {"delta_s", "delta_r", "header"} - keys
                if missing:
                    raise ValueError(f"{path}: not a visual feedback dictionary, missing key(s) {sorted(missing)}")
                header_arr = z["header"]
                delta_s = z["delta_s"]
                delta_r = z["delta_r"]
        except ValueError as exc:
            if "missing key" in str(exc):
                raise
            raise ValueError(f"{path}: corrupt or unreadable dictionary file ({exc})") from exc
        except (OSError, EOFError, zipfile.BadZipFile, KeyError) as exc:
            raise ValueError(f"{path}: corrupt or truncated dictionary file ({type(exc).__name__}: {exc})") from exc
        if header_arr.shape != () or header_arr.dtype.kind != "U":
            raise ValueError(f"{path}: header is not a JSON string")
        try:
            header = json.loads(str(header_arr))
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: header is not valid JSON ({exc})") from exc
        if not isinstance(header, dict):
            raise ValueError(f"{path}: header is not a JSON object")
        for key in ("kind", "format_version", "n_words", "feature_dim", "n_dof", "feature_config", "meta", "sha256"):
            if key not in header:
                raise ValueError(f"{path}: header is missing key {key!r}")
        if header["kind"] != _KIND:
            raise ValueError(f"{path}: not a visual feedback dictionary (kind {header['kind']!r})")
        if header["format_version"] != FORMAT_VERSION:
            raise ValueError(
                f"{path}: unsupported format version {header['format_version']!r} (this code reads {FORMAT_VERSION})"
            )
        for name, arr in (("delta_s", delta_s), ("delta_r", delta_r)):
            if arr.dtype != np.float32 or arr.ndim != 2:
                raise ValueError(f"{path}: {name} must be a 2-D float32 array, got {arr.dtype} {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{path}: {name} contains NaN or infinite values")
        want_s = (header["n_words"], header["feature_dim"])
        want_r = (header["n_words"], header["n_dof"])
        if delta_s.shape != want_s or delta_r.shape != want_r:
            raise ValueError(
                f"{path}: inconsistent shapes: delta_s {delta_s.shape} (header {want_s}), "
                f"delta_r {delta_r.shape} (header {want_r})"
            )
        if _digest(delta_s, delta_r) != header["sha256"]:
            raise ValueError(f"{path}: checksum mismatch, the arrays were modified or corrupted")
        out = cls(delta_s, delta_r, dict(header["feature_config"] or {}), dict(header["meta"]))
        if feature is not None:
            out.check_feature(feature)
        return out


def sample_word_pairs(
    lengths: Sequence[int], n_pairs: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n_pairs`` random frame pairs ``(k, p, q)`` with ``p != q`` inside trajectory ``k``,
    uniform over all such ordered pairs."""
    T = np.asarray(lengths, dtype=np.int64)
    w = (T * (T - 1)).astype(np.float64)
    if w.sum() <= 0:
        raise ValueError("need at least one trajectory with 2 or more frames")
    k = rng.choice(T.size, size=n_pairs, p=w / w.sum())
    Tk = T[k]
    p = rng.integers(0, Tk)
    q = rng.integers(0, Tk - 1)
    q = q + (q >= p)  # uniform over the other frames
    return k, p, q


def build_dictionary(
    features: Sequence[np.ndarray],
    configs: Sequence[np.ndarray],
    n_pairs: int,
    n_words: int,
    frame_rate: float,
    rng: np.random.Generator,
    feature_config: dict | None = None,
    *,
    kmeans_n_init: int = 1,
) -> VisualFeedbackDictionary:
    """Algorithm 2: sample ``n_pairs`` words from trajectories, cluster Δs with K-means into
    ``n_words`` centres and keep the sampled word nearest each centre.

    ``features[k]`` (T_k, D) are ``s(I_t)``, ``configs[k]`` (T_k, n_dof) are ``r_t`` for the same
    frames, ``frame_rate`` is ``C_fr`` (frames per second). K-means is seeded from ``rng``.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError("rng must be a numpy.random.Generator")
    if isinstance(features, np.ndarray) and features.ndim == 2:
        features = [features]
    if isinstance(configs, np.ndarray) and configs.ndim == 2:
        configs = [configs]
    feats = [as_float_array(f, f"features[{i}]", ndim=2, dtype=np.float32) for i, f in enumerate(features)]
    confs = [as_float_array(c, f"configs[{i}]", ndim=2, dtype=np.float64) for i, c in enumerate(configs)]
    if not feats or len(feats) != len(confs):
        raise ValueError(
            f"need the same nonzero number of feature and config trajectories, got {len(feats)} and {len(confs)}"
        )
    D, n_dof = feats[0].shape[1], confs[0].shape[1]
    for i, (f, c) in enumerate(zip(feats, confs)):
        if f.shape[1] != D or c.shape[1] != n_dof:
            raise ValueError(
                f"trajectory {i}: feature dim {f.shape[1]} / config dim {c.shape[1]}, expected {D} / {n_dof}"
            )
        if f.shape[0] != c.shape[0]:
            raise ValueError(f"trajectory {i}: {f.shape[0]} feature frames but {c.shape[0]} configurations")
    if int(n_pairs) != n_pairs or int(n_words) != n_words or not 1 <= n_words <= n_pairs:
        raise ValueError(f"need integers 1 <= n_words <= n_pairs, got n_words={n_words}, n_pairs={n_pairs}")
    n_pairs, n_words = int(n_pairs), int(n_words)
    if not (np.isfinite(frame_rate) and frame_rate > 0):
        raise ValueError(f"frame_rate must be positive, got {frame_rate}")
    fcfg = {} if feature_config is None else dict(feature_config)
    canonical_json(fcfg)

    k, p, q = sample_word_pairs([f.shape[0] for f in feats], n_pairs, rng)
    dt = (p - q) / float(frame_rate)
    ds = np.empty((n_pairs, D), dtype=np.float32)
    dr = np.empty((n_pairs, n_dof), dtype=np.float64)
    for i in range(len(feats)):
        m = k == i
        if m.any():
            ds[m] = (feats[i][p[m]] - feats[i][q[m]]) / dt[m, None].astype(np.float32)
            dr[m] = (confs[i][p[m]] - confs[i][q[m]]) / dt[m, None]
    n_samples = n_pairs
    if n_words < n_pairs:
        from sklearn.cluster import KMeans

        seed = int(rng.integers(0, 2**31 - 1))
        km = KMeans(n_clusters=n_words, n_init=kmeans_n_init, random_state=seed).fit(ds)
        labels, centres = km.labels_, km.cluster_centers_
        chosen = []
        for c in range(n_words):
            members = np.flatnonzero(labels == c)
            if members.size == 0:  # pragma: no cover - scikit-learn relocates empty clusters
                continue
            dist = np.sum((ds[members] - centres[c]) ** 2, axis=1)
            chosen.append(int(members[np.argmin(dist)]))
        idx = np.array(sorted(chosen))
    else:
        seed = None
        idx = np.arange(n_pairs)
    meta = {
        "algorithm": "jia2018_alg2",
        "n_pairs": n_samples,
        "n_words_requested": n_words,
        "n_words": int(idx.size),
        "frame_rate": float(frame_rate),
        "kmeans_seed": seed,
        "kmeans_n_init": int(kmeans_n_init),
        "n_trajectories": len(feats),
        "n_frames": int(sum(f.shape[0] for f in feats)),
        "feature_dim": int(D),
        "n_dof": int(n_dof),
    }
    return VisualFeedbackDictionary(ds[idx], dr[idx].astype(np.float32), fcfg, meta)

"""The visual feedback dictionary (Jia et al. 2018, Algorithm 2) and its file format.

A word is a pair ``(Δs, Δr)`` of a feature velocity and the end-effector velocity that caused
it, sampled from recorded trajectories:

    Δs = (s(I_p) - s(I_q)) / ((p - q) / C_fr),   Δr = (r_p - r_q) / ((p - q) / C_fr)

for random frame pairs ``p != q`` of one trajectory (``C_fr`` the frame rate, so both are per
second): ``pairs="random"``, the paper's Algorithm 2. With ``pairs="final"`` every sample pairs a
frame with its trajectory's last frame (``q = T - 1``, ``p`` uniform over the others), so that a
word is ``(s - s*, r - r*)`` toward the state the demonstration ends in, the paper's definition of a
word (its section "Visual Feedback Dictionary": ``Δs = s - s*``, ``Δr = r - r*``). With
``pairs="next"`` ``q`` is the first of the trajectory's ``anchors`` (goal frames, increasing, the
last frame last) after ``p``: a word then points at the next goal of a goal sequence, as the servo is
asked to move (``"final"`` is ``"next"`` with the last frame as the only anchor: the same draws).
K-means on the Δs of ``n_pairs`` samples gives ``n_words`` centres; the dictionary keeps, for each
cluster, the sampled word nearest its centre (members of different clusters are distinct samples,
so no word is repeated; with ``"final"`` or ``"next"`` a trajectory of T frames has only T - 1
distinct samples, so some samples repeat). With ``kmeans_dims`` the samples are clustered on their
first ``kmeans_dims`` principal components (a seeded randomized PCA), where K-means costs a
fraction of the full feature space's, and the nearest sample is found there; the kept words are
still the full samples.

Goal-local words (``local_stride``, optional): besides the N words, the final pairs of every
``local_stride``-th frame of every trajectory, counted back from its last (``local_delta_s`` (L, D),
``local_delta_r`` (L, n_dof), ``local_group`` (L,), the trajectory of each), and the feature of each
trajectory's last frame (``group_goals`` (G, D)). A servo can then code the error to a goal over the
words of the demonstrations that ended nearest that goal (:meth:`VisualFeedbackDictionary.local_words`,
``DictionaryServoPolicy(local_demos=...)``): the dictionary's features are laid out on image grids, so
a small displacement at one goal shows in other cells than at another goal, and words from far goals
do not point the way there.

File format (``save``/``load``): one ``.npz`` with arrays ``delta_s`` (N, D) float32,
``delta_r`` (N, n_dof) float32, the four goal-local arrays if present, and ``header``, a 0-d
unicode array holding JSON with ``format_version``, ``feature_config``, ``meta``, shapes and a
SHA-256 over the arrays and every other header field (all of them change behaviour: a changed
feature config changes the actions). It is read with ``allow_pickle=False``, and every header
field is type-checked.

Loading: ``VisualFeedbackDictionary.load(path)`` then ``dictionary.make_feature()`` (the feature
stored in the file, fitted foreground included). A feature passed to ``load`` must match it.
"""

from __future__ import annotations

import hashlib
import json
import os
import zipfile
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from .validation import check_float_array, canonical_json, feature_config_of

__all__ = ["FORMAT_VERSION", "LOCAL_ARRAYS", "PAIRINGS", "VisualFeedbackDictionary", "build_dictionary",
           "goal_local_words", "sample_word_pairs"]

# 2: the checksum covers the header and the arrays; version 1 files (arrays only) are refused.
FORMAT_VERSION = 2
PAIRINGS = ("random", "final", "next")  # how build_dictionary pairs frames into samples (module doc)
_KIND = "how_policy.VisualFeedbackDictionary"
_HEADER_TYPES: dict[str, tuple[type, str]] = {
    "kind": (str, "a string"),
    "format_version": (int, "an integer"),
    "n_words": (int, "a positive integer"),
    "feature_dim": (int, "a positive integer"),
    "n_dof": (int, "a positive integer"),
    "feature_config": (dict, "a JSON object"),
    "meta": (dict, "a JSON object"),
    "sha256": (str, "a 64-digit hex string"),
}


LOCAL_ARRAYS = ("local_delta_s", "local_delta_r", "local_group", "group_goals")
"""The optional goal-local arrays of a dictionary file (module doc), all or none."""


def _digest(delta_s: np.ndarray, delta_r: np.ndarray, header: dict, local: Sequence[np.ndarray] = ()) -> str:
    """SHA-256 of the header (all fields but ``sha256``, canonical JSON) and of the arrays (the
    goal-local ones after the words; files without them hash as before they existed)."""
    h = hashlib.sha256()
    h.update(canonical_json({k: v for k, v in header.items() if k != "sha256"}).encode())
    for a in (delta_s, delta_r, *local):
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _config_differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    """Dotted names of the fields where two JSON values differ (no values: they can be arrays)."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            name = f"{prefix}.{k}" if prefix else str(k)
            if k not in a or k not in b:
                out.append(f"{name} ({'missing in the dictionary' if k not in a else 'missing in the given'})")
            else:
                out.extend(_config_differences(a[k], b[k], name))
        return out
    return [] if a == b else [prefix or "<root>"]


def _upgraded(cfg: Any) -> Any:
    """A how_policy feature config in today's form (:func:`how_policy.features.upgrade_config`: a
    config written before ``segmentation`` existed is the colour mixture's); other configs unchanged."""
    from .features import upgrade_config

    try:
        return upgrade_config(cfg)
    except (ValueError, TypeError, KeyError):
        return cfg


def _check_header_fields(header: dict, path: str) -> None:
    for key, (typ, allowed) in _HEADER_TYPES.items():
        if key not in header:
            raise ValueError(f"{path}: header is missing key {key!r}")
        value = header[key]
        ok = isinstance(value, typ) and not isinstance(value, bool)
        if ok and key in ("n_words", "feature_dim", "n_dof"):
            ok = value >= 1
        if ok and key == "sha256":
            ok = len(value) == 64 and all(c in "0123456789abcdef" for c in value)
        if not ok:
            shown = repr(value) if len(repr(value)) <= 60 else f"a {type(value).__name__}"
            raise ValueError(f"{path}: header field {key!r} must be {allowed}, got {shown}")


def _is_npy(path: str) -> bool:
    with open(path, "rb") as fh:
        return fh.read(6) == b"\x93NUMPY"


@dataclass
class VisualFeedbackDictionary:
    """Words ``delta_s (N, D)`` / ``delta_r (N, n_dof)`` (float32, per second), the config of the
    feature that produced them and build metadata; optionally the goal-local words
    (``local_delta_s``, ``local_delta_r``, ``local_group``, ``group_goals``, see the module doc)."""

    delta_s: np.ndarray
    delta_r: np.ndarray
    feature_config: dict = field(default_factory=dict)
    meta: dict = field(default_factory=dict)
    local_delta_s: np.ndarray | None = None
    local_delta_r: np.ndarray | None = None
    local_group: np.ndarray | None = None
    group_goals: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.delta_s = np.ascontiguousarray(check_float_array(self.delta_s, "delta_s", ndim=2, dtype=np.float32))
        self.delta_r = np.ascontiguousarray(check_float_array(self.delta_r, "delta_r", ndim=2, dtype=np.float32))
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
        given = [getattr(self, k) is not None for k in LOCAL_ARRAYS]
        if any(given) and not all(given):
            raise ValueError(f"goal-local words need all of {list(LOCAL_ARRAYS)}, got only "
                             f"{[k for k, g in zip(LOCAL_ARRAYS, given) if g]}")
        if all(given):
            ls = check_float_array(self.local_delta_s, "local_delta_s", ndim=2, dtype=np.float32)
            lr = check_float_array(self.local_delta_r, "local_delta_r", ndim=2, dtype=np.float32)
            gg = check_float_array(self.group_goals, "group_goals", ndim=2, dtype=np.float32)
            grp = np.asarray(self.local_group)
            if grp.ndim != 1 or grp.dtype.kind not in "iu":
                raise ValueError(f"local_group must be a 1-D integer array, got {grp.dtype} {grp.shape}")
            if ls.shape[1] != self.feature_dim or gg.shape[1] != self.feature_dim or lr.shape[1] != self.n_dof:
                raise ValueError(f"goal-local arrays do not match the words: local_delta_s {ls.shape}, group_goals "
                                 f"{gg.shape} (feature dim {self.feature_dim}), local_delta_r {lr.shape} "
                                 f"(n_dof {self.n_dof})")
            if not ls.shape[0] == lr.shape[0] == grp.shape[0] or ls.shape[0] == 0 or gg.shape[0] == 0:
                raise ValueError(f"goal-local arrays: {ls.shape[0]} local_delta_s, {lr.shape[0]} local_delta_r, "
                                 f"{grp.shape[0]} local_group rows, {gg.shape[0]} group_goals; need the same "
                                 "nonzero number of words and at least one group")
            if grp.min() < 0 or grp.max() >= gg.shape[0]:
                raise ValueError(f"local_group must index group_goals (0..{gg.shape[0] - 1}), got "
                                 f"{int(grp.min())}..{int(grp.max())}")
            self.local_delta_s, self.local_delta_r = np.ascontiguousarray(ls), np.ascontiguousarray(lr)
            self.local_group, self.group_goals = np.ascontiguousarray(grp, np.int32), np.ascontiguousarray(gg)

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

    @property
    def n_groups(self) -> int:
        """Demonstrations with goal-local words (0: none stored)."""
        return 0 if self.group_goals is None else int(self.group_goals.shape[0])

    @property
    def image_size(self) -> tuple[int, int] | None:
        """``(height, width)`` of the demonstrations' images (``meta["observation"]``; None: not recorded)."""
        size = (self.meta.get("observation") or {}).get("image_size")
        return None if size is None else (int(size[0]), int(size[1]))

    def _local(self) -> tuple[np.ndarray, ...]:
        return () if self.group_goals is None else tuple(getattr(self, k) for k in LOCAL_ARRAYS)

    def local_words(self, goal_feature: np.ndarray, n_demos: int) -> tuple[np.ndarray, np.ndarray]:
        """The goal-local words ``(Δs, Δr)`` of the ``n_demos`` demonstrations whose last frame's
        feature is nearest (Euclidean) ``goal_feature``; ties go to the earlier demonstration."""
        if self.group_goals is None:
            raise ValueError("this dictionary has no goal-local words; build it with local_stride "
                             "(build_dictionary(..., local_stride=3), scripts.build_dictionary --local-stride 3)")
        if isinstance(n_demos, (bool, np.bool_)) or not isinstance(n_demos, (int, np.integer)) \
                or not 1 <= n_demos <= self.n_groups:
            raise ValueError(f"n_demos must be an integer in [1, {self.n_groups}] (the dictionary's "
                             f"demonstrations), got {n_demos!r}")
        g = check_float_array(goal_feature, "goal_feature", shape=(self.feature_dim,), dtype=np.float32)
        dist = np.linalg.norm(self.group_goals.astype(np.float64) - g.astype(np.float64)[None], axis=1)
        near = np.argsort(dist, kind="stable")[:int(n_demos)]
        m = np.isin(self.local_group, near)
        return self.local_delta_s[m], self.local_delta_r[m]

    # ------------------------------------------------------------------ checks
    def check_feature(self, feature_or_config: Any) -> None:
        """Raise ``ValueError`` if a feature (object with ``config()``, or a config dict) differs
        from the one the dictionary was built with. A dictionary without a stored config
        accepts any feature."""
        if not self.feature_config:
            return
        other = feature_config_of(feature_or_config)
        a = json.loads(canonical_json(_upgraded(self.feature_config)))
        b = json.loads(canonical_json(_upgraded(other)))
        diff = _config_differences(a, b)
        if diff:
            shown = ", ".join(diff[:6]) + (f" and {len(diff) - 6} more" if len(diff) > 6 else "")
            hint = ""
            if any(d.startswith("state") for d in diff):
                hint = " (the dictionary's feature carries fitted state: use dictionary.make_feature())"
            raise ValueError(f"feature config does not match the dictionary's, differing fields: {shown}{hint}")

    def make_feature(self) -> Any:
        """The feature the dictionary was built with, rebuilt from the stored config (fitted
        foreground included): ``VisualFeedbackDictionary.load(path).make_feature()``."""
        from .features import feature_from_config

        if not self.feature_config:
            raise ValueError("this dictionary stores no feature config; pass the feature explicitly")
        try:
            return feature_from_config(self.feature_config)
        except (ValueError, TypeError, KeyError) as exc:
            raise ValueError(f"the dictionary's feature_config does not describe a how_policy feature ({exc})") from exc

    # ------------------------------------------------------------------ I/O
    def header(self) -> dict:
        """The JSON header written by :meth:`save`."""
        header = {
            "kind": _KIND,
            "format_version": FORMAT_VERSION,
            "n_words": self.n_words,
            "feature_dim": self.feature_dim,
            "n_dof": self.n_dof,
            "feature_config": self.feature_config,
            "meta": self.meta,
        }
        if self.group_goals is not None:
            header["n_local_words"] = int(self.local_delta_s.shape[0])
            header["n_groups"] = self.n_groups
        header["sha256"] = _digest(self.delta_s, self.delta_r, header, self._local())
        return header

    def save(self, path: str | os.PathLike, compress: bool = False) -> None:
        """Write the dictionary to ``path`` (an ``.npz`` file; the name is used as given), deflated
        with ``compress`` (a smaller file holding the same arrays, for files that ship)."""
        header = json.dumps(self.header(), sort_keys=True)
        path = os.fspath(path)
        tmp = path + ".tmp"
        write = np.savez_compressed if compress else np.savez
        with open(tmp, "wb") as fh:
            write(fh, delta_s=self.delta_s, delta_r=self.delta_r, header=np.array(header),
                  **{k: a for k, a in zip(LOCAL_ARRAYS, self._local())})
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: str | os.PathLike, feature: Any = None) -> "VisualFeedbackDictionary":
        """Read a dictionary written by :meth:`save` and validate it.

        The feature to use with it is stored in the file: ``load(path).make_feature()``.
        ``feature``: optional feature object (or config dict) to check against the stored one; a
        mismatch raises ``ValueError`` naming the differing fields (a new feature of the same settings
        matches unless the stored one carries fitted state, as the colour mixture of
        ``segmentation="gmm"`` does). Raises ``ValueError`` naming the file (and the field) for a
        corrupt or truncated file, a missing or ill-typed header field, another format version,
        inconsistent shapes, non-finite values or a checksum mismatch (arrays or header).
        """
        if not isinstance(path, (str, os.PathLike)):
            raise TypeError(f"path must be a str or os.PathLike to a .npz dictionary, got {path!r}")
        path = os.fspath(path)
        if not os.path.exists(path):
            raise FileNotFoundError(f"no dictionary file at {path!r}")
        if os.path.isfile(path) and not zipfile.is_zipfile(path) and not _is_npy(path):
            raise ValueError(f"{path}: not a visual feedback dictionary: a dictionary is the .npz (zip) file that "
                             "VisualFeedbackDictionary.save or scripts.build_dictionary writes")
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
                local = tuple(z[k] for k in LOCAL_ARRAYS if k in keys)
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
        _check_header_fields(header, path)
        if header["kind"] != _KIND:
            raise ValueError(f"{path}: not a visual feedback dictionary (kind {header['kind']!r})")
        if header["format_version"] != FORMAT_VERSION:
            raise ValueError(
                f"{path}: unsupported format version {header['format_version']!r} (this code reads "
                f"{FORMAT_VERSION}; version 1 files predate the header checksum: rebuild with scripts.build_dictionary)"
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
        has_local = "n_groups" in header
        if len(local) != (len(LOCAL_ARRAYS) if has_local else 0):
            raise ValueError(f"{path}: the goal-local arrays {list(LOCAL_ARRAYS)} must all be present with a header "
                             f"'n_groups' and absent without it; found {len(local)} of them "
                             f"({'with' if has_local else 'without'} the header field)")
        if has_local:
            for name, arr in zip(LOCAL_ARRAYS, local):
                want = np.int32 if name == "local_group" else np.float32
                if arr.dtype != want or not np.all(np.isfinite(arr)):
                    raise ValueError(f"{path}: {name} must be finite {np.dtype(want).name}, got {arr.dtype}")
            for name in ("n_local_words", "n_groups"):
                if not isinstance(header.get(name), int) or isinstance(header.get(name), bool) \
                        or (name == "n_local_words" and header[name] != local[0].shape[0]) \
                        or (name == "n_groups" and header[name] != local[3].shape[0]):
                    raise ValueError(f"{path}: header field {name!r} must be the integer row count of its "
                                     f"arrays, got {header.get(name)!r}")
        if _digest(delta_s, delta_r, header, local) != header["sha256"]:
            raise ValueError(f"{path}: checksum mismatch, the arrays or the header were modified or corrupted")
        try:
            out = cls(delta_s, delta_r, dict(header["feature_config"]), dict(header["meta"]),
                      *(local if has_local else ()))
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from exc
        if feature is not None:
            try:
                out.check_feature(feature)
            except ValueError as exc:
                raise ValueError(f"{path}: {exc}") from exc
        return out


def sample_word_pairs(
    lengths: Sequence[int], n_pairs: int, rng: np.random.Generator, pairs: str = "random",
    anchors: Sequence[np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n_pairs`` frame pairs ``(k, p, q)`` with ``p != q`` inside trajectory ``k``.

    ``pairs="random"``: uniform over all such ordered pairs. ``pairs="final"``: ``q`` is the last
    frame of trajectory ``k`` and ``p`` uniform over its other frames (trajectories weighted by
    their number of other frames). ``pairs="next"``: drawn as for ``"final"``, then ``q`` is the first
    of ``anchors[k]`` after ``p`` (``anchors``: one increasing index array per trajectory, ending at
    its last frame; see :func:`build_dictionary`)."""
    if pairs not in PAIRINGS:
        raise ValueError(f"pairs must be one of {PAIRINGS}, got {pairs!r}")
    if anchors is not None and pairs != "next":
        raise ValueError(f'anchors are for pairs="next" only, got pairs={pairs!r}')
    T = np.asarray(lengths, dtype=np.int64)
    if pairs == "next":
        anchors = _check_anchors(anchors, T)
    w = (T * (T - 1) if pairs == "random" else T - 1).astype(np.float64)
    if w.sum() <= 0:
        raise ValueError("need at least one trajectory with 2 or more frames")
    k = rng.choice(T.size, size=n_pairs, p=w / w.sum())
    Tk = T[k]
    if pairs != "random":
        p = rng.integers(0, Tk - 1)
        if pairs == "final":
            return k, p, Tk - 1
        q = np.empty_like(p)
        for i in np.unique(k):
            m = k == i
            q[m] = anchors[i][np.searchsorted(anchors[i], p[m], side="right")]
        return k, p, q
    p = rng.integers(0, Tk)
    q = rng.integers(0, Tk - 1)
    q = q + (q >= p)  # uniform over the other frames
    return k, p, q


def _check_anchors(anchors: Sequence[np.ndarray] | None, lengths: np.ndarray) -> list[np.ndarray]:
    """``pairs="next"``'s anchors: one strictly increasing integer array per trajectory, within
    ``[1, T - 1]`` and ending at ``T - 1``."""
    if anchors is None:
        raise ValueError('pairs="next" needs anchors: one array of goal frame indices per trajectory')
    anchors = list(anchors)
    if len(anchors) != len(lengths):
        raise ValueError(f"anchors: {len(anchors)} arrays for {len(lengths)} trajectories")
    out = []
    for i, (a, T) in enumerate(zip(anchors, lengths)):
        arr = np.asarray(a)
        if arr.ndim != 1 or arr.size == 0 or arr.dtype.kind not in "iu":
            raise ValueError(f"anchors[{i}]: expected a non-empty 1-D integer array, got {a!r}")
        arr = arr.astype(np.int64)
        if T >= 2 and (arr[-1] != T - 1 or arr[0] < 1 or np.any(np.diff(arr) <= 0)):
            raise ValueError(f"anchors[{i}]: expected increasing frame indices in [1, {T - 1}] ending at "
                             f"{T - 1} (the trajectory's last frame), got {arr.tolist()}")
        out.append(arr)
    return out


def _pair_words(features: Sequence[np.ndarray], configs: Sequence[np.ndarray], k: np.ndarray, p: np.ndarray,
                q: np.ndarray, frame_rate: float) -> tuple[np.ndarray, np.ndarray]:
    """The words of frame pairs ``(k, p, q)``: ``Δs = (s_p - s_q) / dt`` (float32) and
    ``Δr = (r_p - r_q) / dt`` (float64), ``dt = (p - q) / C_fr``."""
    dt = (p - q) / float(frame_rate)
    ds = np.empty((k.size, features[0].shape[1]), dtype=np.float32)
    dr = np.empty((k.size, configs[0].shape[1]), dtype=np.float64)
    for i in range(len(features)):
        m = k == i
        if m.any():
            ds[m] = (features[i][p[m]] - features[i][q[m]]) / dt[m, None].astype(np.float32)
            dr[m] = (configs[i][p[m]] - configs[i][q[m]]) / dt[m, None]
    return ds, dr


def goal_local_words(features: Sequence[np.ndarray], configs: Sequence[np.ndarray], frame_rate: float,
                     stride: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The goal-local arrays (:data:`LOCAL_ARRAYS`, module doc): per trajectory k of T_k frames, the
    final pairs ``p = T_k - 1 - stride, T_k - 1 - 2 stride, ... >= 0`` with ``q = T_k - 1``, and
    ``s_{T_k - 1}`` as the group's goal. Inputs as :func:`build_dictionary` checks them."""
    if isinstance(stride, (bool, np.bool_)) or not isinstance(stride, (int, np.integer)) or stride < 1:
        raise ValueError(f"local_stride must be an integer >= 1 (frames), got {stride!r}")
    last = [f.shape[0] - 1 for f in features]
    p = [np.arange(n - int(stride), -1, -int(stride))[::-1] for n in last]
    k = np.concatenate([np.full(x.size, i, np.int64) for i, x in enumerate(p)])
    if not k.size:
        raise ValueError(f"local_stride={stride}: no trajectory has more than {stride} frames, so no goal-local word")
    q = np.concatenate([np.full(x.size, n, np.int64) for x, n in zip(p, last)])
    ds, dr = _pair_words(features, configs, k, np.concatenate(p), q, frame_rate)
    goals = np.stack([f[n] for f, n in zip(features, last)]).astype(np.float32)
    return ds, dr.astype(np.float32), k.astype(np.int32), goals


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
    kmeans_dims: int | None = None,
    pairs: str = "random",
    anchors: Sequence[np.ndarray] | None = None,
    local_stride: int | None = None,
) -> VisualFeedbackDictionary:
    """Algorithm 2: sample ``n_pairs`` words from trajectories, cluster Δs with K-means into
    ``n_words`` centres and keep the sampled word nearest each centre. ``pairs``: which frames are
    paired (:data:`PAIRINGS`, see the module doc); ``anchors`` (``pairs="next"`` only): per
    trajectory, the increasing indices of its goal frames, its last frame last. ``local_stride``:
    also store the goal-local words of every ``local_stride``-th frame (:func:`goal_local_words`).
    ``kmeans_dims``: cluster on that many principal components of the Δs (None: the full features).

    ``features[k]`` (T_k, D) are ``s(I_t)``, ``configs[k]`` (T_k, n_dof) are ``r_t`` for the same
    frames, ``frame_rate`` is ``C_fr`` (frames per second). K-means is seeded from ``rng``.
    """
    if not isinstance(rng, np.random.Generator):
        raise ValueError("rng must be a numpy.random.Generator")
    if isinstance(features, np.ndarray) and features.ndim == 2:
        features = [features]
    if isinstance(configs, np.ndarray) and configs.ndim == 2:
        configs = [configs]
    feats = [check_float_array(f, f"features[{i}]", ndim=2, dtype=np.float32) for i, f in enumerate(features)]
    confs = [check_float_array(c, f"configs[{i}]", ndim=2, dtype=np.float64) for i, c in enumerate(configs)]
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
    if kmeans_dims is not None and (isinstance(kmeans_dims, (bool, np.bool_)) or int(kmeans_dims) != kmeans_dims
                                    or not 1 <= kmeans_dims <= D):
        raise ValueError(f"kmeans_dims must be None or an integer in [1, {D}] (the feature dimension), "
                         f"got {kmeans_dims!r}")
    fcfg = {} if feature_config is None else dict(feature_config)
    canonical_json(fcfg)

    local = () if local_stride is None else goal_local_words(feats, confs, frame_rate, local_stride)
    k, p, q = sample_word_pairs([f.shape[0] for f in feats], n_pairs, rng, pairs, anchors)  # checks pairs, anchors
    ds, dr = _pair_words(feats, confs, k, p, q, frame_rate)
    n_samples = n_pairs
    if n_words < n_pairs:
        from sklearn.cluster import KMeans

        seed = int(rng.integers(0, 2**31 - 1))
        space = ds
        if kmeans_dims is not None and kmeans_dims < D:
            from sklearn.decomposition import PCA

            space = PCA(int(kmeans_dims), svd_solver="randomized", random_state=seed).fit_transform(ds)
            space = space.astype(np.float32)
        km = KMeans(n_clusters=n_words, n_init=kmeans_n_init, random_state=seed).fit(space)
        labels, centres = km.labels_, km.cluster_centers_
        chosen = []
        for c in range(n_words):
            members = np.flatnonzero(labels == c)
            if members.size == 0:  # pragma: no cover - scikit-learn relocates empty clusters
                continue
            dist = np.sum((space[members] - centres[c]) ** 2, axis=1)
            chosen.append(int(members[np.argmin(dist)]))
        idx = np.array(sorted(chosen))
    else:
        seed = None
        idx = np.arange(n_pairs)
    meta = {
        "algorithm": "jia2018_alg2",
        **({"pairs": pairs} if pairs != "random" else {}),  # absent in files from before the option
        **({"anchors": [np.asarray(a, np.int64).tolist() for a in anchors]} if anchors is not None else {}),
        **({"local_stride": int(local_stride)} if local_stride is not None else {}),
        "n_pairs": n_samples,
        "n_words_requested": n_words,
        "n_words": int(idx.size),
        "frame_rate": float(frame_rate),
        "kmeans_seed": seed,
        "kmeans_n_init": int(kmeans_n_init),
        **({"kmeans_dims": int(kmeans_dims)} if kmeans_dims is not None else {}),  # absent before the option
        "n_trajectories": len(feats),
        "n_frames": int(sum(f.shape[0] for f in feats)),
        "feature_dim": int(D),
        "n_dof": int(n_dof),
    }
    return VisualFeedbackDictionary(ds[idx], dr[idx].astype(np.float32), fcfg, meta, *local)

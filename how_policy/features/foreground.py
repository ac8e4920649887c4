"""Foreground (cloth) segmentation by a Gaussian mixture on pixel colours, applied through a lookup table.

Fitting (:meth:`ForegroundGMM.fit`): the images are reduced so that their smaller side is ``size`` pixels
(``cv2.INTER_AREA``), their colours are quantised to ``bits`` bits per channel (bin centres), up to
``max_pixels`` of them are drawn with a seeded ``numpy`` Generator, and a scikit-learn ``GaussianMixture``
with ``components`` full-covariance components is fitted on them in RGB. ``reg_covar`` (in grey levels
squared) keeps the Gaussian of a perfectly plain background wider than one quantisation bin.

Which components are cloth: the scene background dominates the image border, the cloth sits inside. For
every component ``k`` let ``b_k`` be its share of the border pixels (a frame ``border`` times the smaller
side wide) and ``a_k`` its share of the interior pixels. Component ``k`` is foreground when
``b_k < 0.5 * a_k`` (at most half as frequent on the border as inside); the component least present on the
border relative to the interior (smallest ``b_k / a_k``) is always foreground and the component covering
most of the border never is. A cloth split into several components (lit and shadowed folds) is thereby kept
whole. The rule fails when the cloth covers most of the image border.

Per frame: the reduced image's quantised colours index a table (``2^(3 bits)`` entries) holding 1 where the
posterior probability of the foreground components exceeds 0.5. The table is a deterministic function of
the mixture parameters, so a state restored from :meth:`ForegroundGMM.state` segments bit for bit alike.
"""

from __future__ import annotations

from typing import Any, Sequence

import cv2
import numpy as np

__all__ = ["ForegroundGMM"]


def _reduced_size(shape: tuple[int, int], size: int) -> tuple[int, int]:
    """(height, width) of an image of ``shape`` reduced so that its smaller side is ``size`` (never enlarged)."""
    h, w = shape
    scale = min(1.0, size / min(h, w))
    return max(1, int(round(h * scale))), max(1, int(round(w * scale)))


def reduce_image(image: np.ndarray, size: int) -> np.ndarray:
    """``image`` reduced so that its smaller side is ``size`` pixels (``cv2.INTER_AREA``; never enlarged):
    the segmentation resolution of both foreground segmenters."""
    h, w = _reduced_size(image.shape[:2], size)
    if (h, w) == image.shape[:2]:
        return image
    return cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA)


class ForegroundGMM:
    """Colour Gaussian-mixture foreground segmenter with a quantised-colour lookup table.

    :param components: number of mixture components (>= 2).
    :param size: smaller side, in pixels, of the reduced image that is segmented.
    :param bits: quantisation bits per colour channel of the lookup table (3 to 7).
    :param max_pixels: at most this many pixels are used to fit the mixture.
    :param border: width of the border frame, as a fraction of the smaller side, used to tell background.
    :param reg_covar: added to the covariance diagonals, in grey levels squared.
    :param seed: seed of the pixel subsampling and of the mixture initialisation.
    """

    def __init__(
        self,
        components: int = 3,
        size: int = 128,
        bits: int = 5,
        max_pixels: int = 5000,
        border: float = 0.05,
        reg_covar: float = 16.0,
        seed: int = 0,
    ) -> None:
        if int(components) < 2:
            raise ValueError(f"fg_components must be >= 2 (cloth and background), got {components}")
        if not 3 <= int(bits) <= 7:
            raise ValueError(f"fg_bits must be in [3, 7], got {bits}")
        if int(size) < 8:
            raise ValueError(f"fg_size must be >= 8, got {size}")
        if not 0.0 < float(border) < 0.5:
            raise ValueError(f"fg_border must be in (0, 0.5), got {border}")
        self.components = int(components)
        self.size = int(size)
        self.bits = int(bits)
        self.max_pixels = int(max_pixels)
        self.border = float(border)
        self.reg_covar = float(reg_covar)
        self.seed = int(seed)
        self.means: np.ndarray | None = None
        self.covariances: np.ndarray | None = None
        self.weights: np.ndarray | None = None
        self.foreground: list[int] = []
        self._lut: np.ndarray | None = None

    @property
    def fitted(self) -> bool:
        """Whether the mixture has been fitted (or restored)."""
        return self._lut is not None

    # --------------------------------------------------------------------------------------------- helpers
    def reduce(self, image: np.ndarray) -> np.ndarray:
        """The image reduced to the segmentation resolution (uint8 RGB)."""
        return reduce_image(image, self.size)

    def _index(self, small: np.ndarray) -> np.ndarray:
        """Lookup-table index of every pixel of a uint8 RGB image."""
        shift = 8 - self.bits
        q = (small >> shift).astype(np.int32)
        return (q[..., 0] << (2 * self.bits)) | (q[..., 1] << self.bits) | q[..., 2]

    def _bin_centres(self) -> np.ndarray:
        """RGB colour of every lookup-table entry (quantisation bin centres), float64 (n, 3)."""
        levels = 1 << self.bits
        step = 256 // levels
        c = np.arange(levels) * step + (step - 1) / 2.0
        r, g, b = np.meshgrid(c, c, c, indexing="ij")
        return np.stack([r.ravel(), g.ravel(), b.ravel()], axis=1)

    def _log_joint(self, colours: np.ndarray) -> np.ndarray:
        """``log(w_k N(c; mu_k, Sigma_k))`` for every colour and component, float64 (n, K)."""
        assert self.means is not None and self.covariances is not None and self.weights is not None
        out = np.empty((len(colours), len(self.weights)), dtype=np.float64)
        for k in range(len(self.weights)):
            chol = np.linalg.cholesky(self.covariances[k])
            d = np.linalg.solve(chol, (colours - self.means[k]).T)
            maha = np.sum(d * d, axis=0)
            logdet = 2.0 * np.sum(np.log(np.diag(chol)))
            out[:, k] = np.log(self.weights[k]) - 0.5 * (maha + logdet + 3.0 * np.log(2.0 * np.pi))
        return out

    def _build_tables(self) -> tuple[np.ndarray, np.ndarray]:
        """(component label table uint8, foreground-probability table float64) over all bin centres."""
        lj = self._log_joint(self._bin_centres())
        post = np.exp(lj - lj.max(axis=1, keepdims=True))
        post /= post.sum(axis=1, keepdims=True)
        return np.argmax(lj, axis=1).astype(np.uint8), post

    def _finish(self) -> None:
        _, post = self._build_tables()
        p_fg = post[:, self.foreground].sum(axis=1) if self.foreground else np.zeros(len(post))
        self._lut = (p_fg > 0.5).astype(np.float32)

    # ------------------------------------------------------------------------------------------------- API
    def fit(self, images: Sequence[np.ndarray]) -> "ForegroundGMM":
        """Fit the colour mixture and choose the foreground components from validated RGB uint8 images."""
        from sklearn.mixture import GaussianMixture

        rng = np.random.default_rng(self.seed)
        smalls = [self.reduce(im) for im in images]
        if not smalls:
            raise ValueError("fit needs at least one image")
        shift = 8 - self.bits
        step = 1 << shift
        pixels = np.concatenate([s.reshape(-1, 3) for s in smalls], axis=0)
        if len(pixels) > self.max_pixels:
            pixels = pixels[np.sort(rng.choice(len(pixels), size=self.max_pixels, replace=False))]
        colours = (pixels >> shift).astype(np.float64) * step + (step - 1) / 2.0
        gmm = GaussianMixture(
            n_components=self.components,
            covariance_type="full",
            reg_covar=self.reg_covar,
            random_state=int(rng.integers(2**31 - 1)),
            max_iter=200,
        )
        gmm.fit(colours)
        self.means = np.asarray(gmm.means_, dtype=np.float64)
        self.covariances = np.asarray(gmm.covariances_, dtype=np.float64)
        self.weights = np.asarray(gmm.weights_, dtype=np.float64)

        labels_lut, _ = self._build_tables()
        k = self.components
        border_counts = np.zeros(k)
        inner_counts = np.zeros(k)
        for s in smalls:
            labels = labels_lut[self._index(s)]
            h, w = labels.shape
            b = max(1, int(round(self.border * min(h, w))))
            frame = np.zeros((h, w), dtype=bool)
            frame[:b], frame[-b:], frame[:, :b], frame[:, -b:] = True, True, True, True
            border_counts += np.bincount(labels[frame], minlength=k)
            inner_counts += np.bincount(labels[~frame], minlength=k)
        b_share = border_counts / max(border_counts.sum(), 1.0)
        a_share = inner_counts / max(inner_counts.sum(), 1.0)
        present = (b_share + a_share) > 0
        ratio = np.where(present, b_share / np.maximum(a_share, 1e-12), np.inf)
        fg = set(np.nonzero(present & (b_share < 0.5 * a_share))[0].tolist())
        fg.add(int(np.argmin(ratio)))
        fg.discard(int(np.argmax(b_share)))
        self.foreground = sorted(int(i) for i in fg)
        self._finish()
        return self

    def mask_small(self, small: np.ndarray) -> np.ndarray:
        """Float32 0/1 foreground mask of an image already at segmentation resolution."""
        if self._lut is None:
            raise RuntimeError("ForegroundGMM is not fitted")
        return self._lut[self._index(small)]

    def state(self) -> dict[str, Any] | None:
        """JSON-serialisable fitted state (``None`` before fitting)."""
        if not self.fitted:
            return None
        assert self.means is not None and self.covariances is not None and self.weights is not None
        return {
            "means": self.means.tolist(),
            "covariances": self.covariances.tolist(),
            "weights": self.weights.tolist(),
            "foreground": list(self.foreground),
        }

    def load_state(self, state: dict[str, Any] | None) -> None:
        """Restore a state produced by :meth:`state` (``None`` leaves the segmenter unfitted)."""
        if state is None:
            self.means = self.covariances = self.weights = None
            self.foreground, self._lut = [], None
            return
        means = np.asarray(state["means"], dtype=np.float64)
        covs = np.asarray(state["covariances"], dtype=np.float64)
        weights = np.asarray(state["weights"], dtype=np.float64)
        k = len(weights)
        if means.shape != (k, 3) or covs.shape != (k, 3, 3):
            raise ValueError(f"bad foreground state shapes: means {means.shape}, covariances {covs.shape}")
        self.means, self.covariances, self.weights = means, covs, weights
        self.foreground = sorted(int(i) for i in state["foreground"])
        self._finish()

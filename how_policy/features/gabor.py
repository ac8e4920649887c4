"""Gabor filter bank with grid pooling: the deformation-enhancement and grid-histogram stages of HOW.

Conventions (shared by both computation paths):

* ``x`` is the column index, ``y`` the row index (pointing down); a pixel ``i`` covers ``[i, i + 1)``.
* Filter ``(lambda, theta)`` is the complex (quadrature) Gabor

    ``g(x, y) = A * exp(-(x'^2 + gamma^2 y'^2) / (2 sigma^2)) * (exp(2 pi i x' / lambda) - kappa)``

    with ``x' = x cos(theta) + y sin(theta)``, ``y' = -x sin(theta) + y cos(theta)``. Its real and imaginary
    parts are the paper's Gabor at phases ``phi = pi/2`` and ``phi = 0``; ``kappa`` removes the (tiny) DC
    response of the even part, and ``A = gamma / (2 pi sigma^2)`` normalises every filter to unit peak gain,
    so a grating of contrast ``c`` at the filter's frequency gives an energy of ``c / 2`` at any wavelength.

* The response energy is the magnitude ``|g * I|`` (phase invariant).
* Grid pooling: for each grid size ``G`` the image is cut into ``G x G`` equal cells (relative to the image
  size, so the dimension never depends on it) and each cell holds the mean energy divided by ``G`` (so
  every grid level weighs alike for a uniform energy). Values are produced per filter, grid level, then
  row-major cells.

Two paths compute the same pooled values:

* ``reference``: ``cv2.filter2D`` with the real and imaginary kernels at full resolution, zero outside the
  image, then exact per-cell means. Slow (kernels up to ~400 px wide at 640x480), for checking.
* ``fast``: one forward ``cv2.dft`` of the image, then for each filter only a small box of the spectrum
  around the filter's centre frequency (``window_sigmas`` frequency standard deviations wide) is multiplied
  by the analytic transfer function and inverted with a small ``cv2.idft``. This gives the exact complex
  response (up to the negligible spectrum outside the box), sampled on a coarse grid whose samples sit at
  the centres of equal blocks of the image (a phase ramp in the transfer function does the half-block shift);
  the magnitude is pooled with two small matrix products. The FFT is circular where the reference pads
  with zeros: both agree when the (masked) image is dark near its border, as a segmented cloth is.

Wavelengths scale with the image, so below ~96 px (smaller side) the finest default band (4 px at 128)
nears the Nyquist limit and the two paths drift apart (the measured agreement is in
``docs/controller.md``; ``python -m benchmarks.perf features`` prints it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import cv2
import numpy as np

__all__ = ["GaborBank", "pooling_matrices"]


def pooling_matrices(centers: np.ndarray, extent: int, grids: Sequence[int]) -> np.ndarray:
    """Stacked 1-D mean-pooling matrices for several grid sizes along one axis.

    :param centers: sample centre coordinates in pixels (a pixel ``i`` has centre ``i + 0.5``).
    :param extent: image length along this axis, in pixels; samples at or beyond it are ignored.
    :param grids: grid sizes ``G``; level ``G`` has ``G`` rows.
    :return: ``(sum(grids), len(centers))`` float32 matrix whose rows average the samples in each cell.
    """
    rows = []
    for g in grids:
        cell = np.floor(centers * g / extent).astype(np.int64)
        mat = np.zeros((g, len(centers)), dtype=np.float64)
        valid = (centers >= 0) & (centers < extent)
        mat[cell[valid], np.nonzero(valid)[0]] = 1.0
        counts = mat.sum(axis=1, keepdims=True)
        if np.any(counts == 0):
            raise ValueError(f"grid {g} has a cell without samples; increase samples_per_cell")
        rows.append(mat / counts)
    return np.concatenate(rows, axis=0).astype(np.float32)


def _block_gather_index(grids: Sequence[int]) -> np.ndarray:
    """Flat indices into the ``(sum(grids), sum(grids))`` separable-pooling product that pick each level's
    own ``G x G`` diagonal block, in level-then-row-major order."""
    total = sum(grids)
    out = []
    start = 0
    for g in grids:
        r, c = np.meshgrid(np.arange(start, start + g), np.arange(start, start + g), indexing="ij")
        out.append((r * total + c).ravel())
        start += g
    return np.concatenate(out)


@dataclass
class _Window:
    """Fast-path plan for one group of filters that share a spectral window size."""

    flat_index: np.ndarray  # (F, m, n) int64 indices into the flattened complex spectrum
    transfer: np.ndarray  # (F, m, n) complex64, includes scale and sample-centring phase
    rows: np.ndarray  # (L, m) float32 row pooling (levels stacked)
    cols: np.ndarray  # (n, L) float32 column pooling
    filters: list[int]  # output rows (filter indices) of this group


@dataclass
class _Plan:
    """Per-image-shape precomputation of the fast path."""

    padded: tuple[int, int]
    windows: list[_Window]


class GaborBank:
    """A bank of complex Gabor filters with grid-histogram pooling of the response energy.

    :param wavelengths: wavelengths in pixels of a 128-px image (scaled by ``min(H, W) / base_size``).
    :param orientations: number of orientations evenly spread over 180 degrees, or explicit angles in degrees.
    :param sigma: Gaussian standard deviation as a multiple of the wavelength (0.56 is about a one-octave
        bandwidth).
    :param gamma: spatial aspect ratio (the envelope's standard deviation along the stripes is
        ``sigma / gamma``; below 1 the filter is elongated along wrinkles).
    :param kernel_radius: reference kernel half-size in units of the largest envelope standard deviation.
    :param window_sigmas: fast path: spectral box half-width in units of the frequency standard deviation.
    :param samples_per_cell: fast path: minimum number of samples per cell of the finest grid, per axis.
    :param grids: grid sizes.
    :param base_size: image size (smaller side) in which ``wavelengths`` are given.
    """

    def __init__(
        self,
        wavelengths: Sequence[float] = (4.0, 8.0, 16.0),
        orientations: int | Sequence[float] = 4,
        sigma: float = 0.56,
        gamma: float = 0.5,
        kernel_radius: float = 3.0,
        window_sigmas: float = 3.0,
        samples_per_cell: int = 4,
        grids: Sequence[int] = (1, 2, 4, 8),
        base_size: int = 128,
    ) -> None:
        self.wavelengths = tuple(float(w) for w in wavelengths)
        if isinstance(orientations, (int, np.integer)):
            if orientations < 1:
                raise ValueError(f"orientations must be >= 1, got {orientations}")
            self.angles_deg = tuple(180.0 * k / int(orientations) for k in range(int(orientations)))
        else:
            self.angles_deg = tuple(float(a) for a in orientations)
        self.sigma = float(sigma)
        self.gamma = float(gamma)
        self.kernel_radius = float(kernel_radius)
        self.window_sigmas = float(window_sigmas)
        self.samples_per_cell = int(samples_per_cell)
        self.grids = tuple(int(g) for g in grids)
        self.base_size = int(base_size)
        if not self.wavelengths or min(self.wavelengths) <= 0:
            raise ValueError(f"wavelengths must be positive, got {wavelengths}")
        if not self.angles_deg:
            raise ValueError("at least one orientation is needed")
        if self.sigma <= 0 or self.gamma <= 0 or self.kernel_radius <= 0 or self.window_sigmas <= 0:
            raise ValueError("sigma, gamma, kernel_radius and window_sigmas must be positive")
        if self.samples_per_cell < 1:
            raise ValueError(f"samples_per_cell must be >= 1, got {samples_per_cell}")
        if not self.grids or min(self.grids) < 1:
            raise ValueError(f"grids must be positive integers, got {grids}")
        self.filters = [(w, a) for w in self.wavelengths for a in self.angles_deg]
        self._gather = _block_gather_index(self.grids)
        self._level_weight = np.concatenate([np.full(g * g, 1.0 / g) for g in self.grids]).astype(np.float32)
        self._plans: dict[tuple[int, int], _Plan] = {}
        self._ref_kernels: dict[tuple[int, int], list[tuple[np.ndarray, np.ndarray]]] = {}

    @property
    def cells(self) -> int:
        """Number of pooled cells per filter (sum of ``G^2``)."""
        return sum(g * g for g in self.grids)

    @property
    def dim(self) -> int:
        """Length of the pooled vector."""
        return len(self.filters) * self.cells

    def _scaled(self, shape: tuple[int, int], wavelength: float) -> tuple[float, float]:
        scale = min(shape) / self.base_size
        lam = wavelength * scale
        return lam, self.sigma * lam

    # ----------------------------------------------------------------------------------------- reference
    def kernels(self, shape: tuple[int, int]) -> list[tuple[np.ndarray, np.ndarray]]:
        """Real and imaginary float64 spatial kernels of every filter for an image of ``shape`` (H, W)."""
        key = (int(shape[0]), int(shape[1]))
        if key not in self._ref_kernels:
            out = []
            for wavelength, angle in self.filters:
                lam, sig = self._scaled(key, wavelength)
                half = int(math.ceil(self.kernel_radius * sig / min(self.gamma, 1.0)))
                ax = np.arange(-half, half + 1, dtype=np.float64)
                x, y = np.meshgrid(ax, ax)
                th = math.radians(angle)
                xr = x * math.cos(th) + y * math.sin(th)
                yr = -x * math.sin(th) + y * math.cos(th)
                env = np.exp(-(xr**2 + (self.gamma * yr) ** 2) / (2.0 * sig**2))
                carrier = np.exp(2j * math.pi * xr / lam)
                kappa = (env * carrier).sum() / env.sum()
                kern = env * (carrier - kappa) * (self.gamma / (2.0 * math.pi * sig**2))
                out.append((np.ascontiguousarray(kern.real), np.ascontiguousarray(kern.imag)))
            self._ref_kernels[key] = out
        return self._ref_kernels[key]

    def energies_reference(self, image: np.ndarray) -> list[np.ndarray]:
        """Full-resolution energy maps ``|g * I|`` of a 2-D float image, one per filter (reference path)."""
        img = np.asarray(image, dtype=np.float64)
        maps = []
        for even, odd in self.kernels(img.shape):
            re = cv2.filter2D(img, cv2.CV_64F, even, borderType=cv2.BORDER_CONSTANT)
            im = cv2.filter2D(img, cv2.CV_64F, odd, borderType=cv2.BORDER_CONSTANT)
            maps.append(np.sqrt(re * re + im * im))
        return maps

    def pooled_reference(self, image: np.ndarray) -> np.ndarray:
        """Pooled ``(n_filters, cells)`` float32 energies computed by the reference path."""
        h, w = image.shape
        rows = pooling_matrices(np.arange(h) + 0.5, h, self.grids).astype(np.float64)
        cols = pooling_matrices(np.arange(w) + 0.5, w, self.grids).astype(np.float64).T
        out = np.empty((len(self.filters), self.cells), dtype=np.float64)
        for i, energy in enumerate(self.energies_reference(image)):
            out[i] = (rows @ energy @ cols).ravel()[self._gather]
        return (out * self._level_weight).astype(np.float32)

    # ---------------------------------------------------------------------------------------------- fast
    def _plan(self, shape: tuple[int, int]) -> _Plan:
        key = (int(shape[0]), int(shape[1]))
        plan = self._plans.get(key)
        if plan is not None:
            return plan
        h, w = key
        hp, wp = cv2.getOptimalDFTSize(h), cv2.getOptimalDFTSize(w)
        gmax = max(self.grids)
        windows = []
        for wavelength in self.wavelengths:
            lam, sig = self._scaled(key, wavelength)
            f0 = 1.0 / lam
            s_rad = 1.0 / (2.0 * math.pi * sig)  # frequency std across the stripes (cycles / px)
            s_tan = self.gamma * s_rad  # along the stripes
            idx = [i for i, (wl, _) in enumerate(self.filters) if wl == wavelength]
            hx = hy = 0.0
            for i in idx:
                th = math.radians(self.filters[i][1])
                hx = max(hx, self.window_sigmas * math.hypot(s_rad * math.cos(th), s_tan * math.sin(th)))
                hy = max(hy, self.window_sigmas * math.hypot(s_rad * math.sin(th), s_tan * math.cos(th)))
            m = self._window_len(2.0 * hy * hp, self.samples_per_cell * gmax * hp / h, hp)
            n = self._window_len(2.0 * hx * wp, self.samples_per_cell * gmax * wp / w, wp)
            flat = np.empty((len(idx), m, n), dtype=np.int64)
            transfer = np.empty((len(idx), m, n), dtype=np.complex64)
            for j, i in enumerate(idx):
                th = math.radians(self.filters[i][1])
                ky = self._window_range(f0 * math.sin(th) * hp, m, hp)
                kx = self._window_range(f0 * math.cos(th) * wp, n, wp)
                flat[j] = (ky % hp)[:, None] * wp + (kx % wp)[None, :]
                v = (ky / hp)[:, None]
                u = (kx / wp)[None, :]
                ur = u * math.cos(th) + v * math.sin(th)
                vr = -u * math.sin(th) + v * math.cos(th)
                c = 2.0 * math.pi**2 * sig**2
                kappa = math.exp(-c * f0**2)
                gain = np.exp(-c * ((ur - f0) ** 2 + (vr / self.gamma) ** 2)) - kappa * np.exp(
                    -c * (ur**2 + (vr / self.gamma) ** 2)
                )
                # samples at block centres: y = p * hp / m + dy with dy = hp / (2 m) - 0.5 (pixel-index coords)
                dy = hp / (2.0 * m) - 0.5
                dx = wp / (2.0 * n) - 0.5
                phase = np.exp(2j * math.pi * ((ky * dy / hp)[:, None] + (kx * dx / wp)[None, :]))
                transfer[j] = (gain * phase / (hp * wp)).astype(np.complex64)
            rows = pooling_matrices((np.arange(m) + 0.5) * hp / m, h, self.grids)
            cols = pooling_matrices((np.arange(n) + 0.5) * wp / n, w, self.grids).T.copy()
            windows.append(_Window(flat, transfer, rows, cols, idx))
        plan = _Plan((hp, wp), windows)
        self._plans[key] = plan
        return plan

    @staticmethod
    def _window_len(need_band: float, need_samples: float, full: int) -> int:
        """Spectral window length: covers the band and the sampling need, rounded up to a multiple of 8."""
        n = int(math.ceil(max(need_band, need_samples, 8.0) / 8.0) * 8)
        return min(n, full)

    @staticmethod
    def _window_range(center: float, length: int, full: int) -> np.ndarray:
        """Signed, contiguous frequency indices of a window of ``length`` bins centred near ``center``."""
        kmin, kmax = -(full // 2), (full - 1) // 2
        start = int(round(center - length / 2.0))
        start = min(max(start, kmin), kmax - length + 1)
        return np.arange(start, start + length, dtype=np.int64)

    def pooled_fast(self, image: np.ndarray) -> np.ndarray:
        """Pooled ``(n_filters, cells)`` float32 energies computed by the fast spectral-window path.

        :param image: 2-D float32 image (C-contiguous).
        """
        h, w = image.shape
        plan = self._plan((h, w))
        hp, wp = plan.padded
        if (hp, wp) != (h, w):
            padded = np.zeros((hp, wp), dtype=np.float32)
            padded[:h, :w] = image
            image = padded
        spec = cv2.dft(image, flags=cv2.DFT_COMPLEX_OUTPUT).view(np.complex64).ravel()
        out = np.empty((len(self.filters), self.cells), dtype=np.float32)
        for win in plan.windows:
            z = spec.take(win.flat_index)
            z *= win.transfer
            f, m, n = z.shape
            zf = z.view(np.float32).reshape(f, m, n, 2)
            resp = np.empty((f, m, n, 2), dtype=np.float32)
            for j in range(f):
                resp[j] = cv2.idft(zf[j], flags=cv2.DFT_COMPLEX_OUTPUT)
            # |resp| by numpy, not cv2.magnitude, which rounds the same strided values differently from
            # call to call (its temporary buffers' alignment), enough to part two runs of one seed.
            sq = resp * resp  # elementwise IEEE operations: the same bits wherever the arrays lie
            mags = np.sqrt(sq[..., 0] + sq[..., 1])
            pooled = (win.rows @ mags @ win.cols).reshape(f, -1)
            out[win.filters] = pooled[:, self._gather]
        out *= self._level_weight
        return out

    def pooled(self, image: np.ndarray, method: str = "fast") -> np.ndarray:
        """Pooled ``(n_filters, cells)`` energies of a 2-D float32 image by the chosen ``method``."""
        if method == "fast":
            return self.pooled_fast(np.ascontiguousarray(image, dtype=np.float32))
        if method == "reference":
            return self.pooled_reference(image)
        raise ValueError(f"unknown method {method!r}; use 'fast' or 'reference'")

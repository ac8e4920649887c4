"""Sparse coding of a feature error over the visual feedback dictionary (paper eq. alpha1).

Problem solved per frame, with unit-norm atoms ``d_i = Δs_i / |Δs_i|``::

    β̂ = argmin_β  ½ |e - Σ_i β_i d_i|² + α |β|₁          (e = s - s*)

which equals ``sklearn.linear_model.Lasso(alpha=α / n_features, fit_intercept=False)`` (scikit-learn
divides the data term by ``n_samples``, here the feature dimension). The velocity label is then
``Σ_i β̂_i Δr_i / |Δs_i|`` (the atom rescale applied to Δr as well), an estimate of ``r - r*``.

``alpha``: by default ``α_t = rho * |Dᵀe_t|_∞`` (scale-free; ``|Dᵀe|_∞`` is the smallest α with
an all-zero solution, so any ``rho < 1`` keeps a nonzero, error-proportional answer and the servo
has no dead zone). A fixed ``alpha`` (same unscaled units as above, i.e. feature-error units since
atoms have unit norm) is available but gives exactly zero output once ``|Dᵀe|_∞ <= α``.

Precomputed: atom norms, ``Dᵀ`` (float32, for the per-frame ``Dᵀe``), the Gram ``G = DᵀD``
(float64). Per frame only ``Dᵀe`` (``N x D`` multiply-adds) and the solve on ``G`` are done. The
default solver is an exact LARS-Lasso homotopy on the Gram, compiled with numba: with
``α = rho α_max`` it follows the path from ``α_max`` and stops after about (number of active
atoms) breakpoints, independent of the conditioning of the dictionary. ``solver="lars"`` uses
scikit-learn's ``lars_path_gram`` for the same problem (slower, a reference).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .validation import check_float_array

_TINY = 1e-300  # positive stand-in for zero (slacks, just-added coefficients)
_NO_INVERSE = np.zeros((0, 0))

__all__ = ["LassoState", "SparseCoder", "lasso_gram_homotopy", "lasso_gram_lars"]


@dataclass
class LassoState:
    """A solved Lasso problem (``q``, ``alpha``) and its active set, for warm starts."""

    active: np.ndarray  # (k,) atom indices
    signs: np.ndarray  # (k,) +-1
    coef: np.ndarray  # (k,) coefficients (nonzero)
    q: np.ndarray  # (N,) the q it solves
    alpha: float
    inv: np.ndarray | None = None  # inverse of G[active, active], if known
    capped: bool = False  # stopped at max_atoms (alpha was raised)


def lasso_gram_homotopy(
    G: np.ndarray,
    q: np.ndarray,
    alpha: float,
    *,
    usable: np.ndarray | None = None,
    start: LassoState | None = None,
    max_steps: int | None = None,
    max_atoms: int | None = None,
    return_state: bool = False,
) -> np.ndarray | tuple[np.ndarray, LassoState]:
    """Exact Lasso ``argmin ½βᵀGβ - qᵀβ + α|β|₁`` by a homotopy on a Gram matrix.

    ``G`` (N, N) symmetric PSD float64, ``q = Dᵀe`` (N,), ``alpha >= 0``. ``usable`` (bool, N)
    excludes atoms (e.g. zero-norm ones); atoms numerically dependent on the active set are
    skipped. Returns ``β`` (N,) float64 (and a :class:`LassoState` if ``return_state``).

    Cold start (``start=None``): the LARS-Lasso path from ``λ = |q|_∞`` (where β = 0) down to
    ``alpha``, about one breakpoint per active atom. Warm start: from the solution of a
    previous problem ``(q0, α0)`` along the straight line to ``(q, alpha)``; between breakpoints
    the solution is linear in the line parameter, so a nearby problem (the next frame of a servo
    loop) costs a few breakpoints. The result does not depend on the start (it is the exact
    solution; the KKT conditions are verified after a warm start, falling back to a cold start).

    ``max_atoms``: stop the cold path when one more atom would enter; the result is then the
    exact Lasso solution for the larger penalty ``α' > alpha`` reached there (stored in the state),
    i.e. ``α_eff = max(alpha, λ_K)`` with ``λ_K`` the knot where atom ``K+1`` enters. This bounds
    the work per frame (about ``max_atoms`` breakpoints).

    Implementation: compiled with numba (:func:`_path_kernel`); the first call in a process
    compiles it, or loads it from numba's on-disk cache (``NUMBA_CACHE_DIR``, by default the
    package's ``__pycache__``).
    """
    G = np.ascontiguousarray(G, dtype=np.float64)
    q = np.ascontiguousarray(q, dtype=np.float64)
    N = q.shape[0]
    alpha = float(alpha)
    if G.shape != (N, N):
        raise ValueError(f"G must be ({N}, {N}) for q of length {N}, got {G.shape}")
    blocked = np.zeros(N, dtype=bool) if usable is None else ~np.asarray(usable, dtype=bool)
    if start is not None and start.active.size and start.q.shape == q.shape and not start.capped:
        out = _homotopy(G, q, alpha, blocked, start, max_steps, max_atoms)
        if out is not None:
            return out if return_state else out[0]
    out = _homotopy(G, q, alpha, blocked, None, max_steps, max_atoms)
    if out is None:  # pragma: no cover - numerical safety net, not expected
        beta = lasso_gram_lars(G, q, alpha, usable=~blocked)
        A = np.flatnonzero(beta)
        out = beta, LassoState(A, np.sign(beta[A]), beta[A], q.copy(), alpha)
    return out if return_state else out[0]


def _homotopy(
    G: np.ndarray,
    q1: np.ndarray,
    alpha1: float,
    blocked: np.ndarray,
    start: LassoState | None,
    max_steps: int | None,
    max_atoms: int | None = None,
) -> tuple[np.ndarray, LassoState] | None:
    """Path from a known solution (``start``; None: the cold path from ``λ = |q|_∞``) to the one
    at ``(q1, alpha1)``; None if it fails. The path itself runs in :func:`_path_kernel`."""
    N = q1.shape[0]
    if start is None:
        absq = np.where(blocked, -1.0, np.abs(q1))
        j = int(np.argmax(absq))
        lam = float(absq[j])
        if not lam > alpha1:
            return np.zeros(N), LassoState(np.zeros(0, np.intp), np.zeros(0), np.zeros(0), q1.copy(), alpha1)
        A0 = np.array([j], dtype=np.int64)
        s0 = np.array([1.0 if q1[j] > 0 else -1.0])
        b0 = s0 * _TINY
        q0, alpha0, inv0 = q1, lam, _NO_INVERSE
    else:
        A0 = np.ascontiguousarray(start.active, dtype=np.int64)
        s0 = np.ascontiguousarray(start.signs, dtype=np.float64)
        b0 = np.ascontiguousarray(start.coef, dtype=np.float64)
        q0, alpha0 = np.ascontiguousarray(start.q, dtype=np.float64), float(start.alpha)
        if np.any(blocked[A0]):
            return None
        k = A0.size
        if start.inv is not None and start.inv.shape == (k, k):
            inv0 = np.ascontiguousarray(start.inv, dtype=np.float64)
        else:
            try:
                inv0 = np.linalg.inv(G[np.ix_(A0, A0)])
            except np.linalg.LinAlgError:
                return None
    ok, A, s, coef, inv, has_inv, alpha_eff, capped = _path_kernel(
        G, q1, float(alpha1), blocked, A0, s0, b0, q0, float(alpha0), inv0, start is None,
        -1 if max_steps is None else int(max_steps), -1 if max_atoms is None else int(max_atoms),
    )
    if not ok:
        return None
    beta = np.zeros(N)
    beta[A] = coef
    return beta, LassoState(A.astype(np.intp), s, coef, q1.copy(), float(alpha_eff), inv if has_inv else None,
                            bool(capped))


# The path in compiled code (numba): in numpy its many small array calls per breakpoint cost a large
# share of the controller's step (figures in docs/controller.md).
# Each side of an atom (it enters with sign + when c_j = α, with sign - when c_j = -α,
# c = q - Gβ) has a slack in one 2N vector (inf when closed); G[A, A]⁻¹ is updated by Schur
# complements on each add and drop.
@numba.njit(cache=True, nogil=True)
def _path_kernel(G, q1, alpha1, blocked, A0, s0, b0, q0, alpha0, inv0, cold, max_steps, max_atoms):
    """The homotopy of :func:`_homotopy`, in a line parameter t from 0 (``q0, alpha0``: the start's
    solution ``A0, s0, b0``) to 1 (``q1, alpha1``); ``cold``: ``q0 = q1``, the LARS-Lasso path.
    Returns ``(ok, A, s, coef, inv, has_inv, alpha_eff, capped)``; ``ok`` False: the path failed."""
    N = q1.shape[0]
    inf = np.inf
    tiny = _TINY  # a compile-time constant in numba
    k = A0.shape[0]
    cap = max(32, 2 * k)
    if cap > N:
        cap = max(N, k)
    rows = np.empty((cap, N))
    Minv = np.empty((cap, cap))
    for i in range(k):
        for j in range(N):
            rows[i, j] = G[A0[i], j]
    if cold:
        Minv[0, 0] = 1.0 / G[A0[0], A0[0]]
    else:
        for i in range(k):
            for j in range(k):
                Minv[i, j] = inv0[i, j]
    act = np.empty(N, dtype=np.int64)
    sgn = np.empty(N)
    betaA = np.empty(N)
    for i in range(k):
        act[i] = A0[i]
        sgn[i] = s0[i]
        betaA[i] = b0[i]
    u2 = np.empty(2 * N)
    for j in range(N):
        c = q0[j]
        for i in range(k):
            c -= b0[i] * rows[i, j]
        u2[j] = alpha0 - c
        u2[j + N] = alpha0 + c
        if blocked[j]:
            u2[j] = inf
            u2[j + N] = inf
    for i in range(k):
        u2[A0[i]] = inf
        u2[A0[i] + N] = inf
    dq = q1 - q0
    dal = alpha1 - alpha0
    scale = max(alpha0, alpha1, 1e-300)
    empty_i = np.zeros(0, dtype=np.int64)
    empty_f = np.zeros(0)
    empty_m = np.zeros((0, 0))
    if not cold:
        for j in range(2 * N):
            if u2[j] < -1e-9 * scale:
                return False, empty_i, empty_f, empty_f, empty_m, False, alpha1, False
    for j in range(2 * N):
        if u2[j] < tiny:
            u2[j] = tiny
    r2 = np.empty(2 * N)
    d = np.empty(N)
    a = np.empty(N)
    uvec = np.empty(N)
    t = 0.0
    pending = -1
    pending_u = 0.0
    if max_steps < 0:
        max_steps = 8 * N + 8 if cold else k + 4
    steps = 0
    capped = False
    while True:
        steps += 1
        if steps > max_steps:
            return False, empty_i, empty_f, empty_f, empty_m, False, alpha1, False
        # d = dβ_A/dt; a = d(Gβ)/dt
        for i in range(k):
            acc = 0.0
            if cold:
                for j in range(k):
                    acc += Minv[i, j] * sgn[j]
                d[i] = acc * -dal
            else:
                for j in range(k):
                    acc += Minv[i, j] * (dq[act[j]] - dal * sgn[j])
                d[i] = acc
        for j in range(N):
            a[j] = 0.0
        for i in range(k):
            di = d[i]
            for j in range(N):
                a[j] += di * rows[i, j]
        # slack rates: side + shrinks at (dc/dt - dα/dt), side - at (-dc/dt - dα/dt); dc/dt = dq - a
        je2 = 0
        best = -inf
        for j in range(N):
            if cold:
                rp = -a[j] - dal
                rm = a[j] - dal
            else:
                g = dq[j] - a[j]
                rp = g - dal
                rm = -g - dal
            r2[j] = rp
            r2[j + N] = rm
        for j in range(2 * N):
            v = r2[j] / u2[j]
            if v > best:
                best = v
                je2 = j
        t_enter = 1.0 / best if best > 0.0 else inf
        jd = 0
        t_drop = inf
        if k:
            rmin = inf
            for i in range(k):
                ratio = d[i] / betaA[i]
                if ratio < rmin:
                    rmin = ratio
                    jd = i
            if rmin < 0.0:
                t_drop = -1.0 / rmin
        t_rem = 1.0 - t
        tau = min(t_rem, t_enter, t_drop)
        for i in range(k):
            betaA[i] += tau * d[i]
        if pending >= 0:
            pend_new = max(pending_u - tau * r2[pending], tiny)
        for j in range(2 * N):
            v = u2[j] - tau * r2[j]
            u2[j] = v if v > tiny else tiny
        t += tau
        if pending >= 0:  # re-open the side closed at the last drop
            u2[pending] = pend_new
            pending = -1
        if tau == t_rem:
            break
        if t_drop <= t_enter:  # an active coefficient reaches zero: drop it
            col = act[jd]
            s_old = sgn[jd]
            last = k - 1
            if jd != last:  # move the dropped atom to the end
                act[jd], act[last] = act[last], act[jd]
                sgn[jd], sgn[last] = sgn[last], sgn[jd]
                betaA[jd], betaA[last] = betaA[last], betaA[jd]
                for j in range(N):
                    rows[jd, j], rows[last, j] = rows[last, j], rows[jd, j]
                for j in range(k):
                    Minv[jd, j], Minv[last, j] = Minv[last, j], Minv[jd, j]
                for i in range(k):
                    Minv[i, jd], Minv[i, last] = Minv[i, last], Minv[i, jd]
            piv = Minv[last, last]
            for i in range(last):
                mi = Minv[i, last]
                for j in range(last):
                    Minv[i, j] -= mi * (Minv[j, last] / piv)
            k = last
            al_now = alpha0 + t * dal
            if s_old > 0:
                same, opp = col, col + N
            else:
                same, opp = col + N, col
            u2[opp] = 2.0 * al_now  # c_j = ±α now, so the other side has slack 2α
            u2[same] = inf  # closed for one step: it sits on the boundary
            pending, pending_u = same, 0.0
            continue
        je = je2 % N
        if max_atoms >= 0 and k >= max_atoms:
            if not cold:
                return False, empty_i, empty_f, empty_f, empty_m, False, alpha1, False
            alpha1 = alpha0 + t * dal  # exact solution for this larger penalty
            capped = True
            break
        # add atom je (block inverse update via the Schur complement)
        bu = 0.0
        for i in range(k):
            acc = 0.0
            for j in range(k):
                acc += Minv[i, j] * rows[j, je]
            uvec[i] = acc
        for i in range(k):
            bu += rows[i, je] * uvec[i]
        schur = G[je, je] - bu
        u2[je] = inf
        u2[je + N] = inf
        if not schur > 1e-10 * G[je, je]:
            continue  # dependent on the active set: skip it for good
        if k == cap:
            ncap = min(N, 2 * cap)
            rows2 = np.empty((ncap, N))
            rows2[:k] = rows[:k]
            rows = rows2
            M2 = np.empty((ncap, ncap))
            M2[:k, :k] = Minv[:k, :k]
            Minv = M2
            cap = ncap
        for i in range(k):
            ui = uvec[i]
            for j in range(k):
                Minv[i, j] += ui * (uvec[j] / schur)
        for i in range(k):
            w = -uvec[i] / schur
            Minv[i, k] = w
            Minv[k, i] = w
        Minv[k, k] = 1.0 / schur
        for j in range(N):
            rows[k, j] = G[je, j]
        act[k] = je
        sgn[k] = 1.0 if je2 < N else -1.0
        betaA[k] = sgn[k] * tiny  # "zero" with the entering sign, so it is not dropped at once
        k += 1
    A = act[:k].copy()
    s = sgn[:k].copy()
    coef = betaA[:k].copy()
    # polish: solve G[A, A] β = q_A - α s with one step of iterative refinement on the inverse
    inv = Minv[:k, :k].copy()
    has_inv = k > 0
    if k:
        rhs = np.empty(k)
        for i in range(k):
            rhs[i] = q1[A[i]] - alpha1 * s[i]
        exact = np.zeros(k)
        for i in range(k):
            acc = 0.0
            for j in range(k):
                acc += inv[i, j] * rhs[j]
            exact[i] = acc
        res = np.empty(k)
        for i in range(k):
            acc = rhs[i]
            for j in range(k):
                acc -= G[A[i], A[j]] * exact[j]
            res[i] = acc
        ok_sign = True
        for i in range(k):
            acc = 0.0
            for j in range(k):
                acc += inv[i, j] * res[j]
            exact[i] += acc
            if not ((exact[i] > 0.0 and s[i] > 0.0) or (exact[i] < 0.0 and s[i] < 0.0)):
                ok_sign = False
        if ok_sign:
            coef = exact
    nkeep = 0
    for i in range(k):
        if coef[i] != 0.0:
            nkeep += 1
    if nkeep < k:
        A2 = np.empty(nkeep, dtype=np.int64)
        s2 = np.empty(nkeep)
        c2 = np.empty(nkeep)
        rows2 = np.empty((nkeep, N))
        m = 0
        for i in range(k):
            if coef[i] != 0.0:
                A2[m], s2[m], c2[m] = A[i], s[i], coef[i]
                rows2[m] = rows[i]
                m += 1
        A, s, coef, kept_rows = A2, s2, c2, rows2
        has_inv = False
        inv = empty_m
    else:
        kept_rows = rows[:k]
    if not cold:  # verify the KKT conditions (cheap) before trusting a warm start
        tol = alpha1 * (1 + 1e-7) + 1e-12 * scale
        inA = np.zeros(N, dtype=np.bool_)
        for i in range(A.shape[0]):
            inA[A[i]] = True
            if not ((coef[i] > 0.0 and s[i] > 0.0) or (coef[i] < 0.0 and s[i] < 0.0)):
                return False, empty_i, empty_f, empty_f, empty_m, False, alpha1, False
        for j in range(N):
            if inA[j] or blocked[j]:
                continue
            cc = q1[j]
            for i in range(A.shape[0]):
                cc -= coef[i] * kept_rows[i, j]
            if abs(cc) > tol:
                return False, empty_i, empty_f, empty_f, empty_m, False, alpha1, False
    return True, A, s, coef, inv, has_inv, alpha1, capped


def lasso_gram_lars(
    G: np.ndarray, q: np.ndarray, alpha: float, *, usable: np.ndarray | None = None
) -> np.ndarray:
    """Same problem as :func:`lasso_gram_homotopy` via ``sklearn.linear_model.lars_path_gram``."""
    from sklearn.linear_model import lars_path_gram

    q = np.asarray(q, dtype=np.float64)
    beta = np.zeros(q.shape[0])
    idx = np.arange(q.shape[0]) if usable is None else np.flatnonzero(usable)
    if idx.size == 0 or not np.max(np.abs(q[idx])) > alpha:
        return beta
    # n_samples=1 makes scikit-learn's objective ½|e - Dβ|² + α|β|₁ (no 1/n scaling)
    _, _, coef = lars_path_gram(
        q[idx], G[np.ix_(idx, idx)], n_samples=1, alpha_min=float(alpha), method="lasso",
        return_path=False, copy_X=True, copy_Gram=True,
    )
    beta[idx] = coef
    return beta


class SparseCoder:
    """Precomputed Lasso coder for one dictionary ``{Δs_i, Δr_i}``.

    ``rho`` (default 0.1): relative penalty ``α_t = rho |Dᵀe_t|_∞``, in ``(0, 1)``.
    ``alpha``: a fixed penalty instead (unscaled units, see the module docstring); has a dead zone.
    ``solver``: ``"homotopy"`` (compiled, default) or ``"lars"`` (scikit-learn reference).
    ``max_atoms``: at most this many nonzero coefficients (the penalty is raised to the path knot
    where one more would enter; bounds the per-frame cost). None: exact Lasso at ``α_t``.
    """

    def __init__(
        self,
        delta_s: np.ndarray,
        delta_r: np.ndarray,
        *,
        rho: float = 0.1,
        alpha: float | None = None,
        solver: str = "homotopy",
        max_atoms: int | None = None,
        min_atom_norm: float = 1e-12,
    ) -> None:
        if max_atoms is not None and (int(max_atoms) != max_atoms or max_atoms < 1):
            raise ValueError(f"max_atoms must be a positive integer or None, got {max_atoms}")
        if max_atoms is not None and solver == "lars":
            raise ValueError("max_atoms needs solver='homotopy'")
        S = check_float_array(delta_s, "delta_s", ndim=2, dtype=np.float64)
        R = check_float_array(delta_r, "delta_r", ndim=2, dtype=np.float64)
        if S.shape[0] != R.shape[0] or S.shape[0] == 0:
            raise ValueError(f"delta_s {S.shape} and delta_r {R.shape} need the same nonzero number of words")
        if alpha is None:
            if not (np.isfinite(rho) and 0.0 < rho < 1.0):
                raise ValueError(f"rho must be in (0, 1), got {rho}")
        elif not (np.isfinite(alpha) and alpha >= 0.0):
            raise ValueError(f"alpha must be a finite number >= 0, got {alpha}")
        if solver not in ("homotopy", "lars"):
            raise ValueError(f"solver must be 'homotopy' or 'lars', got {solver!r}")
        norms = np.linalg.norm(S, axis=1)
        self.usable = norms > min_atom_norm
        if not self.usable.any():
            raise ValueError("all dictionary words have zero feature change")
        safe = np.where(self.usable, norms, 1.0)
        atoms = np.where(self.usable[:, None], S / safe[:, None], 0.0)  # (N, D) unit rows
        self.atom_norms = norms
        self.Dt = np.ascontiguousarray(atoms, dtype=np.float32)  # Dᵀ, for q = Dᵀe
        self.gram = atoms @ atoms.T  # G = DᵀD (N, N) float64
        self.labels = np.where(self.usable[:, None], R / safe[:, None], 0.0)  # Δr_i / |Δs_i|
        self.rho = float(rho)
        self.alpha = None if alpha is None else float(alpha)
        self.solver = solver
        self.max_atoms = None if max_atoms is None else int(max_atoms)

    @property
    def n_atoms(self) -> int:
        return self.Dt.shape[0]

    @property
    def n_features(self) -> int:
        return self.Dt.shape[1]

    def correlations(self, errors: np.ndarray) -> np.ndarray:
        """``q = Dᵀe`` for errors ``(B, D)`` -> ``(B, N)`` float64."""
        e = np.asarray(errors, dtype=np.float32)
        return (e @ self.Dt.T).astype(np.float64)

    def penalty(self, q: np.ndarray) -> np.ndarray:
        """The α used for each row of ``q`` (B, N)."""
        q = np.atleast_2d(q)
        if self.alpha is not None:
            return np.full(q.shape[0], self.alpha)
        return self.rho * np.max(np.abs(q) * self.usable, axis=1)

    def encode(
        self,
        errors: np.ndarray,
        warm: list[LassoState | None] | None = None,
    ) -> np.ndarray:
        """Coefficients on the *unit-norm* atoms, ``(B, N)`` (or ``(N,)`` for one error).

        ``warm``: optional list (one entry per row, ``None`` for a cold start) of previous
        solutions; it is updated in place with the new ones. Only the speed depends on it.
        """
        e = check_float_array(errors, "errors", ndim=(1, 2), dtype=np.float32)
        single = e.ndim == 1
        e2 = np.atleast_2d(e)
        if e2.shape[1] != self.n_features:
            raise ValueError(f"errors: dimension {e2.shape[1]} does not match the dictionary's {self.n_features}")
        if warm is not None and len(warm) != e2.shape[0]:
            raise ValueError(f"warm: expected {e2.shape[0]} entries, got {len(warm)}")
        q = self.correlations(e2)
        alphas = self.penalty(q)
        out = np.zeros((e2.shape[0], self.n_atoms))
        for b in range(e2.shape[0]):
            if self.solver == "lars":
                out[b] = lasso_gram_lars(self.gram, q[b], float(alphas[b]), usable=self.usable)
                continue
            start = None if warm is None else warm[b]
            out[b], state = lasso_gram_homotopy(
                self.gram, q[b], float(alphas[b]), usable=self.usable, start=start,
                max_atoms=self.max_atoms, return_state=True,
            )
            if warm is not None:
                warm[b] = state
        return out[0] if single else out

    def coefficients(self, errors: np.ndarray) -> np.ndarray:
        """Coefficients β on the original words (``e ≈ Σ β_i Δs_i``)."""
        beta = self.encode(errors)
        return beta / np.where(self.usable, self.atom_norms, 1.0)

    def decode(self, errors: np.ndarray, warm: list[LassoState | None] | None = None) -> np.ndarray:
        """``Σ_i β̂_i Δr_i`` (an estimate of ``r - r*``) for errors ``(B, D)`` -> ``(B, n_dof)``."""
        return self.encode(errors, warm) @ self.labels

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
default solver is an exact LARS-Lasso homotopy on the Gram written in numpy: with
``α = rho α_max`` it follows the path from ``α_max`` and stops after about (number of active
atoms) breakpoints, independent of the conditioning of the dictionary. ``solver="lars"`` uses
scikit-learn's ``lars_path_gram`` for the same problem (slower, a reference).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .validation import as_float_array

_TINY = 1e-300  # positive stand-in for zero (slacks, just-added coefficients)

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

    Implementation: each atom has two "sides" (it enters with sign + when ``c_j = α``, with
    sign - when ``c_j = -α``, ``c = q - Gβ``); their slacks are kept in one 2N vector (``inf``
    when closed), and ``G[A, A]⁻¹`` is updated by Schur complements on each add/drop.
    """
    q = np.asarray(q, dtype=np.float64)
    N = q.shape[0]
    alpha = float(alpha)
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
    """Path from a known solution to the one at ``(q1, alpha1)``; None if it fails."""
    N = q1.shape[0]
    inf = np.inf
    cap = 32
    if start is None:
        absq = np.where(blocked, -1.0, np.abs(q1))
        j = int(np.argmax(absq))
        lam = float(absq[j])
        if not lam > alpha1:
            return np.zeros(N), LassoState(np.zeros(0, np.intp), np.zeros(0), np.zeros(0), q1.copy(), alpha1)
        A0 = np.array([j])
        s0 = np.array([1.0 if q1[j] > 0 else -1.0])
        b0 = s0 * _TINY
        q0, alpha0 = q1, lam
    else:
        A0, s0, b0 = start.active, start.signs, start.coef
        q0, alpha0 = start.q, float(start.alpha)
        if np.any(blocked[A0]):
            return None
    k = A0.size
    cap = max(cap, 2 * k)
    rows = np.empty((cap, N))  # G rows of the active atoms
    rows[:k] = G[A0]
    Minv = np.empty((cap, cap))  # inverse of G[A, A]
    if start is None:
        Minv[0, 0] = 1.0 / G[A0[0], A0[0]]
    elif start.inv is not None and start.inv.shape == (k, k):
        Minv[:k, :k] = start.inv
    else:
        try:
            Minv[:k, :k] = np.linalg.inv(rows[:k][:, A0])
        except np.linalg.LinAlgError:
            return None
    act = np.empty(N, dtype=np.intp)
    sgn = np.empty(N)
    betaA = np.empty(N)
    act[:k], sgn[:k], betaA[:k] = A0, s0, b0
    c = q0 - b0 @ rows[:k]  # correlations at the start
    u2 = np.concatenate([alpha0 - c, alpha0 + c])  # slack of each side; inf = closed
    u2[np.concatenate([blocked, blocked])] = inf
    u2[A0] = u2[A0 + N] = inf
    dq = q1 - q0
    dal = alpha1 - alpha0
    scale = max(alpha0, alpha1, 1e-300)
    if start is not None and np.any(u2 < -1e-9 * scale):  # start is not optimal for its q
        return None
    np.maximum(u2, _TINY, out=u2)  # kept > 0 so that rate / slack is never 0/0
    r2 = np.empty(2 * N)  # rate at which each slack shrinks
    t2 = np.empty(2 * N)  # rate / slack = 1 / (time to reach the boundary)
    t = 0.0  # line parameter, 0 -> 1
    pending, pending_u = -1, 0.0
    if max_steps is None:  # a warm start that needs more breakpoints than a cold one is dropped
        max_steps = 8 * N + 8 if start is None else k + 4
    steps = 0
    capped = False
    cold = start is None
    r2p, r2m = r2[:N], r2[N:]
    while True:
        steps += 1
        if steps > max_steps:
            return None
        # side +: slack α - c shrinks at dc/dt - dα/dt; side -: at -dc/dt - dα/dt
        if cold:  # dq = 0: dβ_A/dt = -dα G_AA⁻¹ s_A, dc/dt = -a
            d = Minv[:k, :k] @ sgn[:k]
            d *= -dal
            a = d @ rows[:k]
            np.negative(a, out=r2p)
            r2m[:] = a
        else:
            d = Minv[:k, :k] @ (dq[act[:k]] - dal * sgn[:k])  # dβ_A/dt
            a = d @ rows[:k]  # d(Gβ)/dt; dc/dt = dq - a
            np.subtract(dq, a, out=r2p)
            np.negative(r2p, out=r2m)
        r2 -= dal
        np.divide(r2, u2, out=t2)  # largest positive ratio enters first; closed sides give 0
        je2 = int(t2.argmax())
        inv_enter = float(t2[je2])
        t_enter = 1.0 / inv_enter if inv_enter > 0.0 else inf
        bk = betaA[:k]
        if k:
            ratio = d / bk  # negative: heading to zero, at time -1/ratio
            jd = int(ratio.argmin())
            t_drop = -1.0 / float(ratio[jd]) if ratio[jd] < 0.0 else inf
        else:
            jd, t_drop = 0, inf
        t_rem = 1.0 - t
        tau = min(t_rem, t_enter, t_drop)
        bk += tau * d
        u2 -= tau * r2
        np.maximum(u2, _TINY, out=u2)
        t += tau
        if pending >= 0:  # re-open the side closed at the last drop
            u2[pending] = max(pending_u - tau * r2[pending], _TINY)
            pending = -1
        if tau == t_rem:
            break
        if t_drop <= t_enter:  # an active coefficient reaches zero: drop it
            col = int(act[jd])
            s_old = sgn[jd]
            last = k - 1
            if jd != last:  # move the dropped atom to the end (swap rows/cols of Minv)
                act[[jd, last]] = act[[last, jd]]
                sgn[[jd, last]] = sgn[[last, jd]]
                betaA[[jd, last]] = betaA[[last, jd]]
                rows[[jd, last]] = rows[[last, jd]]
                Minv[[jd, last], :k] = Minv[[last, jd], :k]
                Minv[:k, [jd, last]] = Minv[:k, [last, jd]]
            m = Minv[:last, last].copy()
            Minv[:last, :last] -= m[:, None] * (m / Minv[last, last])
            k = last
            al_now = alpha0 + t * dal
            same, opp = (col, col + N) if s_old > 0 else (col + N, col)
            u2[opp] = 2.0 * al_now  # c_j = ±α now, so the other side has slack 2α
            u2[same] = inf  # closed for one step: it sits on the boundary
            pending, pending_u = same, 0.0
            continue
        je = je2 % N
        if max_atoms is not None and k >= max_atoms:
            if start is not None:
                return None  # a capped warm path would stop at another q: use a cold start
            alpha1 = alpha0 + t * dal  # exact solution for this larger penalty
            capped = True
            break
        # add atom je (block inverse update via the Schur complement)
        b = rows[:k, je]
        uvec = Minv[:k, :k] @ b
        schur = float(G[je, je] - b @ uvec)
        u2[je] = u2[je + N] = inf
        if not schur > 1e-10 * G[je, je]:
            continue  # dependent on the active set: skip it for good
        if k == cap:
            cap = min(N, 2 * cap)
            rows = np.concatenate([rows, np.empty((cap - rows.shape[0], N))])
            M2 = np.empty((cap, cap))
            M2[:k, :k] = Minv[:k, :k]
            Minv = M2
        Minv[:k, :k] += uvec[:, None] * (uvec / schur)
        Minv[:k, k] = -uvec / schur
        Minv[k, :k] = -uvec / schur
        Minv[k, k] = 1.0 / schur
        rows[k] = G[je]
        act[k], sgn[k] = je, (1.0 if je2 < N else -1.0)
        betaA[k] = sgn[k] * _TINY  # "zero" with the entering sign, so it is not dropped at once
        k += 1
    A = act[:k].copy()
    s = sgn[:k].copy()
    coef = betaA[:k].copy()
    # polish: solve G[A, A] β = q_A - α s for the final active set and signs, with one step of
    # iterative refinement on the maintained inverse (removes the drift of the path updates)
    inv = Minv[:k, :k].copy() if k else None
    if k:
        rhs = q1[A] - alpha1 * s
        exact = inv @ rhs
        exact += inv @ (rhs - G[np.ix_(A, A)] @ exact)
        if np.all(np.sign(exact) == s):
            coef = exact
    keep = coef != 0.0
    if not keep.all():
        A, s, coef, inv = A[keep], s[keep], coef[keep], None
    if start is not None:  # verify the KKT conditions (cheap) before trusting a warm start
        cc = q1 - coef @ rows[:k][keep] if not keep.all() else q1 - coef @ rows[:k]
        viol = np.abs(cc)
        viol[A] = 0.0
        viol[blocked] = 0.0
        if np.any(viol > alpha1 * (1 + 1e-7) + 1e-12 * scale) or np.any(np.sign(coef) != s):
            return None
    beta = np.zeros(N)
    beta[A] = coef
    return beta, LassoState(A, s, coef, q1.copy(), alpha1, inv, capped)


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
    ``solver``: ``"homotopy"`` (numpy, default) or ``"lars"`` (scikit-learn reference).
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
        S = as_float_array(delta_s, "delta_s", ndim=2, dtype=np.float64)
        R = as_float_array(delta_r, "delta_r", ndim=2, dtype=np.float64)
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
        e = as_float_array(errors, "errors", ndim=(1, 2), dtype=np.float32)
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

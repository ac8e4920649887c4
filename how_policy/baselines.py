"""Classical Jacobian-based visual servo baselines with the same ``predict`` interface.

* :class:`InteractionMatrixServo`: ``v = -λ L⁺ (s - s*)`` with the interaction matrix
  ``L = ∂s/∂r`` (D x n_dof) fitted by least squares to recorded words ``Δs ≈ L Δr``.
* :class:`BroydenServo`: model-free adaptive servo (Navarro-Alarcon et al.),
  ``v = -λ Ĵ⁺ (s - s*)`` with ``Ĵ`` corrected every step by Broyden's rule
  ``Ĵ ← Ĵ + γ (Δs - Ĵ Δr) Δrᵀ / (Δrᵀ Δr)`` from the observed feature change ``Δs`` and the
  executed displacement ``Δr`` (the previous action times ``max_step``, assumed executed);
  ``Ĵ`` restarts from its initial value each episode; the velocity is saturated by the action
  conversion.

Features are high-dimensional (thousands of values) and their changes are mostly spanned by a
few directions, so both baselines can work in a projection ``z = P s`` onto the top
``n_components`` right singular vectors of the word matrix Δs (an uncentred PCA; the words are
differences, so they are already centred around zero). ``n_components=None`` keeps the full
feature space.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .servo import ServoPolicyBase
from .validation import as_float_array
from .dictionary import VisualFeedbackDictionary

__all__ = [
    "BroydenServo",
    "InteractionMatrixServo",
    "broyden_update",
    "fit_interaction_matrix",
    "word_projection",
]

Words = VisualFeedbackDictionary | tuple[np.ndarray, np.ndarray]


def _words(words: Words, feature: Any) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(words, VisualFeedbackDictionary):
        if feature is not None:
            words.check_feature(feature)
        return words.delta_s.astype(np.float64), words.delta_r.astype(np.float64)
    if not isinstance(words, (tuple, list)) or len(words) != 2:
        raise ValueError("words must be a VisualFeedbackDictionary or a (delta_s, delta_r) pair")
    S = as_float_array(words[0], "delta_s", ndim=2)
    R = as_float_array(words[1], "delta_r", ndim=2)
    if S.shape[0] != R.shape[0]:
        raise ValueError(f"delta_s has {S.shape[0]} words but delta_r has {R.shape[0]}")
    return S, R


def word_projection(delta_s: np.ndarray, n_components: int | None) -> np.ndarray | None:
    """Rows: top right singular vectors of ``delta_s`` (``(k, D)``), or None for no projection."""
    S = as_float_array(delta_s, "delta_s", ndim=2)
    if n_components is None or n_components >= S.shape[1]:
        return None
    if int(n_components) != n_components or n_components < 1:
        raise ValueError(f"n_components must be a positive integer or None, got {n_components}")
    k = min(int(n_components), S.shape[0])
    _, _, vt = np.linalg.svd(S, full_matrices=False)
    return np.ascontiguousarray(vt[:k])


def fit_interaction_matrix(delta_s: np.ndarray, delta_r: np.ndarray, ridge: float = 0.0) -> np.ndarray:
    """Least-squares ``L`` (D x n_dof) with ``Δs_i ≈ L Δr_i`` (optional ridge on ``L``)."""
    S = as_float_array(delta_s, "delta_s", ndim=2)
    R = as_float_array(delta_r, "delta_r", ndim=2)
    if S.shape[0] != R.shape[0]:
        raise ValueError(f"delta_s has {S.shape[0]} words but delta_r has {R.shape[0]}")
    if S.shape[0] < R.shape[1]:
        raise ValueError(f"need at least {R.shape[1]} words to fit an interaction matrix, got {S.shape[0]}")
    RtR = R.T @ R + ridge * np.eye(R.shape[1])
    if np.linalg.matrix_rank(RtR) < R.shape[1]:
        raise ValueError("delta_r does not excite every degree of freedom (rank-deficient)")
    return np.linalg.solve(RtR, R.T @ S).T


def _damped_pinv(J: np.ndarray, damping: float) -> np.ndarray:
    """``(JᵀJ + μ I)⁻¹ Jᵀ`` with ``μ = damping * trace(JᵀJ) / n`` (a pseudo-inverse when 0)."""
    JtJ = J.T @ J
    if damping > 0:
        JtJ = JtJ + damping * np.trace(JtJ) / JtJ.shape[0] * np.eye(JtJ.shape[0])
        return np.linalg.solve(JtJ, J.T)
    return np.linalg.pinv(J)


def broyden_update(J: np.ndarray, ds: np.ndarray, dr: np.ndarray, gamma: float = 0.5) -> np.ndarray:
    """One Broyden step ``J + γ (Δs - J Δr) Δrᵀ / (Δrᵀ Δr)`` (returns a new array; ``J`` for
    ``Δr = 0``)."""
    J = np.asarray(J, dtype=np.float64)
    ds = np.asarray(ds, dtype=np.float64).ravel()
    dr = np.asarray(dr, dtype=np.float64).ravel()
    if J.shape != (ds.size, dr.size):
        raise ValueError(f"J {J.shape} does not match Δs {ds.shape} and Δr {dr.shape}")
    nrm = float(dr @ dr)
    if nrm <= 0.0:
        return J.copy()
    return J + gamma * np.outer(ds - J @ dr, dr) / nrm


class _JacobianServo(ServoPolicyBase):
    """Shared parts: words, projection and the initial Jacobian."""

    def __init__(
        self,
        words: Words | None,
        feature: Any | None,
        *,
        jacobian: np.ndarray | None,
        n_components: int | None,
        ridge: float,
        damping: float,
        gain: float,
        max_step: float | np.ndarray,
        control_rate: float,
        goal_mode: str,
        goal_images: Sequence[np.ndarray] | np.ndarray | None,
        goal_costs: Sequence[float] | np.ndarray | None,
        reach_tol: float,
        **servo_settings: Any,
    ) -> None:
        if words is None and jacobian is None:
            raise ValueError("give words (a dictionary or (delta_s, delta_r)) or a jacobian")
        if not (np.isfinite(damping) and damping >= 0):
            raise ValueError(f"damping must be >= 0, got {damping}")
        S = R = None
        if words is not None:
            S, R = _words(words, feature)
        self.projection = word_projection(S, n_components) if S is not None else None
        P = self.projection
        if jacobian is not None:
            J = as_float_array(jacobian, "jacobian", ndim=2)
            dim = S.shape[1] if S is not None else None
            if P is not None and J.shape[0] == P.shape[1]:
                J = P @ J  # a full-space Jacobian, projected
            elif P is not None and J.shape[0] != P.shape[0]:
                raise ValueError(
                    f"jacobian rows {J.shape[0]} match neither the feature dim {P.shape[1]} "
                    f"nor n_components {P.shape[0]}"
                )
            elif P is None and dim is not None and J.shape[0] != dim:
                raise ValueError(f"jacobian rows {J.shape[0]} do not match the feature dim {dim}")
            if R is not None and J.shape[1] != R.shape[1]:
                raise ValueError(f"jacobian columns {J.shape[1]} do not match n_dof {R.shape[1]}")
        else:
            Z = S if P is None else S @ P.T
            J = fit_interaction_matrix(Z, R, ridge)
        self.jacobian0 = J  # (k, n_dof) in the (projected) working space
        self.damping = float(damping)
        self._dim = (S.shape[1] if S is not None else (P.shape[1] if P is not None else J.shape[0]))
        super().__init__(
            feature,
            n_dof=J.shape[1],
            gain=gain,
            max_step=max_step,
            control_rate=control_rate,
            goal_mode=goal_mode,
            goal_images=goal_images,
            goal_costs=goal_costs,
            reach_tol=reach_tol,
            **servo_settings,
        )

    @property
    def feature_dim(self) -> int:
        return self._dim

    def project(self, x: np.ndarray) -> np.ndarray:
        """Features/errors ``(B, D)`` in the working space ``(B, k)``."""
        x = np.asarray(x, dtype=np.float64)
        return x if self.projection is None else x @ self.projection.T


class InteractionMatrixServo(_JacobianServo):
    """``v = -λ L⁺ P (s - s*)`` with ``L`` fitted by least squares to the words (or given).

    ``words``: a :class:`VisualFeedbackDictionary` or ``(delta_s, delta_r)``; ``jacobian``: use
    this ``L`` (D x n_dof, or k x n_dof in the projected space) instead of fitting one.
    ``n_components``: PCA projection size (None: full feature space). ``damping``: relative
    Levenberg damping of the pseudo-inverse (0: plain pseudo-inverse). The other arguments and
    ``servo_settings`` (goal handling and saturation) are :class:`ServoPolicyBase`'s.
    """

    def __init__(
        self,
        words: Words | None,
        feature: Any | None = None,
        gain: float = 2.0,
        max_step: float | np.ndarray = 0.02,
        control_rate: float = 10.0,
        goal_mode: str = "single",
        goal_images: Sequence[np.ndarray] | np.ndarray | None = None,
        goal_costs: Sequence[float] | np.ndarray | None = None,
        reach_tol: float = 0.1,
        *,
        jacobian: np.ndarray | None = None,
        n_components: int | None = None,
        ridge: float = 0.0,
        damping: float = 0.0,
        **servo_settings: Any,
    ) -> None:
        super().__init__(
            words, feature, jacobian=jacobian, n_components=n_components, ridge=ridge, damping=damping,
            gain=gain, max_step=max_step, control_rate=control_rate, goal_mode=goal_mode,
            goal_images=goal_images, goal_costs=goal_costs, reach_tol=reach_tol, **servo_settings,
        )
        self.interaction_matrix = self.jacobian0
        self._pinv = _damped_pinv(self.jacobian0, self.damping)  # (n_dof, k)

    def _velocity_batch(self, errors: np.ndarray, env_ids: np.ndarray | None, goals: np.ndarray | None = None,
                        final: np.ndarray | None = None) -> np.ndarray:
        return self.project(errors) @ self._pinv.T


class BroydenServo(_JacobianServo):
    """Model-free adaptive servo: ``v = -λ Ĵ⁺ P (s - s*)`` with online Broyden updates of ``Ĵ``.

    ``Ĵ`` starts from the least-squares interaction matrix of ``words`` (or ``jacobian``) and is
    corrected each step with rate ``gamma`` from ``Δz = P(s_t - s_{t-1})`` and the displacement
    commanded at the previous step (``action * max_step``; steps with ``|Δr| < min_step`` are
    skipped). ``Ĵ`` and the memory are reset where ``episode_start`` is true.
    ``n_components`` defaults to 32 (PCA of the words), ``damping`` to 1e-3 (relative). The other
    arguments and ``servo_settings`` (goal handling and saturation) are :class:`ServoPolicyBase`'s.
    """

    def __init__(
        self,
        words: Words | None,
        feature: Any | None = None,
        gain: float = 2.0,
        max_step: float | np.ndarray = 0.02,
        control_rate: float = 10.0,
        goal_mode: str = "single",
        goal_images: Sequence[np.ndarray] | np.ndarray | None = None,
        goal_costs: Sequence[float] | np.ndarray | None = None,
        reach_tol: float = 0.1,
        *,
        gamma: float = 0.5,
        jacobian: np.ndarray | None = None,
        n_components: int | None = 32,
        ridge: float = 0.0,
        damping: float = 1e-3,
        min_step: float = 1e-9,
        **servo_settings: Any,
    ) -> None:
        if not (np.isfinite(gamma) and 0 < gamma <= 1):
            raise ValueError(f"gamma must be in (0, 1], got {gamma}")
        super().__init__(
            words, feature, jacobian=jacobian, n_components=n_components, ridge=ridge, damping=damping,
            gain=gain, max_step=max_step, control_rate=control_rate, goal_mode=goal_mode,
            goal_images=goal_images, goal_costs=goal_costs, reach_tol=reach_tol, **servo_settings,
        )
        self.gamma = float(gamma)
        self.min_step = float(min_step)
        self._pinv0 = _damped_pinv(self.jacobian0, self.damping)

    def _reset_env(self, i: int, st: Any) -> None:
        st.extra.clear()

    def jacobian(self, env_id: int = 0) -> np.ndarray:
        """The current Ĵ of env ``env_id`` (working space, ``(k, n_dof)``)."""
        return self._state(env_id).extra.get("J", self.jacobian0).copy()

    def _before_step(self, features: np.ndarray, env_ids: np.ndarray, fresh: np.ndarray) -> None:
        z = self.project(features)
        for b, i in enumerate(env_ids):
            ex = self._envs[i].extra
            if "z_prev" in ex:
                dr = ex["dr_prev"]
                if float(np.linalg.norm(dr)) >= self.min_step:
                    ex["J"] = broyden_update(ex.get("J", self.jacobian0), z[b] - ex["z_prev"], dr, self.gamma)
                    ex["pinv"] = _damped_pinv(ex["J"], self.damping)
            ex["z_now"] = z[b]

    def _velocity_batch(self, errors: np.ndarray, env_ids: np.ndarray | None, goals: np.ndarray | None = None,
                        final: np.ndarray | None = None) -> np.ndarray:
        z = self.project(errors)
        if env_ids is None:
            return z @ self._pinv0.T
        out = np.empty((z.shape[0], self.n_dof))
        for b, i in enumerate(env_ids):
            out[b] = self._envs[i].extra.get("pinv", self._pinv0) @ z[b]
        return out

    def _after_step(self, features: np.ndarray, actions: np.ndarray, env_ids: np.ndarray) -> None:
        disp = self.displacement(actions)
        for b, i in enumerate(env_ids):
            ex = self._envs[i].extra
            ex["z_prev"] = ex.pop("z_now")
            ex["dr_prev"] = disp[b]

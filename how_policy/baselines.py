"""Classical Jacobian-based visual servo baselines with the same ``predict`` interface.

* :class:`InteractionMatrixServo`: ``v = -λ L⁺ (s - s*)`` with the interaction matrix
  ``L = ∂s/∂r`` (D x n_dof) fitted by least squares to recorded words ``Δs ≈ L Δr``.
* :class:`BroydenServo`: model-free adaptive servo (Navarro-Alarcon et al.),
  ``v = -λ Ĵ⁺ (s - s*)`` with ``Ĵ`` corrected every step by Broyden's rule
  ``Ĵ ← Ĵ + γ (Δs - Ĵ Δr) Δrᵀ / (Δrᵀ Δr)`` from the observed feature change ``Δs`` and the
  executed displacement ``Δr`` (the previous action times ``max_step``, assumed executed; steps
  shorter than :data:`MIN_CORRECTION_STEP` are not used); ``Ĵ`` restarts from its initial value each
  episode; the velocity is saturated by the action conversion.

Features are high-dimensional (thousands of values) and their changes are mostly spanned by a
few directions, so both baselines can work in a projection ``z = P s`` onto the top
``n_components`` right singular vectors of the word matrix Δs (an uncentred PCA; the words are
differences, so they are already centred around zero). ``n_components=None`` keeps the full
feature space.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .dictionary import VisualFeedbackDictionary
from .servo import EpisodeState, ServoPolicyBase
from .settings import BroydenSettings, InteractionSettings, ServoSettings
from .validation import check_float_array

__all__ = [
    "BroydenEpisodeState",
    "BroydenServo",
    "InteractionMatrixServo",
    "MIN_CORRECTION_STEP",
    "broyden_update",
    "fit_interaction_matrix",
    "word_projection",
]

Words = VisualFeedbackDictionary | tuple[np.ndarray, np.ndarray]

# The Broyden servo corrects Ĵ only from steps whose commanded displacement |Δr| is at least this long
# (configuration units): a zero step (holding still) carries no information on Ĵ.
MIN_CORRECTION_STEP = 1e-9


def _words(words: Words, feature: Any) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(words, VisualFeedbackDictionary):
        if feature is not None:
            words.check_feature(feature)
        return words.delta_s.astype(np.float64), words.delta_r.astype(np.float64)
    if not isinstance(words, (tuple, list)) or len(words) != 2:
        raise ValueError("words must be a VisualFeedbackDictionary or a (delta_s, delta_r) pair")
    S = check_float_array(words[0], "delta_s", ndim=2)
    R = check_float_array(words[1], "delta_r", ndim=2)
    if S.shape[0] != R.shape[0]:
        raise ValueError(f"delta_s has {S.shape[0]} words but delta_r has {R.shape[0]}")
    return S, R


def word_projection(delta_s: np.ndarray, n_components: int | None) -> np.ndarray | None:
    """Rows: top right singular vectors of ``delta_s`` (``(k, D)``), or None for no projection."""
    S = check_float_array(delta_s, "delta_s", ndim=2)
    if n_components is None or n_components >= S.shape[1]:
        return None
    if int(n_components) != n_components or n_components < 1:
        raise ValueError(f"n_components must be a positive integer or None, got {n_components}")
    k = min(int(n_components), S.shape[0])
    _, _, vt = np.linalg.svd(S, full_matrices=False)
    return np.ascontiguousarray(vt[:k])


def fit_interaction_matrix(delta_s: np.ndarray, delta_r: np.ndarray) -> np.ndarray:
    """Least-squares ``L`` (D x n_dof) with ``Δs_i ≈ L Δr_i`` (the normal equations, solved exactly)."""
    S = check_float_array(delta_s, "delta_s", ndim=2)
    R = check_float_array(delta_r, "delta_r", ndim=2)
    if S.shape[0] != R.shape[0]:
        raise ValueError(f"delta_s has {S.shape[0]} words but delta_r has {R.shape[0]}")
    if S.shape[0] < R.shape[1]:
        raise ValueError(f"need at least {R.shape[1]} words to fit an interaction matrix, got {S.shape[0]}")
    RtR = R.T @ R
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


def broyden_update(J: np.ndarray, ds: np.ndarray, dr: np.ndarray, gamma: float) -> np.ndarray:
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

    def __init__(self, words: Words | None, feature: Any | None, jacobian: np.ndarray | None,
                 settings: ServoSettings | None, values: dict[str, Any]) -> None:
        if words is None and jacobian is None:
            raise ValueError("give words (a dictionary or (delta_s, delta_r)) or a jacobian")
        chosen, robot = self.split_arguments(settings, values)
        fit = chosen.jacobian
        S = R = None
        if words is not None:
            S, R = _words(words, feature)
        self.projection = word_projection(S, fit.n_components) if S is not None else None
        P = self.projection
        if jacobian is not None:
            J = check_float_array(jacobian, "jacobian", ndim=2)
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
            J = fit_interaction_matrix(Z, R)
        self.jacobian0 = J  # (k, n_dof) in the (projected) working space
        self._dim = (S.shape[1] if S is not None else (P.shape[1] if P is not None else J.shape[0]))
        if isinstance(words, VisualFeedbackDictionary):
            robot.setdefault("image_size", words.image_size)
        super().__init__(feature, n_dof=J.shape[1], settings=chosen, **robot)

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
    ``settings``: a :class:`how_policy.settings.InteractionSettings` (or its settings by name: the
    projection ``n_components``, the pseudo-inverse's ``damping``, and goal handling); the
    robot and goal arguments are :class:`ServoPolicyBase`'s.
    """

    settings_type = InteractionSettings

    def __init__(self, words: Words | None, feature: Any | None = None, *, jacobian: np.ndarray | None = None,
                 settings: InteractionSettings | None = None, **values: Any) -> None:
        super().__init__(words, feature, jacobian, settings, values)
        self.interaction_matrix = self.jacobian0
        self._pinv = _damped_pinv(self.jacobian0, self.settings.jacobian.damping)  # (n_dof, k)

    def _config_error_estimate(self, errors: np.ndarray, env_ids: np.ndarray | None, goals: np.ndarray | None = None,
                               final: np.ndarray | None = None) -> np.ndarray:
        """``L⁺ P (s - s*)``, the estimate of ``r - r*``."""
        return self.project(errors) @ self._pinv.T


@dataclass
class BroydenEpisodeState(EpisodeState):
    """The Broyden servo's episode state.

    :param jacobian: the corrected Ĵ (None: still the initial one) and ``pinv`` its damped pseudo-inverse.
    :param z_prev: the projected features of the previous step, ``dr_prev`` the displacement commanded
        there, ``z_now`` this step's projected features.
    """

    jacobian: np.ndarray | None = None
    pinv: np.ndarray | None = None
    z_prev: np.ndarray | None = None
    dr_prev: np.ndarray | None = None
    z_now: np.ndarray | None = None


class BroydenServo(_JacobianServo):
    """Model-free adaptive servo: ``v = -λ Ĵ⁺ P (s - s*)`` with online Broyden updates of ``Ĵ``.

    ``Ĵ`` starts from the least-squares interaction matrix of ``words`` (or ``jacobian``) and is
    corrected each step with rate ``gamma`` from ``Δz = P(s_t - s_{t-1})`` and the displacement
    commanded at the previous step (``action * max_step``; steps with ``|Δr| <`` :data:`MIN_CORRECTION_STEP`
    are skipped). ``Ĵ`` and the memory are reset where ``episode_start`` is true. ``settings``: a
    :class:`how_policy.settings.BroydenSettings` (or its settings by name).
    """

    settings_type = BroydenSettings
    state_type = BroydenEpisodeState

    def __init__(self, words: Words | None, feature: Any | None = None, *, jacobian: np.ndarray | None = None,
                 settings: BroydenSettings | None = None, **values: Any) -> None:
        super().__init__(words, feature, jacobian, settings, values)
        self._pinv0 = _damped_pinv(self.jacobian0, self.settings.jacobian.damping)

    def jacobian(self, env_id: int = 0) -> np.ndarray:
        """The current Ĵ of env ``env_id`` (working space, ``(k, n_dof)``)."""
        J = self.episode_state(env_id).jacobian
        return (self.jacobian0 if J is None else J).copy()

    def _before_step(self, features: np.ndarray, env_ids: np.ndarray, fresh: np.ndarray) -> None:
        z = self.project(features)
        update = self.settings.update
        for b, i in enumerate(env_ids):
            st = self._envs[i]
            if st.z_prev is not None and float(np.linalg.norm(st.dr_prev)) >= MIN_CORRECTION_STEP:
                J = self.jacobian0 if st.jacobian is None else st.jacobian
                st.jacobian = broyden_update(J, z[b] - st.z_prev, st.dr_prev, update.gamma)
                st.pinv = _damped_pinv(st.jacobian, self.settings.jacobian.damping)
            st.z_now = z[b]

    def _config_error_estimate(self, errors: np.ndarray, env_ids: np.ndarray | None, goals: np.ndarray | None = None,
                               final: np.ndarray | None = None) -> np.ndarray:
        """``Ĵ⁺ P (s - s*)`` with each env's current ``Ĵ`` (the initial one where stateless), the estimate of
        ``r - r*``."""
        z = self.project(errors)
        if env_ids is None:
            return z @ self._pinv0.T
        out = np.empty((z.shape[0], self.n_dof))
        for b, i in enumerate(env_ids):
            pinv = self._envs[i].pinv
            out[b] = (self._pinv0 if pinv is None else pinv) @ z[b]
        return out

    def _after_step(self, features: np.ndarray, actions: np.ndarray, env_ids: np.ndarray) -> None:
        disp = self.displacement(actions)
        for b, i in enumerate(env_ids):
            st = self._envs[i]
            st.z_prev, st.z_now = st.z_now, None
            st.dr_prev = disp[b]

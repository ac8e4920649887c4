"""Visual feedback dictionary (Algorithm 2), its file format, and the sparse coder."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from sklearn.linear_model import Lasso

from how_policy.dictionary import (FORMAT_VERSION, LOCAL_ARRAYS, VisualFeedbackDictionary, build_dictionary,
                                   goal_local_words, sample_word_pairs)
from how_policy.sparse import SparseCoder, lasso_gram_homotopy, lasso_gram_lars

D, NDOF = 120, 6
FEATURE_CFG = {"name": "linear_test", "dim": D, "seed": 3, "blocks": [1, 2]}


def linear_trajectories(rng: np.random.Generator, A: np.ndarray, n_traj: int = 4, T: int = 30, noise: float = 0.0):
    """Random-walk configurations r_t and features s_t = A r_t (+ noise)."""
    feats, confs = [], []
    for _ in range(n_traj):
        r = np.cumsum(rng.standard_normal((T, A.shape[1])) * 0.02, axis=0)
        s = r @ A.T + noise * rng.standard_normal((T, A.shape[0]))
        feats.append(s.astype(np.float32))
        confs.append(r)
    return feats, confs


def small_dictionary(seed: int = 0, n_pairs: int = 300, n_words: int = 40) -> VisualFeedbackDictionary:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((D, NDOF)) / np.sqrt(D)
    feats, confs = linear_trajectories(rng, A)
    return build_dictionary(feats, confs, n_pairs, n_words, 10.0, rng, FEATURE_CFG)


# ----------------------------------------------------------------------------- building


def test_words_follow_the_papers_normalisation():
    rng = np.random.default_rng(1)
    A = rng.standard_normal((D, NDOF))
    feats, confs = linear_trajectories(rng, A)
    vfd = build_dictionary(feats, confs, n_pairs=200, n_words=200, frame_rate=25.0, rng=rng)
    # noise-free linear data: every word satisfies Δs = A Δr, with Δr = (r_p - r_q) / ((p - q) / C_fr)
    np.testing.assert_allclose(vfd.delta_s, vfd.delta_r.astype(np.float64) @ A.T, rtol=1e-3, atol=1e-3)
    # and Δr is a velocity: its scale grows with the frame rate (steps of ~0.02 per frame at 25 fps)
    typical = np.median(np.abs(vfd.delta_r))
    assert 0.05 < typical < 0.6
    assert vfd.delta_s.dtype == np.float32 and vfd.delta_r.dtype == np.float32
    assert vfd.meta["n_pairs"] == 200 and vfd.meta["frame_rate"] == 25.0


def test_kmeans_keeps_distinct_sampled_words():
    vfd = small_dictionary(n_pairs=300, n_words=40)
    assert vfd.delta_s.shape == (40, D) and vfd.delta_r.shape == (40, NDOF)
    assert np.unique(vfd.delta_s, axis=0).shape[0] == 40
    assert vfd.meta["n_words"] == 40 and vfd.feature_config == FEATURE_CFG


def test_build_is_reproducible_from_the_generator():
    a, b, c = small_dictionary(5), small_dictionary(5), small_dictionary(6)
    assert np.array_equal(a.delta_s, b.delta_s) and np.array_equal(a.delta_r, b.delta_r)
    assert not np.array_equal(a.delta_s, c.delta_s)


def test_kmeans_on_principal_components_keeps_full_samples_covering_every_group():
    # frames in six well-separated groups of a 600-dimensional feature: K-means on 8 principal components
    # keeps words between every pair of groups that K-means on the full features keeps
    rng = np.random.default_rng(3)
    centres = rng.standard_normal((6, 600)).astype(np.float32) * 10
    feats = [np.repeat(centres, 20, axis=0)[rng.permutation(120)] + rng.standard_normal((120, 600)).astype(np.float32)
             for _ in range(3)]
    confs = [np.cumsum(rng.standard_normal((120, NDOF)), axis=0) for _ in range(3)]
    full = build_dictionary(feats, confs, 400, 30, 10.0, np.random.default_rng(0))
    reduced = build_dictionary(feats, confs, 400, 30, 10.0, np.random.default_rng(0), kmeans_dims=8)
    assert reduced.meta["kmeans_dims"] == 8 and "kmeans_dims" not in full.meta
    assert reduced.delta_s.shape == full.delta_s.shape == (30, 600)
    # the same word samples are drawn (one generator) and every kept word is one of them, in full
    samples = build_dictionary(feats, confs, 400, 400, 10.0, np.random.default_rng(0))
    assert {w.tobytes() for w in reduced.delta_s} <= {w.tobytes() for w in samples.delta_s}
    def pairs_of_groups(vfd):  # a word is a scaled difference of two frames: which two groups (or one) it joins
        diffs = (centres[:, None] - centres[None]).reshape(36, -1)
        norms = np.linalg.norm(diffs, axis=1)
        out = set()
        for w in vfd.delta_s:
            cos = diffs @ w / np.maximum(norms * np.linalg.norm(w), 1e-9)
            out.add(int(np.argmax(cos)) if cos.max() > 0.8 else -1)  # -1: within one group
        return out
    assert len(pairs_of_groups(full)) > 15 and len(pairs_of_groups(reduced)) >= 0.8 * len(pairs_of_groups(full))
    again = build_dictionary(feats, confs, 400, 30, 10.0, np.random.default_rng(0), kmeans_dims=8)
    assert np.array_equal(again.delta_s, reduced.delta_s)
    for bad in (0, 601, 2.5, True):
        with pytest.raises(ValueError, match="kmeans_dims must be None or an integer in"):
            build_dictionary(feats, confs, 400, 30, 10.0, np.random.default_rng(0), kmeans_dims=bad)


def test_pairs_stay_inside_one_trajectory_and_differ():
    rng = np.random.default_rng(0)
    k, p, q = sample_word_pairs([1, 5, 3], 2000, rng)
    lengths = np.array([1, 5, 3])
    assert np.all(k != 0)  # a one-frame trajectory has no pair
    assert np.all(p != q) and np.all(p < lengths[k]) and np.all(q < lengths[k])
    assert abs(np.mean(k == 1) - 20 / 26) < 0.05  # uniform over ordered pairs: 20 vs 6


def test_final_pairs_pair_every_frame_with_its_trajectorys_last():
    rng = np.random.default_rng(0)
    lengths = np.array([1, 5, 3])
    k, p, q = sample_word_pairs(lengths, 3000, rng, pairs="final")
    assert np.all(k != 0) and np.all(q == lengths[k] - 1) and np.all(p < q)
    assert abs(np.mean(k == 1) - 4 / 6) < 0.05  # weighted by the other frames: 4 vs 2
    assert set(p[k == 1]) == {0, 1, 2, 3}
    # words are (s - s_T, r - r_T) per second: on linear data Δs = A Δr still holds, and every word's
    # configuration change points at the trajectory's end (Δr = (r_p - r_T) / ((p - T + 1) / C_fr))
    A = rng.standard_normal((D, NDOF))
    feats, confs = linear_trajectories(rng, A, n_traj=1, T=12)
    vfd = build_dictionary(feats, confs, n_pairs=11, n_words=11, frame_rate=10.0, rng=np.random.default_rng(1),
                           pairs="final")
    np.testing.assert_allclose(vfd.delta_s, vfd.delta_r.astype(np.float64) @ A.T, rtol=1e-3, atol=1e-3)
    expected = np.array([(confs[0][t] - confs[0][-1]) / ((t - 11) / 10.0) for t in range(11)])
    got = vfd.delta_r.astype(np.float64)
    assert all(np.min(np.abs(expected - w).max(axis=1)) < 1e-5 for w in got)
    assert vfd.meta["pairs"] == "final"
    assert "pairs" not in small_dictionary().meta  # the default leaves the header of earlier files as it was
    with pytest.raises(ValueError, match="pairs must be one of"):
        sample_word_pairs(lengths, 10, rng, pairs="last")
    with pytest.raises(ValueError, match="pairs must be one of"):
        build_dictionary(feats, confs, 11, 11, 10.0, rng, pairs="nearest")


def test_next_pairs_pair_every_frame_with_its_next_anchor():
    lengths = np.array([10, 6])
    anchors = [np.array([3, 7, 9]), np.array([5])]
    k, p, q = sample_word_pairs(lengths, 4000, np.random.default_rng(0), pairs="next", anchors=anchors)
    for i in (0, 1):
        a = anchors[i]
        assert np.array_equal(q[k == i], a[np.searchsorted(a, p[k == i], side="right")])
    assert np.all(p < q) and set(zip(p[k == 0], q[k == 0])) == {(t, 3 if t < 3 else 7 if t < 7 else 9)
                                                                 for t in range(9)}
    # the last frame as the only anchor draws exactly what "final" draws
    final = sample_word_pairs(lengths, 50, np.random.default_rng(4), pairs="final")
    nxt = sample_word_pairs(lengths, 50, np.random.default_rng(4), pairs="next", anchors=[[9], [5]])
    assert all(np.array_equal(x, y) for x, y in zip(final, nxt))
    rng = np.random.default_rng(1)
    feats, confs = linear_trajectories(rng, rng.standard_normal((D, NDOF)), n_traj=2, T=10)
    vfd = build_dictionary(feats, confs, 30, 10, 10.0, rng, pairs="next", anchors=[[4, 9], [9]])
    assert vfd.meta["pairs"] == "next" and vfd.meta["anchors"] == [[4, 9], [9]]
    for bad, message in (([[4, 8], [9]], r"anchors\[0\]: expected increasing frame indices in \[1, 9\] ending at 9"),
                         ([[0, 9], [9]], r"anchors\[0\]"), ([[9]], "1 arrays for 2 trajectories"),
                         ([[9], [1.5]], r"anchors\[1\]: expected a non-empty 1-D integer array")):
        with pytest.raises(ValueError, match=message):
            build_dictionary(feats, confs, 30, 10, 10.0, rng, pairs="next", anchors=bad)
    with pytest.raises(ValueError, match='needs anchors'):
        sample_word_pairs([10], 5, rng, pairs="next")
    with pytest.raises(ValueError, match='needs anchors'):
        build_dictionary(feats, confs, 30, 10, 10.0, rng, pairs="next")
    with pytest.raises(ValueError, match='anchors are for pairs="next" only'):
        build_dictionary(feats, confs, 30, 10, 10.0, rng, pairs="final", anchors=[[9], [9]])


def test_build_rejects_bad_input():
    rng = np.random.default_rng(0)
    f = [np.zeros((10, 4), np.float32)]
    c = [np.zeros((10, 6))]
    with pytest.raises(ValueError, match="n_words"):
        build_dictionary(f, c, 5, 10, 10.0, rng)
    with pytest.raises(ValueError, match="configurations"):
        build_dictionary(f, [np.zeros((9, 6))], 20, 5, 10.0, rng)
    bad = [np.full((10, 4), np.nan, np.float32)]
    with pytest.raises(ValueError, match="NaN"):
        build_dictionary(bad, c, 20, 5, 10.0, rng)
    with pytest.raises(ValueError, match="frame_rate"):
        build_dictionary(f, c, 20, 5, 0.0, rng)


# ----------------------------------------------------------------------------- file format


def test_save_load_round_trip_is_bit_exact(tmp_path):
    vfd = small_dictionary()
    path = tmp_path / "dict.npz"
    vfd.save(path)
    back = VisualFeedbackDictionary.load(path, feature=FEATURE_CFG)
    assert back.delta_s.tobytes() == vfd.delta_s.tobytes()
    assert back.delta_r.tobytes() == vfd.delta_r.tobytes()
    assert back.feature_config == vfd.feature_config and back.meta == vfd.meta


def _write_npz(path, **arrays):
    with open(path, "wb") as fh:
        np.savez(fh, **arrays)


def _parts(vfd: VisualFeedbackDictionary):
    return {"delta_s": vfd.delta_s, "delta_r": vfd.delta_r, "header": np.array(json.dumps(vfd.header()))}


def test_load_rejects_corrupt_and_truncated_files(tmp_path):
    vfd = small_dictionary()
    good = tmp_path / "good.npz"
    vfd.save(good)
    raw = good.read_bytes()
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"this is not a zip file at all")
    with pytest.raises(ValueError, match="corrupt"):
        VisualFeedbackDictionary.load(garbage)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(ValueError, match="corrupt"):
        VisualFeedbackDictionary.load(truncated)


def test_load_rejects_wrong_version_missing_keys_shapes_and_nan(tmp_path):
    vfd = small_dictionary()
    parts = _parts(vfd)
    header = vfd.header()

    p = tmp_path / "version.npz"
    _write_npz(p, **{**parts, "header": np.array(json.dumps({**header, "format_version": FORMAT_VERSION + 1}))})
    with pytest.raises(ValueError, match="format version"):
        VisualFeedbackDictionary.load(p)

    p = tmp_path / "nokey.npz"
    _write_npz(p, delta_s=parts["delta_s"], header=parts["header"])
    with pytest.raises(ValueError, match="missing key"):
        VisualFeedbackDictionary.load(p)

    p = tmp_path / "noheaderkey.npz"
    h = dict(header)
    del h["feature_config"]
    _write_npz(p, **{**parts, "header": np.array(json.dumps(h))})
    with pytest.raises(ValueError, match="missing key 'feature_config'"):
        VisualFeedbackDictionary.load(p)

    p = tmp_path / "shape.npz"
    _write_npz(p, **{**parts, "delta_r": parts["delta_r"][:-1]})
    with pytest.raises(ValueError, match="inconsistent shapes"):
        VisualFeedbackDictionary.load(p)

    p = tmp_path / "nan.npz"
    ds = parts["delta_s"].copy()
    ds[0, 0] = np.nan
    _write_npz(p, **{**parts, "delta_s": ds})
    with pytest.raises(ValueError, match="NaN"):
        VisualFeedbackDictionary.load(p)

    p = tmp_path / "tampered.npz"
    ds = parts["delta_s"].copy()
    ds[0, 0] += 1.0
    _write_npz(p, **{**parts, "delta_s": ds})
    with pytest.raises(ValueError, match="checksum"):
        VisualFeedbackDictionary.load(p)


def test_feature_config_mismatch_is_refused(tmp_path):
    vfd = small_dictionary()
    path = tmp_path / "d.npz"
    vfd.save(path)

    class OtherFeature:
        name = "linear_test"

        def config(self):
            return {**FEATURE_CFG, "dim": D + 1}

    with pytest.raises(ValueError, match="feature config does not match.*dim"):
        VisualFeedbackDictionary.load(path, feature=OtherFeature())
    with pytest.raises(ValueError, match="does not match"):
        vfd.check_feature({"name": "hog"})
    vfd.check_feature({**FEATURE_CFG, "blocks": (1, 2)})  # a tuple equals its JSON list


# ----------------------------------------------------------------------------- sparse coding


def test_homotopy_solves_the_unscaled_lasso_like_sklearn():
    rng = np.random.default_rng(2)
    for trial in range(6):
        n_feat, n_atoms = 60, 45
        S = rng.standard_normal((n_atoms, n_feat))
        if trial % 2:  # highly correlated atoms
            S = rng.standard_normal((n_atoms, 3)) @ rng.standard_normal((3, n_feat)) + 0.05 * S
        atoms = S / np.linalg.norm(S, axis=1, keepdims=True)
        e = rng.standard_normal(n_feat)
        q = atoms @ e
        alpha = 0.05 * np.abs(q).max()
        beta = lasso_gram_homotopy(atoms @ atoms.T, q, alpha)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # scikit-learn divides the data term by n_samples (= n_feat here)
            ref = Lasso(alpha=alpha / n_feat, fit_intercept=False, tol=1e-12, max_iter=100000).fit(atoms.T, e).coef_
        np.testing.assert_allclose(beta, ref, atol=1e-6)
        np.testing.assert_allclose(beta, lasso_gram_lars(atoms @ atoms.T, q, alpha), atol=1e-8)
        assert 0 < np.count_nonzero(beta) < n_atoms


def test_homotopy_with_many_active_atoms_excluded_and_duplicated_ones():
    # beyond 64 active atoms the compiled path grows its buffers twice (they start at 32 rows);
    # excluded atoms never enter; an exact copy of an atom is dependent on it and is skipped
    rng = np.random.default_rng(7)
    S = rng.standard_normal((150, 240))
    S[149] = S[3]
    atoms = S / np.linalg.norm(S, axis=1, keepdims=True)
    G = atoms @ atoms.T
    q = atoms @ rng.standard_normal(240)
    usable = np.ones(150, dtype=bool)
    usable[[0, 10, 20]] = False
    alpha = 1e-3 * np.abs(q).max()
    beta = lasso_gram_homotopy(G, q, alpha, usable=usable)
    assert np.count_nonzero(beta) > 64
    assert np.all(beta[~usable] == 0.0) and (beta[3] == 0.0 or beta[149] == 0.0)
    # The Lasso optimality conditions (c = q - Gβ: c_j = α sign β_j on the active atoms, |c_j| <= α
    # on the others), not a comparison with LARS: with the duplicated atom, scikit-learn's LARS path
    # drops a "degenerate" regressor and misses the optimum under some BLAS thread counts.
    c = q - G @ beta
    active = beta != 0
    np.testing.assert_allclose(c[active], alpha * np.sign(beta[active]), atol=1e-9)
    assert np.abs(c[~active & usable]).max() <= alpha + 1e-9
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scikit-learn's ConvergenceWarning about that regressor
        ref = lasso_gram_lars(G, q, alpha, usable=usable)

    def objective(b):
        return 0.5 * b @ G @ b - q @ b + alpha * np.abs(b).sum()

    assert objective(beta) <= objective(ref) + 1e-9
    with pytest.raises(ValueError, match=r"G must be \(150, 150\)"):
        lasso_gram_homotopy(G[:5, :5], q, alpha)


def test_warm_start_gives_the_same_solution():
    rng = np.random.default_rng(3)
    S = rng.standard_normal((80, 50))
    atoms = S / np.linalg.norm(S, axis=1, keepdims=True)
    G = atoms @ atoms.T
    e = rng.standard_normal(50)
    state = None
    for _ in range(8):
        e = 0.8 * e + 0.1 * rng.standard_normal(50)
        q = atoms @ e
        alpha = 0.1 * np.abs(q).max()
        warm, state = lasso_gram_homotopy(G, q, alpha, start=state, return_state=True)
        np.testing.assert_allclose(warm, lasso_gram_homotopy(G, q, alpha), atol=1e-9)


def test_max_atoms_gives_the_exact_lasso_at_a_raised_penalty():
    rng = np.random.default_rng(6)
    S = rng.standard_normal((90, 70))
    atoms = S / np.linalg.norm(S, axis=1, keepdims=True)
    G = atoms @ atoms.T
    q = atoms @ rng.standard_normal(70)
    alpha = 0.01 * np.abs(q).max()
    full = lasso_gram_homotopy(G, q, alpha)
    capped, state = lasso_gram_homotopy(G, q, alpha, max_atoms=8, return_state=True)
    assert np.count_nonzero(full) > 8 and np.count_nonzero(capped) == 8
    assert state.capped and state.alpha > alpha
    np.testing.assert_allclose(capped, lasso_gram_lars(G, q, state.alpha), atol=1e-9)


def test_relative_alpha_has_no_dead_zone_but_fixed_alpha_does():
    rng = np.random.default_rng(4)
    A = rng.standard_normal((D, NDOF)) / np.sqrt(D)
    dr = rng.standard_normal((60, NDOF))
    ds = dr @ A.T + 0.01 * rng.standard_normal((60, D))
    rel = SparseCoder(ds, dr, rho=0.1)
    fixed = SparseCoder(ds, dr, alpha=0.05)
    e = A @ rng.standard_normal(NDOF)
    big_rel, big_fixed = rel.decode(e), fixed.decode(e)
    assert np.linalg.norm(big_fixed) > 0
    for scale in (1e-1, 1e-3):
        # relative alpha: the answer scales with the error (a proportional controller)
        np.testing.assert_allclose(rel.decode(scale * e), scale * big_rel, rtol=1e-4, atol=1e-12)
    assert np.all(fixed.decode(1e-3 * e) == 0.0)  # fixed alpha stalls near the goal


def test_atom_rescale_is_applied_to_the_labels():
    rng = np.random.default_rng(5)
    ds = rng.standard_normal((30, 40))
    dr = rng.standard_normal((30, NDOF))
    scale = rng.uniform(0.1, 10.0, size=(30, 1))
    e = rng.standard_normal(40)
    a = SparseCoder(ds, dr, rho=0.05).decode(e)
    b = SparseCoder(ds * scale, dr * scale, rho=0.05).decode(e)  # same words, other lengths
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-9)
    with pytest.raises(ValueError, match="rho"):
        SparseCoder(ds, dr, rho=1.5)
    with pytest.raises(ValueError, match="dimension"):
        SparseCoder(ds, dr).decode(np.zeros(41))


# ----------------------------------------------------------------------------- goal-local words


def test_goal_local_words_are_strided_final_pairs_grouped_by_demonstration():
    rng = np.random.default_rng(5)
    A = rng.standard_normal((D, NDOF))
    feats, confs = linear_trajectories(rng, A, n_traj=3, T=11)
    feats[2], confs[2] = feats[2][:3], confs[2][:3]  # a short demonstration: one word at stride 2
    ds, dr, grp, goals = goal_local_words(feats, confs, 10.0, stride=2)
    # frames 8, 6, 4, 2, 0 of a 11-frame demonstration, each with its last frame (10)
    assert grp.tolist() == [0] * 5 + [1] * 5 + [2]
    for k, frames in ((0, [0, 2, 4, 6, 8]), (1, [0, 2, 4, 6, 8]), (2, [0])):
        last = feats[k].shape[0] - 1
        dt = (np.array(frames) - last)[:, None] / 10.0
        np.testing.assert_allclose(ds[grp == k], (feats[k][frames] - feats[k][last]) / dt, rtol=1e-5, atol=1e-5)
        np.testing.assert_allclose(dr[grp == k], (confs[k][frames] - confs[k][last]) / dt, rtol=1e-5, atol=1e-6)
    np.testing.assert_array_equal(goals, np.stack([f[-1] for f in feats]))
    assert ds.dtype == dr.dtype == goals.dtype == np.float32 and grp.dtype == np.int32
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="local_stride must be an integer >= 1"):
            goal_local_words(feats, confs, 10.0, stride=bad)
    with pytest.raises(ValueError, match="no trajectory has more than 20 frames"):
        goal_local_words(feats, confs, 10.0, stride=20)


def test_local_words_select_the_demonstrations_that_end_nearest_the_goal():
    rng = np.random.default_rng(6)
    feats, confs = linear_trajectories(rng, rng.standard_normal((D, NDOF)), n_traj=4, T=10)
    vfd = build_dictionary(feats, confs, 200, 20, 10.0, np.random.default_rng(0), FEATURE_CFG, local_stride=1)
    assert vfd.n_groups == 4 and vfd.meta["local_stride"] == 1 and vfd.local_delta_s.shape == (36, D)
    plain = build_dictionary(feats, confs, 200, 20, 10.0, np.random.default_rng(0), FEATURE_CFG)
    # the N words are the same with or without the goal-local ones
    assert plain.n_groups == 0 and np.array_equal(plain.delta_s, vfd.delta_s)
    goal = feats[2][-1] + 1e-3
    ds, dr = vfd.local_words(goal, 1)
    np.testing.assert_array_equal(ds, vfd.local_delta_s[vfd.local_group == 2])
    np.testing.assert_array_equal(dr, vfd.local_delta_r[vfd.local_group == 2])
    order = np.argsort(np.linalg.norm(np.stack([f[-1] for f in feats]) - goal, axis=1))
    ds2, _ = vfd.local_words(goal, 2)
    np.testing.assert_array_equal(ds2, vfd.local_delta_s[np.isin(vfd.local_group, order[:2])])
    assert vfd.local_words(goal, 4)[0].shape[0] == 36
    for bad in (0, 5, 2.0, True):
        with pytest.raises(ValueError, match=r"n_demos must be an integer in \[1, 4\]"):
            vfd.local_words(goal, bad)
    with pytest.raises(ValueError, match="goal_feature"):
        vfd.local_words(goal[:-1], 1)
    with pytest.raises(ValueError, match="no goal-local words; build it with local_stride"):
        plain.local_words(goal, 1)


def test_goal_local_words_round_trip_and_are_covered_by_the_checksum(tmp_path):
    rng = np.random.default_rng(7)
    feats, confs = linear_trajectories(rng, rng.standard_normal((D, NDOF)), n_traj=3, T=12)
    vfd = build_dictionary(feats, confs, 100, 10, 10.0, rng, FEATURE_CFG, local_stride=3)
    path = tmp_path / "local.npz"
    vfd.save(path)
    back = VisualFeedbackDictionary.load(path, feature=FEATURE_CFG)
    for name in LOCAL_ARRAYS:
        assert getattr(back, name).tobytes() == getattr(vfd, name).tobytes()
    assert back.header() == vfd.header() and back.header()["n_groups"] == 3
    # a file without them keeps its earlier header (no local fields): its checksum is unchanged
    assert "n_groups" not in small_dictionary().header()
    parts = {**_parts(vfd), **{k: getattr(vfd, k) for k in LOCAL_ARRAYS}}
    tampered = dict(parts, local_delta_r=parts["local_delta_r"] + np.float32(1.0))
    _write_npz(tmp_path / "tampered.npz", **tampered)
    with pytest.raises(ValueError, match="checksum"):
        VisualFeedbackDictionary.load(tmp_path / "tampered.npz")
    partial = {k: v for k, v in parts.items() if k != "group_goals"}
    _write_npz(tmp_path / "partial.npz", **partial)
    with pytest.raises(ValueError, match="must all be present"):
        VisualFeedbackDictionary.load(tmp_path / "partial.npz")
    _write_npz(tmp_path / "badgroup.npz", **dict(parts, local_group=parts["local_group"].astype(np.float32)))
    with pytest.raises(ValueError, match="local_group must be finite int32"):
        VisualFeedbackDictionary.load(tmp_path / "badgroup.npz")
    with pytest.raises(ValueError, match="need all of"):
        VisualFeedbackDictionary(vfd.delta_s, vfd.delta_r, local_delta_s=vfd.local_delta_s)
    with pytest.raises(ValueError, match="local_group must index group_goals"):
        VisualFeedbackDictionary(vfd.delta_s, vfd.delta_r, {}, {}, vfd.local_delta_s, vfd.local_delta_r,
                                 vfd.local_group + 5, vfd.group_goals)
    with pytest.raises(ValueError, match="do not match the words"):
        VisualFeedbackDictionary(vfd.delta_s, vfd.delta_r, {}, {}, vfd.local_delta_s[:, :-1], vfd.local_delta_r,
                                 vfd.local_group, vfd.group_goals)

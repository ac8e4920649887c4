"""Background-subtraction foreground (segmentation="mog2"): against the segmentation render, determinism,
the error without a background, old configs as "gmm", and the env's background image."""

from __future__ import annotations

import numpy as np
import pytest

from cloth_eval.envs import make_env
from benchmarks.foreground_iou import iou
from how_policy.features import feature_from_config, make_feature, upgrade_config
from how_policy.features.synthetic import cloth_image, table_image


@pytest.fixture(scope="module")
def recoloured():
    """Frames of randomized-visual episodes (cloth colour, light, camera) whose cloth colour is far from
    the default blue, each with its episode's background and ground-truth cloth mask."""
    env = make_env("ClothFold-v0", obs_mode="rgb", randomize_visuals=True)
    default = np.array([0.15, 0.35, 0.75])
    out = []
    for seed in range(40):
        obs, info = env.reset(seed=seed)
        rgb = env.unwrapped.sim.model.flex_rgba[0, :3]
        if np.abs(rgb - default).max() < 0.3:  # only strongly recoloured cloths
            continue
        sim = env.unwrapped.sim
        for step in range(2):
            out.append((obs, info["background_image"], sim.cloth_mask(128, 128), rgb.copy()))
            obs, *_ = env.step(np.full(6, 0.8 if step == 0 else -0.8, np.float32))  # the cloth lifts and moves
        if len(out) >= 6:
            break
    env.close()
    assert len(out) >= 6, "no recoloured episode among the seeds"
    return out


def test_background_subtraction_segments_a_recoloured_cloth(recoloured):
    mog2 = make_feature("how")  # the default segmentation
    for image, background, cloth, _ in recoloured:
        mog2.set_background(background)
        # The grippers are foreground to background subtraction (hidden in the background) but not cloth:
        # on 100 validation frames (seeds 500-508) they cost up to 3.5 % IoU (min 0.965 with them, 1.0 without).
        assert iou(mog2.foreground_mask(image), cloth) >= 0.95
    other = recoloured[0][1].copy()
    other[40:90, 40:90] = recoloured[0][0][40:90, 40:90]  # a background that shows part of the cloth
    mog2.set_background(other)
    assert iou(mog2.foreground_mask(recoloured[0][0]), recoloured[0][2]) < 0.95  # the check can fail


def test_mog2_mask_is_deterministic_and_order_independent():
    rng = np.random.default_rng(3)
    background = table_image(rng, 64, 64)
    frames = [cloth_image(np.random.default_rng(s), 64, 64, cloth=c, noise=2.0)
              for s, c in enumerate([(46, 84, 170), (200, 40, 40), (30, 160, 60), (240, 240, 240), (10, 10, 10)])]
    a = make_feature("how+color")
    a.set_background(background)
    forward = [a.foreground_mask(f) for f in frames]
    vectors = [a(f) for f in frames]
    b = make_feature("how+color")
    b.set_background(background)
    backward = [b.foreground_mask(f) for f in reversed(frames)][::-1]
    for f, m, mb, v in zip(frames, forward, backward, vectors):
        assert np.array_equal(m, mb)
        assert np.array_equal(a.foreground_mask(f), m)  # again, after every other frame
        # Masks are bit for bit; the HOW block's fast path itself differs by up to ~1e-9 between calls on
        # one input with one fixed mask (measured; not the segmentation), so the vectors are compared closely.
        np.testing.assert_allclose(b(f), v, rtol=0, atol=1e-6)
    b.set_background(frames[0])  # another background, then back: the same masks
    b.set_background(background)
    assert all(np.array_equal(b.foreground_mask(f), m) for f, m in zip(frames, forward))
    _, truth = cloth_image(np.random.default_rng(0), 64, 64, noise=2.0, return_mask=True)
    assert iou(forward[0], truth) > 0.95


def test_mog2_without_background_raises_naming_the_fix():
    feat = make_feature("how+hog")
    image = cloth_image(np.random.default_rng(0), 64, 64)
    with pytest.raises(ValueError, match=r"set_background.*background_image.*segmentation='gmm'"):
        feat(image)
    with pytest.raises(ValueError, match="set_background"):
        feat.foreground_mask(image)
    feat.set_background(table_image(np.random.default_rng(0), 48, 48))
    with pytest.raises(ValueError, match=r"background is \(48, 48\)"):
        feat(image)
    with pytest.raises(ValueError, match=r"segmentation must be one of \('mog2', 'gmm'\), got 'knn'"):
        make_feature("how", segmentation="knn")
    make_feature("hog").set_background(image)  # a feature without a foreground ignores it


def test_old_config_without_segmentation_loads_as_gmm(tmp_path):
    from how_policy.dictionary import VisualFeedbackDictionary

    image = cloth_image(np.random.default_rng(0), 64, 64)
    gmm = make_feature("how+hog", segmentation="gmm").fit([image])
    old = gmm.config()
    old["params"] = {k: v for k, v in old["params"].items() if k != "segmentation" and not k.startswith("bg_")}
    feat = feature_from_config(old)
    assert feat.config()["params"]["segmentation"] == "gmm" and not feat.needs_background
    assert np.array_equal(feat(image), gmm(image))  # behaviour unchanged
    assert upgrade_config(old)["params"] == gmm.config()["params"]
    rng = np.random.default_rng(0)
    vfd = VisualFeedbackDictionary(rng.normal(size=(4, feat.dim(image.shape))).astype(np.float32),
                                   rng.normal(size=(4, 6)), feature_config=old)
    vfd.save(tmp_path / "old.npz")
    loaded = VisualFeedbackDictionary.load(tmp_path / "old.npz")
    rebuilt = loaded.make_feature()
    assert rebuilt.config()["params"]["segmentation"] == "gmm"
    VisualFeedbackDictionary.load(tmp_path / "old.npz", rebuilt)  # the check accepts it
    with pytest.raises(ValueError, match="segmentation"):
        VisualFeedbackDictionary.load(tmp_path / "old.npz", make_feature("how+hog"))  # mog2 is not that


def test_background_image_hides_cloth_and_grippers_and_matches_the_episode():
    import mujoco

    env = make_env("ClothFold-v0", obs_mode="rgb", randomize_visuals=True)
    obs, info = env.reset(seed=5)
    background = info["background_image"]
    assert background.shape == obs.shape and background.dtype == np.uint8
    sim = env.unwrapped.sim
    seg = sim.render_segmentation(128, 128)
    shown = seg[..., 1] >= 0
    assert np.array_equal(obs, sim.render(128, 128))  # normal renders are unchanged by it
    table = (seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (seg[..., 0] == sim.table_geom_id)
    assert np.array_equal(background[table & shown], obs[table & shown])  # same light and camera
    assert (np.abs(background.astype(int) - obs.astype(int)).sum(-1) > 0)[~table].all()  # cloth, grippers gone
    _, again = env.reset(seed=5)
    assert np.array_equal(again["background_image"], background)
    env.close()

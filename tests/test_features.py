"""Tests of the image features (how_policy.features) through the public API."""

from __future__ import annotations

import json

import numpy as np
import pytest

from how_policy.features import Feature, available_features, feature_from_config
from how_policy.features import make_feature as _make_feature
from how_policy.features.synthetic import cloth_image


def make_feature(name: str, **params):
    """These tests cover the blocks on synthetic images that come without a background scene: they use
    the colour-mixture segmentation (background subtraction is tested in tests/test_foreground.py)."""
    if "how" in name or "color" in name:
        params.setdefault("segmentation", "gmm")
    return _make_feature(name, **params)


NAMES = ["how", "hog", "color", "how+hog", "how+hog+color"]
DIMS_128 = {"how": 1020, "hog": 1764, "color": 128, "how+hog": 2784, "how+hog+color": 2912}


def _img(seed: int = 0, h: int = 128, w: int = 128, **kw) -> np.ndarray:
    return cloth_image(np.random.default_rng(seed), h, w, **kw)


def _cos(a: np.ndarray, b: np.ndarray) -> float:
    return float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))


def test_available_features_and_names() -> None:
    names = available_features()
    assert {"how", "hog", "color", "how+hog"} <= set(names)
    for name in names:
        feat = make_feature(name)
        assert isinstance(feat, Feature)
        assert feat.name == name


def test_dimensions_documented_and_size_independent() -> None:
    for name in NAMES:
        feat = make_feature(name)
        for h, w in [(128, 128), (480, 640), (45, 70)]:
            img = _img(1, h, w)
            v = feat(img)
            assert v.dtype == np.float32 and v.ndim == 1
            assert len(v) == feat.dim(img.shape) == DIMS_128[name], (name, h, w)
            assert np.all(np.isfinite(v))


def test_blocks_are_l2_normalised_and_ordered() -> None:
    feat = make_feature("hog+how")
    v = feat(_img(2))
    assert np.isclose(np.linalg.norm(v[:1764]), 1.0, atol=1e-4)
    assert np.isclose(np.linalg.norm(v[1764:]), 1.0, atol=1e-4)
    assert np.array_equal(v[1764:], make_feature("how")(_img(2)))


def test_deterministic() -> None:
    img = _img(3)
    for name in NAMES:
        a = make_feature(name).fit([img])(img)
        feat = make_feature(name).fit([img])
        b, c = feat(img), feat(img.copy())
        assert np.array_equal(a, b) and np.array_equal(b, c), name


def test_gabor_energies_do_not_depend_on_memory_layout() -> None:
    """The same image gives the same HOW energies bit for bit however the heap lies (cv2.magnitude
    on strided views gave 4 different roundings in 200 calls here, which parted two closed-loop runs
    of one seed)."""
    from how_policy.features.gabor import GaborBank

    bank, image = GaborBank(), np.random.default_rng(0).random((128, 128)).astype(np.float32)
    first = bank.pooled_fast(image.copy())
    keep = []
    for k in range(200):
        keep.append(np.empty(int(np.random.default_rng(k).integers(1, 5000)), np.uint8))  # shift the next buffers
        assert np.array_equal(bank.pooled_fast(image.copy()), first), k


def test_fit_on_first_image_when_not_fitted() -> None:
    img = _img(4)
    lazy = make_feature("how+color")
    assert lazy.config()["state"]["foreground"] is None
    v = lazy(img)
    assert lazy.config()["state"]["foreground"] is not None
    assert np.array_equal(v, make_feature("how+color").fit([img])(img))
    # also accepts an (N, H, W, 3) array
    assert np.array_equal(v, make_feature("how+color").fit(img[None])(img))


def test_brightness_invariance() -> None:
    # Measured over 8 seeds x (128x128, 96x160) x (+3 %, -3 %): min cosine how 0.9986, hog 0.9970,
    # color 0.9999, how+hog 0.9981, how+hog+color 0.9987. Tolerance: cosine >= 0.99.
    for name in NAMES:
        for seed, (h, w) in [(5, (128, 128)), (6, (96, 160))]:
            img = _img(seed, h, w)
            feat = make_feature(name).fit([img])
            v = feat(img)
            for factor in (1.03, 0.97):
                bright = np.clip(np.rint(img.astype(np.float64) * factor), 0, 255).astype(np.uint8)
                assert _cos(v, feat(bright)) >= 0.99, (name, seed, factor)


def test_fast_path_matches_reference() -> None:
    # Measured on the final (normalised) HOW vector at 128x128 and 96x160: cosine >= 0.9998,
    # relative L2 error 0.8-1.6 % (6 seeds). Tolerance: cosine >= 0.999 and relative L2 <= 3 %.
    for seed, (h, w) in [(7, (128, 128)), (8, (96, 160))]:
        img = _img(seed, h, w)
        fast = make_feature("how", method="fast").fit([img])
        ref = make_feature("how", method="reference").fit([img])
        a, b = fast(img), ref(img)
        assert _cos(a, b) >= 0.999
        assert np.linalg.norm(a - b) / np.linalg.norm(b) <= 0.03


def test_config_round_trip_bit_identical() -> None:
    fit_img, test_img = _img(9), _img(10, 96, 160)
    for name in ["how+hog+color", "hog"]:
        feat = make_feature(name, wavelengths=[5.0, 10.0], orientations=3) if "how" in name else make_feature(name)
        feat.fit([fit_img])
        cfg = json.loads(json.dumps(feat.config()))
        assert cfg["name"] == name
        clone = feature_from_config(cfg)
        assert np.array_equal(clone(test_img), feat(test_img))
        assert clone.config() == cfg
    feat = make_feature("how").fit([fit_img])
    assert "means" in feat.config()["state"]["foreground"]


def test_unknown_name_and_parameter_raise() -> None:
    with pytest.raises(ValueError, match="unknown feature 'sift'"):
        make_feature("how+sift")
    with pytest.raises(ValueError, match="repeats"):
        make_feature("how+how")
    with pytest.raises(ValueError, match="unknown parameter"):
        make_feature("hog", wavelengths=[4.0])
    with pytest.raises(ValueError, match="method"):
        make_feature("how", method="slow")


def test_bad_images_raise_clear_errors() -> None:
    feat = make_feature("how+hog")
    img = _img(11)
    with pytest.raises(ValueError, match="uint8"):
        feat(img.astype(np.float32))
    nan_img = img.astype(np.float64)
    nan_img[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        feat(nan_img)
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        feat(img[..., 0])
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        feat(np.concatenate([img, img[..., :1]], axis=2))
    with pytest.raises(ValueError, match="too small"):
        feat(img[:20, :20])
    with pytest.raises(ValueError, match="too small"):
        feat.dim((16, 16, 3))
    with pytest.raises(ValueError, match="uint8"):
        feat.fit([img.astype(np.int64)])


def test_how_responds_to_wrinkles() -> None:
    # Measured: wrinkled vs flat 0.54-0.75, flat vs flat shifted by one pixel 0.046-0.060 (unit vectors).
    for seed in (12, 13):
        flat = _img(seed, wrinkles=0)
        wrinkled = _img(seed, wrinkles=8)
        shifted = np.roll(flat, 1, axis=1)
        feat = make_feature("how").fit([flat])
        f0 = feat(flat)
        d_wrinkle = np.linalg.norm(feat(wrinkled) - f0)
        d_shift = np.linalg.norm(feat(shifted) - f0)
        assert d_wrinkle > 0.3
        assert d_wrinkle > 5.0 * d_shift, (d_wrinkle, d_shift)


def test_foreground_mask_picks_the_cloth() -> None:
    for seed, (h, w) in [(14, (128, 128)), (15, (240, 320))]:
        img, truth = cloth_image(np.random.default_rng(seed), h, w, return_mask=True)
        feat = make_feature("how").fit([img])
        mask = feat.foreground_mask(img)
        assert mask.shape == (h, w) and mask.dtype == bool
        iou = (mask & truth).sum() / (mask | truth).sum()
        assert iou >= 0.9, iou
        assert not mask[0].any() and not mask[:, 0].any()  # the plain border is background
    # a differently coloured cloth is still found after fitting on it
    img, truth = cloth_image(np.random.default_rng(16), cloth=(190, 60, 40), background=(70, 75, 80),
                             return_mask=True)
    mask = make_feature("color").fit([img]).foreground_mask(img)
    assert (mask & truth).sum() / (mask | truth).sum() >= 0.9
    with pytest.raises(ValueError, match="no foreground"):
        make_feature("hog").foreground_mask(img)


@pytest.mark.parametrize("segmentation", ["gmm", "mog2"])
def test_several_views_side_by_side_join_one_feature_per_view(segmentation: str) -> None:
    from how_policy.features import MultiViewFeature, side_by_side

    views = [_img(k, 64, 64) for k in range(3)]
    backgrounds = [np.full((64, 64, 3), 40 * (k + 1), np.uint8) for k in range(3)]
    joined = _make_feature("how+hog", views=3, segmentation=segmentation)
    assert isinstance(joined, MultiViewFeature) and joined.needs_background == (segmentation == "mog2")
    joined.set_background(side_by_side(backgrounds))
    joined.fit([side_by_side(views)])
    out = joined(side_by_side(views))
    assert out.shape == (joined.dim((64, 192, 3)),) == (3 * 2784,)
    for k in range(3):  # view k's part is that view's own feature, with its own background and mixture
        one = _make_feature("how+hog", segmentation=segmentation)
        one.set_background(backgrounds[k])
        one.fit([views[k]])
        np.testing.assert_array_equal(out[k * 2784:(k + 1) * 2784], one(views[k]))
    again = feature_from_config(json.loads(json.dumps(joined.config())))
    again.set_background(side_by_side(backgrounds))
    np.testing.assert_array_equal(again(side_by_side(views)), out)
    assert joined.foreground_mask(side_by_side(views)).shape == (64, 192)
    with pytest.raises(ValueError, match="width 190 is not 3 views"):
        joined(side_by_side(views)[:, :190])
    with pytest.raises(ValueError, match="views must be an integer >= 1"):
        _make_feature("how", views=0)
    with pytest.raises(ValueError, match="unknown parameter"):
        _make_feature("how", views=2, wavelength=3)
    with pytest.raises(ValueError, match="one or more views of one shape"):
        side_by_side([views[0], views[1][:32]])

"""Dictionary files: the header is checksummed and type-checked, the feature comes from the file,
and the controller page's loading example (docs/controller.md) runs as written."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

from how_policy.dictionary import VisualFeedbackDictionary, build_dictionary
from how_policy.features import make_feature
from how_policy.features.synthetic import cloth_image

CONTROLLER_PAGE = Path(__file__).resolve().parents[1] / "docs" / "controller.md"


@pytest.fixture(scope="module")
def how_dictionary(tmp_path_factory):
    """A how+hog dictionary built as the pipeline builds it: the feature fitted, its config stored."""
    rng = np.random.default_rng(0)
    frames = [[cloth_image(rng, 64, 64, center=(0.02 * t, 0.0)) for t in range(6)] for _ in range(3)]
    feature = make_feature("how+hog", segmentation="gmm").fit(frames[0][:2])
    feats = [np.stack([feature(im) for im in traj]) for traj in frames]
    confs = [np.cumsum(rng.normal(0, 0.01, (6, 6)), axis=0) for _ in frames]
    vfd = build_dictionary(feats, confs, 40, 10, 10.0, rng, feature.config())
    path = tmp_path_factory.mktemp("dict") / "dict.npz"
    vfd.save(path)
    return {"path": path, "frames": frames, "vfd": vfd}


def _rewrite_header(src: Path, dst: Path, edit) -> None:
    with np.load(src, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    header = json.loads(str(arrays["header"]))
    edit(header)
    arrays["header"] = np.array(json.dumps(header))
    with open(dst, "wb") as fh:
        np.savez(fh, **arrays)


def test_the_documented_loading_example_runs_as_written(how_dictionary, tmp_path, monkeypatch):
    block = next(b for b in re.findall(r"```python\n(.*?)```", CONTROLLER_PAGE.read_text(), re.S)
                 if "VisualFeedbackDictionary.load" in b)
    monkeypatch.chdir(tmp_path)
    os.symlink(how_dictionary["path"], tmp_path / "dict.npz")
    frames = how_dictionary["frames"][1]
    namespace = {"image": frames[0], "goal_image": frames[-1]}
    exec(compile(block, "docs/controller.md", "exec"), namespace)  # noqa: S102 - the documented example itself
    action = namespace["action"]
    assert action.shape == (6,) and action.dtype == np.float32 and np.abs(action).max() > 0


def test_unfitted_feature_is_refused_with_a_short_message(how_dictionary):
    with pytest.raises(ValueError) as err:
        VisualFeedbackDictionary.load(how_dictionary["path"], make_feature("how+hog", segmentation="gmm"))
    message = str(err.value)
    assert "dict.npz" in message and "state.foreground" in message and "make_feature()" in message
    assert len(message) < 400 and "[[" not in message  # names fields, does not dump covariances
    # The feature from the file passes, and computes the same vectors as the one that built it.
    vfd = VisualFeedbackDictionary.load(how_dictionary["path"])
    image = how_dictionary["frames"][2][3]
    assert VisualFeedbackDictionary.load(how_dictionary["path"], vfd.make_feature()).n_words == vfd.n_words
    fitted = make_feature("how+hog", segmentation="gmm").fit(how_dictionary["frames"][0][:2])
    assert np.array_equal(vfd.make_feature()(image), fitted(image))


@pytest.mark.parametrize("edit", [
    lambda h: h["feature_config"]["params"].update(hog_cell=8),
    lambda h: h["feature_config"]["state"]["foreground"].update(seed=1),
    lambda h: h["meta"].update(frame_rate=20.0),
    lambda h: h["feature_config"].update(name="hog+how"),
], ids=["param", "fitted-state", "meta", "name"])
def test_header_changes_fail_the_checksum(how_dictionary, tmp_path, edit):
    # Before format 2 a changed hog_cell loaded silently and changed the actions by up to 0.11.
    bad = tmp_path / "edited.npz"
    _rewrite_header(how_dictionary["path"], bad, edit)
    with pytest.raises(ValueError, match=r"edited\.npz: checksum mismatch.*header"):
        VisualFeedbackDictionary.load(bad)


@pytest.mark.parametrize("field, value, allowed", [
    ("n_words", "10", "a positive integer"),
    ("n_words", 0, "a positive integer"),
    ("n_words", True, "a positive integer"),
    ("feature_dim", 2.5, "a positive integer"),
    ("n_dof", None, "a positive integer"),
    ("format_version", "2", "an integer"),
    ("kind", 3, "a string"),
    ("feature_config", [1, 2], "a JSON object"),
    ("meta", "none", "a JSON object"),
    ("sha256", "abc", "a 64-digit hex string"),
    ("sha256", 12, "a 64-digit hex string"),
])
def test_header_fields_are_type_checked(how_dictionary, tmp_path, field, value, allowed):
    bad = tmp_path / "fields.npz"
    _rewrite_header(how_dictionary["path"], bad, lambda h: h.update({field: value}))
    with pytest.raises(ValueError, match=rf"fields\.npz: header field '{field}' must be {allowed}"):
        VisualFeedbackDictionary.load(bad)


def test_version_1_files_are_refused_with_the_fix(how_dictionary, tmp_path):
    old = tmp_path / "v1.npz"
    _rewrite_header(how_dictionary["path"], old, lambda h: h.update(format_version=1))
    with pytest.raises(ValueError, match="v1.npz: unsupported format version 1.*rebuild"):
        VisualFeedbackDictionary.load(old)

"""Bad input is refused at once with an error naming the argument, the value and what is allowed."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import cloth_envs
from cloth_envs import Material, Randomization
from how_policy.dictionary import VisualFeedbackDictionary
from how_policy.features import make_feature
from how_policy.features.synthetic import cloth_image
from how_policy.policy import DictionaryServoPolicy

ENV_IDS = list(cloth_envs.TASKS)
NAN, INF = math.nan, math.inf

# ----------------------------------------------------------------------------- env constructor
# (kwargs, error type, a regex the message must match: the argument, the value or the range)
ENV_CASES = [
    ({"image_size": 64.7}, ValueError, r"image_size must be an integer, got 64\.7"),
    ({"image_size": "128"}, TypeError, r"image_size must be an int or a \(height, width\) pair of ints, got '128'"),
    ({"image_size": (128,)}, ValueError, r"image_size must be an int or a \(height, width\) pair, got \(128,\)"),
    ({"image_size": None}, TypeError, r"image_size .* got None"),
    ({"image_size": True}, TypeError, r"image_size .* got True"),
    ({"image_size": (8, 8)}, ValueError, r"image_size .*within 16x16 and 480x640"),
    ({"image_size": (128, 2000)}, ValueError, r"image_size .*480x640"),
    ({"render_size": (480, 640.5)}, ValueError, r"render_size\[1\] must be an integer, got 640\.5"),
    ({"material": ["towel"]}, TypeError, r"material must be a preset name .*got \['towel'\]"),
    ({"material": "silk"}, ValueError, r"unknown material 'silk'"),
    ({"frame_skip": 2.5}, ValueError, r"frame_skip must be an integer, got 2\.5"),
    ({"frame_skip": 0}, ValueError, r"frame_skip must be an integer in \[1, inf\], got 0"),
    ({"frame_skip": "10"}, TypeError, r"frame_skip must be an integer, got '10'"),
    ({"max_step": INF}, ValueError, r"max_step must be finite, got inf"),
    ({"max_step": -0.02}, ValueError, r"max_step must be > 0"),
    ({"max_step": NAN}, ValueError, r"max_step must be finite, got nan"),
    ({"timestep": 0.0}, ValueError, r"timestep must be > 0"),
    ({"timestep": "0.01"}, TypeError, r"timestep must be a real number"),
    ({"cloth_size": -0.4}, ValueError, r"cloth_size must be > 0"),
    ({"cloth_count": 2}, ValueError, r"cloth_count must be an integer in \[3, inf\], got 2"),
    ({"cloth_count": 12.5}, ValueError, r"cloth_count must be an integer, got 12\.5"),
    ({"obs_mode": "infrared"}, ValueError,
     r"obs_mode must be one of \['rgb', 'rgb_goal', 'state', 'depth', .*'mask_goal'\], got 'infrared'"),
    ({"obs_mode": ["rgb"]}, ValueError, r"obs_mode must be one of"),
    ({"render_mode": "rgb"}, ValueError, r"render_mode must be one of \['rgb_array', 'human'\], got 'rgb'"),
    ({"camera": "side"}, ValueError, r"camera must be one of \[.main., .wide., .top.\], got .side."),
    ({"goal_settle": -0.1}, ValueError, r"goal_settle must be >= 0 \(finite\), got -0\.1"),
    ({"randomize_physics": "yes"}, TypeError, r"randomize_physics must be True or False, got 'yes'"),
    ({"randomize_visuals": 1}, TypeError, r"randomize_visuals must be True or False, got 1"),
    ({"physics_ranges": (0.5, 2.0)}, TypeError, r"physics_ranges must be a Randomization or None"),
]


@pytest.mark.parametrize("kwargs, error, message", ENV_CASES, ids=[str(c[0]) for c in ENV_CASES])
def test_env_constructor_refuses(kwargs, error, message):
    with pytest.raises(error, match=message):
        gym.make("ClothFold-v0", **kwargs)


TASK_CASES = [
    ("ClothPlace-v0", {"target_range": 0.01}, r"target_range must lie in \[0\.05, 0\.3\], got 0\.01"),
    ("ClothPlace-v0", {"yaw_range": -1.0}, r"yaw_range must be >= 0"),
    ("ClothPlace-v0", {"success_threshold": NAN}, r"success_threshold must be finite"),
    ("ClothFlatten-v0", {"success_threshold": 1.5}, r"success_threshold must lie in \(0\.0, 1\.0\]"),
    ("ClothFlatten-v0", {"crumple_height": (0.25, 0.08)}, r"crumple_height must be ordered"),
    ("ClothFlatten-v0", {"crumple_height": (-0.1, 0.2)}, r"crumple_height must be a \(low, high\) pair with low > 0"),
    ("ClothFold-v0", {"position_noise": INF}, r"position_noise must be finite"),
    ("ClothFold-v0", {"yaw_noise": -0.1}, r"yaw_noise must be >= 0"),
]


@pytest.mark.parametrize("env_id, kwargs, message", TASK_CASES, ids=[f"{c[0]}-{c[1]}" for c in TASK_CASES])
def test_task_arguments_refused(env_id, kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make(env_id, **kwargs)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_unknown_keywords_name_the_closest_and_every_accepted_one(env_id):
    import inspect

    task_keywords = [n for n in inspect.signature(type(gym.make(env_id).unwrapped).__init__).parameters
                     if n not in ("self", "kwargs")]
    with pytest.raises(TypeError) as raised:
        gym.make(env_id, image_sise=64, zzz=1)
    message = str(raised.value)
    assert "unknown keyword arguments 'image_sise' (did you mean 'image_size'?), 'zzz';" in message
    assert all(k in message for k in ["obs_mode", "cameras", "goal_settle", *task_keywords])
    if cloth_envs.TASKS[env_id].human:
        with pytest.raises(TypeError, match=r"'human_sped' \(did you mean 'human_speed'\?\)"):
            gym.make(env_id, human_sped=2.0)


# ----------------------------------------------------------------------------- materials and ranges
MATERIAL_CASES = [
    ({"young": NAN}, ValueError, r"Material\.young must be finite, got nan"),
    ({"young": -1e4}, ValueError, r"Material\.young must be > 0"),
    ({"young": 0}, ValueError, r"Material\.young must be > 0"),  # was ZeroDivisionError at reset
    ({"young": 1e4, "damping": -1e-3}, ValueError, r"Material\.damping must be >= 0"),
    ({"young": 1e4, "mass": 0.0}, ValueError, r"Material\.mass must be > 0"),
    ({"young": 1e4, "thickness": INF}, ValueError, r"Material\.thickness must be finite"),
    ({"young": 1e4, "friction": -0.1}, ValueError, r"Material\.friction must be >= 0"),
    ({"young": 1e4, "poisson": 0.5}, ValueError, r"Material\.poisson must lie in \[0\.0, 0\.5\)"),
    ({"young": "1e4"}, TypeError, r"Material\.young must be a real number, got '1e4'"),
    ({"young": 1e4 + 1j}, TypeError, r"Material\.young must be a real number"),
]


@pytest.mark.parametrize("kwargs, error, message", MATERIAL_CASES, ids=[str(c[0]) for c in MATERIAL_CASES])
def test_material_refuses(kwargs, error, message):
    with pytest.raises(error, match=message):
        Material(**kwargs)


RANGE_CASES = [
    ({"young_scale": (2.0, 0.5)}, ValueError, r"Randomization\.young_scale must be ordered"),
    ({"young_scale": (0.0, 2.0)}, ValueError, r"Randomization\.young_scale .*low > 0"),
    ({"damping_scale": (0.5, INF)}, ValueError, r"Randomization\.damping_scale\[1\] must be finite"),
    ({"mass_scale": (-1.0, 1.0)}, ValueError, r"Randomization\.mass_scale .*low > 0"),
    ({"friction": (-0.1, 1.0)}, ValueError, r"Randomization\.friction .*low >= 0"),
    ({"friction": (0.7,)}, ValueError, r"Randomization\.friction must be a \(low, high\) pair, got 1 values"),
    ({"friction": 0.7}, TypeError, r"Randomization\.friction must be a \(low, high\) pair"),
    ({"young_scale": (1e-320, 1e308 * 10)}, ValueError, r"Randomization\.young_scale\[1\] must be finite"),
]


@pytest.mark.parametrize("kwargs, error, message", RANGE_CASES, ids=[str(c[0]) for c in RANGE_CASES])
def test_randomization_refuses(kwargs, error, message):
    with pytest.raises(error, match=message):
        Randomization(**kwargs)


def test_presets_and_valid_custom_materials_still_work():
    for name in cloth_envs.MATERIALS:
        env = gym.make("ClothFold-v0", material=name)
        _, info = env.reset(seed=0)
        assert np.isfinite(info["performance"])
        env.close()
    env = gym.make("ClothFold-v0", material=Material(young=3e4, damping=0.0, friction=0.0), frame_skip=10.0)
    env.reset(seed=0)
    _, _, _, truncated, info = env.step(np.zeros(6))
    assert not truncated and not info["sim_unstable"] and env.unwrapped.frame_skip == 10
    env.close()


# ----------------------------------------------------------------------------- actions and lifecycle
ACTION_CASES = [
    ("strings", np.array(["0.1"] * 6), r"action must be a real \(int or float\) array.*dtype <U3"),
    ("str", "aaaaaa", r"action must be a real"),
    ("bool", np.ones(6, dtype=bool), r"action must be a real.*dtype bool"),
    ("complex", np.full(6, 0.5 + 0.5j), r"action must be a real.*complex128"),
    ("object", np.array([None] * 6), r"action must be a real.*object"),
    ("nan", np.full(6, np.nan), r"NaN or inf"),
    ("inf", np.full(6, np.inf), r"NaN or inf"),
    ("shape", np.zeros(5), r"shape \(6,\), got \(5,\)"),
    ("ragged", [[0.0, 1.0], [0.0]], r"action must be a real array"),
]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_bad_actions_refused_on_every_env(env_id):
    env = gym.make(env_id, image_size=32)
    env.reset(seed=0)
    for label, action, message in ACTION_CASES:
        with pytest.raises(ValueError, match=message):
            env.step(action)
    _, _, _, truncated, _ = env.step(np.arange(6) - 3)  # integer arrays are real: accepted, clipped
    assert not truncated
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_calls_after_close_raise(env_id):
    env = gym.make(env_id, render_mode="rgb_array", render_size=(32, 32), image_size=32)
    env.reset(seed=0)
    env.close()
    env.close()  # idempotent
    base = env.unwrapped
    for call, name in ((lambda: base.step(np.zeros(6)), "step"), (lambda: base.reset(seed=0), "reset"),
                       (base.render, "render"), (base.get_state, "get_state")):
        with pytest.raises(RuntimeError, match=rf"{name}\(\) called after close\(\)"):
            call()


# ----------------------------------------------------------------------------- how_policy inputs
@pytest.fixture(scope="module")
def policy_parts():
    rng = np.random.default_rng(0)
    image = cloth_image(rng, 64, 64)
    feature = make_feature("how+hog", segmentation="gmm").fit([image])  # a synthetic image: no background scene
    d = feature.dim(image.shape)
    dictionary = VisualFeedbackDictionary(rng.standard_normal((12, d)).astype(np.float32),
                                          rng.standard_normal((12, 6)).astype(np.float32), feature.config())
    return {"image": image, "feature": feature, "dictionary": dictionary,
            "policy": DictionaryServoPolicy(dictionary, feature)}


PREDICT_CASES = [
    ("float image", lambda im: {"image": im.astype(np.float32), "goal_image": im}, r"observation\['image'\].*uint8"),
    ("nan image", lambda im: {"image": np.full(im.shape, np.nan), "goal_image": im}, r"observation\['image'\].*uint8"),
    ("bool image", lambda im: {"image": im > 3, "goal_image": im}, r"observation\['image'\].*dtype bool"),
    ("2-D image", lambda im: {"image": im[..., 0], "goal_image": im}, r"observation\['image'\].*shape \(64, 64\)"),
    ("int16 image", lambda im: {"image": im.astype(np.int16), "goal_image": im}, r"uint8 .*, got dtype int16"),
    ("tiny", lambda im: {"image": im[:8, :8], "goal_image": im[:8, :8]}, r"too small: 8x8"),
    ("no image key", lambda im: {"goal_image": im}, r"needs an 'image' key"),
    ("no goal", lambda im: {"image": im}, r"no goal"),
    ("batch mismatch", lambda im: {"image": np.stack([im, im]), "goal_image": im}, r"goal_image batch 1"),
    ("string", lambda im: "image.png", r"observation: expected an image"),
    ("none", lambda im: None, r"observation: expected an image"),
]


@pytest.mark.parametrize("label, make_obs, message", PREDICT_CASES, ids=[c[0] for c in PREDICT_CASES])
def test_predict_refuses(policy_parts, label, make_obs, message):
    with pytest.raises(ValueError, match=message):
        policy_parts["policy"].predict(make_obs(policy_parts["image"]))


def test_predict_refuses_bad_flags(policy_parts):
    obs = {"image": policy_parts["image"], "goal_image": policy_parts["image"]}
    with pytest.raises(ValueError, match="deterministic must be True or False, got 'yes'"):
        policy_parts["policy"].predict(obs, deterministic="yes")
    with pytest.raises(ValueError, match="episode_start: expected 1 entries, got 3"):
        policy_parts["policy"].predict(obs, episode_start=[1, 0, 1])


POLICY_CASES = [
    ({"gain": NAN}, r"gain must be a number in \(0, inf\), got nan"),
    ({"gain": True}, r"gain must be a number in \(0, inf\), got True"),
    ({"gain": -1.0}, r"gain must be a number in \(0, inf\), got -1"),
    ({"control_rate": "10"}, r"control_rate must be a number in \(0, inf\), got '10'"),
    ({"reach_tol": None}, r"reach_tol must be a number in \[0, inf\), got None"),
    ({"rho": -1.0}, r"rho must be a number in \(0, 1\), got -1"),
    ({"max_atoms": 2.5}, r"max_atoms must be None or an integer >= 1, got 2\.5"),
    ({"solver": "cd"}, r"solver must be one of 'homotopy', 'lars', got 'cd'"),
    ({"solver": "lars"}, r"max_atoms=32 needs solver='homotopy'"),
    ({"gian": 2.0}, r"DictionaryServoPolicy takes no argument 'gian' \(did you mean 'gain'\?\)"),
    ({"max_step": "0.02"}, r"max_step: expected a numeric array"),
    ({"goal_mode": "any"}, r"goal_mode must be one of"),
]


@pytest.mark.parametrize("kwargs, message", POLICY_CASES, ids=[str(c[0]) for c in POLICY_CASES])
def test_policy_constructor_refuses(policy_parts, kwargs, message):
    with pytest.raises(ValueError, match=message):
        DictionaryServoPolicy(policy_parts["dictionary"], policy_parts["feature"], **kwargs)


FEATURE_CASES = [
    ("float", lambda im: im.astype(np.float64), r"image must have dtype uint8.*float64"),
    ("string", lambda im: "image.png", r"image must have dtype uint8"),
    ("none", lambda im: None, r"image must have dtype uint8.*object"),
    ("rgba", lambda im: np.zeros((64, 64, 4), np.uint8), r"image must have shape \(H, W, 3\).*\(64, 64, 4\)"),
    ("small", lambda im: im[:16, :16], r"image is too small: 16x16"),
    ("nan", lambda im: np.full((64, 64, 3), np.nan), r"image contains NaN"),
]


@pytest.mark.parametrize("label, make_image, message", FEATURE_CASES, ids=[c[0] for c in FEATURE_CASES])
def test_feature_refuses(policy_parts, label, make_image, message):
    with pytest.raises(ValueError, match=message):
        policy_parts["feature"](make_image(policy_parts["image"]))


MAKE_FEATURE_CASES = [
    ("how+xyz", {}, r"unknown feature 'xyz'"),
    ("hog", {"hog_cell": "16"}, r"feature parameter hog_cell must be an integer \(default 16\), got '16'"),
    ("how", {"sigma": NAN}, r"feature parameter sigma must be a finite real number"),
    ("how", {"wavelengths": 4.0}, r"feature parameter wavelengths must be a non-empty sequence"),
    ("how", {"grids": (1, 2.5)}, r"feature parameter grids\[1\] must be an integer"),
    ("how", {"fg_components": True}, r"feature parameter fg_components must be an integer"),
    ("how", {"method": 1}, r"feature parameter method must be a string"),
    ("hog", {"sigma": 0.5}, r"unknown parameter\(s\) \['sigma'\]"),
]


@pytest.mark.parametrize("name, params, message", MAKE_FEATURE_CASES,
                         ids=[f"{c[0]}-{c[1]}" for c in MAKE_FEATURE_CASES])
def test_make_feature_refuses(name, params, message):
    with pytest.raises(ValueError, match=message):
        make_feature(name, **params)


LOAD_CASES = [
    (None, TypeError, r"path must be a str or os\.PathLike .*got None"),
    (["dict.npz"], TypeError, r"path must be a str or os\.PathLike"),
    ("missing.npz", FileNotFoundError, r"no dictionary file at"),
]


@pytest.mark.parametrize("path, error, message", LOAD_CASES, ids=[repr(c[0]) for c in LOAD_CASES])
def test_dictionary_load_refuses(tmp_path, monkeypatch, path, error, message):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(error, match=message):
        VisualFeedbackDictionary.load(path)


@pytest.mark.parametrize("content", [b"hello world", b"\x80\x04\x95 a pickle"], ids=["text", "pickle"])
def test_a_file_that_is_no_dictionary_gets_our_message(tmp_path, content):
    path = tmp_path / "not-a-dictionary.npz"
    path.write_bytes(content)
    with pytest.raises(ValueError, match=r"not a visual feedback dictionary: a dictionary is the \.npz") as raised:
        VisualFeedbackDictionary.load(path)
    assert "allow_pickle" not in str(raised.value)

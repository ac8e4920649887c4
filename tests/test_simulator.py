"""The physics side: meshes, grasps, materials, self-collision."""

from __future__ import annotations

import numpy as np
import pytest

import gymnasium as gym

import cloth_envs  # noqa: F401  (sets MUJOCO_GL before mujoco is imported)
from cloth_envs.materials import MATERIALS, Material, Randomization, get_material
from cloth_envs.mesh import ClothMesh, square_grid
from cloth_envs.scene import SimConfig
from cloth_envs.simulator import ClothSimulator


def test_square_grid_layout() -> None:
    mesh = square_grid(0.4, 5)
    assert mesh.n_vertices == 25 and len(mesh.faces) == 2 * 16
    assert mesh.area() == pytest.approx(0.16)
    assert np.allclose(mesh.vertices[mesh.keypoints["corner_pp"]], [0.2, 0.2])
    moving, fixed = mesh.mirror_pairs()
    assert len(moving) == 10 and np.allclose(mesh.vertices[moving, 1], -mesh.vertices[fixed, 1])


def test_bad_meshes_raise() -> None:
    with pytest.raises(ValueError, match="faces"):
        ClothMesh(np.zeros((3, 2)), np.array([[0, 1, 5]]))
    with pytest.raises(ValueError, match="vertices"):
        ClothMesh(np.zeros((3, 3)), np.array([[0, 1, 2]]))
    with pytest.raises(ValueError, match="count"):
        square_grid(0.4, 2)


def _lift(material: str, seconds: float = 1.0) -> tuple[ClothSimulator, float]:
    """Hold two adjacent corners, lift them 0.45 m so the cloth hangs; return its hanging length."""
    sim = ClothSimulator(SimConfig(material=material))
    sim.reset()
    sim.grasp("robot0", "corner_pp")
    sim.grasp("robot1", "corner_mp")
    targets = sim.gripper_positions() + [0.0, 0.0, 0.44]
    assert sim.step(targets, 60)
    assert sim.settle(int(seconds / sim.model.opt.timestep))
    z = sim.particle_positions()[:, 2]
    return sim, float(targets[0, 2] - z.min())


def test_grasp_holds_and_release_drops() -> None:
    sim, _ = _lift("unstretchable")
    held = sim.keypoint_positions(["corner_pp", "corner_mp"])
    assert np.abs(held - sim.gripper_positions()).max() < 2e-3
    assert sim.grasped("robot0") == ["corner_pp"]
    sim.release("robot0")
    sim.release("robot1")
    assert sim.grasped("robot0") == []
    sim.settle(100)
    assert sim.particle_positions()[:, 2].max() < 0.1  # it fell to the table
    with pytest.raises(ValueError, match="cannot grasp"):
        sim.grasp("robot0", "sleeve")


def test_stretchable_stretches_more() -> None:
    _, soft = _lift("stretchable")
    _, stiff = _lift("unstretchable")
    assert soft > stiff + 0.005
    assert stiff == pytest.approx(0.4, abs=0.03)


def test_material_presets_and_randomization() -> None:
    assert set(MATERIALS) >= {"stretchable", "unstretchable", "towel"}
    assert MATERIALS["towel"].mass > MATERIALS["unstretchable"].mass
    with pytest.raises(ValueError, match="unknown material"):
        get_material("silk")
    ranges = Randomization()
    rng = np.random.default_rng(0)
    drawn = [ranges.sample(MATERIALS["stretchable"], rng) for _ in range(50)]
    ratios = np.array([m.young / MATERIALS["stretchable"].young for m in drawn])
    assert ranges.young_scale[0] <= ratios.min() and ratios.max() <= ranges.young_scale[1]
    assert ratios.std() > 0.1


def test_runtime_material_equals_compiled() -> None:
    """Editing the material in place behaves like compiling the model with it."""
    heavier = Material(young=3e4, damping=4e-3, mass=0.1, friction=0.8)
    # A tight solver tolerance isolates the model from the solver: at the default 1e-4 the CG stops
    # early enough that the 1e-12 differences of the two models grow to 4 mm over this 1.25 s swing
    # (measured; 1.6e-8 m at 1e-8).
    edited = ClothSimulator(SimConfig(material="stretchable", solver_tolerance=1e-8))
    edited.reset()
    edited.set_material(heavier)
    edited.base_material = heavier  # keep it through the test's own steps
    compiled = ClothSimulator(SimConfig(material=heavier, solver_tolerance=1e-8))
    compiled.reset()
    for sim in (edited, compiled):
        sim.set_particle_positions(sim.flat_configuration(height=0.1))
        sim.grasp("robot0", "corner_pp")
        sim.step(sim.gripper_positions() + [0.05, 0.0, 0.1], 50)
    assert np.abs(edited.particle_positions() - compiled.particle_positions()).max() < 1e-6


def test_self_collision_keeps_layers_apart() -> None:
    """Folding the far half over: with self-collision the layers stay stacked, not merged."""
    sim = ClothSimulator()
    sim.reset()
    sim.grasp("robot0", "corner_mp")
    sim.grasp("robot1", "corner_pp")
    start = sim.gripper_positions()
    for k in range(1, 26):
        frac = k / 25
        target = start + [0.0, -0.4 * frac, 0.1 * np.sin(np.pi * frac)]
        sim.step(target, 10)
    sim.settle(50)
    moving, fixed = sim.mesh.mirror_pairs()
    positions = sim.particle_positions()
    inner = np.abs(sim.mesh.vertices[moving, 1]) < 0.15  # away from the crease
    gap = positions[moving[inner], 2] - positions[fixed[inner], 2]
    assert np.median(gap) > 1.5 * sim.config.vertex_radius


def test_cloth_mask_is_the_flex_in_the_segmentation_render() -> None:
    env = gym.make("ClothFold-v0")
    env.reset(seed=0)
    sim = env.unwrapped.sim
    seg = sim.render_segmentation(64, 64)
    assert seg.shape == (64, 64, 2) and seg.dtype == np.int32
    mask = sim.cloth_mask(64, 64)
    assert mask.shape == (64, 64) and mask.dtype == bool
    assert 0.02 < mask.mean() < 0.9  # the flat cloth is in view, the table around it
    # the RGB image of the same state differs between cloth and non-cloth pixels
    rgb = sim.render(64, 64).astype(float)
    assert np.abs(rgb[mask].mean(axis=0) - rgb[~mask].mean(axis=0)).max() > 10
    env.close()

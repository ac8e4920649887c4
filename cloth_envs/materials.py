"""Cloth material presets and per-episode physical randomization."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace

import numpy as np

from cloth_envs.validation import check_interval, check_keys, check_nonnegative, check_positive, check_range


@dataclass(frozen=True)
class Material:
    """Physical parameters of the cloth (MuJoCo 4.0 flex units).

    :param young: Young's modulus of the 2-D elasticity, Pa.
    :param poisson: Poisson ratio.
    :param thickness: shell thickness, m (bending stiffness grows with its cube).
    :param damping: elastic damping coefficient.
    :param mass: total cloth mass, kg.
    :param friction: sliding friction of cloth against the table and itself.
    """

    young: float
    poisson: float = 0.2
    thickness: float = 1e-3
    damping: float = 2e-3
    mass: float = 0.05
    friction: float = 1.0

    def __post_init__(self) -> None:
        # Values outside these ranges build a broken cloth (no elasticity, a reset that raises, or
        # an episode unstable from its first step).
        for name in ("young", "thickness", "mass"):
            object.__setattr__(self, name, check_positive(f"Material.{name}", getattr(self, name)))
        for name in ("damping", "friction"):
            object.__setattr__(self, name, check_nonnegative(f"Material.{name}", getattr(self, name)))
        # MuJoCo's 2-D elasticity needs poisson < 0.5 (incompressible at 0.5).
        object.__setattr__(self, "poisson", check_interval("Material.poisson", self.poisson, 0.0, 0.5,
                                                           high_open=True))

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


# "unstretchable" is the measured fold set-up of the notes (young 1e5); "stretchable" is 10x softer.
MATERIALS: dict[str, Material] = {
    "stretchable": Material(young=1e4, damping=2e-3, mass=0.05),
    "unstretchable": Material(young=1e5, damping=2e-3, mass=0.05),
    "towel": Material(young=6e4, thickness=2e-3, damping=4e-3, mass=0.15, friction=1.2),
}


@dataclass(frozen=True)
class Randomization:
    """Multiplicative ranges (low, high) applied to a preset, drawn uniformly per episode.

    Stiffness and mass are drawn log-uniformly; friction is drawn as an absolute value.
    """

    young_scale: tuple[float, float] = (0.5, 2.0)
    damping_scale: tuple[float, float] = (0.5, 2.0)
    mass_scale: tuple[float, float] = (0.7, 1.4)
    friction: tuple[float, float] = (0.7, 1.3)

    def __post_init__(self) -> None:
        # Scales are drawn log-uniformly, so they must be > 0; friction is absolute, >= 0.
        for name in ("young_scale", "damping_scale", "mass_scale"):
            object.__setattr__(self, name, check_range(f"Randomization.{name}", getattr(self, name)))
        object.__setattr__(self, "friction", check_range("Randomization.friction", self.friction, strict=False))

    def sample(self, base: Material, rng: np.random.Generator) -> Material:
        def log_uniform(bounds: tuple[float, float]) -> float:
            return float(np.exp(rng.uniform(np.log(bounds[0]), np.log(bounds[1]))))

        return replace(
            base,
            young=base.young * log_uniform(self.young_scale),
            damping=base.damping * log_uniform(self.damping_scale),
            mass=base.mass * log_uniform(self.mass_scale),
            friction=float(rng.uniform(*self.friction)),
        )


def get_material(material: str | Material | Mapping[str, float]) -> Material:
    """A preset by name, the given Material unchanged, or a Material from a mapping of its fields
    (``{"young": 3e4, "thickness": 2e-3}``; the others at their defaults)."""
    if isinstance(material, Material):
        return material
    if isinstance(material, Mapping):
        fields = [f.name for f in dataclasses.fields(Material)]
        check_keys("material", material, fields)
        if "young" not in material:
            raise ValueError(f"material as a mapping of Material fields needs 'young' (Pa), got {dict(material)!r}")
        return Material(**material)
    if not isinstance(material, str):
        raise TypeError(f"material must be a preset name {sorted(MATERIALS)}, a Material or a mapping of its fields "
                        f"{[f.name for f in dataclasses.fields(Material)]}, got {material!r} "
                        f"({type(material).__name__})")
    if material not in MATERIALS:
        raise ValueError(f"unknown material {material!r}; presets: {sorted(MATERIALS)}")
    return MATERIALS[material]

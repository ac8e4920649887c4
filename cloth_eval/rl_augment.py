"""Image augmentation for the RL baselines: DrQ's random shift inside SB3's NatureCNN.

    sac.yml:  policy_kwargs: {features_extractor_class: cloth_eval.rl_augment.ShiftedNatureCNN,
                              features_extractor_kwargs: {pad: 4}}

:class:`ShiftedNatureCNN` is SB3's ``NatureCNN`` that shifts each image of a batch by a random
whole number of pixels in ``[-pad, pad]`` along each axis (edges repeated) while its module is in
training mode, and passes images unchanged otherwise. SB3's SAC puts the actor and the critic in
training mode for its gradient steps only and keeps the target critic in evaluation mode, so the
actor and critic losses see shifted replay images (independently drawn for observation and next
observation), the target values un-shifted next observations, and rollouts and ``predict`` the
images as rendered. This is DrQ's augmentation (Kostrikov et al., 2021) with one draw per image and
no averaging of several target draws.
"""

from __future__ import annotations

import importlib
from typing import Any, Mapping

from stable_baselines3.common.torch_layers import NatureCNN


def random_shift(images: Any, pad: int) -> Any:
    """``images`` (N, C, H, W float) each shifted by whole pixels drawn from ``[-pad, pad]`` on
    each axis (torch's global generator), the border pixels repeated into the gap."""
    import torch
    import torch.nn.functional as F

    n, _, h, w = images.shape
    padded = F.pad(images, (pad, pad, pad, pad), mode="replicate")
    hp, wp = h + 2 * pad, w + 2 * pad
    shift = torch.randint(-pad, pad + 1, (n, 2), device=images.device, dtype=images.dtype)
    theta = torch.zeros(n, 2, 3, device=images.device, dtype=images.dtype)
    theta[:, 0, 0] = w / wp  # the output grid covers the unpadded centre of the padded image ...
    theta[:, 1, 1] = h / hp
    theta[:, 0, 2] = 2 * shift[:, 0] / wp  # ... moved by whole pixels, so sampling picks pixels exactly
    theta[:, 1, 2] = 2 * shift[:, 1] / hp
    grid = F.affine_grid(theta, [n, images.shape[1], h, w], align_corners=False)
    return F.grid_sample(padded, grid, mode="nearest", padding_mode="border", align_corners=False)


class ShiftedNatureCNN(NatureCNN):
    """SB3's ``NatureCNN`` with :func:`random_shift` of its input in training mode.

    ``pad``: the largest shift in pixels (an integer >= 1; DrQ uses 4 at 84x84)."""

    def __init__(self, observation_space: Any, features_dim: int = 512, normalized_image: bool = False,
                 pad: int = 4) -> None:
        if isinstance(pad, bool) or not isinstance(pad, int) or pad < 1:
            raise ValueError(f"pad must be an integer >= 1 (pixels), got {pad!r}")
        super().__init__(observation_space, features_dim, normalized_image)
        self.pad = pad

    def forward(self, observations: Any) -> Any:
        if self.training:
            observations = random_shift(observations, self.pad)
        return super().forward(observations)


CLASS_KEYS = ("features_extractor_class",)
"""The ``policy_kwargs`` entries that name a class as ``"module.Class"`` in a hyperparams file."""


def resolve_policy_kwargs(policy_kwargs: Mapping[str, Any] | None) -> dict[str, Any] | None:
    """``policy_kwargs`` with each :data:`CLASS_KEYS` entry given as ``"module.Class"`` imported."""
    if policy_kwargs is None:
        return None
    out = dict(policy_kwargs)
    for key in CLASS_KEYS:
        name = out.get(key)
        if isinstance(name, str):
            module, _, attr = name.rpartition(".")
            try:
                out[key] = getattr(importlib.import_module(module), attr)
            except (ImportError, AttributeError, ValueError) as e:
                raise ValueError(f"policy_kwargs.{key}: {name!r} is not an importable 'module.Class' ({e})") from None
    return out

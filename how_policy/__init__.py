"""HOW visual-feedback-dictionary controller for cloth manipulation (Jia et al. 2018)."""

from how_policy.features import available_features, make_feature

__all__ = ["make_feature", "available_features"]

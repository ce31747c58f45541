"""Load sharing (seed 001): static optimization (SLS), EMG-assisted load sharing (EALS), joint
reaction loads, the glenohumeral stability cone and sensitivity to the EMG."""

from .joint_reaction import joint_reaction_forces
from .stability import Glenoid
from .static_optimization import FrameReport, StaticOptimizationResult, static_optimization

__all__ = ["FrameReport", "Glenoid", "StaticOptimizationResult", "joint_reaction_forces",
           "static_optimization"]

"""Joint transforms and body poses as CasADi expressions."""

from .skeleton import body_transforms, common_root, coordinate_values, joint_transform
from .transforms import Transform, axis_rotation, body_fixed_xyz

__all__ = ["Transform", "axis_rotation", "body_fixed_xyz", "body_transforms", "common_root",
           "coordinate_values", "joint_transform"]

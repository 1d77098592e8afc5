"""Geometry layer: SE(3) pose-vector helpers, primitive shapes, signed distances with gradients.

Nothing here knows about robots, NLPs or symbols.
"""

from ftamp.geometry.distance import (
    BatchDistances,
    Distance,
    capsule_box_distances,
    signed_distance,
    sphere_box_distances,
    sphere_sphere_distances,
)
from ftamp.geometry.se3 import (
    as_se3,
    compose,
    inverse,
    point_jacobian,
    pose_vec_from_matrix,
    pose_vec_from_rt,
    pose_vec_from_se3,
    pose_vec_to_matrix,
    pose_vec_to_rt,
    pose_vec_to_se3,
    pose_vec_twist_jacobian,
    relative_pose_error,
    rotvec_right_jacobian,
    skew,
    transform_point,
    wrap_rotvec,
)
from ftamp.geometry.shapes import Box, Capsule, Cylinder, Shape, Sphere, aabb, bounding_radius

__all__ = [
    "BatchDistances", "Box", "Capsule", "Cylinder", "Distance", "Shape", "Sphere", "aabb",
    "as_se3", "bounding_radius", "capsule_box_distances", "compose", "inverse", "point_jacobian",
    "pose_vec_from_matrix", "pose_vec_from_rt", "pose_vec_from_se3", "pose_vec_to_matrix",
    "pose_vec_to_rt", "pose_vec_to_se3", "pose_vec_twist_jacobian", "relative_pose_error",
    "rotvec_right_jacobian", "signed_distance", "skew", "sphere_box_distances",
    "sphere_sphere_distances", "transform_point", "wrap_rotvec",
]

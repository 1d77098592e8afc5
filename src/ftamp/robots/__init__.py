"""Robot layer: URDF-loaded kinematic models (pinocchio), the Panda, collision bodies.

Depends on :mod:`ftamp.geometry` only.
"""

from ftamp.robots.collision_model import (
    CollisionBody, capsule_between, fit_capsule, segment_distances, self_collision_pairs,
)
from ftamp.robots.model import Kinematics, MeshDistances, RobotModel, load_urdf
from ftamp.robots.panda import (
    PANDA_CAPSULES, PANDA_HOME, mobile_panda, panda, panda_collision_bodies, panda_package_dir,
    panda_urdf_path,
)
from ftamp.robots.two_ended import TwoEndedRobot, climber, climber_urdf_path, two_ended

__all__ = [
    "CollisionBody", "Kinematics", "MeshDistances", "PANDA_CAPSULES", "PANDA_HOME", "RobotModel",
    "capsule_between", "fit_capsule", "load_urdf", "mobile_panda", "panda",
    "panda_collision_bodies", "panda_package_dir", "panda_urdf_path", "segment_distances",
    "self_collision_pairs", "TwoEndedRobot", "climber", "climber_urdf_path", "two_ended",
]

"""The grasp model of PNTC: which grasp an object allows (top, two-finger, touch), the factor
of "X held by a robot", and the centre of the random initial rotation of a held object."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ftamp.constraints import TopGrasp, TouchGrasp, TwoFingerGrasp
from ftamp.constraints.grasp import PANDA_MAX_OPENING, top_grasp_depth
from ftamp.geometry.shapes import Sphere
from ftamp.nlp import Factor
from ftamp.pntc.geometry import object_extents
from ftamp.pntc.world import World

__all__ = ["HELD_ROTVEC", "GraspModel", "grasp_rotvec"]

#: rotation vectors of a held object relative to the gripper, one per grasp model and axis,
#: each satisfying its model's orientation rows: the object axis the fingers close along on
#: gripper +y, for top grasps and two-finger grasps across x or y the object's z up (against
#: gripper z), across z the object's y against gripper z (a side grasp)
HELD_ROTVEC = {
    ("top", 0): np.array([np.pi, 0.0, 0.0]),                      # fingers along object y
    ("top", 1): np.pi / np.sqrt(2.0) * np.array([1.0, 1.0, 0.0]),  # fingers along object x
    ("two_finger", 0): np.pi / np.sqrt(2.0) * np.array([1.0, 1.0, 0.0]),
    ("two_finger", 1): np.array([np.pi, 0.0, 0.0]),
    ("two_finger", 2): np.array([np.pi / 2, 0.0, 0.0]),
}

#: the gripper turned by π about its approach axis (z)
_FLIP = np.diag([-1.0, -1.0, 1.0])


def grasp_rotvec(model: str, axis: int) -> np.ndarray:
    """Initial rotation of a held object relative to the gripper (the centre of its random
    initialisation): a valid orientation of its grasp model, so that a random start begins near
    one of the model's grasps rather than between two of them (touch grasps: the object upright
    under the gripper)."""
    return HELD_ROTVEC.get((model, axis), np.array([np.pi, 0.0, 0.0])).copy()


class GraspModel:
    """The grasps of a world's objects (caches each robot's initial gripper rotation)."""

    def __init__(self, world: World):
        self.w = world
        self._home_rot: dict[str, np.ndarray] = {}   # robot -> initial gripper rotation

    def model(self, x: str) -> tuple[str, int]:
        """The grasp model of object x and its axis (top: the slide axis; two-finger: the axis
        the fingers close along; touch: -1). The most general allowed model: two-finger grasps
        include top grasps.

        Two-finger grasps close along the object's thinnest horizontal axis (x or y) when it
        fits the gripper's opening: an object rests on its support with its z axis up, so
        closing along z would need a finger under it (a 6×6×5 cm box could not be picked from a
        table). Only an object too wide for the opening along x and y (a plate lying flat) is
        gripped along z."""
        obj = self.w.objects[x]
        size = object_extents(obj)
        g = next((m for m in ("two_finger", "top", "touch") if m in obj.grasps), "top")
        if g == "top":
            return g, 0 if size[0] >= size[1] else 1
        if g == "two_finger":
            horizontal = 0 if size[0] <= size[1] else 1
            if size[horizontal] <= PANDA_MAX_OPENING:
                return g, horizontal
            return g, int(np.argmin(size))
        return g, -1

    def held_rotvec(self, x: str, robot: str) -> np.ndarray:
        """Centre of the random initial rotation of x held by ``robot`` (relative to the
        gripper): a valid orientation of x's grasp model, of the two that differ by a half
        turn of the gripper about its approach axis the one whose gripper, with x at its
        initial world orientation, is nearer the robot's initial gripper orientation. Between
        the two, random starts would choose a side by chance, and the wrong side can be a
        local minimum (docs/benchmarks.md §1)."""
        R_rel = pin.exp3(grasp_rotvec(*self.model(x)))
        flip = _FLIP @ R_rel
        R_home = self._home_rot.get(robot)
        if R_home is None:
            ent = self.w.robots[robot]
            R_home = self._home_rot[robot] = ent.model.frame_pose(ent.q_init, ent.gripper_frame).rotation
        R_obj = self.w.objects[x].init_pose[:3, :3]
        # gripper orientation in the world for each candidate: R_obj · R_relᵀ
        best = max((R_rel, flip), key=lambda R: float(np.trace(R_home.T @ R_obj @ R.T)))
        return pin.log3(best)

    def factor(self, x: str, key: str) -> Factor:
        """Grasp(key): object x (pose variable ``key`` relative to the gripper) held in a grasp
        of its model."""
        obj = self.w.objects[x]
        size = object_extents(obj)
        g, axis = self.model(x)
        name = f"Grasp({key})"
        if g == "top":
            return TopGrasp(key, size, axis=axis, depth=top_grasp_depth(size[2]), entity=x,
                            name=name)
        if g == "two_finger":
            return TwoFingerGrasp(key, size, axis=axis, entity=x, name=name)
        radius = obj.shape.radius if isinstance(obj.shape, Sphere) else None
        return TouchGrasp(key, size, entity=x, name=name, radius=radius)

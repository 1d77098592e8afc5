"""The variables of a PNTC graph, created on first use: robot configurations ``{R}_{k}``,
object poses ``{X}_{k}`` relative to their parent at step k, and trajectory waypoints
``tau_{E}_{k}_{w}``, each with the centre and scale of its random initialisation."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ftamp.constraints.push import tool_axis
from ftamp.nlp import FactoredNLP, Variable, VarType
from ftamp.pntc.domain import Domain, State
from ftamp.pntc.grasp import GraspModel

__all__ = ["Variables"]


class Variables:
    """Creates the variables of ``nlp`` on first use, in the order the rules ask for them."""

    def __init__(self, nlp: FactoredNLP, domain: Domain, states: Sequence[State], grasps: GraspModel):
        self.nlp = nlp
        self.d = domain
        self.w = domain.world
        self.states = states
        self.grasps = grasps
        self._vars: dict[str, Variable] = {}

    def qvar(self, r: str, k: int) -> str:
        """Configuration of robot r at keyframe k."""
        key = f"{r}_{k}"
        if key not in self._vars:
            ent = self.w.robots[r]
            m = ent.model
            v = Variable(key, m.nq, VarType.ROBOT_CONF, r, k, m.lower, m.upper,
                         init_center=ent.q_init, init_scale=0.5)
            self._vars[key] = self.nlp.add_variable(v)
        return key

    def xvar(self, x: str, k: int) -> str:
        """Pose of object x relative to its parent at keyframe k (absolute at ``X_init``)."""
        key = f"{x}_{k}"
        if key not in self._vars:
            obj = self.w.objects[x]
            parent = self.states[k].get(f"parent_{x}")
            center, scale = self._pose_init(x, parent, obj)
            v = Variable(key, 6, VarType.OBJECT_POSE, x, k, init_center=center, init_scale=scale,
                         rotvec_slices=((3, 6),), meta={"parent": parent})
            self._vars[key] = self.nlp.add_variable(v)
        return key

    def anchorvar(self, r: str, k: int) -> str:
        """Pose of two-ended robot r's standing end relative to its support at keyframe k
        (the support's centre frame, as an object's pose on it)."""
        key = f"{r}_anchor_{k}"
        if key not in self._vars:
            s = self.states[k]
            support = s.get(f"anchor_{r}")
            half = np.asarray(self.w.support_shape(support).size) / 2
            v = Variable(key, 6, VarType.RELATIVE_POSE, r, k,
                         init_center=np.array([0.0, 0.0, half[2], 0.0, 0.0, 0.0]),
                         init_scale=np.array([half[0], half[1], 0.01, 0.05, 0.05, np.pi]),
                         rotvec_slices=((3, 6),), meta={"anchor": support, "end": s.get(f"foot_{r}")})
            self._vars[key] = self.nlp.add_variable(v)
        return key

    def _pose_init(self, x, parent, obj):
        """(centre, scale) of the random initial relative pose of x under ``parent``: its
        initial pose; held: at the gripper in a valid grasp orientation; pushed: along the
        stick's axis; resting: on the support's top face."""
        size = obj.size
        if parent is None or parent == f"{x}_init":
            T = obj.init_pose
            return np.concatenate([T[:3, 3], pin.log3(T[:3, :3])]), np.full(6, 0.05)
        if parent in self.w.robots:
            return (np.concatenate([np.zeros(3), self.grasps.held_rotvec(x, parent)]),
                    np.array([0.03, 0.03, 0.03, 0.3, 0.3, 0.3]))
        if self.d.is_push(x, parent):  # next to the stick's axis
            o, a, h, rs = tool_axis(self.w.objects[parent].shape, self.w.objects[parent].shape_offset)
            return (np.concatenate([o, np.zeros(3)]),
                    np.array([h, rs + size[1], rs + size[2], 0.3, 0.3, 0.3]))
        sup = self.w.support_shape(parent)
        h = sup.size[2] / 2 + size[2] / 2
        half = np.asarray(sup.size) / 2
        return (np.array([0, 0, h, 0, 0, 0]),
                np.array([half[0], half[1], 0.01, 0.05, 0.05, np.pi]))

    def tauvar(self, e: str, k: int, w: int, n: int, lower=None, upper=None, center=None,
               rotvec: bool = False) -> str:
        """Waypoint w of entity e in the phase that ends at keyframe k."""
        key = f"tau_{e}_{k}_{w}"
        if key not in self._vars:
            v = Variable(key, n, VarType.TRAJECTORY, e, k, lower, upper, init_center=center,
                         init_scale=0.3, rotvec_slices=((3, 6),) if rotvec else (),
                         meta={"waypoint": w})
            self._vars[key] = self.nlp.add_variable(v)
        return key

    def tau_robot(self, r: str, k: int, w: int) -> str:
        """Waypoint w of robot r in the phase that ends at keyframe k."""
        m = self.w.robots[r].model
        return self.tauvar(r, k, w, m.nq, m.lower, m.upper, self.w.robots[r].q_init)

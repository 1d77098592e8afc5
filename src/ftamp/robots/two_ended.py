"""Two-ended robots: a serial chain either end of which can stand (be the anchor, the root of the
kinematics) while the other end acts (touches, holds). Thesis ch. 6, *Banana*: "the robot can
interact with the world using both sides of the kinematic chain as a gripper".

* The URDF is a serial chain (every joint's parent is the previous one) from end ``a`` (a frame
  on the URDF's root side) to end ``b`` (a frame on the last joint's side).
* :func:`reversed_chain` reads the same chain from end ``b``: a pinocchio model whose universe
  is the frame of end ``b``, with the joints in reverse order, each about its negated axis, so
  that the same joint values give the same shape. Its public ``q`` is the URDF's order
  (``RobotModel.q_order``), so one configuration variable serves both anchorings.
* :class:`TwoEndedRobot` holds the two :class:`~ftamp.robots.model.RobotModel` s, each rooted at
  its end's frame (identity base: poses are relative to the anchored end) and each with the
  *other* end as its ``gripper_frame``; :meth:`TwoEndedRobot.anchored_at` bakes a world pose of
  the anchored end in (the world pose of the anchor at the start of a problem).
* Collision bodies come from the URDF's collision geometry (:func:`bodies_from_geometry`):
  each cylinder becomes the capsule of the same axis and radius (it contains the cylinder),
  boxes and spheres stay what they are.

:func:`climber` is the built-in 8-DOF robot of this kind (``data/climber/climber.urdf``).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from ftamp.errors import RobotModelError
from ftamp.geometry.shapes import Box, Sphere
from ftamp.robots.collision_model import CollisionBody, capsule_between
from ftamp.robots.model import RobotModel, _bake_base_pose, load_urdf

__all__ = ["CLIMBER_ENDS", "TwoEndedRobot", "bodies_from_geometry", "climber", "climber_urdf_path",
           "reversed_chain", "two_ended"]

#: the frames of the built-in climber's two ends
CLIMBER_ENDS = ("foot_a", "foot_b")

_AXES = {"RX": (1.0, 0.0, 0.0), "RY": (0.0, 1.0, 0.0), "RZ": (0.0, 0.0, 1.0),
         "PX": (1.0, 0.0, 0.0), "PY": (0.0, 1.0, 0.0), "PZ": (0.0, 0.0, 1.0)}


def climber_urdf_path() -> Path:
    """The built-in climber's URDF (package data)."""
    return Path(__file__).resolve().parent / "data" / "climber" / "climber.urdf"


def _joint_axis(jm, source: str, name: str) -> tuple[str, np.ndarray]:
    """('revolute' | 'prismatic', unit axis in the joint frame) of a 1-dof joint model."""
    short = jm.shortname()
    if short in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        return ("revolute" if "Revolute" in short else "prismatic"), np.asarray(jm.axis, float).copy()
    tag = short[len("JointModel"):]
    if tag in _AXES:
        return ("revolute" if tag[0] == "R" else "prismatic"), np.array(_AXES[tag])
    raise RobotModelError("a two-ended robot needs revolute or prismatic joints only",
                          source=source, field="joint", value=f"{name} ({short})")


def reversed_chain(model: pin.Model, geom: pin.GeometryModel, root_frame: str, *,
                   source: str) -> tuple[pin.Model, pin.GeometryModel, np.ndarray]:
    """The serial chain ``model`` read from ``root_frame`` (a frame on its last joint): a model
    whose universe is ``root_frame``, and the ``q_order`` of :class:`RobotModel` that keeps the
    original joint order public. Every frame and collision geometry keeps its name and its
    pose relative to the others at every configuration.

    With ``oMi[j] = oMi[j-1]·T_j·R(a_j, θ_j)`` the original joints, the reversed joint j' is
    ``J'_j = oMi[j]·R(a_j, θ_j)⁻¹``: parent (j+1)', placement ``T_{j+1}⁻¹`` (``F⁻¹`` for the
    last joint, F the root frame's placement on it), axis ``−a_j``, the same limits; a frame
    with placement P on joint j hangs on (j+1)' with placement ``T_{j+1}⁻¹·P``."""
    n = model.njoints - 1
    for j in range(1, model.njoints):
        if model.parents[j] != j - 1 or model.joints[j].nq != 1:
            raise RobotModelError("a two-ended robot's URDF must be one serial chain of 1-dof joints",
                                  source=source, field="joint", value=model.names[j])
    if not model.existFrame(root_frame):
        raise RobotModelError("no frame of this name in the URDF", source=source, field="ends",
                              value=root_frame)
    F = model.frames[model.getFrameId(root_frame)]
    if F.parentJoint != n:
        raise RobotModelError("the second end's frame must hang on the chain's last joint",
                              source=source, field="ends", value=root_frame)
    rev = pin.Model()
    rev.name = model.name
    new_id = {}                         # original joint j -> reversed joint id
    for j in range(n, 0, -1):
        kind, axis = _joint_axis(model.joints[j], source, model.names[j])
        if j == n:
            parent, placement = 0, F.placement.inverse()
        else:
            parent, placement = new_id[j + 1], model.jointPlacements[j + 1].inverse()
        jm = (pin.JointModelRevoluteUnaligned(-axis) if kind == "revolute"
              else pin.JointModelPrismaticUnaligned(-axis))
        iq = model.joints[j].idx_q
        new_id[j] = rev.addJoint(parent, jm, placement, model.names[j],
                                 np.array([model.effortLimit[iq]]), np.array([model.velocityLimit[iq]]),
                                 np.array([model.lowerPositionLimit[iq]]),
                                 np.array([model.upperPositionLimit[iq]]))

    def host(j: int, P: pin.SE3) -> tuple[int, pin.SE3]:
        """(reversed joint, placement) of what hangs on original joint j with placement P."""
        if j == n:
            return 0, F.placement.inverse() * P
        return new_id[j + 1], model.jointPlacements[j + 1].inverse() * P

    frame_id = {}
    for f in range(1, model.nframes):
        fr = model.frames[f]
        if fr.type == pin.FrameType.JOINT:
            continue                    # addJoint made the reversed joint frames
        j, P = host(fr.parentJoint, fr.placement)
        frame_id[fr.name] = rev.addFrame(pin.Frame(fr.name, j, P, fr.type))
    rgeom = pin.GeometryModel()
    for go in geom.geometryObjects:
        j, P = host(go.parentJoint, go.placement)
        pf = frame_id.get(model.frames[go.parentFrame].name, 0)
        g = pin.GeometryObject(go.name, j, pf, P, go.geometry)
        rgeom.addGeometryObject(g)
    # reversed coordinate i belongs to the reversed joint of original joint n - i
    order = np.array([model.joints[n - i].idx_q for i in range(n)], dtype=int)
    return rev, rgeom, order


def bodies_from_geometry(model: pin.Model, geom: pin.GeometryModel, *, source: str) -> list[CollisionBody]:
    """One optimiser body per URDF collision geometry, on its link frame: a cylinder's capsule
    (same axis, length and radius: it contains the cylinder), a box, a sphere."""
    out = []
    for go in geom.geometryObjects:
        link = model.frames[go.parentFrame].name
        M = go.placement
        g = go.geometry
        if isinstance(g, coal.Cylinder):
            h = 0.5 * float(g.halfLength) * 2
            a = M.act(np.array([0.0, 0.0, -h]))
            b = M.act(np.array([0.0, 0.0, h]))
            T, shape = capsule_between(a, b, float(g.radius))
        elif isinstance(g, coal.Box):
            T, shape = M.homogeneous, Box(tuple((2 * np.asarray(g.halfSide)).tolist()))
        elif isinstance(g, coal.Sphere):
            T, shape = M.homogeneous, Sphere(float(g.radius))
        else:
            raise RobotModelError("a two-ended robot's collision geometry must be cylinders, boxes "
                                  "or spheres", source=source, field="collision", value=go.name)
        out.append(CollisionBody(name=go.name, frame=link, local_pose=T, shape=shape, link=link))
    return out


@dataclass(frozen=True, eq=False)
class TwoEndedRobot:
    """The two anchorings of one serial chain. ``models[e]`` is rooted at end ``e``'s frame
    (identity base) with the other end as its ``gripper_frame``; both share the public ``q``,
    the collision bodies and the self-collision pairs (end ``ends[0]``'s)."""

    name: str
    ends: tuple[str, str]
    models: dict
    source: str
    #: end -> (pinocchio model, geometry model, q_order) before the collision bodies' frames
    raw: dict
    #: [m] side lengths (x, y) of each end's contact pad, centred on its frame: a standing end's
    #: pad lies inside its support's top face
    pad: tuple[float, float] = (0.08, 0.08)

    def __post_init__(self) -> None:
        if set(self.models) != set(self.ends) or set(self.raw) != set(self.ends):
            raise RobotModelError("one model per end", source=self.source, field="ends",
                                  value=sorted(self.models))

    @property
    def nq(self) -> int:
        return self.models[self.ends[0]].nq

    def other(self, end: str) -> str:
        """The end that is not ``end``."""
        if end not in self.ends:
            raise RobotModelError(f"robot '{self.name}' has no end of this name; one of {list(self.ends)}",
                                  source=self.source, field="ends", value=end)
        return self.ends[1] if end == self.ends[0] else self.ends[0]

    def anchored_at(self, end: str, world_pose) -> RobotModel:
        """The model rooted at ``end`` with ``world_pose`` (of that end's frame) baked in."""
        self.other(end)
        m = self.models[end]
        model, geom, order = self.raw[end]
        out = RobotModel.from_pinocchio(model, geom, self.name, world_pose,
                                        source=self.source, gripper_frame=m.gripper_frame,
                                        collision_bodies=m.collision_bodies, home=m.home,
                                        package_dirs=m.package_dirs, q_order=order)
        out.self_collision_pairs = m.self_collision_pairs
        return out

    def __repr__(self) -> str:
        return f"TwoEndedRobot({self.name!r}, ends={list(self.ends)}, nq={self.nq}, source={self.source!r})"


def two_ended(path: str | os.PathLike, name: str, ends: Sequence[str], *, home=None,
              package_dirs: Sequence[str | os.PathLike] = (), pad=(0.08, 0.08)) -> TwoEndedRobot:
    """Load a two-ended robot from a serial-chain URDF; ``ends = (frame on the root side, frame
    on the last joint)``; ``pad``: the contact pads' side lengths."""
    pad = tuple(float(v) for v in pad)
    if len(pad) != 2 or min(pad) < 0:
        raise RobotModelError("pad needs two side lengths >= 0", source=str(path), field="pad",
                              value=list(pad))
    model, geom, src = load_urdf(path, package_dirs)
    ends = tuple(ends)
    if len(ends) != 2 or ends[0] == ends[1]:
        raise RobotModelError("needs two distinct end frames", source=src, field="ends", value=list(ends))
    for e in ends:
        if not model.existFrame(e):
            raise RobotModelError("no frame of this name in the URDF", source=src, field="ends", value=e)
    fa = model.frames[model.getFrameId(ends[0])]
    if fa.parentJoint != 0:
        raise RobotModelError("the first end's frame must be on the URDF's root link", source=src,
                              field="ends", value=ends[0])
    bodies = bodies_from_geometry(model, geom, source=src)
    # model a: the URDF as it is, re-based so that its universe is end a's frame
    ma = pin.Model(model)
    geom_a = geom.copy()
    _bake_base_pose(ma, [geom_a], fa.placement.inverse())
    raw = {ends[0]: (pin.Model(ma), geom_a.copy(), None)}
    a = RobotModel(name, ma, geom_a, source=src, base_pose=pin.SE3.Identity(), gripper_frame=ends[1],
                   collision_bodies=bodies, home=home, package_dirs=[str(p) for p in package_dirs])
    mb, geom_b, order = reversed_chain(model, geom, ends[1], source=src)
    raw[ends[1]] = (pin.Model(mb), geom_b.copy(), order)
    b = RobotModel(name, mb, geom_b, source=src, base_pose=pin.SE3.Identity(), gripper_frame=ends[0],
                   collision_bodies=bodies, home=a.home, package_dirs=[str(p) for p in package_dirs],
                   q_order=order)
    b.self_collision_pairs = a.self_collision_pairs
    return TwoEndedRobot(name, ends, {ends[0]: a, ends[1]: b}, src, raw, pad)


def climber(name: str = "climber", home=None) -> TwoEndedRobot:
    """The built-in 8-DOF two-ended robot (ends ``foot_a``, ``foot_b``; straight up at q = 0)."""
    return two_ended(climber_urdf_path(), name, CLIMBER_ENDS, home=home)

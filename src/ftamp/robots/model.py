"""URDF-loaded kinematic robot models (pinocchio) with a per-configuration kinematics cache.

Conventions
-----------
* ``q`` holds only the controllable joints (locked joints, e.g. the Panda fingers, are removed
  with ``pin.buildReducedModel``). All joints here are 1-dof revolute/prismatic, so ``q`` is
  Euclidean (``nq == nv``); models with other joint types are rejected.
* The base pose (any SE(3)) is baked into the model: the placements of the joints, frames and
  geometries hanging on the universe are pre-multiplied by it, so every pose and Jacobian is in
  the world frame.
* Jacobians are 6×nq, ``LOCAL_WORLD_ALIGNED`` (linear velocity of the frame origin and angular
  velocity, both in world axes), matching the twist convention of :mod:`ftamp.geometry`.
* ``q_order`` (optional): the pinocchio model's coordinates in another order than the robot's
  public ``q`` — coordinate i of the model is ``q[q_order[i]]``. A chain read from its other end
  (:mod:`ftamp.robots.two_ended`) has its joints in reverse order in pinocchio, but the same
  public ``q``; ``lower``, ``upper``, ``joint_names``, Jacobian columns are all in public order.
"""

from __future__ import annotations

import functools
import logging
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from ftamp.errors import InvalidValueError, RobotModelError
from ftamp.geometry.distance import sphere_bound
from ftamp.geometry.se3 import as_se3
from ftamp.geometry.shapes import Box, Shape, bounding_radius
from ftamp.robots.collision_model import CollisionBody, self_collision_pairs

__all__ = ["Kinematics", "MeshDistances", "RobotModel"]

log = logging.getLogger(__name__)

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_REQ = coal.DistanceRequest()
_REQ.enable_signed_distance = True


def _bake_base_pose(model: pin.Model, geoms: Sequence[pin.GeometryModel], base: pin.SE3) -> None:
    """Pre-multiply everything attached to the universe by ``base`` (in place)."""
    for j in range(1, model.njoints):
        if model.parents[j] == 0:
            model.jointPlacements[j] = base * model.jointPlacements[j]
    for f in range(1, model.nframes):
        fr = model.frames[f]
        if fr.parentJoint == 0:
            fr.placement = base * fr.placement
            model.frames[f] = fr
    for gm in geoms:
        for g in range(gm.ngeoms):
            go = gm.geometryObjects[g]
            if go.parentJoint == 0:
                go.placement = base * go.placement
                gm.geometryObjects[g] = go


@functools.lru_cache(maxsize=256)
def _shape_bounds(shapes: tuple) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(is a box, half extents (zero unless a box), bounding radius (zero for a box)) of each
    shape: what the sphere bound of :meth:`RobotModel.mesh_distances` reads, per shape list
    (the validator asks with the same scene's shapes at every configuration)."""
    box = np.array([isinstance(sh, Box) for sh in shapes], dtype=bool)
    half = np.array([sh.half_extents if b else np.zeros(3) for sh, b in zip(shapes, box)],
                    dtype=float).reshape(len(shapes), 3)
    rad = np.array([0.0 if b else sh.bounding_radius for sh, b in zip(shapes, box)], dtype=float)
    for a in (box, half, rad):
        a.setflags(write=False)
    return box, half, rad


@dataclass(frozen=True)
class MeshDistances:
    """Signed distances between each URDF collision geometry and each given shape.

    ``d[i, k]`` is the distance between geometry ``geometry_names[i]`` (on link ``links[i]``) and
    the k-th shape; ``min_distance()`` the smallest per shape.
    """

    geometry_names: tuple[str, ...]
    links: tuple[str, ...]
    d: np.ndarray = field(compare=False)

    def min_distance(self) -> np.ndarray:
        return self.d.min(axis=0) if self.d.size else np.full(self.d.shape[1], np.inf)

    def __repr__(self) -> str:
        return f"MeshDistances({len(self.geometry_names)} geometries x {self.d.shape[1]} shapes)"


class Kinematics:
    """Kinematics of one robot at one configuration ``q``: frame poses, Jacobians, bodies.

    Computed once (``forwardKinematics`` + ``updateFramePlacements``; joint Jacobians on first
    request). Several caches may live at once: the robot's pinocchio ``Data`` is shared and is
    recomputed transparently (≈1 µs) when another cache used it in between.
    """

    def __init__(self, robot: "RobotModel", q) -> None:
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape != (robot.nq,):
            raise InvalidValueError(f"configuration of robot '{robot.name}' needs {robot.nq} entries",
                                    field="q", value=q.shape)
        self.robot = robot
        self.q = q.copy()
        self.q.flags.writeable = False
        self._qp = self.q if robot.q_order is None else self.q[robot.q_order]
        self._jacobians = False
        self._compute()

    def _compute(self) -> None:
        r = self.robot
        if self._jacobians:
            pin.computeJointJacobians(r.model, r.data, self._qp)
        else:
            pin.forwardKinematics(r.model, r.data, self._qp)
        pin.updateFramePlacements(r.model, r.data)
        r._owner = self
        r._owner_jac = self._jacobians

    def _data(self, jacobians: bool = False) -> pin.Data:
        r = self.robot
        if jacobians:
            self._jacobians = True
        if r._owner is not self or (self._jacobians and not r._owner_jac):
            self._compute()
        return r.data

    def frame_pose(self, frame: str | int) -> pin.SE3:
        """World pose of a frame (a copy)."""
        fid = self.robot.frame_id(frame) if isinstance(frame, str) else frame
        return pin.SE3(self._data().oMf[fid])

    def frame_matrix(self, frame: str | int) -> np.ndarray:
        """World pose of a frame as a 4×4 matrix."""
        return self.frame_pose(frame).homogeneous

    def frame_jacobian(self, frame: str | int) -> np.ndarray:
        """6×nq ``LOCAL_WORLD_ALIGNED`` Jacobian of a frame (linear first)."""
        fid = self.robot.frame_id(frame) if isinstance(frame, str) else frame
        data = self._data(jacobians=True)
        return self.robot._public_columns(np.array(pin.getFrameJacobian(self.robot.model, data, fid, _LWA)))

    def collision_poses(self) -> tuple[np.ndarray, np.ndarray]:
        """World positions ``(N,3)`` and rotations ``(N,3,3)`` of ``robot.collision_bodies``."""
        oMf = self._data().oMf
        ids = self.robot._body_frame_ids
        # one conversion per frame (its 4×4), not one per translation and rotation
        H = np.array([oMf[fid].homogeneous for fid in ids], dtype=float).reshape(len(ids), 4, 4)
        return np.ascontiguousarray(H[:, :3, 3]), np.ascontiguousarray(H[:, :3, :3])

    def collision_jacobians(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions ``(N,3)``, rotations ``(N,3,3)`` and Jacobians ``(N,6,nq)`` of all bodies.

        Each Jacobian is ``LOCAL_WORLD_ALIGNED`` at the body's origin (its shape's centre), the
        frame the twist gradients of :mod:`ftamp.geometry.distance` refer to.
        """
        data = self._data(jacobians=True)
        pos, rot = self.collision_poses()
        model = self.robot.model
        J = np.empty((len(pos), 6, self.robot.nq))
        for k, fid in enumerate(self.robot._body_frame_ids):
            J[k] = pin.getFrameJacobian(model, data, fid, _LWA)
        if self.robot.q_order is not None:
            J = self.robot._public_columns(J)
        return pos, rot, J

    def __repr__(self) -> str:
        return f"Kinematics(robot={self.robot.name!r}, q={np.round(self.q, 4).tolist()})"


class RobotModel:
    """A kinematic robot: pinocchio model (controllable joints only), frames, limits, geometry.

    Build with :meth:`from_urdf` or the constructors in :mod:`ftamp.robots.panda`.
    """

    def __init__(self, name: str, model: pin.Model, collision_model: pin.GeometryModel, *,
                 source: str, base_pose: pin.SE3, gripper_frame: str | None = None,
                 collision_bodies: Sequence[CollisionBody] = (), home=None,
                 package_dirs: Sequence[str] = (), q_order: Sequence[int] | None = None) -> None:
        for j in range(1, model.njoints):
            if model.joints[j].nq != 1 or model.joints[j].nv != 1:
                raise RobotModelError("only 1-dof joints are supported after locking",
                                      source=source, field="joint", value=model.names[j])
        self.name = name
        self.source = source
        self.package_dirs = tuple(package_dirs)
        self.base_pose = pin.SE3(base_pose)
        self.model = model
        self.collision_model = collision_model
        self.q_order: np.ndarray | None = None
        if q_order is not None:
            order = np.asarray(q_order, dtype=int).reshape(-1)
            if sorted(order.tolist()) != list(range(model.nq)):
                raise RobotModelError(f"q_order must be a permutation of 0..{model.nq - 1}",
                                      source=source, field="q_order", value=order.tolist())
            if not np.array_equal(order, np.arange(model.nq)):
                self.q_order = order
                self.q_order.flags.writeable = False
        self.joint_names: tuple[str, ...] = tuple(self._public(np.array(model.names[1:], dtype=object)))
        self.lower = self._public(np.array(model.lowerPositionLimit, dtype=float))
        self.upper = self._public(np.array(model.upperPositionLimit, dtype=float))
        self.velocity_limit = self._public(np.array(model.velocityLimit, dtype=float))
        self.gripper_frame = gripper_frame
        if gripper_frame is not None:
            self.frame_id(gripper_frame)
        self.collision_bodies: tuple[CollisionBody, ...] = ()
        self._body_frame_ids: list[int] = []
        self.self_collision_pairs: tuple[tuple[int, int], ...] = ()
        self._add_collision_bodies(collision_bodies)
        self.data = model.createData()
        self._owner: Kinematics | None = None
        self._owner_jac = False
        self.home = self.neutral() if home is None else np.clip(np.asarray(home, dtype=float),
                                                                self.lower, self.upper)
        self._geom_data = None
        self._convex: list | None = None
        if self.collision_bodies:
            self._compute_self_pairs()

    def _public(self, v: np.ndarray) -> np.ndarray:
        """A per-coordinate vector in pinocchio's order, in the public order of ``q``."""
        if self.q_order is None:
            return v
        out = np.empty_like(v)
        out[self.q_order] = v
        return out

    def _public_columns(self, J: np.ndarray) -> np.ndarray:
        """Jacobian columns (last axis) in pinocchio's order, in the public order of ``q``."""
        if self.q_order is None:
            return J
        out = np.empty_like(J)
        out[..., self.q_order] = J
        return out

    def pinocchio_q(self, q) -> np.ndarray:
        """The public ``q`` in the pinocchio model's coordinate order."""
        q = np.asarray(q, dtype=float).reshape(-1)
        return q if self.q_order is None else q[self.q_order]

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_urdf(cls, path: str | os.PathLike, name: str, base_pose=None, *,
                  locked_joints: Mapping[str, float] | None = None,
                  package_dirs: Sequence[str | os.PathLike] = (), gripper_frame: str | None = None,
                  collision_bodies: Sequence[CollisionBody] = (), home=None) -> "RobotModel":
        """Load a URDF; lock ``locked_joints`` ({joint name: value}); bake ``base_pose`` in."""
        model, geom, src = load_urdf(path, package_dirs)
        return cls.from_pinocchio(model, geom, name, base_pose, source=src,
                                  locked_joints=locked_joints, gripper_frame=gripper_frame,
                                  collision_bodies=collision_bodies, home=home,
                                  package_dirs=[str(p) for p in package_dirs])

    @classmethod
    def from_pinocchio(cls, model: pin.Model, geom: pin.GeometryModel, name: str, base_pose=None,
                       *, source: str, locked_joints: Mapping[str, float] | None = None,
                       gripper_frame: str | None = None,
                       collision_bodies: Sequence[CollisionBody] = (), home=None,
                       package_dirs: Sequence[str] = (), q_order: Sequence[int] | None = None
                       ) -> "RobotModel":
        """Wrap a full pinocchio model: lock joints, bake the base pose (copies the inputs).
        ``q_order`` (see the module docstring) is for a model without locked joints."""
        if q_order is not None and locked_joints:
            raise RobotModelError("q_order and locked_joints cannot be combined", source=source,
                                  field="q_order", value=list(q_order))
        model = pin.Model(model)
        geom = geom.copy()
        if locked_joints:
            qref = pin.neutral(model)
            ids = []
            for jname, value in locked_joints.items():
                if not model.existJointName(jname):
                    raise RobotModelError("unknown joint to lock", source=source,
                                          field="locked_joints", value=jname)
                jid = model.getJointId(jname)
                if model.joints[jid].nq != 1:
                    raise RobotModelError("only 1-dof joints can be locked", source=source,
                                          field="locked_joints", value=jname)
                qref[model.joints[jid].idx_q] = float(value)
                ids.append(jid)
            model, geom = pin.buildReducedModel(model, geom, ids, qref)
        base = pin.SE3.Identity() if base_pose is None else as_se3(base_pose)
        _bake_base_pose(model, [geom], base)
        return cls(name, model, geom, source=source, base_pose=base, gripper_frame=gripper_frame,
                   collision_bodies=collision_bodies, home=home, package_dirs=package_dirs,
                   q_order=q_order)

    def _add_collision_bodies(self, bodies: Sequence[CollisionBody]) -> None:
        names = set()
        ids = []
        for b in bodies:
            if b.name in names:
                raise RobotModelError("duplicate collision body name", source=self.source,
                                      field="collision_bodies", value=b.name)
            names.add(b.name)
            parent = self.model.frames[self.frame_id(b.frame)]
            placement = parent.placement * as_se3(b.local_pose)
            fname = f"collision/{b.name}"
            ids.append(self.model.addFrame(
                pin.Frame(fname, parent.parentJoint, placement, pin.FrameType.OP_FRAME)))
        self.collision_bodies = tuple(bodies)
        self._body_frame_ids = ids

    def _compute_self_pairs(self) -> None:
        kin = self.fk(self.home)
        pos, rot = kin.collision_poses()
        poses = []
        for p, R in zip(pos, rot):
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R, p
            poses.append(T)
        joints = [self.model.frames[f].parentJoint for f in self._body_frame_ids]
        self.self_collision_pairs = tuple(self_collision_pairs(
            self.collision_bodies, joints, list(self.model.parents), poses))

    # ------------------------------------------------------------------ queries
    @property
    def nq(self) -> int:
        return int(self.model.nq)

    @functools.cached_property
    def base_origin(self) -> np.ndarray:
        """World position of the base (the origin of the baked base pose)."""
        out = np.array(self.base_pose.translation, dtype=float)
        out.flags.writeable = False
        return out

    @functools.cached_property
    def body_reach_bounds(self) -> np.ndarray:
        """For each collision body, an upper bound of the distance from the base origin to any
        point of the body, valid for every configuration: the offsets of the joints on its
        chain (triangle inequality) plus its frame offset and bounding radius. Meaningful for a
        fixed base (a mobile base's planar joints are joints of the chain too)."""
        pm, base = self.model, self.base_origin
        out = []
        for b, fid in zip(self.collision_bodies, self._body_frame_ids):
            fr = pm.frames[fid]
            j = fr.parentJoint
            if j == 0:  # a body on the fixed base: its placement already contains the base pose
                out.append(float(np.linalg.norm(fr.placement.translation - base)) + bounding_radius(b.shape))
                continue
            total = float(np.linalg.norm(fr.placement.translation)) + bounding_radius(b.shape)
            while j > 0:
                t = pm.jointPlacements[j].translation
                total += float(np.linalg.norm(t - base)) if pm.parents[j] == 0 else float(np.linalg.norm(t))
                total += self._travel(j)
                j = pm.parents[j]
            out.append(total)
        arr = np.array(out)
        arr.flags.writeable = False
        return arr

    def _travel(self, j: int) -> float:
        """How far prismatic joint ``j`` moves its child from the joint placement (the larger of
        its limits' magnitudes; 0 for a revolute joint)."""
        jm = self.model.joints[j]
        if "Prismatic" not in jm.shortname() and jm.shortname() not in (
                "JointModelPX", "JointModelPY", "JointModelPZ"):
            return 0.0
        i = jm.idx_q
        return float(max(abs(self.model.lowerPositionLimit[i]), abs(self.model.upperPositionLimit[i])))

    @functools.cached_property
    def reach_bound(self) -> float:
        """An upper bound of how far any collision body reaches from the base: the sum of the
        joint placements' offsets along the tree plus the largest body extent."""
        pm = self.model
        total = sum(float(np.linalg.norm(pm.jointPlacements[j].translation)) + self._travel(j)
                    for j in range(1, pm.njoints))
        ext = 0.0
        for b, fid in zip(self.collision_bodies, self._body_frame_ids):
            ext = max(ext, float(np.linalg.norm(pm.frames[fid].placement.translation)) + bounding_radius(b.shape))
        return total + ext

    @property
    def frame_names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.model.frames)

    def frame_id(self, frame: str) -> int:
        """Index of a named frame; raises :class:`RobotModelError` naming it when unknown."""
        if not self.model.existFrame(frame):
            raise RobotModelError(f"robot '{self.name}' has no frame of this name",
                                  source=self.source, field="frame", value=frame)
        return int(self.model.getFrameId(frame))

    def neutral(self) -> np.ndarray:
        """``pin.neutral`` clipped into the joint limits."""
        return np.clip(self._public(np.asarray(pin.neutral(self.model), dtype=float)), self.lower, self.upper)

    def random_configuration(self, rng: np.random.Generator) -> np.ndarray:
        """Uniform sample inside the joint limits (deterministic for a seeded ``rng``)."""
        return rng.uniform(self.lower, self.upper)

    def fk(self, q) -> Kinematics:
        """Kinematics cache at ``q`` (frame poses, Jacobians, collision bodies)."""
        return Kinematics(self, q)

    def frame_pose(self, q, frame: str) -> pin.SE3:
        """World pose of ``frame`` at ``q``."""
        return self.fk(q).frame_pose(frame)

    def frame_jacobian(self, q, frame: str) -> np.ndarray:
        """6×nq ``LOCAL_WORLD_ALIGNED`` Jacobian of ``frame`` at ``q``."""
        return self.fk(q).frame_jacobian(frame)

    # ------------------------------------------------------------------ exact meshes
    def _mesh_geometries(self) -> list:
        if self._convex is None:
            out = []
            for go in self.collision_model.geometryObjects:
                g = go.geometry
                if isinstance(g, coal.BVHModelBase):
                    g = g.clone()
                    g.buildConvexRepresentation(False)
                    g = g.convex
                out.append(g)
            self._convex = out
            self._geom_data = pin.GeometryData(self.collision_model)
            self._mesh_data = self.model.createData()   # its own: Kinematics caches share .data
            self._mesh_names = (
                tuple(go.name for go in self.collision_model.geometryObjects),
                tuple(self.model.frames[go.parentFrame].name
                      for go in self.collision_model.geometryObjects))
        return self._convex

    def mesh_bounding_spheres(self) -> tuple[np.ndarray, np.ndarray]:
        """(G×3 centres in each geometry's frame, G radii): a sphere containing each collision
        geometry's convex hull (the hull's vertices; a box's corners)."""
        if getattr(self, "_spheres", None) is None:
            cs, rs = [], []
            for g in self._mesh_geometries():
                if isinstance(g, coal.Box):
                    c, r = np.zeros(3), float(np.linalg.norm(np.asarray(g.halfSide)))
                elif isinstance(g, coal.Sphere):
                    c, r = np.zeros(3), float(g.radius)
                elif hasattr(g, "points"):
                    V = np.asarray(g.points(), dtype=float).reshape(-1, 3)
                    c = 0.5 * (V.min(axis=0) + V.max(axis=0))
                    r = float(np.linalg.norm(V - c, axis=1).max())
                else:  # unknown geometry: a sphere no distance can rule out
                    c, r = np.zeros(3), np.inf
                cs.append(c)
                rs.append(r)
            self._spheres = (np.array(cs).reshape(-1, 3), np.array(rs))
        return self._spheres

    def mesh_distances(self, q, shapes_with_poses: Sequence[tuple[Shape, object]], *,
                       exact_below: float | None = None) -> MeshDistances:
        """Signed distances between the URDF collision meshes at ``q`` and shapes at world poses.

        Slow but exact up to one approximation: each mesh is taken as its convex hull (what coal
        needs for a signed distance; the Panda's collision meshes are convex hulls already).
        Meant for the independent validator, not the optimiser.

        ``exact_below``: a pair whose distance a bounding-sphere bound proves to be at least
        this gets that lower bound instead of coal's distance (entries below it are exact); for
        a box, the bound is the distance from the geometry's sphere centre to the box minus the
        sphere's radius (a table's own bounding sphere is metres wide).
        """
        geoms = self._mesh_geometries()
        q = np.asarray(q, dtype=float).reshape(-1)
        if q.shape != (self.nq,):
            raise InvalidValueError(f"configuration of robot '{self.name}' needs {self.nq} entries",
                                    field="q", value=q.shape)
        data = self._mesh_data
        pin.forwardKinematics(self.model, data, self.pinocchio_q(q))
        pin.updateGeometryPlacements(self.model, data, self.collision_model, self._geom_data)
        oMg = self._geom_data.oMg
        G, K = len(geoms), len(shapes_with_poses)
        poses = [pose for _, pose in shapes_with_poses]
        if all(isinstance(T, np.ndarray) and T.shape == (4, 4) for T in poses):
            H = np.array(poses, dtype=float).reshape(K, 4, 4)
        else:
            H = np.array([as_se3(T).homogeneous for T in poses], dtype=float).reshape(K, 4, 4)
        R, t = H[:, :3, :3], H[:, :3, 3]
        HG = np.array([M.homogeneous for M in oMg]).reshape(G, 4, 4)
        d = np.empty((G, K))
        if exact_below is None:
            need = np.ones((G, K), dtype=bool)
        elif K:
            c_loc, r = self.mesh_bounding_spheres()
            C = np.einsum("gij,gj->gi", HG[:, :3, :3], c_loc) + HG[:, :3, 3]
            box, half, rad = _shape_bounds(tuple(sh for sh, _ in shapes_with_poses))
            lb = sphere_bound(C[:, None, :], r[:, None], R[None], t[None], half[None], box[None],
                              rad[None])                         # (G, K)
            need = ~(lb >= exact_below)
            d[~need] = lb[~need]
        else:
            need = np.zeros((G, 0), dtype=bool)
        res = coal.DistanceResult()
        tfs: dict[int, coal.Transform3s] = {}
        cgs: dict[int, tuple] = {}
        for i, k in zip(*(ix.tolist() for ix in np.nonzero(need))):
            T = tfs.get(i)
            if T is None:
                T = tfs[i] = coal.Transform3s(HG[i, :3, :3].copy(), HG[i, :3, 3].copy())
            o = cgs.get(k)
            if o is None:
                o = cgs[k] = (shapes_with_poses[k][0].to_coal(),
                              coal.Transform3s(R[k].copy(), t[k].copy()))
            res.clear()
            d[i, k] = coal.distance(geoms[i], T, o[0], o[1], _REQ, res)
        names, links = self._mesh_names
        return MeshDistances(names, links, d)

    def mesh_vertices(self) -> dict[str, list[tuple[int, np.ndarray]]]:
        """Vertices of every collision geometry, per link: ``{link: [(joint id, (M,3) in joint frame)]}``.

        Boxes contribute their 8 corners. Used to verify the conservative approximation.
        """
        out: dict[str, list[tuple[int, np.ndarray]]] = {}
        for go in self.collision_model.geometryObjects:
            g = go.geometry
            if isinstance(g, coal.BVHModelBase):
                V = np.array(g.vertices())
            elif isinstance(g, coal.Box):
                V = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                              for sz in (-1, 1)]) * np.asarray(g.halfSide)
            else:
                continue
            M = go.placement
            Vj = V @ np.asarray(M.rotation).T + np.asarray(M.translation)
            link = self.model.frames[go.parentFrame].name
            out.setdefault(link, []).append((int(go.parentJoint), Vj))
        return out

    def __repr__(self) -> str:
        return (f"RobotModel(name={self.name!r}, nq={self.nq}, joints={list(self.joint_names)}, "
                f"bodies={len(self.collision_bodies)}, source={self.source!r})")


def load_urdf(path: str | os.PathLike, package_dirs: Sequence[str | os.PathLike] = ()
              ) -> tuple[pin.Model, pin.GeometryModel, str]:
    """Load a URDF's kinematic and collision models; :class:`RobotModelError` names the path."""
    p = Path(path)
    src = str(p)
    if not p.is_file():
        raise RobotModelError("URDF file not found", source=src, field="urdf")
    try:
        model = pin.buildModelFromUrdf(src)
    except Exception as exc:  # pinocchio raises ValueError/RuntimeError on malformed files
        raise RobotModelError(f"cannot parse URDF: {exc}", source=src, field="urdf") from exc
    try:
        geom = pin.buildGeomFromUrdf(model, src, pin.COLLISION,
                                     package_dirs=[str(d) for d in package_dirs])
    except Exception as exc:
        raise RobotModelError(f"cannot load collision geometry: {exc}", source=src,
                              field="urdf") from exc
    return model, geom, src

"""The state Π builds a graph in: the NLP with the variables, kinematic chains and collision
bodies it creates on first use, the grasp model and the pair culling of the collision rules."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ftamp.constraints import Body, Const, PoseVar, RobotFrame, TopGrasp, TouchGrasp, TwoFingerGrasp
from ftamp.constraints.push import tool_axis
from ftamp.errors import InputError
from ftamp.geometry.distance import point_box_distance
from ftamp.geometry.shapes import Capsule, Sphere
from ftamp.nlp import Factor, FactoredNLP, Variable, VarType
from ftamp.pntc.domain import Domain, State
from ftamp.pntc.facts import Facts
from ftamp.pntc.options import BuildOptions
from ftamp.pntc.site import Site

__all__ = ["Context", "body_reach_bounds", "reach_bound"]


class Context:
    def __init__(self, domain: Domain, states: Sequence[State], options: BuildOptions,
                 anchored: bool, reference=None):
        self.reference = reference
        self.d = domain
        self.w = domain.world
        self.states = list(states)
        self.opt = options
        self.anchored = anchored
        self.nlp = FactoredNLP(name="pntc")
        self._vars: dict[str, Variable] = {}
        self._bodies: dict = {}
        self._home_rot: dict[str, np.ndarray] = {}   # robot -> initial gripper rotation
        self._object_contacts: dict = {}

    # -- variables ------------------------------------------------------------------------------
    def qvar(self, r: str, k: int) -> str:
        key = f"{r}_{k}"
        if key not in self._vars:
            ent = self.w.robots[r]
            m = ent.model
            v = Variable(key, m.nq, VarType.ROBOT_CONF, r, k, m.lower, m.upper,
                         init_center=ent.q_init, init_scale=0.5)
            self._vars[key] = self.nlp.add_variable(v)
        return key

    def xvar(self, x: str, k: int) -> str:
        key = f"{x}_{k}"
        if key not in self._vars:
            obj = self.w.objects[x]
            parent = self.states[k].get(f"parent_{x}")
            center, scale = self._pose_init(x, parent, obj)
            v = Variable(key, 6, VarType.OBJECT_POSE, x, k, init_center=center, init_scale=scale,
                         rotvec_slices=((3, 6),), meta={"parent": parent})
            self._vars[key] = self.nlp.add_variable(v)
        return key

    def _pose_init(self, x, parent, obj):
        size = obj.size
        if parent is None or parent == f"{x}_init":
            T = obj.init_pose
            return np.concatenate([T[:3, 3], pin.log3(T[:3, :3])]), np.full(6, 0.05)
        if parent in self.w.robots:
            return (np.concatenate([np.zeros(3), self._held_rotvec(x, parent)]),
                    np.array([0.03, 0.03, 0.03, 0.3, 0.3, 0.3]))
        if self.d.is_push(x, parent):  # next to the stick's axis
            o, a, h, rs = tool_axis(self.w.objects[parent].shape, self.w.objects[parent].shape_offset)
            return (np.concatenate([o + np.array([0.0, 0.0, 0.0]), np.zeros(3)]),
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

    # -- chains ---------------------------------------------------------------------------------
    def chain(self, x: str, k: int, facts: Facts, waypoint: int | None = None, tau_k: int | None = None):
        """World-pose chain of object x at step k (or at a waypoint of phase tau_k with the
        structure of step k), recording the facts it uses; None if undetermined."""
        parent = self.states[k].get(f"parent_{x}")
        if parent is None:
            return None
        facts.note(k, f"parent_{x}", parent)
        pre = self.parent_chain(parent, x, k, facts, waypoint, tau_k)
        if pre is None:
            return None
        return pre + (PoseVar(self.xvar(x, k)),)

    def parent_chain(self, parent: str, x: str, k: int, facts: Facts, waypoint=None, tau_k=None):
        if parent == f"{x}_init":
            return ()
        if parent in self.w.surfaces:
            T = self.w.surfaces[parent].pose
            return (Const(T[:3, :3], T[:3, 3], parent),)
        if parent in self.w.robots:
            ent = self.w.robots[parent]
            key = self.qvar(parent, k) if waypoint is None else self.tau_robot(parent, tau_k, waypoint)
            return (RobotFrame(ent.model, key, ent.gripper_frame),)
        if parent in self.w.objects:
            seen, p = {x}, parent
            while p in self.w.objects:    # a cycle of parents would recurse forever
                if p in seen:
                    raise InputError(f"the parents of {sorted(seen)} form a cycle at step {k}",
                                     field=f"states[{k}].parent_{x}", value=parent)
                seen.add(p)
                p = self.states[k].get(f"parent_{p}")
            return self.chain(parent, k, facts, waypoint, tau_k)
        raise KeyError(parent)

    def tau_robot(self, r: str, k: int, w: int) -> str:
        m = self.w.robots[r].model
        return self.tauvar(r, k, w, m.nq, m.lower, m.upper, self.w.robots[r].q_init)

    # -- bodies ---------------------------------------------------------------------------------
    def robot_bodies(self, r: str, k: int, skip=(), waypoint=None, tau_k=None):
        ent = self.w.robots[r]
        key = self.qvar(r, k) if waypoint is None else self.tau_robot(r, tau_k, waypoint)
        out = []
        for b in ent.model.collision_bodies:
            if b.name in skip:
                continue
            ck = ("robot", r, key, b.name)
            body = self._bodies.get(ck)
            if body is None:  # shared by every factor: the evaluation caches work per body
                body = Body((RobotFrame(ent.model, key, f"collision/{b.name}"),), b.shape, f"{r}/{b.name}")
                self._bodies[ck] = body
            out.append(body)
        return out

    def object_body(self, x: str, k: int, facts: Facts, waypoint=None, tau_k=None):
        ch = self.chain(x, k, facts, waypoint, tau_k)
        if ch is None:
            return None
        sig = ("object", x) + tuple((type(e).__name__, getattr(e, "key", None) or getattr(e, "name", ""),
                                    getattr(e, "frame", "")) for e in ch)
        body = self._bodies.get(sig)
        if body is None:
            off = self.w.objects[x].shape_offset
            if off is not None:
                ch = ch + (Const(off[:3, :3], off[:3, 3], f"{x}/shape"),)
            body = Body(ch, self.w.objects[x].shape, x)
            self._bodies[sig] = body
        return [body]

    def osize(self, x: str) -> np.ndarray:
        """Extents of object x in its own frame (a capsule stick lies along its local x)."""
        obj = self.w.objects[x]
        if isinstance(obj.shape, Capsule) and obj.shape_offset is not None:
            L, r = obj.shape.length, obj.shape.radius
            return np.abs(obj.shape_offset[:3, :3]) @ np.array([2 * r, 2 * r, L + 2 * r])
        return obj.size

    def push_start(self, x: str, k: int, facts: Facts):
        """For X pushed by a stick at step k: (first keyframe of the push, the surface X slides
        on), found by walking back to the resting parent before the push; records the facts
        (parent_X at every step walked); None when undetermined."""
        key = f"parent_{x}"
        tool = self.states[k].get(key)
        j = k
        while j >= 0 and self.states[j].get(key) == tool:
            j -= 1
        if j < 0:
            return None
        p = self.states[j].get(key)
        sup = None if p is None else self.d.push_start_support(x, p)
        if sup is None:
            return None
        for i in range(j + 1, k + 1):
            facts.note(i, key, tool)
        facts.note(j, key, p)
        return j + 1, sup

    def _grasp_model(self, x: str) -> tuple[str, int]:
        """The grasp model of object x and its axis (top: the slide axis; two-finger: the axis
        the fingers close along; touch: -1). The most general allowed model: two-finger grasps
        include top grasps."""
        obj = self.w.objects[x]
        size = self.osize(x)
        g = next((m for m in ("two_finger", "top", "touch") if m in obj.grasps), "top")
        if g == "top":
            return g, 0 if size[0] >= size[1] else 1
        if g == "two_finger":
            return g, int(np.argmin(size))
        return g, -1

    def _held_rotvec(self, x: str, robot: str) -> np.ndarray:
        """Centre of the random initial rotation of x held by ``robot`` (relative to the
        gripper): a valid orientation of x's grasp model, of the two that differ by a half
        turn of the gripper about its approach axis the one whose gripper, with x at its
        initial world orientation, is nearer the robot's initial gripper orientation. Between
        the two (the old centre, 90° from both for blocks grasped across x) random starts
        chose a side by chance, and the wrong side can be a local minimum: the 6-block tower
        keyframes from 20 starts, median 560 → 228 ms (docs/benchmarks.md §1)."""
        R_rel = pin.exp3(_grasp_rotvec(*self._grasp_model(x)))
        flip = np.diag([-1.0, -1.0, 1.0]) @ R_rel        # the gripper turned by π about its z
        R_home = self._home_rot.get(robot)
        if R_home is None:
            ent = self.w.robots[robot]
            R_home = self._home_rot[robot] = ent.model.frame_pose(ent.q_init, ent.gripper_frame).rotation
        R_obj = self.w.objects[x].init_pose[:3, :3]
        # gripper orientation in the world for each candidate: R_obj · R_relᵀ
        best = max((R_rel, flip), key=lambda R: float(np.trace(R_home.T @ R_obj @ R.T)))
        return pin.log3(best)

    def grasp_factor(self, x: str, k: int) -> Factor:
        obj = self.w.objects[x]
        key = self.xvar(x, k)
        size = self.osize(x)
        g, axis = self._grasp_model(x)
        name = f"Grasp({key})"
        if g == "top":
            return TopGrasp(key, size, axis=axis, entity=x, name=name)
        if g == "two_finger":
            return TwoFingerGrasp(key, size, axis=axis, entity=x, name=name)
        radius = obj.shape.radius if isinstance(obj.shape, Sphere) else None
        return TouchGrasp(key, size, entity=x, name=name, radius=radius)

    def _body_reach(self, r: str, bodies) -> np.ndarray | None:
        """Reach bound per given body of robot r (None for mobile robots: no fixed base)."""
        ent = self.w.robots[r]
        if ent.mobile:
            return None
        full = body_reach_bounds(ent.model)
        idx = {b.name: i for i, b in enumerate(ent.model.collision_bodies)}
        return np.array([full[idx[b.name.split("/", 1)[1]]] for b in bodies])

    def reachable_pairs(self, r: str, bodies, static, margin: float):
        """Robot-body × static-body pairs that can come within the margin (others are
        provably apart in every configuration)."""
        reach = self._body_reach(r, bodies)
        if reach is None:
            return None
        base = _base_origin(self.w.robots[r].model)
        pairs = []
        for j, sb in enumerate(static):
            e = self.w.entity(sb.name)
            d = _point_box_distance(base, e.pose, e.shape.size) if hasattr(e.shape, "size") else 0.0
            for i in range(len(bodies)):
                if d <= reach[i] + margin:
                    pairs.append((i, j))
        return pairs

    def robot_robot_pairs(self, r: str, r2: str, ba, bb, margin: float):
        ra, rb = self._body_reach(r, ba), self._body_reach(r2, bb)
        if ra is None or rb is None:
            return None
        d = float(np.linalg.norm(_base_origin(self.w.robots[r].model) - _base_origin(self.w.robots[r2].model)))
        return [(i, j) for i in range(len(ba)) for j in range(len(bb)) if ra[i] + rb[j] + margin >= d]

    def out_of_reach(self, r: str, x: str, k: int) -> bool:
        """During a phase, object x rests (its pose is keyframe k's); with reference values
        (the solved keyframes) skip robot r's waypoint collisions with it when no body of r can
        come near: |object − base| > reach bound of r + object radius + margin + 5 cm."""
        ref = self.reference
        if ref is None or self.w.robots[r].mobile:
            return False
        pos = self._world_position(x, k)
        if pos is None:
            return False
        ent = self.w.robots[r]
        from ftamp.geometry.shapes import bounding_radius

        base = ent.model.base_pose.translation if hasattr(ent.model.base_pose, "translation") \
            else np.asarray(ent.model.base_pose)[:3, 3]
        return float(np.linalg.norm(pos - base)) > reach_bound(ent.model) + bounding_radius(
            self.w.objects[x].shape) + self.w.margin + 0.05

    def _world_position(self, x: str, k: int):
        from ftamp.constraints.chain import evaluate_chain
        from ftamp.nlp.factor import EvalContext

        ch = self.chain(x, k, Facts())
        if ch is None:
            return None
        try:
            vals = {e.key: np.asarray(self.reference[e.key]) for e in ch if hasattr(e, "key")}
        except KeyError:
            return None
        return evaluate_chain(ch, vals, False, EvalContext()).p

    def contacts(self, x: str, k: int, waypoint: int | None, facts: Facts) -> set | None:
        """Entities object x may touch here: its parent (its support, or the robot holding it)
        and, at a switch, its parent before (at keyframe k, the parent at k−1) — or, inside a
        phase, the parent it just left (first waypoints) or is about to get (last waypoints).
        Records the facts this depends on; None when a needed fact is missing."""
        key = f"parent_{x}"

        def ent(p):
            return self.w.objects[x].init_support if p == f"{x}_init" else p

        p = self.states[k].get(key)
        if p is None:
            return None

        def fact_at(j):
            """parent of x at step j; None if the rule cannot be decided (unknown fact)."""
            if j < 0 or j >= len(self.states):
                # before the initial state / after the last one: known only in a full G, and
                # the factor then depends on being at the start: it is anchored
                if not self.anchored:
                    return None
                facts.anchored = True
                return ""
            return self.states[j].get(key)

        out = {ent(p)}
        needs = []
        if waypoint is None:
            needs.append(k - 1)
        else:
            c, W = self.opt.contact_waypoints, self.opt.waypoints_of(k + 1)
            if waypoint < c:
                needs.append(k - 1)
            if waypoint > W - 1 - c:   # the last c waypoints, as the first c above
                needs.append(k + 1)
        if self.d.is_push(x, p):
            # pushed: X also touches the surface it slides on, and inside a phase the support
            # it is about to get
            ps = self.push_start(x, k, facts)
            if ps is None:
                return None
            out.add(ps[1])
            if waypoint is not None and k + 1 not in needs:
                needs.append(k + 1)
        for j in needs:
            q = fact_at(j)
            if q is None:
                return None  # M's first/last step: the contact exception is undecidable
            if q:
                facts.note(j, key, q)
                out.add(ent(q))
        for e in list(out):  # resting on a target area flush with a table touches the table too
            out |= self._flush_with(e)
        return out

    def object_contacts(self, site: Site, x: str):
        """(body, contacts, facts) of object x at ``site`` — its collision body, the entities it
        may touch there (:meth:`contacts`) and the facts both read — or None when either is
        undetermined. Computed once per site: every collision clause of that site reads it."""
        key = (site, x)
        if key not in self._object_contacts:
            facts = Facts()
            ob = self.object_body(x, site.k, facts, site.waypoint, site.tau_k)
            c = None if ob is None else self.contacts(x, site.k, site.waypoint, facts)
            self._object_contacts[key] = None if c is None else (ob, c, facts)
        return self._object_contacts[key]

    def _flush_with(self, name) -> set:
        """Surfaces whose top face is coplanar (within 1 mm) with surface ``name``'s and whose
        footprints overlap — e.g. a target area embedded in a table; empty for non-surfaces."""
        cache = self.__dict__.setdefault("_flush_cache", {})
        if name in cache:
            return cache[name]
        out = set()
        srf = self.w.surfaces.get(name)
        if srf is not None:
            def top_box(sf):
                half = np.abs(sf.pose[:3, :3]) @ (np.asarray(sf.shape.size, float) / 2)
                c = sf.pose[:3, 3]
                return c[:2] - half[:2], c[:2] + half[:2], c[2] + half[2]
            lo, hi, z = top_box(srf)
            for n2, s2 in self.w.surfaces.items():
                if n2 == name:
                    continue
                lo2, hi2, z2 = top_box(s2)
                if abs(z2 - z) <= 1e-3 and np.all(lo < hi2) and np.all(lo2 < hi):
                    out.add(n2)
        cache[name] = out
        return out

    def static_bodies(self, exclude=()):
        out = []
        for n, srf in self.w.surfaces.items():
            if n not in exclude:
                out.append(Body((Const(srf.pose[:3, :3], srf.pose[:3, 3], n),), srf.shape, n))
        for n, ob in self.w.obstacles.items():
            if n not in exclude:
                out.append(Body((Const(ob.pose[:3, :3], ob.pose[:3, 3], n),), ob.shape, n))
        return out


#: rotation vectors of a held object relative to the gripper, one per grasp model and axis,
#: each satisfying its model's orientation rows: the object axis the fingers close along on
#: gripper +y, for top grasps and two-finger grasps across x or y the object's z up (against
#: gripper z), across z the object's y against gripper z (a side grasp)
_HELD_ROTVEC = {
    ("top", 0): np.array([np.pi, 0.0, 0.0]),                      # fingers along object y
    ("top", 1): np.pi / np.sqrt(2.0) * np.array([1.0, 1.0, 0.0]),  # fingers along object x
    ("two_finger", 0): np.pi / np.sqrt(2.0) * np.array([1.0, 1.0, 0.0]),
    ("two_finger", 1): np.array([np.pi, 0.0, 0.0]),
    ("two_finger", 2): np.array([np.pi / 2, 0.0, 0.0]),
}


def _grasp_rotvec(model: str, axis: int) -> np.ndarray:
    """Initial rotation of a held object relative to the gripper (the centre of its random
    initialisation): a valid orientation of its grasp model, so that a random start begins near
    one of the model's grasps rather than between two of them (touch grasps: the object upright
    under the gripper)."""
    return _HELD_ROTVEC.get((model, axis), np.array([np.pi, 0.0, 0.0])).copy()


def body_reach_bounds(model) -> np.ndarray:
    """For each collision body of a fixed-base robot, an upper bound of the distance from the
    base origin to any point of the body, valid for every configuration: the offsets of the
    joints on its chain (triangle inequality) plus its frame offset and bounding radius."""
    cached = getattr(model, "_body_reach", None)
    if cached is not None:
        return cached
    from ftamp.geometry.shapes import bounding_radius

    pm = model.model
    base = _base_origin(model)
    out = []
    for b, fid in zip(model.collision_bodies, model._body_frame_ids):
        fr = pm.frames[fid]
        j = fr.parentJoint
        if j == 0:  # a body on the fixed base: its placement already contains the base pose
            out.append(float(np.linalg.norm(fr.placement.translation - base)) + bounding_radius(b.shape))
            continue
        total = float(np.linalg.norm(fr.placement.translation)) + bounding_radius(b.shape)
        while j > 0:
            t = pm.jointPlacements[j].translation
            total += float(np.linalg.norm(t - base)) if pm.parents[j] == 0 else float(np.linalg.norm(t))
            j = pm.parents[j]
        out.append(total)
    model._body_reach = np.array(out)
    return model._body_reach


def _base_origin(model) -> np.ndarray:
    bp = model.base_pose
    return np.asarray(bp.translation if hasattr(bp, "translation") else np.asarray(bp)[:3, 3], float)


def _point_box_distance(p: np.ndarray, T: np.ndarray, size) -> float:
    return float(point_box_distance(T[:3, :3].T @ (p - T[:3, 3]), np.asarray(size, float) / 2))


def reach_bound(model) -> float:
    """An upper bound of how far any collision body of a fixed-base robot reaches from its base:
    the sum of the joint placements' offsets along the tree plus the largest body extent."""
    cached = getattr(model, "_reach_bound", None)
    if cached is not None:
        return cached
    from ftamp.geometry.shapes import bounding_radius

    pm = model.model
    total = sum(float(np.linalg.norm(pm.jointPlacements[j].translation)) for j in range(1, pm.njoints))
    ext = 0.0
    for b, fid in zip(model.collision_bodies, model._body_frame_ids):
        ext = max(ext, float(np.linalg.norm(pm.frames[fid].placement.translation)) + bounding_radius(b.shape))
    model._reach_bound = total + ext
    return model._reach_bound

"""Π and the factored NLP of a state sequence: G(<s_0..s_K>) and M(<p_0..p_L>).

Π is a list of declarative rules. A rule looks at one partial state ``p`` (step k) or a pair
``(p, p̃)`` (steps k, k+1) and, if the facts it needs are present, emits a factor on the
variables of those steps. Every factor remembers the facts that generated it
(:class:`FactorOrigin`), so any subgraph traces back to the sequence of partial states that
induces it — the conflicts of the Factored-NLP Planner are such sequences.

Rules (thesis, "Example domain"):

=====================  ==========================================  ============================
rule                   partial state(s)                            factor
=====================  ==========================================  ============================
``ref_init``           parent_X = X_init                           Ref(x_k) to X's initial pose
``ref_robot``          the initial state (k = 0 only, *anchored*)  Ref(q_0) to the robot's start
``equal``              parent_X = P, parent_X' = P                 Equal(x_k, x_{k+1})
``kin``                parent_X = P, parent_X' = P' ≠ P (+ the     Kin(chain_P(k+1) ⊕ x_k =
                       parents of P, P' at k+1 when they are       chain_P'(k+1) ⊕ x_{k+1})
                       objects)
``grasp``              parent_X = R (a robot)                      Grasp(x_k)
``pose``               parent_X = S (a surface or a block)         Pose(x_k): stable on S
``push_contact``       parent_X = S (a stick pushing X)            PushContact(x_k): X touches S
``push_support``       parent_X = S at k, …, the resting parent P   WorldPlaceOn(chain_S(k) ⊕ x_k
                       at the push's start j < k                    on P's top face)
``push_direction``     parent_X = P at j, S at j+1..k, T at k+1     PushDirection: X moved along
                                                                   the contact normal (no pull)
``collision``          the parents along both entities' chains     Collision(A_k, B_k)
``self_collision``     — (every step)                              SelfCollision(q_k)
trajectories           — / parents at k (phase k+1)                Boundary, Smoothness,
                                                                   Collision at waypoints
=====================  ==========================================  ============================

Variables: ``{R}_{k}`` (robot configuration), ``{X}_{k}`` (pose of object X relative to its
parent at step k; absolute when the parent is ``X_init``), ``tau_{E}_{k}`` (waypoints of entity E
in the phase that ends at keyframe k).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import replace

import numpy as np
import pinocchio as pin

from ftamp.constraints import (Body, Boundary, Collision, Const, Kin, PartialEqual, PlaceOn, PoseVar, RobotFrame,
                               Smoothness, TopGrasp, TouchGrasp, TwoFingerGrasp, ZeroVelocity)
from ftamp.constraints.push import PushContact, PushDirection, WorldPlaceOn, tool_axis
from ftamp.geometry.distance import point_box_distance
from ftamp.geometry.shapes import Capsule, Sphere
from ftamp.geometry.shapes import Box
from ftamp.nlp import Equal, Factor, FactoredNLP, Ref, Variable, VarType
from ftamp.errors import InputError
from ftamp.pntc.domain import Domain, State
from ftamp.pntc.facts import Facts
from ftamp.pntc.graph import (STUTTER_SAFE_RULES, PNTCGraph, _last_step, merge_stutter, stutter_invariant,
                              trace_back)
from ftamp.pntc.options import BuildOptions
from ftamp.pntc.provenance import Binding, Provenance, Trace

#: collision margin between objects resting on each other (negative: touching is allowed)
RESTING_MARGIN = -1e-3

__all__ = ["BuildOptions", "Binding", "FactorOrigin", "PNTCGraph", "Provenance", "Trace", "build_graph",
           "build_partial_graph", "trace_back", "merge_stutter", "stutter_invariant", "STUTTER_SAFE_RULES",
           "object_world_poses", "reach_bound", "body_reach_bounds"]


#: the former name of :class:`~ftamp.pntc.provenance.Provenance`
FactorOrigin = Provenance


# ------------------------------------------------------------------------------------------
class _Builder:
    def __init__(self, domain: Domain, states: Sequence[State], options: BuildOptions,
                 anchored: bool, reference=None):
        self.reference = reference
        self.d = domain
        self.w = domain.world
        self.states = list(states)
        self.opt = options
        self.anchored = anchored
        self.nlp = FactoredNLP(name="pntc")
        self.bindings: dict[Factor, Binding] = {}
        self._vars: dict[str, Variable] = {}
        self._bodies: dict = {}
        self._home_rot: dict[str, np.ndarray] = {}   # robot -> initial gripper rotation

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

    def add(self, f: Factor, rule: str, step: int, facts: Facts) -> None:
        self.nlp.add_factor(f)
        self.bindings[f] = Binding(f, Provenance(rule, step, facts.frozen(), facts.anchored))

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

    def push_rules(self, x: str, k: int, tool: str) -> None:
        """Π while parent_X = tool: contact with the stick, and on the surface it slides on."""
        obj, st = self.w.objects[x], self.w.objects[tool]
        self.add(PushContact(self.xvar(x, k), st.shape, st.shape_offset, obj.shape, entity=x, tool=tool,
                             name=f"PushContact({x}_{k},{tool})"), "push_contact", k,
                 Facts({k: {f"parent_{x}": tool}}))
        facts = Facts()
        ps = self.push_start(x, k, facts)
        ch = self.chain(x, k, facts)
        if ps is None or ch is None:
            return
        self.add(self._sliding(x, ch, ps[1], f"WorldPose({x}_{k} on {ps[1]})"), "push_support", k, facts)

    def _sliding(self, x: str, chain, support: str, name: str) -> WorldPlaceOn:
        """X (world chain ``chain``) rests on the surface it slides on: upright unless a ball."""
        sup = self.w.surfaces[support]
        return WorldPlaceOn(chain, self.osize(x)[2] / 2, sup.pose, sup.shape.size,
                            upright=self.w.objects[x].kind != "ball", entity=x, support=support,
                            name=name)

    def push_direction_rule(self, x: str, k: int, tool: str) -> None:
        """At push_end (parent_X = tool at k, a surface at k+1): the stick pushed, never pulled."""
        facts = Facts({k + 1: {f"parent_{x}": self.states[k + 1][f"parent_{x}"]}})
        ps = self.push_start(x, k, facts)
        if ps is None:
            return
        ks = ps[0]
        tchain = self.chain(tool, ks, facts)
        end = self.chain(x, k + 1, facts)
        if tchain is None or end is None:
            return
        st = self.w.objects[tool]
        self.add(PushDirection(tchain, self.xvar(x, ks), end, tool_axis(st.shape, st.shape_offset),
                               entity=x, tool=tool, name=f"PushDirection({x}_{ks}->{x}_{k + 1},{tool})"),
                 "push_direction", k + 1, facts)

    # -- rules ----------------------------------------------------------------------------------
    def single_state_rules(self, k: int) -> None:
        s = self.states[k]
        w = self.w
        if k == 0 and self.anchored:
            for r, ent in w.robots.items():
                self.add(Ref(self.qvar(r, 0), ent.q_init, name=f"Ref({r}_0)"), "ref_robot", 0,
                         Facts(anchored=True))
        for x, obj in w.objects.items():
            p = s.get(f"parent_{x}")
            if p is None:
                continue
            facts = Facts({k: {f"parent_{x}": p}})
            if p == f"{x}_init":
                T = obj.init_pose
                self.add(Ref(self.xvar(x, k), np.concatenate([T[:3, 3], pin.log3(T[:3, :3])]),
                             name=f"Ref({x}_{k})"), "ref_init", k, facts)
            elif p in w.robots:
                self.add(self._grasp(x, k), "grasp", k, facts)
            elif self.d.is_push(x, p):
                self.push_rules(x, k, p)
            else:
                sup = w.support_shape(p)
                self.add(PlaceOn(self.xvar(x, k), self.osize(x), sup.size, entity=x, support=p,
                                 name=f"Pose({x}_{k} on {p})"), "pose", k, facts)
        self.collision_rules(k)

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

    def _grasp(self, x: str, k: int) -> Factor:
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

    def collision_rules(self, k: int, waypoint: int | None = None, tau_k: int | None = None) -> None:
        """Collision factors among robots, objects and the static world at step k (or at a
        waypoint of phase tau_k, with the discrete structure of step k)."""
        w, m = self.w, self.w.margin
        if waypoint is not None:
            m = max(m, self.opt.trajectory_margin)
        rule = "collision" if waypoint is None else "traj_collision"
        robots, objects = list(w.robots), list(w.objects)
        tag = f"{k}" if waypoint is None else f"tau{tau_k}[{waypoint}]"
        for r in robots:
            ent = w.robots[r]
            if self.opt.self_collision:
                bodies = self.robot_bodies(r, k, waypoint=waypoint, tau_k=tau_k)
                self.add(Collision(bodies, bodies, self.opt.self_collision_margin,
                                   pairs=ent.model.self_collision_pairs,
                                   entities=(r, r), name=f"SelfCollision({r}@{tag})"),
                         "self_" + rule, k, Facts())
            static = self._static_bodies()
            if static:
                bodies = self.robot_bodies(r, k, skip=ent.mount_bodies, waypoint=waypoint, tau_k=tau_k)
                pairs = self._reachable_pairs(r, bodies, static, m)  # None: no bound, all pairs
                if pairs is None or pairs:
                    self.add(Collision(bodies, static, m, pairs=pairs, entities=(r, "static"),
                                       name=f"Collision({r},static@{tag})"), rule, k, Facts())
        for i, r in enumerate(robots):
            for r2 in robots[i + 1:]:
                ba = self.robot_bodies(r, k, waypoint=waypoint, tau_k=tau_k)
                bb = self.robot_bodies(r2, k, waypoint=waypoint, tau_k=tau_k)
                pairs = self._robot_robot_pairs(r, r2, ba, bb, m)
                if pairs is None or pairs:
                    self.add(Collision(ba, bb, m, pairs=pairs, entities=(r, r2),
                                       name=f"Collision({r},{r2}@{tag})"), rule, k, Facts())
        contacts = {}
        for x in objects:
            facts = Facts()
            ob = self.object_body(x, k, facts, waypoint, tau_k)
            if ob is None:
                continue
            c = self._contacts(x, k, waypoint, facts)
            if c is None:
                continue
            contacts[x] = (c, facts)
            px = self.states[k].get(f"parent_{x}")
            moving = waypoint is None or px in w.robots or self.d.is_push(x, px)
            for r in robots:
                if waypoint is not None and not moving and self._out_of_reach(r, x, k):
                    continue
                skip = w.robots[r].hand_bodies if r in c else ()
                self.add(Collision(self.robot_bodies(r, k, skip=skip, waypoint=waypoint, tau_k=tau_k), ob,
                                   m, entities=(r, x), name=f"Collision({r},{x}@{tag})"),
                         rule, k, facts.copy())
            static = self._static_bodies(exclude=c) if moving else None
            if static:
                self.add(Collision(ob, static, m, entities=(x, "static"),
                                   name=f"Collision({x},static@{tag})"), rule, k, facts.copy())
        for i, x in enumerate(objects):
            for y in objects[i + 1:]:
                if x not in contacts or y not in contacts:
                    continue
                (cx, fx), (cy, fy) = contacts[x], contacts[y]
                px, py = self.states[k][f"parent_{x}"], self.states[k][f"parent_{y}"]
                if (waypoint is not None and px not in w.robots and py not in w.robots
                        and not self.d.is_push(x, px) and not self.d.is_push(y, py)):
                    continue  # neither moves during this phase: checked at the keyframes
                resting = px == y or py == x
                if not resting and (y in cx or x in cy):
                    continue  # touching at this switch (one was just taken off the other)
                facts = fx.merged(fy)
                bx = self.object_body(x, k, Facts(), waypoint, tau_k)
                by = self.object_body(y, k, Facts(), waypoint, tau_k)
                # an object resting on another touches it: its Pose factor puts it at distance 0, so
                # a margin-0 row would be active exactly there (a degenerate active set that slows
                # the solver to a crawl); allow 1 mm of overlap instead (the validator allows 2 mm)
                self.add(Collision(bx, by, RESTING_MARGIN if resting else m, entities=(x, y),
                                   name=f"Collision({x},{y}@{tag})"), rule, k, facts)

    def _body_reach(self, r: str, bodies) -> np.ndarray | None:
        """Reach bound per given body of robot r (None for mobile robots: no fixed base)."""
        ent = self.w.robots[r]
        if ent.mobile:
            return None
        full = body_reach_bounds(ent.model)
        idx = {b.name: i for i, b in enumerate(ent.model.collision_bodies)}
        return np.array([full[idx[b.name.split("/", 1)[1]]] for b in bodies])

    def _reachable_pairs(self, r: str, bodies, static, margin: float):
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

    def _robot_robot_pairs(self, r: str, r2: str, ba, bb, margin: float):
        ra, rb = self._body_reach(r, ba), self._body_reach(r2, bb)
        if ra is None or rb is None:
            return None
        d = float(np.linalg.norm(_base_origin(self.w.robots[r].model) - _base_origin(self.w.robots[r2].model)))
        return [(i, j) for i in range(len(ba)) for j in range(len(bb)) if ra[i] + rb[j] + margin >= d]

    def _out_of_reach(self, r: str, x: str, k: int) -> bool:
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

    def _contacts(self, x: str, k: int, waypoint: int | None, facts: Facts) -> set | None:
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

    def _static_bodies(self, exclude=()):
        out = []
        for n, srf in self.w.surfaces.items():
            if n not in exclude:
                out.append(Body((Const(srf.pose[:3, :3], srf.pose[:3, 3], n),), srf.shape, n))
        for n, ob in self.w.obstacles.items():
            if n not in exclude:
                out.append(Body((Const(ob.pose[:3, :3], ob.pose[:3, 3], n),), ob.shape, n))
        return out

    def pair_rules(self, k: int) -> None:
        s, s2 = self.states[k], self.states[k + 1]
        # a parked mobile base stays where it is
        for r in self.d.options.moving_bases:
            key = f"base_{r}"
            if s.get(key) == "parked" and s2.get(key) == "parked":
                n = self.w.robots[r].model.nq
                self.add(PartialEqual(self.qvar(r, k), self.qvar(r, k + 1), n, [0, 1, 2], tag="base",
                                      name=f"BaseFixed({r}_{k},{r}_{k+1})"),
                         "base_fixed", k, Facts({k: {key: "parked"}, k + 1: {key: "parked"}}))
        for x in self.w.objects:
            p, p2 = s.get(f"parent_{x}"), s2.get(f"parent_{x}")
            if p is None or p2 is None:
                continue
            if self.d.is_push(x, p) and p2 != p:
                self.push_direction_rule(x, k, p)
            if p == p2:
                facts = Facts({k: {f"parent_{x}": p}, k + 1: {f"parent_{x}": p2}})
                self.add(Equal(self.xvar(x, k), self.xvar(x, k + 1), 6,
                               name=f"Equal({x}_{k},{x}_{k+1})"), "equal", k, facts)
                continue
            facts = Facts({k: {f"parent_{x}": p}, k + 1: {f"parent_{x}": p2}})
            old = self.parent_chain(p, x, k + 1, facts)
            new = self.parent_chain(p2, x, k + 1, facts)
            if old is None or new is None:
                continue
            variant = self._kin_variant(x, p, p2)
            self.add(Kin(old + (PoseVar(self.xvar(x, k)),), new + (PoseVar(self.xvar(x, k + 1)),),
                         variant=variant, entities=(x, p, p2), name=f"Kin({x}_{k}->{x}_{k+1} {variant})"),
                     "kin", k, facts)

    def _kin_variant(self, x, p, p2) -> str:
        if self.d.is_push(x, p2):
            return "push_start"
        if self.d.is_push(x, p):
            return "push_end"
        R = self.w.robots
        if p2 in R:
            return "handover" if p in R else "pick"
        return "place_on" if p2 in self.w.objects else "place"

    def trajectory_rules(self, k: int) -> None:
        """Phase k+1: from keyframe k to k+1."""
        W = self.opt.waypoints_of(k + 1)
        for r, ent in self.w.robots.items():
            n = ent.model.nq
            taus = [self.tau_robot(r, k + 1, w) for w in range(W)]
            self.add(Boundary(taus[0], self.qvar(r, k), n, end=False, name=f"Boundary({r},{k + 1},start)"),
                     "traj", k, Facts())
            self.add(Boundary(taus[-1], self.qvar(r, k + 1), n, end=True, name=f"Boundary({r},{k + 1},end)"),
                     "traj", k, Facts())
            for w in range(1, W - 1):
                self.add(Smoothness(taus[w - 1], taus[w], taus[w + 1], n, self.opt.smoothness_weight,
                                    name=f"Smoothness({taus[w]})"), "traj", k, Facts())
        if self.opt.object_trajectories:
            for x in self.w.objects:
                p = self.states[k].get(f"parent_{x}")
                if p is None:
                    continue
                for w in range(W):
                    key = self.tauvar(x, k + 1, w, 6, rotvec=True)
                    self.add(ZeroVelocity(key, self.xvar(x, k), 6, name=f"ZeroVelocity({key})"),
                             "traj", k, Facts({k: {f"parent_{x}": p}}))
        for x in self.w.objects:
            if self.d.is_push(x, self.states[k].get(f"parent_{x}")):
                self.push_support_waypoints(x, k)
        if self.opt.trajectory_collisions:
            for wp in range(1, W - 1):
                self.collision_rules(k, waypoint=wp, tau_k=k + 1)

    def push_support_waypoints(self, x: str, k: int) -> None:
        """Phase k+1 of a pushed X: it slides on its support at every inner waypoint (upright, on
        the top face, over it), not only at the keyframes — without this the stick may lift X or
        sink it into the surface it slides on, whose contact with X is allowed for the phase."""
        key = f"parent_{x}"
        base = Facts({k + 1: {key: self.states[k + 1][key]}})  # the phase needs state k+1
        ps = self.push_start(x, k, base)
        if ps is None:
            return
        for w in range(1, self.opt.waypoints_of(k + 1) - 1):
            facts = base.copy()
            ch = self.chain(x, k, facts, waypoint=w, tau_k=k + 1)
            if ch is None:
                return
            self.add(self._sliding(x, ch, ps[1], f"WorldPose({x}@{k + 1}.{w} on {ps[1]})"),
                     "traj_push_support", k, facts)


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


def _build(domain: Domain, states: Sequence[State], options: BuildOptions, anchored: bool,
           reference=None) -> PNTCGraph:
    b = _Builder(domain, states, options, anchored, reference)
    K = len(states) - 1
    for k in range(K + 1):
        b.single_state_rules(k)
    for k in range(K):
        b.pair_rules(k)
    if options.trajectories:
        for k in range(K):
            b.trajectory_rules(k)
    return PNTCGraph(b.nlp, b.bindings, list(states), options, domain)


def build_graph(domain: Domain, plan_or_states, options: BuildOptions | None = None,
                reference=None) -> PNTCGraph:
    """G(<s_0..s_K>) for a plan (operator names) or a state sequence (dicts).

    ``reference``: solved keyframe values; with trajectories, waypoint collisions between a
    fixed-base robot and an object resting out of the robot's reach are not built."""
    options = options or BuildOptions()
    seq = list(plan_or_states)
    states = seq if (seq and isinstance(seq[0], dict)) else domain.state_sequence(seq)
    return _build(domain, states, options, anchored=True, reference=reference)


def build_partial_graph(domain: Domain, partial_states: Sequence[State],
                        options: BuildOptions | None = None) -> PNTCGraph:
    """M(<p_0..p_L>): the factors Π generates from a sequence of partial states (keyframes only
    by default), with only the variables those factors touch."""
    g = _build(domain, list(partial_states), options or BuildOptions(), anchored=False)
    used = {k for f in g.nlp.factors for k in f.keys}
    return replace(g, nlp=g.nlp.induced(used))


def object_world_poses(domain: Domain, states: Sequence[State], values, k: int) -> dict[str, np.ndarray]:
    """World 4×4 of every object at keyframe k: its relative pose composed along that step's
    kinematic tree (the same chains the factors use)."""
    from ftamp.constraints.chain import evaluate_chain
    from ftamp.nlp.factor import EvalContext

    b = _Builder(domain, states, BuildOptions(), anchored=False)
    vals = {kk: np.asarray(v) for kk, v in values.items()}
    out = {}
    for x in domain.world.objects:
        ce = evaluate_chain(b.chain(x, k, Facts()), vals, False, EvalContext())
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = ce.R, ce.p
        out[x] = T
    return out

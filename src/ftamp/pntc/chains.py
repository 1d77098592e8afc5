"""Kinematic chains and collision bodies of a state: the world pose of an object composed along
its parents at one step (surfaces, robot grippers, other objects), the bodies of robots, objects
and the static world built on those chains, and where a push started."""

from __future__ import annotations

from collections.abc import Sequence

from ftamp.constraints import Body, Const, PoseVar, RobotFrame
from ftamp.errors import InputError
from ftamp.pntc.domain import Domain, State
from ftamp.pntc.facts import Facts
from ftamp.pntc.variables import Variables

__all__ = ["Chains"]


class Chains:
    """The chains and bodies of a state sequence. A chain at a waypoint of phase k+1 has the
    structure of keyframe k, with the robots' configurations at that waypoint. Bodies are
    shared by every factor that uses them (the evaluation caches work per body)."""

    def __init__(self, domain: Domain, states: Sequence[State], variables: Variables):
        self.d = domain
        self.w = domain.world
        self.states = states
        self.vars = variables
        self._bodies: dict = {}

    def _configuration(self, r: str, k: int, waypoint: int | None) -> str:
        return self.vars.qvar(r, k) if waypoint is None else self.vars.tau_robot(r, k + 1, waypoint)

    def chain(self, x: str, k: int, facts: Facts, waypoint: int | None = None):
        """World-pose chain of object x at step k (or at a waypoint of phase k+1 with the
        structure of step k), recording the facts it uses; None if undetermined."""
        parent = self.states[k].get(f"parent_{x}")
        if parent is None:
            return None
        facts.note(k, f"parent_{x}", parent)
        pre = self.parent_chain(parent, x, k, facts, waypoint)
        if pre is None:
            return None
        return pre + (PoseVar(self.vars.xvar(x, k)),)

    def parent_chain(self, parent: str, x: str, k: int, facts: Facts, waypoint: int | None = None):
        """The chain of ``parent`` (the frame object x's pose at step k is relative to)."""
        if parent == f"{x}_init":
            return ()
        if parent in self.w.surfaces:
            T = self.w.surfaces[parent].pose
            return (Const(T[:3, :3], T[:3, 3], parent),)
        if parent in self.w.robots:
            return self.gripper_chain(parent, k, facts, waypoint)
        if parent in self.w.objects:
            self._check_acyclic(parent, x, k)
            return self.chain(parent, k, facts, waypoint)
        raise KeyError(parent)

    def root(self, r: str, k: int, facts: Facts | None = None):
        """(chain of the robot's root, the model rooted there) at step k: ``((), model)`` for a
        robot with a fixed or planar base and for a two-ended robot standing where it started;
        after a climb, the chain of the support and the anchor variable (the standing end's
        pose on it) with the model rooted at the standing end. Records the facts; None when
        the (partial) state does not decide it."""
        ent = self.w.robots[r]
        if ent.two_ended is None:
            return (), ent.model
        a = self.d.anchor(r, self.states[k])
        if a is None:
            return None
        support, end = a
        if r in self.d.climb_targets and facts is not None:
            facts.note(k, f"anchor_{r}", support)
            facts.note(k, f"foot_{r}", end)
        if support == f"{r}_init":
            return (), ent.model
        if support in self.w.surfaces:
            T = self.w.surfaces[support].pose
            pre = (Const(T[:3, :3], T[:3, 3], support),)
        else:
            pre = self.chain(support, k, facts if facts is not None else Facts())
            if pre is None:
                return None
        return pre + (PoseVar(self.vars.anchorvar(r, k)),), ent.two_ended.models[end]

    def gripper_chain(self, r: str, k: int, facts: Facts, waypoint: int | None = None):
        """The world-pose chain of robot r's gripper frame at step k (a two-ended robot: its
        free end); None if undetermined."""
        rt = self.root(r, k, facts)
        if rt is None:
            return None
        pre, model = rt
        return pre + (RobotFrame(model, self._configuration(r, k, waypoint), model.gripper_frame),)

    def _check_acyclic(self, parent: str, x: str, k: int) -> None:
        """A cycle of parents would recurse forever: refuse it."""
        seen, p = {x}, parent
        while p in self.w.objects:
            if p in seen:
                raise InputError(f"the parents of {sorted(seen)} form a cycle at step {k}",
                                 field=f"states[{k}].parent_{x}", value=parent)
            seen.add(p)
            p = self.states[k].get(f"parent_{p}")

    def robot_bodies(self, r: str, k: int, skip=(), waypoint: int | None = None,
                     facts: Facts | None = None) -> list[Body] | None:
        """The collision bodies of robot r at step k (or a waypoint), except those in ``skip``,
        on the chain of its root there (:meth:`root`; records its facts in ``facts``); None
        when the root is undetermined (a two-ended robot's anchor in a partial state)."""
        ent = self.w.robots[r]
        key = self._configuration(r, k, waypoint)
        rt = self.root(r, k, facts)
        if rt is None:
            return None
        pre, model = rt
        sig = tuple(getattr(e, "key", None) or getattr(e, "name", "") for e in pre)
        out = []
        for b in model.collision_bodies:
            if b.name in skip:
                continue
            ck = ("robot", r, key, b.name) + ((sig, id(model)) if pre else ())
            body = self._bodies.get(ck)
            if body is None:
                body = Body(pre + (RobotFrame(model, key, f"collision/{b.name}"),), b.shape, f"{r}/{b.name}")
                self._bodies[ck] = body
            out.append(body)
        return out

    def object_body(self, x: str, k: int, facts: Facts, waypoint: int | None = None) -> list[Body] | None:
        """[the collision body of object x] on its chain at step k (or a waypoint), recording
        the facts; None if undetermined."""
        ch = self.chain(x, k, facts, waypoint)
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

    def static_bodies(self, exclude=()) -> list[Body]:
        """The surfaces and obstacles, except those named in ``exclude``."""
        out = []
        for n, ent in list(self.w.surfaces.items()) + list(self.w.obstacles.items()):
            if n in exclude:
                continue
            body = self._bodies.get(("static", n))
            if body is None:
                body = Body((Const(ent.pose[:3, :3], ent.pose[:3, 3], n),), ent.shape, n)
                self._bodies[("static", n)] = body
            out.append(body)
        return out

    def push_start(self, x: str, k: int, facts: Facts) -> tuple[int, str] | None:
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

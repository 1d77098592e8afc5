"""Which collision pairs the collision rules build, and which contacts they allow.

Culling: a pair of bodies that cannot come within the margin in any configuration is not built
— a fixed-base robot's reach bounds against the static world and other fixed robots, and,
during a phase with solved keyframes as reference, an object resting out of a robot's reach.
Contacts: an object may touch its parent (its support, the hand holding it), at a switch its
parent before or after, a surface it is pushed on, and surfaces flush with any of those.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ftamp.constraints.chain import evaluate_chain
from ftamp.geometry.distance import point_box_distance
from ftamp.geometry.shapes import bounding_radius
from ftamp.nlp.factor import EvalContext
from ftamp.pntc.chains import Chains
from ftamp.pntc.domain import Domain, State
from ftamp.pntc.facts import Facts
from ftamp.pntc.options import BuildOptions
from ftamp.pntc.site import Site

__all__ = ["CollisionPairs"]


class CollisionPairs:
    """Pair culling and contact exceptions for the collision rules of one graph.

    ``reference``: solved keyframe values (or None); ``anchored``: the graph is a full
    G(<s_0..s_K>), so "before step 0" and "after step K" are known."""

    def __init__(self, domain: Domain, states: Sequence[State], options: BuildOptions,
                 anchored: bool, reference, chains: Chains):
        self.d = domain
        self.w = domain.world
        self.states = states
        self.opt = options
        self.anchored = anchored
        self.reference = reference
        self.chains = chains
        self._object_contacts: dict = {}
        self._flush: dict[str, set] = {}

    # -- culling ------------------------------------------------------------------------------
    def _body_reach(self, r: str, bodies) -> np.ndarray | None:
        """Reach bound per given body of robot r (None for mobile robots: no fixed base)."""
        ent = self.w.robots[r]
        if ent.mobile or ent.two_ended is not None:   # no fixed base: no bound
            return None
        full = ent.model.body_reach_bounds
        idx = {b.name: i for i, b in enumerate(ent.model.collision_bodies)}
        return np.array([full[idx[b.name.split("/", 1)[1]]] for b in bodies])

    def reachable_pairs(self, r: str, bodies, static, margin: float) -> list | None:
        """Robot-body × static-body pairs that can come within the margin (others are
        provably apart in every configuration); None: no bound, every pair."""
        reach = self._body_reach(r, bodies)
        if reach is None:
            return None
        base = self.w.robots[r].model.base_origin
        pairs = []
        for j, sb in enumerate(static):
            e = self.w.entity(sb.name)
            d = _point_box_distance(base, e.pose, e.shape.size) if hasattr(e.shape, "size") else 0.0
            for i in range(len(bodies)):
                if d <= reach[i] + margin:
                    pairs.append((i, j))
        return pairs

    def robot_robot_pairs(self, r: str, r2: str, ba, bb, margin: float) -> list | None:
        """Body pairs of two robots whose reach bounds overlap; None: no bound, every pair."""
        ra, rb = self._body_reach(r, ba), self._body_reach(r2, bb)
        if ra is None or rb is None:
            return None
        d = float(np.linalg.norm(self.w.robots[r].model.base_origin - self.w.robots[r2].model.base_origin))
        return [(i, j) for i in range(len(ba)) for j in range(len(bb)) if ra[i] + rb[j] + margin >= d]

    def out_of_reach(self, r: str, x: str, k: int) -> bool:
        """During a phase, object x rests (its pose is keyframe k's); with reference values
        (the solved keyframes) skip robot r's waypoint collisions with it when no body of r can
        come near: |object − base| > reach bound of r + object radius + margin + 5 cm."""
        if self.reference is None or self.w.robots[r].mobile or self.w.robots[r].two_ended is not None:
            return False
        pos = self._world_position(x, k)
        if pos is None:
            return False
        model = self.w.robots[r].model
        return float(np.linalg.norm(pos - model.base_origin)) > model.reach_bound + bounding_radius(
            self.w.objects[x].shape) + self.w.margin + 0.05

    def _world_position(self, x: str, k: int) -> np.ndarray | None:
        """Position of object x at keyframe k in the reference values (None if not there)."""
        ch = self.chains.chain(x, k, Facts())
        if ch is None:
            return None
        try:
            vals = {e.key: np.asarray(self.reference[e.key]) for e in ch if hasattr(e, "key")}
        except KeyError:
            return None
        return evaluate_chain(ch, vals, False, EvalContext()).p

    # -- contacts -----------------------------------------------------------------------------
    def object_contacts(self, site: Site, x: str):
        """(body, contacts, facts) of object x at ``site`` — its collision body, the entities it
        may touch there (:meth:`contacts`) and the facts both read — or None when either is
        undetermined. Computed once per site: every collision clause of that site reads it."""
        key = (site, x)
        if key not in self._object_contacts:
            facts = Facts()
            ob = self.chains.object_body(x, site.k, facts, site.waypoint)
            c = None if ob is None else self.contacts(x, site.k, site.waypoint, facts)
            self._object_contacts[key] = None if c is None else (ob, c, facts)
        return self._object_contacts[key]

    def contacts(self, x: str, k: int, waypoint: int | None, facts: Facts) -> set | None:
        """Entities object x may touch here: its parent (its support, or the robot holding it)
        and, at a switch, its parent before (at keyframe k, the parent at k−1) — or, inside a
        phase, the parent it just left (first waypoints) or is about to get (last waypoints).
        Records the facts this depends on; None when a needed fact is missing."""
        key = f"parent_{x}"
        p = self.states[k].get(key)
        if p is None:
            return None
        out = {self._entity(x, p)}
        needs = self._switch_steps(k, waypoint)
        if self.d.is_push(x, p):
            # pushed: X also touches the surface it slides on, and inside a phase the support
            # it is about to get
            ps = self.chains.push_start(x, k, facts)
            if ps is None:
                return None
            out.add(ps[1])
            if waypoint is not None and k + 1 not in needs:
                needs.append(k + 1)
        for j in needs:
            q = self._parent_at(x, j, facts)
            if q is None:
                return None  # M's first/last step: the contact exception is undecidable
            if q:
                facts.note(j, key, q)
                out.add(self._entity(x, q))
        for e in list(out):  # resting on a target area flush with a table touches the table too
            out |= self.flush_with(e)
        return out

    def _entity(self, x: str, p: str) -> str:
        """The entity parent value p of x stands for (``X_init``: X's initial support)."""
        return self.w.objects[x].init_support if p == f"{x}_init" else p

    def _switch_steps(self, k: int, waypoint: int | None) -> list[int]:
        """The steps whose parent of x x may still (or already) touch: at keyframe k the step
        before; at a waypoint of phase k+1, the step before for the first ``contact_waypoints``
        waypoints and the step after for the last ones."""
        if waypoint is None:
            return [k - 1]
        c, W = self.opt.contact_waypoints, self.opt.waypoints_of(k + 1)
        needs = []
        if waypoint < c:
            needs.append(k - 1)
        if waypoint > W - 1 - c:
            needs.append(k + 1)
        return needs

    def _parent_at(self, x: str, j: int, facts: Facts) -> str | None:
        """Parent of x at step j; None if unknown. Before the initial state or after the last
        one it is known (none: ``""``) only in a full G, and the factor then depends on being
        at the start or end of the sequence: it is anchored."""
        if j < 0 or j >= len(self.states):
            if not self.anchored:
                return None
            facts.anchored = True
            return ""
        return self.states[j].get(f"parent_{x}")

    def flush_with(self, name: str) -> set:
        """Surfaces whose top face is coplanar (within 1 mm) with surface ``name``'s and whose
        footprints overlap — e.g. a target area embedded in a table; empty for non-surfaces."""
        if name not in self._flush:
            out = set()
            srf = self.w.surfaces.get(name)
            if srf is not None:
                lo, hi, z = _top_face(srf)
                for n2, s2 in self.w.surfaces.items():
                    if n2 == name:
                        continue
                    lo2, hi2, z2 = _top_face(s2)
                    if abs(z2 - z) <= 1e-3 and np.all(lo < hi2) and np.all(lo2 < hi):
                        out.add(n2)
            self._flush[name] = out
        return self._flush[name]


def _top_face(sf) -> tuple[np.ndarray, np.ndarray, float]:
    """(xy lower corner, xy upper corner, height) of a surface's top face."""
    half = np.abs(sf.pose[:3, :3]) @ (np.asarray(sf.shape.size, float) / 2)
    c = sf.pose[:3, 3]
    return c[:2] - half[:2], c[:2] + half[:2], c[2] + half[2]


def _point_box_distance(p: np.ndarray, T: np.ndarray, size) -> float:
    return float(point_box_distance(T[:3, :3].T @ (p - T[:3, 3]), np.asarray(size, float) / 2))

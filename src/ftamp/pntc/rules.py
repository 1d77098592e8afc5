"""Π as data: the table of PNTC's rules and the order in which Π visits them.

A rule looks at one partial state ``p`` (step k), a pair ``(p, p̃)`` (steps k, k+1), a phase
between two keyframes or one waypoint of a phase, and, if the facts it needs are present, emits
factors on the variables there, each with the facts it read (its provenance). A :class:`Rule`
holds its name, its scope, its clauses (the functions that emit its factors) and the
properties the planners ask about: does it span two steps, is it stutter-safe, a stutter tie, a
collision or trajectory rule, which relaxation deletes it. Adding a rule is one entry of
:data:`RULES`.

Rules (thesis, "Example domain"):

=======================  ========================================  ===========================
rule                     partial state(s)                          factor
=======================  ========================================  ===========================
``ref_robot``            the initial state (k = 0 only, anchored)  Ref(q_0) to the robot's start
``ref_init``             parent_X = X_init                         Ref(x_k) to X's initial pose
``grasp``                parent_X = R (a robot)                    Grasp(x_k)
``push_contact``         parent_X = S (a stick pushing X)          PushContact(x_k): X touches S
``push_support``         parent_X = S at k, …, the resting parent  WorldPlaceOn(chain_S(k) ⊕ x_k
                         P at the push's start j < k               on P's top face)
``pose``                 parent_X = S (a surface or a block)       Pose(x_k): stable on S
``stability``            X resting on S (parent S or X_init), the  Stability: centre of mass
                         stack on X (clear_Y, parent_Y along it),  of X and all on it over S
                         the parents along the chains; only with   (a block, or a surface
                         ``placement: stable``                     under a stack)
``self_collision``       — (every step)                            SelfCollision(q_k)
``collision``            the parents along both entities' chains   Collision(A_k, B_k)
``base_fixed``           base_R = parked at k and k+1              BaseFixed(q_k, q_{k+1})
``push_direction``       parent_X = P at j, S at j+1..k, T at k+1  PushDirection: X moved along
                                                                   the contact normal (no pull)
``equal``                parent_X = P, parent_X' = P               Equal(x_k, x_{k+1})
``kin``                  parent_X = P, parent_X' = P' ≠ P (+ the   Kin(chain_P(k+1) ⊕ x_k =
                         parents of P, P' at k+1 when objects)     chain_P'(k+1) ⊕ x_{k+1})
``anchor_pose``          anchor_R = S, foot_R = E (S ≠ R_init)     Stand(a_k): E flat on S
``anchor_equal``         anchor_R, foot_R unchanged (≠ R_init)     Equal(a_k, a_{k+1})
``climb``                anchor_R, foot_R = P, E → S, E' (+ the    Kin(chain_P ⊕ FK_E(q_{k+1})[E']
                         parents of P, S at k+1 when blocks)       = chain_S(k+1) ⊕ a_{k+1})
``traj``                 — / parents at k (phase k+1)              Boundary, Smoothness,
                                                                   ZeroVelocity
``traj_push_support``    as push_support, at k (phase k+1)         WorldPlaceOn at waypoints
``self_traj_collision``  — (every inner waypoint)                  SelfCollision(τ_w)
``traj_collision``       the parents at k (phase k+1)              Collision at waypoints
=======================  ========================================  ===========================

Order. Π visits the sites in order — every keyframe (scope ``state``), every pair of
consecutive keyframes (``pair``), then with trajectories each phase (``phase``) followed by its
inner waypoints (``waypoint``). At a site it runs the stages of that scope in order
(:data:`STAGES`: e.g. each robot, then each object, then each pair of robots); for each item of
a stage, the clauses of that stage in the order of :data:`RULES`. So the factors of one object
at one step stay together, and the emitted graph does not depend on how the rules are grouped.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

from ftamp.nlp import Factor
from ftamp.pntc import collision_rules as collisions
from ftamp.pntc import keyframe_rules as keyframe
from ftamp.pntc import push_rules as push
from ftamp.pntc import trajectory_rules as trajectory
from ftamp.pntc.context import Context
from ftamp.pntc.facts import Facts
from ftamp.pntc.site import Site

__all__ = ["Rule", "Clause", "Stage", "RULES", "RULES_BY_NAME", "STAGES", "SCOPES",
           "STUTTER_SAFE_RULES", "STUTTER_TIES", "TWO_STEP_RULES", "COLLISION_RULES",
           "TRAJECTORY_RULES", "rule_types", "sites", "emissions"]

#: the scopes of the rules, in the order Π visits their sites
SCOPES = ("state", "pair", "phase", "waypoint")

Emit = Callable[[Context, Site, object], Iterable[tuple[Factor, Facts]]]


@dataclass(frozen=True)
class Clause:
    """One way a rule emits factors: ``emit(ctx, site, item)`` for every item of ``stage``."""

    stage: str
    emit: Emit


@dataclass(frozen=True)
class Rule:
    """A rule of Π and the properties the planners ask about.

    ``two_steps``: its factors read the variables of steps ``step`` and ``step + 1`` (the last
    step of its span is ``step + 1``). ``stutter_safe``: holding a partial state for several
    steps keeps its factors' infeasibility (:func:`~ftamp.pntc.graph.stutter_invariant`).
    ``stutter_tie``: a transitive equality across two steps, satisfied when the second copies
    the first (:func:`~ftamp.pntc.graph.merge_stutter` may merge steps it ties).
    ``collision``, ``trajectory``: deleted by the no-collision / no-trajectory relaxations;
    ``time_consistency``: by the no-time relaxation. ``switch``: a mode switch from ``step`` to
    ``step + 1``, part of the Pose bound of keyframe ``step + 1``. ``step_offset``: its factors
    are recorded at the site's step plus this (a push's direction at the step the push ends).
    ``ftypes``: the factor types it emits (what :func:`~ftamp.pntc.relax.relax` filters)."""

    name: str
    scope: str
    clauses: tuple[Clause, ...]
    ftypes: tuple[str, ...]
    doc: str = ""
    two_steps: bool = False
    stutter_safe: bool = False
    stutter_tie: bool = False
    collision: bool = False
    trajectory: bool = False
    time_consistency: bool = False
    switch: bool = False
    step_offset: int = 0

    @property
    def removed_by(self) -> frozenset[str]:
        """The relaxations (:class:`~ftamp.pntc.relax.Relaxation` fields) that delete every
        factor of this rule (``no_robot`` deletes factors by their variables, not by rule)."""
        return frozenset(flag for flag, on in (("no_collision", self.collision),
                                               ("no_time", self.time_consistency),
                                               ("no_trajectory", self.trajectory)) if on)


def _clauses(*pairs) -> tuple[Clause, ...]:
    return tuple(Clause(stage, emit) for stage, emit in pairs)


_KEYFRAME = dict(stutter_safe=True)

#: Π: every rule, in the order its clauses run within a stage
RULES: tuple[Rule, ...] = (
    Rule("ref_robot", "state", _clauses(("start", keyframe.ref_robot)), ("Ref",),
         "the robots' initial configurations (step 0 of a full sequence: anchored)", **_KEYFRAME),
    Rule("ref_init", "state", _clauses(("parent", keyframe.ref_init)), ("Ref",),
         "parent_X = X_init: X at its initial pose", **_KEYFRAME),
    Rule("grasp", "state", _clauses(("parent", keyframe.grasp)), ("Grasp",),
         "parent_X = R: X held in a grasp of its model", **_KEYFRAME),
    Rule("push_contact", "state", _clauses(("parent", push.push_contact)), ("PushContact",),
         "parent_X = S (a stick): X touches it", **_KEYFRAME),
    Rule("push_support", "state", _clauses(("parent", push.push_support)), ("WorldPose",),
         "parent_X = S: X on the surface it rested on before the push", **_KEYFRAME),
    Rule("pose", "state", _clauses(("parent", keyframe.pose)), ("Pose",),
         "parent_X = S (a surface or block): X stable on it", **_KEYFRAME),
    Rule("stability", "state", _clauses(("parent", keyframe.stability)), ("Stability",),
         "placement: stable: the centre of mass of X and all on it over its support's face",
         **_KEYFRAME),
    Rule("anchor_pose", "state", _clauses(("anchor", keyframe.anchor_pose)), ("Pose",),
         "anchor_R = S: R's standing end flat on S's top face", **_KEYFRAME),
    Rule("self_collision", "state", _clauses(("robot", collisions.self_collision)), ("Collision",),
         "each robot with itself", collision=True, **_KEYFRAME),
    Rule("collision", "state", _clauses(*collisions.CLAUSES), ("Collision",),
         "robots, objects and the static world at a keyframe", collision=True, **_KEYFRAME),
    Rule("base_fixed", "pair", _clauses(("base", keyframe.base_fixed)), ("PartialEqual",),
         "a mobile base parked at k and k+1 stays", two_steps=True, stutter_tie=True, **_KEYFRAME),
    Rule("push_direction", "pair", _clauses(("parent", push.push_direction)), ("PushDirection",),
         "at push_end: X pushed along the contact normal, never pulled", step_offset=1, **_KEYFRAME),
    Rule("equal", "pair", _clauses(("parent", keyframe.equal)), ("Equal",),
         "parent_X unchanged: X keeps its relative pose", two_steps=True, stutter_tie=True,
         time_consistency=True, **_KEYFRAME),
    Rule("kin", "pair", _clauses(("parent", keyframe.kin)), ("Kin",),
         "parent_X switches: X's world pose is continuous", two_steps=True, switch=True, **_KEYFRAME),
    Rule("anchor_equal", "pair", _clauses(("anchor", keyframe.anchor_equal)), ("Equal",),
         "anchor_R unchanged: the standing end keeps its pose on its support", two_steps=True,
         stutter_tie=True, time_consistency=True, **_KEYFRAME),
    Rule("climb", "pair", _clauses(("anchor", keyframe.climb)), ("Kin",),
         "anchor_R switches: the chain closes at the climb", two_steps=True, switch=True,
         **_KEYFRAME),
    Rule("traj", "phase", _clauses(("robot", trajectory.robot_motion), ("object", trajectory.object_rest)),
         ("Boundary", "Smoothness", "ZeroVelocity"),
         "waypoints from keyframe to keyframe, smooth; objects at rest", trajectory=True),
    Rule("traj_push_support", "phase", _clauses(("pushed", push.push_support_waypoints)), ("WorldPose",),
         "a pushed X on its support at every inner waypoint", trajectory=True),
    Rule("self_traj_collision", "waypoint", _clauses(("robot", collisions.self_collision)), ("Collision",),
         "each robot with itself at every inner waypoint", collision=True, trajectory=True),
    Rule("traj_collision", "waypoint", _clauses(*collisions.CLAUSES), ("Collision",),
         "the collisions of keyframe k at every inner waypoint of phase k+1", collision=True,
         trajectory=True),
)

RULES_BY_NAME: dict[str, Rule] = {r.name: r for r in RULES}

#: the keyframe rules whose infeasibility survives holding a partial state for several steps
STUTTER_SAFE_RULES = frozenset(r.name for r in RULES if r.stutter_safe)
#: the rules that may tie two equal consecutive partial states that merge_stutter merges
STUTTER_TIES = frozenset(r.name for r in RULES if r.stutter_tie)
#: the rules whose factors read the variables of step and step + 1
TWO_STEP_RULES = frozenset(r.name for r in RULES if r.two_steps)
COLLISION_RULES = frozenset(r.name for r in RULES if r.collision)
TRAJECTORY_RULES = frozenset(r.name for r in RULES if r.trajectory)


def rule_types(predicate: Callable[[Rule], bool]) -> tuple[str, ...]:
    """The factor types the rules matching ``predicate`` emit (sorted)."""
    return tuple(sorted({t for r in RULES if predicate(r) for t in r.ftypes}))


# -- stages: the items a clause visits at a site ------------------------------------------------
def _robots(ctx: Context, site: Site) -> list[str]:
    return list(ctx.w.robots)


def _robot_pairs(ctx: Context, site: Site) -> list[tuple[str, str]]:
    rs = list(ctx.w.robots)
    return [(r, r2) for i, r in enumerate(rs) for r2 in rs[i + 1:]]


def _objects(ctx: Context, site: Site) -> list[str]:
    return list(ctx.w.objects)


def _object_pairs(ctx: Context, site: Site) -> list[tuple[str, str]]:
    xs = list(ctx.w.objects)
    return [(x, y) for i, x in enumerate(xs) for y in xs[i + 1:]]


def _placed(ctx: Context, site: Site) -> list[tuple[str, str]]:
    """(X, parent_X at step k) for every object whose parent is known there."""
    s = ctx.states[site.k]
    return [(x, s[f"parent_{x}"]) for x in ctx.w.objects if s.get(f"parent_{x}") is not None]


def _moved(ctx: Context, site: Site) -> list[tuple[str, str, str]]:
    """(X, parent_X at k, parent_X at k+1) for every object whose parents are known there."""
    s, s2 = ctx.states[site.k], ctx.states[site.k + 1]
    return [(x, s[f"parent_{x}"], s2[f"parent_{x}"]) for x in ctx.w.objects
            if s.get(f"parent_{x}") is not None and s2.get(f"parent_{x}") is not None]


def _anchors(ctx: Context, site: Site) -> list[tuple[str, tuple[str, str]]]:
    """(R, (anchor_R, foot_R) at k) for every climbing robot whose anchor is known there."""
    out = []
    for r in ctx.d.climb_targets:
        a = ctx.d.anchor(r, ctx.states[site.k])
        if a is not None:
            out.append((r, a))
    return out


def _anchor_moves(ctx: Context, site: Site) -> list[tuple[str, tuple[str, str], tuple[str, str]]]:
    """(R, anchor at k, anchor at k+1) for every climbing robot whose anchors are known there."""
    out = []
    for r in ctx.d.climb_targets:
        a, a2 = ctx.d.anchor(r, ctx.states[site.k]), ctx.d.anchor(r, ctx.states[site.k + 1])
        if a is not None and a2 is not None:
            out.append((r, a, a2))
    return out


def _moving_bases(ctx: Context, site: Site) -> list[str]:
    return list(ctx.d.options.moving_bases)


@dataclass(frozen=True)
class Stage:
    """A loop of Π at a site: ``items(ctx, site)`` (robots, objects, pairs of them, …)."""

    name: str
    items: Callable[[Context, Site], Iterable]


_COLLISION_STAGES = (Stage("robot", _robots), Stage("robot_pair", _robot_pairs),
                     Stage("object", _objects), Stage("object_pair", _object_pairs))

#: the stages of each scope, in the order Π runs them at a site
STAGES: dict[str, tuple[Stage, ...]] = {
    "state": (Stage("start", _robots), Stage("parent", _placed), Stage("anchor", _anchors))
             + _COLLISION_STAGES,
    "pair": (Stage("base", _moving_bases), Stage("parent", _moved), Stage("anchor", _anchor_moves)),
    "phase": (Stage("robot", _robots), Stage("object", _placed), Stage("pushed", _placed)),
    "waypoint": _COLLISION_STAGES,
}


def _plan() -> dict[str, tuple[tuple[Stage, tuple[tuple[Rule, Clause], ...]], ...]]:
    """For each scope, its stages with the (rule, clause) pairs that run there."""
    plan = {}
    for scope in SCOPES:
        names = {st.name for st in STAGES[scope]}
        for r in RULES:
            unknown = [c.stage for c in r.clauses if c.stage not in names]
            if r.scope == scope and unknown:
                raise ValueError(f"rule {r.name}: no stage {unknown} in scope {scope}")
        plan[scope] = tuple((st, tuple((r, c) for r in RULES if r.scope == scope
                                       for c in r.clauses if c.stage == st.name))
                            for st in STAGES[scope])
    return plan


if not {r.scope for r in RULES} <= set(SCOPES) or len(RULES_BY_NAME) != len(RULES):
    raise ValueError("every rule needs a known scope and a name of its own")
_PLAN = _plan()


def sites(ctx: Context) -> Iterator[tuple[str, Site]]:
    """(scope, site) in the order Π visits them: the keyframes, the pairs, then each phase
    followed by its inner waypoints (with trajectories, and waypoint collisions)."""
    K = len(ctx.states) - 1
    for k in range(K + 1):
        yield "state", Site(k)
    for k in range(K):
        yield "pair", Site(k)
    if not ctx.opt.trajectories:
        return
    for k in range(K):
        yield "phase", Site(k)
        if ctx.opt.trajectory_collisions:
            for w in range(1, ctx.opt.waypoints_of(k + 1) - 1):
                yield "waypoint", Site(k, w)


def emissions(ctx: Context, scope: str, site: Site) -> Iterator[tuple[Rule, Factor, Facts]]:
    """The rules of ``scope`` at ``site``: (rule, factor, facts) for every factor they emit,
    in order. Add each factor before asking for the next (a clause may create variables)."""
    for stage, clauses in _PLAN[scope]:
        if not clauses:
            continue
        for item in stage.items(ctx, site):
            for rule, clause in clauses:
                for factor, facts in clause.emit(ctx, site, item):
                    yield rule, factor, facts

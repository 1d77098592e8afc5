"""The collision rules of Π, at a keyframe (``collision``, ``self_collision``) or at an inner
waypoint of a phase with the discrete structure of its first keyframe (``traj_collision``,
``self_traj_collision``): each robot with itself and the static world, robots with each other,
each object with the robots and the static world, and objects with each other.

Pairs that cannot touch are not built (the context's culling: reach bounds of fixed-base
robots, objects resting out of reach during a phase); pairs that may touch by design are
exempt (an object's contacts: its support, the hand holding it, at a switch its parent before).
"""

from __future__ import annotations

from collections.abc import Iterator

from ftamp.constraints import Collision
from ftamp.nlp import Factor
from ftamp.pntc.context import Context
from ftamp.pntc.facts import Facts
from ftamp.pntc.site import Site

__all__ = ["RESTING_MARGIN", "self_collision", "robot_static", "robot_robot", "object_collisions",
           "object_object", "CLAUSES"]

#: collision margin between objects resting on each other (negative: touching is allowed)
RESTING_MARGIN = -1e-3

Emitted = Iterator[tuple[Factor, Facts]]


def margin(ctx: Context, site: Site) -> float:
    """The world's collision margin; at a waypoint at least the trajectory margin."""
    m = ctx.w.margin
    if site.waypoint is not None:
        m = max(m, ctx.opt.trajectory_margin)
    return m


def _bodies(ctx: Context, r: str, site: Site, skip=(), facts: Facts | None = None):
    """Robot r's bodies at the site (None: its root undetermined), its root's facts in ``facts``."""
    return ctx.chains.robot_bodies(r, site.k, skip=skip, waypoint=site.waypoint, facts=facts)


def self_collision(ctx: Context, site: Site, r: str) -> Emitted:
    """Robot r's bodies with each other (the model's self-collision pairs)."""
    if not ctx.opt.self_collision or not ctx.w.robots[r].model.self_collision_pairs:
        return          # (a robot of one body, e.g. a planar disc, has no pair)
    facts = Facts()
    bodies = _bodies(ctx, r, site, facts=facts)
    if bodies is None:
        return
    yield (Collision(bodies, bodies, ctx.opt.self_collision_margin,
                     pairs=ctx.w.robots[r].model.self_collision_pairs,
                     entities=(r, r), name=f"SelfCollision({r}@{site.tag})"), facts)


def robot_static(ctx: Context, site: Site, r: str) -> Emitted:
    """Robot r (without its mount bodies) with the surfaces and obstacles it can reach."""
    static = ctx.chains.static_bodies()
    if not static:
        return
    m = margin(ctx, site)
    facts = Facts()
    bodies = _bodies(ctx, r, site, skip=ctx.w.robots[r].mount_bodies, facts=facts)
    if bodies is None:
        return
    pairs = ctx.pairs.reachable_pairs(r, bodies, static, m)  # None: no bound, all pairs
    if pairs is None or pairs:
        yield (Collision(bodies, static, m, pairs=pairs, entities=(r, "static"),
                         name=f"Collision({r},static@{site.tag})"), facts)


def robot_robot(ctx: Context, site: Site, pair: tuple[str, str]) -> Emitted:
    """Two robots' bodies, the pairs their reach bounds allow."""
    r, r2 = pair
    m = margin(ctx, site)
    facts = Facts()
    ba, bb = _bodies(ctx, r, site, facts=facts), _bodies(ctx, r2, site, facts=facts)
    if ba is None or bb is None:
        return
    pairs = ctx.pairs.robot_robot_pairs(r, r2, ba, bb, m)
    if pairs is None or pairs:
        yield (Collision(ba, bb, m, pairs=pairs, entities=(r, r2),
                         name=f"Collision({r},{r2}@{site.tag})"), facts)


def object_collisions(ctx: Context, site: Site, x: str) -> Emitted:
    """Object x with each robot (without the hand bodies when it may touch that robot) and,
    when it moves, with the static world except what it may touch. During a phase an object
    at rest is checked only against robots that can reach it."""
    hit = ctx.pairs.object_contacts(site, x)
    if hit is None:
        return
    ob, contacts, facts = hit
    w, k, m = ctx.w, site.k, margin(ctx, site)
    px = ctx.states[k].get(f"parent_{x}")
    moving = site.waypoint is None or px in w.robots or ctx.d.is_push(x, px)
    for r in w.robots:
        if site.waypoint is not None and not moving and ctx.pairs.out_of_reach(r, x, k):
            continue
        skip = w.robots[r].hand_bodies if r in contacts else ()
        f = facts.copy()
        rb = _bodies(ctx, r, site, skip=skip, facts=f)
        if not rb:   # its root undetermined, or a robot that is all hand (a planar disc) touching x
            continue
        yield (Collision(rb, ob, m, entities=(r, x), name=f"Collision({r},{x}@{site.tag})"), f)
    static = ctx.chains.static_bodies(exclude=contacts) if moving else None
    if static:
        yield (Collision(ob, static, m, entities=(x, "static"), name=f"Collision({x},static@{site.tag})"),
               facts.copy())


def object_object(ctx: Context, site: Site, pair: tuple[str, str]) -> Emitted:
    """Objects x and y, unless they touch by design: one was just taken off the other. An
    object resting on another gets 1 mm of allowed overlap (:data:`RESTING_MARGIN`): its Pose
    factor puts it at distance 0, where a margin-0 row would be active exactly (a degenerate
    active set that slows the solver to a crawl); the validator allows 2 mm. During a phase,
    two objects neither of which moves were checked at the keyframes."""
    x, y = pair
    hx, hy = ctx.pairs.object_contacts(site, x), ctx.pairs.object_contacts(site, y)
    if hx is None or hy is None:
        return
    (bx, cx, fx), (by, cy, fy) = hx, hy
    w, d, k = ctx.w, ctx.d, site.k
    px, py = ctx.states[k][f"parent_{x}"], ctx.states[k][f"parent_{y}"]
    if (site.waypoint is not None and px not in w.robots and py not in w.robots
            and not d.is_push(x, px) and not d.is_push(y, py)):
        return
    resting = px == y or py == x
    if not resting and (y in cx or x in cy):
        return
    yield (Collision(bx, by, RESTING_MARGIN if resting else margin(ctx, site), entities=(x, y),
                     name=f"Collision({x},{y}@{site.tag})"), fx.merged(fy))


#: (stage, clause) of the collision rules between entities (self-collision apart): the same at
#: a keyframe and at a waypoint
CLAUSES = (("robot", robot_static), ("robot_pair", robot_robot), ("object", object_collisions),
           ("object_pair", object_object))

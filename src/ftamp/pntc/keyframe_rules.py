"""The keyframe rules of Π on objects and robots: references to the initial state, grasps,
placements, and the equalities and kinematic switches between consecutive steps.

Each clause takes the build context, the site and one item of its stage (see
:mod:`ftamp.pntc.rules`) and yields ``(factor, facts)`` for every factor it emits there."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pinocchio as pin

from ftamp.constraints import Const, Kin, PartialEqual, PlaceOn, PoseVar, RobotFrame
from ftamp.constraints.stability import StableStack
from ftamp.nlp import Equal, Factor, Ref
from ftamp.pntc.context import Context
from ftamp.pntc.facts import Facts
from ftamp.pntc.geometry import object_extents
from ftamp.pntc.site import Site

__all__ = ["parent_kind", "ref_robot", "ref_init", "grasp", "pose", "stability", "objects_on",
           "stack_above", "base_fixed", "equal", "kin", "kin_variant", "anchor_pose",
           "anchor_equal", "climb"]

Emitted = Iterator[tuple[Factor, Facts]]


def parent_kind(ctx: Context, x: str, p: str) -> str:
    """What parent value ``p`` of object x means: ``init`` (at its initial pose), ``robot``
    (held), ``push`` (pushed by a stick) or ``support`` (resting on a surface or a block)."""
    if p == f"{x}_init":
        return "init"
    if p in ctx.w.robots:
        return "robot"
    if ctx.d.is_push(x, p):
        return "push"
    return "support"


def _parent_fact(x: str, k: int, p: str) -> Facts:
    return Facts({k: {f"parent_{x}": p}})


def ref_robot(ctx: Context, site: Site, r: str) -> Emitted:
    """Robot r starts at its initial configuration: step 0 of a full sequence only."""
    if site.k == 0 and ctx.anchored:
        ent = ctx.w.robots[r]
        yield Ref(ctx.vars.qvar(r, 0), ent.q_init, name=f"Ref({r}_0)"), Facts(anchored=True)


def ref_init(ctx: Context, site: Site, item: tuple[str, str]) -> Emitted:
    """parent_X = X_init: X is at its initial pose."""
    x, p = item
    if parent_kind(ctx, x, p) == "init":
        T = ctx.w.objects[x].init_pose
        yield (Ref(ctx.vars.xvar(x, site.k), np.concatenate([T[:3, 3], pin.log3(T[:3, :3])]),
                   name=f"Ref({x}_{site.k})"), _parent_fact(x, site.k, p))


def grasp(ctx: Context, site: Site, item: tuple[str, str]) -> Emitted:
    """parent_X = R (a robot): X is held in one of its grasp model's grasps."""
    x, p = item
    if parent_kind(ctx, x, p) == "robot":
        key = ctx.vars.xvar(x, site.k)
        yield ctx.grasps.factor(x, key), _parent_fact(x, site.k, p)


def pose(ctx: Context, site: Site, item: tuple[str, str]) -> Emitted:
    """parent_X = S (a surface or a block): X rests stably on S."""
    x, p = item
    if parent_kind(ctx, x, p) == "support":
        k = site.k
        sup = ctx.w.support_shape(p)
        yield (PlaceOn(ctx.vars.xvar(x, k), object_extents(ctx.w.objects[x]), sup.size, entity=x, support=p,
                       name=f"Pose({x}_{k} on {p})"), _parent_fact(x, k, p))


def objects_on(ctx: Context, z: str, k: int, facts: Facts) -> list[str] | None:
    """The objects resting directly on object z at step k, recording the facts that decide it;
    None when the partial state does not decide it.

    What decides it: ``clear_Z`` (yes / held: nothing on Z; no / stack: something, as
    blocksworld's single occupancy has it) with the parent of the object on Z, and, for the
    objects that start on Z, their parents (``Y_init``: still there)."""
    s = ctx.states[k]
    w = ctx.w
    starts = [y for y, o in w.objects.items() if o.init_support == z and y != z]
    var = f"clear_{z}"
    clear = s.get(var) if z in ctx.d.supports else None
    if clear in ("yes", "held", "stood"):
        facts.note(k, var, clear)
        return []
    if z in ctx.d.supports and clear is None:
        return None
    out = []
    for y in starts:
        v = s.get(f"parent_{y}")
        if v is None:
            return None
        facts.note(k, f"parent_{y}", v)
        if v == f"{y}_init":
            out.append(y)
    if clear is not None:
        facts.note(k, var, clear)
        if not out:
            on = [y for y in w.objects if y != z and s.get(f"parent_{y}") == z]
            if not on:
                return None
            for y in on:
                facts.note(k, f"parent_{y}", z)
            out = on
    return out


def stack_above(ctx: Context, x: str, k: int, facts: Facts) -> list[str] | None:
    """x and every object resting on it at step k, transitively (x first); None when
    undetermined."""
    out, todo = [x], [x]
    while todo:
        on = objects_on(ctx, todo.pop(), k, facts)
        if on is None:
            return None
        for y in on:
            if y in out:  # a cycle of parents: the chains refuse it
                return None
            out.append(y)
            todo.append(y)
    return out


def _resting_support(ctx: Context, x: str, p: str) -> str | None:
    """What x rests on with parent value p: the surface or block p, the initial support at
    ``X_init``; None when held or pushed."""
    kind = parent_kind(ctx, x, p)
    if kind == "support":
        return p
    if kind == "init":
        return ctx.w.objects[x].init_support
    return None


def stability(ctx: Context, site: Site, item: tuple[str, str]) -> Emitted:
    """``placement: stable``: X rests on S (a block; or a surface with something on X): the
    centre of mass of X and everything on it lies over S's top face shrunk by the stability
    margin. The facts: parent_X, the parents along S's chain and along every member's chain,
    and what decides the stack (:func:`objects_on`)."""
    if ctx.w.placement != "stable":
        return
    x, p = item
    sup = _resting_support(ctx, x, p)
    if sup is None or (sup not in ctx.w.objects and sup not in ctx.w.surfaces):
        return
    k = site.k
    facts = _parent_fact(x, k, p)
    members = stack_above(ctx, x, k, facts)
    if members is None:
        return
    if sup in ctx.w.surfaces and len(members) == 1:
        return  # X alone on a surface: Pose keeps its centre over the face
    if all(ctx.states[k].get(f"parent_{y}") == f"{y}_init" for y in members):
        return  # the initial stack, fixed: the problem's, not the plan's
    if sup in ctx.w.surfaces:
        T = ctx.w.surfaces[sup].pose
        sup_chain = (Const(T[:3, :3], T[:3, 3], sup),)
    else:
        sup_chain = ctx.chains.chain(sup, k, facts)
    chains = []
    for y in members:
        ch = ctx.chains.chain(y, k, facts)
        if sup_chain is None or ch is None:
            return
        o = ctx.w.objects[y]
        if o.shape_offset is not None:
            ch = ch + (Const(np.eye(3), o.com, f"{y}/com"),)
        chains.append(ch)
    masses = [ctx.w.objects[y].weight for y in members]
    names = ",".join(members)
    yield (StableStack(sup_chain, chains, masses, ctx.w.support_shape(sup).size,
                       ctx.w.stability_margin, entity=x, support=sup, members=tuple(members),
                       name=f"Stability({names}_{k} on {sup})"), facts)


def base_fixed(ctx: Context, site: Site, r: str) -> Emitted:
    """A mobile base parked at steps k and k+1 stays where it is."""
    k, key = site.k, f"base_{r}"
    if ctx.states[k].get(key) == "parked" and ctx.states[k + 1].get(key) == "parked":
        n = ctx.w.robots[r].model.nq
        yield (PartialEqual(ctx.vars.qvar(r, k), ctx.vars.qvar(r, k + 1), n, [0, 1, 2], tag="base",
                            name=f"BaseFixed({r}_{k},{r}_{k+1})"),
               Facts({k: {key: "parked"}, k + 1: {key: "parked"}}))


def equal(ctx: Context, site: Site, item: tuple[str, str, str]) -> Emitted:
    """parent_X = P at k and k+1: X keeps its pose relative to P."""
    x, p, p2 = item
    if p == p2:
        k = site.k
        yield (Equal(ctx.vars.xvar(x, k), ctx.vars.xvar(x, k + 1), 6, name=f"Equal({x}_{k},{x}_{k+1})"),
               Facts({k: {f"parent_{x}": p}, k + 1: {f"parent_{x}": p2}}))


def kin(ctx: Context, site: Site, item: tuple[str, str, str]) -> Emitted:
    """parent_X = P at k, P' ≠ P at k+1: X's world pose is continuous across the switch,
    chain_P(k+1) ⊕ x_k = chain_P'(k+1) ⊕ x_{k+1} (the chains at k+1 read the parents of P and
    P' there when they are objects)."""
    x, p, p2 = item
    if p == p2:
        return
    k = site.k
    facts = Facts({k: {f"parent_{x}": p}, k + 1: {f"parent_{x}": p2}})
    old = ctx.chains.parent_chain(p, x, k + 1, facts)
    new = ctx.chains.parent_chain(p2, x, k + 1, facts)
    if old is None or new is None:
        return
    variant = kin_variant(ctx, x, p, p2)
    yield (Kin(old + (PoseVar(ctx.vars.xvar(x, k)),), new + (PoseVar(ctx.vars.xvar(x, k + 1)),),
               variant=variant, entities=(x, p, p2), name=f"Kin({x}_{k}->{x}_{k+1} {variant})"), facts)


def kin_variant(ctx: Context, x: str, p: str, p2: str) -> str:
    """The kind of switch from parent p to p2: pick, place, place_on, handover, push_start or
    push_end."""
    if ctx.d.is_push(x, p2):
        return "push_start"
    if ctx.d.is_push(x, p):
        return "push_end"
    R = ctx.w.robots
    if p2 in R:
        return "handover" if p in R else "pick"
    return "place_on" if p2 in ctx.w.objects else "place"


def _anchor_facts(r: str, k: int, a: tuple[str, str]) -> Facts:
    return Facts({k: {f"anchor_{r}": a[0], f"foot_{r}": a[1]}})


def anchor_pose(ctx: Context, site: Site, item: tuple[str, tuple[str, str]]) -> Emitted:
    """anchor_R = S (not R_init): R's standing end rests flat on S's top face (its frame
    upright, origin on the face, its contact pad inside it)."""
    r, a = item
    if a[0] == f"{r}_init":
        return
    k = site.k
    pad = ctx.w.robots[r].two_ended.pad
    yield (PlaceOn(ctx.vars.anchorvar(r, k), (pad[0], pad[1], 0.0), ctx.w.support_shape(a[0]).size,
                   inset=None, entity=r, support=a[0], name=f"Stand({r}_anchor_{k} on {a[0]})"), _anchor_facts(r, k, a))


def anchor_equal(ctx: Context, site: Site, item: tuple[str, tuple[str, str], tuple[str, str]]) -> Emitted:
    """anchor_R and foot_R unchanged (not R_init): the standing end keeps its pose on S."""
    r, a, a2 = item
    if a != a2 or a[0] == f"{r}_init":
        return
    k = site.k
    yield (Equal(ctx.vars.anchorvar(r, k), ctx.vars.anchorvar(r, k + 1), 6,
                 name=f"Equal({r}_anchor_{k},{r}_anchor_{k+1})"),
           _anchor_facts(r, k, a).merged(_anchor_facts(r, k + 1, a2)))


def climb(ctx: Context, site: Site, item: tuple[str, tuple[str, str], tuple[str, str]]) -> Emitted:
    """anchor_R = P with end E0 standing at k, S with end E1 at k+1: at the climb's
    configuration q_{k+1} the chain closes — end E1, computed from the old root, is where the
    new anchor puts it: chain_P(k+1) ⊕ FK_E0(q_{k+1})[E1] = chain_S(k+1) ⊕ anchor_{k+1}."""
    r, a, a2 = item
    if a == a2:
        return
    k = site.k
    facts = _anchor_facts(r, k, a).merged(_anchor_facts(r, k + 1, a2))
    ent = ctx.w.robots[r]
    q = ctx.vars.qvar(r, k + 1)
    if a[0] == f"{r}_init":
        old, model = (), ent.model
    else:
        pre = _support_chain(ctx, a[0], k + 1, facts)
        if pre is None:
            return
        old, model = pre + (PoseVar(ctx.vars.anchorvar(r, k)),), ent.two_ended.models[a[1]]
    new = _support_chain(ctx, a2[0], k + 1, facts)
    if new is None:
        return
    yield (Kin(old + (RobotFrame(model, q, a2[1]),), new + (PoseVar(ctx.vars.anchorvar(r, k + 1)),),
               variant="climb", entities=(r, a[0], a2[0]),
               name=f"Kin({r}_anchor_{k}->{r}_anchor_{k+1} climb)"), facts)


def _support_chain(ctx: Context, support: str, k: int, facts: Facts):
    """World-pose chain of a surface's or block's centre frame at step k."""
    if support in ctx.w.surfaces:
        T = ctx.w.surfaces[support].pose
        return (Const(T[:3, :3], T[:3, 3], support),)
    return ctx.chains.chain(support, k, facts)

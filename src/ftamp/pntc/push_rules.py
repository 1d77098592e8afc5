"""The push rules of Π: an object X pushed by a held stick S (parent_X = S) touches the stick,
slides on the surface it rested on before the push (at the keyframes and, with trajectories,
at every inner waypoint of the phase), and is pushed, never pulled, when the push ends."""

from __future__ import annotations

from collections.abc import Iterator

from ftamp.constraints.push import PushContact, PushDirection, WorldPlaceOn, tool_axis
from ftamp.nlp import Factor
from ftamp.pntc.context import Context
from ftamp.pntc.facts import Facts
from ftamp.pntc.geometry import object_extents
from ftamp.pntc.keyframe_rules import parent_kind
from ftamp.pntc.site import Site

__all__ = ["push_contact", "push_support", "push_direction", "push_support_waypoints", "sliding"]

Emitted = Iterator[tuple[Factor, Facts]]


def push_contact(ctx: Context, site: Site, item: tuple[str, str]) -> Emitted:
    """parent_X = S (a stick pushing X): X touches the stick."""
    x, tool = item
    if parent_kind(ctx, x, tool) != "push":
        return
    k = site.k
    obj, st = ctx.w.objects[x], ctx.w.objects[tool]
    yield (PushContact(ctx.vars.xvar(x, k), st.shape, st.shape_offset, obj.shape, entity=x, tool=tool,
                       name=f"PushContact({x}_{k},{tool})"), Facts({k: {f"parent_{x}": tool}}))


def push_support(ctx: Context, site: Site, item: tuple[str, str]) -> Emitted:
    """parent_X = S at k, …, the resting parent P at the push's start j < k: X (its world chain
    through the stick) rests on P's top face."""
    x, tool = item
    if parent_kind(ctx, x, tool) != "push":
        return
    k = site.k
    facts = Facts()
    ps = ctx.chains.push_start(x, k, facts)
    ch = ctx.chains.chain(x, k, facts)
    if ps is None or ch is None:
        return
    yield sliding(ctx, x, ch, ps[1], f"WorldPose({x}_{k} on {ps[1]})"), facts


def sliding(ctx: Context, x: str, chain, support: str, name: str) -> WorldPlaceOn:
    """X (world chain ``chain``) rests on the surface it slides on: upright unless a ball."""
    sup = ctx.w.surfaces[support]
    return WorldPlaceOn(chain, object_extents(ctx.w.objects[x])[2] / 2, sup.pose, sup.shape.size,
                        upright=ctx.w.objects[x].kind != "ball", entity=x, support=support,
                        name=name)


def push_direction(ctx: Context, site: Site, item: tuple[str, str, str]) -> Emitted:
    """At push_end (parent_X = S at k, another parent at k+1): the stick pushed X along the
    contact normal, never pulled it (recorded at step k+1)."""
    x, tool, p2 = item
    if not (ctx.d.is_push(x, tool) and p2 != tool):
        return
    k = site.k
    facts = Facts({k + 1: {f"parent_{x}": ctx.states[k + 1][f"parent_{x}"]}})
    ps = ctx.chains.push_start(x, k, facts)
    if ps is None:
        return
    ks = ps[0]
    tchain = ctx.chains.chain(tool, ks, facts)
    end = ctx.chains.chain(x, k + 1, facts)
    if tchain is None or end is None:
        return
    st = ctx.w.objects[tool]
    yield (PushDirection(tchain, ctx.vars.xvar(x, ks), end, tool_axis(st.shape, st.shape_offset),
                         entity=x, tool=tool, name=f"PushDirection({x}_{ks}->{x}_{k + 1},{tool})"), facts)


def push_support_waypoints(ctx: Context, site: Site, item: tuple[str, str]) -> Emitted:
    """Phase k+1 of a pushed X: it slides on its support at every inner waypoint (upright, on
    the top face, over it), not only at the keyframes — without this the stick may lift X or
    sink it into the surface it slides on, whose contact with X is allowed for the phase."""
    x, p = item
    if not ctx.d.is_push(x, p):
        return
    k, key = site.k, f"parent_{x}"
    base = Facts({k + 1: {key: ctx.states[k + 1][key]}})  # the phase needs state k+1
    ps = ctx.chains.push_start(x, k, base)
    if ps is None:
        return
    for w in range(1, ctx.opt.waypoints_of(k + 1) - 1):
        facts = base.copy()
        ch = ctx.chains.chain(x, k, facts, waypoint=w)
        if ch is None:
            return
        yield sliding(ctx, x, ch, ps[1], f"WorldPose({x}@{k + 1}.{w} on {ps[1]})"), facts

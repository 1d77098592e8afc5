"""The trajectory rules of Π for the phase from keyframe k to k+1: each robot's waypoints start
and end at the keyframes and move smoothly; with object trajectories, an object at rest keeps
its keyframe pose at every waypoint. (The waypoint collisions are the collision rules at each
inner waypoint; a pushed object's support, the push rules.)"""

from __future__ import annotations

from collections.abc import Iterator

from ftamp.constraints import Boundary, Smoothness, ZeroVelocity
from ftamp.nlp import Factor
from ftamp.pntc.context import Context
from ftamp.pntc.facts import Facts
from ftamp.pntc.site import Site

__all__ = ["robot_motion", "object_rest"]

Emitted = Iterator[tuple[Factor, Facts]]


def robot_motion(ctx: Context, site: Site, r: str) -> Emitted:
    """Robot r's waypoints in phase k+1: the first at q_k, the last at q_{k+1}, smooth between."""
    k = site.k
    W = ctx.opt.waypoints_of(k + 1)
    n = ctx.w.robots[r].model.nq
    taus = [ctx.vars.tau_robot(r, k + 1, w) for w in range(W)]
    yield Boundary(taus[0], ctx.vars.qvar(r, k), n, end=False, name=f"Boundary({r},{k + 1},start)"), Facts()
    yield Boundary(taus[-1], ctx.vars.qvar(r, k + 1), n, end=True, name=f"Boundary({r},{k + 1},end)"), Facts()
    for w in range(1, W - 1):
        yield (Smoothness(taus[w - 1], taus[w], taus[w + 1], n, ctx.opt.smoothness_weight,
                          name=f"Smoothness({taus[w]})"), Facts())


def object_rest(ctx: Context, site: Site, item: tuple[str, str]) -> Emitted:
    """With object trajectories: object x keeps its pose of keyframe k at every waypoint of
    phase k+1 (its τ is fully determined)."""
    if not ctx.opt.object_trajectories:
        return
    x, p = item
    k = site.k
    for w in range(ctx.opt.waypoints_of(k + 1)):
        key = ctx.vars.tauvar(x, k + 1, w, 6, rotvec=True)
        yield ZeroVelocity(key, ctx.vars.xvar(x, k), 6, name=f"ZeroVelocity({key})"), Facts({k: {f"parent_{x}": p}})

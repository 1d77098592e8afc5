"""Π and the factored NLP of a state sequence: G(<s_0..s_K>) and M(<p_0..p_L>).

Π is a table of declarative rules (:mod:`ftamp.pntc.rules`). A rule looks at one partial state
``p`` (step k), a pair ``(p, p̃)`` (steps k, k+1), or a phase between two keyframes and, if
the facts it needs are present, emits factors on the variables there. Every factor is bound to
its provenance — the rule, the step and the facts that generated it
(:class:`~ftamp.pntc.provenance.Provenance`) — so any subgraph traces back to the sequence of
partial states that induces it (:meth:`PNTCGraph.trace`): the conflicts of the Factored-NLP
Planner are such sequences.

Variables: ``{R}_{k}`` (robot configuration), ``{X}_{k}`` (pose of object X relative to its
parent at step k; absolute when the parent is ``X_init``), ``tau_{E}_{k}_{w}`` (waypoint w of
entity E in the phase that ends at keyframe k).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from ftamp.constraints.chain import evaluate_chain
from ftamp.nlp.factor import EvalContext
from ftamp.pntc.collision_rules import RESTING_MARGIN
from ftamp.pntc.context import Context
from ftamp.pntc.domain import Domain, State
from ftamp.pntc.facts import Facts
from ftamp.pntc.graph import PNTCGraph, merge_stutter, stutter_invariant, trace_back
from ftamp.pntc.options import BuildOptions
from ftamp.pntc.provenance import Binding, Provenance, Trace
from ftamp.pntc.rules import RULES, RULES_BY_NAME, STUTTER_SAFE_RULES, Rule, emissions, sites

__all__ = ["BuildOptions", "Binding", "FactorOrigin", "PNTCGraph", "Provenance", "Trace", "Rule",
           "RULES", "RULES_BY_NAME", "RESTING_MARGIN", "build_graph", "build_partial_graph",
           "trace_back", "merge_stutter", "stutter_invariant", "STUTTER_SAFE_RULES",
           "object_world_poses", "reach_bound", "body_reach_bounds"]

#: the former name of :class:`~ftamp.pntc.provenance.Provenance`
FactorOrigin = Provenance


def body_reach_bounds(model) -> np.ndarray:
    """``model.body_reach_bounds`` (:class:`~ftamp.robots.model.RobotModel`)."""
    return model.body_reach_bounds


def reach_bound(model) -> float:
    """``model.reach_bound`` (:class:`~ftamp.robots.model.RobotModel`)."""
    return model.reach_bound


def _build(domain: Domain, states: Sequence[State], options: BuildOptions, anchored: bool,
           reference=None) -> PNTCGraph:
    ctx = Context(domain, states, options, anchored, reference)
    bindings: dict = {}
    for scope, site in sites(ctx):
        for rule, factor, facts in emissions(ctx, scope, site):
            ctx.nlp.add_factor(factor)
            prov = Provenance(rule.name, site.k + rule.step_offset, facts.frozen(), facts.anchored)
            bindings[factor] = Binding(factor, prov)
    return PNTCGraph(ctx.nlp, bindings, list(states), options, domain)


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
    b = Context(domain, states, BuildOptions(), anchored=False)
    vals = {kk: np.asarray(v) for kk, v in values.items()}
    out = {}
    for x in domain.world.objects:
        ce = evaluate_chain(b.chains.chain(x, k, Facts()), vals, False, EvalContext())
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = ce.R, ce.p
        out[x] = T
    return out

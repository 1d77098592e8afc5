"""Relaxations and bounds of a PNTC factored NLP.

Relaxations (thesis ch. 5, "Relaxations", and the appendix of its RA-L 2022 paper) delete
variables and factors, so a relaxation is a subgraph: if it is infeasible, so is the full graph.

* no trajectories — drop trajectory variables and every factor touching them;
* no collisions   — drop Collision / SelfCollision factors;
* no time consistency — drop the Equal factors between consecutive keyframes;
* no robots       — drop robot configuration variables and every factor touching them.

The factor types dropped by type are those the rules with the matching property emit
(:attr:`~ftamp.pntc.rules.Rule.removed_by`): ``relax`` works on any factored NLP, also a
subgraph passed without its PNTC graph.

Bounds (LGP, background chapter): Pose-NLP (one keyframe's switch alone), Keyframes-NLP (all
keyframes, no trajectories) and Trajectory-NLP (everything, warm-started from the keyframes).
"""

from __future__ import annotations

from dataclasses import dataclass

from ftamp.nlp import FactoredNLP, NLPResult, Values, VarType
from ftamp.nlp.solver import ALConfig, AugmentedLagrangian
from ftamp.pntc.graph import PNTCGraph
from ftamp.pntc.rules import rule_types

__all__ = ["Relaxation", "RELAXATION_ORDER", "relax", "pose_nlp", "keyframes_nlp",
           "interpolate_trajectories", "solve_keyframes_then_trajectory", "COLLISION_TYPES",
           "TIME_TYPES"]

#: the factor types of the collision rules (dropped by ``no_collision``)
COLLISION_TYPES = rule_types(lambda r: r.collision)
#: the factor types of the time-consistency rules (dropped by ``no_time``)
TIME_TYPES = rule_types(lambda r: r.time_consistency)


@dataclass(frozen=True)
class Relaxation:
    no_trajectory: bool = True
    no_collision: bool = False
    no_time: bool = False
    no_robot: bool = False

    @property
    def name(self) -> str:
        parts = [n for n, f in (("robot", self.no_robot), ("collision", self.no_collision),
                                ("time", self.no_time), ("trajectory", self.no_trajectory)) if f]
        return "no " + " + no ".join(parts) if parts else "none"


#: the order of FNPP's default variants (loose → tight)
RELAXATION_ORDER = (
    Relaxation(no_robot=True, no_collision=True),
    Relaxation(no_collision=True),
    Relaxation(no_robot=True, no_time=True),
    Relaxation(no_time=True),
    Relaxation(),
)


def relax(nlp: FactoredNLP, r: Relaxation) -> FactoredNLP:
    def drop_var(v):
        return (r.no_trajectory and v.vtype == VarType.TRAJECTORY) or \
               (r.no_robot and v.vtype == VarType.ROBOT_CONF)

    keep = [k for k in nlp.keys if not drop_var(nlp.variable(k))]
    g = nlp.induced(keep)

    def keep_factor(f):
        if r.no_collision and f.ftype in COLLISION_TYPES:
            return False
        if r.no_time and f.ftype in TIME_TYPES:
            return False
        return True

    return g.subgraph(keep_factor, extra_variables=())


def keyframes_nlp(graph: PNTCGraph) -> FactoredNLP:
    return relax(graph.nlp, Relaxation())


def pose_nlp(graph: PNTCGraph, k: int) -> FactoredNLP:
    """The Pose bound of keyframe k: the factors generated at step k (single-state rules at k
    and the pair rules from k−1 to k), without time consistency and trajectories, closed to the
    subgraph induced by the variables they use: every other factor of the Keyframes-NLP whose
    variables are all among them joins (the ``Ref`` of an object still at its initial pose at
    k−1, the placement of an object put down at k−1 and picked at k): a pick is checked against
    where the object is, not wherever the relaxation likes. Still a subgraph of the
    Keyframes-NLP, so still a bound."""
    nlp = relax(graph.nlp, Relaxation(no_time=True))

    def at_k(f):
        o = graph.origin(f)
        return (o.step + 1 if o.definition.switch else o.step) == k
    chosen = {f for f in nlp.factors if at_k(f)}
    used = {key for f in chosen for key in f.keys}
    return nlp.subgraph(lambda f: f in chosen or used.issuperset(f.keys))


def interpolate_trajectories(graph: PNTCGraph, keyframes: Values) -> Values:
    """Initial trajectories: linear interpolation between the solved keyframes."""
    out = keyframes.copy()
    for v in graph.nlp.variables:
        if v.vtype != VarType.TRAJECTORY:
            continue
        ent, k, w = v.entity, v.time, v.meta["waypoint"]
        if ent in graph.domain.world.robots:
            a, b = keyframes[f"{ent}_{k - 1}"], keyframes[f"{ent}_{k}"]
        else:
            a = b = keyframes[f"{ent}_{k - 1}"]
        s = w / (graph.options.waypoints_of(k) - 1)
        out[v.key] = (1 - s) * a + s * b
    return out


def solve_keyframes_then_trajectory(graph: PNTCGraph, seed: int = 0, config: ALConfig | None = None,
                                    keyframes: Values | None = None) -> tuple[NLPResult, NLPResult | None]:
    """Solve the keyframes, interpolate trajectories, then solve keyframes and trajectories
    jointly (thesis: trajectories are optimised only after all relaxations are feasible)."""
    cfg = config or ALConfig()
    kf_res = None
    if keyframes is None:
        kf_res = AugmentedLagrangian(cfg).solve(keyframes_nlp(graph), seed=seed)
        if not kf_res.feasible:
            return kf_res, None
        keyframes = kf_res.values
    init = interpolate_trajectories(graph, keyframes)
    tr = AugmentedLagrangian(cfg).solve(graph.nlp, init=init, seed=seed)
    return kf_res, tr

"""The state Π builds one graph in: the domain, the state sequence and the options, the NLP,
and the named parts the rules use — the variables (created on first use), the kinematic chains
and collision bodies, the grasp model, and the collision pairs (culling and contacts)."""

from __future__ import annotations

from collections.abc import Sequence

from ftamp.nlp import FactoredNLP
from ftamp.pntc.chains import Chains
from ftamp.pntc.collision_pairs import CollisionPairs
from ftamp.pntc.domain import Domain, State
from ftamp.pntc.grasp import GraspModel
from ftamp.pntc.options import BuildOptions
from ftamp.pntc.variables import Variables

__all__ = ["Context"]


class Context:
    """What the clauses of the rules read and extend while Π builds one graph.

    ``anchored``: the states are a full sequence s_0..s_K (G), not partial states found
    anywhere (M); ``reference``: solved keyframe values for the waypoint culling, or None."""

    def __init__(self, domain: Domain, states: Sequence[State], options: BuildOptions,
                 anchored: bool, reference=None):
        self.d = domain
        self.w = domain.world
        self.states = list(states)
        self.opt = options
        self.anchored = anchored
        self.reference = reference
        self.nlp = FactoredNLP(name="pntc")
        self.grasps = GraspModel(self.w)
        self.vars = Variables(self.nlp, domain, self.states, self.grasps)
        self.chains = Chains(domain, self.states, self.vars)
        self.pairs = CollisionPairs(domain, self.states, options, anchored, reference, self.chains)

"""Kinematic consistency: two chains reach the same world pose.

``Kin`` is the switch of an object's parent between keyframes k and k+1 (thesis: b_0 = p(q_1) ⊕ b_1):
the old parent at k+1 composed with the old relative pose b_k equals the new parent at k+1
composed with the new relative pose b_{k+1}. One class covers the variants (pick from a surface,
place on a table, place on another object, handover between robots) because each is a pair of
chains; ``variant`` names it for labels and drawings. ``PoseDiff`` ties an absolute and a relative
representation of the same pose (the redundant representation of the learning chapter).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ftamp.constraints.chain import Chain, chain_keys, evaluate_chain
from ftamp.nlp.factor import Factor, Kind

__all__ = ["ChainPoseEqual", "Kin", "PoseDiff"]


class ChainPoseEqual(Factor):
    """[p_a − p_b ; log3(R_bᵀ R_a)] = 0 for two chains a and b (6 equalities)."""

    ftype = "ChainPoseEqual"
    __slots__ = ("chain_a", "chain_b", "variant", "entities")

    def __init__(self, chain_a: Chain, chain_b: Chain, variant: str = "", entities: tuple = (),
                 name: str | None = None):
        keys = list(chain_keys(chain_a))
        for k in chain_keys(chain_b):
            if k not in keys:
                keys.append(k)
        self.chain_a = tuple(chain_a)
        self.chain_b = tuple(chain_b)
        self.variant = variant
        self.entities = tuple(entities)
        super().__init__(keys, Kind.EQ, 6, name)

    def label(self) -> tuple:
        return (self.ftype, self.variant) + tuple(self.entities)

    def evaluate(self, xs, jac, ctx):
        vals = dict(zip(self.keys, xs))
        a = evaluate_chain(self.chain_a, vals, jac, ctx)
        b = evaluate_chain(self.chain_b, vals, jac, ctx)
        E = b.R.T @ a.R
        r = np.concatenate([a.p - b.p, pin.log3(E)])
        if not jac:
            return r, None
        M = pin.Jlog3(E) @ a.R.T
        Js = []
        for k, x in zip(self.keys, xs):
            Ja = a.J.get(k)
            Jb = b.J.get(k)
            if Jb is None:
                D = Ja
            elif Ja is None:
                D = -Jb
            else:
                D = Ja - Jb
            out = np.empty((6, x.size))
            out[:3] = D[:3]
            out[3:] = M @ D[3:]
            Js.append(out)
        return r, Js


class Kin(ChainPoseEqual):
    ftype = "Kin"


class PoseDiff(ChainPoseEqual):
    ftype = "PoseDiff"

"""Collision avoidance between bodies whose world poses are kinematic chains.

A :class:`Body` is a shape at the end of a :class:`~ftamp.constraints.chain.Chain` (a robot link
shape: ``(RobotFrame(robot, q_k, link), Const(local))``; a held block: ``(RobotFrame(..tcp),
PoseVar(b_k))``; a static table: ``(Const(T),)``). A :class:`Collision` factor between two
entities has one inequality row per pair of their bodies, ``margin − sd(A_i, B_j) ≤ 0``.

Broad phase: pairs whose bounding spheres are farther apart than ``margin + cull`` are not sent
to coal; their row is the (negative) bounding-sphere lower bound of the distance, with that
bound's exact gradient. For the optimizer such a row is an inactive inequality either way.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ftamp.constraints.chain import Chain, ChainEval, chain_keys, evaluate_chain
from ftamp.geometry.distance import signed_distance
from ftamp.geometry.shapes import bounding_radius
from ftamp.nlp.factor import EvalContext, Factor, Kind

__all__ = ["Body", "Collision", "body_pose"]


@dataclass(frozen=True, eq=False)
class Body:
    chain: Chain
    shape: object
    name: str = ""

    @property
    def radius(self) -> float:
        return bounding_radius(self.shape)


def body_pose(body: Body, vals: dict, jac: bool, ctx: EvalContext) -> ChainEval:
    ck = ("body", id(body), jac)
    ce = ctx.cache.get(ck)
    if ce is None:
        if not jac and ("body", id(body), True) in ctx.cache:
            return ctx.cache[("body", id(body), True)]
        ce = evaluate_chain(body.chain, vals, jac, ctx)
        ctx.cache[ck] = ce
    return ce


class Collision(Factor):
    """``margin − sd(a_i, b_j) ≤ 0`` for every pair (i, j) (all pairs, or ``pairs``)."""

    ftype = "Collision"
    __slots__ = ("bodies_a", "bodies_b", "pairs", "margin", "cull", "entities", "_radii")

    def __init__(self, bodies_a: Sequence[Body], bodies_b: Sequence[Body], margin: float = 0.0,
                 pairs: Sequence[tuple[int, int]] | None = None, cull: float = 0.05,
                 entities: tuple[str, str] = ("", ""), name: str | None = None):
        self.bodies_a = tuple(bodies_a)
        self.bodies_b = tuple(bodies_b)
        if pairs is None:
            pairs = [(i, j) for i in range(len(self.bodies_a)) for j in range(len(self.bodies_b))]
        self.pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
        self.margin = float(margin)
        self.cull = float(cull)
        self.entities = tuple(entities)
        self._radii = (np.array([b.radius for b in self.bodies_a]),
                       np.array([b.radius for b in self.bodies_b]))
        keys: list[str] = []
        for b in self.bodies_a + self.bodies_b:
            for k in chain_keys(b.chain):
                if k not in keys:
                    keys.append(k)
        super().__init__(keys, Kind.INEQ, max(len(self.pairs), 1), name)
        if len(self.pairs) == 0:
            raise ValueError("Collision factor without body pairs")

    def label(self) -> tuple:
        return (self.ftype,)

    def evaluate(self, xs, jac, ctx):
        vals = dict(zip(self.keys, xs))
        pa = [body_pose(b, vals, jac, ctx) for b in self.bodies_a]
        pb = [body_pose(b, vals, jac, ctx) for b in self.bodies_b]
        ra, rb = self._radii
        m = len(self.pairs)
        r = np.empty(m)
        Js = [np.zeros((m, x.size)) for x in xs] if jac else None
        col = {k: i for i, k in enumerate(self.keys)}
        thresh = self.margin + self.cull
        for row, (i, j) in enumerate(self.pairs):
            A, B = pa[i], pb[j]
            diff = B.p - A.p
            dist = float(np.sqrt(diff @ diff))
            lb = dist - ra[i] - rb[j]
            if lb > thresh:
                # far apart: the bounding-sphere lower bound, with its exact gradient
                r[row] = self.margin - lb
                if jac:
                    u = diff / dist
                    ga = np.concatenate([-u, np.zeros(3)])
                    gb = np.concatenate([u, np.zeros(3)])
                    for k, Jk in A.J.items():
                        Js[col[k]][row] -= ga @ Jk
                    for k, Jk in B.J.items():
                        Js[col[k]][row] -= gb @ Jk
                continue
            ba, bb = self.bodies_a[i], self.bodies_b[j]
            d = signed_distance(ba.shape, (A.R, A.p), bb.shape, (B.R, B.p))
            r[row] = self.margin - d.d
            if jac:
                ga, gb = d.twist_gradients(A.p, B.p)
                for k, Jk in A.J.items():
                    Js[col[k]][row] -= ga @ Jk
                for k, Jk in B.J.items():
                    Js[col[k]][row] -= gb @ Jk
        return r, Js

    def distances(self, values: dict) -> np.ndarray:
        """Exact signed distances of every pair (no culling), for reports and validation."""
        ctx = EvalContext(False)
        vals = {k: np.asarray(values[k], float) for k in self.keys}
        out = np.empty(len(self.pairs))
        for row, (i, j) in enumerate(self.pairs):
            A = body_pose(self.bodies_a[i], vals, False, ctx)
            B = body_pose(self.bodies_b[j], vals, False, ctx)
            out[row] = signed_distance(self.bodies_a[i].shape, (A.R, A.p),
                                       self.bodies_b[j].shape, (B.R, B.p)).d
        return out

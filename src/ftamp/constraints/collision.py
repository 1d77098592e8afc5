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
import math

import coal

from ftamp.geometry.distance import signed_distance
from ftamp.geometry.shapes import bounding_radius
from ftamp.nlp.factor import EvalContext, Factor, Kind

__all__ = ["Body", "Collision", "body_pose"]

_REQUEST = coal.DistanceRequest()
_REQUEST.enable_signed_distance = True


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _signed_distance(geo_a, A, geo_b, B):
    """coal signed distance of two geometries at chain poses; (d, witness a, witness b, n a→b)."""
    res = coal.DistanceResult()
    d = coal.distance(geo_a, coal.Transform3s(A.R, A.p), geo_b, coal.Transform3s(B.R, B.p),
                      _REQUEST, res)
    wa = res.getNearestPoint1()
    wb = res.getNearestPoint2()
    n = res.normal
    nn = float(n @ n)
    if abs(nn - 1.0) > 1e-9:
        if nn > 1e-24:
            n = n / math.sqrt(nn)
        else:
            diff = wb - wa
            nd = math.sqrt(float(diff @ diff))
            n = diff / nd if nd > 1e-12 else np.array([0.0, 0.0, 1.0])
    return float(d), wa, wb, n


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
    __slots__ = ("bodies_a", "bodies_b", "pairs", "margin", "cull", "entities", "_radii", "_col")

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
        self._col = {k: i for i, k in enumerate(self.keys)}
        if len(self.pairs) == 0:
            raise ValueError("Collision factor without body pairs")

    def label(self) -> tuple:
        return (self.ftype,)

    def evaluate(self, xs, jac, ctx):
        vals = dict(zip(self.keys, xs))
        pa = [body_pose(b, vals, jac, ctx) for b in self.bodies_a]
        pb = [body_pose(b, vals, jac, ctx) for b in self.bodies_b]
        ga_geo = [b.shape.to_coal() for b in self.bodies_a]
        gb_geo = [b.shape.to_coal() for b in self.bodies_b]
        ra, rb = self._radii
        m = len(self.pairs)
        r = np.empty(m)
        Js = [np.zeros((m, x.size)) for x in xs] if jac else None
        col = self._col
        thresh = self.margin + self.cull
        margin = self.margin
        for row, (i, j) in enumerate(self.pairs):
            A, B = pa[i], pb[j]
            diff = B.p - A.p
            dist = math.sqrt(diff[0] * diff[0] + diff[1] * diff[1] + diff[2] * diff[2])
            lb = dist - ra[i] - rb[j]
            if lb > thresh:
                # far apart: the bounding-sphere lower bound, with its exact gradient
                r[row] = margin - lb
                if jac:
                    u = diff / dist
                    for k, Jk in A.J.items():
                        Js[col[k]][row] += u @ Jk[:3]
                    for k, Jk in B.J.items():
                        Js[col[k]][row] -= u @ Jk[:3]
                continue
            d, wa, wb, n = _signed_distance(ga_geo[i], A, gb_geo[j], B)
            r[row] = margin - d
            if jac:
                # ∂d/∂twist_a = (−n, −(w_a − c_a) × n), ∂d/∂twist_b = (n, (w_b − c_b) × n)
                ca = _cross(wa - A.p, n)
                cb = _cross(wb - B.p, n)
                for k, Jk in A.J.items():
                    Js[col[k]][row] += n @ Jk[:3] + ca @ Jk[3:]
                for k, Jk in B.J.items():
                    Js[col[k]][row] -= n @ Jk[:3] + cb @ Jk[3:]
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

"""Static stability of a stack: the centre of mass of everything resting on a support lies over
the support's top face.

For an object X resting on a support S (a block, or a surface when something rests on X), the
centre of mass ``c`` of X and of every object above it (transitively) — each of uniform
density, weighted by its ``mass`` — projected along gravity (world −z) onto the plane of S's
top face, lies inside that face shrunk by ``margin``. In S's centre frame, with ``u = R_Sᵀ (c −
p_S)``, ``g = R_Sᵀ e_z`` (world up in S's frame) and ``h`` half of S's height, the vertical
through ``c`` meets the top face at ``q = u_xy + s g_xy``, ``s = (h − u_z) / g_z``; rows (4 ineq)::

    q_x − l_x ≤ 0,  −q_x − l_x ≤ 0,  q_y − l_y ≤ 0,  −q_y − l_y ≤ 0,   l = max(half sides − margin, 0)

For an upright support (g = e_z) this is the x, y of the centre of mass in S's frame. The
variables are those of the world-pose chains of S and of the members (shared prefixes are
evaluated once, :class:`~ftamp.constraints.chain.ChainSet`); the Jacobian is analytic.

A support tilted by more than about 87° (``g_z`` below :data:`MIN_UP`) has no top face to speak
of; ``g_z`` is clipped there (the rows stay finite)."""

from __future__ import annotations

import numpy as np

from ftamp.constraints._rot import skew
from ftamp.constraints.chain import Chain, ChainSet, chain_keys
from ftamp.nlp.factor import Factor, Kind

__all__ = ["StableStack", "MIN_UP", "stack_margin"]

#: the smallest component of world up along the support's z used in the projection
MIN_UP = 0.05
_EZ = np.array([0.0, 0.0, 1.0])


def stack_margin(rows: np.ndarray) -> float:
    """How far inside the shrunk face the projected centre of mass is (≥ 0: inside)."""
    return float(-np.max(rows))


class StableStack(Factor):
    """The centre of mass of the stack ``member_chains`` (world chains of X and of everything on
    it, each ending at the object's centre of mass, with ``masses``) over the top face of the
    support with world chain ``support_chain`` and box ``support_size``, shrunk by ``margin``
    (4 inequalities, see the module docstring)."""

    ftype = "Stability"
    __slots__ = ("support_chain", "member_chains", "masses", "support_size", "margin", "entity",
                 "support", "members", "_set", "_w")

    def __init__(self, support_chain: Chain, member_chains, masses, support_size,
                 margin: float = 0.005, entity: str = "", support: str = "",
                 members: tuple[str, ...] = (), name: str | None = None):
        self.support_chain = tuple(support_chain)
        self.member_chains = tuple(tuple(c) for c in member_chains)
        m = np.asarray(masses, dtype=float)
        if m.shape != (len(self.member_chains),) or not np.all(m > 0):
            raise ValueError("one positive mass per member chain")
        self.masses = m
        self._w = m / m.sum()
        self.support_size = np.asarray(support_size, dtype=float)
        self.margin = float(margin)
        self.entity = entity
        self.support = support
        self.members = tuple(members)
        self._set = ChainSet((self.support_chain,) + self.member_chains)
        keys: list[str] = []
        for c in (self.support_chain,) + self.member_chains:
            for k in chain_keys(c):
                if k not in keys:
                    keys.append(k)
        super().__init__(tuple(keys), Kind.INEQ, 4, name)

    def label(self) -> tuple:
        return (self.ftype, "on", self.support)

    def evaluate(self, xs, jac, ctx):
        vals = dict(zip(self.keys, xs))
        evs = self._set.evaluate(vals, jac, ctx)
        sup, mem = evs[0], evs[1:]
        w = self._w
        c = sum(wi * e.p for wi, e in zip(w, mem))
        Rs = sup.R
        d = c - sup.p
        u = Rs.T @ d
        g = Rs.T @ _EZ
        hs = self.support_size / 2
        gz = max(float(g[2]), MIN_UP)
        s = (hs[2] - u[2]) / gz
        q = u[:2] + s * g[:2]
        lim = np.maximum(hs[:2] - self.margin, 0.0)
        r = np.array([q[0] - lim[0], -q[0] - lim[0], q[1] - lim[1], -q[1] - lim[1]])
        if not jac:
            return r, None
        clipped = float(g[2]) < MIN_UP
        Sd, Sz = skew(d), skew(_EZ)
        Js = []
        for k, x in zip(self.keys, xs):
            n = x.size
            dc = np.zeros((3, n))
            for wi, e in zip(w, mem):
                Je = e.J.get(k)
                if Je is not None:
                    dc += wi * Je[:3]
            Jsup = sup.J.get(k)
            dd = dc
            du_extra = np.zeros((3, n))
            dg = np.zeros((3, n))
            if Jsup is not None:
                dd = dc - Jsup[:3]
                du_extra = Sd @ Jsup[3:]            # −ω × d = d × ω
                dg = Rs.T @ (Sz @ Jsup[3:])         # d(Rᵀ e_z) = Rᵀ (e_z × ω)
            du = Rs.T @ (dd + du_extra)
            dgz = np.zeros(n) if clipped else dg[2]
            ds = -(du[2] + s * dgz) / gz
            dq = du[:2] + np.outer(g[:2], ds) + s * dg[:2]
            out = np.empty((4, n))
            out[0], out[1], out[2], out[3] = dq[0], -dq[0], dq[1], -dq[1]
            Js.append(out)
        return r, Js

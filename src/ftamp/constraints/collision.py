"""Collision avoidance between bodies whose world poses are kinematic chains.

A :class:`Body` is a shape at the end of a :class:`~ftamp.constraints.chain.Chain` (a robot link
shape: ``(RobotFrame(robot, q_k, link), Const(local))``; a held block: ``(RobotFrame(..tcp),
PoseVar(b_k))``; a static table: ``(Const(T),)``). A :class:`Collision` factor between two
entities has one inequality row per pair of their bodies, ``margin − sd(A_i, B_j) ≤ 0``.

Broad phase: pairs whose bounding spheres are farther apart than ``margin + cull`` are not sent
to coal. For a pair with a box (tables, blocks: a table's bounding sphere is metres wide) a
second, tighter bound is tried: the distance from the other body's origin to the box minus that
body's bounding radius. A pair proved apart gets the constant row ``−cull`` (the residual at
which exact rows begin) and no Jacobian: an inactive inequality, which the optimizer's step
ignores either way, without gathering and multiplying Jacobians for most rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ftamp.constraints._capsules import signed_distance_rt, box_bounds, capsule_pairs
from ftamp.constraints.chain import Chain, ChainEval, RobotFrame, chain_keys, evaluate_chain, robot_kinematics
from ftamp.constraints.collision_batch import batch_for, compiled_batch
from ftamp.geometry.distance import signed_distance
from ftamp.geometry.shapes import Box, Capsule, bounding_radius
from ftamp.nlp.factor import EvalContext, Factor, Kind

__all__ = ["Body", "Collision", "body_pose"]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@dataclass(frozen=True, eq=False)
class Body:
    chain: Chain
    shape: object
    name: str = ""
    #: set automatically when the chain is a single robot collision-body frame: (element, index)
    robot_body: tuple | None = None
    #: what every Collision factor of this body reads, computed once (a builder shares one Body
    #: between the factors of a step): bounding radius, half extents (zero unless a box), is it
    #: a box, the chain's variable keys, the coal geometry
    radius: float = field(init=False, repr=False)
    half_extents: np.ndarray = field(init=False, repr=False)
    is_box: bool = field(init=False, repr=False)
    keys: tuple[str, ...] = field(init=False, repr=False)
    geometry: object = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.robot_body is None and len(self.chain) == 1 and isinstance(self.chain[0], RobotFrame):
            el = self.chain[0]
            ids = getattr(el.robot, "_body_frame_ids", None)
            if ids is not None and el.fid in ids:
                object.__setattr__(self, "robot_body", (el, list(ids).index(el.fid)))
        box = isinstance(self.shape, Box)
        half = np.array(self.shape.half_extents if box else np.zeros(3), dtype=float)
        half.setflags(write=False)
        for name, value in (("radius", float(bounding_radius(self.shape))), ("half_extents", half),
                            ("is_box", box), ("keys", chain_keys(self.chain)),
                            ("geometry", self.shape.to_coal())):
            object.__setattr__(self, name, value)


def _robot_bodies_eval(robot, key, waypoint, vals, jac: bool, ctx: EvalContext):
    """World poses (and Jacobians w.r.t. the variable) of all collision bodies of a robot at one
    configuration, computed in one batch and cached in the evaluation context."""
    ck = ("robot_bodies", id(robot), key, waypoint, jac)
    out = ctx.cache.get(ck)
    if out is not None:
        return out
    if not jac and ("robot_bodies", id(robot), key, waypoint, True) in ctx.cache:
        return ctx.cache[("robot_bodies", id(robot), key, waypoint, True)]
    x = vals[key]
    n = robot.nq
    q = x if waypoint is None else x[waypoint * n:(waypoint + 1) * n]
    kin = robot_kinematics(robot, key if waypoint is None else (key, waypoint), q, jac, ctx)
    if jac:
        pos, rot, J = kin.collision_jacobians()
        if waypoint is not None:
            full = np.zeros((J.shape[0], 6, x.size))
            full[:, :, waypoint * n:(waypoint + 1) * n] = J
            J = full
    else:
        pos, rot = kin.collision_poses()
        J = None
    out = (pos, rot, J)
    ctx.cache[ck] = out
    return out


def _robot_group(bodies) -> tuple | None:
    """(element, body indices) if all bodies are collision bodies of one robot variable."""
    if not bodies or any(b.robot_body is None for b in bodies):
        return None
    el0 = bodies[0].robot_body[0]
    for b in bodies:
        el = b.robot_body[0]
        if el.robot is not el0.robot or el.key != el0.key or el.waypoint != el0.waypoint:
            return None
    return el0, np.array([b.robot_body[1] for b in bodies], dtype=int)


def body_pose(body: Body, vals: dict, jac: bool, ctx: EvalContext) -> ChainEval:
    rb = body.robot_body
    if rb is not None:
        el, idx = rb
        pos, rot, J = _robot_bodies_eval(el.robot, el.key, el.waypoint, vals, jac, ctx)
        return ChainEval(rot[idx], pos[idx], {el.key: J[idx]} if jac else {})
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
    __slots__ = ("bodies_a", "bodies_b", "pairs", "margin", "cull", "entities", "_radii", "_col", "_geo_a", "_geo_b", "_capsules",
                 "_group_a", "_group_b", "_batch", "_boxes")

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
        #: per side: half extents (N×3, zero for other shapes) and which bodies are boxes
        self._boxes = tuple(
            (np.array([b.half_extents for b in bs]).reshape(-1, 3),
             np.array([b.is_box for b in bs], dtype=bool))
            for bs in (self.bodies_a, self.bodies_b))
        keys = list(dict.fromkeys(k for b in self.bodies_a + self.bodies_b for k in b.keys))
        super().__init__(keys, Kind.INEQ, max(len(self.pairs), 1), name)
        self._col = {k: i for i, k in enumerate(self.keys)}
        self._geo_a = [b.geometry for b in self.bodies_a]
        self._geo_b = [b.geometry for b in self.bodies_b]
        self._group_a = _robot_group(self.bodies_a)
        self._group_b = _robot_group(self.bodies_b)
        #: per side: capsule lengths, radii (zero for other shapes) and which bodies are
        #: capsules -- a pair of capsules takes the vectorised capsule pass, any other coal
        self._capsules = tuple(
            (np.array([b.shape.length if isinstance(b.shape, Capsule) else 0.0 for b in bs]),
             np.array([b.shape.radius if isinstance(b.shape, Capsule) else 0.0 for b in bs]),
             np.array([isinstance(b.shape, Capsule) for b in bs], dtype=bool))
            for bs in (self.bodies_a, self.bodies_b))
        self._batch = None  #: compiled single-factor batch (collision_batch), built on first use
        if len(self.pairs) == 0:
            raise ValueError("Collision factor without body pairs")

    def label(self) -> tuple:
        return (self.ftype, tuple(b.name.split("/")[-1] for b in self.bodies_a),
                tuple(b.name.split("/")[-1] for b in self.bodies_b), round(self.margin, 6))

    def jacobian_columns(self):
        cols: dict[str, set | None] = {}
        for b in self.bodies_a + self.bodies_b:
            for e in b.chain:
                key = getattr(e, "key", None)
                if key is None:
                    continue
                wp = getattr(e, "waypoint", None)
                if wp is None:
                    cols[key] = None
                elif key not in cols or cols[key] is not None:
                    n = e.robot.nq
                    cols.setdefault(key, set()).update(range(wp * n, (wp + 1) * n))
        if all(c is None for c in cols.values()):
            return None
        return tuple(None if cols[k] is None else sorted(cols[k]) for k in self.keys)

    def _side(self, bodies, group, vals, jac, ctx):
        """Positions (N,3), rotations (N,3,3) and per-key stacked Jacobians {key: (N,6,n)}."""
        if group is not None:
            el, idx = group
            pos, rot, J = _robot_bodies_eval(el.robot, el.key, el.waypoint, vals, jac, ctx)
            return pos[idx], rot[idx], ({el.key: J[idx]} if jac else {})
        ces = [body_pose(b, vals, jac, ctx) for b in bodies]
        P = np.array([c.p for c in ces])
        R = np.array([c.R for c in ces])
        Jst: dict[str, np.ndarray] = {}
        if jac:
            for bi, c in enumerate(ces):
                for k, Jk in c.J.items():
                    if k not in Jst:
                        Jst[k] = np.zeros((len(ces), 6, Jk.shape[1]))
                    Jst[k][bi] = Jk
        return P, R, Jst

    def evaluate(self, xs, jac, ctx):
        return Collision.evaluate_many([self], [xs], jac, ctx)[0]

    #: for :class:`~ftamp.nlp.assembly.Assembly`: a compiled batch of these factors for given
    #: variable sizes, whose ``evaluate_flat`` it scatters straight into its own arrays
    compile_batch = staticmethod(compiled_batch)

    @staticmethod
    def evaluate_many(factors, xs_list, jac, ctx):
        """All collision factors of an evaluation point at once, through a compiled
        :class:`~ftamp.constraints.collision_batch.CollisionBatch` (static index arrays built
        on the first call for this set of factors): the bodies of every robot configuration
        and chain evaluated once, one vectorised broad phase, one capsule–capsule pass, coal
        for the remaining near pairs, the Jacobian rows as one einsum per side.

        The residuals and Jacobian blocks returned are views into per-call arrays."""
        if not factors:
            return []
        batch, vals = batch_for(factors, xs_list)
        return batch.evaluate(vals, jac, ctx)

    @staticmethod
    def evaluate_once(factors, xs_list, jac, ctx):
        """Like :meth:`evaluate_many` for a set of factors evaluated only once (e.g. collisions
        between fixed bodies, checked when a graph is compacted): the same numbers, without
        compiling (and caching) a batch for them."""
        if not factors:
            return []
        return Collision._evaluate_many_reference(factors, xs_list, jac, ctx)

    def _evaluate_reference(self, xs, jac, ctx):
        """The per-factor evaluation (reference for tests and benchmarks)."""
        return Collision._evaluate_many_reference([self], [xs], jac, ctx)[0]

    @staticmethod
    def _evaluate_many_reference(factors, xs_list, jac, ctx):
        """Per-factor reference of :meth:`evaluate_many`: per factor side arrays, one
        vectorised broad phase, one vectorised capsule–capsule pass and coal for the remaining
        near pairs, per-factor Jacobian einsums."""
        sides = []
        rows_pa, rows_pb, rows_ra, rows_rb, rows_m = [], [], [], [], []
        rows_Ra, rows_Rb, rows_box = [], [], [[] for _ in range(4)]
        for f, xs in zip(factors, xs_list):
            vals = dict(zip(f.keys, xs))
            A = f._side(f.bodies_a, f._group_a, vals, jac, ctx)
            B = f._side(f.bodies_b, f._group_b, vals, jac, ctx)
            sides.append((A, B))
            I, J = f.pairs[:, 0], f.pairs[:, 1]
            rows_pa.append(A[0][I])
            rows_pb.append(B[0][J])
            rows_Ra.append(A[1][I])
            rows_Rb.append(B[1][J])
            rows_ra.append(f._radii[0][I])
            rows_rb.append(f._radii[1][J])
            (ha, ba), (hb, bb) = f._boxes
            for lst, v in zip(rows_box, (ha[I], ba[I], hb[J], bb[J])):
                lst.append(v)
            rows_m.append(np.full(len(I), f.margin + f.cull))
        PA = np.concatenate(rows_pa)
        PB = np.concatenate(rows_pb)
        diff = PB - PA
        dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
        rad_a, rad_b, mc = np.concatenate(rows_ra), np.concatenate(rows_rb), np.concatenate(rows_m)
        lb = dist - rad_a - rad_b
        near_all = lb <= mc
        # the tighter bound for rows with a box (see collision_batch)
        ha, ba, hb, bb = (np.concatenate(v) for v in rows_box)
        ba, bb = ba.astype(bool), bb.astype(bool)
        rows = np.flatnonzero(near_all & (ba | bb))
        if rows.size:
            RA, RB = np.concatenate(rows_Ra), np.concatenate(rows_Rb)
            bnd = box_bounds(PA[rows], RA[rows], ha[rows].reshape(-1, 3), ba[rows], rad_a[rows],
                             PB[rows], RB[rows], hb[rows].reshape(-1, 3), bb[rows], rad_b[rows])
            near_all[rows[bnd > mc[rows]]] = False
        dsd = -mc.copy()  # rows proved apart: −cull, no Jacobian; replaced for near rows
        if jac:
            ga = np.zeros((len(dist), 6))
            gb = np.zeros((len(dist), 6))
        # near rows: capsule–capsule in one batch, others through coal
        cap_rows, cap_args = [], [[] for _ in range(8)]
        off = 0
        offsets = []
        for f, (A, B) in zip(factors, sides):
            m = len(f.pairs)
            offsets.append(off)
            near = np.flatnonzero(near_all[off:off + m])
            if near.size:
                (La, ra_c, ca), (Lb, rb_c, cb) = f._capsules
                both = ca[f.pairs[near, 0]] & cb[f.pairs[near, 1]]
                I, J = f.pairs[near[both], 0], f.pairs[near[both], 1]
                if I.size:
                    cap_rows.append(off + near[both])
                    for lst, v in zip(cap_args, (A[0][I], A[1][I], La[I], ra_c[I], B[0][J], B[1][J],
                                                 Lb[J], rb_c[J])):
                        lst.append(v)
                other = near[~both]
                if other.size:
                    I, J = f.pairs[other, 0], f.pairs[other, 1]
                    ga_geo, gb_geo = f._geo_a, f._geo_b
                    for row, i, j in zip(off + other, I, J):
                        d, wa, wb, n = signed_distance_rt(ga_geo[i], A[1][i], A[0][i], gb_geo[j],
                                                           B[1][j], B[0][j])
                        dsd[row] = -d
                        if jac:
                            ga[row, :3] = n
                            gb[row, :3] = n
                            ga[row, 3:] = _cross(wa - A[0][i], n)
                            gb[row, 3:] = _cross(wb - B[0][j], n)
            off += m
        if cap_rows:
            rows = np.concatenate(cap_rows)
            args = [np.concatenate(a) for a in cap_args]
            d, wa, wb, n = capsule_pairs(*args)
            dsd[rows] = -d
            if jac:
                ga[rows, :3] = n
                gb[rows, :3] = n
                ga[rows, 3:] = np.cross(wa - args[0], n)
                gb[rows, 3:] = np.cross(wb - args[4], n)
        out = []
        for f, xs, (A, B), o in zip(factors, xs_list, sides, offsets):
            m = len(f.pairs)
            r = f.margin + dsd[o:o + m]
            if not jac:
                out.append((r, None))
                continue
            I, J = f.pairs[:, 0], f.pairs[:, 1]
            JA, JB = A[2], B[2]
            g_a, g_b = ga[o:o + m], gb[o:o + m]
            Js = []
            for key, x in zip(f.keys, xs):
                blk = np.zeros((m, x.size))
                if key in JA:
                    blk += np.einsum("mi,min->mn", g_a, JA[key][I])
                if key in JB:
                    blk -= np.einsum("mi,min->mn", g_b, JB[key][J])
                Js.append(blk)
            out.append((r, Js))
        return out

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

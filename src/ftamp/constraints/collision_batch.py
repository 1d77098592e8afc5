"""Compiled, vectorised evaluation of a set of :class:`~ftamp.constraints.collision.Collision`
factors.

A :class:`CollisionBatch` is built once per set of factors (and variable sizes) and holds only
static index arrays:

* a *body table*: the collision bodies of every robot configuration used (one source per robot
  variable / waypoint, all of its bodies, evaluated with one batched
  ``Kinematics.collision_jacobians``), then the distinct chain bodies that depend on variables,
  then the constant chain bodies (evaluated once, at compile time);
* for every row (pair) of every factor: the table index of both bodies, bounding radii,
  ``margin + cull``, whether it takes the capsule–capsule pass, its coal geometries;
* *Jacobian pieces*: one ``6 × w`` block per (table body, variable) with the columns it can
  touch, zero-padded to a common width, and per (row, side, piece) the flat positions of those
  columns in one buffer that holds every factor's dense Jacobian blocks.

Per evaluation the Python work is per *source* (robot configuration, variable chain body) and
per near non-capsule pair (one coal call each), not per factor: positions are gathered by fancy
indexing, the broad phase and the capsule pass run on all rows at once, the Jacobian rows are
one einsum per side, scattered into the buffer with the precomputed positions; the factors'
outputs are views into the residual vector and the buffer.

The numbers are the same as the per-factor evaluation (``Collision._evaluate_many_reference``):
the same formulas row by row, the same rows sent to coal (a factor takes the capsule pass only
when all its bodies are capsules).
"""

from __future__ import annotations

from collections import OrderedDict

import numpy as np

from ftamp.constraints._capsules import box_bounds, capsule_pairs
from ftamp.constraints.chain import Const, PoseVar, RobotFrame, evaluate_chain, robot_kinematics
from ftamp.errors import NLPStructureError
from ftamp.nlp.factor import EvalContext

__all__ = ["CollisionBatch", "batch_for", "robot_bodies_raw"]

#: compiled batches of recently evaluated factor sets (keys: the factors' ids)
_CACHE: OrderedDict = OrderedDict()
_CACHE_SIZE = 32


def robot_bodies_raw(robot, key, waypoint, x: np.ndarray, jac: bool, ctx: EvalContext):
    """Positions (N,3), rotations (N,3,3) and Jacobians (N,6,nq) — w.r.t. the configuration of
    this waypoint only, not padded to the trajectory — of all collision bodies of ``robot``,
    cached in the evaluation context."""
    ck = ("robot_bodies_raw", id(robot), key, waypoint, jac)
    c = ctx.cache
    out = c.get(ck)
    if out is not None:
        return out
    if not jac:
        out = c.get(("robot_bodies_raw", id(robot), key, waypoint, True))
        if out is not None:
            return out
    n = robot.nq
    q = x if waypoint is None else x[waypoint * n:(waypoint + 1) * n]
    kin = robot_kinematics(robot, key if waypoint is None else (key, waypoint), q, jac, ctx)
    if jac:
        out = kin.collision_jacobians()
    else:
        out = kin.collision_poses() + (None,)
    c[ck] = out
    return out


def _chain_columns(chain) -> dict:
    """Per variable key of a chain: the column range [c0, c1) its Jacobian can be non-zero in."""
    cols: dict = {}
    for e in chain:
        if isinstance(e, PoseVar):
            rng = (0, 6)
        elif isinstance(e, RobotFrame):
            n = e.robot.nq
            rng = (0, n) if e.waypoint is None else (e.waypoint * n, (e.waypoint + 1) * n)
        else:
            continue
        if e.key in cols:
            a, b = cols[e.key]
            rng = (min(a, rng[0]), max(b, rng[1]))
        cols[e.key] = rng
    return cols


class CollisionBatch:
    """Static index arrays for evaluating ``factors`` (Collision instances) all at once."""

    def __init__(self, factors, sizes: dict[str, int]):
        self.factors = tuple(factors)
        self.sizes = dict(sizes)
        # -- where each variable's value comes from: (key, factor index, argument position)
        fetch: dict[str, tuple[int, int]] = {}
        for fi, f in enumerate(self.factors):
            for pos, k in enumerate(f.keys):
                fetch.setdefault(k, (fi, pos))
        self.fetch = tuple((k, fi, pos) for k, (fi, pos) in fetch.items())

        # -- body table: robot sources, variable chain bodies, constant chain bodies
        robot_src: dict[tuple, int] = {}
        self.robot_sources: list[tuple] = []  # (robot, key, waypoint, offset, nb)
        var_bodies: dict[int, object] = {}
        const_bodies: dict[int, object] = {}
        for f in self.factors:
            for b in f.bodies_a + f.bodies_b:
                rb = b.robot_body
                if rb is not None:
                    el = rb[0]
                    sk = (id(el.robot), el.key, el.waypoint)
                    if sk not in robot_src:
                        robot_src[sk] = len(self.robot_sources)
                        self.robot_sources.append((el.robot, el.key, el.waypoint))
                elif any(isinstance(e, (PoseVar, RobotFrame)) for e in b.chain):
                    var_bodies.setdefault(id(b), b)
                else:
                    const_bodies.setdefault(id(b), b)
        off = 0
        src_off = []
        srcs = []
        for robot, key, wp in self.robot_sources:
            nb = len(robot._body_frame_ids)
            srcs.append((robot, key, wp, off, nb))
            src_off.append(off)
            off += nb
        self.robot_sources = srcs
        self.n_robot = off
        table: dict[int, int] = {}
        self.var_bodies = list(var_bodies.values())
        for b in self.var_bodies:
            table[id(b)] = off
            off += 1
        self.n_var = len(self.var_bodies)
        self.const_bodies = list(const_bodies.values())
        for b in self.const_bodies:
            table[id(b)] = off
            off += 1
        self.n_table = off
        if self.const_bodies:
            ctx = EvalContext(False)
            ces = [evaluate_chain(b.chain, {}, False, ctx) for b in self.const_bodies]
            self.const_p = np.array([c.p for c in ces]).reshape(-1, 3)
            self.const_R = np.array([c.R for c in ces]).reshape(-1, 3, 3)
        else:
            self.const_p = np.zeros((0, 3))
            self.const_R = np.zeros((0, 3, 3))

        def tindex(b) -> int:
            rb = b.robot_body
            if rb is not None:
                el, i = rb
                return src_off[robot_src[(id(el.robot), el.key, el.waypoint)]] + i
            return table[id(b)]

        # -- Jacobian pieces: per table body and variable, (key, c0, c1)
        pieces: list[tuple[str, int, int]] = []
        body_pieces: dict[int, list[int]] = {}  # table index -> piece indices
        for robot, key, wp, o, nb in self.robot_sources:
            n = robot.nq
            c0 = 0 if wp is None else wp * n
            for i in range(nb):
                body_pieces[o + i] = [len(pieces)]
                pieces.append((key, c0, c0 + n))
        self.var_pieces: list[tuple[int, int, str, int, int]] = []  # (piece, var body, key, c0, c1)
        for vi, b in enumerate(self.var_bodies):
            lst = []
            for k, (c0, c1) in _chain_columns(b.chain).items():
                self.var_pieces.append((len(pieces), vi, k, c0, c1))
                lst.append(len(pieces))
                pieces.append((k, c0, c1))
            body_pieces[self.n_robot + vi] = lst
        for ci in range(len(self.const_bodies)):
            body_pieces[self.n_robot + self.n_var + ci] = []
        self.n_pieces = len(pieces)
        for k, c0, c1 in pieces:
            if k not in self.sizes or c1 > self.sizes[k]:
                raise NLPStructureError(f"Collision: variable '{k}' has size {self.sizes.get(k)}, "
                                        f"a collision body needs columns up to {c1}")
        self.width = max([c1 - c0 for _, c0, c1 in pieces], default=1)
        W = self.width

        # -- rows, residual slices and Jacobian block layout
        ta, tb, ra, rb_, mc, marg, cap = [], [], [], [], [], [], []
        hxa, hxb, bxa, bxb = [], [], [], []
        cLa, cra, cLb, crb = [], [], [], []
        self.geo_a: list = []
        self.geo_b: list = []
        self.row_off = []
        self.block_layout = []  # per factor: [(base, m, n)] per key
        contrib = {0: ([], [], []), 1: ([], [], [])}  # side -> rows, pieces, dest (per factor)
        keys_all = sorted({k for k, _, _ in pieces})
        key_id = {k: i for i, k in enumerate(keys_all)}
        p_key = np.array([key_id[k] for k, _, _ in pieces], dtype=np.int64)
        p_c0 = np.array([c0 for _, c0, _ in pieces], dtype=np.int64)
        p_c1 = np.array([c1 for _, _, c1 in pieces], dtype=np.int64)
        p_count = np.zeros(self.n_table, dtype=np.int64)
        p_start = np.zeros(self.n_table, dtype=np.int64)
        for t, lst in body_pieces.items():
            p_count[t] = len(lst)
            p_start[t] = lst[0] if lst else 0
        kb0 = np.zeros(len(keys_all), dtype=np.int64)
        kn = np.zeros(len(keys_all), dtype=np.int64)
        arW = np.arange(W, dtype=np.int64)
        row = 0
        base = 0
        for f in self.factors:
            I, J = f.pairs[:, 0], f.pairs[:, 1]
            m = len(I)
            self.row_off.append(row)
            tA = np.array([tindex(b) for b in f.bodies_a], dtype=np.int64)
            tB = np.array([tindex(b) for b in f.bodies_b], dtype=np.int64)
            ta.append(tA[I])
            tb.append(tB[J])
            ra.append(f._radii[0][I])
            rb_.append(f._radii[1][J])
            (ha, ba), (hb, bb) = f._boxes
            for lst, v in zip((hxa, bxa, hxb, bxb), (ha[I], ba[I], hb[J], bb[J])):
                lst.append(v)
            mc.append(np.full(m, f.margin + f.cull))
            marg.append(np.full(m, f.margin))
            is_cap = f._capsules is not None
            cap.append(np.full(m, is_cap))
            if is_cap:
                (La, rca), (Lb, rcb) = f._capsules
                cLa.append(La[I]); cra.append(rca[I]); cLb.append(Lb[J]); crb.append(rcb[J])
            else:
                z = np.zeros(m)
                cLa.append(z); cra.append(z); cLb.append(z); crb.append(z)
            self.geo_a.extend(f._geo_a[i] for i in I.tolist())
            self.geo_b.extend(f._geo_b[j] for j in J.tolist())
            layout = []
            kbase = {}
            for k in f.keys:
                n = self.sizes[k]
                kbase[k] = (base, n)
                layout.append((base, m, n))
                base += m * n
            self.block_layout.append(layout)
            for k, (b0, n) in kbase.items():
                if k not in key_id:
                    continue
                kb0[key_id[k]] = b0
                kn[key_id[k]] = n
            for side, T in ((0, tA[I]), (1, tB[J])):
                cnt = p_count[T]
                total = int(cnt.sum())
                if not total:
                    continue
                loc = np.repeat(np.arange(m, dtype=np.int64), cnt)
                within = np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(cnt) - cnt, cnt)
                pc = np.repeat(p_start[T], cnt) + within
                kid = p_key[pc]
                cols = p_c0[pc][:, None] + arW
                dest = np.where(cols < p_c1[pc][:, None],
                                kb0[kid][:, None] + (loc * kn[kid])[:, None] + cols, -1)
                contrib[side][0].append(row + loc)
                contrib[side][1].append(pc)
                contrib[side][2].append(dest)
            row += m
        self.n_rows = row
        self.buf_size = base
        trash = base
        self.ta = np.concatenate(ta) if ta else np.zeros(0, np.int64)
        self.tb = np.concatenate(tb) if tb else np.zeros(0, np.int64)
        self.rad_a = np.concatenate(ra)
        self.rad_b = np.concatenate(rb_)
        self.mc = np.concatenate(mc)
        self.margin = np.concatenate(marg)
        self.half_a = np.concatenate(hxa).reshape(-1, 3)
        self.half_b = np.concatenate(hxb).reshape(-1, 3)
        self.box_a = np.concatenate(bxa).astype(bool)
        self.box_b = np.concatenate(bxb).astype(bool)
        capm = np.concatenate(cap).astype(bool)
        self.cap = capm
        self.noncap = ~capm
        self.cap_La = np.concatenate(cLa)
        self.cap_ra = np.concatenate(cra)
        self.cap_Lb = np.concatenate(cLb)
        self.cap_rb = np.concatenate(crb)
        self.contrib = []
        for side in (0, 1):
            rows_s, p_s, d_s = contrib[side]
            rows_s = np.concatenate(rows_s) if rows_s else np.zeros(0, np.int64)
            p_s = np.concatenate(p_s) if p_s else np.zeros(0, np.int64)
            d_s = np.concatenate(d_s) if d_s else np.zeros((0, W), np.int64)
            d_s[d_s < 0] = trash
            self.contrib.append((rows_s, p_s, d_s))

    def __repr__(self) -> str:
        return (f"CollisionBatch({len(self.factors)} factors, {self.n_rows} rows, "
                f"{self.n_table} bodies, {self.n_pieces} Jacobian pieces)")

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, vals: dict, jac: bool, ctx: EvalContext):
        """(r, Js) per factor, for the variable values ``vals`` (key → array)."""
        from ftamp.constraints.collision import _signed_distance_rt, body_pose

        W = self.width
        P_parts, R_parts = [], []
        if jac:
            JP = np.zeros((self.n_pieces, 6, W))
        for robot, key, wp, o, nb in self.robot_sources:
            pos, rot, J = robot_bodies_raw(robot, key, wp, vals[key], jac, ctx)
            P_parts.append(pos)
            R_parts.append(rot)
            if jac:
                JP[o:o + nb, :, :J.shape[2]] = J
        if self.var_bodies:
            ces = [body_pose(b, vals, jac, ctx) for b in self.var_bodies]
            P_parts.append(np.array([c.p for c in ces]).reshape(-1, 3))
            R_parts.append(np.array([c.R for c in ces]).reshape(-1, 3, 3))
            if jac:
                for p, vi, k, c0, c1 in self.var_pieces:
                    JP[p, :, :c1 - c0] = ces[vi].J[k][:, c0:c1]
        P_parts.append(self.const_p)
        R_parts.append(self.const_R)
        P = np.concatenate(P_parts)
        R = np.concatenate(R_parts)
        ta, tb = self.ta, self.tb
        PA = P[ta]
        PB = P[tb]
        diff = PB - PA
        dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
        lb = dist - self.rad_a - self.rad_b
        near = lb <= self.mc
        # a box's bounding sphere is loose (a table's is metres wide): for near rows with a box,
        # the distance of the other body's origin to the box bounds again
        rows = np.flatnonzero(near & (self.box_a | self.box_b))
        if rows.size:
            ia = ta[rows]
            ib = tb[rows]
            bnd = box_bounds(PA[rows], R[ia], self.half_a[rows], self.box_a[rows],
                             self.rad_a[rows], PB[rows], R[ib], self.half_b[rows],
                             self.box_b[rows], self.rad_b[rows])
            near[rows[bnd > self.mc[rows]]] = False
        # rows proved apart: an inactive inequality at −cull (the residual where exact rows
        # start), constant, no Jacobian; near rows get exact distances and normals below
        dsd = -self.mc.copy()
        if jac:
            M = len(dist)
            ga = np.zeros((M, 6))
            gb = np.zeros((M, 6))
        rows = np.flatnonzero(near & self.noncap)
        if rows.size:
            ia = ta[rows]
            ib = tb[rows]
            geo_a, geo_b = self.geo_a, self.geo_b
            res = [_signed_distance_rt(geo_a[row], R[i], P[i], geo_b[row], R[j], P[j])
                   for row, i, j in zip(rows.tolist(), ia.tolist(), ib.tolist())]
            dsd[rows] = [-d for d, _, _, _ in res]
            if jac:
                n = np.array([r[3] for r in res])
                wa = np.array([r[1] for r in res])
                wb = np.array([r[2] for r in res])
                ga[rows, :3] = n
                gb[rows, :3] = n
                ga[rows, 3:] = np.cross(wa - PA[rows], n)
                gb[rows, 3:] = np.cross(wb - PB[rows], n)
        rows = np.flatnonzero(near & self.cap)
        if rows.size:
            ia = ta[rows]
            ib = tb[rows]
            pa, pb = PA[rows], PB[rows]
            d, wa, wb, n = capsule_pairs(pa, R[ia], self.cap_La[rows], self.cap_ra[rows],
                                         pb, R[ib], self.cap_Lb[rows], self.cap_rb[rows])
            dsd[rows] = -d
            if jac:
                ga[rows, :3] = n
                gb[rows, :3] = n
                ga[rows, 3:] = np.cross(wa - pa, n)
                gb[rows, 3:] = np.cross(wb - pb, n)
        r_all = self.margin + dsd
        offs = self.row_off
        if not jac:
            return [(r_all[o:o + f.dim], None) for f, o in zip(self.factors, offs)]
        buf = np.zeros(self.buf_size + 1)
        (rows_a, p_a, d_a), (rows_b, p_b, d_b) = self.contrib
        if rows_a.size:
            k = near[rows_a]   # only near rows have non-zero Jacobian rows
            buf[d_a[k]] = np.einsum("ci,ciw->cw", ga[rows_a[k]], JP[p_a[k]])
        if rows_b.size:
            k = near[rows_b]
            buf[d_b[k]] -= np.einsum("ci,ciw->cw", gb[rows_b[k]], JP[p_b[k]])
        out = []
        for f, o, layout in zip(self.factors, offs, self.block_layout):
            out.append((r_all[o:o + f.dim], [buf[b:b + m * n].reshape(m, n) for b, m, n in layout]))
        return out


def batch_for(factors, xs_list) -> tuple[CollisionBatch, dict]:
    """The compiled batch of ``factors`` (built on first use, cached on the factors' ids and the
    variables' sizes) and the variable values ``{key: array}`` gathered from ``xs_list``."""
    single = len(factors) == 1
    if single:  # kept on the factor itself: evaluating factors one by one never thrashes
        ck = None
        batch = factors[0]._batch
    else:
        ck = tuple(map(id, factors))
        batch = _CACHE.get(ck)
    if batch is not None:
        vals = {k: xs_list[fi][pos] for k, fi, pos in batch.fetch}
        sizes = batch.sizes
        if all(np.size(v) == sizes[k] for k, v in vals.items()):
            if not single:
                _CACHE.move_to_end(ck)
            return batch, vals
    sizes = {}
    vals = {}
    for f, xs in zip(factors, xs_list):
        for k, x in zip(f.keys, xs):
            if k not in vals:
                vals[k] = x
                sizes[k] = int(np.size(x))
    batch = CollisionBatch(factors, sizes)
    if single:
        factors[0]._batch = batch
    else:
        _CACHE[ck] = batch
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    return batch, vals

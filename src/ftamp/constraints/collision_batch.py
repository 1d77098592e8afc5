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
from typing import NamedTuple

import numpy as np

from ftamp.constraints._capsules import signed_distances_rt, box_bounds, capsule_pairs
from ftamp.constraints.chain import ChainSet, PoseVar, RobotFrame, evaluate_chain, robot_kinematics
from ftamp.errors import NLPStructureError
from ftamp.nlp.factor import EvalContext

__all__ = ["CollisionBatch", "batch_for", "compiled_batch", "robot_bodies_raw"]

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


def _value_sources(factors) -> tuple:
    """Where each variable's value comes from: (key, factor index, argument position) of the
    variable's first use, in order of first use."""
    fetch: dict[str, tuple[int, int]] = {}
    for fi, f in enumerate(factors):
        for pos, k in enumerate(f.keys):
            fetch.setdefault(k, (fi, pos))
    return tuple((k, fi, pos) for k, (fi, pos) in fetch.items())


def _source_key(el) -> tuple:
    """The robot configuration a robot-frame element is evaluated at."""
    return (id(el.robot), el.key, el.waypoint)


def _sort_bodies(factors):
    """The bodies of ``factors`` by how they are evaluated, each kind in order of first use:
    ``robot_src`` (source key → index in ``sources``) and ``sources`` (robot, key, waypoint),
    the robot configurations whose collision bodies are used; the distinct chain bodies that
    depend on variables; the distinct constant chain bodies."""
    robot_src: dict[tuple, int] = {}
    sources: list[tuple] = []
    var_bodies: dict[int, object] = {}
    const_bodies: dict[int, object] = {}
    for f in factors:
        for b in f.bodies_a + f.bodies_b:
            rb = b.robot_body
            if rb is not None:
                el = rb[0]
                sk = _source_key(el)
                if sk not in robot_src:
                    robot_src[sk] = len(sources)
                    sources.append((el.robot, el.key, el.waypoint))
            elif any(isinstance(e, (PoseVar, RobotFrame)) for e in b.chain):
                var_bodies.setdefault(id(b), b)
            else:
                const_bodies.setdefault(id(b), b)
    return robot_src, sources, list(var_bodies.values()), list(const_bodies.values())


def _constant_body_poses(bodies) -> tuple[np.ndarray, np.ndarray]:
    """Positions (N,3) and rotations (N,3,3) of constant chain bodies, evaluated once."""
    if not bodies:
        return np.zeros((0, 3)), np.zeros((0, 3, 3))
    ctx = EvalContext(False)
    ces = [evaluate_chain(b.chain, {}, False, ctx) for b in bodies]
    return np.array([c.p for c in ces]).reshape(-1, 3), np.array([c.R for c in ces]).reshape(-1, 3, 3)


def _side_rows(factors, counts: np.ndarray, bodies_of, col: int) -> np.ndarray:
    """Per row of all ``factors`` (``counts`` rows each): the index of its body on one side
    (column ``col`` of the pairs) in the list of every factor's bodies of that side."""
    F = len(factors)
    nb = np.array([len(bodies_of(f)) for f in factors], dtype=np.int64)
    off = np.zeros(F, dtype=np.int64)
    if F:
        off[1:] = np.cumsum(nb)[:-1]
    local = (np.concatenate([f.pairs[:, col] for f in factors]) if F
             else np.zeros(0, np.int64))
    return np.repeat(off, counts) + local


def _per_body(factors, get, width=None) -> np.ndarray:
    """``get(f)`` (one entry per body of a side, or ``width`` per body) of every factor,
    concatenated."""
    parts = [np.asarray(get(f)) for f in factors]
    if not parts:
        return np.zeros((0,) if width is None else (0, width))
    out = np.concatenate(parts)
    return out if width is None else out.reshape(-1, width)


class _RowLayout(NamedTuple):
    """The rows of all factors, factor after factor: per factor its row count and first row,
    per row its factor and its body on side a / b in the concatenated bodies of that side."""
    counts: np.ndarray
    offsets: np.ndarray
    factor: np.ndarray
    body_a: np.ndarray
    body_b: np.ndarray


class _PieceArrays(NamedTuple):
    """The Jacobian pieces as arrays: per piece its key's id and its columns [c0, c1); per
    table body the number of its pieces and the first of them (a body's pieces are
    consecutive)."""
    key: np.ndarray
    c0: np.ndarray
    c1: np.ndarray
    count: np.ndarray
    start: np.ndarray


class _BlockStarts:
    """The buffer start and column count of the Jacobian blocks of (factor, key) pairs whose key
    has pieces, looked up by the code ``factor * K + key id``."""

    def __init__(self, codes: list[int], starts: list[int], widths: list[int], K: int):
        codes_arr = np.array(codes, dtype=np.int64)
        self.order = np.argsort(codes_arr, kind="stable")
        self.codes_sorted = codes_arr[self.order]
        self.start = np.array(starts, dtype=np.int64)
        self.width = np.array(widths, dtype=np.int64)
        self.K = K

    def find(self, factor: np.ndarray, key: np.ndarray) -> np.ndarray:
        """The block index of each (factor, key id)."""
        return self.order[np.searchsorted(self.codes_sorted, factor * self.K + key)]


class CollisionBatch:
    """Static index arrays for evaluating ``factors`` (Collision instances) all at once."""

    def __init__(self, factors, sizes: dict[str, int]):
        self.factors = tuple(factors)
        self.sizes = dict(sizes)
        self.fetch = _value_sources(self.factors)
        robot_src, sources, var_bodies, const_bodies = _sort_bodies(self.factors)
        table = self._lay_out_body_table(sources, var_bodies, const_bodies)
        self.const_p, self.const_R = _constant_body_poses(self.const_bodies)
        pieces, body_pieces = self._lay_out_jacobian_pieces()
        rows = self._lay_out_rows()
        self._gather_row_geometry(rows, robot_src, table)
        key_id = {k: i for i, k in enumerate(sorted({k for k, _, _ in pieces}))}
        blocks = self._lay_out_jacobian_blocks(rows.counts, key_id)
        piece_arrays = self._piece_arrays(pieces, body_pieces, key_id)
        # per side, one entry per (row, Jacobian piece of that row's body)
        self.contrib = [self._side_contributions(T, rows, piece_arrays, blocks)
                        for T in (self.ta, self.tb)]

    # ------------------------------------------------------------------ compilation steps
    def _lay_out_body_table(self, sources, var_bodies, const_bodies) -> dict[int, int]:
        """The body table: all collision bodies of each robot source, then the variable chain
        bodies, then the constant ones. Sets ``robot_sources`` (robot, key, waypoint, offset,
        number of bodies), ``n_robot``, ``var_bodies``, ``n_var``, ``var_chains``,
        ``const_bodies``, ``n_table``; returns the table index of each chain body (by id)."""
        off = 0
        self.robot_sources = []
        for robot, key, wp in sources:
            nb = len(robot._body_frame_ids)
            self.robot_sources.append((robot, key, wp, off, nb))
            off += nb
        self.n_robot = off
        table: dict[int, int] = {}
        self.var_bodies = var_bodies
        for b in self.var_bodies:
            table[id(b)] = off
            off += 1
        self.n_var = len(self.var_bodies)
        self.var_chains = ChainSet([b.chain for b in self.var_bodies])
        self.const_bodies = const_bodies
        for b in self.const_bodies:
            table[id(b)] = off
            off += 1
        self.n_table = off
        return table

    def _table_indices(self, bodies, robot_src: dict, table: dict) -> np.ndarray:
        """The body-table index of each of ``bodies``."""
        out = []
        for b in bodies:
            rb = b.robot_body
            if rb is not None:
                el, i = rb
                out.append(self.robot_sources[robot_src[_source_key(el)]][3] + i)
            else:
                out.append(table[id(b)])
        return np.array(out, dtype=np.int64)

    def _lay_out_jacobian_pieces(self) -> tuple[list[tuple[str, int, int]], dict[int, list[int]]]:
        """One piece (key, c0, c1) per (table body, variable) with the columns its Jacobian can
        touch: one per robot body, one per key of a variable chain body, none for constant
        bodies. Sets ``var_pieces`` (piece, var body, key, c0, c1), ``n_pieces`` and ``width``
        (the widest piece); returns the pieces and, per table index, its piece indices."""
        pieces: list[tuple[str, int, int]] = []
        body_pieces: dict[int, list[int]] = {}
        for robot, key, wp, o, nb in self.robot_sources:
            n = robot.nq
            c0 = 0 if wp is None else wp * n
            for i in range(nb):
                body_pieces[o + i] = [len(pieces)]
                pieces.append((key, c0, c0 + n))
        self.var_pieces: list[tuple[int, int, str, int, int]] = []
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
        return pieces, body_pieces

    def _lay_out_rows(self) -> _RowLayout:
        """The rows (pairs) of all factors, factor after factor; sets ``row_off``."""
        facs = self.factors
        F = len(facs)
        counts = np.array([len(f.pairs) for f in facs], dtype=np.int64)
        row_off = np.zeros(F, dtype=np.int64)
        if F:
            row_off[1:] = np.cumsum(counts)[:-1]
        self.row_off = row_off.tolist()
        frow = np.repeat(np.arange(F, dtype=np.int64), counts)
        return _RowLayout(counts, row_off, frow,
                          _side_rows(facs, counts, lambda f: f.bodies_a, 0),
                          _side_rows(facs, counts, lambda f: f.bodies_b, 1))

    def _gather_row_geometry(self, rows: _RowLayout, robot_src: dict, table: dict) -> None:
        """Per row: both bodies' table indices (``ta``, ``tb``), bounding radii, box half
        extents and flags, ``margin + cull`` and ``margin``, whether it takes the capsule pass
        (``cap``, ``noncap``) with the capsules' lengths and radii, and its coal geometries."""
        facs = self.factors
        fa, fb, ms = rows.body_a, rows.body_b, rows.counts
        M = int(ms.sum())
        self.ta = self._table_indices([b for f in facs for b in f.bodies_a], robot_src, table)[fa] \
            if M else np.zeros(0, np.int64)
        self.tb = self._table_indices([b for f in facs for b in f.bodies_b], robot_src, table)[fb] \
            if M else np.zeros(0, np.int64)
        self.rad_a = _per_body(facs, lambda f: f._radii[0])[fa]
        self.rad_b = _per_body(facs, lambda f: f._radii[1])[fb]
        self.half_a = _per_body(facs, lambda f: f._boxes[0][0], 3)[fa]
        self.half_b = _per_body(facs, lambda f: f._boxes[1][0], 3)[fb]
        self.box_a = _per_body(facs, lambda f: f._boxes[0][1]).astype(bool)[fa]
        self.box_b = _per_body(facs, lambda f: f._boxes[1][1]).astype(bool)[fb]
        self.mc = np.repeat(np.array([f.margin + f.cull for f in facs]), ms)
        self.margin = np.repeat(np.array([f.margin for f in facs]), ms)
        def caps(side, j):
            return _per_body(facs, lambda f: f._capsules[side][j])

        self.cap = caps(0, 2).astype(bool)[fa] & caps(1, 2).astype(bool)[fb]
        self.noncap = ~self.cap
        self.cap_La = caps(0, 0)[fa]
        self.cap_ra = caps(0, 1)[fa]
        self.cap_Lb = caps(1, 0)[fb]
        self.cap_rb = caps(1, 1)[fb]
        geo_a = [g for f in facs for g in f._geo_a]
        geo_b = [g for f in facs for g in f._geo_b]
        self.geo_a = [geo_a[i] for i in fa.tolist()]
        self.geo_b = [geo_b[j] for j in fb.tolist()]

    def _lay_out_jacobian_blocks(self, counts: np.ndarray, key_id: dict[str, int]) -> _BlockStarts:
        """Per factor and key, its dense (rows × size) block in one flat buffer, row-major,
        factor after factor: sets ``block_layout`` ((start, rows, columns) per factor and key),
        ``n_rows`` and ``buf_size``; returns the starts of the blocks of keys with pieces."""
        K = max(len(key_id), 1)
        self.block_layout = []
        codes, starts, widths = [], [], []
        base = 0
        for fi, f in enumerate(self.factors):
            m = int(counts[fi])
            layout = []
            for k in f.keys:
                n = self.sizes[k]
                layout.append((base, m, n))
                if k in key_id:
                    codes.append(fi * K + key_id[k])
                    starts.append(base)
                    widths.append(n)
                base += m * n
            self.block_layout.append(layout)
        self.n_rows = int(counts.sum())
        self.buf_size = base
        return _BlockStarts(codes, starts, widths, K)

    def _piece_arrays(self, pieces, body_pieces: dict[int, list[int]],
                      key_id: dict[str, int]) -> _PieceArrays:
        """The pieces and each table body's pieces as index arrays."""
        count = np.zeros(self.n_table, dtype=np.int64)
        start = np.zeros(self.n_table, dtype=np.int64)
        for t, lst in body_pieces.items():
            count[t] = len(lst)
            start[t] = lst[0] if lst else 0
        return _PieceArrays(np.array([key_id[k] for k, _, _ in pieces], dtype=np.int64),
                            np.array([c0 for _, c0, _ in pieces], dtype=np.int64),
                            np.array([c1 for _, _, c1 in pieces], dtype=np.int64),
                            count, start)

    def _side_contributions(self, T: np.ndarray, rows: _RowLayout, pieces: _PieceArrays,
                            blocks: _BlockStarts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For one side (``T``: each row's table body on it), one entry per (row, Jacobian
        piece of that row's body): the row, the piece and the buffer positions of the piece's
        ``width`` columns in the row's block of the piece's key (the scratch entry
        ``buf_size`` beyond the piece's own columns)."""
        W = self.width
        cnt = pieces.count[T]
        total = int(cnt.sum())
        if not total:
            return (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, W), np.int64))
        loc = np.repeat(np.arange(self.n_rows, dtype=np.int64), cnt)
        within = np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        pc = np.repeat(pieces.start[T], cnt) + within
        fr = rows.factor[loc]
        at = blocks.find(fr, pieces.key[pc])
        lrow = loc - rows.offsets[fr]
        cols = pieces.c0[pc][:, None] + np.arange(W, dtype=np.int64)
        dest = np.where(cols < pieces.c1[pc][:, None],
                        blocks.start[at][:, None] + (lrow * blocks.width[at])[:, None] + cols,
                        self.buf_size)
        return (loc, pc, dest)

    def __repr__(self) -> str:
        return (f"CollisionBatch({len(self.factors)} factors, {self.n_rows} rows, "
                f"{self.n_table} bodies, {self.n_pieces} Jacobian pieces)")

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, vals: dict, jac: bool, ctx: EvalContext):
        """(r, Js) per factor, for the variable values ``vals`` (key → array): views into the
        arrays of :meth:`evaluate_flat`."""
        r_all, buf = self.evaluate_flat(vals, jac, ctx)
        offs = self.row_off
        if not jac:
            return [(r_all[o:o + f.dim], None) for f, o in zip(self.factors, offs)]
        out = []
        for f, o, layout in zip(self.factors, offs, self.block_layout):
            out.append((r_all[o:o + f.dim], [buf[b:b + m * n].reshape(m, n) for b, m, n in layout]))
        return out

    def evaluate_flat(self, vals: dict, jac: bool, ctx: EvalContext):
        """The residuals of all rows (factor after factor, ``row_off``) and, if ``jac``, the
        flat buffer of every factor's dense Jacobian blocks (``block_layout``: per factor and
        key, (start, rows, columns), row-major; one extra entry at ``buf_size``, scratch)."""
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
            ces = self.var_chains.evaluate(vals, jac, ctx)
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
            rl = rows.tolist()
            d, wa, wb, n = signed_distances_rt([geo_a[r] for r in rl], [geo_b[r] for r in rl],
                                               ia.tolist(), ib.tolist(), R, P)
            dsd[rows] = -d
            if jac:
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
        if not jac:
            return r_all, None
        buf = np.zeros(self.buf_size + 1)
        (rows_a, p_a, d_a), (rows_b, p_b, d_b) = self.contrib
        if rows_a.size:
            k = near[rows_a]   # only near rows have non-zero Jacobian rows
            buf[d_a[k]] = np.einsum("ci,ciw->cw", ga[rows_a[k]], JP[p_a[k]])
        if rows_b.size:
            k = near[rows_b]
            buf[d_b[k]] -= np.einsum("ci,ciw->cw", gb[rows_b[k]], JP[p_b[k]])
        return r_all, buf


def compiled_batch(factors, sizes: dict[str, int]) -> CollisionBatch:
    """The compiled batch of ``factors`` for these variable sizes, from the cache when the same
    factors were compiled before with the same sizes."""
    ck = tuple(map(id, factors))
    batch = _CACHE.get(ck)
    if batch is not None and all(batch.sizes.get(k) == n for k, n in sizes.items()):
        _CACHE.move_to_end(ck)
        return batch
    batch = CollisionBatch(factors, sizes)
    _CACHE[ck] = batch
    while len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return batch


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
    if single:
        batch = factors[0]._batch = CollisionBatch(factors, sizes)
    else:
        batch = compiled_batch(factors, sizes)
    return batch, vals

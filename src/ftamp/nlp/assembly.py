"""Flat vector layout and sparse Jacobian assembly of a factored NLP.

The sparsity pattern is computed once per structure: each factor owns a contiguous block of rows,
and each (factor, variable) pair a dense block whose entries are written into a fixed slice of
the CSR data array. Refilling the Jacobian is one copy per block, no index arithmetic.

Factor classes with a compiled batch (``compile_batch``: collisions) are evaluated all at once,
their rows and Jacobian entries scattered with destinations computed when the assembly is built;
compaction wrappers (:class:`~ftamp.nlp.compact.BoundFactor`) that map arguments one to one are
looked through, so a compacted graph costs what the original does. ``batched=False`` evaluates
every factor on its own (the reference: the same numbers).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ftamp.errors import NLPStructureError
from ftamp.nlp.factor import EvalContext, Kind
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.values import Values

__all__ = ["Assembly", "Evaluation"]


@dataclass
class Evaluation:
    """Residuals (all factors stacked) and, if asked, the Jacobian as CSR."""

    r: np.ndarray          #: residuals of every factor, stacked in factor order
    J: sp.csr_matrix | None  #: the Jacobian (a dense array for a dense assembly); None if not asked
    bad_factor: int = -1  #: index of the first factor that produced NaN/inf (-1: none)


class Assembly:
    """Layout of a :class:`FactoredNLP` as one vector ``x`` and one residual ``r``."""

    def __init__(self, nlp: FactoredNLP, dense: bool | None = None, batched: bool = True):
        """``dense``: a dense Jacobian (default: for small problems); ``batched=False``: every
        factor evaluated on its own (the reference for the compiled batches and
        ``evaluate_many`` groups, which give the same numbers)."""
        self.nlp = nlp
        self.variables = nlp.variables
        self.factors = nlp.factors
        self.offset: dict[str, int] = {}
        o = 0
        for v in self.variables:
            self.offset[v.key] = o
            o += v.dim
        self.n = o
        rows0 = []
        m = 0
        for f in self.factors:
            rows0.append(m)
            m += f.dim
        self.m = m
        self.row0 = np.array(rows0, dtype=int)
        kinds = np.empty(m, dtype=np.int8)
        code = {Kind.EQ: 0, Kind.INEQ: 1, Kind.COST: 2}
        for f, r0 in zip(self.factors, rows0):
            if f.kind is Kind.MIXED:
                kinds[r0:r0 + f.n_eq] = 0
                kinds[r0 + f.n_eq:r0 + f.dim] = 1
            else:
                kinds[r0:r0 + f.dim] = code[f.kind]
        self.eq_rows = np.flatnonzero(kinds == 0)
        self.ineq_rows = np.flatnonzero(kinds == 1)
        self.cost_rows = np.flatnonzero(kinds == 2)
        # Per-factor variable slices and the fixed position of every Jacobian block in CSR data.
        self._slices: list[list[slice]] = []
        rr, cc, blocks = [], [], []
        pos = 0
        self._cols: list[list] = []   # per factor, per block: column subset (or None)
        for f, r0 in zip(self.factors, rows0):
            sl = []
            jc = f.jacobian_columns()
            cols_f = []
            for j, k in enumerate(f.keys):
                c0 = self.offset[k]
                d = self.nlp.variable(k).dim
                sl.append(slice(c0, c0 + d))
                cj = None if jc is None else jc[j]
                if cj is not None:
                    cj = np.asarray(cj, dtype=int)
                    if cj.size == d:
                        cj = None
                cols_f.append(cj)
                colidx = np.arange(c0, c0 + d) if cj is None else c0 + cj
                # row-major block: each row index repeated over the columns (np.meshgrid's
                # "ij" layout, without its per-call overhead on ~10⁵ blocks)
                rr.append(np.arange(r0, r0 + f.dim).repeat(colidx.size))
                cc.append(colidx[None, :].repeat(f.dim, axis=0).ravel())
                width = d if cj is None else cj.size
                blocks.append((pos, pos + f.dim * width, (f.dim, d)))
                pos += f.dim * width
            self._slices.append(sl)
            self._cols.append(cols_f)
        self.nnz = pos
        self._blocks = blocks
        self._factor_data = []  # (start, stop) of each factor's entries in block order
        bi = 0
        for f in self.factors:
            nb = len(f.keys)
            self._factor_data.append((blocks[bi][0], blocks[bi + nb - 1][1]))
            bi += nb
        rows = np.concatenate(rr) if rr else np.zeros(0, int)
        cols = np.concatenate(cc) if cc else np.zeros(0, int)
        # CSR structure once; `perm[j]` = position in block order of the j-th CSR entry.
        pattern = sp.csr_matrix((np.arange(1, pos + 1, dtype=float), (rows, cols)), shape=(m, self.n))
        pattern.sort_indices()
        self._indices = pattern.indices.copy()
        self._indptr = pattern.indptr.copy()
        self._perm = (pattern.data - 1).astype(np.int64)
        #: dense Jacobians for small problems: numpy/BLAS beats scipy.sparse's per-call overhead
        self.dense = dense if dense is not None else (self.n <= 400 and m * self.n <= 400_000)
        # Bounds and rotation-vector entries.
        lo, hi = nlp.bounds()
        self.lower, self.upper = lo, hi
        rot = []
        for v in self.variables:
            for a, b in v.rotvec_slices:
                rot.append(self.offset[v.key] + a)
        self.rotvec_starts = np.array(rot, dtype=int)
        self.n_evaluations = 0
        #: index of each factor's first Jacobian block in ``_blocks``
        self._block_start = np.cumsum([0] + [len(f.keys) for f in self.factors])[:-1].tolist()
        # factor classes compiled into one batch (``compile_batch``) whose residuals and
        # Jacobian entries are scattered straight into this assembly's arrays, then those
        # that evaluate all their instances at once (``evaluate_many``), then the rest
        self._direct = self._compile_direct() if batched else []
        done = {i for g in self._direct for i in g.factors}
        # one-to-one compaction wrappers of factors evaluated one by one: the wrapped factor is
        # called directly (arguments: variable slices or the fixed constants; its blocks
        # reordered), without the wrapper's argument and Jacobian mapping per call
        from ftamp.nlp.compact import BoundFactor

        self._unwrapped: dict[int, tuple] = {}
        for i, f in enumerate(self.factors):
            if (batched and i not in done and isinstance(f, BoundFactor)
                    and not hasattr(type(f.inner), "evaluate_many")):
                got = self._wrapped_args(i)
                if got is not None:
                    inner, spec = got
                    self._unwrapped[i] = (inner, tuple(spec), tuple(src[0] for src in f._src))
        groups: dict[type, list[int]] = {}
        for i, f in enumerate(self.factors):
            if (batched and i not in done and i not in self._unwrapped
                    and hasattr(type(f), "evaluate_many")):
                groups.setdefault(type(f), []).append(i)
        self._batched = [(cls, idx) for cls, idx in groups.items() if len(idx) > 1]
        self._rest = [i for i in range(len(self.factors)) if i not in done]

    def _wrapped_args(self, i: int) -> tuple | None:
        """(the factor that computes factor i, its argument sources: a slice of ``x`` or a fixed
        constant each), looking through a compaction wrapper that maps arguments one to one;
        None for a wrapper that merges arguments (its Jacobian blocks are summed)."""
        from ftamp.nlp.compact import BoundFactor

        f = self.factors[i]
        sl = self._slices[i]
        if not isinstance(f, BoundFactor):
            return f, list(sl)
        if not f._injective:
            return None
        return f.inner, [f._const[j] if p < 0 else sl[p] for j, p in enumerate(f._plan)]

    def _compile_direct(self) -> list:
        """Groups of factors of a class with ``compile_batch`` (as themselves or wrapped one-to-one
        by compaction), each with the destinations of its rows and Jacobian entries."""
        groups: dict[type, list[int]] = {}
        for i in range(len(self.factors)):
            got = self._wrapped_args(i)
            if got is not None and getattr(type(got[0]), "compile_batch", None) is not None:
                groups.setdefault(type(got[0]), []).append(i)
        out = []
        for cls, idx in groups.items():
            g = _DirectGroup.build(self, cls, idx)
            if g is not None:
                out.append(g)
        return out

    # -- vectors <-> values ---------------------------------------------------------------------
    def to_vector(self, values: Values) -> np.ndarray:
        x = np.empty(self.n)
        for v in self.variables:
            try:
                val = values[v.key]
            except KeyError:
                raise NLPStructureError(f"no value for variable '{v.key}'") from None
            if val.size != v.dim:
                raise NLPStructureError(f"value of '{v.key}' has size {val.size}, expected {v.dim}")
            x[self.offset[v.key]:self.offset[v.key] + v.dim] = val
        return x

    def to_values(self, x: np.ndarray) -> Values:
        out = Values()
        for v in self.variables:
            o = self.offset[v.key]
            out[v.key] = x[o:o + v.dim]
        return out

    # -- evaluation -----------------------------------------------------------------------------
    def evaluate(self, x: np.ndarray, jac: bool = True) -> Evaluation:
        """Residuals and (if ``jac``) the Jacobian: a dense array when ``self.dense``, else a new
        CSR matrix on the precomputed pattern (the solver keeps the accepted point's Jacobian
        while it evaluates trial points)."""
        self.n_evaluations += 1
        ctx = EvalContext(jac)
        r = np.empty(self.m)
        dense = self.dense
        if jac:
            # one scratch entry at the end of either, for the direct groups' dropped entries
            if dense:
                Jflat = np.zeros(self.m * self.n + 1)
                Jd = Jflat[:-1].reshape(self.m, self.n)
            else:
                data = np.empty(self.nnz + 1)
        blocks = self._blocks
        row0 = self.row0
        if self._direct:
            target = (Jflat if dense else data) if jac else None
            for g in self._direct:
                g.evaluate(x, r, target, jac, ctx)
        pre: dict[int, tuple] = {}
        for cls, idx in self._batched:
            outs = cls.evaluate_many([self.factors[i] for i in idx],
                                     [[x[s] for s in self._slices[i]] for i in idx], jac, ctx)
            for i, o in zip(idx, outs):
                pre[i] = o
        factors = self.factors
        unwrapped = self._unwrapped
        for fi in self._rest:
            f = factors[fi]
            sl = self._slices[fi]
            colsub = self._cols[fi]
            u = unwrapped.get(fi)
            if u is not None:
                inner, spec, order = u
                res, Jin = inner.evaluate([x[s] if s.__class__ is slice else s for s in spec],
                                          jac, ctx)
                if Jin is not None and len(Jin) != len(spec):
                    raise NLPStructureError(
                        f"factor {inner.name}: returned {len(Jin)} Jacobian blocks for "
                        f"{len(spec)} variables")
                Js = None if Jin is None else [Jin[i] for i in order]
            elif fi in pre:
                res, Js = pre[fi]
            else:
                res, Js = f.evaluate([x[s] for s in sl], jac, ctx)
            r0 = row0[fi]
            try:
                r[r0:r0 + f.dim] = res
            except ValueError:
                raise NLPStructureError(f"factor {f.name}: residual has shape {np.shape(res)}, "
                                        f"declared size {f.dim}") from None
            if jac:
                if Js is None or len(Js) != len(sl):
                    raise NLPStructureError(
                        f"factor {f.name}: returned {0 if Js is None else len(Js)} Jacobian blocks "
                        f"for {len(sl)} variables")
                bi = self._block_start[fi]
                for j, J in enumerate(Js):
                    a, b, shape = blocks[bi]
                    if np.shape(J) != shape:
                        raise NLPStructureError(
                            f"factor {f.name}: Jacobian block for '{f.keys[j]}' has shape "
                            f"{np.shape(J)}, expected {shape}")
                    if dense:
                        Jd[r0:r0 + f.dim, sl[j]] = J
                    elif colsub[j] is None:
                        data[a:b] = np.ravel(J)
                    else:
                        data[a:b] = np.asarray(J)[:, colsub[j]].ravel()
                    bi += 1
        bad = -1
        if not np.all(np.isfinite(r)):
            bad = self._first_bad_rows(~np.isfinite(r))
        Jm = None
        if jac:
            if dense:
                Jm = Jd
                if bad < 0 and not np.all(np.isfinite(Jd)):
                    bad = self._first_bad_rows(~np.all(np.isfinite(Jd), axis=1))
            else:
                if bad < 0 and not np.all(np.isfinite(data[:-1])):
                    for fi, (a, b) in enumerate(self._factor_data):
                        if not np.all(np.isfinite(data[a:b])):
                            bad = fi
                            break
                Jm = sp.csr_matrix((data[self._perm], self._indices, self._indptr),
                                   shape=(self.m, self.n), copy=False)
        return Evaluation(r, Jm, bad)

    def _first_bad_rows(self, rowmask: np.ndarray) -> int:
        row = int(np.flatnonzero(rowmask)[0])
        return int(np.searchsorted(self.row0, row, side="right") - 1)

    def factor_violations(self, r: np.ndarray) -> np.ndarray:
        """Per-factor violation: max |h| for equalities, max(g, 0) for inequalities, 0 for costs."""
        out = np.zeros(len(self.factors))
        for i, f in enumerate(self.factors):
            out[i] = f.violation(r[self.row0[i]:self.row0[i] + f.dim])
        return out

    def wrap_rotvecs(self, x: np.ndarray, threshold: float = 1.5 * np.pi) -> None:
        """In place: replace rotation vectors with angle > threshold by the equivalent one of
        angle 2π − θ (same rotation), keeping the chart away from its singularity at 2π."""
        for a in self.rotvec_starts:
            w = x[a:a + 3]
            th = float(np.linalg.norm(w))
            if th > threshold:
                k = np.floor((th + np.pi) / (2 * np.pi))
                x[a:a + 3] = w * (1.0 - 2 * np.pi * k / th)


class _DirectGroup:
    """Factors of one class evaluated through its compiled batch (``compile_batch``), the rows and
    Jacobian entries scattered into the assembly's arrays with destinations computed once.

    A factor takes part as itself or wrapped by compaction (:class:`~ftamp.nlp.compact.
    BoundFactor`) when the wrapper maps its arguments one to one (no Jacobians to sum): an inner
    argument is then either a constant (a fixed variable; its Jacobian entries are dropped) or
    one variable of this assembly."""

    __slots__ = ("factors", "batch", "sources", "rows", "dest")

    @staticmethod
    def build(asm: "Assembly", cls: type, idx: list[int]) -> "_DirectGroup | None":
        from ftamp.nlp.compact import BoundFactor

        inner_factors = []
        sources: dict[str, object] = {}   # inner key -> slice of x, or a constant array
        sizes: dict[str, int] = {}
        for fi in idx:
            inner, srcs = asm._wrapped_args(fi)
            inner_factors.append(inner)
            for k, src in zip(inner.keys, srcs):
                size = (src.stop - src.start) if isinstance(src, slice) else int(np.size(src))
                old = sources.get(k)
                if old is None:
                    sources[k] = src
                    sizes[k] = size
                elif isinstance(old, slice) != isinstance(src, slice) or (
                        old != src if isinstance(src, slice) else not np.array_equal(old, src)):
                    return None   # one inner key fed differently by two factors: not batched
        batch = cls.compile_batch(inner_factors, sizes)
        if batch.n_rows != sum(asm.factors[fi].dim for fi in idx):
            raise NLPStructureError(f"{cls.__name__}: compiled batch has {batch.n_rows} rows, "
                                    f"the factors declare {sum(asm.factors[fi].dim for fi in idx)}")
        g = _DirectGroup()
        g.factors = list(idx)
        g.batch = batch
        g.sources = [(k, src) for k, src in sources.items()]
        rows = np.empty(batch.n_rows, dtype=np.int64)
        dense = asm.dense
        dest = np.full(batch.buf_size, asm.m * asm.n if dense else asm.nnz, dtype=np.int64)
        for t, fi in enumerate(idx):
            f = asm.factors[fi]
            o = batch.row_off[t]
            r0 = int(asm.row0[fi])
            rows[o:o + f.dim] = np.arange(r0, r0 + f.dim)
            plan = f._plan if isinstance(f, BoundFactor) else range(len(f.keys))
            for (base, m, n), p in zip(batch.block_layout[t], plan):
                if p < 0:
                    continue   # a constant argument: no column
                a, _, shape = asm._blocks[asm._block_start[fi] + p]
                if shape != (m, n):
                    raise NLPStructureError(f"factor {f.name}: compiled Jacobian block {(m, n)}, "
                                            f"expected {shape}")
                loc = np.arange(m * n, dtype=np.int64)
                cs = asm._cols[fi][p]
                if dense:
                    i, c = np.divmod(loc, n)
                    dest[base:base + m * n] = (r0 + i) * asm.n + asm._slices[fi][p].start + c
                elif cs is None:
                    dest[base:base + m * n] = a + loc
                else:
                    i, c = np.divmod(loc, n)
                    where = np.full(n, -1, dtype=np.int64)
                    where[cs] = np.arange(cs.size)
                    w = where[c]
                    dest[base:base + m * n] = np.where(w >= 0, a + i * cs.size + w, asm.nnz)
        g.rows = rows
        g.dest = dest
        return g

    def evaluate(self, x, r, target, jac: bool, ctx) -> None:
        """Write the rows into ``r`` and, if ``jac``, the Jacobian entries into ``target``
        (the dense Jacobian, flat, or the CSR data in block order; each with a scratch entry
        at its end)."""
        vals = {k: x[s] if isinstance(s, slice) else s for k, s in self.sources}
        r_all, buf = self.batch.evaluate_flat(vals, jac, ctx)
        r[self.rows] = r_all
        if jac:
            target[self.dest] = buf[:self.batch.buf_size]

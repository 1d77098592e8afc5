"""Flat vector layout and sparse Jacobian assembly of a factored NLP.

The sparsity pattern is computed once per structure: each factor owns a contiguous block of rows,
and each (factor, variable) pair a dense block whose entries are written into a fixed slice of
the CSR data array. Refilling the Jacobian is one copy per block, no index arithmetic.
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

    r: np.ndarray
    J: sp.csr_matrix | None
    bad_factor: int = -1  #: index of the first factor that produced NaN/inf (-1: none)


class Assembly:
    """Layout of a :class:`FactoredNLP` as one vector ``x`` and one residual ``r``."""

    def __init__(self, nlp: FactoredNLP, dense: bool | None = None):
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
        #: row index of every CSR entry (to scale rows without building a diagonal matrix)
        self.csr_rows = np.repeat(np.arange(m), np.diff(self._indptr))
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
        # factor classes that evaluate all their instances at once (``evaluate_many``)
        groups: dict[type, list[int]] = {}
        for i, f in enumerate(self.factors):
            if hasattr(type(f), "evaluate_many"):
                groups.setdefault(type(f), []).append(i)
        self._batched = [(cls, idx) for cls, idx in groups.items() if len(idx) > 1]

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
            if dense:
                Jd = np.zeros((self.m, self.n))
            else:
                data = np.empty(self.nnz)
        bi = 0
        blocks = self._blocks
        row0 = self.row0
        pre: dict[int, tuple] = {}
        for cls, idx in self._batched:
            outs = cls.evaluate_many([self.factors[i] for i in idx],
                                     [[x[s] for s in self._slices[i]] for i in idx], jac, ctx)
            for i, o in zip(idx, outs):
                pre[i] = o
        for fi, f in enumerate(self.factors):
            sl = self._slices[fi]
            colsub = self._cols[fi]
            res, Js = pre[fi] if fi in pre else f.evaluate([x[s] for s in sl], jac, ctx)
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
                if bad < 0 and not np.all(np.isfinite(data)):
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

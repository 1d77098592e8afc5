"""Differentiable torch versions of the keyframe factors the analytic term β‖φ(x; τ)‖² needs.

:class:`TorchNLP` translates the factors of a set of compacted keyframe NLPs with the same
structure (one per problem instance: the same variables and factor types in the same order, with
instance-dependent constants such as the block's size, its initial pose or the goal pad's size)
into batched torch functions: ``residuals(x, inst)`` evaluates, for a batch of flat solutions
``x`` (B, n) of the instances ``inst`` (B,), every translated factor's residual with the numbers of
its numpy ``evaluate`` (``tests/learning/dgcs/test_torch_factors.py`` checks them to 1e-6 on random
inputs), and :meth:`TorchNLP.violation_sq` the feature ``‖[h, max(0, g)]‖²`` per sample plus the
variables' box bounds (the joint limits).

Translated: the two-finger grasp (``TwoFingerGrasp``, the DGCS scenarios' grasp), ``PlaceOn``,
Assembly's T joint (``TJoint``), the mobile bases' ``PartialEqual`` (BaseFixed) and the chain
factors (``Kin``, ``PoseDiff``: products of constants, pose variables and robot frames, whose
forward kinematics are the pinocchio model's joint placements and joint motions composed in
torch), also inside the compaction's ``BoundFactor`` (constant and merged arguments). Not
translated: the collision factors (capsule-box signed distances) and the other grasp models;
:attr:`TorchNLP.skipped` names them, and the solver that projects the samples still enforces
them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from ftamp.constraints.chain import Const, PoseVar, RobotFrame
from ftamp.constraints.grasp import TwoFingerGrasp
from ftamp.constraints.kin import ChainPoseEqual
from ftamp.constraints.limits import PartialEqual
from ftamp.constraints.placement import PlaceOn
from ftamp.constraints.relpose import TJoint
from ftamp.nlp.compact import BoundFactor
from ftamp.nlp.factor import Kind

DTYPE = torch.float64


# ------------------------------------------------------------------------------------------------
# SO(3) in torch
# ------------------------------------------------------------------------------------------------

def skew(v: torch.Tensor) -> torch.Tensor:
    """(..., 3) -> (..., 3, 3) cross-product matrices."""
    z = torch.zeros_like(v[..., 0])
    return torch.stack([torch.stack([z, -v[..., 2], v[..., 1]], -1),
                        torch.stack([v[..., 2], z, -v[..., 0]], -1),
                        torch.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def exp3(w: torch.Tensor) -> torch.Tensor:
    """Rodrigues' formula, (..., 3) -> (..., 3, 3); Taylor series below 1e-4 rad so that the
    gradient stays finite at 0."""
    th2 = (w * w).sum(-1)
    small = th2 < 1e-8
    th2s = torch.where(small, torch.ones_like(th2), th2)
    th = torch.sqrt(th2s)
    a = torch.where(small, 1 - th2 / 6, torch.sin(th) / th)
    b = torch.where(small, 0.5 - th2 / 24, (1 - torch.cos(th)) / th2s)
    K = skew(w)
    eye = torch.eye(3, dtype=w.dtype, device=w.device).expand(K.shape)
    return eye + a[..., None, None] * K + b[..., None, None] * (K @ K)


def log3(R: torch.Tensor) -> torch.Tensor:
    """The rotation vector of R, (..., 3, 3) -> (..., 3), angle in [0, π] (pinocchio's log3);
    Taylor series near 0, the symmetric part's axis within 1e-6 of π."""
    tr = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    vee = torch.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                       R[..., 1, 0] - R[..., 0, 1]], -1)
    # atan2 of (sin, cos): accurate over the whole range, unlike arccos near 0 and π
    th = torch.atan2(0.5 * torch.sqrt((vee * vee).sum(-1) + 1e-300), 0.5 * (tr - 1))
    small = th < 1e-4
    near_pi = th > np.pi - 1e-6
    s = torch.sin(th)
    safe = torch.where(small | near_pi, torch.ones_like(s), s)
    fac = torch.where(small, 0.5 + th * th / 12, th / (2 * safe))
    w = fac[..., None] * vee
    if bool(near_pi.any()):
        # at π, R = 2 a aᵀ - I: the axis a from the column of (R + I)/2 = a aᵀ with the largest
        # diagonal entry, signed by the (small) skew part, scaled to the angle
        B = (R + torch.eye(3, dtype=R.dtype, device=R.device)) / 2
        d = torch.diagonal(B, dim1=-2, dim2=-1)
        i = torch.argmax(d, -1)
        col = torch.gather(B, -1, i[..., None, None].expand(B.shape[:-1] + (1,)))[..., 0]
        axis = col / torch.sqrt(torch.clamp(torch.gather(d, -1, i[..., None]), min=1e-12))
        sign = torch.where((axis * vee).sum(-1, keepdim=True) < 0, -1.0, 1.0).to(R.dtype)
        w = torch.where(near_pi[..., None], sign * axis * th[..., None], w)
    return w


# ------------------------------------------------------------------------------------------------
# forward kinematics of a pinocchio model in torch
# ------------------------------------------------------------------------------------------------

_REVOLUTE = {"JointModelRX": 0, "JointModelRY": 1, "JointModelRZ": 2}
_PRISMATIC = {"JointModelPX": 0, "JointModelPY": 1, "JointModelPZ": 2}


def _axis_rotation(q: torch.Tensor, axis: int) -> torch.Tensor:
    c, s = torch.cos(q), torch.sin(q)
    o, z = torch.ones_like(q), torch.zeros_like(q)
    if axis == 0:
        rows = [[o, z, z], [z, c, -s], [z, s, c]]
    elif axis == 1:
        rows = [[c, z, s], [z, o, z], [-s, z, c]]
    else:
        rows = [[c, -s, z], [s, c, z], [z, z, o]]
    return torch.stack([torch.stack(r, -1) for r in rows], -2)


class RobotFK:
    """World pose of one frame of a robot as a function of q, composed in torch from the
    pinocchio model's joint placements (the fixed base pose included) and joint motions
    (revolute and prismatic joints about/along x, y or z: the Panda and the mobile Panda's
    planar base). Per instance constants: a stack of robots with the same kinematic chain."""

    def __init__(self, robots: Sequence, fid: int):
        m0 = robots[0].model
        joint = m0.frames[fid].parentJoint
        chain = []
        while joint > 0:
            chain.append(joint)
            joint = m0.parents[joint]
        self.chain = chain[::-1]
        self.kinds = []
        for j in self.chain:
            name = m0.joints[j].shortname()
            if name in _REVOLUTE:
                self.kinds.append(("R", _REVOLUTE[name], m0.idx_qs[j]))
            elif name in _PRISMATIC:
                self.kinds.append(("P", _PRISMATIC[name], m0.idx_qs[j]))
            else:
                raise NotImplementedError(f"joint type {name} has no torch kinematics")
        self.R = torch.tensor(np.stack([[r.model.jointPlacements[j].rotation for j in self.chain]
                                        for r in robots]), dtype=DTYPE)   # (N, J, 3, 3)
        self.p = torch.tensor(np.stack([[r.model.jointPlacements[j].translation
                                         for j in self.chain] for r in robots]), dtype=DTYPE)
        self.fR = torch.tensor(np.stack([r.model.frames[fid].placement.rotation for r in robots]),
                               dtype=DTYPE)
        self.fp = torch.tensor(np.stack([r.model.frames[fid].placement.translation
                                         for r in robots]), dtype=DTYPE)

    def __call__(self, q: torch.Tensor, inst: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        R = p = None
        for n, (kind, axis, iq) in enumerate(self.kinds):
            Rj, pj = self.R[inst, n], self.p[inst, n]
            if kind == "R":
                Rj = Rj @ _axis_rotation(q[:, iq], axis)
            else:
                pj = pj + Rj[..., axis] * q[:, iq:iq + 1]
            if R is None:
                R, p = Rj, pj
            else:
                R, p = R @ Rj, p + (R @ pj[..., None])[..., 0]
        fR, fp = self.fR[inst], self.fp[inst]
        return R @ fR, p + (R @ fp[..., None])[..., 0]


# ------------------------------------------------------------------------------------------------
# factors
# ------------------------------------------------------------------------------------------------

def _stack(values) -> torch.Tensor:
    return torch.tensor(np.stack([np.asarray(v, dtype=float) for v in values]), dtype=DTYPE)


def _pose_of(x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    return exp3(x[:, 3:6]), x[:, :3]


class _TwoFinger:
    def __init__(self, fs):
        self.size = _stack([f.size for f in fs])
        self.margin = _stack([f.margin for f in fs])
        self.opening = _stack([f.opening for f in fs])
        self.axis = fs[0].axis
        if any(f.axis != self.axis for f in fs):
            raise ValueError("TwoFingerGrasp axes differ between instances")

    def __call__(self, args, inst):
        x = args[0]
        R, t = _pose_of(x)
        Rt = R.transpose(-1, -2)
        p = -(Rt @ t[..., None])[..., 0]                 # gripper origin in the object frame
        y = Rt[..., :, 1]                                # gripper y in the object frame
        k = self.axis
        o1, o2 = [i for i in range(3) if i != k]
        h = self.size[inst] / 2
        m = self.margin[inst]
        l1 = torch.clamp(h[:, o1] - m, min=0.0)
        l2 = torch.clamp(h[:, o2] - m, min=0.0)
        return torch.stack([y[:, o1], y[:, o2], p[:, k], p[:, o1] - l1, -p[:, o1] - l1,
                            p[:, o2] - l2, -p[:, o2] - l2,
                            self.size[inst][:, k] - self.opening[inst]], -1)


class _PlaceOn:
    def __init__(self, fs):
        self.obj = _stack([f.obj_size for f in fs])
        self.sup = _stack([f.support_size for f in fs])
        insets = {f.inset is None for f in fs}
        if len(insets) != 1:
            raise ValueError("PlaceOn insets differ between instances")
        self.full = insets.pop()
        self.inset = None if self.full else _stack([f.inset for f in fs])

    def __call__(self, args, inst):
        x = args[0]
        R, t = _pose_of(x)
        z = R[..., :, 2]
        hs, ho = self.sup[inst] / 2, self.obj[inst] / 2
        if self.full:
            lim = torch.clamp(hs[:, :2] - ho[:, :2].max(-1, keepdim=True).values, min=0.0)
        else:
            lim = torch.clamp(hs[:, :2] - self.inset[inst][:, None], min=0.0)
        return torch.stack([z[:, 0], z[:, 1], t[:, 2] - (hs[:, 2] + ho[:, 2]),
                            t[:, 0] - lim[:, 0], -t[:, 0] - lim[:, 0], t[:, 1] - lim[:, 1],
                            -t[:, 1] - lim[:, 1]], -1)


class _TJoint:
    def __init__(self, fs):
        self.dist = _stack([f.distance for f in fs])
        self.slide = _stack([f.slide for f in fs])

    def __call__(self, args, inst):
        a, b = args
        Ra, ta = _pose_of(a)
        Rb, tb = _pose_of(b)
        p = (Ra.transpose(-1, -2) @ (tb - ta)[..., None])[..., 0]
        w = self.slide[inst]
        return torch.stack([(Ra[..., :, 1] * Rb[..., :, 1]).sum(-1), p[:, 0] - self.dist[inst],
                            p[:, 1] - w, -p[:, 1] - w], -1)


class _PartialEqual:
    def __init__(self, fs):
        self.idx = [int(i) for i in fs[0].idx]
        if any([int(i) for i in f.idx] != self.idx for f in fs):
            raise ValueError("PartialEqual indices differ between instances")

    def __call__(self, args, inst):
        return args[0][:, self.idx] - args[1][:, self.idx]


class _Chain:
    """One chain of a ChainPoseEqual: elements left to right, per instance constants."""

    def __init__(self, chains, keys):
        self.elems = []
        for i, e0 in enumerate(chains[0]):
            es = [c[i] for c in chains]
            if isinstance(e0, Const):
                self.elems.append(("C", _stack([e.R for e in es]), _stack([e.p for e in es])))
            elif isinstance(e0, PoseVar):
                self.elems.append(("V", keys.index(e0.key)))
            elif isinstance(e0, RobotFrame):
                if e0.waypoint is not None:
                    raise NotImplementedError("trajectory waypoints have no torch kinematics")
                self.elems.append(("F", keys.index(e0.key), RobotFK([e.robot for e in es], e0.fid)))
            else:  # pragma: no cover - the chain module has no other element
                raise TypeError(e0)

    def __call__(self, args, inst):
        R = p = None
        for el in self.elems:
            if el[0] == "C":
                Ri, ti = el[1][inst], el[2][inst]
            elif el[0] == "V":
                Ri, ti = _pose_of(args[el[1]])
            else:
                Ri, ti = el[2](args[el[1]], inst)
            if R is None:
                R, p = Ri, ti
            else:
                R, p = R @ Ri, p + (R @ ti[..., None])[..., 0]
        if R is None:
            n = len(inst)
            return torch.eye(3, dtype=DTYPE).expand(n, 3, 3), torch.zeros(n, 3, dtype=DTYPE)
        return R, p


class _ChainPoseEqual:
    def __init__(self, fs):
        keys = list(fs[0].keys)
        self.a = _Chain([f.chain_a for f in fs], keys)
        self.b = _Chain([f.chain_b for f in fs], keys)

    def __call__(self, args, inst):
        Ra, pa = self.a(args, inst)
        Rb, pb = self.b(args, inst)
        return torch.cat([pa - pb, log3(Rb.transpose(-1, -2) @ Ra)], -1)


class _Bound:
    """A BoundFactor: the inner factor's arguments from the free ones and per-instance
    constants (the values the compaction fixed)."""

    def __init__(self, fs):
        self.plan = list(fs[0]._plan)
        if any(list(f._plan) != self.plan for f in fs):
            raise ValueError("BoundFactor layouts differ between instances")
        self.const = {i: _stack([f._const[i] for f in fs]) for i in fs[0]._const}
        self.inner = translate([f.inner for f in fs])

    def __call__(self, args, inst):
        inner_args = [self.const[i][inst] if p < 0 else args[p] for i, p in enumerate(self.plan)]
        return self.inner(inner_args, inst)


def translate(fs):
    """The batched torch function of one factor position across instances, or None."""
    f0 = fs[0]
    if any(type(f) is not type(f0) for f in fs):
        raise ValueError(f"factor {f0.name}: types differ between instances")
    if isinstance(f0, BoundFactor):
        inner = [f.inner for f in fs]
        if translate_type(inner[0]) is None:
            return None
        return _Bound(fs)
    cls = translate_type(f0)
    return None if cls is None else cls(fs)


def translate_type(f):
    if isinstance(f, TwoFingerGrasp):
        return _TwoFinger
    if isinstance(f, PlaceOn):
        return _PlaceOn
    if isinstance(f, ChainPoseEqual):
        return _ChainPoseEqual
    if isinstance(f, TJoint):
        return _TJoint
    if isinstance(f, PartialEqual):
        return _PartialEqual
    if isinstance(f, BoundFactor):
        return translate_type(f.inner)
    return None


@dataclass
class _Term:
    index: int                 # position of the factor in the NLP
    name: str
    kind: Kind
    n_eq: int
    cols: list[tuple[int, int]]  # (offset, dim) of each argument in the flat x
    fn: object


class TorchNLP:
    """The analytic constraint features of instances of one scenario, batched (module
    docstring). ``nlps``: the compacted keyframe NLPs (``SamplingProblem.nlp``) of the
    instances, the same variables and factor types in the same order."""

    def __init__(self, nlps: Sequence, keys: Sequence[str] | None = None):
        n0 = nlps[0]
        self.keys = tuple(keys or n0.keys)
        for nlp in nlps:
            if tuple(nlp.keys) != tuple(n0.keys) or len(nlp.factors) != len(n0.factors):
                raise ValueError("the instances' NLPs have different structures")
        self.dims = [n0.variable(k).dim for k in self.keys]
        self.offsets = dict(zip(self.keys, np.cumsum([0] + self.dims[:-1]).tolist()))
        self.terms: list[_Term] = []
        self.skipped: list[str] = []
        for j, f0 in enumerate(n0.factors):
            if f0.kind is Kind.COST:
                continue
            fn = translate([nlp.factors[j] for nlp in nlps])
            if fn is None:
                self.skipped.append(f0.name)
                continue
            cols = [(self.offsets[k], n0.variable(k).dim) for k in f0.keys]
            n_eq = f0.dim if f0.kind is Kind.EQ else (0 if f0.kind is Kind.INEQ else f0.n_eq)
            self.terms.append(_Term(j, f0.name, f0.kind, n_eq, cols, fn))
        lo = np.concatenate([n0.variable(k).lower for k in self.keys])
        hi = np.concatenate([n0.variable(k).upper for k in self.keys])
        self.lower = torch.tensor(np.where(np.isfinite(lo), lo, -1e9), dtype=DTYPE)
        self.upper = torch.tensor(np.where(np.isfinite(hi), hi, 1e9), dtype=DTYPE)

    @property
    def n(self) -> int:
        return int(sum(self.dims))

    def key_slice(self, key: str) -> slice:
        o = self.offsets[key]
        return slice(o, o + self.dims[self.keys.index(key)])

    def residuals(self, x: torch.Tensor, inst: torch.Tensor,
                  only: Sequence[int] | None = None) -> list[torch.Tensor]:
        """Each translated factor's residual (B, dim) at the flat batch ``x`` (B, n) of the
        instances ``inst`` (B,); ``only``: just these terms (indices into :attr:`terms`)."""
        x = x.to(DTYPE)
        out = []
        for i, t in enumerate(self.terms):
            if only is not None and i not in only:
                continue
            args = [x[:, o:o + d] for o, d in t.cols]
            out.append(t.fn(args, inst))
        return out

    def violation_sq(self, x: torch.Tensor, inst: torch.Tensor,
                     only: Sequence[int] | None = None, bounds: bool = True) -> torch.Tensor:
        """‖[h, max(0, g)]‖² per sample over the translated factors (``only``: these terms),
        plus the squared violation of the variables' bounds."""
        x = x.to(DTYPE)
        total = torch.zeros(x.shape[0], dtype=DTYPE)
        terms = self.terms if only is None else [self.terms[i] for i in only]
        for t, r in zip(terms, self.residuals(x, inst, only)):
            eq, ineq = r[:, :t.n_eq], torch.relu(r[:, t.n_eq:])
            total = total + (eq * eq).sum(-1) + (ineq * ineq).sum(-1)
        if bounds:
            total = total + (torch.relu(self.lower - x) ** 2 + torch.relu(x - self.upper) ** 2).sum(-1)
        return total

    def terms_on(self, keys: Sequence[str]) -> list[int]:
        """The terms whose arguments are all among ``keys`` (a module's analytic term)."""
        cols = {self.offsets[k] for k in keys}
        return [i for i, t in enumerate(self.terms) if all(o in cols for o, _ in t.cols)]

"""Pushing with a held tool (a stick pushing a ball or a block), at the keyframe level.

Model (thesis ch. 4 "Push" domain and ch. 3: "inequality constraints between keyframes that
over-approximate the reachability and affordances of a pushing motion"; the contact-point and
force variables of Toussaint et al., RA-L 2020, are replaced by this keyframe-level
over-approximation):

* Discretely, a pushed object X gets the stick S as its parent: ``push_start X R S P`` switches
  ``parent_X`` from its resting place P to S (R holds S), ``push_end X R S T`` from S to a
  placeable surface T. While ``parent_X = S`` the variable ``x_k`` is the pose of X relative to
  the stick's object frame, so X's world pose is the stick's chain composed with ``x_k``: the
  object moves with the stick (quasi-static pushing with sticking contact, the simplest push
  mode; rolling or sliding relative to the stick is not modelled).
* :class:`PushContact` on ``x_k`` — X touches the stick: ``sd(stick, X) = 0`` (1 equality). For a
  capsule stick and a ball it is analytic: ``‖c − proj(c)‖ − r_s − r_b`` with ``c`` the ball
  centre in the stick frame and ``proj`` the closest point of the stick's axis segment; for any
  other pair of shapes (box stick, block) the exact signed distance from coal, whose gradient is
  the contact normal (twist form).
* :class:`WorldPlaceOn` on X's world chain — X stays on the support it slides on: upright (2 eq,
  skipped for balls), its bottom on the top face (1 eq), its centre over the face (4 ineq), in
  the support's frame ``T_sup⁻¹ · chain``.
* :class:`PushDirection` at ``push_end`` — the stick pushes, never pulls: with ``n`` the unit
  direction from the stick's axis (closest point) to X's centre at the push's first keyframe
  (the contact normal for a ball), and ``d = p_end − p_start`` X's displacement in the world,
  ``cos(α)·√(‖d‖² + ε²) − n·d ≤ 0``: d lies in the cone of half-angle α around n (default 60°,
  i.e. a generous friction coefficient tan α ≈ 1.7; α = 90° is the bare ``n·d ≥ 0``, which
  admits degenerate purely tangential "pushes"); and the push is roughly horizontal,
  ``n_z² − sin²(max_tilt) ≤ 0`` (a stick on top of the object presses instead of pushing). Both
  are necessary conditions of a push (an over-approximation of its reachable set), not a model
  of its dynamics.

Kinematic continuity at ``push_start`` / ``push_end`` is the ordinary :class:`~ftamp.constraints.kin.Kin`
(world pose through the old parent's chain = through the new one's).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ftamp.constraints._rot import rot_and_jr, rotated_axis, skew
from ftamp.constraints.chain import Chain, chain_keys, evaluate_chain
from ftamp.constraints._capsules import signed_distance_rt
from ftamp.geometry.shapes import Box, Capsule, Sphere
from ftamp.nlp.factor import Factor, Kind

__all__ = ["PushContact", "WorldPlaceOn", "PushDirection", "tool_axis", "axis_normal"]


def tool_axis(shape, offset: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, float, float]:
    """The stick's axis segment in its object frame: (centre o, unit axis a, half length h,
    radius). A capsule: its segment (shape z through ``offset``); a box: its longest axis, with
    the half of the smaller cross-section side as radius."""
    T = np.eye(4) if offset is None else np.asarray(offset, float)
    if isinstance(shape, Capsule):
        return T[:3, 3].copy(), T[:3, 2].copy(), 0.5 * shape.length, shape.radius
    if isinstance(shape, Box):
        s = np.asarray(shape.size, float)
        i = int(np.argmax(s))
        rest = np.delete(s, i)
        return T[:3, 3].copy(), T[:3, i].copy(), 0.5 * s[i], 0.5 * float(np.min(rest))
    from ftamp.errors import InputError
    raise InputError("a push tool must be a capsule or a box", field="tool.shape", value=shape)


def axis_normal(c: np.ndarray, o: np.ndarray, a: np.ndarray, h: float):
    """Unit direction from the closest point of segment ``o ± h a`` to point ``c`` (stick frame),
    its distance, and dn/dc (3×3)."""
    s = float(a @ (c - o))
    inside = -h < s < h
    proj = o + np.clip(s, -h, h) * a
    v = c - proj
    dist = float(np.linalg.norm(v))
    if dist < 1e-12:
        return np.array([0.0, 0.0, 1.0]), 0.0, np.zeros((3, 3))
    n = v / dist
    dv = np.eye(3) - (np.outer(a, a) if inside else 0.0)
    dn = (np.eye(3) - np.outer(n, n)) @ dv / dist
    return n, dist, dn


class PushContact(Factor):
    """X touches the stick: ``sd(stick, X) = 0`` on the relative pose ``x = [t, ω]`` of X in the
    stick's object frame (1 equality). ``tool_offset``: the stick's shape offset."""

    ftype = "PushContact"
    __slots__ = ("tool_shape", "tool_offset", "obj_shape", "entity", "tool", "_geo", "_axis")

    def __init__(self, key: str, tool_shape, tool_offset, obj_shape, entity: str = "",
                 tool: str = "", name: str | None = None):
        self.tool_shape = tool_shape
        self.tool_offset = np.eye(4) if tool_offset is None else np.asarray(tool_offset, float)
        self.obj_shape = obj_shape
        self.entity = entity
        self.tool = tool
        self._axis = tool_axis(tool_shape, self.tool_offset) if isinstance(tool_shape, Capsule) else None
        self._geo = (tool_shape.to_coal(), obj_shape.to_coal())
        super().__init__((key,), Kind.EQ, 1, name)

    def expected_dims(self):
        return (6,)

    def label(self) -> tuple:
        return (self.ftype, self.tool)

    def evaluate(self, xs, jac, ctx):
        x = xs[0]
        t = x[:3]
        if self._axis is not None and isinstance(self.obj_shape, Sphere):
            o, a, h, rs = self._axis
            n, dist, _ = axis_normal(t, o, a, h)
            r = np.array([dist - rs - self.obj_shape.radius])
            if not jac:
                return r, None
            J = np.zeros((1, 6))
            J[0, :3] = n  # d|c − proj(c)|/dc = n (the clamped part does not change it)
            return r, [J]
        R, Jr = rot_and_jr(x[3:6])
        To = self.tool_offset
        d, wa, wb, n = signed_distance_rt(self._geo[0], To[:3, :3], To[:3, 3], self._geo[1], R, t)
        r = np.array([d])
        if not jac:
            return r, None
        # d changes with the twist (v, w) of X at t as n·v + ((wb − t) × n)·w; the PoseVar's
        # world-aligned angular velocity is R Jr dω
        J = np.zeros((1, 6))
        J[0, :3] = n
        J[0, 3:] = np.cross(wb - t, n) @ (R @ Jr)
        return r, [J]


class WorldPlaceOn(Factor):
    """X, whose world pose is the chain ``chain``, rests on the top face of a static support
    (pose ``support_pose``, box ``support_size``): rows upright (2 eq, unless ``upright=False``),
    height (1 eq), centre over the face shrunk by ``inset`` (4 ineq)."""

    ftype = "WorldPose"
    __slots__ = ("chain", "obj_half_height", "support_R", "support_p", "support_size", "inset",
                 "upright", "entity", "support")

    def __init__(self, chain: Chain, obj_half_height: float, support_pose, support_size,
                 inset: float = 0.0, upright: bool = True, entity: str = "", support: str = "",
                 name: str | None = None):
        T = np.asarray(support_pose, float)
        self.chain = tuple(chain)
        self.obj_half_height = float(obj_half_height)
        self.support_R, self.support_p = T[:3, :3].copy(), T[:3, 3].copy()
        self.support_size = np.asarray(support_size, float)
        self.inset = float(inset)
        self.upright = bool(upright)
        self.entity = entity
        self.support = support
        ne = 3 if upright else 1
        super().__init__(chain_keys(self.chain), Kind.MIXED, ne + 4, name, n_eq=ne)

    def label(self) -> tuple:
        return (self.ftype, "on", self.support)

    def evaluate(self, xs, jac, ctx):
        vals = dict(zip(self.keys, xs))
        ce = evaluate_chain(self.chain, vals, jac, ctx)
        Rs = self.support_R
        p = Rs.T @ (ce.p - self.support_p)
        hs = self.support_size / 2
        lim = np.maximum(hs[:2] - self.inset, 0.0)
        rows = []
        if self.upright:
            z = Rs.T @ ce.R[:, 2]
            rows += [z[0], z[1]]
        rows += [p[2] - (hs[2] + self.obj_half_height),
                 p[0] - lim[0], -p[0] - lim[0], p[1] - lim[1], -p[1] - lim[1]]
        r = np.array(rows)
        if not jac:
            return r, None
        sel = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0]])
        Js = []
        for k, x in zip(self.keys, xs):
            Jk = ce.J.get(k)
            out = np.zeros((self.dim, x.size))
            if Jk is not None:
                dp = Rs.T @ Jk[:3]
                i = 0
                if self.upright:
                    dz = -Rs.T @ skew(ce.R[:, 2]) @ Jk[3:]  # d(R e_z) = w × (R e_z)
                    out[0], out[1] = dz[0], dz[1]
                    i = 2
                out[i] = dp[2]
                out[i + 1:i + 5] = sel[:, :2] @ dp[:2]
            Js.append(out)
        return r, Js


class PushDirection(Factor):
    """The stick pushes, never pulls (2 ineq): ``cos(α)·√(‖d‖² + ε²) − n·d ≤ 0`` with
    ``d = p_end − p_start`` (the displacement within the cone of half-angle α around n) and
    ``n_z² − sin²(max_tilt) ≤ 0``, with ``n`` the world direction from the stick's axis to X's
    centre at the push's first keyframe.

    ``tool_chain``: the stick's object-frame chain at the first keyframe; ``rel_key``: X's pose
    relative to the stick there (so ``tool_chain + (PoseVar(rel_key),)`` is X's start chain);
    ``end_chain``: X's world chain at the last keyframe; ``axis``: :func:`tool_axis`."""

    ftype = "PushDirection"
    __slots__ = ("tool_chain", "rel_key", "end_chain", "axis", "sin2", "cos_cone", "eps", "entity", "tool")

    def __init__(self, tool_chain: Chain, rel_key: str, end_chain: Chain, axis, max_tilt: float = math.radians(60),
                 cone: float = math.radians(60), eps: float = 1e-5, entity: str = "", tool: str = "",
                 name: str | None = None):
        self.cos_cone = math.cos(cone)
        self.eps = float(eps)
        self.tool_chain = tuple(tool_chain)
        self.rel_key = rel_key
        self.end_chain = tuple(end_chain)
        self.axis = tuple(axis)
        self.sin2 = math.sin(max_tilt) ** 2
        self.entity = entity
        self.tool = tool
        keys = list(chain_keys(self.tool_chain))
        for k in (rel_key,) + chain_keys(self.end_chain):
            if k not in keys:
                keys.append(k)
        super().__init__(keys, Kind.INEQ, 2, name)

    def label(self) -> tuple:
        return (self.ftype, self.tool)

    def evaluate(self, xs, jac, ctx):
        vals = dict(zip(self.keys, xs))
        s = evaluate_chain(self.tool_chain, vals, jac, ctx)
        e = evaluate_chain(self.end_chain, vals, jac, ctx)
        x = vals[self.rel_key]
        t = x[:3]
        o, a, h, _ = self.axis
        n, _, dn = axis_normal(t, o, a, h)
        Rs = s.R
        p_start = s.p + Rs @ t
        u = e.p - p_start                   # displacement (world)
        ul = Rs.T @ u                       # ... in the stick frame at the start
        nw = Rs @ n
        nrm = math.sqrt(float(u @ u) + self.eps ** 2)
        r = np.array([self.cos_cone * nrm - float(n @ ul), nw[2] ** 2 - self.sin2])
        gu = self.cos_cone * u / nrm  # d(cos α ‖u‖_ε)/du
        if not jac:
            return r, None
        Js = []
        for k, xk in zip(self.keys, xs):
            out = np.zeros((2, xk.size))
            Js_k, Je_k = s.J.get(k), e.J.get(k)
            if Je_k is not None:
                out[0] += -(nw @ Je_k[:3]) + gu @ Je_k[:3]
            if Js_k is not None:
                # p_start = s.p + Rs t: dp_start = v_s + w_s × (Rs t)
                dps = Js_k[:3] - skew(Rs @ t) @ Js_k[3:]
                out[0] += nw @ dps - gu @ dps
                # d(Rsᵀ u) over the stick rotation: Rsᵀ [u]× w_s
                out[0] += -(n @ (Rs.T @ skew(u) @ Js_k[3:]))
                # d(Rs n) = w_s × (Rs n)
                out[1] += 2 * nw[2] * (-(skew(nw) @ Js_k[3:])[2])
            if k == self.rel_key:
                # t enters n(t) and p_start = s.p + Rs t
                out[0, :3] += -(ul @ dn) + n - gu @ Rs  # -n·Rsᵀ(−Rs dt) = n·dt; du = −Rs dt
                out[1, :3] += 2 * nw[2] * (Rs @ dn)[2]
            Js.append(out)
        return r, Js

"""World poses of frames as products of variable transforms, with their Jacobians.

The world pose of an object at a keyframe depends on the kinematic structure of that step: a
block on a table is ``T_table · exp(b_k)``, a held block ``FK_Q(q_k)[tcp] · exp(b_k)``, a block on
another block ``T_table · exp(a_k) · exp(b_k)``. A :class:`Chain` is that product, left to right:

* :class:`Const` — a fixed transform (a table, a link-local shape offset);
* :class:`RobotFrame` — a frame of a robot at configuration ``x[key]`` (forward kinematics);
* :class:`PoseVar` — a pose variable ``x[key] = [t, ω]``.

:func:`evaluate_chain` returns the world rotation ``R``, origin ``p`` and, per variable, the
6×n Jacobian of the end frame's world-aligned twist at its origin ``(v, w)`` — the convention
of pinocchio's LOCAL_WORLD_ALIGNED Jacobians and of :mod:`ftamp.geometry`. Forward kinematics
are cached per (robot, variable) in the evaluation context, so all factors evaluated at one
point share one FK and one Jacobian computation per robot configuration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Union

import numpy as np
import pinocchio as pin

from ftamp.nlp.factor import EvalContext

__all__ = ["Const", "RobotFrame", "PoseVar", "Chain", "evaluate_chain", "chain_keys", "ChainEval",
           "ChainSet", "robot_kinematics"]


@dataclass(frozen=True, eq=False)
class Const:
    R: np.ndarray
    p: np.ndarray
    name: str = ""

    @staticmethod
    def from_matrix(T: np.ndarray, name: str = "") -> "Const":
        T = np.asarray(T, dtype=float)
        return Const(T[:3, :3].copy(), T[:3, 3].copy(), name)

    @staticmethod
    def identity(name: str = "world") -> "Const":
        return Const(np.eye(3), np.zeros(3), name)


@dataclass(frozen=True, eq=False)
class RobotFrame:
    robot: Any          #: a robot model (``ftamp.robots.RobotModel``)
    key: str            #: variable key of the robot configuration
    frame: str          #: frame name in the robot model
    fid: int = -1       #: frame index (resolved at construction; unknown names raise)
    waypoint: int | None = None  #: for a trajectory variable: which waypoint (of robot.nq values)

    def __post_init__(self) -> None:
        if self.fid < 0:
            object.__setattr__(self, "fid", self.robot.frame_id(self.frame))


@dataclass(frozen=True, eq=False)
class PoseVar:
    key: str


Element = Union[Const, RobotFrame, PoseVar]
Chain = tuple  # tuple[Element, ...]


def chain_keys(chain: Chain) -> tuple[str, ...]:
    out: list[str] = []
    for e in chain:
        if isinstance(e, (RobotFrame, PoseVar)) and e.key not in out:
            out.append(e.key)
    return tuple(out)


@dataclass
class ChainEval:
    R: np.ndarray
    p: np.ndarray
    J: dict[str, np.ndarray]  # key -> 6×n (v; w) world-aligned twist of the end frame at p


def robot_kinematics(robot, key, q: np.ndarray, jac: bool, ctx: EvalContext):
    """Cached kinematics of ``robot`` at ``q`` (one per robot variable and evaluation point)."""
    ck = ("kin", id(robot), key)
    kin = ctx.cache.get(ck)
    if kin is None:
        kin = robot.fk(q)
        ctx.cache[ck] = kin
    return kin


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _element(e, values: dict[str, np.ndarray], jac: bool, ctx: EvalContext):
    """(R, t, Jacobian or None, key or None) of one chain element in its parent's frame."""
    if isinstance(e, Const):
        return e.R, e.p, None, None
    if isinstance(e, PoseVar):
        x = values[e.key]
        w3 = x[3:6]
        Ri = pin.exp3(w3)
        Je = None
        if jac:
            Je = np.zeros((6, 6))
            Je[0, 0] = Je[1, 1] = Je[2, 2] = 1.0
            Je[3:, 3:] = Ri @ pin.Jexp3(w3)
        return Ri, x[:3], Je, e.key
    if isinstance(e, RobotFrame):
        key = e.key
        if e.waypoint is None:
            kin = robot_kinematics(e.robot, key, values[key], jac, ctx)
        else:
            n = e.robot.nq
            w = e.waypoint
            kin = robot_kinematics(e.robot, (key, w), values[key][w * n:(w + 1) * n], jac, ctx)
        M = kin.frame_pose(e.fid)
        Je = None
        if jac:
            Je = kin.frame_jacobian(e.fid)
            if e.waypoint is not None:
                full = np.zeros((6, values[key].size))
                full[:, w * n:(w + 1) * n] = Je
                Je = full
        return M.rotation, M.translation, Je, key
    raise TypeError(f"unknown chain element {e!r}")  # pragma: no cover - construction guards


def _compose(R, p, J, el, jac: bool, inplace: bool):
    """The pose (R, p, J) of a chain prefix followed by the element ``el`` (from
    :func:`_element`); ``R is None``: ``el`` is the first element. ``inplace``: the prefix's
    Jacobian arrays may be modified (nobody else holds them)."""
    Ri, ti, Je, key = el
    if R is None:  # the first element: its own world pose (no composition)
        J = {}
        if jac and Je is not None:
            J[key] = np.array(Je, dtype=float)  # a copy: cached FK Jacobians stay intact
        return Ri, np.array(ti, dtype=float), J
    d = R @ ti
    if jac:
        if J:
            S = _skew(d)
            if inplace:
                for Jk in J.values():
                    # lin_new = lin + ang × d = lin - [d]× ang
                    Jk[:3] -= S @ Jk[3:]
            else:
                Jn = {}
                for k, Jk in J.items():
                    Jk = Jk.copy()
                    Jk[:3] -= S @ Jk[3:]
                    Jn[k] = Jk
                J = Jn
        elif not inplace:
            J = {}
        if Je is not None:
            Jw = R @ Je.reshape(2, 3, -1)
            Jw = Jw.reshape(6, -1)
            if key in J:
                J[key] = J[key] + Jw
            else:
                J[key] = Jw
    return R @ Ri, p + d, J


def evaluate_chain(chain: Chain, values: dict[str, np.ndarray], jac: bool, ctx: EvalContext) -> ChainEval:
    R = p = None
    J: dict[str, np.ndarray] = {}
    for e in chain:
        R, p, J = _compose(R, p, J, _element(e, values, jac, ctx), jac, True)
    if R is None:
        return ChainEval(np.eye(3), np.zeros(3), J)
    if len(chain) == 1:
        R = np.array(R, dtype=float)  # never hand out a Const's or the FK cache's own array
    return ChainEval(R, p, J)


def _element_signature(e) -> tuple:
    if isinstance(e, Const):
        return ("const", e.R.tobytes(), e.p.tobytes())
    if isinstance(e, PoseVar):
        return ("pose", e.key)
    return ("frame", id(e.robot), e.key, e.fid, e.waypoint)


class ChainSet:
    """Many chains evaluated together, each distinct prefix once: chains of one keyframe share
    their heads (a stack of blocks: ``T · exp(a)``, ``T · exp(a) · exp(b)``, …; equal constants
    and the same variables count as the same element). The numbers are those of
    :func:`evaluate_chain` on each chain, operation for operation."""

    def __init__(self, chains):
        self.nodes: list[tuple[int, object]] = []   # (parent node or -1, element)
        index: dict[tuple, int] = {}
        self.ends: list[int] = []
        self.lengths = [len(c) for c in chains]
        for c in chains:
            node = -1
            sig: tuple = ()
            for e in c:
                sig = sig + (_element_signature(e),)
                got = index.get(sig)
                if got is None:
                    got = len(self.nodes)
                    self.nodes.append((node, e))
                    index[sig] = got
                node = got
            self.ends.append(node)
        # a node's Jacobians may be updated in place by its only child that nobody else reads
        children = [0] * len(self.nodes)
        for parent, _ in self.nodes:
            if parent >= 0:
                children[parent] += 1
        is_end = set(self.ends)
        self.inplace = [parent >= 0 and children[parent] == 1 and parent not in is_end
                        for parent, _ in self.nodes]

    def evaluate(self, values: dict[str, np.ndarray], jac: bool, ctx: EvalContext) -> list[ChainEval]:
        states: list[tuple] = []
        for (parent, e), inplace in zip(self.nodes, self.inplace):
            R, p, J = states[parent] if parent >= 0 else (None, None, None)
            states.append(_compose(R, p, J, _element(e, values, jac, ctx), jac, inplace))
        out = []
        for end, n in zip(self.ends, self.lengths):
            if end < 0:
                out.append(ChainEval(np.eye(3), np.zeros(3), {}))
                continue
            R, p, J = states[end]
            if n == 1:
                R = np.array(R, dtype=float)
            out.append(ChainEval(R, p, J))
        return out

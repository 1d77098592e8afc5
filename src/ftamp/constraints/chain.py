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
           "robot_kinematics"]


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


def evaluate_chain(chain: Chain, values: dict[str, np.ndarray], jac: bool, ctx: EvalContext) -> ChainEval:
    R = p = None
    J: dict[str, np.ndarray] = {}
    for e in chain:
        if isinstance(e, Const):
            Ri, ti, Je, key = e.R, e.p, None, None
        elif isinstance(e, PoseVar):
            key = e.key
            x = values[key]
            ti = x[:3]
            w3 = x[3:6]
            Ri = pin.exp3(w3)
            if jac:
                Je = np.zeros((6, 6))
                Je[0, 0] = Je[1, 1] = Je[2, 2] = 1.0
                Je[3:, 3:] = Ri @ pin.Jexp3(w3)
            else:
                Je = None
        elif isinstance(e, RobotFrame):
            key = e.key
            if e.waypoint is None:
                kin = robot_kinematics(e.robot, key, values[key], jac, ctx)
            else:
                n = e.robot.nq
                w = e.waypoint
                kin = robot_kinematics(e.robot, (key, w), values[key][w * n:(w + 1) * n], jac, ctx)
            M = kin.frame_pose(e.fid)
            Ri, ti = M.rotation, M.translation
            if jac:
                Je = kin.frame_jacobian(e.fid)
                if e.waypoint is not None:
                    full = np.zeros((6, values[key].size))
                    full[:, w * n:(w + 1) * n] = Je
                    Je = full
            else:
                Je = None
        else:  # pragma: no cover - construction guards
            raise TypeError(f"unknown chain element {e!r}")
        if R is None:  # the first element: its own world pose (no composition)
            R, p = Ri, np.array(ti, dtype=float)
            if jac and Je is not None:
                J[key] = np.array(Je, dtype=float)  # a copy: cached FK Jacobians stay intact
            continue
        d = R @ ti
        if jac and J:
            S = _skew(d)
            for Jk in J.values():
                # lin_new = lin + ang × d = lin - [d]× ang
                Jk[:3] -= S @ Jk[3:]
        if jac and Je is not None:
            Jw = R @ Je.reshape(2, 3, -1)
            Jw = Jw.reshape(6, -1)
            if key in J:
                J[key] = J[key] + Jw
            else:
                J[key] = Jw
        R = R @ Ri
        p = p + d
    if R is None:
        return ChainEval(np.eye(3), np.zeros(3), J)
    if len(chain) == 1:
        R = np.array(R, dtype=float)  # never hand out a Const's or the FK cache's own array
    return ChainEval(R, p, J)

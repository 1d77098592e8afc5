"""TAMP constraint factors: Kin, Grasp, Pose (placement), PoseDiff, RelPose (the T joint),
Collision, limits, and the kinematic chains they are written on. Ref and Equal come from :mod:`ftamp.nlp`."""

from ftamp.constraints.chain import Chain, ChainEval, Const, PoseVar, RobotFrame, chain_keys, evaluate_chain
from ftamp.constraints.collision import Body, Collision
from ftamp.constraints.grasp import PANDA_MAX_OPENING, TopGrasp, TouchGrasp, TwoFingerGrasp, box_sdf
from ftamp.constraints.kin import ChainPoseEqual, Kin, PoseDiff
from ftamp.constraints.limits import JointLimits, PartialEqual
from ftamp.constraints.placement import PlaceOn
from ftamp.constraints.relpose import TJoint
from ftamp.constraints.stability import StableStack
from ftamp.constraints.trajectory import Boundary, MaxStep, Smoothness, ZeroVelocity
from ftamp.nlp.factor import Equal, Ref

__all__ = [
    "Chain", "ChainEval", "Const", "PoseVar", "RobotFrame", "chain_keys", "evaluate_chain", "Body",
    "Collision", "PANDA_MAX_OPENING", "TopGrasp", "TouchGrasp", "TwoFingerGrasp", "box_sdf",
    "ChainPoseEqual", "Kin", "PoseDiff", "JointLimits", "PartialEqual", "PlaceOn", "StableStack", "TJoint", "Equal", "Ref", "MaxStep", "Smoothness", "Boundary", "ZeroVelocity",
]

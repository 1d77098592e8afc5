"""How Π builds a graph: keyframes only, or with trajectories (waypoints, margins, weights)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["BuildOptions"]


@dataclass(frozen=True)
class BuildOptions:
    trajectories: bool = False
    waypoints: int = 20
    object_trajectories: bool = False     #: τ for objects (fully determined: zero velocity)
    trajectory_collisions: bool = True
    #: collision margin at trajectory waypoints; the world's margin applies when it is larger
    #: (a larger margin makes close grasp approaches infeasible)
    trajectory_margin: float = 0.0
    self_collision: bool = True
    self_collision_margin: float = 0.0   #: the capsules already contain the meshes
    smoothness_weight: float = 1.0
    #: waypoints at the start/end of a phase where the hand may touch the object it releases/picks
    contact_waypoints: int = 3
    #: per-phase exceptions to ``waypoints``: ((phase, W), ...), phase k runs from keyframe
    #: k−1 to k (e.g. one phase refined after the validator found a collision between waypoints)
    phase_waypoints: tuple = ()

    def waypoints_of(self, phase: int) -> int:
        """Waypoints of the phase from keyframe ``phase − 1`` to keyframe ``phase``."""
        for p, w in self.phase_waypoints:
            if p == phase:
                return int(w)
        return self.waypoints

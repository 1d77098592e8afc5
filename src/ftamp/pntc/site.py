"""Where Π applies a rule: a keyframe, a pair of consecutive keyframes, a phase between them,
or one waypoint of a phase."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Site"]


@dataclass(frozen=True)
class Site:
    """Step ``k`` (scope ``state``), the pair k, k+1 (``pair``), the phase from keyframe k to
    k+1 (``phase``), or waypoint ``waypoint`` of that phase (``waypoint``). A waypoint has the
    discrete structure of keyframe k: its rules read the partial state of step k."""

    k: int
    waypoint: int | None = None

    @property
    def phase(self) -> int:
        """The phase that ends at keyframe k + 1 (its trajectory variables are ``tau_E_{k+1}``)."""
        return self.k + 1

    @property
    def tag(self) -> str:
        """The site in factor names: ``3`` or ``tau4[2]``."""
        return f"{self.k}" if self.waypoint is None else f"tau{self.k + 1}[{self.waypoint}]"

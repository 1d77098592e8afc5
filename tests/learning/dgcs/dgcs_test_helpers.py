"""What the DGCS scenario tests share (imported by the test modules of this folder)."""

from __future__ import annotations

from ftamp.learning.dgcs.scenes import TAU_RES, TAU_X0, TAU_Y0


def pixel(x: float, y: float) -> tuple[int, int]:
    """(row, column) of τ's pixel holding the world point (x, y): the camera of
    docs/learning.md, written out here independently of the renderer."""
    return int((y - TAU_Y0) / TAU_RES), int((x - TAU_X0) / TAU_RES)

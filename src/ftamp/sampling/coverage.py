"""Projected coverage of a set of full samples (thesis ch. 6, "Number of Samples and
Approximate Coverage"): each sample is projected onto each variable, that variable's space is
cut into cells, and the occupied cells are counted (a cell occupied by several samples counts
once). Methods are compared by dividing their counts by a reference method's (the thesis
normalises by *Tree*)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.variable import VarType

__all__ = ["CELL_SIZES", "cell_sizes", "projected_coverage", "normalised_coverage"]

#: cell edge per variable type: radians for joints, metres / radians for poses
CELL_SIZES = {VarType.ROBOT_CONF: 0.25, "position": 0.02, "rotation": 0.25, "generic": 0.1}


def cell_sizes(nlp: FactoredNLP) -> dict[str, np.ndarray]:
    """Per variable of ``nlp``, the cell edge of each coordinate."""
    out = {}
    for v in nlp.variables:
        if v.vtype == VarType.ROBOT_CONF:
            c = np.full(v.dim, CELL_SIZES[VarType.ROBOT_CONF])
        elif v.vtype in (VarType.OBJECT_POSE, VarType.RELATIVE_POSE) and v.dim == 6:
            c = np.array([CELL_SIZES["position"]] * 3 + [CELL_SIZES["rotation"]] * 3)
        else:
            c = np.full(v.dim, CELL_SIZES["generic"])
        out[v.key] = c
    return out


def projected_coverage(samples: Sequence[Mapping[str, np.ndarray]], cells: Mapping[str, np.ndarray]
                       ) -> dict[str, int]:
    """Per variable, the number of occupied cells."""
    out = {}
    for k, c in cells.items():
        occ = {tuple(np.floor(np.asarray(s[k], dtype=float) / c).astype(int).tolist())
               for s in samples if k in s}
        out[k] = len(occ)
    return out


def normalised_coverage(coverage: Mapping[str, int], reference: Mapping[str, int]) -> dict[str, float]:
    """``coverage / reference`` per variable (nan where the reference has none)."""
    return {k: (coverage.get(k, 0) / reference[k]) if reference.get(k) else float("nan")
            for k in reference}

"""Projected coverage of a set of full samples (thesis ch. 6, "Number of Samples and
Approximate Coverage"): each sample is projected onto each variable, that variable's space is
cut into cells, and the occupied cells are counted (a cell occupied by several samples counts
once). Methods are compared by dividing their counts by a reference method's (the thesis
normalises by *Tree*).

A distribution-level diversity figure beside it (the issue's "nearest-neighbour distances
between samples"): :func:`nearest_neighbour_distances` — per sample, the distance to its closest
other sample, every coordinate in units of its coverage cell (so a joint counts in 0.25 rad,
a position in 2 cm); compare methods on the same number of samples, since the distances
shrink as samples are added."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ftamp.errors import InputError
from ftamp.nlp.graph import FactoredNLP
from ftamp.nlp.variable import VarType

__all__ = ["CELL_SIZES", "cell_sizes", "projected_coverage", "normalised_coverage",
           "nearest_neighbour_distances", "mean_nearest_neighbour"]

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


def _stack(samples: Sequence[Mapping[str, np.ndarray]], cells: Mapping[str, np.ndarray]) -> np.ndarray:
    keys = list(cells)
    for i, smp in enumerate(samples):
        missing = [k for k in keys if k not in smp]
        if missing:
            raise InputError("every sample needs a value for every variable", field=f"samples[{i}]",
                             value=missing)
    return np.array([np.concatenate([np.asarray(smp[k], dtype=float).ravel() / cells[k]
                                     for k in keys]) for smp in samples])


def nearest_neighbour_distances(samples: Sequence[Mapping[str, np.ndarray]],
                                cells: Mapping[str, np.ndarray]) -> np.ndarray:
    """Per sample, the Euclidean distance to its nearest other sample over every variable of
    ``cells``, each coordinate divided by its cell edge. Needs at least 2 samples."""
    if len(samples) < 2:
        raise InputError("nearest-neighbour distances need at least 2 samples", field="samples",
                         value=len(samples))
    X = _stack(samples, cells)
    d2 = np.sum((X[:, None, :] - X[None, :, :]) ** 2, axis=-1)
    np.fill_diagonal(d2, np.inf)
    return np.sqrt(np.min(d2, axis=1))


def mean_nearest_neighbour(samples: Sequence[Mapping[str, np.ndarray]],
                           cells: Mapping[str, np.ndarray]) -> float:
    """The mean of :func:`nearest_neighbour_distances`."""
    return float(np.mean(nearest_neighbour_distances(samples, cells)))

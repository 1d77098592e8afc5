"""Projected coverage: occupied cells per variable, normalised by a reference method."""

import math

import numpy as np

from ftamp.sampling import cell_sizes, normalised_coverage, projected_coverage


def test_projected_coverage_counts_cells_once(pick_place):
    cells = cell_sizes(pick_place.nlp)
    assert np.allclose(cells["Q_1"], 0.25) and cells["Q_1"].size == 7
    assert np.allclose(cells["B_1"], [0.02] * 3 + [0.25] * 3)
    z = {k: np.zeros(v.dim) for k, v in ((v.key, v) for v in pick_place.nlp.variables)}
    near = {k: v + 0.001 for k, v in z.items()}          # the same cells as z
    far = {k: v + 1.0 for k, v in z.items()}             # other cells everywhere
    cov = projected_coverage([z, near, far], cells)
    assert cov == {k: 2 for k in z}
    ref = projected_coverage([z, far, {k: v - 1.0 for k, v in z.items()}, near], cells)
    norm = normalised_coverage(cov, ref)
    assert norm == {k: 2 / 3 for k in z}
    assert math.isnan(normalised_coverage(cov, {"Q_1": 0})["Q_1"])

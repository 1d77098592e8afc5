"""Benchmark plots: files, image content, thesis markers, unsolved bars, ordering, errors."""

from __future__ import annotations

import numpy as np
import pytest

from ftamp.benchmarks.thesis import FNPP_TRNG
from ftamp.errors import InputError
from ftamp.viz.bench_plots import (
    PLOT_NAMES, THESIS_GID, UNSOLVED_GID, plot_benchmark, sort_problems,
)


def _entry(runs, solved, t=None, tstd=None, n=None, nstd=None):
    return {"runs": runs, "solved": solved, "rate": solved / runs, "time_mean": t,
            "time_std": tstd, "nlp_mean": n, "nlp_std": nstd,
            "plan_length_min": 3 if solved else None}


@pytest.fixture
def summary():
    return {
        ("lab_2", "fnpp_trng"): _entry(3, 3, 2.5, 0.4, 22.0, 3.0),
        ("lab_2", "single_plan"): _entry(3, 0),                      # unsolved
        ("lab_1", "fnpp_trng"): _entry(3, 3, 3.0, 0.5, 30.0, 4.0),
        ("lab_1", "single_plan"): _entry(3, 2, 9.0, 1.0, 80.0, 5.0),  # partly solved
    }


def _artists(fig, gid):
    ax = fig.axes[0]
    return [a for a in ax.get_children() if a.get_gid() == gid]


def test_writes_three_nontrivial_pngs(tmp_path, summary):
    import matplotlib.image as mpimg

    out = tmp_path / "plots"
    paths = plot_benchmark(summary, out)
    assert [p.name for p in paths] == list(PLOT_NAMES)
    for p in paths:
        assert p.is_file() and p.parent == out
        img = mpimg.imread(p)
        assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 400
        assert float(np.var(img[..., :3])) > 1e-3  # not a blank canvas
        assert p.stat().st_size > 5000


def test_thesis_markers_and_unsolved_bars(tmp_path, summary):
    paths, figs = plot_benchmark(summary, tmp_path, return_figures=True)
    assert set(figs) == {"time", "nlps", "success"}
    assert len(paths) == 3

    for key, col in (("time", 0), ("nlps", 1)):
        marks = _artists(figs[key], THESIS_GID)
        assert len(marks) == 1
        segs = marks[0].get_segments()
        # one tick per problem, at the thesis' value, centred on its group (lab_1 at x=0)
        assert len(segs) == 2
        ys = sorted(seg[0][1] for seg in segs)
        assert ys == sorted([FNPP_TRNG["lab_1"][col], FNPP_TRNG["lab_2"][col]])
        centres = sorted((seg[0][0] + seg[1][0]) / 2 for seg in segs)
        assert centres == pytest.approx([0.0, 1.0])
        assert figs[key].axes[0].get_yscale() == "log"
        # exactly the one unsolved pair is drawn as an empty hatched bar
        unsolved = _artists(figs[key], UNSOLVED_GID)
        assert len(unsolved) == 1 and unsolved[0].get_hatch()
        assert unsolved[0].get_facecolor()[3] == 0.0
        texts = [t.get_text() for t in figs[key].axes[0].texts]
        assert "unsolved" in texts and "2/3" in texts

    # the success plot has no thesis marker but the same unsolved bar
    assert _artists(figs["success"], THESIS_GID) == []
    assert len(_artists(figs["success"], UNSOLVED_GID)) == 1
    heights = sorted(round(r.get_height(), 3) for r in figs["success"].axes[0].patches
                     if r.get_gid() != UNSOLVED_GID)
    assert heights == [0.667, 1.0, 1.0]


def test_problem_order_and_solver_selection(tmp_path, summary):
    _, figs = plot_benchmark(summary, tmp_path, solvers=["fnpp_trng"], return_figures=True)
    ax = figs["time"].axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["lab_1", "lab_2"]
    # only fnpp_trng bars: two solved bars, no unsolved bar
    assert _artists(figs["time"], UNSOLVED_GID) == []
    labels = ax.get_legend_handles_labels()[1]
    assert "single_plan" not in labels and "fnpp_trng" in labels


def test_unknown_problem_has_no_marker(tmp_path):
    summ = {("my_problem", "fnpp_trng"): _entry(2, 2, 1.0, 0.1, 5.0, 1.0)}
    _, figs = plot_benchmark(summ, tmp_path, return_figures=True)
    assert _artists(figs["time"], THESIS_GID) == []
    assert (tmp_path / "time.png").is_file()


def test_sort_problems():
    names = ["work_1", "lab_10", "field_2", "lab_2", "zeta", "lab_1", "field_1", "hanoi_tower"]
    assert sort_problems(names) == ["lab_1", "lab_2", "lab_10", "field_1", "field_2", "work_1",
                                    "hanoi_tower", "zeta"]


@pytest.mark.parametrize("bad, message", [
    ({}, "expected a non-empty summary"),
    ({("lab_1",): {}}, r"summary keys must be \(problem, solver\) string pairs"),
    ({("lab_1", "s"): {"runs": 1}}, r"missing keys \['solved', 'rate'"),
    ({("lab_1", "s"): {**_entry(1, 1, 1, 0, 1, 0), "rate": 2.0}},
     r"rate', value 2\.0: rate must be a number in \[0, 1\]")])
def test_malformed_summary_raises(tmp_path, bad, message):
    with pytest.raises(InputError, match=message):
        plot_benchmark(bad, tmp_path)


def test_solvers_not_in_summary_raises(tmp_path, summary):
    with pytest.raises(InputError, match="solvers"):
        plot_benchmark(summary, tmp_path, solvers=["nope"])

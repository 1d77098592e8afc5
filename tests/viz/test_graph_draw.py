"""Factor-graph drawings (matplotlib): files are written, colours and counts follow the graph."""

from __future__ import annotations

import numpy as np
import pytest

from ftamp.benchmarks import problem_path
from ftamp.errors import InputError, UnknownNameError
from ftamp.pntc.builder import BuildOptions, build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem
from ftamp.viz.graph_draw import COLLISION_COLOR, HIGHLIGHT_COLOR, draw_factor_graph

PLAN = ["pick B Q B_init", "place B Q red_table"]


@pytest.fixture(scope="module")
def domain():
    return domain_from_problem(load_problem(problem_path("pick_place")))


@pytest.fixture(scope="module")
def graph(domain):
    return build_graph(domain, PLAN)


def _rgb(path):
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB")).astype(int)


def _count_colour(img, hexcol, tol=30):
    c = np.array([int(hexcol[i:i + 2], 16) for i in (1, 3, 5)])
    return int(np.sum(np.all(np.abs(img - c) <= tol, axis=-1)))


def test_png_written_with_every_factor(graph, tmp_path):
    res = draw_factor_graph(graph, tmp_path / "g.png", title="pick and place")
    assert res.path.is_file() and res.path.stat().st_size > 1000
    assert res.n_variables == len(graph.nlp.variables)
    assert res.n_factors == res.n_drawn == len(graph.nlp.factors)
    assert res.n_hidden == 0 and res.highlighted_factors == 0
    img = _rgb(res.path)
    assert _count_colour(img, COLLISION_COLOR) > 50          # brown collision squares
    assert _count_colour(img, HIGHLIGHT_COLOR) == 0


def test_conflict_is_highlighted_in_red(graph, tmp_path):
    kin = [f for f in graph.nlp.factors if f.ftype == "Kin"]
    grasp = [f.name for f in graph.nlp.factors if f.ftype == "Grasp"]
    res = draw_factor_graph(graph, tmp_path / "c.png", highlight_factors=kin + grasp,
                            highlight_variables=["B_1"])
    assert res.highlighted_factors == len(kin) + len(grasp) == 3
    assert res.highlighted_variables == 1
    assert _count_colour(_rgb(res.path), HIGHLIGHT_COLOR) > 200


def test_highlight_by_index_and_inside_a_collision_group(graph, tmp_path):
    idx = next(i for i, f in enumerate(graph.nlp.factors) if f.ftype == "Collision")
    res = draw_factor_graph(graph, tmp_path / "i.png", highlight_factors=[idx])
    assert res.highlighted_factors == 1


def test_hide_collisions_and_grouping(graph, tmp_path):
    n_coll = sum(f.ftype == "Collision" for f in graph.nlp.factors)
    res = draw_factor_graph(graph, tmp_path / "h.png", hide=("Collision",))
    assert res.n_hidden == n_coll and res.n_drawn == len(graph.nlp.factors) - n_coll
    assert _count_colour(_rgb(res.path), COLLISION_COLOR) == 0
    grouped = draw_factor_graph(graph, tmp_path / "g.png", group=True)
    single = draw_factor_graph(graph, tmp_path / "s.png", group=False)
    assert grouped.n_squares < single.n_squares == len(graph.nlp.factors)
    # a highlighted factor is drawn even when its type is hidden
    coll = next(f for f in graph.nlp.factors if f.ftype == "Collision")
    res = draw_factor_graph(graph, tmp_path / "hh.png", hide=("Collision",),
                            highlight_factors=[coll])
    assert res.highlighted_factors == 1 and res.n_hidden == n_coll - 1


def test_svg_of_trajectory_graph_and_bare_nlp(domain, tmp_path):
    g = build_graph(domain, PLAN, BuildOptions(trajectories=True, waypoints=4))
    res = draw_factor_graph(g.nlp, tmp_path / "t.svg", hide=("Smoothness",))
    text = res.path.read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text
    assert res.n_variables == len(g.nlp.variables)
    assert any(f.ftype == "Boundary" for f in g.nlp.factors)


def test_bad_arguments(graph, tmp_path):
    with pytest.raises(UnknownNameError, match=r"value 'NoSuchFactor\(1\)': no factor of this name"):
        draw_factor_graph(graph, tmp_path / "x.png", highlight_factors=["NoSuchFactor(1)"])
    with pytest.raises(UnknownNameError, match="value 'Z_9': no variable of this key"):
        draw_factor_graph(graph, tmp_path / "x.png", highlight_variables=["Z_9"])
    with pytest.raises(InputError, match=r"x\.gif': picture must end in \.png, \.svg or \.pdf"):
        draw_factor_graph(graph, tmp_path / "x.gif")
    with pytest.raises(InputError, match="value 'object': expected a PNTCGraph or a FactoredNLP"):
        draw_factor_graph(object(), tmp_path / "x.png")

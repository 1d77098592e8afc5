"""PNTCGraph.trace / span / window on the Field scene (a fixed Panda F, a mobile Panda M): the
partial states that generate a subgraph, with the repeat and merge flags, anchoring and the
offset; the steps a factor spans and the windows of steps."""

import json

import pytest

from ftamp.benchmarks import problem_path
from ftamp.pntc import Trace
from ftamp.pntc.builder import (BuildOptions, build_graph, merge_stutter, stutter_invariant,
                                trace_back)
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem

# M holds B1 at steps 3, 4 and 5 while F moves B2 (steps 4, 5), then places B1 at step 6
PLAN = ["start_move M", "end_move M", "pick B1 M B1_init", "pick B2 F B2_init",
        "place B2 F bench", "place B1 M east_pad"]
HELD = {"parent_B1": "M"}


@pytest.fixture(scope="module")
def field2():
    return domain_from_problem(load_problem(problem_path("field_2")))


@pytest.fixture(scope="module")
def graph(field2):
    return build_graph(field2, PLAN)


def _named(g, *names):
    by_name = {f.name: f for f in g.nlp.factors}
    return [by_name[n] for n in names]


def test_a_held_object_traces_to_its_run_of_partial_states(graph):
    fs = _named(graph, "Grasp(B1_3)", "Grasp(B1_4)", "Grasp(B1_5)", "Equal(B1_3,B1_4)",
                "Equal(B1_4,B1_5)", "Kin(B1_5->B1_6 place)")
    t = graph.trace(fs, merge=False)
    assert t.offset == 3 and not t.anchored and t.repeat
    assert t.partial_states == (HELD, HELD, HELD, {"parent_B1": "east_pad"})
    # merged: only equal ties steps 3-4 and 4-5, so the run of "M holds B1" is held once
    assert graph.trace(fs) == Trace(3, (HELD, {"parent_B1": "east_pad"}), False, True)
    # without repeat: neither stutter-invariant in the answer nor merged
    assert graph.trace(fs, repeat=False) == Trace(3, t.partial_states, False, False)
    assert graph.trace(fs).to_dict() == {"offset": 3, "partial_states": [HELD, {"parent_B1": "east_pad"}],
                                         "anchored": False, "repeat": True}
    json.dumps(t.to_dict())


def test_the_partial_states_are_fresh_dicts(graph):
    fs = _named(graph, "Grasp(B1_3)", "Grasp(B1_4)")
    t = graph.trace(fs, merge=False)
    t.partial_states[0]["parent_B1"] = "changed"
    assert graph.trace(fs, merge=False).partial_states[0] == HELD
    assert t.partial_states[0] is not t.partial_states[1]


def test_a_rule_reading_two_equal_steps_keeps_them_apart(graph):
    """B1's collisions at step 4 read its parent at step 3 too (the contact exception of a
    switch): with one of them, steps 3 and 4 are not merged although their partial states are
    equal; with equal alone they are."""
    fs = _named(graph, "Grasp(B1_3)", "Grasp(B1_4)", "Equal(B1_3,B1_4)")
    assert graph.trace(fs).partial_states == (HELD,)
    col = _named(graph, "Collision(B1,static@4)")
    assert graph.origin(col[0]).fact_dict() == {3: HELD, 4: HELD}
    t = graph.trace(fs + col)
    assert t.repeat and t.partial_states == (HELD, HELD)


def test_anchored_factors_trace_from_step_0(graph):
    ref = _named(graph, "Ref(M_0)")
    t = graph.trace(ref)
    assert t.anchored and t.offset == 0 and t.partial_states == ({},)
    anchored = [f for f in graph.nlp.factors if graph.origin(f).anchored]
    assert any(graph.origin(f).rule == "collision" for f in anchored)   # contact exceptions at 0
    assert all(graph.span(f)[0] == 0 for f in anchored)
    assert graph.trace([]) == Trace(0, (), False, True)


def test_trajectory_factors_are_never_repeated(field2):
    g = build_graph(field2, PLAN[:3], BuildOptions(trajectories=True, waypoints=4))
    traj = [f for f in g.nlp.factors if g.origin(f).rule.startswith("traj")][:3]
    assert traj and not g.trace(traj).repeat and not g.trace(traj, merge=False).repeat


def test_trace_is_the_three_passes_in_one(graph):
    """trace == trace_back, then stutter_invariant, then merge_stutter, on many subsets."""
    fs = list(graph.nlp.factors)
    subsets = [[f] for f in fs[::7]] + [fs, fs[: len(fs) // 2], fs[len(fs) // 3:]]
    subsets += [[f for f in fs if graph.span(f)[0] >= k] for k in range(graph.K + 1)]
    for sub in subsets:
        off, seq, anchored = trace_back(graph, sub)
        rep = stutter_invariant(graph, sub)
        merged = merge_stutter(graph, sub, off, seq) if rep else seq
        assert graph.trace(sub) == Trace(off, tuple(merged), anchored, rep)
        assert graph.trace(sub, merge=False) == Trace(off, tuple(seq), anchored, rep)
        assert graph.trace(sub, repeat=False) == Trace(off, tuple(seq), anchored, False)


def test_span_covers_the_facts_and_the_variables(graph):
    (kin, eq, grasp) = _named(graph, "Kin(B1_5->B1_6 place)", "Equal(B1_3,B1_4)", "Grasp(B1_3)")
    assert graph.span(kin) == (5, 6) and graph.span(eq) == (3, 4) and graph.span(grasp) == (3, 3)
    for f in graph.nlp.factors:
        lo, hi = graph.span(f)
        times = {graph.nlp.variable(k).time for k in f.keys}
        assert lo <= min(times) and max(times) <= hi, f.name


def test_window_keeps_the_factors_spanning_inside(graph):
    K = graph.K
    assert graph.window(0, K).factors == graph.nlp.factors
    w = graph.window(3, 5)
    inside = [f for f in graph.nlp.factors if 3 <= graph.span(f)[0] and graph.span(f)[1] <= 5]
    assert w.factors == tuple(inside) and inside
    assert {graph.nlp.variable(k).time for k in w.keys} <= {3, 4, 5}
    # anchored factors are kept where they fit (window from 0)
    assert any(graph.origin(f).anchored for f in graph.window(0, 0).factors)
    assert not any(graph.origin(f).anchored for f in graph.window(1, K).factors)
    # a window of a subgraph: only that subgraph's factors
    sub = graph.nlp.subgraph(lambda f: f.ftype != "Collision")
    ws = graph.window(2, 4, sub)
    assert ws.factors == tuple(f for f in graph.window(2, 4).factors if f.ftype != "Collision")

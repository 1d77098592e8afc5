"""The factored NLPs that Π generates, compared with the thesis figures, and PNTC's properties."""

import json
from pathlib import Path

import numpy as np
import pytest

from ftamp.nlp import VarType, solve
from ftamp.pntc.builder import BuildOptions, build_graph, build_partial_graph, trace_back

#: the factor graphs of the thesis' figures (ch. 5, "Factored-NLP"), parsed from their TikZ source
FIGS = Path(__file__).resolve().parent / "data" / "thesis_fig_factored_nlp_graphs.json"

PLANS = {
    "pick_and_place": ("pick_place", ["pick B Q B_init", "place B Q red_table"]),
    "handover_plan_pick_handover_place": ("two_robot", ["pick B Q B_init", "handover B Q W", "place B W A"]),
    "handover_scene_plan_pick_place_on_A": ("two_robot", ["pick B Q B_init", "place B Q A"]),
}
COMPARED = {"Ref", "Grasp", "Pose", "Kin", "Equal", "collision", "boundary"}


def fig_var(v: str) -> str:
    """'b0' -> 'B_0'; 'tauq1' (phase ending at keyframe 2) -> 'tau_Q_2'."""
    if v.startswith("tau"):
        return f"tau_{v[3].upper()}_{int(v[4:]) + 1}"
    return f"{v[0].upper()}_{v[1:]}"


def our_factors(graph):
    """(type, variables) of our factors, in the figures' vocabulary: pairwise collisions between
    entities ('collision'), trajectory waypoints grouped into one τ node, robot boundaries."""
    out = set()
    for f in graph.nlp.factors:
        o = graph.origin(f)
        keys = set()
        for k in f.keys:
            v = graph.nlp.variable(k)
            keys.add(f"tau_{v.entity}_{v.time}" if v.vtype == VarType.TRAJECTORY else k)
        if f.ftype == "Collision":
            a, b = f.entities
            if o.rule != "collision" or "static" in (a, b) or a == b:
                continue
            out.add(("collision", frozenset(keys)))
        elif f.ftype == "Boundary":
            out.add(("boundary", frozenset(keys)))
        elif f.ftype in COMPARED:
            out.add((f.ftype, frozenset(keys)))
    return out


@pytest.mark.parametrize("fig", list(PLANS))
def test_graph_matches_thesis_figure(fig, pick_place_domain, two_robot_domain):
    data = json.loads(FIGS.read_text())[fig]
    which, plan = PLANS[fig]
    dom = pick_place_domain if which == "pick_place" else two_robot_domain
    g = build_graph(dom, plan, BuildOptions(trajectories=True, waypoints=5,
                                            trajectory_collisions=False))
    ours = our_factors(g)
    # the figures draw robot trajectories (and τ^a, τ^w); object trajectories and the boundaries
    # of τ^b / τ^q in the two-robot figures are omitted by their captions
    drawn_taus = {fig_var(v["id"]) for v in data["variables"] if v["id"].startswith("tau")}
    objects = set(dom.world.objects)
    K = len(plan)
    theirs = set()
    for f in data["factors"]:
        keys = frozenset(fig_var(v) for v in f["vars"])
        if f["type"] == "boundary" and any(k.startswith("tau_") and k.split("_")[1] in objects for k in keys):
            continue  # object trajectories: zero velocity makes them redundant; built on request
        if fig == "handover_scene_plan_pick_place_on_A" and f["type"] == "collision" and \
                any(k.endswith(f"_{K}") for k in keys):
            # the figure's last column repeats the collisions of the handover plan (B held by
            # W), which this plan never does; we compare the other columns
            continue
        theirs.add((f["type"], keys))
    if fig == "handover_scene_plan_pick_place_on_A":
        ours = {(t, k) for t, k in ours if not (t == "collision" and any(x.endswith(f"_{K}") for x in k))}
    ours = {(t, k) for t, k in ours
            if not (t == "boundary" and not any(x in drawn_taus for x in k))}
    assert theirs - ours == set(), f"factors of the figure that we do not generate: {theirs - ours}"
    assert ours - theirs == set(), f"factors we generate that the figure does not show: {ours - theirs}"


def test_local_time_connectivity(two_robot_domain):
    g = build_graph(two_robot_domain, PLANS["handover_plan_pick_handover_place"][1])
    for f in g.nlp.factors:
        times = {g.nlp.variable(k).time for k in f.keys}
        assert max(times) - min(times) <= 1, f


def _shifted(graph, offset):
    sig = set()
    for f in graph.nlp.factors:
        keys = []
        for k in f.keys:
            v = graph.nlp.variable(k)
            keys.append((v.vtype, v.entity, v.time + offset))
        sig.add((f.label(), tuple(keys)))
    return sig


def test_factor_time_invariance(two_robot_domain):
    """M of a partial-state sequence found at any offset is a subgraph of G."""
    plan = ["pick B Q B_init", "handover B Q W", "place B W A"]
    g = build_graph(two_robot_domain, plan)
    states = g.states
    # the partial states <s_1, s_2> restricted to B's parent
    seq = [{"parent_B": s["parent_B"]} for s in states[1:3]]
    m = build_partial_graph(two_robot_domain, seq)
    assert len(m.nlp) > 0
    assert _shifted(m, 1) <= _shifted(g, 0)
    # and the same sequence inside a longer plan at another offset (A moved first)
    plan2 = ["pick A W A_init", "place A W table"] + plan
    g2 = build_graph(two_robot_domain, plan2)
    assert _shifted(m, 3) <= _shifted(g2, 0)


def test_trace_back_recovers_partial_states(two_robot_domain):
    plan = ["pick B Q B_init", "handover B Q W", "place B W A"]
    g = build_graph(two_robot_domain, plan)
    kin = [f for f in g.nlp.factors if f.ftype == "Kin" and f.variant == "handover"]
    off, seq, anchored = trace_back(g, kin)
    assert off == 1 and not anchored
    assert seq == [{"parent_B": "Q"}, {"parent_B": "W"}]
    # M of the traced sequence contains the factor again (at offset 1)
    m = build_partial_graph(two_robot_domain, seq)
    assert any(f.ftype == "Kin" for f in m.nlp.factors)


def test_worked_examples_feasible_and_infeasible(two_robot_domain, pick_place_domain):
    pp = build_graph(pick_place_domain, PLANS["pick_and_place"][1])
    assert solve(pp.nlp, seed=0, restarts=3).feasible
    ok = build_graph(two_robot_domain, PLANS["handover_plan_pick_handover_place"][1])
    r = solve(ok.nlp, seed=0, restarts=3)
    assert r.feasible, r
    # Q places B on A at the far end of the table: out of reach
    bad = build_graph(two_robot_domain, PLANS["handover_scene_plan_pick_place_on_A"][1])
    r2 = solve(bad.nlp, seed=0, restarts=2)
    assert not r2.feasible


def test_every_factor_is_regenerated_by_its_traced_partial_states(two_robot_domain):
    """Soundness of conflicts: for every factor f of G, M(trace_back(f)) contains f (shifted to
    the offset) — so forbidding the traced sequence forbids every plan whose graph contains f."""
    plan = ["pick B Q B_init", "handover B Q W", "place B W A"]
    g = build_graph(two_robot_domain, plan)
    full = _shifted(g, 0)
    for f in g.nlp.factors:
        off, seq, anchored = trace_back(g, [f])
        if anchored:
            continue  # Ref(q_0): generated by the initial state only
        m = build_partial_graph(two_robot_domain, seq)
        want = (f.label(), tuple((g.nlp.variable(k).vtype, g.nlp.variable(k).entity,
                                  g.nlp.variable(k).time) for k in f.keys))
        assert want in _shifted(m, off), f.name
        assert _shifted(m, off) <= full


def test_phase_waypoints_change_one_phase_only(two_robot_domain):
    """``BuildOptions.phase_waypoints``: phase k (keyframe k−1 → k) gets its own waypoint count;
    its waypoint collisions, the interpolated initial motion and the solution follow it."""
    from ftamp.pntc.relax import interpolate_trajectories, keyframes_nlp
    from ftamp.solution import solution_from_values

    plan = PLANS["handover_plan_pick_handover_place"][1]
    base = build_graph(two_robot_domain, plan, BuildOptions(trajectories=True, waypoints=5))
    g = build_graph(two_robot_domain, plan, BuildOptions(trajectories=True, waypoints=5,
                                                         phase_waypoints=((2, 9),)))
    assert g.options.waypoints_of(2) == 9 and g.options.waypoints_of(1) == 5

    def counts(graph):
        out = {}
        for v in graph.nlp.variables:
            if v.vtype == VarType.TRAJECTORY:
                out.setdefault((v.entity, v.time), set()).add(v.meta["waypoint"])
        return out

    def collisions(graph, phase):
        return sum(1 for f in graph.nlp.factors if f.ftype == "Collision"
                   and any(graph.nlp.variable(k).vtype == VarType.TRAJECTORY
                           and graph.nlp.variable(k).time == phase for k in f.keys))

    cb, cg = counts(base), counts(g)
    for (r, k), wps in cg.items():
        assert wps == set(range(9 if k == 2 else 5)), (r, k)
        assert k == 2 or cb[r, k] == wps
    assert collisions(g, 2) > collisions(base, 2) > 0
    assert collisions(g, 1) == collisions(base, 1) and collisions(g, 3) == collisions(base, 3)
    kf = solve(keyframes_nlp(g), seed=0, restarts=3)
    assert kf.feasible
    init = interpolate_trajectories(g, kf.values)
    for r in two_robot_domain.world.robots:
        np.testing.assert_allclose(init[f"tau_{r}_2_8"], kf.values[f"{r}_2"])
        np.testing.assert_allclose(init[f"tau_{r}_2_4"], 0.5 * (kf.values[f"{r}_1"] + kf.values[f"{r}_2"]))
    sol = solution_from_values(g, init, problem="p", solver="s", seed=0, trajectory_values=init)
    assert [len(ph["Q"]) for ph in sol.trajectories] == [5, 9, 5]

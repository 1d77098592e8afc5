"""Π as a table: every factor of a graph is emitted by a rule of the table, with the factor types
the rule declares; the properties the planners ask (collision, trajectory, stutter-safe, ties,
two-step spans, relaxations) are the rule's, and relax deletes exactly what the rules say."""

import pytest

from ftamp.benchmarks import problem_path
from ftamp.pntc.builder import (STUTTER_SAFE_RULES, BuildOptions, build_graph, build_partial_graph)
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import COLLISION_TYPES, TIME_TYPES, Relaxation, relax
from ftamp.pntc.rules import (COLLISION_RULES, RULES, RULES_BY_NAME, SCOPES, STAGES, STUTTER_TIES,
                              TRAJECTORY_RULES, TWO_STEP_RULES)
from ftamp.scene import load_problem

PLAN = ["start_move M", "end_move M", "pick B1 M B1_init", "start_move M", "end_move M",
        "place B1 M east_pad"]


@pytest.fixture(scope="module")
def field_graphs():
    d = domain_from_problem(load_problem(problem_path("field_2")))
    return d, [build_graph(d, PLAN), build_graph(d, PLAN, BuildOptions(trajectories=True, waypoints=4,
                                                                        object_trajectories=True))]


def test_the_derived_rule_sets():
    assert STUTTER_SAFE_RULES == {"ref_init", "ref_robot", "equal", "kin", "grasp", "pose",
                                  "collision", "self_collision", "base_fixed", "push_contact",
                                  "push_support", "push_direction", "stability",
                                  "anchor_pose", "anchor_equal", "climb"}
    assert STUTTER_TIES == {"equal", "base_fixed", "anchor_equal"}
    assert TWO_STEP_RULES == {"equal", "kin", "base_fixed", "anchor_equal", "climb"}
    assert COLLISION_RULES == {"collision", "self_collision", "traj_collision", "self_traj_collision"}
    assert TRAJECTORY_RULES == {"traj", "traj_push_support", "traj_collision", "self_traj_collision"}
    assert COLLISION_TYPES == ("Collision",) and TIME_TYPES == ("Equal",)
    assert not STUTTER_SAFE_RULES & TRAJECTORY_RULES
    assert list(RULES_BY_NAME) == [r.name for r in RULES]
    for r in RULES:
        assert r.scope in SCOPES and r.clauses and r.ftypes and r.doc
        assert {c.stage for c in r.clauses} <= {s.name for s in STAGES[r.scope]}, r.name


def test_every_factor_comes_from_a_rule_of_the_table(field_graphs):
    _, graphs = field_graphs
    seen = set()
    for g in graphs:
        for f in g.nlp.factors:
            o = g.origin(f)
            rule = o.definition
            seen.add(rule.name)
            assert f.ftype in rule.ftypes, (rule.name, f.name)
            assert o.is_collision == ("collision" in rule.name) == rule.collision
            assert o.is_trajectory == rule.trajectory == (rule.scope in ("phase", "waypoint"))
            lo, hi = o.span
            assert o.last_step == o.step + rule.two_steps and lo <= o.step <= o.last_step <= hi
    assert seen >= {"ref_robot", "ref_init", "grasp", "pose", "collision", "self_collision",
                    "base_fixed", "equal", "kin", "traj", "traj_collision", "self_traj_collision"}


@pytest.mark.parametrize("flag", ["no_collision", "no_time"])
def test_relax_deletes_what_the_rules_say(field_graphs, flag):
    _, graphs = field_graphs
    for g in graphs:
        kept = set(relax(g.nlp, Relaxation(no_trajectory=False, **{flag: True})).factors)
        for f in g.nlp.factors:
            assert (f not in kept) == (flag in g.origin(f).definition.removed_by), f.name


def test_partial_graphs_bind_their_factors_too(field_graphs):
    d, (g, _) = field_graphs
    m = build_partial_graph(d, [{"parent_B1": "M", "base_M": "parked"}] * 2)
    assert len(m.nlp) and all(m.origin(f).rule in RULES_BY_NAME for f in m.nlp.factors)
    assert not any(m.origin(f).anchored for f in m.nlp.factors)
    assert all(m.binding(f).factor is f for f in m.nlp.factors)

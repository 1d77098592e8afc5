"""The conflict model's graph (typed nodes, ordered typed hyperedges, unary constraints folded
in), its labels (minimal infeasible subgraphs, each checked minimal) and the random problems,
on lab_1 (block1 must travel from W's side to Q's pad) and generated scenes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ftamp.benchmarks import problem_path
from ftamp.learning.conflicts.graph import (FEATURE_DIM, LAYOUT, LAYOUT_SIGNATURE, UNARY_TYPES,
                                            constraint_type, encode_nlp, layout_hash,
                                            pack_strings, plan_tokens, scene_vector,
                                            unpack_strings)
from ftamp.learning.conflicts.data import conflict_item
from ftamp.learning.conflicts.labels import is_minimal, label_context, minimal_conflicts
from ftamp.learning.conflicts.problems import ProblemSpec, generate, random_problem
from ftamp.learning.datasets import item_seed, open_dataset
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.scene import load_problem
from ftamp.solvers.conflicts import Oracle

#: W cannot reach goal_left (1.31 m from its base): the place is infeasible
PLAN_BAD = ["pick block1 W block1_init", "place block1 W goal_left"]


@pytest.fixture(scope="module")
def lab1():
    d = domain_from_problem(load_problem(problem_path("lab_1")))
    g = build_graph(d, PLAN_BAD)
    return d, g, keyframes_nlp(g)


def _off(name):
    o = 0
    for n, w in LAYOUT:
        if n == name:
            return o
        o += w
    raise KeyError(name)


def test_layout_signature_is_pinned_to_the_layout():
    # a change of LAYOUT / UNARY_TYPES / token or scene widths needs a new LAYOUT_SIGNATURE
    # (models and datasets of the old layout must be refused): update both together
    assert (LAYOUT_SIGNATURE, layout_hash()) == ("gnn_conflicts/v1", "f2dfd1a17a79")
    assert FEATURE_DIM == sum(w for _, w in LAYOUT) == 33


def test_nodes_are_the_variables_and_hyperedges_the_multi_variable_factors(lab1):
    d, _, kf = lab1
    enc = encode_nlp(kf, d.world)
    assert enc.keys == kf.keys and enc.x.shape == (len(kf.keys), FEATURE_DIM)
    multi = [f for f in kf.factors if len(f.keys) >= 2]
    assert len(enc.edge_type) == len(multi) and enc.edge_ptr[-1] == len(enc.edge_nodes)
    for e, f in enumerate(multi):     # each hyperedge: its factor's variables, in key order
        nodes = enc.edge_nodes[enc.edge_ptr[e]:enc.edge_ptr[e + 1]]
        assert [enc.keys[i] for i in nodes] == list(f.keys)
        assert enc.etypes[enc.edge_type[e]] == constraint_type(f, kf)
    kin = next(f for f in kf.factors if f.name == "Kin(block1_1->block1_2 place)")
    assert constraint_type(kin, kf) == "Kin[place](robot_conf,object_pose,object_pose)"
    held = next(f for f in kf.factors if f.name == "Collision(block1,block2@1)")
    assert constraint_type(held, kf) == "Collision(robot_conf,object_pose,object_pose)"


def test_features_fold_unary_constraints_and_geometry_but_no_time_or_name(lab1):
    d, _, kf = lab1
    enc = encode_nlp(kf, d.world)
    row = {k: enc.x[i] for i, k in enumerate(enc.keys)}
    u = _off("unary")
    q0, w1 = row["Q_0"], row["W_1"]
    assert q0[0] == 1 and q0[u + UNARY_TYPES.index("Ref")] == 1      # robot, fixed at start
    assert w1[u + UNARY_TYPES.index("Ref")] == 0
    assert q0[u + UNARY_TYPES.index("SelfCollision")] == 1
    np.testing.assert_allclose(q0[_off("pose"):_off("pose") + 3], [-0.4, -0.3, 0.6], atol=1e-9)
    b11, b12 = row["block1_1"], row["block1_2"]
    assert b11[1] == 1 and b11[_off("parent_kind") + 2] == 1                 # held by a robot
    assert b11[u + UNARY_TYPES.index("Grasp")] == 1
    assert b12[_off("parent_kind") + 1] == 1 and b12[u + UNARY_TYPES.index("Pose")] == 1
    np.testing.assert_allclose(b12[_off("size"):_off("size") + 3], [0.06, 0.15, 0.09])
    # the same object at two steps with the same parent kind differs only by its unary flags
    b20, b22 = row["block2_0"], row["block2_2"]
    np.testing.assert_allclose(b20, b22)


def test_strings_round_trip_and_plan_tokens_are_geometric(lab1):
    d, _, _ = lab1
    assert unpack_strings(pack_strings(["a b", "Kin[pick](x,y)"])) == ["a b", "Kin[pick](x,y)"]
    assert unpack_strings(pack_strings([])) == [] and pack_strings(["x"]).dtype == np.uint8
    tok = plan_tokens(PLAN_BAD, d.world)
    assert tok.shape[0] == 2 and tok[0, 0] == 1 and tok[1, 1] == 1      # pick, place
    np.testing.assert_allclose(tok[0, 7:9], [0.8, 0.1])                   # block1's start
    assert scene_vector(d.world).shape == (4 * 3 + 7 * 7,)


def test_labels_are_minimal_infeasible_subgraphs(lab1):
    d, g, kf = lab1
    ctx = label_context(0)
    lab = minimal_conflicts(g, kf, ctx, max_conflicts=3, nlp_budget=120)
    assert not lab.feasible and lab.conflicts and lab.not_minimal == 0
    names = [sorted(f.name for f in c) for c in lab.conflicts]
    assert sorted(["Grasp(block1_1)", "Kin(block1_1->block1_2 place)",
                   "Pose(block1_2 on goal_left)"]) in names
    check = Oracle(label_context(5))
    for c in lab.conflicts:           # infeasible, and every one-factor-smaller subset feasible
        assert not check.feasible(kf.subgraph(c))
        assert is_minimal(c, kf, check)
    assert {"block1_1", "block1_2", "W_2"} <= lab.variables()
    assert "Q_0" not in lab.variables()


def test_a_feasible_plan_has_no_conflict():
    d = domain_from_problem(load_problem(problem_path("lab_1")))
    plan = ["pick block1 W block1_init", "handover block1 W Q", "place block1 Q goal_left"]
    g = build_graph(d, plan)
    lab = minimal_conflicts(g, keyframes_nlp(g), label_context(0))
    assert lab.feasible and lab.conflicts == [] and lab.variables() == set()


def test_random_problems_and_plans_are_deterministic_and_apply():
    spec = ProblemSpec(n_blocks=3, n_obstacles=2, n_robots=2, min_actions=4, max_actions=7)
    a, b = generate(11, spec), generate(11, spec)
    assert a.plan == b.plan and a.problem.to_dict() == b.problem.to_dict()
    assert 4 <= len(a.plan) <= 7
    assert len(a.domain.state_sequence(a.plan)) == len(a.plan) + 1     # it applies
    other = generate(12, spec)
    assert other.problem.to_dict() != a.problem.to_dict()
    p3 = random_problem(3, ProblemSpec(n_robots=3, n_blocks=5))
    assert len(p3.robots) == 3 and len(p3.objects) == 7


TINY = Path(__file__).resolve().parent / "data" / "tiny_train"


def test_dataset_items_are_consistent():
    for _, it in open_dataset(TINY).items():
        keys = unpack_strings(it["keys"])
        assert len(keys) == len(it["x"]) == len(it["y"]) == len(it["time"])
        assert it["edge_ptr"][-1] == len(it["edge_nodes"]) and it["edge_nodes"].max() < len(keys)
        assert len(unpack_strings(it["etypes"])) > it["edge_type"].max()
        ptr, cn = it["conf_ptr"], it["conf_nodes"]
        union = set(cn.tolist())
        assert len(ptr) - 1 == it["stats"][0] >= 1                  # confirmed conflicts only
        assert union == set(np.flatnonzero(it["y"]).tolist())       # label = in some conflict
        assert all(a.dtype.kind in "biuf" for a in it.values())


@pytest.mark.slow
def test_an_item_regenerates_from_its_seed():
    data = open_dataset(TINY)
    index, stored = data.items()[0]
    again = conflict_item(index, item_seed(data.manifest.seed, index), **data.manifest.params)
    assert set(again) == set(stored)
    for k in stored:
        np.testing.assert_array_equal(again[k], stored[k], err_msg=k)

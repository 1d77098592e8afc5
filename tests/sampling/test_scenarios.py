"""The sampling scenarios as built-in problems (sample_pick_place, sample_handover_0..7), their
fixed plans (the problem format's top-level ``plan``), Expert 3 and the diversity figure."""

import numpy as np
import pytest

from ftamp import api
from ftamp.benchmarks import builtin_problems, named_problem
from ftamp.errors import InputError, ProblemFileError
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.sampling import (GenerateConfig, SamplingProblem, expert_keyframes, generate_solutions,
                            keyframe_order, mean_nearest_neighbour, nearest_neighbour_distances)
from ftamp.scene.loader import problem_from_dict, problem_from_text

HANDOVER = [f"sample_handover_{i}" for i in range(8)]
SCENARIOS = ["sample_pick_place"] + HANDOVER
HANDOVER_PLAN = ("pick B Q B_init", "handover B Q W", "place B W goal")


def _problem(name):
    prob = named_problem(name)
    return prob, SamplingProblem.from_plan(domain_from_problem(prob), list(prob.plan), name=name)


@pytest.fixture(scope="module")
def handover():
    return {n: _problem(n) for n in HANDOVER}


def test_the_scenarios_are_built_in_with_their_plans(handover):
    assert set(SCENARIOS) <= set(builtin_problems())
    prob, sp = _problem("sample_pick_place")
    assert prob.plan == ("pick B Q B_init", "place B Q goal")
    assert sp.structure.n == 4 and sp.structure.transition_graph().n_transitions == 21
    sigs, obstacles = set(), set()
    for name, (prob, sp) in handover.items():
        assert prob.plan == HANDOVER_PLAN, name
        assert [r.name for r in prob.robots] == ["Q", "W"] and all(r.kind == "panda" for r in prob.robots)
        assert dict(prob.settings.grasps) == {"B": ("two_finger",)}
        assert prob.obstacles, name  # every instance has obstacles ...
        obstacles.add(tuple(sorted((o.size, o.pose.xyz) for o in prob.obstacles)))
        # ... and the default plan's keyframe graph is one family: same structure everywhere
        s = sp.structure
        assert s.keys == ("B_1", "Q_1", "W_1", "B_2", "Q_2", "W_2", "B_3", "Q_3", "W_3")
        sigs.add(s.signature())
    assert len(sigs) == 1
    assert len(obstacles) == 8  # ... placed differently in each
    assert handover[HANDOVER[0]][1].structure.transition_graph().n_transitions == 1909


def test_every_scenario_passes_the_initial_state_check():
    for name in SCENARIOS:
        rep = api.check(name)
        assert rep.ok, (name, rep.lines())


def test_the_box_cannot_go_without_the_handover(handover):
    """The goal pad is out of Q's reach in every instance: Q's base is more than 1.05 m away
    (a Panda reaches about 0.85 m), W's less than 0.7 m."""
    for name, (prob, _) in handover.items():
        pad = next(s for s in prob.surfaces if s.name == "goal").pose.xyz
        q, w = (np.array(r.base.xyz[:2]) for r in prob.robots)
        assert np.linalg.norm(np.array(pad[:2]) - q) > 1.05, name
        assert np.linalg.norm(np.array(pad[:2]) - w) < 0.7, name


def test_sampler_returns_validated_samples_on_one_instance():
    run = api.sample("sample_handover_1", n=2, time_limit=40.0, seed=0)  # default: the file's plan
    assert run.plan == HANDOVER_PLAN
    assert len(run.solutions) == 2 and run.validated == 2
    assert run.samples_per_s > 0 and run.coverage > 0
    a, b = run.solutions
    assert a.plan == list(HANDOVER_PLAN)


def test_expert3_assigns_one_keyframe_at_a_time(handover, pick_place):
    _, sp = handover["sample_handover_1"]
    assert keyframe_order(sp) == [["B_1", "Q_1", "W_1"], ["B_2", "Q_2", "W_2"], ["B_3", "Q_3", "W_3"]]
    assert keyframe_order(pick_place) == [["B_1", "Q_1"], ["B_2", "Q_2"]]
    # Expert 3's order is one of the pruned graph's sequences (Tree could learn it)
    g, state = sp.structure.transition_graph(), 0
    for group in keyframe_order(sp):
        assert (state, state | sp.structure.mask(group)) in g
        state |= sp.structure.mask(group)
    s = pick_place.structure
    res = generate_solutions(pick_place, expert_keyframes(pick_place),
                             GenerateConfig(budget_s=120.0, max_rollouts=4), seed=0)
    assert res.method == "expert3" and res.rollouts == 4 and res.rejected == 0
    k1, k2 = s.mask(["B_1", "Q_1"]), s.full
    assert {(o.source, o.target) for o in res.operations} <= {(0, k1), (k1, k2)}
    assert (0, k1) in {(o.source, o.target) for o in res.operations}
    for smp in res.samples:
        assert smp.sequence == (("B_1", "Q_1"), ("B_2", "Q_2"))
        assert pick_place.check(smp.values, 1e-4).ok


def test_expert3_needs_keyframes(toy):
    with pytest.raises(InputError, match="keyframe"):
        keyframe_order(toy)


def test_nearest_neighbour_distances():
    cells = {"a": np.array([0.5, 0.5]), "b": np.array([2.0])}
    pts = [{"a": np.array([0.0, 0.0]), "b": np.array([0.0])},
           {"a": np.array([0.5, 0.0]), "b": np.array([0.0])},    # 1 cell from the first
           {"a": np.array([0.0, 0.0]), "b": np.array([6.0])}]    # 3 cells from the first
    d = nearest_neighbour_distances(pts, cells)
    assert d == pytest.approx([1.0, 1.0, 3.0])
    assert mean_nearest_neighbour(pts, cells) == pytest.approx(5 / 3)
    with pytest.raises(InputError, match="at least 2 samples"):
        nearest_neighbour_distances(pts[:1], cells)
    with pytest.raises(InputError, match="every variable"):
        nearest_neighbour_distances([pts[0], {"a": np.zeros(2)}], cells)


# -- the format's fixed plan -----------------------------------------------------------------------

BASE = """
name: p
robots: [{name: Q}]
surfaces: [{name: table, size: [1, 1, 0.1], pose: [0.4, 0, -0.05]}, {name: pad, size: [0.2, 0.2, 0.02], pose: [0.5, 0.2, 0.01]}]
objects: [{name: B, kind: block, size: [0.05, 0.05, 0.05], init_parent: table, init_pose: {at: [0.0, -0.2]}}]
goal: {parents: {B: pad}}
"""


def test_the_plan_field_reads_and_round_trips():
    p = problem_from_text(BASE + "plan: [pick B Q B_init, '  place   B Q pad ']\n")
    assert p.plan == ("pick B Q B_init", "place B Q pad")
    assert problem_from_text(BASE + 'plan: "pick B Q B_init; place B Q pad"\n').plan == p.plan
    assert problem_from_dict(p.to_dict()) == p and p.to_dict()["plan"] == list(p.plan)
    assert problem_from_text(BASE).plan == () and "plan" not in problem_from_text(BASE).to_dict()


@pytest.mark.parametrize("plan, field, match", [
    ("[pick B Q B_init, grab B Q pad]", "plan[1]", "unknown operator 'grab'"),
    ("[pick B Q B_init, place B Q pda]", "plan[1]", "'pda' names no entity"),
    ("[pick B Q B_init, 3]", "plan[1]", "must be a string"),
    ("{pick: B}", "plan", "must be a list"),
    ("[]", "plan", "at least one action"),
    ('"  ;  "', "plan", "at least one action"),
])
def test_a_bad_plan_field_names_the_field(plan, field, match):
    with pytest.raises(ProblemFileError, match=match) as e:
        problem_from_text(BASE + f"plan: {plan}\n", source="p.yaml")
    assert e.value.field == field and "p.yaml" in str(e.value)


def test_a_fixed_plan_that_does_not_apply_is_bad_input(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text(BASE + "plan: [place B Q pad]\n")  # B is not held
    with pytest.raises(InputError, match="fixed plan") as e:
        api.sample(str(path), n=1, time_limit=5.0)
    assert e.value.field == "plan[0]" and str(path) in str(e.value)

"""Two-ended robots in the problem format, the SAS+ task and Π: the schema's errors, the climb
operator, the chains rooted at the standing end, and the Banana plan solved and validated."""

import copy

import numpy as np
import pytest
import yaml

from ftamp import api
from ftamp.benchmarks import problem_path
from ftamp.errors import InputError, ProblemFileError
from ftamp.nlp.factor import EvalContext
from ftamp.nlp.jacobian_check import check_factor_jacobian
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.scene import load_problem, problem_from_dict, problem_to_dict
from ftamp.symbolic import validate_plan
from ftamp.validate import validate_solution

PLAN = ["pick box W box_init", "place box W floor", "climb W foot_b W_init box",
        "pick banana W banana_init", "place banana W stand"]


@pytest.fixture(scope="module")
def banana():
    p = load_problem(problem_path("sample_banana_0"))
    return p, domain_from_problem(p)


def _raw():
    return yaml.safe_load(problem_path("sample_banana_0").read_text())


def _load(d):
    return problem_from_dict(d, source="b.yaml")


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["robots"][0].update(gripper_frame="foot_b"), "robots[0].gripper_frame"),
    (lambda d: d["robots"][0].update(anchor_end="foot_c"), "robots[0].anchor_end"),
    (lambda d: d["robots"][0].update(ends=["foot_a"]), "robots[0].ends"),
    (lambda d: d["robots"][0].update(q_init=[0.0] * 7), "robots[0].q_init"),
    (lambda d: d["robots"].append({"name": "Q", "kind": "panda", "base": [2, 2, 0],
                                    "anchor_end": "foot_a"}), "robots[1].anchor_end"),
    (lambda d: d["actions"]["climb"].update(robots=["box"]), "actions.climb.robots[0]"),
    (lambda d: d["actions"]["climb"].update(targets=["hook"]), "actions.climb.targets[0]"),
    (lambda d: d.update(plan=["climb W foot_c W_init box"]), "plan[0]"),
    (lambda d: d["settings"].update(sampling_evaluations=0), "settings.sampling_evaluations"),
    (lambda d: d["settings"].update(sampling_init="random"), "settings.sampling_init"),
])
def test_schema_errors_name_the_field(edit, field):
    d = _raw()
    edit(d)
    with pytest.raises(ProblemFileError) as e:
        _load(d)
    assert field in str(e.value), str(e.value)


def test_own_urdf_needs_its_ends(tmp_path):
    from ftamp.robots import climber_urdf_path
    d = _raw()
    d["robots"][0]["urdf"] = str(climber_urdf_path())
    with pytest.raises(ProblemFileError, match="ends"):
        _load(d)
    d["robots"][0]["ends"] = ["foot_a", "link5"]       # not on the chain's last joint
    d.pop("plan")                                       # (it names foot_b)
    with pytest.raises(ProblemFileError, match="robots.W.ends"):
        domain_from_problem(_load(d))
    d["robots"][0]["ends"] = ["foot_a", "foot_b"]
    assert domain_from_problem(_load(d)).world.robots["W"].nq == 8


def test_round_trip(banana):
    p, _ = banana
    again = problem_from_dict(problem_to_dict(p), source="again")
    r = again.robots[0]
    assert (r.kind, r.ends, r.anchor_end) == ("two_ended", ("foot_a", "foot_b"), "foot_a")
    assert again.plan == p.plan
    assert (again.settings.sampling_evaluations, again.settings.sampling_init) == (2000, "center")


def test_sas_task_climb(banana):
    _, d = banana
    t = d.task
    names = {v.name: v.values for v in t.variables}
    assert names["anchor_W"] == ("W_init", "box") or list(names["anchor_W"]) == ["W_init", "box"]
    assert list(names["foot_W"]) == ["foot_a", "foot_b"]
    assert "stood" in names["clear_box"] and "stood" not in names["clear_banana"]
    ops = {o.name for o in t.operators}
    assert {"climb W foot_b W_init box", "climb W foot_a box box"} & ops == {"climb W foot_b W_init box"}
    assert validate_plan(t, PLAN).valid
    # standing on the box: it is not picked, nothing is placed on it
    bad = PLAN[:3] + ["pick box W floor"]
    assert not validate_plan(t, bad).valid
    # the standing end cannot climb: foot_a stands at the start
    assert not validate_plan(t, PLAN[:2] + ["climb W foot_a W_init box"]).valid


def test_climb_graph_roots_the_chains_at_the_standing_end(banana):
    _, d = banana
    g = build_graph(d, PLAN)
    by_name = {f.name: f for f in g.nlp.factors}
    assert "Stand(W_anchor_3 on box)" in by_name
    assert "Equal(W_anchor_3,W_anchor_4)" in by_name
    kin = by_name["Kin(W_anchor_2->W_anchor_3 climb)"]
    assert set(kin.keys) == {"W_3", "box_3", "W_anchor_3"}
    # after the climb the robot's bodies hang on the box and the anchor
    col = by_name["Collision(W,static@4)"]
    assert {"box_4", "W_anchor_4", "W_4"} <= set(col.keys)
    # the held banana's chain too
    assert {"box_4", "W_anchor_4", "W_4", "banana_4"} <= set(by_name["Kin(banana_3->banana_4 pick)"].keys)
    # before the climb: the robot stands where it started, its bodies on its configuration
    assert set(by_name["Collision(W,static@2)"].keys) == {"W_2"}
    # provenance names the anchor facts
    o = g.origin(kin)
    assert o.rule == "climb" or getattr(o, "definition").name == "climb"
    rng = np.random.default_rng(0)
    for f in (kin, by_name["Stand(W_anchor_3 on box)"], by_name["Kin(banana_3->banana_4 pick)"]):
        xs = []
        for k in f.keys:
            v = g.nlp.variable(k) if hasattr(g.nlp, "variable") else g.nlp.variables_by_key[k]
            xs.append(rng.normal(size=v.dim) * 0.5)
        assert check_factor_jacobian(f, xs).ok(1e-5), f.name


def test_existing_problem_has_no_anchor_variables():
    d = domain_from_problem(load_problem(problem_path("sample_handover_0")))
    assert not [v for v in d.task.variables if v.name.startswith(("anchor_", "foot_"))]
    assert all("stood" not in v.values for v in d.task.variables)


@pytest.fixture(scope="module")
def solved(banana):
    p, d = banana
    sol = api.solve(p, plan=PLAN, trajectory=False, seed=0, time_limit=60)
    return p, d, sol


def test_banana_plan_solves_and_validates(solved):
    p, d, sol = solved
    assert sol.solved, sol.message
    rep = validate_solution(d, sol)
    assert rep.ok, [str(v) for v in rep.violations]
    assert rep.checked["stances"] == 3          # keyframes 3, 4, 5 stand on the box
    # the chain closed at the climb: foot_a still where it started, foot_b on the box top
    from ftamp.solution import pose7_to_matrix
    w = d.world
    te = w.robots["W"].two_ended
    q3 = np.asarray(sol.keyframes[3]["robots"]["W"])
    box3 = pose7_to_matrix(sol.keyframes[3]["objects"]["box"])
    foot_b = w.robots["W"].model.fk(q3).frame_matrix("foot_b")
    assert foot_b[2, 3] == pytest.approx(box3[2, 3] + 0.15, abs=1e-3)
    np.testing.assert_allclose((foot_b @ te.models["foot_b"].fk(q3).frame_matrix("foot_a"))[:3, 3],
                               [0, 0, 0], atol=1e-9)
    # the banana is touched at a height the robot cannot reach from the floor
    b4 = pose7_to_matrix(sol.keyframes[4]["objects"]["banana"])
    assert b4[2, 3] > 1.85


def test_validator_sees_a_foot_off_the_box(solved):
    p, d, sol = solved
    bad = copy.deepcopy(sol)
    # the box 2 cm lower from the climb on: the foot that q_3 put on its top now floats
    for k in (3, 4, 5):
        bad.keyframes[k]["objects"]["box"][2] -= 0.02
    rep = validate_solution(d, bad)
    stance = [v for v in rep.violations if v.kind == "stance"]
    assert [v.step for v in stance] == [3, 4, 5], [str(v) for v in rep.violations]
    assert stance[0].magnitude == pytest.approx(0.02 - 2e-3, abs=1e-3)
    bad = copy.deepcopy(sol)
    bad.keyframes[4]["robots"]["W"][3] += 0.3        # the banana no longer touched
    rep = validate_solution(d, bad)
    assert "grasp" in rep.kinds()

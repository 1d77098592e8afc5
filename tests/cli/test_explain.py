""""Why can't it do this?": a given plan solved alone, or its minimal infeasible subgraph in
words and drawn; a plan that does not apply is bad input naming the action."""

from __future__ import annotations

import json

import pytest

from ftamp import api
from ftamp.cli import EXIT_BAD_INPUT, EXIT_NO_PLAN, EXIT_SOLVED, main
from ftamp.errors import InputError

# two_robot_stack: W cannot reach B (Q's side); B must go onto A (W's side)
W_PICKS_B = ["pick B W B_init", "place B W A"]
HANDOVER = ["pick B Q B_init", "handover B Q W", "place B W A"]


def test_explain_names_the_minimal_conflict():
    why = api.explain("two_robot_stack", W_PICKS_B)
    assert why is not None
    assert set(why.entities) == {"B", "W"} and why.steps == (0, 1)
    assert any(f.startswith("Kin(B_0->B_1 pick") for f in why.factors)
    assert len(why.factors) <= 4
    assert [dict(p) for p in why.partial_states] == [{"parent_B": "B_init"}, {"parent_B": "W"}]
    text = why.text()
    assert "minimal infeasible subgraph" in text and "parent_B = W" in text and "W" in text


def test_the_explanation_is_minimal_and_infeasible():
    """Every proper subset of the answer is feasible, the answer itself is not."""
    from ftamp.nlp.solver import ALConfig, AugmentedLagrangian
    from ftamp.pntc.builder import build_graph
    from ftamp.pntc.relax import keyframes_nlp
    from ftamp.pntc.from_problem import domain_from_problem

    why = api.explain("two_robot_stack", W_PICKS_B)
    kf = keyframes_nlp(build_graph(domain_from_problem(api.load("two_robot_stack")), W_PICKS_B))
    sub = kf.subgraph([f for f in kf.factors if f.name in set(why.factors)])
    al = AugmentedLagrangian(ALConfig(restarts=3))
    assert not al.solve(sub, seed=0).feasible
    for f in sub.factors:
        assert al.solve(sub.subgraph([h for h in sub.factors if h is not f]), seed=0).feasible


def test_a_feasible_plan_is_solved_alone_and_validated():
    assert api.explain("two_robot_stack", HANDOVER) is None
    sol = api.solve("two_robot_stack", plan=HANDOVER, trajectory=False, time_limit=60)
    assert sol.solved and sol.plan == HANDOVER and sol.solver == "given_plan"
    assert api.validate("two_robot_stack", sol).ok


def test_a_plan_that_does_not_apply_is_bad_input():
    with pytest.raises(InputError, match=r"plan\[1\].*'place B W A'.*not applicable"):
        api.solve("two_robot_stack", plan=["pick B Q B_init", "place B W A"])
    with pytest.raises(InputError, match=r"plan\[0\].*unknown operator"):
        api.explain("two_robot_stack", ["teleport B"])
    with pytest.raises(InputError, match="give a plan or a solver, not both"):
        api.solve("two_robot_stack", solver="mbts", plan=HANDOVER)


def test_cli_plan_exit_1_with_explanation_and_drawing(tmp_path, capsys):
    out = tmp_path / "why"
    code = main(["solve", "two_robot_stack", "--plan", "; ".join(W_PICKS_B), "--json", "-q",
                 "--no-trajectory", "--out", str(out)])
    obj = json.loads(capsys.readouterr().out)
    assert code == EXIT_NO_PLAN and obj["status"] == "no_plan"
    assert set(obj["explanation"]["entities"]) == {"B", "W"}
    svg = (out / "conflict.svg").read_text()
    assert "#d62728" in svg          # the conflict is drawn in the highlight colour
    assert json.loads((out / "solution.json").read_text())["conflicts"][0]["factors"]
    code = main(["solve", "two_robot_stack", "--plan", "; ".join(HANDOVER), "-q",
                 "--no-trajectory"])
    assert code == EXIT_SOLVED
    code = main(["solve", "two_robot_stack", "--plan", "pick B Q B_init; place B W A", "-q"])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT and "place B W A" in err

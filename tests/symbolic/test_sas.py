"""SAS+ task model: builder, validation, semantics, plan validation."""

import pytest

from ftamp.errors import InputError, UnknownNameError
from ftamp.symbolic import Effect, Operator, SASTask, Variable, validate_plan
from ftamp.symbolic.examples import stacking_task


def small_task() -> SASTask:
    b = SASTask.builder("pp")
    b.add_variable("parent_B", ["B_init", "table", "Q", "W", "A"])
    b.add_variable("robot_Q", ["free", "full"])
    b.add_variable("robot_W", ["free", "full"])
    b.set_init({"parent_B": "B_init", "robot_Q": "free", "robot_W": "free"})
    b.set_goal({"parent_B": "table"})
    b.add_operator("pick B Q B_init", pre={"parent_B": "B_init", "robot_Q": "free"},
                   eff={"parent_B": "Q", "robot_Q": "full"})
    b.add_operator("place B Q table_0", pre={"parent_B": "Q"},
                   eff={"parent_B": "table", "robot_Q": "free"})
    b.add_operator("place B Q table_1", pre={"parent_B": "Q"},
                   eff={"parent_B": "table", "robot_Q": "free"}, cost=3)
    b.add_operator("reset W", cond_eff=[({"robot_Q": "full"}, {"robot_W": "full"}),
                                        ({"robot_Q": "free"}, {"robot_W": "free"})])
    return b.build()


def test_builder_indices_and_names():
    t = small_task()
    assert [v.name for v in t.variables] == ["parent_B", "robot_Q", "robot_W"]
    assert t.init == (0, 0, 0)
    assert t.goal == ((0, 1),)
    assert t.fact("parent_B", "A") == (0, 4)
    assert t.partial_state({"robot_W": "full", "parent_B": "Q"}) == ((0, 2), (2, 1))
    op = t.operator("pick B Q B_init")
    assert op.pre == ((0, 0), (1, 0))
    assert set((e.var, e.value) for e in op.effects) == {(0, 2), (1, 1)}
    assert t.operator(1).name == "place B Q table_0"
    assert t.has_conditional_effects
    assert "pp" in repr(t)


def test_same_effects_different_names_stay_distinct():
    t = small_task()
    a, b = t.operator("place B Q table_0"), t.operator("place B Q table_1")
    assert a.effects == b.effects and a.pre == b.pre and a.name != b.name
    assert len(t.operators) == 4
    assert validate_plan(t, ["pick B Q B_init", "place B Q table_1"]).cost == 4
    assert validate_plan(t, ["pick B Q B_init", "place B Q table_0"]).cost == 2


def test_applicable_successor_and_conditional_effects():
    t = small_task()
    s = t.init
    assert t.applicable(s, "pick B Q B_init")
    assert not t.applicable(s, "place B Q table_0")
    s1 = t.successor(s, "pick B Q B_init")
    assert s1 == (2, 1, 0)
    assert t.successor(s1, "reset W") == (2, 1, 1)  # condition robot_Q=full holds before
    assert t.successor(s, "reset W") == (0, 0, 0)
    with pytest.raises(InputError, match="not applicable"):
        t.successor(s, "place B Q table_0")
    with pytest.raises(UnknownNameError, match="value 'fly': unknown operator"):
        t.operator("fly")
    assert [o.name for o in t.applicable_operators(s)] == ["pick B Q B_init", "reset W"]


def test_conflicting_conditional_effects_are_detected():
    v = (Variable("x", ("a", "b")), Variable("y", ("a", "b")))
    op = Operator("bad", (), (Effect(1, 0, ((0, 0),)), Effect(1, 1, ())))
    t = SASTask(v, (op,), (0, 0), ((1, 1),))
    with pytest.raises(InputError, match="conflicting"):
        t.successor(t.init, "bad")
    r = validate_plan(t, ["bad"])
    assert not r.valid and r.failed_step == 0 and "conflicting" in r.reason
    # when the condition is false the effects agree and the plan is fine
    t2 = SASTask(v, (op,), (1, 0), ((1, 1),))
    assert validate_plan(t2, ["bad"]).valid


def test_validate_plan_reports_first_failure_and_trace():
    t = small_task()
    ok = validate_plan(t, ["pick B Q B_init", "place B Q table_0"])
    assert ok.valid and ok.failed_step is None and ok.reason == ""
    assert ok.states == ((0, 0, 0), (2, 1, 0), (1, 0, 0))
    bad = validate_plan(t, ["pick B Q B_init", "pick B Q B_init"])
    assert not bad.valid and bad.failed_step == 1 and "not applicable" in bad.reason
    assert len(bad.states) == 2
    unknown = validate_plan(t, ["teleport"])
    assert not unknown.valid and unknown.failed_step == 0 and "unknown" in unknown.reason
    short = validate_plan(t, ["pick B Q B_init"])
    assert not short.valid and short.failed_step == 1 and "goal" in short.reason
    assert not validate_plan(t, []).valid
    # operators may be given as indices or objects as well
    assert validate_plan(t, [0, t.operators[1]]).valid


@pytest.mark.parametrize("mutate, match", [
    (lambda b: b.add_operator("pick B Q B_init"), "duplicate operator"),
    (lambda b: b.add_operator("neg", cost=-1), "cost"),
    (lambda b: b.add_operator(" padded"), "operator names"),
    (lambda b: b.add_operator("semi;", pre={"robot_Q": "tired"}), "unknown value"),
    (lambda b: b.add_operator("ghost", pre={"robot_Z": "free"}), "unknown variable"),
])
def test_builder_rejects_bad_input(mutate, match):
    b = SASTask.builder("bad")
    b.add_variable("robot_Q", ["free", "full"])
    b.set_init({"robot_Q": "free"})
    b.add_operator("pick B Q B_init", eff={"robot_Q": "full"})
    with pytest.raises(InputError, match=match):
        mutate(b)
        b.build()


def test_direct_construction_is_validated():
    v = (Variable("x", ("a", "b")),)
    with pytest.raises(InputError, match="initial state"):
        SASTask(v, (), (0, 0), ())
    with pytest.raises(InputError, match="value index"):
        SASTask(v, (), (2,), ())
    with pytest.raises(InputError, match="one fact per variable"):
        SASTask(v, (), (0,), ((0, 0), (0, 1)))
    with pytest.raises(InputError, match="unconditional"):
        SASTask(v, (Operator("o", (), (Effect(0, 0), Effect(0, 1))),), (0,), ())
    with pytest.raises(InputError, match="whitespace"):
        SASTask((Variable("has space", ("a",)),), (), (0,), ())
    with pytest.raises(InputError, match="duplicate value"):
        SASTask((Variable("x", ("a", "a")),), (), (0,), ())
    with pytest.raises(InputError, match="misses variables"):
        b = SASTask.builder()
        b.add_variable("x", ["a"])
        b.build()


def test_stacking_example_is_consistent():
    t = stacking_task(3, table_regions=2)
    plan = ["pick A Q A_init", "place A Q table_1", "pick B W B_init", "place B W A",
            "pick C Q C_init", "place C Q B"]
    r = validate_plan(t, plan)
    assert r.valid, r.reason
    assert t.describe((v, r.states[-1][v]) for v, _ in t.goal) == {
        "parent_A": "table", "parent_B": "A", "parent_C": "B"}


def test_fast_validation_accepts_compiled_tasks_and_defers_errors_to_the_detailed_pass():
    """``validate`` runs a message-free fast pass first; it must accept every well-formed task
    (else the speed-up is lost) and never accept one the detailed pass refuses."""
    from ftamp.symbolic.examples import random_task
    from ftamp.symbolic.forbid import forbid_sequence

    task = stacking_task(3)
    for k in range(3):
        seq = [((0, k % len(task.variables[0].values)),), ((1, 0),)]
        task = forbid_sequence(task, seq, repeat=bool(k % 2))
        assert task._valid_fast()
    for seed in range(20):
        assert random_task(seed)._valid_fast()
    t = small_task()
    bad_ops = [Operator("o", ((0, True),), ()),          # a bool value index: detailed pass decides
               Operator("o", ((0, 9),), ()),             # out of range
               Operator("o;", (), (Effect(1, 0, ((2, 5),)),)),  # bad condition
               Operator("o", (), (Effect(1, 0), Effect(1, 1)))]
    expect = [None, "value index", "value index", "unconditional"]
    for op, match in zip(bad_ops, expect):
        if match is None:
            SASTask(t.variables, (op,), t.init, t.goal)  # bool is an int: accepted as before
            continue
        with pytest.raises(InputError, match=match):
            SASTask(t.variables, (op,), t.init, t.goal)

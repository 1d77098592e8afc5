"""Multi-prefix forbidding (thesis ch. 4, Definition "Let Π be a planning task…"): brute-force
equivalence on random tasks, the thesis' own goal, structure, and Fast Downward on the output."""

import random

import pytest

from ftamp.errors import UnknownNameError
from ftamp.symbolic import PlannerStatus, SASTask, run_fast_downward, validate_plan
from ftamp.symbolic.examples import random_task, stacking_task
from ftamp.symbolic.prefix_forbid import (forbid_prefixes, non_dominated, original_name,
                                          prefix_tree, starts_with, starts_with_any)


def plans_up_to(task: SASTask, bound: int) -> list[tuple[str, ...]]:
    """Every plan (operator names) of length <= bound, by depth-first enumeration."""
    out = []

    def dfs(state, names):
        if task.is_goal(state):
            out.append(tuple(names))
        if len(names) == bound:
            return
        for op in task.operators:
            if task.applicable(state, op):
                dfs(task.successor(state, op), names + [op.name])

    dfs(task.init, [])
    return out


def applicable_sequences(task: SASTask, bound: int) -> list[tuple[str, ...]]:
    """Every applicable operator sequence of length 1..bound (goal or not)."""
    out = []

    def dfs(state, names):
        if names:
            out.append(tuple(names))
        if len(names) == bound:
            return
        for op in task.operators:
            if task.applicable(state, op):
                dfs(task.successor(state, op), names + [op.name])

    dfs(task.init, [])
    return out


def random_prefixes(task: SASTask, rng: random.Random) -> list[tuple[str, ...]]:
    seqs = applicable_sequences(task, 3)
    names = [o.name for o in task.operators]
    out = []
    for _ in range(rng.randint(1, 4)):
        r = rng.random()
        if r < 0.75 and seqs:
            out.append(rng.choice(seqs))            # an applicable prefix (matters)
        elif r < 0.97:
            out.append(tuple(rng.choice(names) for _ in range(rng.randint(1, 3))))  # maybe not
        else:
            out.append(())                           # the empty prefix forbids everything
    if rng.random() < 0.3 and out and out[0]:
        out.append(out[0] + (rng.choice(names),))    # a dominated prefix
    return out


BOUND = 4


@pytest.mark.parametrize("seed", range(300))
def test_compiled_plans_are_the_plans_without_the_prefixes(seed):
    rng = random.Random(7000 + seed)
    task = random_task(seed)
    prefixes = random_prefixes(task, rng)
    original_plans = plans_up_to(task, BOUND)
    forbidden_plans = rng.sample(original_plans, min(len(original_plans), rng.randint(0, 3)))
    expected = {p for p in original_plans
                if not starts_with_any(p, prefixes) and p not in forbidden_plans}
    comp = forbid_prefixes(task, prefixes, forbidden_plans)
    comp.task.validate()  # compiled tasks skip validation at construction (SASTask.derived)
    compiled_plans = plans_up_to(comp.task, BOUND)
    mapped = [comp.to_original(p) for p in compiled_plans]
    assert set(mapped) == expected, (task, prefixes, forbidden_plans)
    # one compiled plan per original plan: exactly one variant of an operator applies anywhere
    assert len(mapped) == len(set(mapped))
    for cp, p in zip(compiled_plans, mapped):
        assert [original_name(n) for n in cp] == list(p)
        assert validate_plan(comp.task, cp).cost == validate_plan(task, p).cost


@pytest.mark.parametrize("seed", range(60))
def test_thesis_goal_also_forbids_plans_ending_on_the_tree(seed):
    """exact=False is the Definition verbatim (goal v̄ = 0): it also loses the plans that end on
    a tree node, i.e. proper prefixes of a forbidden prefix (and the empty plan)."""
    rng = random.Random(9000 + seed)
    task = random_task(seed)
    prefixes = [p for p in random_prefixes(task, rng)]
    original_plans = plans_up_to(task, BOUND)
    forbidden_plans = rng.sample(original_plans, min(len(original_plans), rng.randint(0, 2)))
    comp = forbid_prefixes(task, prefixes, forbidden_plans, exact=False)
    comp.task.validate()
    on_tree = set(comp.tree.nodes)
    expected = {p for p in original_plans
                if not starts_with_any(p, prefixes) and p not in on_tree}
    got = [comp.to_original(p) for p in plans_up_to(comp.task, BOUND)]
    assert set(got) == expected and len(got) == len(set(got))


def test_tree_structure_and_domination():
    t = prefix_tree([("a", "b"), ("a", "b", "c"), ("a", "d"), ("a", "b")], plans=[("a",), ("a", "b", "x"), ("e",)])
    assert t.nodes == ((), ("a",), ("a", "b"), ("a", "d"), ("e",))
    assert t.edges == ((0, 1, "a"), (1, 2, "b"), (1, 3, "d"), (0, 4, "e"))
    assert t.dead == frozenset({2, 3})
    assert t.plan_nodes == frozenset({1, 4})  # ("a","b","x") is dominated by ("a","b")
    assert non_dominated([("a", "b", "c"), ("a",), ("b",), ("a",)]) == [("a",), ("b",)]
    assert starts_with(("a", "b"), ()) and starts_with(("a", "b"), ("a", "b"))
    assert not starts_with(("a",), ("a", "b"))


def _line_task() -> SASTask:
    b = SASTask.builder("line")
    b.add_variable("pos", ["p0", "p1", "p2"])
    b.set_init({"pos": "p0"})
    b.set_goal({"pos": "p2"})
    b.add_operator("fwd0", pre={"pos": "p0"}, eff={"pos": "p1"})
    b.add_operator("fwd1", pre={"pos": "p1"}, eff={"pos": "p2"})
    b.add_operator("jump", pre={"pos": "p0"}, eff={"pos": "p2"})
    b.add_operator("back", pre={"pos": "p2"}, eff={"pos": "p0"})
    return b.build()


def test_names_variables_and_edge_cases():
    t = _line_task()
    comp = forbid_prefixes(t, [("fwd0", "fwd1")], plans=[("jump",)])
    names = [o.name for o in comp.task.operators]
    assert "fwd0 [2]" in names and "fwd0 [3:0]" in names and "back [e]" in names
    assert "fwd0 [e]" not in names and all(n in names for n in ("fwd0 [1]", "back [1]"))
    assert comp.original["fwd1 [3:1]"] == "fwd1"
    assert [v.name for v in comp.task.variables[1:]] == ["pfx0_v", "pfx0_n0", "pfx0_n1",
                                                         "pfx0_n2", "pfx0_n3"]
    assert comp.task.init == (0, 1, 1, 0, 0, 0)
    got = {comp.to_original(p) for p in plans_up_to(comp.task, 4)}
    assert ("jump", "back", "jump") in got and ("fwd0", "fwd1") not in got
    assert got == {p for p in plans_up_to(t, 4) if p[:2] != ("fwd0", "fwd1") and p != ("jump",)}
    # compiling the compiled task again picks fresh variable names
    again = forbid_prefixes(comp.task, [("jump [1]",)])
    assert again.task.variables[len(comp.task.variables)].name == "pfx1_v"
    # the empty prefix forbids every plan; no sequences: the task itself
    assert plans_up_to(forbid_prefixes(t, [()]).task, 4) == []
    assert forbid_prefixes(t, []).task is t
    with pytest.raises(UnknownNameError,
                       match=r"prefixes\[0\]', value 'fly': unknown operator in a sequence"):
        forbid_prefixes(t, [("fly",)])
    with pytest.raises(UnknownNameError, match="value 'fwd0': not an operator of the compiled task"):
        comp.to_original(["fwd0"])


def test_fast_downward_enumerates_without_the_prefixes():
    """Repeated forbidding with FD on a stacking task: each plan is new, valid in the original
    task and starts with no forbidden prefix; forbidding every first action ends it."""
    task = stacking_task(2, robots=("Q",))
    prefixes: list[tuple[str, ...]] = []
    plans: list[tuple[str, ...]] = []
    for i in range(6):
        comp = forbid_prefixes(task, prefixes, plans)
        res = run_fast_downward(comp.task)
        assert res.status is PlannerStatus.SOLVED
        plan = comp.to_original(res.plan)
        assert validate_plan(task, plan).valid
        assert not starts_with_any(plan, prefixes) and plan not in plans
        plans.append(plan)
        if i % 2 == 1:
            prefixes.append(plan[:2])
    first_actions = {(o.name,) for o in task.applicable_operators(task.init)}
    comp = forbid_prefixes(task, sorted(first_actions), plans)
    assert run_fast_downward(comp.task).status is PlannerStatus.UNSOLVABLE

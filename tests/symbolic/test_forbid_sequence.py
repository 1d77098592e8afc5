"""The conflict reformulation: brute-force equivalence on random tasks, iteration, and FD."""

import random

import pytest

from ftamp.errors import InputError
from ftamp.symbolic import (PlannerStatus, SASTask, contains_sequence, forbid_sequence,
                            run_fast_downward, validate_plan)
from ftamp.symbolic.examples import random_task, stacking_task


def plans_up_to(task: SASTask, bound: int):
    """All (plan names, state sequence) with len <= bound that are applicable and reach the goal."""
    out = []

    def dfs(state, names, states):
        if task.is_goal(state):
            out.append((tuple(names), tuple(states)))
        if len(names) == bound:
            return
        for op in task.operators:
            if task.applicable(state, op):
                nxt = task.successor(state, op)
                dfs(nxt, names + [op.name], states + [nxt])

    dfs(task.init, [], [task.init])
    return out


def random_sequence(task: SASTask, rng: random.Random, max_len: int = 3):
    seq = []
    for _ in range(rng.randint(1, max_len)):
        nv = len(task.variables)
        vs = sorted(rng.sample(range(nv), rng.randint(0 if rng.random() < 0.1 else 1, min(2, nv))))
        seq.append(tuple((v, rng.randrange(len(task.variables[v].values))) for v in vs))
    return seq


BOUND = 4


@pytest.mark.parametrize("seed", range(150))
def test_reformulation_equals_filtered_plans(seed):
    rng = random.Random(1000 + seed)
    task = random_task(seed)
    seqs = [random_sequence(task, rng) for _ in range(rng.randint(1, 2))]
    expected = {names for names, states in plans_up_to(task, BOUND)
                if not any(contains_sequence(states, s) for s in seqs)}
    ref = task
    for s in seqs:
        ref = forbid_sequence(ref, s)
    got = {names for names, _ in plans_up_to(ref, BOUND)}
    assert got == expected, (task, seqs)
    # projections keep names and costs
    assert [o.name for o in ref.operators] == [o.name for o in task.operators]
    for names in got:
        assert validate_plan(ref, names).cost == validate_plan(task, names).cost


def test_contains_semantics():
    states = [(0, 0), (1, 0), (1, 1)]
    assert contains_sequence(states, [((0, 1),), ((1, 1),)])
    assert not contains_sequence(states, [((1, 1),), ((0, 1),)])
    assert contains_sequence(states, [(), (), ()])
    assert not contains_sequence(states, [(), (), (), ()])  # longer than the plan
    assert contains_sequence(states, [((0, 0),)])


def _line_task() -> SASTask:
    b = SASTask.builder("line")
    b.add_variable("pos", ["p0", "p1", "p2", "p3"])
    b.add_variable("mode", ["a", "b"])
    b.set_init({"pos": "p0", "mode": "a"})
    b.set_goal({"pos": "p3"})
    for i in range(3):
        b.add_operator(f"step{i}", pre={"pos": f"p{i}"}, eff={"pos": f"p{i+1}"})
    b.add_operator("flip_ab", pre={"mode": "a"}, eff={"mode": "b"})
    b.add_operator("flip_ba", pre={"mode": "b"}, eff={"mode": "a"})
    return b.build()


def test_structure_of_reformulation_and_names():
    t = _line_task()
    f = forbid_sequence(t, [{"pos": "p1"}, {"pos": "p2"}])
    assert [v.name for v in f.variables[-2:]] == ["forbid0_b0", "forbid0_b1"]
    assert f.init == t.init + (0, 0)
    assert f.goal[-1] == (3, 0)
    f2 = forbid_sequence(f, [{"pos": "p2", "mode": "a"}])
    assert f2.variables[-1].name == "forbid1_b0"
    with pytest.raises(InputError):
        forbid_sequence(t, [])
    with pytest.raises(InputError):
        forbid_sequence(t, [{"pos": "p9"}])
    # a sequence already matched in the initial state (L = 0) leaves no plan
    dead = forbid_sequence(t, [{"pos": "p0"}])
    assert dead.init[-1] == 1
    assert plans_up_to(dead, 4) == []


def test_fast_downward_avoids_the_conflict():
    t = stacking_task(2, table_regions=1)
    first = run_fast_downward(t)
    assert first.status is PlannerStatus.SOLVED
    # forbid "A on the table while B is held by Q, then B on A" (whatever robot placed A)
    conflict = [{"parent_A": "table", "parent_B": "Q"}, {"parent_B": "A"}]
    f = forbid_sequence(t, conflict)
    seq = [f.partial_state(p) for p in conflict]
    r = run_fast_downward(f)
    assert r.status is PlannerStatus.SOLVED
    states = validate_plan(t, r.plan).states
    assert validate_plan(t, r.plan).valid
    assert not contains_sequence(states, seq)
    # the plan FD found first for the original task contains it iff it is now forbidden
    if contains_sequence(validate_plan(t, first.plan).states, seq):
        assert not validate_plan(f, first.plan).valid
    # iterate: once B may go onto A from neither robot, no plan is left
    g = forbid_sequence(forbid_sequence(f, [{"parent_B": "W"}, {"parent_B": "A"}]),
                        [{"parent_B": "Q"}, {"parent_B": "A"}])
    assert run_fast_downward(g).status is PlannerStatus.UNSOLVABLE
    g1 = forbid_sequence(f, [{"parent_B": "W"}, {"parent_B": "A"}])
    r1 = run_fast_downward(g1)
    assert r1.status is PlannerStatus.SOLVED
    states1 = validate_plan(t, r1.plan).states
    assert not contains_sequence(states1, seq)
    assert not contains_sequence(states1, [g1.partial_state({"parent_B": "W"}),
                                           g1.partial_state({"parent_B": "A"})])
    h = forbid_sequence(t, [{"parent_B": "A"}])
    assert run_fast_downward(h).status is PlannerStatus.UNSOLVABLE


def _starts_with(states, seq) -> bool:
    return len(states) >= len(seq) and all(
        all(states[l][v] == d for v, d in p) for l, p in enumerate(seq))


@pytest.mark.parametrize("seed", range(80))
def test_anchored_reformulation_forbids_only_prefixes(seed):
    """anchored=True: exactly the plans whose state sequence *starts* with the sequence go;
    mixed with ordinary conflicts too."""
    rng = random.Random(5000 + seed)
    task = random_task(seed)
    anchored = random_sequence(task, rng)
    anywhere = random_sequence(task, rng) if rng.random() < 0.5 else None
    expected = {names for names, states in plans_up_to(task, BOUND)
                if not _starts_with(states, anchored)
                and not (anywhere is not None and contains_sequence(states, anywhere))}
    ref = forbid_sequence(task, anchored, anchored=True)
    if anywhere is not None:
        ref = forbid_sequence(ref, anywhere)
    got = {names for names, _ in plans_up_to(ref, BOUND)}
    assert got == expected, (task, anchored, anywhere)

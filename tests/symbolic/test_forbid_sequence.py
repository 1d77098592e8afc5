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
    for shortcut in (True, False):  # preconditions where possible / always tracking variables
        ref = task
        for s in seqs:
            ref = forbid_sequence(ref, s, shortcut=shortcut)
        ref.validate()  # compiled tasks skip validation at construction (SASTask.derived)
        got = {names for names, _ in plans_up_to(ref, BOUND)}
        assert got == expected, (task, seqs, shortcut)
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
    f = forbid_sequence(t, [{"pos": "p1"}, {"pos": "p2"}], shortcut=False)
    # pos has more than two values: its two facts get mirror variables, then b0, b1
    assert [v.name for v in f.variables[len(t.variables):]] == [
        "is[pos=p1]", "is[pos=p2]", "forbid0_b0", "forbid0_b1"]
    assert f.init == t.init + (0, 0, 0, 0)
    assert f.goal[-1] == (len(f.variables) - 1, 0)
    f2 = forbid_sequence(f, [{"pos": "p2", "mode": "a"}], shortcut=False)
    assert f2.variables[-1].name == "forbid1_b0"
    assert len(f2.variables) == len(f.variables) + 1          # is[pos=p2] is reused
    # the mirrors follow their facts along every plan
    for names, states in plans_up_to(f2, 4):
        for st in states:
            for i, var in enumerate(f2.variables):
                if var.name.startswith("is["):
                    fact = var.name[3:-1].split("=")
                    v = [u.name for u in f2.variables].index(fact[0])
                    assert st[i] == int(f2.variables[v].values[st[v]] == fact[1])
    with pytest.raises(InputError, match="the sequence to forbid needs at least one partial state"):
        forbid_sequence(t, [])
    with pytest.raises(InputError, match="value 'p9': unknown value of variable 'pos'"):
        forbid_sequence(t, [{"pos": "p9"}])
    # a sequence already matched in the initial state (L = 0) leaves no plan
    dead = forbid_sequence(t, [{"pos": "p0"}])  # (no shortcut: the initial state matches)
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
    ref.validate()
    got = {names for names, _ in plans_up_to(ref, BOUND)}
    assert got == expected, (task, anchored, anywhere)


def _runs_match(states, seq, anchored=False) -> bool:
    """Reference for repeat=True, by enumerating run lengths: some contiguous window (starting
    at 0 when anchored) splits into len(seq) non-empty runs, run l inside p_l."""
    n = len(seq)

    def ok(p, s):
        return all(s[v] == d for v, d in p)

    def match_from(t, l):
        if l == n:
            return True
        for end in range(t + 1, len(states) + 1):
            if not ok(seq[l], states[end - 1]):
                break
            if match_from(end, l + 1):
                return True
        return False

    starts = [0] if anchored else range(len(states))
    return any(match_from(t, 0) for t in starts)


def test_repeat_semantics():
    states = [(0, 0), (1, 0), (1, 0), (1, 1), (0, 1)]
    seq = [((0, 0),), ((0, 1),), ((1, 1),)]
    assert not contains_sequence(states, seq)                 # p_1 holds twice in a row
    assert contains_sequence(states, seq, repeat=True)
    assert _runs_match(states, seq)
    assert contains_sequence(states, [((0, 0),), ((1, 1),)], repeat=True) is False
    assert contains_sequence(states, [((1, 0),), ((0, 1),)], repeat=True, anchored=True)
    assert not contains_sequence(states[3:], [((1, 0),), ((0, 1),)], repeat=True, anchored=True)


@pytest.mark.parametrize("seed", range(120))
def test_repeat_reformulation_equals_filtered_plans(seed):
    """repeat=True (conflicts that hold with interleaved unrelated actions): the plans of the
    compiled task are exactly those with no contiguous run p_0+ .. p_L+; also anchored, and
    mixed with ordinary conflicts."""
    rng = random.Random(9000 + seed)
    task = random_task(seed)
    seq = random_sequence(task, rng)
    anchored = rng.random() < 0.3
    other = random_sequence(task, rng) if rng.random() < 0.4 else None
    expected = set()
    for names, states in plans_up_to(task, BOUND + 1):
        assert contains_sequence(states, seq, repeat=True, anchored=anchored) == \
            _runs_match(states, seq, anchored)
        if _runs_match(states, seq, anchored):
            continue
        if other is not None and contains_sequence(states, other):
            continue
        expected.add(names)
    ref = forbid_sequence(task, seq, anchored=anchored, repeat=True)
    if other is not None:
        ref = forbid_sequence(ref, other)
    ref.validate()
    got = {names for names, _ in plans_up_to(ref, BOUND + 1)}
    assert got == expected, (task, seq, anchored, other)


def test_short_sequences_become_preconditions():
    """⟨p0⟩ and ⟨p0, p1⟩ decided per operator: forbidden outright (forbid_never), a precondition
    "v ≠ d" (binary variable or fact mirror), or untouched; no tracking variable."""
    t = stacking_task(2, table_regions=1)
    # "Q picks B from its initial spot": every such step is one operator
    seq = [{"parent_B": "B_init"}, {"parent_B": "Q"}]
    f = forbid_sequence(t, seq, repeat=True)
    assert [v.name for v in f.variables[len(t.variables):]] == ["forbid_never"]
    dead = [o.name for o in f.operators if (len(t.variables), 1) in o.pre]
    assert dead and all(n.startswith("pick B Q") for n in dead)
    assert [o.name for o in f.operators] == [o.name for o in t.operators]
    ps = [f.partial_state(p) for p in seq]
    r = run_fast_downward(f)
    assert r.status is PlannerStatus.SOLVED
    assert not contains_sequence(validate_plan(t, r.plan).states, ps, repeat=True)
    # "B onto A while A is on the table": the step depends on A's parent -> is[parent_A=table] = 0
    g = forbid_sequence(t, [{"parent_B": "Q"}, {"parent_B": "A", "parent_A": "table"}])
    new = [v.name for v in g.variables[len(t.variables):]]
    assert new == ["is[parent_A=table]"]
    mirror = len(t.variables)
    placing = [o for o in g.operators if o.name.startswith("place B Q A")]
    assert placing and all((mirror, 0) in o.pre for o in placing)
    # a sequence no operator can complete leaves the task as it is
    assert forbid_sequence(t, [{"parent_B": "Q"}, {"parent_B": "B_init"}]) is t
    # two facts left to exclude, or anchored: tracking variables as before
    h = forbid_sequence(t, [{"parent_A": "table", "robot_W": "full"}, {"parent_B": "A"}])
    assert any(v.name.endswith("_b1") for v in h.variables)
    k = forbid_sequence(t, seq, anchored=True)
    assert any(v.name.endswith("_b0") for v in k.variables)

"""The graph database of the Factored-NLP Planner: feasible/infeasible lookups by labelled
subgraph monomorphism (without time indices), retraction, eviction, the match budget and the
deadline. Every NLP here is hand-made from ``Variable``/``Ref``/``Equal``: small enough to know
the only isomorphism by hand."""

from __future__ import annotations

import numpy as np

from ftamp.nlp import Equal, FactoredNLP, Ref, Values, Variable, VarType
from ftamp.solvers.graph_db import GraphDatabase

POSE = [0.1, 0.2, 0.3]
OTHER_POSE = [0.4, 0.5, 0.6]


def _var(key, entity="B", time=0, vtype=VarType.OBJECT_POSE):
    return Variable(key, 3, vtype, entity, time)


def chain(keys, entity="B", t0=0, ref_at=None, ref=POSE):
    """Variables ``keys`` (times t0, t0+1, ...) linked by ``Equal(k_i, k_i+1)``; ``Ref(ref)`` on
    ``keys[ref_at]`` when given."""
    nlp = FactoredNLP([_var(k, entity, t0 + i) for i, k in enumerate(keys)])
    for a, b in zip(keys, keys[1:]):
        nlp.add_factor(Equal(a, b, 3))
    if ref_at is not None:
        nlp.add_factor(Ref(keys[ref_at], ref))
    return nlp


def stored_values(keys):
    """A distinct value per key, so a wrong mapping shows."""
    return Values({k: [10.0 * i, 10.0 * i + 1, 10.0 * i + 2] for i, k in enumerate(keys)})


def contradiction(key="i0", entity="B", time=0):
    """x = POSE and x = OTHER_POSE: the smallest infeasible graph."""
    return FactoredNLP([_var(key, entity, time)], [Ref(key, POSE), Ref(key, OTHER_POSE)])


class Deadline:
    def __init__(self, expired):
        self.expired = expired


# --- feasible entries: a hit gives the stored solution, mapped --------------------------------

def test_subgraph_of_a_feasible_graph_is_a_hit_with_the_values_mapped():
    db = GraphDatabase()
    big_keys = ["s0", "s1", "s2", "s3"]
    vals = stored_values(big_keys)
    db.add(chain(big_keys, ref_at=2), True, vals)
    # Ref(q0) + Equal(q0, q1): q0 can only be s2 (the Ref), q1 only s3 (q0 is argument 0)
    query = chain(["q0", "q1"], t0=7, ref_at=0)
    feasible, warm = db.lookup(query)
    assert feasible is True
    assert set(warm) == {"q0", "q1"}
    np.testing.assert_array_equal(warm["q0"], vals["s2"])
    np.testing.assert_array_equal(warm["q1"], vals["s3"])
    assert (db.queries, db.hits_feasible, db.hits_infeasible) == (1, 1, 0)


def test_the_argument_position_is_part_of_the_match():
    db = GraphDatabase()
    keys = ["s0", "s1", "s2"]
    vals = stored_values(keys)
    db.add(chain(keys, ref_at=2), True, vals)     # Ref on the last one: argument 1 of its Equal
    query = FactoredNLP([_var("a"), _var("b")], [Equal("a", "b", 3), Ref("b", POSE)])
    feasible, warm = db.lookup(query)
    assert feasible is True
    np.testing.assert_array_equal(warm["b"], vals["s2"])
    np.testing.assert_array_equal(warm["a"], vals["s1"])
    swapped = FactoredNLP([_var("a"), _var("b")], [Equal("a", "b", 3), Ref("a", POSE)])
    assert db.lookup(swapped) == (None, None)     # the Ref'd variable is argument 0 nowhere


def test_feasible_without_stored_values_is_a_hit_without_warm_start():
    db = GraphDatabase()
    db.add(chain(["s0", "s1"], ref_at=0), True)
    assert db.lookup(chain(["q0"], ref_at=0)) == (True, None)


def test_stored_values_are_a_copy():
    db = GraphDatabase()
    vals = stored_values(["s0", "s1"])
    db.add(chain(["s0", "s1"], ref_at=0), True, vals)
    vals["s0"] = [-1.0, -1.0, -1.0]
    _, warm = db.lookup(chain(["q0"], ref_at=0))
    np.testing.assert_array_equal(warm["q0"], [0.0, 1.0, 2.0])


def test_time_indices_and_keys_do_not_matter_but_labels_do():
    db = GraphDatabase()
    db.add(chain(["s0", "s1", "s2"], ref_at=0), True, stored_values(["s0", "s1", "s2"]))
    # the same structure at other times and keys: a hit
    assert db.lookup(chain(["x", "y", "z"], t0=11, ref_at=0))[0] is True
    # the same structure on another entity: a miss
    assert db.lookup(chain(["x", "y"], entity="C", ref_at=0)) == (None, None)
    # another variable type: a miss
    other_type = FactoredNLP([_var("x", vtype=VarType.ROBOT_CONF), _var("y", vtype=VarType.ROBOT_CONF)],
                             [Equal("x", "y", 3), Ref("x", POSE)])
    assert db.lookup(other_type) == (None, None)
    # another factor parameter (the Ref's value is in its label): a miss
    assert db.lookup(chain(["x", "y"], ref_at=0, ref=OTHER_POSE)) == (None, None)
    # a larger graph than the stored one: a miss
    assert db.lookup(chain(["a", "b", "c", "d"], ref_at=0)) == (None, None)
    assert (db.queries, db.hits_feasible) == (5, 1)


def test_labels_must_match_node_by_node_not_only_in_number():
    """The same multiset of labels, attached the other way round: a miss."""
    db = GraphDatabase()
    db.add(FactoredNLP([_var("b"), _var("c", entity="C")],
                       [Ref("b", POSE), Ref("c", OTHER_POSE)]), True,
           stored_values(["b", "c"]))
    same = FactoredNLP([_var("x"), _var("y", entity="C")], [Ref("x", POSE), Ref("y", OTHER_POSE)])
    crossed = FactoredNLP([_var("x"), _var("y", entity="C")],
                          [Ref("x", OTHER_POSE), Ref("y", POSE)])
    assert db.lookup(same)[0] is True
    assert db.lookup(crossed) == (None, None)


def test_unknown_when_empty_or_unrelated():
    db = GraphDatabase()
    assert db.lookup(chain(["q0", "q1"], ref_at=0)) == (None, None)
    db.add(chain(["s0"], entity="A", ref_at=0), True, stored_values(["s0"]))
    db.add(contradiction(entity="A"), False)
    assert db.lookup(chain(["q0", "q1"], ref_at=0)) == (None, None)
    assert (db.queries, db.hits_feasible, db.hits_infeasible) == (2, 0, 0)


# --- infeasible entries ----------------------------------------------------------------------

def test_graph_containing_a_stored_infeasible_graph_is_infeasible():
    db = GraphDatabase()
    db.add(contradiction("i0", time=3), False)
    query = chain(["k0", "k1", "k2"], t0=0, ref_at=1)           # Ref(k1, POSE) ...
    query.add_factor(Ref("k1", OTHER_POSE))                     # ... and Ref(k1, OTHER_POSE)
    assert db.lookup(query) == (False, None)
    assert (db.hits_infeasible, db.hits_feasible) == (1, 0)
    # only one of the two Refs: not known infeasible
    assert db.lookup(chain(["k0", "k1"], ref_at=1)) == (None, None)
    # the contradiction on another entity: not known infeasible
    assert db.lookup(contradiction("j", entity="C")) == (None, None)


def test_infeasible_is_answered_before_feasible():
    db = GraphDatabase()
    big = chain(["s0", "s1"], ref_at=0)
    big.add_factor(Ref("s0", OTHER_POSE))
    db.add(big, True, stored_values(["s0", "s1"]))     # (a wrongly stored "feasible" graph)
    db.add(contradiction(), False)
    assert db.lookup(contradiction("q")) == (False, None)


def test_retract_infeasible_drops_the_entries_a_solved_nlp_contains():
    db = GraphDatabase()
    db.add(contradiction(entity="B"), False)
    db.add(contradiction(entity="C"), False)
    solved = chain(["k0", "k1"], ref_at=0)
    solved.add_factor(Ref("k0", OTHER_POSE))           # contains the B contradiction
    assert db.lookup(solved) == (False, None)
    assert db.retract_infeasible(chain(["u", "v"], entity="D", ref_at=0)) == 0
    assert db.lookup(solved) == (False, None)
    assert db.retract_infeasible(solved) == 1
    assert db.lookup(solved) == (None, None)
    assert db.lookup(contradiction("c", entity="C")) == (False, None)   # C's entry stays


# --- eviction --------------------------------------------------------------------------------

def _sized(entity, n_factors, feasible):
    """A graph of ``n_factors`` factors on ``entity`` (infeasible ones contain a contradiction)."""
    keys = [f"{entity}{i}" for i in range(n_factors if feasible else n_factors - 1)]
    nlp = chain(keys, entity=entity, ref_at=0)
    if not feasible:
        nlp.add_factor(Ref(keys[0], OTHER_POSE))
    assert len(nlp) == n_factors
    return nlp


def test_max_entries_keeps_the_largest_feasible_graphs():
    db = GraphDatabase(max_entries=2)
    # sizes 2, 1, 3 in this order: dropping the oldest or the newest would drop another one
    for entity, n in (("A", 2), ("B", 1), ("C", 3)):
        db.add(_sized(entity, n, True), True)
    assert len(db.feasible) == 2
    assert db.lookup(_sized("A", 2, True))[0] is True
    assert db.lookup(_sized("C", 3, True))[0] is True
    assert db.lookup(_sized("B", 1, True)) == (None, None)


def test_max_entries_keeps_the_smallest_infeasible_graphs():
    db = GraphDatabase(max_entries=2)
    for entity, n in (("A", 3), ("B", 4), ("C", 2)):
        db.add(_sized(entity, n, False), False)
    assert len(db.infeasible) == 2
    assert db.lookup(_sized("A", 3, False)) == (False, None)
    assert db.lookup(_sized("C", 2, False)) == (False, None)
    assert db.lookup(_sized("B", 4, False)) == (None, None)


# --- the match budget and the deadline --------------------------------------------------------

def _symmetric(n, prefix):
    """``n`` interchangeable variables of one label, each with the same Ref, in a ring of
    Equals: every variable can stand for every other in a match."""
    keys = [f"{prefix}{i}" for i in range(n)]
    nlp = FactoredNLP([_var(k, time=i) for i, k in enumerate(keys)])
    for i, k in enumerate(keys):
        nlp.add_factor(Ref(k, POSE))
        nlp.add_factor(Equal(k, keys[(i + 1) % n], 3))
    return nlp


def test_a_tiny_match_budget_aborts_the_match_and_answers_unknown():
    stored, query = _symmetric(8, "s"), chain(["q0", "q1", "q2"], ref_at=0)
    for i in (1, 2):
        query.add_factor(Ref(f"q{i}", POSE))
    roomy = GraphDatabase()
    roomy.add(stored, True, stored_values([f"s{i}" for i in range(8)]))
    assert roomy.lookup(query)[0] is True and roomy.aborted == 0

    # two Equals on one pair of Ref'd variables: its labels are all in the query, the shape is
    # not, so only a search tells
    two_cycle = FactoredNLP([_var("i0"), _var("i1")], [Ref("i0", POSE), Ref("i1", POSE),
                                                       Equal("i0", "i1", 3), Equal("i1", "i0", 3)])
    roomy.add(two_cycle, False)
    assert roomy.lookup(query)[0] is True and roomy.aborted == 0

    tiny = GraphDatabase(match_budget=3)
    tiny.add(stored, True, stored_values([f"s{i}" for i in range(8)]))
    tiny.add(two_cycle, False)
    assert tiny.lookup(query) == (None, None)
    assert tiny.aborted == 2                # one per entry the budget ran out on
    assert tiny.hits_feasible == tiny.hits_infeasible == 0
    assert tiny.lookup(query) == (None, None) and tiny.aborted == 4


def test_a_tiny_match_budget_also_turns_a_known_infeasible_into_unknown():
    query = _symmetric(6, "q")
    query.add_factor(Ref("q0", OTHER_POSE))
    roomy, tiny = GraphDatabase(), GraphDatabase(match_budget=2)
    for db in (roomy, tiny):
        db.add(contradiction(), False)
    assert roomy.lookup(query) == (False, None) and roomy.aborted == 0
    assert tiny.lookup(query) == (None, None) and tiny.aborted == 1


def test_an_expired_deadline_answers_unknown():
    db = GraphDatabase()
    db.add(chain(["s0", "s1"], ref_at=0), True, stored_values(["s0", "s1"]))
    db.add(contradiction(), False)
    hit, refuted = chain(["q0"], ref_at=0), contradiction("q")
    assert db.lookup(hit, deadline=Deadline(False))[0] is True
    assert db.lookup(refuted, deadline=Deadline(False)) == (False, None)
    assert db.lookup(hit, deadline=Deadline(True)) == (None, None)
    assert db.lookup(refuted, deadline=Deadline(True)) == (None, None)
    assert (db.hits_feasible, db.hits_infeasible, db.queries) == (1, 1, 4)


def test_a_deadline_passing_between_entries_stops_the_lookup():
    class ExpiresAfter:
        def __init__(self, n):
            self.n = n

        @property
        def expired(self):
            self.n -= 1
            return self.n < 0

    db = GraphDatabase()
    db.add(chain(["a0"], entity="A", ref_at=0), True)           # no match for the query
    db.add(chain(["s0", "s1"], ref_at=0), True)                 # the match
    query = chain(["q0"], ref_at=0)
    assert db.lookup(query, deadline=ExpiresAfter(10))[0] is True
    # still time at the start and for the first entry, none left for the second
    assert db.lookup(query, deadline=ExpiresAfter(2)) == (None, None)


def test_the_budget_is_per_match_not_per_database():
    """Each match starts with the whole budget: 30 matches of at least 2 checks each never
    abort under a budget of 50."""
    db = GraphDatabase(match_budget=50)
    db.add(chain(["s0", "s1"], ref_at=0), True)
    for _ in range(30):
        assert db.lookup(chain(["q0"], ref_at=0))[0] is True
    assert db.aborted == 0 and db.hits_feasible == 30

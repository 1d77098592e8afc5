"""Transitions between assignment states, complete and after pruning, on the three compacted
keyframe factor graphs of thesis ch. 6 (fig. "factor_graphs"; table "number-edges").

The graphs below are copied from ``fig_mcts_graphs.json``, which was parsed from the TikZ of
``06_mcts_keyframes.tex`` (fig:factor_graphs): variable ids are the TikZ node ids (``label`` the
printed symbol), brown squares are ``collision``.

Dimensions (the chapter's text): robot configurations ``q``/``w`` have the robot's DOF (7 for
the Handover arms and the Pick-and-Place arm, 8 for the Banana robot); ``t``/``a`` are relative
transformations (6); ``p`` is "the absolute position of an object" (3). Equality rows: ``Kin``
6 (a pose equality), ``Grasp`` 5 (the grasp fixes the relative transform up to one
direction), ``Position`` 1, ``collision`` 0 (inequalities).

With these numbers the three pruning rules of :mod:`ftamp.sampling.structure` (zero
probability read as structural independence of the new rows — Hall's condition —, conditional
independence inside the transition's subproblem, dead ends) give the thesis table exactly:
19 → 8, 2059 → 163, 19171 → 534.
"""

import functools

import pytest

from ftamp.errors import InputError
from ftamp.sampling import AssignmentStructure, PruneReason, PruningRules

# fig:factor_graphs, as (id, label, kind) and (type, variables)
THESIS_GRAPHS = {
    "pick_and_place": {
        "variables": [("t", "t", "t"), ("q1", "q_1", "q"), ("q2", "q_2", "q")],
        "factors": [("Kin", ["t", "q2"]), ("Kin", ["t", "q1"]), ("collision", ["q1"]),
                    ("collision", ["q2"]), ("Grasp", ["t"])],
    },
    "handover": {
        "variables": [("p", "p", "p"), ("ta", "t_q", "t"), ("tb", "t_w", "t"), ("qa1", "q_1", "q"),
                      ("qa2", "q_2", "q"), ("qb2", "w_2", "q"), ("qb1", "w_3", "q")],
        "factors": [("Kin", ["ta", "qa2", "p"]), ("Kin", ["tb", "qb2", "p"]), ("Kin", ["ta", "qa1"]),
                    ("Kin", ["tb", "qb1"]), ("collision", ["qa2", "qb2", "p"]),
                    ("collision", ["qa1"]), ("collision", ["qb1"]), ("Grasp", ["ta"]),
                    ("Grasp", ["tb"])],
    },
    "banana": {
        "variables": [("p", "p", "p"), ("ta", "t_q", "t"), ("tb", "a_1", "t"), ("qa1", "q_1", "q"),
                      ("qa2", "q_2", "q"), ("qx", "q_3", "q"), ("qb1", "q_4", "q"),
                      ("qb2", "q_5", "q"), ("ta2", "t_q'", "t")],
        "factors": [("Kin", ["ta", "qa2", "p"]), ("Kin", ["tb", "qb1", "p", "ta2"]),
                    ("Kin", ["ta", "qa1"]), ("Kin", ["tb", "qb2", "ta2", "p"]),
                    ("Kin", ["ta2", "qx", "p"]), ("collision", ["qa1"]),
                    ("collision", ["qa2", "p"]), ("collision", ["qb2", "p", "ta2"]),
                    ("collision", ["qb1", "p", "ta2"]), ("collision", ["qx", "p"]),
                    ("Position", ["p"]), ("Grasp", ["ta"]), ("Grasp", ["ta2"]), ("Grasp", ["tb"])],
    },
}
ROBOT_DOF = {"pick_and_place": 7, "handover": 7, "banana": 8}
THESIS_ROWS = {"Kin": 6, "Grasp": 5, "Position": 1, "collision": 0}
#: tab:number-edges: variables, transitions complete, after pruning
THESIS_TABLE = {"pick_and_place": (3, 19, 8), "handover": (7, 2059, 163), "banana": (9, 19171, 534)}


@functools.lru_cache(maxsize=None)
def _graph(name, p_dof, rows, grasp, rules):
    return structure(name, p_dof, dict(rows) if rows else None, grasp).transition_graph(rules)


def graph(name, p_dof=3, rows=None, grasp=None, rules=PruningRules()):
    """The (cached) transition graph: Banana's enumeration takes a second."""
    return _graph(name, p_dof, tuple(sorted(rows.items())) if rows else None, grasp, rules)


def structure(name, p_dof=3, rows=None, grasp=None):
    g = THESIS_GRAPHS[name]
    rows = dict(THESIS_ROWS if rows is None else rows)
    if grasp is not None:
        rows["Grasp"] = grasp
    return AssignmentStructure.from_spec(
        [(vid, kind) for vid, _, kind in g["variables"]], g["factors"],
        {"q": ROBOT_DOF[name], "t": 6, "p": p_dof}, rows, name=name)


@pytest.mark.parametrize("name", list(THESIS_TABLE))
def test_thesis_table_complete_and_pruned(name):
    n, complete, pruned = THESIS_TABLE[name]
    s = structure(name)
    assert s.n == n
    assert s.complete_transitions == complete == 3 ** n - 2 ** n
    everything = s.transition_graph(PruningRules.none())
    assert everything.n_transitions == complete  # the enumeration counts them one by one
    g = graph(name)
    assert g.n_transitions == pruned
    assert g.complete == complete
    assert g.n_transitions + sum(g.pruned.values()) == complete


def test_pick_and_place_is_the_figure():
    """fig:sequence-pick-place: the sampling tree of Pick and Place after pruning has these
    eight transitions (five sequences from the empty state to {t, q1, q2})."""
    s = structure("pick_and_place")
    g = s.transition_graph()
    got = {(s.keys_of(w), s.keys_of(t & ~w)) for w, t in g.transitions()}
    assert got == {
        ((), ("t",)), ((), ("t", "q1")), ((), ("t", "q2")), ((), ("t", "q1", "q2")),
        (("t",), ("q1",)), (("t",), ("q2",)), (("t", "q1"), ("q2",)), (("t", "q2"), ("q1",)),
    }
    # the chapter's two examples
    m = s.mask
    assert s.prune_reason(m(["q1"]), m(["q1", "t"])) is PruneReason.ZERO_PROBABILITY
    assert s.prune_reason(m(["q2"]), m(["q2", "t"])) is PruneReason.ZERO_PROBABILITY
    assert s.prune_reason(m(["t"]), m(["t", "q1", "q2"])) is PruneReason.INDEPENDENT
    # q1 alone is allowed locally but leads nowhere: t would then carry 12 Kin rows
    assert s.prune_reason(0, m(["q1"])) is None
    assert (0, m(["q1"])) not in g
    assert g.pruned == {PruneReason.ZERO_PROBABILITY: 5, PruneReason.INDEPENDENT: 2,
                        PruneReason.DEAD_END: 4}


def test_rule_breakdown_handover_and_banana():
    h = graph("handover")
    assert h.pruned == {PruneReason.ZERO_PROBABILITY: 766, PruneReason.INDEPENDENT: 745,
                        PruneReason.DEAD_END: 385}
    b = graph("banana")
    assert b.pruned == {PruneReason.ZERO_PROBABILITY: 7038, PruneReason.INDEPENDENT: 8925,
                        PruneReason.DEAD_END: 2674}


def test_every_rule_is_needed_for_the_table():
    """Each rule, read another way, misses the table — so the reading matters:

    * zero probability as the chapter's plain count (all new rows vs all new DOF) instead of
      Hall's condition keeps e.g. Handover {q_1} → {t_q, q_2, p} (6+5+6 = 17 rows ≤ 6+7+3 DOF)
      although t_q alone carries Kin(t_q, q_1) + Grasp = 11 rows on 6 DOF: 221 and 1111;
    * conditional independence on whole-graph paths (the chapter's wording: every path through
      an assigned variable) instead of the subproblem keeps e.g. ∅ → {q_1, w_3}, two IKs that
      no factor of the joint operation couples: 219 and 684;
    * without the dead-end rule, transitions into states from which no kept transition leads
      to the full assignment stay: 548 and 3208.
    """
    plain = PruningRules()
    counts = {}
    for label, rules in {
        "no_hall": None,
        "graph_independence": PruningRules(independence="graph"),
        "no_dead_ends": PruningRules(dead_ends=False),
    }.items():
        row = []
        for name in ("pick_and_place", "handover", "banana"):
            s = structure(name)
            if rules is None:  # the plain count: only S = all new variables
                s_plain = _PlainCount(s)
                row.append(s_plain.transition_graph(plain).n_transitions)
            else:
                row.append(graph(name, rules=rules).n_transitions)
        counts[label] = tuple(row)
    assert counts == {"no_hall": (8, 221, 1111), "graph_independence": (8, 219, 684),
                      "no_dead_ends": (12, 548, 3208)}


class _PlainCount(AssignmentStructure):
    """The zero-probability rule as a plain count (all new rows vs all new DOF)."""

    def __init__(self, s):
        super().__init__(s.variables, s.factors, s.name)

    def zero_probability(self, source, target, inside=None):
        new = target & ~source
        inside = self._inside(target) if inside is None else inside
        return sum(r for m, r in inside if m & new) > self.dof(new)


def test_counts_with_this_librarys_own_factor_rows():
    """With the rows our factor classes have — ``TwoFingerGrasp`` 3 equality rows (Handover's
    two-finger gripper), ``TouchGrasp`` 1 (Banana's grasp by touch), ``PlaceOn`` 3 (Banana's
    Position) — and ``p`` a full 6-DOF pose (our object poses are SE(3)), the same rules keep
    more: Pick and Place 8 (unchanged), Handover 279 (+116), Banana 1152 (+618); every thesis
    transition is among them (a strict superset).

    The extra ones, exactly: with ``p`` 6-DOF and a 3-row grasp, a configuration at a Kin with
    an object pose can come first and the grasp and pose follow, e.g. Handover
    {q_2} → {t_q, p} (6 Kin + 3 Grasp = 9 rows ≤ 12 DOF; with the thesis' 3-DOF ``p`` and
    5-row Grasp: 11 > 9, zero probability) — 60 of Handover's 116 extras are such steps, the
    other 56 are transitions that are locally fine under both sets of numbers (∅ → {q_2},
    {t_q} → {w_2}, …) but are dead ends with the thesis' numbers and not with ours. Changing
    one number at a time: ``p`` = 6 alone gives 273 / 893, the library's grasp rows alone
    203 / 682."""
    own = {"Kin": 6, "Grasp": 3, "Position": 3, "collision": 0}
    pp = structure("pick_and_place", p_dof=6, rows=own)
    h = structure("handover", p_dof=6, rows=own)
    assert pp.transition_graph().n_transitions == 8
    hg, bg = graph("handover", 6, own), graph("banana", 6, own, grasp=1)
    assert (hg.n_transitions, bg.n_transitions) == (279, 1152)
    th, tb = graph("handover"), graph("banana")
    assert set(th.transitions()) < set(hg.transitions())
    assert set(tb.transitions()) < set(bg.transitions())
    extra = set(hg.transitions()) - set(th.transitions())
    reasons = [structure("handover").prune_reason(w, t) for w, t in extra]
    assert (reasons.count(PruneReason.ZERO_PROBABILITY), reasons.count(None)) == (60, 56)
    m = h.mask
    assert (m(["qa2"]), m(["qa2", "ta", "p"])) in hg
    assert structure("handover").prune_reason(m(["qa2"]), m(["qa2", "ta", "p"])) is PruneReason.ZERO_PROBABILITY
    assert graph("handover", p_dof=6).n_transitions == 273
    assert graph("banana", p_dof=6).n_transitions == 893
    assert graph("handover", rows=own).n_transitions == 203
    assert graph("banana", rows=own, grasp=1).n_transitions == 682


def test_structure_refuses_bad_input():
    with pytest.raises(InputError, match="unknown variable"):
        AssignmentStructure.from_spec([("a", "q")], [("Kin", ["a", "b"])], {"q": 7}, {"Kin": 6})
    with pytest.raises(InputError, match="no degrees of freedom given"):
        AssignmentStructure.from_spec([("a", "x")], [], {"q": 7}, {})
    with pytest.raises(InputError, match="at most 14 variables"):
        AssignmentStructure.from_spec([(f"v{i}", "q") for i in range(15)], [], {"q": 7}, {})
    with pytest.raises(InputError, match="independence must be"):
        PruningRules(independence="paths")
    s = structure("pick_and_place")
    with pytest.raises(InputError, match="must add variables"):
        s.prune_reason(s.mask(["t"]), s.mask(["t"]))


def test_signature_is_structural():
    a, b = structure("handover"), structure("handover")
    assert a.signature() == b.signature()
    assert a.signature() != structure("handover", grasp=3).signature()
    assert a.signature() != structure("banana").signature()
    assert a.signature().startswith("sha256:")

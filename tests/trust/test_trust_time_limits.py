"""Every solver given a tiny time limit on a hard problem (lab_5; blocks_split_5 for single_plan, whose
one plan of lab_5 is refuted within the limit) stops: it returns within
``LIMIT + MARGIN`` seconds with status ``timeout``, the counters of the work done so far, and no
child process left behind.

MARGIN is deliberately generous (a loaded 2-core CI machine; the planner subprocess always gets
at least 1 s): this is a behaviour test of "stops", not a speed test.
"""

from __future__ import annotations

import time

import pytest

from ftamp.solution import SolveStatus
from ftamp.solvers import SolverConfig, get_solver, solver_names
from trust_helpers import domain, live_children, wait_gone

LIMIT = 1.0
MARGIN = 5.0
SOLVERS = ["single_plan", "fnpp_t", "fnpp_trng", "mbts", "mbts_1", "mbts_2", "one_way",
           "diverse_n1_eager", "diverse_n4_meta", "diverse_n4_meta_patterns", "meta", "meta_opt",
           "meta_sampling", "meta_conflicts"]


def test_every_registered_solver_is_covered():
    # variants that share code with a covered one: fnpp_tr/trn (fnpp_t, fnpp_trng), mbts_0 (mbts),
    # diverse_n4_eager/lazy_pose (diverse_n1_eager, diverse_n4_meta); fnpp_trng_gnn (fnpp_trng;
    # its learned extraction under a time limit, with the model loaded first:
    # tests/learning/conflicts/test_proposals.py); the peer rai_lgp (listed where rai is
    # installed: its own kill-at-the-deadline test is in tests/solvers/test_rai_peer.py)
    assert set(solver_names()) <= set(SOLVERS) | {"fnpp_tr", "fnpp_trn", "mbts_0", "diverse_n4_eager",
                                                  "diverse_n4_lazy_pose", "fnpp_trng_gnn",
                                                  "rai_lgp"}


#: single_plan tries one plan: lab_5's first plan is refuted in ~0.9 s, blocks_split_5's in ~3 s
PROBLEM = {"single_plan": "blocks_split_5"}


@pytest.mark.parametrize("solver", SOLVERS)
def test_tiny_time_limit_stops_with_timeout_and_stats(solver):
    problem = PROBLEM.get(solver, "lab_5")
    dom = domain(problem)
    before = set(live_children())
    events = []
    t0 = time.perf_counter()
    sol = get_solver(solver).solve(dom, SolverConfig(time_limit=LIMIT, seed=0, trajectory=False),
                                   progress=events.append, problem_name=problem)
    wall = time.perf_counter() - t0
    assert wall < LIMIT + MARGIN, f"{solver} ran {wall:.1f} s on a {LIMIT} s limit"
    assert sol.status == SolveStatus.TIMEOUT, (sol.status, sol.message)
    assert not sol.solved and not sol.keyframes and not sol.trajectories
    assert sol.message
    assert 0 < sol.time_s <= wall + 1e-6
    st = sol.stats
    for key in ("planner_calls", "nlp_calls", "nlp_feasible", "nlp_infeasible", "plans_tried",
                "nlp_time", "planner_time"):
        assert isinstance(st.get(key), (int, float)) and st[key] >= 0, key
    assert st["nlp_feasible"] + st["nlp_infeasible"] == st["nlp_calls"]
    assert sum(st["nlp_by_size"].values()) == st["nlp_calls"]
    if solver.startswith(("fnpp", "single", "one_way", "diverse", "meta")):
        assert st["planner_calls"] >= 1                # they start with a task planner call
    else:
        assert st["planner_calls"] == 1                # MBTS: one reachability check
    # the counters reported so far agree with the progress events the solver sent
    counted = [e["nlp_count"] for e in events if isinstance(e.get("nlp_count"), int)]
    if counted:
        assert max(counted) <= st["nlp_calls"]
    assert not wait_gone(lambda: [p for p in live_children() if p not in before])

"""The learned extraction (thesis ch. 9's algorithm) with hand-made proposers: a proposal is
only a proposal — a candidate the solver finds feasible is never returned nor forbidden — and
the planner reaches the proposer by name only, so the expert variants never import torch."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from ftamp import api
from ftamp.benchmarks import problem_path
from ftamp.learning.modelfile import save_model
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.scene import load_problem
from ftamp.solvers import fnpp
from ftamp.solvers.base import SolverConfig
from ftamp.solvers.conflicts import (ExtractionConfig, Oracle, ProposalStats, extract_conflict,
                                     proposal_extract)
from ftamp.solvers.context import RunContext
from ftamp.solvers.options import FNPPOptions
from ftamp.solvers.registry import get_solver

PLAN_BAD = ["pick block1 W block1_init", "place block1 W goal_left"]
CONFLICT_VARS = {"block1_1", "block1_2", "W_2"}
#: feasible on their own: Q and the blocks on Q's side, which the plan leaves alone
DECOY_VARS = {"Q_0", "Q_1", "Q_2", "block4_0", "block4_1", "block5_1"}


def _ctx(seed=0):
    return RunContext(SolverConfig(time_limit=60.0, seed=seed), FNPPOptions(), solver="test")


@pytest.fixture(scope="module")
def lab1():
    d = domain_from_problem(load_problem(problem_path("lab_1")))
    g = build_graph(d, PLAN_BAD)
    return d, g, keyframes_nlp(g)


def _scores(kf, low: set[str], mid: set[str] = frozenset()) -> dict[str, float]:
    """ŷ: 0.1 for ``low`` (proposed at δ = 0.5), 0.55 for ``mid`` (at δ = 0.6), 0.95 else."""
    return {k: 0.1 if k in low else 0.55 if k in mid else 0.95 for k in kf.keys}


@pytest.mark.parametrize("reduce", ["expert", "deletion"])
def test_feasible_proposals_are_rejected_and_the_conflict_is_confirmed(lab1, reduce):
    import time

    _, g, kf = lab1
    counts = ProposalStats()
    ctx = _ctx()
    oracle = Oracle(ctx)
    t0 = time.perf_counter()
    c = proposal_extract(g, oracle, ExtractionConfig(), kf, _scores(kf, DECOY_VARS, CONFLICT_VARS),
                         reduce=reduce, counts=counts)
    took = time.perf_counter() - t0
    assert c is not None and counts.proposals_feasible >= 1 and counts.proposals >= 2
    # the extraction's time is counted once (the expert Reduce inside it is part of it)
    assert 0 < ctx.stats.extraction_time <= took
    # ... and so are its NLPs: once each, the expert Reduce's included
    assert ctx.stats.extraction_nlp_calls == ctx.stats.nlp_calls > 0
    sub = kf.subgraph(c.factors)
    assert not Oracle(_ctx(seed=3)).feasible(sub)          # confirmed by an independent solve
    assert {v.key for v in sub.variables} <= CONFLICT_VARS | {"W_1"}
    assert not ({v.key for v in sub.variables} & DECOY_VARS)


def test_good_proposals_need_fewer_nlps_than_the_expert_extraction(lab1):
    _, g, kf = lab1
    ctx_e, ctx_p = _ctx(), _ctx()
    expert = extract_conflict(g, Oracle(ctx_e), ExtractionConfig(graph_database=False), kf)
    learned = proposal_extract(g, Oracle(ctx_p), ExtractionConfig(graph_database=False), kf,
                               _scores(kf, CONFLICT_VARS))
    assert sorted(f.name for f in learned.factors) == sorted(f.name for f in expert.factors)
    assert ctx_p.stats.nlp_calls < ctx_e.stats.nlp_calls


def test_a_feasible_plan_gives_no_conflict_whatever_is_proposed():
    d = domain_from_problem(load_problem(problem_path("lab_1")))
    g = build_graph(d, ["pick block1 W block1_init", "handover block1 W Q",
                        "place block1 Q goal_left"])
    kf = keyframes_nlp(g)
    counts = ProposalStats()
    everything_suspect = {k: 0.0 for k in kf.keys}
    assert proposal_extract(g, Oracle(_ctx()), ExtractionConfig(), kf, everything_suspect,
                            counts=counts) is None
    assert counts.proposals >= 1 and counts.proposals == counts.proposals_feasible


class _Decoy:
    """A proposer that always suspects Q's side first (wrong on lab_1)."""

    calls = unknown_types = 0

    def scores(self, graph, nlp):
        self.calls += 1
        return {k: 0.1 if k.startswith(("Q_", "block4_", "block5_")) else 0.9 for k in nlp.keys}


def test_the_planner_never_forbids_an_unconfirmed_proposal(monkeypatch):
    monkeypatch.setattr(fnpp, "load_proposer", lambda model: _Decoy())
    d = domain_from_problem(load_problem(problem_path("lab_1")))
    sol = get_solver("fnpp_trng").solve(
        d, SolverConfig(time_limit=60.0, trajectory=False, options={"gnn_model": "decoy"}),
        problem_name="lab_1")
    assert sol.solved, sol.message
    assert sol.stats["gnn_calls"] >= 1 and sol.stats["proposals_feasible"] >= 1
    assert sol.conflicts
    check = Oracle(_ctx(seed=11))
    for rec in sol.conflicts:         # every forbidden conflict is infeasible on its own
        kf = keyframes_nlp(build_graph(d, rec["plan"]))
        names = set(rec["factors"])
        assert not check.feasible(kf.subgraph(lambda f: f.name in names))


def test_expert_variants_and_listing_never_import_torch():
    code = ("import sys; from ftamp import api; from ftamp.solvers.registry import solver_names; "
            "assert 'fnpp_trng_gnn' in solver_names(); "
            "s = api.solve('pick_place', solver='fnpp_trng', time_limit=60, trajectory=False); "
            "assert s.solved; print(json.dumps('torch' in sys.modules))")
    out = subprocess.run([sys.executable, "-c", "import json; " + code], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert json.loads(out.stdout.strip().splitlines()[-1]) is False


def test_a_model_file_of_another_layout_is_refused_naming_both(tmp_path):
    bad = save_model(tmp_path / "old.npz", state={"w": [0.0]},
                     manifest={"model": "conflicts_gnn", "signature": "gnn_conflicts/v0"})
    out = subprocess.run([sys.executable, "-m", "ftamp.cli", "solve", "lab_1", "--solver",
                          "fnpp_trng", "--no-trajectory", "--option", f"gnn_model={bad}"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert "gnn_conflicts/v0" in out.stderr and "gnn_conflicts/v1" in out.stderr


def test_the_learned_extraction_stops_at_the_time_limit(monkeypatch):
    """As tests/trust/test_trust_time_limits.py for the other solvers, with a proposer that
    needs no model file (the model is loaded before the clock starts)."""
    import time

    from ftamp.solution import SolveStatus

    monkeypatch.setattr(fnpp, "load_proposer", lambda model: _Decoy())
    d = domain_from_problem(load_problem(problem_path("lab_5")))
    t0 = time.perf_counter()
    sol = get_solver("fnpp_trng").solve(
        d, SolverConfig(time_limit=1.0, trajectory=False, options={"gnn_model": "decoy-lab5"}),
        problem_name="lab_5")
    wall = time.perf_counter() - t0
    assert sol.status == SolveStatus.TIMEOUT and wall < 6.0, (sol.status, wall)


@pytest.mark.slow
def test_fnpp_trng_gnn_solves_lab_1_with_the_packaged_model():
    sol = api.solve("lab_1", solver="fnpp_trng_gnn", time_limit=120, trajectory=False)
    assert sol.solved and sol.stats["gnn_calls"] >= 1
    assert "handover block1 W Q" in sol.plan

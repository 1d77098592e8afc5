"""Evaluation cost of the 12-action tower keyframe NLP (compacted, as the solver sees it) and of
its Kin factors, and the time to assemble a large trajectory NLP.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python bench/nlp_eval.py [--repeat N]

Prints: ms per ``Assembly.evaluate`` with and without Jacobians (best of 5 blocks of N), µs per
Kin factor evaluation with Jacobians (forward kinematics cached, as within one evaluation),
seconds to build the ``Assembly`` of lab_5's 15-action plan with 40-waypoint trajectories and
its keyframes fixed (the fixed-keyframe trajectory NLP of ``finish_with_trajectory``), and for
that graph compacted (keyframes free): the Assembly with its first evaluation (the collision
batches are compiled there) and ms per evaluation with Jacobians.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from bench.nlp.problems import PROBLEMS
from ftamp.constraints.kin import Kin
from ftamp.nlp import FactoredNLP, sample_values
from ftamp.nlp.assembly import Assembly
from ftamp.nlp.compact import compact
from ftamp.nlp.factor import EvalContext, Ref

LAB5_PLAN = ("pick block4 Q block4_init,place block4 Q goal_left,pick block1 W block1_init,"
             "handover block1 W Q,place block1 Q block4,pick block2 W block2_init,"
             "handover block2 W Q,place block2 Q block1,pick block3 W block3_init,"
             "handover block3 W Q,place block3 Q block2,pick block5 W block5_init,"
             "place block5 W block3,pick block6 W block6_init,place block6 W block5").split(",")


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(5):
        t = time.perf_counter()
        for _ in range(repeat):
            fn()
        best = min(best, (time.perf_counter() - t) / repeat)
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=40)
    a = ap.parse_args()
    nlp = PROBLEMS["pntc_tower6"]()
    c = compact(nlp)
    asm = Assembly(c.nlp)
    x = asm.to_vector(sample_values(c.nlp, np.random.default_rng(0)))
    asm.evaluate(x)  # compiles the collision batches
    for jac in (True, False):
        ms = _best(lambda: asm.evaluate(x, jac=jac), a.repeat) * 1e3
        print(f"tower keyframes ({asm.n} variables, {asm.m} rows), evaluate jac={jac}: {ms:.2f} ms")
    kins = [f for f in nlp.factors if isinstance(f, Kin)]
    vals = sample_values(nlp, np.random.default_rng(0))
    xs = [[vals[k] for k in f.keys] for f in kins]
    ctx = EvalContext(True)

    def all_kin():
        for f, v in zip(kins, xs):
            f.evaluate(v, True, ctx)
    all_kin()
    us = _best(all_kin, a.repeat) / len(kins) * 1e6
    print(f"Kin factor evaluation with Jacobians ({len(kins)} factors): {us:.1f} µs")

    from dataclasses import replace

    from ftamp.api import load
    from ftamp.nlp.solver import AugmentedLagrangian
    from ftamp.pntc.builder import BuildOptions, build_graph
    from ftamp.pntc.from_problem import domain_from_problem
    from ftamp.pntc.relax import keyframes_nlp
    from ftamp.solvers.base import SolverConfig

    d = domain_from_problem(load("lab_5"))
    states = d.state_sequence(LAB5_PLAN)
    kf = AugmentedLagrangian(replace(SolverConfig().nlp, restarts=3)).solve(
        keyframes_nlp(build_graph(d, states)), seed=0)
    g = build_graph(d, states, BuildOptions(trajectories=True, waypoints=40), reference=kf.values)
    fixed = FactoredNLP(g.nlp.variables, list(g.nlp.factors) + [
        Ref(k, kf.values[k]) for k in g.nlp.keys if k in kf.values], "fixed")
    t = time.perf_counter()
    big = Assembly(fixed)
    print(f"lab_5, 40 waypoints, keyframes fixed ({big.n} variables, {big.m} rows, {big.nnz} "
          f"Jacobian entries): Assembly built in {time.perf_counter() - t:.2f} s")
    cg = compact(g.nlp).nlp
    t = time.perf_counter()
    asm = Assembly(cg)
    xb = asm.to_vector(sample_values(cg, np.random.default_rng(0)))
    asm.evaluate(xb)
    first = time.perf_counter() - t
    ms = _best(lambda: asm.evaluate(xb), max(1, a.repeat // 10)) * 1e3
    print(f"lab_5, 40 waypoints, compacted ({asm.n} variables, {asm.m} rows): Assembly and first "
          f"evaluation {first:.2f} s, evaluate jac=True {ms:.0f} ms")


if __name__ == "__main__":
    main()

"""The trajectory NLP of a plan with its keyframes fixed (phases become independent
components) against the joint keyframes + trajectories NLP: time, status, validator verdict.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/trajectory_fixed_keyframes.py --problem lab_1 \
        --plan "pick block1 W block1_init,handover block1 W Q,place block1 Q goal_left"

Without ``--plan`` the first feasible plan of fnpp_trng (keyframes only, seed 0) is used.
``--workers 1 2``: the fixed-keyframes NLP once per worker count (its phases solved in that many
forked processes, ``ALConfig.workers``); the results must be identical, the times differ.
"""

import argparse
import time
from dataclasses import replace

from ftamp.api import load, solve
from ftamp.nlp import FactoredNLP
from ftamp.nlp.factor import Ref
from ftamp.nlp.solver import AugmentedLagrangian
from ftamp.pntc.builder import BuildOptions, build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import interpolate_trajectories, keyframes_nlp
from ftamp.solution import solution_from_values
from ftamp.solvers.base import SolverConfig
from ftamp.validate import validate_solution


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--problem", default="lab_1")
    ap.add_argument("--plan", default=None, help="comma-separated operator names")
    ap.add_argument("--waypoints", type=int, default=20)
    ap.add_argument("--workers", type=int, nargs="+", default=[1])
    ap.add_argument("--no-joint", action="store_true", help="skip the joint NLP")
    a = ap.parse_args()
    plan = a.plan.split(",") if a.plan else solve(a.problem, seed=0, trajectory=False).plan
    d = domain_from_problem(load(a.problem))
    states = d.state_sequence(plan)
    cfg = replace(SolverConfig().nlp, restarts=3)
    kf = AugmentedLagrangian(cfg).solve(keyframes_nlp(build_graph(d, states)), seed=0)
    print(f"keyframes: {kf.status.value}, {kf.time_s:.2f} s")
    g = build_graph(d, states, BuildOptions(trajectories=True, waypoints=a.waypoints),
                    reference=kf.values)
    init = interpolate_trajectories(g, kf.values)
    fixed = FactoredNLP(g.nlp.variables, list(g.nlp.factors) + [
        Ref(k, kf.values[k]) for k in g.nlp.keys if k in kf.values], "fixed")
    runs = [(f"fixed, {w} worker{'s' if w > 1 else ''}", fixed, w) for w in a.workers]
    if not a.no_joint:
        runs.append(("joint", g.nlp, 1))
    for name, nlp, w in runs:
        t0 = time.perf_counter()
        r = AugmentedLagrangian(replace(cfg, workers=w)).solve(nlp, init=init, seed=0)
        dt = time.perf_counter() - t0
        verdict = ""
        if r.feasible:
            sol = solution_from_values(g, r.values, problem=a.problem, solver="bench", seed=0,
                                       plan=plan, trajectory_values=r.values)
            rep = validate_solution(d, sol)
            verdict = "validator: ok" if rep.ok else f"validator: {rep.violations[0]}"
        print(f"{name:18s} {r.status.value:10s} {dt:6.2f} s  {r.message[:40]}  {verdict}  "
              f"max violation {r.max_violation:.3e}, {r.evaluations} evaluations")


if __name__ == "__main__":
    main()

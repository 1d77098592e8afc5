"""Time of the trajectory phase (``finish_with_trajectory``: build the trajectory graph, solve it
with the keyframes fixed, validate; again with more waypoints where the validator finds a
collision between waypoints) on fixed keyframes, problem by problem.

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=. .venv/bin/python bench/trajectory_phase.py \
        --problems lab_2,lab_4,lab_5,work_4,field_2 --store out/bench/traj_kf

The first run records, per problem, the plan fnpp_trng finds (seed 0, keyframes only) and its
keyframes solved once more (restarts=3, seed 0) into ``--store`` (one pickle each); later runs
reuse them, so code versions compare on the same input (``PYTHONPATH=<other src>:.``). Prints per problem the phase's time, the validator's share,
the rejected motions, and the totals.
"""

from __future__ import annotations

import argparse
import pickle
import time
from dataclasses import replace
from pathlib import Path

from ftamp.api import load, solve
from ftamp.nlp.solver import AugmentedLagrangian
from ftamp.nlp.values import Values
from ftamp.pntc.builder import build_graph
from ftamp.pntc.from_problem import domain_from_problem
from ftamp.pntc.relax import keyframes_nlp
from ftamp.solvers.base import SolverConfig
from ftamp.solvers.context import RunContext
from ftamp.solvers.options import PlanningOptions
from ftamp.solvers.trajectory import finish_with_trajectory


def _record(problem: str, path: Path) -> tuple[list, dict]:
    sol = solve(problem, seed=0, trajectory=False, time_limit=100)
    if not sol.solved:
        raise SystemExit(f"{problem}: fnpp_trng found no plan ({sol.status})")
    d = domain_from_problem(load(problem))
    kf = AugmentedLagrangian(replace(SolverConfig().nlp, restarts=3)).solve(
        keyframes_nlp(build_graph(d, d.state_sequence(list(sol.plan)))), seed=0)
    if not kf.feasible:
        raise SystemExit(f"{problem}: the plan's keyframes did not solve again ({kf.status})")
    rec = (list(sol.plan), {k: list(map(float, v)) for k, v in kf.values.items()})
    path.write_bytes(pickle.dumps(rec))
    return rec


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--problems", default="lab_2,lab_4,lab_5,work_4,field_2")
    ap.add_argument("--store", default="out/bench/traj_kf")
    ap.add_argument("--repeat", type=int, default=1, help="best of N per problem")
    a = ap.parse_args()
    store = Path(a.store)
    store.mkdir(parents=True, exist_ok=True)
    total = val = 0.0
    for p in a.problems.split(","):
        f = store / f"{p}.pkl"
        plan, kv = pickle.loads(f.read_bytes()) if f.exists() else _record(p, f)
        d = domain_from_problem(load(p))
        best = None
        for _ in range(max(1, a.repeat)):
            ctx = RunContext(SolverConfig(seed=0, time_limit=100.0), PlanningOptions(),
                             solver="fnpp_trng", problem=p)
            st = ctx.stats
            t = time.perf_counter()
            sol = finish_with_trajectory(d, plan, Values(kv), ctx)
            dt = time.perf_counter() - t
            if best is None or dt < best[0]:
                best = (dt, st, sol is not None)
        dt, st, ok = best
        total += dt
        val += st.trajectory_validation_time
        print(f"{p}: {dt:.2f} s, validator {st.trajectory_validation_time:.2f} s, "
              f"rejected {st.trajectory_rejected}, {'solved' if ok else 'FAILED'}", flush=True)
    print(f"total {total:.2f} s (validator {val:.2f} s)")


if __name__ == "__main__":
    main()
